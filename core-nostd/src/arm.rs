//! Serial-chain arms in classic Denavit-Hartenberg form, and the Kinova MICO
//! (SPEC §7): forward kinematics, the geometric Jacobian, and
//! damped-least-squares velocity inverse kinematics within joint position
//! and speed limits. An [`Arm`] is a [`Kinematics`] model whose controllable
//! dimensions are the six end-effector dimensions (linear then angular
//! velocity, world frame), so the [`Controller`](crate::Controller) drives it
//! unchanged.
//!
//! Method: per link `T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)` with
//! `theta_i = offset_i + sign_i q_i`; Jacobian column `i` is
//! `sign_i [z_{i-1} x (o_N - o_{i-1}); z_{i-1}]`; joint rates
//! `qdot = J^T (J J^T + lambda^2 I)^-1 u` by a hand-written Cholesky
//! factorisation (fixed summation order, no pivoting needed: the matrix is
//! symmetric positive definite for `lambda > 0`). Joints at a position limit
//! may only move inwards; then all rates are scaled by one factor so that no
//! joint exceeds its speed limit, so the direction of motion is kept.

use crate::pose::{Kinematics, ModelError, PoseError};
use crate::rotation::cross3;
use crate::{Command, Pose, Real, Space};
use core::fmt;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// One link's DH parameters (lengths in m, angles in rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub struct DhLink<R: Real> {
    /// Link twist `alpha`.
    pub alpha: R,
    /// Link length `a`.
    pub a: R,
    /// Link offset `d`.
    pub d: R,
    /// Joint angle offset: `theta = offset + sign * q`.
    pub offset: R,
    /// `+1` or `-1`.
    pub sign: R,
}

/// A joint's limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub struct JointLimits<R: Real> {
    /// Lowest position (rad); `None` for a continuous joint.
    pub min: Option<R>,
    /// Highest position (rad).
    pub max: Option<R>,
    /// Speed limit (rad/s), positive.
    pub speed: R,
}

/// Why an arm description is rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ArmError {
    /// A parameter is NaN or infinite.
    NonFinite,
    /// A speed limit or the damping is not positive, a sign is not +-1, or
    /// a position range is empty.
    BadLimits,
}

impl fmt::Display for ArmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "an arm parameter is NaN or infinite",
            Self::BadLimits => {
                "arm limits need positive speeds and damping, signs of +-1 and min < max"
            }
        })
    }
}

impl core::error::Error for ArmError {}

/// An `N`-joint serial arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub struct Arm<R: Real, const N: usize> {
    /// DH rows, base to tip.
    #[serde(with = "serde_arrays")]
    pub links: [DhLink<R>; N],
    /// Limits per joint.
    #[serde(with = "serde_arrays")]
    pub limits: [JointLimits<R>; N],
    /// DLS damping `lambda` (m).
    pub damping: R,
}

mod serde_arrays {
    //! serde for `[T; N]` with a const `N` (serde derives only up to 32 and
    //! not for const generics).
    use serde::de::{Deserialize, Deserializer, Error};
    use serde::ser::{Serialize, Serializer};

