//! The manifest of a results directory, `.host-sim-manifest`: which files
//! each run that wrote into the directory owns. A new run replaces every
//! earlier run that shares a file name with it (a study after a study, a
//! study after `hil`, a sweep after a sweep), and removes all of those
//! runs' files in the same atomic swap; runs that share no name with it (an
//! arm study beside a point-robot study) stay, and so does every entry the
//! manifest does not name (a user's own file, another study's
//! subdirectory).
//!
//! The manifest also marks a stage: `stage` is the token of the stage that
//! wrote it, so a stage left by a killed run tells whether it died before
//! its exchange (its manifest carries its own token) or after (it holds the
//! old results, whose manifest carries another token or none).

use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::Path;

/// The manifest's file name, in a results directory and in a stage.
pub const MANIFEST: &str = ".host-sim-manifest";

const FORMAT: &str = "host-sim manifest 1";

/// The files of one run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Run {
    /// The command that wrote them (`study`, `arm`, `sweep`, ...).
    pub command: String,
    /// Their names in the directory.
    pub files: BTreeSet<String>,
}

/// A directory's manifest.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always `host-sim manifest 1`.
    pub format: String,
    /// The token of the stage that wrote the directory.
    pub stage: String,
    /// The runs whose files the directory holds, oldest first; the last is
    /// the one that wrote it.
    pub runs: Vec<Run>,
}

impl Manifest {
    /// Reads `dir`'s manifest; `None` when it has none or an unreadable one
    /// (then every entry of `dir` counts as foreign, and is kept).
    pub fn read(dir: &Path) -> Option<Manifest> {
        let text = std::fs::read_to_string(dir.join(MANIFEST)).ok()?;
        let m: Manifest = serde_json::from_str(&text).ok()?;
        (m.format == FORMAT).then_some(m)
    }

    /// The manifest after a run of `command` writing `files` over `old`,
    /// from the stage `token`: the earlier runs that share no file with it,
    /// then it.
    pub fn next(
        old: Option<&Manifest>,
        command: &str,
        files: BTreeSet<String>,
        token: &str,
    ) -> Self {
        let mut runs: Vec<Run> = old
            .map(|m| {
                m.runs
                    .iter()
                    .filter(|r| r.files.is_disjoint(&files))
                    .cloned()
                    .collect()
            })
            .unwrap_or_default();
        runs.push(Run {
            command: command.into(),
            files,
        });
        Self {
            format: FORMAT.into(),
            stage: token.into(),
            runs,
        }
    }

    /// The files of the run that wrote the directory.
    pub fn own(&self) -> BTreeSet<String> {
        self.runs
            .last()
            .map(|r| r.files.clone())
            .unwrap_or_default()
    }

    /// Every file some run owns.
    pub fn all(&self) -> BTreeSet<String> {
        self.runs
            .iter()
            .flat_map(|r| r.files.iter().cloned())
            .collect()
    }

    /// The manifest as the bytes of its file.
    pub fn bytes(&self) -> Vec<u8> {
        let mut b = serde_json::to_vec_pretty(self).unwrap_or_default();
        b.push(b'\n');
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(names: &[&str]) -> BTreeSet<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn a_run_replaces_the_runs_it_shares_a_file_with() {
        let hil = Manifest::next(None, "hil", set(&["trials.csv", "hil.json"]), "a");
        let arm = Manifest::next(Some(&hil), "arm", set(&["arm_trials.csv"]), "b");
        assert_eq!(arm.runs.len(), 2);
        let study = Manifest::next(Some(&arm), "study", set(&["trials.csv"]), "c");
        // hil shared trials.csv: replaced, hil.json goes with it; arm stays.
        assert_eq!(study.all(), set(&["arm_trials.csv", "trials.csv"]));
        assert_eq!(study.own(), set(&["trials.csv"]));
        assert_eq!(study.stage, "c");
    }
}
