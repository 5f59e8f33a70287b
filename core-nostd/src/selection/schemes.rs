//! The built-in schemes as plans (SPEC §4, §11): GRD, ENT (and its argmax
//! variant), KL, HEU and ADA, and [`Catalog`], the one dispatch from a
//! [`SelectionScheme`] to its plan.
//!
//! Adding a scheme is one plan (a [`Plan`] implementation: its rollouts and
//! what each yields), its score function ([`Plan::score`]), and one row
//! here: a [`SelectionScheme`] variant and its arm in [`Catalog::new`].

use super::plan::mask;
use super::{
    Horizon, InformationMetric, Plan, Rollout, SelectionContext, SelectionParams, SelectionScheme,
    Snapshot, all_tie,
};
use crate::pose::Kinematics;
use crate::sampling::{ProjectionCommands, SplitMix64, sample_command};
use crate::{Command, GoalDistribution, MAX_DIMS, MAX_MODES, Real};

/// GRD (paper §V-A3): no rollouts; each mode scores the pull toward the
/// most probable goal `g*` along its dimensions, `sum_{k in m} |x_g*,k -
/// x_r,k| / scale_g*,k` (weighted when the context has weights).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Greedy;

/// ENT, ENT-MAX and KL: one group per candidate mode, one rollout per
/// command of [`ProjectionCommands`] (the vertices of `U^m`, or sampled
/// users toward every goal); each yields the projected entropy, or its KL
/// divergence from `p(t_a)`, and a mode scores the mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Information {
    /// KL divergence (else entropy).
    kl: bool,
    /// The highest score wins (KL, ENT-MAX; else ENT's argmin).
    maximise: bool,
}

/// HEU (ref. \[8\]): one group per dimension `k`, two rollouts holding `+v`
/// and `-v` along it for the long horizon; each yields
/// [`heuristic_metric`] of the short and long distributions, and a mode
/// scores the sum over its dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Heuristic;

/// ADA while uncertain (SPEC §11): its information metric's plan and
/// score, unless every candidate mode ties, then GRD's scores. (Once
/// confident ADA is GRD's plan itself.)
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Adaptive {
    /// The metric's plan.
    metric: Metric,
}

/// The plans of ADA's information metrics ([`InformationMetric`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// ENT or KL.
    Information(Information),
    /// HEU.
    Heuristic(Heuristic),
}

/// The plan of a [`SelectionScheme`], from the parameters and `p(t_a)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Catalog {
    /// GRD, and ADA once confident.
    Greedy(Greedy),
    /// ENT, ENT-MAX, KL.
    Information(Information),
    /// HEU.
    Heuristic(Heuristic),
    /// ADA while uncertain.
    Adaptive(Adaptive),
}

impl Catalog {
    /// The plan `scheme` runs from `p0` with `n_goals` goals.
    pub fn new<R: Real>(
        scheme: SelectionScheme,
        params: &SelectionParams<R>,
        p0: &GoalDistribution<R>,
        n_goals: usize,
    ) -> Self {
        let information = |kl, maximise| Self::Information(Information { kl, maximise });
        match scheme {
            SelectionScheme::Greedy => Self::Greedy(Greedy),
            SelectionScheme::Entropy => information(false, false),
            SelectionScheme::EntropyArgmax => information(false, true),
            SelectionScheme::Kl => information(true, true),
            SelectionScheme::Heuristic => Self::Heuristic(Heuristic),
            SelectionScheme::Adaptive => {
                let (_, p_star) = p0.argmax();
                let n = R::lit(n_goals.max(1) as f64);
                if p_star * n >= params.adaptive_confidence {
                    Self::Greedy(Greedy)
                } else {
                    let metric = match params.adaptive_metric {
                        InformationMetric::Entropy => Metric::Information(Information {
                            kl: false,
                            maximise: false,
                        }),
                        InformationMetric::Kl => Metric::Information(Information {
                            kl: true,
                            maximise: true,
                        }),
                        InformationMetric::Heuristic => Metric::Heuristic(Heuristic),
                    };
                    Self::Adaptive(Adaptive { metric })
                }
            }
        }
    }
}

