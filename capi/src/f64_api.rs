//! The f64 API: every function of the f32 API, in f64, prefixed
//! `intent64_` and over its own types (`intent64_config`, ...). Its
//! controllers carry their own magic word, so memory of one precision is
//! refused by the other's functions.

use crate::controller::{self, IntentController};
use crate::edge;
use crate::link::{self, IntentBoardMessage, IntentHostMessage, IntentTraceMessage};
use crate::status::IntentStatus;
use crate::types::{IntentConfig, IntentOutput, IntentPose, IntentStart, IntentState};

/// Bytes of memory an f64 controller needs.
#[unsafe(no_mangle)]
pub extern "C" fn intent64_controller_size() -> usize {
    controller::size::<f64>()
}

/// The alignment an f64 controller's memory needs.
#[unsafe(no_mangle)]
pub extern "C" fn intent64_controller_align() -> usize {
    controller::align::<f64>()
}

/// The paper's point-robot configuration: dt 0.1 s, the DNF (tau 5 s,
/// lambda 1), KL, selection every 4 ticks and no per-tick budget,
/// attractor-only autonomy capped at 0.2, the ramp 1.2/1.4/0.7, user limit
/// 0.2. Every scheme's parameters hold their defaults, so switching
/// `inference.kind` or `scheme` alone gives that scheme's paper values.
#[unsafe(no_mangle)]
pub extern "C" fn intent64_config_default() -> IntentConfig<f64> {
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
pub unsafe extern "C" fn intent64_init_point(
    controller: *mut IntentController,
    size: usize,
    config: *const IntentConfig<f64>,
    goals: *const IntentPose<f64>,
    n_goals: usize,
    modes: *const u8,
    n_modes: usize,
    initial_mode: u8,
    start: *const IntentPose<f64>,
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
/// As `intent64_init_point`, with `joints` pointing to 6 values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_init_mico(
    controller: *mut IntentController,
    size: usize,
    config: *const IntentConfig<f64>,
    goals: *const IntentPose<f64>,
    n_goals: usize,
    modes: *const u8,
    n_modes: usize,
    initial_mode: u8,
    joints: *const f64,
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
/// `controller` as for `intent64_init_point`; `start` must point to one value.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_init_start(
    controller: *mut IntentController,
    size: usize,
    start: *const IntentStart<f64>,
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
/// memory of at least `intent64_controller_size()` bytes, which is then
/// refused); `u_h` must point to `INTENT_MAX_DIMS` values, `state` to one,
/// `out` to writable memory for one.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_tick(
    controller: *mut IntentController,
    u_h: *const f64,
    state: *const IntentState<f64>,
    out: *mut IntentOutput<f64>,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::tick::<f64>(controller, u_h, state, out) }
}

/// Sets the mode by hand (the user's own switch).
///
/// # Safety
/// `controller` as for `intent64_tick`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_set_mode(
    controller: *mut IntentController,
    mode: u8,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::set_mode::<f64>(controller, mode) }
}

/// The current mode's index, into `out`.
///
/// # Safety
/// `controller` as for `intent64_tick`; `out` must point to one writable byte.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_mode(
    controller: *mut IntentController,
    out: *mut u8,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::mode::<f64>(controller, out) }
}

/// The user pressed the mode button: the controller moves to the next mode
/// cyclically (its index goes to `out`), settles the dimensions of the mode
/// left (read by stall-aware selection) and drops a selection under way.
///
/// # Safety
/// `controller` as for `intent64_tick`; `out` must point to one writable byte.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_request_switch(
    controller: *mut IntentController,
    out: *mut u8,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::request_switch::<f64>(controller, out) }
}

/// The settled dimensions (bit `k` for dimension `k`), into `out`.
///
/// # Safety
/// `controller` as for `intent64_tick`; `out` must point to one writable byte.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_settled(
    controller: *mut IntentController,
    out: *mut u8,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { controller::settled::<f64>(controller, out) }
}

/// Encodes a host request as one frame (ending in its zero byte) into
/// `out` (`capacity` bytes); its length goes to `written`.
///
/// # Safety
/// `message` must point to one value, `out` to `capacity` writable bytes,
/// `written` to one writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_link_encode_host(
    message: *const IntentHostMessage<f64>,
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
pub unsafe extern "C" fn intent64_link_decode_host(
    frame: *mut u8,
    len: usize,
    out: *mut IntentHostMessage<f64>,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { link::decode_host(frame, len, out) }
}

/// Encodes a board answer as one frame into `out`.
///
/// # Safety
/// As `intent64_link_encode_host`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_link_encode_board(
    message: *const IntentBoardMessage<f64>,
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
/// As `intent64_link_decode_host`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_link_decode_board(
    frame: *mut u8,
    len: usize,
    out: *mut IntentBoardMessage<f64>,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { link::decode_board(frame, len, out) }
}

/// Decodes one golden-trace frame in place.
///
/// # Safety
/// As `intent64_link_decode_host`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn intent64_trace_decode(
    frame: *mut u8,
    len: usize,
    out: *mut IntentTraceMessage<f64>,
) -> IntentStatus {
    // SAFETY: the contract above.
    unsafe { link::decode_trace(frame, len, out) }
}
