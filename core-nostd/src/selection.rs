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

use crate::inference::Evidence;
use crate::pose::{DeltaCache, HeldCommand, Kinematics, norm_n, weigh};
use crate::sampling::{ProjectionCommands, SplitMix64, sample_command};
use crate::{
    Command, GoalDistribution, GoalSet, Inference, MAX_DIMS, MAX_GOALS, MAX_MODES, ModeSet, Real,
};
use core::fmt;
use serde::{Deserialize, Serialize};

/// Why selection parameters are rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SelectionError {
    /// A parameter is NaN or infinite.
    NonFinite,
    /// The projection speed must be positive.
    BadSpeed,
    /// Horizons need `1 <= horizon_steps <= heuristic_long_steps <= 1000`.
    BadHorizon,
    /// `heuristic_weight` and `tie_tolerance` must lie in `[0, 1]`, and
    /// `adaptive_confidence` must not be negative.
    OutOfRange,
    /// The sampled-user projection needs `kappa > 0`, 1..=16 samples per
    /// goal and 1..=1000 steps.
    BadSampling,
}

impl fmt::Display for SelectionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "a mode-selection parameter is NaN or infinite",
            Self::BadSpeed => "the projection speed v_lim must be positive",
            Self::BadHorizon => "horizons need 1 <= horizon_steps <= heuristic_long_steps <= 1000",
            Self::OutOfRange => {
                "heuristic_weight and tie_tolerance must lie in [0, 1], adaptive_confidence >= 0"
            }
            Self::BadSampling => {
                "the sampled-user projection needs kappa > 0, 1..=16 samples per goal and 1..=1000 steps"
            }
        })
    }
}

impl core::error::Error for SelectionError {}

/// How the next control mode is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SelectionScheme {
    /// GRD, the greedy "maximum potential" baseline (paper §V-A3).
    Greedy,
    /// ENT, lowest mean projected entropy (SPEC §4 erratum: argmin).
    Entropy,
    /// ENT as the authors' code computes it: highest mean projected entropy.
    EntropyArgmax,
    /// KL, highest mean information gain.
    Kl,
    /// HEU, the heuristic of the authors' earlier work.
    Heuristic,
    /// ADA, the adaptive scheme of the paper's §VII (SPEC §11): while the
    /// goal distribution is uncertain, the mode an information metric
    /// ([`SelectionParams::adaptive_metric`]) chooses; once it is confident
    /// (`max p >= adaptive_confidence / n_g`), or when every mode scores the
    /// same, GRD's mode, which makes progress toward the predicted goal.
    Adaptive,
}

/// The information metric the adaptive scheme disambiguates with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum InformationMetric {
    /// ENT (argmin of the mean projected entropy).
    Entropy,
    /// KL (argmax of the mean information gain).
    Kl,
    /// HEU (argmax of the heuristic).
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

/// Parameters of mode selection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
#[serde(deny_unknown_fields)]
pub struct SelectionParams<R: Real> {
    /// `v_lim`: the magnitude of each vertex component of `U^m` used in
    /// projection (m/s or rad/s).
    pub v_lim: R,
    /// `t_b - t_a` in control periods (10 at dt = 0.1 s is the paper's 1 s).
    pub horizon_steps: u16,
    /// HEU's `t_c - t_a` in control periods (2 s in ref. \[8\]).
    pub heuristic_long_steps: u16,
    /// HEU's weight `w`.
    pub heuristic_weight: R,
    /// Relative tolerance under which two scores are equal.
    pub tie_tolerance: R,
    /// GRD: divide each dimension's pull by the trial's starting distance
    /// along it (the authors' code) instead of using it raw (the paper).
    pub greedy_normalised: bool,
    /// The commands ENT, KL (and ADA's metric when it is one of them)
    /// project with: the vertices of `U^m` (the paper) or sampled users.
    pub projection: ProjectionCommands<R>,
    /// ADA: the information metric it disambiguates with.
    pub adaptive_metric: InformationMetric,
    /// ADA: confident, and so greedy, once `max p >= adaptive_confidence /
    /// n_g` (times `n_g` like the alpha ramp's thresholds; 1.2 is the
    /// paper's `rho1`, where assistance can begin).
    pub adaptive_confidence: R,
    /// Stall-aware selection (SPEC §12, the schemes `<S>-S`): score only the
    /// modes that still have an unsettled dimension
    /// ([`SettleFilter`](crate::settle::SettleFilter), read from the user's
    /// commands). Off in the paper's schemes.
    #[serde(default)]
    pub stall_aware: bool,
}

impl<R: Real> SelectionParams<R> {
    /// The paper's values: `v_lim = 0.2`, 1 s and 2 s horizons at 0.1 s,
    /// `w = 0.5`, tolerance `1e-3`, raw greedy pull.
    pub fn paper() -> Self {
        Self {
            v_lim: R::lit(0.2),
            horizon_steps: 10,
            heuristic_long_steps: 20,
            heuristic_weight: R::lit(0.5),
            tie_tolerance: R::lit(1e-3),
            greedy_normalised: false,
            projection: ProjectionCommands::Vertices,
            adaptive_metric: InformationMetric::Kl,
            adaptive_confidence: R::lit(1.2),
            stall_aware: false,
        }
    }

    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), SelectionError> {
        for x in [
            self.v_lim,
            self.heuristic_weight,
            self.tie_tolerance,
            self.adaptive_confidence,
        ] {
            if !x.r_is_finite() {
                return Err(SelectionError::NonFinite);
            }
        }
        if self.v_lim <= R::zero() {
            return Err(SelectionError::BadSpeed);
        }
        if self.horizon_steps == 0
            || self.heuristic_long_steps < self.horizon_steps
            || self.heuristic_long_steps > 1000
        {
            return Err(SelectionError::BadHorizon);
        }
        let unit = |x: R| x >= R::zero() && x <= R::one();
        if !(unit(self.heuristic_weight) && unit(self.tie_tolerance)) {
            return Err(SelectionError::OutOfRange);
        }
        if self.adaptive_confidence < R::zero() {
            return Err(SelectionError::OutOfRange);
        }
        if let ProjectionCommands::SampledUser {
            kappa,
            samples_per_goal,
            horizon_steps,
        } = self.projection
        {
            if !kappa.r_is_finite() || kappa <= R::zero() {
                return Err(SelectionError::BadSampling);
            }
            if !(1..=16).contains(&samples_per_goal) || !(1..=1000).contains(&horizon_steps) {
                return Err(SelectionError::BadSampling);
            }
        }
        Ok(())
    }
}

