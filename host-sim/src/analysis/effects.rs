//! Effects of a factor over records: paired differences against GRD, trial
//! by trial, their means with normal-approximation intervals, and medians.

use crate::analysis::stats::paired_difference;
use crate::engine::Record;
use crate::engine::catalog::{Condition, Group};

/// Paired differences (scheme minus GRD) of one metric over a set of
/// records, trial by trial.
pub fn differences(records: &[&Record], c: Condition, f: impl Fn(&Record) -> f64) -> Vec<f64> {
    let base: std::collections::HashMap<(Group, u32), f64> = records
        .iter()
        .filter(|r| r.condition == Condition::BASELINE)
        .map(|r| ((r.group, r.trial), f(r)))
        .collect();
    records
        .iter()
        .filter(|r| r.condition == c)
        .filter_map(|r| {
            base.get(&(r.group, r.trial))
                .map(|&b| paired_difference(f(r), b))
        })
        .collect()
}

/// 1 for a run that reached its goal, else 0.
pub fn success(r: &Record) -> f64 {
    if r.outcome.reached { 1.0 } else { 0.0 }
}

/// Mean and normal-approximation 95 % interval.
pub fn mean_ci(x: &[f64]) -> (f64, f64, f64) {
    let n = x.len() as f64;
    if x.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let m = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 {
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    let h = 1.959_963_984_540_054 * (var / n).sqrt();
    (m, m - h, m + h)
}

/// Median with infinities allowed (sorted by total order).
pub fn median_of(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    // Equal middle values (two infinities among them) need no mean.
    if n % 2 == 1 || v[n / 2 - 1] == v[n / 2] {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}
