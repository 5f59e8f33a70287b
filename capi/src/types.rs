//! The plain C structs of the API and their exact conversions to and from
//! the core's types.
//!
//! Every field a C caller fills is an integer or a float: enumerations and
//! flags travel as integers and are checked here (a value outside the
//! constants is `INTENT_STATUS_BAD_ENUM`), so no bit pattern a C program can
//! write is undefined behaviour on the Rust side. Fields of a variant that
//! is not selected (the Bayes parameters of a DNF configuration, say) are
//! ignored on input and hold the variant's documented defaults on output,
//! so a core value converted to C and back is the same value, bit for bit.

use crate::status::IntentStatus;
use crate::{INTENT_MAX_DIMS, INTENT_MAX_GOALS, INTENT_MAX_MODES};
use intent_core::link::LoopReport;
use intent_core::trace::{TraceHeader, TraceRobot, TraceState};
use intent_core::{
    AlphaRamp, Autonomy, BayesParams, Command, ConfigError, ControlMode, ControllerConfig,
    DnfParams, GoalSet, Inference, InformationMetric, Likelihood, MAX_DIMS, MAX_GOALS, MAX_MODES,
    ModeError, ModeSet, Pose, ProjectionCommands, Real, SelectionParams, SelectionScheme, Space,
    TickOutput,
};
use nalgebra::{Matrix3, Vector2, Vector3};

/// The spaces of a point robot (`IntentPose::space`). This and the other
/// enumerations below give the header its constants; fields hold the values
/// as `uint32_t`, so any integer a C caller writes is checked, not trusted.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentSpace {
    /// Planar translation: dimensions x, y.
    R2 = 0,
    /// Spatial translation: x, y, z.
    R3 = 1,
    /// Planar rigid motion: x, y, heading (rad).
    Se2 = 2,
    /// Spatial rigid motion: x, y, z and world-frame rotation about x, y, z.
    Se3 = 3,
}

/// The robot a controller drives (`IntentStart::robot`): a point robot in
/// one of the four spaces (the same values as `IntentSpace`) or the Kinova
/// MICO arm.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentRobot {
    /// Point robot in R2.
    R2 = 0,
    /// Point robot in R3.
    R3 = 1,
    /// Point robot in SE(2).
    Se2 = 2,
    /// Point robot in SE(3).
    Se3 = 3,
    /// The Kinova MICO: six joints, an SE(3) task space.
    Mico = 4,
}

/// Intent inference schemes (`IntentInference::kind`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentInferenceKind {
    /// Amnesic proximity confidence (`proximity_radius`).
    Proximity = 0,
    /// Amnesic directedness confidence.
    Directedness = 1,
    /// Recursive Bayes (`likelihood`, `likelihood_parameter`, `mix_uniform`).
    Bayes = 2,
    /// Dynamic neural field (`tau_moving`, `tau_idle`, `lambda`,
    /// `dnf_proximity`, `dnf_proximity_radius`).
    Dnf = 3,
}

/// Recursive Bayes user models (`IntentInference::likelihood`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentLikelihood {
    /// Gaussian on the heading error; `likelihood_parameter` is sigma (rad).
    AngleGaussian = 0,
    /// Boltzmann on the directedness; `likelihood_parameter` is beta.
    Boltzmann = 1,
}

/// Mode-selection schemes (`IntentConfig::scheme`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentScheme {
    /// GRD, the greedy baseline.
    Grd = 0,
    /// ENT, lowest mean projected entropy.
    Ent = 1,
    /// ENT as the authors' code computes it (highest entropy).
    EntMax = 2,
    /// KL, highest mean information gain.
    Kl = 3,
    /// HEU, the heuristic.
    Heu = 4,
    /// ADA: an information metric while uncertain, GRD once confident.
    Ada = 5,
}

/// The commands forward projection holds (`IntentSelection::projection`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentProjection {
    /// The vertices of each mode's command set (the paper).
    Vertices = 0,
    /// Sampled users (`kappa`, `samples_per_goal`, `sampled_horizon_steps`).
    SampledUser = 1,
}

