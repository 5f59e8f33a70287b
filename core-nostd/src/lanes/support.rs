//! Lane-wise building blocks shared by the kernels.
//!
//! Everything here is exact: each helper is either a bit operation, a
//! comparison, or a float operation whose result is representable (so that
//! rounding cannot occur). None of them is a place where a lane may differ
//! from the scalar code.

use super::vector::{Bits, Vector};

/// The sign bit of an `f64`.
pub(crate) const SIGN: u64 = 0x8000_0000_0000_0000;
/// `2^52`: below it, every integer is an `f64`, and adding it to a value in
/// `[0, 2^52)` rounds the value to an integer.
const TWO52: f64 = 4_503_599_627_370_496.0;

/// All lanes' bits `x`.
#[inline(always)]
pub(crate) fn bits<V: Vector>(x: u64) -> V::Bits {
    <V::Bits as Bits>::splat(x)
}

/// All lanes the `f64` whose bits are `b`.
#[inline(always)]
pub(crate) fn splat_bits<V: Vector>(b: u64) -> V {
    V::splat(f64::from_bits(b))
}

/// `|x|`: clears the sign bit, as `libm::fabs` does.
#[inline(always)]
pub(crate) fn abs<V: Vector>(x: V) -> V {
    V::from_bits(x.to_bits() & bits::<V>(!SIGN))
}

/// The mask of lanes whose sign bit is set (negative numbers, `-0.0`,
/// negative NaNs), computed with a float comparison: `copysign(1, x) < 0`.
#[inline(always)]
pub(crate) fn sign_set<V: Vector>(x: V) -> V {
    let one_signed = V::from_bits((x.to_bits() & bits::<V>(SIGN)) | bits::<V>(1.0f64.to_bits()));
    one_signed.simd_lt(V::splat(0.0))
}

/// The mask of NaN lanes (`x != x`).
#[inline(always)]
pub(crate) fn is_nan<V: Vector>(x: V) -> V {
    x.is_nan()
}

/// For `ax = |x|` not NaN: the mask of lanes whose high word (the upper 32
/// bits of `|x|`, musl's `ix`) is at least `hw`.
///
/// For non-negative non-NaN floats the order of the bit patterns is the order
/// of the values, and `ix >= hw` is `bits(|x|) >= hw << 32`. NaN lanes come
/// out false (as integers they would compare true): callers handle NaN first.
#[inline(always)]
pub(crate) fn hi_ge<V: Vector>(ax: V, hw: u32) -> V {
    ax.simd_ge(splat_bits::<V>(u64::from(hw) << 32))
}

/// For `ax = |x|` not NaN: the mask of lanes whose high word is below `hw`
/// (NaN lanes come out false, as they would as integers).
#[inline(always)]
pub(crate) fn hi_lt<V: Vector>(ax: V, hw: u32) -> V {
    ax.simd_lt(splat_bits::<V>(u64::from(hw) << 32))
}

/// An integer below `2^52` held in a `u64` lane, as an `f64` (exact).
#[inline(always)]
pub(crate) fn small_u64_to_f64<V: Vector>(u: V::Bits) -> V {
    V::from_bits(u | bits::<V>(TWO52.to_bits())) - V::splat(TWO52)
}

/// The high words of `|x|` (a `u32` in each lane) as `f64`s, exact, so that
/// musl's integer comparisons of high words can be float comparisons.
#[inline(always)]
pub(crate) fn high_word_f64<V: Vector>(ax: V) -> V {
    small_u64_to_f64(ax.to_bits().unbounded_shr_scalar(32))
}

/// Rounds toward zero, for `|t| < 2^52` (the result is exact; lanes outside
/// that range get an unspecified value and must be selected away).
///
/// `(|t| + 2^52) - 2^52` is `|t|` rounded to the nearest integer (both
/// operations are exact but the first rounds); stepping down by one where
/// that went up gives the truncation, and the sign is put back.
#[inline(always)]
pub(crate) fn trunc_small<V: Vector>(t: V) -> V {
    let a = abs(t);
    let r = (a + V::splat(TWO52)) - V::splat(TWO52);
    let r = r.simd_gt(a).select(r - V::splat(1.0), r);
    V::from_bits(r.to_bits() | (t.to_bits() & bits::<V>(SIGN)))
}

/// `2^n` for integer-valued `n` in `[-1022, 1023]`, built from its exponent
/// field.
#[inline(always)]
fn pow2<V: Vector>(n: V) -> V {
    // The low 11 bits of `n + 1023 + 2^52` are the biased exponent `n + 1023`;
    // shifting left by 52 discards the rest.
    let biased = (n + V::splat(1023.0 + TWO52)).to_bits();
    V::from_bits(biased.unbounded_shl_scalar(52))
}

/// `libm`'s `scalbn(x, n)` lane by lane, for integer-valued `n` with
/// `|n| < 2^31`: the same pre-scaling multiplications in the same order, then
/// the multiplication by `2^n`.
#[inline(always)]
pub(crate) fn scalbn<V: Vector>(mut x: V, mut n: V) -> V {
    const EXP_MAX: f64 = 1023.0;
    const EXP_MIN: f64 = -1022.0;
    // 2^1023.
    let f_exp_max = splat_bits::<V>(0x7fe0_0000_0000_0000);
    // 2^-1022 * 2^53 (exact), as libm computes it.
    let mul = splat_bits::<V>(0x0010_0000_0000_0000) * splat_bits::<V>(0x4340_0000_0000_0000);
    // -EXP_MIN - 53.
    let add = V::splat(969.0);
    let up = n.simd_gt(V::splat(EXP_MAX));
    let down = n.simd_lt(V::splat(EXP_MIN));
    // The common case, all lanes in range: the pre-scaling selects below
    // would keep every lane as it is, so they are skipped (a branch on all
    // lanes at once, which changes no lane's result).
    if !(up | down).any() {
        return x * pow2(n);
    }

    // n > EXP_MAX: up to two multiplications by 2^1023, then a clamp.
    x = up.select(x * f_exp_max, x);
    n = up.select(n - V::splat(EXP_MAX), n);
    let up2 = up & n.simd_gt(V::splat(EXP_MAX));
    x = up2.select(x * f_exp_max, x);
    n = up2.select(n - V::splat(EXP_MAX), n);
    let up3 = up2 & n.simd_gt(V::splat(EXP_MAX));
    n = up3.select(V::splat(EXP_MAX), n);

    // n < EXP_MIN: up to two multiplications by 2^-969, then a clamp.
    x = down.select(x * mul, x);
    n = down.select(n + add, n);
    let down2 = down & n.simd_lt(V::splat(EXP_MIN));
    x = down2.select(x * mul, x);
    n = down2.select(n + add, n);
    let down3 = down2 & n.simd_lt(V::splat(EXP_MIN));
    n = down3.select(V::splat(EXP_MIN), n);

    x * pow2(n)
}
