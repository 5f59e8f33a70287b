//! The `f32` path's kernels on [`f32x8`]: ports of `libm::expf`,
//! `libm::logf`, `libm::log2f`, `libm::acosf`, `libm::atanf` and
//! `libm::atan2f`, `libm::sinf` and `libm::cosf`, and the vector square root
//! for `libm::sqrtf`, by the same rules as the `f64` kernels (see the module
//! documentation).
//!
//! The core's `f32` instantiation (the firmware's) calls `expf`, `logf`,
//! `log2f`, `sqrtf`, `acosf`, `atan2f` (with `atanf`), `sinf`, `cosf`; all
//! are here. `sinf` and `cosf` work in `f64` as `libm` does, four lanes at
//! a time, with the same scalar fallback as `sin` and `cos` for arguments
//! beyond the medium reduction (`|x| >= 2^28 pi/2`).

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

const PIO2_HI: f32 = 1.5707962513e+00; /* 0x3fc90fda */
const PIO2_LO: f32 = 7.5497894159e-08; /* 0x33a22168 */

/// The mask of lanes whose sign bit is set.
#[inline(always)]
fn sign_set(x: f32x8) -> f32x8 {
    f32x8::from_bits((x.to_bits() & u32x8::splat(SIGN)) | u32x8::splat(1.0f32.to_bits()))
        .simd_lt(splat(0.0))
}

/// For non-NaN `ax = |x|`: the bits of `|x|` are below `b`.
#[inline(always)]
fn bits_lt(ax: f32x8, b: u32) -> f32x8 {
    ax.simd_lt(splat_bits(b))
}

/// The arc cosine in each lane, bit-identical to `libm::acosf`.
#[inline(always)]
pub fn acosf(x: f32x8) -> f32x8 {
    const P_S0: f32 = 1.6666586697e-01;
    const P_S1: f32 = -4.2743422091e-02;
    const P_S2: f32 = -8.6563630030e-03;
    const Q_S1: f32 = -7.0662963390e-01;
    let r = |z: f32x8| {
        let p = z * (splat(P_S0) + z * (splat(P_S1) + z * splat(P_S2)));
        let q = splat(1.0) + z * splat(Q_S1);
        p / q
    };
    let x1p_120 = splat_bits(0x0380_0000);
    let ax = abs(x);
    let neg = sign_set(x);

    let small = bits_lt(ax, 0x3f00_0000);
    let z_neg = (splat(1.0) + x) * splat(0.5);
    let z_pos = (splat(1.0) - x) * splat(0.5);
    let z = small.select(x * x, neg.select(z_neg, z_pos));
    let rz = r(z);
    let s = z.sqrt();

    let r_small = splat(PIO2_HI) - (x - (splat(PIO2_LO) - x * rz));
    let r_small = bits_lt(ax, 0x3280_0001).select(splat(PIO2_HI) + x1p_120, r_small);

    let w_neg = rz * s - splat(PIO2_LO);
    let r_neg = splat(2.0) * (splat(PIO2_HI) - (s + w_neg));

    let df = f32x8::from_bits(s.to_bits() & u32x8::splat(0xffff_f000));
    let c = (z - df * df) / (s + df);
    let w_pos = rz * s + c;
    let r_pos = splat(2.0) * (df + w_pos);

    let main = small.select(r_small, neg.select(r_neg, r_pos));
    let out = bits_ge(ax, 0x3f80_0000) | x.is_nan();
    let edge = x
        .simd_eq(splat(1.0))
        .select(splat(0.0), splat(0.0) / (x - x));
    let edge = x
        .simd_eq(splat(-1.0))
        .select(splat(2.0) * splat(PIO2_HI) + x1p_120, edge);
    out.select(edge, main)
}