/// Implements [`Plan`] for an enum of plans by forwarding every method to
/// the variant's plan.
macro_rules! forward_plan {
    ($t:ident { $($v:ident),+ }) => {
        impl<R: Real> Plan<R> for $t {
            fn groups<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> usize {
                match self { $($t::$v(p) => p.groups(ctx)),+ }
            }
            fn rollouts<K: Kinematics<R>>(
                &self,
                ctx: &SelectionContext<'_, R, K>,
                at: &Snapshot<'_, R, K::State>,
                group: usize,
            ) -> usize {
                match self { $($t::$v(p) => p.rollouts(ctx, at, group)),+ }
            }
            fn horizon<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> Horizon {
                match self { $($t::$v(p) => p.horizon(ctx)),+ }
            }
            fn command<K: Kinematics<R>>(
                &self,
                ctx: &SelectionContext<'_, R, K>,
                at: &Snapshot<'_, R, K::State>,
                group: usize,
                index: usize,
                rng: &mut SplitMix64,
            ) -> Command<R> {
                match self { $($t::$v(p) => p.command(ctx, at, group, index, rng)),+ }
            }
            fn value<K: Kinematics<R>>(
                &self,
                ctx: &SelectionContext<'_, R, K>,
                at: &Snapshot<'_, R, K::State>,
                rollout: &Rollout<R, K::State>,
            ) -> R {
                match self { $($t::$v(p) => p.value(ctx, at, rollout)),+ }
            }
            fn score<K: Kinematics<R>>(
                &self,
                ctx: &SelectionContext<'_, R, K>,
                at: &Snapshot<'_, R, K::State>,
                totals: &[R; MAX_MODES],
                scores: &mut [R; MAX_MODES],
            ) -> bool {
                match self { $($t::$v(p) => p.score(ctx, at, totals, scores)),+ }
            }
        }
    };
}

forward_plan!(Catalog {
    Greedy,
    Information,
    Heuristic,
    Adaptive
});
forward_plan!(Metric {
    Information,
    Heuristic
});

impl<R: Real> Plan<R> for Greedy {
    fn groups<K: Kinematics<R>>(&self, _: &SelectionContext<'_, R, K>) -> usize {
        0
    }
    fn rollouts<K: Kinematics<R>>(
        &self,
        _: &SelectionContext<'_, R, K>,
        _: &Snapshot<'_, R, K::State>,
        _: usize,
    ) -> usize {
        0
    }
    fn horizon<K: Kinematics<R>>(&self, _: &SelectionContext<'_, R, K>) -> Horizon {
        Horizon::single(0)
    }
    fn command<K: Kinematics<R>>(
        &self,
        _: &SelectionContext<'_, R, K>,
        _: &Snapshot<'_, R, K::State>,
        _: usize,
        _: usize,
        _: &mut SplitMix64,
    ) -> Command<R> {
        Command::zeros()
    }
    fn value<K: Kinematics<R>>(
        &self,
        _: &SelectionContext<'_, R, K>,
        _: &Snapshot<'_, R, K::State>,
        _: &Rollout<R, K::State>,
    ) -> R {
        R::zero()
    }
    fn score<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        _: &[R; MAX_MODES],
        scores: &mut [R; MAX_MODES],
    ) -> bool {
        greedy_scores(ctx, at, scores);
        true
    }
}

/// GRD's scores from the snapshot, into `scores` (unchanged when the most
/// probable goal's difference cannot be measured).
fn greedy_scores<R: Real, K: Kinematics<R>>(
    ctx: &SelectionContext<'_, R, K>,
    at: &Snapshot<'_, R, K::State>,
    scores: &mut [R; MAX_MODES],
) {
    let (g_star, _) = at.p0.argmax();
    let pose = ctx.kinematics.pose(at.x0);
    let Some(goal) = ctx.goals.poses().get(g_star) else {
        return;
    };
    let Ok(delta) = pose.delta_to(goal) else {
        return;
    };
    let scale = ctx
        .greedy_scale
        .get(g_star)
        .copied()
        .unwrap_or([R::one(); MAX_DIMS]);
    for (score, &m) in scores.iter_mut().zip(ctx.modes.modes()) {
        let mut s = R::zero();
        for k in m.dims() {
            let div = scale.get(k).copied().unwrap_or(R::one());
            let pull = match ctx.weights {
                Some(w) => delta[k].r_abs() * w[k],
                None => delta[k].r_abs(),
            };
            s += pull / div;
        }
        *score = s;
    }
}

