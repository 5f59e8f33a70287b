//! The goal distribution `p(t)` (SPEC §2) and the two information measures
//! computed on it: Shannon entropy and KL divergence, both in bits (SPEC §4).

use crate::{MAX_GOALS, Real};
use core::fmt;
use serde::{Deserialize, Serialize};

/// Why a set of weights is not a goal distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DistributionError {
    /// No goals: a distribution needs at least one.
    Empty,
    /// More goals than [`MAX_GOALS`].
    TooManyGoals,
    /// A weight is NaN or infinite.
    NonFinite,
    /// A weight is negative.
    Negative,
    /// All weights are zero, so there is nothing to normalise.
    ZeroMass,
}

impl fmt::Display for DistributionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Empty => "a goal distribution needs at least one goal",
            Self::TooManyGoals => "more goals than the core's capacity",
            Self::NonFinite => "a goal weight is NaN or infinite",
            Self::Negative => "a goal weight is negative",
            Self::ZeroMass => "all goal weights are zero",
        })
    }
}

impl core::error::Error for DistributionError {}

/// A categorical distribution over `1..=MAX_GOALS` goals.
///
/// Always a distribution: every probability is finite and non-negative and they
/// sum to one within rounding (the constructors normalise). It is `Copy` and
/// lives on the stack, because forward projection copies it thousands of times
/// per mode selection.
///
/// ```
/// use intent_core::GoalDistribution;
/// let p = GoalDistribution::<f64>::from_weights(&[1.0, 3.0]).unwrap();
/// assert_eq!(p.probabilities(), &[0.25, 0.75]);
/// assert_eq!(p.argmax(), (1, 0.75));
/// assert_eq!(GoalDistribution::<f64>::uniform(4).unwrap().entropy_bits(), 2.0);
/// ```
#[derive(Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DistributionWire<R>", into = "DistributionWire<R>")]
#[serde(bound = "R: Real")]
pub struct GoalDistribution<R: Real> {
    p: [R; MAX_GOALS],
    len: u8,
}

#[derive(Serialize, Deserialize)]
#[serde(bound = "R: Real")]
struct DistributionWire<R: Real> {
    p: heapless::Vec<R, MAX_GOALS>,
}

impl<R: Real> TryFrom<DistributionWire<R>> for GoalDistribution<R> {
    type Error = DistributionError;
    fn try_from(w: DistributionWire<R>) -> Result<Self, Self::Error> {
        Self::from_probabilities(&w.p)
    }
}

impl<R: Real> From<GoalDistribution<R>> for DistributionWire<R> {
    fn from(d: GoalDistribution<R>) -> Self {
        let mut p = heapless::Vec::new();
        for &x in d.probabilities() {
            // Cannot overflow: both hold MAX_GOALS.
            let _ = p.push(x);
        }
        Self { p }
    }
}

impl<R: Real> fmt::Debug for GoalDistribution<R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.probabilities()).finish()
    }
}

impl<R: Real> GoalDistribution<R> {
    /// The uniform distribution over `n` goals (the rest state of every scheme).
    ///
    /// ```
    /// use intent_core::{GoalDistribution, DistributionError};
    /// assert_eq!(GoalDistribution::<f32>::uniform(2).unwrap().probabilities(), &[0.5, 0.5]);
    /// assert_eq!(GoalDistribution::<f32>::uniform(0), Err(DistributionError::Empty));
    /// ```
    pub fn uniform(n: usize) -> Result<Self, DistributionError> {
        check_len(n)?;
        let mut p = [R::zero(); MAX_GOALS];
        let share = R::one() / R::lit(n as f64);
        for x in p.iter_mut().take(n) {
            *x = share;
        }
        Ok(Self { p, len: n as u8 })
    }

