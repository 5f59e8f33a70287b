//! # intent-capi: the intent-core controller as a C library
//!
//! A thin C edge over the Rust core: every function checks its pointers,
//! converts plain C structs to the core's validated types, calls the core,
//! and turns each typed error into one distinct [`IntentStatus`]. Nothing
//! here computes anything the core does not: a C firmware linking this
//! library runs the same bits as the Rust firmware and the host studies.
//!
//! ## Shape
//!
//! * [`status`]: the status codes (one per core error, plus the misuses
//!   only C can make) and `intent_status_str()`.
//! * [`types`]: the C structs (`intent_config`, `intent_pose`,
//!   `intent_state`, `intent_output`, `intent_start`, ...) and their exact
//!   conversions to and from the core's types.
//! * [`controller`]: the controller in caller-owned memory, guarded by a
//!   magic word; one init function per robot; the tick.
//! * [`link`]: the control-loop link's and the golden traces' frames.
//! * [`edge`]: the pointer checks all of the above go through.
//!
//! ## Rules at the edge
//!
//! * No allocation: the caller owns every byte (`intent_controller_size()`
//!   bytes at `intent_controller_align()` for a controller).
//! * Every misuse is a status: NULL or misaligned pointers, buffers too
//!   small, enumerations outside their constants, uninitialised controller
//!   memory, non-finite numbers, too many goals or modes. A refused call
//!   writes nothing: the controller, and every output, stay as they were.
//! * f32 is the default API (`intent_*`, what an MCU runs); the `f64`
//!   feature adds the same API in f64 as `intent64_*` with its own types,
//!   and the two controllers' magic words differ, so one precision's memory
//!   is refused by the other's functions.
//!
//! ## What it does not do
//!
//! * No threads or locks: a controller is used by one thread at a time.
//! * No check can tell controller memory that C code overwrote after a
//!   successful init (the magic word only detects memory never
//!   initialised, or initialised by the other precision or another
//!   layout version).
//! * The MICO is the only arm; other DH chains are the Rust API's.

#![no_std]
#![deny(missing_docs)]
// C names: the header's types are the Rust items renamed by cbindgen, but
// the exported functions keep their C names here.
#![allow(non_camel_case_types)]
#![allow(unsafe_code)]

#[cfg(not(target_os = "none"))]
extern crate std;

pub mod controller;
pub mod edge;
pub mod link;
pub mod status;
pub mod types;

use controller::IntentController;
use link::{IntentBoardMessage, IntentHostMessage, IntentTraceMessage};
pub use status::{IntentStatus, intent_status_str};
use types::{IntentConfig, IntentOutput, IntentPose, IntentStart, IntentState};

/// The most goals a controller holds.
pub const INTENT_MAX_GOALS: usize = 8;
/// The most controllable dimensions (SE(3), the MICO's task space).
pub const INTENT_MAX_DIMS: usize = 6;
/// The most control modes in a mode set.
pub const INTENT_MAX_MODES: usize = 16;

// The header's capacities are the core's.
const _: () = assert!(INTENT_MAX_GOALS == intent_core::MAX_GOALS);
const _: () = assert!(INTENT_MAX_DIMS == intent_core::MAX_DIMS);
const _: () = assert!(INTENT_MAX_MODES == intent_core::MAX_MODES);
/// Bytes that hold an f32 controller on every supported target (a bound
/// for static buffers; `intent_controller_size()` is the exact need).
pub const INTENT_CONTROLLER_CAPACITY: usize = 4096;
/// The alignment that suits controller memory on every supported target.
pub const INTENT_CONTROLLER_ALIGN: usize = 8;
/// Bytes that hold an f64 controller on every supported target.
pub const INTENT64_CONTROLLER_CAPACITY: usize = 8192;

const _: () = assert!(controller::size::<f32>() <= INTENT_CONTROLLER_CAPACITY);
const _: () = assert!(controller::size::<f64>() <= INTENT64_CONTROLLER_CAPACITY);
const _: () = assert!(controller::align::<f32>() <= INTENT_CONTROLLER_ALIGN);
const _: () = assert!(controller::align::<f64>() <= INTENT_CONTROLLER_ALIGN);

