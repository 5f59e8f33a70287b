//! The point-robot study (paper §V-B, SPEC §6): trial randomisation
//! (Table I) in R2, R3, SE(2) and SE(3), run through the experiment engine.

pub mod config;
pub mod ticks;

use crate::engine::branch::run_episodes;
use crate::engine::catalog::Metric;
use crate::engine::catalog::{Condition, Group};
use crate::engine::config::Precision;
use crate::engine::episode::{Episode, LinkPool, narrow, run_episode_in};
use crate::engine::layout::{ALPHA, Claim, Layout, Unpaired};
use crate::engine::outcome::Outcome;
use crate::engine::user::SimulatedUser;
use crate::engine::{SensitivityGrid, Settings, Study, TrialInfo, run_alone, trial_seed};
use crate::studies::point::config::StudyConfig;
use intent_core::rotation::{exp_so3, mul3};
use intent_core::{GoalSet, Inference, ModeSet, PointRobot, Pose, SelectionScheme, Space};
use nalgebra::{Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One trial's randomised initial conditions, shared by every scheme.
#[derive(Debug, Clone)]
pub struct TrialSetup {
    /// The space.
    pub space: Space,
    /// Trial index within the space.
    pub index: u32,
    /// Goals.
    pub goals: GoalSet<f64>,
    /// Robot start pose.
    pub start: Pose<f64>,
    /// The user's intended goal (hidden from the controller).
    pub intended: usize,
    /// The mode set.
    pub modes: ModeSet,
    /// The inference scheme.
    pub inference: Inference<f64>,
    /// The initial mode.
    pub initial_mode: usize,
    /// Seed of the simulated user's own noise.
    pub user_seed: u64,
    /// Seed of the controller's sampled-user projection.
    pub sampling_seed: u64,
    /// The user's idle probability, when the world has idle time.
    pub idle: Option<f64>,
}

fn random_pose(rng: &mut ChaCha8Rng, space: Space, half: f64) -> Pose<f64> {
    let mut t = || rng.random_range(-half..=half);
    let (x, y, z) = (t(), t(), t());
    let two_pi = 2.0 * core::f64::consts::PI;
    match space {
        Space::R2 => Pose::R2(Vector2::new(x, y)),
        Space::R3 => Pose::R3(Vector3::new(x, y, z)),
        Space::Se2 => Pose::Se2 {
            position: Vector2::new(x, y),
            heading: intent_core::real::wrap_angle(rng.random_range(0.0..two_pi)),
        },
        Space::Se3 => {
            // Roll, pitch, yaw each uniform in [0, 2 pi): R = Rz Ry Rx.
            let a: [f64; 3] = [
                rng.random_range(0.0..two_pi),
                rng.random_range(0.0..two_pi),
                rng.random_range(0.0..two_pi),
            ];
            let rx = exp_so3(&Vector3::new(a[0], 0.0, 0.0));
            let ry = exp_so3(&Vector3::new(0.0, a[1], 0.0));
            let rz = exp_so3(&Vector3::new(0.0, 0.0, a[2]));
            Pose::Se3 {
                position: Vector3::new(x, y, z),
                rotation: mul3(&rz, &mul3(&ry, &rx)),
            }
        }
    }
}

fn translational_distance(a: &Pose<f64>, b: &Pose<f64>) -> f64 {
    (a.position3() - b.position3()).norm()
}

impl TrialSetup {
    /// Draws trial `index` of `space` (Table I).
    pub fn draw(config: &StudyConfig, space: Space, index: u32) -> anyhow::Result<Self> {
        let mut rng =
            ChaCha8Rng::seed_from_u64(trial_seed(config.seed, Group::Space(space), index, 0));
        let w = &config.world;
        let n_goals = rng.random_range(w.min_goals..=w.max_goals);
        let sets = w.mode_sets.mode_sets(space)?;
        let modes = sets[rng.random_range(0..sets.len())].clone();
        let schemes = config.inference_schemes();
        let inference = schemes[rng.random_range(0..schemes.len())];
        let start = random_pose(&mut rng, space, w.workspace);
        let mut goals: Vec<Pose<f64>> = Vec::with_capacity(n_goals);
        while goals.len() < n_goals {
            // Redraw until separated; give up on separation after many tries
            // (a tiny workspace), so generation always ends.
            let mut g = random_pose(&mut rng, space, w.workspace);
            for _ in 0..1000 {
                let far_from_start = translational_distance(&g, &start) >= w.min_separation;
                let far_from_goals = goals
                    .iter()
                    .all(|o| translational_distance(&g, o) >= w.min_separation);
                if far_from_start && far_from_goals {
                    break;
                }
                g = random_pose(&mut rng, space, w.workspace);
            }
            goals.push(g);
        }
        let intended = rng.random_range(0..n_goals);
        let initial_mode = if config.random_initial_mode {
            rng.random_range(0..modes.len())
        } else {
            0
        };
        Ok(Self {
            space,
            index,
            goals: GoalSet::new(&goals).map_err(|e| anyhow::anyhow!("goal set: {e}"))?,
            start,
            intended,
            modes,
            inference,
            initial_mode,
            user_seed: trial_seed(config.seed, Group::Space(space), index, 1),
            sampling_seed: trial_seed(config.seed, Group::Space(space), index, 2),
            // Its own stream, so a world without idle time draws nothing
            // and every other draw stays where it was.
            idle: w.idle.map(|[low, high]| {
                let mut r = ChaCha8Rng::seed_from_u64(trial_seed(
                    config.seed,
                    Group::Space(space),
                    index,
                    3,
                ));
                r.random_range(low..=high)
            }),
        })
    }
}

/// The point-robot study of one configuration.
#[derive(Debug, Clone)]
pub struct PointStudy {
    /// Its configuration.
    pub config: StudyConfig,
    /// The emulated boards the controller runs on; in this process when
    /// `None`.
    pub board: Option<std::sync::Arc<dyn LinkPool<PointRobot>>>,
}

impl PointStudy {
    /// The study of `config`, in this process.
    pub fn new(config: StudyConfig) -> Self {
        Self {
            config,
            board: None,
        }
    }

    /// The trial's simulated user, the same for every condition.
    pub fn user(&self, t: &TrialSetup) -> SimulatedUser {
        SimulatedUser::new(self.config.world.user, t.idle, t.user_seed)
    }

    /// The episode of one trial under one condition.
    pub fn episode(&self, setup: &TrialSetup, condition: Condition) -> Episode<f64, PointRobot> {
        let mut config = self.config.controller_config(setup.inference, condition);
        config.sampling_seed = setup.sampling_seed;
        Episode {
            kinematics: PointRobot { space: setup.space },
            config,
            goals: setup.goals.clone(),
            modes: setup.modes.clone(),
            initial_mode: setup.initial_mode,
            start: setup.start,
            intended: setup.intended,
            max_steps: self.config.world.steps,
            stop: self.config.world.stop,
        }
    }
}

/// Trials per space of each sensitivity variant (at most).
pub const SENSITIVITY_TRIALS: u32 = 500;

impl Study for PointStudy {
    type Config = StudyConfig;

    fn config(&self) -> &StudyConfig {
        &self.config
    }

    type Trial = TrialSetup;

    fn layout(&self) -> &'static Layout {
        &POINT_LAYOUT
    }

    fn groups(&self) -> Vec<Group> {
        self.config
            .spaces
            .iter()
            .map(|s| Group::Space(s.space()))
            .collect()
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

    fn draw(&self, group: Group, index: u32) -> anyhow::Result<TrialSetup> {
        match group {
            Group::Space(space) => TrialSetup::draw(&self.config, space, index),
            Group::Task(_) => anyhow::bail!("the point-robot study has no arm tasks"),
        }
    }

    fn info(&self, t: &TrialSetup) -> TrialInfo {
        TrialInfo {
            inference: t.inference.name(),
            n_goals: t.goals.len(),
            columns: vec![t.modes.to_string(), t.intended.to_string()],
        }
    }

    fn run(&self, t: &TrialSetup, condition: Condition, record: bool) -> anyhow::Result<Outcome> {
        let mut user = self.user(t);
        let ep = self.episode(t, condition);
        let f32_model = || Ok((PointRobot { space: t.space }, narrow(&t.start)?));
        run_episode_in(
            self.config.precision,
            self.board.as_deref(),
            &ep,
            f32_model,
            &mut user,
            record,
        )
    }

    fn run_conditions(
        &self,
        t: &TrialSetup,
        conditions: &[Condition],
        record: bool,
    ) -> anyhow::Result<Vec<Outcome>> {
        // Shared work only where `run` would run the f64 core in process.
        if self.board.is_some() || self.config.precision != Precision::F64 {
            return run_alone(self, t, conditions, record);
        }
        let eps: Vec<_> = conditions.iter().map(|&c| self.episode(t, c)).collect();
        run_episodes(&eps, &self.user(t), record)
    }

    fn sensitivity(&self) -> Vec<SensitivityGrid> {
        // On a board the grids would run thousands of emulated trials more.
        if self.board.is_some() {
            return Vec::new();
        }
        let trials = self.config.trials.min(SENSITIVITY_TRIALS);
        let names = |s: &[SelectionScheme]| {
            toml::Value::try_from(s).unwrap_or(toml::Value::Array(Vec::new()))
        };
        let grd = [SelectionScheme::Greedy];
        let grd_ada = [SelectionScheme::Greedy, SelectionScheme::Adaptive];
        // ADA's confidence threshold (times n_g), GRD beside it; the
        // settled-dimension filter's two thresholds (SPEC §12, in user
        // steps), for GRD-S and ADA-S beside GRD.
        let grid =
            |schemes: &[SelectionScheme], key: &'static str, levels: [f64; 3]| SensitivityGrid {
                trials,
                set: vec![
                    ("schemes", names(schemes)),
                    ("stall_aware_schemes", names(&grd_ada)),
                    ("no_assistance_control", false.into()),
                ],
                factors: vec![(key, levels.iter().map(|&x| x.into()).collect())],
            };
        vec![
            grid(
                &grd_ada,
                "controller.selection.adaptive_confidence",
                [1.1, 1.2, 1.4],
            ),
            grid(&grd, "controller.selection.settle_steps", [0.5, 1.0, 2.0]),
            grid(&grd, "controller.selection.release_steps", [1.0, 2.0, 4.0]),
        ]
    }

    fn protocol(&self) -> String {
        let c = &self.config;
        let on_board = self.board.as_ref().map_or(String::new(), |b| {
            format!(
                " The controller ran in f32 on {}; mode selection sliced to {} projection steps per tick.",
                b.describe(),
                c.controller.selection_budget
            )
        });
        let text = format!(
            "Preset `{}`, seed {}, {} trials per space; every condition on every trial; {} steps of {} s at most, mode selection every {} steps; user: {}; stop rule: {}.",
            clap::ValueEnum::to_possible_value(&c.preset)
                .map_or_else(String::new, |v| v.get_name().to_string()),
            c.seed,
            c.trials,
            c.world.steps,
            c.controller.dt,
            c.controller.select_every,
            c.world.user,
            c.world.stop
        );
        text + &on_board
    }
}