    /// Normalises non-negative finite weights into a distribution.
    ///
    /// ```
    /// use intent_core::{GoalDistribution, DistributionError};
    /// assert_eq!(GoalDistribution::<f64>::from_weights(&[0.0, 0.0]), Err(DistributionError::ZeroMass));
    /// assert_eq!(GoalDistribution::<f64>::from_weights(&[-1.0, 2.0]), Err(DistributionError::Negative));
    /// assert_eq!(GoalDistribution::<f64>::from_weights(&[f64::NAN]), Err(DistributionError::NonFinite));
    /// ```
    pub fn from_weights(weights: &[R]) -> Result<Self, DistributionError> {
        Self::from_weights_floored(weights, R::zero())
    }

    /// Takes probabilities that already sum to one (within `1e-4`) bit for
    /// bit, so that a distribution survives a round trip through the wire
    /// unchanged; anything else is normalised as by
    /// [`from_weights`](Self::from_weights).
    ///
    /// ```
    /// use intent_core::GoalDistribution;
    /// let p = GoalDistribution::<f32>::from_probabilities(&[0.1, 0.9]).unwrap();
    /// assert_eq!(p.probabilities(), &[0.1, 0.9]);
    /// ```
    pub fn from_probabilities(p: &[R]) -> Result<Self, DistributionError> {
        let checked = Self::from_weights(p)?;
        let mut sum = R::zero();
        for &x in p {
            sum += x;
        }
        if (sum - R::one()).r_abs() > R::lit(1e-4) {
            return Ok(checked);
        }
        let mut out = [R::zero(); MAX_GOALS];
        for (dst, &x) in out.iter_mut().zip(p) {
            *dst = x;
        }
        Ok(Self {
            p: out,
            len: checked.len,
        })
    }

    /// Normalises weights, then raises every probability below `floor` to
    /// `floor` and normalises again. This is the collapse guard of every
    /// inference scheme: no goal's probability can reach zero, so a later
    /// contrary command can always revive it and the KL divergence against it
    /// stays finite. A `floor` that is not in `[0, 1/n)` is treated as zero.
    pub fn from_weights_floored(weights: &[R], floor: R) -> Result<Self, DistributionError> {
        let n = weights.len();
        check_len(n)?;
        let mut p = [R::zero(); MAX_GOALS];
        let mut total = R::zero();
        for (dst, &w) in p.iter_mut().zip(weights) {
            if !w.r_is_finite() {
                return Err(DistributionError::NonFinite);
            }
            if w < R::zero() {
                return Err(DistributionError::Negative);
            }
            *dst = w;
            total += w;
        }
        if !total.r_is_finite() {
            // Finite weights whose sum overflows: scale down first.
            let mut biggest = R::zero();
            for &w in weights {
                biggest = biggest.r_max(w);
            }
            total = R::zero();
            for x in p.iter_mut().take(n) {
                *x /= biggest;
                total += *x;
            }
        }
        if total <= R::zero() {
            return Err(DistributionError::ZeroMass);
        }
        for x in p.iter_mut().take(n) {
            *x /= total;
        }
        let mut d = Self { p, len: n as u8 };
        let floor_ok = floor > R::zero() && floor * R::lit(n as f64) < R::one();
        if floor_ok {
            d.apply_floor(floor);
        }
        Ok(d)
    }

    /// Number of goals.
    #[inline]
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    /// Always false: a distribution has at least one goal. Present for the
    /// `len`/`is_empty` convention.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The probabilities, one per goal, in goal order.
    #[inline]
    pub fn probabilities(&self) -> &[R] {
        // `len <= MAX_GOALS` is an invariant of every constructor.
        self.p.get(..self.len()).unwrap_or(&[])
    }

    /// The most probable goal `g*` and its probability. Ties go to the lowest
    /// index (SPEC §2).
    pub fn argmax(&self) -> (usize, R) {
        let mut best = 0;
        let mut best_p = R::zero();
        for (i, &x) in self.probabilities().iter().enumerate() {
            if i == 0 || x > best_p {
                best = i;
                best_p = x;
            }
        }
        (best, best_p)
    }