/// The arc tangent in each lane, bit-identical to `libm::atanf`.
#[inline(always)]
pub fn atanf(x: f32x8) -> f32x8 {
    const ATAN_HI: [f32; 4] = [
        4.6364760399e-01, /* atan(0.5)hi 0x3eed6338 */
        7.8539812565e-01, /* atan(1.0)hi 0x3f490fda */
        9.8279368877e-01, /* atan(1.5)hi 0x3f7b985e */
        1.5707962513e+00, /* atan(inf)hi 0x3fc90fda */
    ];
    const ATAN_LO: [f32; 4] = [
        5.0121582440e-09, /* atan(0.5)lo 0x31ac3769 */
        3.7748947079e-08, /* atan(1.0)lo 0x33222168 */
        3.4473217170e-08, /* atan(1.5)lo 0x33140fb4 */
        7.5497894159e-08, /* atan(inf)lo 0x33a22168 */
    ];
    const A_T: [f32; 5] = [
        3.3333328366e-01,
        -1.9999158382e-01,
        1.4253635705e-01,
        -1.0648017377e-01,
        6.1687607318e-02,
    ];
    let ax = abs(x);
    let neg = sign_set(x);
    let lt_0_4375 = bits_lt(ax, 0x3ee0_0000);
    let lt_0_6875 = bits_lt(ax, 0x3f30_0000);
    let lt_1_1875 = bits_lt(ax, 0x3f98_0000);
    let lt_2_4375 = bits_lt(ax, 0x401c_0000);
    let num = lt_0_6875.select(
        splat(2.0) * ax - splat(1.0),
        lt_1_1875.select(
            ax - splat(1.0),
            lt_2_4375.select(ax - splat(1.5), splat(-1.0)),
        ),
    );
    let den = lt_0_6875.select(
        splat(2.0) + ax,
        lt_1_1875.select(
            ax + splat(1.0),
            lt_2_4375.select(splat(1.0) + splat(1.5) * ax, ax),
        ),
    );
    let xr = lt_0_4375.select(x, num / den);
    let z = xr * xr;
    let w = z * z;
    let a = |i: usize| splat(A_T[i]);
    let s1 = z * (a(0) + w * (a(2) + w * a(4)));
    let s2 = w * (a(1) + w * a(3));
    let r_id_m1 = xr - xr * (s1 + s2);
    let gather = |t: &[f32; 4]| {
        lt_0_6875.select(
            splat(t[0]),
            lt_1_1875.select(splat(t[1]), lt_2_4375.select(splat(t[2]), splat(t[3]))),
        )
    };
    let zr = gather(&ATAN_HI) - ((xr * (s1 + s2) - gather(&ATAN_LO)) - xr);
    let main = lt_0_4375.select(r_id_m1, neg.select(-zr, zr));
    // |x| < 2^-12: x.
    let main = bits_lt(ax, 0x3980_0000).select(x, main);
    // |x| >= 2^26: +-(atan_hi[3] + 2^-120); NaN: x.
    let huge_z = splat(ATAN_HI[3]) + splat_bits(0x0380_0000);
    let main = bits_ge(ax, 0x4c80_0000).select(neg.select(-huge_z, huge_z), main);
    x.is_nan().select(x, main)
}

/// The four-quadrant arc tangent of `y / x` in each lane, bit-identical to
/// `libm::atan2f(y, x)`.
#[inline(always)]
pub fn atan2f(y: f32x8, x: f32x8) -> f32x8 {
    const PI: f32 = 3.1415927410e+00; /* 0x40490fdb */
    const PI_LO: f32 = -8.7422776573e-08; /* 0xb3bbbd2e */
    let ax = abs(x);
    let ay = abs(y);
    let sy = sign_set(y);
    let sx = sign_set(x);
    let x_is_one = x.simd_eq(splat(1.0));
    let at = atanf(x_is_one.select(y, abs(y / x)));

    // Integer comparisons of the bits of |x| and |y| (as u32).
    let ix = ax.to_bits();
    let iy = ay.to_bits();
    let off = u32x8::splat(26 << 23);
    let tiny_ratio = f32x8::from_bits((iy + off).simd_lt(ix));
    let steep = f32x8::from_bits((ix + off).simd_lt(iy)) | ay.simd_eq(splat(f32::INFINITY));

    let z = (sx & tiny_ratio).select(splat(0.0), at);
    let general = sx.select(
        sy.select(
            (z - splat(PI_LO)) - splat(PI),
            splat(PI) - (z - splat(PI_LO)),
        ),
        sy.select(-z, z),
    );
    let half_pi = sy.select(splat(-PI / 2.0), splat(PI / 2.0));
    let r = steep.select(half_pi, general);
    let both_inf = sx.select(
        sy.select(splat(-3.0 * PI / 4.0), splat(3.0 * PI / 4.0)),
        sy.select(splat(-PI / 4.0), splat(PI / 4.0)),
    );
    let x_inf_only = sx.select(
        sy.select(splat(-PI), splat(PI)),
        sy.select(splat(-0.0), splat(0.0)),
    );
    let r = ax.simd_eq(splat(f32::INFINITY)).select(
        ay.simd_eq(splat(f32::INFINITY))
            .select(both_inf, x_inf_only),
        r,
    );
    let r = x.simd_eq(splat(0.0)).select(half_pi, r);
    let y_zero = sx.select(sy.select(splat(-PI), splat(PI)), y);
    let r = y.simd_eq(splat(0.0)).select(y_zero, r);
    let r = x_is_one.select(at, r);
    (x.is_nan() | y.is_nan()).select(x + y, r)
}

