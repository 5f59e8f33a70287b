//! What a sweep needs of a study beyond [`Study`]: its name in a grid file,
//! where its cells start from, how a cell's configuration is checked and
//! turned into the study, and the protocol limits a stored record leaves
//! out. The point-robot study and the arm study implement it.

use crate::engine::Study;
use crate::studies::arm::ArmStudy;
use crate::studies::arm::config::ArmConfig;
use crate::studies::point::PointStudy;
use crate::studies::point::config::{Preset, SpaceName, StudyConfig};
use crate::sweep::grid::Grid;
use anyhow::Result;
use serde::{Deserialize, Serialize};

/// Which study a grid sweeps (`study = "..."` in a grid file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StudyName {
    /// The point-robot study (`host-sim study`), the default.
    #[default]
    Point,
    /// The arm study (`host-sim arm`).
    Arm,
}

impl StudyName {
    /// Whether it is the point-robot study (which a grid does not name when
    /// it serialises, so point grids read as before).
    pub fn is_point(&self) -> bool {
        *self == StudyName::Point
    }

    /// The name as a grid file spells it.
    pub fn as_str(self) -> &'static str {
        match self {
            StudyName::Point => "point",
            StudyName::Arm => "arm",
        }
    }
}

/// A study a sweep can run.
pub trait SweepStudy: Study + Sized {
    /// Its name in a grid file.
    const NAME: StudyName;
    /// The top-level configuration keys that choose only which conditions
    /// run and how many trials each group has: a condition's run of trial
    /// `i` is the same whatever they hold (a trial is drawn from the seed,
    /// the group and `i` alone). A sensitivity cell that differs from the
    /// study in these keys only reads its runs from the study's own.
    const RUN_SET_KEYS: &'static [&'static str] = &[
        "trials",
        "schemes",
        "stall_aware_schemes",
        "no_assistance_control",
    ];
    /// The configuration every cell starts from before the base keys and
    /// the factors (the point-robot study's preset; the arm has none).
    fn start(preset: Option<Preset>) -> Self::Config;
    /// Checks a cell's configuration.
    fn validate(config: &Self::Config) -> Result<()>;
    /// The study of one cell's configuration, in this process.
    fn of(config: Self::Config) -> Self;
    /// Sets the grid's seed, trials and groups (the same in every cell).
    fn set_run(config: &mut Self::Config, grid: &Grid);
    /// A configuration's seed, trials and spaces (none for the arm, which
    /// runs every task): a grid's defaults.
    fn run_of(config: &Self::Config) -> (u64, u32, Vec<SpaceName>);
    /// The preset a configuration started from (the point robots' only).
    fn preset_of(config: &Self::Config) -> Option<Preset>;
    /// The protocol's step limit and control period, which every record of
    /// the study carries.
    fn limits(&self) -> (u32, f64);
}

impl SweepStudy for PointStudy {
    const NAME: StudyName = StudyName::Point;
    fn start(preset: Option<Preset>) -> StudyConfig {
        StudyConfig::preset(preset.unwrap_or(Preset::Paper))
    }
    fn validate(config: &StudyConfig) -> Result<()> {
        config.validate()
    }
    fn of(config: StudyConfig) -> Self {
        PointStudy::new(config)
    }
    fn set_run(config: &mut StudyConfig, grid: &Grid) {
        config.seed = grid.seed;
        config.trials = grid.trials;
        config.spaces = grid.spaces.clone();
    }
    fn run_of(config: &StudyConfig) -> (u64, u32, Vec<SpaceName>) {
        (config.seed, config.trials, config.spaces.clone())
    }
    fn preset_of(config: &StudyConfig) -> Option<Preset> {
        Some(config.preset)
    }
    fn limits(&self) -> (u32, f64) {
        (self.config.world.steps, self.config.controller.dt)
    }
}

impl SweepStudy for ArmStudy {
    const NAME: StudyName = StudyName::Arm;
    fn start(_: Option<Preset>) -> ArmConfig {
        ArmConfig::default()
    }
    fn validate(config: &ArmConfig) -> Result<()> {
        config.validate()
    }
    fn of(config: ArmConfig) -> Self {
        ArmStudy::mico(config)
    }
    fn set_run(config: &mut ArmConfig, grid: &Grid) {
        config.seed = grid.seed;
        config.trials = grid.trials;
    }
    fn run_of(config: &ArmConfig) -> (u64, u32, Vec<SpaceName>) {
        (config.seed, config.trials, Vec::new())
    }
    fn preset_of(_: &ArmConfig) -> Option<Preset> {
        None
    }
    fn limits(&self) -> (u32, f64) {
        (self.config.steps, self.config.dt)
    }
}
