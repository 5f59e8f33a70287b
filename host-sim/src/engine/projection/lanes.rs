//! Rollouts across SIMD lanes, on the widest vector unit this machine has.
//!
//! The core's lane-wise projection ([`intent_core::lanes::project_point`])
//! is generic over its lane type, and is compiled for the target features
//! of the function it is inlined into. So this module has one function per
//! instruction set, each compiled for it with `#[target_feature]`: four
//! lanes in one 256-bit register with AVX2, or in two SSE2 registers (the
//! x86-64 baseline). Which one runs is decided once, at run time, from what
//! the processor reports: one build serves every x86-64. There is no
//! AVX-512 function: measured on an AVX-512 machine, eight lanes there were
//! slower per rollout than four under AVX2 (R2, 4 rollouts: 1822 against
//! 548 ns; R3, 6 rollouts: 940 against 630 ns, the core's
//! `projection_bench`), and again on a Zen 5 with `avx512f`, `dq`, `vl`
//! and `bw` enabled, for batches of more than four only (the SE(3) study
//! 20-25 % slower); and each function is one more compilation of the
//! whole projection. Every lane computes what the scalar code
//! computes, so the path never changes a result (`--simd off` checks it).
//!
//! Without the crate's `simd` feature (on by default) none of the
//! lane-wise code is compiled and [`path`] is always [`LanePath::Off`]:
//! builds that do not need the speed (the fuzz targets, and the Python
//! wheel unless asked) skip the cost of compiling the projection once per
//! path.
//!
//! The core is generic over its precision and model; the lane-wise code is
//! written for `f64` point robots and the `f64` six-joint arm, the
//! studies' cases. [`project_f64`] and [`project_arm_f64`] recognise them
//! by the types themselves (the precision is `f64` exactly when the
//! period's type is) and otherwise decline.

#[cfg(feature = "simd")]
use intent_core::arm::{Arm, Joints};
#[cfg(feature = "simd")]
use intent_core::lanes::{Lanes, f64x4, project_arm, project_point};
#[cfg(feature = "simd")]
use intent_core::selection::{BATCH, Rollout};
use intent_core::selection::{Emit, Horizon, SelectionContext, Snapshot};
#[cfg(feature = "simd")]
use intent_core::{
    Command, GoalDistribution, GoalSet, Inference, MAX_DIMS, MAX_GOALS, Pose, SelectionParams,
};
use intent_core::{Kinematics, PointRobot, Real};
#[cfg(feature = "simd")]
use std::any::Any;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

/// Which lane-wise code runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LanePath {
    /// Rollouts one at a time (`--simd off`).
    Off,
    /// Four lanes in two SSE2 registers (every x86-64; or the target's
    /// baseline elsewhere).
    Baseline,
    /// Four lanes, 256-bit AVX2 (also on AVX-512 machines: see the module
    /// documentation).
    Avx2,
}

impl LanePath {
    /// For reports: the instruction set and lane count.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Off if cfg!(feature = "simd") => "scalar (--simd off)",
            Self::Off => "scalar (built without the simd feature)",
            Self::Baseline => "SSE2, 4 lanes in 2 registers",
            Self::Avx2 => "AVX2, 4 lanes",
        }
    }

    fn detect() -> Self {
        #[cfg(not(feature = "simd"))]
        return Self::Off;
        #[cfg(all(feature = "simd", target_arch = "x86_64"))]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                return Self::Avx2;
            }
        }
        #[cfg(feature = "simd")]
        Self::Baseline
    }
}

static LANES_ON: AtomicBool = AtomicBool::new(true);
static DETECTED: OnceLock<LanePath> = OnceLock::new();

/// Allows the lane-wise projection (the default) or forces rollouts one
/// at a time, for the whole process.
pub fn set_lanes(on: bool) {
    LANES_ON.store(on, Ordering::Relaxed);
}

/// The path this process runs.
pub fn path() -> LanePath {
    if LANES_ON.load(Ordering::Relaxed) {
        *DETECTED.get_or_init(LanePath::detect)
    } else {
        LanePath::Off
    }
}