    pub fn serialize<S: Serializer, T: Serialize, const N: usize>(
        a: &[T; N],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(N)?;
        for x in a {
            t.serialize_element(x)?;
        }
        t.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de> + Copy, const N: usize>(
        d: D,
    ) -> Result<[T; N], D::Error> {
        let v: heapless::Vec<T, N> = heapless::Vec::deserialize(d)?;
        v.into_array()
            .map_err(|_| D::Error::custom("wrong number of joints"))
    }
}

/// The joint state of an `N`-joint arm (rad).
pub type Joints<R, const N: usize> = SVector<R, N>;

fn deg<R: Real>(x: f64) -> R {
    R::lit(x * core::f64::consts::PI / 180.0)
}

/// Kinova's wrist offset ratio `sin(aa) / sin(2 aa)` at `aa = 30` deg, as
/// libm computes it in f64 (a test checks the bits): a constant, so that an
/// f32 firmware need not link the f64 sine and its argument reduction.
const MICO_WRIST_RATIO_BITS: u64 = 0x3fe2_79a7_4590_331c;

/// The Kinova MICO (6 DoF, 60 degree wrist) from the manufacturer's driver,
/// with SPEC §7's limits and a damping of 0.05 m. Joint angles are the
/// driver's (J2 in [50, 310] deg, J3 in [35, 325] deg).
///
/// ```
/// use intent_core::arm::mico;
/// use intent_core::Kinematics;
/// let arm = mico::<f64>();
/// let q = nalgebra::SVector::<f64, 6>::from_column_slice(
///     &[270f64, 180.0, 90.0, 0.0, 0.0, 0.0].map(f64::to_radians));
/// let (p, _) = arm.forward(&q);
/// assert!(p.norm() < 1.0); // the MICO reaches about 0.7 m
/// assert!(arm.validate(&q).is_ok());
/// ```
pub fn mico<R: Real>() -> Arm<R, 6> {
    let (d1, d2, d3, d4, d5, d6, e2) = (0.2755, 0.2900, 0.1233, 0.0741, 0.0741, 0.1600, 0.0070);
    let ratio = f64::from_bits(MICO_WRIST_RATIO_BITS);
    let d4b = d3 + ratio * d4;
    let d5b = ratio * (d4 + d5);
    let d6b = ratio * d5 + d6;
    let pi = core::f64::consts::PI;
    let row = |alpha: f64, a: f64, d: f64, offset: f64, sign: f64| DhLink {
        alpha: R::lit(alpha),
        a: R::lit(a),
        d: R::lit(d),
        offset: R::lit(offset),
        sign: R::lit(sign),
    };
    let free = |speed: f64| JointLimits {
        min: None,
        max: None,
        speed: deg(speed),
    };
    let bounded = |lo: f64, hi: f64, speed: f64| JointLimits {
        min: Some(deg(lo)),
        max: Some(deg(hi)),
        speed: deg(speed),
    };
    Arm {
        links: [
            row(pi / 2.0, 0.0, d1, 0.0, -1.0),
            row(pi, d2, 0.0, -pi / 2.0, 1.0),
            row(pi / 2.0, 0.0, -e2, pi / 2.0, 1.0),
            row(pi / 3.0, 0.0, -d4b, 0.0, 1.0),
            row(pi / 3.0, 0.0, -d5b, -pi, 1.0),
            row(pi, 0.0, -d6b, pi / 2.0, 1.0),
        ],
        limits: [
            free(36.0),
            bounded(50.0, 310.0, 36.0),
            bounded(35.0, 325.0, 36.0),
            free(48.0),
            free(48.0),
            free(48.0),
        ],
        damping: R::lit(0.05),
    }
}

impl<R: Real, const N: usize> Arm<R, N> {
    /// Checks every parameter.
    pub fn check(&self) -> Result<(), ArmError> {
        let fin = |x: R| {
            if x.r_is_finite() {
                Ok(())
            } else {
                Err(ArmError::NonFinite)
            }
        };
        for l in &self.links {
            for x in [l.alpha, l.a, l.d, l.offset, l.sign] {
                fin(x)?;
            }
            if l.sign != R::one() && l.sign != -R::one() {
                return Err(ArmError::BadLimits);
            }
        }
        for j in &self.limits {
            fin(j.speed)?;
            if j.speed <= R::zero() {
                return Err(ArmError::BadLimits);
            }
            for x in [j.min, j.max].into_iter().flatten() {
                fin(x)?;
            }
            if let (Some(lo), Some(hi)) = (j.min, j.max)
                && lo >= hi
            {
                return Err(ArmError::BadLimits);
            }
        }
        fin(self.damping)?;
        if self.damping <= R::zero() {
            return Err(ArmError::BadLimits);
        }
        Ok(())
    }

    /// The origin and z axis of every frame, base frame first
    /// (`N + 1` entries), and the tip rotation.
    fn frames(&self, q: &Joints<R, N>) -> (Frame<R>, [Frame<R>; N], Matrix3<R>) {
        let mut rot = Matrix3::<R>::identity();
        let mut org = Vector3::<R>::zeros();
        let base = [org, Vector3::new(R::zero(), R::zero(), R::one())];
        let mut after = [[Vector3::zeros(); 2]; N];
        for (i, (l, slot)) in self.links.iter().zip(after.iter_mut()).enumerate() {
            let theta = l.offset + l.sign * q[i];
            let (st, ct) = (theta.r_sin(), theta.r_cos());
            let (sa, ca) = (l.alpha.r_sin(), l.alpha.r_cos());
            // Link transform rotation and translation in the previous frame.
            let lr = Matrix3::new(
                ct,
                -st * ca,
                st * sa,
                st,
                ct * ca,
                -ct * sa,
                R::zero(),
                sa,
                ca,
            );
            let lt = Vector3::new(l.a * ct, l.a * st, l.d);
            org += mat_vec(&rot, &lt);
            rot = crate::rotation::mul3(&rot, &lr);
            *slot = [org, Vector3::new(rot[(0, 2)], rot[(1, 2)], rot[(2, 2)])];
        }
        (base, after, rot)
    }

