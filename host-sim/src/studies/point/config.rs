//! The study configuration: every parameter of the core and of the world,
//! one TOML file, two presets.

use crate::engine::catalog::Condition;
use crate::engine::config::{
    MAX_WORKSPACE, Precision, default_stall_aware, overlay, parse_table, ramp_for, read_text,
    validate_dt, validate_schemes, validate_stall_aware, validate_trials,
};
use crate::engine::outcome::StopRule;
use crate::engine::user::UserModel;
use anyhow::{Context, Result, bail};
use intent_core::{
    AlphaRamp, Autonomy, BayesParams, ControlMode, ControllerConfig, DnfParams, Inference,
    Likelihood, ModeSet, ProjectionCommands, SelectionParams, SelectionScheme, Space,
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
    /// Idle time (a robustness variant, SPEC §12): each trial draws a
    /// probability uniformly from `[low, high]` with which the user sends
    /// nothing on a period. None by default: the paper's user commands at
    /// all times.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub idle: Option<[f64; 2]>,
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
    /// Projection steps of mode selection per control period (0: each
    /// selection whole, in the period that starts it; the paper's). An MCU
    /// slices them to bound each period's work; the mode then changes when
    /// its selection completes.
    #[serde(default)]
    pub selection_budget: u32,
    /// The interface's per-dimension limit.
    pub user_limit: f64,
    /// Weight of rotational dimensions (m per rad) where they mix with
    /// translational ones; 1 is the paper's unweighted mixing.
    pub rotation_length: f64,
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
    /// Mode-selection schemes every trial runs; `Greedy` (the baseline of
    /// every paired test) must be among them.
    pub schemes: Vec<SelectionScheme>,
    /// Schemes that every trial also runs stall-aware (`GRD-S`, `ADA-S`:
    /// SPEC §12), beside the paper's.
    #[serde(default = "default_stall_aware")]
    pub stall_aware_schemes: Vec<SelectionScheme>,
    /// Also run every trial with the user alone (GRD's mode switching,
    /// `alpha = 0`): the no-assistance control.
    pub no_assistance_control: bool,
    /// Draw the initial mode at random (else mode 0).
    pub random_initial_mode: bool,
    /// The controller's arithmetic.
    #[serde(default)]
    pub precision: Precision,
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
            schemes: SelectionScheme::STUDY.to_vec(),
            stall_aware_schemes: default_stall_aware(),
            no_assistance_control: false,
            random_initial_mode: true,
            precision: Precision::F64,
            world: WorldConfig {
                workspace: 0.6,
                min_goals: 2,
                max_goals: 6,
                min_separation: 0.1,
                steps: 120,
                // One user step (0.2 m/s x 0.1 s) per dimension: the
                // always-commanding user oscillates within it (SPEC §6).
                stop: StopRule::PerDimension {
                    translation: 0.02,
                    rotation: 0.02,
                },
                user: UserModel::paper(0.2),
                idle: None,
                mode_sets: ModeSetTable::table_ii(),
            },
            controller: ControllerSection {
                dt: 0.1,
                select_every: 4,
                selection_budget: 0,
                user_limit: 0.2,
                rotation_length: 1.0,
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
                // What the authors' scripts call: sampled users (von
                // Mises-Fisher, kappa 20, 5 per goal, 4 s), and ENT as argmax.
                c.controller.selection.projection = ProjectionCommands::SampledUser {
                    kappa: 20.0,
                    samples_per_goal: 5,
                    horizon_steps: 40,
                };
                c.schemes = vec![
                    SelectionScheme::Greedy,
                    SelectionScheme::EntropyArgmax,
                    SelectionScheme::Kl,
                    SelectionScheme::Heuristic,
                    SelectionScheme::Adaptive,
                ];
                c
            }
        }
    }

    /// The preset, with the keys of `file` (when given) over it.
    pub fn load(preset: Preset, file: Option<&Path>) -> Result<Self> {
        match file {
            Some(p) => Self::from_toml_file(preset, p),
            None => Ok(Self::preset(preset)),
        }
    }

    /// Reads a TOML file over a preset: the keys the file has replace the
    /// preset's, the rest stay; a key the configuration does not have is an
    /// error.
    pub fn from_toml_file(base: Preset, path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        Self::from_toml_over(base, &text).with_context(|| format!("config file {}", path.display()))
    }

    /// Parses TOML over a preset (see [`from_toml_file`](Self::from_toml_file)).
    pub fn from_toml_over(base: Preset, text: &str) -> Result<Self> {
        let overlay_table = parse_table(text)?;
        // A file that names its preset starts from that preset.
        let base = match overlay_table.get("preset").and_then(|v| v.as_str()) {
            Some("paper") => Preset::Paper,
            Some("authors-code") => Preset::AuthorsCode,
            Some(other) => bail!("unknown preset {other:?} (expected paper or authors-code)"),
            None => base,
        };
        let c = overlay(&Self::preset(base), overlay_table)?;
        c.validate()?;
        Ok(c)
    }

    /// The configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// The controller configuration of one trial's inference scheme under
    /// one condition.
    pub fn controller_config(
        &self,
        inference: Inference<f64>,
        condition: Condition,
    ) -> ControllerConfig<f64> {
        let c = &self.controller;
        ControllerConfig {
            dt: c.dt,
            inference,
            scheme: condition.scheme(),
            selection: SelectionParams {
                stall_aware: c.selection.stall_aware || condition.stall_aware(),
                ..c.selection
            },
            select_every: c.select_every,
            selection_budget: c.selection_budget,
            autonomy: c.autonomy,
            ramp: ramp_for(c.ramp, condition),
            user_limit: c.user_limit,
            rotation_length: c.rotation_length,
            sampling_seed: 0,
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
        validate_trials(self.trials)?;
        if self.spaces.is_empty() {
            bail!("spaces must name at least one of r2, r3, se2, se3");
        }
        if !(w.workspace.is_finite() && w.workspace > 0.0 && w.workspace <= MAX_WORKSPACE) {
            bail!("world.workspace must be a positive number of metres, at most {MAX_WORKSPACE}");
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
        w.stop.validate("world.stop", w.workspace)?;
        validate_dt("controller.dt", self.controller.dt)?;
        w.user.validate("world.user")?;
        if let Some([low, high]) = w.idle
            && !(low.is_finite() && high.is_finite() && 0.0 <= low && low <= high && high <= 1.0)
        {
            bail!(
                "world.idle must be [low, high] with 0 <= low <= high <= 1 (got [{low}, {high}])"
            );
        }
        validate_schemes(&self.schemes)?;
        validate_stall_aware(&self.stall_aware_schemes)?;
        for (i, sp) in self.spaces.iter().enumerate() {
            if self.spaces[..i].contains(sp) {
                bail!("spaces names {sp:?} twice");
            }
        }
        for inf in self.inference_schemes() {
            let mut cfg = self.controller_config(inf, Condition::BASELINE);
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
    fn an_externally_tagged_variant_replaces_whole() {
        // The Boltzmann likelihood over the preset's angle-Gaussian one: the
        // variant replaces, it does not merge into `{AngleGaussian, Boltzmann}`.
        let c = StudyConfig::from_toml_over(
            Preset::Paper,
            "[inference.bayes.likelihood.Boltzmann]\nbeta = 2.0\n",
        )
        .unwrap();
        assert_eq!(
            c.inference.bayes.likelihood,
            Likelihood::Boltzmann { beta: 2.0 }
        );
        // A variant's own fields still merge inside it.
        let c = StudyConfig::from_toml_over(
            Preset::AuthorsCode,
            "[controller.selection.projection.SampledUser]\nkappa = 5.0\nsamples_per_goal = 2\nhorizon_steps = 10\n",
        )
        .unwrap();
        assert!(matches!(
            c.controller.selection.projection,
            ProjectionCommands::SampledUser {
                samples_per_goal: 2,
                ..
            }
        ));
    }

    #[test]
    fn limits_are_named() {
        let e = StudyConfig::from_toml_over(Preset::Paper, "[world]\nworkspace = 1e308\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("at most 100"), "{e}");
        let e = StudyConfig::from_toml_over(Preset::Paper, "trials = 4294967295\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("at most 1000000"), "{e}");
    }

    #[test]
    fn bad_ramp_is_named() {
        let mut c = StudyConfig::preset(Preset::Paper);
        c.controller.ramp.rho2_ng = 1.0;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("rho1 < rho2"), "{e}");
    }
}
