//! Rollouts across SIMD lanes, on the widest vector unit this machine has.
//!
//! The core's lane-wise projection ([`intent_core::lanes::project_point`])
//! is generic over its lane type, and is compiled for the target features
//! of the function it is inlined into. So this module has one function per
//! instruction set, each compiled for it with `#[target_feature]` and each
//! running the core's code with as many `f64` lanes as one register holds
//! (8 with AVX-512, 4 with AVX2, 2 with SSE2, the x86-64 baseline). Which
//! one runs is decided once, at run time, from what the processor reports:
//! one build serves every x86-64. Every lane computes what the scalar code
//! computes, so the path never changes a result (`--simd off` checks it).
//!
//! The core is generic over its precision and model; the lane-wise code is
//! written for `f64` point robots, the studies' case. [`project_f64`]
//! recognises that case by the types themselves (the precision is `f64`
//! exactly when the period's type is) and otherwise declines.

use intent_core::lanes::{Lanes, f64x4, project_point};
use intent_core::selection::{BATCH, Emit, Horizon, Rollout, SelectionContext, Snapshot};
use intent_core::{
    Command, GoalDistribution, GoalSet, Inference, Kinematics, MAX_DIMS, MAX_GOALS, PointRobot,
    Pose, Real, SelectionParams,
};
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
    /// Four lanes, 256-bit AVX2.
    Avx2,
    /// Eight lanes, 512-bit AVX-512.
    Avx512,
}

impl LanePath {
    /// For reports: the instruction set and lane count.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Off => "scalar (--simd off)",
            Self::Baseline => "SSE2, 4 lanes in 2 registers",
            Self::Avx2 => "AVX2, 4 lanes",
            Self::Avx512 => "AVX-512, 8 lanes",
        }
    }

    fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let avx2 = std::arch::is_x86_feature_detected!("avx2");
            if avx2 && std::arch::is_x86_feature_detected!("avx512f") {
                return Self::Avx512;
            }
            if avx2 {
                return Self::Avx2;
            }
        }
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

/// Projects the batch across lanes when the context is an `f64` point
/// robot's, handing each rollout to `emit`; false, with nothing emitted,
/// otherwise (or when the core has no lane-wise form of the context).
pub(super) fn project_f64<R: Real, K: Kinematics<R>>(
    robot: PointRobot,
    ctx: &SelectionContext<'_, R, K>,
    at: &Snapshot<'_, R, K::State>,
    horizon: Horizon,
    commands: &[Command<R>],
    emit: &mut Emit<'_, R, K::State>,
) -> bool {
    let typed = || {
        let dt = *(&ctx.dt as &dyn Any).downcast_ref::<f64>()?;
        let weights = match ctx.weights {
            Some(w) => Some((w as &dyn Any).downcast_ref::<Command<f64>>()?),
            None => None,
        };
        let ctx = SelectionContext {
            kinematics: &robot,
            goals: (ctx.goals as &dyn Any).downcast_ref::<GoalSet<f64>>()?,
            inference: (ctx.inference as &dyn Any).downcast_ref::<Inference<f64>>()?,
            dt,
            params: (ctx.params as &dyn Any).downcast_ref::<SelectionParams<f64>>()?,
            modes: ctx.modes,
            greedy_scale: (ctx.greedy_scale as &dyn Any)
                .downcast_ref::<[[f64; MAX_DIMS]; MAX_GOALS]>()?,
            weights,
        };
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

/// The lane-wise projection on this process's [`path`]. The calls into the
/// functions compiled for wider units are this crate's only `unsafe`
/// operations besides the process reaper's: calling a `#[target_feature]`
/// function on a processor without the feature is undefined, and `path` is
/// what rules that out.
#[allow(unsafe_code)]
fn run_lanes(
    ctx64: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    us: &[Command<f64>],
    emit: &mut Emit<'_, f64, Pose<f64>>,
) -> bool {
    let n = us.len();
    match path() {
        LanePath::Off => false,
        LanePath::Baseline => project_point::<f64x4>(ctx64, p0, x0, horizon, us, emit),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `path` returns `Avx2` only when the processor reports
        // AVX2 (`is_x86_feature_detected!`), which is all this function's
        // target feature requires.
        LanePath::Avx2 => unsafe { avx2(ctx64, p0, x0, horizon, us, emit) },
        // Four rollouts or fewer (R2's ENT and KL) would leave half of
        // eight lanes padding: four AVX2 lanes do them in one pass.
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `path` returns `Avx512` only when the processor reports
        // both AVX-512F and AVX2.
        LanePath::Avx512 if n <= 4 => unsafe { avx2(ctx64, p0, x0, horizon, us, emit) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        LanePath::Avx512 => unsafe { avx512(ctx64, p0, x0, horizon, us, emit) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => project_point::<f64x4>(ctx64, p0, x0, horizon, us, emit),
    }
}

/// [`project_point`] with four lanes, compiled for AVX2 (256-bit).
#[cfg(target_arch = "x86_64")]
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

/// [`project_point`] with eight lanes, compiled for AVX-512F (512-bit).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn avx512(
    ctx: &SelectionContext<'_, f64, PointRobot>,
    p0: &GoalDistribution<f64>,
    x0: &Pose<f64>,
    horizon: Horizon,
    commands: &[Command<f64>],
    emit: &mut Emit<'_, f64, Pose<f64>>,
) -> bool {
    project_point::<Lanes<8>>(ctx, p0, x0, horizon, commands, emit)
}
