//! Intent inference: `UpdateIntent(p, u_h, x_r; Theta)` (paper §IV-E, SPEC §3).
//!
//! Every scheme sees the same evidence, computed once per step by
//! [`Evidence::gather`]: for each goal `i`, the distance `d_i = ||delta_i||`
//! and the cosine of the angle between the user's command `u_h` and the
//! direction to the goal `delta_i` (both in the task space, all `n_k`
//! dimensions). The schemes are then a few lines each:
//!
//! | scheme | update | SPEC |
//! |---|---|---|
//! | [`Inference::Proximity`] | `c_i = max(0, 1 - d_i / r)`, normalised | §3.1 |
//! | [`Inference::Directedness`] | `c_i = (1 + cos theta_i) / 2`, normalised | §3.2 |
//! | [`Inference::Bayes`] | `p_i <- eta L(u_h \| g_i) p_i` | §3.3 |
//! | [`Inference::Dnf`] | Euler step of the dynamic neural field | §3.4 |
//!
//! Every result goes through [`GoalDistribution::from_weights_floored`], so
//! no probability is ever below [`Inference::floor`]: the collapse guard.

use crate::pose::norm_n;
use crate::{Command, GoalDistribution, MAX_DIMS, MAX_GOALS, Real};
use core::fmt;
use serde::{Deserialize, Serialize};

/// Why inference parameters are rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum InferenceError {
    /// A parameter is NaN or infinite.
    NonFinite,
    /// A parameter that must be positive (radius, sigma, beta, tau, dt) is not.
    NotPositive,
    /// A parameter outside its documented range (a floor not in `[0, 0.1]`,
    /// a mixing weight not in `[0, 1)`).
    OutOfRange,
}

impl fmt::Display for InferenceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "an inference parameter is NaN or infinite",
            Self::NotPositive => "an inference parameter that must be positive is not",
            Self::OutOfRange => "an inference parameter is outside its range",
        })
    }
}

impl core::error::Error for InferenceError {}

/// Per-goal evidence for one inference step.
#[derive(Debug, Clone, Copy)]
pub struct Evidence<R: Real> {
    /// `cos theta_i` between `u_h` and `delta_i`; `None` for every goal when
    /// the command is zero, and for a goal the robot sits exactly on.
    pub cos: [Option<R>; MAX_GOALS],
    /// `d_i = ||delta_i||` over all `n_k` dimensions.
    pub distance: [R; MAX_GOALS],
    /// `n_g`.
    pub n_goals: usize,
    /// Whether the user's command is non-zero.
    pub moving: bool,
}

impl<R: Real> Evidence<R> {
    /// Computes the evidence from the user's command and the per-goal
    /// task-space differences (only the first `n_dims` components count).
    pub fn gather(u_h: &Command<R>, deltas: &[Command<R>], n_dims: usize) -> Self {
        Self::gather_normed(u_h, norm_n(u_h, n_dims), deltas, n_dims)
    }

    /// [`gather`](Self::gather) with `u_norm = ||u_h||` (over `n_dims`)
    /// already computed: forward projection holds one command for a whole
    /// rollout, so it computes the norm once.
    pub fn gather_normed(
        u_h: &Command<R>,
        u_norm: R,
        deltas: &[Command<R>],
        n_dims: usize,
    ) -> Self {
        // The spaces' dimension counts as constants let the per-goal loops
        // unroll (0: any other count, at run time); the arithmetic and its
        // order are those of `norm_n` and `dot_n` either way.
        let n = n_dims.min(MAX_DIMS);
        match n {
            2 => Self::gather_fixed::<2>(u_h, u_norm, deltas, n),
            3 => Self::gather_fixed::<3>(u_h, u_norm, deltas, n),
            6 => Self::gather_fixed::<6>(u_h, u_norm, deltas, n),
            _ => Self::gather_fixed::<0>(u_h, u_norm, deltas, n),
        }
    }

