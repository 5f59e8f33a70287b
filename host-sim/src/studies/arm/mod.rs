//! The robotic-arm study (paper §V-C, SPEC §7): a kinematic Kinova MICO
//! driven through a 1-D discrete interface with idle time, mode switch
//! assistance every 5 s, KL against GRD (ENT and HEU too), and the user
//! alone as a control; run through the experiment engine.

use crate::engine::catalog::Metric;
pub use crate::engine::catalog::Task;
use crate::engine::catalog::{Condition, Group};
use crate::engine::config::{
    Precision, overlay, parse_table, ramp_for, read_text, validate_schemes,
};
use crate::engine::episode::{Episode, run_episode_in};
use crate::engine::layout::{Claim, Layout, Unpaired};
use crate::engine::outcome::{Outcome, StopRule};
use crate::engine::user::{SimulatedUser, UserModel};
use crate::engine::{Settings, Study, TrialInfo, trial_seed};
use anyhow::{Context, Result, anyhow, bail};
use intent_core::arm::{Arm, Joints, mico};
use intent_core::{
    AlphaRamp, Autonomy, ControllerConfig, DnfParams, GoalSet, Inference, ModeSet, Pose,
    SelectionParams, SelectionScheme,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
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

/// One arm trial's initial conditions.
#[derive(Debug, Clone)]
pub struct ArmTrial {
    /// Task.
    pub task: Task,
    /// Index.
    pub index: u32,
    /// Start configuration.
    pub start: Joints<f64, 6>,
    /// Goal poses.
    pub goals: GoalSet<f64>,
    /// Intended goal.
    pub intended: usize,
    /// Idle fraction.
    pub sparsity: f64,
    /// Initial mode.
    pub initial_mode: usize,
    /// Seed of the user's idle-time draws.
    pub user_seed: u64,
    /// Seed of the controller's sampled-user projection.
    pub sampling_seed: u64,
}

fn jitter(
    rng: &mut ChaCha8Rng,
    arm: &Arm<f64, 6>,
    home: &[f64; 6],
    spread_deg: f64,
) -> Joints<f64, 6> {
    let q = Joints::<f64, 6>::from_iterator(home.iter().map(|h| {
        let d = if spread_deg > 0.0 {
            rng.random_range(-spread_deg..=spread_deg)
        } else {
            0.0
        };
        (h + d).to_radians()
    }));
    arm.clamp(&q)
}

fn arm_seed(seed: u64, task: Task, index: u32, stream: u64) -> u64 {
    trial_seed(seed, Group::Task(task), index, stream)
}

impl ArmTrial {
    /// Draws trial `index` of `task`. Goals are end-effector poses of
    /// random configurations near home (so they are reachable), kept when in
    /// the workspace and separated; task 1 gives every goal the first goal's
    /// orientation.
    pub fn draw(c: &ArmConfig, arm: &Arm<f64, 6>, task: Task, index: u32) -> Result<Self> {
        let mut rng = ChaCha8Rng::seed_from_u64(arm_seed(c.seed, task, index, 0));
        let start = jitter(&mut rng, arm, &c.home_deg, c.start_spread_deg);
        let (start_pos, _) = arm.forward(&start);
        let w = &c.workspace;
        let mut goals: Vec<Pose<f64>> = Vec::new();
        let mut tries = 0;
        while goals.len() < task.n_goals() {
            tries += 1;
            if tries > 100_000 {
                bail!(
                    "cannot place {} goals in the arm workspace; widen workspace or goal_spread_deg",
                    task.n_goals()
                );
            }
            let q = jitter(&mut rng, arm, &c.home_deg, c.goal_spread_deg);
            let (p, r) = arm.forward(&q);
            let radius = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let inside = radius >= w.min_radius
                && radius <= w.max_radius
                && p[2] >= w.min_z
                && p[2] <= w.max_z
                && p[1] <= w.max_y;
            let apart = (p - start_pos).norm() >= c.min_separation
                && goals
                    .iter()
                    .all(|g| (g.position3() - p).norm() >= c.min_separation);
            if inside && apart {
                let rotation = match (task, goals.first()) {
                    (Task::SameOrientation, Some(Pose::Se3 { rotation, .. })) => *rotation,
                    _ => r,
                };
                goals.push(Pose::Se3 {
                    position: p,
                    rotation,
                });
            }
        }
        let intended = rng.random_range(0..goals.len());
        let sparsity = rng.random_range(c.sparsity_min..=c.sparsity_max);
        let initial_mode = rng.random_range(0..6);
        Ok(Self {
            task,
            index,
            start,
            goals: GoalSet::new(&goals).map_err(|e| anyhow!("{e}"))?,
            intended,
            sparsity,
            initial_mode,
            user_seed: arm_seed(c.seed, task, index, 1),
            sampling_seed: arm_seed(c.seed, task, index, 2),
        })
    }
}

/// The arm study of one configuration.
#[derive(Debug, Clone)]
pub struct ArmStudy {
    /// Its configuration.
    pub config: ArmConfig,
    /// The arm.
    pub arm: Arm<f64, 6>,
}

impl ArmStudy {
    /// The study on the Kinova MICO.
    pub fn mico(config: ArmConfig) -> Self {
        Self {
            config,
            arm: mico::<f64>(),
        }
    }

    /// The episode of one trial under one condition.
    pub fn episode(&self, t: &ArmTrial, condition: Condition) -> Result<Episode<f64, Arm<f64, 6>>> {
        let mut config = self.config.controller(condition);
        config.sampling_seed = t.sampling_seed;
        Ok(Episode {
            kinematics: self.arm,
            config,
            goals: t.goals.clone(),
            modes: ModeSet::singles(6).map_err(|e| anyhow!("{e}"))?,
            initial_mode: t.initial_mode,
            start: t.start,
            intended: t.intended,
            max_steps: self.config.steps,
            stop: self.config.stop,
        })
    }
}

/// Trials per task of each sensitivity variant (at most).
pub const SENSITIVITY_TRIALS: u32 = 200;

impl Study for ArmStudy {
    type Config = ArmConfig;

    fn config(&self) -> &ArmConfig {
        &self.config
    }

    type Trial = ArmTrial;

    fn layout(&self) -> &'static Layout {
        &ARM_LAYOUT
    }

    fn groups(&self) -> Vec<Group> {
        Task::ALL.iter().map(|&t| Group::Task(t)).collect()
    }

    fn protocol_settings(&self) -> Settings<'_> {
        let c = &self.config;
        Settings::new(
            c.seed,
            c.trials,
            &c.schemes,
            &c.stall_aware_schemes,
            c.no_assistance_control,
        )
    }

    fn draw(&self, group: Group, index: u32) -> Result<ArmTrial> {
        match group {
            Group::Task(task) => ArmTrial::draw(&self.config, &self.arm, task, index),
            Group::Space(_) => bail!("the arm study has tasks, not spaces"),
        }
    }

    fn info(&self, t: &ArmTrial) -> TrialInfo {
        TrialInfo {
            inference: "dnf",
            n_goals: t.goals.len(),
            columns: vec![ryu::Buffer::new().format(t.sparsity).to_string()],
        }
    }

    fn run(&self, t: &ArmTrial, condition: Condition, record: bool) -> Result<Outcome> {
        let mut user = SimulatedUser::new(self.config.user, Some(t.sparsity), t.user_seed);
        let ep = self.episode(t, condition)?;
        let f32_model = || Ok((mico::<f32>(), t.start.map(|x| x as f32)));
        run_episode_in(
            self.config.precision,
            None,
            &ep,
            f32_model,
            &mut user,
            record,
        )
    }

    fn sensitivity(&self) -> Vec<(String, Self)> {
        // The rotational weight, every condition.
        [0.1, 0.2, 1.0]
            .into_iter()
            .map(|l| {
                let mut config = self.config.clone();
                config.trials = config.trials.min(SENSITIVITY_TRIALS);
                config.rotation_length = l;
                (format!("rotation_length = {l}"), ArmStudy::mico(config))
            })
            .collect()
    }

    fn protocol(&self) -> String {
        let c = &self.config;
        format!(
            "Seed {}, {} trials per task; every condition on every trial; dt = {} s, up to {} s, mode switch assistance every {} s; user: {}, idle with the trial's sparsity in [{}, {}]; stop rule: {}.",
            c.seed,
            c.trials,
            c.dt,
            f64::from(c.steps) * c.dt,
            f64::from(c.select_every) * c.dt,
            c.user,
            c.sparsity_min,
            c.sparsity_max,
            c.stop
        )
    }
}