/// Everything forward projection starts from at `t_a`.
#[derive(Debug)]
pub struct Projection<'a, R: Real, K: Kinematics<R>> {
    /// The kinematics model (`SimulateKinematics`).
    pub kinematics: &'a K,
    /// The goal set.
    pub goals: &'a GoalSet<R>,
    /// The inference scheme (`UpdateIntent`).
    pub inference: &'a Inference<R>,
    /// The control period `Delta t`.
    pub dt: R,
    /// `p(t_a)`.
    pub p: &'a GoalDistribution<R>,
    /// `x_r(t_a)`.
    pub state: &'a K::State,
    /// Per-dimension weights of the evidence
    /// ([`dimension_weights`](crate::pose::dimension_weights())); `None` for
    /// the paper's unweighted mixing (and no work).
    pub weights: Option<&'a Command<R>>,
}

impl<R: Real, K: Kinematics<R>> Projection<'_, R, K> {
    /// Algorithm 1, lines 4-9: hold `u_h` for `steps` periods, updating the
    /// intent and then the kinematics each period; returns `p(t_b; u_h)`.
    pub fn project(&self, u_h: &Command<R>, steps: u16) -> GoalDistribution<R> {
        self.project_two(u_h, steps, steps).0
    }

    /// As [`project`](Self::project), returning the distributions after
    /// `short` and after `long` periods from one pass (`short <= long`).
    pub fn project_two(
        &self,
        u_h: &Command<R>,
        short: u16,
        long: u16,
    ) -> (GoalDistribution<R>, GoalDistribution<R>) {
        let mut p = *self.p;
        let mut x = *self.state;
        let mut p_short = p;
        let mut rollout = Rollout::default();
        rollout.hold(u_h, self.dt, self.weights, self.kinematics.space().n_dims());
        for s in 1..=long {
            let ok = rollout.step(
                self.kinematics,
                self.goals,
                self.inference,
                self.dt,
                self.weights,
                &mut p,
                &mut x,
            );
            if !ok {
                break;
            }
            if s == short {
                p_short = p;
            }
        }
        if short > long {
            p_short = p;
        }
        (p_short, p)
    }
}

/// What one rollout of forward projection works with: the command it holds
/// (constant over the horizon, so what the evidence sees of it and its norm
/// are computed once) and the SE(3) log maps kept while the orientation does
/// not change.
#[derive(Debug, Clone, Copy)]
struct Rollout<R: Real> {
    /// `u_h`, as the kinematics integrates it.
    u: HeldCommand<R>,
    /// `u_h` as the evidence sees it (weighted when weights are given).
    seen: Command<R>,
    /// `||seen||` over the space's dimensions.
    seen_norm: R,
    cache: DeltaCache<R>,
}

impl<R: Real> Default for Rollout<R> {
    fn default() -> Self {
        Self {
            u: HeldCommand::new(&Command::zeros(), R::zero()),
            seen: Command::zeros(),
            seen_norm: R::zero(),
            cache: DeltaCache::default(),
        }
    }
}

impl<R: Real> Rollout<R> {
    /// Starts holding `u` (Algorithm 1, line 5).
    fn hold(&mut self, u: &Command<R>, dt: R, weights: Option<&Command<R>>, n_dims: usize) {
        self.u = HeldCommand::new(u, dt);
        self.seen = match weights {
            Some(w) => weigh(u, w),
            None => *u,
        };
        self.seen_norm = norm_n(&self.seen, n_dims);
    }

    /// One period of forward projection (Algorithm 1, lines 6-8): update
    /// the intent at the current state from the held command and the
    /// (weighted) differences, then the kinematics. False (and nothing
    /// changed) when the goals and the kinematics disagree on the space.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn step<K: Kinematics<R>>(
        &mut self,
        kinematics: &K,
        goals: &GoalSet<R>,
        inference: &Inference<R>,
        dt: R,
        weights: Option<&Command<R>>,
        p: &mut GoalDistribution<R>,
        x: &mut K::State,
    ) -> bool {
        // Only the first `n_k` components of each difference are written;
        // the rest stay zero.
        let mut deltas = [Command::<R>::zeros(); MAX_GOALS];
        let pose = kinematics.pose(x);
        let Ok(n) = goals.deltas_from_cached(&pose, &mut self.cache, &mut deltas) else {
            return false;
        };
        let n_dims = kinematics.space().n_dims();
        let deltas = deltas.get_mut(..n).unwrap_or(&mut []);
        if let Some(w) = weights {
            for d in deltas.iter_mut() {
                *d = weigh(d, w);
            }
        }
        if deltas.len() == p.len() {
            let ev = Evidence::gather_normed(&self.seen, self.seen_norm, deltas, n_dims);
            *p = inference.update_with(p, &ev, dt);
        }
        *x = kinematics.step_held(x, &self.u);
        true
    }
}

/// The outcome of one mode selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeChoice<R: Real> {
    /// Index of the chosen mode in the mode set.
    pub mode: usize,
    /// `D_m` for each mode, in mode-set order (the first `n_m` entries).
    pub scores: [R; MAX_MODES],
}

