//! Mode selection: forward projection (Algorithm 1) and the four
//! disambiguation metrics (paper §IV-B..D, SPEC §4).
//!
//! | scheme | `D_m` | choice |
//! |---|---|---|
//! | [`SelectionScheme::Entropy`] | mean over `Vert(U^m)` of `ENT(p(t_b; u_h))` | argmin |
//! | [`SelectionScheme::EntropyArgmax`] | the same | argmax (the authors' code) |
//! | [`SelectionScheme::Kl`] | mean over `Vert(U^m)` of `KL(p(t_b; u_h) \|\| p(t_a))` | argmax |
//! | [`SelectionScheme::Heuristic`] | `sum_{k in m} D_k`, `D_k = D_k+ + D_k-` (ref. \[8\]) | argmax |
//! | [`SelectionScheme::Greedy`] | `sum_{k in m} \|x_g*,k - x_r,k\|` (optionally normalised) | argmax |
//! | [`SelectionScheme::Adaptive`] | an information metric's `D_m` while `max p < c / n_g`, else GRD's | the metric's, or GRD's when confident or when every `D_m` ties |
//!
//! Ties: two scores are equal when they differ by at most
//! `tie_tolerance * max(|a|, |b|)`. The current mode is kept when it is among
//! the best (in particular when all modes are equal); otherwise the lowest
//! index among the best wins.

//!
//! ## Plans and the job
//!
//! A scheme is a [`Plan`]: which rollouts of forward projection to run
//! (each a command held from the snapshot `(p(t_a), x_r(t_a))` for a
//! [`Horizon`]), what each finished [`Rollout`] yields, and a score function
//! from those values to the modes' scores. One [`SelectionJob`] executes
//! any plan in slices of a step budget, resumably and without heap, so
//! [`select_mode`] and the controller's sliced selection are the same code.
//! [`Catalog`] maps each [`SelectionScheme`] to its plan (module
//! `schemes`): adding a scheme is one plan, its score function and one
//! catalog row.

mod job;
mod params;
mod plan;
mod projector;
mod rollout;
mod schemes;
mod tie;

#[cfg(test)]
mod tests;

pub use job::SelectionJob;
pub use params::{SelectionError, SelectionParams};
pub use plan::{Plan, Snapshot};
pub use projector::{BATCH, Emit, Projector, Serial};
pub(crate) use rollout::ActiveRollout;
pub use rollout::{Horizon, Rollout};
pub use schemes::{Adaptive, Catalog, Greedy, Heuristic, Information, Metric, heuristic_metric};
pub use tie::{all_tie, choose, ties};

use crate::pose::Kinematics;
use crate::{
    Command, GoalDistribution, GoalSet, Inference, MAX_DIMS, MAX_GOALS, MAX_MODES, ModeSet, Real,
};
use core::fmt;
use serde::{Deserialize, Serialize};

/// How the next control mode is chosen.
///
/// In text formats (TOML, JSON) a scheme is spelled by the paper's
/// abbreviation (`"GRD"`, `"ENT"`, `"ENT-MAX"`, `"KL"`, `"HEU"`, `"ADA"`);
/// the Rust variant names (`"Greedy"`, ...) of earlier files are still
/// read. Binary encodings (postcard) carry the variant's index, unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SelectionScheme {
    /// GRD, the greedy "maximum potential" baseline (paper §V-A3).
    #[serde(rename = "GRD", alias = "Greedy")]
    Greedy,
    /// ENT, lowest mean projected entropy (SPEC §4 erratum: argmin).
    #[serde(rename = "ENT", alias = "Entropy")]
    Entropy,
    /// ENT as the authors' code computes it: highest mean projected entropy.
    #[serde(rename = "ENT-MAX", alias = "EntropyArgmax")]
    EntropyArgmax,
    /// KL, highest mean information gain.
    #[serde(rename = "KL", alias = "Kl")]
    Kl,
    /// HEU, the heuristic of the authors' earlier work.
    #[serde(rename = "HEU", alias = "Heuristic")]
    Heuristic,
    /// ADA, the adaptive scheme of the paper's §VII (SPEC §11): while the
    /// goal distribution is uncertain, the mode an information metric
    /// ([`SelectionParams::adaptive_metric`]) chooses; once it is confident
    /// (`max p >= adaptive_confidence / n_g`), or when every mode scores the
    /// same, GRD's mode, which makes progress toward the predicted goal.
    #[serde(rename = "ADA", alias = "Adaptive")]
    Adaptive,
}

/// The information metric the adaptive scheme disambiguates with (spelled
/// `"ENT"`, `"KL"`, `"HEU"` in text formats; the variant names still read).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum InformationMetric {
    /// ENT (argmin of the mean projected entropy).
    #[serde(rename = "ENT", alias = "Entropy")]
    Entropy,
    /// KL (argmax of the mean information gain).
    #[serde(rename = "KL", alias = "Kl")]
    Kl,
    /// HEU (argmax of the heuristic).
    #[serde(rename = "HEU", alias = "Heuristic")]
    Heuristic,
}

