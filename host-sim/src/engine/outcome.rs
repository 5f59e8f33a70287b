//! What an episode measures ([`Outcome`], from which the metrics derive)
//! and when it ends early ([`StopRule`]).

use anyhow::{Result, anyhow};
use intent_core::{Command, Real, Space};
use serde::{Deserialize, Serialize};

/// When a trial ends early: the intended goal is reached.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "kebab-case")]
pub enum StopRule {
    /// Every translational dimension within `translation` (m) and every
    /// rotational one within `rotation` (rad) of the goal. With thresholds
    /// at least the user's step `v dt`, the always-commanding user, who
    /// oscillates by one step about a reached coordinate, can satisfy it.
    PerDimension {
        /// Per translational dimension (m).
        translation: f64,
        /// Per rotational dimension (rad).
        rotation: f64,
    },
    /// The task-space distance (all `n_k` dimensions, radians counted as
    /// metres) at most `distance`.
    Absolute {
        /// Threshold.
        distance: f64,
    },
    /// The translational distance at most `translation` (m) and the norm of
    /// the rotational error at most `rotation` (rad).
    Norms {
        /// Translational threshold (m).
        translation: f64,
        /// Rotational threshold (rad).
        rotation: f64,
    },
    /// The translational distance below `fraction` of the starting one and
    /// every rotational error below `angle` (rad): the authors' code.
    Relative {
        /// Fraction of the starting translational distance.
        fraction: f64,
        /// Rotational threshold (rad).
        angle: f64,
    },
}

impl std::fmt::Display for StopRule {
    /// The rule in words, for reports.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            StopRule::PerDimension {
                translation,
                rotation,
            } => write!(
                f,
                "every translational dimension within {translation} m and every rotational one within {rotation} rad of the goal"
            ),
            StopRule::Absolute { distance } => {
                write!(f, "task-space distance to the goal at most {distance}")
            }
            StopRule::Norms {
                translation,
                rotation,
            } => write!(
                f,
                "translational distance at most {translation} m and rotational error at most {rotation} rad"
            ),
            StopRule::Relative { fraction, angle } => write!(
                f,
                "translational distance below {fraction} of the starting one and every rotational error below {angle} rad"
            ),
        }
    }
}

impl StopRule {
    /// Whether `delta` (robot to goal) satisfies the rule in `space`, with
    /// `start_distance` the translational distance at the start.
    pub fn reached(&self, delta: &Command<f64>, start_distance: f64, space: Space) -> bool {
        let nt = space.n_translational();
        let nk = space.n_dims();
        let norm = |r: core::ops::Range<usize>| r.map(|k| delta[k] * delta[k]).sum::<f64>().sqrt();
        match *self {
            StopRule::PerDimension {
                translation,
                rotation,
            } => {
                (0..nt).all(|k| delta[k].abs() <= translation)
                    && (nt..nk).all(|k| delta[k].abs() <= rotation)
            }
            StopRule::Absolute { distance } => intent_core::pose::norm_n(delta, nk) <= distance,
            StopRule::Norms {
                translation,
                rotation,
            } => norm(0..nt) <= translation && norm(nt..nk) <= rotation,
            StopRule::Relative { fraction, angle } => {
                norm(0..nt) <= fraction * start_distance
                    && (nt..nk).all(|k| delta[k].abs() <= angle)
            }
        }
    }

    /// Checks every value, naming the first bad one under `key`:
    /// non-negative, a translational threshold below `extent` (the
    /// workspace's half-width, m: a tolerance that large is no longer a
    /// goal region) and a rotational one below pi (every wrapped angle is
    /// within pi, so such a tolerance always holds).
    pub fn validate(&self, key: &str, extent: f64) -> Result<()> {
        let ok = |x: f64| x.is_finite() && x >= 0.0;
        let (t, r) = match *self {
            StopRule::PerDimension {
                translation,
                rotation,
            }
            | StopRule::Norms {
                translation,
                rotation,
            } => (translation, rotation),
            StopRule::Absolute { distance } => (distance, 0.0),
            StopRule::Relative { angle, .. } => (0.0, angle),
        };
        if t >= extent || r >= core::f64::consts::PI {
            return Err(anyhow!(
                "{key}: thresholds of {t:e} m and {r:e} rad are not goal tolerances (translation must be below the workspace's half-width {extent} m, rotation below pi)"
            ));
        }
        let good = match *self {
            StopRule::PerDimension {
                translation,
                rotation,
            }
            | StopRule::Norms {
                translation,
                rotation,
            } => ok(translation) && ok(rotation),
            StopRule::Absolute { distance } => ok(distance),
            StopRule::Relative { fraction, angle } => ok(fraction) && fraction < 1.0 && ok(angle),
        };
        if good {
            Ok(())
        } else {
            Err(anyhow!(
                "{key}: thresholds must be non-negative numbers (fraction below 1)"
            ))
        }
    }
}