/// Scores every mode and chooses one (SPEC §4).
///
/// `greedy_scale[g][k]` divides GRD's pull along `k` toward goal `g` (pass
/// ones for the raw pull); `current` is the mode in use.
///
/// ```
/// use intent_core::*;
/// use nalgebra::Vector2;
/// // Two goals that differ only along y: moving along y disambiguates them.
/// let goals = GoalSet::new(&[Pose::R2(Vector2::new(0.5, 0.3)), Pose::R2(Vector2::new(0.5, -0.3))]).unwrap();
/// let state = Pose::R2(Vector2::new(0.0, 0.0));
/// let p = GoalDistribution::uniform(2).unwrap();
/// let inference = Inference::paper_dnf();
/// let proj = Projection { kinematics: &PointRobot { space: Space::R2 }, goals: &goals,
///     inference: &inference, dt: 0.1, p: &p, state: &state, weights: None };
/// let modes = ModeSet::singles(2).unwrap();
/// let kl = select_mode(&proj, SelectionScheme::Kl, &SelectionParams::paper(), &modes, 0, &[[1.0; 6]; 8]);
/// assert_eq!(kl.mode, 1);
/// ```
pub fn select_mode<R: Real, K: Kinematics<R>>(
    proj: &Projection<'_, R, K>,
    scheme: SelectionScheme,
    params: &SelectionParams<R>,
    modes: &ModeSet,
    current: usize,
    greedy_scale: &[[R; MAX_DIMS]; MAX_GOALS],
) -> ModeChoice<R> {
    select_mode_seeded(proj, scheme, params, modes, current, greedy_scale, 0)
}

/// [`select_mode`] with the seed of the sampled-user projection's generator
/// (unused with the vertex projection).
pub fn select_mode_seeded<R: Real, K: Kinematics<R>>(
    proj: &Projection<'_, R, K>,
    scheme: SelectionScheme,
    params: &SelectionParams<R>,
    modes: &ModeSet,
    current: usize,
    greedy_scale: &[[R; MAX_DIMS]; MAX_GOALS],
    seed: u64,
) -> ModeChoice<R> {
    let mut job = SelectionJob::new(scheme, *proj.p, *proj.state, current, seed);
    let ctx = SelectionContext {
        kinematics: proj.kinematics,
        goals: proj.goals,
        inference: proj.inference,
        dt: proj.dt,
        params,
        modes,
        greedy_scale,
        weights: proj.weights,
    };
    loop {
        if let Some(choice) = job.run(&ctx, u32::MAX) {
            return choice;
        }
    }
}

/// What a [`SelectionJob`] needs besides its own state: the fixed parts of
/// the controller.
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

/// A mode selection that can be run in slices: each call to
/// [`run`](Self::run) does at most `budget` projection steps (one inference
/// update and one kinematics step each) and returns the choice once all are
/// done. The arithmetic and its order are those of [`select_mode`] (which is
/// this job run in one slice), so slicing never changes the result.
///
/// ```
/// use intent_core::*;
/// use intent_core::selection::{SelectionContext, SelectionJob};
/// use nalgebra::Vector2;
/// let goals = GoalSet::new(&[Pose::R2(Vector2::new(0.5, 0.3)), Pose::R2(Vector2::new(0.5, -0.3))]).unwrap();
/// let state = Pose::R2(Vector2::new(0.0, 0.0));
/// let p = GoalDistribution::uniform(2).unwrap();
/// let (inference, params, modes) = (Inference::paper_dnf(), SelectionParams::paper(), ModeSet::singles(2).unwrap());
/// let ctx = SelectionContext { kinematics: &PointRobot { space: Space::R2 }, goals: &goals,
///     inference: &inference, dt: 0.1, params: &params, modes: &modes, greedy_scale: &[[1.0; 6]; 8],
///     weights: None };
/// let mut job = SelectionJob::new(SelectionScheme::Kl, p, state, 0, 0);
/// let mut slices = 1;
/// let choice = loop {
///     if let Some(c) = job.run(&ctx, 7) { break c; }
///     slices += 1;
/// };
/// assert_eq!(choice.mode, 1);
/// assert_eq!(slices, 6); // 4 vertices x 10 steps in slices of 7
/// ```
#[derive(Debug, Clone, Copy)]
pub struct SelectionJob<R: Real, S: Copy> {
    scheme: SelectionScheme,
    current: usize,
    p0: GoalDistribution<R>,
    x0: S,
    /// ENT/KL: mode index; HEU: `2 k + (0 for +, 1 for -)`.
    outer: usize,
    /// ENT/KL: vertex index.
    inner: usize,
    /// Steps done in the current rollout.
    step: u16,
    p: GoalDistribution<R>,
    x: S,
    p_short: GoalDistribution<R>,
    total: R,
    scores: [R; MAX_MODES],
    per_dim: [R; MAX_DIMS],
    rollout: Rollout<R>,
    /// The sampled-user projection's generator.
    rng: SplitMix64,
    /// Bit `i`: mode `i` is scored; the others are not projected and score
    /// NaN, which never wins (SPEC §12's candidates).
    candidates: u16,
}

impl<R: Real, S: Copy> SelectionJob<R, S> {
    /// A selection from `p(t_a) = p0` and `x_r(t_a) = x0`, with `current` the
    /// mode in use; `seed` seeds the sampled-user projection's generator.
    pub fn new(
        scheme: SelectionScheme,
        p0: GoalDistribution<R>,
        x0: S,
        current: usize,
        seed: u64,
    ) -> Self {
        Self {
            scheme,
            current,
            p0,
            x0,
            outer: 0,
            inner: 0,
            step: 0,
            p: p0,
            x: x0,
            p_short: p0,
            total: R::zero(),
            scores: [R::zero(); MAX_MODES],
            per_dim: [R::zero(); MAX_DIMS],
            rollout: Rollout::default(),
            rng: SplitMix64::new(seed),
            candidates: u16::MAX,
        }
    }

    /// The same job scoring only the modes of `candidates` (bit `i` for
    /// mode `i`, as [`SettleFilter::candidates`](crate::settle::SettleFilter::candidates)
    /// gives them); the others are not projected. With every bit set it is
    /// the job [`new`](Self::new) made, bit for bit.
    pub fn among(mut self, candidates: u16) -> Self {
        self.candidates = candidates;
        self
    }

    fn is_candidate(&self, mode: usize) -> bool {
        mode < 16 && self.candidates & (1 << mode) != 0
    }

    /// Marks the scores of modes that are not candidates as NaN.
    fn mask_scores(&mut self, n_modes: usize) {
        if self.candidates == u16::MAX {
            return;
        }
        for i in 0..n_modes {
            if !self.is_candidate(i)
                && let Some(s) = self.scores.get_mut(i)
            {
                *s = R::lit(f64::NAN);
            }
        }
    }