/// ADA's information metric (`IntentSelection::adaptive_metric`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentMetric {
    /// ENT.
    Ent = 0,
    /// KL.
    Kl = 1,
    /// HEU.
    Heu = 2,
}

/// The kind of a robot state (`IntentState::kind`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentStateKind {
    /// A point robot's pose (`pose`).
    Pose = 0,
    /// The MICO's joint angles (`joints`, rad).
    Joints = 1,
}

/// A pose of a point robot or a goal. Which fields count depends on
/// `space`: R2 `position[0..2]`; R3 `position[0..3]`; SE(2)
/// `position[0..2]` and `heading` (rad); SE(3) `position[0..3]` and
/// `rotation` (body to world, row-major: `rotation[i][j]` is row `i`,
/// column `j`). The others are ignored on input and zero on output.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentPose<R> {
    /// An `IntentSpace` value.
    pub space: u32,
    /// Position (m).
    pub position: [R; 3],
    /// SE(2) heading (rad).
    pub heading: R,
    /// SE(3) rotation matrix, row-major.
    pub rotation: [[R; 3]; 3],
}

/// A robot state: a point robot's pose, or the MICO's joint angles.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentState<R> {
    /// An `IntentStateKind` value.
    pub kind: u32,
    /// The pose, when `kind` is `INTENT_STATE_KIND_POSE`.
    pub pose: IntentPose<R>,
    /// Joint angles (rad), when `kind` is `INTENT_STATE_KIND_JOINTS`.
    pub joints: [R; 6],
}

/// Intent inference: a scheme and the parameters of every scheme (only the
/// selected scheme's are read). `intent_config_default()` fills each with
/// its documented default.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentInference<R> {
    /// An `IntentInferenceKind` value.
    pub kind: u32,
    /// Proximity: the radius beyond which confidence is zero (m; default 1).
    pub proximity_radius: R,
    /// Bayes: an `IntentLikelihood` value (default the angle Gaussian).
    pub likelihood: u32,
    /// Bayes: sigma (rad) or beta (default pi/2, the authors' sigma).
    pub likelihood_parameter: R,
    /// Bayes: uniform mixing in `[0, 1)` (default 0.01).
    pub mix_uniform: R,
    /// DNF: time scale while the user moves (s; default 5).
    pub tau_moving: R,
    /// DNF: time scale while the command is zero (s; default 5).
    pub tau_idle: R,
    /// DNF: excitation gain (default 1).
    pub lambda: R,
    /// DNF: 1 adds the proximity term with `dnf_proximity_radius`, 0 not
    /// (default 0).
    pub dnf_proximity: u8,
    /// DNF: the proximity term's radius (m; default 1), when enabled.
    pub dnf_proximity_radius: R,
}

/// Mode-selection parameters (defaults: the paper's).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentSelection<R> {
    /// Each vertex component's magnitude in projection (default 0.2).
    pub v_lim: R,
    /// The projection horizon in control periods (default 10).
    pub horizon_steps: u16,
    /// HEU's long horizon in control periods (default 20).
    pub heuristic_long_steps: u16,
    /// HEU's weight `w` (default 0.5).
    pub heuristic_weight: R,
    /// Relative tolerance under which two scores tie (default 1e-3).
    pub tie_tolerance: R,
    /// GRD: 1 normalises each dimension's pull by the start distance (the
    /// authors' code), 0 uses it raw (the paper; default).
    pub greedy_normalised: u8,
    /// An `IntentProjection` value (default vertices).
    pub projection: u32,
    /// Sampled users: concentration of the direction noise (default 20).
    pub kappa: R,
    /// Sampled users: commands per goal, 1..=16 (default 5).
    pub samples_per_goal: u8,
    /// Sampled users: periods each command is held, 1..=1000 (default 40).
    pub sampled_horizon_steps: u16,
    /// ADA: an `IntentMetric` value (default KL).
    pub adaptive_metric: u32,
    /// ADA: greedy once `max p >= adaptive_confidence / n_goals` (default 1.2).
    pub adaptive_confidence: R,
    /// 1: stall-aware selection (score only the modes with an unsettled
    /// dimension, the schemes `<S>-S`); 0: the paper's (default).
    pub stall_aware: u8,
    /// Stall-aware: a window's commands on a dimension that net at most this
    /// many user steps are a small displacement (default 1).
    pub settle_steps: R,
    /// Stall-aware: a settled dimension is released once the robot moved
    /// more than this many user steps along it (default 2).
    pub release_steps: R,
    /// Stall-aware: a command component under this share of the tick's
    /// largest in the mode is no evidence, 0..=1 (default 0.5; 0 counts
    /// every component).
    pub minor_share: R,
}

