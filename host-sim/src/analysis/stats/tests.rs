//! The tests of the statistics against published and hand-computed values.

use super::*;

#[test]
fn quartiles_type_7() {
    let s = summarise(&[4.0, 1.0, 3.0, 2.0]);
    assert_eq!((s.q1, s.median, s.q3, s.mean), (1.75, 2.5, 3.25, 2.5));
}

#[test]
fn kruskal_wallis_matches_scipy_reference() {
    // scipy.stats.kruskal documentation examples.
    let (kw, _) = kruskal_wallis(&[
        ("x", &[1.0, 3.0, 5.0, 7.0, 9.0]),
        ("y", &[2.0, 4.0, 6.0, 8.0, 10.0]),
    ]);
    assert!((kw.h - 0.272_727_272_727_273_4).abs() < 1e-12);
    assert!((kw.p - 0.601_508_134_440_589_5).abs() < 1e-9);
    // With ties: H = 7.0, p = 0.0301973834223185.
    let (kw, _) = kruskal_wallis(&[
        ("x", &[1.0, 1.0, 1.0]),
        ("y", &[2.0, 2.0, 2.0]),
        ("z", &[2.0, 2.0]),
    ]);
    assert!((kw.h - 7.0).abs() < 1e-12, "{kw:?}");
    assert!((kw.p - 0.030_197_383_422_318_5).abs() < 1e-9);
    assert_eq!(kw.df, 2);
}

#[test]
fn studentized_range_matches_tables() {
    // Upper 5 % and 1 % points for df = infinity (Harter 1960; e.g. the
    // last row of every studentized-range table): k = 2: 2.772, 3.643;
    // k = 4: 3.633, 4.403; k = 6: 4.030, 4.757.
    for (k, q05, q01) in [(2, 2.772, 3.643), (4, 3.633, 4.403), (6, 4.030, 4.757)] {
        assert!((studentized_range_cdf(q05, k) - 0.95).abs() < 5e-4, "k {k}");
        assert!((studentized_range_cdf(q01, k) - 0.99).abs() < 2e-4, "k {k}");
    }
    // k = 2 is |N(0,2)| in closed form: P(Q <= q) = 2 Phi(q / sqrt 2) - 1.
    let nd = Normal::new(0.0, 1.0).unwrap();
    let exact = 2.0 * nd.cdf(1.5 / std::f64::consts::SQRT_2) - 1.0;
    assert!((studentized_range_cdf(1.5, 2) - exact).abs() < 1e-9);
}

