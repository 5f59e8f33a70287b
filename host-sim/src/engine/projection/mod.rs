//! The host's [`Projector`]: a whole selection's rollouts projected at once,
//! looked up first in a memo that a trial's conditions share.
//!
//! The controller runs a selection through this projector when its budget
//! is unlimited (every study in this process; the sliced, budgeted runs of
//! the golden traces and the boards never come here). The core's contract
//! holds for it: every rollout it returns has the bits
//! [`Rollout::run`] gives, so the studies' results do not depend on
//! whether a rollout was projected or found.
//!
//! ## The memo
//!
//! Within one trial the conditions' episodes coincide for a while (they
//! start from the same state, and ENT, KL, ADA and the stall-aware schemes
//! project the same vertices), so their selections project the same
//! rollouts. A rollout is a function of its command, the snapshot `(p, x)`,
//! the horizon and the context (the space and its dimension count, the
//! goals, the inference, the period and the weights); the memo keys on the
//! exact bits of all of them (the context when it is entered, then the
//! snapshot, then the command and horizon), so a hit returns exactly the
//! rollout a projection would. It is kept per thread (a trial's conditions
//! run one after the other on one thread), emptied when the context
//! changes (a new trial has new goals) and when it is full. Only point
//! robots ([`Kinematics::point_robot`]) are memoised: their state's bits
//! are the pose's.
//!
//! ## Lanes
//!
//! The rollouts the memo does not have are projected together, across the
//! lanes of the widest vector unit this machine has (module `lanes`), as
//! [`path`] reports.

mod lanes;

use intent_core::selection::{
    BATCH, Emit, Horizon, Projector, Rollout, SelectionContext, Serial, Snapshot,
};
use intent_core::{Command, Kinematics, MAX_DIMS, MAX_GOALS, PointRobot, Pose, Real};
pub use lanes::{LanePath, path, set_lanes};
use rustc_hash::FxHashMap;
use std::any::Any;
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Words of a snapshot's key: the length of `p`, `p` (at most
/// [`MAX_GOALS`]) and the pose (at most 12: SE(3)'s position and rotation
/// matrix).
const SNAPSHOT_WORDS: usize = 1 + MAX_GOALS + 12;

/// Words of a rollout's key within its snapshot: the command and the
/// horizon.
const TAIL_WORDS: usize = MAX_DIMS + 1;

/// Rollouts a thread's memo holds before it is emptied (a trial of the
/// default study needs a few thousand; 248 bytes each, a 56-byte key and a
/// link, beside a 168-byte key per snapshot: about 5 MB when full).
const MEMO_CAPACITY: usize = 1 << 14;

/// A snapshot's identity within one context: the bits of `p(t_a)` and
/// `x_r(t_a)`.
type SnapshotKey = [u64; SNAPSHOT_WORDS];

/// A rollout's identity within its snapshot: the bits of the command and
/// the horizon.
type Tail = [u64; TAIL_WORDS];

/// One memoised rollout: its tail, the rollout, and the next entry of
/// the same snapshot (an index into [`Memo::entries`]).
struct Entry<R: Real, S: Copy> {
    tail: Tail,
    rollout: Rollout<R, S>,
    next: Option<u32>,
}

/// One thread's rollouts of one context, for one precision and state type.
///
/// Keyed in two levels, the snapshot and then the command: a selection
/// looks its snapshot up once and compares each command's seven words with
/// those projected from it (a handful), rather than hashing the whole
/// 28-word identity twice per rollout. A snapshot's rollouts are a chain
/// through one growing arena, not a vector each: no allocation per
/// snapshot.
struct Memo<R: Real, S: Copy> {
    /// The context's serialised bytes.
    context: Vec<u8>,
    /// Where the next call's context is serialised, to compare.
    scratch: Vec<u8>,
    /// Each snapshot's most recent entry.
    snapshots: FxHashMap<SnapshotKey, u32>,
    entries: Vec<Entry<R, S>>,
}

thread_local! {
    /// The memo of this thread's current context (typed at run time: the
    /// controller is generic over precision and model).
    static MEMO: RefCell<Option<Box<dyn Any>>> = const { RefCell::new(None) };
}

static MEMO_ON: AtomicBool = AtomicBool::new(true);
static LOOKUPS: AtomicU64 = AtomicU64::new(0);
static HITS: AtomicU64 = AtomicU64::new(0);

