//! The lane vector the kernels are generic over: [`wide::f64x4`], or
//! [`Lanes<N>`], an array of `N` lanes that the compiler vectorises for
//! whatever the enclosing function's target features allow.
//!
//! `wide` chooses its representation when the crate is compiled (by
//! `cfg(target_feature)`): built for baseline x86-64, its `f64x4` is two SSE2
//! registers, also inside a function compiled with `avx2` enabled. A kernel
//! instantiated with [`Lanes<4>`] or [`Lanes<8>`] and inlined into a
//! `#[target_feature(enable = "avx2")]` or `"avx512f"` function is compiled
//! with 256-bit or 512-bit instructions instead, which is what run-time
//! dispatch needs: one build, the widest unit the machine has. The
//! operations are the same IEEE operations either way (the compiler does not
//! reassociate or contract floating-point arithmetic when it vectorises), so
//! every instantiation gives the same bits.

use core::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};
use wide::{f64x2, f64x4, u64x4};

/// The unsigned lanes holding a [`Vector`]'s bits.
pub trait Bits: Copy + Add<Output = Self> + BitAnd<Output = Self> + BitOr<Output = Self> {
    /// All lanes `x`.
    fn splat(x: u64) -> Self;
    /// Each lane shifted right by `n < 64`.
    fn unbounded_shr_scalar(self, n: u32) -> Self;
    /// Each lane shifted left by `n < 64`.
    fn unbounded_shl_scalar(self, n: u32) -> Self;
}

/// A vector of `f64` lanes. Masks are vectors too: all bits set (true) or
/// clear (false) in each lane.
pub trait Vector:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + Not<Output = Self>
{
    /// The bits, lane by lane.
    type Bits: Bits;
    /// The number of lanes.
    const LANES: usize;
    /// All lanes `x`.
    fn splat(x: f64) -> Self;
    /// The bits of each lane.
    fn to_bits(self) -> Self::Bits;
    /// The lanes with these bits.
    fn from_bits(b: Self::Bits) -> Self;
    /// Mask of `self < rhs` (false where either is NaN).
    fn simd_lt(self, rhs: Self) -> Self;
    /// Mask of `self > rhs`.
    fn simd_gt(self, rhs: Self) -> Self;
    /// Mask of `self >= rhs`.
    fn simd_ge(self, rhs: Self) -> Self;
    /// Mask of `self == rhs`.
    fn simd_eq(self, rhs: Self) -> Self;
    /// Mask of NaN lanes.
    fn is_nan(self) -> Self;
    /// For a mask `self`: `if_true` where set, `if_false` elsewhere.
    fn select(self, if_true: Self, if_false: Self) -> Self;
    /// For a mask: whether any lane is set.
    fn any(self) -> bool;
    /// The correctly rounded square root of each lane.
    fn sqrt(self) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> f64;
    /// `self` with lane `i` replaced by `x`.
    fn with_lane(self, i: usize, x: f64) -> Self;
}

impl Bits for u64x4 {
    #[inline(always)]
    fn splat(x: u64) -> Self {
        u64x4::splat(x)
    }
    #[inline(always)]
    fn unbounded_shr_scalar(self, n: u32) -> Self {
        u64x4::unbounded_shr_scalar(self, n)
    }
    #[inline(always)]
    fn unbounded_shl_scalar(self, n: u32) -> Self {
        u64x4::unbounded_shl_scalar(self, n)
    }
}

impl Vector for f64x4 {
    type Bits = u64x4;
    const LANES: usize = 4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        f64x4::splat(x)
    }
    #[inline(always)]
    fn to_bits(self) -> u64x4 {
        f64x4::to_bits(self)
    }
    #[inline(always)]
    fn from_bits(b: u64x4) -> Self {
        f64x4::from_bits(b)
    }
    #[inline(always)]
    fn simd_lt(self, rhs: Self) -> Self {
        f64x4::simd_lt(self, rhs)
    }
    #[inline(always)]
    fn simd_gt(self, rhs: Self) -> Self {
        f64x4::simd_gt(self, rhs)
    }
    #[inline(always)]
    fn simd_ge(self, rhs: Self) -> Self {
        f64x4::simd_ge(self, rhs)
    }
    #[inline(always)]
    fn simd_eq(self, rhs: Self) -> Self {
        f64x4::simd_eq(self, rhs)
    }
    #[inline(always)]
    fn is_nan(self) -> Self {
        f64x4::is_nan(self)
    }
    #[inline(always)]
    fn select(self, if_true: Self, if_false: Self) -> Self {
        f64x4::select(self, if_true, if_false)
    }
    #[inline(always)]
    fn any(self) -> bool {
        f64x4::any(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x4::sqrt(self)
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        // Out of range reads 0 (callers index below `LANES`): no panic.
        self.to_array().get(i).copied().unwrap_or(0.0)
    }
    #[inline(always)]
    fn with_lane(self, i: usize, x: f64) -> Self {
        let mut a = self.to_array();
        if let Some(slot) = a.get_mut(i) {
            *slot = x;
        }
        f64x4::new(a)
    }
}

