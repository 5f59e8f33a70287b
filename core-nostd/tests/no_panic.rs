//! Property tests: no public entry point panics on arbitrary input, including
//! NaN and infinities, and every distribution returned sums to one within
//! `1e-9` (f64) / `1e-5` (f32).

use intent_core::*;
use nalgebra::{Matrix3, Vector2, Vector3};
use proptest::prelude::*;

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -2.0f64..2.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => any::<f64>(),
    ]
}

fn finite() -> impl Strategy<Value = f64> {
    -0.6f64..0.6
}

fn command(values: impl Strategy<Value = f64>) -> impl Strategy<Value = Command<f64>> {
    prop::collection::vec(values, 6).prop_map(|v| Command::from_column_slice(&v))
}

fn pose(space: Space) -> impl Strategy<Value = Pose<f64>> {
    (
        prop::collection::vec(finite(), 3),
        prop::collection::vec(-4.0f64..4.0, 3),
    )
        .prop_map(move |(t, r)| match space {
            Space::R2 => Pose::R2(Vector2::new(t[0], t[1])),
            Space::R3 => Pose::R3(Vector3::new(t[0], t[1], t[2])),
            Space::Se2 => Pose::Se2 {
                position: Vector2::new(t[0], t[1]),
                heading: r[0],
            },
            Space::Se3 => Pose::Se3 {
                position: Vector3::new(t[0], t[1], t[2]),
                rotation: rotation::exp_so3(&Vector3::new(r[0], r[1], r[2])),
            },
        })
}

fn space() -> impl Strategy<Value = Space> {
    prop::sample::select(Space::ALL.to_vec())
}

fn inference() -> impl Strategy<Value = Inference<f64>> {
    prop_oneof![
        Just(Inference::paper_bayes()),
        Just(Inference::paper_dnf()),
        Just(Inference::Directedness),
        Just(Inference::Proximity { radius: 0.5 }),
        Just(Inference::Dnf(DnfParams {
            tau_moving: 10.0,
            tau_idle: 10.0,
            lambda: 200.0,
            proximity_radius: Some(0.17)
        })),
    ]
}

