//! Lane-wise ports of the `libm` functions the projection calls, bit for bit.
//!
//! Enabled by the `lanes` feature (which brings in the `wide` crate, built
//! without `std`). It is the kernel layer for a lane-wise forward
//! projection on the host, in which several rollouts of the selection's
//! projection run side by side in the lanes of one SIMD register, and that
//! projection for the point robots ([`project_point`], [`project`], in
//! `projection`, with the SO(3) operations of SE(3)'s rotating rollouts in
//! `rotation`) and for the six-joint arm ([`project_arm`], in `arm`), bit
//! for bit the scalar rollouts'. A host reaches it
//! through a [`Projector`](crate::selection::Projector): host-sim's runs it
//! on the widest vector unit it finds at run time.
//!
//! # Why lanes
//!
//! Mode selection is the core's hot path: for every candidate mode it rolls
//! the goal distribution forward under each of the mode's extreme commands,
//! and each step of each rollout calls `exp`, `acos`, `sqrt` (inference),
//! `log2` (entropy and KL divergence) and, for rotations, `atan2`. The
//! rollouts are independent and do the same work in the same order, so they
//! map onto SIMD lanes: one rollout per lane, four `f64` lanes in an
//! [`f64x4`] or `N` in a [`Lanes<N>`]. A scalar `libm` call per lane would serialise exactly the part
//! that is expensive; these kernels evaluate four arguments at once.
//!
//! # The exactness contract
//!
//! The core promises the same bits for the same inputs on every target (an
//! x86-64 study machine and a Cortex-M firmware). A lane-wise projection can
//! keep that promise only if every lane computes exactly what the scalar
//! code computes. So each kernel here is a *port*, not an approximation of
//! its own: for every input, lane `i` of `f(x)` has the bits of
//! `libm::f(x[i])` (NaN results are compared as a class: where `libm`
//! returns a NaN, the lane holds a NaN, not necessarily with the same
//! payload or sign). The ports follow these rules:
//!
//! * **The same IEEE operations, in the same order, on the same operands.**
//!   Every `+`, `-`, `*`, `/` of the scalar code appears once per lane, with
//!   the same association (Rust never reassociates floating-point
//!   arithmetic) and the same constants (copied from `libm`'s source).
//! * **No fused multiply-add.** A fused `a * b + c` rounds once where the
//!   scalar code rounds twice. The kernels never call `mul_add` (nor
//!   `wide`'s `mul_add`, which is fused where the target has FMA), and Rust
//!   does not contract `a * b + c` into an FMA on its own.
//! * **Branches are computed both ways and selected per lane.** Where the
//!   scalar code branches on the input's bits (range reduction, special
//!   values), the kernel evaluates the paths for all lanes and each lane
//!   takes the result of the path its own input would have taken. Where two
//!   paths do the same arithmetic with different operands (`acos`'s three
//!   intervals, `atan`'s four reduction intervals) the operands are selected
//!   first and the arithmetic is done once. Integer comparisons of musl's
//!   "high word" become float comparisons of `|x|` against the float whose
//!   bits are that high word followed by zeros, which order the same way
//!   for every non-NaN input; NaN lanes are handled first.
//! * **Table lookups are per-lane gathers** (`atan`'s `atanhi` / `atanlo`).
//! * **Integer steps stay exact**: `exp`'s `k` and `scalbn`'s exponent are
//!   integer-valued `f64`s (truncation by adding and subtracting `2^52`),
//!   and `log`'s exponent extraction is done on the bits.
//!
//! The tests compare every kernel lane by lane with the scalar function on
//! random bit patterns (every sign, exponent and payload, subnormals and
//! NaNs included), random values in each function's interesting ranges, the
//! neighbours (a few ulps either way) of every breakpoint of the scalar
//! code, and a fixed list of special inputs (`+-0`, the smallest subnormal,
//! `+-inf`, NaN, the overflow and underflow thresholds), and one test shows
//! that the comparison does fail on a one-ulp difference.
//!
//! # The vector square root
//!
//! [`sqrt`] is the vector instruction (`sqrtpd` on SSE2, `vsqrtpd` on AVX)
//! through `wide`. IEEE 754 requires the square root to be correctly
//! rounded, so it has exactly one right answer per input, and the vector
//! instruction gives the same bits as `libm::sqrt` (which is itself the
//! scalar `sqrtsd` on x86-64, and a correctly rounded software routine on
//! the Cortex-M targets); the tests check it like the other kernels.
//!
//! The pitfall is not the bits but the speed. `libm`'s x86-64 square root is
//! inline assembly that always emits the legacy-SSE encoding `sqrtsd`. Built
//! with AVX enabled (for example `-C target-cpu=x86-64-v3`), the surrounding
//! code uses VEX-encoded (`v`-prefixed) instructions, and mixing the two
//! encodings with dirty upper register halves costs a transition penalty or
//! a false dependency on every call; a build of the core for
//! `x86-64-v3` ran about five times slower for that reason. The lane
//! kernels avoid it: inside them the square root is `wide`'s, encoded like
//! the code around it. Code that mixes scalar `libm::sqrt` calls with AVX
//! lanes should keep the scalar calls out of the AVX regions.
//!
//! # One build, the widest vector unit: run-time dispatch
//!
//! Every kernel is generic over [`Vector`]: [`f64x4`] (from `wide`) or
//! [`Lanes<N>`], a plain array of `N` lanes. `wide` fixes its representation
//! when it is compiled, from `cfg(target_feature)`: in a baseline x86-64
//! build its `f64x4` is two SSE2 registers even inside a function compiled
//! with `#[target_feature(enable = "avx2")]` (the inlined code comes out as
//! 128-bit VEX instructions). [`Lanes<N>`] has no fixed representation: its
//! lane-by-lane `f64` operations are vectorised for the target features of
//! the function the kernel is inlined into, so `Lanes<4>` inside an `avx2`
//! function is 256-bit code and `Lanes<8>` inside an `avx512f` function is
//! 512-bit code, from one build. The kernels are `#[inline(always)]` for that
//! reason: a kernel compiled out of line is compiled for the baseline.
//!
//! A caller on the host (not this crate, which has no `unsafe`) writes one
//! function per instruction set, each `#[target_feature(enable = ...)]` and
//! each calling the same generic projection with its lane type, and picks
//! one at run time with `is_x86_feature_detected!`; the call into the chosen
//! function is the one `unsafe` operation. All instantiations give the same
//! bits: the tests run every kernel as `f64x4`, `Lanes<4>` and `Lanes<8>`
//! against scalar `libm`.
//!
//! # Which functions
//!
//! The core's [`Real`](crate::Real) trait routes every transcendental to
//! `libm`. For `f64`, the selection's projection (inference, the
//! distribution's entropy and KL divergence, the motion models) calls
//! [`exp`], [`log2`], [`acos`] (on an argument clamped with `fmin` / `fmax`,
//! [`acos_clamped`]), [`sqrt`], [`atan2`] (with [`atan`]), [`floor`] (angle
//! wrapping in SE(2)), [`fabs`], [`fmax`], [`fmin`]; the seeded projection's
//! sampling adds [`log`] and [`cos`]; SE(3) rotations and arm kinematics add
//! [`sin`] and [`cos`] (whose lanes with `|x| >= 2^20 pi/2`, beyond the
//! ported argument reduction, are recomputed with scalar `libm`).
//!
//! The `f32` instantiation (the firmware's) calls the `f32` functions; of
//! those, [`expf`], [`logf`], [`log2f`], [`sqrtf`], [`acosf`], [`atanf`],
//! [`atan2f`], [`sinf`] and [`cosf`] are ported, with [`fabsf`], [`fmaxf`],
//! [`fminf`], [`floorf`] and [`acosf_clamped`], on [`f32x8`] only (not
//! generic over a lane type).

