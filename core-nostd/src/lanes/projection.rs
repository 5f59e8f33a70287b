//! Forward projection of point-robot rollouts, one rollout per lane.
//!
//! Each lane runs what [`Rollout::advance`] runs for its command: the goal
//! differences, the (weighted) evidence, the inference update with its
//! floored normalisation, and the kinematics step, with the scalar code's
//! operations in the scalar code's order (see the [module](super) docs for
//! the exactness contract). Where the scalar code branches on a lane's
//! values (a zero command, a goal the robot sits on, the floor, the
//! uniform fall-backs of the amnesic schemes, a failed normalisation) both
//! outcomes are computed and each lane selects its own.
//!
//! An SE(3) command with a rotational part changes the orientation every
//! period, so its rollout recomputes every goal's log map each period and
//! composes the orientation with the held turn (the lane-wise SO(3) code in
//! `rotation`); a translational one keeps the log maps of the start, as the
//! scalar code's cache does. Each window of up to 16 commands is ordered
//! translations first, so that few lane batches hold a rotating command; in
//! one that does, a translation's lane keeps its orientation bit for bit
//! (and so its log maps), and a batch of translations only never pays for
//! the rotations.
//!
//! In release builds every step is inlined into the caller, so that the
//! caller's target features (AVX2) reach all of it. In debug builds the
//! large steps (a batch, its periods, the evidence, the update, the
//! normalisation, the log maps) are kept out of line instead: unoptimised,
//! a frame holds every temporary of everything inlined into it, and the
//! whole projection in one frame overflows a test thread's 2 MiB stack.
//! The bits are the same either way (the kernels are exact under any
//! target features).
//!
//! One case leaves the lanes: a normalisation whose sum overflows (it
//! cannot with validated parameters and a finite scene, but the scalar code
//! handles it) is redone for that lane by the scalar update.

use super::rotation::{
    Mat3, log_so3 as lane_log_so3, mul3, mul3_bt as lane_mul3_bt, orthonormalise,
};
use super::{Vector, acos_clamped, exp, fabs, floor, fmax, fmin};
use crate::inference::{Evidence, Likelihood};
use crate::pose::{HeldCommand, Kinematics, norm_n, weigh};
use crate::real::pi;
use crate::rotation::{log_so3, mul3_bt};
use crate::selection::{Emit, Horizon, Rollout, SelectionContext};
use crate::{Command, GoalDistribution, Inference, MAX_DIMS, MAX_GOALS, PointRobot, Pose, Space};
use nalgebra::{Matrix3, Vector2, Vector3};

/// Projects rollout `i` holding `commands[i]` from `(p0, x0)` for
/// `horizon`, `V::LANES` rollouts at a time, and hands each finished
/// rollout to `emit` with its index `i` (once per command, in no fixed
/// order). Returns false, with nothing emitted, when this context is not
/// supported (the caller then projects them one by one): the kinematics,
/// the goals and `x0` in different spaces, or a goal count other than
/// `p0`'s.
///
/// This is the form a [`Projector`](crate::selection::Projector) hands
/// on; like [`project`], it is inlined into its caller.
#[inline(always)]
pub fn project_point<V: Vector>(
    ctx: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    commands: &[Command<f64>],
    emit: &mut Emit<'_, f64, Pose<f64>>,
) -> bool {
    project_with::<V>(ctx, p0, x0, horizon, commands, |i, end| {
        if i < commands.len() {
            emit(i, &Rollout::from_end(end.p, end.p_short, end.state));
        }
    })
}

/// Runs the lanes and hands each rollout's end to `emit` with its index.
/// False, with nothing emitted, when the scene is not supported.
#[inline(always)]
fn project_with<V: Vector>(
    ctx: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    commands: &[Command<f64>],
    mut emit: impl FnMut(usize, &Projected),
) -> bool {
    let Some(scene) = Scene::new(ctx, p0, x0) else {
        return false;
    };
    match x0.space() {
        Space::R2 => scene.run::<V, 2>(ctx, horizon, commands, &mut emit),
        Space::R3 | Space::Se2 => scene.run::<V, 3>(ctx, horizon, commands, &mut emit),
        Space::Se3 => scene.run::<V, 6>(ctx, horizon, commands, &mut emit),
    }
    true
}