fn sums_to_one(p: &GoalDistribution<f64>) -> bool {
    let s: f64 = p.probabilities().iter().sum();
    (s - 1.0).abs() < 1e-9 && p.probabilities().iter().all(|&x| (0.0..=1.0).contains(&x))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn distribution_constructors_are_total(w in prop::collection::vec(any_f64(), 0..12)) {
        if let Ok(p) = GoalDistribution::from_weights(&w) {
            prop_assert!(sums_to_one(&p));
        }
        if let Ok(p) = GoalDistribution::from_weights_floored(&w, 1e-3) {
            prop_assert!(sums_to_one(&p));
            let _ = (p.entropy_bits(), p.kl_bits(&p), p.argmax(), p.top_two());
        }
    }

    #[test]
    fn f32_distributions_sum_to_one(w in prop::collection::vec(0.0f32..1e30, 1..8)) {
        if let Ok(p) = GoalDistribution::<f32>::from_weights(&w) {
            let s: f32 = p.probabilities().iter().sum();
            prop_assert!((s - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn every_inference_stays_on_the_simplex(
        sp in space(),
        inf in inference(),
        u in command(any_f64()),
        n in 1usize..=8,
        seed_goals in prop::collection::vec(command(finite()), 8),
        dt in prop_oneof![Just(0.1), any_f64()],
    ) {
        let p = GoalDistribution::uniform(n).unwrap();
        let deltas = &seed_goals[..n];
        let q = inf.update(&p, &u, deltas, sp.n_dims(), dt);
        prop_assert!(sums_to_one(&q), "{q:?}");
        // A second step from the result, with a sane command.
        let q2 = inf.update(&q, &Command::repeat(0.2), deltas, sp.n_dims(), 0.1);
        prop_assert!(sums_to_one(&q2));
    }

    #[test]
    fn poses_and_rotations_are_total(u in command(any_f64()), m in prop::collection::vec(any_f64(), 9)) {
        let r = Matrix3::from_column_slice(&m);
        let _ = rotation::log_so3(&r);
        let _ = rotation::orthonormalise(&r);
        let w = Vector3::new(u[0], u[1], u[2]);
        let _ = rotation::exp_so3(&w);
        let p = Pose::Se3 { position: w, rotation: r };
        let _ = p.validate();
        let _ = p.step(&u, 0.1);
        let _ = p.delta_to(&Pose::origin(Space::Se3));
        let _ = real::wrap_angle(u[3]);
    }

    #[test]
    fn controller_never_panics_and_rejections_change_nothing(
        sp in space(),
        inf in inference(),
        scheme in prop::sample::select(vec![
            SelectionScheme::Greedy, SelectionScheme::Entropy, SelectionScheme::EntropyArgmax,
            SelectionScheme::Kl, SelectionScheme::Heuristic, SelectionScheme::Adaptive]),
        goal_poses in prop::collection::vec(pose(Space::R2), 1..=8),
        start_seed in pose(Space::R2),
        inputs in prop::collection::vec((command(any_f64()), any::<bool>()), 1..12),
        budget in prop_oneof![Just(0u32), 1u32..40],
    ) {
        // Re-space the generated R2 poses into `sp` by their coordinates.
        let lift = |p: &Pose<f64>| {
            let t = p.position3();
            match sp {
                Space::R2 => Pose::R2(Vector2::new(t[0], t[1])),
                Space::R3 => Pose::R3(Vector3::new(t[0], t[1], t[0] * t[1])),
                Space::Se2 => Pose::Se2 { position: Vector2::new(t[0], t[1]), heading: t[0] * 5.0 },
                Space::Se3 => Pose::Se3 {
                    position: Vector3::new(t[0], t[1], t[1]),
                    rotation: rotation::exp_so3(&Vector3::new(t[1] * 5.0, t[0], 1.0)),
                },
            }
        };
        let goals: Vec<_> = goal_poses.iter().map(lift).collect();
        let goals = GoalSet::new(&goals).unwrap();
        let start = lift(&start_seed);
        let mut cfg = ControllerConfig::paper(inf, scheme);
        cfg.select_every = 1;
        cfg.selection_budget = budget;
        cfg.selection.horizon_steps = 3;
        cfg.selection.heuristic_long_steps = 4;
        let modes = ModeSet::singles(sp.n_dims()).unwrap();
        let mut c = Controller::new(PointRobot { space: sp }, cfg, goals, modes, 0, &start).unwrap();
        let mut x = start;
        for (u, corrupt_state) in inputs {
            let state = if corrupt_state { Pose::R2(Vector2::new(f64::NAN, 0.0)) } else { x };
            let before = (*c.distribution(), c.mode(), c.ticks(), c.selecting());
            match c.tick(&u, &state) {
                Ok(out) => {
                    prop_assert!(sums_to_one(&out.distribution));
                    prop_assert!(out.command.iter().all(|v| v.is_finite()));
                    prop_assert!((0.0..=1.0).contains(&out.alpha));
                    x = x.step(&out.command, 0.1);
                }
                Err(_) => prop_assert_eq!(before, (*c.distribution(), c.mode(), c.ticks(), c.selecting())),
            }
        }
    }

    #[test]
    fn mode_sets_are_total(n in 0usize..9, bits in prop::collection::vec(any::<u8>(), 0..20)) {
        let modes: Vec<ControlMode> = bits.iter().filter_map(|&b| ControlMode::from_bits(b).ok()).collect();
        if let Ok(set) = ModeSet::new(n, &modes) {
            let mut union = 0u8;
            for m in set.modes() {
                union |= m.bits();
                prop_assert_eq!(m.vertices::<f32>(1.0).count(), 1 << m.len());
            }
            prop_assert_eq!(union, (1u8 << n) - 1);
        }
    }

    #[test]
    fn wire_decoding_is_total(bytes in prop::collection::vec(any::<u8>(), 0..64)) {
        let _ = postcard::from_bytes::<GoalDistribution<f32>>(&bytes);
        let _ = postcard::from_bytes::<ModeSet>(&bytes);
        let _ = postcard::from_bytes::<GoalSet<f32>>(&bytes);
        let _ = postcard::from_bytes::<ControllerConfig<f32>>(&bytes);
        if let Ok(p) = postcard::from_bytes::<GoalDistribution<f32>>(&bytes) {
            let s: f32 = p.probabilities().iter().sum();
            prop_assert!((s - 1.0).abs() < 1e-5);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// From any configuration within the limits, under any twist (NaN and
    /// huge values included), one IK step stays within the position limits,
    /// every joint rate within its speed limit, and nothing is NaN.
    #[test]
    fn arm_steps_never_leave_the_limits(
        q in prop::collection::vec(0.0f64..360.0, 6),
        u in command(any_f64()),
        steps in 1usize..20,
    ) {
        let arm = arm::mico::<f64>();
        let mut x = arm.clamp(&arm::Joints::from_iterator(q.iter().map(|d| d.to_radians())));
        for _ in 0..steps {
            let qd = arm.joint_rates(&x, &u);
            for i in 0..6 {
                prop_assert!(qd[i].is_finite());
                prop_assert!(qd[i].abs() <= arm.limits[i].speed * (1.0 + 1e-12));
            }
            x = arm.step(&x, &u, 0.1);
            prop_assert!(arm.validate(&x).is_ok(), "{x}");
        }
    }
}

// Any finite float, the whole range: proptest's `NORMAL | SUBNORMAL | ZERO`
// classes with both signs.
fn full_f64() -> impl Strategy<Value = f64> {
    use proptest::num::f64 as pf;
    pf::NORMAL | pf::SUBNORMAL | pf::ZERO | pf::NEGATIVE | pf::POSITIVE
}

fn full_f32() -> impl Strategy<Value = f32> {
    use proptest::num::f32 as pf;
    pf::NORMAL | pf::SUBNORMAL | pf::ZERO | pf::NEGATIVE | pf::POSITIVE
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn wrap_angle_lands_in_range_for_every_finite_input(a in full_f64(), b in full_f32()) {
        // (-pi, pi] for every finite input, in both precisions (SPEC §3:
        // SE(2) headings are wrapped angles).
        prop_assume!(a.is_finite() && b.is_finite());
        let pi64 = core::f64::consts::PI;
        let pi32 = core::f32::consts::PI;
        let w = real::wrap_angle(a);
        prop_assert!(w > -pi64 && w <= pi64, "wrap_angle({a:e}) = {w}");
        let v = real::wrap_angle(b);
        prop_assert!(v > -pi32 && v <= pi32, "wrap_angle({b:e}f32) = {v}");
        // Inside the range nothing changes.
        if a > -pi64 && a <= pi64 {
            prop_assert_eq!(w, a);
        }
    }

    #[test]
    fn log_so3_is_finite_and_at_most_pi_for_every_finite_matrix(
        m in prop::collection::vec(full_f64(), 9),
        small in prop::collection::vec(-2.0f64..2.0, 9),
    ) {
        // The doc's promise: never NaN from finite input, angle in [0, pi].
        for entries in [&m, &small] {
            prop_assume!(entries.iter().all(|x| x.is_finite()));
            let r = Matrix3::from_row_slice(entries);
            let w = rotation::log_so3(&r);
            prop_assert!(w.iter().all(|x| x.is_finite()), "{r:?} -> {w:?}");
            prop_assert!(w.norm() <= core::f64::consts::PI + 1e-9, "{r:?} -> {w:?}");
        }
    }
}
