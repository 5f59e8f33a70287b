//! `sin` and `cos`, lane by lane: ports of `libm::sin` and `libm::cos`
//! (FreeBSD's `s_sin.c`, `s_cos.c`, `k_sin.c`, `k_cos.c` and `e_rem_pio2.c`
//! by way of musl).
//!
//! The reduction `x = n pi/2 + y` is ported for `|x| < 2^20 pi/2`: the
//! special cases near `k pi/2` for `k <= 4` (one subtraction of `k pi/2` in
//! two parts) and the "medium" Cody-Waite reduction with its second and third
//! rounds, all computed and selected per lane. Larger arguments need
//! `rem_pio2_large` (Payne-Hanek, a multi-precision product with a table of
//! `2/pi`'s digits); lanes holding one are recomputed with the scalar `libm`
//! function, which is exact by construction and costs nothing when no lane
//! needs it (the projection's angles are far below `2^20`).

#![allow(clippy::excessive_precision, clippy::approx_constant, clippy::eq_op)]

use super::support::{abs, bits, hi_ge, hi_lt, is_nan, sign_set, small_u64_to_f64};
use super::vector::{Bits, Vector};

const TO_INT: f64 = 1.5 / 2.2204460492503131e-16;
const INV_PIO2: f64 = 6.36619772367581382433e-01; /* 0x3FE45F30, 0x6DC9C883 */
const PIO2_1: f64 = 1.57079632673412561417e+00; /* 0x3FF921FB, 0x54400000 */
const PIO2_1T: f64 = 6.07710050650619224932e-11; /* 0x3DD0B461, 0x1A626331 */
const PIO2_2: f64 = 6.07710050630396597660e-11; /* 0x3DD0B461, 0x1A600000 */
const PIO2_2T: f64 = 2.02226624879595063154e-21; /* 0x3BA3198A, 0x2E037073 */
const PIO2_3: f64 = 2.02226624871116645580e-21; /* 0x3BA3198A, 0x2E000000 */
const PIO2_3T: f64 = 8.47842766036889956997e-32; /* 0x397B839A, 0x252049C1 */

const S1: f64 = -1.66666666666666324348e-01; /* 0xBFC55555, 0x55555549 */
const S2: f64 = 8.33333333332248946124e-03; /* 0x3F811111, 0x1110F8A6 */
const S3: f64 = -1.98412698298579493134e-04; /* 0xBF2A01A0, 0x19C161D5 */
const S4: f64 = 2.75573137070700676789e-06; /* 0x3EC71DE3, 0x57B1FE7D */
const S5: f64 = -2.50507602534068634195e-08; /* 0xBE5AE5E6, 0x8A2B9CEB */
const S6: f64 = 1.58969099521155010221e-10; /* 0x3DE5D93A, 0x5ACFD57C */

const C1: f64 = 4.16666666666666019037e-02; /* 0x3FA55555, 0x5555554C */
const C2: f64 = -1.38888888888741095749e-03; /* 0xBF56C16C, 0x16C15177 */
const C3: f64 = 2.48015872894767294178e-05; /* 0x3EFA01A0, 0x19CB1590 */
const C4: f64 = -2.75573143513906633035e-07; /* 0xBE927E4F, 0x809C52AD */
const C5: f64 = 2.08757232129817482790e-09; /* 0x3E21EE9E, 0xBDB4B1C4 */
const C6: f64 = -1.13596475577881948265e-11; /* 0xBDA8FAE9, 0xBE8838D4 */

/// The high word of `|x|` equals `h` (for non-NaN `x`).
#[inline(always)]
fn hi_eq<V: Vector>(ax: V, h: u32) -> V {
    hi_ge(ax, h) & hi_lt(ax, h + 1)
}

/// The biased exponent field of `x`, as an `f64`.
#[inline(always)]
fn exponent<V: Vector>(x: V) -> V {
    small_u64_to_f64(x.to_bits().unbounded_shr_scalar(52) & bits::<V>(0x7ff))
}

