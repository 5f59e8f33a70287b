//! Every kernel against its scalar `libm` function, lane by lane, by bits.

#![allow(clippy::excessive_precision)]

use super::*;
use proptest::prelude::*;
use std::string::String;
use std::vec::Vec;

/// Same bits, or both NaN.
fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

/// A lane-wise kernel of one argument, instantiated for `f64x4` and for
/// array lanes of 4 and 8, and the scalar function it ports.
#[derive(Clone, Copy)]
struct Unary {
    name: &'static str,
    lane: fn(f64x4) -> f64x4,
    arr4: fn(Lanes<4>) -> Lanes<4>,
    arr8: fn(Lanes<8>) -> Lanes<8>,
    scalar: fn(f64) -> f64,
}

/// A lane-wise kernel of two arguments and the scalar function it ports.
#[derive(Clone, Copy)]
struct Binary {
    name: &'static str,
    lane: fn(f64x4, f64x4) -> f64x4,
    arr4: fn(Lanes<4>, Lanes<4>) -> Lanes<4>,
    arr8: fn(Lanes<8>, Lanes<8>) -> Lanes<8>,
    scalar: fn(f64, f64) -> f64,
}

/// The lanes of every instantiation of `f` on `xs` (the 8-lane one on `xs`
/// followed by `xs` reversed).
fn unary_results(f: Unary, xs: [f64; 4]) -> [[f64; 4]; 4] {
    let a8 = (f.arr8)(Lanes([
        xs[0], xs[1], xs[2], xs[3], xs[3], xs[2], xs[1], xs[0],
    ]))
    .0;
    [
        (f.lane)(f64x4::new(xs)).to_array(),
        (f.arr4)(Lanes(xs)).0,
        [a8[0], a8[1], a8[2], a8[3]],
        [a8[7], a8[6], a8[5], a8[4]],
    ]
}

/// [`unary_results`] for two arguments.
fn binary_results(f: Binary, a: [f64; 4], b: [f64; 4]) -> [[f64; 4]; 4] {
    let r = |x: [f64; 4]| [x[0], x[1], x[2], x[3], x[3], x[2], x[1], x[0]];
    let a8 = (f.arr8)(Lanes(r(a)), Lanes(r(b))).0;
    [
        (f.lane)(f64x4::new(a), f64x4::new(b)).to_array(),
        (f.arr4)(Lanes(a), Lanes(b)).0,
        [a8[0], a8[1], a8[2], a8[3]],
        [a8[7], a8[6], a8[5], a8[4]],
    ]
}

/// The names of the instantiations in [`unary_results`]' order.
const INSTANCES: [&str; 4] = ["f64x4", "Lanes<4>", "Lanes<8> low", "Lanes<8> high"];

macro_rules! unary {
    ($name:literal, $f:path, $scalar:path) => {
        Unary {
            name: $name,
            lane: $f,
            arr4: $f,
            arr8: $f,
            scalar: $scalar,
        }
    };
}

macro_rules! binary {
    ($name:literal, $f:path, $scalar:path) => {
        Binary {
            name: $name,
            lane: $f,
            arr4: $f,
            arr8: $f,
            scalar: $scalar,
        }
    };
}

fn scalar_acos_clamped(x: f64) -> f64 {
    libm::acos(libm::fmin(libm::fmax(x, -1.0), 1.0))
}

const EXP: Unary = unary!("exp", exp, libm::exp);
const LOG: Unary = unary!("log", log, libm::log);
const LOG2: Unary = unary!("log2", log2, libm::log2);
const ACOS: Unary = unary!("acos", acos, libm::acos);
const ACOS_CLAMPED: Unary = unary!("acos_clamped", acos_clamped, scalar_acos_clamped);
const ATAN: Unary = unary!("atan", atan, libm::atan);
const SQRT: Unary = unary!("sqrt", sqrt, libm::sqrt);
const FABS: Unary = unary!("fabs", fabs, libm::fabs);
const FLOOR: Unary = unary!("floor", floor, libm::floor);
const SIN: Unary = unary!("sin", sin, libm::sin);
const COS: Unary = unary!("cos", cos, libm::cos);
const UNARY: [Unary; 11] = [
    EXP,
    LOG,
    LOG2,
    ACOS,
    ACOS_CLAMPED,
    ATAN,
    SQRT,
    FABS,
    FLOOR,
    SIN,
    COS,
];

