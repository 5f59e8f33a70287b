//! The simulated world of the point-robot study (SPEC §6): trial
//! randomisation (Table I), the simulated user, and one trial's run of one
//! mode-selection scheme on the core's controller.

use crate::config::{StopRule, StudyConfig, UserModel};
use intent_core::rotation::{exp_so3, mul3};
use intent_core::{
    Command, Controller, GoalSet, Inference, ModeSet, PointRobot, Pose, SelectionScheme, Space,
};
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
}

/// SplitMix64's finaliser: a bijective 64-bit mix.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of a trial's stream: a function of (study seed, space, trial
/// index, stream) alone, so results do not depend on scheduling.
pub fn trial_seed(seed: u64, space: Space, trial: u32, stream: u64) -> u64 {
    let space_id = Space::ALL.iter().position(|&s| s == space).unwrap_or(0) as u64;
    mix(mix(mix(mix(seed) ^ space_id) ^ u64::from(trial)) ^ stream)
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
        let mut rng = ChaCha8Rng::seed_from_u64(trial_seed(config.seed, space, index, 0));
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
            user_seed: trial_seed(config.seed, space, index, 1),
        })
    }
}

/// The simulated user of one run.
#[derive(Debug)]
pub struct SimulatedUser {
    model: UserModel,
    rng: ChaCha8Rng,
    p_zero: f64,
    p_scale: f64,
}

impl SimulatedUser {
    /// A user with its own noise stream.
    pub fn new(model: UserModel, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (p_zero, p_scale) = match model {
            UserModel::Vertex { .. } => (0.0, 0.0),
            UserModel::Noisy {
                max_zero_probability,
                max_scale_probability,
                ..
            } => (
                rng.random_range(0.0..=max_zero_probability),
                rng.random_range(0.0..=max_scale_probability),
            ),
        };
        Self {
            model,
            rng,
            p_zero,
            p_scale,
        }
    }

