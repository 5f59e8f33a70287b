//! The parameters of mode selection and why they are rejected.

use crate::Real;
use crate::sampling::ProjectionCommands;
use core::fmt;
use serde::{Deserialize, Serialize};

use super::InformationMetric;

/// Why selection parameters are rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SelectionError {
    /// A parameter is NaN or infinite.
    NonFinite,
    /// The projection speed must be positive.
    BadSpeed,
    /// Horizons need `1 <= horizon_steps <= heuristic_long_steps <= 1000`.
    BadHorizon,
    /// `heuristic_weight`, `tie_tolerance` and `minor_share` must lie in
    /// `[0, 1]`, and `adaptive_confidence`, `settle_steps` and
    /// `release_steps` must not be negative.
    OutOfRange,
    /// The sampled-user projection needs `kappa > 0`, 1..=16 samples per
    /// goal and 1..=1000 steps.
    BadSampling,
}

impl fmt::Display for SelectionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "a mode-selection parameter is NaN or infinite",
            Self::BadSpeed => "the projection speed v_lim must be positive",
            Self::BadHorizon => "horizons need 1 <= horizon_steps <= heuristic_long_steps <= 1000",
            Self::OutOfRange => {
                "heuristic_weight, tie_tolerance, minor_share must lie in [0, 1]; adaptive_confidence, settle_steps, release_steps >= 0"
            }
            Self::BadSampling => {
                "the sampled-user projection needs kappa > 0, 1..=16 samples per goal and 1..=1000 steps"
            }
        })
    }
}

impl core::error::Error for SelectionError {}

/// Parameters of mode selection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
#[serde(deny_unknown_fields)]
pub struct SelectionParams<R: Real> {
    /// `v_lim`: the magnitude of each vertex component of `U^m` used in
    /// projection (m/s or rad/s).
    pub v_lim: R,
    /// `t_b - t_a` in control periods (10 at dt = 0.1 s is the paper's 1 s).
    pub horizon_steps: u16,
    /// HEU's `t_c - t_a` in control periods (2 s in ref. \[8\]).
    pub heuristic_long_steps: u16,
    /// HEU's weight `w`.
    pub heuristic_weight: R,
    /// Relative tolerance under which two scores are equal.
    pub tie_tolerance: R,
    /// GRD: divide each dimension's pull by the trial's starting distance
    /// along it (the authors' code) instead of using it raw (the paper).
    pub greedy_normalised: bool,
    /// The commands ENT, KL (and ADA's metric when it is one of them)
    /// project with: the vertices of `U^m` (the paper) or sampled users.
    pub projection: ProjectionCommands<R>,
    /// ADA: the information metric it disambiguates with.
    pub adaptive_metric: InformationMetric,
    /// ADA: confident, and so greedy, once `max p >= adaptive_confidence /
    /// n_g` (times `n_g` like the alpha ramp's thresholds; 1.2 is the
    /// paper's `rho1`, where assistance can begin).
    pub adaptive_confidence: R,
    /// Stall-aware selection (SPEC §12, the schemes `<S>-S`): score only the
    /// modes that still have an unsettled dimension
    /// ([`SettleFilter`](crate::settle::SettleFilter), read from the user's
    /// commands). Off in the paper's schemes.
    #[serde(default)]
    pub stall_aware: bool,
    /// The filter's settle threshold in user steps: a window's non-zero
    /// commands on a dimension that net at most `settle_steps * v` are a
    /// small displacement (SPEC §12: 1).
    #[serde(default = "one")]
    pub settle_steps: R,
    /// The filter's release distance in user steps: a settled dimension is
    /// unsettled once the robot's blended motion along it exceeds
    /// `release_steps * v` (SPEC §12: 2).
    #[serde(default = "two")]
    pub release_steps: R,
    /// The filter's minor components: a non-zero command on a dimension
    /// below this share of the tick's largest component in the mode is no
    /// evidence (0.5; 0 is SPEC §12's rule without it). A vertex user's
    /// components are equal, so it never applies to one.
    #[serde(default = "half")]
    pub minor_share: R,
}

