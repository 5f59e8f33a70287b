//! Operational spaces, poses, the goal set, and the kinematics models that
//! forward projection and the controller integrate (SPEC §2, §3 "Rotations").
//!
//! Every space is described to the rest of the core by one operation: the
//! *task-space difference* `delta(x_r, x_g)`, a vector in `R^{n_k}` pointing
//! from the robot to the goal along each controllable dimension. Inference,
//! autonomy and the greedy baseline all work on it, so they are written once
//! for every space.
//!
//! One module per concept: [`Space`] and [`Pose`] with the difference
//! (`space`), the [`GoalSet`] (`goals`), the [`Kinematics`] models and the
//! [`HeldCommand`] they integrate (`kinematics`), and the dimension
//! weights and partial norms (`weights`).

mod goals;
mod kinematics;
mod space;
mod weights;

#[cfg(test)]
mod tests;

pub(crate) use goals::DeltaCache;
pub use goals::GoalSet;
pub use kinematics::{HeldCommand, Kinematics, ModelError, PointRobot};
pub use space::{Pose, PoseError, Space};
pub(crate) use space::{position_delta, se2_delta, se3_delta};
pub use weights::{dimension_weights, dot_n, norm_n, unweigh, weigh};
