//! The arm's lane-wise projection against the scalar rollouts, bit for
//! bit, on random scenes: joints anywhere in (and at) their limits, goals
//! near the arm's reach and on its start pose, every inference, weighted
//! and unweighted differences, commands from zero to far past the joints'
//! speed limits, every horizon, and a damping so large that the
//! factorisation fails.

use super::projection_tests::{Gen, random_inference, random_pose, same, same_all};
use super::{Lanes, Vector, f64x4, project_arm};
use crate::arm::{Arm, Joints, mico};
use crate::pose::dimension_weights;
use crate::selection::{Horizon, Rollout, SelectionContext, SelectionParams};
use crate::{
    Command, ControlMode, GoalDistribution, GoalSet, Inference, Kinematics, MAX_DIMS, MAX_GOALS,
    ModeSet, Pose, Space,
};
use proptest::prelude::*;
use std::format;
use std::string::String;
use std::vec::Vec;

type Q = Joints<f64, 6>;

#[derive(Debug, Clone)]
struct Case {
    arm: Arm<f64, 6>,
    goals: GoalSet<f64>,
    q0: Q,
    p0: GoalDistribution<f64>,
    inference: Inference<f64>,
    dt: f64,
    weights: Option<Command<f64>>,
    modes: ModeSet,
    commands: Vec<Command<f64>>,
    horizon: Horizon,
    params: SelectionParams<f64>,
}

impl Case {
    fn ctx(&self) -> SelectionContext<'_, f64, Arm<f64, 6>> {
        SelectionContext {
            kinematics: &self.arm,
            goals: &self.goals,
            inference: &self.inference,
            dt: self.dt,
            params: &self.params,
            modes: &self.modes,
            greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
            weights: self.weights.as_ref(),
        }
    }

    /// Every lane type against the scalar rollouts: each rollout emitted
    /// once, with the scalar `p`, `p_short` and joints.
    fn check(&self) -> Result<(), String> {
        let ctx = self.ctx();
        let want: Vec<Rollout<f64, Q>> = self
            .commands
            .iter()
            .map(|u| Rollout::run(&ctx, u, &self.p0, &self.q0, self.horizon))
            .collect();
        check_lanes::<Lanes<4>>("Lanes<4>", self, &want)?;
        check_lanes::<f64x4>("f64x4", self, &want)
    }
}

fn check_lanes<V: Vector>(name: &str, c: &Case, want: &[Rollout<f64, Q>]) -> Result<(), String> {
    let ctx = c.ctx();
    let mut got: Vec<Option<Rollout<f64, Q>>> = std::vec![None; c.commands.len()];
    let ok = project_arm::<V>(&ctx, &c.p0, &c.q0, c.horizon, &c.commands, &mut |i, r| {
        assert!(got[i].replace(*r).is_none(), "rollout {i} emitted twice");
    });
    if !ok {
        return Err(format!("{name}: not supported"));
    }
    for (i, (w, g)) in want.iter().zip(&got).enumerate() {
        let Some(g) = g else {
            return Err(format!("{name}: rollout {i} not emitted"));
        };
        let same_p = same_all(w.p().probabilities(), g.p().probabilities())
            && same_all(w.p_short().probabilities(), g.p_short().probabilities());
        let same_q = w
            .state()
            .iter()
            .zip(g.state().iter())
            .all(|(&a, &b)| same(a, b));
        if !same_p || !same_q {
            return Err(format!(
                "{name}, rollout {i}: lanes p {:?} p_short {:?} q {:?}, scalar p {:?} p_short {:?} q {:?}",
                g.p(),
                g.p_short(),
                g.state(),
                w.p(),
                w.p_short(),
                w.state()
            ));
        }
    }
    Ok(())
}

/// Joints anywhere in their ranges (continuous ones over two turns), some
/// exactly at a bound, where the limits stop a rate.
fn random_joints(g: &mut Gen, arm: &Arm<f64, 6>) -> Q {
    Q::from_fn(|i, _| {
        let lim = &arm.limits[i];
        match (lim.min, lim.max) {
            (Some(lo), Some(hi)) => match g.below(5) {
                0 => lo,
                1 => hi,
                _ => g.uniform(lo, hi),
            },
            _ => g.uniform(-6.3, 6.3),
        }
    })
}