/// The end of one rollout, as [`Rollout`] reads it back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projected {
    /// `p(t; u_h)` after the horizon.
    pub p: GoalDistribution<f64>,
    /// The distribution after the horizon's `short` periods.
    pub p_short: GoalDistribution<f64>,
    /// `x_r(t; u_h)`, the projected pose.
    pub state: Pose<f64>,
}

/// The rollouts of mode selection's forward projection for a point robot,
/// `V::LANES` at a time: `out[i]` is what the scalar rollout holding
/// `commands[i]` from `(p0, x0)` for `horizon` ends with, bit for bit
/// ([`project_scalar`] computes the same one rollout at a time). False,
/// with `out` untouched, when the lengths differ or the scene is not one
/// the lanes run (the kinematics, the goals and `x0` in different spaces,
/// or a goal count other than `p0`'s).
///
/// It is inlined into its caller, so that a caller compiled with wider
/// vector instructions (`#[target_feature(enable = "avx2")]` with
/// [`Lanes<4>`](super::Lanes), `"avx512f"` with `Lanes<8>`) runs the whole
/// projection with them, as the [module](super) docs describe.
#[inline(always)]
pub fn project<V: Vector>(
    ctx: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    commands: &[Command<f64>],
    out: &mut [Projected],
) -> bool {
    if commands.len() != out.len() {
        return false;
    }
    project_with::<V>(ctx, p0, x0, horizon, commands, |i, end| {
        if let Some(o) = out.get_mut(i) {
            *o = *end;
        }
    })
}

/// [`project`] one rollout at a time, with the scalar code (the reference
/// the lanes are compared with). Writes `min(commands.len(), out.len())`
/// rollouts.
pub fn project_scalar(
    ctx: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    commands: &[Command<f64>],
    out: &mut [Projected],
) {
    for (o, u) in out.iter_mut().zip(commands) {
        *o = scalar_rollout(ctx, p0, x0, horizon, u);
    }
}

/// The scalar rollout of `u`.
fn scalar_rollout(
    ctx: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    u: &Command<f64>,
) -> Projected {
    let r = Rollout::run(ctx, u, p0, x0, horizon);
    Projected {
        p: *r.p(),
        p_short: *r.p_short(),
        state: *r.state(),
    }
}

/// What every lane shares: the goals, the start, the parameters.
pub(super) struct Scene {
    space: Space,
    /// `n_g`.
    pub(super) n: usize,
    /// Goal positions (zero beyond the space's translational dimensions).
    goal_pos: [[f64; 3]; MAX_GOALS],
    /// SE(2) goal headings.
    goal_heading: [f64; MAX_GOALS],
    /// SE(3): the rotational part of each goal's difference at the start
    /// orientation, weighted as the evidence sees it. A translational
    /// command keeps the orientation bit for bit, so the scalar rollout's
    /// cache holds these for the whole horizon.
    goal_log: [[f64; 3]; MAX_GOALS],
    /// SE(3) goal orientations, row by row, for the log maps of a rotating
    /// rollout.
    goal_rot: [[[f64; 3]; 3]; MAX_GOALS],
    /// The start pose: translation, SE(2) heading, SE(3) orientation.
    x_pos: [f64; 3],
    x_heading: f64,
    x_rotation: Matrix3<f64>,
    weights: Option<Command<f64>>,
    /// `p(t_a)`.
    pub(super) p0: [f64; MAX_GOALS],
    /// `1 / n_g`, the uniform distribution's probability (a division the
    /// periods would otherwise repeat).
    uniform: f64,
    /// Whether [`GoalDistribution::from_weights_floored`] applies its floor.
    floor_ok: bool,
    floor: f64,
}

/// A lane's command as the rollout holds it.
pub(super) struct Held<V> {
    /// `u_h` as the evidence sees it (weighted when weights are given).
    seen: [V; MAX_DIMS],
    /// `||seen||` over the mode set's dimensions.
    seen_norm: V,
    /// `u dt`, the translational part and the SE(2) heading.
    displacement: [V; 3],
    /// SE(3): `exp([w] dt)`, set in a batch with rotating commands only.
    turn: Mat3<V>,
    /// Mask: the lane's command turns (`turn` applies).
    turning: V,
}

/// Where the lanes' rollouts end.
struct LaneEnd<V> {
    p: [V; MAX_GOALS],
    p_short: [V; MAX_GOALS],
    pos: [V; 3],
    heading: V,
    /// The SE(3) orientation of a rotating batch (a translation keeps the
    /// start's).
    rotation: Option<Mat3<V>>,
}