/// The arm study (paper §VI-B).
pub const ARM_LAYOUT: Layout = Layout {
    title: "Robotic-arm study: Kinova MICO, 1-D discrete interface",
    group_column: "task",
    group_key: "tasks",
    descriptor_columns: &["sparsity"],
    trials_file: "arm_trials.csv",
    summary_file: "arm_summary.json",
    report_file: "arm_report.md",
    paper_figures: ["fig6_onset", "fig6_total_assistance", "fig6_accuracy"],
    success_figure: "fig6_success_rate",
    time_figure: "fig6_time_to_goal",
    unpaired: Unpaired::RankSum,
    claims_section: "§VI-B",
    claims: &[
        Claim {
            metric: Metric::Onset,
            text: "onset earlier with KL (p < 0.05)",
            scheme: Some(SelectionScheme::Kl),
            alpha: 0.05,
            significant: true,
        },
        Claim {
            metric: Metric::Accuracy,
            text: "accuracy higher with KL (p < 0.001)",
            scheme: Some(SelectionScheme::Kl),
            alpha: 0.001,
            significant: true,
        },
        Claim {
            metric: Metric::TotalAssistance,
            text: "total assistance higher with KL (paper: slightly, not significantly)",
            scheme: Some(SelectionScheme::Kl),
            alpha: 0.05,
            significant: false,
        },
    ],
};

