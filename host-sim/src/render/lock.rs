//! One writer per output directory: an advisory lock (`flock`, through
//! `fs4`) on the file `.NAME.host-sim-lock` beside `--out`, taken before a
//! run starts and held until its results are swapped in. A second run that
//! finds it held fails at once with one line (it never waits: a batch job
//! learns at once that its directory is taken, rather than hanging for the
//! other run's hours).
//!
//! The lock file is removed when its holder is done (while still holding
//! it); a run that takes the lock checks that the path still names the file
//! it locked, so a file removed under it is never mistaken for the lock.

use anyhow::{Context, Result, bail};
use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};

/// The lock file's name for output directory `name`.
pub fn lock_name(name: &str) -> String {
    format!(".{name}.host-sim-lock")
}

/// A held lock on an output directory.
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

#[cfg(unix)]
fn same_file(a: &fs::Metadata, b: &fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}

#[cfg(not(unix))]
fn same_file(_: &fs::Metadata, _: &fs::Metadata) -> bool {
    true
}

impl DirLock {
    /// Takes the lock of output directory `dir` (whose lock file is
    /// `parent/.NAME.host-sim-lock`), or fails naming the other run.
    pub fn acquire(parent: &Path, name: &str, dir: &Path) -> Result<Self> {
        let path = parent.join(lock_name(name));
        loop {
            let file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .with_context(|| format!("cannot create the lock file {}", path.display()))?;
            match fs4::FileExt::try_lock(&file) {
                Ok(()) => {}
                Err(fs4::TryLockError::WouldBlock) => {
                    let holder = fs::read_to_string(&path).unwrap_or_default();
                    let holder = holder.trim();
                    bail!(
                        "output directory {} is in use by another host-sim run{}: wait for it to finish or choose another --out",
                        dir.display(),
                        if holder.is_empty() {
                            String::new()
                        } else {
                            format!(" (pid {holder})")
                        }
                    );
                }
                Err(fs4::TryLockError::Error(e)) => {
                    return Err(e).with_context(|| format!("cannot lock {}", path.display()));
                }
            }
            // The previous holder may have removed the file between our open
            // and our lock: then the lock is on a file nobody else will see.
            let (Ok(held), Ok(named)) = (file.metadata(), fs::metadata(&path)) else {
                continue;
            };
            if !same_file(&held, &named) {
                continue;
            }
            file.set_len(0).ok();
            let _ = fs::write(&path, format!("{}\n", std::process::id()));
            return Ok(Self { file, path });
        }
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Removed while held, so that no directory keeps a lock file beside
        // it; a run that opened it meanwhile sees that and opens anew.
        let _ = fs::remove_file(&self.path);
        let _ = fs4::FileExt::unlock(&self.file);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_one_directory_is_refused_and_the_file_goes() {
        let root = std::env::temp_dir().join(format!("host-sim-lock-{}", std::process::id()));
        fs::create_dir_all(&root).unwrap();
        let dir = root.join("out");
        let a = DirLock::acquire(&root, "out", &dir).unwrap();
        let e = DirLock::acquire(&root, "out", &dir)
            .unwrap_err()
            .to_string();
        assert!(e.contains("in use by another host-sim run"), "{e}");
        // Another directory's lock is independent.
        let b = DirLock::acquire(&root, "other", &root.join("other")).unwrap();
        drop(a);
        assert!(!root.join(lock_name("out")).exists());
        let _again = DirLock::acquire(&root, "out", &dir).unwrap();
        drop(b);
        drop(_again);
        fs::remove_dir_all(&root).unwrap();
    }
}