const ATAN2: Binary = binary!("atan2", atan2, libm::atan2);
const FMAX: Binary = binary!("fmax", fmax, libm::fmax);
const FMIN: Binary = binary!("fmin", fmin, libm::fmin);
const BINARY: [Binary; 3] = [ATAN2, FMAX, FMIN];

/// The first lane where `f.lane` and `f.scalar` disagree on `xs`.
fn check1(f: Unary, xs: [f64; 4]) -> Result<(), String> {
    for (got, inst) in unary_results(f, xs).iter().zip(INSTANCES) {
        for i in 0..4 {
            let want = (f.scalar)(xs[i]);
            if !same(got[i], want) {
                return Err(std::format!(
                    "{} {}({:e} = {:#018x}) lane {}: got {:e} ({:#018x}), libm {:e} ({:#018x})",
                    inst,
                    f.name,
                    xs[i],
                    xs[i].to_bits(),
                    i,
                    got[i],
                    got[i].to_bits(),
                    want,
                    want.to_bits()
                ));
            }
        }
    }
    Ok(())
}

/// The first lane where `f.lane` and `f.scalar` disagree on `(a, b)`.
fn check2(f: Binary, a: [f64; 4], b: [f64; 4]) -> Result<(), String> {
    for (got, inst) in binary_results(f, a, b).iter().zip(INSTANCES) {
        for i in 0..4 {
            let want = (f.scalar)(a[i], b[i]);
            if !same(got[i], want) {
                return Err(std::format!(
                    "{} {}({:e} = {:#018x}, {:e} = {:#018x}) lane {}: got {:e} ({:#018x}), libm {:e} ({:#018x})",
                    inst,
                    f.name,
                    a[i],
                    a[i].to_bits(),
                    b[i],
                    b[i].to_bits(),
                    i,
                    got[i],
                    got[i].to_bits(),
                    want,
                    want.to_bits()
                ));
            }
        }
    }
    Ok(())
}

/// Checks every input in every lane position: window `i` is
/// `xs[i], xs[i + 1], xs[i + 2], xs[i + 3]` (wrapping), so each input sits
/// in each lane with varied neighbours. Returns the number of lane checks.
fn check1_all(f: Unary, xs: &[f64]) -> usize {
    let n = xs.len();
    for i in 0..n {
        let v = [xs[i], xs[(i + 1) % n], xs[(i + 2) % n], xs[(i + 3) % n]];
        if let Err(e) = check1(f, v) {
            panic!("{e}");
        }
    }
    4 * n
}

/// [`check1_all`] for two arguments: pairs `(a[i], b[i])`.
fn check2_all(f: Binary, a: &[f64], b: &[f64]) -> usize {
    let n = a.len();
    assert_eq!(n, b.len());
    for i in 0..n {
        let j = |d: usize| (i + d) % n;
        let va = [a[i], a[j(1)], a[j(2)], a[j(3)]];
        let vb = [b[i], b[j(1)], b[j(2)], b[j(3)]];
        if let Err(e) = check2(f, va, vb) {
            panic!("{e}");
        }
    }
    4 * n
}

/// `x` and its neighbours up to three ulps either way (along the bit
/// patterns), with both signs.
fn around(x: f64, out: &mut Vec<f64>) {
    let b = x.abs().to_bits();
    for d in 0..=3u64 {
        for v in [b.wrapping_add(d), b.wrapping_sub(d)] {
            out.push(f64::from_bits(v));
            out.push(-f64::from_bits(v));
        }
    }
}

/// The float whose upper 32 bits are `hw` and whose lower 32 bits are zero:
/// where musl's high-word comparisons switch.
fn hw(h: u32) -> f64 {
    f64::from_bits(u64::from(h) << 32)
}

