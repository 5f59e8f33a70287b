//! The edge's own tests: the status table is one to one with the core's
//! errors, conversions round-trip exactly, and refused calls write nothing.
//! The C programs in `capi/tests/c/` test the same API from C.

use crate::controller::{self, IntentController};
use crate::link::{IntentBoardKind, IntentBoardMessage, IntentHostKind, IntentHostMessage};
use crate::status::IntentStatus;
use crate::types::{IntentOutput, IntentStart, IntentState};
use crate::*;
use intent_core::frame::FrameError;
use intent_core::link::LinkError;
use intent_core::trace::{TraceHeader, TraceRobot, TraceState};
use intent_core::*;
use nalgebra::{Vector2, Vector3};
use std::collections::HashSet;
use std::format;
use std::string::ToString;
use std::vec::Vec;

/// Every error a board can answer with: each variant of each core error
/// enum, written out so that a new variant fails to compile here only if
/// it is also missing from the status table (whose `From` matches are
/// exhaustive).
fn link_errors() -> Vec<LinkError> {
    use intent_core::pose::ModelError;
    let pose = [
        PoseError::NonFinite,
        PoseError::SpaceMismatch,
        PoseError::NoGoals,
        PoseError::TooManyGoals,
        PoseError::OutOfLimits,
        PoseError::NotARotation,
    ];
    let mut config = Vec::from([
        ConfigError::BadTimeStep,
        ConfigError::BadUserLimit,
        ConfigError::BadRotationLength,
        ConfigError::Mismatch,
        ConfigError::Model(ModelError::NonFinite),
        ConfigError::Model(ModelError::BadParameter),
    ]);
    for e in [
        InferenceError::NonFinite,
        InferenceError::NotPositive,
        InferenceError::OutOfRange,
    ] {
        config.push(ConfigError::Inference(e));
    }
    for e in [
        SelectionError::NonFinite,
        SelectionError::BadSpeed,
        SelectionError::BadHorizon,
        SelectionError::OutOfRange,
        SelectionError::BadSampling,
    ] {
        config.push(ConfigError::Selection(e));
    }
    for e in [
        BlendError::NonFinite,
        BlendError::BadRamp,
        BlendError::NotPositive,
    ] {
        config.push(ConfigError::Blend(e));
    }
    for e in [
        ModeError::EmptyMode,
        ModeError::DimensionOutOfRange,
        ModeError::BadDimensionCount,
        ModeError::NoModes,
        ModeError::TooManyModes,
        ModeError::DoesNotCover,
        ModeError::ModeOutOfRange,
    ] {
        config.push(ConfigError::Mode(e));
    }
    for e in pose {
        config.push(ConfigError::Pose(e));
    }
    for e in [
        DistributionError::Empty,
        DistributionError::TooManyGoals,
        DistributionError::NonFinite,
        DistributionError::Negative,
        DistributionError::ZeroMass,
    ] {
        config.push(ConfigError::Distribution(e));
    }
    let mut all: Vec<LinkError> = config.into_iter().map(LinkError::Config).collect();
    all.push(LinkError::Tick(TickError::NonFiniteCommand));
    all.extend(pose.map(|e| LinkError::Tick(TickError::State(e))));
    all.extend(
        [
            FrameError::Decode,
            FrameError::Checksum,
            FrameError::TooLarge,
        ]
        .map(LinkError::Frame),
    );
    all.push(LinkError::NotStarted);
    all
}

#[test]
fn every_core_error_has_its_own_status_and_maps_back() {
    let errors = link_errors();
    // 35 build errors, 7 tick errors, 3 frame errors, not started.
    assert_eq!(errors.len(), 46);
    let mut seen = HashSet::new();
    for e in &errors {
        let s = IntentStatus::from(*e);
        assert!(seen.insert(s), "{e:?} shares status {s:?}");
        assert_eq!(s.link_error(), Some(*e), "{s:?}");
    }
    // The statuses that are not core errors map to no link error.
    for s in IntentStatus::ALL {
        assert_eq!(s.link_error().is_some(), seen.contains(&s), "{s:?}");
    }
    // 46 core errors + OK + 7 edge misuses.
    assert_eq!(IntentStatus::ALL.len(), 54);
}

