//! Status codes: every typed error of the core as one distinct value, plus
//! the misuses only a C caller can make.
//!
//! The numbering is part of the ABI: a value never changes meaning. The
//! groups leave room to grow: 1-15 the C edge, 16-63 building a
//! controller, 64-79 a tick, 80-95 frames and the link.

use core::ffi::{CStr, c_char};
use intent_core::frame::FrameError;
use intent_core::link::LinkError;
use intent_core::{
    BlendError, ConfigError, DistributionError, InferenceError, ModeError, PoseError,
    SelectionError, TickError, pose::ModelError,
};

/// What a call did: `INTENT_STATUS_OK`, or why it changed nothing.
///
/// Each typed error of the Rust core has its own value (the group names
/// which operation refused: building a controller, a tick, a frame), so a
/// C program can act on the exact cause; `intent_status_str()` gives the
/// core's message for it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IntentStatus {
    /// Success.
    Ok = 0,
    /// A pointer argument is NULL.
    NullPointer = 1,
    /// A pointer argument is not aligned for its type (controller memory:
    /// `intent_controller_align()`).
    Misaligned = 2,
    /// A caller's buffer is smaller than the call needs (controller memory:
    /// `intent_controller_size()`; a frame's output buffer).
    BufferTooSmall = 3,
    /// The controller memory holds no controller of this precision: no
    /// init function has succeeded on it, or it belongs to the other
    /// precision's API.
    NotInitialised = 4,
    /// An enumeration or flag field holds a value outside its constants.
    BadEnum = 5,
    /// The status passed to a link function is not one a board sends in
    /// an error frame.
    NotALinkError = 6,
    /// `intent_set_mode`: the mode index is not in the mode set.
    ModeOutOfRange = 7,

    /// Build: `dt` is not a positive finite number.
    ConfigBadTimeStep = 16,
    /// Build: `user_limit` is not a positive finite number.
    ConfigBadUserLimit = 17,
    /// Build: `rotation_length` is not a positive finite number.
    ConfigBadRotationLength = 18,
    /// Build: an inference parameter is NaN or infinite.
    ConfigInferenceNonFinite = 19,
    /// Build: an inference parameter that must be positive is not.
    ConfigInferenceNotPositive = 20,
    /// Build: an inference parameter is outside its range.
    ConfigInferenceOutOfRange = 21,
    /// Build: a mode-selection parameter is NaN or infinite.
    ConfigSelectionNonFinite = 22,
    /// Build: the projection speed `v_lim` is not positive.
    ConfigSelectionBadSpeed = 23,
    /// Build: the horizons are not `1 <= horizon_steps <= heuristic_long_steps <= 1000`.
    ConfigSelectionBadHorizon = 24,
    /// Build: `heuristic_weight`, `tie_tolerance` or `minor_share` outside
    /// `[0, 1]`, or `adaptive_confidence`, `settle_steps` or `release_steps`
    /// negative.
    ConfigSelectionOutOfRange = 25,
    /// Build: the sampled-user projection's parameters are out of range.
    ConfigSelectionBadSampling = 26,
    /// Build: a shared-control parameter is NaN or infinite.
    ConfigBlendNonFinite = 27,
    /// Build: the alpha ramp is not `0 <= rho1 < rho2`, `0 <= rho3 <= 1`.
    ConfigBlendBadRamp = 28,
    /// Build: the autonomy's speed cap or repeller gain is not positive.
    ConfigBlendNotPositive = 29,
    /// Build: a control mode reaches no dimension.
    ConfigModeEmptyMode = 30,
    /// Build: a control mode names a dimension the space does not have.
    ConfigModeDimensionOutOfRange = 31,
    /// Build: the dimension count is not 1..=6.
    ConfigModeBadDimensionCount = 32,
    /// Build: the mode set is empty.
    ConfigModeNoModes = 33,
    /// Build: more than `INTENT_MAX_MODES` modes.
    ConfigModeTooManyModes = 34,
    /// Build: the modes do not cover every dimension.
    ConfigModeDoesNotCover = 35,
    /// Build: the initial mode is not in the mode set.
    ConfigModeModeOutOfRange = 36,
    /// Build: a goal or start coordinate is NaN or infinite.
    ConfigPoseNonFinite = 37,
    /// Build: goals of different spaces, or of another space than the robot's.
    ConfigPoseSpaceMismatch = 38,
    /// Build: no goals.
    ConfigPoseNoGoals = 39,
    /// Build: more than `INTENT_MAX_GOALS` goals.
    ConfigPoseTooManyGoals = 40,
    /// Build: a start joint is outside its limits.
    ConfigPoseOutOfLimits = 41,
    /// Build: an SE(3) rotation is not a rotation matrix.
    ConfigPoseNotARotation = 42,
    /// Build: a kinematics parameter is NaN or infinite.
    ConfigModelNonFinite = 43,
    /// Build: a kinematics parameter is out of range.
    ConfigModelBadParameter = 44,
    /// Build: the initial distribution is empty.
    ConfigDistributionEmpty = 45,
    /// Build: the initial distribution has too many goals.
    ConfigDistributionTooManyGoals = 46,
    /// Build: the initial distribution has a NaN or infinite entry.
    ConfigDistributionNonFinite = 47,
    /// Build: the initial distribution has a negative entry.
    ConfigDistributionNegative = 48,
    /// Build: the initial distribution has no mass.
    ConfigDistributionZeroMass = 49,
    /// Build: the mode set, the goals and the robot disagree on the space.
    ConfigMismatch = 50,

    /// Tick: the user's command has a NaN or infinite component.
    TickNonFiniteCommand = 64,
    /// Tick: a state coordinate is NaN or infinite.
    TickStateNonFinite = 65,
    /// Tick: the state is of another space (or kind) than the robot's.
    TickStateSpaceMismatch = 66,
    /// Tick: (not produced by a tick; kept for the one-to-one mapping).
    TickStateNoGoals = 67,
    /// Tick: (not produced by a tick; kept for the one-to-one mapping).
    TickStateTooManyGoals = 68,
    /// Tick: a joint is outside its limits.
    TickStateOutOfLimits = 69,
    /// Tick: the SE(3) rotation is not a rotation matrix.
    TickStateNotARotation = 70,

    /// Frame: COBS or postcard decoding failed (corrupt or truncated).
    FrameDecode = 80,
    /// Frame: the CRC does not match.
    FrameChecksum = 81,
    /// Frame: larger than its buffer.
    FrameTooLarge = 82,
    /// Link: a tick arrived before any start frame.
    LinkNotStarted = 83,
}