/// Special inputs for every function; with `bands`, also a spread of inputs
/// with each breakpoint's high word.
fn specials(bands: bool) -> Vec<f64> {
    let mut v = std::vec![
        0.0,
        -0.0,
        f64::from_bits(1),
        -f64::from_bits(1),
        f64::from_bits(0x000f_ffff_ffff_ffff),
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        1.0,
        -1.0,
        0.5,
        -0.5,
        2.0,
        f64::MAX,
        -f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        -f64::NAN,
        f64::from_bits(0x7ff0_0000_0000_0001),
        f64::from_bits(0xfff4_0000_dead_beef),
        core::f64::consts::PI,
        -core::f64::consts::PI,
        core::f64::consts::FRAC_PI_2,
        core::f64::consts::LN_2,
        core::f64::consts::SQRT_2,
        core::f64::consts::FRAC_1_SQRT_2,
        1e-300,
        1e300,
        4_503_599_627_370_496.0,
        -4_503_599_627_370_495.5,
    ];
    for x in [
        1.0,
        0.5,
        f64::MIN_POSITIVE,
        f64::MAX,
        4_503_599_627_370_496.0,
        709.782712893383973096,
        708.39641853226410622,
        745.13321910194110842,
    ] {
        around(x, &mut v);
    }
    // The high-word breakpoints of exp, log, acos, atan.
    for h in [
        0x4086_232b,
        0x3fd6_2e42,
        0x3fd6_2e43,
        0x3ff0_a2b2,
        0x3e30_0000,
        0x3e30_0001,
        0x3fe6_a09e,
        0x3fe0_0000,
        0x3c60_0000,
        0x3c60_0001,
        0x4410_0000,
        0x3e40_0000,
        0x3fdc_0000,
        0x3fe6_0000,
        0x3ff3_0000,
        0x4003_8000,
        0x7fef_ffff,
        // sin and cos, and their argument reduction.
        0x3fe9_21fb,
        0x3fe9_21fc,
        0x3e50_0000,
        0x3e46_a09e,
        0x3ff9_21fb,
        0x4002_d97c,
        0x4002_d97d,
        0x4009_21fb,
        0x400f_6a7a,
        0x400f_6a7b,
        0x4012_d97c,
        0x4015_fdbc,
        0x4015_fdbd,
        0x4019_21fb,
        0x401c_463b,
        0x401c_463c,
        0x4139_21fb,
    ] {
        around(hw(h), &mut v);
        // The whole band of inputs with this high word, and the next, whose
        // lanes take one path or the other: a spread of low words.
        let mut g = SplitMix(u64::from(h));
        for d in [0, 1] {
            for _ in 0..if bands { 32 } else { 0 } {
                let low = g.next() & 0xffff_ffff;
                let x = f64::from_bits((u64::from(h + d) << 32) | low);
                v.push(x);
                v.push(-x);
            }
        }
    }
    // Near multiples of pi/2, where the reduction cancels, up to and past
    // the end of the ported reduction (2^20 pi/2).
    for k in [
        1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 1e3, 1e5, 1048575.0, 1048576.0, 1048577.0, 1e9,
    ] {
        around(k * core::f64::consts::FRAC_PI_2, &mut v);
    }
    v
}

#[test]
fn special_inputs_unary() {
    let xs = specials(true);
    let mut n = 0;
    for f in UNARY {
        n += check1_all(f, &xs);
    }
    assert!(n > 11 * 4 * 300, "{n} lane checks");
}

#[test]
fn special_inputs_binary_cross_product() {
    let s = specials(false);
    let mut a = Vec::new();
    let mut b = Vec::new();
    for &x in &s {
        for &y in &s {
            a.push(x);
            b.push(y);
        }
    }
    for f in BINARY {
        check2_all(f, &a, &b);
    }
}

#[test]
fn atan2_ratio_breakpoints() {
    // |y / x| near 2^64 and 2^-64 (where atan2 stops calling atan), x = 1
    // (where it calls atan(y)), and x or y at the other breakpoints.
    let mut a = Vec::new();
    let mut b = Vec::new();
    let s = specials(false);
    for &x in &[1.0, -1.0, 3.0, -3.0, 1e-310, -1e-310, 1e200, 7.5e-5] {
        for e in [64, -64, 63, -63, 65, -65, 0] {
            let mut ys = Vec::new();
            around(x * libm::scalbn(1.0, e), &mut ys);
            for y in ys {
                a.push(y);
                b.push(x);
                a.push(x);
                b.push(y);
            }
        }
    }
    for &y in &s {
        a.push(y);
        b.push(1.0);
    }
    check2_all(ATAN2, &a, &b);
}

/// A small, fixed-seed generator (SplitMix64) for the sweep.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// A value with a uniformly random exponent in `[lo, hi)` (unbiased
    /// powers of two), a random mantissa and a random sign.
    fn log_uniform(&mut self, lo: i32, hi: i32) -> f64 {
        let r = self.next();
        let span = (hi - lo) as u64;
        let e = (lo + ((r >> 52) % span) as i32 + 1023) as u64;
        f64::from_bits((r & 0x8000_0000_0000_0000) | (e << 52) | (r & 0x000f_ffff_ffff_ffff))
    }
    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0);
        lo + (hi - lo) * u
    }
}

