//! The lane-wise projection against the scalar rollouts, bit for bit, on
//! random scenes.
//!
//! The whole projection is checked as the two lane types host-sim runs,
//! `Lanes<4>` (its AVX2 path) and `f64x4` (the SSE2 baseline); the kernels
//! are also checked as `Lanes<8>` (`tests.rs`, `rotation_tests.rs`). An
//! inlined projection is one very large function for the optimiser (each
//! took minutes to optimise while `Lanes<N>`'s operations were loops; less
//! since they are written out lane by lane, `vector.rs`), so an eight-lane
//! instance that nothing runs is not built.

use super::projection::{project_point, wrap_angle};
use super::{Lanes, Projected, Vector, f64x4, project, project_scalar};
use crate::pose::dimension_weights;
use crate::rotation::exp_so3;
use crate::selection::{Horizon, Rollout, SelectionContext, SelectionParams};
use crate::{
    BayesParams, Command, ControlMode, DnfParams, GoalDistribution, GoalSet, Inference, Likelihood,
    MAX_DIMS, MAX_GOALS, ModeSet, PointRobot, Pose, Space,
};
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;
use std::format;
use std::string::String;
use std::vec::Vec;

/// Same bits, or both NaN.
pub(super) fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

pub(super) fn same_all(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(&x, &y)| same(x, y))
}

fn same_pose(a: &Pose<f64>, b: &Pose<f64>) -> bool {
    match (a, b) {
        (Pose::R2(a), Pose::R2(b)) => same_all(a.as_slice(), b.as_slice()),
        (Pose::R3(a), Pose::R3(b)) => same_all(a.as_slice(), b.as_slice()),
        (
            Pose::Se2 {
                position: pa,
                heading: ha,
            },
            Pose::Se2 {
                position: pb,
                heading: hb,
            },
        ) => same_all(pa.as_slice(), pb.as_slice()) && same(*ha, *hb),
        (
            Pose::Se3 {
                position: pa,
                rotation: ra,
            },
            Pose::Se3 {
                position: pb,
                rotation: rb,
            },
        ) => same_all(pa.as_slice(), pb.as_slice()) && same_all(ra.as_slice(), rb.as_slice()),
        _ => false,
    }
}

/// Everything a rollout is read for.
fn same_rollout(a: &Rollout<f64, Pose<f64>>, b: &Rollout<f64, Pose<f64>>) -> bool {
    same_all(a.p().probabilities(), b.p().probabilities())
        && same_all(a.p_short().probabilities(), b.p_short().probabilities())
        && same_pose(a.state(), b.state())
}

/// The scalar rollout of one command.
fn scalar(
    ctx: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    u: &Command<f64>,
) -> Rollout<f64, Pose<f64>> {
    Rollout::run(ctx, u, p0, x0, horizon)
}

/// The lanes' rollouts.
fn lanes<V: Vector>(
    ctx: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    commands: &[Command<f64>],
) -> Option<Vec<Rollout<f64, Pose<f64>>>> {
    let mut out = std::vec![None; commands.len()];
    let ok = project_point::<V>(ctx, p0, x0, horizon, commands, &mut |i, r| {
        // Each index exactly once.
        assert!(out[i].replace(*r).is_none(), "rollout {i} emitted twice");
    });
    ok.then(|| {
        out.into_iter()
            .map(|r| r.expect("every rollout emitted"))
            .collect()
    })
}

