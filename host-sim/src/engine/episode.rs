//! One episode: a simulated user drives one controller through one trial,
//! the world integrates the blended command with the robot's own
//! kinematics, and the run ends at the step limit or when the stop rule
//! holds. The same loop serves the point robots, the arm and the golden-trace
//! recorder (generic over the core's precision `R`).

use crate::engine::user::SimulatedUser;
use anyhow::{Context, Result, anyhow};
use intent_core::{
    Command, ControlMode, Controller, ControllerConfig, GoalSet, Kinematics, ModeSet, Pose, Real,
    Space, TickOutput,
};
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

/// One trial's setting for one controller.
#[derive(Debug, Clone)]
pub struct Episode<R: Real, K: Kinematics<R> + Clone> {
    /// The robot.
    pub kinematics: K,
    /// The controller's configuration.
    pub config: ControllerConfig<R>,
    /// The goals.
    pub goals: GoalSet<R>,
    /// The mode set.
    pub modes: ModeSet,
    /// The mode at the start.
    pub initial_mode: usize,
    /// The robot's state at the start.
    pub start: K::State,
    /// The user's intended goal (hidden from the controller).
    pub intended: usize,
    /// Control periods at most.
    pub max_steps: u32,
    /// The early stop.
    pub stop: StopRule,
}

/// What the loop passes to an observer after each tick.
#[derive(Debug)]
pub struct TickRecord<'a, R: Real, K: Kinematics<R>> {
    /// The user's command.
    pub user: &'a Command<R>,
    /// The state the tick saw.
    pub state: &'a K::State,
    /// The controller's output.
    pub output: &'a TickOutput<R>,
}

fn widen<R: Real>(d: &Command<R>) -> Command<f64> {
    d.map(|x| x.to_f64())
}

/// Re-types a value through its serialised form (each number rounded to
/// nearest in the target precision), then re-validates it through the
/// type's own checks.
pub fn narrow<A: Serialize, B: serde::de::DeserializeOwned>(x: &A) -> Result<B> {
    serde_json::from_value(serde_json::to_value(x)?).context("changing precision")
}

/// The episode in another precision: every number rounded to nearest.
pub fn narrow_episode<R: Real, K: Kinematics<R> + Clone, K64: Kinematics<f64> + Clone>(
    ep: &Episode<f64, K64>,
    kinematics: K,
    start: K::State,
) -> Result<Episode<R, K>> {
    Ok(Episode {
        kinematics,
        config: narrow(&ep.config)?,
        goals: narrow(&ep.goals)?,
        modes: ep.modes.clone(),
        initial_mode: ep.initial_mode,
        start,
        intended: ep.intended,
        max_steps: ep.max_steps,
        stop: ep.stop,
    })
}

/// The controller an episode drives: the core in this process
/// ([`InProcess`]), or a board over a link ([`crate::board::hil`]). Either way the
/// world (user, integration, metrics) is this loop's.
pub trait ControlLink<R: Real, K: Kinematics<R> + Clone> {
    /// Starts the episode's controller: its configuration, goals, modes,
    /// initial mode and start state.
    fn start(&mut self, ep: &Episode<R, K>) -> Result<()>;
    /// One control period.
    fn tick(&mut self, user: &Command<R>, state: &K::State) -> Result<TickOutput<R>>;
}

/// The core's controller, in this process.
#[derive(Debug)]
pub struct InProcess<R: Real, K: Kinematics<R> + Clone>(Option<Controller<R, K>>);

impl<R: Real, K: Kinematics<R> + Clone> Default for InProcess<R, K> {
    fn default() -> Self {
        Self(None)
    }
}

impl<R: Real, K: Kinematics<R> + Clone> ControlLink<R, K> for InProcess<R, K> {
    fn start(&mut self, ep: &Episode<R, K>) -> Result<()> {
        let c = Controller::new(
            ep.kinematics.clone(),
            ep.config,
            ep.goals.clone(),
            ep.modes.clone(),
            ep.initial_mode,
            &ep.start,
        )
        .map_err(|e| anyhow!("controller: {e}"))?;
        self.0 = Some(c);
        Ok(())
    }

    fn tick(&mut self, user: &Command<R>, state: &K::State) -> Result<TickOutput<R>> {
        let c = self
            .0
            .as_mut()
            .ok_or_else(|| anyhow!("tick before start"))?;
        c.tick(user, state).map_err(|e| anyhow!("{e}"))
    }
}

