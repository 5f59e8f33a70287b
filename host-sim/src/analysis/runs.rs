//! What the statistics keep of a study's runs: per group and condition,
//! the counts an [`Outcome`]'s metrics derive from, one entry per trial in
//! index order, as columns (21 bytes a run); not the records, whose
//! descriptions and rendered rows go to `trials.csv` as the trials finish.
//! A metric is computed from a column exactly as from its record (the
//! outcome is rebuilt and asked), so every statistic keeps its bits.

use crate::engine::Record;
use crate::engine::catalog::{Condition, Group, Metric};
use crate::engine::outcome::Outcome;
use anyhow::{Result, bail};

/// `onset_step` of a run in which assistance never began (no run is that
/// long: steps are counted in `u32` and onset is before the last).
const NEVER: u32 = u32::MAX;
const REACHED: u8 = 1;
const STALLED: u8 = 2;

/// One condition's runs in one group, trial by trial.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Runs {
    /// The protocol's step limit and control period, which every run of a
    /// study shares (checked as runs are added).
    limits: Option<(u32, f64)>,
    steps: Vec<u32>,
    onset_step: Vec<u32>,
    assisted_steps: Vec<u32>,
    correct_steps: Vec<u32>,
    mode_switches: Vec<u32>,
    flags: Vec<u8>,
}

impl Runs {
    /// No runs.
    pub const EMPTY: Self = Self {
        limits: None,
        steps: Vec::new(),
        onset_step: Vec::new(),
        assisted_steps: Vec::new(),
        correct_steps: Vec::new(),
        mode_switches: Vec::new(),
        flags: Vec::new(),
    };

    /// Adds a run.
    pub fn push(&mut self, o: &Outcome) -> Result<()> {
        let limits = (o.max_steps, o.dt);
        match self.limits {
            None => self.limits = Some(limits),
            Some((m, dt)) if m == limits.0 && dt.to_bits() == limits.1.to_bits() => {}
            Some(_) => bail!(
                "internal: runs of one condition with different step limits or control periods"
            ),
        }
        self.steps.push(o.steps);
        self.onset_step.push(o.onset_step.unwrap_or(NEVER));
        self.assisted_steps.push(o.assisted_steps);
        self.correct_steps.push(o.correct_steps);
        self.mode_switches.push(o.mode_switches);
        self.flags
            .push((u8::from(o.reached) * REACHED) | (u8::from(o.stalled) * STALLED));
        Ok(())
    }

    /// The first `n` runs, as a column that had only them (`None` when it
    /// has fewer).
    pub fn prefix(&self, n: usize) -> Option<Self> {
        if n > self.len() {
            return None;
        }
        if n == 0 {
            return Some(Self::default());
        }
        Some(Self {
            limits: self.limits,
            steps: self.steps[..n].to_vec(),
            onset_step: self.onset_step[..n].to_vec(),
            assisted_steps: self.assisted_steps[..n].to_vec(),
            correct_steps: self.correct_steps[..n].to_vec(),
            mode_switches: self.mode_switches[..n].to_vec(),
            flags: self.flags[..n].to_vec(),
        })
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// The protocol's duration (s), when there are runs.
    pub fn duration(&self) -> Option<f64> {
        self.limits.map(|(m, dt)| f64::from(m) * dt)
    }

    /// Run `i` as its outcome (without the path, which no statistic reads).
    pub fn outcome(&self, i: usize) -> Outcome {
        let (max_steps, dt) = self.limits.unwrap_or((0, 0.0));
        Outcome {
            steps: self.steps[i],
            max_steps,
            dt,
            reached: self.flags[i] & REACHED != 0,
            onset_step: (self.onset_step[i] != NEVER).then_some(self.onset_step[i]),
            assisted_steps: self.assisted_steps[i],
            correct_steps: self.correct_steps[i],
            mode_switches: self.mode_switches[i],
            stalled: self.flags[i] & STALLED != 0,
            false_settles: 0,
            path: Vec::new(),
        }
    }

    /// Every run's outcome, in trial order.
    pub fn outcomes(&self) -> impl Iterator<Item = Outcome> + '_ {
        (0..self.len()).map(|i| self.outcome(i))
    }