impl From<InferenceError> for IntentStatus {
    fn from(e: InferenceError) -> Self {
        match e {
            InferenceError::NonFinite => Self::ConfigInferenceNonFinite,
            InferenceError::NotPositive => Self::ConfigInferenceNotPositive,
            InferenceError::OutOfRange => Self::ConfigInferenceOutOfRange,
        }
    }
}

impl From<SelectionError> for IntentStatus {
    fn from(e: SelectionError) -> Self {
        match e {
            SelectionError::NonFinite => Self::ConfigSelectionNonFinite,
            SelectionError::BadSpeed => Self::ConfigSelectionBadSpeed,
            SelectionError::BadHorizon => Self::ConfigSelectionBadHorizon,
            SelectionError::OutOfRange => Self::ConfigSelectionOutOfRange,
            SelectionError::BadSampling => Self::ConfigSelectionBadSampling,
        }
    }
}

impl From<BlendError> for IntentStatus {
    fn from(e: BlendError) -> Self {
        match e {
            BlendError::NonFinite => Self::ConfigBlendNonFinite,
            BlendError::BadRamp => Self::ConfigBlendBadRamp,
            BlendError::NotPositive => Self::ConfigBlendNotPositive,
        }
    }
}

impl From<ModeError> for IntentStatus {
    fn from(e: ModeError) -> Self {
        match e {
            ModeError::EmptyMode => Self::ConfigModeEmptyMode,
            ModeError::DimensionOutOfRange => Self::ConfigModeDimensionOutOfRange,
            ModeError::BadDimensionCount => Self::ConfigModeBadDimensionCount,
            ModeError::NoModes => Self::ConfigModeNoModes,
            ModeError::TooManyModes => Self::ConfigModeTooManyModes,
            ModeError::DoesNotCover => Self::ConfigModeDoesNotCover,
            ModeError::ModeOutOfRange => Self::ConfigModeModeOutOfRange,
        }
    }
}

