//! Shared control: the potential-field autonomy and the blend of its command
//! with the user's (paper §V-A, SPEC §5).

use crate::pose::norm_n;
use crate::{Command, MAX_GOALS, Real};
use core::fmt;
use serde::{Deserialize, Serialize};

/// Why shared-control parameters are rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BlendError {
    /// A parameter is NaN or infinite.
    NonFinite,
    /// The ramp needs `0 <= rho1 < rho2` and `rho3` in `[0, 1]`.
    BadRamp,
    /// The speed cap or repeller gain `mu` is not positive.
    NotPositive,
}

impl fmt::Display for BlendError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "a shared-control parameter is NaN or infinite",
            Self::BadRamp => "the alpha ramp needs 0 <= rho1 < rho2 and 0 <= rho3 <= 1",
            Self::NotPositive => "the autonomy speed cap and repeller gain must be positive",
        })
    }
}

impl core::error::Error for BlendError {}

/// The potential-field autonomy toward a goal (SPEC §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
#[serde(deny_unknown_fields)]
pub struct Autonomy<R: Real> {
    /// Repeller gain `mu`; `None` switches the repellers off (the paper's
    /// simulated autonomy, §V-B3).
    pub repeller_mu: Option<R>,
    /// Cap on the Euclidean norm of the autonomy command over all `n_k`
    /// dimensions.
    pub speed_cap: R,
}

impl<R: Real> Autonomy<R> {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), BlendError> {
        for x in [Some(self.speed_cap), self.repeller_mu]
            .into_iter()
            .flatten()
        {
            if !x.r_is_finite() {
                return Err(BlendError::NonFinite);
            }
            if x <= R::zero() {
                return Err(BlendError::NotPositive);
            }
        }
        Ok(())
    }

    /// `u_r,g = (x_g - x_r) + sum_{i != g} (x_r - x_gi) / (mu ||x_r - x_gi||^2)`,
    /// scaled down to the speed cap. `deltas[i]` is `x_gi - x_r`; a goal the
    /// robot sits exactly on repels nothing. A `goal` index out of range gives
    /// the zero command.
    ///
    /// ```
    /// use intent_core::{Autonomy, Command};
    /// let a = Autonomy { repeller_mu: None, speed_cap: 0.2_f64 };
    /// let mut d = Command::zeros();
    /// d[0] = 0.3;
    /// d[1] = 0.4;
    /// let u = a.command(0, &[d], 2);
    /// assert!((u[0] - 0.12).abs() < 1e-15 && (u[1] - 0.16).abs() < 1e-15); // 0.5 m away, capped to 0.2
    /// ```
    pub fn command(&self, goal: usize, deltas: &[Command<R>], n_dims: usize) -> Command<R> {
        let Some(attract) = deltas.get(goal) else {
            return Command::zeros();
        };
        let mut u = *attract;
        if let Some(mu) = self.repeller_mu {
            for (i, d) in deltas.iter().enumerate().take(MAX_GOALS) {
                let d2 = norm_n(d, n_dims);
                let d2 = d2 * d2;
                if i != goal && d2 > R::zero() {
                    let s = R::one() / (mu * d2);
                    for k in 0..n_dims.min(crate::MAX_DIMS) {
                        u[k] -= d[k] * s;
                    }
                }
            }
        }
        cap_norm(&u, n_dims, self.speed_cap)
    }
}

/// Scales `u` down so that its Euclidean norm over `n_dims` is at most `cap`.
pub fn cap_norm<R: Real>(u: &Command<R>, n_dims: usize, cap: R) -> Command<R> {
    let n = norm_n(u, n_dims);
    if n > cap && n.r_is_finite() {
        u * (cap / n)
    } else if !n.r_is_finite() {
        Command::zeros()
    } else {
        *u
    }
}

/// The arbitration ramp `alpha(p(g*))`, continuous (SPEC §5 erratum):
/// 0 up to `rho1`, `rho3 (p - rho1) / (rho2 - rho1)` on `(rho1, rho2]`,
/// `rho3` above. The thresholds are given times `n_g` (the paper's
/// `rho1 = 1.2 / n_g` is `rho1_ng = 1.2`), so one ramp serves any goal count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
#[serde(deny_unknown_fields)]
pub struct AlphaRamp<R: Real> {
    /// `rho1 * n_g`.
    pub rho1_ng: R,
    /// `rho2 * n_g`.
    pub rho2_ng: R,
    /// `rho3`, the most the autonomy ever gets.
    pub rho3: R,
}

