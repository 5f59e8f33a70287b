//! Forward projection of a six-joint arm's rollouts, one rollout per lane.
//!
//! Each lane runs what [`Rollout::advance`] runs for its command on an
//! [`Arm`]: every period the forward kinematics at the lane's joints
//! (the frames' sines and cosines, their products), the goals' differences
//! from the tip (SE(3) log maps at its orientation), the evidence and the
//! inference update (the point robots' lane code, `projection`), then the
//! damped-least-squares step: the Jacobian from the same frames,
//! `J J^T + lambda^2 I` factored by Cholesky and solved, the joint limits,
//! the speed scaling, the Euler step and the clamp. The operations are the
//! scalar code's (`arm.rs`) in its order; where it branches on a lane's
//! values (a failed factorisation, a joint at a limit, a speed over its
//! limit, the clamp) every lane computes both sides and selects its own.
//! A lane whose factorisation fails gets zero rates, as the scalar code
//! returns them: zero rates pass the limits and the scaling unchanged, so
//! the lane need not leave the common path.
//!
//! Every joint moves the tip's orientation, so unlike a point robot's
//! translation no period can reuse the start's log maps: each recomputes
//! them at the lane's orientation (the scalar rollout's cache recomputes
//! them whenever the orientation's bits change, with the same result).

use super::projection::{Held, LaneEvidence, Scene, lane_array};
use super::rotation::{Mat3, cross3, mul3};
use super::{Vector, cos, fabs, fmax, fmin, sin};
use crate::arm::{Arm, Joints};
use crate::selection::{Emit, Horizon, Rollout, SelectionContext};
use crate::{Command, GoalDistribution, Kinematics, MAX_DIMS, MAX_GOALS, Real};

/// The arm's joints.
const N: usize = 6;

/// Projects rollout `i` holding `commands[i]` from `(p0, q0)` for
/// `horizon`, `V::LANES` rollouts at a time, and hands each finished
/// rollout to `emit` with its index `i` (once per command, in no fixed
/// order). Returns false, with nothing emitted, when the goals are not in
/// SE(3), their count is not `p0`'s, or the arm is one [`Arm::check`]
/// refuses (the caller then projects them one by one: the lanes' handling
/// of a failed factorisation relies on positive speed limits).
///
/// It is inlined into its caller, so that a caller compiled with wider
/// vector instructions runs the whole projection with them.
#[inline(always)]
pub fn project_arm<V: Vector>(
    ctx: &SelectionContext<'_, f64, Arm<f64, N>>,
    p0: &GoalDistribution<f64>,
    q0: &Joints<f64, N>,
    horizon: Horizon,
    commands: &[Command<f64>],
    emit: &mut Emit<'_, f64, Joints<f64, N>>,
) -> bool {
    if ctx.kinematics.check().is_err() {
        return false;
    }
    let Some(scene) = Scene::at(ctx, p0, &ctx.kinematics.pose(q0)) else {
        return false;
    };
    let arm = ArmLanes::new(ctx.kinematics);
    let lanes = V::LANES.max(1);
    let mut start = 0;
    // Plain loops, no closure holding a batch (see `Scene::run`).
    while start < commands.len() {
        let end = commands.len().min(start + lanes);
        let Some(batch) = commands.get(start..end) else {
            break;
        };
        let end_state = arm.advance::<V>(&scene, ctx, q0, horizon, batch);
        for l in 0..batch.len() {
            let q = Joints::<f64, N>::from_fn(|i, _| end_state.q[i].lane(l));
            let r = Rollout::from_end(
                GoalDistribution::from_lanes(lane_array(&end_state.p, l), scene.n),
                GoalDistribution::from_lanes(lane_array(&end_state.p_short, l), scene.n),
                q,
            );
            emit(start + l, &r);
        }
        start = end;
    }
    true
}

/// One link's constants as the scalar `frames` reads them.
struct Link {
    /// `sin alpha`, `cos alpha` (libm's, as the scalar code computes them).
    sa: f64,
    ca: f64,
    a: f64,
    d: f64,
    offset: f64,
    sign: f64,
}

/// One joint's limits.
struct Limit {
    min: Option<f64>,
    max: Option<f64>,
    speed: f64,
}

/// The arm as its lanes read it.
struct ArmLanes {
    links: [Link; N],
    limits: [Limit; N],
    /// `lambda^2`.
    l2: f64,
}