/// The most command indices a batch collects before it is run (a multiple
/// of the 4 and 8 lanes of the lane types; a batch of more is run in turn).
const MAX_BATCH: usize = 16;

/// The per-goal evidence of one period, lane by lane.
pub(super) struct LaneEvidence<V> {
    /// `cos theta_i`, meaningful where `has_cos` is set.
    cos: [V; MAX_GOALS],
    /// Mask: the scalar evidence has `Some(cos)`.
    has_cos: [V; MAX_GOALS],
    distance: [V; MAX_GOALS],
    /// Mask: the command is non-zero.
    moving: V,
}

impl<V: Vector> LaneEvidence<V> {
    /// No evidence yet: every goal's entry zero.
    pub(super) fn zeroed() -> Self {
        let zero = V::splat(0.0);
        Self {
            cos: [zero; MAX_GOALS],
            has_cos: [zero; MAX_GOALS],
            distance: [zero; MAX_GOALS],
            moving: zero,
        }
    }
}

impl Scene {
    fn new(
        ctx: &SelectionContext<'_, f64, PointRobot>,
        p0: &GoalDistribution<f64>,
        x0: &Pose<f64>,
    ) -> Option<Self> {
        if ctx.kinematics.space != x0.space() {
            return None;
        }
        Self::at(ctx, p0, x0)
    }

    /// The scene of a rollout that starts at pose `x0` (the state's pose,
    /// for a model other than a point robot): `None` unless the goals are
    /// in `x0`'s space and `p0` has one entry per goal.
    pub(super) fn at<K: Kinematics<f64>>(
        ctx: &SelectionContext<'_, f64, K>,
        p0: &GoalDistribution<f64>,
        x0: &Pose<f64>,
    ) -> Option<Self> {
        let space = x0.space();
        let n = ctx.goals.len();
        if ctx.goals.space() != space || p0.len() != n {
            return None;
        }
        let mut scene = Self {
            space,
            n,
            goal_pos: [[0.0; 3]; MAX_GOALS],
            goal_heading: [0.0; MAX_GOALS],
            goal_log: [[0.0; 3]; MAX_GOALS],
            goal_rot: [[[0.0; 3]; 3]; MAX_GOALS],
            x_pos: [0.0; 3],
            x_heading: 0.0,
            x_rotation: Matrix3::identity(),
            weights: ctx.weights.copied(),
            p0: [0.0; MAX_GOALS],
            uniform: 1.0 / n as f64,
            floor: ctx.inference.floor(),
            floor_ok: false,
        };
        // As in `from_weights_floored`.
        scene.floor_ok = scene.floor > 0.0 && scene.floor * (n as f64) < 1.0;
        for (d, &p) in scene.p0.iter_mut().zip(p0.probabilities()) {
            *d = p;
        }
        match x0 {
            Pose::R2(p) | Pose::Se2 { position: p, .. } => copy(&mut scene.x_pos, p.as_slice()),
            Pose::R3(p) | Pose::Se3 { position: p, .. } => copy(&mut scene.x_pos, p.as_slice()),
        }
        match x0 {
            Pose::Se2 { heading, .. } => scene.x_heading = *heading,
            Pose::Se3 { rotation, .. } => scene.x_rotation = *rotation,
            _ => {}
        }
        let slots = scene
            .goal_pos
            .iter_mut()
            .zip(scene.goal_heading.iter_mut())
            .zip(scene.goal_log.iter_mut())
            .zip(scene.goal_rot.iter_mut());
        for ((((pos, heading), log), rot), g) in slots.zip(ctx.goals.poses()) {
            match g {
                Pose::R2(p) => copy(pos, p.as_slice()),
                Pose::R3(p) => copy(pos, p.as_slice()),
                Pose::Se2 {
                    position,
                    heading: h,
                } => {
                    copy(pos, position.as_slice());
                    *heading = *h;
                }
                Pose::Se3 { position, rotation } => {
                    copy(pos, position.as_slice());
                    *rot = core::array::from_fn(|i| core::array::from_fn(|j| rotation[(i, j)]));
                    let w = log_so3(&mul3_bt(rotation, &scene.x_rotation));
                    copy(log, w.as_slice());
                    if let Some(wt) = &scene.weights {
                        for (l, &wk) in log.iter_mut().zip(wt.iter().skip(3)) {
                            *l *= wk;
                        }
                    }
                }
            }
        }
        Some(scene)
    }

