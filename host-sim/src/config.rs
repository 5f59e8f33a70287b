//! The study configuration: every parameter of the core and of the world,
//! one TOML file, two presets.

use anyhow::{Context, Result, bail};
use intent_core::{
    AlphaRamp, Autonomy, BayesParams, ControlMode, ControllerConfig, DnfParams, Inference,
    Likelihood, ModeSet, SelectionParams, SelectionScheme, Space,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A named parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The paper's text and the SPEC (default).
    Paper,
    /// The values in the authors' public simulation code.
    AuthorsCode,
}

/// How the simulated user chooses a command in the current mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "kebab-case")]
pub enum UserModel {
    /// The paper's user (§V-B3): the vertex of `U^m` best aligned with the
    /// direction to the intended goal. A dimension on which the robot is
    /// within `deadband` of the goal gets zero instead of a vertex value, so
    /// the user stops rather than chattering across the goal.
    Vertex {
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

/// When a trial ends early.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "kebab-case")]
pub enum StopRule {
    /// The task-space distance (all `n_k` dimensions) to the intended goal
    /// is at most `distance`.
    Absolute {
        /// Threshold (m, with radians counted as metres).
        distance: f64,
    },
    /// The translational distance falls below `fraction` of the starting
    /// one and every rotational error below `angle` (rad).
    Relative {
        /// Fraction of the starting translational distance.
        fraction: f64,
        /// Rotational threshold (rad).
        angle: f64,
    },
}

/// The simulated world of the point-robot study (SPEC §6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldConfig {
    /// Translational workspace is `[-workspace, workspace]` per axis (m).
    pub workspace: f64,
    /// Fewest goals per trial.
    pub min_goals: usize,
    /// Most goals per trial.
    pub max_goals: usize,
    /// Goals are at least this far (m, translational) from the start and
    /// from each other; positions are redrawn until they are.
    pub min_separation: f64,
    /// Control periods per trial at most.
    pub steps: u32,
    /// The early stop.
    pub stop: StopRule,
    /// The simulated user.
    pub user: UserModel,
    /// The mode sets of Table II, one-based dimensions as in the paper.
    pub mode_sets: ModeSetTable,
}

/// Table II: for each space, the mode sets a trial draws from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeSetTable {
    /// R^2.
    pub r2: Vec<Vec<Vec<usize>>>,
    /// R^3.
    pub r3: Vec<Vec<Vec<usize>>>,
    /// SE(2).
    pub se2: Vec<Vec<Vec<usize>>>,
    /// SE(3).
    pub se3: Vec<Vec<Vec<usize>>>,
}

impl ModeSetTable {
    /// The paper's Table II, with the SE(3) duplicate row replaced by the
    /// authors' code's `{[1,2],[1,3],[4,5],[4,6]}` (SPEC §6).
    pub fn table_ii() -> Self {
        Self {
            r2: vec![vec![vec![1], vec![2]]],
            r3: vec![vec![vec![1], vec![2], vec![3]], vec![vec![1, 2], vec![3]]],
            se2: vec![vec![vec![1], vec![2], vec![3]], vec![vec![1, 2], vec![3]]],
            se3: vec![
                (1..=6).map(|k| vec![k]).collect(),
                vec![vec![1, 2, 3], vec![4, 5, 6]],
                vec![vec![1, 2], vec![1, 3], vec![4, 5], vec![6]],
                vec![vec![1, 2], vec![1, 3], vec![4, 5], vec![4, 6]],
            ],
        }
    }

    /// The raw lists for one space.
    pub fn lists(&self, space: Space) -> &[Vec<Vec<usize>>] {
        match space {
            Space::R2 => &self.r2,
            Space::R3 => &self.r3,
            Space::Se2 => &self.se2,
            Space::Se3 => &self.se3,
        }
    }

