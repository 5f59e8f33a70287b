//! The simulated user: how a command in the current control mode is chosen
//! from the task-space difference to the intended goal. One type serves
//! both studies; the arm's idle time is a per-trial probability of sending
//! nothing.

use intent_core::{Command, ControlMode};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The fastest simulated user accepted (m/s or rad/s per dimension).
pub const MAX_SPEED: f64 = crate::engine::config::MAX_WORKSPACE;

/// How the simulated user chooses a command in the current mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "kebab-case")]
pub enum UserModel {
    /// The paper's user (§V-B3, SPEC §6): the vertex of `U^m` best aligned
    /// with the direction to the intended goal, `argmax_{u in Vert(U^m)}
    /// u . (x_g - x_r)`, i.e. `+-speed` on every dimension of the mode by
    /// the sign of the difference. It commands at all times: a zero
    /// difference takes `+speed`, so near a goal it oscillates by one step.
    Vertex {
        /// Speed of each vertex component (m/s or rad/s).
        speed: f64,
    },
    /// The paper's vertex user with a mode button (SPEC §12): when every
    /// dimension of its mode is within one step (`speed * dt`) of the goal
    /// it presses the button (the next mode, cyclically; that period sends
    /// no motion) instead of oscillating. Reported beside the paper's user,
    /// never instead of it.
    VertexSwitching {
        /// Speed of each vertex component (m/s or rad/s).
        speed: f64,
    },
    /// The vertex user who stops on a dimension within `deadband` of the
    /// goal (sends zero there) instead of oscillating across it.
    Deadband {
        /// Speed of each vertex component (m/s or rad/s).
        speed: f64,
        /// Distance along a dimension under which the user stops on it.
        deadband: f64,
    },
    /// The authors' code's user: the direction to the goal restricted to the
    /// mode, perturbed, norm capped at `speed`; some commands dropped or
    /// scaled.
    Noisy {
        /// Norm cap of the command.
        speed: f64,
        /// Concentration of the direction noise (von Mises-Fisher `kappa`).
        kappa: f64,
        /// Per-trial probability of a zero command is drawn in `[0, this]`.
        max_zero_probability: f64,
        /// Per-trial probability of a scaled command is drawn in `[0, this]`.
        max_scale_probability: f64,
    },
}

impl std::fmt::Display for UserModel {
    /// The model in words, for reports.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            UserModel::Vertex { speed } => write!(
                f,
                "the paper's vertex user ({speed} m/s or rad/s on every dimension of the mode)"
            ),
            UserModel::VertexSwitching { speed } => write!(
                f,
                "the vertex user ({speed} m/s or rad/s) who presses the mode button when its mode is done"
            ),
            UserModel::Deadband { speed, deadband } => write!(
                f,
                "the vertex user ({speed} m/s or rad/s) stopping within {deadband} of the goal on a dimension"
            ),
            UserModel::Noisy {
                speed,
                kappa,
                max_zero_probability,
                max_scale_probability,
            } => write!(
                f,
                "the authors' noisy user (norm at most {speed}, direction noise kappa = {kappa}, per-trial probability of a zero command up to {max_zero_probability} and of a scaled one up to {max_scale_probability})"
            ),
        }
    }
}

impl UserModel {
    /// The paper's user at `speed`.
    pub const fn paper(speed: f64) -> Self {
        UserModel::Vertex { speed }
    }

    /// The largest change a command makes to one dimension in one period
    /// of `dt`: what a per-dimension stop threshold must allow for.
    pub fn step(&self, dt: f64) -> f64 {
        match *self {
            UserModel::Vertex { speed }
            | UserModel::VertexSwitching { speed }
            | UserModel::Deadband { speed, .. }
            | UserModel::Noisy { speed, .. } => speed * dt,
        }
    }