    #[inline]
    fn gather_fixed<const N: usize>(
        u_h: &Command<R>,
        u_norm: R,
        deltas: &[Command<R>],
        n: usize,
    ) -> Self {
        let n = if N == 0 { n } else { N };
        let moving = u_norm > R::zero();
        let mut cos = [None; MAX_GOALS];
        let mut distance = [R::zero(); MAX_GOALS];
        let n_goals = deltas.len().min(MAX_GOALS);
        let u = u_h.as_slice();
        for ((c, d), delta) in cos.iter_mut().zip(distance.iter_mut()).zip(deltas) {
            let v = delta.as_slice();
            let mut sq = R::zero();
            let mut dot = R::zero();
            for (&vk, &uk) in v.iter().zip(u).take(n) {
                sq += vk * vk;
                dot += uk * vk;
            }
            let dn = sq.r_sqrt();
            *d = dn;
            if moving && dn > R::zero() {
                let v = dot / (u_norm * dn);
                *c = Some(v.r_max(-R::one()).r_min(R::one()));
            }
        }
        Self {
            cos,
            distance,
            n_goals,
            moving,
        }
    }

    fn cos(&self, i: usize) -> Option<R> {
        self.cos.get(i).copied().flatten()
    }

    fn distance(&self, i: usize) -> R {
        self.distance.get(i).copied().unwrap_or(R::zero())
    }
}

/// The recursive-Bayes likelihood `L(u_h | g)` of a noisily optimal user.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub enum Likelihood<R: Real> {
    /// Gaussian on the angle: `exp(-theta^2 / (2 sigma^2))` (sigma in radians;
    /// `pi/2` in the authors' code).
    AngleGaussian {
        /// Spread of the user's heading error.
        sigma: R,
    },
    /// Boltzmann on the directedness: `exp(beta cos theta)` (rationality
    /// `beta`; `beta = 0` is a random user).
    Boltzmann {
        /// Rationality.
        beta: R,
    },
}

/// Parameters of recursive Bayes (SPEC §3.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
#[serde(deny_unknown_fields)]
pub struct BayesParams<R: Real> {
    /// The user model.
    pub likelihood: Likelihood<R>,
    /// Weight of the uniform distribution mixed into each posterior, in
    /// `[0, 1)`: a forgetting factor that lets a changed mind be followed.
    pub mix_uniform: R,
}

/// Parameters of the dynamic neural field (SPEC §3.4):
/// `dp/dt = (1/tau)(-p + 1/n_g) + lambda sigma(xi)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
#[serde(deny_unknown_fields)]
pub struct DnfParams<R: Real> {
    /// Time scale (s) while the user commands motion.
    pub tau_moving: R,
    /// Time scale (s) while the command is zero (larger: slower forgetting).
    pub tau_idle: R,
    /// Excitation gain.
    pub lambda: R,
    /// When set, `xi_i` also gets the proximity term `max(0, 1 - d_i / R)`.
    pub proximity_radius: Option<R>,
}

/// An intent inference scheme with its parameters.
///
/// ```
/// use intent_core::{Command, GoalDistribution, Inference};
/// // Two goals, one straight ahead along x and one behind.
/// let mut ahead = Command::<f64>::zeros();
/// ahead[0] = 1.0;
/// let deltas = [ahead, -ahead];
/// let p = GoalDistribution::uniform(2).unwrap();
/// let dnf = Inference::<f64>::paper_dnf();
/// let q = dnf.update(&p, &(ahead * 0.2), &deltas, 2, 0.1);
/// assert!(q.probabilities()[0] > 0.5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub enum Inference<R: Real> {
    /// Amnesic proximity confidence with radius `r` (m).
    Proximity {
        /// Radius beyond which confidence is zero.
        radius: R,
    },
    /// Amnesic directedness confidence. A zero command gives the uniform
    /// distribution (no evidence, and no memory to fall back on).
    Directedness,
    /// Recursive Bayes.
    Bayes(BayesParams<R>),
    /// Dynamic neural field.
    Dnf(DnfParams<R>),
}

/// The probability floor every scheme applies (see the module docs).
pub const DEFAULT_FLOOR: f64 = 1e-6;

