//! Statistics of the study: quartiles, Kruskal-Wallis with tie correction,
//! Tukey-Kramer comparisons of mean ranks (as MATLAB's `multcompare` does on
//! `kruskalwallis` statistics), the Wilcoxon rank-sum test, and for paired
//! data Friedman's test, the Wilcoxon signed-rank test with Holm's
//! correction, the exact McNemar test and Wilson intervals.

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
                p: studentized_range_sf(q, k),
            });
        }
    }
    (KruskalWallis { h, df, p }, pairs)
}

/// Upper tail of the studentized range of `k` standard normals (infinite
/// degrees of freedom), `P(Q > q)`, computed directly so that small
/// p-values keep their digits. With `a = Phi(z)`, `b = Phi(z) - Phi(z - q)`,
/// `P(Q > q) = k int phi(z) (a^(k-1) - b^(k-1)) dz`, and the difference is
/// expanded as `(a - b) sum_j a^j b^(k-2-j)` with `a - b = Phi(z - q)`, so no
/// two nearly equal numbers are subtracted. Composite Simpson's rule on
/// `[-8, 8 + q]` with 2000 panels (absolute error below 1e-9 for `k <= 10`;
/// relative error below 1e-6 down to 1e-300, checked against the `k = 2`
/// closed form `erfc(q / 2)`).
pub fn studentized_range_sf(q: f64, k: usize) -> f64 {
    if q.is_nan() || k < 2 {
        return f64::NAN;
    }
    if q <= 0.0 {
        return 1.0;
    }
    let Ok(normal) = Normal::new(0.0, 1.0) else {
        return f64::NAN;
    };
    let phi = |z: f64| (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let f = |z: f64| {
        let a = normal.cdf(z);
        let lower = normal.cdf(z - q);
        let b = (a - lower).max(0.0);
        let mut sum = 0.0;
        for j in 0..(k - 1) {
            sum += a.powi(j as i32) * b.powi((k - 2 - j) as i32);
        }
        phi(z) * lower * sum
    };
    let (lo, hi) = (-8.0, 8.0 + q);
    let m = 2000;
    let h = (hi - lo) / m as f64;
    let mut s = f(lo) + f(hi);
    for i in 1..m {
        let z = lo + h * i as f64;
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(z);
    }
    (k as f64 * s * h / 3.0).clamp(0.0, 1.0)
}

/// CDF of the studentized range, `1 - P(Q > q)` (see
/// [`studentized_range_sf`]); use the upper tail for p-values.
pub fn studentized_range_cdf(q: f64, k: usize) -> f64 {
    if q.is_nan() || q <= 0.0 || k < 2 {
        return 0.0;
    }
    1.0 - studentized_range_sf(q, k)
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
    RankSum {
        u,
        z,
        p: two_sided_normal_p(z),
    }
}

/// Friedman test result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Friedman {
    /// The tie-corrected chi-square statistic.
    pub chi2: f64,
    /// Degrees of freedom, treatments - 1.
    pub df: usize,
    /// Upper-tail chi-square p-value.
    pub p: f64,
}

/// Friedman's test of `k` paired treatments over `n` blocks:
/// `columns[j][i]` is treatment j in block i (every column as long as the
/// first). Ranks within each block (mid-ranks for ties),
/// `chi2 = (12 / (n k (k + 1)) sum_j R_j^2 - 3 n (k + 1)) / C` with the tie
/// correction `C = 1 - sum (t^3 - t) / (n k (k^2 - 1))`, as
/// `scipy.stats.friedmanchisquare` computes it.
pub fn friedman(columns: &[&[f64]]) -> Friedman {
    let k = columns.len();
    let n = columns.first().map_or(0, |c| c.len());
    let df = k.saturating_sub(1);
    if k < 2 || n == 0 || columns.iter().any(|c| c.len() != n) {
        return Friedman {
            chi2: 0.0,
            df,
            p: 1.0,
        };
    }
    let mut rank_sums = vec![0.0; k];
    let mut tie_sum = 0.0;
    let mut block = vec![0.0; k];
    for i in 0..n {
        for (b, c) in block.iter_mut().zip(columns) {
            *b = c[i];
        }
        let (r, t) = ranks(&block);
        tie_sum += t;
        for (s, x) in rank_sums.iter_mut().zip(&r) {
            *s += x;
        }
    }
    let (nf, kf) = (n as f64, k as f64);
    let ss: f64 = rank_sums.iter().map(|r| r * r).sum();
    let raw = 12.0 / (nf * kf * (kf + 1.0)) * ss - 3.0 * nf * (kf + 1.0);
    let c = 1.0 - tie_sum / (nf * kf * (kf * kf - 1.0));
    let chi2 = if c > 0.0 { (raw / c).max(0.0) } else { 0.0 };
    Friedman {
        chi2,
        df,
        p: chi_square_sf(chi2, df),
    }
}

