//! The `f32` path's kernels on [`f32x8`]: ports of `libm::expf`,
//! `libm::logf` and `libm::log2f`, and the vector square root for
//! `libm::sqrtf`, by the same rules as the `f64` kernels (see the module
//! documentation).
//!
//! The core's `f32` instantiation (the firmware's) calls `expf`, `logf`,
//! `log2f`, `sqrtf`, `acosf`, `atan2f`, `sinf`, `cosf`; the first four are
//! here.

#![allow(clippy::excessive_precision, clippy::approx_constant, clippy::eq_op)]

use wide::{f32x8, u32x8};

const SIGN: u32 = 0x8000_0000;
/// `2^23`: below it every integer is an `f32`.
const TWO23: f32 = 8_388_608.0;

#[inline(always)]
fn splat(x: f32) -> f32x8 {
    f32x8::splat(x)
}

#[inline(always)]
fn splat_bits(b: u32) -> f32x8 {
    f32x8::splat(f32::from_bits(b))
}

#[inline(always)]
fn abs(x: f32x8) -> f32x8 {
    f32x8::from_bits(x.to_bits() & u32x8::splat(!SIGN))
}

/// For non-NaN `ax = |x|`: the bits of `|x|` are at least `b`.
#[inline(always)]
fn bits_ge(ax: f32x8, b: u32) -> f32x8 {
    ax.simd_ge(splat_bits(b))
}

/// An integer below `2^23` held in a `u32` lane, as an `f32` (exact).
#[inline(always)]
fn small_u32_to_f32(u: u32x8) -> f32x8 {
    f32x8::from_bits(u | u32x8::splat(TWO23.to_bits())) - splat(TWO23)
}

/// Rounds toward zero, exact for `|t| < 2^23`.
#[inline(always)]
fn trunc_small(t: f32x8) -> f32x8 {
    let a = abs(t);
    let r = (a + splat(TWO23)) - splat(TWO23);
    let r = r.simd_gt(a).select(r - splat(1.0), r);
    f32x8::from_bits(r.to_bits() | (t.to_bits() & u32x8::splat(SIGN)))
}

/// `libm::scalbnf(x, n)` lane by lane, for integer-valued `n` with
/// `|n| < 2^22`.
#[inline(always)]
fn scalbnf(mut x: f32x8, mut n: f32x8) -> f32x8 {
    const EXP_MAX: f32 = 127.0;
    const EXP_MIN: f32 = -126.0;
    let pow2 = |n: f32x8| {
        let biased = (n + splat(127.0 + TWO23)).to_bits();
        f32x8::from_bits(biased.unbounded_shl_scalar(23))
    };
    let up = n.simd_gt(splat(EXP_MAX));
    let down = n.simd_lt(splat(EXP_MIN));
    if !(up | down).any() {
        return x * pow2(n);
    }
    let f_exp_max = splat_bits(0x7f00_0000);
    // 2^-126 * 2^24, as libm computes it.
    let mul = splat_bits(0x0080_0000) * splat_bits(0x4b80_0000);
    let add = splat(102.0);
    x = up.select(x * f_exp_max, x);
    n = up.select(n - splat(EXP_MAX), n);
    let up2 = up & n.simd_gt(splat(EXP_MAX));
    x = up2.select(x * f_exp_max, x);
    n = up2.select(n - splat(EXP_MAX), n);
    n = (up2 & n.simd_gt(splat(EXP_MAX))).select(splat(EXP_MAX), n);
    x = down.select(x * mul, x);
    n = down.select(n + add, n);
    let down2 = down & n.simd_lt(splat(EXP_MIN));
    x = down2.select(x * mul, x);
    n = down2.select(n + add, n);
    n = (down2 & n.simd_lt(splat(EXP_MIN))).select(splat(EXP_MIN), n);
    x * pow2(n)
}