/// `N` `f64` lanes as a plain array, operated on lane by lane with `f64`
/// arithmetic that the compiler vectorises (`N` must be even).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes<const N: usize>(pub [f64; N]);

/// The bits of a [`Lanes<N>`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LaneBits<const N: usize>(pub [u64; N]);

/// A mask lane from a comparison.
#[inline(always)]
fn mask(b: bool) -> f64 {
    f64::from_bits((b as u64).wrapping_neg())
}

macro_rules! lanes_binop {
    ($t:ident, $tr:ident, $f:ident, $e:ty, |$a:ident, $b:ident| $body:expr) => {
        impl<const N: usize> $tr for $t<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, rhs: Self) -> Self {
                let mut o = self.0;
                for (o, &r) in o.iter_mut().zip(rhs.0.iter()) {
                    let ($a, $b): ($e, $e) = (*o, r);
                    *o = $body;
                }
                $t(o)
            }
        }
    };
}

lanes_binop!(Lanes, Add, add, f64, |a, b| a + b);
lanes_binop!(Lanes, Sub, sub, f64, |a, b| a - b);
lanes_binop!(Lanes, Mul, mul, f64, |a, b| a * b);
lanes_binop!(Lanes, Div, div, f64, |a, b| a / b);
lanes_binop!(Lanes, BitAnd, bitand, f64, |a, b| f64::from_bits(
    a.to_bits() & b.to_bits()
));
lanes_binop!(Lanes, BitOr, bitor, f64, |a, b| f64::from_bits(
    a.to_bits() | b.to_bits()
));
lanes_binop!(LaneBits, Add, add, u64, |a, b| a.wrapping_add(b));
lanes_binop!(LaneBits, BitAnd, bitand, u64, |a, b| a & b);
lanes_binop!(LaneBits, BitOr, bitor, u64, |a, b| a | b);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Lanes(self.0.map(|a| -a))
    }
}

impl<const N: usize> Not for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Lanes(self.0.map(|a| f64::from_bits(!a.to_bits())))
    }
}

impl<const N: usize> Bits for LaneBits<N> {
    #[inline(always)]
    fn splat(x: u64) -> Self {
        LaneBits([x; N])
    }
    #[inline(always)]
    fn unbounded_shr_scalar(self, n: u32) -> Self {
        LaneBits(self.0.map(|a| a >> n))
    }
    #[inline(always)]
    fn unbounded_shl_scalar(self, n: u32) -> Self {
        LaneBits(self.0.map(|a| a << n))
    }
}

macro_rules! lanes_cmp {
    ($f:ident, |$a:ident, $b:ident| $body:expr) => {
        #[inline(always)]
        fn $f(self, rhs: Self) -> Self {
            let mut o = self.0;
            for (o, &r) in o.iter_mut().zip(rhs.0.iter()) {
                let ($a, $b) = (*o, r);
                *o = mask($body);
            }
            Lanes(o)
        }
    };
}

impl<const N: usize> Vector for Lanes<N> {
    type Bits = LaneBits<N>;
    const LANES: usize = N;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes([x; N])
    }
    #[inline(always)]
    fn to_bits(self) -> LaneBits<N> {
        LaneBits(self.0.map(f64::to_bits))
    }
    #[inline(always)]
    fn from_bits(b: LaneBits<N>) -> Self {
        Lanes(b.0.map(f64::from_bits))
    }
    lanes_cmp!(simd_lt, |a, b| a < b);
    lanes_cmp!(simd_gt, |a, b| a > b);
    lanes_cmp!(simd_ge, |a, b| a >= b);
    lanes_cmp!(simd_eq, |a, b| a == b);
    #[inline(always)]
    fn is_nan(self) -> Self {
        Lanes(self.0.map(|a| mask(a.is_nan())))
    }
    #[inline(always)]
    fn select(self, if_true: Self, if_false: Self) -> Self {
        let mut o = self.0;
        for ((o, t), f) in o.iter_mut().zip(if_true.0).zip(if_false.0) {
            let m = o.to_bits();
            *o = f64::from_bits((m & t.to_bits()) | (!m & f.to_bits()));
        }
        Lanes(o)
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().fold(0, |acc, m| acc | m.to_bits()) != 0
    }
    /// Two lanes at a time with `wide`'s `f64x2` square root (`sqrtpd`, or
    /// `vsqrtpd` where AVX is enabled: never the legacy-encoded scalar
    /// `sqrtsd` of `libm`'s x86 square root in an AVX context).
    #[inline(always)]
    fn sqrt(self) -> Self {
        const { assert!(N.is_multiple_of(2), "Lanes<N> needs an even N") };
        let mut o = self.0;
        for pair in o.chunks_exact_mut(2) {
            let r = f64x2::new([pair[0], pair[1]]).sqrt().to_array();
            pair.copy_from_slice(&r);
        }
        Lanes(o)
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        // Out of range reads 0 (callers index below `LANES`): no panic.
        self.0.get(i).copied().unwrap_or(0.0)
    }
    #[inline(always)]
    fn with_lane(mut self, i: usize, x: f64) -> Self {
        if let Some(slot) = self.0.get_mut(i) {
            *slot = x;
        }
        self
    }
}