/// Everything a controller is configured with. `intent_config_default()`
/// gives the paper's point-robot configuration with the DNF and KL.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentConfig<R> {
    /// Control period (s; default 0.1).
    pub dt: R,
    /// Intent inference.
    pub inference: IntentInference<R>,
    /// An `IntentScheme` value (default KL).
    pub scheme: u32,
    /// Mode-selection parameters.
    pub selection: IntentSelection<R>,
    /// Re-select the mode every this many ticks; 0 never (default 4).
    pub select_every: u16,
    /// Most projection steps of a selection per tick; 0 no limit (default 0).
    pub selection_budget: u32,
    /// 1 switches the autonomy's repellers on with gain `repeller_mu`, 0
    /// off (the paper's simulated autonomy; default).
    pub repellers: u8,
    /// The repellers' gain `mu`, when on (default 1000).
    pub repeller_mu: R,
    /// Cap on the autonomy command's norm (default 0.2).
    pub autonomy_speed_cap: R,
    /// Alpha ramp: `rho1 * n_goals` (default 1.2).
    pub rho1_ng: R,
    /// Alpha ramp: `rho2 * n_goals` (default 1.4).
    pub rho2_ng: R,
    /// Alpha ramp: the most the autonomy gets (default 0.7).
    pub rho3: R,
    /// Per-dimension limit on the user's command (default 0.2).
    pub user_limit: R,
    /// Metres per radian where rotations mix with translations (default 1).
    pub rotation_length: R,
    /// Seed of the sampled-user projection (default 0).
    pub sampling_seed: u64,
}

/// What one tick produces.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentOutput<R> {
    /// The blended command to send to the robot (zero beyond the space's
    /// dimensions).
    pub command: [R; INTENT_MAX_DIMS],
    /// The control mode the user should be in for the next tick.
    pub mode: u8,
    /// 1 when this tick changed the mode.
    pub mode_changed: u8,
    /// `g*`, the most probable goal.
    pub goal: u8,
    /// The number of goals: entries of `distribution` that count.
    pub n_goals: u8,
    /// The blending weight alpha.
    pub alpha: R,
    /// The goal distribution after this tick (zero beyond `n_goals`).
    pub distribution: [R; INTENT_MAX_GOALS],
}

/// A control loop's counters since reset (the link's report).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IntentLoopReport {
    /// Control periods in which a tick ran.
    pub ticks: u32,
    /// Frames answered with an error.
    pub rejected: u32,
    /// Ticks whose answer went out after their period had ended.
    pub deadline_misses: u32,
    /// The most timer counts one tick's work took.
    pub worst_tick_counts: u32,
    /// Timer counts per second.
    pub timer_hz: u32,
    /// Timer counts per 1 000 000 instructions.
    pub counts_per_mega_instruction: u32,
    /// The deepest the stack has reached (bytes).
    pub stack_high_water: u32,
}

fn flag(x: u8) -> Result<bool, IntentStatus> {
    match x {
        0 => Ok(false),
        1 => Ok(true),
        _ => Err(IntentStatus::BadEnum),
    }
}

