//! The golden-trace path end to end on the host: the study's recorder writes
//! f32 controller runs, the firmware's replayer (the same code the Cortex-M
//! build runs) recomputes them and must agree bit for bit; corrupt traces are
//! rejected, never accepted.

use firmware::replay::{Verdict, replay};

fn trace() -> (Vec<u8>, u16, u32) {
    let r = host_sim::board::golden::record::<f32>(Some(4), 11, 20).expect("recording works");
    (r.bytes, r.runs, r.ticks)
}

#[test]
fn host_replay_agrees_bit_for_bit() {
    let (bytes, runs, ticks) = trace();
    // 4 spaces x 3 inference schemes x 8 conditions (the 6 selection
    // schemes, GRD-S and ADA-S), and 2 arm tasks x 8, each whole and sliced
    // (2 x 112 = 224), plus 2 spaces x 3 schemes with sampled users (6), plus
    // 4 spaces x KL, GRD-S and ADA-S with the vertex-switching user, whole
    // and sliced (24): 254 runs of 4 ticks each (no run reaches its goal, and
    // no user finishes a mode, in 4 ticks).
    assert_eq!((runs, ticks), (254, 1016));
    let mut scratch = [0u8; 2048];
    assert_eq!(
        replay::<f32>(&bytes, &mut scratch),
        Verdict::Pass { runs, ticks }
    );
    let r = host_sim::board::golden::record::<f64>(Some(3), 11, 20).unwrap();
    let (b64, r64, t64) = (r.bytes, r.runs, r.ticks);
    assert_eq!((r64, t64), (254, 762));
    assert_eq!(
        replay::<f64>(&b64, &mut scratch),
        Verdict::Pass {
            runs: r64,
            ticks: t64
        }
    );
    // A trace of one precision does not replay as the other.
    assert!(!matches!(
        replay::<f64>(&bytes, &mut scratch),
        Verdict::Pass { .. }
    ));
}

#[test]
fn mode_button_presses_replay_bit_for_bit() {
    // Whole trials of the vertex-switching user (KL, GRD-S and ADA-S, 4
    // spaces; 12 runs, 24 with sliced selections too): it presses the mode button whenever its
    // mode is done, and the firmware's replayer presses it at the same
    // points and must land in the recorded modes and outputs.
    for budget in [0, 10] {
        let r = host_sim::board::golden::record_mode_button::<f32>(2018, budget).unwrap();
        assert_eq!(r.runs, if budget == 0 { 12 } else { 24 });
        assert!(r.presses > 0, "the switching user pressed the button");
        let mut scratch = [0u8; 2048];
        assert_eq!(
            replay::<f32>(&r.bytes, &mut scratch),
            Verdict::Pass {
                runs: r.runs,
                ticks: r.ticks
            }
        );
    }
}

#[test]
fn truncated_trace_is_corrupt() {
    let (bytes, _, _) = trace();
    let mut scratch = [0u8; 2048];
    let cut = &bytes[..bytes.len() - 3];
    assert!(matches!(
        replay::<f32>(cut, &mut scratch),
        Verdict::Corrupt { .. }
    ));
}

#[test]
fn flipped_bytes_never_pass() {
    let (bytes, _, _) = trace();
    let mut scratch = [0u8; 2048];
    // Flip one bit at many places: the replay must never report Pass.
    for at in (0..bytes.len()).step_by(97) {
        let mut b = bytes.clone();
        b[at] ^= 0x10;
        let v = replay::<f32>(&b, &mut scratch);
        assert!(
            !matches!(v, Verdict::Pass { .. }),
            "flip at {at} passed: {v:?}"
        );
    }
}

#[test]
fn the_host_and_the_firmware_slice_selections_alike() {
    // `host-sim hil` runs its trials with the budget the firmware is sized
    // for; the two constants must not drift apart.
    assert_eq!(
        host_sim::board::hil::SELECTION_BUDGET,
        firmware::running::SELECTION_BUDGET
    );
}

#[test]
fn recording_is_deterministic() {
    assert_eq!(trace().0, trace().0);
}
