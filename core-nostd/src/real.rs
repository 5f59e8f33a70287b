//! The scalar type: `f32` on the MCU, `f64` in the studies, one code path.
//!
//! Every transcendental the core evaluates goes through [`Real`], and every
//! implementation of [`Real`] calls `libm`, the pure-Rust port of musl's maths
//! library. Its results are the same bits on every target, which the platform
//! maths library (and the x87 / NEON / VFP hardware behind it) does not
//! promise. The core never calls `mul_add`: a fused multiply-add rounds once
//! where `a * b + c` rounds twice, so using it on one target and not another
//! would change results.
//!
//! Error bounds are musl's: `sqrt` is correctly rounded (IEEE 754 requires it);
//! `exp`, `ln`, `log2`, `sin`, `cos`, `acos`, `atan2` are within 1 ulp.

use core::fmt::{Debug, Display};
use serde::{Serialize, de::DeserializeOwned};

/// A floating-point scalar the core can compute with.
///
/// Implemented for `f32` and `f64`. The methods are prefixed `r_` so that they
/// never collide with `nalgebra`'s or `core`'s methods of the same name: a call
/// such as `x.r_sqrt()` is visibly the deterministic one.
///
/// ```
/// use intent_core::Real;
/// assert_eq!(4.0_f64.r_sqrt(), 2.0);
/// assert_eq!(f32::lit(0.5), 0.5_f32);
/// ```
pub trait Real:
    nalgebra::RealField + Copy + Default + Debug + Display + Serialize + DeserializeOwned
{
    /// Converts an `f64` literal (rounded to nearest for `f32`).
    fn lit(x: f64) -> Self;
    /// Widens to `f64` (exact for both implementations).
    fn to_f64(self) -> f64;
    /// The raw IEEE 754 bits, widened to 64 bits, for bit-for-bit comparison.
    fn to_bits64(self) -> u64;
    /// True when neither NaN nor infinite.
    fn r_is_finite(self) -> bool;
    /// True when NaN.
    fn r_is_nan(self) -> bool;
    /// Square root (correctly rounded).
    fn r_sqrt(self) -> Self;
    /// Natural exponential.
    fn r_exp(self) -> Self;
    /// Natural logarithm.
    fn r_ln(self) -> Self;
    /// Base-2 logarithm.
    fn r_log2(self) -> Self;
    /// Sine (radians).
    fn r_sin(self) -> Self;
    /// Cosine (radians).
    fn r_cos(self) -> Self;
    /// Arc cosine; the argument is clamped to `[-1, 1]` first, so rounding
    /// noise just outside the domain gives `0` or `pi`, never NaN.
    fn r_acos(self) -> Self;
    /// Four-quadrant arc tangent of `self / x`.
    fn r_atan2(self, x: Self) -> Self;
    /// Absolute value (clears the sign bit).
    fn r_abs(self) -> Self;
    /// Larger of two values; NaN loses to a number.
    fn r_max(self, other: Self) -> Self;
    /// Smaller of two values; NaN loses to a number.
    fn r_min(self, other: Self) -> Self;
    /// Round towards negative infinity.
    fn r_floor(self) -> Self;
}

macro_rules! impl_real {
    ($t:ty, $bits:ty, $sqrt:path, $exp:path, $ln:path, $log2:path, $sin:path, $cos:path,
     $acos:path, $atan2:path, $fabs:path, $fmax:path, $fmin:path, $floor:path) => {
        impl Real for $t {
            #[inline]
            fn lit(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn to_bits64(self) -> u64 {
                <$bits>::from(self.to_bits()) as u64
            }
            #[inline]
            fn r_is_finite(self) -> bool {
                self.is_finite()
            }
            #[inline]
            fn r_is_nan(self) -> bool {
                self.is_nan()
            }
            #[inline]
            fn r_sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline]
            fn r_exp(self) -> Self {
                $exp(self)
            }
            #[inline]
            fn r_ln(self) -> Self {
                $ln(self)
            }
            #[inline]
            fn r_log2(self) -> Self {
                $log2(self)
            }
            #[inline]
            fn r_sin(self) -> Self {
                $sin(self)
            }
            #[inline]
            fn r_cos(self) -> Self {
                $cos(self)
            }
            #[inline]
            fn r_acos(self) -> Self {
                $acos($fmin($fmax(self, -1.0), 1.0))
            }
            #[inline]
            fn r_atan2(self, x: Self) -> Self {
                $atan2(self, x)
            }
            #[inline]
            fn r_abs(self) -> Self {
                $fabs(self)
            }
            #[inline]
            fn r_max(self, other: Self) -> Self {
                $fmax(self, other)
            }
            #[inline]
            fn r_min(self, other: Self) -> Self {
                $fmin(self, other)
            }
            #[inline]
            fn r_floor(self) -> Self {
                $floor(self)
            }
        }
    };
}

impl_real!(
    f32,
    u32,
    libm::sqrtf,
    libm::expf,
    libm::logf,
    libm::log2f,
    libm::sinf,
    libm::cosf,
    libm::acosf,
    libm::atan2f,
    libm::fabsf,
    libm::fmaxf,
    libm::fminf,
    libm::floorf
);
impl_real!(
    f64,
    u64,
    libm::sqrt,
    libm::exp,
    libm::log,
    libm::log2,
    libm::sin,
    libm::cos,
    libm::acos,
    libm::atan2,
    libm::fabs,
    libm::fmax,
    libm::fmin,
    libm::floor
);

/// `pi` in the caller's precision.
#[inline]
pub fn pi<R: Real>() -> R {
    R::lit(core::f64::consts::PI)
}

/// Wraps an angle to `(-pi, pi]`.
///
/// Non-finite input is returned unchanged (the caller validates finiteness).
/// Every finite input lands in `(-pi, pi]`; beyond about `1e15` (f64) the
/// input carries no digits below `2 pi` and the result, though in range, is
/// not the true remainder.
///
/// ```
/// use intent_core::real::wrap_angle;
/// let w: f64 = wrap_angle(3.0 * core::f64::consts::PI);
/// assert!((w - core::f64::consts::PI).abs() < 1e-12);
/// assert_eq!(wrap_angle(0.25_f64), 0.25);
/// ```
pub fn wrap_angle<R: Real>(a: R) -> R {
    if !a.r_is_finite() {
        return a;
    }
    let p = pi::<R>();
    if a > -p && a <= p {
        return a;
    }
    let two_pi = p + p;
    let mut w = a - two_pi * ((a + p) / two_pi).r_floor();
    // `w` is now in [-pi, pi) up to rounding; move the closed end to +pi.
    if w <= -p {
        w += two_pi;
    }
    if w > p {
        w -= two_pi;
    }
    if w > -p && w <= p {
        return w;
    }
    // Far from zero the remainder in R has lost its digits (f32 above about
    // 1e7): take it in f64, then clamp what rounding leaves outside.
    let a64 = a.to_f64();
    let tau = 2.0 * core::f64::consts::PI;
    let w64 = a64 - tau * libm::floor((a64 + core::f64::consts::PI) / tau);
    let w = R::lit(w64);
    if w > -p && w <= p { w } else { p }
}
