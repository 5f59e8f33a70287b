//! Files: every output of a run is rendered in memory, written into a fresh
//! staging directory beside `--out`, flushed to disk, and swapped into place
//! in one step, so that after any failure or kill `--out` holds either the
//! complete previous results or the complete new ones: never a mix, never a
//! temporary.
//!
//! The swap: stage `PARENT/.NAME.new-PID` (a manifest first, naming our
//! files, then every file, each `fsync`ed, then the directory), move into it
//! whatever `--out` holds that is not ours (another study's subdirectory,
//! say), exchange the two directories atomically (`renameat2` with
//! `RENAME_EXCHANGE` on Linux), and remove the old one. A run that dies
//! before the exchange leaves the previous results in place and the stage
//! beside it; the next run moves any foreign entries the stage holds back
//! into `--out` and removes it.

use crate::engine::Record;
use crate::report::Layout;
use anyhow::{Context, Result, anyhow};
use std::collections::BTreeSet;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A file to be written.
#[derive(Debug)]
pub struct Artifact {
    /// Name inside the output directory.
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// The manifest's name inside a stage.
const MANIFEST: &str = ".host-sim-manifest";

fn split(dir: &Path) -> Result<(PathBuf, String)> {
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| anyhow!("output directory {} has no usable name", dir.display()))?
        .to_string();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name))
}

fn sync_dir(dir: &Path) -> Result<()> {
    fs::File::open(dir)
        .and_then(|f| f.sync_all())
        .with_context(|| format!("cannot flush directory {}", dir.display()))
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f =
        fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    f.write_all(bytes)
        .and_then(|()| f.sync_all())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Exchanges two directories atomically.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> Result<()> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE)
        .map_err(std::io::Error::from)
        .with_context(|| format!("cannot swap the new results into {}", b.display()))
}

/// Exchanges two directories (not atomically: a window with `b` absent).
#[cfg(not(target_os = "linux"))]
fn exchange(a: &Path, b: &Path) -> Result<()> {
    let aside = b.with_extension("swap");
    fs::rename(b, &aside)
        .and_then(|()| fs::rename(a, b))
        .and_then(|()| fs::rename(&aside, a))
        .with_context(|| format!("cannot swap the new results into {}", b.display()))
}

/// Moves every entry of `from` that the manifest set does not name into
/// `to` (unless `to` has one of that name).
fn move_foreign(from: &Path, to: &Path, ours: &BTreeSet<String>) -> Result<()> {
    for entry in fs::read_dir(from).with_context(|| format!("cannot read {}", from.display()))? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name == MANIFEST || ours.contains(&name) || to.join(&name).exists() {
            continue;
        }
        fs::rename(entry.path(), to.join(&name))
            .with_context(|| format!("cannot move {name} into {}", to.display()))?;
    }
    Ok(())
}

/// Cleans up after a run that died: every `.NAME.new-*` stage beside `dir`
/// gives back the foreign entries its manifest does not name, and goes.
fn recover(parent: &Path, name: &str, dir: &Path) -> Result<()> {
    let prefix = format!(".{name}.new-");
    let Ok(entries) = fs::read_dir(parent) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let n = entry.file_name().to_string_lossy().into_owned();
        if !n.starts_with(&prefix) || !entry.path().is_dir() {
            continue;
        }
        let stage = entry.path();
        // A stage with a manifest died before its exchange; one without is
        // the old results after an exchange (its foreign entries had moved).
        if let Ok(text) = fs::read_to_string(stage.join(MANIFEST)) {
            let ours: BTreeSet<String> = text.lines().map(str::to_string).collect();
            if dir.is_dir() {
                move_foreign(&stage, dir, &ours)?;
            }
        }
        fs::remove_dir_all(&stage)
            .with_context(|| format!("cannot remove the leftover {}", stage.display()))?;
    }
    let _ = fs::remove_file(dir.join(MANIFEST));
    Ok(())
}

/// Writes all artifacts as `dir`'s new results (created if needed), by the
/// staged swap of the module docs. On any error the previous results stay
/// as they were and the stage is removed.
pub fn write_all(dir: &Path, artifacts: &[Artifact]) -> Result<Vec<PathBuf>> {
    let (parent, name) = split(dir)?;
    fs::create_dir_all(&parent)
        .with_context(|| format!("cannot create output directory {}", parent.display()))?;
    if dir.exists() && !dir.is_dir() {
        return Err(anyhow!(
            "cannot create output directory {}: a file is in the way",
            dir.display()
        ));
    }
    recover(&parent, &name, dir)?;
    let stage = parent.join(format!(".{name}.new-{}", std::process::id()));
    let _ = fs::remove_dir_all(&stage);
    fs::create_dir(&stage)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    let ours: BTreeSet<String> = artifacts.iter().map(|a| a.name.clone()).collect();
    let result = (|| {
        let manifest: String = ours.iter().map(|n| format!("{n}\n")).collect();
        write_synced(&stage.join(MANIFEST), manifest.as_bytes())?;
        for a in artifacts {
            write_synced(&stage.join(&a.name), &a.bytes)?;
        }
        sync_dir(&stage)?;
        if dir.is_dir() {
            move_foreign(dir, &stage, &ours)?;
            sync_dir(&stage)?;
            exchange(&stage, dir)?;
        } else {
            fs::rename(&stage, dir)
                .with_context(|| format!("cannot create output directory {}", dir.display()))?;
        }
        sync_dir(&parent)?;
        Ok(())
    })();
    match result {
        Ok(()) => {
            // Past the exchange: the stage holds the old results alone.
            let _ = fs::remove_dir_all(&stage);
            let _ = fs::remove_file(dir.join(MANIFEST));
            Ok(artifacts.iter().map(|a| dir.join(&a.name)).collect())
        }
        Err(e) => {
            // Before the exchange: put foreign entries back, drop the stage.
            if dir.is_dir() && stage.is_dir() {
                let _ = move_foreign(&stage, dir, &ours);
            }
            let _ = fs::remove_dir_all(&stage);
            Err(e)
        }
    }
}