impl<R: Real> Inference<R> {
    /// Recursive Bayes with the authors' angle Gaussian, `sigma = pi/2`, and
    /// 1 % uniform mixing.
    pub fn paper_bayes() -> Self {
        Inference::Bayes(BayesParams {
            likelihood: Likelihood::AngleGaussian {
                sigma: R::lit(core::f64::consts::FRAC_PI_2),
            },
            mix_uniform: R::lit(0.01),
        })
    }

    /// The DNF with `tau = 5 s`, `lambda = 1`, directedness only (the
    /// parameter set of the authors' point-robot code).
    pub fn paper_dnf() -> Self {
        Inference::Dnf(DnfParams {
            tau_moving: R::lit(5.0),
            tau_idle: R::lit(5.0),
            lambda: R::one(),
            proximity_radius: None,
        })
    }

    /// The probability floor (see the module docs).
    pub fn floor(&self) -> R {
        R::lit(DEFAULT_FLOOR)
    }

    /// The scheme's name as used in files: `confidence`, `bayes`, `dnf`.
    pub fn name(&self) -> &'static str {
        match self {
            Inference::Proximity { .. } | Inference::Directedness => "confidence",
            Inference::Bayes(_) => "bayes",
            Inference::Dnf(_) => "dnf",
        }
    }

    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), InferenceError> {
        let positive = |x: R| {
            if !x.r_is_finite() {
                Err(InferenceError::NonFinite)
            } else if x <= R::zero() {
                Err(InferenceError::NotPositive)
            } else {
                Ok(())
            }
        };
        match *self {
            Inference::Proximity { radius } => positive(radius),
            Inference::Directedness => Ok(()),
            Inference::Bayes(b) => {
                match b.likelihood {
                    Likelihood::AngleGaussian { sigma } => positive(sigma)?,
                    Likelihood::Boltzmann { beta } => {
                        if !beta.r_is_finite() {
                            return Err(InferenceError::NonFinite);
                        }
                        if beta < R::zero() || beta > R::lit(700.0) {
                            return Err(InferenceError::OutOfRange);
                        }
                    }
                }
                if !b.mix_uniform.r_is_finite() {
                    Err(InferenceError::NonFinite)
                } else if b.mix_uniform < R::zero() || b.mix_uniform >= R::one() {
                    Err(InferenceError::OutOfRange)
                } else {
                    Ok(())
                }
            }
            Inference::Dnf(d) => {
                positive(d.tau_moving)?;
                positive(d.tau_idle)?;
                if !d.lambda.r_is_finite() {
                    return Err(InferenceError::NonFinite);
                }
                if d.lambda < R::zero() {
                    return Err(InferenceError::OutOfRange);
                }
                match d.proximity_radius {
                    Some(r) => positive(r),
                    None => Ok(()),
                }
            }
        }
    }

    /// One inference step: the distribution after observing `u_h` with the
    /// robot at task-space differences `deltas` (one per goal, only the first
    /// `n_dims` components count) over a period of `dt` seconds.
    ///
    /// Total: if `p` and `deltas` disagree on the goal count, or the step
    /// produces no usable weights (it cannot with validated parameters and
    /// finite input), `p` is returned unchanged.
    pub fn update(
        &self,
        p: &GoalDistribution<R>,
        u_h: &Command<R>,
        deltas: &[Command<R>],
        n_dims: usize,
        dt: R,
    ) -> GoalDistribution<R> {
        if deltas.len() != p.len() {
            return *p;
        }
        let ev = Evidence::gather(u_h, deltas, n_dims);
        self.update_with(p, &ev, dt)
    }

    /// [`update`](Self::update) on evidence already gathered.
    pub fn update_with(
        &self,
        p: &GoalDistribution<R>,
        ev: &Evidence<R>,
        dt: R,
    ) -> GoalDistribution<R> {
        let n = p.len();
        if ev.n_goals != n {
            return *p;
        }
        let mut w = [R::zero(); MAX_GOALS];
        let prior = p.probabilities();
        match *self {
            Inference::Proximity { radius } => {
                for (i, wi) in w.iter_mut().enumerate().take(n) {
                    *wi = (R::one() - ev.distance(i) / radius).r_max(R::zero());
                }
                if w.iter().take(n).all(|&x| x <= R::zero()) {
                    // Out of every goal's radius: no preference.
                    return uniform_or(p, n);
                }
            }
            Inference::Directedness => {
                if !ev.moving {
                    return uniform_or(p, n);
                }
                for (i, wi) in w.iter_mut().enumerate().take(n) {
                    *wi = directedness(ev.cos(i));
                }
            }
            Inference::Bayes(b) => {
                if !ev.moving {
                    // A zero command carries no evidence: flat likelihood.
                    return *p;
                }
                for (i, (wi, &pi)) in w.iter_mut().zip(prior).enumerate() {
                    *wi = likelihood(&b.likelihood, ev.cos(i)) * pi;
                }
                let Ok(mut post) =
                    GoalDistribution::from_weights_floored(w.get(..n).unwrap_or(&[]), self.floor())
                else {
                    return *p;
                };
                post.mix_uniform(b.mix_uniform);
                return post;
            }
            Inference::Dnf(d) => {
                let tau = if ev.moving { d.tau_moving } else { d.tau_idle };
                let rest = R::one() / R::lit(n as f64);
                for (i, (wi, &pi)) in w.iter_mut().zip(prior).enumerate() {
                    let mut xi = if ev.moving {
                        directedness(ev.cos(i))
                    } else {
                        R::zero()
                    };
                    if let Some(radius) = d.proximity_radius {
                        xi += (R::one() - ev.distance(i) / radius).r_max(R::zero());
                    }
                    let dp = (rest - pi) / tau + d.lambda * sigmoid(xi);
                    *wi = (pi + dt * dp).r_max(R::zero());
                }
            }
        }
        GoalDistribution::from_weights_floored(w.get(..n).unwrap_or(&[]), self.floor())
            .unwrap_or(*p)
    }
}

