//! The per-tick controller a firmware runs (SPEC §1): intent inference,
//! periodic mode selection and blended shared control in one call.

use crate::blend::{AlphaRamp, Autonomy, BlendError, blend};
use crate::inference::{Evidence, InferenceError};
use crate::pose::{Kinematics, ModelError, PoseError, dimension_weights, unweigh, weigh};
use crate::sampling::SplitMix64;
use crate::selection::{
    Projector, SelectionContext, SelectionError, SelectionJob, SelectionParams, SelectionScheme,
    Serial,
};
use crate::settle::SettleFilter;
use crate::{
    Command, DistributionError, GoalDistribution, GoalSet, Inference, MAX_DIMS, MAX_GOALS,
    ModeError, ModeSet, Real,
};
use core::fmt;
use serde::{Deserialize, Serialize};

/// Everything the controller is configured with. Every field is public and
/// settable; [`ControllerConfig::paper`] gives the documented defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub struct ControllerConfig<R: Real> {
    /// Control period `Delta t` (s).
    pub dt: R,
    /// Intent inference scheme.
    pub inference: Inference<R>,
    /// Mode-selection scheme.
    pub scheme: SelectionScheme,
    /// Mode-selection parameters.
    pub selection: SelectionParams<R>,
    /// Re-select the mode after every this many ticks (0: never).
    pub select_every: u16,
    /// Most projection steps of mode selection per tick (0: no limit, the
    /// whole selection in the tick that starts it). With a limit the
    /// selection runs over as many ticks as it needs, from the snapshot of
    /// the tick that started it, and its choice applies when it completes;
    /// a selection due while one is running is skipped. The choice is the
    /// same as without a limit.
    pub selection_budget: u32,
    /// The autonomy.
    pub autonomy: Autonomy<R>,
    /// The arbitration ramp.
    pub ramp: AlphaRamp<R>,
    /// The interface's per-dimension limit: each component of the user's
    /// command is clamped to `[-v_lim, v_lim]` (the set `U^m`).
    pub user_limit: R,
    /// The characteristic length (m per rad) by which rotational dimensions
    /// are weighted wherever they mix with translational ones: the
    /// directedness cosine, distances to goals, the autonomy's norms and
    /// GRD's pull ([`dimension_weights`](crate::pose::dimension_weights())).
    /// 1 is the paper's unweighted mixing (and changes no bit).
    pub rotation_length: R,
    /// Seed of the sampled-user projection
    /// ([`ProjectionCommands::SampledUser`](crate::ProjectionCommands)):
    /// the selection started on tick `t` draws from stream `t` of it, so a
    /// run is reproducible whatever the slicing. Unused otherwise.
    pub sampling_seed: u64,
}

impl<R: Real> ControllerConfig<R> {
    /// The paper's point-robot configuration with the given schemes:
    /// `dt = 0.1 s`, selection every 4 ticks, attractor-only autonomy capped
    /// at 0.2, the paper's ramp, `v_lim = 0.2`.
    pub fn paper(inference: Inference<R>, scheme: SelectionScheme) -> Self {
        Self {
            dt: R::lit(0.1),
            inference,
            scheme,
            selection: SelectionParams::paper(),
            select_every: 4,
            selection_budget: 0,
            autonomy: Autonomy {
                repeller_mu: None,
                speed_cap: R::lit(0.2),
            },
            ramp: AlphaRamp::paper(),
            user_limit: R::lit(0.2),
            rotation_length: R::one(),
            sampling_seed: 0,
        }
    }

    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !self.dt.r_is_finite() || self.dt <= R::zero() {
            return Err(ConfigError::BadTimeStep);
        }
        if !self.user_limit.r_is_finite() || self.user_limit <= R::zero() {
            return Err(ConfigError::BadUserLimit);
        }
        if !self.rotation_length.r_is_finite() || self.rotation_length <= R::zero() {
            return Err(ConfigError::BadRotationLength);
        }
        self.inference.validate().map_err(ConfigError::Inference)?;
        self.selection.validate().map_err(ConfigError::Selection)?;
        self.autonomy.validate().map_err(ConfigError::Blend)?;
        self.ramp.validate().map_err(ConfigError::Blend)
    }
}

