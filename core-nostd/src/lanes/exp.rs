//! `exp`, lane by lane: a port of `libm::exp` (FreeBSD's `e_exp.c` by way of
//! musl).
//!
//! The scalar code picks one of five paths by `|x|` (NaN and overflow,
//! underflow, the reduction with `k = round(x / ln 2)`, the reduction with
//! `k = +-1`, and the tiny-argument shortcut `1 + x`). Here every lane runs
//! the reduction (with `k = 0` where the scalar code takes `k = 0`, which is
//! the same arithmetic: `x - 0 * ln2hi = x`, `0 * ln2lo = 0`) and the other
//! paths are selected in at the end.

#![allow(clippy::excessive_precision, clippy::approx_constant)]

use super::support::{SIGN, abs, bits, hi_ge, hi_lt, is_nan, scalbn, splat_bits, trunc_small};
use super::vector::Vector;

const LN2HI: f64 = 6.93147180369123816490e-01; /* 0x3fe62e42, 0xfee00000 */
const LN2LO: f64 = 1.90821492927058770002e-10; /* 0x3dea39ef, 0x35793c76 */
const INVLN2: f64 = 1.44269504088896338700e+00; /* 0x3ff71547, 0x652b82fe */
const P1: f64 = 1.66666666666666019037e-01; /* 0x3FC55555, 0x5555553E */
const P2: f64 = -2.77777777770155933842e-03; /* 0xBF66C16C, 0x16BEBD93 */
const P3: f64 = 6.61375632143793436117e-05; /* 0x3F11566A, 0xAF25DE2C */
const P4: f64 = -1.65339022054652515390e-06; /* 0xBEBBBD41, 0xC5D26BF1 */
const P5: f64 = 4.13813679705723846039e-08; /* 0x3E663769, 0x72BEA4D0 */

/// `e^x` in each lane, bit-identical to `libm::exp`.
#[inline(always)]
pub fn exp<V: Vector>(x: V) -> V {
    let x1p1023 = splat_bits::<V>(0x7fe0_0000_0000_0000);
    let ax = abs(x);
    let nan = is_nan(x);
    let sign_bit = x.to_bits() & bits::<V>(SIGN);

    // Special cases, taken only where |x| >= 708.39... (hx >= 0x4086232b).
    let big = hi_ge(ax, 0x4086_232b);
    let overflow = big & x.simd_gt(V::splat(709.782712893383973096));
    let underflow = big & x.simd_lt(V::splat(-745.13321910194110842));

    // Argument reduction. hx > 0x3fd62e42 (|x| > 0.5 ln 2).
    let reduce = hi_ge(ax, 0x3fd6_2e43);
    // hx >= 0x3ff0a2b2 (|x| >= 1.5 ln 2): k = (int)(x / ln 2 + copysign(0.5, x)).
    let far = hi_ge(ax, 0x3ff0_a2b2);
    let half = V::from_bits(sign_bit | bits::<V>(0.5f64.to_bits()));
    // The truncation is exact where the lane uses it (|x| < 746 there);
    // elsewhere the clamp keeps it in the helper's range.
    let t = V::splat(INVLN2) * x + half;
    let t = t.simd_lt(V::splat(-2048.0)).select(V::splat(-2048.0), t);
    let t = t.simd_gt(V::splat(2048.0)).select(V::splat(2048.0), t);
    let k_far = trunc_small(t);
    // Otherwise k = 1 - 2 sign.
    let k_near = V::from_bits(sign_bit | bits::<V>(1.0f64.to_bits()));
    let k = far.select(k_far, reduce.select(k_near, V::splat(0.0)));

    let hi = x - k * V::splat(LN2HI);
    let lo = k * V::splat(LN2LO);
    let xr = hi - lo;

    let xx = xr * xr;
    let c = xr
        - xx * (V::splat(P1)
            + xx * (V::splat(P2) + xx * (V::splat(P3) + xx * (V::splat(P4) + xx * V::splat(P5)))));
    let y = V::splat(1.0) + (xr * c / (V::splat(2.0) - c) - lo + hi);
    // scalbn(y, 0) is y * 1: the k == 0 lanes need no separate path.
    let main = scalbn(y, k);

    // hx <= 0x3e300000 (|x| <= 2^-28, or so): 1 + x.
    let tiny = hi_lt(ax, 0x3e30_0001);
    let r = tiny.select(V::splat(1.0) + x, main);
    let r = underflow.select(V::splat(0.0), r);
    let r = overflow.select(x * x1p1023, r);
    nan.select(x, r)
}