/// What one episode measured. The metrics of SPEC §6 derive from it
/// ([`crate::engine::catalog::Metric`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Control periods run.
    pub steps: u32,
    /// The protocol's step limit.
    pub max_steps: u32,
    /// The control period (s).
    pub dt: f64,
    /// Whether the stop rule held.
    pub reached: bool,
    /// First step (0-based) with `alpha > 0` toward the intended goal.
    pub onset_step: Option<u32>,
    /// Steps with `alpha > 0` toward the intended goal.
    pub assisted_steps: u32,
    /// Steps whose most probable goal was unique and the intended one.
    pub correct_steps: u32,
    /// Ticks on which the controller changed the mode.
    pub mode_switches: u32,
    /// Not reached, and every dimension of the mode the user was left in was
    /// within one user step of the goal: the user could do nothing more
    /// there (the failure the README's results explain).
    pub stalled: bool,
    /// Dimensions the stall-aware filter settled while the goal was more
    /// than two user steps away along them (SPEC §12; counted in process
    /// only, and in no results file but the robustness report).
    pub false_settles: u32,
    /// Robot positions (x, y, z), start included, when recorded.
    pub path: Vec<[f64; 3]>,
}

/// Value of `onset` for a trial in which assistance never began.
pub const ONSET_NEVER: f64 = 1.0;

impl Outcome {
    fn per_step(&self, count: u32) -> f64 {
        f64::from(count) / f64::from(self.steps.max(1))
    }

    /// Onset as a fraction of the steps run, [`ONSET_NEVER`] when never.
    pub fn onset(&self) -> f64 {
        self.onset_step.map_or(ONSET_NEVER, |s| self.per_step(s))
    }

    /// Fraction of steps assisted toward the intended goal.
    pub fn total_assistance(&self) -> f64 {
        self.per_step(self.assisted_steps)
    }

    /// Fraction of steps whose unique most probable goal was the intended one.
    pub fn accuracy(&self) -> f64 {
        self.per_step(self.correct_steps)
    }

    /// Onset in seconds; the protocol's full duration when never.
    pub fn onset_seconds(&self) -> f64 {
        f64::from(self.onset_step.unwrap_or(self.max_steps)) * self.dt
    }

    /// Seconds until the goal was reached.
    pub fn time_to_goal(&self) -> Option<f64> {
        self.reached.then(|| f64::from(self.steps) * self.dt)
    }
}

/// The index of the most probable goal when it is the only one with that
/// probability; `None` on a tie for the maximum (a uniform distribution
/// predicts nothing).
pub fn unique_argmax<R: Real>(p: &[R]) -> Option<usize> {
    let (mut best, mut count) = (0, 0);
    for (i, &x) in p.iter().enumerate() {
        if count == 0 || x > p[best] {
            best = i;
            count = 1;
        } else if x == p[best] {
            count += 1;
        }
    }
    (count == 1).then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unique_argmax_rejects_ties() {
        assert_eq!(unique_argmax(&[0.25f64, 0.25, 0.25, 0.25]), None);
        assert_eq!(unique_argmax(&[0.4f64, 0.4, 0.2]), None);
        assert_eq!(unique_argmax(&[0.2f64, 0.5, 0.3]), Some(1));
        assert_eq!(unique_argmax(&[0.3f64, 0.3, 0.4]), Some(2));
        assert_eq!(unique_argmax::<f64>(&[]), None);
    }

    #[test]
    fn per_dimension_rule_hand_worked() {
        let rule = StopRule::PerDimension {
            translation: 0.02,
            rotation: 0.02,
        };
        let mut d = Command::zeros();
        d[0] = 0.02;
        d[1] = -0.019;
        d[2] = 0.5; // SE(2) heading error
        assert!(!rule.reached(&d, 1.0, Space::Se2));
        d[2] = -0.02;
        assert!(rule.reached(&d, 1.0, Space::Se2));
        // In R2 the third component is not a dimension.
        d[2] = 0.5;
        assert!(rule.reached(&d, 1.0, Space::R2));
        d[0] = 0.0201;
        assert!(!rule.reached(&d, 1.0, Space::R2));
    }

    #[test]
    fn outcome_metrics_hand_worked() {
        let o = Outcome {
            steps: 40,
            max_steps: 120,
            dt: 0.1,
            reached: true,
            onset_step: Some(10),
            assisted_steps: 20,
            correct_steps: 30,
            mode_switches: 3,
            stalled: false,
            false_settles: 0,
            path: Vec::new(),
        };
        assert_eq!(o.onset(), 0.25);
        assert_eq!(o.total_assistance(), 0.5);
        assert_eq!(o.accuracy(), 0.75);
        assert_eq!(o.onset_seconds(), 1.0);
        assert_eq!(o.time_to_goal(), Some(4.0));
        let never = Outcome {
            onset_step: None,
            reached: false,
            ..o
        };
        assert_eq!(never.onset(), ONSET_NEVER);
        assert_eq!(never.onset_seconds(), 12.0);
        assert_eq!(never.time_to_goal(), None);
    }
}