/// `rem_pio2` for `pi/4 < |x| < 2^20 pi/2`: `(n mod 4, y0, y1)`, with
/// `n mod 4` as an `f64` in `{0, 1, 2, 3}`. Other lanes get values that the
/// callers select away.
#[inline(always)]
fn rem_pio2<V: Vector>(x: V, ax: V) -> (V, V, V) {
    let neg = sign_set(x);

    // The medium case: n = rint(x / (pi/2)), then one to three rounds.
    let tmp = x * V::splat(INV_PIO2) + V::splat(TO_INT);
    let f_n = tmp - V::splat(TO_INT);
    // tmp = 1.5 * 2^52 + n: its low mantissa bits are n in two's complement.
    let q_medium = small_u64_to_f64(tmp.to_bits() & bits::<V>(3));
    let r1 = x - f_n * V::splat(PIO2_1);
    let w1 = f_n * V::splat(PIO2_1T);
    let y0_1 = r1 - w1;
    let ex = exponent(ax);
    let second = (ex - exponent(y0_1)).simd_gt(V::splat(16.0));
    let (mut r, mut w, mut y0_medium) = (r1, w1, y0_1);
    // The second and third rounds are computed only when some lane needs
    // them (a branch on all lanes at once: where no lane needs a round, its
    // selects would keep every lane as it is).
    if second.any() {
        let t = r1;
        let wa = f_n * V::splat(PIO2_2);
        let r2 = t - wa;
        let w2 = f_n * V::splat(PIO2_2T) - ((t - r2) - wa);
        let y0_2 = r2 - w2;
        let third = second & (ex - exponent(y0_2)).simd_gt(V::splat(49.0));
        let (mut r_, mut w_, mut y0_) = (r2, w2, y0_2);
        if third.any() {
            let t = r2;
            let wb = f_n * V::splat(PIO2_3);
            let r3 = t - wb;
            let w3 = f_n * V::splat(PIO2_3T) - ((t - r3) - wb);
            let y0_3 = r3 - w3;
            r_ = third.select(r3, r2);
            w_ = third.select(w3, w2);
            y0_ = third.select(y0_3, y0_2);
        }
        r = second.select(r_, r1);
        w = second.select(w_, w1);
        y0_medium = second.select(y0_, y0_1);
    }
    let y1_medium = (r - y0_medium) - w;

    // |x| ~<= 9pi/4 away from the cancellations: x - k pi/2 in two parts,
    // k = 1, 2, 3, 4 by the high word, with x's sign. `x + k*PIO2_1` is
    // `x - (-k)*PIO2_1` exactly, so one signed constant serves both signs.
    let k = hi_lt(ax, 0x4002_d97d).select(
        V::splat(1.0),
        hi_lt(ax, 0x400f_6a7b).select(
            V::splat(2.0),
            hi_lt(ax, 0x4015_fdbd).select(V::splat(3.0), V::splat(4.0)),
        ),
    );
    let s = neg.select(-k, k);
    let c1 = s * V::splat(PIO2_1);
    let c1t = s * V::splat(PIO2_1T);
    let z = x - c1;
    let y0_k = z - c1t;
    let y1_k = (z - y0_k) - c1t;
    // n = s, so n mod 4 is s + 4 for negative s, and 0 for +-4.
    let q_k = neg.select(s + V::splat(4.0), s);
    let q_k = q_k.simd_eq(V::splat(4.0)).select(V::splat(0.0), q_k);

    // |x| ~= pi/2, 2pi/2, 3pi/2, 4pi/2 (cancellation): the medium case.
    let cancel = hi_eq(ax, 0x3ff9_21fb)
        | hi_eq(ax, 0x4009_21fb)
        | hi_eq(ax, 0x4012_d97c)
        | hi_eq(ax, 0x4019_21fb);
    let by_k = hi_lt(ax, 0x401c_463c) & !cancel;
    (
        by_k.select(q_k, q_medium),
        by_k.select(y0_k, y0_medium),
        by_k.select(y1_k, y1_medium),
    )
}

/// [`rem_pio2`] unless every lane is `small` (|x| ~<= pi/4, no reduction).
#[inline(always)]
fn reduce<V: Vector>(x: V, ax: V, small: V) -> (V, V, V) {
    if (!small).any() {
        rem_pio2(x, ax)
    } else {
        (V::splat(0.0), x, V::splat(0.0))
    }
}

