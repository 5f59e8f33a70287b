//! Operational spaces and poses, and the task-space difference between two
//! poses (SPEC §2, §3 "Rotations").

use super::HeldCommand;
use crate::rotation::{log_so3, mul3, mul3_bt, orthonormalise};
use crate::{Command, Real, real::wrap_angle};
use core::fmt;
use nalgebra::{Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Why a pose or goal set is rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PoseError {
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// Two poses of different spaces were combined.
    SpaceMismatch,
    /// The goal set is empty.
    NoGoals,
    /// More goals than [`MAX_GOALS`](crate::MAX_GOALS).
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
    /// `R^{n_k}` padded with zeros to [`MAX_DIMS`](crate::MAX_DIMS):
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

/// `d_k = g_k - r_k` for the first `N` components.
#[inline]
pub(crate) fn position_delta<R: Real, const N: usize>(g: &[R], r: &[R], d: &mut Command<R>) {
    for ((dk, &gk), &rk) in d.iter_mut().zip(g).zip(r).take(N) {
        *dk = gk - rk;
    }
}

/// SE(2): the position difference, then the heading's, wrapped.
#[inline]
pub(crate) fn se2_delta<R: Real>(g: &Vector2<R>, hg: R, r: &Vector2<R>, hr: R, d: &mut Command<R>) {
    position_delta::<R, 2>(g.as_slice(), r.as_slice(), d);
    d[2] = wrap_angle(hg - hr);
}

/// SE(3): the position difference, then the log map `w` of the relative
/// rotation.
#[inline]
pub(crate) fn se3_delta<R: Real>(
    g: &Vector3<R>,
    r: &Vector3<R>,
    w: &Vector3<R>,
    d: &mut Command<R>,
) {
    position_delta::<R, 3>(g.as_slice(), r.as_slice(), d);
    for i in 0..3 {
        d[3 + i] = w[i];
    }
}