/// The inputs of one function's sweep: a third random bit patterns, the
/// rest from the function's interesting ranges.
fn sweep_inputs(
    g: &mut SplitMix,
    n: usize,
    ranged: &dyn Fn(&mut SplitMix, usize) -> f64,
) -> Vec<f64> {
    (0..n)
        .map(|i| {
            if i % 3 == 0 {
                f64::from_bits(g.next())
            } else {
                ranged(g, i)
            }
        })
        .collect()
}

/// How one function's sweep draws its non-random-bits inputs.
type Ranged<'a> = &'a dyn Fn(&mut SplitMix, usize) -> f64;

const SWEEP: usize = 1 << 22;

/// Four million inputs per function from a fixed-seed generator (about
/// sixty million lane checks in all). Long in a debug build; run with
/// `cargo test --release`.
#[test]
#[cfg_attr(debug_assertions, ignore = "long sweep: run with --release")]
fn deterministic_sweep() {
    let mut g = SplitMix(0x5eed_1a4e_2026_0023);
    let mut checks = 0usize;
    let cases: [(Unary, Ranged); 11] = [
        (EXP, &|g, i| match i % 3 {
            1 => g.uniform(-746.0, 710.0),
            _ => g.log_uniform(-40, 10),
        }),
        (LOG, &|g, i| match i % 3 {
            1 => g.uniform(0.5, 2.0),
            _ => g.log_uniform(-1074 + 52, 1024).abs(),
        }),
        (LOG2, &|g, i| match i % 3 {
            1 => 1.0 + g.uniform(-1e-6, 1e-6),
            _ => g.log_uniform(-1022, 1024).abs(),
        }),
        (ACOS, &|g, i| match i % 3 {
            1 => g.uniform(-1.0, 1.0),
            _ => g.log_uniform(-60, 1),
        }),
        (ACOS_CLAMPED, &|g, _| g.uniform(-1.5, 1.5)),
        (ATAN, &|g, i| match i % 3 {
            1 => g.uniform(-3.0, 3.0),
            _ => g.log_uniform(-30, 70),
        }),
        (SQRT, &|g, _| g.log_uniform(-1022, 1024).abs()),
        (FABS, &|g, _| g.uniform(-1.0, 1.0)),
        (FLOOR, &|g, i| match i % 3 {
            1 => g.uniform(-8.0, 8.0),
            _ => g.log_uniform(-3, 54),
        }),
        (SIN, &|g, i| match i % 3 {
            1 => g.uniform(-10.0, 10.0),
            _ => g.log_uniform(-30, 22),
        }),
        (COS, &|g, i| match i % 3 {
            1 => g.uniform(-10.0, 10.0),
            _ => g.log_uniform(-30, 22),
        }),
    ];
    for (f, ranged) in cases {
        let xs = sweep_inputs(&mut g, SWEEP, ranged);
        for c in xs.chunks_exact(4) {
            if let Err(e) = check1(f, [c[0], c[1], c[2], c[3]]) {
                panic!("{e}");
            }
        }
        checks += xs.len();
    }
    for f in BINARY {
        let ys = sweep_inputs(&mut g, SWEEP, &|g, i| match i % 3 {
            1 => g.uniform(-4.0, 4.0),
            _ => g.log_uniform(-80, 80),
        });
        let xs = sweep_inputs(&mut g, SWEEP, &|g, i| match i % 3 {
            1 => g.uniform(-4.0, 4.0),
            _ => g.log_uniform(-80, 80),
        });
        for (a, b) in ys.chunks_exact(4).zip(xs.chunks_exact(4)) {
            if let Err(e) = check2(f, [a[0], a[1], a[2], a[3]], [b[0], b[1], b[2], b[3]]) {
                panic!("{e}");
            }
        }
        checks += ys.len();
    }
    assert_eq!(checks, 14 * SWEEP);
}

