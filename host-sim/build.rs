//! Embeds the build's identity: `HOST_SIM_SOURCE_SHA256`, a SHA-256 over
//! every source file the binary is made from (this crate's and the core's
//! sources and manifests, its assets, the workspace lock file), and
//! `HOST_SIM_COMMIT`, the git commit when the tree is a git checkout
//! (`unknown` otherwise, as in a source tarball).

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::Command;

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn git(args: &[&str]) -> Option<String> {
    let o = Command::new("git").args(args).output().ok()?;
    if !o.status.success() {
        return None;
    }
    let s = String::from_utf8(o.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

/// Reruns this script when `p` changes (only if it exists: a missing path
/// would rerun it, and rebuild the crate, on every build).
fn watch(p: &Path) {
    if p.exists() {
        println!("cargo:rerun-if-changed={}", p.display());
    }
}

fn main() {
    let here = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let root = here.parent().unwrap_or(&here).to_path_buf();
    let inputs = [
        here.join("src"),
        here.join("assets"),
        here.join("Cargo.toml"),
        here.join("build.rs"),
        root.join("core-nostd/src"),
        root.join("core-nostd/Cargo.toml"),
        root.join("Cargo.lock"),
        root.join("Cargo.toml"),
    ];
    let mut list = Vec::new();
    for p in &inputs {
        watch(p);
        if p.is_dir() {
            files(p, &mut list);
        } else if p.exists() {
            list.push(p.clone());
        }
    }
    list.sort();
    let mut h = Sha256::new();
    for p in &list {
        let rel = p.strip_prefix(&root).unwrap_or(p);
        let bytes = std::fs::read(p).unwrap_or_default();
        h.update(rel.to_string_lossy().as_bytes());
        h.update([0]);
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    let digest: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    println!("cargo:rustc-env=HOST_SIM_SOURCE_SHA256={digest}");

    let commit = git(&["-C", &root.to_string_lossy(), "rev-parse", "HEAD"]);
    if commit.is_some() {
        // Rerun when HEAD moves: its file, the branch it names, packed refs.
        for (what, file) in [("--git-dir", "HEAD"), ("--git-common-dir", "packed-refs")] {
            if let Some(d) = git(&["-C", &root.to_string_lossy(), "rev-parse", what]) {
                watch(&root.join(d).join(file));
            }
        }
        if let (Some(d), Some(r)) = (
            git(&[
                "-C",
                &root.to_string_lossy(),
                "rev-parse",
                "--git-common-dir",
            ]),
            git(&["-C", &root.to_string_lossy(), "symbolic-ref", "-q", "HEAD"]),
        ) {
            watch(&root.join(d).join(r));
        }
    }
    println!(
        "cargo:rustc-env=HOST_SIM_COMMIT={}",
        commit.as_deref().unwrap_or("unknown")
    );
}
