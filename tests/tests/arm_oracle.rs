//! The core's MICO forward kinematics against an independent one written
//! here as plain 4x4 homogeneous-matrix products of the DH rows in SPEC §7.

use intent_core::arm::{Joints, mico};
use nalgebra::Matrix4;

fn dh(alpha: f64, a: f64, d: f64, theta: f64) -> Matrix4<f64> {
    let rz = Matrix4::new(
        theta.cos(),
        -theta.sin(),
        0.0,
        0.0,
        theta.sin(),
        theta.cos(),
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
    );
    let tz = Matrix4::new(
        1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, d, 0.0, 0.0, 0.0, 1.0,
    );
    let tx = Matrix4::new(
        1.0, 0.0, 0.0, a, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    );
    let rx = Matrix4::new(
        1.0,
        0.0,
        0.0,
        0.0,
        0.0,
        alpha.cos(),
        -alpha.sin(),
        0.0,
        0.0,
        alpha.sin(),
        alpha.cos(),
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
    );
    rz * tz * tx * rx
}

fn oracle(q: &[f64; 6]) -> Matrix4<f64> {
    use std::f64::consts::PI;
    let (d1, d2, d3, d4, d5, d6, e2) = (0.2755, 0.2900, 0.1233, 0.0741, 0.0741, 0.1600, 0.0070);
    let aa = PI / 6.0;
    let k = aa.sin() / (2.0 * aa).sin();
    let (d4b, d5b, d6b) = (d3 + k * d4, k * (d4 + d5), k * d5 + d6);
    dh(PI / 2.0, 0.0, d1, -q[0])
        * dh(PI, d2, 0.0, q[1] - PI / 2.0)
        * dh(PI / 2.0, 0.0, -e2, q[2] + PI / 2.0)
        * dh(PI / 3.0, 0.0, -d4b, q[3])
        * dh(PI / 3.0, 0.0, -d5b, q[4] - PI)
        * dh(PI, 0.0, -d6b, q[5] + PI / 2.0)
}

#[test]
fn core_fk_matches_matrix_products() {
    let arm = mico::<f64>();
    let configs = [
        [0.0, 180.0, 180.0, 0.0, 0.0, 0.0],
        [275.0, 167.0, 57.0, 241.0, 83.0, 75.0],
        [10.0, 60.0, 300.0, -50.0, 120.0, 359.0],
        [180.0, 300.0, 40.0, 90.0, -90.0, 45.0],
    ];
    for deg in configs {
        let q = deg.map(f64::to_radians);
        let t = oracle(&q);
        let (p, r) = arm.forward(&Joints::from_column_slice(&q));
        for i in 0..3 {
            assert!((p[i] - t[(i, 3)]).abs() < 1e-12, "{deg:?}");
            for j in 0..3 {
                assert!((r[(i, j)] - t[(i, j)]).abs() < 1e-12, "{deg:?}");
            }
        }
    }
}

#[test]
fn candle_and_zero_poses_by_hand() {
    // q = (0, 180, 180, 0, 0, 0) deg, the arm pointing straight up. Worked
    // through the DH rows by hand: links 1-3 stack vertically (frame 3 at
    // (0, -e2, D1 + D2), its z axis pointing down), the two 60-degree wrist
    // joints then tilt the wrist offset d5b by 30 degrees from vertical (so
    // it moves sin 60 d5b along y and cos 60 d5b up) and the tool axis ends
    // vertical again. Tip: (0, -e2 + sin60 d5b, D1 + D2 + d4b + cos60 d5b +
    // d6b); rotation columns x = (0, -1, 0), y = (1, 0, 0), z = (0, 0, 1).
    use std::f64::consts::PI;
    let (d1, d2, d3, d4, d5, d6, e2) = (0.2755, 0.2900, 0.1233, 0.0741, 0.0741, 0.1600, 0.0070);
    let k = (PI / 6.0).sin() / (PI / 3.0).sin();
    let (d4b, d5b, d6b) = (d3 + k * d4, k * (d4 + d5), k * d5 + d6);
    let expect = [
        0.0,
        -e2 + (PI / 3.0).sin() * d5b,
        d1 + d2 + d4b + 0.5 * d5b + d6b,
    ];
    let arm = mico::<f64>();
    let q = [0.0, PI, PI, 0.0, 0.0, 0.0];
    let (p, r) = arm.forward(&Joints::from_column_slice(&q));
    for i in 0..3 {
        assert!((p[i] - expect[i]).abs() < 1e-12, "{p} vs {expect:?}");
    }
    let rot = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    for i in 0..3 {
        for j in 0..3 {
            assert!((r[(i, j)] - rot[i][j]).abs() < 1e-12, "{r}");
        }
    }
}