/// A pose error while building a controller.
fn config_pose(e: PoseError) -> IntentStatus {
    match e {
        PoseError::NonFinite => IntentStatus::ConfigPoseNonFinite,
        PoseError::SpaceMismatch => IntentStatus::ConfigPoseSpaceMismatch,
        PoseError::NoGoals => IntentStatus::ConfigPoseNoGoals,
        PoseError::TooManyGoals => IntentStatus::ConfigPoseTooManyGoals,
        PoseError::OutOfLimits => IntentStatus::ConfigPoseOutOfLimits,
        PoseError::NotARotation => IntentStatus::ConfigPoseNotARotation,
    }
}

/// A pose error of a tick's state.
fn tick_state(e: PoseError) -> IntentStatus {
    match e {
        PoseError::NonFinite => IntentStatus::TickStateNonFinite,
        PoseError::SpaceMismatch => IntentStatus::TickStateSpaceMismatch,
        PoseError::NoGoals => IntentStatus::TickStateNoGoals,
        PoseError::TooManyGoals => IntentStatus::TickStateTooManyGoals,
        PoseError::OutOfLimits => IntentStatus::TickStateOutOfLimits,
        PoseError::NotARotation => IntentStatus::TickStateNotARotation,
    }
}

impl From<ConfigError> for IntentStatus {
    fn from(e: ConfigError) -> Self {
        match e {
            ConfigError::BadTimeStep => Self::ConfigBadTimeStep,
            ConfigError::BadUserLimit => Self::ConfigBadUserLimit,
            ConfigError::BadRotationLength => Self::ConfigBadRotationLength,
            ConfigError::Inference(e) => e.into(),
            ConfigError::Selection(e) => e.into(),
            ConfigError::Blend(e) => e.into(),
            ConfigError::Mode(e) => e.into(),
            ConfigError::Pose(e) => config_pose(e),
            ConfigError::Model(ModelError::NonFinite) => Self::ConfigModelNonFinite,
            ConfigError::Model(ModelError::BadParameter) => Self::ConfigModelBadParameter,
            ConfigError::Distribution(e) => match e {
                DistributionError::Empty => Self::ConfigDistributionEmpty,
                DistributionError::TooManyGoals => Self::ConfigDistributionTooManyGoals,
                DistributionError::NonFinite => Self::ConfigDistributionNonFinite,
                DistributionError::Negative => Self::ConfigDistributionNegative,
                DistributionError::ZeroMass => Self::ConfigDistributionZeroMass,
            },
            ConfigError::Mismatch => Self::ConfigMismatch,
        }
    }
}

impl From<TickError> for IntentStatus {
    fn from(e: TickError) -> Self {
        match e {
            TickError::NonFiniteCommand => Self::TickNonFiniteCommand,
            TickError::State(e) => tick_state(e),
        }
    }
}

impl From<FrameError> for IntentStatus {
    fn from(e: FrameError) -> Self {
        match e {
            FrameError::Decode => Self::FrameDecode,
            FrameError::Checksum => Self::FrameChecksum,
            FrameError::TooLarge => Self::FrameTooLarge,
        }
    }
}

impl From<LinkError> for IntentStatus {
    fn from(e: LinkError) -> Self {
        match e {
            LinkError::Frame(e) => e.into(),
            LinkError::Config(e) => e.into(),
            LinkError::Tick(e) => e.into(),
            LinkError::NotStarted => Self::LinkNotStarted,
        }
    }
}