fn chi_square_sf(x: f64, df: usize) -> f64 {
    if df == 0 || !x.is_finite() {
        return if x.is_finite() { 1.0 } else { 0.0 };
    }
    ChiSquared::new(df as f64).map_or(f64::NAN, |c| c.sf(x.max(0.0)))
}

/// Two-sided normal tail `2 P(Z > |z|)`, computed from the upper tail.
pub fn two_sided_normal_p(z: f64) -> f64 {
    Normal::new(0.0, 1.0)
        .map_or(f64::NAN, |nd| 2.0 * nd.sf(z.abs()))
        .min(1.0)
}

/// Wilcoxon signed-rank test result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SignedRank {
    /// `W+`: the sum of the ranks of the positive differences `a - b`.
    pub w: f64,
    /// Non-zero differences (the pairs the test uses).
    pub n: usize,
    /// Normal-approximation z, tie- and continuity-corrected; positive when
    /// `a` tends to be larger.
    pub z: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// -1, 0 or 1 (`f64::signum` gives 1 for 0).
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The difference `a - b` of one pair, with equal infinities (two
/// "never"s) a tie rather than NaN.
pub fn paired_difference(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { a - b }
}

/// Two-sided Wilcoxon signed-rank test of paired samples, normal
/// approximation. Zero differences are dropped (Wilcoxon's method, scipy's
/// `zero_method = "wilcox"`); the non-zero `|d|` get mid-ranks;
/// `mu = n (n + 1) / 4`, `sigma^2 = n (n + 1) (2 n + 1) / 24 - sum (t^3 - t) / 48`,
/// `z = (W+ - mu -+ 1/2) / sigma` (continuity correction toward zero).
/// Infinite values are allowed (an outcome that never happened): they rank
/// above every finite difference.
pub fn signed_rank(a: &[f64], b: &[f64]) -> SignedRank {
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| paired_difference(x, y))
        .filter(|d| *d != 0.0 && !d.is_nan())
        .collect();
    let n = d.len();
    if n == 0 {
        return SignedRank {
            w: 0.0,
            n,
            z: 0.0,
            p: 1.0,
        };
    }
    let abs: Vec<f64> = d.iter().map(|x| x.abs()).collect();
    let (r, tie_sum) = ranks(&abs);
    // A fold from +0: an empty f64 sum is -0, which would print as "-0".
    let w = r
        .iter()
        .zip(&d)
        .filter(|(_, x)| **x > 0.0)
        .fold(0.0, |s, (r, _)| s + r);
    let nf = n as f64;
    let mu = nf * (nf + 1.0) / 4.0;
    let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie_sum / 48.0;
    let diff = w - mu;
    let z = if var > 0.0 {
        (diff - 0.5 * sign(diff)) / var.sqrt()
    } else {
        0.0
    };
    SignedRank {
        w,
        n,
        z,
        p: two_sided_normal_p(z),
    }
}

/// Holm's step-down adjustment of `p` (same order as given):
/// `p_(i) -> max_{j <= i} min(1, (m - j + 1) p_(j))` over the ascending order.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut out = vec![1.0; m];
    let mut running: f64 = 0.0;
    for (j, &i) in order.iter().enumerate() {
        let adj = ((m - j) as f64 * p[i]).min(1.0);
        running = running.max(adj);
        out[i] = running;
    }
    out
}

/// Exact McNemar test: of the discordant pairs, `b` favour the first
/// condition and `c` the second; under the null each is `Binomial(b + c,
/// 1/2)`, and the two-sided p is `min(1, 2 P(X <= min(b, c)))`, summed
/// directly from the lower tail (no `1 - cdf`).
pub fn mcnemar_exact(b: u64, c: u64) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let k = b.min(c);
    let ln_half_n = n as f64 * std::f64::consts::LN_2;
    let ln_choose = |i: u64| statrs::function::factorial::ln_binomial(n, i);
    // Sum in log space from the largest term (i = k) down.
    let terms: Vec<f64> = (0..=k).map(|i| ln_choose(i) - ln_half_n).collect();
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let s: f64 = terms.iter().map(|t| (t - top).exp()).sum();
    (2.0 * (top + s.ln()).exp()).min(1.0)
}

/// Wilson score interval of a proportion `x / n` at 95 % (`z = 1.96`):
/// `(p + z^2/2n -+ z sqrt(p (1 - p)/n + z^2/4n^2)) / (1 + z^2/n)`.
/// `(0, 1)` when `n = 0`.
pub fn wilson_95(x: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054;
    let (nf, p) = (n as f64, x as f64 / n as f64);
    let denom = 1.0 + z * z / nf;
    let centre = (p + z * z / (2.0 * nf)) / denom;
    let half = z / denom * (p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

#[cfg(test)]
mod tests;
