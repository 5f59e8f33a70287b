//! The arm study's configuration: protocol, workspace, user and
//! controller, one TOML file.

use crate::engine::catalog::Condition;
use crate::engine::config::{
    Precision, overlay, parse_table, ramp_for, read_text, validate_schemes,
};
use crate::engine::outcome::StopRule;
use crate::engine::user::UserModel;
use anyhow::{Context, Result, anyhow, bail};
use intent_core::{
    AlphaRamp, Autonomy, ControllerConfig, DnfParams, Inference, SelectionParams, SelectionScheme,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Where goals may lie: in front of the arm, within reach.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Workspace {
    /// Nearest distance from the base's vertical axis (m).
    pub min_radius: f64,
    /// Farthest distance from the base's vertical axis (m).
    pub max_radius: f64,
    /// Lowest height (m).
    pub min_z: f64,
    /// Highest height (m).
    pub max_z: f64,
    /// Goals have `y` at most this (m): the side the driver's home pose
    /// (J1 = 275 deg) faces.
    pub max_y: f64,
}

/// Every parameter of the arm study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// Study seed.
    pub seed: u64,
    /// Trials per task.
    pub trials: u32,
    /// Mode-selection schemes every trial runs (`Greedy` among them).
    pub schemes: Vec<SelectionScheme>,
    /// Schemes every trial also runs stall-aware (SPEC §12).
    #[serde(default = "crate::engine::config::default_stall_aware")]
    pub stall_aware_schemes: Vec<SelectionScheme>,
    /// Also run every trial with the user alone (GRD's mode switching,
    /// `alpha = 0`).
    pub no_assistance_control: bool,
    /// Control period (s).
    pub dt: f64,
    /// Most control periods per trial (40 s at 0.1 s).
    pub steps: u32,
    /// Mode switch assistance every this many periods (5 s at 0.1 s).
    pub select_every: u16,
    /// The interface's limit: command in {-1, 0, +1} times this (m/s for
    /// the three linear dimensions, rad/s for the three angular ones).
    pub speed: f64,
    /// Weight of the rotational dimensions (m per rad) where they mix with
    /// the translational ones (directedness, distances, autonomy, GRD).
    pub rotation_length: f64,
    /// The simulated user (the paper's always-commanding vertex user at the
    /// interface's speed by default); idle steps come from the sparsity.
    pub user: UserModel,
    /// Idle-time fraction is drawn uniformly in `[sparsity_min, sparsity_max]`.
    pub sparsity_min: f64,
    /// See `sparsity_min`.
    pub sparsity_max: f64,
    /// The central start configuration (deg, driver convention).
    pub home_deg: [f64; 6],
    /// Start configuration: home plus uniform noise of this many degrees per joint.
    pub start_spread_deg: f64,
    /// Goal configurations: home plus uniform noise of this many degrees per joint.
    pub goal_spread_deg: f64,
    /// Where goal positions must lie.
    pub workspace: Workspace,
    /// Goals are at least this far apart, and from the start (m).
    pub min_separation: f64,
    /// When a trial ends early.
    pub stop: StopRule,
    /// The controller's arithmetic.
    #[serde(default)]
    pub precision: Precision,
    /// Projection and tie parameters.
    pub selection: SelectionParams<f64>,
    /// The autonomy.
    pub autonomy: Autonomy<f64>,
    /// The ramp.
    pub ramp: AlphaRamp<f64>,
    /// The DNF (the authors' arm parameter set by default).
    pub inference: DnfParams<f64>,
}

