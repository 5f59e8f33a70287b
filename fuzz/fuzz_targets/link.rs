//! The control loop's link: raw bytes, split into frames at their zero
//! bytes as the board's UART collects them, answered by a session; and the
//! same bytes as the body of a frame with a valid CRC, so that mutations
//! reach postcard's decoding, the types' validation and the controller.
//! Nothing panics; every frame gets exactly one answer; an output never
//! (nor a mode-button answer) comes before a run has started.
#![no_main]

use firmware::session::Session;
use intent_core::frame::FrameBuffer;
use intent_core::link::BoardFrame;
use libfuzzer_sys::fuzz_target;

fn answer_all(bytes: &[u8]) {
    let mut s = Session::<f32>::new();
    let mut buffer = FrameBuffer::<1024>::new();
    let (mut frames, mut started) = (0u32, false);
    for &b in bytes {
        if let Some(f) = buffer.push(b) {
            frames += 1;
            match s.answer(f) {
                BoardFrame::Started { .. } => started = true,
                BoardFrame::Output(_) => assert!(started, "an output before any start"),
                BoardFrame::Switched { .. } => assert!(started, "a mode switch before any start"),
                BoardFrame::Error(_) | BoardFrame::Report(_) => {}
            }
        }
    }
    let BoardFrame::Report(r) = s.report_answer() else {
        unreachable!()
    };
    assert!(r.ticks + r.rejected <= frames);
}

fuzz_target!(|data: &[u8]| {
    answer_all(data);
    // Structured: the same bytes as the body of a CRC-valid frame.
    if let Some(bytes) = fuzz_input::crc_framed(data) {
        answer_all(&bytes);
    }
});