/// Runs `ep` in `precision`: as it is in f64, or narrowed to f32 with the
/// f32 model and start `f32_model` gives; on `board` when one is given (in
/// f32, the MCU's type). Reported times stay in the protocol's seconds
/// (steps times the f64 period), not in `0.1f32`.
pub fn run_episode_in<K64, K32>(
    precision: crate::engine::config::Precision,
    board: Option<&crate::board::hil::Boards>,
    ep: &Episode<f64, K64>,
    f32_model: impl FnOnce() -> Result<(K32, K32::State)>,
    user: &mut SimulatedUser,
    record: bool,
) -> Result<Outcome>
where
    K64: Kinematics<f64> + Clone,
    K32: crate::board::hil::TraceModel<f32> + Clone,
{
    let in_f32 = |run: &mut dyn FnMut(&Episode<f32, K32>) -> Result<Outcome>| {
        let (kinematics, start) = f32_model()?;
        let ep32 = narrow_episode::<f32, _, _>(ep, kinematics, start)?;
        run(&ep32).map(|o| Outcome {
            dt: ep.config.dt,
            ..o
        })
    };
    match (board, precision) {
        (Some(boards), _) => {
            in_f32(&mut |ep32| boards.with_link(|link| drive(link, ep32, user, record, |_| {})))
        }
        (None, crate::engine::config::Precision::F64) => run_episode(ep, user, record, |_| {}),
        (None, crate::engine::config::Precision::F32) => {
            in_f32(&mut |ep32| run_episode(ep32, user, record, |_| {}))
        }
    }
}