impl Default for ArmConfig {
    fn default() -> Self {
        let mut selection = SelectionParams::paper();
        selection.v_lim = 0.15;
        Self {
            seed: 2018,
            trials: 1000,
            schemes: SelectionScheme::STUDY.to_vec(),
            stall_aware_schemes: crate::engine::config::default_stall_aware(),
            no_assistance_control: true,
            dt: 0.1,
            steps: 400,
            select_every: 50,
            speed: 0.15,
            // A hand's length: see the README's sensitivity table.
            rotation_length: 0.2,
            user: UserModel::paper(0.15),
            sparsity_min: 0.2,
            sparsity_max: 0.8,
            home_deg: [275.0, 167.0, 57.0, 241.0, 83.0, 75.0],
            start_spread_deg: 10.0,
            goal_spread_deg: 40.0,
            workspace: Workspace {
                min_radius: 0.2,
                max_radius: 0.6,
                min_z: 0.0,
                max_z: 0.55,
                max_y: -0.1,
            },
            min_separation: 0.1,
            precision: Precision::F64,
            stop: StopRule::Norms {
                translation: 0.02,
                rotation: 0.1,
            },
            selection,
            autonomy: Autonomy {
                // Weak repellers: with rotations weighted, goals are
                // 0.1-0.3 apart and mu = 100 would outweigh the attractor.
                repeller_mu: Some(1000.0),
                speed_cap: 0.15,
            },
            ramp: AlphaRamp::paper(),
            inference: DnfParams {
                tau_moving: 4.0,
                tau_idle: 100.0,
                lambda: 120.0,
                proximity_radius: Some(0.17),
            },
        }
    }
}

impl ArmConfig {
    /// Reads TOML over the defaults (unknown keys are errors).
    pub fn from_toml_file(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        Self::from_toml_over_default(&text)
            .with_context(|| format!("config file {}", path.display()))
    }

    /// The configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Parses TOML over the defaults.
    pub fn from_toml_over_default(text: &str) -> Result<Self> {
        let c = overlay(&Self::default(), parse_table(text)?)?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every value.
    pub fn validate(&self) -> Result<()> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        crate::engine::config::validate_trials(self.trials)?;
        if !pos(self.dt) || !pos(self.speed) || self.steps == 0 || self.steps > 100_000 {
            bail!("dt and speed must be positive and steps in 1..=100000");
        }
        if !(0.0..=1.0).contains(&self.sparsity_min)
            || !(0.0..=1.0).contains(&self.sparsity_max)
            || self.sparsity_min > self.sparsity_max
        {
            bail!("sparsity_min <= sparsity_max must lie in [0, 1]");
        }
        let w = &self.workspace;
        if !(w.min_radius < w.max_radius && w.min_z < w.max_z) {
            bail!("workspace needs min_radius < max_radius and min_z < max_z");
        }
        if self.home_deg.iter().any(|d| !d.is_finite()) {
            bail!("home_deg must be finite");
        }
        for (key, spread) in [
            ("goal_spread_deg", self.goal_spread_deg),
            ("start_spread_deg", self.start_spread_deg),
        ] {
            if !(0.0..=360.0).contains(&spread) {
                bail!("{key} must lie in [0, 360] degrees (got {spread:e})");
            }
        }
        if !(self.min_separation.is_finite() && self.min_separation >= 0.0) {
            bail!("min_separation must be a non-negative number of metres");
        }
        self.user.validate("user")?;
        self.stop.validate("stop", self.workspace.max_radius)?;
        crate::engine::config::validate_dt("dt", self.dt)?;
        validate_schemes(&self.schemes)?;
        crate::engine::config::validate_stall_aware(&self.stall_aware_schemes)?;
        self.controller(Condition::BASELINE)
            .validate()
            .map_err(|e| anyhow!("controller: {e}"))?;
        Ok(())
    }

    /// The controller configuration under one condition.
    pub fn controller(&self, condition: Condition) -> ControllerConfig<f64> {
        ControllerConfig {
            dt: self.dt,
            inference: Inference::Dnf(self.inference),
            scheme: condition.scheme(),
            selection: SelectionParams {
                stall_aware: self.selection.stall_aware || condition.stall_aware(),
                ..self.selection
            },
            select_every: self.select_every,
            selection_budget: 0,
            autonomy: self.autonomy,
            ramp: ramp_for(self.ramp, condition),
            user_limit: self.speed,
            rotation_length: self.rotation_length,
            sampling_seed: 0,
        }
    }
}
