//! Golden-trace decoding: raw bytes through the replayer in both
//! precisions, and the same bytes as the body of a frame with a valid CRC,
//! COBS-framed, so that mutations get past the checksum into postcard's
//! decoding, the types' validation and the replay itself. Nothing panics;
//! a trace that is not a recording never passes.
#![no_main]

use firmware::replay::{Verdict, replay};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut scratch = [0u8; 2048];
    let _ = replay::<f32>(data, &mut scratch);
    let _ = replay::<f64>(data, &mut scratch);
    // Structured: the same bytes as the body of a CRC-valid frame.
    if let Some(bytes) = fuzz_input::crc_framed(data) {
        for verdict in [
            replay::<f32>(&bytes, &mut scratch),
            replay::<f64>(&bytes, &mut scratch),
        ] {
            // One frame and no end frame is never a complete, passing trace.
            assert!(!matches!(verdict, Verdict::Pass { runs, .. } if runs > 0));
        }
    }
});
