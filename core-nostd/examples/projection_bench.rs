//! Times the lane-wise forward projection against the scalar rollouts:
//! nanoseconds per rollout for batches like one ENT selection's (the
//! vertex commands of every single-dimension mode, horizon 10, 3 goals, the
//! paper's DNF), in R2 (4 commands) and R3 (6 commands).
//!
//! Scalar and lane runs alternate, many short runs each, and the best run
//! of each counts: on a shared machine, that is the run least disturbed by
//! other work.
//!
//! ```text
//! cargo run -p intent-core --features lanes --release --example projection_bench
//! ```
//!
//! Each run also checks that the lanes agree with the scalar rollouts bit
//! for bit.

// Calling a `#[target_feature]` function is unsafe: the caller promises the
// CPU has the feature. Each call is guarded by run-time detection.
#![allow(unsafe_code)]

use intent_core::lanes::{self, Lanes, Projected, Vector, f64x4};
use intent_core::selection::{Horizon, SelectionContext};
use intent_core::{
    Command, GoalDistribution, GoalSet, Inference, MAX_DIMS, MAX_GOALS, ModeSet, PointRobot, Pose,
    SelectionParams, Space,
};
use nalgebra::{Vector2, Vector3};
use std::hint::black_box;
use std::time::Instant;

/// Selections (batches) per run.
const REPS: usize = 2000;
const RUNS: usize = 101;

type Ctx<'a> = SelectionContext<'a, f64, PointRobot>;

/// One batch: the context's parts, the snapshot, the commands.
struct Scene {
    goals: GoalSet<f64>,
    x0: Pose<f64>,
    p0: GoalDistribution<f64>,
    modes: ModeSet,
    commands: Vec<Command<f64>>,
}

fn scene(space: Space) -> Scene {
    let (goals, x0) = match space {
        Space::R2 => (
            vec![
                Pose::R2(Vector2::new(0.5, 0.3)),
                Pose::R2(Vector2::new(0.5, -0.3)),
                Pose::R2(Vector2::new(-0.2, 0.6)),
            ],
            Pose::R2(Vector2::new(0.05, -0.02)),
        ),
        _ => (
            vec![
                Pose::R3(Vector3::new(0.5, 0.3, 0.1)),
                Pose::R3(Vector3::new(0.5, -0.3, 0.2)),
                Pose::R3(Vector3::new(-0.2, 0.6, -0.1)),
            ],
            Pose::R3(Vector3::new(0.05, -0.02, 0.01)),
        ),
    };
    let modes = ModeSet::singles(space.n_dims()).unwrap();
    let commands = modes.modes().iter().flat_map(|m| m.vertices(0.2)).collect();
    Scene {
        goals: GoalSet::new(&goals).unwrap(),
        x0,
        p0: GoalDistribution::from_weights(&[0.5, 0.3, 0.2]).unwrap(),
        modes,
        commands,
    }
}