    /// Projection steps a whole selection takes (0 for GRD) with `n_goals`
    /// goals.
    pub fn total_steps(
        scheme: SelectionScheme,
        params: &SelectionParams<R>,
        modes: &ModeSet,
        n_goals: usize,
    ) -> u32 {
        match scheme {
            SelectionScheme::Greedy => 0,
            // At most the metric's projections (none once confident).
            SelectionScheme::Adaptive => {
                Self::total_steps(params.adaptive_metric.scheme(), params, modes, n_goals)
            }
            SelectionScheme::Heuristic => {
                2 * modes.n_dims() as u32 * u32::from(params.heuristic_long_steps)
            }
            _ => {
                let rollouts: u32 = modes
                    .modes()
                    .iter()
                    .map(|&m| rollouts(&params.projection, m, n_goals) as u32)
                    .sum();
                rollouts * u32::from(projection_steps(params))
            }
        }
    }

    /// Runs at most `budget` projection steps; `Some` with the choice once
    /// the selection is complete.
    pub fn run<K: Kinematics<R, State = S>>(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        mut budget: u32,
    ) -> Option<ModeChoice<R>> {
        let params = ctx.params;
        let n_modes = ctx.modes.len();
        let scheme = self.effective_scheme(params, ctx.goals.len());
        loop {
            let maximise = match scheme {
                SelectionScheme::Greedy | SelectionScheme::Adaptive => {
                    self.greedy(ctx);
                    Some(true)
                }
                SelectionScheme::Entropy | SelectionScheme::EntropyArgmax | SelectionScheme::Kl => {
                    let n_goals = ctx.goals.len();
                    match ctx.modes.get(self.outer) {
                        None => Some(scheme != SelectionScheme::Entropy),
                        Some(_) if !self.is_candidate(self.outer) => {
                            // Not projected; its NaN score is set below.
                            self.outer += 1;
                            self.inner = 0;
                            continue;
                        }
                        Some(m) if self.inner >= rollouts(&params.projection, m, n_goals) => {
                            if let Some(score) = self.scores.get_mut(self.outer) {
                                let n = rollouts(&params.projection, m, n_goals).max(1);
                                *score = self.total / R::lit(n as f64);
                            }
                            self.total = R::zero();
                            self.outer += 1;
                            self.inner = 0;
                            continue;
                        }
                        Some(m) => {
                            if budget == 0 {
                                return None;
                            }
                            if self.step == 0 {
                                let u = self.rollout_command(ctx, m);
                                self.rollout
                                    .hold(&u, ctx.dt, ctx.weights, ctx.modes.n_dims());
                            }
                            let h = projection_steps(params);
                            if self.advance(ctx, h, h, &mut budget) {
                                self.total += if scheme == SelectionScheme::Kl {
                                    self.p.kl_bits(&self.p0)
                                } else {
                                    self.p.entropy_bits()
                                };
                                self.inner += 1;
                            }
                            None
                        }
                    }
                }
                SelectionScheme::Heuristic => {
                    if self.outer >= 2 * ctx.modes.n_dims() {
                        for (score, &m) in self.scores.iter_mut().zip(ctx.modes.modes()) {
                            let mut s = R::zero();
                            for k in m.dims() {
                                s += self.per_dim.get(k).copied().unwrap_or(R::zero());
                            }
                            *score = s;
                        }
                        Some(true)
                    } else {
                        let k = self.outer / 2;
                        if budget == 0 {
                            return None;
                        }
                        if self.step == 0 {
                            let sign = if self.outer.is_multiple_of(2) {
                                R::one()
                            } else {
                                -R::one()
                            };
                            let mut u = Command::<R>::zeros();
                            u[k] = sign * params.v_lim;
                            self.rollout
                                .hold(&u, ctx.dt, ctx.weights, ctx.modes.n_dims());
                        }
                        let (short, long) = (params.horizon_steps, params.heuristic_long_steps);
                        if self.advance(ctx, short, long, &mut budget) {
                            if let Some(d) = self.per_dim.get_mut(k) {
                                *d += heuristic_metric(
                                    &self.p_short,
                                    &self.p,
                                    params.heuristic_weight,
                                );
                            }
                            self.outer += 1;
                        }
                        None
                    }
                }
            };
            if let Some(maximise) = maximise {
                self.mask_scores(n_modes);
                let scores = self.scores.get(..n_modes).unwrap_or(&[]);
                if self.scheme == SelectionScheme::Adaptive
                    && scheme != SelectionScheme::Greedy
                    && all_tie(scores, params.tie_tolerance)
                {
                    // No mode is more informative than another: make progress.
                    self.greedy(ctx);
                    self.mask_scores(n_modes);
                    let scores = self.scores.get(..n_modes).unwrap_or(&[]);
                    let mode = choose(scores, self.current, true, params.tie_tolerance);
                    return Some(ModeChoice {
                        mode,
                        scores: self.scores,
                    });
                }
                let mode = choose(scores, self.current, maximise, params.tie_tolerance);
                return Some(ModeChoice {
                    mode,
                    scores: self.scores,
                });
            }
        }
    }

    /// GRD's scores from the job's snapshot, into `scores`.
    fn greedy<K: Kinematics<R, State = S>>(&mut self, ctx: &SelectionContext<'_, R, K>) {
        let proj = Projection {
            kinematics: ctx.kinematics,
            goals: ctx.goals,
            inference: ctx.inference,
            dt: ctx.dt,
            p: &self.p0,
            state: &self.x0,
            weights: ctx.weights,
        };
        greedy_scores(&proj, ctx.modes, ctx.greedy_scale, &mut self.scores);
    }