    /// Whether each run reached its goal.
    pub fn reached(&self) -> impl Iterator<Item = bool> + '_ {
        self.flags.iter().map(|f| f & REACHED != 0)
    }

    /// Whether each run stalled.
    pub fn stalled(&self) -> impl Iterator<Item = bool> + '_ {
        self.flags.iter().map(|f| f & STALLED != 0)
    }

    /// A metric's value in every run, in trial order.
    pub fn values(&self, m: Metric) -> Vec<f64> {
        self.outcomes()
            .map(|o| super::metric_value(m, &o))
            .collect()
    }
}

/// One group's runs: a column per condition, and each trial's number of
/// goals (for chance-level accuracy).
#[derive(Debug, Clone, PartialEq)]
pub struct GroupRuns {
    /// The group.
    pub group: Group,
    /// Goals of each trial (GRD's runs').
    pub n_goals: Vec<u32>,
    /// In the table's condition order.
    pub runs: Vec<Runs>,
}

/// A study's runs, as the statistics and figures read them.
#[derive(Debug, Clone, PartialEq)]
pub struct RunTable {
    /// The conditions, in the study's order.
    pub conditions: Vec<Condition>,
    /// The groups, in report order.
    pub groups: Vec<GroupRuns>,
}

impl RunTable {
    /// An empty table of `groups` under `conditions`.
    pub fn new(groups: &[Group], conditions: &[Condition]) -> Self {
        Self {
            conditions: conditions.to_vec(),
            groups: groups
                .iter()
                .map(|&group| GroupRuns {
                    group,
                    n_goals: Vec::new(),
                    runs: vec![Runs::default(); conditions.len()],
                })
                .collect(),
        }
    }

    /// Adds records (each to its group's and condition's column, in the
    /// order given: the runner's trial order).
    pub fn push(&mut self, records: &[Record]) -> Result<()> {
        for r in records {
            let (Some(g), Some(c)) = (
                self.groups.iter_mut().find(|g| g.group == r.group),
                self.conditions.iter().position(|c| *c == r.condition),
            ) else {
                continue;
            };
            if r.condition == Condition::BASELINE {
                g.n_goals
                    .push(u32::try_from(r.info.n_goals).unwrap_or(u32::MAX));
            }
            g.runs[c].push(&r.outcome)?;
        }
        Ok(())
    }

