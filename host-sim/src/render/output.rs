//! Files: every output of a run is rendered in memory, written into a
//! staging directory beside `--out`, flushed to disk, and swapped into place
//! in one step, so that after any failure or kill `--out` holds either the
//! complete previous results or the complete new ones: never a mix, never a
//! temporary.
//!
//! A run opens its output directory ([`OutputDir::open`]) before any work:
//! that resolves a symbolic link to its target (the link stays), checks the
//! name and path length, creates missing parents, takes the directory's
//! lock ([`crate::render::lock`]), cleans up after runs that died, checks the free
//! space against the run's estimate, and creates the stage
//! `PARENT/.NAME.host-sim-stage.PID.TOKEN` (the owner's pid and 16 random
//! hex digits). Anything wrong there fails in a second, not after hours.
//!
//! The swap ([`OutputDir::commit`]): into the stage the new manifest
//! ([`crate::render::manifest`], naming this run's files and those of the earlier
//! runs it keeps), then every file, each `fsync`ed, then the directory;
//! move into it whatever `--out` holds that the new results keep (foreign
//! entries, runs that share no file with this one), exchange the two
//! directories atomically (`renameat2` with `RENAME_EXCHANGE` on Linux), and
//! remove the old one, which holds the replaced runs' files. A run that
//! dies before the exchange leaves the previous results in place and its
//! stage beside them; the next run (holding the lock, and only for stages
//! whose owner process is gone) moves the kept entries back into `--out`
//! and removes the stage.

use crate::render::lock::DirLock;
use crate::render::manifest::{MANIFEST, Manifest};
use anyhow::{Context, Result, anyhow, bail};
use std::collections::BTreeSet;
use std::fs;
use std::io::Write;
use std::path::{Component, Path, PathBuf};

/// A file to be written.
#[derive(Debug)]
pub struct Artifact {
    /// Name inside the output directory.
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// The longest file name a directory entry may have (Linux's `NAME_MAX`).
const NAME_MAX: usize = 255;
/// The longest path the kernel takes (Linux's `PATH_MAX`, with its NUL).
const PATH_MAX: usize = 4095;
/// Room kept for the longest name of a file inside the directory.
const FILE_NAME_ROOM: usize = 64;
/// What every run writes besides its records (figures, report, JSON), in
/// the free-space estimate.
pub const BASE_ESTIMATE: u64 = 4 << 20;

fn stage_prefix(name: &str) -> String {
    format!(".{name}.host-sim-stage.")
}

/// The stage token of `entry` if it is exactly a stage name of `name`:
/// `.NAME.host-sim-stage.PID.TOKEN`, PID decimal, TOKEN 16 lower-case hex
/// digits; and its owner's pid.
fn parse_stage(entry: &str, name: &str) -> Option<(u32, String)> {
    let rest = entry.strip_prefix(&stage_prefix(name))?;
    let (pid, token) = rest.split_once('.')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let hex = |s: &str| s.len() == 16 && s.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'));
    if !(digits(pid) && hex(token) && !pid.starts_with('0')) {
        return None;
    }
    Some((pid.parse().ok()?, token.to_string()))
}

/// Whether process `pid` exists (a stage of a live owner is never touched).
#[cfg(target_os = "linux")]
fn process_alive(pid: u32) -> bool {
    let Some(p) = i32::try_from(pid)
        .ok()
        .and_then(rustix::process::Pid::from_raw)
    else {
        return false;
    };
    !matches!(
        rustix::process::test_kill_process(p),
        Err(rustix::io::Errno::SRCH)
    )
}

/// Without a way to ask, the lock alone decides.
#[cfg(not(target_os = "linux"))]
fn process_alive(_pid: u32) -> bool {
    false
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

/// Moves every entry of `from` for which `keep` holds into `to` (unless
/// `to` has one of that name).
fn move_entries(from: &Path, to: &Path, keep: impl Fn(&str) -> bool) -> Result<()> {
    for entry in fs::read_dir(from).with_context(|| format!("cannot read {}", from.display()))? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name == MANIFEST || !keep(&name) || to.join(&name).symlink_metadata().is_ok() {
            continue;
        }
        fs::rename(entry.path(), to.join(&name))
            .with_context(|| format!("cannot move {name} into {}", to.display()))?;
    }
    Ok(())
}

/// Cleans up after runs that died: every stage of `name` beside `dir` whose
/// owner is gone gives back the entries it had taken from `dir` (if it died
/// before its exchange), and goes. The caller holds the lock.
fn recover(parent: &Path, name: &str, dir: &Path) -> Result<()> {
    let Ok(entries) = fs::read_dir(parent) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let n = entry.file_name().to_string_lossy().into_owned();
        let Some((pid, token)) = parse_stage(&n, name) else {
            continue;
        };
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if !is_dir || process_alive(pid) {
            continue;
        }
        let stage = entry.path();
        // Its own manifest: it died before its exchange, and what it holds
        // besides its own files came from `dir`. Otherwise it holds the old
        // results after an exchange, or nothing yet.
        if let Some(m) = Manifest::read(&stage).filter(|m| m.stage == token) {
            let own = m.own();
            if dir.is_dir() {
                move_entries(&stage, dir, |n| !own.contains(n))?;
            }
        }
        fs::remove_dir_all(&stage)
            .with_context(|| format!("cannot remove the leftover {}", stage.display()))?;
    }
    Ok(())
}

