//! The exact operations: `sqrt`, `fabs`, `fmax`, `fmin`, `floor`.
//!
//! Each has one correct answer per input (IEEE 754 requires `sqrt` to be
//! correctly rounded; the others do not round at all), so a lane-wise version
//! is bit-identical to `libm`'s as long as it is correct, with the signs of
//! zero and the NaN rules matched.

use super::support::{abs, trunc_small};
use super::vector::Vector;

/// The square root in each lane: the vector instruction (`sqrtpd`, or
/// `vsqrtpd` with AVX), bit-identical to `libm::sqrt` (which on x86-64 is the
/// scalar `sqrtsd`, elsewhere a correctly rounded software square root).
#[inline(always)]
pub fn sqrt<V: Vector>(x: V) -> V {
    x.sqrt()
}

/// `|x|` in each lane, as `libm::fabs` (clears the sign bit, NaNs included).
#[inline(always)]
pub fn fabs<V: Vector>(x: V) -> V {
    abs(x)
}

/// `libm::fmax` in each lane: `y` where `x` is NaN or `x < y`, otherwise `x`
/// (so `fmax(-0, +0)` is `-0`, as in `libm`), multiplied by one as `libm`
/// does to quiet a NaN.
///
/// `wide`'s own `max` does not promise these rules for zeros.
#[inline(always)]
pub fn fmax<V: Vector>(x: V, y: V) -> V {
    (x.is_nan() | x.simd_lt(y)).select(y, x) * V::splat(1.0)
}

/// `libm::fmin` in each lane: `x` where `y` is NaN or `x < y`, otherwise `y`
/// (so `fmin(-0, +0)` is `+0`, as in `libm`), multiplied by one.
#[inline(always)]
pub fn fmin<V: Vector>(x: V, y: V) -> V {
    (y.is_nan() | x.simd_lt(y)).select(x, y) * V::splat(1.0)
}

/// `libm::floor` in each lane (the sign of a zero result is kept:
/// `floor(-0.0) = -0.0`, `floor(0.5) = +0.0`).
#[inline(always)]
pub fn floor<V: Vector>(x: V) -> V {
    // |x| >= 2^52, infinities and NaN are returned as they are.
    let small = abs(x).simd_lt(V::splat(4_503_599_627_370_496.0));
    let t = trunc_small(x);
    let t = t.simd_gt(x).select(t - V::splat(1.0), t);
    small.select(t, x)
}