type Projector = fn(&Ctx<'_>, &Scene, Horizon, &mut [Projected]);

fn scalar(ctx: &Ctx<'_>, s: &Scene, h: Horizon, out: &mut [Projected]) {
    lanes::project_scalar(ctx, &s.p0, &s.x0, h, &s.commands, out);
}

fn baseline<V: Vector>(ctx: &Ctx<'_>, s: &Scene, h: Horizon, out: &mut [Projected]) {
    assert!(lanes::project::<V>(ctx, &s.p0, &s.x0, h, &s.commands, out));
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2_lanes4(ctx: &Ctx<'_>, s: &Scene, h: Horizon, out: &mut [Projected]) {
    assert!(lanes::project::<Lanes<4>>(
        ctx,
        &s.p0,
        &s.x0,
        h,
        &s.commands,
        out
    ));
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn avx512_lanes8(ctx: &Ctx<'_>, s: &Scene, h: Horizon, out: &mut [Projected]) {
    assert!(lanes::project::<Lanes<8>>(
        ctx,
        &s.p0,
        &s.x0,
        h,
        &s.commands,
        out
    ));
}

#[cfg(target_arch = "x86_64")]
fn avx2(ctx: &Ctx<'_>, s: &Scene, h: Horizon, out: &mut [Projected]) {
    // SAFETY: `main` lists this projector only after
    // `is_x86_feature_detected!("avx2")`.
    unsafe { avx2_lanes4(ctx, s, h, out) }
}

#[cfg(target_arch = "x86_64")]
fn avx512(ctx: &Ctx<'_>, s: &Scene, h: Horizon, out: &mut [Projected]) {
    // SAFETY: `main` lists this projector only after
    // `is_x86_feature_detected!("avx512f")`.
    unsafe { avx512_lanes8(ctx, s, h, out) }
}

fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

fn same_projected(a: &Projected, b: &Projected) -> bool {
    let dist = |x: &GoalDistribution<f64>, y: &GoalDistribution<f64>| {
        x.len() == y.len()
            && x.probabilities()
                .iter()
                .zip(y.probabilities())
                .all(|(&p, &q)| same(p, q))
    };
    let pos = |p: &Pose<f64>| p.position3();
    dist(&a.p, &b.p)
        && dist(&a.p_short, &b.p_short)
        && pos(&a.state)
            .iter()
            .zip(pos(&b.state).iter())
            .all(|(&x, &y)| same(x, y))
}

/// One run of `REPS` batches, in ns per rollout.
fn run(f: Projector, ctx: &Ctx<'_>, s: &Scene, h: Horizon, out: &mut [Projected]) -> f64 {
    let t = Instant::now();
    for _ in 0..REPS {
        f(black_box(ctx), black_box(s), h, out);
        black_box(&mut *out);
    }
    t.elapsed().as_nanos() as f64 / (REPS * s.commands.len()) as f64
}

fn main() {
    let mut projectors: Vec<(&str, Projector)> = vec![
        ("scalar", scalar),
        ("f64x4 (baseline)", baseline::<f64x4>),
        ("Lanes<4> (baseline)", baseline::<Lanes<4>>),
    ];
    #[cfg(target_arch = "x86_64")]
    {
        if is_x86_feature_detected!("avx2") {
            projectors.push(("Lanes<4> (avx2)", avx2));
        }
        if is_x86_feature_detected!("avx512f") {
            projectors.push(("Lanes<8> (avx512f)", avx512));
        }
    }
    let inference = Inference::paper_dnf();
    let params = SelectionParams::paper();
    let horizon = Horizon::single(10);
    for space in [Space::R2, Space::R3] {
        let s = scene(space);
        let kinematics = PointRobot { space };
        let ctx = SelectionContext {
            kinematics: &kinematics,
            goals: &s.goals,
            inference: &inference,
            dt: 0.1,
            params: &params,
            modes: &s.modes,
            greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
            weights: None,
        };
        let blank = Projected {
            p: s.p0,
            p_short: s.p0,
            state: s.x0,
        };
        let mut want = vec![blank; s.commands.len()];
        scalar(&ctx, &s, horizon, &mut want);
        let mut outs: Vec<Vec<Projected>> = projectors
            .iter()
            .map(|_| vec![blank; s.commands.len()])
            .collect();
        let mut best = vec![f64::INFINITY; projectors.len()];
        for _ in 0..RUNS {
            for ((&(_, f), out), b) in projectors.iter().zip(&mut outs).zip(&mut best) {
                *b = b.min(run(f, &ctx, &s, horizon, out));
            }
        }
        println!(
            "{space}: {} goals, {} vertex commands, horizon {}, DNF",
            s.goals.len(),
            s.commands.len(),
            horizon.long
        );
        let base = best.first().copied().unwrap_or(f64::NAN);
        for ((name, _), (t, out)) in projectors.iter().zip(best.iter().zip(&outs)) {
            let ok = out.iter().zip(&want).all(|(a, b)| same_projected(a, b));
            println!(
                "  {name:<22} {t:8.1} ns/rollout  x{:.2}  {}",
                base / t,
                if ok { "bit-identical" } else { "MISMATCH" }
            );
        }
    }
}
