//! `acos`, `atan` and `atan2`, lane by lane: ports of `libm::acos`,
//! `libm::atan` and `libm::atan2` (FreeBSD's `e_acos.c`, `s_atan.c` and
//! `e_atan2.c` by way of musl).
//!
//! `atan`'s four-entry tables `atanhi` / `atanlo`, indexed by the reduction
//! interval, become a per-lane gather (a chain of selects); `atan2`'s
//! quadrant `match` becomes selects on the signs.

// `0 / (x - x)` is musl's way to make the NaN: kept as written.
#![allow(clippy::excessive_precision, clippy::approx_constant, clippy::eq_op)]

use super::support::{abs, bits, hi_ge, hi_lt, high_word_f64, is_nan, sign_set, splat_bits};
use super::vector::Vector;

const PIO2_HI: f64 = 1.57079632679489655800e+00; /* 0x3FF921FB, 0x54442D18 */
const PIO2_LO: f64 = 6.12323399573676603587e-17; /* 0x3C91A626, 0x33145C07 */
const PS0: f64 = 1.66666666666666657415e-01; /* 0x3FC55555, 0x55555555 */
const PS1: f64 = -3.25565818622400915405e-01; /* 0xBFD4D612, 0x03EB6F7D */
const PS2: f64 = 2.01212532134862925881e-01; /* 0x3FC9C155, 0x0E884455 */
const PS3: f64 = -4.00555345006794114027e-02; /* 0xBFA48228, 0xB5688F3B */
const PS4: f64 = 7.91534994289814532176e-04; /* 0x3F49EFE0, 0x7501B288 */
const PS5: f64 = 3.47933107596021167570e-05; /* 0x3F023DE1, 0x0DFDF709 */
const QS1: f64 = -2.40339491173441421878e+00; /* 0xC0033A27, 0x1C8A2D4B */
const QS2: f64 = 2.02094576023350569471e+00; /* 0x40002AE5, 0x9C598AC8 */
const QS3: f64 = -6.88283971605453293030e-01; /* 0xBFE6066C, 0x1B8D0159 */
const QS4: f64 = 7.70381505559019352791e-02; /* 0x3FB3B8C5, 0xB12E9282 */

/// `acos`'s rational approximation `R(z)`.
#[inline(always)]
fn r<V: Vector>(z: V) -> V {
    let p = z
        * (V::splat(PS0)
            + z * (V::splat(PS1)
                + z * (V::splat(PS2)
                    + z * (V::splat(PS3) + z * (V::splat(PS4) + z * V::splat(PS5))))));
    let q = V::splat(1.0)
        + z * (V::splat(QS1) + z * (V::splat(QS2) + z * (V::splat(QS3) + z * V::splat(QS4))));
    p / q
}

/// The arc cosine in each lane, bit-identical to `libm::acos`.
///
/// The three interval branches (`|x| < 0.5`, `x <= -0.5`, `x >= 0.5`) each
/// need one `R(z)`; the lanes' `z` are selected first so that one `R` and one
/// square root serve all lanes.
#[inline(always)]
pub fn acos<V: Vector>(x: V) -> V {
    let x1p_120f = splat_bits::<V>(0x3870_0000_0000_0000);
    let ax = abs(x);
    let neg = sign_set(x);

    // |x| < 0.5: z = x * x.
    let small = hi_lt(ax, 0x3fe0_0000);
    // Otherwise z = (1 - |x|) / 2, written as the scalar code writes it.
    let z_neg = (V::splat(1.0) + x) * V::splat(0.5);
    let z_pos = (V::splat(1.0) - x) * V::splat(0.5);
    let z = small.select(x * x, neg.select(z_neg, z_pos));
    let rz = r(z);
    let s = z.sqrt();

    // |x| < 0.5.
    let r_small = V::splat(PIO2_HI) - (x - (V::splat(PIO2_LO) - x * rz));
    let r_tiny = V::splat(PIO2_HI) + x1p_120f;
    // ix <= 0x3c600000.
    let tiny = hi_lt(ax, 0x3c60_0001);
    let r_small = tiny.select(r_tiny, r_small);

    // x <= -0.5.
    let w_neg = rz * s - V::splat(PIO2_LO);
    let r_neg = V::splat(2.0) * (V::splat(PIO2_HI) - (s + w_neg));

    // x >= 0.5: df is s with its low word cleared.
    let df = V::from_bits(s.to_bits() & bits::<V>(0xffff_ffff_0000_0000));
    let c = (z - df * df) / (s + df);
    let w_pos = rz * s + c;
    let r_pos = V::splat(2.0) * (df + w_pos);

    let main = small.select(r_small, neg.select(r_neg, r_pos));

    // |x| >= 1 or NaN: acos(1) = 0, acos(-1) = pi, otherwise NaN as 0 / (x - x).
    let out = hi_ge(ax, 0x3ff0_0000) | is_nan(x);
    let edge = x
        .simd_eq(V::splat(1.0))
        .select(V::splat(0.0), V::splat(0.0) / (x - x));
    let edge = x
        .simd_eq(V::splat(-1.0))
        .select(V::splat(2.0) * V::splat(PIO2_HI) + x1p_120f, edge);
    out.select(edge, main)
}