    /// The validated mode sets for one space.
    pub fn mode_sets(&self, space: Space) -> Result<Vec<ModeSet>> {
        let lists = self.lists(space);
        if lists.is_empty() {
            bail!("world.mode_sets.{space} is empty");
        }
        lists
            .iter()
            .map(|set| {
                let modes = set
                    .iter()
                    .map(|m| {
                        let dims: Vec<usize> = m.iter().map(|&k| k.wrapping_sub(1)).collect();
                        ControlMode::from_dims(&dims)
                    })
                    .collect::<Result<Vec<_>, _>>()
                    .and_then(|modes| ModeSet::new(space.n_dims(), &modes))
                    .map_err(|e| anyhow::anyhow!("world.mode_sets.{space} {set:?}: {e}"))?;
                Ok(modes)
            })
            .collect()
    }
}

/// The controller's parameters; the inference scheme of each trial is drawn
/// from the three configured ones.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSection {
    /// Control period (s).
    pub dt: f64,
    /// Mode selection after every this many control periods.
    pub select_every: u16,
    /// The interface's per-dimension limit.
    pub user_limit: f64,
    /// Projection and tie parameters.
    pub selection: SelectionParams<f64>,
    /// The autonomy.
    pub autonomy: Autonomy<f64>,
    /// The ramp.
    pub ramp: AlphaRamp<f64>,
}

/// The three inference schemes of Table I.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InferenceSection {
    /// The confidence scheme (directedness or proximity).
    pub confidence: Inference<f64>,
    /// Recursive Bayes.
    pub bayes: BayesParams<f64>,
    /// The dynamic neural field.
    pub dnf: DnfParams<f64>,
}

/// The whole point-robot study configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyConfig {
    /// Which preset this started from (informational).
    pub preset: Preset,
    /// Study seed.
    pub seed: u64,
    /// Trials per space.
    pub trials: u32,
    /// Spaces to run.
    pub spaces: Vec<SpaceName>,
    /// Draw the initial mode at random (else mode 0).
    pub random_initial_mode: bool,
    /// The world.
    pub world: WorldConfig,
    /// The controller.
    pub controller: ControllerSection,
    /// The inference schemes.
    pub inference: InferenceSection,
}

/// A space by its short name, for TOML and the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SpaceName {
    /// R^2.
    R2,
    /// R^3.
    R3,
    /// SE(2).
    Se2,
    /// SE(3).
    Se3,
}

impl SpaceName {
    /// The core's space.
    pub fn space(self) -> Space {
        match self {
            SpaceName::R2 => Space::R2,
            SpaceName::R3 => Space::R3,
            SpaceName::Se2 => Space::Se2,
            SpaceName::Se3 => Space::Se3,
        }
    }
    /// All four.
    pub const ALL: [SpaceName; 4] = [SpaceName::R2, SpaceName::R3, SpaceName::Se2, SpaceName::Se3];
}

impl StudyConfig {
    /// A preset's full configuration.
    pub fn preset(preset: Preset) -> Self {
        let paper = Self {
            preset,
            seed: 2018,
            trials: 5000,
            spaces: SpaceName::ALL.to_vec(),
            random_initial_mode: true,
            world: WorldConfig {
                workspace: 0.6,
                min_goals: 2,
                max_goals: 6,
                min_separation: 0.1,
                steps: 120,
                stop: StopRule::Absolute { distance: 0.02 },
                user: UserModel::Vertex {
                    speed: 0.2,
                    deadband: 0.01,
                },
                mode_sets: ModeSetTable::table_ii(),
            },
            controller: ControllerSection {
                dt: 0.1,
                select_every: 4,
                user_limit: 0.2,
                selection: SelectionParams::paper(),
                autonomy: Autonomy {
                    repeller_mu: None,
                    speed_cap: 0.2,
                },
                ramp: AlphaRamp::paper(),
            },
            inference: InferenceSection {
                confidence: Inference::Directedness,
                bayes: match Inference::<f64>::paper_bayes() {
                    Inference::Bayes(b) => b,
                    _ => BayesParams {
                        likelihood: Likelihood::AngleGaussian {
                            sigma: core::f64::consts::FRAC_PI_2,
                        },
                        mix_uniform: 0.01,
                    },
                },
                dnf: DnfParams {
                    tau_moving: 5.0,
                    tau_idle: 5.0,
                    lambda: 1.0,
                    proximity_radius: None,
                },
            },
        };
        match preset {
            Preset::Paper => paper,
            Preset::AuthorsCode => {
                let mut c = paper;
                c.world.workspace = 0.5;
                c.world.min_goals = 3;
                c.world.stop = StopRule::Relative {
                    fraction: 0.02,
                    angle: 0.05,
                };
                c.world.user = UserModel::Noisy {
                    speed: 0.2,
                    kappa: 20.0,
                    max_zero_probability: 0.125,
                    max_scale_probability: 0.125,
                };
                c.controller.select_every = 10;
                c.controller.ramp = AlphaRamp {
                    rho1_ng: 1.05,
                    rho2_ng: 1.1,
                    rho3: 0.7,
                };
                c.controller.selection.greedy_normalised = true;
                c
            }
        }
    }