/// The frames at the lanes' joints: each joint's frame origin and z axis
/// after it, and the tip's rotation.
struct Frames<V> {
    origin: [[V; 3]; N],
    z: [[V; 3]; N],
    rot: Mat3<V>,
}

/// Where the lanes' rollouts end.
struct ArmEnd<V> {
    p: [V; MAX_GOALS],
    p_short: [V; MAX_GOALS],
    q: [V; N],
}

impl ArmLanes {
    fn new(arm: &Arm<f64, N>) -> Self {
        Self {
            links: arm.links.map(|l| Link {
                sa: l.alpha.r_sin(),
                ca: l.alpha.r_cos(),
                a: l.a,
                d: l.d,
                offset: l.offset,
                sign: l.sign,
            }),
            limits: arm.limits.map(|j| Limit {
                min: j.min,
                max: j.max,
                speed: j.speed,
            }),
            l2: arm.damping * arm.damping,
        }
    }

    /// The horizon's periods for the commands of one batch (lanes past
    /// its end repeat its first command; their results are dropped).
    #[cfg_attr(not(debug_assertions), inline(always))]
    #[cfg_attr(debug_assertions, inline(never))]
    fn advance<V: Vector>(
        &self,
        scene: &Scene,
        ctx: &SelectionContext<'_, f64, Arm<f64, N>>,
        q0: &Joints<f64, N>,
        horizon: Horizon,
        batch: &[Command<f64>],
    ) -> ArmEnd<V> {
        let zero = V::splat(0.0);
        let pad = batch.first().copied().unwrap_or_else(Command::zeros);
        let command = |l: usize| batch.get(l).unwrap_or(&pad);
        let held: Held<V> = scene.held::<V, _, false>(ctx, &command);
        // `u_h` as the kinematics takes it (not weighted).
        let mut u = [zero; MAX_DIMS];
        for l in 0..V::LANES {
            for (x, &c) in u.iter_mut().zip(command(l).iter()) {
                *x = x.with_lane(l, c);
            }
        }
        let mut p = scene.p0.map(V::splat);
        let mut p_short = p;
        let mut q: [V; N] = core::array::from_fn(|i| V::splat(q0[i]));
        let mut logs = [[zero; 3]; MAX_GOALS];
        let mut ev = LaneEvidence::zeroed();
        // `Rollout::advance` steps before it checks the horizon (see
        // `Scene::advance`).
        for s in 1..=horizon.long.max(1) {
            let f = self.frames(&q);
            scene.logs_at(&f.rot, &mut logs);
            let tip = f.origin[N - 1];
            scene.evidence::<V, 6>(&tip, zero, Some(&logs), &held, &mut ev);
            p = scene.update(ctx, &p, &ev);
            q = self.step(&q, &f, &u, ctx.dt);
            if s == horizon.short {
                p_short = p;
            }
        }
        ArmEnd { p, p_short, q }
    }

    /// `Arm::frames`, lane by lane.
    #[inline(always)]
    fn frames<V: Vector>(&self, q: &[V; N]) -> Frames<V> {
        let zero = V::splat(0.0);
        let one = V::splat(1.0);
        let mut rot: Mat3<V> = [[one, zero, zero], [zero, one, zero], [zero, zero, one]];
        let mut org = [zero; 3];
        let mut origin = [[zero; 3]; N];
        let mut z = [[zero; 3]; N];
        for (((l, &qi), o), zi) in self.links.iter().zip(q).zip(&mut origin).zip(&mut z) {
            let theta = V::splat(l.offset) + V::splat(l.sign) * qi;
            let (st, ct) = (sin(theta), cos(theta));
            let (sa, ca) = (V::splat(l.sa), V::splat(l.ca));
            let lr: Mat3<V> = [
                [ct, -st * ca, st * sa],
                [st, ct * ca, -ct * sa],
                [zero, sa, ca],
            ];
            let a = V::splat(l.a);
            let lt = [a * ct, a * st, V::splat(l.d)];
            for (ok, row) in org.iter_mut().zip(&rot) {
                *ok = *ok + (row[0] * lt[0] + row[1] * lt[1] + row[2] * lt[2]);
            }
            rot = mul3(&rot, &lr);
            *o = org;
            *zi = [rot[0][2], rot[1][2], rot[2][2]];
        }
        Frames { origin, z, rot }
    }