impl IntentStatus {
    /// Every status, in numeric order.
    ///
    /// cbindgen:ignore
    pub const ALL: [IntentStatus; 54] = {
        use IntentStatus::*;
        [
            Ok,
            NullPointer,
            Misaligned,
            BufferTooSmall,
            NotInitialised,
            BadEnum,
            NotALinkError,
            ModeOutOfRange,
            ConfigBadTimeStep,
            ConfigBadUserLimit,
            ConfigBadRotationLength,
            ConfigInferenceNonFinite,
            ConfigInferenceNotPositive,
            ConfigInferenceOutOfRange,
            ConfigSelectionNonFinite,
            ConfigSelectionBadSpeed,
            ConfigSelectionBadHorizon,
            ConfigSelectionOutOfRange,
            ConfigSelectionBadSampling,
            ConfigBlendNonFinite,
            ConfigBlendBadRamp,
            ConfigBlendNotPositive,
            ConfigModeEmptyMode,
            ConfigModeDimensionOutOfRange,
            ConfigModeBadDimensionCount,
            ConfigModeNoModes,
            ConfigModeTooManyModes,
            ConfigModeDoesNotCover,
            ConfigModeModeOutOfRange,
            ConfigPoseNonFinite,
            ConfigPoseSpaceMismatch,
            ConfigPoseNoGoals,
            ConfigPoseTooManyGoals,
            ConfigPoseOutOfLimits,
            ConfigPoseNotARotation,
            ConfigModelNonFinite,
            ConfigModelBadParameter,
            ConfigDistributionEmpty,
            ConfigDistributionTooManyGoals,
            ConfigDistributionNonFinite,
            ConfigDistributionNegative,
            ConfigDistributionZeroMass,
            ConfigMismatch,
            TickNonFiniteCommand,
            TickStateNonFinite,
            TickStateSpaceMismatch,
            TickStateNoGoals,
            TickStateTooManyGoals,
            TickStateOutOfLimits,
            TickStateNotARotation,
            FrameDecode,
            FrameChecksum,
            FrameTooLarge,
            LinkNotStarted,
        ]
    };

    /// The status of a C integer, if it is one.
    pub fn from_raw(raw: u32) -> Option<Self> {
        Self::ALL.iter().copied().find(|s| *s as u32 == raw)
    }

    /// The link error a board answers with for this status, if it is one.
    pub fn link_error(self) -> Option<LinkError> {
        use IntentStatus as S;
        let config = |e: ConfigError| Some(LinkError::Config(e));
        let pose = |e: PoseError| config(ConfigError::Pose(e));
        let tick = |e: PoseError| Some(LinkError::Tick(TickError::State(e)));
        match self {
            S::Ok
            | S::NullPointer
            | S::Misaligned
            | S::BufferTooSmall
            | S::NotInitialised
            | S::BadEnum
            | S::NotALinkError
            | S::ModeOutOfRange => None,
            S::ConfigBadTimeStep => config(ConfigError::BadTimeStep),
            S::ConfigBadUserLimit => config(ConfigError::BadUserLimit),
            S::ConfigBadRotationLength => config(ConfigError::BadRotationLength),
            S::ConfigInferenceNonFinite => {
                config(ConfigError::Inference(InferenceError::NonFinite))
            }
            S::ConfigInferenceNotPositive => {
                config(ConfigError::Inference(InferenceError::NotPositive))
            }
            S::ConfigInferenceOutOfRange => {
                config(ConfigError::Inference(InferenceError::OutOfRange))
            }
            S::ConfigSelectionNonFinite => {
                config(ConfigError::Selection(SelectionError::NonFinite))
            }
            S::ConfigSelectionBadSpeed => config(ConfigError::Selection(SelectionError::BadSpeed)),
            S::ConfigSelectionBadHorizon => {
                config(ConfigError::Selection(SelectionError::BadHorizon))
            }
            S::ConfigSelectionOutOfRange => {
                config(ConfigError::Selection(SelectionError::OutOfRange))
            }
            S::ConfigSelectionBadSampling => {
                config(ConfigError::Selection(SelectionError::BadSampling))
            }
            S::ConfigBlendNonFinite => config(ConfigError::Blend(BlendError::NonFinite)),
            S::ConfigBlendBadRamp => config(ConfigError::Blend(BlendError::BadRamp)),
            S::ConfigBlendNotPositive => config(ConfigError::Blend(BlendError::NotPositive)),
            S::ConfigModeEmptyMode => config(ConfigError::Mode(ModeError::EmptyMode)),
            S::ConfigModeDimensionOutOfRange => {
                config(ConfigError::Mode(ModeError::DimensionOutOfRange))
            }
            S::ConfigModeBadDimensionCount => {
                config(ConfigError::Mode(ModeError::BadDimensionCount))
            }
            S::ConfigModeNoModes => config(ConfigError::Mode(ModeError::NoModes)),
            S::ConfigModeTooManyModes => config(ConfigError::Mode(ModeError::TooManyModes)),
            S::ConfigModeDoesNotCover => config(ConfigError::Mode(ModeError::DoesNotCover)),
            S::ConfigModeModeOutOfRange => config(ConfigError::Mode(ModeError::ModeOutOfRange)),
            S::ConfigPoseNonFinite => pose(PoseError::NonFinite),
            S::ConfigPoseSpaceMismatch => pose(PoseError::SpaceMismatch),
            S::ConfigPoseNoGoals => pose(PoseError::NoGoals),
            S::ConfigPoseTooManyGoals => pose(PoseError::TooManyGoals),
            S::ConfigPoseOutOfLimits => pose(PoseError::OutOfLimits),
            S::ConfigPoseNotARotation => pose(PoseError::NotARotation),
            S::ConfigModelNonFinite => config(ConfigError::Model(ModelError::NonFinite)),
            S::ConfigModelBadParameter => config(ConfigError::Model(ModelError::BadParameter)),
            S::ConfigDistributionEmpty => {
                config(ConfigError::Distribution(DistributionError::Empty))
            }
            S::ConfigDistributionTooManyGoals => {
                config(ConfigError::Distribution(DistributionError::TooManyGoals))
            }
            S::ConfigDistributionNonFinite => {
                config(ConfigError::Distribution(DistributionError::NonFinite))
            }
            S::ConfigDistributionNegative => {
                config(ConfigError::Distribution(DistributionError::Negative))
            }
            S::ConfigDistributionZeroMass => {
                config(ConfigError::Distribution(DistributionError::ZeroMass))
            }
            S::ConfigMismatch => config(ConfigError::Mismatch),
            S::TickNonFiniteCommand => Some(LinkError::Tick(TickError::NonFiniteCommand)),
            S::TickStateNonFinite => tick(PoseError::NonFinite),
            S::TickStateSpaceMismatch => tick(PoseError::SpaceMismatch),
            S::TickStateNoGoals => tick(PoseError::NoGoals),
            S::TickStateTooManyGoals => tick(PoseError::TooManyGoals),
            S::TickStateOutOfLimits => tick(PoseError::OutOfLimits),
            S::TickStateNotARotation => tick(PoseError::NotARotation),
            S::FrameDecode => Some(LinkError::Frame(FrameError::Decode)),
            S::FrameChecksum => Some(LinkError::Frame(FrameError::Checksum)),
            S::FrameTooLarge => Some(LinkError::Frame(FrameError::TooLarge)),
            S::LinkNotStarted => Some(LinkError::NotStarted),
        }
    }