    /// Reads a TOML file over a preset: the keys the file has replace the
    /// preset's, the rest stay; a key the configuration does not have is an
    /// error.
    pub fn from_toml_file(base: Preset, path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read config file {}", path.display()))?;
        Self::from_toml_over(base, &text).with_context(|| format!("config file {}", path.display()))
    }

    /// Parses TOML over a preset (see [`from_toml_file`](Self::from_toml_file)).
    pub fn from_toml_over(base: Preset, text: &str) -> Result<Self> {
        let overlay: toml::Table =
            toml::from_str(text).map_err(|e| anyhow::anyhow!("{}", one_line(&e.to_string())))?;
        // A file that names its preset starts from that preset.
        let base = match overlay.get("preset").and_then(|v| v.as_str()) {
            Some("paper") => Preset::Paper,
            Some("authors-code") => Preset::AuthorsCode,
            Some(other) => bail!("unknown preset {other:?} (expected paper or authors-code)"),
            None => base,
        };
        let mut merged =
            toml::Table::try_from(Self::preset(base)).map_err(|e| anyhow::anyhow!("{e}"))?;
        merge(&mut merged, overlay);
        let c: Self = toml::Value::Table(merged)
            .try_into()
            .map_err(|e: toml::de::Error| anyhow::anyhow!("{}", one_line(&e.to_string())))?;
        c.validate()?;
        Ok(c)
    }

    /// The configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// The controller configuration for one trial's schemes.
    pub fn controller_config(
        &self,
        inference: Inference<f64>,
        scheme: SelectionScheme,
    ) -> ControllerConfig<f64> {
        let c = &self.controller;
        ControllerConfig {
            dt: c.dt,
            inference,
            scheme,
            selection: c.selection,
            select_every: c.select_every,
            selection_budget: 0,
            autonomy: c.autonomy,
            ramp: c.ramp,
            user_limit: c.user_limit,
        }
    }

    /// The three inference schemes in Table I order.
    pub fn inference_schemes(&self) -> [Inference<f64>; 3] {
        [
            self.inference.confidence,
            Inference::Bayes(self.inference.bayes),
            Inference::Dnf(self.inference.dnf),
        ]
    }