    /// The table of records in any order: each column in trial order.
    pub fn from_records<'a>(
        records: impl IntoIterator<Item = &'a Record>,
        groups: &[Group],
        conditions: &[Condition],
    ) -> Result<Self> {
        let mut sorted: Vec<&Record> = records.into_iter().collect();
        sorted.sort_by_key(|r| r.trial);
        let mut t = Self::new(groups, conditions);
        for r in sorted {
            t.push(std::slice::from_ref(r))?;
        }
        Ok(t)
    }

    /// The table a run of only the first `trials` trials of `groups` under
    /// `conditions` would have built, when it holds those runs (every
    /// column keeps its trial order, so its first entries are those
    /// trials'); `None` when a group or a condition is missing or has fewer
    /// runs.
    pub fn prefix(
        &self,
        groups: &[Group],
        conditions: &[Condition],
        trials: usize,
    ) -> Option<Self> {
        let mut out = Self::new(groups, conditions);
        for g in &mut out.groups {
            let have = self.groups.iter().find(|x| x.group == g.group)?;
            // The goal counts come with the baseline's runs, as in `push`.
            if conditions.contains(&Condition::BASELINE) {
                g.n_goals = have.n_goals.get(..trials)?.to_vec();
            }
            for (runs, c) in g.runs.iter_mut().zip(conditions) {
                let i = self.conditions.iter().position(|x| x == c)?;
                *runs = have.runs.get(i)?.prefix(trials)?;
            }
        }
        Some(out)
    }

    /// The runs of `c` in `g` (empty when the table has none).
    pub fn runs(&self, g: Group, c: Condition) -> &Runs {
        static NONE: Runs = Runs::EMPTY;
        self.groups
            .iter()
            .find(|x| x.group == g)
            .zip(self.conditions.iter().position(|x| *x == c))
            .map_or(&NONE, |(x, i)| &x.runs[i])
    }

    /// The protocol's duration (s): the first column's that has runs.
    pub fn duration(&self) -> Option<f64> {
        self.groups
            .iter()
            .flat_map(|g| &g.runs)
            .find_map(Runs::duration)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::TrialInfo;
    use intent_core::Space;

    fn record(trial: u32, condition: Condition, onset_step: Option<u32>) -> Record {
        Record {
            group: Group::Space(Space::R2),
            trial,
            condition,
            info: TrialInfo {
                inference: "dnf",
                n_goals: 3,
                columns: vec!["x".into()],
            },
            outcome: Outcome {
                steps: 40 + trial,
                max_steps: 120,
                dt: 0.1,
                reached: trial.is_multiple_of(2),
                onset_step,
                assisted_steps: 7,
                correct_steps: 9,
                mode_switches: 2,
                stalled: trial.is_multiple_of(3),
                false_settles: 4,
                path: vec![[0.0; 3]],
            },
        }
    }

    #[test]
    fn a_column_gives_back_every_metric_of_its_records_bit_for_bit() {
        // Records arrive out of trial order; the column holds them in trial
        // order, and each metric is the record's own value to the bit
        // (`never` onset included). The path and false settles, which no
        // statistic reads, are not kept.
        let ent = Condition::Scheme(intent_core::SelectionScheme::Entropy);
        let records = vec![
            record(2, Condition::BASELINE, Some(5)),
            record(0, ent, None),
            record(0, Condition::BASELINE, Some(0)),
            record(1, Condition::BASELINE, None),
            record(2, ent, Some(39)),
            record(1, ent, Some(1)),
        ];
        let g = Group::Space(Space::R2);
        let t = RunTable::from_records(&records, &[g], &[Condition::BASELINE, ent]).unwrap();
        for c in [Condition::BASELINE, ent] {
            let mut want: Vec<&Record> = records.iter().filter(|r| r.condition == c).collect();
            want.sort_by_key(|r| r.trial);
            let runs = t.runs(g, c);
            assert_eq!(runs.len(), 3);
            for m in Metric::ALL {
                let got: Vec<u64> = runs.values(m).iter().map(|x| x.to_bits()).collect();
                let expected: Vec<u64> = want
                    .iter()
                    .map(|r| super::super::value(m, r).to_bits())
                    .collect();
                assert_eq!(got, expected, "{m:?} under {}", c.name());
            }
            let reached: Vec<bool> = runs.reached().collect();
            assert_eq!(reached, [true, false, true]);
            let stalled: Vec<bool> = runs.stalled().collect();
            assert_eq!(stalled, [true, false, false]);
        }
        assert_eq!(t.groups[0].n_goals, [3, 3, 3]);
        assert_eq!(t.duration(), Some(12.0));
    }

    #[test]
    fn a_prefix_is_the_table_of_its_trials_alone() {
        // Three trials under two conditions, cut to the first two under one
        // condition, and to both conditions in the other order: each is the
        // table built from just those records. Asking for more trials than
        // the table has, or for a condition it lacks, gives nothing.
        let ent = Condition::Scheme(intent_core::SelectionScheme::Entropy);
        let kl = Condition::Scheme(intent_core::SelectionScheme::Kl);
        let records: Vec<Record> = (0..3)
            .flat_map(|t| {
                [
                    record(t, Condition::BASELINE, Some(t)),
                    record(t, ent, Some(10 + t)),
                ]
            })
            .collect();
        let g = Group::Space(Space::R2);
        let all = RunTable::from_records(&records, &[g], &[Condition::BASELINE, ent]).unwrap();
        let first_two: Vec<&Record> = records.iter().filter(|r| r.trial < 2).collect();
        for conditions in [vec![ent], vec![ent, Condition::BASELINE]] {
            let want =
                RunTable::from_records(first_two.iter().copied(), &[g], &conditions).unwrap();
            assert_eq!(all.prefix(&[g], &conditions, 2), Some(want));
        }
        assert_eq!(all.prefix(&[g], &[ent], 3).unwrap().runs(g, ent).len(), 3);
        assert_eq!(all.prefix(&[g], &[ent], 4), None);
        assert_eq!(all.prefix(&[g], &[kl], 1), None);
        assert_eq!(all.prefix(&[Group::Space(Space::R3)], &[ent], 1), None);
    }

    #[test]
    fn runs_with_other_limits_are_refused() {
        let mut runs = Runs::default();
        let r = record(0, Condition::BASELINE, None);
        runs.push(&r.outcome).unwrap();
        let other = Outcome {
            dt: 0.05,
            ..r.outcome.clone()
        };
        assert!(runs.push(&other).is_err());
    }
}