/// A space from its C value.
pub fn space_of(x: u32) -> Result<Space, IntentStatus> {
    Space::ALL
        .into_iter()
        .find(|s| space_value(*s) == x)
        .ok_or(IntentStatus::BadEnum)
}

/// A space's C value.
pub fn space_value(s: Space) -> u32 {
    (match s {
        Space::R2 => IntentSpace::R2,
        Space::R3 => IntentSpace::R3,
        Space::Se2 => IntentSpace::Se2,
        Space::Se3 => IntentSpace::Se3,
    }) as u32
}

/// A robot from its C value.
pub fn robot_of(x: u32) -> Result<TraceRobot, IntentStatus> {
    if x == IntentRobot::Mico as u32 {
        Ok(TraceRobot::Mico)
    } else {
        space_of(x).map(TraceRobot::Point)
    }
}

/// A robot's C value.
pub fn robot_value(r: TraceRobot) -> u32 {
    match r {
        TraceRobot::Point(s) => space_value(s),
        TraceRobot::Mico => IntentRobot::Mico as u32,
    }
}

fn scheme_of(x: u32) -> Result<SelectionScheme, IntentStatus> {
    const ALL: [(IntentScheme, SelectionScheme); 6] = [
        (IntentScheme::Grd, SelectionScheme::Greedy),
        (IntentScheme::Ent, SelectionScheme::Entropy),
        (IntentScheme::EntMax, SelectionScheme::EntropyArgmax),
        (IntentScheme::Kl, SelectionScheme::Kl),
        (IntentScheme::Heu, SelectionScheme::Heuristic),
        (IntentScheme::Ada, SelectionScheme::Adaptive),
    ];
    ALL.iter()
        .find(|(c, _)| *c as u32 == x)
        .map(|(_, s)| *s)
        .ok_or(IntentStatus::BadEnum)
}

fn scheme_value(s: SelectionScheme) -> u32 {
    (match s {
        SelectionScheme::Greedy => IntentScheme::Grd,
        SelectionScheme::Entropy => IntentScheme::Ent,
        SelectionScheme::EntropyArgmax => IntentScheme::EntMax,
        SelectionScheme::Kl => IntentScheme::Kl,
        SelectionScheme::Heuristic => IntentScheme::Heu,
        SelectionScheme::Adaptive => IntentScheme::Ada,
    }) as u32
}

fn metric_of(x: u32) -> Result<InformationMetric, IntentStatus> {
    match x {
        0 => Ok(InformationMetric::Entropy),
        1 => Ok(InformationMetric::Kl),
        2 => Ok(InformationMetric::Heuristic),
        _ => Err(IntentStatus::BadEnum),
    }
}

fn metric_value(m: InformationMetric) -> u32 {
    (match m {
        InformationMetric::Entropy => IntentMetric::Ent,
        InformationMetric::Kl => IntentMetric::Kl,
        InformationMetric::Heuristic => IntentMetric::Heu,
    }) as u32
}

impl<R: Real> IntentPose<R> {
    /// The core pose (validated later, by whoever uses it).
    pub fn core_value(&self) -> Result<Pose<R>, IntentStatus> {
        let p = &self.position;
        let r = &self.rotation;
        Ok(match space_of(self.space)? {
            Space::R2 => Pose::R2(Vector2::new(p[0], p[1])),
            Space::R3 => Pose::R3(Vector3::new(p[0], p[1], p[2])),
            Space::Se2 => Pose::Se2 {
                position: Vector2::new(p[0], p[1]),
                heading: self.heading,
            },
            Space::Se3 => Pose::Se3 {
                position: Vector3::new(p[0], p[1], p[2]),
                rotation: Matrix3::new(
                    r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
                ),
            },
        })
    }