    /// The message: the core's own text for a core error (prefixed as the
    /// core's `Display` prefixes it), NUL-terminated.
    pub fn message(self) -> &'static CStr {
        use IntentStatus as S;
        match self {
            S::Ok => c"ok",
            S::NullPointer => c"a pointer argument is NULL",
            S::Misaligned => c"a pointer argument is not aligned for its type",
            S::BufferTooSmall => c"a buffer is smaller than the call needs",
            S::NotInitialised => {
                c"the controller memory holds no initialised controller of this precision"
            }
            S::BadEnum => c"an enumeration or flag field holds a value outside its constants",
            S::NotALinkError => c"the status is not one a board sends in an error frame",
            S::ModeOutOfRange => c"mode index is not in the mode set",
            S::ConfigBadTimeStep => c"dt must be a positive finite number",
            S::ConfigBadUserLimit => c"user_limit must be a positive finite number",
            S::ConfigBadRotationLength => {
                c"rotation_length must be a positive finite number (m per rad)"
            }
            S::ConfigInferenceNonFinite => c"inference: an inference parameter is NaN or infinite",
            S::ConfigInferenceNotPositive => {
                c"inference: an inference parameter that must be positive is not"
            }
            S::ConfigInferenceOutOfRange => {
                c"inference: an inference parameter is outside its range"
            }
            S::ConfigSelectionNonFinite => {
                c"mode selection: a mode-selection parameter is NaN or infinite"
            }
            S::ConfigSelectionBadSpeed => {
                c"mode selection: the projection speed v_lim must be positive"
            }
            S::ConfigSelectionBadHorizon => {
                c"mode selection: horizons need 1 <= horizon_steps <= heuristic_long_steps <= 1000"
            }
            S::ConfigSelectionOutOfRange => {
                c"mode selection: heuristic_weight, tie_tolerance, minor_share must lie in [0, 1]; adaptive_confidence, settle_steps, release_steps >= 0"
            }
            S::ConfigSelectionBadSampling => {
                c"mode selection: the sampled-user projection needs kappa > 0, 1..=16 samples per goal and 1..=1000 steps"
            }
            S::ConfigBlendNonFinite => {
                c"shared control: a shared-control parameter is NaN or infinite"
            }
            S::ConfigBlendBadRamp => {
                c"shared control: the alpha ramp needs 0 <= rho1 < rho2 and 0 <= rho3 <= 1"
            }
            S::ConfigBlendNotPositive => {
                c"shared control: the autonomy speed cap and repeller gain must be positive"
            }
            S::ConfigModeEmptyMode => c"mode set: a control mode must reach at least one dimension",
            S::ConfigModeDimensionOutOfRange => {
                c"mode set: a control mode names a dimension the space does not have"
            }
            S::ConfigModeBadDimensionCount => {
                c"mode set: the number of controllable dimensions must be 1..=6"
            }
            S::ConfigModeNoModes => c"mode set: a mode set needs at least one mode",
            S::ConfigModeTooManyModes => {
                c"mode set: more control modes than the core's capacity (16)"
            }
            S::ConfigModeDoesNotCover => {
                c"mode set: the union of the control modes does not cover every dimension"
            }
            S::ConfigModeModeOutOfRange => c"mode set: mode index is not in the mode set",
            S::ConfigPoseNonFinite => c"goals or state: a pose coordinate is NaN or infinite",
            S::ConfigPoseSpaceMismatch => {
                c"goals or state: poses of different spaces were combined"
            }
            S::ConfigPoseNoGoals => c"goals or state: the goal set is empty",
            S::ConfigPoseTooManyGoals => {
                c"goals or state: more goals than the core's capacity (8)"
            }
            S::ConfigPoseOutOfLimits => c"goals or state: a joint is outside its position limits",
            S::ConfigPoseNotARotation => {
                c"goals or state: an SE(3) orientation is not a rotation matrix"
            }
            S::ConfigModelNonFinite => c"kinematics: a kinematics parameter is NaN or infinite",
            S::ConfigModelBadParameter => c"kinematics: a kinematics parameter is out of range",
            S::ConfigDistributionEmpty => c"goal distribution: a goal distribution needs at least one goal",
            S::ConfigDistributionTooManyGoals => {
                c"goal distribution: more goals than the core's capacity"
            }
            S::ConfigDistributionNonFinite => c"goal distribution: a goal weight is NaN or infinite",
            S::ConfigDistributionNegative => c"goal distribution: a goal weight is negative",
            S::ConfigDistributionZeroMass => c"goal distribution: all goal weights are zero",
            S::ConfigMismatch => {
                c"the mode set, the goals and the kinematics do not describe the same space"
            }
            S::TickNonFiniteCommand => c"the user command is NaN or infinite",
            S::TickStateNonFinite => c"robot state: a pose coordinate is NaN or infinite",
            S::TickStateSpaceMismatch => c"robot state: poses of different spaces were combined",
            S::TickStateNoGoals => c"robot state: the goal set is empty",
            S::TickStateTooManyGoals => c"robot state: more goals than the core's capacity (8)",
            S::TickStateOutOfLimits => c"robot state: a joint is outside its position limits",
            S::TickStateNotARotation => {
                c"robot state: an SE(3) orientation is not a rotation matrix"
            }
            S::FrameDecode => c"frame: a frame is corrupt or truncated",
            S::FrameChecksum => c"frame: a frame fails its CRC check",
            S::FrameTooLarge => c"frame: a frame is larger than its buffer",
            S::LinkNotStarted => c"a tick arrived before any start frame",
        }
    }
}

/// The message of a status, as a static NUL-terminated string: for a core
/// error the core's own text. An unknown value gives "unknown status".
#[unsafe(no_mangle)]
pub extern "C" fn intent_status_str(status: u32) -> *const c_char {
    IntentStatus::from_raw(status).map_or(c"unknown status".as_ptr(), |s| s.message().as_ptr())
}
