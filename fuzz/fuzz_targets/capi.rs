//! The C API's entry points with raw bytes as their arguments, as a careless
//! C caller would pass them: each step picks a function, fills its structs
//! from the fuzzer's bytes (any bit pattern: every field is an integer or a
//! float), and passes each pointer as NULL, valid, or misaligned (controller
//! memory starts as garbage without the magic word). Nothing
//! crashes; a refused call leaves the controller memory and every output
//! buffer as they were; no call writes past a buffer (guard bytes after
//! each stay intact).
#![no_main]

use fuzz_input::Input;
use intent_capi::controller::IntentController;
use intent_capi::link::{IntentBoardMessage, IntentHostMessage, IntentTraceMessage};
use intent_capi::types::{IntentConfig, IntentOutput, IntentPose, IntentStart, IntentState};
use intent_capi::*;
use libfuzzer_sys::fuzz_target;
use std::mem::{MaybeUninit, size_of};

/// Bytes after every buffer that no call may touch.
const GUARD: usize = 64;
const GUARD_BYTE: u8 = 0xA5;

/// An 8-aligned byte buffer of `n` bytes plus the guard.
struct Buffer {
    words: Vec<u64>,
    n: usize,
}

impl Buffer {
    fn new(n: usize, fill: &mut Input<'_>) -> Self {
        let mut b = Self {
            words: vec![0; (n + GUARD + 1).div_ceil(8) + 1],
            n,
        };
        let bytes = b.bytes_mut();
        for (i, x) in bytes.iter_mut().enumerate() {
            *x = if i < n { fill.u8() } else { GUARD_BYTE };
        }
        b
    }
    fn bytes_mut(&mut self) -> &mut [u8] {
        // SAFETY: the words are plain memory; u8 has no alignment needs.
        unsafe {
            std::slice::from_raw_parts_mut(self.words.as_mut_ptr().cast::<u8>(), self.words.len() * 8)
        }
    }
    fn snapshot(&mut self) -> Vec<u8> {
        self.bytes_mut().to_vec()
    }
    fn guard_intact(&mut self) -> bool {
        let n = self.n;
        self.bytes_mut()[n..n + GUARD].iter().all(|&b| b == GUARD_BYTE)
    }
    /// A pointer into the buffer, aligned or one byte off, or NULL.
    fn ptr(&mut self, how: u8) -> *mut u8 {
        match how % 8 {
            0 => std::ptr::null_mut(),
            1 => self.bytes_mut().as_mut_ptr().wrapping_add(1),
            _ => self.bytes_mut().as_mut_ptr(),
        }
    }
}

/// A struct filled with fuzzer bytes.
fn filled<T: Copy>(input: &mut Input<'_>) -> T {
    let mut v = MaybeUninit::<T>::uninit();
    let p = v.as_mut_ptr().cast::<u8>();
    for i in 0..size_of::<T>() {
        // SAFETY: within the value's bytes.
        unsafe { p.add(i).write(input.u8()) };
    }
    // SAFETY: every byte written; every field of the C structs accepts any
    // bit pattern.
    unsafe { v.assume_init() }
}

/// Keeps a selection's cost small (a horizon of 1000 steps with 16 modes is
/// seconds a tick under the sanitizer): horizons above 60 are wrapped, so
/// 0 and inverted horizons still reach the checks.
fn bounded(mut c: IntentConfig<f32>) -> IntentConfig<f32> {
    let s = &mut c.selection;
    for h in [&mut s.horizon_steps, &mut s.heuristic_long_steps, &mut s.sampled_horizon_steps] {
        if *h > 60 {
            *h %= 61;
        }
    }
    c
}

/// A plausible start: the default configuration, R2 goals and modes, so
/// that mutations of single fields reach the core's checks.
fn plausible_start(input: &mut Input<'_>) -> IntentStart<f32> {
    let mut s: IntentStart<f32> = filled(input);
    if input.u8() % 2 == 0 {
        s.config = intent_config_default();
        s.robot = u32::from(input.u8() % 6);
        s.n_goals = input.u8() % 10;
        s.n_modes = input.u8() % 18;
        s.n_dims = input.u8() % 8;
        s.start.kind = u32::from(input.u8() % 3);
        s.start.pose.space = u32::from(input.u8() % 5);
        for g in &mut s.goals {
            g.space = s.start.pose.space;
        }
    }
    s.config = bounded(s.config);
    s
}