/// Checks that `dir` can be created and written, before hours of work.
pub fn check_writable(dir: &Path) -> Result<()> {
    fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    let probe = dir.join(".write-probe.tmp");
    fs::write(&probe, b"")
        .with_context(|| format!("output directory {} is not writable", dir.display()))?;
    let _ = fs::remove_file(probe);
    Ok(())
}

/// The records of a study as CSV: `group column, trial, scheme, inference,
/// n_goals`, the study's own columns, then `steps, reached, onset,
/// total_assistance, accuracy, onset_s, time_to_goal_s, mode_switches`
/// (time to goal empty when not reached). Numbers are written as the
/// shortest text that reads back to the same bits.
pub fn records_csv(layout: &Layout, records: &[&Record]) -> Result<Vec<u8>> {
    let rows: Vec<(Vec<String>, &Record)> = records.iter().map(|r| (Vec::new(), *r)).collect();
    records_csv_with(layout, &[], &rows)
}

/// [`records_csv`] with leading columns of its own before each record's
/// (a sweep's cell and factor values).
pub fn records_csv_with(
    layout: &Layout,
    lead_header: &[String],
    rows: &[(Vec<String>, &Record)],
) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<&str> = lead_header.iter().map(String::as_str).collect();
    header.extend([
        layout.group_column,
        "trial",
        "scheme",
        "inference",
        "n_goals",
    ]);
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
    for (lead, r) in rows {
        let o = &r.outcome;
        let mut row = lead.clone();
        row.extend([
            r.group.name().to_string(),
            r.trial.to_string(),
            r.condition.name().to_string(),
            r.info.inference.to_string(),
            r.info.n_goals.to_string(),
        ]);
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
    w.into_inner().map_err(|e| anyhow!("csv: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("host-sim-out-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    fn art(name: &str, bytes: &str) -> Artifact {
        Artifact {
            name: name.into(),
            bytes: bytes.as_bytes().to_vec(),
        }
    }

    #[test]
    fn failed_write_leaves_the_previous_results_and_no_stage() {
        let root = tmp("fail");
        let dir = root.join("out");
        write_all(&dir, &[art("a.txt", "old")]).unwrap();
        // The second name is a path that cannot be a file in the stage.
        let e = write_all(&dir, &[art("a.txt", "new"), art("no/such/b.txt", "b")]);
        assert!(e.is_err());
        assert_eq!(fs::read_to_string(dir.join("a.txt")).unwrap(), "old");
        let left: Vec<_> = fs::read_dir(&root)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(left, vec![std::ffi::OsString::from("out")], "{left:?}");
        let _ = fs::remove_dir_all(root);
    }

    #[test]
    fn a_new_run_replaces_ours_and_keeps_foreign_entries() {
        let root = tmp("swap");
        let dir = root.join("out");
        write_all(&dir, &[art("a.txt", "1"), art("old-only.txt", "1")]).unwrap();
        fs::create_dir_all(dir.join("arm")).unwrap();
        fs::write(dir.join("arm/x.csv"), "kept").unwrap();
        write_all(&dir, &[art("a.txt", "2")]).unwrap();
        assert_eq!(fs::read_to_string(dir.join("a.txt")).unwrap(), "2");
        assert_eq!(fs::read_to_string(dir.join("arm/x.csv")).unwrap(), "kept");
        // Not in the new manifest, so foreign to it: kept, not mixed in.
        assert_eq!(fs::read_to_string(dir.join("old-only.txt")).unwrap(), "1");
        assert!(!dir.join(MANIFEST).exists());
        let _ = fs::remove_dir_all(root);
    }

    #[test]
    fn a_stage_left_by_a_killed_run_gives_back_foreign_entries() {
        // A run killed after moving the foreign "arm" into its stage and
        // before the exchange: the next run restores "arm" and drops the
        // stage's half of the new results.
        let root = tmp("recover");
        let dir = root.join("out");
        write_all(&dir, &[art("a.txt", "old")]).unwrap();
        let stage = root.join(".out.new-1");
        fs::create_dir_all(stage.join("arm")).unwrap();
        fs::write(stage.join(MANIFEST), "a.txt\n").unwrap();
        fs::write(stage.join("a.txt"), "half").unwrap();
        fs::write(stage.join("arm/x.csv"), "kept").unwrap();
        write_all(&dir, &[art("a.txt", "new")]).unwrap();
        assert_eq!(fs::read_to_string(dir.join("a.txt")).unwrap(), "new");
        assert_eq!(fs::read_to_string(dir.join("arm/x.csv")).unwrap(), "kept");
        assert!(!stage.exists());
        let _ = fs::remove_dir_all(root);
    }
}
