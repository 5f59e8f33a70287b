//! Operational spaces, poses, the goal set, and the kinematics models that
//! forward projection and the controller integrate (SPEC §2, §3 "Rotations").
//!
//! Every space is described to the rest of the core by one operation: the
//! *task-space difference* `delta(x_r, x_g)`, a vector in `R^{n_k}` pointing
//! from the robot to the goal along each controllable dimension. Inference,
//! autonomy and the greedy baseline all work on it, so they are written once
//! for every space.

use crate::rotation::{exp_so3, log_so3, mul3, mul3_bt, orthonormalise};
use crate::{Command, MAX_DIMS, MAX_GOALS, Real, real::wrap_angle};
use core::fmt;
use nalgebra::{Matrix3, Vector2, Vector3};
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

/// Why a pose or goal set is rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PoseError {
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// Two poses of different spaces were combined.
    SpaceMismatch,
    /// The goal set is empty.
    NoGoals,
    /// More goals than [`MAX_GOALS`].
    TooManyGoals,
    /// A joint is outside its position limits.
    OutOfLimits,
    /// An SE(3) rotation matrix is not orthonormal with determinant +1
    /// (tolerance `1e-3` on every entry of `R R^T - I`).
    NotARotation,
}

impl fmt::Display for PoseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "a pose coordinate is NaN or infinite",
            Self::SpaceMismatch => "poses of different spaces were combined",
            Self::NoGoals => "the goal set is empty",
            Self::TooManyGoals => "more goals than the core's capacity (8)",
            Self::NotARotation => "an SE(3) orientation is not a rotation matrix",
            Self::OutOfLimits => "a joint is outside its position limits",
        })
    }
}

impl core::error::Error for PoseError {}

/// The operational space of a point robot (paper §V-B1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Space {
    /// Planar translation: dimensions x, y.
    R2,
    /// Spatial translation: x, y, z.
    R3,
    /// Planar rigid motion: x, y and heading (wrapped angle).
    Se2,
    /// Spatial rigid motion: x, y, z and world-frame rotation about x, y, z.
    Se3,
}

impl Space {
    /// Every space, in the paper's order.
    pub const ALL: [Space; 4] = [Space::R2, Space::R3, Space::Se2, Space::Se3];

    /// `n_k`, the number of controllable dimensions.
    pub const fn n_dims(self) -> usize {
        match self {
            Space::R2 => 2,
            Space::R3 | Space::Se2 => 3,
            Space::Se3 => 6,
        }
    }

    /// Number of translational dimensions (the first ones).
    pub const fn n_translational(self) -> usize {
        match self {
            Space::R2 | Space::Se2 => 2,
            Space::R3 | Space::Se3 => 3,
        }
    }

    /// The short lower-case name used in files and on command lines.
    pub const fn name(self) -> &'static str {
        match self {
            Space::R2 => "r2",
            Space::R3 => "r3",
            Space::Se2 => "se2",
            Space::Se3 => "se3",
        }
    }
}

impl fmt::Display for Space {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A pose in one of the four spaces. The variant *is* the space, so a pose
/// cannot carry an orientation its space does not have.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub enum Pose<R: Real> {
    /// A point in the plane.
    R2(Vector2<R>),
    /// A point in space.
    R3(Vector3<R>),
    /// A planar position and heading (radians, kept in `(-pi, pi]`).
    Se2 {
        /// Position.
        position: Vector2<R>,
        /// Heading.
        heading: R,
    },
    /// A spatial position and orientation (rotation matrix, body to world).
    Se3 {
        /// Position.
        position: Vector3<R>,
        /// Orientation.
        rotation: Matrix3<R>,
    },
}

impl<R: Real> Pose<R> {
    /// The space the pose lives in.
    pub fn space(&self) -> Space {
        match self {
            Pose::R2(_) => Space::R2,
            Pose::R3(_) => Space::R3,
            Pose::Se2 { .. } => Space::Se2,
            Pose::Se3 { .. } => Space::Se3,
        }
    }