fuzz_target!(|data: &[u8]| {
    let mut input = Input::new(data);
    let size = intent_controller_size();
    // Garbage memory, but never a forged magic word: memory that holds the
    // magic is by contract a controller an init wrote (the API documents
    // that it cannot tell C code's later overwrites from a controller).
    let mut memory = Buffer::new(size, &mut input);
    memory.bytes_mut()[..4].copy_from_slice(&[0xDE, 0xAD, 0xBE, 0xEF]);
    while !input.done() {
        let op = input.u8() % 12;
        let how = input.u8();
        let before = memory.snapshot();
        let controller = memory.ptr(how).cast::<IntentController>();
        let bytes = match input.u8() % 4 {
            0 => size - 1,
            _ => size,
        };
        let mut out = Buffer::new(size_of::<IntentTraceMessage<f32>>().max(2048), &mut input);
        let out_before = out.snapshot();
        let out_ptr = out.ptr(input.u8());
        let status = match op {
            0 | 1 => {
                let start = plausible_start(&mut input);
                // SAFETY: the pointers are NULL, misaligned, or point into
                // buffers of the sizes passed.
                unsafe { intent_init_start(controller, bytes, &start) }
            }
            2 => {
                let config: IntentConfig<f32> = if input.u8() % 2 == 0 {
                    intent_config_default()
                } else {
                    bounded(filled(&mut input))
                };
                let goals: [IntentPose<f32>; 9] = filled(&mut input);
                let modes: [u8; 17] = filled(&mut input);
                let start: IntentPose<f32> = filled(&mut input);
                let n_goals = usize::from(input.u8() % 10);
                let n_modes = usize::from(input.u8() % 18);
                // SAFETY: as above; the arrays hold at least the counts.
                unsafe {
                    intent_init_point(
                        controller,
                        bytes,
                        &config,
                        goals.as_ptr(),
                        n_goals,
                        modes.as_ptr(),
                        n_modes,
                        input.u8(),
                        &start,
                    )
                }
            }
            3 => {
                let config = intent_config_default();
                let goals: [IntentPose<f32>; 9] = filled(&mut input);
                let joints: [f32; 6] = filled(&mut input);
                let modes = [1u8, 2, 4, 8, 16, 32];
                // SAFETY: as above.
                unsafe {
                    intent_init_mico(
                        controller,
                        bytes,
                        &config,
                        goals.as_ptr(),
                        usize::from(input.u8() % 10),
                        modes.as_ptr(),
                        6,
                        input.u8() % 7,
                        joints.as_ptr(),
                    )
                }
            }
            4..=6 => {
                let u: [f32; 6] = filled(&mut input);
                let state: IntentState<f32> = filled(&mut input);
                // SAFETY: as above; `out` holds an output.
                unsafe { intent_tick(controller, u.as_ptr(), &state, out_ptr.cast::<IntentOutput<f32>>()) }
            }
            7 => {
                // SAFETY: as above.
                unsafe { intent_set_mode(controller, input.u8()) }
            }
            8 => {
                let m: IntentHostMessage<f32> = filled(&mut input);
                let cap = usize::from(input.u16()) % 2048;
                let mut written = 0usize;
                // SAFETY: `out` holds `cap` bytes.
                unsafe { intent_link_encode_host(&m, out_ptr, cap, &mut written) }
            }
            9 => {
                let m: IntentBoardMessage<f32> = filled(&mut input);
                let cap = usize::from(input.u16()) % 2048;
                let mut written = 0usize;
                // SAFETY: as above.
                unsafe { intent_link_encode_board(&m, out_ptr, cap, &mut written) }
            }
            _ => {
                let n = usize::from(input.u16()) % 1024;
                let mut frame: Vec<u8> = (0..n).map(|_| input.u8()).collect();
                let p = if how % 8 == 0 { std::ptr::null_mut() } else { frame.as_mut_ptr() };
                // SAFETY: `frame` holds `n` bytes; `out` a message.
                unsafe {
                    match op {
                        10 => intent_link_decode_host(p, n, out_ptr.cast::<IntentHostMessage<f32>>()),
                        _ => intent_trace_decode(p, n, out_ptr.cast::<IntentTraceMessage<f32>>()),
                    }
                }
            }
        };
        assert!(memory.guard_intact(), "a call wrote past the controller memory");
        assert!(out.guard_intact(), "a call wrote past an output buffer");
        if status != IntentStatus::Ok {
            if matches!(op, 0..=7) {
                assert_eq!(memory.snapshot(), before, "refused call {op} ({status:?}) changed the controller");
            }
            assert_eq!(out.snapshot(), out_before, "refused call {op} ({status:?}) wrote its output");
        }
        // Every status has a message.
        // SAFETY: a static NUL-terminated string.
        assert!(!unsafe { std::ffi::CStr::from_ptr(intent_status_str(status as u32)) }
            .to_bytes()
            .is_empty());
    }
});
