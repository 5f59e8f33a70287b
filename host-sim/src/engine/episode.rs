//! One episode: a simulated user drives one controller through one trial,
//! the world integrates the blended command with the robot's own
//! kinematics, and the run ends at the step limit or when the stop rule
//! holds. The same loop serves the point robots, the arm and the golden-trace
//! recorder (generic over the core's precision `R`).

use crate::engine::config::Precision;
use crate::engine::outcome::{Outcome, StopRule, unique_argmax};
use crate::engine::projection::HostProjector;
use crate::engine::user::SimulatedUser;
use anyhow::{Context, Result, anyhow};
use intent_core::{
    Command, ControlMode, Controller, ControllerConfig, GoalSet, Kinematics, ModeSet, Pose, Real,
    SelectionScheme, TickOutput,
};
use serde::Serialize;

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
    /// The mode the user's mode-button press chose just before this tick,
    /// if it pressed.
    pub pressed: Option<u8>,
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
    /// The user pressed the mode button between two ticks
    /// ([`Controller::request_switch`]); returns the new mode.
    fn request_switch(&mut self) -> Result<usize>;
    /// The controller's settled dimensions (bit `k` for dimension `k`),
    /// where the link can see them (in process; a board does not report
    /// them).
    fn settled(&self) -> Option<u8> {
        None
    }
}

/// Controllers outside this process, each lent to one episode at a time:
/// the emulated boards of [`crate::board::hil`]. The episode loop knows
/// them only through this trait.
pub trait LinkPool<K: Kinematics<f32> + Clone>: std::fmt::Debug + Send + Sync {
    /// Runs `f` on a link of its own for the whole episode.
    fn lend(
        &self,
        f: &mut dyn FnMut(&mut dyn ControlLink<f32, K>) -> Result<Outcome>,
    ) -> Result<Outcome>;
    /// Where the controller runs, for the report: `an emulated <board>
    /// (<details>), fed over its <link>`.
    fn describe(&self) -> String;
}

/// The core's controller, in this process.
#[derive(Debug, Clone)]
pub struct InProcess<R: Real, K: Kinematics<R> + Clone>(Option<Controller<R, K>>);

impl<R: Real, K: Kinematics<R> + Clone> Default for InProcess<R, K> {
    fn default() -> Self {
        Self(None)
    }
}

impl<R: Real, K: Kinematics<R> + Clone> InProcess<R, K> {
    fn controller(&mut self) -> Result<&mut Controller<R, K>> {
        self.0
            .as_mut()
            .ok_or_else(|| anyhow!("controller not started"))
    }

    /// Whether the controller's next tick runs mode selection
    /// ([`Controller::selects_next`]); false before the start.
    pub fn selects_next(&self) -> bool {
        self.0.as_ref().is_some_and(|c| c.selects_next())
    }

    /// Changes the controller's scheme ([`Controller::set_scheme`]).
    pub fn set_scheme(&mut self, scheme: SelectionScheme) -> Result<()> {
        self.controller()?
            .set_scheme(scheme)
            .map_err(|e| anyhow!("scheme: {e}"))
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
        c.tick_with(user, state, &mut HostProjector)
            .map_err(|e| anyhow!("{e}"))
    }

    fn request_switch(&mut self) -> Result<usize> {
        let c = self
            .0
            .as_mut()
            .ok_or_else(|| anyhow!("mode button before start"))?;
        Ok(c.request_switch())
    }

    fn settled(&self) -> Option<u8> {
        self.0.as_ref().map(|c| c.settled())
    }
}