    /// The origin of a space (identity orientation).
    pub fn origin(space: Space) -> Self {
        match space {
            Space::R2 => Pose::R2(Vector2::zeros()),
            Space::R3 => Pose::R3(Vector3::zeros()),
            Space::Se2 => Pose::Se2 {
                position: Vector2::zeros(),
                heading: R::zero(),
            },
            Space::Se3 => Pose::Se3 {
                position: Vector3::zeros(),
                rotation: Matrix3::identity(),
            },
        }
    }

    /// The translational part, padded with zeros to three components.
    pub fn position3(&self) -> Vector3<R> {
        match self {
            Pose::R2(p) | Pose::Se2 { position: p, .. } => Vector3::new(p[0], p[1], R::zero()),
            Pose::R3(p) | Pose::Se3 { position: p, .. } => *p,
        }
    }

    /// Checks that every coordinate is finite and an SE(3) rotation is a
    /// rotation.
    pub fn validate(&self) -> Result<(), PoseError> {
        let finite = |s: &[R]| s.iter().all(|x| x.r_is_finite());
        let ok = match self {
            Pose::R2(p) => finite(p.as_slice()),
            Pose::R3(p) => finite(p.as_slice()),
            Pose::Se2 { position, heading } => finite(position.as_slice()) && heading.r_is_finite(),
            Pose::Se3 { position, rotation } => {
                if !(finite(position.as_slice()) && finite(rotation.as_slice())) {
                    return Err(PoseError::NonFinite);
                }
                let rrt = mul3_bt(rotation, rotation);
                let tol = R::lit(1e-3);
                for i in 0..3 {
                    for j in 0..3 {
                        let id = if i == j { R::one() } else { R::zero() };
                        if (rrt[(i, j)] - id).r_abs() > tol {
                            return Err(PoseError::NotARotation);
                        }
                    }
                }
                if rotation.determinant() < R::zero() {
                    return Err(PoseError::NotARotation);
                }
                true
            }
        };
        if ok {
            Ok(())
        } else {
            Err(PoseError::NonFinite)
        }
    }

    /// The task-space difference from `self` (the robot) to `goal`, in
    /// `R^{n_k}` padded with zeros to [`MAX_DIMS`]:
    /// translation `x_g - x_r`; SE(2) heading `wrap(theta_g - theta_r)`;
    /// SE(3) rotation `log(R_g R_r^T)` (world-frame axis-angle, SPEC §3).
    ///
    /// ```
    /// use intent_core::Pose;
    /// use nalgebra::Vector2;
    /// let r = Pose::Se2 { position: Vector2::new(0.0, 0.0), heading: 3.0_f64 };
    /// let g = Pose::Se2 { position: Vector2::new(1.0, 2.0), heading: -3.0 };
    /// let d = r.delta_to(&g).unwrap();
    /// assert_eq!((d[0], d[1]), (1.0, 2.0));
    /// assert!((d[2] - (2.0 * core::f64::consts::PI - 6.0)).abs() < 1e-12); // the short way round
    /// ```
    pub fn delta_to(&self, goal: &Pose<R>) -> Result<Command<R>, PoseError> {
        let mut d = Command::<R>::zeros();
        match (self, goal) {
            (Pose::R2(r), Pose::R2(g)) => {
                position_delta::<R, 2>(g.as_slice(), r.as_slice(), &mut d)
            }
            (Pose::R3(r), Pose::R3(g)) => {
                position_delta::<R, 3>(g.as_slice(), r.as_slice(), &mut d)
            }
            (
                Pose::Se2 {
                    position: r,
                    heading: hr,
                },
                Pose::Se2 {
                    position: g,
                    heading: hg,
                },
            ) => se2_delta(g, *hg, r, *hr, &mut d),
            (
                Pose::Se3 {
                    position: r,
                    rotation: rr,
                },
                Pose::Se3 {
                    position: g,
                    rotation: rg,
                },
            ) => se3_delta(g, r, &log_so3(&mul3_bt(rg, rr)), &mut d),
            _ => return Err(PoseError::SpaceMismatch),
        }
        Ok(d)
    }