    /// Every rollout, `V::LANES` at a time, each handed to `emit` with its
    /// index; `D` is the space's dimension count. In SE(3) each window of
    /// commands is ordered translations first, so that as few lane batches
    /// as possible hold a rotating command (whose batch turns its lanes and
    /// recomputes the log maps every period).
    #[inline(always)]
    fn run<V: Vector, const D: usize>(
        &self,
        ctx: &SelectionContext<'_, f64, PointRobot>,
        horizon: Horizon,
        commands: &[Command<f64>],
        emit: &mut impl FnMut(usize, &Projected),
    ) {
        let se3 = self.space == Space::Se3;
        // The batches are run from loops, not from a closure: a closure
        // holding a whole batch's projection is too big to be inlined, and
        // out of line it is compiled for the baseline target, losing the
        // caller's wider vector unit (measured: R2 30 % slower).
        let mut from = 0;
        loop {
            let (window, k) = next_window(commands, &mut from, ctx.dt, se3);
            let Some(indices) = window.get(..k).filter(|w| !w.is_empty()) else {
                break;
            };
            for lanes in indices.chunks(V::LANES.max(1)) {
                let mut turning = false;
                for &i in lanes {
                    turning |= se3 && commands.get(i).is_some_and(|u| turns(u, ctx.dt));
                }
                if turning {
                    self.batch::<V, 6, true>(ctx, horizon, commands, lanes, emit);
                } else {
                    self.batch::<V, D, false>(ctx, horizon, commands, lanes, emit);
                }
            }
        }
    }