    /// The C form of a core pose.
    pub fn from_core(pose: &Pose<R>) -> Self {
        let mut c = Self {
            space: space_value(pose.space()),
            position: [R::zero(); 3],
            heading: R::zero(),
            rotation: [[R::zero(); 3]; 3],
        };
        match pose {
            Pose::R2(p) => c.position[..2].copy_from_slice(p.as_slice()),
            Pose::R3(p) => c.position.copy_from_slice(p.as_slice()),
            Pose::Se2 { position, heading } => {
                c.position[..2].copy_from_slice(position.as_slice());
                c.heading = *heading;
            }
            Pose::Se3 { position, rotation } => {
                c.position.copy_from_slice(position.as_slice());
                for (i, row) in c.rotation.iter_mut().enumerate() {
                    for (j, x) in row.iter_mut().enumerate() {
                        *x = rotation[(i, j)];
                    }
                }
            }
        }
        c
    }
}

impl<R: Real> IntentState<R> {
    /// The core's state.
    pub fn core_value(&self) -> Result<TraceState<R>, IntentStatus> {
        match self.kind {
            0 => self.pose.core_value().map(TraceState::Pose),
            1 => Ok(TraceState::Joints(self.joints)),
            _ => Err(IntentStatus::BadEnum),
        }
    }

    /// The C form of a core state.
    pub fn from_core(s: &TraceState<R>) -> Self {
        match s {
            TraceState::Pose(p) => Self {
                kind: IntentStateKind::Pose as u32,
                pose: IntentPose::from_core(p),
                joints: [R::zero(); 6],
            },
            TraceState::Joints(q) => Self {
                kind: IntentStateKind::Joints as u32,
                pose: IntentPose::from_core(&Pose::origin(Space::R2)),
                joints: *q,
            },
        }
    }
}

/// The defaults of every inference scheme's parameters, with `kind` set.
fn inference_defaults<R: Real>(kind: IntentInferenceKind) -> IntentInference<R> {
    IntentInference {
        kind: kind as u32,
        proximity_radius: R::one(),
        likelihood: IntentLikelihood::AngleGaussian as u32,
        likelihood_parameter: R::lit(core::f64::consts::FRAC_PI_2),
        mix_uniform: R::lit(0.01),
        tau_moving: R::lit(5.0),
        tau_idle: R::lit(5.0),
        lambda: R::one(),
        dnf_proximity: 0,
        dnf_proximity_radius: R::one(),
    }
}

impl<R: Real> IntentInference<R> {
    fn core_value(&self) -> Result<Inference<R>, IntentStatus> {
        Ok(match self.kind {
            0 => Inference::Proximity {
                radius: self.proximity_radius,
            },
            1 => Inference::Directedness,
            2 => Inference::Bayes(BayesParams {
                likelihood: match self.likelihood {
                    0 => Likelihood::AngleGaussian {
                        sigma: self.likelihood_parameter,
                    },
                    1 => Likelihood::Boltzmann {
                        beta: self.likelihood_parameter,
                    },
                    _ => return Err(IntentStatus::BadEnum),
                },
                mix_uniform: self.mix_uniform,
            }),
            3 => Inference::Dnf(DnfParams {
                tau_moving: self.tau_moving,
                tau_idle: self.tau_idle,
                lambda: self.lambda,
                proximity_radius: flag(self.dnf_proximity)?.then_some(self.dnf_proximity_radius),
            }),
            _ => return Err(IntentStatus::BadEnum),
        })
    }

    fn from_core(i: &Inference<R>) -> Self {
        match *i {
            Inference::Proximity { radius } => Self {
                proximity_radius: radius,
                ..inference_defaults(IntentInferenceKind::Proximity)
            },
            Inference::Directedness => inference_defaults(IntentInferenceKind::Directedness),
            Inference::Bayes(b) => {
                let (likelihood, parameter) = match b.likelihood {
                    Likelihood::AngleGaussian { sigma } => (IntentLikelihood::AngleGaussian, sigma),
                    Likelihood::Boltzmann { beta } => (IntentLikelihood::Boltzmann, beta),
                };
                Self {
                    likelihood: likelihood as u32,
                    likelihood_parameter: parameter,
                    mix_uniform: b.mix_uniform,
                    ..inference_defaults(IntentInferenceKind::Bayes)
                }
            }
            Inference::Dnf(d) => Self {
                tau_moving: d.tau_moving,
                tau_idle: d.tau_idle,
                lambda: d.lambda,
                dnf_proximity: u8::from(d.proximity_radius.is_some()),
                dnf_proximity_radius: d.proximity_radius.unwrap_or(R::one()),
                ..inference_defaults(IntentInferenceKind::Dnf)
            },
        }
    }
}