/// `k_sin(x, y, 1)`, `k_sin(x, 0, 0)` and `k_cos(x, y)`, sharing `z`.
#[inline(always)]
fn kernels<V: Vector>(x: V, y: V) -> (V, V, V) {
    let z = x * x;
    let w = z * z;
    let r = V::splat(S2)
        + z * (V::splat(S3) + z * V::splat(S4))
        + z * w * (V::splat(S5) + z * V::splat(S6));
    let v = z * x;
    let sin0 = x + v * (V::splat(S1) + z * r);
    let sin1 = x - ((z * (V::splat(0.5) * y - v * r) - y) - v * V::splat(S1));

    let rc = z * (V::splat(C1) + z * (V::splat(C2) + z * V::splat(C3)))
        + w * w * (V::splat(C4) + z * (V::splat(C5) + z * V::splat(C6)));
    let hz = V::splat(0.5) * z;
    let wc = V::splat(1.0) - hz;
    let cos = wc + (((V::splat(1.0) - wc) - hz) + (z * rc - x * y));
    (sin1, sin0, cos)
}

/// Recomputes the lanes of `out` selected by `large` with the scalar
/// function: the arguments beyond the ported reduction.
#[inline(always)]
fn scalar_lanes<V: Vector>(x: V, large: V, out: V, f: fn(f64) -> f64) -> V {
    if !large.any() {
        return out;
    }
    let mut o = out;
    for i in 0..V::LANES {
        if large.lane(i).to_bits() != 0 {
            o = o.with_lane(i, f(x.lane(i)));
        }
    }
    o
}

/// The sine in each lane, bit-identical to `libm::sin`.
#[inline(always)]
pub fn sin<V: Vector>(x: V) -> V {
    let ax = abs(x);
    // ix <= 0x3fe921fb: |x| ~<= pi/4, no reduction (y = 0, k_sin's iy = 0).
    let small = hi_lt(ax, 0x3fe9_21fc);
    let (q, y0, y1) = reduce(x, ax, small);
    let y0 = small.select(x, y0);
    let y1 = small.select(V::splat(0.0), y1);
    let (ks1, ks0, kc) = kernels(y0, y1);

    let reduced = q.simd_eq(V::splat(0.0)).select(
        ks1,
        q.simd_eq(V::splat(1.0))
            .select(kc, q.simd_eq(V::splat(2.0)).select(-ks1, -kc)),
    );
    // ix < 0x3e500000: x itself.
    let near = hi_lt(ax, 0x3e50_0000).select(x, ks0);
    let out = small.select(near, reduced);
    // Infinities and NaN: x - x.
    let out = (is_nan(x) | ax.simd_eq(V::splat(f64::INFINITY))).select(x - x, out);
    scalar_lanes(x, large_lanes(ax), out, libm::sin)
}

/// The cosine in each lane, bit-identical to `libm::cos`.
#[inline(always)]
pub fn cos<V: Vector>(x: V) -> V {
    let ax = abs(x);
    let small = hi_lt(ax, 0x3fe9_21fc);
    let (q, y0, y1) = reduce(x, ax, small);
    let y0 = small.select(x, y0);
    let y1 = small.select(V::splat(0.0), y1);
    let (ks1, _, kc) = kernels(y0, y1);

    let reduced = q.simd_eq(V::splat(0.0)).select(
        kc,
        q.simd_eq(V::splat(1.0))
            .select(-ks1, q.simd_eq(V::splat(2.0)).select(-kc, ks1)),
    );
    // ix < 0x3e46a09e (|x| < 2^-27 sqrt 2): 1, as `x as i32 == 0` always
    // holds there.
    let near = hi_lt(ax, 0x3e46_a09e).select(V::splat(1.0), kc);
    let out = small.select(near, reduced);
    let out = (is_nan(x) | ax.simd_eq(V::splat(f64::INFINITY))).select(x - x, out);
    scalar_lanes(x, large_lanes(ax), out, libm::cos)
}

/// Finite lanes with `|x| >= 2^20 pi/2` (ix >= 0x413921fb), which need
/// `rem_pio2_large`.
#[inline(always)]
fn large_lanes<V: Vector>(ax: V) -> V {
    hi_ge(ax, 0x4139_21fb) & ax.simd_lt(V::splat(f64::INFINITY))
}