#[cfg(test)]
mod tests {
    use super::*;
    use intent_core::Kinematics;

    #[test]
    fn trials_put_goals_in_the_workspace() {
        let c = ArmConfig::default();
        let arm = mico::<f64>();
        for task in Task::ALL {
            for i in 0..20 {
                let t = ArmTrial::draw(&c, &arm, task, i).unwrap();
                assert_eq!(t.goals.len(), task.n_goals());
                assert!(arm.validate(&t.start).is_ok());
                assert!((c.sparsity_min..=c.sparsity_max).contains(&t.sparsity));
                let first = t.goals.poses()[0];
                for g in t.goals.poses() {
                    let p = g.position3();
                    let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                    assert!((0.2..=0.6).contains(&r) && p[1] <= -0.1, "{p}");
                    if task == Task::SameOrientation {
                        // Same orientation: the rotational difference is zero.
                        let d = first.delta_to(g).unwrap();
                        assert!(d[3].abs() + d[4].abs() + d[5].abs() < 1e-12);
                    }
                }
            }
        }
    }

    #[test]
    fn a_lone_goal_is_reached_by_the_user_alone_given_time() {
        // One goal, no idle time, no assistance, GRD's mode switching: the
        // always-commanding user fixes one task dimension at a time (0.015
        // per step, a mode held at least 5 s), so a goal far in orientation
        // takes minutes, not the protocol's 40 s. With 300 s, 190 of the
        // first 200 trials reach (measured; the rest are goals whose
        // orientation DLS does not reach exactly near the joint limits), so
        // at least 18 of the first 20 must.
        let c = ArmConfig {
            sparsity_min: 0.0,
            sparsity_max: 0.0,
            steps: 3000,
            ..ArmConfig::default()
        };
        let study = ArmStudy::mico(c);
        let mut reached = 0;
        for i in 0..20 {
            let mut t = study
                .draw(Group::Task(Task::DifferentOrientations), i)
                .unwrap();
            let g = t.goals.poses()[t.intended];
            t.goals = GoalSet::new(&[g]).unwrap();
            t.intended = 0;
            let o = study.run(&t, Condition::Unassisted, false).unwrap();
            reached += usize::from(o.reached);
            assert_eq!(o.accuracy(), 1.0);
            assert_eq!(o.total_assistance(), 0.0);
        }
        assert!(reached >= 18, "{reached} of 20");
    }

    #[test]
    fn unknown_arm_config_key_is_named() {
        let e = ArmConfig::from_toml_over_default("bogus = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bogus"), "{e}");
    }
}