    /// The command in `mode` given the task-space difference to the intended
    /// goal.
    pub fn command(
        &mut self,
        mode: intent_core::ControlMode,
        to_goal: &Command<f64>,
    ) -> Command<f64> {
        let mut u = Command::zeros();
        match self.model {
            UserModel::Vertex { speed, deadband } => {
                // argmax over Vert(U^m) of u . delta: the sign of each component.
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

fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    // Box-Muller; the second variate is discarded to keep streams simple.
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos()
}

/// One scheme's result on one trial (the metrics of SPEC §6).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The scheme.
    pub scheme: SelectionScheme,
    /// Control periods run.
    pub steps: u32,
    /// Whether the intended goal was reached.
    pub reached: bool,
    /// Earliest assisted step toward the intended goal over `steps`; 1 when
    /// assistance never began.
    pub onset: f64,
    /// Fraction of steps with `alpha > 0` toward the intended goal.
    pub total_assistance: f64,
    /// Fraction of steps with `g*` the intended goal.
    pub accuracy: f64,
    /// Robot positions (x, y, z), start included, when recorded.
    pub path: Vec<[f64; 3]>,
}

/// Value of `onset` for a trial in which assistance never began.
pub const ONSET_NEVER: f64 = 1.0;

fn reached(stop: &StopRule, delta: &Command<f64>, start_dist: f64, space: Space) -> bool {
    let nt = space.n_translational();
    let trans = (0..nt).map(|k| delta[k] * delta[k]).sum::<f64>().sqrt();
    match *stop {
        StopRule::Absolute { distance } => {
            intent_core::pose::norm_n(delta, space.n_dims()) <= distance
        }
        StopRule::Relative { fraction, angle } => {
            let rot_ok = (nt..space.n_dims()).all(|k| delta[k].abs() <= angle);
            trans <= fraction * start_dist && rot_ok
        }
    }
}

/// Runs one trial with one scheme.
pub fn run(
    config: &StudyConfig,
    setup: &TrialSetup,
    scheme: SelectionScheme,
    record: bool,
) -> anyhow::Result<Outcome> {
    let ctrl_cfg = config.controller_config(setup.inference, scheme);
    let mut c = Controller::new(
        PointRobot { space: setup.space },
        ctrl_cfg,
        setup.goals.clone(),
        setup.modes.clone(),
        setup.initial_mode,
        &setup.start,
    )
    .map_err(|e| anyhow::anyhow!("controller: {e}"))?;
    let goal = setup.goals.poses()[setup.intended];
    let mut user = SimulatedUser::new(config.world.user, setup.user_seed);
    let mut x = setup.start;
    let start_dist = translational_distance(&x, &goal);
    let mut onset_step = None;
    let (mut assisted, mut correct, mut steps) = (0u32, 0u32, 0u32);
    let mut done = false;
    let mut path = Vec::new();
    if record {
        path.push(x.position3().into());
    }
    let dt = config.controller.dt;
    for t in 0..config.world.steps {
        let to_goal = x.delta_to(&goal).map_err(|e| anyhow::anyhow!("{e}"))?;
        let mode = setup.modes.get(c.mode()).unwrap_or(setup.modes.modes()[0]);
        let u = user.command(mode, &to_goal);
        let out = c
            .tick(&u, &x)
            .map_err(|e| anyhow::anyhow!("tick {t}: {e}"))?;
        steps += 1;
        let toward_intended = usize::from(out.goal) == setup.intended;
        if toward_intended {
            correct += 1;
            if out.alpha > 0.0 {
                assisted += 1;
                onset_step.get_or_insert(t);
            }
        }
        x = x.step(&out.command, dt);
        if record {
            path.push(x.position3().into());
        }
        let after = x.delta_to(&goal).map_err(|e| anyhow::anyhow!("{e}"))?;
        if reached(&config.world.stop, &after, start_dist, setup.space) {
            done = true;
            break;
        }
    }
    let n = f64::from(steps.max(1));
    Ok(Outcome {
        scheme,
        steps,
        reached: done,
        onset: onset_step.map_or(ONSET_NEVER, |s| f64::from(s) / n),
        total_assistance: f64::from(assisted) / n,
        accuracy: f64::from(correct) / n,
        path,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Preset, StudyConfig};

    #[test]
    fn seeds_depend_on_every_input() {
        let a = trial_seed(1, Space::R2, 0, 0);
        assert_ne!(a, trial_seed(2, Space::R2, 0, 0));
        assert_ne!(a, trial_seed(1, Space::R3, 0, 0));
        assert_ne!(a, trial_seed(1, Space::R2, 1, 0));
        assert_ne!(a, trial_seed(1, Space::R2, 0, 1));
        assert_eq!(a, trial_seed(1, Space::R2, 0, 0));
    }

    #[test]
    fn vertex_user_moves_toward_goal() {
        let mut user = SimulatedUser::new(
            UserModel::Vertex {
                speed: 0.2,
                deadband: 0.01,
            },
            0,
        );
        let mode = intent_core::ControlMode::from_dims(&[0, 1]).unwrap();
        let mut d = Command::zeros();
        d[0] = -0.3;
        d[1] = 0.005;
        d[2] = 1.0;
        let u = user.command(mode, &d);
        assert_eq!(u.as_slice(), &[-0.2, 0.0, 0.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn a_lone_goal_is_reached_with_full_accuracy() {
        // One goal: g* is always the intended goal, so accuracy is 1; but the
        // paper's ramp starts at rho1 = 1.2 / n_g = 1.2 > p = 1, so the
        // autonomy never assists and onset takes its "never" value.
        let mut c = StudyConfig::preset(Preset::Paper);
        c.world.min_goals = 1;
        c.world.max_goals = 1;
        c.world.steps = 400;
        let setup = TrialSetup::draw(&c, Space::R2, 3).unwrap();
        // GRD, because with one goal every information score ties and the
        // tie rule keeps the initial mode: only GRD steers the user onto
        // the other axis.
        let o = run(&c, &setup, SelectionScheme::Greedy, true).unwrap();
        assert_eq!(o.accuracy, 1.0);
        assert_eq!(o.onset, ONSET_NEVER);
        assert_eq!(o.total_assistance, 0.0);
        assert!(o.reached, "steps {} reached {}", o.steps, o.reached);
        assert_eq!(o.path.len() as u32, o.steps + 1);
    }
}