    /// The largest and second-largest probabilities (the second is zero for
    /// a single goal).
    pub fn top_two(&self) -> (R, R) {
        let mut first = R::zero();
        let mut second = R::zero();
        for &x in self.probabilities() {
            if x > first {
                second = first;
                first = x;
            } else if x > second {
                second = x;
            }
        }
        (first, second)
    }

    /// Shannon entropy in bits, `-sum p log2 p`, with `0 log 0 = 0`.
    ///
    /// Between `0` (one certain goal) and `log2 n` (uniform).
    ///
    /// ```
    /// use intent_core::GoalDistribution;
    /// let certain = GoalDistribution::<f64>::from_weights(&[0.0, 1.0, 0.0]).unwrap();
    /// assert_eq!(certain.entropy_bits(), 0.0);
    /// let u = GoalDistribution::<f64>::uniform(8).unwrap();
    /// assert!((u.entropy_bits() - 3.0).abs() < 1e-12);
    /// ```
    pub fn entropy_bits(&self) -> R {
        let mut h = R::zero();
        for &x in self.probabilities() {
            if x > R::zero() {
                h -= x * x.r_log2();
            }
        }
        // Rounding can leave -0.0 or a hair below zero for a certain goal.
        h.r_max(R::zero())
    }

    /// `KL(self || other)` in bits, `sum p log2 (p / q)`, with `0 log 0 = 0`.
    ///
    /// Infinite when `self` puts mass where `other` has none, or when the
    /// goal counts differ (the two are then not over the same sample space).
    /// Distributions produced by the inference schemes are floored, so the
    /// divergence between two of them is always finite.
    ///
    /// ```
    /// use intent_core::GoalDistribution;
    /// let p = GoalDistribution::<f64>::from_weights(&[0.2, 0.8]).unwrap();
    /// assert_eq!(p.kl_bits(&p), 0.0);
    /// let u = GoalDistribution::<f64>::uniform(2).unwrap();
    /// let certain = GoalDistribution::<f64>::from_weights(&[1.0, 0.0]).unwrap();
    /// assert_eq!(certain.kl_bits(&u), 1.0);
    /// ```
    pub fn kl_bits(&self, other: &Self) -> R {
        if self.len != other.len {
            return R::lit(f64::INFINITY);
        }
        let mut d = R::zero();
        for (&p, &q) in self.probabilities().iter().zip(other.probabilities()) {
            if p > R::zero() {
                if q <= R::zero() {
                    return R::lit(f64::INFINITY);
                }
                d += p * (p / q).r_log2();
            }
        }
        d.r_max(R::zero())
    }

    /// Mixes with the uniform distribution: `(1 - eps) p + eps / n`. An `eps`
    /// outside `[0, 1]` (or NaN) leaves the distribution unchanged.
    pub fn mix_uniform(&mut self, eps: R) {
        if !(eps > R::zero() && eps <= R::one()) {
            return;
        }
        let n = self.len();
        let share = eps / R::lit(n as f64);
        let keep = R::one() - eps;
        for x in self.p.iter_mut().take(n) {
            *x = keep * *x + share;
        }
    }

    /// The distribution holding the first `len` of `p` bit for bit (the
    /// rest zero, as every constructor leaves them), for the lane-wise
    /// projection, whose lanes compute them as the constructors do. A `len`
    /// outside `1..=MAX_GOALS` is clamped into it.
    #[cfg(feature = "lanes")]
    pub(crate) fn from_lanes(p: [R; MAX_GOALS], len: usize) -> Self {
        let len = len.clamp(1, MAX_GOALS);
        // Every slot written, the ones past `len` with zero: copying only
        // `len` entries compiles to a `memcpy` call of a run-time length,
        // two per lane-wise rollout.
        let mut out = p;
        for (i, dst) in out.iter_mut().enumerate() {
            if i >= len {
                *dst = R::zero();
            }
        }
        Self {
            p: out,
            len: len as u8,
        }
    }

