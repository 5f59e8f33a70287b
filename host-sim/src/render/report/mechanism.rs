//! The arm's mechanism report (`host-sim mechanism`): per task and
//! condition, where assistance starts and toward which goal, and where the
//! unreached trials end, for the default configuration and the variants run
//! beside it.

use crate::engine::catalog::Condition;
use std::fmt::Write as _;

/// One condition's mechanism over a task's trials.
#[derive(Debug, Clone, PartialEq)]
pub struct MechanismRow {
    /// The condition.
    pub condition: Condition,
    /// Trials run.
    pub trials: usize,
    /// Share of trials that reached the intended goal.
    pub success: f64,
    /// Median accuracy (the study's metric).
    pub accuracy_median: f64,
    /// Share of trials with assistance at some tick (`alpha > 0`).
    pub assisted: f64,
    /// Median tick of the first assisted tick.
    pub onset_tick_median: f64,
    /// Median count of the user's non-zero commands up to it.
    pub onset_moves_median: f64,
    /// Share of assisted trials whose `g*` at onset is the intended goal.
    pub onset_intended: f64,
    /// Share of trials that ended unreached, parked beside a wrong goal.
    pub parked: f64,
    /// Median weighted distance from that goal at the end.
    pub parked_distance_median: f64,
    /// Median of the mean `p` of that goal over the last 100 ticks.
    pub parked_p_median: f64,
    /// Median of the mean alpha over the last 100 ticks.
    pub parked_alpha_median: f64,
    /// Share of the unreached trials that ended stalled in a finished mode.
    pub stalled_of_unreached: f64,
}

/// One variant's rows: its label and, per task, the task's title and rows.
pub type MechanismRun = (String, Vec<(String, Vec<MechanismRow>)>);

/// The median, NaN for no values (the analysis's median otherwise).
pub fn median(x: &[f64]) -> f64 {
    if x.is_empty() {
        f64::NAN
    } else {
        crate::analysis::effects::median_of(x)
    }
}

fn num(x: f64, digits: usize) -> String {
    if x.is_nan() {
        "-".into()
    } else {
        format!("{x:.digits$}")
    }
}

/// `arm_mechanism.md`.
pub fn mechanism_md(runs: &[MechanismRun], trials: u32, seed: u64, park: (f64, f64)) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# The arm study, tick by tick\n");
    let _ = writeln!(
        r,
        "The arm study's own trials (seed {seed}, the first {trials} of each task) and conditions, run with an observer on every tick. Assisted: trials with `alpha > 0` on some tick; onset tick and the user's non-zero commands up to it are medians over those; \"intended at onset\": `g*` on the first assisted tick is the intended goal. Parked: the trial ended unreached, nearest (weighted distance, rotations at the study's `rotation_length`) to a goal other than the intended one, within {} of it, having moved less than {} over its last 100 ticks (10 s); the distance at the end, and `p` of that goal and alpha as means over those ticks, are medians over the parked trials. Poses are those the ticks saw (the last one a period before the end). Assistance here is any `alpha > 0`, toward whichever goal; the study's onset metric counts only assistance toward the intended goal. Stalled: unreached trials that ended in a mode every dimension of which was within one user step of the goal.\n",
        park.0, park.1
    );
    for (label, tasks) in runs {
        let _ = writeln!(r, "## {label}\n");
        for (task, rows) in tasks {
            let _ = writeln!(r, "### {task}\n");
            let _ = writeln!(
                r,
                "| condition | success | accuracy (median) | assisted | onset tick | user moves to onset | intended at onset | parked at a wrong goal | its distance | its p | alpha | stalled of unreached |"
            );
            let _ = writeln!(
                r,
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
            );
            for m in rows {
                let _ = writeln!(
                    r,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    m.condition.name(),
                    num(m.success, 3),
                    num(m.accuracy_median, 3),
                    num(m.assisted, 2),
                    num(m.onset_tick_median, 0),
                    num(m.onset_moves_median, 0),
                    if m.assisted > 0.0 {
                        num(m.onset_intended, 2)
                    } else {
                        "-".into()
                    },
                    num(m.parked, 2),
                    num(m.parked_distance_median, 3),
                    num(m.parked_p_median, 2),
                    num(m.parked_alpha_median, 2),
                    num(m.stalled_of_unreached, 2),
                );
            }
            let _ = writeln!(r);
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_of_odd_even_and_no_values() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&[]).is_nan());
        assert_eq!(num(f64::NAN, 2), "-");
        assert_eq!(num(0.125, 2), "0.12");
    }
}