/// Why a controller cannot be built or reconfigured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ConfigError {
    /// `dt` is not a positive finite number.
    BadTimeStep,
    /// `user_limit` is not a positive finite number.
    BadUserLimit,
    /// `rotation_length` is not a positive finite number.
    BadRotationLength,
    /// Inference parameters.
    Inference(InferenceError),
    /// Mode-selection parameters.
    Selection(SelectionError),
    /// Autonomy or ramp parameters.
    Blend(BlendError),
    /// The mode set, or the initial mode.
    Mode(ModeError),
    /// Goals or the initial state.
    Pose(PoseError),
    /// The kinematics model.
    Model(ModelError),
    /// The initial distribution.
    Distribution(DistributionError),
    /// The mode set's dimension count, the goals' space and the kinematics'
    /// space disagree, or the distribution's goal count is not the goal set's.
    Mismatch,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadTimeStep => f.write_str("dt must be a positive finite number"),
            Self::BadUserLimit => f.write_str("user_limit must be a positive finite number"),
            Self::BadRotationLength => {
                f.write_str("rotation_length must be a positive finite number (m per rad)")
            }
            Self::Inference(e) => write!(f, "inference: {e}"),
            Self::Selection(e) => write!(f, "mode selection: {e}"),
            Self::Blend(e) => write!(f, "shared control: {e}"),
            Self::Mode(e) => write!(f, "mode set: {e}"),
            Self::Pose(e) => write!(f, "goals or state: {e}"),
            Self::Model(e) => write!(f, "kinematics: {e}"),
            Self::Distribution(e) => write!(f, "goal distribution: {e}"),
            Self::Mismatch => f.write_str(
                "the mode set, the goals and the kinematics do not describe the same space",
            ),
        }
    }
}

impl core::error::Error for ConfigError {}

/// Why one tick's input was rejected. The controller's state is unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TickError {
    /// The user's command has a NaN or infinite component.
    NonFiniteCommand,
    /// The robot state is not acceptable.
    State(PoseError),
}

impl fmt::Display for TickError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFiniteCommand => f.write_str("the user command is NaN or infinite"),
            Self::State(e) => write!(f, "robot state: {e}"),
        }
    }
}

impl core::error::Error for TickError {}

/// Why the mode-selection scheme cannot be changed now. Nothing changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SchemeError {
    /// A sliced selection is under way: it was started under the current
    /// scheme and finishes under it.
    Selecting,
}

impl fmt::Display for SchemeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Selecting => f.write_str("a mode selection is under way"),
        }
    }
}

impl core::error::Error for SchemeError {}

/// What one tick produces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub struct TickOutput<R: Real> {
    /// The blended command `u_f` to send to the robot.
    pub command: Command<R>,
    /// The control mode the user should be in for the next tick.
    pub mode: u8,
    /// Whether this tick changed the mode.
    pub mode_changed: bool,
    /// `g*`, the most probable goal.
    pub goal: u8,
    /// The blending weight `alpha`.
    pub alpha: R,
    /// The goal distribution after this tick's update.
    pub distribution: GoalDistribution<R>,
}