    /// The rollouts of the commands at `lanes` (at most `V::LANES`), each
    /// handed to `emit`. `TURN` (SE(3), `D = 6`): some of them rotate.
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline(never))]
    fn batch<V: Vector, const D: usize, const TURN: bool>(
        &self,
        ctx: &SelectionContext<'_, f64, PointRobot>,
        horizon: Horizon,
        commands: &[Command<f64>],
        lanes: &[usize],
        emit: &mut impl FnMut(usize, &Projected),
    ) {
        let command = |l: usize| lanes.get(l).and_then(|&i| commands.get(i));
        // Lanes beyond the batch hold a copy of its first command; their
        // results are dropped.
        let Some(pad) = command(0) else {
            return;
        };
        let lane_command = |l: usize| command(l).unwrap_or(pad);
        let held = self.held::<V, _, TURN>(ctx, &lane_command);
        let end = self.advance::<V, D, TURN>(ctx, horizon, &held);
        for (l, &i) in lanes.iter().enumerate().take(V::LANES) {
            let p_l = GoalDistribution::from_lanes(lane_array(&end.p, l), self.n);
            let p_short_l = GoalDistribution::from_lanes(lane_array(&end.p_short, l), self.n);
            let x = |k: usize| end.pos.get(k).map_or(0.0, |v| v.lane(l));
            let state = match self.space {
                Space::R2 => Pose::R2(Vector2::new(x(0), x(1))),
                Space::R3 => Pose::R3(Vector3::new(x(0), x(1), x(2))),
                Space::Se2 => Pose::Se2 {
                    position: Vector2::new(x(0), x(1)),
                    heading: end.heading.lane(l),
                },
                Space::Se3 => Pose::Se3 {
                    position: Vector3::new(x(0), x(1), x(2)),
                    rotation: match &end.rotation {
                        Some(r) => {
                            let e = |i: usize, j: usize| r[i][j].lane(l);
                            Matrix3::new(
                                e(0, 0),
                                e(0, 1),
                                e(0, 2),
                                e(1, 0),
                                e(1, 1),
                                e(1, 2),
                                e(2, 0),
                                e(2, 1),
                                e(2, 2),
                            )
                        }
                        None => self.x_rotation,
                    },
                },
            };
            let end = Projected {
                p: p_l,
                p_short: p_short_l,
                state,
            };
            emit(i, &end);
        }
    }

    /// The lanes' commands as `Rollout::start` prepares them, with their
    /// turns (`HeldCommand`'s `exp([w] dt)`) when `TURN`.
    #[inline(always)]
    pub(super) fn held<'c, V: Vector, K: Kinematics<f64>, const TURN: bool>(
        &self,
        ctx: &SelectionContext<'_, f64, K>,
        command: &impl Fn(usize) -> &'c Command<f64>,
    ) -> Held<V> {
        let zero = V::splat(0.0);
        let mut held = Held {
            seen: [zero; MAX_DIMS],
            seen_norm: zero,
            displacement: [zero; 3],
            turn: [[zero; 3]; 3],
            turning: zero,
        };
        for l in 0..V::LANES {
            let u = command(l);
            let seen = match &self.weights {
                Some(w) => weigh(u, w),
                None => *u,
            };
            held.seen_norm = held
                .seen_norm
                .with_lane(l, norm_n(&seen, ctx.modes.n_dims()));
            for (s, &x) in held.seen.iter_mut().zip(seen.iter()) {
                *s = s.with_lane(l, x);
            }
            for (d, &uk) in held.displacement.iter_mut().zip(u.iter()) {
                *d = d.with_lane(l, uk * ctx.dt);
            }
            if TURN {
                // A translation's lane keeps its orientation (`turning`
                // clear); its `turn` is never applied.
                let h = HeldCommand::new(u, ctx.dt);
                if let Some(e) = h.turn() {
                    held.turning = held.turning.with_lane(l, f64::from_bits(u64::MAX));
                    for (i, row) in held.turn.iter_mut().enumerate() {
                        for (j, x) in row.iter_mut().enumerate() {
                            *x = x.with_lane(l, e[(i, j)]);
                        }
                    }
                }
            }
        }
        held
    }

    /// The horizon's periods: the final and the short distributions, the
    /// final translation, SE(2) heading and (when `TURN`) SE(3) orientation.
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline(never))]
    fn advance<V: Vector, const D: usize, const TURN: bool>(
        &self,
        ctx: &SelectionContext<'_, f64, PointRobot>,
        horizon: Horizon,
        held: &Held<V>,
    ) -> LaneEnd<V> {
        let mut p = self.p0.map(V::splat);
        let mut pos = self.x_pos.map(V::splat);
        let mut heading = V::splat(self.x_heading);
        let r0 = self.x_rotation;
        let mut rotation: Mat3<V> =
            core::array::from_fn(|i| core::array::from_fn(|j| V::splat(r0[(i, j)])));
        let mut logs = [[V::splat(0.0); 3]; MAX_GOALS];
        let mut ev = LaneEvidence::zeroed();
        let mut p_short = p;
        // `Rollout::advance` steps before it checks the horizon: a zero
        // `long` still runs one period, and a `short` it never reaches
        // keeps the start.
        for s in 1..=horizon.long.max(1) {
            // The first period is at the start orientation, whose log maps
            // the scene holds (the same bits: `logs_at` is `log_so3` lane
            // by lane).
            let turned = TURN && s > 1;
            if turned {
                self.logs_at(&rotation, &mut logs);
            }
            self.evidence::<V, D>(&pos, heading, turned.then_some(&logs), held, &mut ev);
            p = self.update(ctx, &p, &ev);
            for (x, &d) in pos.iter_mut().zip(held.displacement.iter()) {
                *x = *x + d;
            }
            if self.space == Space::Se2 {
                heading = wrap_angle(heading + held.displacement[2]);
            }
            if TURN {
                // `Pose::step_held`: a command without a turn leaves the
                // orientation as it is, bit for bit (and so its log maps,
                // which `logs_at` recomputes at it with the same bits).
                let turned = orthonormalise(&mul3(&held.turn, &rotation));
                for (row, new_row) in rotation.iter_mut().zip(&turned) {
                    for (x, &t) in row.iter_mut().zip(new_row) {
                        *x = held.turning.select(t, *x);
                    }
                }
            }
            if s == horizon.short {
                p_short = p;
            }
        }
        LaneEnd {
            p,
            p_short,
            pos,
            heading,
            rotation: TURN.then_some(rotation),
        }
    }

    /// Every goal's log map at the lanes' orientations (`log_so3` of the
    /// goal's orientation times the transpose of the lane's), weighted as
    /// the evidence sees it.
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline(never))]
    pub(super) fn logs_at<V: Vector>(&self, rotation: &Mat3<V>, logs: &mut [[V; 3]; MAX_GOALS]) {
        for (l, g) in logs.iter_mut().zip(&self.goal_rot).take(self.n) {
            *l = lane_log_so3(&lane_mul3_bt(g, rotation));
            if let Some(wt) = &self.weights {
                for (x, &wk) in l.iter_mut().zip(wt.iter().skip(3)) {
                    *x = *x * V::splat(wk);
                }
            }
        }
    }

    /// `GoalSet::deltas_from_cached`, `weigh` and
    /// `Evidence::gather_normed`, lane by lane, into `ev`: its first `n`
    /// goals and `moving` (the rest are never read). Written in place, not
    /// returned: an 800-byte value zeroed and copied out every period cost
    /// a twentieth of an R2 rollout's instructions.
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline(never))]
    pub(super) fn evidence<V: Vector, const D: usize>(
        &self,
        pos: &[V; 3],
        heading: V,
        logs: Option<&[[V; 3]; MAX_GOALS]>,
        held: &Held<V>,
        ev: &mut LaneEvidence<V>,
    ) {
        let zero = V::splat(0.0);
        let moving = held.seen_norm.simd_gt(zero);
        ev.moving = moving;
        let n_trans = match self.space {
            Space::R2 | Space::Se2 => 2,
            Space::R3 | Space::Se3 => 3,
        };
        let goals = self
            .goal_pos
            .iter()
            .zip(self.goal_heading.iter())
            .zip(self.goal_log.iter())
            .enumerate();
        let slots = ev
            .cos
            .iter_mut()
            .zip(ev.has_cos.iter_mut())
            .zip(ev.distance.iter_mut());
        for (((c, has), dist), (i, ((gp, &gh), gl))) in slots.zip(goals).take(self.n) {
            let mut delta = [zero; D];
            for ((d, &g), &x) in delta
                .iter_mut()
                .zip(gp.iter())
                .zip(pos.iter())
                .take(n_trans)
            {
                *d = V::splat(g) - x;
            }
            match self.space {
                Space::Se2 => {
                    if let Some(d) = delta.get_mut(2) {
                        *d = wrap_angle(V::splat(gh) - heading);
                    }
                }
                Space::Se3 => match logs.and_then(|l| l.get(i)) {
                    // A rotating rollout's, at its orientation now.
                    Some(lane_log) => {
                        for (d, &w) in delta.iter_mut().skip(3).zip(lane_log.iter()) {
                            *d = w;
                        }
                    }
                    // A translation's: the start's.
                    None => {
                        for (d, &w) in delta.iter_mut().skip(3).zip(gl.iter()) {
                            *d = V::splat(w);
                        }
                    }
                },
                Space::R2 | Space::R3 => {}
            }
            if let Some(w) = &self.weights {
                // The SE(3) rotational part is weighted already (once, at
                // the start, or in `logs_at`).
                let n_weighted = if self.space == Space::Se3 { 3 } else { D };
                for (d, &wk) in delta.iter_mut().zip(w.iter()).take(n_weighted) {
                    *d = *d * V::splat(wk);
                }
            }
            let mut sq = zero;
            let mut dot = zero;
            for (&vk, &uk) in delta.iter().zip(held.seen.iter()) {
                sq = sq + vk * vk;
                dot = dot + uk * vk;
            }
            let dn = sq.sqrt();
            *dist = dn;
            *has = moving & dn.simd_gt(zero);
            let v = dot / (held.seen_norm * dn);
            *c = fmin(fmax(v, V::splat(-1.0)), V::splat(1.0));
        }
    }

    /// `Inference::update_with`, lane by lane.
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline(never))]
    pub(super) fn update<V: Vector, K: Kinematics<f64>>(
        &self,
        ctx: &SelectionContext<'_, f64, K>,
        p: &[V; MAX_GOALS],
        ev: &LaneEvidence<V>,
    ) -> [V; MAX_GOALS] {
        let zero = V::splat(0.0);
        let one = V::splat(1.0);
        let half = V::splat(0.5);
        let n = self.n;
        let uniform = [V::splat(self.uniform); MAX_GOALS];
        let directedness = |i: usize| {
            let (c, has) = (at(&ev.cos, i), at(&ev.has_cos, i));
            has.select((one + c) * half, half)
        };
        let proximity =
            |i: usize, radius: f64| fmax(one - at(&ev.distance, i) / V::splat(radius), zero);
        let mut w = [zero; MAX_GOALS];
        // Lanes whose result is the uniform distribution, and lanes that
        // keep `p` (before the normalisation decides its own).
        let mut to_uniform = zero;
        let mut keep = zero;
        let mut mix = None;
        match *ctx.inference {
            Inference::Proximity { radius } => {
                let mut any_positive = zero;
                for (i, wi) in w.iter_mut().enumerate().take(n) {
                    *wi = proximity(i, radius);
                    any_positive = any_positive | wi.simd_gt(zero);
                }
                // The weights are never NaN (`fmax` with zero), so "not
                // positive" is "at most zero".
                to_uniform = !any_positive;
            }
            Inference::Directedness => {
                to_uniform = !ev.moving;
                for (i, wi) in w.iter_mut().enumerate().take(n) {
                    *wi = directedness(i);
                }
            }
            Inference::Bayes(b) => {
                keep = !ev.moving;
                for (i, (wi, &pi)) in w.iter_mut().zip(p.iter()).enumerate().take(n) {
                    let (c, has) = (at(&ev.cos, i), at(&ev.has_cos, i));
                    let l = match b.likelihood {
                        Likelihood::AngleGaussian { sigma } => {
                            let theta =
                                has.select(acos_clamped(c), V::splat(core::f64::consts::FRAC_PI_2));
                            exp(-(theta * theta) / V::splat(2.0 * sigma * sigma))
                        }
                        Likelihood::Boltzmann { beta } => {
                            let c = has.select(c, zero);
                            exp(V::splat(beta) * (c - one))
                        }
                    };
                    *wi = l * pi;
                }
                mix = Some(b.mix_uniform);
            }
            Inference::Dnf(d) => {
                let tau = ev
                    .moving
                    .select(V::splat(d.tau_moving), V::splat(d.tau_idle));
                let rest = V::splat(self.uniform);
                let lambda = V::splat(d.lambda);
                let dt = V::splat(ctx.dt);
                for (i, (wi, &pi)) in w.iter_mut().zip(p.iter()).enumerate().take(n) {
                    let mut xi = ev.moving.select(directedness(i), zero);
                    if let Some(radius) = d.proximity_radius {
                        xi = xi + proximity(i, radius);
                    }
                    let dp = (rest - pi) / tau + lambda * sigmoid(xi);
                    *wi = fmax(pi + dt * dp, zero);
                }
            }
        }
        let (mut q, failed, overflow) = self.floored(&w);
        if let Some(eps) = mix {
            // `GoalDistribution::mix_uniform`.
            if eps > 0.0 && eps <= 1.0 {
                let share = V::splat(eps / n as f64);
                let keep = V::splat(1.0 - eps);
                for x in q.iter_mut().take(n) {
                    *x = keep * *x + share;
                }
            }
        }
        let keep = keep | failed;
        let mut out = [zero; MAX_GOALS];
        for (((o, &qi), &pi), &ui) in out.iter_mut().zip(q.iter()).zip(p.iter()).zip(&uniform) {
            *o = to_uniform.select(ui, keep.select(pi, qi));
        }
        // `failed` and `overflow` exclude each other, so these are the
        // overflowing lanes that reach the normalisation.
        let rescue = overflow & !to_uniform & !keep;
        if rescue.any() {
            self.rescue(ctx, p, ev, rescue, &mut out);
        }
        out
    }

    /// `GoalDistribution::from_weights_floored` on the first `n` weights:
    /// the distribution, the mask of lanes where it fails, and the mask of
    /// lanes whose sum overflows (left to the scalar code).
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline(never))]
    fn floored<V: Vector>(&self, w: &[V; MAX_GOALS]) -> ([V; MAX_GOALS], V, V) {
        let zero = V::splat(0.0);
        let inf = V::splat(f64::INFINITY);
        let n = self.n;
        let mut failed = zero;
        let mut total = zero;
        for &wi in w.iter().take(n) {
            failed = failed | !fabs(wi).simd_lt(inf) | wi.simd_lt(zero);
            total = total + wi;
        }
        let overflow = !failed & !fabs(total).simd_lt(inf);
        // The total of finite non-negative weights is not NaN.
        let failed = failed | (!overflow & !total.simd_gt(zero));
        let mut x = [zero; MAX_GOALS];
        for (xi, &wi) in x.iter_mut().zip(w.iter()).take(n) {
            *xi = wi / total;
        }
        if self.floor_ok {
            // `apply_floor`. Adding +0 leaves every sum as it is (none is
            // -0 or NaN), so the masked sums are the scalar code's.
            let floor = V::splat(self.floor);
            let mut small = zero;
            let mut big = zero;
            for &xi in x.iter().take(n) {
                let below = xi.simd_lt(floor);
                small = small + below.select(floor, zero);
                big = big + below.select(zero, xi);
            }
            let apply = small.simd_gt(zero) & big.simd_gt(zero);
            let scale = (V::splat(1.0) - small) / big;
            for xi in x.iter_mut().take(n) {
                let floored = xi.simd_lt(floor).select(floor, *xi * scale);
                *xi = apply.select(floored, *xi);
            }
        }
        (x, failed, overflow)
    }

    /// The scalar update for the lanes of `mask`.
    #[cold]
    fn rescue<V: Vector, K: Kinematics<f64>>(
        &self,
        ctx: &SelectionContext<'_, f64, K>,
        p: &[V; MAX_GOALS],
        ev: &LaneEvidence<V>,
        mask: V,
        out: &mut [V; MAX_GOALS],
    ) {
        for l in 0..V::LANES {
            if mask.lane(l).to_bits() == 0 {
                continue;
            }
            let prior = GoalDistribution::from_lanes(lane_array(p, l), self.n);
            let mut scalar = Evidence {
                cos: [None; MAX_GOALS],
                distance: lane_array(&ev.distance, l),
                n_goals: self.n,
                moving: ev.moving.lane(l).to_bits() != 0,
            };
            for ((c, v), has) in scalar.cos.iter_mut().zip(&ev.cos).zip(&ev.has_cos) {
                if has.lane(l).to_bits() != 0 {
                    *c = Some(v.lane(l));
                }
            }
            let q = ctx.inference.update_with(&prior, &scalar, ctx.dt);
            for (o, &x) in out.iter_mut().zip(q.probabilities()) {
                *o = o.with_lane(l, x);
            }
        }
    }
}