/// Turns the memo on or off for the whole process (results are the same
/// either way; off measures what it saves).
pub fn set_memo(on: bool) {
    MEMO_ON.store(on, Ordering::Relaxed);
}

/// Whether the memo is on.
pub fn memo_on() -> bool {
    MEMO_ON.load(Ordering::Relaxed)
}

/// Rollouts looked up in the memo and found there since the last
/// [`take_memo_counts`].
pub fn take_memo_counts() -> (u64, u64) {
    (
        LOOKUPS.swap(0, Ordering::Relaxed),
        HITS.swap(0, Ordering::Relaxed),
    )
}

/// The projector of every in-process controller with an unlimited budget.
#[derive(Debug, Clone, Copy, Default)]
pub struct HostProjector;

impl<R: Real, K: Kinematics<R>> Projector<R, K> for HostProjector {
    fn project(
        &mut self,
        ctx: &SelectionContext<'_, R, K>,
        at: &Snapshot<'_, R, K::State>,
        horizon: Horizon,
        commands: &[Command<R>],
        emit: &mut Emit<'_, R, K::State>,
    ) {
        let Some(robot) = ctx.kinematics.point_robot() else {
            // An arm's rollouts are not memoised (its state is its joints,
            // not the pose the keys are made of), but a six-joint arm's
            // are projected across lanes.
            if commands.len() > 1
                && path() != LanePath::Off
                && ctx.kinematics.six_joint_arm().is_some()
                && lanes::project_arm_f64(ctx, at, horizon, commands, emit)
            {
                return;
            }
            Serial.project(ctx, at, horizon, commands, emit);
            return;
        };
        if !MEMO_ON.load(Ordering::Relaxed) {
            project_point(robot, ctx, at, horizon, commands, emit);
            return;
        }
        MEMO.with_borrow_mut(|slot| {
            let fresh = || -> Box<dyn Any> {
                Box::new(Memo::<R, K::State> {
                    context: Vec::new(),
                    scratch: Vec::new(),
                    snapshots: FxHashMap::default(),
                    // Room for an R2 trial's rollouts without growing.
                    entries: Vec::with_capacity(1024),
                })
            };
            let boxed = slot.get_or_insert_with(fresh);
            if !boxed.is::<Memo<R, K::State>>() {
                *boxed = fresh();
            }
            let Some(memo) = boxed.downcast_mut::<Memo<R, K::State>>() else {
                project_point(robot, ctx, at, horizon, commands, emit);
                return;
            };
            if !memo.enter(ctx) {
                project_point(robot, ctx, at, horizon, commands, emit);
                return;
            }
            let pose = ctx.kinematics.pose(at.x0);
            let key = snapshot_key(at, &pose);
            let head = memo.snapshots.get(&key).copied();
            // The rollouts not found, projected together afterwards.
            let mut missing = [0usize; BATCH];
            let mut missing_commands = [Command::<R>::zeros(); BATCH];
            let mut n = 0;
            for (i, u) in commands.iter().enumerate() {
                if let Some(found) = memo.find(head, &tail(u, horizon)) {
                    emit(i, found);
                } else if let (Some(m), Some(c)) = (missing.get_mut(n), missing_commands.get_mut(n))
                {
                    *m = i;
                    *c = *u;
                    n += 1;
                }
            }
            let n = n.min(BATCH);
            let entries = &mut memo.entries;
            let mut last = head;
            project_point(
                robot,
                ctx,
                at,
                horizon,
                &missing_commands[..n],
                &mut |j, r| {
                    if let (Some(&i), Some(u)) = (missing.get(j), missing_commands.get(j)) {
                        // The arena is emptied before it reaches
                        // MEMO_CAPACITY (< 2^32) plus one batch.
                        if let Ok(index) = u32::try_from(entries.len()) {
                            entries.push(Entry {
                                tail: tail(u, horizon),
                                rollout: *r,
                                next: last,
                            });
                            last = Some(index);
                        }
                        emit(i, r);
                    }
                },
            );
            if last != head
                && let Some(l) = last
            {
                memo.snapshots.insert(key, l);
            }
            LOOKUPS.fetch_add(commands.len() as u64, Ordering::Relaxed);
            HITS.fetch_add((commands.len() - n) as u64, Ordering::Relaxed);
        });
    }
}

