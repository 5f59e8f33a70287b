//! Files: every output is rendered in memory first and then written under a
//! temporary name and renamed, so a results directory never holds a
//! half-written file.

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

/// Serialises rows as CSV with a header.
pub fn csv_bytes<T: serde::Serialize>(rows: &[T]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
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
