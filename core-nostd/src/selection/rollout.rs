//! One rollout of forward projection (Algorithm 1, lines 4-9): a command
//! held from the snapshot `(p(t_a), x_r(t_a))` for a horizon, updating the
//! intent and then the kinematics each period.

use super::SelectionContext;
use crate::inference::Evidence;
use crate::pose::{DeltaCache, HeldCommand, Kinematics, norm_n, weigh};
use crate::{Command, GoalDistribution, MAX_GOALS, Real};

/// How long a rollout runs: `long` periods, keeping the distribution after
/// `short` of them (`short <= long`; HEU reads both, the others only the
/// end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Horizon {
    /// Periods after which [`Rollout::p_short`] is kept.
    pub short: u16,
    /// Periods the command is held.
    pub long: u16,
}

impl Horizon {
    /// A horizon that reads only the end, after `steps` periods.
    pub const fn single(steps: u16) -> Self {
        Self {
            short: steps,
            long: steps,
        }
    }
}

/// A finished rollout: the distributions and the state it ends with, all
/// that a [`Plan`](super::Plan) reads of it and all that a
/// [`Projector`](super::Projector) hands on (the command, the cache and
/// the step count of the rollout under way stay behind: an `f64` point
/// robot's rollout is 248 bytes to build, copy or keep in a memo, against
/// 776 with them).
///
/// A rollout depends only on its command, the snapshot it starts from and
/// the read-only [`SelectionContext`]: no rollout reads another's state.
/// That is what lets a projector advance several rollouts at once, one per
/// SIMD lane, with the same arithmetic per lane.
#[derive(Debug, Clone, Copy)]
pub struct Rollout<R: Real, S: Copy> {
    /// `p(t; u_h)`.
    p: GoalDistribution<R>,
    /// `x_r(t; u_h)`.
    x: S,
    /// The distribution after the horizon's `short` periods.
    p_short: GoalDistribution<R>,
}

impl<R: Real, S: Copy> Rollout<R, S> {
    /// A whole rollout: `u` held from `(p0, x0)` for `horizon` (what the
    /// sliced job computes for it, in one call; a
    /// [`Projector`](super::Projector) must give the same bits).
    pub fn run<K: Kinematics<R, State = S>>(
        ctx: &SelectionContext<'_, R, K>,
        u: &Command<R>,
        p0: &GoalDistribution<R>,
        x0: &S,
        horizon: Horizon,
    ) -> Self {
        let mut r = ActiveRollout::new(*p0, *x0);
        r.start(ctx, u, p0, x0);
        // A horizon has at most u16::MAX periods: this budget never runs out.
        let mut budget = u32::MAX;
        r.advance(ctx, horizon, &mut budget);
        r.end
    }

    /// `p(t; u_h)`: after the horizon.
    pub fn p(&self) -> &GoalDistribution<R> {
        &self.p
    }

    /// The distribution after the horizon's `short` periods.
    pub fn p_short(&self) -> &GoalDistribution<R> {
        &self.p_short
    }

    /// `x_r(t; u_h)`: the projected robot state.
    pub fn state(&self) -> &S {
        &self.x
    }

    /// A rollout that ends as computed elsewhere (the lane-wise
    /// projection, which runs several rollouts at once with the same
    /// arithmetic as [`ActiveRollout::advance`]).
    #[cfg(feature = "lanes")]
    pub(crate) fn from_end(p: GoalDistribution<R>, p_short: GoalDistribution<R>, x: S) -> Self {
        Self { p, x, p_short }
    }
}

/// A rollout under way, as the sliced job advances it: the command it
/// holds (constant over the horizon, so what the evidence sees of it and
/// its norm are computed once), the SE(3) log maps kept while the
/// orientation does not change, how far it has got, and the [`Rollout`]
/// it has reached.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ActiveRollout<R: Real, S: Copy> {
    /// `u_h`, as the kinematics integrates it.
    u: HeldCommand<R>,
    /// `u_h` as the evidence sees it (weighted when weights are given).
    seen: Command<R>,
    /// `||seen||` over the space's dimensions.
    seen_norm: R,
    cache: DeltaCache<R>,
    /// Where it has got: the end once it is done.
    end: Rollout<R, S>,
    /// Periods done; 0 when the rollout has not started (or has finished).
    step: u16,
}