/// The sampled-user projection's defaults (the authors' scripts: kappa 20,
/// 5 samples per goal, 4 s at 0.1 s).
const SAMPLED_DEFAULTS: (f64, u8, u16) = (20.0, 5, 40);

impl<R: Real> IntentSelection<R> {
    fn core_value(&self) -> Result<SelectionParams<R>, IntentStatus> {
        Ok(SelectionParams {
            v_lim: self.v_lim,
            horizon_steps: self.horizon_steps,
            heuristic_long_steps: self.heuristic_long_steps,
            heuristic_weight: self.heuristic_weight,
            tie_tolerance: self.tie_tolerance,
            greedy_normalised: flag(self.greedy_normalised)?,
            projection: match self.projection {
                0 => ProjectionCommands::Vertices,
                1 => ProjectionCommands::SampledUser {
                    kappa: self.kappa,
                    samples_per_goal: self.samples_per_goal,
                    horizon_steps: self.sampled_horizon_steps,
                },
                _ => return Err(IntentStatus::BadEnum),
            },
            adaptive_metric: metric_of(self.adaptive_metric)?,
            adaptive_confidence: self.adaptive_confidence,
            stall_aware: flag(self.stall_aware)?,
            settle_steps: self.settle_steps,
            release_steps: self.release_steps,
            minor_share: self.minor_share,
        })
    }

    fn from_core(s: &SelectionParams<R>) -> Self {
        let (kind, kappa, samples, steps) = match s.projection {
            ProjectionCommands::Vertices => (
                IntentProjection::Vertices,
                R::lit(SAMPLED_DEFAULTS.0),
                SAMPLED_DEFAULTS.1,
                SAMPLED_DEFAULTS.2,
            ),
            ProjectionCommands::SampledUser {
                kappa,
                samples_per_goal,
                horizon_steps,
            } => (
                IntentProjection::SampledUser,
                kappa,
                samples_per_goal,
                horizon_steps,
            ),
        };
        Self {
            v_lim: s.v_lim,
            horizon_steps: s.horizon_steps,
            heuristic_long_steps: s.heuristic_long_steps,
            heuristic_weight: s.heuristic_weight,
            tie_tolerance: s.tie_tolerance,
            greedy_normalised: u8::from(s.greedy_normalised),
            projection: kind as u32,
            kappa,
            samples_per_goal: samples,
            sampled_horizon_steps: steps,
            adaptive_metric: metric_value(s.adaptive_metric),
            adaptive_confidence: s.adaptive_confidence,
            stall_aware: u8::from(s.stall_aware),
            settle_steps: s.settle_steps,
            release_steps: s.release_steps,
            minor_share: s.minor_share,
        }
    }
}

/// The repellers' default gain when a caller switches them on.
const REPELLER_DEFAULT: f64 = 1000.0;

impl<R: Real> IntentConfig<R> {
    /// The paper's point-robot configuration with the DNF and KL.
    pub fn paper() -> Self {
        Self::from_core(&ControllerConfig::paper(
            Inference::paper_dnf(),
            SelectionScheme::Kl,
        ))
    }