#[test]
fn a_core_errors_message_is_the_cores_own_text() {
    for e in link_errors() {
        let s = IntentStatus::from(e);
        let want = match e {
            LinkError::Config(c) => c.to_string(),
            LinkError::Tick(t) => t.to_string(),
            LinkError::Frame(f) => format!("frame: {f}"),
            LinkError::NotStarted => e.to_string(),
        };
        assert_eq!(s.message().to_str().unwrap(), want, "{s:?}");
    }
}

#[test]
fn status_values_are_distinct_and_stable() {
    let values: HashSet<u32> = IntentStatus::ALL.iter().map(|s| *s as u32).collect();
    assert_eq!(values.len(), IntentStatus::ALL.len());
    // The ABI's anchors: these numbers are in the header and never change.
    assert_eq!(IntentStatus::Ok as u32, 0);
    assert_eq!(IntentStatus::ConfigBadTimeStep as u32, 16);
    assert_eq!(IntentStatus::TickNonFiniteCommand as u32, 64);
    assert_eq!(IntentStatus::FrameDecode as u32, 80);
    for s in IntentStatus::ALL {
        assert_eq!(IntentStatus::from_raw(s as u32), Some(s));
    }
    assert_eq!(IntentStatus::from_raw(15), None);
    let unknown = intent_status_str(9999);
    // SAFETY: a static NUL-terminated string.
    let unknown = unsafe { core::ffi::CStr::from_ptr(unknown) };
    assert_eq!(unknown.to_str().unwrap(), "unknown status");
}

fn se3<R: Real>(x: f64, y: f64, z: f64) -> Pose<R> {
    Pose::Se3 {
        position: Vector3::new(R::lit(x), R::lit(y), R::lit(z)),
        rotation: rotation::exp_so3(&Vector3::new(R::lit(0.3), R::lit(-0.2), R::lit(0.1))),
    }
}

/// Headers exercising every variant of every configuration enum.
fn headers<R: Real>() -> Vec<TraceHeader<R>> {
    let l = R::lit;
    let mut out = Vec::new();
    let inferences = [
        Inference::Proximity { radius: l(0.7) },
        Inference::Directedness,
        Inference::paper_bayes(),
        Inference::Bayes(BayesParams {
            likelihood: Likelihood::Boltzmann { beta: l(3.5) },
            mix_uniform: l(0.02),
        }),
        Inference::paper_dnf(),
        Inference::Dnf(DnfParams {
            tau_moving: l(4.0),
            tau_idle: l(100.0),
            lambda: l(120.0),
            proximity_radius: Some(l(0.17)),
        }),
    ];
    for (i, inference) in inferences.into_iter().enumerate() {
        let scheme = SelectionScheme::ALL[i % 6];
        let mut config = ControllerConfig::paper(inference, scheme);
        config.autonomy.repeller_mu = (i % 2 == 0).then_some(l(1000.0));
        config.selection.greedy_normalised = i % 3 == 0;
        config.selection.adaptive_metric = [
            InformationMetric::Entropy,
            InformationMetric::Kl,
            InformationMetric::Heuristic,
        ][i % 3];
        if i == 2 {
            config.selection.projection = ProjectionCommands::SampledUser {
                kappa: l(20.0),
                samples_per_goal: 5,
                horizon_steps: 40,
            };
        }
        config.sampling_seed = 0xDEAD_BEEF_0000 + i as u64;
        config.selection.stall_aware = i % 2 == 1;
        config.rotation_length = l(0.2);
        config.selection_budget = 10;
        let (robot, goals, start, modes) = match i % 3 {
            0 => (
                TraceRobot::Point(Space::Se2),
                GoalSet::new(&[
                    Pose::Se2 {
                        position: Vector2::new(l(0.4), l(-0.1)),
                        heading: l(1.0),
                    },
                    Pose::Se2 {
                        position: Vector2::new(l(-0.2), l(0.3)),
                        heading: l(-2.5),
                    },
                ])
                .unwrap(),
                TraceState::Pose(Pose::Se2 {
                    position: Vector2::new(l(0.0), l(0.0)),
                    heading: l(0.5),
                }),
                ModeSet::new(
                    3,
                    &[
                        ControlMode::from_dims(&[0, 1]).unwrap(),
                        ControlMode::single(2).unwrap(),
                    ],
                )
                .unwrap(),
            ),
            1 => (
                TraceRobot::Point(Space::Se3),
                GoalSet::new(&[se3(0.3, 0.1, 0.2), se3(-0.2, 0.4, 0.0), se3(0.1, -0.3, 0.5)])
                    .unwrap(),
                TraceState::Pose(se3(0.0, 0.0, 0.0)),
                ModeSet::singles(6).unwrap(),
            ),
            _ => (
                TraceRobot::Mico,
                GoalSet::new(&[se3(0.3, -0.3, 0.3), se3(0.2, -0.4, 0.2)]).unwrap(),
                TraceState::Joints(
                    [275.0f64, 167.0, 57.0, 241.0, 83.0, 75.0].map(|d| l(d.to_radians())),
                ),
                ModeSet::singles(6).unwrap(),
            ),
        };
        out.push(TraceHeader {
            id: i as u16,
            robot,
            config,
            goals,
            modes,
            initial_mode: 1,
            start,
            ticks: 7,
        });
    }
    out
}