    /// `Arm::step`: the damped-least-squares rates within the limits
    /// (`Arm::joint_rates`, from the frames at `q`), one Euler step and the
    /// clamp.
    // Index loops read as the scalar code's textbook algorithm does.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn step<V: Vector>(&self, q: &[V; N], f: &Frames<V>, u: &[V; MAX_DIMS], dt: f64) -> [V; N] {
        let zero = V::splat(0.0);
        let inf = V::splat(f64::INFINITY);
        // The geometric Jacobian, `j[row][joint]`.
        let tip = f.origin[N - 1];
        let mut j = [[zero; N]; 6];
        for i in 0..N {
            let (o, zi) = match i.checked_sub(1) {
                Some(k) => (f.origin[k], f.z[k]),
                None => ([zero; 3], [zero, zero, V::splat(1.0)]),
            };
            let s = V::splat(self.links[i].sign);
            let v = cross3(&zi, &[tip[0] - o[0], tip[1] - o[1], tip[2] - o[2]]);
            for k in 0..3 {
                j[k][i] = s * v[k];
                j[3 + k][i] = s * zi[k];
            }
        }
        // `J J^T + lambda^2 I`.
        let mut a = [[zero; 6]; 6];
        for (ar, jr) in a.iter_mut().zip(&j) {
            for (x, jc) in ar.iter_mut().zip(&j) {
                let mut s = zero;
                for (&x_r, &x_c) in jr.iter().zip(jc) {
                    s = s + x_r * x_c;
                }
                *x = s;
            }
        }
        for (i, row) in a.iter_mut().enumerate() {
            row[i] = row[i] + V::splat(self.l2);
        }
        let mut b = [zero; 6];
        b.copy_from_slice(&u[..6]);
        // `cholesky_solve`; `failed` marks the lanes where it gives `None`.
        let mut failed = zero;
        for c in 0..6 {
            let mut d = a[c][c];
            for k in 0..c {
                d = d - a[c][k] * a[c][k];
            }
            failed = failed | d.is_nan() | !d.simd_gt(zero) | !fabs(d).simd_lt(inf);
            let d = d.sqrt();
            a[c][c] = d;
            for i in (c + 1)..6 {
                let mut s = a[i][c];
                for k in 0..c {
                    s = s - a[i][k] * a[c][k];
                }
                a[i][c] = s / d;
            }
        }
        for i in 0..6 {
            let mut s = b[i];
            for k in 0..i {
                s = s - a[i][k] * b[k];
            }
            b[i] = s / a[i][i];
        }
        for i in (0..6).rev() {
            let mut s = b[i];
            for k in (i + 1)..6 {
                s = s - a[k][i] * b[k];
            }
            b[i] = s / a[i][i];
        }
        // `J^T y`; zero where the factorisation failed.
        let mut qd = [zero; N];
        for (i, x) in qd.iter_mut().enumerate() {
            let mut s = zero;
            for (row, &yk) in j.iter().zip(&b) {
                s = s + row[i] * yk;
            }
            *x = failed.select(zero, s);
        }
        // The position limits and non-finite rates, then the speed limits.
        for ((x, &qi), lim) in qd.iter_mut().zip(q).zip(&self.limits) {
            let mut stop = !fabs(*x).simd_lt(inf);
            if let Some(m) = lim.max {
                stop = stop | (qi.simd_ge(V::splat(m)) & x.simd_gt(zero));
            }
            if let Some(m) = lim.min {
                stop = stop | (V::splat(m).simd_ge(qi) & zero.simd_gt(*x));
            }
            *x = stop.select(zero, *x);
        }
        let mut scale = V::splat(1.0);
        for (&x, lim) in qd.iter().zip(&self.limits) {
            let s = fabs(x);
            let speed = V::splat(lim.speed);
            scale = s.simd_gt(speed).select(fmin(scale, speed / s), scale);
        }
        let mut out = *q;
        for ((o, &x), lim) in out.iter_mut().zip(&qd).zip(&self.limits) {
            *o = *o + (x * scale) * V::splat(dt);
            if let Some(m) = lim.min {
                *o = fmax(*o, V::splat(m));
            }
            if let Some(m) = lim.max {
                *o = fmin(*o, V::splat(m));
            }
        }
        out
    }
}