impl InformationMetric {
    /// The scheme that scores modes by this metric alone.
    pub const fn scheme(self) -> SelectionScheme {
        match self {
            Self::Entropy => SelectionScheme::Entropy,
            Self::Kl => SelectionScheme::Kl,
            Self::Heuristic => SelectionScheme::Heuristic,
        }
    }
}

impl SelectionScheme {
    /// The four schemes of the paper's studies, in the paper's order.
    pub const PAPER: [SelectionScheme; 4] = [
        SelectionScheme::Greedy,
        SelectionScheme::Entropy,
        SelectionScheme::Kl,
        SelectionScheme::Heuristic,
    ];

    /// The paper's four and the adaptive scheme: what the studies run.
    pub const STUDY: [SelectionScheme; 5] = [
        SelectionScheme::Greedy,
        SelectionScheme::Entropy,
        SelectionScheme::Kl,
        SelectionScheme::Heuristic,
        SelectionScheme::Adaptive,
    ];

    /// Every scheme.
    pub const ALL: [SelectionScheme; 6] = [
        SelectionScheme::Greedy,
        SelectionScheme::Entropy,
        SelectionScheme::EntropyArgmax,
        SelectionScheme::Kl,
        SelectionScheme::Heuristic,
        SelectionScheme::Adaptive,
    ];

    /// The paper's abbreviation: GRD, ENT, KL, HEU (ENT-MAX for the argmax
    /// variant), and ADA for the adaptive scheme.
    pub const fn abbreviation(self) -> &'static str {
        match self {
            Self::Greedy => "GRD",
            Self::Entropy => "ENT",
            Self::EntropyArgmax => "ENT-MAX",
            Self::Kl => "KL",
            Self::Heuristic => "HEU",
            Self::Adaptive => "ADA",
        }
    }
}

impl fmt::Display for SelectionScheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.abbreviation())
    }
}

/// What a selection needs besides its snapshot: the fixed parts of the
/// controller, read-only for the whole selection (every rollout and every
/// plan reads the same context).
#[derive(Debug)]
pub struct SelectionContext<'a, R: Real, K: Kinematics<R>> {
    /// The kinematics model.
    pub kinematics: &'a K,
    /// The goal set.
    pub goals: &'a GoalSet<R>,
    /// The inference scheme.
    pub inference: &'a Inference<R>,
    /// The control period.
    pub dt: R,
    /// Selection parameters.
    pub params: &'a SelectionParams<R>,
    /// The mode set.
    pub modes: &'a ModeSet,
    /// GRD's per-goal, per-dimension divisors.
    pub greedy_scale: &'a [[R; MAX_DIMS]; MAX_GOALS],
    /// Per-dimension weights of the evidence and of GRD's pull (`None`:
    /// unweighted).
    pub weights: Option<&'a Command<R>>,
}

/// The outcome of one mode selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeChoice<R: Real> {
    /// Index of the chosen mode in the mode set.
    pub mode: usize,
    /// `D_m` for each mode, in mode-set order (the first `n_m` entries).
    pub scores: [R; MAX_MODES],
}

/// Scores every mode from `p(t_a) = p` and `x_r(t_a) = state` and chooses
/// one (SPEC §4); `current` is the mode in use. The context's
/// `greedy_scale[g][k]` divides GRD's pull along `k` toward goal `g` (ones
/// for the raw pull).
///
/// ```
/// use intent_core::*;
/// use intent_core::selection::SelectionContext;
/// use nalgebra::Vector2;
/// // Two goals that differ only along y: moving along y disambiguates them.
/// let goals = GoalSet::new(&[Pose::R2(Vector2::new(0.5, 0.3)), Pose::R2(Vector2::new(0.5, -0.3))]).unwrap();
/// let state = Pose::R2(Vector2::new(0.0, 0.0));
/// let p = GoalDistribution::uniform(2).unwrap();
/// let (inference, params, modes) = (Inference::paper_dnf(), SelectionParams::paper(), ModeSet::singles(2).unwrap());
/// let ctx = SelectionContext { kinematics: &PointRobot { space: Space::R2 }, goals: &goals,
///     inference: &inference, dt: 0.1, params: &params, modes: &modes, greedy_scale: &[[1.0; 6]; 8],
///     weights: None };
/// let kl = select_mode(&ctx, SelectionScheme::Kl, &p, &state, 0);
/// assert_eq!(kl.mode, 1);
/// ```
pub fn select_mode<R: Real, K: Kinematics<R>>(
    ctx: &SelectionContext<'_, R, K>,
    scheme: SelectionScheme,
    p: &GoalDistribution<R>,
    state: &K::State,
    current: usize,
) -> ModeChoice<R> {
    select_mode_seeded(ctx, scheme, p, state, current, 0)
}

/// [`select_mode`] with the seed of the sampled-user projection's generator
/// (unused with the vertex projection).
pub fn select_mode_seeded<R: Real, K: Kinematics<R>>(
    ctx: &SelectionContext<'_, R, K>,
    scheme: SelectionScheme,
    p: &GoalDistribution<R>,
    state: &K::State,
    current: usize,
    seed: u64,
) -> ModeChoice<R> {
    let mut job = SelectionJob::new(scheme, *p, *state, current, seed);
    loop {
        if let Some(choice) = job.run(ctx, u32::MAX) {
            return choice;
        }
    }
}