/// `xi = (1 + cos theta) / 2`; an undefined angle (robot on the goal) is
/// neutral, `1/2`.
#[inline]
fn directedness<R: Real>(cos: Option<R>) -> R {
    match cos {
        Some(c) => (R::one() + c) * R::lit(0.5),
        None => R::lit(0.5),
    }
}

/// The biased sigmoid `sigma(x) = 1 / (1 + e^-x) - 1/2` of the DNF.
#[inline]
pub fn sigmoid<R: Real>(x: R) -> R {
    R::one() / (R::one() + (-x).r_exp()) - R::lit(0.5)
}

/// `L(u_h | g)`; an undefined angle is neutral (`theta = pi/2`).
fn likelihood<R: Real>(l: &Likelihood<R>, cos: Option<R>) -> R {
    match *l {
        Likelihood::AngleGaussian { sigma } => {
            let theta = match cos {
                Some(c) => c.r_acos(),
                None => R::lit(core::f64::consts::FRAC_PI_2),
            };
            (-(theta * theta) / (R::lit(2.0) * sigma * sigma)).r_exp()
        }
        Likelihood::Boltzmann { beta } => {
            let c = cos.unwrap_or(R::zero());
            // Shifted by beta so the largest value is 1 (no overflow).
            (beta * (c - R::one())).r_exp()
        }
    }
}