    /// Forward kinematics: the end-effector position (m) and rotation (tip
    /// frame in the base frame).
    pub fn forward(&self, q: &Joints<R, N>) -> (Vector3<R>, Matrix3<R>) {
        let (base, after, rot) = self.frames(q);
        let tip = after.last().map_or(base[0], |f| f[0]);
        (tip, rot)
    }

    /// The geometric Jacobian `[v; w] = J qdot` (world frame, velocity of the
    /// tip origin).
    pub fn jacobian(&self, q: &Joints<R, N>) -> SMatrix<R, 6, N> {
        let (base, after, _) = self.frames(q);
        let tip = after.last().map_or(base[0], |f| f[0]);
        let mut j = SMatrix::<R, 6, N>::zeros();
        for i in 0..N {
            let [o, z] = if i == 0 { base } else { after[i - 1] };
            let s = self.links[i].sign;
            let v = cross3(&z, &(tip - o));
            for k in 0..3 {
                j[(k, i)] = s * v[k];
                j[(3 + k, i)] = s * z[k];
            }
        }
        j
    }

    /// Damped-least-squares joint rates for end-effector twist `u`, with the
    /// position and speed limits applied (see the module docs). Non-finite
    /// input gives zero rates.
    pub fn joint_rates(&self, q: &Joints<R, N>, u: &Command<R>) -> Joints<R, N> {
        let j = self.jacobian(q);
        let mut a = [[R::zero(); 6]; 6];
        for (r, row) in a.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                let mut s = R::zero();
                for k in 0..N {
                    s += j[(r, k)] * j[(c, k)];
                }
                *x = s;
            }
        }
        let l2 = self.damping * self.damping;
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += l2;
        }
        let mut rhs = [R::zero(); 6];
        for (i, x) in rhs.iter_mut().enumerate() {
            *x = u[i];
        }
        let Some(y) = cholesky_solve(&mut a, rhs) else {
            return Joints::zeros();
        };
        let mut qd = Joints::<R, N>::zeros();
        for i in 0..N {
            let mut s = R::zero();
            for (k, &yk) in y.iter().enumerate() {
                s += j[(k, i)] * yk;
            }
            qd[i] = s;
        }
        for i in 0..N {
            let lim = &self.limits[i];
            let at_max = lim.max.is_some_and(|m| q[i] >= m && qd[i] > R::zero());
            let at_min = lim.min.is_some_and(|m| q[i] <= m && qd[i] < R::zero());
            if at_max || at_min || !qd[i].r_is_finite() {
                qd[i] = R::zero();
            }
        }
        let mut scale = R::one();
        for i in 0..N {
            let s = qd[i].r_abs();
            if s > self.limits[i].speed {
                scale = scale.r_min(self.limits[i].speed / s);
            }
        }
        qd * scale
    }

    /// Clamps every bounded joint into its range.
    pub fn clamp(&self, q: &Joints<R, N>) -> Joints<R, N> {
        let mut out = *q;
        for i in 0..N {
            let lim = &self.limits[i];
            if let Some(m) = lim.min {
                out[i] = out[i].r_max(m);
            }
            if let Some(m) = lim.max {
                out[i] = out[i].r_min(m);
            }
        }
        out
    }
}

/// A frame's origin and z axis.
type Frame<R> = [Vector3<R>; 2];

fn mat_vec<R: Real>(m: &Matrix3<R>, v: &Vector3<R>) -> Vector3<R> {
    Vector3::new(
        m[(0, 0)] * v[0] + m[(0, 1)] * v[1] + m[(0, 2)] * v[2],
        m[(1, 0)] * v[0] + m[(1, 1)] * v[1] + m[(1, 2)] * v[2],
        m[(2, 0)] * v[0] + m[(2, 1)] * v[1] + m[(2, 2)] * v[2],
    )
}