    /// One Euler step of the point-robot kinematics under velocity `u`
    /// (dimensions beyond `n_k` are ignored): `x <- x + u dt`; SE(2) heading
    /// wrapped; SE(3) `R <- exp([w] dt) R` with `w` in the world frame, then
    /// re-orthonormalised.
    pub fn step(&self, u: &Command<R>, dt: R) -> Pose<R> {
        self.step_held(&HeldCommand::new(u, dt))
    }

    /// [`step`](Self::step) under a command held for several periods, whose
    /// displacement `u dt` and rotation `exp([w] dt)` are computed once.
    pub fn step_held(&self, held: &HeldCommand<R>) -> Pose<R> {
        let d = &held.displacement;
        match self {
            Pose::R2(p) => Pose::R2(Vector2::new(p[0] + d[0], p[1] + d[1])),
            Pose::R3(p) => Pose::R3(Vector3::new(p[0] + d[0], p[1] + d[1], p[2] + d[2])),
            Pose::Se2 { position, heading } => Pose::Se2 {
                position: Vector2::new(position[0] + d[0], position[1] + d[1]),
                heading: wrap_angle(*heading + d[2]),
            },
            Pose::Se3 { position, rotation } => Pose::Se3 {
                position: Vector3::new(position[0] + d[0], position[1] + d[1], position[2] + d[2]),
                // No rotation leaves the orientation exactly as it was (and
                // lets forward projection reuse its log maps, see
                // `DeltaCache`).
                rotation: match &held.turn {
                    None => *rotation,
                    Some(e) => orthonormalise(&mul3(e, rotation)),
                },
            },
        }
    }
}

/// A velocity command held for one or more control periods, with what each
/// period applies computed once: the displacement `u dt` and, for SE(3), the
/// rotation `exp([w] dt)` (none when `w dt` is zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldCommand<R: Real> {
    u: Command<R>,
    dt: R,
    displacement: Command<R>,
    turn: Option<Matrix3<R>>,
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

/// The goal set `G`: 1..=[`MAX_GOALS`] finite poses of one space.
///
/// ```
/// use intent_core::{GoalSet, Pose, PoseError};
/// use nalgebra::Vector2;
/// let g = GoalSet::new(&[Pose::R2(Vector2::new(1.0_f32, 0.0)), Pose::R2(Vector2::new(0.0, 1.0))]).unwrap();
/// assert_eq!(g.len(), 2);
/// assert_eq!(GoalSet::<f32>::new(&[]).unwrap_err(), PoseError::NoGoals);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GoalSetWire<R>", into = "GoalSetWire<R>")]
#[serde(bound = "R: Real")]
pub struct GoalSet<R: Real> {
    goals: heapless::Vec<Pose<R>, MAX_GOALS>,
}

#[derive(Serialize, Deserialize)]
#[serde(bound = "R: Real")]
struct GoalSetWire<R: Real> {
    goals: heapless::Vec<Pose<R>, MAX_GOALS>,
}

impl<R: Real> TryFrom<GoalSetWire<R>> for GoalSet<R> {
    type Error = PoseError;
    fn try_from(w: GoalSetWire<R>) -> Result<Self, PoseError> {
        Self::new(&w.goals)
    }
}

impl<R: Real> From<GoalSet<R>> for GoalSetWire<R> {
    fn from(g: GoalSet<R>) -> Self {
        Self { goals: g.goals }
    }
}

impl<R: Real> GoalSet<R> {
    /// Validates and stores the goals.
    pub fn new(goals: &[Pose<R>]) -> Result<Self, PoseError> {
        let first = goals.first().ok_or(PoseError::NoGoals)?;
        if goals.len() > MAX_GOALS {
            return Err(PoseError::TooManyGoals);
        }
        let mut v = heapless::Vec::new();
        for g in goals {
            if g.space() != first.space() {
                return Err(PoseError::SpaceMismatch);
            }
            g.validate()?;
            v.push(*g).map_err(|_| PoseError::TooManyGoals)?;
        }
        Ok(Self { goals: v })
    }

    /// The space of every goal.
    pub fn space(&self) -> Space {
        self.goals.first().map_or(Space::R2, Pose::space)
    }

    /// `n_g`.
    pub fn len(&self) -> usize {
        self.goals.len()
    }

