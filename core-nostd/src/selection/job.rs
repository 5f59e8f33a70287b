//! The one executor of selection plans: [`SelectionJob`].

use super::plan::mask;
use super::projector::{BATCH, Projector};
use super::schemes::{Catalog, projection_steps, rollouts};
use super::{
    ActiveRollout, Horizon, ModeChoice, Plan, SelectionContext, SelectionParams, SelectionScheme,
    Snapshot, choose,
};
use crate::pose::Kinematics;
use crate::sampling::SplitMix64;
use crate::{Command, GoalDistribution, MAX_MODES, ModeSet, Real};

/// A mode selection that can be run in slices: each call to
/// [`run`](Self::run) does at most `budget` projection steps (one inference
/// update and one kinematics step each) and returns the choice once all are
/// done. The arithmetic and its order are those of
/// [`select_mode`](super::select_mode) (which is this job run in one slice),
/// so slicing never changes the result.
///
/// The job knows no scheme: [`run`](Self::run) executes the scheme's plan
/// from the [`Catalog`], and [`run_plan`](Self::run_plan) any [`Plan`]. It
/// walks the plan's rollouts in order (group by group), starting each from
/// the snapshot, and adds each finished rollout's value to its group's
/// total; after the last one the plan scores the modes, the modes that are
/// not candidates score NaN, and the tie rule chooses. A slice ends when the
/// budget runs out, wherever a rollout is; the choice is returned in the
/// slice that finishes the last rollout (GRD's, with none, in the first).
/// All state is inline (no heap), and a call does at most `budget` steps
/// plus a fixed amount of work per rollout it passes.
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
/// assert_eq!(slices, 6); // 2 modes x 2 vertices x 10 steps in slices of 7
/// ```
#[derive(Debug, Clone, Copy)]
pub struct SelectionJob<R: Real, S: Copy> {
    scheme: SelectionScheme,
    current: usize,
    p0: GoalDistribution<R>,
    x0: S,
    /// Bit `i`: mode `i` is scored; the others are not projected and score
    /// NaN, which never wins (SPEC §12's candidates).
    candidates: u16,
    /// The plan's group under way.
    group: usize,
    /// The rollout under way in the group.
    index: usize,
    /// The one rollout under way in a sliced run (a whole run through
    /// [`run_with`](Self::run_with) hands its rollouts to the projector
    /// and keeps none).
    rollout: ActiveRollout<R, S>,
    /// Each group's sum of values so far.
    totals: [R; MAX_MODES],
    /// The sampled-user projection's generator.
    rng: SplitMix64,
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
            candidates: u16::MAX,
            group: 0,
            index: 0,
            rollout: ActiveRollout::new(p0, x0),
            totals: [R::zero(); MAX_MODES],
            rng: SplitMix64::new(seed),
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

    /// Runs at most `budget` projection steps of the job's scheme; `Some`
    /// with the choice once the selection is complete.
    pub fn run<K: Kinematics<R, State = S>>(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        budget: u32,
    ) -> Option<ModeChoice<R>> {
        let plan = Catalog::new(self.scheme, ctx.params, &self.p0, ctx.goals.len());
        self.run_plan(&plan, ctx, budget)
    }

    /// Runs at most `budget` projection steps of `plan` (which must be the
    /// same plan on every call of one job); `Some` with the choice once the
    /// selection is complete.
    pub fn run_plan<P: Plan<R>, K: Kinematics<R, State = S>>(
        &mut self,
        plan: &P,
        ctx: &SelectionContext<'_, R, K>,
        mut budget: u32,
    ) -> Option<ModeChoice<R>> {
        let Self {
            current,
            p0,
            x0,
            candidates,
            group,
            index,
            rollout,
            totals,
            rng,
            ..
        } = self;
        let at = Snapshot {
            p0,
            x0,
            candidates: *candidates,
        };
        let groups = plan.groups(ctx).min(MAX_MODES);
        let horizon = plan.horizon(ctx);
        while *group < groups {
            if *index >= plan.rollouts(ctx, &at, *group) {
                *group += 1;
                *index = 0;
                continue;
            }
            if budget == 0 {
                return None;
            }
            if rollout.idle() {
                let u = plan.command(ctx, &at, *group, *index, rng);
                rollout.start(ctx, &u, at.p0, at.x0);
            }
            if rollout.advance(ctx, horizon, &mut budget) {
                let value = plan.value(ctx, &at, rollout.result());
                if let Some(total) = totals.get_mut(*group) {
                    *total += value;
                }
                *index += 1;
            }
        }
        Some(finish(plan, ctx, &at, totals, *current))
    }