mod arm;
mod basic;
mod exp;
mod inv_trig;
mod log;
pub(crate) mod projection;
mod rotation;
mod single;
mod support;
mod trig;
mod vector;

// The kernels' and the projection's bit-for-bit tests sweep millions of
// inputs and inline whole projections into each test: they run in release
// (`cargo test --release -p intent-core --features lanes`, as `scripts/test`
// does), where they take seconds; a debug build would take many minutes
// and overflow a test thread's stack.
#[cfg(all(test, not(debug_assertions)))]
mod arm_tests;
#[cfg(all(test, not(debug_assertions)))]
mod projection_tests;
#[cfg(all(test, not(debug_assertions)))]
mod rotation_tests;
#[cfg(all(test, not(debug_assertions)))]
mod tests;

pub use arm::project_arm;
pub use basic::{fabs, floor, fmax, fmin, sqrt};
pub use exp::exp;
pub use inv_trig::{acos, acos_clamped, atan, atan2};
pub use log::{log, log2};
pub use projection::{Projected, project, project_point, project_scalar};
pub use single::{
    acosf, acosf_clamped, atan2f, atanf, cosf, expf, fabsf, floorf, fmaxf, fminf, log2f, logf,
    sinf, sqrtf,
};
pub use trig::{cos, sin};
pub use vector::{Bits, LaneBits, Lanes, Vector};
pub use wide::{f32x8, f64x4};