/// `e^x` in each lane, bit-identical to `libm::expf`.
#[inline(always)]
pub fn expf(x: f32x8) -> f32x8 {
    const LN2_HI: f32 = 6.9314575195e-01; /* 0x3f317200 */
    const LN2_LO: f32 = 1.4286067653e-06; /* 0x35bfbe8e */
    const INV_LN2: f32 = 1.4426950216e+00; /* 0x3fb8aa3b */
    const P1: f32 = 1.6666625440e-1; /*  0xaaaa8f.0p-26 */
    const P2: f32 = -2.7667332906e-3; /* -0xb55215.0p-32 */
    let x1p127 = splat_bits(0x7f00_0000);
    let ax = abs(x);
    let sign_bit = x.to_bits() & u32x8::splat(SIGN);
    let neg = f32x8::from_bits(sign_bit | u32x8::splat(1.0f32.to_bits())).simd_lt(splat(0.0));

    // hx >= 0x42aeac50: NaN, overflow (x >= 88.72), underflow (x <= -103.97).
    let big = bits_ge(ax, 0x42ae_ac50);
    let overflow = big & !neg & bits_ge(ax, 0x42b1_7218);
    let underflow = big & neg & bits_ge(ax, 0x42cf_f1b5);

    // hx > 0x3eb17218: reduction; hx > 0x3f851592: k = (int)(x / ln 2 +- 0.5).
    let reduce = bits_ge(ax, 0x3eb1_7219);
    let far = bits_ge(ax, 0x3f85_1593);
    let half = f32x8::from_bits(sign_bit | u32x8::splat(0.5f32.to_bits()));
    let t = splat(INV_LN2) * x + half;
    let t = t.simd_lt(splat(-512.0)).select(splat(-512.0), t);
    let t = t.simd_gt(splat(512.0)).select(splat(512.0), t);
    let k_near = f32x8::from_bits(sign_bit | u32x8::splat(1.0f32.to_bits()));
    let k = far.select(trunc_small(t), reduce.select(k_near, splat(0.0)));

    let hi = x - k * splat(LN2_HI);
    let lo = k * splat(LN2_LO);
    let xr = hi - lo;
    let xx = xr * xr;
    let c = xr - xx * (splat(P1) + xx * splat(P2));
    let y = splat(1.0) + (xr * c / (splat(2.0) - c) - lo + hi);
    let main = scalbnf(y, k);

    // hx <= 0x39000000: 1 + x.
    let tiny = ax.simd_lt(splat_bits(0x3900_0001));
    let r = tiny.select(splat(1.0) + x, main);
    let r = underflow.select(splat(0.0), r);
    let r = overflow.select(x * x1p127, r);
    x.is_nan().select(x, r)
}

const LG1: f32 = 0.66666662693; /*  0xaaaaaa.0p-24*/
const LG2: f32 = 0.40000972152; /*  0xccce13.0p-25 */
const LG3: f32 = 0.28498786688; /*  0x91e9ee.0p-25 */
const LG4: f32 = 0.24279078841; /*  0xf89e26.0p-26 */

/// `logf` and `log2f`'s shared reduction: `(f, s, r, hfsq, dk)`.
#[inline(always)]
fn reduce_log(x: f32x8) -> (f32x8, f32x8, f32x8, f32x8, f32x8) {
    let sub = x.simd_lt(splat_bits(0x0080_0000));
    let x = sub.select(x * splat_bits(0x4c00_0000), x);
    let k0 = sub.select(splat(-25.0), splat(0.0));
    let ix = x.to_bits() + u32x8::splat(0x3f80_0000 - 0x3f35_04f3);
    let e = small_u32_to_f32(ix.unbounded_shr_scalar(23) & u32x8::splat(0xff));
    let dk = k0 + (e - splat(127.0));
    let ix = (ix & u32x8::splat(0x007f_ffff)) + u32x8::splat(0x3f35_04f3);
    let x = f32x8::from_bits(ix);
    let f = x - splat(1.0);
    let s = f / (splat(2.0) + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (splat(LG2) + w * splat(LG4));
    let t2 = z * (splat(LG1) + w * splat(LG3));
    let r = t2 + t1;
    let hfsq = splat(0.5) * f * f;
    (f, s, r, hfsq, dk)
}

/// Zero, negative, infinite, NaN and one lanes, selected over `main`.
#[inline(always)]
fn log_specials(x: f32x8, main: f32x8) -> f32x8 {
    let r = x.simd_eq(splat(1.0)).select(splat(0.0), main);
    let r = (x.is_nan() | x.simd_eq(splat(f32::INFINITY))).select(x, r);
    let r = x.simd_lt(splat(0.0)).select((x - x) / splat(0.0), r);
    x.simd_eq(splat(0.0)).select(splat(-1.0) / (x * x), r)
}

/// The natural logarithm in each lane, bit-identical to `libm::logf`.
#[inline(always)]
pub fn logf(x: f32x8) -> f32x8 {
    const LN2_HI: f32 = 6.9313812256e-01; /* 0x3f317180 */
    const LN2_LO: f32 = 9.0580006145e-06; /* 0x3717f7d1 */
    let (f, s, r, hfsq, dk) = reduce_log(x);
    let main = s * (hfsq + r) + dk * splat(LN2_LO) - hfsq + f + dk * splat(LN2_HI);
    log_specials(x, main)
}

/// The base-2 logarithm in each lane, bit-identical to `libm::log2f`.
#[inline(always)]
pub fn log2f(x: f32x8) -> f32x8 {
    const IVLN2HI: f32 = 1.4428710938e+00; /* 0x3fb8b000 */
    const IVLN2LO: f32 = -1.7605285393e-04; /* 0xb9389ad4 */
    let (f, s, r, hfsq, dk) = reduce_log(x);
    let hi = f - hfsq;
    let hi = f32x8::from_bits(hi.to_bits() & u32x8::splat(0xffff_f000));
    let lo = f - hi - hfsq + s * (hfsq + r);
    let main = (lo + hi) * splat(IVLN2LO) + lo * splat(IVLN2HI) + hi * splat(IVLN2HI) + dk;
    log_specials(x, main)
}

/// The square root in each lane (the vector instruction), bit-identical to
/// `libm::sqrtf` (correctly rounded).
#[inline(always)]
pub fn sqrtf(x: f32x8) -> f32x8 {
    x.sqrt()
}
