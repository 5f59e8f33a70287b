//! Times the lane-wise kernels against scalar `libm`: nanoseconds per
//! element on inputs in each function's range of use in the projection.
//!
//! Scalar and lane runs alternate, many short runs each, and the best run
//! of each counts: on a shared machine, that is the run least disturbed by
//! other work.
//!
//! ```text
//! cargo run -p intent-core --features lanes --release --example lanes_bench
//! ```
//!
//! Each run also checks that the two agree bit for bit (NaN as a class).

use intent_core::lanes::{self, f32x8, f64x4};
use std::hint::black_box;
use std::time::Instant;

const N: usize = 4096;
const REPS: usize = 16;
const RUNS: usize = 301;

/// A fixed-seed generator (SplitMix64) for the inputs.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0);
        lo + (hi - lo) * u
    }
}

fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

/// One run of `REPS` passes of `f`, in ns per element.
fn run(f: &mut impl FnMut()) -> f64 {
    let t = Instant::now();
    for _ in 0..REPS {
        f();
    }
    t.elapsed().as_nanos() as f64 / (REPS * N) as f64
}

/// The best times of `RUNS` alternating runs of `a` and of `b`.
fn best(mut a: impl FnMut(), mut b: impl FnMut()) -> (f64, f64) {
    let (mut ta, mut tb) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..RUNS {
        ta = ta.min(run(&mut a));
        tb = tb.min(run(&mut b));
    }
    (ta, tb)
}

fn bench1(name: &str, xs: &[f64], scalar: fn(f64) -> f64, lane: fn(f64x4) -> f64x4) {
    let mut out_s = vec![0.0; xs.len()];
    let mut out_l = vec![0.0; xs.len()];
    let (ts, tl) = best(
        || {
            for (o, &x) in out_s.iter_mut().zip(black_box(xs)) {
                *o = scalar(x);
            }
            black_box(&mut out_s);
        },
        || {
            for (o, c) in out_l.chunks_exact_mut(4).zip(black_box(xs).chunks_exact(4)) {
                let v = lane(f64x4::new([c[0], c[1], c[2], c[3]]));
                o.copy_from_slice(&v.to_array());
            }
            black_box(&mut out_l);
        },
    );
    let ok = out_s.iter().zip(&out_l).all(|(&a, &b)| same(a, b));
    println!(
        "{name:<8} scalar {ts:6.2} ns  lanes {tl:6.2} ns  speed-up {:4.2}x  {}",
        ts / tl,
        if ok { "bit-identical" } else { "MISMATCH" }
    );
    assert!(ok, "{name}: lanes differ from libm");
}

fn bench2(
    name: &str,
    ys: &[f64],
    xs: &[f64],
    scalar: fn(f64, f64) -> f64,
    lane: fn(f64x4, f64x4) -> f64x4,
) {
    let mut out_s = vec![0.0; xs.len()];
    let mut out_l = vec![0.0; xs.len()];
    let (ts, tl) = best(
        || {
            for ((o, &y), &x) in out_s.iter_mut().zip(black_box(ys)).zip(black_box(xs)) {
                *o = scalar(y, x);
            }
            black_box(&mut out_s);
        },
        || {
            let it = black_box(ys)
                .chunks_exact(4)
                .zip(black_box(xs).chunks_exact(4));
            for (o, (a, b)) in out_l.chunks_exact_mut(4).zip(it) {
                let v = lane(
                    f64x4::new([a[0], a[1], a[2], a[3]]),
                    f64x4::new([b[0], b[1], b[2], b[3]]),
                );
                o.copy_from_slice(&v.to_array());
            }
            black_box(&mut out_l);
        },
    );
    let ok = out_s.iter().zip(&out_l).all(|(&a, &b)| same(a, b));
    println!(
        "{name:<8} scalar {ts:6.2} ns  lanes {tl:6.2} ns  speed-up {:4.2}x  {}",
        ts / tl,
        if ok { "bit-identical" } else { "MISMATCH" }
    );
    assert!(ok, "{name}: lanes differ from libm");
}