fn uniform_or<R: Real>(p: &GoalDistribution<R>, n: usize) -> GoalDistribution<R> {
    GoalDistribution::uniform(n).unwrap_or(*p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn x(v: f64) -> Command<f64> {
        let mut c = Command::zeros();
        c[0] = v;
        c
    }
    fn y(v: f64) -> Command<f64> {
        let mut c = Command::zeros();
        c[1] = v;
        c
    }

    #[test]
    fn zero_command_leaves_bayes_unchanged() {
        let p = GoalDistribution::from_weights(&[0.3, 0.7]).unwrap();
        let q = Inference::paper_bayes().update(&p, &Command::zeros(), &[x(1.0), y(1.0)], 2, 0.1);
        assert_eq!(p, q);
    }

    #[test]
    fn bayes_matches_hand_worked_posterior() {
        // Goal 0 straight ahead (theta 0, L = 1), goal 1 at right angle
        // (theta pi/2, L = exp(-1/2) with sigma = pi/2). Uniform prior, then
        // 1 % uniform mixing.
        let p = GoalDistribution::uniform(2).unwrap();
        let q = Inference::paper_bayes().update(&p, &x(0.2), &[x(1.0), y(1.0)], 2, 0.1);
        let l1 = libm::exp(-0.5);
        let post0 = 1.0 / (1.0 + l1);
        let expect0 = 0.99 * post0 + 0.005;
        assert!((q.probabilities()[0] - expect0).abs() < 1e-12);
    }

    #[test]
    fn directedness_hand_worked() {
        // cos = 1 for goal 0, 0 for goal 1, -1 for goal 2 -> weights 1, 1/2, 0
        // -> 2/3, 1/3, floor.
        let p = GoalDistribution::uniform(3).unwrap();
        let q = Inference::Directedness.update(&p, &x(1.0), &[x(1.0), y(1.0), x(-1.0)], 2, 0.1);
        let pr = q.probabilities();
        assert!((pr[0] - 2.0 / 3.0).abs() < 1e-5);
        assert!((pr[1] - 1.0 / 3.0).abs() < 1e-5);
        assert_eq!(pr[2], DEFAULT_FLOOR);
    }

    #[test]
    fn proximity_hand_worked() {
        // Distances 0.25 and 0.75 with r = 1 -> 0.75 and 0.25.
        let p = GoalDistribution::uniform(2).unwrap();
        let q = Inference::Proximity { radius: 1.0 }.update(
            &p,
            &Command::zeros(),
            &[x(0.25), y(0.75)],
            2,
            0.1,
        );
        assert_eq!(q.probabilities(), &[0.75, 0.25]);
    }

    #[test]
    fn dnf_relaxes_to_uniform_when_idle() {
        let mut p = GoalDistribution::from_weights(&[0.9, 0.1]).unwrap();
        let dnf = Inference::paper_dnf();
        for _ in 0..2000 {
            p = dnf.update(&p, &Command::zeros(), &[x(1.0), y(1.0)], 2, 0.1);
        }
        assert!((p.probabilities()[0] - 0.5).abs() < 1e-6);
    }

    #[test]
    fn dnf_euler_step_hand_worked() {
        // p = (0.5, 0.5), cos = (1, -1): xi = (1, 0), sigma = (1/(1+e^-1) - 0.5, 0).
        // p0 + dt * lambda * sigma(1) = 0.5 + 0.1 * 0.2310585786, p1 = 0.5, renormalise.
        let p = GoalDistribution::uniform(2).unwrap();
        let q = Inference::paper_dnf().update(&p, &x(0.2), &[x(1.0), x(-1.0)], 2, 0.1);
        let s = 1.0 / (1.0 + libm::exp(-1.0)) - 0.5;
        let a = 0.5 + 0.1 * s;
        assert!((q.probabilities()[0] - a / (a + 0.5)).abs() < 1e-12);
    }

    #[test]
    fn boltzmann_prefers_aligned_goal() {
        let p = GoalDistribution::uniform(2).unwrap();
        let b = Inference::Bayes(BayesParams {
            likelihood: Likelihood::Boltzmann { beta: 2.0 },
            mix_uniform: 0.0,
        });
        let q = b.update(&p, &x(1.0), &[x(1.0), x(-1.0)], 2, 0.1);
        // exp(0) / (exp(0) + exp(-4)).
        let expect = 1.0 / (1.0 + libm::exp(-4.0));
        assert!((q.probabilities()[0] - expect).abs() < 1e-12);
    }

    #[test]
    fn validate_catches_bad_parameters() {
        assert_eq!(
            Inference::<f64>::Proximity { radius: 0.0 }.validate(),
            Err(InferenceError::NotPositive)
        );
        let mut d = match Inference::<f64>::paper_dnf() {
            Inference::Dnf(d) => d,
            _ => unreachable!(),
        };
        d.tau_idle = f64::NAN;
        assert_eq!(Inference::Dnf(d).validate(), Err(InferenceError::NonFinite));
    }
}