/// `sinf` or `cosf` on four lanes: `libm` evaluates both in `f64` (the
/// argument widened exactly, the reduction and the kernels `k_sinf` /
/// `k_cosf` in `f64`, then one rounding to `f32`), and so does this.
#[inline(always)]
fn sincosf4(x: [f32; 4], cos: bool) -> [f32; 4] {
    use core::f64::consts::FRAC_PI_2;
    use wide::{f64x4, u64x4};
    const P1: f64 = 1. * FRAC_PI_2;
    const P2: f64 = 2. * FRAC_PI_2;
    const P3: f64 = 3. * FRAC_PI_2;
    const P4: f64 = 4. * FRAC_PI_2;
    const TOINT: f64 = 1.5 / f64::EPSILON;
    const INV_PIO2: f64 = 6.36619772367581382433e-01; /* 0x3FE45F30, 0x6DC9C883 */
    const PIO2_1: f64 = 1.57079631090164184570e+00; /* 0x3FF921FB, 0x50000000 */
    const PIO2_1T: f64 = 1.58932547735281966916e-08; /* 0x3E5110b4, 0x611A6263 */
    const S1: f64 = -0.166666666416265235595; /* -0x15555554cbac77.0p-55 */
    const S2: f64 = 0.0083333293858894631756; /*  0x111110896efbb2.0p-59 */
    const S3: f64 = -0.000198393348360966317347; /* -0x1a00f9e2cae774.0p-65 */
    const S4: f64 = 0.0000027183114939898219064; /*  0x16cd878c3b46a7.0p-71 */
    const C0: f64 = -0.499999997251031003120; /* -0x1ffffffd0c5e81.0p-54 */
    const C1: f64 = 0.0416666233237390631894; /*  0x155553e1053a42.0p-57 */
    const C2: f64 = -0.00138867637746099294692; /* -0x16c087e80f1e27.0p-62 */
    const C3: f64 = 0.0000243904487962774090654; /*  0x199342e0ee5069.0p-68 */
    let s = |v: f64| f64x4::splat(v);
    // The bits of |x| as f32, in f64 lanes for the comparisons.
    let ixs = x.map(|v| f64::from(v.to_bits() & 0x7fff_ffff));
    let ix = f64x4::new(ixs);
    let le = |b: u32| ix.simd_le(s(f64::from(b)));
    let x64 = f64x4::new(x.map(f64::from));
    let neg = f64x4::new(x.map(|v| {
        if v.to_bits() >> 31 != 0 {
            f64::from_bits(!0)
        } else {
            0.0
        }
    }));

    // The medium reduction (rem_pio2f for |x| < 2^28 pi/2).
    let tmp = x64 * s(INV_PIO2) + s(TOINT);
    let f_n = tmp - s(TOINT);
    let q = tmp.to_bits() & u64x4::splat(3);
    let q = f64x4::from_bits(q | u64x4::splat(4_503_599_627_370_496.0f64.to_bits()))
        - s(4_503_599_627_370_496.0);
    let y = x64 - f_n * s(PIO2_1) - f_n * s(PIO2_1T);
    let (q0, q1, q2) = (q.simd_eq(s(0.0)), q.simd_eq(s(1.0)), q.simd_eq(s(2.0)));

    // Each lane's kernel argument, whether it takes the cosine kernel, and
    // whether the result is negated.
    let small = le(0x3f49_0fda);
    let le_5pio4 = le(0x407b_53d1);
    let le_3pio4 = le(0x4016_cbe3);
    let le_9pio4 = le(0x40e2_31d5);
    let le_7pio4 = le(0x40af_eddf);
    let t = f64x4::splat(f64::from_bits(!0));
    let f = s(0.0);
    let (arg, use_cos, negate) = if !cos {
        let med = (q2.select(-y, y), q1 | !(q0 | q1 | q2), !(q0 | q1 | q2));
        let k4 = (neg.select(x64 + s(P4), x64 - s(P4)), f, f);
        let k3 = (neg.select(x64 + s(P3), x64 - s(P3)), t, !neg);
        let k2 = (neg.select(-(x64 + s(P2)), -(x64 - s(P2))), f, f);
        let k1 = (neg.select(x64 + s(P1), x64 - s(P1)), t, neg);
        let k0 = (x64, f, f);
        pick(
            small,
            le_5pio4,
            le_3pio4,
            le_9pio4,
            le_7pio4,
            [k0, k1, k2, k3, k4, med],
        )
    } else {
        let med = (q1.select(-y, y), q0 | q2, q2);
        let k4 = (neg.select(x64 + s(P4), x64 - s(P4)), t, f);
        let k3 = (neg.select(-x64 - s(P3), x64 - s(P3)), f, f);
        let k2 = (neg.select(x64 + s(P2), x64 - s(P2)), t, t);
        let k1 = (neg.select(x64 + s(P1), s(P1) - x64), f, f);
        let k0 = (x64, t, f);
        pick(
            small,
            le_5pio4,
            le_3pio4,
            le_9pio4,
            le_7pio4,
            [k0, k1, k2, k3, k4, med],
        )
    };

    let z = arg * arg;
    let w = z * z;
    let ks = (arg + z * arg * (s(S1) + z * s(S2))) + z * arg * w * (s(S3) + z * s(S4));
    let kc = ((s(1.0) + z * s(C0)) + w * s(C1)) + (w * z) * (s(C2) + z * s(C3));
    let v = use_cos.select(kc, ks).to_array();
    let negate = negate.to_array();
    let mut out = [0.0f32; 4];
    for i in 0..4 {
        let r = v[i] as f32;
        out[i] = if negate[i].to_bits() != 0 { -r } else { r };
        let b = x[i].to_bits() & 0x7fff_ffff;
        if b < 0x3980_0000 {
            // |x| < 2^-12: sinf is x, cosf is 1.
            out[i] = if cos { 1.0 } else { x[i] };
        } else if b >= 0x7f80_0000 {
            out[i] = x[i] - x[i];
        } else if b >= 0x4dc9_0fdb {
            // Beyond the medium reduction: rem_pio2_large, in scalar libm.
            out[i] = if cos {
                libm::cosf(x[i])
            } else {
                libm::sinf(x[i])
            };
        }
    }
    out
}