    /// Runs the job's scheme to the end in one call, its rollouts in
    /// batches through `projector` (see [`Projector`]). The choice is
    /// [`run`](Self::run)'s with an unlimited budget, bit for bit, whatever
    /// the projector (as long as it keeps its contract).
    pub fn run_with<K: Kinematics<R, State = S>, J: Projector<R, K>>(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        projector: &mut J,
    ) -> ModeChoice<R> {
        let plan = Catalog::new(self.scheme, ctx.params, &self.p0, ctx.goals.len());
        self.run_plan_with(&plan, ctx, projector)
    }

    /// [`run_with`](Self::run_with) for any [`Plan`]. A job that a sliced
    /// [`run_plan`](Self::run_plan) has already started is finished the
    /// sliced way, so the two can be mixed.
    pub fn run_plan_with<P: Plan<R>, K: Kinematics<R, State = S>, J: Projector<R, K>>(
        &mut self,
        plan: &P,
        ctx: &SelectionContext<'_, R, K>,
        projector: &mut J,
    ) -> ModeChoice<R> {
        if self.group != 0 || self.index != 0 || !self.rollout.idle() {
            // Each call does at least one step, so this ends.
            loop {
                if let Some(choice) = self.run_plan(plan, ctx, u32::MAX) {
                    return choice;
                }
            }
        }
        let Self {
            current,
            p0,
            x0,
            candidates,
            group,
            totals,
            rng,
            ..
        } = self;
        let at = Snapshot {
            p0,
            x0,
            candidates: *candidates,
        };
        let groups = plan.groups(ctx).min(MAX_MODES);
        let horizon = plan.horizon(ctx);
        let mut batch = Batch::new();
        for g in 0..groups {
            for i in 0..plan.rollouts(ctx, &at, g) {
                // Commands are drawn in the sliced job's order (the only
                // draws from `rng`), so sampled users get the same commands.
                let u = plan.command(ctx, &at, g, i, rng);
                if batch.push(g, u) {
                    batch.flush(plan, ctx, &at, horizon, projector, totals);
                }
            }
        }
        batch.flush(plan, ctx, &at, horizon, projector, totals);
        *group = groups;
        finish(plan, ctx, &at, totals, *current)
    }
}

/// Rollouts waiting to be projected: their commands, the group each
/// belongs to, and, once projected, their values.
struct Batch<R: Real> {
    commands: [Command<R>; BATCH],
    groups: [usize; BATCH],
    values: [R; BATCH],
    len: usize,
}

impl<R: Real> Batch<R> {
    fn new() -> Self {
        Self {
            commands: [Command::zeros(); BATCH],
            groups: [0; BATCH],
            values: [R::zero(); BATCH],
            len: 0,
        }
    }

    /// Adds a rollout of group `group`; true when the batch is full.
    fn push(&mut self, group: usize, u: Command<R>) -> bool {
        if let (Some(c), Some(g)) = (
            self.commands.get_mut(self.len),
            self.groups.get_mut(self.len),
        ) {
            *c = u;
            *g = group;
            self.len += 1;
        }
        self.len >= BATCH
    }

    /// Projects the batch and adds each rollout's value to its group's
    /// total, in the order the rollouts were pushed (the sliced job's
    /// order of summation), whatever order the projector hands them in.
    fn flush<P: Plan<R>, K: Kinematics<R>, J: Projector<R, K>>(
        &mut self,
        plan: &P,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        horizon: Horizon,
        projector: &mut J,
        totals: &mut [R; MAX_MODES],
    ) {
        let n = self.len.min(BATCH);
        self.len = 0;
        let Some(commands) = self.commands.get(..n) else {
            return;
        };
        if n == 0 {
            return;
        }
        // A value the projector failed to hand on adds zero, not a stale
        // value of the batch before.
        self.values = [R::zero(); BATCH];
        let values = &mut self.values;
        projector.project(ctx, at, horizon, commands, &mut |i, r| {
            if let Some(v) = values.get_mut(i) {
                *v = plan.value(ctx, at, r);
            }
        });
        for (&v, &g) in self.values.iter().zip(&self.groups).take(n) {
            if let Some(total) = totals.get_mut(g) {
                *total += v;
            }
        }
    }
}

/// The modes' scores from the groups' totals, the modes that are not
/// candidates masked, and the tie rule's choice.
fn finish<R: Real, P: Plan<R>, K: Kinematics<R>>(
    plan: &P,
    ctx: &SelectionContext<'_, R, K>,
    at: &Snapshot<'_, R, K::State>,
    totals: &[R; MAX_MODES],
    current: usize,
) -> ModeChoice<R> {
    let mut scores = [R::zero(); MAX_MODES];
    let maximise = plan.score(ctx, at, totals, &mut scores);
    let n_modes = ctx.modes.len();
    mask(&mut scores, at.candidates, n_modes);
    let mode = choose(
        scores.get(..n_modes).unwrap_or(&[]),
        current,
        maximise,
        ctx.params.tie_tolerance,
    );
    ModeChoice { mode, scores }
}
