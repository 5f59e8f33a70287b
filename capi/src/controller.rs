//! The controller in caller-owned memory: size and alignment queries, one
//! init function per robot, the tick, the manual mode switch.
//!
//! The memory holds a [`Slot`]: a magic word naming the precision and the
//! layout version, then the controller. Every call checks the magic first,
//! so memory no init function has written (or the other precision's
//! controller) is `INTENT_STATUS_NOT_INITIALISED`, never read as a
//! controller. An init function builds the whole controller aside and
//! writes the slot only when every check has passed, so a refused init
//! leaves the memory as it was (a controller already there keeps running).

#![allow(unsafe_code)]

use crate::edge::{array, input, output, write};
use crate::status::IntentStatus;
use crate::types::{IntentConfig, IntentOutput, IntentPose, IntentStart, IntentState, mode_set};
use intent_core::trace::{Running, TraceHeader, TraceRobot, TraceState};
use intent_core::{Command, ConfigError, GoalSet, MAX_DIMS, MAX_GOALS, Pose, Real, Space};

/// Opaque controller memory: `intent_controller_size()` bytes aligned to
/// `intent_controller_align()`, owned by the caller (a static array on an
/// MCU). It holds no pointers, so a copy of the bytes is a copy of the
/// controller.
#[derive(Debug)]
pub struct IntentController {
    _opaque: [u8; 0],
}

/// The layout version; part of the magic, so memory written by another
/// version of this library is not mistaken for a controller.
const LAYOUT_VERSION: u32 = 2;

/// A precision's tag in the magic word.
pub trait Precision: Real {
    /// The magic word of a controller of this precision.
    const MAGIC: u32;
}

impl Precision for f32 {
    /// "IC" (intent controller), f32, layout version.
    const MAGIC: u32 = 0x4943_3200 | LAYOUT_VERSION;
}

impl Precision for f64 {
    /// "IC", f64, layout version.
    const MAGIC: u32 = 0x4943_6400 | LAYOUT_VERSION;
}

/// What controller memory holds.
#[repr(C)]
#[derive(Debug)]
pub struct Slot<R: Real> {
    magic: u32,
    running: Running<R>,
}

/// Bytes a controller of precision `R` needs.
pub const fn size<R: Real>() -> usize {
    size_of::<Slot<R>>()
}

/// The alignment controller memory needs.
pub const fn align<R: Real>() -> usize {
    align_of::<Slot<R>>()
}

/// Checks controller memory offered to an init function.
fn memory<R: Real>(c: *mut IntentController, bytes: usize) -> Result<*mut Slot<R>, IntentStatus> {
    if c.is_null() {
        return Err(IntentStatus::NullPointer);
    }
    let slot = c.cast::<Slot<R>>();
    if !slot.is_aligned() {
        return Err(IntentStatus::Misaligned);
    }
    if bytes < size::<R>() {
        return Err(IntentStatus::BufferTooSmall);
    }
    Ok(slot)
}

/// The controller in memory an init function has written.
///
/// # Safety
/// `c`, when not NULL and aligned, must point to at least
/// `intent_controller_size()` readable and writable bytes, not used by
/// anyone else during `'a`.
unsafe fn controller<'a, R: Precision>(
    c: *mut IntentController,
) -> Result<&'a mut Running<R>, IntentStatus> {
    if c.is_null() {
        return Err(IntentStatus::NullPointer);
    }
    let slot = c.cast::<Slot<R>>();
    if !slot.is_aligned() {
        return Err(IntentStatus::Misaligned);
    }
    // SAFETY: aligned and readable (the contract); a volatile read of the
    // first word, whatever it holds, so the compiler assumes nothing of
    // memory C may never have written.
    let magic = unsafe { core::ptr::read_volatile(slot.cast::<u32>()) };
    if magic != R::MAGIC {
        return Err(IntentStatus::NotInitialised);
    }
    // SAFETY: the magic is only ever written, with this precision's value,
    // together with a whole valid `Slot<R>` by `install`; the memory is the
    // caller's alone for `'a`.
    Ok(unsafe { &mut (*slot).running })
}

/// Builds the controller of `header` and, only if that succeeds, writes it
/// into the memory.
fn install<R: Precision>(
    c: *mut IntentController,
    bytes: usize,
    header: TraceHeader<R>,
) -> Result<(), IntentStatus> {
    let slot = memory::<R>(c, bytes)?;
    let running = Running::new(header).map_err(IntentStatus::from)?;
    // SAFETY: `memory` checked non-NULL, alignment and size; the caller
    // gives the memory to the library (its contract). `Slot` has no
    // destructor, so whatever was there is overwritten without a leak.
    unsafe {
        slot.write(Slot {
            magic: R::MAGIC,
            running,
        })
    };
    Ok(())
}

fn status(r: Result<(), IntentStatus>) -> IntentStatus {
    r.err().unwrap_or(IntentStatus::Ok)
}

/// The goals as a core goal set.
fn goal_set<R: Real>(goals: &[IntentPose<R>]) -> Result<GoalSet<R>, IntentStatus> {
    let config = |e| IntentStatus::from(ConfigError::Pose(e));
    if goals.len() > MAX_GOALS {
        return Err(config(intent_core::PoseError::TooManyGoals));
    }
    let mut poses = [Pose::origin(Space::R2); MAX_GOALS];
    for (p, g) in poses.iter_mut().zip(goals) {
        *p = g.core_value()?;
    }
    GoalSet::new(&poses[..goals.len()]).map_err(config)
}

/// Arguments of the init functions shared by every robot.
#[derive(Debug)]
pub struct Common<'a, R> {
    /// The configuration.
    pub config: &'a IntentConfig<R>,
    /// The goals.
    pub goals: &'a [IntentPose<R>],
    /// The modes as bit sets.
    pub modes: &'a [u8],
    /// The initial mode.
    pub initial_mode: u8,
}

