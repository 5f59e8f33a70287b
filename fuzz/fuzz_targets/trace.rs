//! Golden-trace decoding: raw bytes through the replayer in both
//! precisions, and the same bytes as the body of a frame with a valid CRC,
//! COBS-framed, so that mutations get past the checksum into postcard's
//! decoding, the types' validation and the replay itself. Nothing panics;
//! a trace that is not a recording never passes.
#![no_main]

use intent_core::frame::crc32;
use libfuzzer_sys::fuzz_target;
use firmware::replay::{Verdict, replay};

fuzz_target!(|data: &[u8]| {
    let mut scratch = [0u8; 2048];
    let _ = replay::<f32>(data, &mut scratch);
    let _ = replay::<f64>(data, &mut scratch);
    // Structured: body ++ crc32(body) as postcard (a varint), COBS-framed
    // with the zero terminator the recorder writes.
    let mut plain = data.to_vec();
    let mut crc = crc32(data);
    loop {
        let byte = (crc & 0x7f) as u8;
        crc >>= 7;
        if crc == 0 {
            plain.push(byte);
            break;
        }
        plain.push(byte | 0x80);
    }
    let mut framed = vec![0u8; plain.len() + plain.len() / 254 + 2];
    let n = postcard::ser_flavors::Cobs::try_new(postcard::ser_flavors::Slice::new(&mut framed))
        .ok()
        .and_then(|mut f| {
            use postcard::ser_flavors::Flavor;
            f.try_extend(&plain).ok()?;
            f.finalize().ok().map(|s| s.len())
        });
    if let Some(n) = n {
        let bytes = &framed[..n];
        for verdict in [
            replay::<f32>(bytes, &mut scratch),
            replay::<f64>(bytes, &mut scratch),
        ] {
            // One frame and no end frame is never a complete, passing trace.
            assert!(!matches!(verdict, Verdict::Pass { runs, .. } if runs > 0));
        }
    }
});