/// The shared-control controller: call [`tick`](Self::tick) once per control
/// period.
///
/// ```
/// use intent_core::*;
/// use nalgebra::Vector2;
/// let goals = GoalSet::new(&[Pose::R2(Vector2::new(0.5, 0.3)), Pose::R2(Vector2::new(0.5, -0.3))]).unwrap();
/// let config = ControllerConfig::paper(Inference::paper_dnf(), SelectionScheme::Kl);
/// let start = Pose::R2(Vector2::new(0.0, 0.0));
/// let mut c = Controller::new(PointRobot { space: Space::R2 }, config, goals,
///                             ModeSet::singles(2).unwrap(), 0, &start).unwrap();
/// let mut u = Command::zeros();
/// u[0] = 0.2; // the user pushes along x, the only axis mode [1] reaches
/// let out = c.tick(&u, &start).unwrap();
/// assert_eq!(out.mode, 1);         // KL asks for the y axis: it separates the goals
/// assert!(out.mode_changed);
/// assert_eq!(out.command[0], 0.2); // no confidence yet, so no assistance
/// ```
#[derive(Debug, Clone)]
pub struct Controller<R: Real, K: Kinematics<R>> {
    kinematics: K,
    config: ControllerConfig<R>,
    goals: GoalSet<R>,
    modes: ModeSet,
    mode: u8,
    p: GoalDistribution<R>,
    ticks: u32,
    greedy_scale: [[R; MAX_DIMS]; MAX_GOALS],
    /// `None` when `rotation_length` is 1 (nothing to weigh).
    weights: Option<Command<R>>,
    job: Option<SelectionJob<R, K::State>>,
    /// The settled dimensions (read only when `stall_aware`).
    settle: SettleFilter<R>,
}

impl<R: Real, K: Kinematics<R>> Controller<R, K> {
    /// Builds a controller with a uniform goal distribution. `start` is the
    /// robot's state at the start of the task (GRD's normalisation uses it).
    pub fn new(
        kinematics: K,
        config: ControllerConfig<R>,
        goals: GoalSet<R>,
        modes: ModeSet,
        initial_mode: usize,
        start: &K::State,
    ) -> Result<Self, ConfigError> {
        let p = GoalDistribution::uniform(goals.len()).map_err(ConfigError::Distribution)?;
        Self::with_distribution(kinematics, config, goals, modes, initial_mode, start, p)
    }

    /// As [`new`](Self::new) with a given initial distribution.
    pub fn with_distribution(
        kinematics: K,
        config: ControllerConfig<R>,
        goals: GoalSet<R>,
        modes: ModeSet,
        initial_mode: usize,
        start: &K::State,
        p: GoalDistribution<R>,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        kinematics.check_model().map_err(ConfigError::Model)?;
        let space = kinematics.space();
        if goals.space() != space || modes.n_dims() != space.n_dims() || p.len() != goals.len() {
            return Err(ConfigError::Mismatch);
        }
        if initial_mode >= modes.len() {
            return Err(ConfigError::Mode(ModeError::ModeOutOfRange));
        }
        kinematics.validate(start).map_err(ConfigError::Pose)?;
        let mut greedy_scale = [[R::one(); MAX_DIMS]; MAX_GOALS];
        if config.selection.greedy_normalised {
            let pose = kinematics.pose(start);
            for (scale, g) in greedy_scale.iter_mut().zip(goals.poses()) {
                let d = pose.delta_to(g).map_err(ConfigError::Pose)?;
                for (s, k) in scale.iter_mut().zip(0..MAX_DIMS) {
                    let a = d[k].r_abs();
                    // A goal already reached along k pulls nothing there.
                    *s = if a > R::lit(1e-9) { a } else { R::one() };
                }
            }
        }
        Ok(Self {
            kinematics,
            config,
            goals,
            modes,
            mode: initial_mode as u8,
            p,
            ticks: 0,
            greedy_scale,
            weights: (config.rotation_length != R::one())
                .then(|| dimension_weights(space, config.rotation_length)),
            job: None,
            settle: SettleFilter::with_thresholds(
                config.user_limit,
                config.selection.settle_steps,
                config.selection.release_steps,
                config.selection.minor_share,
            ),
        })
    }

    /// One control tick: update `p` from the user's command `u_h` (clamped to
    /// the current mode's command set) at robot state `state`, blend, and
    /// every `select_every` ticks choose the mode for the next ones.
    pub fn tick(&mut self, u_h: &Command<R>, state: &K::State) -> Result<TickOutput<R>, TickError> {
        self.tick_inner(u_h, state, None::<&mut Serial>)
    }