fn random_case(seed: u64) -> Case {
    let g = &mut Gen(seed);
    let mut arm = mico::<f64>();
    if g.chance(0.1) {
        // `lambda^2` overflows: every factorisation fails, so every rate
        // is zero.
        arm.damping = 1e200;
    } else if g.chance(0.3) {
        arm.damping = g.uniform(1e-3, 0.5);
    }
    // Sometimes a bound of a joint dropped: one-sided limits.
    for lim in arm.limits.iter_mut() {
        if g.chance(0.15) {
            lim.min = None;
        } else if g.chance(0.15) {
            lim.max = None;
        }
    }
    let q0 = random_joints(g, &arm);
    let start = arm.pose(&q0);
    let n_goals = 1 + g.below(MAX_GOALS);
    let goals: Vec<Pose<f64>> = (0..n_goals)
        .map(|_| {
            if g.chance(0.1) {
                return start;
            }
            let near = arm.pose(&random_joints(g, &arm));
            match (g.below(3), random_pose(g, Space::Se3)) {
                (0, far) => far,
                (1, Pose::Se3 { rotation, .. }) => match start {
                    // At the start's position, another orientation.
                    Pose::Se3 { position, .. } => Pose::Se3 { position, rotation },
                    other => other,
                },
                _ => near,
            }
        })
        .collect();
    let goals = GoalSet::new(&goals).unwrap();
    let w: Vec<f64> = (0..n_goals)
        .map(|_| {
            if g.chance(0.2) {
                g.uniform(0.0, 1e-6)
            } else {
                g.uniform(0.01, 1.0)
            }
        })
        .collect();
    let p0 =
        GoalDistribution::from_weights(&w).unwrap_or(GoalDistribution::uniform(n_goals).unwrap());
    let weights = match g.below(3) {
        0 => None,
        _ => Some(dimension_weights(Space::Se3, g.uniform(0.05, 1.0))),
    };
    let commands = (0..1 + g.below(13))
        .map(|_| match g.below(6) {
            0 => Command::zeros(),
            // A non-finite or vast component in one lane: its rates are
            // stopped (non-finite) or scaled down, the batch's others not.
            1 => {
                let mut u = Command::zeros();
                u[g.below(6)] =
                    [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -1e300, -0.0][g.below(6)];
                u
            }
            2 => {
                let mut u = Command::zeros();
                for k in 0..6 {
                    u[k] = g.uniform(-3.0, 3.0);
                }
                u
            }
            _ => {
                let bits = 1 + g.below(63);
                let mode = ControlMode::from_bits(bits as u8).unwrap();
                mode.vertex(g.below(mode.vertex_count()), g.uniform(0.05, 2.0))
                    .unwrap()
            }
        })
        .collect();
    let long = g.below(25) as u16;
    let short = g.below(long as usize + 2) as u16;
    Case {
        arm,
        goals,
        q0,
        p0,
        inference: if g.chance(0.2) {
            study_dnf()
        } else {
            random_inference(g)
        },
        dt: if g.chance(0.5) {
            0.1
        } else {
            g.uniform(0.01, 0.5)
        },
        weights,
        modes: ModeSet::singles(6).unwrap(),
        commands,
        horizon: Horizon { short, long },
        params: SelectionParams::paper(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn arm_lanes_match_scalar(seed in any::<u64>()) {
        let case = random_case(seed);
        prop_assert!(case.check().is_ok(), "{}\n{case:?}", case.check().unwrap_err());
    }
}

/// The arm study's DNF (`ArmConfig`'s default): a large gain, whose
/// weights the clamp at zero cuts off.
fn study_dnf() -> Inference<f64> {
    Inference::Dnf(crate::DnfParams {
        tau_moving: 4.0,
        tau_idle: 100.0,
        lambda: 120.0,
        proximity_radius: Some(0.17),
    })
}

#[test]
fn the_study_scene_matches_scalar() {
    // The arm study's projection: its DNF, horizon 10, the vertices of the
    // single-axis modes from its central start (275, 167, 57, 241, 83, 75
    // deg) to two goals 20-40 deg of joint travel away, rotations weighed
    // by a hand's length (0.2 m).
    let arm = mico::<f64>();
    let q0 = Q::from_column_slice(&[275f64, 167.0, 57.0, 241.0, 83.0, 75.0].map(f64::to_radians));
    let at = |d: [f64; 6]| arm.pose(&Q::from_column_slice(&d.map(f64::to_radians)));
    let goals = GoalSet::new(&[
        at([255.0, 160.0, 70.0, 230.0, 100.0, 60.0]),
        at([300.0, 180.0, 45.0, 260.0, 70.0, 95.0]),
    ])
    .unwrap();
    let modes = ModeSet::singles(6).unwrap();
    let case = Case {
        arm,
        goals,
        q0,
        p0: GoalDistribution::uniform(2).unwrap(),
        inference: study_dnf(),
        dt: 0.1,
        weights: Some(dimension_weights(Space::Se3, 0.2)),
        commands: modes
            .modes()
            .iter()
            .flat_map(|m| m.vertices(0.15))
            .collect(),
        modes,
        horizon: Horizon::single(10),
        params: SelectionParams::paper(),
    };
    assert_eq!(case.commands.len(), 12);
    case.check().unwrap();
}

#[test]
fn comparison_catches_a_changed_rollout() {
    // The check is not vacuous: a scalar reference one ulp off in a joint
    // is reported.
    let case = random_case(7);
    let ctx = case.ctx();
    let mut want: Vec<Rollout<f64, Q>> = case
        .commands
        .iter()
        .map(|u| Rollout::run(&ctx, u, &case.p0, &case.q0, case.horizon))
        .collect();
    check_lanes::<Lanes<4>>("Lanes<4>", &case, &want).unwrap();
    let r = &mut want[0];
    let mut q = *r.state();
    q[0] = f64::from_bits(q[0].to_bits() + 1);
    *r = Rollout::from_end(*r.p(), *r.p_short(), q);
    assert!(check_lanes::<Lanes<4>>("Lanes<4>", &case, &want).is_err());
}

#[test]
fn goals_outside_se3_and_refused_arms_are_left_to_the_scalar_code() {
    // Goals in R3, and an arm `Arm::check` refuses (a negative speed
    // limit): declined, nothing emitted.
    let mut r3 = random_case(3);
    r3.goals = GoalSet::new(&[Pose::R3(nalgebra::Vector3::new(0.1, 0.2, 0.3))]).unwrap();
    r3.p0 = GoalDistribution::uniform(1).unwrap();
    let mut bad_arm = random_case(3);
    bad_arm.arm.limits[2].speed = -1.0;
    for case in [r3, bad_arm] {
        let ctx = case.ctx();
        let mut emitted = 0;
        let ok = project_arm::<Lanes<4>>(
            &ctx,
            &case.p0,
            &case.q0,
            case.horizon,
            &case.commands,
            &mut |_, _| emitted += 1,
        );
        assert!(!ok);
        assert_eq!(emitted, 0);
    }
}