/// The comparison is able to fail: a kernel that is one ulp off in one lane,
/// or has the wrong sign of zero, or a number where libm has a NaN, is
/// caught; a NaN of another payload is not a failure.
#[test]
fn comparison_catches_one_ulp() {
    fn exp_one_ulp_off<V: Vector>(x: V) -> V {
        let e = exp(x);
        e.with_lane(2, f64::from_bits(e.lane(2).to_bits() + 1))
    }
    let bad = unary!("exp+1ulp", exp_one_ulp_off, libm::exp);
    let e = check1(bad, [0.1, 0.2, 0.3, 0.4]).unwrap_err();
    assert!(e.contains("lane 2"), "{e}");
    assert!(check1(EXP, [0.1, 0.2, 0.3, 0.4]).is_ok());

    fn neg_zero<V: Vector>(x: V) -> V {
        -fabs(x)
    }
    let bad = unary!("-fabs", neg_zero, libm::fabs);
    assert!(check1(bad, [0.0; 4]).is_err());

    fn not_nan<V: Vector>(x: V) -> V {
        fabs(x)
    }
    let bad = unary!("fabs as sqrt", not_nan, libm::sqrt);
    assert!(check1(bad, [-4.0, 4.0, 1.0, 0.0]).is_err());

    assert!(same(f64::NAN, -f64::from_bits(0x7ff0_0000_0000_0001)));
    assert!(!same(0.0, -0.0));
    assert!(!same(1.0, f64::from_bits(1.0f64.to_bits() + 1)));
}

/// `a * b + c` on lanes rounds twice, like the scalar code: with these
/// operands a fused multiply-add would give a different result.
#[test]
fn lane_arithmetic_is_not_fused() {
    let a = 1.0 + f64::EPSILON;
    let b = 1.0 - f64::EPSILON;
    let c = -1.0;
    let unfused = core::hint::black_box(a) * core::hint::black_box(b) + c;
    // The exact product is 1 - eps^2; a fused result would be -eps^2.
    assert_eq!(unfused, 0.0);
    let v = f64x4::splat(core::hint::black_box(a)) * f64x4::splat(core::hint::black_box(b))
        + f64x4::splat(c);
    for x in v.to_array() {
        assert_eq!(x.to_bits(), unfused.to_bits());
    }
}

fn any_f64() -> impl Strategy<Value = f64> {
    any::<u64>().prop_map(f64::from_bits)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    #[test]
    fn random_bits_unary(a in any_f64(), b in any_f64(), c in any_f64(), d in any_f64()) {
        for f in UNARY {
            prop_assert!(check1(f, [a, b, c, d]).is_ok(), "{}", check1(f, [a, b, c, d]).unwrap_err());
        }
    }

    #[test]
    fn random_bits_binary(y in prop::array::uniform4(any_f64()), x in prop::array::uniform4(any_f64())) {
        for f in BINARY {
            prop_assert!(check2(f, y, x).is_ok(), "{}", check2(f, y, x).unwrap_err());
        }
    }

    #[test]
    fn exp_ranges(x in prop::array::uniform4(-746.0f64..710.0), t in prop::array::uniform4(-1.1f64..1.1)) {
        prop_assert!(check1(EXP, x).is_ok(), "{}", check1(EXP, x).unwrap_err());
        prop_assert!(check1(EXP, t).is_ok(), "{}", check1(EXP, t).unwrap_err());
    }

    #[test]
    fn log_ranges(x in prop::array::uniform4(0.5f64..2.0), p in prop::array::uniform4(0.0f64..1.0)) {
        for f in [LOG, LOG2] {
            prop_assert!(check1(f, x).is_ok(), "{}", check1(f, x).unwrap_err());
            prop_assert!(check1(f, p).is_ok(), "{}", check1(f, p).unwrap_err());
        }
    }

    #[test]
    fn acos_ranges(x in prop::array::uniform4(-1.0f64..=1.0), w in prop::array::uniform4(-2.0f64..2.0)) {
        prop_assert!(check1(ACOS, x).is_ok(), "{}", check1(ACOS, x).unwrap_err());
        prop_assert!(check1(ACOS_CLAMPED, w).is_ok(), "{}", check1(ACOS_CLAMPED, w).unwrap_err());
    }

    #[test]
    fn atan2_ranges(y in prop::array::uniform4(-5.0f64..5.0), x in prop::array::uniform4(-5.0f64..5.0)) {
        prop_assert!(check2(ATAN2, y, x).is_ok(), "{}", check2(ATAN2, y, x).unwrap_err());
        prop_assert!(check1(ATAN, y).is_ok(), "{}", check1(ATAN, y).unwrap_err());
    }

    #[test]
    fn sin_cos_ranges(x in prop::array::uniform4(-20.0f64..20.0), w in prop::array::uniform4(-2e6f64..2e6)) {
        for f in [SIN, COS] {
            prop_assert!(check1(f, x).is_ok(), "{}", check1(f, x).unwrap_err());
            prop_assert!(check1(f, w).is_ok(), "{}", check1(f, w).unwrap_err());
        }
    }

    #[test]
    fn sqrt_floor_ranges(x in prop::array::uniform4(0.0f64..1e6), f in prop::array::uniform4(-1e3f64..1e3)) {
        prop_assert!(check1(SQRT, x).is_ok(), "{}", check1(SQRT, x).unwrap_err());
        prop_assert!(check1(FLOOR, f).is_ok(), "{}", check1(FLOOR, f).unwrap_err());
    }
}

