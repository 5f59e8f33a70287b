//! Statistics of the study: quartiles, Kruskal-Wallis with tie correction,
//! Tukey-Kramer comparisons of mean ranks (as MATLAB's `multcompare` does on
//! `kruskalwallis` statistics), and the Wilcoxon rank-sum test.

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// Median, quartiles and mean of one group.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Group size.
    pub n: usize,
    /// Median.
    pub median: f64,
    /// First quartile.
    pub q1: f64,
    /// Third quartile.
    pub q3: f64,
    /// Mean.
    pub mean: f64,
}

/// Quantile by linear interpolation between order statistics (type 7, the
/// default of R and NumPy). `sorted` must be sorted and non-empty.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Summary of a sample (all zeros for an empty one).
pub fn summarise(x: &[f64]) -> Summary {
    if x.is_empty() {
        return Summary {
            n: 0,
            median: 0.0,
            q1: 0.0,
            q3: 0.0,
            mean: 0.0,
        };
    }
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    Summary {
        n: s.len(),
        median: quantile(&s, 0.5),
        q1: quantile(&s, 0.25),
        q3: quantile(&s, 0.75),
        mean: s.iter().sum::<f64>() / s.len() as f64,
    }
}

/// Mid-ranks of the pooled sample (ties share their average rank), and the
/// tie sum `sum (t^3 - t)` over tie groups.
pub fn ranks(pooled: &[f64]) -> (Vec<f64>, f64) {
    let mut idx: Vec<usize> = (0..pooled.len()).collect();
    idx.sort_by(|&a, &b| pooled[a].total_cmp(&pooled[b]));
    let mut r = vec![0.0; pooled.len()];
    let mut tie_sum = 0.0;
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && pooled[idx[j + 1]] == pooled[idx[i]] {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            r[k] = avg;
        }
        let t = (j - i + 1) as f64;
        tie_sum += t * t * t - t;
        i = j + 1;
    }
    (r, tie_sum)
}

/// Kruskal-Wallis test result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KruskalWallis {
    /// The tie-corrected H statistic.
    pub h: f64,
    /// Degrees of freedom, groups - 1.
    pub df: usize,
    /// Chi-square p-value.
    pub p: f64,
}

/// One pairwise comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pairwise {
    /// First group's name.
    pub a: String,
    /// Second group's name.
    pub b: String,
    /// Mean rank of a minus mean rank of b.
    pub mean_rank_difference: f64,
    /// Tukey-Kramer p-value.
    pub p: f64,
}

/// Kruskal-Wallis across groups, then Tukey-Kramer on the mean ranks.
pub fn kruskal_wallis(groups: &[(&str, &[f64])]) -> (KruskalWallis, Vec<Pairwise>) {
    let pooled: Vec<f64> = groups.iter().flat_map(|(_, g)| g.iter().copied()).collect();
    let n = pooled.len() as f64;
    let (r, tie_sum) = ranks(&pooled);
    let mut mean_ranks = Vec::with_capacity(groups.len());
    let mut h = 0.0;
    let mut offset = 0;
    for (_, g) in groups {
        let rs: f64 = r[offset..offset + g.len()].iter().sum();
        offset += g.len();
        if !g.is_empty() {
            h += rs * rs / g.len() as f64;
        }
        mean_ranks.push(if g.is_empty() {
            0.0
        } else {
            rs / g.len() as f64
        });
    }
    h = 12.0 / (n * (n + 1.0)) * h - 3.0 * (n + 1.0);
    let correction = 1.0 - tie_sum / (n * n * n - n);
    let h = if correction > 0.0 {
        h / correction
    } else {
        0.0
    };
    let df = groups.len().saturating_sub(1);
    let p = if df == 0 || !h.is_finite() || correction <= 0.0 {
        1.0
    } else {
        ChiSquared::new(df as f64).map_or(f64::NAN, |c| c.sf(h.max(0.0)))
    };
    // multcompare: variance of a rank, tie-corrected, and the studentized
    // range with infinite degrees of freedom.
    let var = n * (n + 1.0) / 12.0 - tie_sum / (12.0 * (n - 1.0));
    let k = groups.len();
    let mut pairs = Vec::new();
    for i in 0..k {
        for j in (i + 1)..k {
            let (ni, nj) = (groups[i].1.len() as f64, groups[j].1.len() as f64);
            let diff = mean_ranks[i] - mean_ranks[j];
            let se = (var * (1.0 / ni + 1.0 / nj)).sqrt();
            let q = if se > 0.0 {
                std::f64::consts::SQRT_2 * diff.abs() / se
            } else {
                0.0
            };
            pairs.push(Pairwise {
                a: groups[i].0.to_string(),
                b: groups[j].0.to_string(),
                mean_rank_difference: diff,
                p: (1.0 - studentized_range_cdf(q, k)).clamp(0.0, 1.0),
            });
        }
    }
    (KruskalWallis { h, df, p }, pairs)
}

/// CDF of the studentized range of `k` standard normals (infinite degrees of
/// freedom): `P(Q <= q) = k int phi(z) [Phi(z) - Phi(z - q)]^(k-1) dz`,
/// by composite Simpson's rule on `[-8, 8 + q]` with 2000 panels (absolute
/// error below 1e-9 for `k <= 10`, checked against published tables).
pub fn studentized_range_cdf(q: f64, k: usize) -> f64 {
    if q.is_nan() || q <= 0.0 || k < 2 {
        return 0.0;
    }
    let Ok(normal) = Normal::new(0.0, 1.0) else {
        return f64::NAN;
    };
    let phi = |z: f64| (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let f = |z: f64| phi(z) * (normal.cdf(z) - normal.cdf(z - q)).powi(k as i32 - 1);
    let (a, b) = (-8.0, 8.0 + q);
    let m = 2000;
    let h = (b - a) / m as f64;
    let mut s = f(a) + f(b);
    for i in 1..m {
        let z = a + h * i as f64;
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(z);
    }
    (k as f64 * s * h / 3.0).clamp(0.0, 1.0)
}

/// Wilcoxon rank-sum (Mann-Whitney U) test result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RankSum {
    /// U of the first sample.
    pub u: f64,
    /// Normal-approximation z (tie- and continuity-corrected).
    pub z: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// Two-sided Wilcoxon rank-sum test, normal approximation with tie and
/// continuity correction: `U = R_1 - n_1 (n_1 + 1) / 2`,
/// `sigma^2 = n_1 n_2 / 12 ((N + 1) - sum(t^3 - t) / (N (N - 1)))`,
/// `z = (U - n_1 n_2 / 2 -+ 1/2) / sigma`.
pub fn rank_sum(a: &[f64], b: &[f64]) -> RankSum {
    let (n1, n2) = (a.len() as f64, b.len() as f64);
    let pooled: Vec<f64> = a.iter().chain(b).copied().collect();
    let (r, tie_sum) = ranks(&pooled);
    let r1: f64 = r[..a.len()].iter().sum();
    let u = r1 - n1 * (n1 + 1.0) / 2.0;
    let n = n1 + n2;
    let mu = n1 * n2 / 2.0;
    let sigma = (n1 * n2 / 12.0 * ((n + 1.0) - tie_sum / (n * (n - 1.0)))).sqrt();
    let d = u - mu;
    let z = if sigma > 0.0 {
        (d - 0.5 * d.signum()) / sigma
    } else {
        0.0
    };
    let p = Normal::new(0.0, 1.0)
        .map_or(f64::NAN, |nd| 2.0 * nd.sf(z.abs()))
        .min(1.0);
    RankSum { u, z, p }
}

#[cfg(test)]
mod tests {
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
}