/// Reads the shared arguments, bounding the arrays by the core's
/// capacities before they are read.
///
/// # Safety
/// The pointers must satisfy the contract of the exported init functions.
pub unsafe fn common<'a, R>(
    config: *const IntentConfig<R>,
    goals: *const IntentPose<R>,
    n_goals: usize,
    modes: *const u8,
    n_modes: usize,
    initial_mode: u8,
) -> Result<Common<'a, R>, IntentStatus> {
    if n_goals > MAX_GOALS {
        return Err(ConfigError::Pose(intent_core::PoseError::TooManyGoals).into());
    }
    if n_modes > intent_core::MAX_MODES {
        return Err(ConfigError::Mode(intent_core::ModeError::TooManyModes).into());
    }
    // SAFETY: the caller's contract; lengths bounded above.
    unsafe {
        Ok(Common {
            config: input(config)?,
            goals: array(goals, n_goals)?,
            modes: array(modes, n_modes)?,
            initial_mode,
        })
    }
}

/// Builds a point robot's controller.
pub fn init_point<R: Precision>(
    c: *mut IntentController,
    bytes: usize,
    args: Common<'_, R>,
    start: &IntentPose<R>,
) -> IntentStatus {
    status((|| {
        memory::<R>(c, bytes)?;
        let start = start.core_value()?;
        let space = start.space();
        let header = TraceHeader {
            id: 0,
            robot: TraceRobot::Point(space),
            config: args.config.core_value()?,
            goals: goal_set(args.goals)?,
            modes: mode_set(space.n_dims(), args.modes, args.modes.len())?,
            initial_mode: args.initial_mode,
            start: TraceState::Pose(start),
            ticks: 0,
        };
        install(c, bytes, header)
    })())
}

/// Builds the MICO's controller.
pub fn init_mico<R: Precision>(
    c: *mut IntentController,
    bytes: usize,
    args: Common<'_, R>,
    joints: &[R],
) -> IntentStatus {
    status((|| {
        memory::<R>(c, bytes)?;
        let mut q = [R::zero(); 6];
        q.copy_from_slice(joints.get(..6).ok_or(IntentStatus::BufferTooSmall)?);
        let header = TraceHeader {
            id: 0,
            robot: TraceRobot::Mico,
            config: args.config.core_value()?,
            goals: goal_set(args.goals)?,
            modes: mode_set(6, args.modes, args.modes.len())?,
            initial_mode: args.initial_mode,
            start: TraceState::Joints(q),
            ticks: 0,
        };
        install(c, bytes, header)
    })())
}

/// Builds the controller a start message describes.
pub fn init_start<R: Precision>(
    c: *mut IntentController,
    bytes: usize,
    start: &IntentStart<R>,
) -> IntentStatus {
    status((|| {
        memory::<R>(c, bytes)?;
        install(c, bytes, start.core_value()?)
    })())
}

/// One tick.
///
/// # Safety
/// The contract of the exported tick functions.
pub unsafe fn tick<R: Precision>(
    c: *mut IntentController,
    u_h: *const R,
    state: *const IntentState<R>,
    out: *mut IntentOutput<R>,
) -> IntentStatus {
    // SAFETY: the caller's contract, forwarded.
    status(unsafe {
        (|| {
            let running = controller::<R>(c)?;
            let u = array(u_h, MAX_DIMS)?;
            let state = input(state)?.core_value()?;
            let out = output(out)?;
            let result = running.tick(&Command::from_column_slice(u), &state)?;
            write(out, IntentOutput::from_core(&result));
            Ok(())
        })()
    })
}

/// Sets the mode by hand.
///
/// # Safety
/// The contract of the exported functions taking a controller.
pub unsafe fn set_mode<R: Precision>(c: *mut IntentController, mode: u8) -> IntentStatus {
    // SAFETY: the caller's contract, forwarded.
    status(unsafe {
        (|| {
            controller::<R>(c)?
                .set_mode(usize::from(mode))
                .map_err(|_| IntentStatus::ModeOutOfRange)
        })()
    })
}

/// The current mode.
///
/// # Safety
/// The contract of the exported functions taking a controller.
pub unsafe fn mode<R: Precision>(c: *mut IntentController, out: *mut u8) -> IntentStatus {
    // SAFETY: the caller's contract, forwarded.
    status(unsafe {
        (|| {
            let m = controller::<R>(c)?.mode();
            let out = output(out)?;
            write(out, m as u8);
            Ok(())
        })()
    })
}

/// The mode button: the next mode; its index into `out`.
///
/// # Safety
/// The contract of the exported functions taking a controller.
pub unsafe fn request_switch<R: Precision>(c: *mut IntentController, out: *mut u8) -> IntentStatus {
    // SAFETY: the caller's contract, forwarded.
    status(unsafe {
        (|| {
            let running = controller::<R>(c)?;
            let out = output(out)?;
            let next = match running {
                Running::Point(c) => c.request_switch(),
                Running::Arm(c) => c.request_switch(),
            };
            write(out, next as u8);
            Ok(())
        })()
    })
}

/// The settled dimensions, bit `k` for dimension `k`, into `out`.
///
/// # Safety
/// The contract of the exported functions taking a controller.
pub unsafe fn settled<R: Precision>(c: *mut IntentController, out: *mut u8) -> IntentStatus {
    // SAFETY: the caller's contract, forwarded.
    status(unsafe {
        (|| {
            let bits = match controller::<R>(c)? {
                Running::Point(c) => c.settled(),
                Running::Arm(c) => c.settled(),
            };
            let out = output(out)?;
            write(out, bits);
            Ok(())
        })()
    })
}