/// Same bits, or both NaN (`f32`).
fn same32(a: f32, b: f32) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

/// An `f32x8` kernel and the scalar function it ports.
#[derive(Clone, Copy)]
struct Unary32 {
    name: &'static str,
    lane: fn(f32x8) -> f32x8,
    scalar: fn(f32) -> f32,
}

const EXPF: Unary32 = Unary32 {
    name: "expf",
    lane: expf,
    scalar: libm::expf,
};
const LOGF: Unary32 = Unary32 {
    name: "logf",
    lane: logf,
    scalar: libm::logf,
};
const LOG2F: Unary32 = Unary32 {
    name: "log2f",
    lane: log2f,
    scalar: libm::log2f,
};
const SQRTF: Unary32 = Unary32 {
    name: "sqrtf",
    lane: sqrtf,
    scalar: libm::sqrtf,
};
const ACOSF: Unary32 = Unary32 {
    name: "acosf",
    lane: acosf,
    scalar: libm::acosf,
};
const ATANF: Unary32 = Unary32 {
    name: "atanf",
    lane: atanf,
    scalar: libm::atanf,
};
const SINF: Unary32 = Unary32 {
    name: "sinf",
    lane: sinf,
    scalar: libm::sinf,
};
const COSF: Unary32 = Unary32 {
    name: "cosf",
    lane: cosf,
    scalar: libm::cosf,
};
const FABSF: Unary32 = Unary32 {
    name: "fabsf",
    lane: fabsf,
    scalar: libm::fabsf,
};
const FLOORF: Unary32 = Unary32 {
    name: "floorf",
    lane: floorf,
    scalar: libm::floorf,
};
fn scalar_acosf_clamped(x: f32) -> f32 {
    libm::acosf(libm::fminf(libm::fmaxf(x, -1.0), 1.0))
}
const ACOSF_CLAMPED: Unary32 = Unary32 {
    name: "acosf_clamped",
    lane: acosf_clamped,
    scalar: scalar_acosf_clamped,
};
const UNARY32: [Unary32; 11] = [
    EXPF,
    LOGF,
    LOG2F,
    SQRTF,
    ACOSF,
    ATANF,
    SINF,
    COSF,
    FABSF,
    FLOORF,
    ACOSF_CLAMPED,
];

/// `fmaxf` and `fminf` on `(a, b)` lanes against `libm`.
fn check_fmaxminf(a: [f32; 8], b: [f32; 8]) -> Result<(), String> {
    let (va, vb) = (f32x8::new(a), f32x8::new(b));
    let (mx, mn) = (fmaxf(va, vb).to_array(), fminf(va, vb).to_array());
    for i in 0..8 {
        if !same32(mx[i], libm::fmaxf(a[i], b[i])) || !same32(mn[i], libm::fminf(a[i], b[i])) {
            return Err(std::format!(
                "fmaxf / fminf({:e}, {:e}) lane {i}",
                a[i],
                b[i]
            ));
        }
    }
    Ok(())
}

/// `atan2f` on `(y, x)` lanes against `libm::atan2f`.
fn check_atan2f(y: [f32; 8], x: [f32; 8]) -> Result<(), String> {
    let got = atan2f(f32x8::new(y), f32x8::new(x)).to_array();
    for i in 0..8 {
        let want = libm::atan2f(y[i], x[i]);
        if !same32(got[i], want) {
            return Err(std::format!(
                "atan2f({:e} = {:#010x}, {:e} = {:#010x}) lane {}: got {:e}, libm {:e}",
                y[i],
                y[i].to_bits(),
                x[i],
                x[i].to_bits(),
                i,
                got[i],
                want
            ));
        }
    }
    Ok(())
}

fn check32(f: Unary32, xs: [f32; 8]) -> Result<(), String> {
    let got = (f.lane)(f32x8::new(xs)).to_array();
    for i in 0..8 {
        let want = (f.scalar)(xs[i]);
        if !same32(got[i], want) {
            return Err(std::format!(
                "{}({:e} = {:#010x}) lane {}: got {:e} ({:#010x}), libm {:e} ({:#010x})",
                f.name,
                xs[i],
                xs[i].to_bits(),
                i,
                got[i],
                got[i].to_bits(),
                want,
                want.to_bits()
            ));
        }
    }
    Ok(())
}

