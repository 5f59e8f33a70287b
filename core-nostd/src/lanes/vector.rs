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
/// arithmetic that the compiler vectorises. Implemented for `N` = 4 and 8.
///
/// Each operation is written out lane by lane (`[a[0] + b[0], a[1] +
/// b[1], ...]`), not as a loop over `N`: the projection inlines thousands of
/// them into one function, and as loops the optimiser's loop passes, which
/// revisit the whole function for every loop, took minutes per
/// instantiation; straight-line lanes are the same IEEE operations, which
/// the SLP vectoriser packs the same way.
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

/// `f64`s with `a`'s bits and `b`'s combined by `op`.
#[inline(always)]
fn bitwise(a: f64, b: f64, op: impl Fn(u64, u64) -> u64) -> f64 {
    f64::from_bits(op(a.to_bits(), b.to_bits()))
}

/// Every operation of `Lanes<$n>` and `LaneBits<$n>`, one expression per
/// lane index `$i` (the lanes `0..$n`, written out), the square root a
/// pair `($p, $q)` at a time.
macro_rules! lanes_impl {
    ($n:literal; $($i:literal),+; $(($p:literal, $q:literal)),+) => {
        impl Add for Lanes<$n> {
            type Output = Self;
            #[inline(always)]
            fn add(self, r: Self) -> Self {
                Lanes([$(self.0[$i] + r.0[$i]),+])
            }
        }
        impl Sub for Lanes<$n> {
            type Output = Self;
            #[inline(always)]
            fn sub(self, r: Self) -> Self {
                Lanes([$(self.0[$i] - r.0[$i]),+])
            }
        }
        impl Mul for Lanes<$n> {
            type Output = Self;
            #[inline(always)]
            fn mul(self, r: Self) -> Self {
                Lanes([$(self.0[$i] * r.0[$i]),+])
            }
        }
        impl Div for Lanes<$n> {
            type Output = Self;
            #[inline(always)]
            fn div(self, r: Self) -> Self {
                Lanes([$(self.0[$i] / r.0[$i]),+])
            }
        }
        impl BitAnd for Lanes<$n> {
            type Output = Self;
            #[inline(always)]
            fn bitand(self, r: Self) -> Self {
                Lanes([$(bitwise(self.0[$i], r.0[$i], |a, b| a & b)),+])
            }
        }
        impl BitOr for Lanes<$n> {
            type Output = Self;
            #[inline(always)]
            fn bitor(self, r: Self) -> Self {
                Lanes([$(bitwise(self.0[$i], r.0[$i], |a, b| a | b)),+])
            }
        }
        impl Neg for Lanes<$n> {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                Lanes([$(-self.0[$i]),+])
            }
        }
        impl Not for Lanes<$n> {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                Lanes([$(f64::from_bits(!self.0[$i].to_bits())),+])
            }
        }
        impl Add for LaneBits<$n> {
            type Output = Self;
            #[inline(always)]
            fn add(self, r: Self) -> Self {
                LaneBits([$(self.0[$i].wrapping_add(r.0[$i])),+])
            }
        }
        impl BitAnd for LaneBits<$n> {
            type Output = Self;
            #[inline(always)]
            fn bitand(self, r: Self) -> Self {
                LaneBits([$(self.0[$i] & r.0[$i]),+])
            }
        }
        impl BitOr for LaneBits<$n> {
            type Output = Self;
            #[inline(always)]
            fn bitor(self, r: Self) -> Self {
                LaneBits([$(self.0[$i] | r.0[$i]),+])
            }
        }
        impl Bits for LaneBits<$n> {
            #[inline(always)]
            fn splat(x: u64) -> Self {
                LaneBits([x; $n])
            }
            #[inline(always)]
            fn unbounded_shr_scalar(self, n: u32) -> Self {
                LaneBits([$(self.0[$i] >> n),+])
            }
            #[inline(always)]
            fn unbounded_shl_scalar(self, n: u32) -> Self {
                LaneBits([$(self.0[$i] << n),+])
            }
        }
        impl Vector for Lanes<$n> {
            type Bits = LaneBits<$n>;
            const LANES: usize = $n;
            #[inline(always)]
            fn splat(x: f64) -> Self {
                Lanes([x; $n])
            }
            #[inline(always)]
            fn to_bits(self) -> LaneBits<$n> {
                LaneBits([$(self.0[$i].to_bits()),+])
            }
            #[inline(always)]
            fn from_bits(b: LaneBits<$n>) -> Self {
                Lanes([$(f64::from_bits(b.0[$i])),+])
            }
            #[inline(always)]
            fn simd_lt(self, r: Self) -> Self {
                Lanes([$(mask(self.0[$i] < r.0[$i])),+])
            }
            #[inline(always)]
            fn simd_gt(self, r: Self) -> Self {
                Lanes([$(mask(self.0[$i] > r.0[$i])),+])
            }
            #[inline(always)]
            fn simd_ge(self, r: Self) -> Self {
                Lanes([$(mask(self.0[$i] >= r.0[$i])),+])
            }
            #[inline(always)]
            fn simd_eq(self, r: Self) -> Self {
                Lanes([$(mask(self.0[$i] == r.0[$i])),+])
            }
            #[inline(always)]
            fn is_nan(self) -> Self {
                Lanes([$(mask(self.0[$i].is_nan())),+])
            }
            #[inline(always)]
            fn select(self, if_true: Self, if_false: Self) -> Self {
                Lanes([$({
                    let m = self.0[$i].to_bits();
                    f64::from_bits((m & if_true.0[$i].to_bits()) | (!m & if_false.0[$i].to_bits()))
                }),+])
            }
            #[inline(always)]
            fn any(self) -> bool {
                (0 $(| self.0[$i].to_bits())+) != 0
            }
            /// Two lanes at a time with `wide`'s `f64x2` square root
            /// (`sqrtpd`, or `vsqrtpd` where AVX is enabled: never the
            /// legacy-encoded scalar `sqrtsd` of `libm`'s x86 square root
            /// in an AVX context).
            #[inline(always)]
            fn sqrt(self) -> Self {
                let mut o = self.0;
                $(
                    let [a, b] = f64x2::new([o[$p], o[$q]]).sqrt().to_array();
                    (o[$p], o[$q]) = (a, b);
                )+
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
    };
}

lanes_impl!(4; 0, 1, 2, 3; (0, 1), (2, 3));
lanes_impl!(8; 0, 1, 2, 3, 4, 5, 6, 7; (0, 1), (2, 3), (4, 5), (6, 7));