    /// The command of the current ENT/KL rollout: the `inner`-th vertex, or
    /// for the sampled-user projection a command drawn (at the rollout's
    /// first step) toward goal `inner / samples_per_goal`.
    fn rollout_command<K: Kinematics<R, State = S>>(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        m: crate::ControlMode,
    ) -> Command<R> {
        let params = ctx.params;
        match params.projection {
            ProjectionCommands::Vertices => m
                .vertex(self.inner, params.v_lim)
                .unwrap_or(Command::zeros()),
            ProjectionCommands::SampledUser {
                kappa,
                samples_per_goal,
                ..
            } => {
                let g = self.inner / usize::from(samples_per_goal.max(1));
                let pose = ctx.kinematics.pose(&self.x0);
                let to_goal = ctx
                    .goals
                    .poses()
                    .get(g)
                    .and_then(|goal| pose.delta_to(goal).ok())
                    .unwrap_or(Command::zeros());
                sample_command(&mut self.rng, &to_goal, m, kappa, params.v_lim)
            }
        }
    }

    /// The scheme whose scores this job computes: ADA's metric while `p0` is
    /// uncertain, GRD once it is confident (or once every score tied).
    fn effective_scheme(&self, params: &SelectionParams<R>, n_goals: usize) -> SelectionScheme {
        match self.scheme {
            SelectionScheme::Adaptive => {
                let (_, p_star) = self.p0.argmax();
                let n = R::lit(n_goals.max(1) as f64);
                if p_star * n >= params.adaptive_confidence {
                    SelectionScheme::Greedy
                } else {
                    params.adaptive_metric.scheme()
                }
            }
            s => s,
        }
    }

    /// Projection steps of the current rollout (Algorithm 1, lines 6-8),
    /// one from `budget` each, starting it from `(p0, x0)` when fresh. True
    /// when the rollout has reached `long` steps (or cannot go on); false
    /// when the budget ran out first. `p_short` holds the distribution after
    /// `short` steps.
    fn advance<K: Kinematics<R, State = S>>(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        short: u16,
        long: u16,
        budget: &mut u32,
    ) -> bool {
        if self.step == 0 {
            self.p = self.p0;
            self.x = self.x0;
            self.p_short = self.p0;
        }
        while *budget > 0 {
            *budget -= 1;
            let ok = self.rollout.step(
                ctx.kinematics,
                ctx.goals,
                ctx.inference,
                ctx.dt,
                ctx.weights,
                &mut self.p,
                &mut self.x,
            );
            if !ok {
                self.step = 0;
                return true;
            }
            self.step += 1;
            if self.step == short {
                self.p_short = self.p;
            }
            if self.step >= long {
                self.step = 0;
                return true;
            }
        }
        false
    }
}

/// Rollouts of one mode under ENT/KL: its vertices, or samples for each goal.
fn rollouts<R: Real>(
    projection: &ProjectionCommands<R>,
    m: crate::ControlMode,
    n_goals: usize,
) -> usize {
    match *projection {
        ProjectionCommands::Vertices => m.vertex_count(),
        ProjectionCommands::SampledUser {
            samples_per_goal, ..
        } => n_goals * usize::from(samples_per_goal),
    }
}

/// Periods each ENT/KL rollout holds its command.
fn projection_steps<R: Real>(params: &SelectionParams<R>) -> u16 {
    match params.projection {
        ProjectionCommands::Vertices => params.horizon_steps,
        ProjectionCommands::SampledUser { horizon_steps, .. } => horizon_steps,
    }
}

fn greedy_scores<R: Real, K: Kinematics<R>>(
    proj: &Projection<'_, R, K>,
    modes: &ModeSet,
    greedy_scale: &[[R; MAX_DIMS]; MAX_GOALS],
    scores: &mut [R; MAX_MODES],
) {
    let (g_star, _) = proj.p.argmax();
    let pose = proj.kinematics.pose(proj.state);
    let Some(goal) = proj.goals.poses().get(g_star) else {
        return;
    };
    let Ok(delta) = pose.delta_to(goal) else {
        return;
    };
    let scale = greedy_scale
        .get(g_star)
        .copied()
        .unwrap_or([R::one(); MAX_DIMS]);
    for (score, &m) in scores.iter_mut().zip(modes.modes()) {
        let mut s = R::zero();
        for k in m.dims() {
            let div = scale.get(k).copied().unwrap_or(R::one());
            let pull = match proj.weights {
                Some(w) => delta[k].r_abs() * w[k],
                None => delta[k].r_abs(),
            };
            s += pull / div;
        }
        *score = s;
    }
}

/// The heuristic of ref. \[8\] for one projected pair (`p1` at `t_b`, `p2` at
/// `t_c`): `D = w Gamma Omega Lambda + (1 - w) Upsilon`.
pub fn heuristic_metric<R: Real>(p1: &GoalDistribution<R>, p2: &GoalDistribution<R>, w: R) -> R {
    let a = p1.probabilities();
    let b = p2.probabilities();
    let (top1, top2) = p1.top_two();
    let gamma = top1;
    let omega = top1 - top2;
    let mut lambda = R::zero();
    let mut upsilon = R::zero();
    for i in 0..a.len() {
        for j in (i + 1)..a.len() {
            let (ai, aj) = (a.get(i).copied(), a.get(j).copied());
            let (bi, bj) = (b.get(i).copied(), b.get(j).copied());
            if let (Some(ai), Some(aj), Some(bi), Some(bj)) = (ai, aj, bi, bj) {
                lambda += (ai - aj).r_abs();
                upsilon += ((bi - ai) - (bj - aj)).r_abs();
            }
        }
    }
    w * gamma * omega * lambda + (R::one() - w) * upsilon
}

/// Whether every (non-NaN) score ties with the best, so that no mode is
/// better than another; true for no scores.
pub fn all_tie<R: Real>(scores: &[R], tol: R) -> bool {
    let mut it = scores.iter().copied().filter(|s| !s.r_is_nan());
    let Some(first) = it.next() else {
        return true;
    };
    let (lo, hi) = it.fold((first, first), |(lo, hi), s| (lo.r_min(s), hi.r_max(s)));
    ties(lo, hi, tol)
}

/// Whether `a` and `b` are equal within relative tolerance `tol`.
#[inline]
pub fn ties<R: Real>(a: R, b: R, tol: R) -> bool {
    (a - b).r_abs() <= tol * a.r_abs().r_max(b.r_abs())
}