/// The indices of the next [`MAX_BATCH`] commands from `*from` on (and
/// how many), translations first in SE(3) (`se3`), with `*from` moved past
/// them.
#[inline(always)]
fn next_window(
    commands: &[Command<f64>],
    from: &mut usize,
    dt: f64,
    se3: bool,
) -> ([usize; MAX_BATCH], usize) {
    let mut window = [0usize; MAX_BATCH];
    let mut k = 0;
    let start = *from;
    let end = commands.len().min(start.saturating_add(MAX_BATCH));
    // Two passes over the window: the commands that do not turn, then
    // those that do.
    for second in [false, true] {
        for i in start..end {
            let rotating = se3 && commands.get(i).is_some_and(|u| turns(u, dt));
            if rotating == second
                && let Some(w) = window.get_mut(k)
            {
                *w = i;
                k += 1;
            }
        }
    }
    *from = end;
    (window, k)
}

/// Whether `HeldCommand::new` gives `u` a rotation (`turn` is set unless
/// `w dt` is zero).
#[inline(always)]
fn turns(u: &Command<f64>, dt: f64) -> bool {
    u[3] * dt != 0.0 || u[4] * dt != 0.0 || u[5] * dt != 0.0
}

/// `real::wrap_angle`, lane by lane. Its last resort (the remainder in
/// `f64`) is, for `f64`, the remainder it has already taken, which then
/// was outside the range too: so that resort always ends at `pi`.
#[inline(always)]
pub(super) fn wrap_angle<V: Vector>(a: V) -> V {
    let p = V::splat(pi::<f64>());
    let two_pi = p + p;
    let finite = fabs(a).simd_lt(V::splat(f64::INFINITY));
    let inside = a.simd_gt(-p) & p.simd_ge(a);
    let mut w = a - two_pi * floor((a + p) / two_pi);
    w = (-p).simd_ge(w).select(w + two_pi, w);
    w = w.simd_gt(p).select(w - two_pi, w);
    let w_inside = w.simd_gt(-p) & p.simd_ge(w);
    let wrapped = w_inside.select(w, p);
    finite.select(inside.select(a, wrapped), a)
}

/// `inference::sigmoid`, lane by lane.
#[inline(always)]
fn sigmoid<V: Vector>(x: V) -> V {
    let one = V::splat(1.0);
    one / (one + exp(-x)) - V::splat(0.5)
}

/// Entry `i` (zero beyond the array).
#[inline(always)]
fn at<V: Vector>(a: &[V; MAX_GOALS], i: usize) -> V {
    a.get(i).copied().unwrap_or(V::splat(0.0))
}

/// Lane `l` of every entry.
pub(super) fn lane_array<V: Vector>(a: &[V; MAX_GOALS], l: usize) -> [f64; MAX_GOALS] {
    a.map(|v| v.lane(l))
}

fn copy(dst: &mut [f64; 3], src: &[f64]) {
    for (d, &s) in dst.iter_mut().zip(src) {
        *d = s;
    }
}