/// `--out` as the run writes it: a symbolic link is followed to the
/// directory it names (and the link kept).
fn resolve(out: &Path) -> Result<PathBuf> {
    let is_link = out
        .symlink_metadata()
        .is_ok_and(|m| m.file_type().is_symlink());
    if !is_link {
        return Ok(out.to_path_buf());
    }
    let target = fs::canonicalize(out).map_err(|e| {
        anyhow!(
            "output directory {} is a symbolic link to a missing directory ({e})",
            out.display()
        )
    })?;
    if !target.is_dir() {
        bail!(
            "output directory {} is a symbolic link to {}, which is not a directory",
            out.display(),
            target.display()
        );
    }
    Ok(target)
}

/// The directory `dir` is in and its own name, checked.
fn split(dir: &Path) -> Result<(PathBuf, String)> {
    let last = dir.components().next_back();
    let name = match last {
        Some(Component::Normal(n)) => n.to_str().ok_or_else(|| {
            anyhow!(
                "output directory {} has no usable name (not UTF-8)",
                dir.display()
            )
        })?,
        _ => bail!(
            "output directory {} has no usable name (name a directory, not {})",
            dir.display(),
            if dir.as_os_str().is_empty() {
                "an empty path"
            } else {
                "., .. or /"
            }
        ),
    }
    .to_string();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name))
}

/// Whether `name` can be a file of the results: not the manifest, not
/// hidden (stages and locks are), not in a subdirectory.
fn usable(name: &str) -> bool {
    name != MANIFEST && !name.contains('/') && !name.starts_with('.')
}

/// Random hex digits for a stage's name.
fn token() -> String {
    format!("{:016x}", rand::random::<u64>())
}

/// An output directory opened for one run: locked, with its stage ready.
#[derive(Debug)]
pub struct OutputDir {
    /// `--out` as given (for messages).
    shown: PathBuf,
    /// The directory written (a link's target).
    dir: PathBuf,
    parent: PathBuf,
    command: &'static str,
    token: String,
    stage: PathBuf,
    /// Parents this run created, innermost first (removed if it fails).
    created: Vec<PathBuf>,
    /// Files written into the stage as the run went ([`OutputDir::stream`]).
    streamed: Vec<String>,
    done: bool,
    // Last: released after the stage is cleaned up.
    _lock: DirLock,
}

impl OutputDir {
    /// Opens `out` for a run of `command` that will write about `estimate`
    /// bytes; see the module docs.
    pub fn open(out: &Path, command: &'static str, estimate: u64) -> Result<Self> {
        let dir = resolve(out)?;
        if dir.symlink_metadata().is_ok() && !dir.is_dir() {
            bail!(
                "cannot create output directory {}: a file is in the way",
                out.display()
            );
        }
        let (parent, name) = split(&dir)?;
        let token = token();
        let stage_name = format!("{}{}.{token}", stage_prefix(&name), std::process::id());
        if stage_name.len() > NAME_MAX {
            bail!(
                "output directory name {name:?} is too long: at most {} bytes",
                NAME_MAX - (stage_name.len() - name.len())
            );
        }
        let stage = parent.join(&stage_name);
        let longest = stage.as_os_str().len() + 1 + FILE_NAME_ROOM;
        if longest > PATH_MAX {
            bail!(
                "output path {} is too long: its files' paths would pass {PATH_MAX} bytes",
                out.display()
            );
        }
        let mut created = Vec::new();
        let mut up = parent.as_path();
        while up.symlink_metadata().is_err() {
            created.push(up.to_path_buf());
            match up.parent() {
                Some(p) if !p.as_os_str().is_empty() => up = p,
                _ => break,
            }
        }
        let remove_created = |created: &[PathBuf]| {
            for p in created {
                let _ = fs::remove_dir(p);
            }
        };
        if let Err(e) = fs::create_dir_all(&parent) {
            remove_created(&created);
            return Err(e)
                .with_context(|| format!("cannot create output directory {}", out.display()));
        }
        let lock = match DirLock::acquire(&parent, &name, out) {
            Ok(l) => l,
            Err(e) => {
                remove_created(&created);
                return Err(e);
            }
        };
        let opened = Self {
            shown: out.to_path_buf(),
            dir,
            parent,
            command,
            token,
            stage,
            created,
            streamed: Vec::new(),
            done: false,
            _lock: lock,
        };
        recover(&opened.parent, &name, &opened.dir)?;
        if let Ok(free) = fs4::available_space(&opened.parent)
            && free < estimate
        {
            bail!(
                "not enough free space for {}: the results need about {} MB, {} MB are free",
                out.display(),
                estimate.div_ceil(1 << 20),
                free >> 20
            );
        }
        fs::create_dir(&opened.stage)
            .with_context(|| format!("cannot create output directory {}", out.display()))?;
        Ok(opened)
    }