/// The core never panics; on a bare-metal target there is nothing to
/// report to, so a panic (unreachable) parks the core.
#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

// ---------------------------------------------------------------- f32 API

/// Bytes of memory an f32 controller needs.
#[unsafe(no_mangle)]
pub extern "C" fn intent_controller_size() -> usize {
    controller::size::<f32>()
}

/// The alignment an f32 controller's memory needs.
#[unsafe(no_mangle)]
pub extern "C" fn intent_controller_align() -> usize {
    controller::align::<f32>()
}

/// The paper's point-robot configuration: dt 0.1 s, the DNF (tau 5 s,
/// lambda 1), KL, selection every 4 ticks and no per-tick budget,
/// attractor-only autonomy capped at 0.2, the ramp 1.2/1.4/0.7, user limit
/// 0.2. Every scheme's parameters hold their defaults, so switching
/// `inference.kind` or `scheme` alone gives that scheme's paper values.
#[unsafe(no_mangle)]
pub extern "C" fn intent_config_default() -> IntentConfig<f32> {
    IntentConfig::paper()
}

/// Builds a point robot's controller in `controller` (`size` bytes). The
/// robot's space is `start`'s; `goals` are `n_goals` poses of that space;
/// `modes` are `n_modes` bit sets (bit `k` is dimension `k`, from 0) that
/// together cover the space's dimensions.
///
/// Refused (nothing written): any pointer NULL or misaligned, `size` too
/// small, an enumeration out of range, or any value the core refuses.
///
/// # Safety
/// `controller` must point to `size` writable bytes the library may use
/// until they are re-initialised; `config` and `start` to one value each;
/// `goals` and `modes` to `n_goals` and `n_modes` values (either may be
/// NULL when its count is 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_init_point(
    controller: *mut IntentController,
    size: usize,
    config: *const IntentConfig<f32>,
    goals: *const IntentPose<f32>,
    n_goals: usize,
    modes: *const u8,
    n_modes: usize,
    initial_mode: u8,
    start: *const IntentPose<f32>,
) -> IntentStatus {
    // SAFETY: the contract above.
    let args = unsafe { controller::common(config, goals, n_goals, modes, n_modes, initial_mode) };
    // SAFETY: the contract above.
    match (args, unsafe { edge::input(start) }) {
        (Ok(args), Ok(start)) => controller::init_point(controller, size, args, start),
        (Err(e), _) | (_, Err(e)) => e,
    }
}

/// Builds the Kinova MICO's controller: `goals` are SE(3) poses of the
/// tool, `modes` bit sets over its six task dimensions (x, y, z, then
/// rotation about x, y, z), `joints` the six start angles (rad).
///
/// # Safety
/// As `intent_init_point`, with `joints` pointing to 6 values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_init_mico(
    controller: *mut IntentController,
    size: usize,
    config: *const IntentConfig<f32>,
    goals: *const IntentPose<f32>,
    n_goals: usize,
    modes: *const u8,
    n_modes: usize,
    initial_mode: u8,
    joints: *const f32,
) -> IntentStatus {
    // SAFETY: the contract above.
    let args = unsafe { controller::common(config, goals, n_goals, modes, n_modes, initial_mode) };
    // SAFETY: the contract above.
    match (args, unsafe { edge::array(joints, 6) }) {
        (Ok(args), Ok(q)) => controller::init_mico(controller, size, args, q),
        (Err(e), _) | (_, Err(e)) => e,
    }
}

/// Builds the controller a start message describes (a link's start frame,
/// a golden trace's header).
///
/// # Safety
/// `controller` as for `intent_init_point`; `start` must point to one value.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_init_start(
    controller: *mut IntentController,
    size: usize,
    start: *const IntentStart<f32>,
) -> IntentStatus {
    // SAFETY: the contract above.
    match unsafe { edge::input(start) } {
        Ok(s) => controller::init_start(controller, size, s),
        Err(e) => e,
    }
}

