//! The goal set and the differences from the robot to every goal.

use super::{Pose, PoseError, Space, position_delta, se2_delta, se3_delta};
use crate::rotation::{log_so3, mul3_bt};
use crate::{Command, MAX_GOALS, Real};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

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
