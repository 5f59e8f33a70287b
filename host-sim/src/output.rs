//! Files: every output is rendered in memory first and then written under a
//! temporary name and renamed, so a results directory never holds a
//! half-written file.

use crate::engine::Record;
use crate::report::Layout;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// A file to be written.
#[derive(Debug)]
pub struct Artifact {
    /// Name inside the output directory.
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// Writes all artifacts into `dir` (created if needed). Each file is written
/// to `.name.tmp` and renamed; on any failure the temporaries are removed.
pub fn write_all(dir: &Path, artifacts: &[Artifact]) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    let mut temps = Vec::new();
    let result = (|| {
        for a in artifacts {
            let tmp = dir.join(format!(".{}.tmp", a.name));
            std::fs::write(&tmp, &a.bytes)
                .with_context(|| format!("cannot write {}", tmp.display()))?;
            temps.push((tmp, dir.join(&a.name)));
        }
        // Rename only once everything is on disk.
        let mut done = Vec::new();
        for (tmp, fin) in &temps {
            std::fs::rename(tmp, fin)
                .with_context(|| format!("cannot rename into {}", fin.display()))?;
            done.push(fin.clone());
        }
        Ok(done)
    })();
    if result.is_err() {
        for (tmp, _) in &temps {
            let _ = std::fs::remove_file(tmp);
        }
    }
    result
}

/// Checks that `dir` can be created and written, before hours of work.
pub fn check_writable(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    let probe = dir.join(".write-probe.tmp");
    std::fs::write(&probe, b"")
        .with_context(|| format!("output directory {} is not writable", dir.display()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// The records of a study as CSV: `group column, trial, scheme, inference,
/// n_goals`, the study's own columns, then `steps, reached, onset,
/// total_assistance, accuracy, onset_s, time_to_goal_s, mode_switches`
/// (time to goal empty when not reached). Numbers are written as the
/// shortest text that reads back to the same bits.
pub fn records_csv(layout: &Layout, records: &[&Record]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        layout.group_column,
        "trial",
        "scheme",
        "inference",
        "n_goals",
    ];
    header.extend(layout.descriptor_columns);
    header.extend([
        "steps",
        "reached",
        "onset",
        "total_assistance",
        "accuracy",
        "onset_s",
        "time_to_goal_s",
        "mode_switches",
    ]);
    w.write_record(&header)?;
    let num = |x: f64| ryu::Buffer::new().format(x).to_string();
    for r in records {
        let o = &r.outcome;
        let mut row = vec![
            r.group.name().to_string(),
            r.trial.to_string(),
            r.condition.name().to_string(),
            r.info.inference.to_string(),
            r.info.n_goals.to_string(),
        ];
        row.extend(r.info.columns.iter().cloned());
        row.extend([
            o.steps.to_string(),
            o.reached.to_string(),
            num(o.onset()),
            num(o.total_assistance()),
            num(o.accuracy()),
            num(o.onset_seconds()),
            o.time_to_goal().map_or(String::new(), num),
            o.mode_switches.to_string(),
        ]);
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("host-sim-out-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        // The second name is a directory path that cannot be a file.
        let arts = [
            Artifact {
                name: "a.txt".into(),
                bytes: b"a".to_vec(),
            },
            Artifact {
                name: "no/such/b.txt".into(),
                bytes: b"b".to_vec(),
            },
        ];
        assert!(write_all(&dir, &arts).is_err());
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert!(left.is_empty(), "{left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