    fn apply_floor(&mut self, floor: R) {
        let n = self.len();
        // Raise the small entries to `floor` and scale the rest so the total
        // stays one: the result is exactly floored, not floored-then-shrunk.
        let mut small_mass = R::zero();
        let mut big_mass = R::zero();
        for &x in self.p.iter().take(n) {
            if x < floor {
                small_mass += floor;
            } else {
                big_mass += x;
            }
        }
        if small_mass <= R::zero() || big_mass <= R::zero() {
            return;
        }
        let scale = (R::one() - small_mass) / big_mass;
        for x in self.p.iter_mut().take(n) {
            *x = if *x < floor { floor } else { *x * scale };
        }
    }
}

fn check_len(n: usize) -> Result<(), DistributionError> {
    if n == 0 {
        Err(DistributionError::Empty)
    } else if n > MAX_GOALS {
        Err(DistributionError::TooManyGoals)
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_entropy_is_log2_n() {
        for n in 1..=MAX_GOALS {
            let u = GoalDistribution::<f64>::uniform(n).unwrap();
            let expect = libm::log2(n as f64);
            assert!((u.entropy_bits() - expect).abs() < 1e-12, "n = {n}");
        }
    }

    #[test]
    fn kl_with_itself_is_zero_and_is_asymmetric() {
        let p = GoalDistribution::<f64>::from_weights(&[0.1, 0.2, 0.7]).unwrap();
        let q = GoalDistribution::<f64>::from_weights(&[0.3, 0.3, 0.4]).unwrap();
        assert_eq!(p.kl_bits(&p), 0.0);
        // Hand-worked: 0.1 log2(1/3) + 0.2 log2(2/3) + 0.7 log2(7/4).
        let expect =
            0.1 * libm::log2(1.0 / 3.0) + 0.2 * libm::log2(2.0 / 3.0) + 0.7 * libm::log2(7.0 / 4.0);
        assert!((p.kl_bits(&q) - expect).abs() < 1e-12);
        assert!((p.kl_bits(&q) - q.kl_bits(&p)).abs() > 1e-3);
    }

    #[test]
    fn floor_keeps_sum_one_and_raises_small_entries() {
        let d = GoalDistribution::<f64>::from_weights_floored(&[1.0, 0.0, 0.0], 0.01).unwrap();
        let p = d.probabilities();
        assert_eq!(p[1], 0.01);
        assert_eq!(p[2], 0.01);
        assert!((p[0] - 0.98).abs() < 1e-15);
    }

    #[test]
    fn argmax_ties_go_to_lowest_index() {
        let d = GoalDistribution::<f32>::from_weights(&[0.2, 0.4, 0.4]).unwrap();
        assert_eq!(d.argmax().0, 1);
        assert_eq!(d.top_two(), (0.4, 0.4));
    }

    #[test]
    fn overflowing_weights_still_normalise() {
        let d = GoalDistribution::<f32>::from_weights(&[f32::MAX, f32::MAX]).unwrap();
        assert_eq!(d.probabilities(), &[0.5, 0.5]);
    }

    #[test]
    fn mismatched_lengths_give_infinite_kl() {
        let a = GoalDistribution::<f64>::uniform(2).unwrap();
        let b = GoalDistribution::<f64>::uniform(3).unwrap();
        assert!(a.kl_bits(&b).is_infinite());
    }

    #[test]
    fn mix_uniform_of_certain() {
        let mut d = GoalDistribution::<f64>::from_weights(&[1.0, 0.0]).unwrap();
        d.mix_uniform(0.5);
        // 0.5 * 1 + 0.25 and 0.5 * 0 + 0.25, both exact in binary.
        assert_eq!(d.probabilities(), &[0.75, 0.25]);
        d.mix_uniform(f64::NAN);
        assert_eq!(d.probabilities(), &[0.75, 0.25]);
    }
}
