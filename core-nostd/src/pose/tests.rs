use super::*;
use crate::rotation::exp_so3;
use crate::{Command, MAX_DIMS, MAX_GOALS};
use nalgebra::{Matrix3, Vector2, Vector3};

#[test]
fn se3_step_then_delta_points_back() {
    let start = Pose::<f64>::Se3 {
        position: Vector3::new(0.1, 0.2, 0.3),
        rotation: Matrix3::identity(),
    };
    let mut u = Command::<f64>::zeros();
    u[5] = 0.5; // yaw rate
    u[0] = 0.2;
    let moved = start.step(&u, 1.0);
    // The delta from the moved pose back to the start is minus the motion.
    let d = moved.delta_to(&start).unwrap();
    assert!((d[0] + 0.2).abs() < 1e-15);
    assert!((d[5] + 0.5).abs() < 1e-12);
    assert!(d[3].abs() < 1e-12 && d[4].abs() < 1e-12);
}

#[test]
fn cached_deltas_equal_fresh_ones_bit_for_bit() {
    let r = |w: [f64; 3]| exp_so3(&Vector3::new(w[0], w[1], w[2]));
    let goals = GoalSet::new(&[
        Pose::Se3 {
            position: Vector3::new(0.3, 0.1, 0.0),
            rotation: r([0.1, 0.2, 0.3]),
        },
        Pose::Se3 {
            position: Vector3::new(-0.2, 0.4, 0.1),
            rotation: r([2.0, -1.0, 0.5]),
        },
    ])
    .unwrap();
    let mut x = Pose::Se3 {
        position: Vector3::zeros(),
        rotation: r([0.0, 0.5, 0.0]),
    };
    let mut cache = DeltaCache::default();
    let (mut a, mut b) = ([Command::zeros(); MAX_GOALS], [Command::zeros(); MAX_GOALS]);
    // Translate (cache hits), then rotate (misses), then translate again.
    let mut moves = [Command::<f64>::zeros(); 3];
    moves[0][0] = 0.2;
    moves[1][4] = 0.3;
    moves[2][1] = -0.1;
    for u in moves.iter().flat_map(|u| core::iter::repeat_n(u, 4)) {
        goals.deltas_from_cached(&x, &mut cache, &mut a).unwrap();
        goals.deltas_from(&x, &mut b).unwrap();
        for (da, db) in a.iter().zip(&b) {
            for k in 0..MAX_DIMS {
                assert_eq!(da[k].to_bits(), db[k].to_bits());
            }
        }
        x = x.step(u, 0.1);
    }
    // A translation leaves the orientation bit for bit unchanged.
    let before = x;
    let after = x.step(&moves[0], 0.1);
    match (before, after) {
        (Pose::Se3 { rotation: r0, .. }, Pose::Se3 { rotation: r1, .. }) => assert_eq!(r0, r1),
        _ => panic!("space changed"),
    }
}

#[test]
fn mismatched_spaces_are_rejected() {
    let a = Pose::<f32>::origin(Space::R2);
    let b = Pose::<f32>::origin(Space::R3);
    assert_eq!(a.delta_to(&b), Err(PoseError::SpaceMismatch));
    assert_eq!(GoalSet::new(&[a, b]).unwrap_err(), PoseError::SpaceMismatch);
}

#[test]
fn validate_rejects_bad_rotation_and_nan() {
    let bad = Pose::<f64>::Se3 {
        position: Vector3::zeros(),
        rotation: Matrix3::identity() * 2.0,
    };
    assert_eq!(bad.validate(), Err(PoseError::NotARotation));
    let mirror = Pose::<f64>::Se3 {
        position: Vector3::zeros(),
        rotation: Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
    };
    assert_eq!(mirror.validate(), Err(PoseError::NotARotation));
    assert_eq!(
        Pose::R2(Vector2::new(f64::NAN, 0.0)).validate(),
        Err(PoseError::NonFinite)
    );
}

#[test]
fn se2_heading_wraps() {
    let p = Pose::<f64>::Se2 {
        position: Vector2::zeros(),
        heading: 3.0,
    };
    let mut u = Command::zeros();
    u[2] = 1.0;
    match p.step(&u, 1.0) {
        Pose::Se2 { heading, .. } => {
            assert!((heading - (4.0 - 2.0 * core::f64::consts::PI)).abs() < 1e-12)
        }
        other => panic!("space changed: {other:?}"),
    }
}
