//! Kinematics models: how a held velocity command moves the robot.

use super::{Pose, PoseError, Space};
use crate::rotation::exp_so3;
use crate::{Command, Real};
use core::fmt;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Why a kinematics model is rejected ([`Kinematics::check_model`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelError {
    /// A model parameter is NaN or infinite.
    NonFinite,
    /// A model parameter is out of its range (for an arm: a speed limit or
    /// the damping not positive, a joint sign not +-1, an empty range).
    BadParameter,
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "a kinematics parameter is NaN or infinite",
            Self::BadParameter => "a kinematics parameter is out of range",
        })
    }
}

impl core::error::Error for ModelError {}

/// A velocity command held for one or more control periods, with what each
/// period applies computed once: the displacement `u dt` and, for SE(3), the
/// rotation `exp([w] dt)` (none when `w dt` is zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldCommand<R: Real> {
    u: Command<R>,
    dt: R,
    /// `u dt` (read by [`Pose::step_held`], within this module).
    pub(super) displacement: Command<R>,
    /// `exp([w] dt)`, none when `w dt` is zero.
    pub(super) turn: Option<Matrix3<R>>,
}

impl<R: Real> HeldCommand<R> {
    /// The command `u`.
    pub fn u(&self) -> &Command<R> {
        &self.u
    }

    /// The period `dt`.
    pub fn dt(&self) -> R {
        self.dt
    }

    /// `exp([w] dt)`, none when `w dt` is zero (the lane-wise projection
    /// turns its lanes by it).
    #[cfg(feature = "lanes")]
    pub(crate) fn turn(&self) -> Option<&Matrix3<R>> {
        self.turn.as_ref()
    }

    /// Holds `u` for periods of `dt` (the fields are private so that the
    /// precomputed parts always match them).
    pub fn new(u: &Command<R>, dt: R) -> Self {
        let mut displacement = Command::zeros();
        for (d, &uk) in displacement.iter_mut().zip(u.iter()) {
            *d = uk * dt;
        }
        let w = Vector3::new(displacement[3], displacement[4], displacement[5]);
        Self {
            u: *u,
            dt,
            displacement,
            turn: (w != Vector3::zeros()).then(|| exp_so3(&w)),
        }
    }
}

/// A kinematics model: how a velocity command in the task space moves the
/// robot, and where the robot is in the task space. The point robots
/// ([`PointRobot`]) and the arm are both kinematics models, so the controller
/// and forward projection are written once.
pub trait Kinematics<R: Real> {
    /// The robot's configuration (a pose for a point robot, joint angles for
    /// an arm).
    type State: Copy + fmt::Debug + 'static;
    /// The task space, which goals must share.
    fn space(&self) -> Space;
    /// The robot's pose in the task space.
    fn pose(&self, state: &Self::State) -> Pose<R>;
    /// One control period: apply task-space velocity `u` for `dt` seconds.
    fn step(&self, state: &Self::State, u: &Command<R>, dt: R) -> Self::State;
    /// [`step`](Self::step) under a command held for several periods (as
    /// forward projection holds one), for models that can compute part of
    /// a step once per command; the same result as `step`.
    fn step_held(&self, state: &Self::State, held: &HeldCommand<R>) -> Self::State {
        self.step(state, held.u(), held.dt())
    }
    /// Whether a state is acceptable input (finite, within limits).
    fn validate(&self, state: &Self::State) -> Result<(), PoseError>;
    /// Whether the model itself is usable ([`Controller::new`] refuses one
    /// that is not). A point robot always is.
    ///
    /// [`Controller::new`]: crate::Controller::new
    fn check_model(&self) -> Result<(), ModelError> {
        Ok(())
    }
    /// The model as a [`PointRobot`], when it is one: its state is its
    /// pose and a step is [`Pose::step`]. A host keys cached rollouts on a
    /// point robot's pose, and projects them with code written for point
    /// robots; `None` (the default) for every other model.
    fn point_robot(&self) -> Option<PointRobot> {
        None
    }
    /// The model as a six-joint [`Arm`](crate::arm::Arm), when it is one:
    /// a host projects such an arm's rollouts with code written for it;
    /// `None` (the default) for every other model.
    fn six_joint_arm(&self) -> Option<&crate::arm::Arm<R, 6>> {
        None
    }
}

/// A point robot in one of the four spaces: the state is the pose itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PointRobot {
    /// The space it moves in.
    pub space: Space,
}

impl<R: Real> Kinematics<R> for PointRobot {
    type State = Pose<R>;
    fn space(&self) -> Space {
        self.space
    }
    fn pose(&self, state: &Pose<R>) -> Pose<R> {
        *state
    }
    fn step(&self, state: &Pose<R>, u: &Command<R>, dt: R) -> Pose<R> {
        state.step(u, dt)
    }
    fn step_held(&self, state: &Pose<R>, held: &HeldCommand<R>) -> Pose<R> {
        state.step_held(held)
    }
    fn point_robot(&self) -> Option<PointRobot> {
        Some(*self)
    }
    fn validate(&self, state: &Pose<R>) -> Result<(), PoseError> {
        if state.space() != self.space {
            return Err(PoseError::SpaceMismatch);
        }
        state.validate()
    }
}