/// Special `f32` inputs: the usual values, and each breakpoint of `expf`,
/// `logf` and `log2f` with its neighbours and a spread of nearby inputs.
fn specials32() -> Vec<f32> {
    let mut v = std::vec![
        0.0,
        -0.0,
        f32::from_bits(1),
        -f32::from_bits(1),
        f32::from_bits(0x007f_ffff),
        f32::MIN_POSITIVE,
        1.0,
        -1.0,
        0.5,
        2.0,
        f32::MAX,
        -f32::MAX,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        -f32::NAN,
        f32::from_bits(0x7f80_0001),
        88.72284,
        -103.97208,
        -87.33655,
    ];
    let mut g = SplitMix(32);
    for b in [
        0x42ae_ac50u32,
        0x42b1_7218,
        0x42cf_f1b5,
        0x3eb1_7218,
        0x3eb1_7219,
        0x3f85_1592,
        0x3f85_1593,
        0x3900_0000,
        0x3900_0001,
        0x0080_0000,
        0x3f80_0000,
        0x3f35_04f3,
        0x7f7f_ffff,
        // acosf, atanf.
        0x3f00_0000,
        0x3280_0000,
        0x3280_0001,
        0x3ee0_0000,
        0x3f30_0000,
        0x3f98_0000,
        0x401c_0000,
        0x3980_0000,
        0x4c80_0000,
        // sinf, cosf.
        0x3f49_0fda,
        0x407b_53d1,
        0x4016_cbe3,
        0x40e2_31d5,
        0x40af_eddf,
        0x7f80_0000,
        0x4dc9_0fdb,
    ] {
        for d in 0..=3u32 {
            for x in [f32::from_bits(b + d), f32::from_bits(b - d)] {
                v.push(x);
                v.push(-x);
            }
        }
        for _ in 0..32 {
            let x = f32::from_bits(
                b.wrapping_add((g.next() as u32) & 0xffff)
                    .wrapping_sub(0x8000),
            );
            v.push(x);
            v.push(-x);
        }
    }
    // Near multiples of pi/2 (sinf, cosf), up to and past 2^28 pi/2.
    for k in [
        1.0,
        2.0,
        3.0,
        4.0,
        5.0,
        6.0,
        7.0,
        8.0,
        9.0,
        100.0,
        1e4,
        1e7,
        268_435_456.0,
        1e9,
    ] {
        let b = ((k * core::f64::consts::FRAC_PI_2) as f32).to_bits();
        for d in 0..=3u32 {
            for x in [f32::from_bits(b + d), f32::from_bits(b - d)] {
                v.push(x);
                v.push(-x);
            }
        }
    }
    v
}

#[test]
fn special_inputs_atan2f_cross_product() {
    let s = specials32();
    // Every pair of the first specials, and each special against 1, 0, inf
    // and values 2^26 either way.
    let base = &s[..20];
    let mut pairs = Vec::new();
    for &y in base {
        for &x in base {
            pairs.push((y, x));
        }
    }
    for &v in &s {
        for w in [
            1.0f32,
            -1.0,
            0.0,
            f32::INFINITY,
            3.0,
            3.0 * 67_108_864.0,
            3.0 / 67_108_864.0,
        ] {
            pairs.push((v, w));
            pairs.push((w, v));
            pairs.push((v * 67_108_864.0, v));
            pairs.push((v, v * 67_108_864.0));
        }
    }
    let n = pairs.len();
    for i in 0..n {
        let y: [f32; 8] = core::array::from_fn(|d| pairs[(i + d) % n].0);
        let x: [f32; 8] = core::array::from_fn(|d| pairs[(i + d) % n].1);
        if let Err(e) = check_atan2f(y, x) {
            panic!("{e}");
        }
        if let Err(e) = check_fmaxminf(y, x) {
            panic!("{e}");
        }
    }
}

#[test]
fn special_inputs_f32() {
    let xs = specials32();
    let n = xs.len();
    for f in UNARY32 {
        for i in 0..n {
            let v: [f32; 8] = core::array::from_fn(|d| xs[(i + d) % n]);
            if let Err(e) = check32(f, v) {
                panic!("{e}");
            }
        }
    }
}