/// One control tick: the user's command `u_h` (`INTENT_MAX_DIMS` values,
/// clamped to the current mode) at robot state `state`; the output goes to
/// `out`. A refused tick changes nothing, `out` included.
///
/// # Safety
/// `controller` must be memory an init function succeeded on (or any
/// memory of at least `intent_controller_size()` bytes, which is then
/// refused); `u_h` must point to `INTENT_MAX_DIMS` values, `state` to one,
/// `out` to writable memory for one.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_tick(
    controller: *mut IntentController,
    u_h: *const f32,
    state: *const IntentState<f32>,
    out: *mut IntentOutput<f32>,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::tick::<f32>(controller, u_h, state, out) }
}

/// Sets the mode by hand (the user's own switch).
///
/// # Safety
/// `controller` as for `intent_tick`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_set_mode(
    controller: *mut IntentController,
    mode: u8,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::set_mode::<f32>(controller, mode) }
}

/// The current mode's index, into `out`.
///
/// # Safety
/// `controller` as for `intent_tick`; `out` must point to one writable byte.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_mode(
    controller: *mut IntentController,
    out: *mut u8,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::mode::<f32>(controller, out) }
}

/// The user pressed the mode button: the controller moves to the next mode
/// cyclically (its index goes to `out`), settles the dimensions of the mode
/// left (read by stall-aware selection) and drops a selection under way.
///
/// # Safety
/// `controller` as for `intent_tick`; `out` must point to one writable byte.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_request_switch(
    controller: *mut IntentController,
    out: *mut u8,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::request_switch::<f32>(controller, out) }
}

/// The settled dimensions (bit `k` for dimension `k`), into `out`.
///
/// # Safety
/// `controller` as for `intent_tick`; `out` must point to one writable byte.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_settled(
    controller: *mut IntentController,
    out: *mut u8,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::settled::<f32>(controller, out) }
}

/// Encodes a host request as one frame (ending in its zero byte) into
/// `out` (`capacity` bytes); its length goes to `written`.
///
/// # Safety
/// `message` must point to one value, `out` to `capacity` writable bytes,
/// `written` to one writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_link_encode_host(
    message: *const IntentHostMessage<f32>,
    out: *mut u8,
    capacity: usize,
    written: *mut usize,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { link::encode_host(message, out, capacity, written) }
}

/// Decodes one host frame (`len` bytes, its zero byte included or not) in
/// place: the bytes are overwritten by the decoding.
///
/// # Safety
/// `frame` must point to `len` writable bytes; `out` to writable memory for
/// one message.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_link_decode_host(
    frame: *mut u8,
    len: usize,
    out: *mut IntentHostMessage<f32>,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { link::decode_host(frame, len, out) }
}

/// Encodes a board answer as one frame into `out`.
///
/// # Safety
/// As `intent_link_encode_host`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_link_encode_board(
    message: *const IntentBoardMessage<f32>,
    out: *mut u8,
    capacity: usize,
    written: *mut usize,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { link::encode_board(message, out, capacity, written) }
}

/// Decodes one board frame in place.
///
/// # Safety
/// As `intent_link_decode_host`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_link_decode_board(
    frame: *mut u8,
    len: usize,
    out: *mut IntentBoardMessage<f32>,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { link::decode_board(frame, len, out) }
}

/// Decodes one golden-trace frame in place.
///
/// # Safety
/// As `intent_link_decode_host`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent_trace_decode(
    frame: *mut u8,
    len: usize,
    out: *mut IntentTraceMessage<f32>,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { link::decode_trace(frame, len, out) }
}

/// The f64 API: the same functions and types as the f32 one, prefixed
/// `intent64_`.
#[cfg(feature = "f64")]
pub mod f64_api;

#[cfg(all(test, feature = "f64"))]
mod tests;