/// `libm::acos` of `x` clamped to `[-1, 1]` by `libm::fmin(libm::fmax(x,
/// -1), 1)`: the core's `Real::r_acos`, lane by lane.
#[inline(always)]
pub fn acos_clamped<V: Vector>(x: V) -> V {
    acos(super::basic::fmin(
        super::basic::fmax(x, V::splat(-1.0)),
        V::splat(1.0),
    ))
}

const ATANHI: [f64; 4] = [
    4.63647609000806093515e-01, /* atan(0.5)hi 0x3FDDAC67, 0x0561BB4F */
    7.85398163397448278999e-01, /* atan(1.0)hi 0x3FE921FB, 0x54442D18 */
    9.82793723247329054082e-01, /* atan(1.5)hi 0x3FEF730B, 0xD281F69B */
    1.57079632679489655800e+00, /* atan(inf)hi 0x3FF921FB, 0x54442D18 */
];

const ATANLO: [f64; 4] = [
    2.26987774529616870924e-17, /* atan(0.5)lo 0x3C7A2B7F, 0x222F65E2 */
    3.06161699786838301793e-17, /* atan(1.0)lo 0x3C81A626, 0x33145C07 */
    1.39033110312309984516e-17, /* atan(1.5)lo 0x3C700788, 0x7AF0CBBD */
    6.12323399573676603587e-17, /* atan(inf)lo 0x3C91A626, 0x33145C07 */
];

const AT: [f64; 11] = [
    3.33333333333329318027e-01,  /* 0x3FD55555, 0x5555550D */
    -1.99999999998764832476e-01, /* 0xBFC99999, 0x9998EBC4 */
    1.42857142725034663711e-01,  /* 0x3FC24924, 0x920083FF */
    -1.11111104054623557880e-01, /* 0xBFBC71C6, 0xFE231671 */
    9.09088713343650656196e-02,  /* 0x3FB745CD, 0xC54C206E */
    -7.69187620504482999495e-02, /* 0xBFB3B0F2, 0xAF749A6D */
    6.66107313738753120669e-02,  /* 0x3FB10D66, 0xA0D03D51 */
    -5.83357013379057348645e-02, /* 0xBFADDE2D, 0x52DEFD9A */
    4.97687799461593236017e-02,  /* 0x3FA97B4B, 0x24760DEB */
    -3.65315727442169155270e-02, /* 0xBFA2B444, 0x2C6A6C2F */
    1.62858201153657823623e-02,  /* 0x3F90AD3A, 0xE322DA11 */
];