/// The point-robot study (paper §VI-A).
pub const POINT_LAYOUT: Layout = Layout {
    title: "Point-robot study: intent disambiguation",
    group_column: "space",
    group_key: "spaces",
    descriptor_columns: &["mode_set", "intended_goal"],
    trials_file: "trials.csv",
    summary_file: "summary.json",
    report_file: "report.md",
    paper_figures: ["fig3_onset", "fig4_total_assistance", "fig5_accuracy"],
    success_figure: "success_rate",
    time_figure: "time_to_goal",
    unpaired: Unpaired::TukeyKramer,
    claims_section: "§VI-A",
    claims: &[
        Claim {
            metric: Metric::Onset,
            text: "assistance begins earlier with disambiguation than with GRD (Fig. 3)",
            scheme: None,
            alpha: ALPHA,
            significant: true,
        },
        Claim {
            metric: Metric::TotalAssistance,
            text: "total assistance is higher with disambiguation than with GRD (Fig. 4)",
            scheme: None,
            alpha: ALPHA,
            significant: true,
        },
        Claim {
            metric: Metric::Accuracy,
            text: "inference is more accurate with disambiguation than with GRD (Fig. 5)",
            scheme: None,
            alpha: ALPHA,
            significant: true,
        },
    ],
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::episode::run_episode;
    use crate::engine::outcome::ONSET_NEVER;
    use crate::studies::point::config::{Preset, StudyConfig};

    #[test]
    fn seeds_depend_on_every_input() {
        let g = Group::Space(Space::R2);
        let a = trial_seed(1, g, 0, 0);
        assert_ne!(a, trial_seed(2, g, 0, 0));
        assert_ne!(a, trial_seed(1, Group::Space(Space::R3), 0, 0));
        assert_ne!(a, trial_seed(1, g, 1, 0));
        assert_ne!(a, trial_seed(1, g, 0, 1));
        assert_eq!(a, trial_seed(1, g, 0, 0));
    }

    fn lone_goal_study(steps: u32) -> PointStudy {
        let mut c = StudyConfig::preset(Preset::Paper);
        c.world.min_goals = 1;
        c.world.max_goals = 1;
        c.world.steps = steps;
        PointStudy::new(c)
    }

    #[test]
    fn a_lone_goal_is_reached_with_full_accuracy() {
        // One goal: it is the unique most probable goal on every step, so
        // accuracy is 1; but the paper's ramp starts at rho1 = 1.2 / n_g =
        // 1.2 > p = 1, so the autonomy never assists and onset takes its
        // "never" value.
        let study = lone_goal_study(400);
        let setup = TrialSetup::draw(&study.config, Space::R2, 3).unwrap();
        let o = study
            .run(&setup, Condition::Scheme(SelectionScheme::Greedy), true)
            .unwrap();
        assert_eq!(o.accuracy(), 1.0);
        assert_eq!(o.onset(), ONSET_NEVER);
        assert_eq!(o.onset_seconds(), 40.0);
        assert_eq!(o.total_assistance(), 0.0);
        assert!(o.reached, "steps {}", o.steps);
        assert_eq!(o.path.len() as u32, o.steps + 1);
    }

    #[test]
    fn the_paper_user_alone_reaches_the_goal_in_every_space() {
        // The always-commanding user with no assistance, in one mode that
        // holds every dimension: each error shrinks by one step (v dt =
        // 0.02) per period, then oscillates within one step, which the
        // per-dimension stop rule (0.02) accepts. Translations need at most
        // 1.7 / 0.02 = 85 steps; a heading error of up to pi rad at 0.2
        // rad/s needs 157, so 200 steps suffice (SE(3) rotations couple, and
        // still settle within one step).
        let study = lone_goal_study(200);
        for space in Space::ALL {
            let all: Vec<usize> = (0..space.n_dims()).collect();
            let one_mode = intent_core::ControlMode::from_dims(&all).unwrap();
            for i in 0..200 {
                let mut setup = TrialSetup::draw(&study.config, space, i).unwrap();
                setup.modes = ModeSet::new(space.n_dims(), &[one_mode]).unwrap();
                setup.initial_mode = 0;
                let o = study.run(&setup, Condition::Unassisted, false).unwrap();
                assert!(o.reached, "{space} trial {i}: {} steps", o.steps);
                assert_eq!(o.total_assistance(), 0.0);
            }
        }
    }

    #[test]
    fn the_deadband_user_alone_cannot_meet_the_old_se3_rule_but_the_paper_user_meets_the_new() {
        // The previous default (deadband 0.01, a 0.02 ball over all six
        // SE(3) dimensions): a user who stops within 0.01 per dimension can
        // leave sqrt(6) * 0.01 = 0.0245 > 0.02, so the ball is not always
        // reachable; the per-dimension rule at one step is.
        let mut d = intent_core::Command::<f64>::zeros();
        for k in 0..6 {
            d[k] = 0.01;
        }
        let old = crate::engine::outcome::StopRule::Absolute { distance: 0.02 };
        assert!(!old.reached(&d, 1.0, Space::Se3));
        assert!(study_stop().reached(&d, 1.0, Space::Se3));
    }

    fn study_stop() -> crate::engine::outcome::StopRule {
        StudyConfig::preset(Preset::Paper).world.stop
    }

    #[test]
    fn information_keeps_the_user_in_a_finished_mode_where_grd_moves_on() {
        // R2 trial 6 of seed 2018 (DNF, 4 goals, all of them above the
        // start): moving along x separates the goals best, so KL keeps the
        // user in mode [1] after x is done. The user then oscillates by one
        // step about the goal's x, which carries no net evidence: the DNF
        // relaxes toward uniform, alpha stays 0 and y (0.99 m to go) is
        // never driven. GRD switches to y, where the distance is, and
        // reaches the goal.
        let study = PointStudy::new(StudyConfig::preset(Preset::Paper));
        let setup = TrialSetup::draw(&study.config, Space::R2, 6).unwrap();
        assert!(matches!(setup.inference, Inference::Dnf(_)));
        let goal = setup.goals.poses()[setup.intended];
        let kl = study.episode(&setup, Condition::Scheme(SelectionScheme::Kl));
        let mut user = study.user(&setup);
        let mut ticks = Vec::new();
        let o = run_episode(&kl, &mut user, false, |t| {
            ticks.push((
                t.output.mode,
                t.output.alpha,
                t.state.delta_to(&goal).unwrap(),
            ));
        })
        .unwrap();
        assert!(!o.reached);
        assert!(o.stalled, "x is done, and mode [1] reaches nothing else");
        for (mode, alpha, d) in &ticks[80..] {
            assert_eq!(*mode, 0, "KL stays in mode [1]");
            assert_eq!(*alpha, 0.0);
            assert!(d[0].abs() <= 0.02 && d[1] > 0.9, "{d}");
        }
        let grd = study
            .run(&setup, Condition::Scheme(SelectionScheme::Greedy), false)
            .unwrap();
        assert!(grd.reached && !grd.stalled);
    }
}