/// Rollouts of one mode under ENT/KL: its vertices, or samples for each goal.
pub(crate) fn rollouts<R: Real>(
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
pub(crate) fn projection_steps<R: Real>(params: &SelectionParams<R>) -> u16 {
    match params.projection {
        ProjectionCommands::Vertices => params.horizon_steps,
        ProjectionCommands::SampledUser { horizon_steps, .. } => horizon_steps,
    }
}

impl<R: Real> Plan<R> for Information {
    fn groups<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> usize {
        ctx.modes.len()
    }
    fn rollouts<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        group: usize,
    ) -> usize {
        match ctx.modes.get(group) {
            Some(m) if at.is_candidate(group) => {
                rollouts(&ctx.params.projection, m, ctx.goals.len())
            }
            _ => 0,
        }
    }
    fn horizon<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> Horizon {
        Horizon::single(projection_steps(ctx.params))
    }
    /// The `index`-th vertex, or for the sampled-user projection a command
    /// drawn toward goal `index / samples_per_goal`.
    fn command<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        group: usize,
        index: usize,
        rng: &mut SplitMix64,
    ) -> Command<R> {
        let params = ctx.params;
        let Some(m) = ctx.modes.get(group) else {
            return Command::zeros();
        };
        match params.projection {
            ProjectionCommands::Vertices => {
                m.vertex(index, params.v_lim).unwrap_or(Command::zeros())
            }
            ProjectionCommands::SampledUser {
                kappa,
                samples_per_goal,
                ..
            } => {
                let g = index / usize::from(samples_per_goal.max(1));
                let pose = ctx.kinematics.pose(at.x0);
                let to_goal = ctx
                    .goals
                    .poses()
                    .get(g)
                    .and_then(|goal| pose.delta_to(goal).ok())
                    .unwrap_or(Command::zeros());
                sample_command(rng, &to_goal, m, kappa, params.v_lim)
            }
        }
    }
    fn value<K: Kinematics<R>>(
        &self,
        _: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        rollout: &Rollout<R, K::State>,
    ) -> R {
        if self.kl {
            rollout.p().kl_bits(at.p0)
        } else {
            rollout.p().entropy_bits()
        }
    }
    /// The mean over each candidate mode's rollouts.
    fn score<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        totals: &[R; MAX_MODES],
        scores: &mut [R; MAX_MODES],
    ) -> bool {
        for (group, (score, &total)) in scores.iter_mut().zip(totals).enumerate() {
            let n = self.rollouts(ctx, at, group);
            if n > 0 {
                *score = total / R::lit(n as f64);
            }
        }
        self.maximise
    }
}

impl<R: Real> Plan<R> for Heuristic {
    fn groups<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> usize {
        ctx.modes.n_dims()
    }
    /// Every dimension is projected, whichever modes are candidates.
    fn rollouts<K: Kinematics<R>>(
        &self,
        _: &SelectionContext<'_, R, K>,
        _: &Snapshot<'_, R, K::State>,
        _: usize,
    ) -> usize {
        2
    }
    fn horizon<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> Horizon {
        Horizon {
            short: ctx.params.horizon_steps,
            long: ctx.params.heuristic_long_steps,
        }
    }
    /// `+v_lim` (index 0) or `-v_lim` (index 1) along dimension `group`.
    fn command<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        _: &Snapshot<'_, R, K::State>,
        group: usize,
        index: usize,
        _: &mut SplitMix64,
    ) -> Command<R> {
        let sign = if index.is_multiple_of(2) {
            R::one()
        } else {
            -R::one()
        };
        let mut u = Command::<R>::zeros();
        if let Some(uk) = u.get_mut(group) {
            *uk = sign * ctx.params.v_lim;
        }
        u
    }
    fn value<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        _: &Snapshot<'_, R, K::State>,
        rollout: &Rollout<R, K::State>,
    ) -> R {
        heuristic_metric(rollout.p_short(), rollout.p(), ctx.params.heuristic_weight)
    }
    /// `D_m = sum_{k in m} D_k`.
    fn score<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        _: &Snapshot<'_, R, K::State>,
        totals: &[R; MAX_MODES],
        scores: &mut [R; MAX_MODES],
    ) -> bool {
        for (score, &m) in scores.iter_mut().zip(ctx.modes.modes()) {
            let mut s = R::zero();
            for k in m.dims() {
                s += totals.get(k).copied().unwrap_or(R::zero());
            }
            *score = s;
        }
        true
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

impl<R: Real> Plan<R> for Adaptive {
    fn groups<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> usize {
        self.metric.groups(ctx)
    }
    fn rollouts<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        group: usize,
    ) -> usize {
        self.metric.rollouts(ctx, at, group)
    }
    fn horizon<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> Horizon {
        self.metric.horizon(ctx)
    }
    fn command<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        group: usize,
        index: usize,
        rng: &mut SplitMix64,
    ) -> Command<R> {
        self.metric.command(ctx, at, group, index, rng)
    }
    fn value<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        rollout: &Rollout<R, K::State>,
    ) -> R {
        self.metric.value(ctx, at, rollout)
    }
    /// The metric's scores, or GRD's (written over them) when every
    /// candidate's score ties: no mode is more informative than another,
    /// so make progress.
    fn score<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        totals: &[R; MAX_MODES],
        scores: &mut [R; MAX_MODES],
    ) -> bool {
        let maximise = self.metric.score(ctx, at, totals, scores);
        let n_modes = ctx.modes.len();
        mask(scores, at.candidates, n_modes);
        let tie = all_tie(
            scores.get(..n_modes).unwrap_or(&[]),
            ctx.params.tie_tolerance,
        );
        if tie {
            greedy_scores(ctx, at, scores);
            return true;
        }
        maximise
    }
}