/// The tie rule (module docs). NaN scores never win; with no usable score
/// the current mode is kept.
pub fn choose<R: Real>(scores: &[R], current: usize, maximise: bool, tol: R) -> usize {
    let better = |a: R, b: R| if maximise { a > b } else { a < b };
    let mut best: Option<R> = None;
    for &s in scores {
        if s.r_is_nan() {
            continue;
        }
        best = Some(match best {
            Some(b) if !better(s, b) => b,
            _ => s,
        });
    }
    let Some(best) = best else {
        return current;
    };
    if let Some(&c) = scores.get(current)
        && ties(c, best, tol)
    {
        return current;
    }
    scores
        .iter()
        .position(|&s| ties(s, best, tol))
        .unwrap_or(current)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ControlMode, PointRobot, Pose, Space};
    use nalgebra::Vector2;

    // Goals at (0.5, +-0.3) from a robot at the origin: both lie ahead along
    // x, so motion along x says nothing about which one is meant, while motion
    // along y separates them at once. Every information-theoretic scheme must
    // pick mode [2]; GRD toward g* = goal 0 picks [1] (0.5 > 0.3).
    fn scene() -> (GoalSet<f64>, Pose<f64>) {
        let goals = GoalSet::new(&[
            Pose::R2(Vector2::new(0.5, 0.3)),
            Pose::R2(Vector2::new(0.5, -0.3)),
        ])
        .unwrap();
        (goals, Pose::R2(Vector2::new(0.0, 0.0)))
    }

    fn pick(scheme: SelectionScheme, inference: Inference<f64>) -> ModeChoice<f64> {
        pick_with(scheme, inference, &[0.5, 0.5])
    }

    /// The scene from distribution `p`.
    fn pick_with(scheme: SelectionScheme, inference: Inference<f64>, p: &[f64]) -> ModeChoice<f64> {
        let (goals, state) = scene();
        let p = GoalDistribution::from_probabilities(p).unwrap();
        let proj = Projection {
            kinematics: &PointRobot { space: Space::R2 },
            goals: &goals,
            inference: &inference,
            dt: 0.1,
            p: &p,
            state: &state,
            weights: None,
        };
        select_mode(
            &proj,
            scheme,
            &SelectionParams::paper(),
            &ModeSet::singles(2).unwrap(),
            0,
            &[[1.0; MAX_DIMS]; MAX_GOALS],
        )
    }

    #[test]
    fn information_schemes_pick_the_separating_axis() {
        for inf in [
            Inference::paper_dnf(),
            Inference::paper_bayes(),
            Inference::Directedness,
        ] {
            for scheme in [
                SelectionScheme::Entropy,
                SelectionScheme::Kl,
                SelectionScheme::Heuristic,
            ] {
                let c = pick(scheme, inf);
                assert_eq!(
                    c.mode,
                    1,
                    "{scheme} with {inf:?}: scores {:?}",
                    &c.scores[..2]
                );
            }
            // The authors' argmax ENT prefers the uninformative axis.
            assert_eq!(pick(SelectionScheme::EntropyArgmax, inf).mode, 0);
        }
    }

    #[test]
    fn x_axis_projection_keeps_uniform_entropy() {
        // Moving along x keeps both goals symmetric: entropy stays at 1 bit
        // and KL at 0 exactly (the update is symmetric in the two goals).
        let c = pick(SelectionScheme::Entropy, Inference::paper_dnf());
        assert!((c.scores[0] - 1.0).abs() < 1e-12);
        let c = pick(SelectionScheme::Kl, Inference::paper_dnf());
        assert!(c.scores[0].abs() < 1e-12);
        assert!(c.scores[1] > 0.0);
    }

    #[test]
    fn greedy_follows_the_largest_pull() {
        let c = pick(SelectionScheme::Greedy, Inference::paper_dnf());
        assert_eq!(c.mode, 0);
        assert!((c.scores[0] - 0.5).abs() < 1e-15 && (c.scores[1] - 0.3).abs() < 1e-15);
    }

    /// R3, one goal at (0.1, -0.4, 0.2), modes {[1,2],[3]}, current [3].
    fn three_mode_scene(scheme: SelectionScheme) -> ModeChoice<f64> {
        let goals = GoalSet::new(&[Pose::R3(nalgebra::Vector3::new(0.1, -0.4, 0.2))]).unwrap();
        let state = Pose::R3(nalgebra::Vector3::zeros());
        let p = GoalDistribution::uniform(1).unwrap();
        let inf = Inference::paper_dnf();
        let proj = Projection {
            kinematics: &PointRobot { space: Space::R3 },
            goals: &goals,
            inference: &inf,
            dt: 0.1,
            p: &p,
            state: &state,
            weights: None,
        };
        let modes = ModeSet::new(
            3,
            &[
                ControlMode::from_dims(&[0, 1]).unwrap(),
                ControlMode::single(2).unwrap(),
            ],
        )
        .unwrap();
        select_mode(
            &proj,
            scheme,
            &SelectionParams::paper(),
            &modes,
            1,
            &[[1.0; MAX_DIMS]; MAX_GOALS],
        )
    }

    #[test]
    fn greedy_on_a_three_mode_scene() {
        // Modes {[1,2],[3]} pull 0.5 vs 0.2.
        let c = three_mode_scene(SelectionScheme::Greedy);
        assert_eq!(c.mode, 0);
        assert!((c.scores[0] - 0.5_f64).abs() < 1e-15);
    }

    fn pick_from(scheme: SelectionScheme, p: &[f64]) -> ModeChoice<f64> {
        pick_with(scheme, Inference::paper_dnf(), p)
    }

    #[test]
    fn adaptive_disambiguates_while_uncertain() {
        // Uniform p: max p n_g = 1 < 1.2, so ADA scores by KL and takes its
        // mode, the separating y axis, where GRD takes x (0.5 > 0.3).
        let ada = pick_from(SelectionScheme::Adaptive, &[0.5, 0.5]);
        let kl = pick_from(SelectionScheme::Kl, &[0.5, 0.5]);
        assert_eq!((ada.mode, kl.mode), (1, 1));
        assert_eq!(ada.scores[..2], kl.scores[..2]);
        assert_eq!(pick_from(SelectionScheme::Greedy, &[0.5, 0.5]).mode, 0);
    }

    #[test]
    fn adaptive_makes_progress_once_confident() {
        // max p n_g = 0.9 x 2 = 1.8 >= 1.2, and exactly 0.6 x 2 = 1.2 (the
        // threshold is inclusive): ADA takes GRD's mode toward g* = goal 0,
        // x (pull 0.5 against 0.3), with GRD's scores.
        for p in [[0.9, 0.1], [0.6, 0.4]] {
            let ada = pick_from(SelectionScheme::Adaptive, &p);
            assert_eq!(ada.mode, 0, "{p:?}");
            assert!((ada.scores[0] - 0.5).abs() < 1e-15 && (ada.scores[1] - 0.3).abs() < 1e-15);
        }
        // Just below: 0.59 x 2 = 1.18 < 1.2, still disambiguating.
        assert_eq!(pick_from(SelectionScheme::Adaptive, &[0.59, 0.41]).mode, 1);
    }

    #[test]
    fn adaptive_takes_greedys_mode_when_every_mode_ties() {
        // One goal: p = (1) is "uncertain" for ADA (1 x 1 < 1.2), but every
        // KL score is 0, so no mode is more informative. KL's tie rule keeps
        // the current mode [3]; ADA takes GRD's [1,2] (pull 0.5 against 0.2).
        let kl = three_mode_scene(SelectionScheme::Kl);
        assert_eq!(kl.mode, 1);
        assert_eq!(kl.scores[..2], [0.0, 0.0]);
        let ada = three_mode_scene(SelectionScheme::Adaptive);
        assert_eq!(ada.mode, 0);
        assert!((ada.scores[0] - 0.5_f64).abs() < 1e-15 && (ada.scores[1] - 0.2).abs() < 1e-15);
    }

    fn sampled() -> SelectionParams<f64> {
        SelectionParams {
            projection: ProjectionCommands::SampledUser {
                kappa: 20.0,
                samples_per_goal: 5,
                horizon_steps: 40,
            },
            ..SelectionParams::paper()
        }
    }

    #[test]
    fn sampled_users_find_the_separating_axis() {
        // Toward either goal, a user in mode [1] moves +x (both goals lie at
        // x = 0.5), so its projections do not separate them; in mode [2] the
        // users toward goal 0 move +y and toward goal 1 -y. KL picks [2],
        // whatever the seed; ENT (argmin) too.
        let (goals, state) = scene();
        let p = GoalDistribution::uniform(2).unwrap();
        let inference = Inference::paper_dnf();
        let proj = Projection {
            kinematics: &PointRobot { space: Space::R2 },
            goals: &goals,
            inference: &inference,
            dt: 0.1,
            p: &p,
            state: &state,
            weights: None,
        };
        for seed in 0..5 {
            for scheme in [SelectionScheme::Kl, SelectionScheme::Entropy] {
                let c = select_mode_seeded(
                    &proj,
                    scheme,
                    &sampled(),
                    &ModeSet::singles(2).unwrap(),
                    0,
                    &[[1.0; MAX_DIMS]; MAX_GOALS],
                    seed,
                );
                assert_eq!(c.mode, 1, "{scheme} seed {seed}: {:?}", &c.scores[..2]);
            }
        }
        // 2 modes x 2 goals x 5 samples x 40 steps.
        let steps = SelectionJob::<f64, Pose<f64>>::total_steps(
            SelectionScheme::Kl,
            &sampled(),
            &ModeSet::singles(2).unwrap(),
            2,
        );
        assert_eq!(steps, 800);
    }

    #[test]
    fn every_scheme_chooses_the_same_in_slices() {
        // A job run 7 projection steps at a time does the arithmetic of the
        // one-shot selection, so its choice and scores are identical, for
        // every scheme and for ADA on both sides of its threshold, with
        // either projection.
        let (goals, state) = scene();
        let inference = Inference::paper_dnf();
        for params in [SelectionParams::paper(), sampled()] {
            let modes = ModeSet::singles(2).unwrap();
            let scale = [[1.0; MAX_DIMS]; MAX_GOALS];
            for probs in [[0.5, 0.5], [0.7, 0.3]] {
                let p = GoalDistribution::from_probabilities(&probs).unwrap();
                let kinematics = PointRobot { space: Space::R2 };
                let proj = Projection {
                    kinematics: &kinematics,
                    goals: &goals,
                    inference: &inference,
                    dt: 0.1,
                    p: &p,
                    state: &state,
                    weights: None,
                };
                let ctx = SelectionContext {
                    kinematics: &kinematics,
                    goals: &goals,
                    inference: &inference,
                    dt: 0.1,
                    params: &params,
                    modes: &modes,
                    greedy_scale: &scale,
                    weights: None,
                };
                for scheme in SelectionScheme::ALL {
                    let one = select_mode_seeded(&proj, scheme, &params, &modes, 0, &scale, 9);
                    let mut job = SelectionJob::new(scheme, p, state, 0, 9);
                    let mut slices = 0;
                    let sliced = loop {
                        slices += 1;
                        if let Some(c) = job.run(&ctx, 7) {
                            break c;
                        }
                    };
                    assert_eq!(one, sliced, "{scheme} {probs:?}");
                    let steps =
                        SelectionJob::<f64, Pose<f64>>::total_steps(scheme, &params, &modes, 2);
                    assert!(slices <= steps / 7 + 1, "{scheme}: {slices} slices");
                }
            }
        }
    }

    #[test]
    fn rotation_weights_make_greedy_and_evidence_unit_consistent() {
        // SE(2), one goal 0.3 m ahead along x and 1 rad away in heading. Raw,
        // GRD's pull is 1.0 "m" along the heading against 0.3 along x; with
        // a characteristic length of 0.1 m/rad the heading pulls 0.1 m.
        let goals = GoalSet::new(&[Pose::Se2 {
            position: Vector2::new(0.3, 0.0),
            heading: 1.0,
        }])
        .unwrap();
        let state = Pose::Se2 {
            position: Vector2::new(0.0, 0.0),
            heading: 0.0,
        };
        let p = GoalDistribution::uniform(1).unwrap();
        let inf = Inference::paper_dnf();
        let modes = ModeSet::singles(3).unwrap();
        let pick = |l: f64| {
            let w = crate::pose::dimension_weights(Space::Se2, l);
            let proj = Projection {
                kinematics: &PointRobot { space: Space::Se2 },
                goals: &goals,
                inference: &inf,
                dt: 0.1,
                p: &p,
                state: &state,
                weights: Some(&w),
            };
            select_mode(
                &proj,
                SelectionScheme::Greedy,
                &SelectionParams::paper(),
                &modes,
                1,
                &[[1.0; MAX_DIMS]; MAX_GOALS],
            )
        };
        let raw = pick(1.0);
        assert_eq!(raw.mode, 2);
        assert_eq!(raw.scores[..3], [0.3, 0.0, 1.0]);
        let weighted = pick(0.1);
        assert_eq!(weighted.mode, 0);
        assert!((weighted.scores[2] - 0.1).abs() < 1e-15);
        // The directedness of a pure x command toward that goal:
        // raw cos = 0.3 / sqrt(0.09 + 1) = 0.2873; weighted, the goal is
        // (0.3, 0, 0.1) and cos = 0.3 / sqrt(0.09 + 0.01) = 0.9487.
        let mut u = Command::zeros();
        u[0] = 0.2;
        let d = state.delta_to(&goals.poses()[0]).unwrap();
        let w = crate::pose::dimension_weights(Space::Se2, 0.1);
        let raw = Evidence::gather(&u, &[d], 3);
        let weighted = Evidence::gather(&weigh(&u, &w), &[weigh(&d, &w)], 3);
        assert!((raw.cos[0].unwrap() - 0.3 / 1.09f64.sqrt()).abs() < 1e-15);
        assert!((weighted.cos[0].unwrap() - 0.3 / 0.1f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn only_candidate_modes_are_scored() {
        // The R2 scene: every scheme prefers mode 1 (y separates the goals).
        // With mode 1 not a candidate, it scores NaN and mode 0 is chosen;
        // with every mode a candidate the choice and scores are unchanged.
        let (goals, state) = scene();
        let p = GoalDistribution::uniform(2).unwrap();
        let inference = Inference::paper_dnf();
        let modes = ModeSet::singles(2).unwrap();
        let ctx = SelectionContext {
            kinematics: &PointRobot { space: Space::R2 },
            goals: &goals,
            inference: &inference,
            dt: 0.1,
            params: &SelectionParams::paper(),
            modes: &modes,
            greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
            weights: None,
        };
        let run = |job: SelectionJob<f64, Pose<f64>>| {
            let mut job = job;
            loop {
                if let Some(c) = job.run(&ctx, u32::MAX) {
                    return c;
                }
            }
        };
        for scheme in [
            SelectionScheme::Kl,
            SelectionScheme::Entropy,
            SelectionScheme::Heuristic,
        ] {
            let all = run(SelectionJob::new(scheme, p, state, 0, 0));
            assert_eq!(all.mode, 1, "{scheme:?}");
            let same = run(SelectionJob::new(scheme, p, state, 0, 0).among(u16::MAX));
            assert_eq!(same.mode, all.mode);
            assert_eq!(same.scores[..2], all.scores[..2]);
            let only_x = run(SelectionJob::new(scheme, p, state, 1, 0).among(0b01));
            assert_eq!(only_x.mode, 0, "{scheme:?}");
            assert!(only_x.scores[1].is_nan());
            assert_eq!(only_x.scores[0].to_bits(), all.scores[0].to_bits());
        }
    }

    #[test]
    fn all_tie_hand_worked() {
        assert!(all_tie(&[1.0, 1.0005, 0.9995], 1e-3));
        assert!(!all_tie(&[1.0, 1.002], 1e-3));
        assert!(all_tie::<f64>(&[], 1e-3));
        assert!(all_tie(&[0.0, 0.0], 0.0));
        assert!(all_tie(&[2.0, f64::NAN], 0.0));
    }

    #[test]
    fn tie_rule() {
        // All equal: keep the current mode.
        assert_eq!(choose(&[1.0, 1.0, 1.0], 2, true, 1e-3), 2);
        // Within tolerance of the best: equal.
        assert_eq!(choose(&[1.0, 1.0005, 0.5], 0, true, 1e-3), 0);
        assert_eq!(choose(&[0.5, 1.0, 1.0005], 0, true, 1e-3), 1);
        // Minimising.
        assert_eq!(choose(&[0.5, 0.2, 0.9], 0, false, 1e-3), 1);
        // NaN never wins; all NaN keeps the current mode.
        assert_eq!(choose(&[f64::NAN, 0.1], 0, true, 1e-3), 1);
        assert_eq!(choose(&[f64::NAN, f64::NAN], 1, true, 1e-3), 1);
        // Both zero are equal.
        assert!(ties(0.0, 0.0, 1e-3));
    }

    #[test]
    fn heuristic_metric_hand_worked() {
        // p1 = (0.6, 0.4), p2 = (0.8, 0.2): Gamma 0.6, Omega 0.2, Lambda 0.2,
        // Upsilon |0.2 - (-0.2)| = 0.4; D = 0.5 * 0.024 + 0.5 * 0.4 = 0.212.
        let p1 = GoalDistribution::<f64>::from_weights(&[0.6, 0.4]).unwrap();
        let p2 = GoalDistribution::<f64>::from_weights(&[0.8, 0.2]).unwrap();
        assert!((heuristic_metric(&p1, &p2, 0.5) - 0.212).abs() < 1e-12);
    }

    #[test]
    fn validate_rejects_bad_horizon() {
        let mut s = SelectionParams::<f32>::paper();
        s.heuristic_long_steps = 5;
        assert_eq!(s.validate(), Err(SelectionError::BadHorizon));
        s = SelectionParams::paper();
        s.v_lim = -1.0;
        assert_eq!(s.validate(), Err(SelectionError::BadSpeed));
    }
}