/// The context as the `f64` context it is (the precision is `f64` exactly
/// when the period's type is), over `kinematics` (the same model, typed):
/// `None` in any other precision.
#[cfg(feature = "simd")]
fn as_f64<'a, R: Real, K: Kinematics<R>, K64: Kinematics<f64>>(
    ctx: &SelectionContext<'a, R, K>,
    kinematics: &'a K64,
) -> Option<SelectionContext<'a, f64, K64>> {
    let dt = *(&ctx.dt as &dyn Any).downcast_ref::<f64>()?;
    let weights = match ctx.weights {
        Some(w) => Some((w as &dyn Any).downcast_ref::<Command<f64>>()?),
        None => None,
    };
    Some(SelectionContext {
        kinematics,
        goals: (ctx.goals as &dyn Any).downcast_ref::<GoalSet<f64>>()?,
        inference: (ctx.inference as &dyn Any).downcast_ref::<Inference<f64>>()?,
        dt,
        params: (ctx.params as &dyn Any).downcast_ref::<SelectionParams<f64>>()?,
        modes: ctx.modes,
        greedy_scale: (ctx.greedy_scale as &dyn Any)
            .downcast_ref::<[[f64; MAX_DIMS]; MAX_GOALS]>()?,
        weights,
    })
}

/// Projects the batch across lanes when the context is an `f64` point
/// robot's, handing each rollout to `emit`; false, with nothing emitted,
/// otherwise (or when the core has no lane-wise form of the context).
#[cfg(feature = "simd")]
pub(super) fn project_f64<R: Real, K: Kinematics<R>>(
    robot: PointRobot,
    ctx: &SelectionContext<'_, R, K>,
    at: &Snapshot<'_, R, K::State>,
    horizon: Horizon,
    commands: &[Command<R>],
    emit: &mut Emit<'_, R, K::State>,
) -> bool {
    let typed = || {
        let ctx = as_f64(ctx, &robot)?;
        let p0 = (at.p0 as &dyn Any).downcast_ref::<GoalDistribution<f64>>()?;
        let x0 = (at.x0 as &dyn Any).downcast_ref::<Pose<f64>>()?;
        Some((ctx, p0, x0))
    };
    let Some((ctx64, p0, x0)) = typed() else {
        return false;
    };
    let n = commands.len().min(BATCH);
    let mut u64s = [Command::<f64>::zeros(); BATCH];
    for (dst, u) in u64s.iter_mut().zip(commands) {
        // Exact: `R` is `f64` here.
        *dst = u.map(|x| x.to_f64());
    }
    // The rollouts come back as `f64` point-robot rollouts, which is what
    // `Rollout<R, K::State>` is here: the downcast cannot fail.
    let mut back = |i: usize, r: &Rollout<f64, Pose<f64>>| {
        if let Some(r) = (r as &dyn Any).downcast_ref::<Rollout<R, K::State>>() {
            emit(i, r);
        }
    };
    run_lanes(&ctx64, p0, x0, horizon, &u64s[..n], &mut back)
}

/// Without the `simd` feature there is no lane-wise code: declines.
#[cfg(not(feature = "simd"))]
pub(super) fn project_f64<R: Real, K: Kinematics<R>>(
    _robot: PointRobot,
    _ctx: &SelectionContext<'_, R, K>,
    _at: &Snapshot<'_, R, K::State>,
    _horizon: Horizon,
    _commands: &[intent_core::Command<R>],
    _emit: &mut Emit<'_, R, K::State>,
) -> bool {
    false
}

/// Projects the batch of a six-joint arm across lanes when the context is
/// `f64`, handing each rollout to `emit`; false, with nothing emitted,
/// otherwise (or when the core has no lane-wise form of the context).
#[cfg(feature = "simd")]
pub(super) fn project_arm_f64<R: Real, K: Kinematics<R>>(
    ctx: &SelectionContext<'_, R, K>,
    at: &Snapshot<'_, R, K::State>,
    horizon: Horizon,
    commands: &[Command<R>],
    emit: &mut Emit<'_, R, K::State>,
) -> bool {
    let typed = || {
        let arm = (ctx.kinematics.six_joint_arm()? as &dyn Any).downcast_ref::<Arm<f64, 6>>()?;
        let ctx = as_f64(ctx, arm)?;
        let p0 = (at.p0 as &dyn Any).downcast_ref::<GoalDistribution<f64>>()?;
        let q0 = (at.x0 as &dyn Any).downcast_ref::<Joints<f64, 6>>()?;
        Some((ctx, p0, q0))
    };
    let Some((ctx64, p0, q0)) = typed() else {
        return false;
    };
    let n = commands.len().min(BATCH);
    let mut u64s = [Command::<f64>::zeros(); BATCH];
    for (dst, u) in u64s.iter_mut().zip(commands) {
        // Exact: `R` is `f64` here.
        *dst = u.map(|x| x.to_f64());
    }
    // The rollouts come back as the `f64` arm's, which is what
    // `Rollout<R, K::State>` is here: the downcast cannot fail.
    let mut back = |i: usize, r: &Rollout<f64, Joints<f64, 6>>| {
        if let Some(r) = (r as &dyn Any).downcast_ref::<Rollout<R, K::State>>() {
            emit(i, r);
        }
    };
    run_arm_lanes(&ctx64, p0, q0, horizon, &u64s[..n], &mut back)
}

