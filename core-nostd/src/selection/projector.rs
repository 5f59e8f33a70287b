//! How a whole selection's rollouts are projected: the [`Projector`] hook.
//!
//! The sliced [`SelectionJob::run`](super::SelectionJob::run) advances one
//! rollout at a time, as a firmware's tick budget needs. A host that runs a
//! selection to the end in one call can do better: the rollouts of a plan
//! are independent (see [`Rollout`]), so
//! [`SelectionJob::run_with`](super::SelectionJob::run_with) collects them
//! in batches of up to [`BATCH`] and hands each batch to a [`Projector`],
//! which may project them side by side (one per SIMD lane), look them up
//! (a memo shared between a trial's conditions), or, as [`Serial`] does,
//! one after the other. Whatever the projector, each rollout must come back
//! with the bits the serial projection gives it; the job then reads the
//! values in the plan's order, so the choice is bit for bit
//! [`run`](super::SelectionJob::run)'s.

use super::{Horizon, Rollout, SelectionContext, Snapshot};
use crate::pose::Kinematics;
use crate::{Command, Real};

/// Rollouts in one batch at most: a multiple of every lane width a host
/// uses (2, 4, 8), and small enough that a batch stays on the stack.
pub const BATCH: usize = 16;

/// Where a [`Projector`] hands each finished rollout, with its index in the
/// batch.
pub type Emit<'e, R, S> = dyn FnMut(usize, &Rollout<R, S>) + 'e;

/// Projects batches of rollouts for
/// [`SelectionJob::run_with`](super::SelectionJob::run_with).
pub trait Projector<R: Real, K: Kinematics<R>> {
    /// Projects rollout `i`, holding `commands[i]` from the snapshot `at`
    /// for `horizon` (`commands` has at most [`BATCH`] entries), and hands
    /// it to `emit` with its index: exactly once for every `i`, in any
    /// order. Each rollout must be what [`Rollout::run`] gives for
    /// `commands[i]`, bit for bit. (The job keeps no rollouts of its own:
    /// `emit` reads each one's value, so a batch costs the job no more
    /// memory than its commands.)
    fn project(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        horizon: Horizon,
        commands: &[Command<R>],
        emit: &mut Emit<'_, R, K::State>,
    );
}

/// The reference projector: each rollout on its own, as the sliced job
/// runs them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Serial;

impl<R: Real, K: Kinematics<R>> Projector<R, K> for Serial {
    fn project(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        horizon: Horizon,
        commands: &[Command<R>],
        emit: &mut Emit<'_, R, K::State>,
    ) {
        for (i, u) in commands.iter().enumerate() {
            emit(i, &Rollout::run(ctx, u, at.p0, at.x0, horizon));
        }
    }
}