    /// Checks every value, naming the first bad one under `key`.
    pub fn validate(&self, key: &str) -> anyhow::Result<()> {
        // Positive, and at most MAX_SPEED (a user who crosses the largest
        // workspace in a second).
        let pos = |x: f64| x.is_finite() && x > 0.0 && x <= MAX_SPEED;
        let prob = |p: f64| p.is_finite() && (0.0..=1.0).contains(&p);
        match *self {
            UserModel::Vertex { speed } | UserModel::VertexSwitching { speed } if !pos(speed) => {
                anyhow::bail!("{key}.speed must be a positive number, at most {MAX_SPEED}")
            }
            UserModel::Deadband { speed, deadband }
                if !(pos(speed) && deadband.is_finite() && deadband >= 0.0) =>
            {
                anyhow::bail!(
                    "{key}.speed must be positive (at most {MAX_SPEED}) and {key}.deadband non-negative"
                )
            }
            UserModel::Noisy {
                speed,
                kappa,
                max_zero_probability,
                max_scale_probability,
            } => {
                if !pos(speed) {
                    anyhow::bail!("{key}.speed must be positive, at most {MAX_SPEED}");
                }
                // 1/kappa is the direction noise's variance: keep it finite
                // and the noise meaningful.
                if !(1e-3..=1e9).contains(&kappa) {
                    anyhow::bail!("{key}.kappa must lie in [1e-3, 1e9] (got {kappa:e})");
                }
                if !(prob(max_zero_probability) && prob(max_scale_probability)) {
                    anyhow::bail!("{key} probabilities must lie in [0, 1]");
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

/// The simulated user of one run: a model, its own noise stream, and an
/// optional idle probability (the arm study's sparsity).
#[derive(Debug, Clone)]
pub struct SimulatedUser {
    model: UserModel,
    idle: Option<f64>,
    rng: ChaCha8Rng,
    p_zero: f64,
    p_scale: f64,
}

impl SimulatedUser {
    /// A user with its own noise stream. With `idle = Some(p)` every command
    /// is zero with probability `p` (drawn before anything else each step).
    pub fn new(model: UserModel, idle: Option<f64>, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (p_zero, p_scale) = match model {
            UserModel::Noisy {
                max_zero_probability,
                max_scale_probability,
                ..
            } => (
                rng.random_range(0.0..=max_zero_probability),
                rng.random_range(0.0..=max_scale_probability),
            ),
            _ => (0.0, 0.0),
        };
        Self {
            model,
            idle,
            rng,
            p_zero,
            p_scale,
        }
    }

    /// The largest change one of its commands makes to a dimension in `dt`.
    pub fn step(&self, dt: f64) -> f64 {
        self.model.step(dt)
    }

    /// Whether the user presses the mode button this period instead of
    /// commanding: only the switching user, when every dimension of `mode`
    /// is within one step (`speed * dt`) of the goal. An idle draw is not
    /// taken on such a period.
    pub fn presses_button(&self, mode: ControlMode, to_goal: &Command<f64>, dt: f64) -> bool {
        match self.model {
            UserModel::VertexSwitching { speed } => {
                // The same tolerance as the stall judgement: a user within
                // one step, to rounding, is done with the dimension.
                let step = speed * dt * (1.0 + 1e-9);
                mode.dims().all(|k| to_goal[k].abs() <= step)
            }
            _ => false,
        }
    }

    /// The command in `mode` given the task-space difference to the intended
    /// goal.
    pub fn command(&mut self, mode: ControlMode, to_goal: &Command<f64>) -> Command<f64> {
        let mut u = Command::zeros();
        if let Some(p) = self.idle
            && self.rng.random_bool(p)
        {
            return u;
        }
        match self.model {
            UserModel::Vertex { speed } | UserModel::VertexSwitching { speed } => {
                for k in mode.dims() {
                    u[k] = if to_goal[k] >= 0.0 { speed } else { -speed };
                }
            }
            UserModel::Deadband { speed, deadband } => {
                for k in mode.dims() {
                    let d = to_goal[k];
                    u[k] = if d.abs() <= deadband {
                        0.0
                    } else if d > 0.0 {
                        speed
                    } else {
                        -speed
                    };
                }
            }
            UserModel::Noisy { speed, kappa, .. } => {
                let dir = mode.restrict(to_goal);
                let n = dir.norm();
                if n == 0.0 {
                    return u;
                }
                // Direction noise: a tangent-plane Gaussian of variance 1/kappa
                // per component, renormalised (the small-angle form of the
                // von Mises-Fisher distribution).
                let sd = (1.0 / kappa).sqrt();
                for k in mode.dims() {
                    let z: f64 = standard_normal(&mut self.rng);
                    u[k] = dir[k] / n + sd * z;
                }
                let un = u.norm();
                if un > 0.0 {
                    u *= n.min(speed) / un;
                }
                if self.rng.random_bool(self.p_zero) {
                    return Command::zeros();
                }
                if self.rng.random_bool(self.p_scale) {
                    u *= self.rng.random_range(0.0..1.0);
                }
            }
        }
        u
    }
}

/// A standard normal draw for the noisy user (Box-Muller, cosine branch).
///
/// Not the core's `intent_core::sampling::standard_normal`, because the two
/// give different bits for the same generator output and sharing it would
/// change every noisy-user trial: here `u1` is `rand`'s
/// `random_range(EPSILON..1.0)` (`x >> 12` as a float in `[1, 2)`, minus 1,
/// times `1 - EPSILON`, plus `EPSILON`) and `u2` is `x >> 12` likewise in
/// `[0, 1)`, with `std`'s `ln`, `sqrt` and `cos`; the core takes
/// `1 - (x >> 11) 2^-53` and `(x >> 11) 2^-53` and `libm`. Nor is the noisy
/// user's direction the core's `sample_command`: it caps the norm at
/// `min(|d|, speed)` rather than fixing it at `v`, and draws nothing when
/// the goal lies off the mode.
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    // Box-Muller; the second variate is discarded to keep streams simple.
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn delta(v: &[f64]) -> Command<f64> {
        let mut d = Command::zeros();
        for (k, x) in v.iter().enumerate() {
            d[k] = *x;
        }
        d
    }

    #[test]
    fn paper_user_always_commands_a_vertex() {
        // Mode {1, 2}: the sign of each difference, never zero: 0 and -0
        // take +v (SPEC §6), the dimension outside the mode gets nothing.
        let mut user = SimulatedUser::new(UserModel::paper(0.2), None, 0);
        let mode = ControlMode::from_dims(&[0, 1]).unwrap();
        let u = user.command(mode, &delta(&[-0.3, 0.005, 1.0]));
        assert_eq!(u.as_slice(), &[-0.2, 0.2, 0.0, 0.0, 0.0, 0.0]);
        let u = user.command(mode, &delta(&[0.0, -0.0, 0.0]));
        assert_eq!(u.as_slice(), &[0.2, 0.2, 0.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn deadband_user_stops_within_the_band() {
        let model = UserModel::Deadband {
            speed: 0.2,
            deadband: 0.01,
        };
        let mut user = SimulatedUser::new(model, None, 0);
        let mode = ControlMode::from_dims(&[0, 1]).unwrap();
        let u = user.command(mode, &delta(&[-0.3, 0.005]));
        assert_eq!(u.as_slice(), &[-0.2, 0.0, 0.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn the_switching_user_presses_only_when_its_mode_is_done() {
        // speed 0.2, dt 0.1: one step is 0.02. Mode {x, y}: y is 0.05 away,
        // so no press; once both are within 0.02 (0.02 itself included), a
        // press. The paper's user never presses.
        let switching = SimulatedUser::new(UserModel::VertexSwitching { speed: 0.2 }, None, 0);
        let paper = SimulatedUser::new(UserModel::paper(0.2), None, 0);
        let mode = ControlMode::from_dims(&[0, 1]).unwrap();
        assert!(!switching.presses_button(mode, &delta(&[0.01, 0.05, 0.5]), 0.1));
        assert!(switching.presses_button(mode, &delta(&[-0.01, 0.02, 0.5]), 0.1));
        assert!(!paper.presses_button(mode, &delta(&[0.0, 0.0, 0.0]), 0.1));
        // Otherwise it commands as the paper's user does.
        let mut s = switching;
        let mut p = paper;
        let d = delta(&[-0.3, 0.005, 1.0]);
        assert_eq!(s.command(mode, &d), p.command(mode, &d));
    }

    #[test]
    fn idle_probability_one_sends_nothing_and_zero_never_idles() {
        let mode = ControlMode::from_dims(&[0]).unwrap();
        let mut idle = SimulatedUser::new(UserModel::paper(0.2), Some(1.0), 3);
        let mut busy = SimulatedUser::new(UserModel::paper(0.2), Some(0.0), 3);
        for _ in 0..50 {
            assert_eq!(idle.command(mode, &delta(&[1.0]))[0], 0.0);
            assert_eq!(busy.command(mode, &delta(&[1.0]))[0], 0.2);
        }
    }
}