impl<R: Real, S: Copy> ActiveRollout<R, S> {
    /// A rollout that has not started, at `(p, x)`.
    pub(crate) fn new(p: GoalDistribution<R>, x: S) -> Self {
        Self {
            u: HeldCommand::new(&Command::zeros(), R::zero()),
            seen: Command::zeros(),
            seen_norm: R::zero(),
            cache: DeltaCache::default(),
            end: Rollout { p, x, p_short: p },
            step: 0,
        }
    }

    /// The rollout as far as it has got: finished once
    /// [`advance`](Self::advance) has returned true.
    pub(crate) fn result(&self) -> &Rollout<R, S> {
        &self.end
    }

    /// Whether the rollout is between horizons (not started, or done).
    pub(crate) fn idle(&self) -> bool {
        self.step == 0
    }

    /// Starts holding `u` (Algorithm 1, line 5) from `(p0, x0)`. The log
    /// maps are kept: they are valid for the goal set whatever the command.
    pub(crate) fn start<K: Kinematics<R, State = S>>(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        u: &Command<R>,
        p0: &GoalDistribution<R>,
        x0: &S,
    ) {
        self.u = HeldCommand::new(u, ctx.dt);
        self.seen = match ctx.weights {
            Some(w) => weigh(u, w),
            None => *u,
        };
        self.seen_norm = norm_n(&self.seen, ctx.modes.n_dims());
        self.end = Rollout {
            p: *p0,
            x: *x0,
            p_short: *p0,
        };
    }

    /// Periods of the rollout, one from `budget` each. True when it has
    /// reached `horizon.long` periods (or cannot go on, [`step`](Self::step)),
    /// and is idle again; false when the budget ran out first.
    pub(crate) fn advance<K: Kinematics<R, State = S>>(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        horizon: Horizon,
        budget: &mut u32,
    ) -> bool {
        while *budget > 0 {
            *budget -= 1;
            if !self.step(ctx) {
                self.step = 0;
                return true;
            }
            self.step += 1;
            if self.step == horizon.short {
                self.end.p_short = self.end.p;
            }
            if self.step >= horizon.long {
                self.step = 0;
                return true;
            }
        }
        false
    }

    /// One period of forward projection (Algorithm 1, lines 6-8): update
    /// the intent at the current state from the held command and the
    /// (weighted) differences, then the kinematics. False (and nothing
    /// changed) when the goals and the kinematics disagree on the space.
    #[inline]
    fn step<K: Kinematics<R, State = S>>(&mut self, ctx: &SelectionContext<'_, R, K>) -> bool {
        // Only the first `n_k` components of each difference are written;
        // the rest stay zero.
        let mut deltas = [Command::<R>::zeros(); MAX_GOALS];
        let pose = ctx.kinematics.pose(&self.end.x);
        let Ok(n) = ctx
            .goals
            .deltas_from_cached(&pose, &mut self.cache, &mut deltas)
        else {
            return false;
        };
        let n_dims = ctx.kinematics.space().n_dims();
        let deltas = deltas.get_mut(..n).unwrap_or(&mut []);
        if let Some(w) = ctx.weights {
            for d in deltas.iter_mut() {
                *d = weigh(d, w);
            }
        }
        let end = &mut self.end;
        if deltas.len() == end.p.len() {
            let ev = Evidence::gather_normed(&self.seen, self.seen_norm, deltas, n_dims);
            end.p = ctx.inference.update_with(&end.p, &ev, ctx.dt);
        }
        end.x = ctx.kinematics.step_held(&end.x, &self.u);
        true
    }
}