    /// Always false: a goal set has at least one goal.
    pub fn is_empty(&self) -> bool {
        self.goals.is_empty()
    }

    /// The goals in order.
    pub fn poses(&self) -> &[Pose<R>] {
        &self.goals
    }

    /// As [`deltas_from`](Self::deltas_from), reusing the SE(3) log maps of
    /// the previous call when the robot's orientation is bit for bit the
    /// same (as it is along a purely translational projection). It writes
    /// only the first `n_k` components of each slot (the rest keep what they
    /// hold: zeros in every caller's buffer); those are identical to
    /// `deltas_from`'s.
    pub(crate) fn deltas_from_cached(
        &self,
        robot: &Pose<R>,
        cache: &mut DeltaCache<R>,
        out: &mut [Command<R>; MAX_GOALS],
    ) -> Result<usize, PoseError> {
        // One match on the robot's space, then a plain loop over the goals
        // (the per-space arithmetic is `delta_to`'s, in the helpers below).
        let mismatch = Err(PoseError::SpaceMismatch);
        let n = self.goals.len();
        let goals = out.iter_mut().zip(self.goals.iter());
        match robot {
            Pose::R2(r) => {
                for (slot, g) in goals {
                    let Pose::R2(g) = g else { return mismatch };
                    position_delta::<R, 2>(g.as_slice(), r.as_slice(), slot);
                }
            }
            Pose::R3(r) => {
                for (slot, g) in goals {
                    let Pose::R3(g) = g else { return mismatch };
                    position_delta::<R, 3>(g.as_slice(), r.as_slice(), slot);
                }
            }
            Pose::Se2 {
                position: r,
                heading: hr,
            } => {
                for (slot, g) in goals {
                    let Pose::Se2 {
                        position: g,
                        heading: hg,
                    } = g
                    else {
                        return mismatch;
                    };
                    se2_delta(g, *hg, r, *hr, slot);
                }
            }
            Pose::Se3 { position, rotation } => {
                let logs = cache.logs_at(rotation, n, |logs| {
                    for (l, g) in logs.iter_mut().zip(self.goals.iter()) {
                        if let Pose::Se3 { rotation: gr, .. } = g {
                            *l = log_so3(&mul3_bt(gr, rotation));
                        }
                    }
                });
                for ((slot, g), w) in goals.zip(logs) {
                    let Pose::Se3 { position: gp, .. } = g else {
                        return mismatch;
                    };
                    se3_delta(gp, position, w, slot);
                }
            }
        }
        Ok(n)
    }

    /// The task-space differences from `robot` to every goal, written into
    /// `out` (which must hold [`MAX_GOALS`]); returns how many were written.
    pub fn deltas_from(
        &self,
        robot: &Pose<R>,
        out: &mut [Command<R>; MAX_GOALS],
    ) -> Result<usize, PoseError> {
        for (slot, g) in out.iter_mut().zip(self.goals.iter()) {
            *slot = robot.delta_to(g)?;
        }
        Ok(self.goals.len())
    }
}

/// `d_k = g_k - r_k` for the first `N` components.
#[inline]
fn position_delta<R: Real, const N: usize>(g: &[R], r: &[R], d: &mut Command<R>) {
    for ((dk, &gk), &rk) in d.iter_mut().zip(g).zip(r).take(N) {
        *dk = gk - rk;
    }
}

/// SE(2): the position difference, then the heading's, wrapped.
#[inline]
fn se2_delta<R: Real>(g: &Vector2<R>, hg: R, r: &Vector2<R>, hr: R, d: &mut Command<R>) {
    position_delta::<R, 2>(g.as_slice(), r.as_slice(), d);
    d[2] = wrap_angle(hg - hr);
}

/// SE(3): the position difference, then the log map `w` of the relative
/// rotation.
#[inline]
fn se3_delta<R: Real>(g: &Vector3<R>, r: &Vector3<R>, w: &Vector3<R>, d: &mut Command<R>) {
    position_delta::<R, 3>(g.as_slice(), r.as_slice(), d);
    for i in 0..3 {
        d[3 + i] = w[i];
    }
}