/// Runs one episode on the core in this process; see [`drive`].
pub fn run_episode<R: Real, K: Kinematics<R> + Clone>(
    ep: &Episode<R, K>,
    user: &mut SimulatedUser,
    record: bool,
    observe: impl FnMut(TickRecord<'_, R, K>),
) -> Result<Outcome> {
    drive(&mut InProcess::default(), ep, user, record, observe)
}

/// [`drive`]'s loop one control period at a time, for a caller that owns
/// the loop (a reinforcement-learning environment stepping on an agent's
/// commands): `drive` itself runs on it, so both measure alike.
#[derive(Debug)]
pub struct Stepper<R: Real, K: Kinematics<R> + Clone> {
    ep: Episode<R, K>,
    goal: Pose<R>,
    x: K::State,
    mode_index: usize,
    d: Command<f64>,
    start_distance: f64,
    record: bool,
    out: Outcome,
}

impl<R: Real, K: Kinematics<R> + Clone> Stepper<R, K> {
    /// Starts `ep`'s controller behind `link` and puts the robot at the
    /// start. With `record`, the path is kept.
    pub fn start(
        link: &mut dyn ControlLink<R, K>,
        ep: Episode<R, K>,
        record: bool,
    ) -> Result<Self> {
        link.start(&ep)?;
        let goal = *ep
            .goals
            .poses()
            .get(ep.intended)
            .ok_or_else(|| anyhow!("intended goal {} out of range", ep.intended))?;
        let x = ep.start;
        let mut s = Self {
            goal,
            x,
            mode_index: ep.initial_mode,
            d: Command::zeros(),
            start_distance: 0.0,
            record,
            out: Outcome {
                steps: 0,
                max_steps: ep.max_steps,
                dt: ep.config.dt.to_f64(),
                reached: false,
                onset_step: None,
                assisted_steps: 0,
                correct_steps: 0,
                mode_switches: 0,
                stalled: false,
                path: Vec::new(),
            },
            ep,
        };
        // The difference to the goal after a step is the next step's input.
        s.d = widen(&s.to_goal_in(&x)?);
        let nt = s.ep.kinematics.space().n_translational();
        s.start_distance = (0..nt).map(|k| s.d[k] * s.d[k]).sum::<f64>().sqrt();
        if record {
            let p = s.position(&x);
            s.out.path.push(p);
        }
        Ok(s)
    }

    fn to_goal_in(&self, x: &K::State) -> Result<Command<R>> {
        self.ep
            .kinematics
            .pose(x)
            .delta_to(&self.goal)
            .map_err(|e| anyhow!("{e}"))
    }

    fn position(&self, x: &K::State) -> [f64; 3] {
        let p: Pose<R> = self.ep.kinematics.pose(x);
        let v = p.position3();
        [v[0].to_f64(), v[1].to_f64(), v[2].to_f64()]
    }

    /// The episode.
    pub fn episode(&self) -> &Episode<R, K> {
        &self.ep
    }

    /// The robot's state now.
    pub fn state(&self) -> &K::State {
        &self.x
    }

    /// The mode the user is in now.
    pub fn mode(&self) -> ControlMode {
        self.ep
            .modes
            .get(self.mode_index)
            .unwrap_or(self.ep.modes.modes()[0])
    }

    /// The mode's index in the mode set.
    pub fn mode_index(&self) -> usize {
        self.mode_index
    }

    /// The task-space difference from the robot to the intended goal (in
    /// `R`, widened): what the user sees.
    pub fn to_goal(&self) -> &Command<f64> {
        &self.d
    }

    /// What has been measured so far.
    pub fn outcome(&self) -> &Outcome {
        &self.out
    }

    /// Whether the episode is over: the goal reached or the step limit run.
    pub fn done(&self) -> bool {
        self.out.reached || self.out.steps >= self.ep.max_steps
    }

    /// One control period on the user's command `u`: the controller's tick,
    /// the metrics, the world's step and the stop rule. `observe` sees the
    /// tick with the state it was computed on. Refused once [`done`](Self::done).
    pub fn step(
        &mut self,
        link: &mut dyn ControlLink<R, K>,
        u: &Command<R>,
        observe: impl FnOnce(TickRecord<'_, R, K>),
    ) -> Result<TickOutput<R>> {
        if self.done() {
            return Err(anyhow!("the episode is over"));
        }
        let t = self.out.steps;
        let tick = link.tick(u, &self.x).with_context(|| format!("tick {t}"))?;
        self.mode_index = usize::from(tick.mode);
        observe(TickRecord {
            user: u,
            state: &self.x,
            output: &tick,
        });
        let out = &mut self.out;
        out.steps += 1;
        if usize::from(tick.goal) == self.ep.intended && tick.alpha > R::zero() {
            out.assisted_steps += 1;
            out.onset_step.get_or_insert(t);
        }
        if unique_argmax(tick.distribution.probabilities()) == Some(self.ep.intended) {
            out.correct_steps += 1;
        }
        out.mode_switches += u32::from(tick.mode_changed);
        self.x = self
            .ep
            .kinematics
            .step(&self.x, &tick.command, self.ep.config.dt);
        if self.record {
            let p = self.position(&self.x);
            self.out.path.push(p);
        }
        self.d = widen(&self.to_goal_in(&self.x)?);
        let space = self.ep.kinematics.space();
        if self.ep.stop.reached(&self.d, self.start_distance, space) {
            self.out.reached = true;
        }
        Ok(tick)
    }

    /// Whether the user is stuck: not at the goal, and every dimension of
    /// the current mode within one user step (`user_step`, what a command
    /// changes a dimension by in one period) of it, so that nothing the user
    /// can do in this mode helps.
    pub fn stalled(&self, user_step: f64) -> bool {
        let step = user_step * (1.0 + 1e-9);
        !self.out.reached && self.mode().dims().all(|k| self.d[k].abs() <= step)
    }

    /// The outcome, with `stalled` judged by [`stalled`](Self::stalled).
    pub fn finish(self, user_step: f64) -> Outcome {
        let stalled = self.stalled(user_step);
        Outcome {
            stalled,
            ..self.out
        }
    }
}

/// Runs one episode with the controller behind `link`. The user sees the
/// task-space difference to the intended goal (computed in `R`, widened to
/// f64), the stop rule likewise; `observe` is called after every tick. With
/// `record`, the path is kept.
pub fn drive<R: Real, K: Kinematics<R> + Clone>(
    link: &mut dyn ControlLink<R, K>,
    ep: &Episode<R, K>,
    user: &mut SimulatedUser,
    record: bool,
    mut observe: impl FnMut(TickRecord<'_, R, K>),
) -> Result<Outcome> {
    let mut s = Stepper::start(link, ep.clone(), record)?;
    while !s.done() {
        let u: Command<R> = user.command(s.mode(), s.to_goal()).map(R::lit);
        s.step(link, &u, &mut observe)?;
    }
    let step = user.step(s.outcome().dt);
    Ok(s.finish(step))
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