#[test]
fn a_header_converted_to_c_and_back_is_the_same_header() {
    for h in headers::<f64>() {
        let c = IntentStart::from_core(&h);
        assert_eq!(c.core_value().unwrap(), h, "header {}", h.id);
    }
    for h in headers::<f32>() {
        assert_eq!(IntentStart::from_core(&h).core_value().unwrap(), h);
    }
}

/// Controller memory: 8-byte aligned words.
fn memory(words: usize) -> Vec<u64> {
    std::vec![0x5A5A_5A5A_5A5A_5A5Au64; words]
}

fn as_controller(m: &mut [u64]) -> *mut IntentController {
    m.as_mut_ptr().cast()
}

fn bytes_of(m: &[u64]) -> Vec<u8> {
    m.iter().flat_map(|w| w.to_le_bytes()).collect()
}

#[test]
fn a_refused_init_writes_nothing_and_a_controller_survives_it() {
    let words = controller::size::<f64>().div_ceil(8);
    let mut m = memory(words);
    let h = &headers::<f64>()[1];
    let good = IntentStart::from_core(h);
    let before = bytes_of(&m);
    // A NaN goal: refused, memory untouched.
    let mut bad = good;
    bad.goals[1].position[0] = f64::NAN;
    // SAFETY: `m` is `words * 8` writable, aligned bytes.
    let s = unsafe { f64_api::intent64_init_start(as_controller(&mut m), words * 8, &bad) };
    assert_eq!(s, IntentStatus::ConfigPoseNonFinite);
    assert_eq!(bytes_of(&m), before);
    // Too small by one byte.
    // SAFETY: as above.
    let s = unsafe {
        f64_api::intent64_init_start(as_controller(&mut m), controller::size::<f64>() - 1, &good)
    };
    assert_eq!(s, IntentStatus::BufferTooSmall);
    assert_eq!(bytes_of(&m), before);
    // Never initialised: the tick refuses it.
    let state = IntentState::from_core(&h.start);
    let u = [0.0f64; 6];
    let mut out = core::mem::MaybeUninit::<IntentOutput<f64>>::zeroed();
    // SAFETY: as above; `out` is writable.
    let s = unsafe {
        f64_api::intent64_tick(as_controller(&mut m), u.as_ptr(), &state, out.as_mut_ptr())
    };
    assert_eq!(s, IntentStatus::NotInitialised);
    // A good init, then a refused one: the first controller is still there.
    // SAFETY: as above.
    let s = unsafe { f64_api::intent64_init_start(as_controller(&mut m), words * 8, &good) };
    assert_eq!(s, IntentStatus::Ok);
    let built = bytes_of(&m);
    // SAFETY: as above.
    let s = unsafe { f64_api::intent64_init_start(as_controller(&mut m), words * 8, &bad) };
    assert_eq!(s, IntentStatus::ConfigPoseNonFinite);
    assert_eq!(bytes_of(&m), built);
    // The f32 API does not take the f64 controller.
    // SAFETY: as above.
    let s = unsafe { intent_set_mode(as_controller(&mut m), 0) };
    assert_eq!(s, IntentStatus::NotInitialised);
    // Misaligned memory.
    // SAFETY: one byte past an aligned start, inside the same allocation.
    let odd = unsafe { as_controller(&mut m).cast::<u8>().add(1) }.cast();
    // SAFETY: as above.
    let s = unsafe { f64_api::intent64_init_start(odd, words * 8 - 1, &good) };
    assert_eq!(s, IntentStatus::Misaligned);
    assert_eq!(bytes_of(&m), built);
}