    /// The directory the results go to (a symbolic link's target).
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Creates file `name` of the new results in the stage, for results
    /// too large to hold (a study's records), written as the run goes: it
    /// is swapped in with the others by [`OutputDir::commit`], which
    /// flushes it, and goes with the stage if the run fails or dies.
    pub fn stream(&mut self, name: &str) -> Result<fs::File> {
        if !usable(name) || self.streamed.iter().any(|n| n == name) {
            bail!("internal: artifact name {name:?} cannot be written");
        }
        let path = self.stage.join(name);
        let f =
            fs::File::create(&path).with_context(|| format!("cannot write {}", path.display()))?;
        self.streamed.push(name.to_string());
        Ok(f)
    }

    /// Writes all artifacts as the directory's new results, with the files
    /// streamed into the stage, by the staged swap of the module docs. On
    /// any error the previous results stay as they were and the stage is
    /// removed.
    pub fn commit(mut self, artifacts: &[Artifact]) -> Result<Vec<PathBuf>> {
        let mut files: BTreeSet<String> = artifacts.iter().map(|a| a.name.clone()).collect();
        if let Some(bad) = files
            .iter()
            .find(|n| !usable(n) || self.streamed.contains(n))
        {
            bail!("internal: artifact name {bad:?} cannot be written");
        }
        files.extend(self.streamed.iter().cloned());
        let exists = self.dir.is_dir();
        let old = if exists {
            Manifest::read(&self.dir)
        } else {
            None
        };
        let new = Manifest::next(old.as_ref(), self.command, files, &self.token);
        let (own, kept) = (new.own(), new.all());
        let replaced: BTreeSet<String> = old
            .map(|m| m.all())
            .unwrap_or_default()
            .difference(&kept)
            .cloned()
            .collect();
        // Entries of `--out` the new results keep.
        let keep = |n: &str| !own.contains(n) && !replaced.contains(n);
        let (stage, dir) = (self.stage.clone(), self.dir.clone());
        let mut swapped = false;
        let mut result = (|| {
            write_synced(&stage.join(MANIFEST), &new.bytes())?;
            for a in artifacts {
                write_synced(&stage.join(&a.name), &a.bytes)?;
            }
            for name in &self.streamed {
                let path = stage.join(name);
                fs::File::open(&path)
                    .and_then(|f| f.sync_all())
                    .with_context(|| format!("cannot write {}", path.display()))?;
            }
            sync_dir(&stage)?;
            if exists {
                move_entries(&dir, &stage, keep)?;
                sync_dir(&stage)?;
                exchange(&stage, &dir)?;
            } else {
                fs::rename(&stage, &dir).with_context(|| {
                    format!("cannot create output directory {}", self.shown.display())
                })?;
            }
            swapped = true;
            Ok(())
        })();
        if swapped {
            // The new results are in place, complete; only their durability
            // is in doubt if the parent cannot be flushed (said, exit 2).
            self.done = true;
            let _ = fs::remove_dir_all(&self.stage);
            result = sync_dir(&self.parent);
        }
        match result {
            Ok(()) => Ok(artifacts
                .iter()
                .map(|a| a.name.as_str())
                .chain(self.streamed.iter().map(String::as_str))
                .map(|n| self.shown.join(n))
                .collect()),
            Err(e) => {
                // Before the exchange: put the kept entries back (Drop
                // removes the stage).
                if !swapped && exists && self.stage.is_dir() {
                    let _ = move_entries(&self.stage, &self.dir, |n| !own.contains(n));
                }
                Err(e)
            }
        }
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.done {
            return;
        }
        let _ = fs::remove_dir_all(&self.stage);
        for p in &self.created {
            let _ = fs::remove_dir(p);
        }
    }
}

/// Opens `dir` and writes `artifacts` into it at once (for commands whose
/// work is quick).
pub fn write_all(
    dir: &Path,
    command: &'static str,
    artifacts: &[Artifact],
) -> Result<Vec<PathBuf>> {
    let bytes: u64 = artifacts.iter().map(|a| a.bytes.len() as u64).sum();
    OutputDir::open(dir, command, bytes)?.commit(artifacts)
}

pub use crate::render::table::records_csv_with;

#[cfg(test)]
mod tests;