/// Solves `A x = b` for symmetric positive definite `A` (overwritten by its
/// Cholesky factor). `None` when `A` is not positive definite or not finite.
// Index loops read as the textbook algorithm does.
#[allow(clippy::needless_range_loop)]
fn cholesky_solve<R: Real>(a: &mut [[R; 6]; 6], mut b: [R; 6]) -> Option<[R; 6]> {
    for j in 0..6 {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if d.r_is_nan() || d <= R::zero() || !d.r_is_finite() {
            return None;
        }
        let d = d.r_sqrt();
        a[j][j] = d;
        for i in (j + 1)..6 {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    for i in 0..6 {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..6).rev() {
        let mut s = b[i];
        for k in (i + 1)..6 {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
    Some(b)
}

impl<R: Real, const N: usize> Kinematics<R> for Arm<R, N> {
    type State = Joints<R, N>;

    fn space(&self) -> Space {
        Space::Se3
    }

    fn pose(&self, q: &Joints<R, N>) -> Pose<R> {
        let (position, rotation) = self.forward(q);
        Pose::Se3 { position, rotation }
    }

    /// Joint rates by DLS within the limits, one Euler step, then a clamp
    /// into the position limits.
    fn step(&self, q: &Joints<R, N>, u: &Command<R>, dt: R) -> Joints<R, N> {
        let qd = self.joint_rates(q, u);
        self.clamp(&(q + qd * dt))
    }

    /// `Some` when `N` is 6 (the type is the six-joint arm's).
    fn six_joint_arm(&self) -> Option<&Arm<R, 6>> {
        (self as &dyn core::any::Any).downcast_ref()
    }

    /// [`Arm::check`].
    fn check_model(&self) -> Result<(), ModelError> {
        self.check().map_err(|e| match e {
            ArmError::NonFinite => ModelError::NonFinite,
            ArmError::BadLimits => ModelError::BadParameter,
        })
    }

    /// Finite, and within the position limits up to `1e-6` rad.
    fn validate(&self, q: &Joints<R, N>) -> Result<(), PoseError> {
        if q.iter().any(|x| !x.r_is_finite()) {
            return Err(PoseError::NonFinite);
        }
        let tol = R::lit(1e-6);
        for i in 0..N {
            let lim = &self.limits[i];
            let below = lim.min.is_some_and(|m| q[i] < m - tol);
            let above = lim.max.is_some_and(|m| q[i] > m + tol);
            if below || above {
                return Err(PoseError::OutOfLimits);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrist_ratio_constant_is_libms_value() {
        let aa = 30.0f64.to_radians();
        let ratio = libm::sin(aa) / libm::sin(2.0 * aa);
        assert_eq!(MICO_WRIST_RATIO_BITS, ratio.to_bits());
    }

    fn q(d: [f64; 6]) -> Joints<f64, 6> {
        Joints::from_column_slice(&d.map(f64::to_radians))
    }

    #[test]
    fn base_joint_rotates_about_the_base_axis() {
        // theta_1 = -q1: raising q1 by 90 deg turns the whole arm by -90 deg
        // about z, so (x, y) -> (y, -x) and z is unchanged.
        let arm = mico::<f64>();
        let (p0, _) = arm.forward(&q([180.0, 200.0, 100.0, 30.0, 40.0, 50.0]));
        let (p1, _) = arm.forward(&q([270.0, 200.0, 100.0, 30.0, 40.0, 50.0]));
        assert!((p1[0] - p0[1]).abs() < 1e-12, "{p0} {p1}");
        assert!((p1[1] + p0[0]).abs() < 1e-12);
        assert!((p1[2] - p0[2]).abs() < 1e-12);
    }

    #[test]
    fn last_joint_spins_about_the_tool_axis() {
        // Joint 6 turns the tip frame about its own z axis: the position and
        // the z axis stay, x turns.
        let arm = mico::<f64>();
        let (p0, r0) = arm.forward(&q([100.0, 160.0, 80.0, 10.0, 20.0, 0.0]));
        let (p1, r1) = arm.forward(&q([100.0, 160.0, 80.0, 10.0, 20.0, 70.0]));
        assert!((p1 - p0).amax() < 1e-12);
        assert!((r1.column(2) - r0.column(2)).amax() < 1e-12);
        let cos = r1.column(0).dot(&r0.column(0));
        assert!((cos - 70f64.to_radians().cos()).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let arm = mico::<f64>();
        let q0 = q([250.0, 170.0, 70.0, 40.0, -60.0, 20.0]);
        let j = arm.jacobian(&q0);
        let (p0, r0) = arm.forward(&q0);
        let h = 1e-6;
        for i in 0..6 {
            let mut q1 = q0;
            q1[i] += h;
            let (p1, r1) = arm.forward(&q1);
            let v = (p1 - p0) / h;
            let w = crate::rotation::log_so3(&crate::rotation::mul3_bt(&r1, &r0)) / h;
            for k in 0..3 {
                assert!((j[(k, i)] - v[k]).abs() < 1e-5, "v joint {i}");
                assert!((j[(3 + k, i)] - w[k]).abs() < 1e-5, "w joint {i}");
            }
        }
    }

    #[test]
    fn dls_tracks_a_small_twist_where_well_conditioned() {
        let arm = mico::<f64>();
        let q0 = q([250.0, 170.0, 70.0, 40.0, -60.0, 20.0]);
        let mut u = Command::zeros();
        u[0] = 0.02;
        u[5] = 0.05;
        let qd = arm.joint_rates(&q0, &u);
        let achieved = arm.jacobian(&q0) * qd;
        for k in 0..6 {
            assert!(
                (achieved[k] - u[k]).abs() < 0.02 * 0.05 + 1e-3,
                "k {k}: {achieved}"
            );
        }
    }

    #[test]
    fn limits_hold() {
        let arm = mico::<f64>();
        // J2 at its lower limit, pushed further by a large twist.
        let mut qx = q([250.0, 50.0, 70.0, 40.0, -60.0, 20.0]);
        let u = Command::from_column_slice(&[5.0, -5.0, 5.0, 3.0, -3.0, 3.0]);
        for _ in 0..200 {
            let qd = arm.joint_rates(&qx, &u);
            for i in 0..6 {
                assert!(qd[i].abs() <= arm.limits[i].speed * (1.0 + 1e-12));
            }
            qx = arm.step(&qx, &u, 0.1);
            assert!(arm.validate(&qx).is_ok(), "{qx}");
        }
    }

    #[test]
    fn a_seven_joint_arm_works_through_the_same_code() {
        // The MICO with an extra wrist roll at the tip: 7 joints, 6-D task
        // space, redundant. Its Jacobian still matches finite differences and
        // DLS still tracks a small twist.
        let m = mico::<f64>();
        let mut links = [m.links[0]; 7];
        links[..6].copy_from_slice(&m.links);
        links[6] = DhLink {
            alpha: 0.0,
            a: 0.0,
            d: 0.05,
            offset: 0.0,
            sign: 1.0,
        };
        let mut limits = [m.limits[0]; 7];
        limits[..6].copy_from_slice(&m.limits);
        let arm = Arm {
            links,
            limits,
            damping: 0.05,
        };
        arm.check().unwrap();
        let q0 = Joints::<f64, 7>::from_column_slice(
            &[250.0, 170.0, 70.0, 40.0, -60.0, 20.0, 30.0].map(f64::to_radians),
        );
        let j = arm.jacobian(&q0);
        let (p0, _) = arm.forward(&q0);
        for i in 0..7 {
            let mut q1 = q0;
            q1[i] += 1e-6;
            let (p1, _) = arm.forward(&q1);
            for k in 0..3 {
                assert!((j[(k, i)] - (p1[k] - p0[k]) / 1e-6).abs() < 1e-5);
            }
        }
        let mut u = Command::zeros();
        u[1] = 0.02;
        let achieved = arm.jacobian(&q0) * arm.joint_rates(&q0, &u);
        assert!((achieved[1] - 0.02).abs() < 2e-3, "{achieved}");
    }

    #[test]
    fn cholesky_hand_worked() {
        let mut a = [[0.0f64; 6]; 6];
        for (i, row) in a.iter_mut().enumerate() {
            row[i] = 4.0;
        }
        a[0][1] = 2.0;
        a[1][0] = 2.0;
        // [[4, 2], [2, 4]] x = [6, 6] -> x = [1, 1]; the rest 4 x = 8 -> 2.
        let x = cholesky_solve(&mut a, [6.0, 6.0, 8.0, 8.0, 8.0, 8.0]).unwrap();
        for (i, e) in [1.0, 1.0, 2.0, 2.0, 2.0, 2.0].iter().enumerate() {
            assert!((x[i] - e).abs() < 1e-15);
        }
        let mut bad = [[0.0f64; 6]; 6];
        assert!(cholesky_solve(&mut bad, [1.0; 6]).is_none());
    }
}
