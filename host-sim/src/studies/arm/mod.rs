//! The robotic-arm study (paper §V-C, SPEC §7): a kinematic Kinova MICO
//! driven through a 1-D discrete interface with idle time, mode switch
//! assistance every 5 s, KL against GRD (ENT and HEU too), and the user
//! alone as a control; run through the experiment engine.

use crate::engine::branch::run_episodes;
use crate::engine::catalog::Metric;
use crate::engine::catalog::Task;
use crate::engine::catalog::{Condition, Group};
use crate::engine::config::Precision;
use crate::engine::episode::{Episode, run_episode_in};
use crate::engine::layout::{Claim, Layout, Unpaired};
use crate::engine::outcome::Outcome;
use crate::engine::user::SimulatedUser;
use crate::engine::{SensitivityGrid, Settings, Study, TrialInfo, run_alone, trial_seed};
use anyhow::{Result, anyhow, bail};
use intent_core::arm::{Arm, Joints, mico};
use intent_core::{GoalSet, ModeSet, Pose, SelectionScheme};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub mod config;
pub mod mechanism;

use config::ArmConfig;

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

    /// The trial's simulated user, the same for every condition.
    pub fn user(&self, t: &ArmTrial) -> SimulatedUser {
        SimulatedUser::new(self.config.user, Some(t.sparsity), t.user_seed)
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
        let mut user = self.user(t);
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

    fn run_conditions(
        &self,
        t: &ArmTrial,
        conditions: &[Condition],
        record: bool,
    ) -> Result<Vec<Outcome>> {
        // Shared work only where `run` would run the f64 core.
        if self.config.precision != Precision::F64 {
            return run_alone(self, t, conditions, record);
        }
        let eps = conditions
            .iter()
            .map(|&c| self.episode(t, c))
            .collect::<Result<Vec<_>>>()?;
        run_episodes(&eps, &self.user(t), record)
    }

    fn sensitivity(&self) -> Vec<SensitivityGrid> {
        let trials = self.config.trials.min(SENSITIVITY_TRIALS);
        let names = |s: &[SelectionScheme]| {
            toml::Value::try_from(s).unwrap_or(toml::Value::Array(Vec::new()))
        };
        // The settled-dimension filter's thresholds (SPEC §12, in user
        // steps): GRD-S and ADA-S beside GRD.
        let settle = |key: &'static str, levels: [f64; 3]| SensitivityGrid {
            trials,
            set: vec![
                ("schemes", names(&[SelectionScheme::Greedy])),
                (
                    "stall_aware_schemes",
                    names(&[SelectionScheme::Greedy, SelectionScheme::Adaptive]),
                ),
                ("no_assistance_control", false.into()),
            ],
            factors: vec![(key, levels.iter().map(|&x| x.into()).collect())],
        };
        vec![
            // The rotational weight, every condition.
            SensitivityGrid {
                trials,
                set: Vec::new(),
                factors: vec![("rotation_length", vec![0.1.into(), 0.2.into(), 1.0.into()])],
            },
            settle("selection.settle_steps", [0.5, 1.0, 2.0]),
            settle("selection.release_steps", [1.0, 2.0, 4.0]),
        ]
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