    /// The core's configuration (validated later, by the controller).
    pub fn core_value(&self) -> Result<ControllerConfig<R>, IntentStatus> {
        Ok(ControllerConfig {
            dt: self.dt,
            inference: self.inference.core_value()?,
            scheme: scheme_of(self.scheme)?,
            selection: self.selection.core_value()?,
            select_every: self.select_every,
            selection_budget: self.selection_budget,
            autonomy: Autonomy {
                repeller_mu: flag(self.repellers)?.then_some(self.repeller_mu),
                speed_cap: self.autonomy_speed_cap,
            },
            ramp: AlphaRamp {
                rho1_ng: self.rho1_ng,
                rho2_ng: self.rho2_ng,
                rho3: self.rho3,
            },
            user_limit: self.user_limit,
            rotation_length: self.rotation_length,
            sampling_seed: self.sampling_seed,
        })
    }

    /// The C form of a core configuration.
    pub fn from_core(c: &ControllerConfig<R>) -> Self {
        Self {
            dt: c.dt,
            inference: IntentInference::from_core(&c.inference),
            scheme: scheme_value(c.scheme),
            selection: IntentSelection::from_core(&c.selection),
            select_every: c.select_every,
            selection_budget: c.selection_budget,
            repellers: u8::from(c.autonomy.repeller_mu.is_some()),
            repeller_mu: c.autonomy.repeller_mu.unwrap_or(R::lit(REPELLER_DEFAULT)),
            autonomy_speed_cap: c.autonomy.speed_cap,
            rho1_ng: c.ramp.rho1_ng,
            rho2_ng: c.ramp.rho2_ng,
            rho3: c.ramp.rho3,
            user_limit: c.user_limit,
            rotation_length: c.rotation_length,
            sampling_seed: c.sampling_seed,
        }
    }
}

impl<R: Real> IntentOutput<R> {
    /// The C form of a tick's output.
    pub fn from_core(o: &TickOutput<R>) -> Self {
        let mut command = [R::zero(); MAX_DIMS];
        command.copy_from_slice(o.command.as_slice());
        let p = o.distribution.probabilities();
        let mut distribution = [R::zero(); MAX_GOALS];
        for (d, &x) in distribution.iter_mut().zip(p) {
            *d = x;
        }
        Self {
            command,
            mode: o.mode,
            mode_changed: u8::from(o.mode_changed),
            goal: o.goal,
            n_goals: p.len() as u8,
            alpha: o.alpha,
            distribution,
        }
    }

    /// The core's output (for encoding an output frame): the distribution
    /// goes through the core's validation, as on the wire.
    pub fn core_value(&self) -> Result<TickOutput<R>, IntentStatus> {
        let n = usize::from(self.n_goals);
        let p = self
            .distribution
            .get(..n)
            .ok_or(IntentStatus::ConfigDistributionTooManyGoals)?;
        let distribution = intent_core::GoalDistribution::from_probabilities(p)
            .map_err(|e| IntentStatus::from(ConfigError::Distribution(e)))?;
        Ok(TickOutput {
            command: Command::from_column_slice(&self.command),
            mode: self.mode,
            mode_changed: flag(self.mode_changed)?,
            goal: self.goal,
            alpha: self.alpha,
            distribution,
        })
    }
}

impl From<LoopReport> for IntentLoopReport {
    fn from(r: LoopReport) -> Self {
        Self {
            ticks: r.ticks,
            rejected: r.rejected,
            deadline_misses: r.deadline_misses,
            worst_tick_counts: r.worst_tick_counts,
            timer_hz: r.timer_hz,
            counts_per_mega_instruction: r.counts_per_mega_instruction,
            stack_high_water: r.stack_high_water,
        }
    }
}

impl From<IntentLoopReport> for LoopReport {
    fn from(r: IntentLoopReport) -> Self {
        Self {
            ticks: r.ticks,
            rejected: r.rejected,
            deadline_misses: r.deadline_misses,
            worst_tick_counts: r.worst_tick_counts,
            timer_hz: r.timer_hz,
            counts_per_mega_instruction: r.counts_per_mega_instruction,
            stack_high_water: r.stack_high_water,
        }
    }
}