#[test]
fn a_tick_through_the_c_api_is_the_cores_tick_bit_for_bit() {
    for h in headers::<f64>() {
        let mut core = trace::Running::new(h.clone()).unwrap();
        let words = controller::size::<f64>().div_ceil(8);
        let mut m = memory(words);
        let start = IntentStart::from_core(&h);
        // SAFETY: aligned, writable, large enough.
        let s = unsafe { f64_api::intent64_init_start(as_controller(&mut m), words * 8, &start) };
        assert_eq!(s, IntentStatus::Ok, "header {}", h.id);
        for t in 0..12 {
            let mut u = Command::<f64>::zeros();
            u[t % 6] = if t % 2 == 0 { 0.2 } else { -0.15 };
            let want = core.tick(&u, &h.start).unwrap();
            let state = IntentState::from_core(&h.start);
            let mut out = core::mem::MaybeUninit::<IntentOutput<f64>>::zeroed();
            // SAFETY: as above; `out` is writable.
            let s = unsafe {
                f64_api::intent64_tick(as_controller(&mut m), u.as_ptr(), &state, out.as_mut_ptr())
            };
            assert_eq!(s, IntentStatus::Ok);
            // SAFETY: written by the successful tick.
            let got = unsafe { out.assume_init() };
            assert_eq!(got, IntentOutput::from_core(&want));
            assert_eq!(got.core_value().unwrap(), want);
        }
        // A NaN command is refused and changes nothing: the next tick
        // still agrees with the core's.
        let u = [f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0];
        let state = IntentState::from_core(&h.start);
        let mut out = core::mem::MaybeUninit::<IntentOutput<f64>>::zeroed();
        let before = bytes_of(&m);
        // SAFETY: as above.
        let s = unsafe {
            f64_api::intent64_tick(as_controller(&mut m), u.as_ptr(), &state, out.as_mut_ptr())
        };
        assert_eq!(s, IntentStatus::TickNonFiniteCommand);
        assert_eq!(bytes_of(&m), before);
    }
}

#[test]
fn link_messages_round_trip_through_the_c_structs() {
    let h = headers::<f64>()[0].clone();
    let mut host = IntentHostMessage {
        kind: IntentHostKind::Start as u32,
        start: IntentStart::from_core(&h),
        user: [0.2, -0.1, 0.0, 0.0, 0.0, 0.0],
        state: IntentState::from_core(&h.start),
    };
    for kind in [
        IntentHostKind::Start,
        IntentHostKind::Tick,
        IntentHostKind::Switch,
    ] {
        host.kind = kind as u32;
        let mut buf = [0u8; 2048];
        let mut n = 0usize;
        // SAFETY: valid pointers and sizes.
        let s = unsafe {
            f64_api::intent64_link_encode_host(&host, buf.as_mut_ptr(), buf.len(), &mut n)
        };
        assert_eq!(s, IntentStatus::Ok);
        let mut back = core::mem::MaybeUninit::<IntentHostMessage<f64>>::zeroed();
        // SAFETY: as above.
        let s =
            unsafe { f64_api::intent64_link_decode_host(buf.as_mut_ptr(), n, back.as_mut_ptr()) };
        assert_eq!(s, IntentStatus::Ok);
        // SAFETY: written by the successful decode.
        let back = unsafe { back.assume_init() };
        assert_eq!(back.kind, kind as u32);
        match kind {
            IntentHostKind::Start => assert_eq!(back.start, host.start),
            // The mode button carries nothing but its kind.
            IntentHostKind::Switch => {}
            _ => assert_eq!((back.user, back.state), (host.user, host.state)),
        }
    }
    // Every link error survives an error frame.
    for e in link_errors() {
        let board = IntentBoardMessage::<f32> {
            kind: IntentBoardKind::Error as u32,
            id: 0,
            output: IntentOutput {
                command: [0.0; 6],
                mode: 0,
                mode_changed: 0,
                goal: 0,
                n_goals: 1,
                alpha: 0.0,
                distribution: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            },
            error: IntentStatus::from(e) as u32,
            report: Default::default(),
            mode: 0,
        };
        let (mut buf, mut n) = ([0u8; 256], 0usize);
        // SAFETY: valid pointers and sizes.
        let s = unsafe { intent_link_encode_board(&board, buf.as_mut_ptr(), buf.len(), &mut n) };
        assert_eq!(s, IntentStatus::Ok);
        // The same bytes the Rust firmware sends.
        let rust = intent_core::link::BoardFrame::<f32>::Error(e);
        let (mut plain, mut frame) = ([0u8; 256], [0u8; 256]);
        let want = frame::encode_frame(&rust, &mut plain, &mut frame).unwrap();
        assert_eq!(&buf[..n], &want[..]);
        let mut back = core::mem::MaybeUninit::<IntentBoardMessage<f32>>::zeroed();
        // SAFETY: as above.
        let s = unsafe { intent_link_decode_board(buf.as_mut_ptr(), n, back.as_mut_ptr()) };
        assert_eq!(s, IntentStatus::Ok);
        // SAFETY: written by the successful decode.
        assert_eq!(unsafe { back.assume_init() }.error, board.error);
    }
}