    /// [`tick`](Self::tick) for a host: when the selection budget is
    /// unlimited (`selection_budget` 0), a selection this tick starts runs
    /// to the end through `projector` ([`SelectionJob::run_with`]), which
    /// may project its rollouts side by side or from a memo. The output is
    /// `tick`'s, bit for bit, for any projector that keeps the
    /// [`Projector`] contract; with a budget the projector is not used.
    pub fn tick_with<P: Projector<R, K>>(
        &mut self,
        u_h: &Command<R>,
        state: &K::State,
        projector: &mut P,
    ) -> Result<TickOutput<R>, TickError> {
        self.tick_inner(u_h, state, Some(projector))
    }

    fn tick_inner<P: Projector<R, K>>(
        &mut self,
        u_h: &Command<R>,
        state: &K::State,
        projector: Option<&mut P>,
    ) -> Result<TickOutput<R>, TickError> {
        if u_h.iter().any(|x| !x.r_is_finite()) {
            return Err(TickError::NonFiniteCommand);
        }
        self.kinematics.validate(state).map_err(TickError::State)?;
        let n_dims = self.modes.n_dims();
        let lim = self.config.user_limit;
        let active = self.modes.get(usize::from(self.mode));
        // The mode index is always valid; an impossible miss sends nothing.
        let mut u = active.map_or(Command::zeros(), |m| m.restrict(u_h));
        for x in u.iter_mut() {
            *x = x.r_max(-lim).r_min(lim);
        }

        let pose = self.kinematics.pose(state);
        let mut deltas = [Command::<R>::zeros(); MAX_GOALS];
        let n = self
            .goals
            .deltas_from(&pose, &mut deltas)
            .map_err(TickError::State)?;
        // Evidence and autonomy in the weighted (unit-consistent) space.
        let uw = match &self.weights {
            Some(w) => {
                for d in deltas.iter_mut().take(n) {
                    *d = weigh(d, w);
                }
                weigh(&u, w)
            }
            None => u,
        };
        let deltas = deltas.get(..n).unwrap_or(&[]);
        let ev = Evidence::gather(&uw, deltas, n_dims);
        self.p = self
            .config
            .inference
            .update_with(&self.p, &ev, self.config.dt);

        let (goal, p_star) = self.p.argmax();
        let alpha = self.config.ramp.alpha(p_star, n);
        let u_r = self.config.autonomy.command(goal, deltas, n_dims);
        let u_r = match &self.weights {
            Some(w) => unweigh(&u_r, w),
            None => u_r,
        };
        let command = blend(alpha, &u_r, &u);
        let stall_aware = self.config.selection.stall_aware;
        if stall_aware && let Some(m) = active {
            self.settle.observe(m, &u, &command);
        }

        // The tick's own index (the count before it): no subtraction, so no
        // overflow after 2^32 ticks (the count then wraps to 0 and the
        // cadence restarts there).
        let index = self.ticks;
        self.ticks = self.ticks.wrapping_add(1);
        let every = u32::from(self.config.select_every);
        if every > 0 && index.is_multiple_of(every) && self.job.is_none() {
            let job = SelectionJob::new(
                self.config.scheme,
                self.p,
                *state,
                usize::from(self.mode),
                SplitMix64::stream(self.config.sampling_seed, u64::from(self.ticks)),
            );
            self.job = Some(if stall_aware {
                self.settle.close_window(n_dims);
                job.among(self.settle.candidates(&self.modes))
            } else {
                job
            });
        }
        let mut mode_changed = false;
        if let Some(choice) = self.run_selection(projector) {
            let new = choice as u8;
            mode_changed = new != self.mode;
            self.mode = new;
        }
        Ok(TickOutput {
            command,
            mode: self.mode,
            mode_changed,
            goal: goal as u8,
            alpha,
            distribution: self.p,
        })
    }