fn bench32(name: &str, xs: &[f64], scalar: fn(f32) -> f32, lane: fn(f32x8) -> f32x8) {
    let xs: Vec<f32> = xs.iter().map(|&x| x as f32).collect();
    let mut out_s = vec![0.0f32; xs.len()];
    let mut out_l = vec![0.0f32; xs.len()];
    let (ts, tl) = best(
        || {
            for (o, &x) in out_s.iter_mut().zip(black_box(&xs)) {
                *o = scalar(x);
            }
            black_box(&mut out_s);
        },
        || {
            for (o, c) in out_l
                .chunks_exact_mut(8)
                .zip(black_box(&xs).chunks_exact(8))
            {
                let v = lane(f32x8::new([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]));
                o.copy_from_slice(&v.to_array());
            }
            black_box(&mut out_l);
        },
    );
    let ok = out_s
        .iter()
        .zip(&out_l)
        .all(|(&a, &b)| (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits());
    println!(
        "{name:<8} scalar {ts:6.2} ns  lanes {tl:6.2} ns  speed-up {:4.2}x  {}",
        ts / tl,
        if ok { "bit-identical" } else { "MISMATCH" }
    );
    assert!(ok, "{name}: lanes differ from libm");
}

/// The `f32` kernels behind a call boundary.
macro_rules! out_of_line32 {
    ($($name:ident: $f:path;)*) => {
        $(#[inline(never)]
        fn $name(x: f32x8) -> f32x8 {
            $f(x)
        })*
    };
}

out_of_line32! {
    lanes_expf: lanes::expf;
    lanes_log2f: lanes::log2f;
    lanes_acosf: lanes::acosf;
    lanes_sinf: lanes::sinf;
    lanes_sqrtf: lanes::sqrtf;
}

/// The kernels behind a call boundary, so that each is compiled once, as a
/// caller would see it (and can be found in a disassembly).
macro_rules! out_of_line {
    ($($name:ident: $f:path;)*) => {
        $(#[inline(never)]
        fn $name(x: f64x4) -> f64x4 {
            $f(x)
        })*
    };
}

out_of_line! {
    lanes_exp: lanes::exp;
    lanes_log: lanes::log;
    lanes_log2: lanes::log2;
    lanes_acos: lanes::acos;
    lanes_atan: lanes::atan;
    lanes_sqrt: lanes::sqrt;
    lanes_floor: lanes::floor;
    lanes_sin: lanes::sin;
    lanes_cos: lanes::cos;
}

#[inline(never)]
fn lanes_atan2(y: f64x4, x: f64x4) -> f64x4 {
    lanes::atan2(y, x)
}

#[inline(never)]
fn lanes_fmax(y: f64x4, x: f64x4) -> f64x4 {
    lanes::fmax(y, x)
}

fn main() {
    let mut g = SplitMix(23);
    let mut draw = |lo: f64, hi: f64| -> Vec<f64> { (0..N).map(|_| g.uniform(lo, hi)).collect() };
    // Likelihood exponents, probabilities, clamped cosines, rotation angles.
    let exps = draw(-20.0, 0.5);
    let probs = draw(1e-6, 1.0);
    let cosines = draw(-1.0, 1.0);
    let ys = draw(-2.0, 2.0);
    let xs = draw(-2.0, 2.0);
    let squares = draw(0.0, 4.0);
    let angles = draw(-10.0, 10.0);

    println!(
        "ns per element, {N} elements x {REPS} passes, best of {RUNS} runs; \
         lanes = f64x4 ({})",
        if cfg!(target_feature = "avx") {
            "256-bit AVX"
        } else {
            "2 x 128-bit SSE2"
        }
    );
    bench1("exp", &exps, libm::exp, lanes_exp);
    bench1("log", &probs, libm::log, lanes_log);
    bench1("log2", &probs, libm::log2, lanes_log2);
    bench1("acos", &cosines, libm::acos, lanes_acos);
    bench1("atan", &ys, libm::atan, lanes_atan);
    bench2("atan2", &ys, &xs, libm::atan2, lanes_atan2);
    bench1("sqrt", &squares, libm::sqrt, lanes_sqrt);
    bench1("sin", &angles, libm::sin, lanes_sin);
    bench1("cos", &angles, libm::cos, lanes_cos);
    bench1("floor", &angles, libm::floor, lanes_floor);
    bench2("fmax", &ys, &xs, libm::fmax, lanes_fmax);
    println!("f32: lanes = f32x8");
    bench32("expf", &exps, libm::expf, lanes_expf);
    bench32("log2f", &probs, libm::log2f, lanes_log2f);
    bench32("acosf", &cosines, libm::acosf, lanes_acosf);
    bench32("sinf", &angles, libm::sinf, lanes_sinf);
    bench32("sqrtf", &squares, libm::sqrtf, lanes_sqrtf);
}