/// Runs `ep` in `precision`: as it is in f64, or narrowed to f32 with the
/// f32 model and start `f32_model` gives; on a link of `board` when one is
/// given (in f32, the MCU's type). Reported times stay in the protocol's
/// seconds (steps times the f64 period), not in `0.1f32`.
pub fn run_episode_in<K64, K32>(
    precision: Precision,
    board: Option<&dyn LinkPool<K32>>,
    ep: &Episode<f64, K64>,
    f32_model: impl FnOnce() -> Result<(K32, K32::State)>,
    user: &mut SimulatedUser,
    record: bool,
) -> Result<Outcome>
where
    K64: Kinematics<f64> + Clone,
    K32: Kinematics<f32> + Clone,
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
            in_f32(&mut |ep32| boards.lend(&mut |link| drive(link, ep32, user, record, |_| {})))
        }
        (None, Precision::F64) => run_episode(ep, user, record, |_| {}),
        (None, Precision::F32) => in_f32(&mut |ep32| run_episode(ep32, user, record, |_| {})),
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
#[derive(Debug, Clone)]
pub struct Stepper<R: Real, K: Kinematics<R> + Clone> {
    ep: Episode<R, K>,
    goal: Pose<R>,
    x: K::State,
    mode_index: usize,
    d: Command<f64>,
    start_distance: f64,
    record: bool,
    out: Outcome,
    pressed: Option<u8>,
    settled: u8,
    false_settle_distance: f64,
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
                false_settles: 0,
                path: Vec::new(),
            },
            ep,
            pressed: None,
            settled: 0,
            false_settle_distance: 0.0,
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
        self.apply(link, u, tick, observe)
    }

    /// The rest of [`step`](Self::step) once the controller behind `link`
    /// has ticked (`tick`) on the user's command `u` at this state: the
    /// metrics, the world's step and the stop rule.
    pub(super) fn apply(
        &mut self,
        link: &dyn ControlLink<R, K>,
        u: &Command<R>,
        tick: TickOutput<R>,
        observe: impl FnOnce(TickRecord<'_, R, K>),
    ) -> Result<TickOutput<R>> {
        let t = self.out.steps;
        self.mode_index = usize::from(tick.mode);
        observe(TickRecord {
            user: u,
            state: &self.x,
            output: &tick,
            pressed: self.pressed.take(),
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
        if self.false_settle_distance > 0.0
            && let Some(bits) = link.settled()
        {
            // A dimension newly settled while the goal is still farther than
            // the threshold along it (the difference before this tick's
            // motion, which is what the user's commands answered).
            let rising = bits & !self.settled;
            self.settled = bits;
            for (k, d) in self.d.iter().enumerate() {
                if rising & (1 << k) != 0 && d.abs() > self.false_settle_distance {
                    out.false_settles += 1;
                }
            }
        }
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

    /// Counts, in [`Outcome::false_settles`], the dimensions the controller
    /// settles (SPEC §12) while the goal is more than `distance` away along
    /// them; 0 (the default) counts nothing. Only a link that reports the
    /// settled set ([`ControlLink::settled`]) is watched.
    pub fn watch_settling(&mut self, distance: f64) {
        self.false_settle_distance = distance;
    }

    /// The user presses the mode button before the next tick: the
    /// controller moves to the next mode, counted as a mode switch.
    /// Refused once [`done`](Self::done).
    pub fn press(&mut self, link: &mut dyn ControlLink<R, K>) -> Result<()> {
        if self.done() {
            return Err(anyhow!("the episode is over"));
        }
        let mode = link.request_switch()?;
        self.mode_index = mode;
        self.pressed = Some(u8::try_from(mode).map_err(|_| anyhow!("mode {mode} out of range"))?);
        self.out.mode_switches += 1;
        Ok(())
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

/// Starts `ep` behind `link` for `user` (see [`Stepper::start`]), watching
/// the settles [`drive`] counts.
#[inline(always)]
pub(super) fn begin<R: Real, K: Kinematics<R> + Clone>(
    link: &mut dyn ControlLink<R, K>,
    ep: &Episode<R, K>,
    user: &SimulatedUser,
    record: bool,
) -> Result<Stepper<R, K>> {
    let mut s = Stepper::start(link, ep.clone(), record)?;
    // A settle is false when the goal is more than two user steps away
    // along the dimension (SPEC §12's robustness measure).
    s.watch_settling(2.0 * user.step(s.outcome().dt));
    Ok(s)
}

/// The user's part of one period: a press of the mode button (which takes
/// the period: no motion on its tick) or a command. Inlined: it runs every
/// period, and a call of its own measurably cost instructions.
#[inline(always)]
pub(super) fn user_turn<R: Real, K: Kinematics<R> + Clone>(
    s: &mut Stepper<R, K>,
    link: &mut dyn ControlLink<R, K>,
    user: &mut SimulatedUser,
) -> Result<Command<R>> {
    if user.presses_button(s.mode(), s.to_goal(), s.outcome().dt) {
        s.press(link)?;
        Ok(Command::zeros())
    } else {
        Ok(user.command(s.mode(), s.to_goal()).map(R::lit))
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
    let mut s = begin(link, ep, user, record)?;
    while !s.done() {
        let u = user_turn(&mut s, link, user)?;
        s.step(link, &u, &mut observe)?;
    }
    let step = user.step(s.outcome().dt);
    Ok(s.finish(step))
}