    /// Advances a running selection by this tick's budget; the chosen mode
    /// when it completes.
    fn run_selection<P: Projector<R, K>>(&mut self, projector: Option<&mut P>) -> Option<usize> {
        // The job runs where it is kept: no copy of it on the stack.
        let job = self.job.as_mut()?;
        let ctx = SelectionContext {
            kinematics: &self.kinematics,
            goals: &self.goals,
            inference: &self.config.inference,
            dt: self.config.dt,
            params: &self.config.selection,
            modes: &self.modes,
            greedy_scale: &self.greedy_scale,
            weights: self.weights.as_ref(),
        };
        let budget = match self.config.selection_budget {
            0 => u32::MAX,
            b => b,
        };
        let done = match projector {
            Some(p) if budget == u32::MAX => Some(job.run_with(&ctx, p)),
            _ => job.run(&ctx, budget),
        };
        if done.is_some() {
            self.job = None;
        }
        done.map(|c| c.mode)
    }

    /// Whether a sliced mode selection is under way.
    pub fn selecting(&self) -> bool {
        self.job.is_some()
    }

    /// Whether the next tick runs mode selection: starts one (every
    /// `select_every` ticks) or continues a sliced one. Only such a tick
    /// reads the scheme, so two controllers in the same state whose
    /// configurations differ only in `scheme` tick alike until one of
    /// these ticks chooses differently (a host runs such conditions as one
    /// episode until then).
    pub fn selects_next(&self) -> bool {
        let every = u32::from(self.config.select_every);
        self.job.is_some() || (every > 0 && self.ticks.is_multiple_of(every))
    }

    /// Changes the mode-selection scheme, from the next selection on.
    /// Refused while a sliced selection is under way (it finishes under
    /// the scheme it started with); nothing changes then.
    pub fn set_scheme(&mut self, scheme: SelectionScheme) -> Result<(), SchemeError> {
        if self.job.is_some() {
            return Err(SchemeError::Selecting);
        }
        self.config.scheme = scheme;
        Ok(())
    }

    /// Sets the mode by hand (a user's manual switch). Out of range: rejected,
    /// nothing changes.
    pub fn set_mode(&mut self, mode: usize) -> Result<(), ModeError> {
        if mode >= self.modes.len() {
            return Err(ModeError::ModeOutOfRange);
        }
        self.mode = mode as u8;
        Ok(())
    }

    /// The user pressed the mode button: the next mode, cyclically. The
    /// dimensions of the mode left are settled (SPEC §12; read by
    /// stall-aware selection), and a selection under way is dropped, so the
    /// user's choice holds until the next one. Returns the new mode.
    pub fn request_switch(&mut self) -> usize {
        if let Some(m) = self.modes.get(usize::from(self.mode)) {
            self.settle.switch_away(m);
        }
        let next = (usize::from(self.mode) + 1) % self.modes.len().max(1);
        self.mode = next as u8;
        self.job = None;
        next
    }

    /// The settled dimensions, bit `k` for dimension `k` (always 0 unless
    /// selection is stall-aware or the mode button was pressed).
    pub fn settled(&self) -> u8 {
        self.settle.settled()
    }

    /// The current mode's index.
    pub fn mode(&self) -> usize {
        usize::from(self.mode)
    }

    /// The current goal distribution.
    pub fn distribution(&self) -> &GoalDistribution<R> {
        &self.p
    }

    /// The goal set.
    pub fn goals(&self) -> &GoalSet<R> {
        &self.goals
    }