/// Chooses each lane's `(argument, cosine kernel, negate)` by its interval:
/// `[|x| <= pi/4, <= 3pi/4, <= 5pi/4, <= 7pi/4, <= 9pi/4, beyond]`.
#[inline(always)]
fn pick(
    small: wide::f64x4,
    le_5pio4: wide::f64x4,
    le_3pio4: wide::f64x4,
    le_9pio4: wide::f64x4,
    le_7pio4: wide::f64x4,
    c: [(wide::f64x4, wide::f64x4, wide::f64x4); 6],
) -> (wide::f64x4, wide::f64x4, wide::f64x4) {
    let sel = |m: wide::f64x4,
               a: (wide::f64x4, wide::f64x4, wide::f64x4),
               b: (wide::f64x4, wide::f64x4, wide::f64x4)| {
        (m.select(a.0, b.0), m.select(a.1, b.1), m.select(a.2, b.2))
    };
    let upper = sel(le_9pio4, sel(le_7pio4, c[3], c[4]), c[5]);
    let lower = sel(le_3pio4, c[1], c[2]);
    sel(small, c[0], sel(le_5pio4, lower, upper))
}

/// The sine in each lane, bit-identical to `libm::sinf`.
#[inline(always)]
pub fn sinf(x: f32x8) -> f32x8 {
    let a = x.to_array();
    let lo = sincosf4([a[0], a[1], a[2], a[3]], false);
    let hi = sincosf4([a[4], a[5], a[6], a[7]], false);
    f32x8::new([lo[0], lo[1], lo[2], lo[3], hi[0], hi[1], hi[2], hi[3]])
}

/// The cosine in each lane, bit-identical to `libm::cosf`.
#[inline(always)]
pub fn cosf(x: f32x8) -> f32x8 {
    let a = x.to_array();
    let lo = sincosf4([a[0], a[1], a[2], a[3]], true);
    let hi = sincosf4([a[4], a[5], a[6], a[7]], true);
    f32x8::new([lo[0], lo[1], lo[2], lo[3], hi[0], hi[1], hi[2], hi[3]])
}

/// `|x|` in each lane, as `libm::fabsf`.
#[inline(always)]
pub fn fabsf(x: f32x8) -> f32x8 {
    abs(x)
}

/// `libm::fmaxf` in each lane: `y` where `x` is NaN or `x < y`, otherwise
/// `x`, multiplied by one.
#[inline(always)]
pub fn fmaxf(x: f32x8, y: f32x8) -> f32x8 {
    (x.is_nan() | x.simd_lt(y)).select(y, x) * splat(1.0)
}

/// `libm::fminf` in each lane: `x` where `y` is NaN or `x < y`, otherwise
/// `y`, multiplied by one.
#[inline(always)]
pub fn fminf(x: f32x8, y: f32x8) -> f32x8 {
    (y.is_nan() | x.simd_lt(y)).select(x, y) * splat(1.0)
}

/// `libm::floorf` in each lane (signs of zero kept).
#[inline(always)]
pub fn floorf(x: f32x8) -> f32x8 {
    let small = abs(x).simd_lt(splat(TWO23));
    let t = trunc_small(x);
    let t = t.simd_gt(x).select(t - splat(1.0), t);
    small.select(t, x)
}

/// `libm::acosf` of `x` clamped by `libm::fminf(libm::fmaxf(x, -1), 1)`:
/// the core's `Real::r_acos` for `f32`, lane by lane.
#[inline(always)]
pub fn acosf_clamped(x: f32x8) -> f32x8 {
    acosf(fminf(fmaxf(x, splat(-1.0)), splat(1.0)))
}
