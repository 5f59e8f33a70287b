//! The SO(3) operations of an SE(3) rotating rollout, lane by lane:
//! `crate::rotation`'s `log_so3`, `mul3`, `mul3_bt` and `orthonormalise`,
//! each with the scalar code's operations in its order (see the
//! [module](super) docs for the exactness contract).
//!
//! A command with a rotational part turns the orientation every period, so
//! each period of its rollout composes the orientation with the held turn,
//! re-orthonormalises it, and takes the log map of every goal's relative
//! rotation: one `atan2` and one or two square roots per goal. These are
//! the costly steps of SE(3) selection; run in lanes, one rollout per lane,
//! they keep the scalar code's bits because every branch of `log_so3` (the
//! small-angle series, the generic angle, the axis from the symmetric part
//! near `pi`, the zero fall-backs) is computed for all lanes and selected
//! per lane.

use super::{Vector, atan2, fabs};

/// A 3x3 matrix of lanes, `m[i][j]` the entry in row `i`, column `j` (as
/// `nalgebra`'s `m[(i, j)]`).
pub(crate) type Mat3<V> = [[V; 3]; 3];

/// `a . b`, summed in index order (`rotation::dot3`).
#[inline(always)]
fn dot3<V: Vector>(a: &[V; 3], b: &[V; 3]) -> V {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b` (`rotation::cross3`).
#[inline(always)]
pub(crate) fn cross3<V: Vector>(a: &[V; 3], b: &[V; 3]) -> [V; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Whether each lane is finite.
#[inline(always)]
fn finite<V: Vector>(x: V) -> V {
    fabs(x).simd_lt(V::splat(f64::INFINITY))
}

/// `rotation::mul3(a, b)`: `a b`.
#[inline(always)]
pub(crate) fn mul3<V: Vector>(a: &Mat3<V>, b: &Mat3<V>) -> Mat3<V> {
    let mut m = [[V::splat(0.0); 3]; 3];
    for (mi, ai) in m.iter_mut().zip(a) {
        for (j, mij) in mi.iter_mut().enumerate() {
            *mij = ai[0] * b[0][j] + ai[1] * b[1][j] + ai[2] * b[2][j];
        }
    }
    m
}

/// `rotation::mul3_bt(a, b)`: `a b^T`, for an `a` the lanes share (a
/// goal's orientation).
#[inline(always)]
pub(crate) fn mul3_bt<V: Vector>(a: &[[f64; 3]; 3], b: &Mat3<V>) -> Mat3<V> {
    let mut m = [[V::splat(0.0); 3]; 3];
    for (mi, ai) in m.iter_mut().zip(a) {
        let ai = ai.map(V::splat);
        for (mij, bj) in mi.iter_mut().zip(b) {
            *mij = ai[0] * bj[0] + ai[1] * bj[1] + ai[2] * bj[2];
        }
    }
    m
}

/// `rotation::normalised`: `v / |v|`, zero where `|v|` is zero or not
/// finite.
#[inline(always)]
fn normalised<V: Vector>(v: &[V; 3]) -> [V; 3] {
    let zero = V::splat(0.0);
    let n = dot3(v, v).sqrt();
    let ok = n.simd_gt(zero) & finite(n);
    v.map(|x| ok.select(x / n, zero))
}

/// `rotation::orthonormalise`: Gram-Schmidt on the first two columns, the
/// third their cross product.
#[inline(always)]
pub(crate) fn orthonormalise<V: Vector>(r: &Mat3<V>) -> Mat3<V> {
    let c0 = [r[0][0], r[1][0], r[2][0]];
    let c1 = [r[0][1], r[1][1], r[2][1]];
    let x = normalised(&c0);
    let t = dot3(&x, &c1);
    let y = normalised(&[c1[0] - x[0] * t, c1[1] - x[1] * t, c1[2] - x[2] * t]);
    let z = cross3(&x, &y);
    [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
}

/// `rotation::log_so3`: the axis-angle vector of each lane's rotation,
/// zero where the scalar code returns zero (non-finite input, a vanishing
/// axis near `pi`, a non-finite result).
#[inline(always)]
pub(crate) fn log_so3<V: Vector>(r: &Mat3<V>) -> [V; 3] {
    let zero = V::splat(0.0);
    let half = V::splat(0.5);
    let v = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    let s = dot3(&v, &v).sqrt();
    let c = r[0][0] + r[1][1] + r[2][2] - V::splat(1.0);
    let inputs_ok = finite(s) & finite(c);
    let theta = atan2(s, c);

    // theta < 1e-4: the series `1/2 + theta^2 / 12`, or `theta / s` where
    // `s f` would exceed twice the angle; up to 3, `theta / s`.
    let generic = theta / s;
    let f = half + theta * theta / V::splat(12.0);
    let series = (s * f).simd_gt(V::splat(2.0) * theta).select(generic, f);
    let small = theta.simd_lt(V::splat(1e-4));
    let k = small.select(series, generic);
    let direct = v.map(|x| x * k);

    let generic_range = theta.simd_lt(V::splat(3.0));
    // Near pi (computed only when a lane needs it; the other lanes'
    // values are dropped either way).
    let near_pi = if (!generic_range).any() {
        near_pi_axis(r, &v, c, theta)
    } else {
        [zero; 3]
    };
    let mut w = [zero; 3];
    for ((wi, &di), &pi) in w.iter_mut().zip(&direct).zip(&near_pi) {
        *wi = generic_range.select(di, pi);
    }
    let all_finite = finite(w[0]) & finite(w[1]) & finite(w[2]);
    let keep = inputs_ok & all_finite;
    w.map(|x| keep.select(x, zero))
}

/// `log_so3`'s angles from 3 to `pi`: the axis from the column of the
/// largest diagonal entry of `r` (the first of equals, as the scalar loop's
/// strict `>` keeps it), signed by the antisymmetric part `v`, times
/// `theta`; zero where that column vanishes.
#[inline(always)]
fn near_pi_axis<V: Vector>(r: &Mat3<V>, v: &[V; 3], c: V, theta: V) -> [V; 3] {
    let zero = V::splat(0.0);
    let half = V::splat(0.5);
    let d = [r[0][0], r[1][1], r[2][2]];
    let one_over_zero = d[1].simd_gt(d[0]);
    let d01 = one_over_zero.select(d[1], d[0]);
    let is2 = d[2].simd_gt(d01);
    let is1 = one_over_zero & !is2;
    let is0 = !one_over_zero & !is2;
    let pick = |x: [V; 3]| is2.select(x[2], is1.select(x[1], x[0]));
    let best_diag = pick(d);
    let mut a = [zero; 3];
    for (i, ai) in a.iter_mut().enumerate() {
        let sym = (pick(r[i]) + pick([r[0][i], r[1][i], r[2][i]])) * half;
        let is_best = [is0, is1, is2][i];
        *ai = is_best.select(best_diag - c * half, sym);
    }
    let n = dot3(&a, &a).sqrt();
    let axis_ok = n.simd_gt(zero) | n.is_nan();
    let a = a.map(|x| x / n);
    let flip = dot3(&a, v).simd_lt(zero);
    let a = a.map(|x| flip.select(-x, x));
    a.map(|x| axis_ok.select(x * theta, zero))
}