/// The first rollout whose lanes' result is not the scalar one.
fn compare(
    name: &str,
    want: &[Rollout<f64, Pose<f64>>],
    got: &[Rollout<f64, Pose<f64>>],
) -> Result<(), String> {
    if want.len() != got.len() {
        return Err(format!(
            "{name}: {} rollouts, not {}",
            got.len(),
            want.len()
        ));
    }
    for (i, (w, g)) in want.iter().zip(got).enumerate() {
        if !same_rollout(w, g) {
            return Err(format!(
                "{name}, rollout {i}: lanes p {:?} p_short {:?} x {:?}, scalar p {:?} p_short {:?} x {:?}",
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

/// A random scene with its commands and horizon.
#[derive(Debug, Clone)]
struct Case {
    goals: GoalSet<f64>,
    x0: Pose<f64>,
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
    fn ctx(&self) -> SelectionContext<'_, f64, PointRobot> {
        SelectionContext {
            kinematics: KINEMATICS
                .iter()
                .find(|k| k.space == self.x0.space())
                .unwrap_or(&KINEMATICS[0]),
            goals: &self.goals,
            inference: &self.inference,
            dt: self.dt,
            params: &self.params,
            modes: &self.modes,
            greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
            weights: self.weights.as_ref(),
        }
    }

    /// Every instantiation against the scalar rollouts.
    fn check(&self) -> Result<(), String> {
        let ctx = self.ctx();
        let want: Vec<_> = self
            .commands
            .iter()
            .map(|u| scalar(&ctx, &self.p0, &self.x0, self.horizon, u))
            .collect();
        let run = |name: &str, got: Option<Vec<_>>| match got {
            Some(got) => compare(name, &want, &got),
            None => Err(format!("{name}: not supported")),
        };
        let (p0, x0, h, c) = (&self.p0, &self.x0, self.horizon, &self.commands[..]);
        run("Lanes<4>", lanes::<Lanes<4>>(&ctx, p0, x0, h, c))?;
        run("f64x4", lanes::<f64x4>(&ctx, p0, x0, h, c))?;
        // The public entry points, which skip the rollouts.
        let blank = Projected {
            p: *p0,
            p_short: *p0,
            state: *x0,
        };
        let mut reference = std::vec![blank; c.len()];
        project_scalar(&ctx, p0, x0, h, c, &mut reference);
        let mut got = std::vec![blank; c.len()];
        if !project::<Lanes<4>>(&ctx, p0, x0, h, c, &mut got) {
            return Err(String::from("project: not supported"));
        }
        for (i, ((g, r), w)) in got.iter().zip(&reference).zip(&want).enumerate() {
            let same_as = |x: &Projected| {
                same_all(x.p.probabilities(), w.p().probabilities())
                    && same_all(x.p_short.probabilities(), w.p_short().probabilities())
                    && same_pose(&x.state, w.state())
            };
            if !same_as(g) || !same_as(r) {
                return Err(format!("project, rollout {i}: {g:?}, scalar {r:?}"));
            }
        }
        Ok(())
    }
}

const KINEMATICS: [PointRobot; 4] = [
    PointRobot { space: Space::R2 },
    PointRobot { space: Space::R3 },
    PointRobot { space: Space::Se2 },
    PointRobot { space: Space::Se3 },
];

/// A fixed-seed generator (SplitMix64) for the scenes.
pub(super) struct Gen(pub(super) u64);

impl Gen {
    pub(super) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    pub(super) fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
    pub(super) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    pub(super) fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    pub(super) fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

fn random_rotation(g: &mut Gen) -> nalgebra::Matrix3<f64> {
    let w = Vector3::new(
        g.uniform(-1.0, 1.0),
        g.uniform(-1.0, 1.0),
        g.uniform(-1.0, 1.0),
    );
    exp_so3(&(w * g.uniform(0.0, 3.1)))
}

/// A pose of `space` near the origin; headings sometimes near `+-pi`, where
/// the differences and the kinematics wrap.
pub(super) fn random_pose(g: &mut Gen, space: Space) -> Pose<f64> {
    let c = [
        g.uniform(-1.0, 1.0),
        g.uniform(-1.0, 1.0),
        g.uniform(-1.0, 1.0),
    ];
    match space {
        Space::R2 => Pose::R2(Vector2::new(c[0], c[1])),
        Space::R3 => Pose::R3(Vector3::new(c[0], c[1], c[2])),
        Space::Se2 => {
            let pi = core::f64::consts::PI;
            let heading = if g.chance(0.3) {
                let end = if g.chance(0.5) { pi } else { -pi + 1e-9 };
                end - g.uniform(0.0, 0.05)
            } else {
                g.uniform(-3.1, 3.1)
            };
            Pose::Se2 {
                position: Vector2::new(c[0], c[1]),
                heading,
            }
        }
        Space::Se3 => Pose::Se3 {
            position: Vector3::new(c[0], c[1], c[2]),
            rotation: random_rotation(g),
        },
    }
}

pub(super) fn random_inference(g: &mut Gen) -> Inference<f64> {
    let mix = if g.chance(0.3) {
        0.0
    } else {
        g.uniform(0.0, 0.2)
    };
    match g.below(7) {
        0 => Inference::Proximity {
            radius: g.uniform(0.2, 3.0),
        },
        1 => Inference::Directedness,
        2 => Inference::paper_bayes(),
        3 => Inference::Bayes(BayesParams {
            likelihood: Likelihood::AngleGaussian {
                sigma: g.uniform(0.1, 2.0),
            },
            mix_uniform: mix,
        }),
        4 => Inference::Bayes(BayesParams {
            likelihood: Likelihood::Boltzmann {
                beta: g.uniform(0.0, 30.0),
            },
            mix_uniform: mix,
        }),
        5 => Inference::paper_dnf(),
        _ => Inference::Dnf(DnfParams {
            tau_moving: g.uniform(0.1, 10.0),
            tau_idle: g.uniform(0.1, 10.0),
            lambda: g.uniform(0.0, 5.0),
            proximity_radius: g.chance(0.6).then(|| g.uniform(0.2, 3.0)),
        }),
    }
}

/// A random case over one of `spaces`; `inference` when given, else a
/// random one.
fn random_case(seed: u64, spaces: &[Space], inference: Option<Inference<f64>>) -> Case {
    let g = &mut Gen(seed);
    let space = spaces[g.below(spaces.len())];
    let n_dims = space.n_dims();
    let x0 = random_pose(g, space);
    let n_goals = 2 + g.below(MAX_GOALS - 1);
    let goals: Vec<_> = (0..n_goals)
        .map(|_| {
            // Sometimes on the robot (no angle to it), or at its position.
            match g.below(10) {
                0 => x0,
                1 => match (random_pose(g, space), x0) {
                    (Pose::Se2 { heading, .. }, Pose::Se2 { position, .. }) => {
                        Pose::Se2 { position, heading }
                    }
                    (Pose::Se3 { rotation, .. }, Pose::Se3 { position, .. }) => {
                        Pose::Se3 { position, rotation }
                    }
                    _ => x0,
                },
                _ => random_pose(g, space),
            }
        })
        .collect();
    let goals = GoalSet::new(&goals).unwrap();
    // Some weights tiny, so that the floor acts from the start.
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
    let inference = inference.unwrap_or_else(|| random_inference(g));
    let dt = if g.chance(0.5) {
        0.1
    } else {
        g.uniform(0.01, 0.5)
    };
    let weights = match g.below(3) {
        0 => None,
        1 => Some(dimension_weights(space, g.uniform(0.05, 1.0))),
        _ => {
            let mut w = Command::zeros();
            for k in 0..n_dims {
                w[k] = g.uniform(0.1, 2.0);
            }
            Some(w)
        }
    };
    let modes = ModeSet::singles(n_dims).unwrap();
    let n_commands = 1 + g.below(13);
    let commands = (0..n_commands)
        .map(|_| match g.below(4) {
            0 => Command::zeros(),
            1 => {
                let mut u = Command::zeros();
                for k in 0..n_dims {
                    u[k] = g.uniform(-2.0, 2.0);
                }
                u
            }
            _ => {
                let bits = 1 + g.below((1 << n_dims) - 1);
                let mode = ControlMode::from_bits(bits as u8).unwrap();
                let v = mode.vertex_count();
                mode.vertex(g.below(v), g.uniform(0.05, 2.0)).unwrap()
            }
        })
        .collect();
    let long = 1 + g.below(20) as u16;
    let short = 1 + g.below(long as usize) as u16;
    Case {
        goals,
        x0,
        p0,
        inference,
        dt,
        weights,
        modes,
        commands,
        horizon: Horizon { short, long },
        params: SelectionParams::paper(),
    }
}

const ALL_SPACES: [Space; 4] = [Space::R2, Space::R3, Space::Se2, Space::Se3];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Every supported space and inference.
    #[test]
    fn lanes_match_scalar(seed in any::<u64>()) {
        let case = random_case(seed, &ALL_SPACES, None);
        prop_assert!(case.check().is_ok(), "{}\n{case:?}", case.check().unwrap_err());
    }

    /// The paper's default study: R2 and R3 with the DNF, unweighted.
    #[test]
    fn lanes_match_scalar_dnf_translation(seed in any::<u64>(), radius in prop::option::of(0.2f64..3.0)) {
        let dnf = match Inference::<f64>::paper_dnf() {
            Inference::Dnf(d) => Inference::Dnf(DnfParams { proximity_radius: radius, ..d }),
            other => other,
        };
        let mut case = random_case(seed, &[Space::R2, Space::R3], Some(dnf));
        case.weights = None;
        prop_assert!(case.check().is_ok(), "{}\n{case:?}", case.check().unwrap_err());
    }
}

/// The edges of `Rollout::advance`: a zero `long` runs one period, a
/// `short` of zero or beyond `long` keeps the start.
#[test]
fn edge_horizons() {
    for seed in 0..200 {
        let mut case = random_case(seed, &ALL_SPACES, None);
        for (short, long) in [(0, 0), (0, 3), (5, 3), (1, 0), (3, 3)] {
            case.horizon = Horizon { short, long };
            if let Err(e) = case.check() {
                panic!("{e}\n{case:?}");
            }
        }
    }
}

/// More commands than one batch collects (16), translations and SE(3)
/// rotations interleaved: every rollout comes back, each the scalar one.
#[test]
fn more_commands_than_a_batch() {
    for seed in 0..300 {
        let mut case = random_case(seed, &ALL_SPACES, None);
        let base = case.commands.clone();
        let n = 17 + (seed as usize % 24);
        case.commands = (0..n)
            .map(|i| base[i % base.len()] * (1.0 + (i / base.len()) as f64 * 0.25))
            .collect();
        if let Err(e) = case.check() {
            panic!("{e}\n{case:?}");
        }
    }
}

/// A context the lanes do not run is refused, with nothing emitted.
#[test]
fn unsupported_is_refused() {
    let mut case = random_case(7, &[Space::R2], None);
    // The goals disagree with the start distribution's goal count.
    case.p0 = GoalDistribution::uniform(case.goals.len() + 1).unwrap();
    let ctx = case.ctx();
    let mut emitted = 0;
    let ok = project_point::<Lanes<4>>(
        &ctx,
        &case.p0,
        &case.x0,
        case.horizon,
        &case.commands,
        &mut |_, _| emitted += 1,
    );
    assert!(!ok);
    assert_eq!(emitted, 0);
}

/// R2, goals at (1, 0) and (-1, 0), the robot at the origin, `u = (0.5, 0)`,
/// uniform `p0`, the paper's DNF (`tau = 5`, `lambda = 1`), `dt = 0.1`,
/// one period. `cos theta = (1, -1)`, so `xi = (1 + cos) / 2 = (1, 0)` and
/// `sigma(xi) = 1 / (1 + e^-xi) - 1/2 = (0.2310585786300049, 0)`; with
/// `p = 1/n_g = 1/2` the relaxation term `(1/n_g - p) / tau` is zero, so
/// `w = p + dt lambda sigma(xi) = (0.5231058578630005, 0.5)`, normalised
/// `p = (0.511292017187382, 0.488707982812618)` (above the floor), and the
/// robot is at `(0.05, 0)`.
#[test]
fn hand_worked_dnf_step() {
    let goals = GoalSet::new(&[
        Pose::R2(Vector2::new(1.0, 0.0)),
        Pose::R2(Vector2::new(-1.0, 0.0)),
    ])
    .unwrap();
    let modes = ModeSet::singles(2).unwrap();
    let mut u = Command::zeros();
    u[0] = 0.5;
    let case = Case {
        goals,
        x0: Pose::R2(Vector2::new(0.0, 0.0)),
        p0: GoalDistribution::uniform(2).unwrap(),
        inference: Inference::paper_dnf(),
        dt: 0.1,
        weights: None,
        modes,
        commands: std::vec![u],
        horizon: Horizon::single(1),
        params: SelectionParams::paper(),
    };
    let ctx = case.ctx();
    for got in [
        lanes::<Lanes<4>>(&ctx, &case.p0, &case.x0, case.horizon, &case.commands),
        lanes::<f64x4>(&ctx, &case.p0, &case.x0, case.horizon, &case.commands),
    ] {
        let got = got.unwrap();
        let p = got[0].p().probabilities();
        assert!((p[0] - 0.511292017187382).abs() < 1e-15, "{p:?}");
        assert!((p[1] - 0.488707982812618).abs() < 1e-15, "{p:?}");
        assert!(same_pose(
            got[0].state(),
            &Pose::R2(Vector2::new(0.05, 0.0))
        ));
    }
    case.check().unwrap();
}

/// The comparison sees a one-ulp difference in any part of a rollout.
#[test]
fn comparison_catches_one_ulp() {
    let case = random_case(11, &[Space::Se2], Some(Inference::paper_dnf()));
    let ctx = case.ctx();
    let want: Vec<_> = case
        .commands
        .iter()
        .map(|u| scalar(&ctx, &case.p0, &case.x0, case.horizon, u))
        .collect();
    let got = lanes::<Lanes<4>>(&ctx, &case.p0, &case.x0, case.horizon, &case.commands).unwrap();
    compare("lanes", &want, &got).unwrap();
    let ulp = |x: f64| f64::from_bits(x.to_bits() + 1);
    let r = got[0];
    let mut p = [0.0; MAX_GOALS];
    p[..r.p().len()].copy_from_slice(r.p().probabilities());
    let n = r.p().len();
    let mut off_p = p;
    off_p[n - 1] = ulp(off_p[n - 1]);
    let Pose::Se2 { position, heading } = *r.state() else {
        panic!("not SE(2)")
    };
    let off_x = Pose::Se2 {
        position,
        heading: ulp(heading),
    };
    for (p1, ps, x) in [
        (
            GoalDistribution::from_lanes(off_p, n),
            *r.p_short(),
            *r.state(),
        ),
        (*r.p(), GoalDistribution::from_lanes(off_p, n), *r.state()),
        (*r.p(), *r.p_short(), off_x),
    ] {
        let mut bad = got.clone();
        bad[0] = Rollout::from_end(p1, ps, x);
        assert!(compare("perturbed", &want, &bad).is_err());
    }
}

/// The SE(2) wrap, lane by lane, on the inputs where its branches meet:
/// around every odd multiple of `pi` up to a few hundred, at magnitudes
/// where the remainder loses its digits, and the special values.
#[test]
fn wrap_angle_matches_scalar() {
    let pi = core::f64::consts::PI;
    let mut xs = std::vec![
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        1e15,
        -1e15,
        1e16,
        -1e16,
        1e300,
        -1e300,
        f64::MAX,
        f64::MIN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    for k in -301..=301 {
        let x = f64::from(k) * pi;
        for d in -4i64..=4 {
            xs.push(f64::from_bits((x.to_bits() as i64 + d) as u64));
        }
    }
    let g = &mut Gen(5);
    for _ in 0..4000 {
        xs.push(g.uniform(-40.0, 40.0));
    }
    while xs.len() % 8 != 0 {
        xs.push(pi);
    }
    for c in xs.chunks_exact(8) {
        let want: Vec<f64> = c.iter().map(|&x| crate::real::wrap_angle(x)).collect();
        let a4 = [c[0], c[1], c[2], c[3]];
        let got4 = wrap_angle(Lanes(a4)).0;
        let gotw = wrap_angle(f64x4::new(a4)).to_array();
        let got8 = wrap_angle(Lanes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])).0;
        assert!(same_all(&got4, &want[..4]), "{c:?}: {got4:?} {want:?}");
        assert!(same_all(&gotw, &want[..4]), "{c:?}: {gotw:?} {want:?}");
        assert!(same_all(&got8, &want), "{c:?}: {got8:?} {want:?}");
    }
}

/// Finite DNF weights whose sum overflows: the lanes hand the update to the
/// scalar code's scaled normalisation, for those lanes only.
#[test]
fn overflowing_weights_take_the_scalar_normalisation() {
    let goals = GoalSet::new(&[
        Pose::R2(Vector2::new(1.0, 0.0)),
        Pose::R2(Vector2::new(2.0, 0.0)),
        Pose::R2(Vector2::new(0.0, 1.0)),
    ])
    .unwrap();
    let mut ahead = Command::zeros();
    ahead[0] = 0.5;
    let mut up = Command::zeros();
    up[1] = 0.5;
    let case = Case {
        goals,
        x0: Pose::R2(Vector2::new(0.0, 0.0)),
        p0: GoalDistribution::uniform(3).unwrap(),
        inference: Inference::Dnf(DnfParams {
            tau_moving: 1e300,
            tau_idle: 1e300,
            lambda: 5.0,
            proximity_radius: None,
        }),
        // `p + dt lambda sigma(1)` is about 1.2e308 for each goal ahead.
        dt: 1e308,
        weights: None,
        modes: ModeSet::singles(2).unwrap(),
        commands: std::vec![ahead, up, Command::zeros(), ahead, -ahead],
        horizon: Horizon::single(1),
        params: SelectionParams::paper(),
    };
    let ctx = case.ctx();
    let total: f64 = {
        let r = scalar(&ctx, &case.p0, &case.x0, case.horizon, &ahead);
        r.p().probabilities().iter().sum()
    };
    assert!((total - 1.0).abs() < 1e-12);
    case.check().unwrap();
}