/// The arc tangent in each lane, bit-identical to `libm::atan`.
#[inline(always)]
pub fn atan<V: Vector>(x: V) -> V {
    let ax = abs(x);
    let neg = sign_set(x);

    // The reduction intervals, by the high word of |x|.
    let lt_0_4375 = hi_lt(ax, 0x3fdc_0000);
    let lt_0_6875 = hi_lt(ax, 0x3fe6_0000);
    let lt_1_1875 = hi_lt(ax, 0x3ff3_0000);
    let lt_2_4375 = hi_lt(ax, 0x4003_8000);

    // id 0: (2|x| - 1) / (2 + |x|); id 1: (|x| - 1) / (|x| + 1);
    // id 2: (|x| - 1.5) / (1 + 1.5|x|); id 3: -1 / |x|. One division.
    let num = lt_0_6875.select(
        V::splat(2.0) * ax - V::splat(1.0),
        lt_1_1875.select(
            ax - V::splat(1.0),
            lt_2_4375.select(ax - V::splat(1.5), V::splat(-1.0)),
        ),
    );
    let den = lt_0_6875.select(
        V::splat(2.0) + ax,
        lt_1_1875.select(
            ax + V::splat(1.0),
            lt_2_4375.select(V::splat(1.0) + V::splat(1.5) * ax, ax),
        ),
    );
    // id -1 keeps x itself (with its sign).
    let xr = lt_0_4375.select(x, num / den);

    let z = xr * xr;
    let w = z * z;
    let a = |i: usize| V::splat(AT[i]);
    let s1 = z * (a(0) + w * (a(2) + w * (a(4) + w * (a(6) + w * (a(8) + w * a(10))))));
    let s2 = w * (a(1) + w * (a(3) + w * (a(5) + w * (a(7) + w * a(9)))));

    let r_id_m1 = xr - xr * (s1 + s2);

    let gather = |t: &[f64; 4]| {
        lt_0_6875.select(
            V::splat(t[0]),
            lt_1_1875.select(
                V::splat(t[1]),
                lt_2_4375.select(V::splat(t[2]), V::splat(t[3])),
            ),
        )
    };
    let zr = gather(&ATANHI) - (xr * (s1 + s2) - gather(&ATANLO) - xr);
    let r_id = neg.select(-zr, zr);

    let main = lt_0_4375.select(r_id_m1, r_id);

    // |x| < 2^-27: x.
    let main = hi_lt(ax, 0x3e40_0000).select(x, main);
    // |x| >= 2^66: +-(atanhi[3] + tiny), NaN: x.
    let huge_z = V::splat(ATANHI[3]) + splat_bits::<V>(0x0380_0000);
    let huge = hi_ge(ax, 0x4410_0000);
    let main = huge.select(neg.select(-huge_z, huge_z), main);
    is_nan(x).select(x, main)
}

const PI: f64 = 3.1415926535897931160E+00; /* 0x400921FB, 0x54442D18 */
const PI_LO: f64 = 1.2246467991473531772E-16; /* 0x3CA1A626, 0x33145C07 */

/// The four-quadrant arc tangent of `y / x` in each lane, bit-identical to
/// `libm::atan2(y, x)`.
///
/// The scalar code calls `atan` either on `y` (when `x == 1`) or on
/// `|y / x|`; here each lane's argument is selected and one lane-wise `atan`
/// serves all lanes.
#[inline(always)]
pub fn atan2<V: Vector>(y: V, x: V) -> V {
    let ax = abs(x);
    let ay = abs(y);
    let sy = sign_set(y);
    let sx = sign_set(x);
    let x_is_one = x.simd_eq(V::splat(1.0));

    let atan_arg = x_is_one.select(y, abs(y / x));
    let at = atan(atan_arg);

    // The general case: z = atan(|y / x|), or 0 when x < 0 and
    // |y / x| < 2^-64 (iy + (64 << 20) < ix).
    let ix = high_word_f64(ax);
    let iy = high_word_f64(ay);
    let offset = V::splat(f64::from(64u32 << 20));
    let z = (sx & (iy + offset).simd_lt(ix)).select(V::splat(0.0), at);
    let general = sx.select(
        sy.select(
            (z - V::splat(PI_LO)) - V::splat(PI),
            V::splat(PI) - (z - V::splat(PI_LO)),
        ),
        sy.select(-z, z),
    );

    let half_pi = sy.select(V::splat(-PI / 2.0), V::splat(PI / 2.0));
    // |y / x| > 2^64 (ix + (64 << 20) < iy) or y infinite: +-pi / 2.
    let steep = (ix + offset).simd_lt(iy) | ay.simd_eq(V::splat(f64::INFINITY));
    let r = steep.select(half_pi, general);

    // x infinite.
    let both_inf = sx.select(
        sy.select(V::splat(-3.0 * PI / 4.0), V::splat(3.0 * PI / 4.0)),
        sy.select(V::splat(-PI / 4.0), V::splat(PI / 4.0)),
    );
    let x_inf_only = sx.select(
        sy.select(V::splat(-PI), V::splat(PI)),
        sy.select(V::splat(-0.0), V::splat(0.0)),
    );
    let x_inf = ax.simd_eq(V::splat(f64::INFINITY));
    let r = x_inf.select(
        ay.simd_eq(V::splat(f64::INFINITY))
            .select(both_inf, x_inf_only),
        r,
    );

    // x = 0: +-pi / 2.
    let r = x.simd_eq(V::splat(0.0)).select(half_pi, r);
    // y = 0: y itself for x positive, +-pi for x negative.
    let y_zero = sx.select(sy.select(V::splat(-PI), V::splat(PI)), y);
    let r = y.simd_eq(V::splat(0.0)).select(y_zero, r);
    // x = 1: atan(y).
    let r = x_is_one.select(at, r);
    // NaN in either: x + y.
    (is_nan(x) | is_nan(y)).select(x + y, r)
}