impl<R: Real> AlphaRamp<R> {
    /// The paper's values: `rho1 = 1.2 / n_g`, `rho2 = 1.4 / n_g`, `rho3 = 0.7`.
    pub fn paper() -> Self {
        Self {
            rho1_ng: R::lit(1.2),
            rho2_ng: R::lit(1.4),
            rho3: R::lit(0.7),
        }
    }

    /// Checks `0 <= rho1 < rho2` and `0 <= rho3 <= 1`.
    pub fn validate(&self) -> Result<(), BlendError> {
        if !(self.rho1_ng.r_is_finite() && self.rho2_ng.r_is_finite() && self.rho3.r_is_finite()) {
            return Err(BlendError::NonFinite);
        }
        if self.rho1_ng < R::zero()
            || self.rho2_ng <= self.rho1_ng
            || self.rho3 < R::zero()
            || self.rho3 > R::one()
        {
            return Err(BlendError::BadRamp);
        }
        Ok(())
    }

    /// `alpha` for confidence `p_star` in the most probable of `n_goals` goals.
    ///
    /// ```
    /// use intent_core::AlphaRamp;
    /// let ramp = AlphaRamp::<f64>::paper();
    /// // n_g = 2: rho1 = 0.6, rho2 = 0.7.
    /// assert_eq!(ramp.alpha(0.6, 2), 0.0);
    /// assert!((ramp.alpha(0.65, 2) - 0.35).abs() < 1e-12);
    /// assert_eq!(ramp.alpha(0.7, 2), 0.7);
    /// assert_eq!(ramp.alpha(0.9, 2), 0.7);
    /// ```
    pub fn alpha(&self, p_star: R, n_goals: usize) -> R {
        let n = R::lit(n_goals.max(1) as f64);
        let rho1 = self.rho1_ng / n;
        let rho2 = self.rho2_ng / n;
        // NaN compares false everywhere and so falls to the no-assistance branch.
        if p_star > rho2 {
            self.rho3
        } else if p_star > rho1 {
            self.rho3 * (p_star - rho1) / (rho2 - rho1)
        } else {
            R::zero()
        }
    }
}

/// `u_f = alpha u_r + (1 - alpha) u_h`.
#[inline]
pub fn blend<R: Real>(alpha: R, u_r: &Command<R>, u_h: &Command<R>) -> Command<R> {
    u_r * alpha + u_h * (R::one() - alpha)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_is_continuous_at_both_ends() {
        let r = AlphaRamp::<f64>::paper();
        for n in 2..=8 {
            let rho1 = 1.2 / n as f64;
            let rho2 = 1.4 / n as f64;
            assert!(r.alpha(rho1 + 1e-12, n) < 1e-9);
            assert!((r.alpha(rho2, n) - 0.7).abs() < 1e-12);
            assert!((r.alpha(rho2 + 1e-12, n) - 0.7).abs() < 1e-12);
        }
        assert_eq!(r.alpha(f64::NAN, 3), 0.0);
    }

    #[test]
    fn repeller_pushes_away_from_other_goal() {
        // Goal 0 at +x (1 m), goal 1 at +y (0.5 m), mu = 10: repel = -(0, 0.5)/(10 * 0.25) = (0, -0.2).
        let a = Autonomy {
            repeller_mu: Some(10.0),
            speed_cap: 100.0,
        };
        let mut d0 = Command::<f64>::zeros();
        d0[0] = 1.0;
        let mut d1 = Command::<f64>::zeros();
        d1[1] = 0.5;
        let u = a.command(0, &[d0, d1], 2);
        assert!((u[0] - 1.0).abs() < 1e-15);
        assert!((u[1] + 0.2).abs() < 1e-15);
        assert_eq!(a.command(5, &[d0, d1], 2), Command::zeros());
    }

    #[test]
    fn blend_end_points() {
        let mut ur = Command::<f64>::zeros();
        ur[0] = 1.0;
        let mut uh = Command::<f64>::zeros();
        uh[1] = 1.0;
        assert_eq!(blend(0.0, &ur, &uh), uh);
        assert_eq!(blend(1.0, &ur, &uh), ur);
    }
}
