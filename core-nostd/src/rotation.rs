//! SO(3) exponential and logarithm maps (SPEC §3, "Rotations").
//!
//! Method: Rodrigues' formula for `exp`; for `log`, the angle from the trace
//! via `atan2(|axis|, cos)` (well conditioned at every angle, unlike `acos`),
//! and near `pi` the axis from the symmetric part of `R`, where the
//! antisymmetric part carries no information. Small angles use the Taylor
//! series of `sin(t)/t` so that there is no `0/0`.
//!
//! Maximum error: a few ulp of the angle away from `pi`; within about
//! `sqrt(eps)` of the axis at exactly `pi` (where the log is not unique:
//! `+axis` and `-axis` are both valid and the one with a non-negative largest
//! component is returned).

use crate::Real;
use nalgebra::{Matrix3, Vector3};

/// `exp([w])`: the rotation by `|w|` radians about `w / |w|`.
///
/// ```
/// use intent_core::rotation::{exp_so3, log_so3};
/// use nalgebra::Vector3;
/// let w = Vector3::new(0.0, 0.0, core::f64::consts::FRAC_PI_2);
/// let r = exp_so3(&w);
/// assert!((r[(1, 0)] - 1.0).abs() < 1e-15); // x-axis goes to y-axis
/// assert!((log_so3(&r) - w).amax() < 1e-15);
/// ```
pub fn exp_so3<R: Real>(w: &Vector3<R>) -> Matrix3<R> {
    let t2 = dot3(w, w);
    let t = t2.r_sqrt();
    // a = sin(t)/t, b = (1 - cos t)/t^2.
    let (a, b) = if t < R::lit(1e-4) {
        (R::one() - t2 / R::lit(6.0), R::lit(0.5) - t2 / R::lit(24.0))
    } else {
        (t.r_sin() / t, (R::one() - t.r_cos()) / t2)
    };
    let k = skew(w);
    let k2 = mul3(&k, &k);
    let mut r = Matrix3::<R>::identity();
    for i in 0..3 {
        for j in 0..3 {
            r[(i, j)] += a * k[(i, j)] + b * k2[(i, j)];
        }
    }
    r
}

/// `log(R)` as an axis-angle vector with angle in `[0, pi]`.
///
/// Total: a matrix that is not a rotation gives the log of a nearby rotation
/// (or zero for non-finite input); never NaN from finite input: where the
/// arithmetic on a far-from-rotation matrix overflows, the result is zero.
pub fn log_so3<R: Real>(r: &Matrix3<R>) -> Vector3<R> {
    let w = log_so3_raw(r);
    if w.iter().all(|x| x.r_is_finite()) {
        w
    } else {
        Vector3::zeros()
    }
}

fn log_so3_raw<R: Real>(r: &Matrix3<R>) -> Vector3<R> {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let s = dot3(&v, &v).r_sqrt(); // 2 sin(theta)
    let c = r[(0, 0)] + r[(1, 1)] + r[(2, 2)] - R::one(); // 2 cos(theta)
    if !(s.r_is_finite() && c.r_is_finite()) {
        return Vector3::zeros();
    }
    let theta = s.r_atan2(c);
    if theta < R::lit(1e-4) {
        // theta / (2 sin theta) ~ 1/2 + theta^2 / 12.
        let f = R::lit(0.5) + theta * theta / R::lit(12.0);
        // For a rotation s f is theta to rounding; far from one (s no longer
        // 2 sin theta) scale to the angle instead, so |log| stays theta.
        if s * f > R::lit(2.0) * theta {
            return v * (theta / s);
        }
        return v * f;
    }
    if theta < R::lit(3.0) {
        return v * (theta / s);
    }
    // Near pi the symmetric part is cos(theta) I + (1 - cos(theta)) a a^T, so
    // its column with the largest diagonal entry, less cos(theta) on the
    // diagonal, is a multiple of the axis a; the antisymmetric part (which
    // vanishes at pi) gives only the sign.
    let mut best = 0;
    for i in 1..3 {
        if r[(i, i)] > r[(best, best)] {
            best = i;
        }
    }
    let mut a = Vector3::zeros();
    for i in 0..3 {
        a[i] = (r[(i, best)] + r[(best, i)]) * R::lit(0.5);
    }
    a[best] = r[(best, best)] - c * R::lit(0.5);
    let n = dot3(&a, &a).r_sqrt();
    if n <= R::zero() {
        return Vector3::zeros();
    }
    a /= n;
    if dot3(&a, &v) < R::zero() {
        a = -a;
    }
    a * theta
}