/// The SE(3) log maps of the last `GoalSet::deltas_from_cached` call and
/// the orientation they were computed at (a translation keeps the
/// orientation bit for bit, so a translational rollout computes them once).
/// Crate-private: it is only valid with the one goal set it was filled
/// from, which forward projection guarantees.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DeltaCache<R: Real> {
    rotation: Option<Matrix3<R>>,
    goals: usize,
    logs: [Vector3<R>; MAX_GOALS],
}

impl<R: Real> Default for DeltaCache<R> {
    fn default() -> Self {
        Self {
            rotation: None,
            goals: 0,
            logs: [Vector3::zeros(); MAX_GOALS],
        }
    }
}

impl<R: Real> DeltaCache<R> {
    /// The log maps at `rotation` for `goals` goals: the kept ones when they
    /// were computed there, otherwise `compute`d (and kept).
    fn logs_at(
        &mut self,
        rotation: &Matrix3<R>,
        goals: usize,
        compute: impl FnOnce(&mut [Vector3<R>; MAX_GOALS]),
    ) -> &[Vector3<R>] {
        let hit = self.goals == goals && self.rotation.is_some_and(|c| same_bits(&c, rotation));
        if !hit {
            compute(&mut self.logs);
            self.rotation = Some(*rotation);
            self.goals = goals;
        }
        self.logs.get(..goals.min(MAX_GOALS)).unwrap_or(&[])
    }
}

fn same_bits<R: Real>(a: &Matrix3<R>, b: &Matrix3<R>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_bits64() == y.to_bits64())
}

/// A kinematics model: how a velocity command in the task space moves the
/// robot, and where the robot is in the task space. The point robots
/// ([`PointRobot`]) and the arm are both kinematics models, so the controller
/// and forward projection are written once.
pub trait Kinematics<R: Real> {
    /// The robot's configuration (a pose for a point robot, joint angles for
    /// an arm).
    type State: Copy + fmt::Debug;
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
    fn validate(&self, state: &Pose<R>) -> Result<(), PoseError> {
        if state.space() != self.space {
            return Err(PoseError::SpaceMismatch);
        }
        state.validate()
    }
}

/// The weight of each task dimension in norms, dot products and pulls
/// (SPEC §11, units): 1 for a translational dimension, `rotation_length` (a
/// characteristic length, m/rad) for a rotational one, so that metres and
/// radians mix consistently. With `rotation_length = 1` every weight is 1
/// and weighting changes no bit (multiplying by 1 is exact).
///
/// ```
/// use intent_core::{Space, pose::dimension_weights};
/// let w = dimension_weights(Space::Se2, 0.1_f64);
/// assert_eq!(&w.as_slice()[..3], &[1.0, 1.0, 0.1]);
/// ```
pub fn dimension_weights<R: Real>(space: Space, rotation_length: R) -> Command<R> {
    let mut w = Command::repeat(R::one());
    for k in space.n_translational()..space.n_dims() {
        w[k] = rotation_length;
    }
    w
}

/// `v` with each component multiplied by its weight.
pub fn weigh<R: Real>(v: &Command<R>, w: &Command<R>) -> Command<R> {
    let mut out = *v;
    for (x, &wk) in out.iter_mut().zip(w.iter()) {
        *x *= wk;
    }
    out
}

/// `v` with each component divided by its weight (the inverse of [`weigh`]).
pub fn unweigh<R: Real>(v: &Command<R>, w: &Command<R>) -> Command<R> {
    let mut out = *v;
    for (x, &wk) in out.iter_mut().zip(w.iter()) {
        *x /= wk;
    }
    out
}

/// The Euclidean norm of the first `n` components.
pub fn norm_n<R: Real>(v: &Command<R>, n: usize) -> R {
    let mut s = R::zero();
    for k in 0..n.min(MAX_DIMS) {
        s += v[k] * v[k];
    }
    s.r_sqrt()
}