fn one<R: Real>() -> R {
    R::one()
}

fn two<R: Real>() -> R {
    R::lit(2.0)
}

fn half<R: Real>() -> R {
    R::lit(0.5)
}

impl<R: Real> SelectionParams<R> {
    /// The paper's values: `v_lim = 0.2`, 1 s and 2 s horizons at 0.1 s,
    /// `w = 0.5`, tolerance `1e-3`, raw greedy pull; stall-aware selection
    /// off, with SPEC §12's thresholds (1 and 2 steps) and minor components
    /// under half the largest for when it is on.
    pub fn paper() -> Self {
        Self {
            v_lim: R::lit(0.2),
            horizon_steps: 10,
            heuristic_long_steps: 20,
            heuristic_weight: R::lit(0.5),
            tie_tolerance: R::lit(1e-3),
            greedy_normalised: false,
            projection: ProjectionCommands::Vertices,
            adaptive_metric: InformationMetric::Kl,
            adaptive_confidence: R::lit(1.2),
            stall_aware: false,
            settle_steps: R::one(),
            release_steps: R::lit(2.0),
            minor_share: R::lit(0.5),
        }
    }

    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), SelectionError> {
        for x in [
            self.v_lim,
            self.heuristic_weight,
            self.tie_tolerance,
            self.adaptive_confidence,
            self.settle_steps,
            self.release_steps,
            self.minor_share,
        ] {
            if !x.r_is_finite() {
                return Err(SelectionError::NonFinite);
            }
        }
        if self.v_lim <= R::zero() {
            return Err(SelectionError::BadSpeed);
        }
        if self.horizon_steps == 0
            || self.heuristic_long_steps < self.horizon_steps
            || self.heuristic_long_steps > 1000
        {
            return Err(SelectionError::BadHorizon);
        }
        let unit = |x: R| x >= R::zero() && x <= R::one();
        if !(unit(self.heuristic_weight) && unit(self.tie_tolerance) && unit(self.minor_share)) {
            return Err(SelectionError::OutOfRange);
        }
        if self.adaptive_confidence < R::zero()
            || self.settle_steps < R::zero()
            || self.release_steps < R::zero()
        {
            return Err(SelectionError::OutOfRange);
        }
        if let ProjectionCommands::SampledUser {
            kappa,
            samples_per_goal,
            horizon_steps,
        } = self.projection
        {
            if !kappa.r_is_finite() || kappa <= R::zero() {
                return Err(SelectionError::BadSampling);
            }
            if !(1..=16).contains(&samples_per_goal) || !(1..=1000).contains(&horizon_steps) {
                return Err(SelectionError::BadSampling);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_filter_thresholds_are_checked() {
        // SPEC §12's thresholds by default: settle within one step, release
        // beyond two.
        let paper = SelectionParams::<f64>::paper();
        assert_eq!((paper.settle_steps, paper.release_steps), (1.0, 2.0));
        let with = |settle: f64, release: f64| {
            let mut p = paper;
            p.settle_steps = settle;
            p.release_steps = release;
            p.validate()
        };
        // Zero is a strict filter (a small displacement must net exactly
        // zero, any motion releases), not an error.
        assert_eq!(with(0.0, 0.0), Ok(()));
        assert_eq!(with(f64::NAN, 2.0), Err(SelectionError::NonFinite));
        assert_eq!(with(1.0, f64::INFINITY), Err(SelectionError::NonFinite));
        assert_eq!(with(-0.5, 2.0), Err(SelectionError::OutOfRange));
        assert_eq!(with(1.0, -1.0), Err(SelectionError::OutOfRange));
        let share = |x: f64| {
            let mut p = paper;
            p.minor_share = x;
            p.validate()
        };
        assert_eq!(paper.minor_share, 0.5);
        assert_eq!((share(0.0), share(1.0)), (Ok(()), Ok(())));
        assert_eq!(share(1.5), Err(SelectionError::OutOfRange));
        assert_eq!(share(-0.1), Err(SelectionError::OutOfRange));
        assert_eq!(share(f64::NAN), Err(SelectionError::NonFinite));
    }
}