/// Re-orthonormalises a nearly orthonormal matrix (Gram-Schmidt on the
/// columns), so that integrating many small rotations does not drift.
pub fn orthonormalise<R: Real>(r: &Matrix3<R>) -> Matrix3<R> {
    let c0 = Vector3::new(r[(0, 0)], r[(1, 0)], r[(2, 0)]);
    let c1 = Vector3::new(r[(0, 1)], r[(1, 1)], r[(2, 1)]);
    let x = normalised(&c0);
    let y = normalised(&(c1 - x * dot3(&x, &c1)));
    let z = cross3(&x, &y);
    Matrix3::from_columns(&[x, y, z])
}

/// The skew-symmetric matrix `[w]` with `[w] v = w x v`.
pub fn skew<R: Real>(w: &Vector3<R>) -> Matrix3<R> {
    let z = R::zero();
    Matrix3::new(z, -w[2], w[1], w[2], z, -w[0], -w[1], w[0], z)
}

/// `a . b`, summed in index order (the order is part of the bit-exact
/// contract, so it is written out rather than left to a library).
#[inline]
pub fn dot3<R: Real>(a: &Vector3<R>, b: &Vector3<R>) -> R {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b`.
#[inline]
pub fn cross3<R: Real>(a: &Vector3<R>, b: &Vector3<R>) -> Vector3<R> {
    Vector3::new(
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )
}

/// `a b` for 3x3 matrices, summed in index order.
pub fn mul3<R: Real>(a: &Matrix3<R>, b: &Matrix3<R>) -> Matrix3<R> {
    let mut m = Matrix3::zeros();
    for i in 0..3 {
        for j in 0..3 {
            m[(i, j)] = a[(i, 0)] * b[(0, j)] + a[(i, 1)] * b[(1, j)] + a[(i, 2)] * b[(2, j)];
        }
    }
    m
}

/// `a b^T` for 3x3 matrices, summed in index order.
pub fn mul3_bt<R: Real>(a: &Matrix3<R>, b: &Matrix3<R>) -> Matrix3<R> {
    let mut m = Matrix3::zeros();
    for i in 0..3 {
        for j in 0..3 {
            m[(i, j)] = a[(i, 0)] * b[(j, 0)] + a[(i, 1)] * b[(j, 1)] + a[(i, 2)] * b[(j, 2)];
        }
    }
    m
}

fn normalised<R: Real>(v: &Vector3<R>) -> Vector3<R> {
    let n = dot3(v, v).r_sqrt();
    if n > R::zero() && n.r_is_finite() {
        v / n
    } else {
        Vector3::zeros()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) -> bool {
        (a - b).amax() < tol
    }

    #[test]
    fn exp_log_round_trip_over_angles() {
        let axes = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 0.6, 0.8),
            Vector3::new(-0.48, 0.6, 0.64),
        ];
        for axis in axes {
            for &t in &[
                0.0,
                1e-9,
                1e-5,
                0.3,
                1.0,
                2.0,
                2.9,
                3.05,
                3.1,
                3.13,
                core::f64::consts::PI - 1e-7,
            ] {
                let w = axis * t;
                let back = log_so3(&exp_so3(&w));
                assert!((back - w).amax() < 1e-6, "axis {axis:?} t {t}: {back:?}");
            }
        }
    }

    #[test]
    fn exp_is_a_rotation() {
        let r = exp_so3(&Vector3::new(0.3, -1.2, 2.0));
        assert!(close(&mul3_bt(&r, &r), &Matrix3::identity(), 1e-14));
        assert!((r.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn log_at_exactly_pi_about_z() {
        // Rz(pi) = diag(-1, -1, 1): log is +-pi z; the chosen sign is +.
        let r = Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
        let w = log_so3(&r);
        assert!((w - Vector3::new(0.0, 0.0, core::f64::consts::PI)).amax() < 1e-12);
    }

    #[test]
    fn non_finite_log_is_zero() {
        let mut r = Matrix3::<f64>::identity();
        r[(0, 1)] = f64::NAN;
        assert_eq!(log_so3(&r), Vector3::zeros());
    }

    #[test]
    fn orthonormalise_fixes_drift() {
        let mut r = exp_so3(&Vector3::new(0.1, 0.2, 0.3));
        r[(0, 0)] += 1e-6;
        let o = orthonormalise(&r);
        assert!(close(&mul3_bt(&o, &o), &Matrix3::identity(), 1e-14));
    }
}