    /// The mode set.
    pub fn modes(&self) -> &ModeSet {
        &self.modes
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig<R> {
        &self.config
    }

    /// The kinematics model.
    pub fn kinematics(&self) -> &K {
        &self.kinematics
    }

    /// Ticks since construction.
    pub fn ticks(&self) -> u32 {
        self.ticks
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{PointRobot, Pose, Space};
    use nalgebra::Vector2;

    fn controller() -> (Controller<f64, PointRobot>, Pose<f64>) {
        let goals = GoalSet::new(&[
            Pose::R2(Vector2::new(0.5, 0.3)),
            Pose::R2(Vector2::new(0.5, -0.3)),
        ])
        .unwrap();
        let start = Pose::R2(Vector2::new(0.0, 0.0));
        let c = Controller::new(
            PointRobot { space: Space::R2 },
            ControllerConfig::paper(Inference::paper_bayes(), SelectionScheme::Kl),
            goals,
            ModeSet::singles(2).unwrap(),
            0,
            &start,
        )
        .unwrap();
        (c, start)
    }

    #[test]
    fn rejected_tick_changes_nothing() {
        let (mut c, start) = controller();
        let before = c.clone();
        let mut u = Command::zeros();
        u[0] = f64::NAN;
        assert_eq!(c.tick(&u, &start), Err(TickError::NonFiniteCommand));
        let bad = Pose::R2(Vector2::new(f64::INFINITY, 0.0));
        assert_eq!(
            c.tick(&Command::zeros(), &bad),
            Err(TickError::State(PoseError::NonFinite))
        );
        let wrong = Pose::R3(nalgebra::Vector3::zeros());
        assert_eq!(
            c.tick(&Command::zeros(), &wrong),
            Err(TickError::State(PoseError::SpaceMismatch))
        );
        assert_eq!(c.distribution(), before.distribution());
        assert_eq!(c.ticks(), 0);
        assert_eq!(c.mode(), before.mode());
    }

    #[test]
    fn off_mode_components_are_dropped_and_clamped() {
        let (mut c, start) = controller();
        let mut u = Command::zeros();
        u[0] = 5.0; // clamped to 0.2
        u[1] = 1.0; // not in mode [1]
        let out = c.tick(&u, &start).unwrap();
        assert_eq!(out.alpha, 0.0);
        assert_eq!(out.command[0], 0.2);
        assert_eq!(out.command[1], 0.0);
    }

    #[test]
    fn assistance_engages_once_confident() {
        let (mut c, mut x) = controller();
        c.set_mode(1).unwrap();
        let mut u = Command::zeros();
        u[1] = 0.2; // toward goal 0 along y
        let mut engaged = false;
        for _ in 0..40 {
            c.set_mode(1).unwrap();
            let out = c.tick(&u, &x).unwrap();
            x = x.step(&out.command, 0.1);
            if out.alpha > 0.0 {
                assert_eq!(out.goal, 0);
                engaged = true;
            }
        }
        assert!(engaged);
        assert_eq!(c.set_mode(2), Err(ModeError::ModeOutOfRange));
    }

    #[test]
    fn sliced_selection_chooses_what_one_shot_does() {
        // Same inputs, with and without a per-tick budget: the sliced
        // controller applies each choice later, but every choice it makes
        // from a given snapshot is the one-shot choice; with selection every
        // 4 ticks and 40 projection steps per KL selection, a budget of 10
        // finishes each selection in exactly 4 ticks.
        let (mut one, start) = controller();
        let (mut sliced, _) = controller();
        let mut cfg = *sliced.config();
        cfg.selection_budget = 10;
        sliced = Controller::new(
            PointRobot { space: Space::R2 },
            cfg,
            sliced.goals().clone(),
            ModeSet::singles(2).unwrap(),
            0,
            &start,
        )
        .unwrap();
        let mut u = Command::zeros();
        u[0] = 0.2;
        let a = one.tick(&u, &start).unwrap();
        assert!(!one.selecting());
        let mut last = None;
        for t in 0..4 {
            let b = sliced.tick(&u, &start).unwrap();
            assert_eq!(sliced.selecting(), t < 3, "tick {t}");
            last = Some(b);
        }
        assert_eq!(last.unwrap().mode, a.mode);
        assert!(last.unwrap().mode_changed);
    }

    /// `controller`'s goals, modes and start, with `scheme` and a selection
    /// budget of `budget` projection steps a tick.
    fn controller_with(scheme: SelectionScheme, budget: u32) -> Controller<f64, PointRobot> {
        let (c, start) = controller();
        let mut cfg = *c.config();
        cfg.scheme = scheme;
        cfg.selection_budget = budget;
        Controller::new(
            PointRobot { space: Space::R2 },
            cfg,
            c.goals().clone(),
            ModeSet::singles(2).unwrap(),
            0,
            &start,
        )
        .unwrap()
    }

    #[test]
    fn a_changed_scheme_ticks_as_one_built_with_it() {
        // From the start, pushing along x: KL asks for y (mode 1), which
        // separates the goals (0.5, +-0.3); GRD keeps x (mode 0), the
        // larger pull toward both. A GRD controller switched to KL before
        // its first tick then ticks as the KL controller does, bit for bit.
        let (_, start) = controller();
        let mut grd = controller_with(SelectionScheme::Greedy, 0);
        let mut switched = controller_with(SelectionScheme::Greedy, 0);
        let mut kl = controller_with(SelectionScheme::Kl, 0);
        assert_eq!(switched.set_scheme(SelectionScheme::Kl), Ok(()));
        let mut u = Command::zeros();
        u[0] = 0.2;
        let g = grd.tick(&u, &start).unwrap();
        let mut x = start;
        for t in 0..12 {
            let k = kl.tick(&u, &x).unwrap();
            assert_eq!(switched.tick(&u, &x).unwrap(), k, "tick {t}");
            if t == 0 {
                assert_eq!((g.mode, k.mode), (0, 1));
            }
            x = x.step(&k.command, 0.1);
        }
    }

    #[test]
    fn selects_next_follows_the_cadence_and_a_sliced_selection() {
        let (mut c, start) = controller();
        let mut u = Command::zeros();
        u[0] = 0.2;
        // The paper's cadence: ticks 0, 4 and 8 select.
        for t in 0..9 {
            assert_eq!(c.selects_next(), t % 4 == 0, "tick {t}");
            c.tick(&u, &start).unwrap();
        }
        // With 10 projection steps a tick, a KL selection (40 steps) runs
        // over ticks 0 to 3 and the next over ticks 4 to 7: every tick
        // selects, and while one runs the scheme cannot change, and is kept.
        let mut sliced = controller_with(SelectionScheme::Kl, 10);
        for t in 0..6 {
            assert!(sliced.selects_next(), "tick {t}");
            sliced.tick(&u, &start).unwrap();
            if t < 3 {
                assert_eq!(
                    sliced.set_scheme(SelectionScheme::Greedy),
                    Err(SchemeError::Selecting)
                );
                assert_eq!(sliced.config().scheme, SelectionScheme::Kl);
            }
        }
    }

    /// Runs the paper's user toward goal 0 from `start` for `ticks` ticks;
    /// the final pose.
    fn drive(stall_aware: bool, start: Vector2<f64>, ticks: usize) -> (Pose<f64>, u8) {
        // Goal 0 straight ahead along y; goal 1 beside it along x. x is
        // already finished for a user who wants goal 0, but x is what
        // separates the goals, so KL asks for x.
        let goals = GoalSet::new(&[
            Pose::R2(Vector2::new(0.3, 0.5)),
            Pose::R2(Vector2::new(-0.3, 0.5)),
        ])
        .unwrap();
        let mut cfg = ControllerConfig::paper(Inference::paper_dnf(), SelectionScheme::Kl);
        cfg.selection.stall_aware = stall_aware;
        let mut x = Pose::R2(start);
        let mut c = Controller::new(
            PointRobot { space: Space::R2 },
            cfg,
            goals.clone(),
            ModeSet::singles(2).unwrap(),
            1,
            &x,
        )
        .unwrap();
        for _ in 0..ticks {
            let mode = c.modes().get(c.mode()).unwrap();
            let d = x.delta_to(&goals.poses()[0]).unwrap();
            let mut u = Command::zeros();
            for k in mode.dims() {
                u[k] = if d[k] >= 0.0 { 0.2 } else { -0.2 };
            }
            let out = c.tick(&u, &x).unwrap();
            x = x.step(&out.command, 0.1);
        }
        (x, c.settled())
    }

    #[test]
    fn stall_aware_selection_leaves_a_finished_mode() {
        // The paper's KL parks the user in x, where it oscillates about
        // x = 0.3 (+-0.02), and y keeps the one step of the first tick (in
        // the initial mode, before the first selection): SPEC §12's stall.
        let (stalled, none) = drive(false, Vector2::new(0.3, 0.0), 40);
        let Pose::R2(p) = stalled else { unreachable!() };
        assert!((p[1] - 0.02).abs() < 1e-12, "y moved: {p:?}");
        assert_eq!(none, 0);
        // Stall-aware: the oscillation settles x within a window, only y is
        // left to score, and the user walks to the goal's y.
        let (moved, settled) = drive(true, Vector2::new(0.3, 0.0), 40);
        let Pose::R2(q) = moved else { unreachable!() };
        assert!(q[1] > 0.45, "y did not progress: {q:?}");
        assert_eq!(settled & 0b01, 0b01);
    }

    #[test]
    fn the_mode_button_moves_on_and_settles_the_mode_left() {
        let (mut c, _) = controller();
        assert_eq!(c.mode(), 0);
        assert_eq!(c.request_switch(), 1);
        assert_eq!(c.settled(), 0b01);
        assert_eq!(c.request_switch(), 0);
        assert_eq!(c.settled(), 0b11);
    }

    #[test]
    fn the_tick_counter_wraps_without_overflow() {
        // 2^32 ticks are 49.7 days at 1 kHz: the count wraps, the tick whose
        // index is 2^32 - 1 runs (no `ticks - 1` underflow after the wrap),
        // and the next one has index 0 again.
        let (mut c, start) = controller();
        c.ticks = u32::MAX;
        let u = Command::zeros();
        assert!(c.tick(&u, &start).is_ok());
        assert_eq!(c.ticks(), 0);
        assert!(c.tick(&u, &start).is_ok());
        assert_eq!(c.ticks(), 1);
    }

    #[test]
    fn a_bad_arm_model_is_refused() {
        // A joint sign of 0.3 (not +-1), and a damping of 0.
        let goals = GoalSet::new(&[Pose::Se3 {
            position: nalgebra::Vector3::new(0.3, -0.3, 0.3),
            rotation: nalgebra::Matrix3::identity(),
        }])
        .unwrap();
        let q = crate::arm::Joints::<f64, 6>::from_iterator(
            [275.0f64, 167.0, 57.0, 241.0, 83.0, 75.0].map(f64::to_radians),
        );
        let cfg = ControllerConfig::paper(Inference::paper_dnf(), SelectionScheme::Kl);
        let modes = ModeSet::singles(6).unwrap();
        let mut arm = crate::arm::mico::<f64>();
        assert!(Controller::new(arm, cfg, goals.clone(), modes.clone(), 0, &q).is_ok());
        arm.links[1].sign = 0.3;
        let e = Controller::new(arm, cfg, goals.clone(), modes.clone(), 0, &q).unwrap_err();
        assert_eq!(e, ConfigError::Model(ModelError::BadParameter));
        let mut arm = crate::arm::mico::<f64>();
        arm.damping = 0.0;
        let e = Controller::new(arm, cfg, goals, modes, 0, &q).unwrap_err();
        assert_eq!(e, ConfigError::Model(ModelError::BadParameter));
    }

    #[test]
    fn bad_configs_are_named() {
        let goals = GoalSet::new(&[Pose::R2(Vector2::new(0.5, 0.3))]).unwrap();
        let start = Pose::R2(Vector2::zeros());
        let mut cfg = ControllerConfig::paper(Inference::paper_dnf(), SelectionScheme::Kl);
        cfg.ramp.rho2_ng = cfg.ramp.rho1_ng;
        let e = Controller::new(
            PointRobot { space: Space::R2 },
            cfg,
            goals.clone(),
            ModeSet::singles(2).unwrap(),
            0,
            &start,
        )
        .unwrap_err();
        assert_eq!(e, ConfigError::Blend(BlendError::BadRamp));
        let cfg = ControllerConfig::paper(Inference::paper_dnf(), SelectionScheme::Kl);
        let e = Controller::new(
            PointRobot { space: Space::R2 },
            cfg,
            goals,
            ModeSet::singles(3).unwrap(),
            0,
            &start,
        )
        .unwrap_err();
        assert_eq!(e, ConfigError::Mismatch);
    }
}
