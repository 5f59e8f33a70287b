//! What a selection scheme is to the job that runs it: a [`Plan`].

use super::{Horizon, Rollout, SelectionContext};
use crate::pose::Kinematics;
use crate::sampling::SplitMix64;
use crate::{Command, GoalDistribution, MAX_MODES, Real};

/// What a selection starts from: the snapshot `(p(t_a), x_r(t_a))` of the
/// tick that started it, and the modes it scores.
#[derive(Debug, Clone, Copy)]
pub struct Snapshot<'a, R: Real, S> {
    /// `p(t_a)`.
    pub p0: &'a GoalDistribution<R>,
    /// `x_r(t_a)`.
    pub x0: &'a S,
    /// Bit `i`: mode `i` is scored (SPEC §12's candidates); every bit set
    /// for the paper's schemes.
    pub candidates: u16,
}

impl<R: Real, S> Snapshot<'_, R, S> {
    /// Whether mode `mode` is scored.
    pub fn is_candidate(&self, mode: usize) -> bool {
        mode < 16 && self.candidates & (1 << mode) != 0
    }
}

/// A selection scheme as a plan: which rollouts to project and how to score
/// the modes from what they yield. A [`SelectionJob`](super::SelectionJob)
/// executes any plan in slices.
///
/// The rollouts form `groups` (at most [`MAX_MODES`]); group `g` has
/// [`rollouts`](Self::rollouts)`(g)` of them, run in order, each holding
/// [`command`](Self::command) for the [`horizon`](Self::horizon). Each
/// finished rollout yields one number, its [`value`](Self::value), and a
/// group's values are summed in order (from zero) into its total;
/// [`score`](Self::score) then turns the totals into the modes' scores.
/// ENT and KL have one group per mode, one rollout per vertex (or sampled
/// user); HEU one group per dimension, two rollouts (`+v`, `-v`); GRD no
/// rollouts at all. Every method is called with the same context and
/// snapshot throughout one selection.
pub trait Plan<R: Real> {
    /// Groups of rollouts (at most [`MAX_MODES`]; 0 when nothing is
    /// projected).
    fn groups<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> usize;

    /// Rollouts of group `group` (0: none, the group is not projected).
    fn rollouts<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        group: usize,
    ) -> usize;

    /// How long every rollout runs.
    fn horizon<K: Kinematics<R>>(&self, ctx: &SelectionContext<'_, R, K>) -> Horizon;

    /// The command rollout `index` of group `group` holds; called once, when
    /// the rollout starts, rollouts in order (so draws from `rng` come in a
    /// fixed order).
    fn command<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        group: usize,
        index: usize,
        rng: &mut SplitMix64,
    ) -> Command<R>;

    /// What a finished rollout yields.
    fn value<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        rollout: &Rollout<R, K::State>,
    ) -> R;

    /// The modes' scores from the groups' totals (the first `groups`
    /// entries; zero beyond), into `scores` (which holds zeros); true when
    /// the highest score wins, false when the lowest does. The job then
    /// marks the modes that are not candidates NaN and applies the tie rule.
    fn score<K: Kinematics<R>>(
        &self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        totals: &[R; MAX_MODES],
        scores: &mut [R; MAX_MODES],
    ) -> bool;
}

/// Marks the scores of the first `n_modes` modes that are not candidates as
/// NaN (which never wins).
pub(crate) fn mask<R: Real>(scores: &mut [R; MAX_MODES], candidates: u16, n_modes: usize) {
    if candidates == u16::MAX {
        return;
    }
    for (i, s) in scores.iter_mut().enumerate().take(n_modes) {
        if !(i < 16 && candidates & (1 << i) != 0) {
            *s = R::lit(f64::NAN);
        }
    }
}