    /// Checks every value, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        let w = &self.world;
        if self.trials == 0 {
            bail!("trials must be at least 1");
        }
        if self.spaces.is_empty() {
            bail!("spaces must name at least one of r2, r3, se2, se3");
        }
        if !(w.workspace.is_finite() && w.workspace > 0.0) {
            bail!("world.workspace must be a positive number of metres");
        }
        if w.min_goals < 1 || w.max_goals > intent_core::MAX_GOALS || w.min_goals > w.max_goals {
            bail!(
                "world.min_goals..=world.max_goals must lie in 1..={} (got {}..={})",
                intent_core::MAX_GOALS,
                w.min_goals,
                w.max_goals
            );
        }
        if !(w.min_separation.is_finite()
            && w.min_separation >= 0.0
            && w.min_separation < w.workspace)
        {
            bail!("world.min_separation must be in [0, workspace)");
        }
        if w.steps == 0 || w.steps > 100_000 {
            bail!("world.steps must be in 1..=100000");
        }
        match w.stop {
            StopRule::Absolute { distance } if !(distance.is_finite() && distance >= 0.0) => {
                bail!("world.stop.distance must be a non-negative number")
            }
            StopRule::Relative { fraction, angle }
                if !(fraction.is_finite()
                    && (0.0..1.0).contains(&fraction)
                    && angle.is_finite()
                    && angle >= 0.0) =>
            {
                bail!("world.stop.fraction must be in [0, 1) and world.stop.angle non-negative")
            }
            _ => {}
        }
        match w.user {
            UserModel::Vertex { speed, deadband } => {
                if !(speed.is_finite() && speed > 0.0 && deadband.is_finite() && deadband >= 0.0) {
                    bail!("world.user.speed must be positive and world.user.deadband non-negative");
                }
            }
            UserModel::Noisy {
                speed,
                kappa,
                max_zero_probability,
                max_scale_probability,
            } => {
                let prob = |p: f64| p.is_finite() && (0.0..=1.0).contains(&p);
                if !(speed.is_finite() && speed > 0.0 && kappa.is_finite() && kappa > 0.0) {
                    bail!("world.user.speed and world.user.kappa must be positive");
                }
                if !(prob(max_zero_probability) && prob(max_scale_probability)) {
                    bail!("world.user probabilities must lie in [0, 1]");
                }
            }
        }
        for inf in self.inference_schemes() {
            let mut cfg = self.controller_config(inf, SelectionScheme::Kl);
            cfg.select_every = self.controller.select_every;
            cfg.validate()
                .map_err(|e| anyhow::anyhow!("controller: {e}"))?;
        }
        for s in &self.spaces {
            self.world.mode_sets.mode_sets(s.space())?;
        }
        if matches!(
            self.inference.confidence,
            Inference::Bayes(_) | Inference::Dnf(_)
        ) {
            bail!("inference.confidence must be Directedness or Proximity");
        }
        Ok(())
    }
}

/// Deep-merges `overlay` into `base`: tables merge key by key, anything else
/// replaces. Tagged enums (a table with `kind`) replace whole, so switching
/// variant never leaves the old variant's fields behind.
pub fn merge(base: &mut toml::Table, overlay: toml::Table) {
    for (k, v) in overlay {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) if !o.contains_key("kind") => {
                merge(b, o)
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Squeezes a multi-line parser message onto one line.
pub fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_round_trip_through_toml() {
        for p in [Preset::Paper, Preset::AuthorsCode] {
            let c = StudyConfig::preset(p);
            c.validate().unwrap();
            let back = StudyConfig::from_toml_over(Preset::Paper, &c.to_toml()).unwrap();
            assert_eq!(back, c);
        }
    }

    #[test]
    fn unknown_key_is_named() {
        let mut text = StudyConfig::preset(Preset::Paper).to_toml();
        text = text.replace("[world]", "[world]\nbogus_key = 3");
        let e = StudyConfig::from_toml_over(Preset::Paper, &text)
            .unwrap_err()
            .to_string();
        assert!(e.contains("bogus_key"), "{e}");
        assert!(!e.contains('\n'));
    }

    #[test]
    fn overlay_changes_only_what_it_names() {
        let c = StudyConfig::from_toml_over(
            Preset::Paper,
            "trials = 7\n[controller.ramp]\nrho3 = 0.5\n",
        )
        .unwrap();
        let mut expect = StudyConfig::preset(Preset::Paper);
        expect.trials = 7;
        expect.controller.ramp.rho3 = 0.5;
        assert_eq!(c, expect);
        let e = StudyConfig::from_toml_over(Preset::Paper, "[world.mode_sets]\nr2 = [[[1]]]\n")
            .unwrap_err();
        assert!(e.to_string().contains("does not cover"), "{e}");
    }

    #[test]
    fn bad_ramp_is_named() {
        let mut c = StudyConfig::preset(Preset::Paper);
        c.controller.ramp.rho2_ng = 1.0;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("rho1 < rho2"), "{e}");
    }
}