impl<R: Real, S: Copy> Memo<R, S> {
    /// Makes the memo this context's: emptied when the context differs
    /// from the one it holds (or it is full). False when the context
    /// cannot be serialised (nothing is memoised then).
    fn enter<K: Kinematics<R>>(&mut self, ctx: &SelectionContext<'_, R, K>) -> bool {
        self.scratch.clear();
        // Everything a rollout reads besides its snapshot and command: the
        // model's space and the dimension count (which `Controller::new`
        // ties to the goals', but a projector cannot assume), the goals and
        // their count, the inference, the period and the weights.
        let space = ctx.kinematics.space();
        let whole = (
            space,
            ctx.modes.n_dims(),
            ctx.goals,
            ctx.inference,
            ctx.dt,
            ctx.weights,
        );
        let Ok(bytes) = postcard::to_extend(&whole, std::mem::take(&mut self.scratch)) else {
            return false;
        };
        self.scratch = bytes;
        if self.context != self.scratch || self.entries.len() >= MEMO_CAPACITY {
            self.snapshots.clear();
            self.entries.clear();
            std::mem::swap(&mut self.context, &mut self.scratch);
        }
        true
    }

    /// The rollout of `tail` in the chain from entry `at`.
    fn find(&self, mut at: Option<u32>, tail: &Tail) -> Option<&Rollout<R, S>> {
        while let Some(e) = at.and_then(|i| self.entries.get(i as usize)) {
            if e.tail == *tail {
                return Some(&e.rollout);
            }
            at = e.next;
        }
        None
    }
}

/// Projects a point robot's rollouts: across lanes where this process may
/// and the core has a lane-wise form of the context, else one at a time.
fn project_point<R: Real, K: Kinematics<R>>(
    robot: PointRobot,
    ctx: &SelectionContext<'_, R, K>,
    at: &Snapshot<'_, R, K::State>,
    horizon: Horizon,
    commands: &[Command<R>],
    emit: &mut Emit<'_, R, K::State>,
) {
    if commands.len() > 1
        && path() != LanePath::Off
        && lanes::project_f64(robot, ctx, at, horizon, commands, emit)
    {
        return;
    }
    Serial.project(ctx, at, horizon, commands, emit);
}

/// The key of the snapshot `(p(t_a), x_r(t_a))`: the length of `p`, `p`
/// and the pose, in that order. The context fixes the space (so the
/// pose's word count), so every word has a fixed position, and two keys
/// are equal only when the snapshots are.
fn snapshot_key<R: Real>(at: &Snapshot<'_, R, impl Copy>, pose: &Pose<R>) -> SnapshotKey {
    let mut words = [0u64; SNAPSHOT_WORDS];
    let snapshot = [at.p0.len() as u64].into_iter().chain(
        at.p0
            .probabilities()
            .iter()
            .copied()
            .chain(pose_words(pose))
            .map(Real::to_bits64),
    );
    for (slot, w) in words.iter_mut().zip(snapshot) {
        *slot = w;
    }
    words
}

/// The key of `u` held for `horizon`, within its snapshot.
fn tail<R: Real>(u: &Command<R>, horizon: Horizon) -> Tail {
    let mut k = [0u64; TAIL_WORDS];
    let words = u
        .iter()
        .map(|x| x.to_bits64())
        .chain([u64::from(horizon.short) << 16 | u64::from(horizon.long)]);
    for (slot, w) in k.iter_mut().zip(words) {
        *slot = w;
    }
    k
}

/// The pose's numbers in a fixed order.
fn pose_words<R: Real>(pose: &Pose<R>) -> impl Iterator<Item = R> + '_ {
    let (a, b): (&[R], &[R]) = match pose {
        Pose::R2(v) => (v.as_slice(), &[]),
        Pose::R3(v) => (v.as_slice(), &[]),
        Pose::Se2 { position, heading } => (position.as_slice(), std::slice::from_ref(heading)),
        Pose::Se3 { position, rotation } => (position.as_slice(), rotation.as_slice()),
    };
    // Padded to 12 so that the command's words always start at the same
    // position.
    a.iter()
        .chain(b)
        .copied()
        .chain(std::iter::repeat(R::zero()))
        .take(12)
}