/// A run's start: the robot, its configuration, goals, modes and start
/// state. It is what a link's start frame and a golden trace's header
/// carry, and what `intent_init_start()` builds a controller from.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentStart<R> {
    /// Identifies the run (echoed by the board's "started" answer).
    pub id: u16,
    /// An `IntentRobot` value.
    pub robot: u32,
    /// The controller's configuration.
    pub config: IntentConfig<R>,
    /// The number of goals (1..=`INTENT_MAX_GOALS`).
    pub n_goals: u8,
    /// The goals (SE(3) poses for the MICO).
    pub goals: [IntentPose<R>; INTENT_MAX_GOALS],
    /// The number of dimensions the modes are over (the robot's: 2 for R2,
    /// 3 for R3 and SE(2), 6 for SE(3) and the MICO).
    pub n_dims: u8,
    /// The number of modes (1..=`INTENT_MAX_MODES`).
    pub n_modes: u8,
    /// Each mode as a bit set: bit `k` is dimension `k`, counted from 0.
    pub modes: [u8; INTENT_MAX_MODES],
    /// The mode the run starts in.
    pub initial_mode: u8,
    /// The robot's state at the start.
    pub start: IntentState<R>,
    /// Ticks that follow (a trace's count; 0 on the link).
    pub ticks: u16,
}

impl<R: Real> IntentStart<R> {
    /// The core's header, every part validated by the core's constructors.
    pub fn core_value(&self) -> Result<TraceHeader<R>, IntentStatus> {
        let robot = robot_of(self.robot)?;
        let config = self.config.core_value()?;
        let n = usize::from(self.n_goals);
        if n > MAX_GOALS {
            return Err(IntentStatus::ConfigPoseTooManyGoals);
        }
        let mut poses = [Pose::origin(Space::R2); MAX_GOALS];
        for (p, c) in poses.iter_mut().zip(&self.goals[..n]) {
            *p = c.core_value()?;
        }
        let goals =
            GoalSet::new(&poses[..n]).map_err(|e| IntentStatus::from(ConfigError::Pose(e)))?;
        let modes = mode_set(
            usize::from(self.n_dims),
            &self.modes,
            usize::from(self.n_modes),
        )?;
        Ok(TraceHeader {
            id: self.id,
            robot,
            config,
            goals,
            modes,
            initial_mode: self.initial_mode,
            start: self.start.core_value()?,
            ticks: self.ticks,
        })
    }

    /// The C form of a core header.
    pub fn from_core(h: &TraceHeader<R>) -> Self {
        let mut goals = [IntentPose::from_core(&Pose::origin(Space::R2)); MAX_GOALS];
        for (c, p) in goals.iter_mut().zip(h.goals.poses()) {
            *c = IntentPose::from_core(p);
        }
        let mut modes = [0u8; MAX_MODES];
        for (c, m) in modes.iter_mut().zip(h.modes.modes()) {
            *c = m.bits();
        }
        Self {
            id: h.id,
            robot: robot_value(h.robot),
            config: IntentConfig::from_core(&h.config),
            n_goals: h.goals.len() as u8,
            goals,
            n_dims: h.modes.n_dims() as u8,
            n_modes: h.modes.len() as u8,
            modes,
            initial_mode: h.initial_mode,
            start: IntentState::from_core(&h.start),
            ticks: h.ticks,
        }
    }
}

/// A mode set from C bit sets, through the core's checks.
pub fn mode_set(n_dims: usize, bits: &[u8], n: usize) -> Result<ModeSet, IntentStatus> {
    let config = |e: ModeError| IntentStatus::from(ConfigError::Mode(e));
    if n > MAX_MODES {
        return Err(config(ModeError::TooManyModes));
    }
    let mut modes = [ControlMode::single(0).map_err(config)?; MAX_MODES];
    for (m, &b) in modes.iter_mut().zip(bits.iter().take(n)) {
        *m = ControlMode::from_bits(b).map_err(config)?;
    }
    ModeSet::new(n_dims, modes.get(..n).unwrap_or(&[])).map_err(config)
}