#[test]
fn tukey_kramer_p_for_two_groups_equals_normal_test() {
    // With k = 2 the Tukey-Kramer p equals the two-sided normal p of the
    // mean-rank difference over its standard error.
    let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    let b = [4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
    let (_, pairs) = kruskal_wallis(&[("a", &a), ("b", &b)]);
    let n = 13.0;
    let (r, t) = ranks(&a.iter().chain(&b).copied().collect::<Vec<_>>());
    let ma: f64 = r[..6].iter().sum::<f64>() / 6.0;
    let mb: f64 = r[6..].iter().sum::<f64>() / 7.0;
    let var = n * (n + 1.0) / 12.0 - t / (12.0 * (n - 1.0));
    let z = (ma - mb).abs() / (var * (1.0 / 6.0 + 1.0 / 7.0)).sqrt();
    let nd = Normal::new(0.0, 1.0).unwrap();
    assert!((pairs[0].p - 2.0 * nd.sf(z)).abs() < 1e-8);
}

#[test]
fn rank_sum_hand_worked() {
    // a = {1, 2}, b = {3, 4}: U = 0, mu = 2, sigma^2 = 4/12 * 5,
    // z = (-2 + 0.5) / sqrt(5/3).
    let r = rank_sum(&[1.0, 2.0], &[3.0, 4.0]);
    assert_eq!(r.u, 0.0);
    let z = -1.5 / (5.0f64 / 3.0).sqrt();
    assert!((r.z - z).abs() < 1e-12);
    let nd = Normal::new(0.0, 1.0).unwrap();
    assert!((r.p - 2.0 * nd.cdf(z)).abs() < 1e-12);
}

#[test]
fn rank_sum_with_ties_hand_worked() {
    // x = [1, 2, 3, 4, 5], y = [3, 4, 5, 6, 7, 8]: ranks of x are
    // 1, 2, 3.5, 5.5, 7.5 (sum 19.5), so U = 19.5 - 15 = 4.5; mu = 15;
    // N = 11 with three tied pairs, sum(t^3 - t) = 18, so
    // sigma^2 = 30/12 (12 - 18/110); z = (4.5 - 15 + 0.5) / sigma.
    let r = rank_sum(&[1.0, 2.0, 3.0, 4.0, 5.0], &[3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
    assert_eq!(r.u, 4.5);
    let sigma = (30.0f64 / 12.0 * (12.0 - 18.0 / 110.0)).sqrt();
    assert!((r.z - (4.5 - 15.0 + 0.5) / sigma).abs() < 1e-12);
}

#[test]
fn studentized_range_upper_tail_keeps_small_p() {
    // k = 2: Q = |X - Y| with X, Y standard normal, so
    // P(Q > q) = 2 Phi(-q / sqrt 2) = erfc(q / 2); erfc(6) and erfc(15)
    // from scipy.special.erfc (2.1519736712498913e-17,
    // 7.212994172451209e-100). The old 1 - cdf floored at ~1e-11.
    for (q, exact) in [
        (12.0, 2.151_973_671_249_891_3e-17),
        (30.0, 7.212_994_172_451_209e-100),
    ] {
        let p = studentized_range_sf(q, 2);
        assert!(((p - exact) / exact).abs() < 1e-6, "q {q}: {p:e}");
    }
    // k = 4, q = 8: scipy.stats.studentized_range.sf(8, 4, inf)
    // = 9.235490139314351e-08.
    let p = studentized_range_sf(8.0, 4);
    assert!(
        ((p - 9.235_490_139_314_351e-8) / 9.235e-8).abs() < 1e-4,
        "{p:e}"
    );
    assert_eq!(studentized_range_sf(0.0, 4), 1.0);
}

#[test]
fn friedman_matches_scipy_reference() {
    // scipy.stats.friedmanchisquare documentation example (pulse before,
    // immediately after and five minutes after exercise):
    // statistic 10.57142857142857, p 0.005063414171757498.
    let before = [72.0, 96.0, 88.0, 92.0, 74.0, 76.0, 82.0];
    let after = [120.0, 120.0, 132.0, 120.0, 101.0, 96.0, 112.0];
    let five = [76.0, 95.0, 104.0, 96.0, 84.0, 72.0, 76.0];
    let f = friedman(&[&before, &after, &five]);
    assert!((f.chi2 - 10.571_428_571_428_57).abs() < 1e-12, "{f:?}");
    assert!((f.p - 0.005_063_414_171_757_498).abs() < 1e-12);
    assert_eq!(f.df, 2);
    // Ties within blocks (scipy: 2.3333333333333335, 0.3114032239145977).
    let f = friedman(&[
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        &[1.0, 3.0, 2.0, 4.0, 6.0, 6.0],
        &[2.0, 2.0, 3.0, 5.0, 5.0, 7.0],
    ]);
    assert!((f.chi2 - 2.333_333_333_333_333_5).abs() < 1e-12, "{f:?}");
    assert!((f.p - 0.311_403_223_914_597_7).abs() < 1e-12);
}

#[test]
fn signed_rank_matches_scipy_reference() {
    // scipy.stats.wilcoxon documentation example (Fisher's height
    // differences), zero_method = "wilcox", correction = True, method =
    // "approx": min(W+, W-) = 24, z = -2.01626451157708, p =
    // 0.043772323763041174. Here W+ = 120 - 24 = 96 and z is positive
    // (a - b tends positive).
    let d = [
        6.0, 8.0, 14.0, 16.0, 23.0, 24.0, 28.0, 29.0, 41.0, -48.0, 49.0, 56.0, 60.0, -67.0, 75.0,
    ];
    let zeros = [0.0; 15];
    let t = signed_rank(&d, &zeros);
    assert_eq!(t.w, 96.0);
    assert_eq!(t.n, 15);
    assert!((t.z - 2.016_264_511_577_08).abs() < 1e-12, "{t:?}");
    // statrs' normal tail agrees with scipy's to about 5e-11 relative.
    assert!((t.p - 0.043_772_323_763_041_174).abs() < 1e-10);
    // Ties and a zero difference (dropped): scipy p 0.04982694960050394.
    let x = [1.0, 2.0, 2.0, 3.0, 5.0, 0.0, 4.0, 4.0];
    let y = [0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0];
    let t = signed_rank(&x, &y);
    assert_eq!(t.n, 7);
    assert!((t.p - 0.049_826_949_600_503_94).abs() < 1e-10, "{t:?}");
    // Two "never"s are a tie; "never" against a time is a difference.
    let inf = f64::INFINITY;
    let t = signed_rank(&[inf, inf, 1.0], &[inf, 2.0, 3.0]);
    assert_eq!(t.n, 2);
    assert_eq!(t.w, 2.0); // +inf ranks above |1 - 3|
}

#[test]
fn holm_hand_worked() {
    // p = (0.01, 0.04, 0.03): ascending 0.01, 0.03, 0.04 times 3, 2, 1
    // = 0.03, 0.06, 0.04 -> monotone 0.03, 0.06, 0.06.
    let h = holm(&[0.01, 0.04, 0.03]);
    let expect = [0.03, 0.06, 0.06];
    for (a, b) in h.iter().zip(expect) {
        assert!((a - b).abs() < 1e-15, "{h:?}");
    }
    assert_eq!(holm(&[0.9, 0.8]), vec![1.0, 1.0]);
}

#[test]
fn mcnemar_exact_matches_binomial_test() {
    // scipy.stats.binomtest(3, 17, 0.5).pvalue = 0.012725830078125
    // (= 2 * 1177 / 2^17 exactly), binomtest(2, 40) = 1.4933903003111482e-09,
    // binomtest(0, 400) = 7.745183829698637e-121 (= 2^-399).
    assert!((mcnemar_exact(3, 14) - 0.012_725_830_078_125).abs() < 1e-15);
    assert!((mcnemar_exact(38, 2) / 1.493_390_300_311_148_2e-9 - 1.0).abs() < 1e-9);
    assert!((mcnemar_exact(0, 400) / 7.745_183_829_698_637e-121 - 1.0).abs() < 1e-9);
    assert_eq!(mcnemar_exact(5, 5), 1.0);
    assert_eq!(mcnemar_exact(0, 0), 1.0);
}

#[test]
fn wilson_matches_newcombe_table() {
    // Newcombe (1998), Statistics in Medicine 17:857, Table I, method 3:
    // 81/263 -> 0.2553-0.3662; 15/148 -> 0.0624-0.1605; 0/20 ->
    // 0-0.1611; 1/29 -> 0.0061-0.1718.
    for (x, n, lo, hi) in [
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ] {
        let (a, b) = wilson_95(x, n);
        assert!(
            (a - lo).abs() < 5e-5 && (b - hi).abs() < 5e-5,
            "{x}/{n}: {a} {b}"
        );
    }
}
