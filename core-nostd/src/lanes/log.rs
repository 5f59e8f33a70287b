//! `log` and `log2`, lane by lane: ports of `libm::log` and `libm::log2`
//! (FreeBSD's `e_log.c` and `e_log2.c` by way of musl).
//!
//! Both share the reduction of `x` to `2^k (1 + f)` with `1 + f` in
//! `[sqrt(2)/2, sqrt(2))`, done on the bits. Subnormal lanes are first scaled
//! by `2^54` (and `k` starts at `-54`), as in the scalar code; zero, negative,
//! infinite, NaN and `1.0` lanes are selected in at the end.

// `(x - x) / 0` is musl's way to make the NaN: kept as written.
#![allow(clippy::excessive_precision, clippy::eq_op)]

use super::support::{bits, is_nan, small_u64_to_f64, splat_bits};
use super::vector::{Bits, Vector};

const LN2_HI: f64 = 6.93147180369123816490e-01; /* 3fe62e42 fee00000 */
const LN2_LO: f64 = 1.90821492927058770002e-10; /* 3dea39ef 35793c76 */
const IVLN2HI: f64 = 1.44269504072144627571e+00; /* 0x3ff71547, 0x65200000 */
const IVLN2LO: f64 = 1.67517131648865118353e-10; /* 0x3de705fc, 0x2eefa200 */
const LG1: f64 = 6.666666666666735130e-01; /* 3FE55555 55555593 */
const LG2: f64 = 3.999999999940941908e-01; /* 3FD99999 9997FA04 */
const LG3: f64 = 2.857142874366239149e-01; /* 3FD24924 94229359 */
const LG4: f64 = 2.222219843214978396e-01; /* 3FCC71C5 1D8E78AF */
const LG5: f64 = 1.818357216161805012e-01; /* 3FC74664 96CB03DE */
const LG6: f64 = 1.531383769920937332e-01; /* 3FC39A09 D078C69F */
const LG7: f64 = 1.479819860511658591e-01; /* 3FC2F112 DF3E5244 */

/// What `log` and `log2` share: the reduction and the polynomial.
struct Reduced<V> {
    /// `f` with `x = 2^k (1 + f)`.
    f: V,
    /// `f^2 / 2`.
    hfsq: V,
    /// `f / (2 + f)`.
    s: V,
    /// The rational approximation's remainder term.
    r: V,
    /// `k` as an `f64`.
    dk: V,
}

/// The reduction for positive finite lanes (others get values that the
/// callers select away).
#[inline(always)]
fn reduce<V: Vector>(x: V) -> Reduced<V> {
    // hx < 0x00100000 for positive x: subnormal. Scale up by 2^54.
    let sub = x.simd_lt(splat_bits::<V>(0x0010_0000_0000_0000));
    let x = sub.select(x * splat_bits::<V>(0x4350_0000_0000_0000), x);
    let k0 = sub.select(V::splat(-54.0), V::splat(0.0));

    // hx += 0x3ff00000 - 0x3fe6a09e; k += (hx >> 20) - 0x3ff;
    // hx = (hx & 0x000fffff) + 0x3fe6a09e; with the low word kept.
    let ui = x.to_bits() + bits::<V>((0x3ff0_0000u64 - 0x3fe6_a09e) << 32);
    let e: V = small_u64_to_f64(ui.unbounded_shr_scalar(52) & bits::<V>(0x7ff));
    let dk = k0 + (e - V::splat(1023.0));
    let ui = (ui & bits::<V>(0x000f_ffff_ffff_ffff)) + bits::<V>(0x3fe6_a09eu64 << 32);
    let x = V::from_bits(ui);

    let f = x - V::splat(1.0);
    let hfsq = V::splat(0.5) * f * f;
    let s = f / (V::splat(2.0) + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (V::splat(LG2) + w * (V::splat(LG4) + w * V::splat(LG6)));
    let t2 = z * (V::splat(LG1) + w * (V::splat(LG3) + w * (V::splat(LG5) + w * V::splat(LG7))));
    let r = t2 + t1;
    Reduced { f, hfsq, s, r, dk }
}

/// The special cases both functions share, selected over `main`.
#[inline(always)]
fn specials<V: Vector>(x: V, main: V) -> V {
    // log(+-0) = -inf, as -1 / (x * x).
    let zero = x.simd_eq(V::splat(0.0));
    // x < 0 (and not -0): NaN, as (x - x) / 0.
    let neg = x.simd_lt(V::splat(0.0));
    // +inf and NaN: x.
    let inf_or_nan = is_nan(x) | x.simd_eq(V::splat(f64::INFINITY));
    let one = x.simd_eq(V::splat(1.0));
    let r = one.select(V::splat(0.0), main);
    let r = inf_or_nan.select(x, r);
    let r = neg.select((x - x) / V::splat(0.0), r);
    zero.select(V::splat(-1.0) / (x * x), r)
}

/// The natural logarithm in each lane, bit-identical to `libm::log`.
#[inline(always)]
pub fn log<V: Vector>(x: V) -> V {
    let Reduced { f, hfsq, s, r, dk } = reduce(x);
    let main = s * (hfsq + r) + dk * V::splat(LN2_LO) - hfsq + f + dk * V::splat(LN2_HI);
    specials(x, main)
}

/// The base-2 logarithm in each lane, bit-identical to `libm::log2`.
#[inline(always)]
pub fn log2<V: Vector>(x: V) -> V {
    let Reduced { f, hfsq, s, r, dk } = reduce(x);

    // hi + lo = f - hfsq + s * (hfsq + R) ~ log(1 + f), hi with its low word
    // cleared.
    let hi = f - hfsq;
    let hi = V::from_bits(hi.to_bits() & bits::<V>(0xffff_ffff_0000_0000));
    let lo = f - hi - hfsq + s * (hfsq + r);

    let val_hi = hi * V::splat(IVLN2HI);
    let val_lo = (lo + hi) * V::splat(IVLN2LO) + lo * V::splat(IVLN2HI);

    // spadd(val_hi, val_lo, y)
    let y = dk;
    let w = y + val_hi;
    let val_lo = val_lo + ((y - w) + val_hi);
    let val_hi = w;

    specials(x, val_lo + val_hi)
}
