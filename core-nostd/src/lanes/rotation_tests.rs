//! The lane-wise SO(3) operations against `crate::rotation`, lane by lane,
//! by bits: rotations at every angle (the series below `1e-4`, the generic
//! range, the axis from the symmetric part from 3 to `pi`, exactly `pi`
//! with tied diagonals), matrices that are not rotations, and non-finite
//! and overflowing entries.

use super::rotation::{Mat3, log_so3, mul3, mul3_bt, orthonormalise};
use super::{Lanes, Vector, f64x4};
use crate::rotation;
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use std::vec::Vec;

/// Same bits, or both NaN.
fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

fn to_lanes<V: Vector>(ms: &[Matrix3<f64>]) -> Mat3<V> {
    let mut out = [[V::splat(0.0); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            for l in 0..V::LANES {
                *x = x.with_lane(l, ms[l % ms.len()][(i, j)]);
            }
        }
    }
    out
}

fn lane_matrix<V: Vector>(m: &Mat3<V>, l: usize) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[i][j].lane(l))
}

/// Every lane of every lane type against the scalar functions, for the
/// matrices `ms` (one per lane, repeated to fill the wider types).
fn check(ms: &[Matrix3<f64>]) -> Result<(), std::string::String> {
    fn one<V: Vector>(ms: &[Matrix3<f64>]) -> Result<(), std::string::String> {
        let r = to_lanes::<V>(ms);
        let w = log_so3(&r);
        let o = orthonormalise(&r);
        let sq = mul3(&r, &r);
        let g = ms[0];
        let rows = core::array::from_fn(|i| core::array::from_fn(|j| g[(i, j)]));
        let rel = mul3_bt(&rows, &r);
        for l in 0..V::LANES {
            let m = ms[l % ms.len()];
            let want = rotation::log_so3(&m);
            for k in 0..3 {
                if !same(w[k].lane(l), want[k]) {
                    return Err(std::format!(
                        "log_so3 lane {l} of {}: {:?}, scalar {want:?}, of {m:?}",
                        V::LANES,
                        [w[0].lane(l), w[1].lane(l), w[2].lane(l)]
                    ));
                }
            }
            let pairs = [
                (
                    lane_matrix(&o, l),
                    rotation::orthonormalise(&m),
                    "orthonormalise",
                ),
                (lane_matrix(&sq, l), rotation::mul3(&m, &m), "mul3"),
                (lane_matrix(&rel, l), rotation::mul3_bt(&g, &m), "mul3_bt"),
            ];
            for (got, want, name) in pairs {
                if !got.iter().zip(want.iter()).all(|(&a, &b)| same(a, b)) {
                    return Err(std::format!(
                        "{name} lane {l}: {got:?}, scalar {want:?}, of {m:?}"
                    ));
                }
            }
        }
        Ok(())
    }
    one::<f64x4>(ms)?;
    one::<Lanes<4>>(ms)?;
    one::<Lanes<8>>(ms)
}

fn axis_angle(axis: [f64; 3], angle: f64) -> Matrix3<f64> {
    let a = Vector3::from(axis);
    let n = a.norm();
    let a = if n > 0.0 { a / n } else { Vector3::x() };
    rotation::exp_so3(&(a * angle))
}

/// Rotations by angles in each of the scalar code's ranges.
fn angles() -> Vec<f64> {
    let pi = core::f64::consts::PI;
    let mut v = std::vec![
        0.0, 1e-300, 1e-12, 1e-9, 1e-6, 9.9e-5, 1e-4, 1.0001e-4, 0.5, 1.0
    ];
    v.extend([
        2.0,
        2.999_999,
        3.0,
        3.000_001,
        3.1,
        pi - 1e-6,
        pi - 1e-9,
        pi,
        pi + 1e-9,
    ]);
    v
}

#[test]
fn rotations_at_every_angle() {
    let axes = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
        [1.0, 1.0, 1.0],
        [-0.48, 0.6, 0.64],
        [0.3, -0.9, 0.1],
    ];
    for axis in axes {
        let ms: Vec<_> = angles().iter().map(|&t| axis_angle(axis, t)).collect();
        for chunk in ms.chunks(4) {
            check(chunk).unwrap();
        }
    }
}

#[test]
fn exact_half_turns_with_tied_diagonals() {
    // diag(1, -1, -1) and its permutations: the near-pi branch's column
    // choice, and an exactly zero antisymmetric part (the axis's sign).
    let ms = [
        Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
        Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0)),
        Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0)),
        // The half turn about (1, 1, 0) / sqrt 2: two equal diagonal entries.
        Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0),
        // -I: every diagonal entry equal, trace -3.
        -Matrix3::identity(),
    ];
    check(&ms).unwrap();
    check(&ms[1..]).unwrap();
}

#[test]
fn matrices_that_are_not_rotations() {
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    let ms = [
        Matrix3::zeros(),
        Matrix3::identity() * 2.0,
        Matrix3::from_element(nan),
        Matrix3::new(1.0, inf, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        Matrix3::new(
            1e308, -1e308, 1e308, 1e308, 1e308, -1e308, -1e308, 1e308, 1e308,
        ),
        Matrix3::new(-0.0, -0.0, -0.0, -0.0, -0.0, -0.0, -0.0, -0.0, -0.0),
        Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, nan),
        Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0),
        // Columns that vanish under Gram-Schmidt.
        Matrix3::new(1.0, 2.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 0.0),
        Matrix3::new(5e-324, 0.0, 0.0, 0.0, 5e-324, 0.0, 0.0, 0.0, 5e-324),
        // A scaled -I: tied diagonal entries, trace beyond a rotation's.
        Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0) * 1.5,
    ];
    for chunk in ms.chunks(3) {
        check(chunk).unwrap();
    }
}

fn matrix() -> impl Strategy<Value = Matrix3<f64>> {
    let entry = prop_oneof![
        4 => -1.5f64..1.5,
        1 => any::<f64>(),
        1 => Just(0.0),
        1 => Just(-1.0),
    ];
    let perturbed = (
        prop::array::uniform3(-1.0f64..1.0),
        0.0f64..3.2,
        prop::array::uniform9(-1e-6f64..1e-6),
    )
        .prop_map(|(axis, t, e)| axis_angle(axis, t) + Matrix3::from_row_slice(&e));
    prop_oneof![
        3 => (prop::array::uniform3(-1.0f64..1.0), 0.0f64..3.2).prop_map(|(a, t)| axis_angle(a, t)),
        2 => (prop::array::uniform3(-1.0f64..1.0), 3.0f64..3.2).prop_map(|(a, t)| axis_angle(a, t)),
        2 => perturbed,
        1 => prop::array::uniform9(entry).prop_map(|e| Matrix3::from_row_slice(&e)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn random_matrices(ms in prop::array::uniform4(matrix())) {
        prop_assert!(check(&ms).is_ok(), "{}", check(&ms).unwrap_err());
    }
}

/// The comparison does fail: lanes computed from the rotation by the next
/// angle up (one ulp of 1 radian) differ from the scalar log somewhere.
#[test]
fn comparison_catches_one_ulp() {
    let axis = [0.3, -0.9, 0.1];
    let m = axis_angle(axis, 1.0);
    let off = axis_angle(axis, f64::from_bits(1.0f64.to_bits() + 1));
    let r = to_lanes::<Lanes<4>>(&[off]);
    let w = log_so3(&r);
    let want = rotation::log_so3(&m);
    assert!((0..3).any(|k| !same(w[k].lane(0), want[k])));
}