/// Without the `simd` feature there is no lane-wise code: declines.
#[cfg(not(feature = "simd"))]
pub(super) fn project_arm_f64<R: Real, K: Kinematics<R>>(
    _ctx: &SelectionContext<'_, R, K>,
    _at: &Snapshot<'_, R, K::State>,
    _horizon: Horizon,
    _commands: &[intent_core::Command<R>],
    _emit: &mut Emit<'_, R, K::State>,
) -> bool {
    false
}

/// [`project_arm`] on this process's [`path`] (see [`run_lanes`] for the
/// `unsafe` call).
#[cfg(feature = "simd")]
#[allow(unsafe_code)]
fn run_arm_lanes(
    ctx64: &SelectionContext<'_, f64, Arm<f64, 6>>,
    p0: &GoalDistribution<f64>,
    q0: &Joints<f64, 6>,
    horizon: Horizon,
    us: &[Command<f64>],
    emit: &mut Emit<'_, f64, Joints<f64, 6>>,
) -> bool {
    match path() {
        LanePath::Off => false,
        LanePath::Baseline => project_arm::<f64x4>(ctx64, p0, q0, horizon, us, emit),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `path` returns `Avx2` only when the processor reports
        // AVX2 (`is_x86_feature_detected!`), which is all this function's
        // target feature requires.
        LanePath::Avx2 => unsafe { avx2_arm(ctx64, p0, q0, horizon, us, emit) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => project_arm::<f64x4>(ctx64, p0, q0, horizon, us, emit),
    }
}

/// [`project_arm`] with four lanes, compiled for AVX2 (256-bit).
#[cfg(all(feature = "simd", target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
fn avx2_arm(
    ctx: &SelectionContext<'_, f64, Arm<f64, 6>>,
    p0: &GoalDistribution<f64>,
    q0: &Joints<f64, 6>,
    horizon: Horizon,
    commands: &[Command<f64>],
    emit: &mut Emit<'_, f64, Joints<f64, 6>>,
) -> bool {
    project_arm::<Lanes<4>>(ctx, p0, q0, horizon, commands, emit)
}

/// The lane-wise projection on this process's [`path`]. The calls into the
/// functions compiled for wider units are this crate's only `unsafe`
/// operations besides the process reaper's: calling a `#[target_feature]`
/// function on a processor without the feature is undefined, and `path` is
/// what rules that out.
#[cfg(feature = "simd")]
#[allow(unsafe_code)]
fn run_lanes(
    ctx64: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    us: &[Command<f64>],
    emit: &mut Emit<'_, f64, Pose<f64>>,
) -> bool {
    match path() {
        LanePath::Off => false,
        LanePath::Baseline => project_point::<f64x4>(ctx64, p0, x0, horizon, us, emit),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `path` returns `Avx2` only when the processor reports
        // AVX2 (`is_x86_feature_detected!`), which is all this function's
        // target feature requires.
        LanePath::Avx2 => unsafe { avx2(ctx64, p0, x0, horizon, us, emit) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => project_point::<f64x4>(ctx64, p0, x0, horizon, us, emit),
    }
}

/// [`project_point`] with four lanes, compiled for AVX2 (256-bit).
#[cfg(all(feature = "simd", target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
fn avx2(
    ctx: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    commands: &[Command<f64>],
    emit: &mut Emit<'_, f64, Pose<f64>>,
) -> bool {
    project_point::<Lanes<4>>(ctx, p0, x0, horizon, commands, emit)
}