#[test]
fn enum_and_flag_fields_outside_their_constants_are_refused() {
    let good = IntentStart::from_core(&headers::<f64>()[0]);
    let cases: [fn(&mut IntentStart<f64>); 8] = [
        |s| s.robot = 5,
        |s| s.config.scheme = 6,
        |s| s.config.inference.kind = 4,
        |s| s.config.selection.projection = 2,
        |s| s.config.selection.adaptive_metric = 3,
        |s| s.config.repellers = 2,
        |s| s.start.kind = 2,
        |s| s.goals[0].space = 4,
    ];
    for (i, f) in cases.iter().enumerate() {
        let mut s = good;
        f(&mut s);
        assert_eq!(s.core_value(), Err(IntentStatus::BadEnum), "case {i}");
    }
    let mut s = good;
    s.config.inference.kind = 2;
    s.config.inference.likelihood = 2;
    assert_eq!(s.core_value(), Err(IntentStatus::BadEnum));
}

#[test]
fn the_default_config_is_the_papers() {
    let c = intent_config_default();
    let want = ControllerConfig::<f32>::paper(Inference::paper_dnf(), SelectionScheme::Kl);
    assert_eq!(c.core_value().unwrap(), want);
    // Switching the kind alone gives that scheme's paper values.
    let mut b = c;
    b.inference.kind = types::IntentInferenceKind::Bayes as u32;
    assert_eq!(
        b.core_value().unwrap().inference,
        Inference::<f32>::paper_bayes()
    );
}

#[test]
fn the_documented_example_frame_is_what_the_core_sends() {
    // docs/link-protocol.md, "A worked example": the f32 tick request of an
    // R2 robot at the origin whose user pushes +0.2 along x.
    let mut user = Command::<f32>::zeros();
    user[0] = 0.2;
    let tick = intent_core::link::HostFrame::Tick {
        user,
        state: TraceState::Pose(Pose::R2(Vector2::new(0.0, 0.0))),
    };
    let plain = postcard::to_allocvec(&tick).unwrap();
    let mut want = std::vec![0x01];
    want.extend(0.2f32.to_le_bytes());
    want.extend([0u8; 20]);
    want.extend([0x00, 0x00]);
    want.extend([0u8; 8]);
    assert_eq!(plain, want);
    // Python's zlib.crc32 of the same 35 bytes.
    assert_eq!(frame::crc32(&plain), 0xAEFD_857A);
    let (mut scratch, mut out) = ([0u8; 128], [0u8; 128]);
    let frame = frame::encode_frame(&tick, &mut scratch, &mut out).unwrap();
    // The message, the CRC as a varint (FA 8A F6 F7 0A), COBS-stuffed: each
    // zero replaced by the distance to the next, then the frame's one zero.
    let mut cobs = std::vec![0x06, 0x01, 0xCD, 0xCC, 0x4C, 0x3E];
    cobs.extend([0x01; 29]);
    cobs.extend([0x06, 0xFA, 0x8A, 0xF6, 0xF7, 0x0A, 0x00]);
    assert_eq!(frame, &cobs[..]);
    // An SE(3) rotation travels column by column.
    let r = nalgebra::Matrix3::new(1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
    let bytes = postcard::to_allocvec(&r).unwrap();
    let columns: Vec<u8> = [1.0f32, 4.0, 7.0, 2.0, 5.0, 8.0, 3.0, 6.0, 9.0]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    assert_eq!(bytes, columns);
}
