//! A trial's conditions that differ only in their mode-selection scheme,
//! run as one episode until their schemes choose differently.
//!
//! The scheme is read only by a tick that runs mode selection
//! ([`Controller::selects_next`](intent_core::Controller::selects_next)),
//! so until such a tick chooses differently, the conditions' controllers,
//! users and worlds are in the same state and every other tick can be
//! computed once for all of them. [`run_episodes`] does that on the one
//! episode loop's own steps ([`Stepper`], with the user's turn of
//! [`drive`](super::episode::drive)).

use crate::engine::episode::{ControlLink, Episode, InProcess, Stepper, begin, user_turn};
use crate::engine::outcome::Outcome;
use crate::engine::user::SimulatedUser;
use anyhow::{Context, Result, anyhow};
use intent_core::{ControllerConfig, Kinematics, Real};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

static BRANCHING: AtomicBool = AtomicBool::new(true);

/// Whether [`run_episodes`] runs episodes that differ only in their scheme
/// as one until they choose differently (the default), or each on its own,
/// for the whole process. The outcomes are the same either way.
pub fn set_branching(on: bool) {
    BRANCHING.store(on, Ordering::Relaxed);
}

/// Whether [`run_episodes`] branches (see [`set_branching`]).
pub fn branching_on() -> bool {
    BRANCHING.load(Ordering::Relaxed)
}

static TICKS: AtomicU64 = AtomicU64::new(0);
static SHARED: AtomicU64 = AtomicU64::new(0);

/// The ticks [`run_episodes`] has run for its episodes (each episode's
/// own count), and of those the ones another episode's tick served, since
/// the last call.
pub fn take_tick_counts() -> (u64, u64) {
    (
        TICKS.swap(0, Ordering::Relaxed),
        SHARED.swap(0, Ordering::Relaxed),
    )
}

/// Whether `a` and `b` are the same episode but for their controllers'
/// mode-selection scheme, with selections that finish in the tick that
/// starts them (no budget), so that they can run as one until a
/// selection's choice differs.
fn same_but_scheme<R: Real, K>(a: &Episode<R, K>, b: &Episode<R, K>) -> bool
where
    K: Kinematics<R> + Clone + PartialEq,
    K::State: PartialEq,
{
    let unsliced = |e: &Episode<R, K>| e.config.selection_budget == 0;
    let config = ControllerConfig {
        scheme: a.config.scheme,
        ..b.config
    };
    unsliced(a)
        && unsliced(b)
        && config == a.config
        && a.kinematics == b.kinematics
        && a.goals == b.goals
        && a.modes == b.modes
        && a.initial_mode == b.initial_mode
        && a.start == b.start
        && a.intended == b.intended
        && a.max_steps == b.max_steps
        && a.stop == b.stop
}

/// An episode run for the `members` of a family at once (see
/// [`run_episodes`]): its controller has the first member's scheme.
struct Branch<R: Real, K: Kinematics<R> + Clone> {
    stepper: Stepper<R, K>,
    link: InProcess<R, K>,
    user: SimulatedUser,
    members: Vec<usize>,
}

/// Runs one trial's episodes on the core in this process, each with a
/// fresh copy of `user`, and returns their outcomes in order: bit for bit
/// what [`run_episode`](super::episode::run_episode) gives each.
///
/// Episodes that are the same but for their controllers' mode-selection
/// scheme run as one episode for as long as their schemes choose alike
/// (with [`set_branching`] on, the default). The scheme is read only by
/// a tick that runs mode selection
/// ([`intent_core::Controller::selects_next`]), so until such a tick
/// chooses differently their controllers, users and worlds are in the
/// same state, and every other tick is computed once. At each selecting
/// tick every member's controller ticks from the same state, on a copy
/// with its own scheme set; members that chose the mode the first one
/// chose stay, and the others branch off in groups by the mode they
/// chose, each group from its own copy of the period (world, metrics and
/// user). In the point study 36-44 % of a trial's ticks repeat an earlier
/// condition's, and 27-34 % are served by another's tick (the rest of the
/// repeated ones select).
pub fn run_episodes<R: Real, K>(
    eps: &[Episode<R, K>],
    user: &SimulatedUser,
    record: bool,
) -> Result<Vec<Outcome>>
where
    K: Kinematics<R> + Clone + PartialEq,
    K::State: PartialEq,
{
    let mut out: Vec<Option<Outcome>> = vec![None; eps.len()];
    let (mut ticks, mut shared) = (0, 0);
    for i in 0..eps.len() {
        if out[i].is_some() {
            continue;
        }
        let members: Vec<usize> = if branching_on() {
            (i..eps.len())
                .filter(|&j| out[j].is_none() && same_but_scheme(&eps[i], &eps[j]))
                .collect()
        } else {
            vec![i]
        };
        let mut link = InProcess::default();
        let stepper = begin(&mut link, &eps[i], user, record)?;
        let mut branches = vec![Branch {
            stepper,
            link,
            user: user.clone(),
            members,
        }];
        while let Some(mut b) = branches.pop() {
            while !b.stepper.done() {
                let u = user_turn(&mut b.stepper, &mut b.link, &mut b.user)?;
                if b.members.len() < 2 || !b.link.selects_next() {
                    b.stepper.step(&mut b.link, &u, |_| {})?;
                    shared += b.members.len() as u64 - 1;
                    continue;
                }
                let x = *b.stepper.state();
                let link_before = b.link.clone();
                let t = b.stepper.outcome().steps;
                let lead = b.link.tick(&u, &x).with_context(|| format!("tick {t}"))?;
                let chosen = usize::from(lead.mode);
                let mut stay = vec![b.members[0]];
                let mut split: Vec<Branch<R, K>> = Vec::new();
                for &m in &b.members[1..] {
                    let mut link = link_before.clone();
                    link.set_scheme(eps[m].config.scheme)?;
                    let tick = link.tick(&u, &x).with_context(|| format!("tick {t}"))?;
                    let mode = usize::from(tick.mode);
                    if mode == chosen {
                        stay.push(m);
                    } else if let Some(other) =
                        split.iter_mut().find(|o| o.stepper.mode_index() == mode)
                    {
                        other.members.push(m);
                    } else {
                        // Its own copy of the period (the world and the
                        // metrics too), from before the first member's.
                        let mut stepper = b.stepper.clone();
                        stepper.apply(&link, &u, tick, |_| {})?;
                        split.push(Branch {
                            stepper,
                            link,
                            user: b.user.clone(),
                            members: vec![m],
                        });
                    }
                }
                b.stepper.apply(&b.link, &u, lead, |_| {})?;
                b.members = stay;
                branches.extend(split);
            }
            let step = b.user.step(b.stepper.outcome().dt);
            let outcome = b.stepper.finish(step);
            ticks += u64::from(outcome.steps) * b.members.len() as u64;
            for &m in &b.members {
                out[m] = Some(outcome.clone());
            }
        }
    }
    TICKS.fetch_add(ticks, Ordering::Relaxed);
    SHARED.fetch_add(shared, Ordering::Relaxed);
    out.into_iter()
        .map(|o| o.ok_or_else(|| anyhow!("an episode was not run")))
        .collect()
}