/// Four million inputs per `f32` function: a third random bit patterns, the
/// rest in each function's range.
#[test]
#[cfg_attr(debug_assertions, ignore = "long sweep: run with --release")]
fn deterministic_sweep_f32() {
    let mut g = SplitMix(0xf32_5eed);
    for f in UNARY32 {
        for c in 0..SWEEP / 8 {
            let v: [f32; 8] = core::array::from_fn(|i| match (c * 8 + i) % 3 {
                0 => f32::from_bits(g.next() as u32),
                1 if f.name == "expf" => g.uniform(-105.0, 89.0) as f32,
                1 if f.name == "acosf" => g.uniform(-1.0, 1.0) as f32,
                1 if f.name == "atanf" => g.uniform(-3.0, 3.0) as f32,
                1 if f.name == "sinf" || f.name == "cosf" => g.uniform(-20.0, 20.0) as f32,
                1 if f.name == "floorf" || f.name == "acosf_clamped" => g.uniform(-3.0, 3.0) as f32,
                1 => g.uniform(0.0, 2.0) as f32,
                _ => g.log_uniform(-126, 127) as f32,
            });
            if let Err(e) = check32(f, v) {
                panic!("{e}");
            }
        }
    }
    for c in 0..SWEEP / 8 {
        let mut draw = |k: usize| match k % 3 {
            0 => f32::from_bits(g.next() as u32),
            1 => g.uniform(-4.0, 4.0) as f32,
            _ => g.log_uniform(-40, 40) as f32,
        };
        let y: [f32; 8] = core::array::from_fn(|i| draw(c * 8 + i));
        let x: [f32; 8] = core::array::from_fn(|i| draw(c * 8 + i + 1));
        if let Err(e) = check_atan2f(y, x) {
            panic!("{e}");
        }
    }
}

#[test]
fn comparison_catches_one_ulp_f32() {
    fn off(x: f32x8) -> f32x8 {
        let mut a = expf(x).to_array();
        a[5] = f32::from_bits(a[5].to_bits() + 1);
        f32x8::new(a)
    }
    let bad = Unary32 {
        name: "expf+1ulp",
        lane: off,
        scalar: libm::expf,
    };
    let xs = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8];
    assert!(check32(bad, xs).unwrap_err().contains("lane 5"));
    assert!(check32(EXPF, xs).is_ok());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    #[test]
    fn random_bits_f32(b in prop::array::uniform8(any::<u32>())) {
        let xs = b.map(f32::from_bits);
        for f in UNARY32 {
            prop_assert!(check32(f, xs).is_ok(), "{}", check32(f, xs).unwrap_err());
        }
    }

    #[test]
    fn ranges_f32(e in prop::array::uniform8(-105.0f32..89.0), p in prop::array::uniform8(0.0f32..2.0)) {
        prop_assert!(check32(EXPF, e).is_ok(), "{}", check32(EXPF, e).unwrap_err());
        for f in [LOGF, LOG2F, SQRTF] {
            prop_assert!(check32(f, p).is_ok(), "{}", check32(f, p).unwrap_err());
        }
    }

    #[test]
    fn inverse_trig_f32(c in prop::array::uniform8(-1.0f32..=1.0), y in prop::array::uniform8(-5.0f32..5.0), x in prop::array::uniform8(-5.0f32..5.0)) {
        prop_assert!(check32(ACOSF, c).is_ok(), "{}", check32(ACOSF, c).unwrap_err());
        prop_assert!(check32(ATANF, y).is_ok(), "{}", check32(ATANF, y).unwrap_err());
        prop_assert!(check_atan2f(y, x).is_ok(), "{}", check_atan2f(y, x).unwrap_err());
    }

    #[test]
    fn sin_cos_f32(x in prop::array::uniform8(-20.0f32..20.0), w in prop::array::uniform8(-1e9f32..1e9)) {
        for f in [SINF, COSF] {
            prop_assert!(check32(f, x).is_ok(), "{}", check32(f, x).unwrap_err());
            prop_assert!(check32(f, w).is_ok(), "{}", check32(f, w).unwrap_err());
        }
    }

    #[test]
    fn random_bits_atan2f(a in prop::array::uniform8(any::<u32>()), b in prop::array::uniform8(any::<u32>())) {
        let (y, x) = (a.map(f32::from_bits), b.map(f32::from_bits));
        prop_assert!(check_atan2f(y, x).is_ok(), "{}", check_atan2f(y, x).unwrap_err());
        prop_assert!(check_fmaxminf(y, x).is_ok(), "{}", check_fmaxminf(y, x).unwrap_err());
    }
}