/// The dot product of the first `n` components.
pub fn dot_n<R: Real>(a: &Command<R>, b: &Command<R>, n: usize) -> R {
    let mut s = R::zero();
    for k in 0..n.min(MAX_DIMS) {
        s += a[k] * b[k];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn se3_step_then_delta_points_back() {
        let start = Pose::<f64>::Se3 {
            position: Vector3::new(0.1, 0.2, 0.3),
            rotation: Matrix3::identity(),
        };
        let mut u = Command::<f64>::zeros();
        u[5] = 0.5; // yaw rate
        u[0] = 0.2;
        let moved = start.step(&u, 1.0);
        // The delta from the moved pose back to the start is minus the motion.
        let d = moved.delta_to(&start).unwrap();
        assert!((d[0] + 0.2).abs() < 1e-15);
        assert!((d[5] + 0.5).abs() < 1e-12);
        assert!(d[3].abs() < 1e-12 && d[4].abs() < 1e-12);
    }

    #[test]
    fn cached_deltas_equal_fresh_ones_bit_for_bit() {
        let r = |w: [f64; 3]| exp_so3(&Vector3::new(w[0], w[1], w[2]));
        let goals = GoalSet::new(&[
            Pose::Se3 {
                position: Vector3::new(0.3, 0.1, 0.0),
                rotation: r([0.1, 0.2, 0.3]),
            },
            Pose::Se3 {
                position: Vector3::new(-0.2, 0.4, 0.1),
                rotation: r([2.0, -1.0, 0.5]),
            },
        ])
        .unwrap();
        let mut x = Pose::Se3 {
            position: Vector3::zeros(),
            rotation: r([0.0, 0.5, 0.0]),
        };
        let mut cache = DeltaCache::default();
        let (mut a, mut b) = ([Command::zeros(); MAX_GOALS], [Command::zeros(); MAX_GOALS]);
        // Translate (cache hits), then rotate (misses), then translate again.
        let mut moves = [Command::<f64>::zeros(); 3];
        moves[0][0] = 0.2;
        moves[1][4] = 0.3;
        moves[2][1] = -0.1;
        for u in moves.iter().flat_map(|u| core::iter::repeat_n(u, 4)) {
            goals.deltas_from_cached(&x, &mut cache, &mut a).unwrap();
            goals.deltas_from(&x, &mut b).unwrap();
            for (da, db) in a.iter().zip(&b) {
                for k in 0..MAX_DIMS {
                    assert_eq!(da[k].to_bits(), db[k].to_bits());
                }
            }
            x = x.step(u, 0.1);
        }
        // A translation leaves the orientation bit for bit unchanged.
        let before = x;
        let after = x.step(&moves[0], 0.1);
        match (before, after) {
            (Pose::Se3 { rotation: r0, .. }, Pose::Se3 { rotation: r1, .. }) => assert_eq!(r0, r1),
            _ => panic!("space changed"),
        }
    }

    #[test]
    fn mismatched_spaces_are_rejected() {
        let a = Pose::<f32>::origin(Space::R2);
        let b = Pose::<f32>::origin(Space::R3);
        assert_eq!(a.delta_to(&b), Err(PoseError::SpaceMismatch));
        assert_eq!(GoalSet::new(&[a, b]).unwrap_err(), PoseError::SpaceMismatch);
    }

    #[test]
    fn validate_rejects_bad_rotation_and_nan() {
        let bad = Pose::<f64>::Se3 {
            position: Vector3::zeros(),
            rotation: Matrix3::identity() * 2.0,
        };
        assert_eq!(bad.validate(), Err(PoseError::NotARotation));
        let mirror = Pose::<f64>::Se3 {
            position: Vector3::zeros(),
            rotation: Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        };
        assert_eq!(mirror.validate(), Err(PoseError::NotARotation));
        assert_eq!(
            Pose::R2(Vector2::new(f64::NAN, 0.0)).validate(),
            Err(PoseError::NonFinite)
        );
    }

    #[test]
    fn se2_heading_wraps() {
        let p = Pose::<f64>::Se2 {
            position: Vector2::zeros(),
            heading: 3.0,
        };
        let mut u = Command::zeros();
        u[2] = 1.0;
        match p.step(&u, 1.0) {
            Pose::Se2 { heading, .. } => {
                assert!((heading - (4.0 - 2.0 * core::f64::consts::PI)).abs() < 1e-12)
            }
            other => panic!("space changed: {other:?}"),
        }
    }
}
