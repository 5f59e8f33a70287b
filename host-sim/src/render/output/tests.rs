//! The staged swap: what `--out` holds after each kind of run and failure.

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

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn failed_write_leaves_the_previous_results_and_no_stage() {
    let root = tmp("fail");
    let dir = root.join("out");
    write_all(&dir, "study", &[art("a.txt", "old")]).unwrap();
    let e = write_all(
        &dir,
        "study",
        &[art("a.txt", "new"), art("no/such/b.txt", "b")],
    );
    assert!(e.is_err());
    assert_eq!(fs::read_to_string(dir.join("a.txt")).unwrap(), "old");
    // No stage, no lock file: only the directory.
    assert_eq!(entries(&root), vec!["out"]);
    let _ = fs::remove_dir_all(root);
}

#[test]
fn a_new_run_replaces_its_earlier_run_and_keeps_foreign_entries() {
    let root = tmp("swap");
    let dir = root.join("out");
    write_all(
        &dir,
        "study",
        &[art("a.txt", "1"), art("old-only.txt", "1")],
    )
    .unwrap();
    fs::create_dir_all(dir.join("arm")).unwrap();
    fs::write(dir.join("arm/x.csv"), "kept").unwrap();
    fs::write(dir.join("mine.txt"), "user's").unwrap();
    write_all(&dir, "study", &[art("a.txt", "2")]).unwrap();
    assert_eq!(fs::read_to_string(dir.join("a.txt")).unwrap(), "2");
    assert_eq!(fs::read_to_string(dir.join("arm/x.csv")).unwrap(), "kept");
    assert_eq!(fs::read_to_string(dir.join("mine.txt")).unwrap(), "user's");
    // The earlier run wrote it and this one replaces that run: gone.
    assert!(!dir.join("old-only.txt").exists());
    assert_eq!(entries(&dir), vec![MANIFEST, "a.txt", "arm", "mine.txt"]);
    let _ = fs::remove_dir_all(root);
}

#[test]
fn runs_that_share_no_file_share_the_directory() {
    let root = tmp("share");
    let dir = root.join("out");
    write_all(&dir, "study", &[art("trials.csv", "s")]).unwrap();
    write_all(&dir, "arm", &[art("arm_trials.csv", "a")]).unwrap();
    write_all(&dir, "study", &[art("trials.csv", "s2")]).unwrap();
    assert_eq!(fs::read_to_string(dir.join("arm_trials.csv")).unwrap(), "a");
    assert_eq!(fs::read_to_string(dir.join("trials.csv")).unwrap(), "s2");
    let _ = fs::remove_dir_all(root);
}

#[test]
fn a_stage_left_by_a_dead_run_gives_back_what_it_took() {
    // A run killed after moving the foreign "arm" into its stage and
    // before the exchange: the next run restores "arm" and drops the
    // stage's half of the new results.
    let root = tmp("recover");
    let dir = root.join("out");
    write_all(&dir, "study", &[art("a.txt", "old")]).unwrap();
    // No process has pid 2^22 + 1 (beyond Linux's pid_max default).
    let token = "0123456789abcdef";
    let stage = root.join(format!(".out.host-sim-stage.4194305.{token}"));
    fs::create_dir_all(stage.join("arm")).unwrap();
    let m = Manifest::next(None, "study", ["a.txt".to_string()].into(), token);
    fs::write(stage.join(MANIFEST), m.bytes()).unwrap();
    fs::write(stage.join("a.txt"), "half").unwrap();
    fs::write(stage.join("arm/x.csv"), "kept").unwrap();
    // Look-alikes that are not stages: a user's own directories.
    let lookalikes = [
        ".out.host-sim-stage.4194305.0123456789abcdeg",
        ".out.host-sim-stage.4194305.0123456789abcdef0",
        ".out.new-4194305",
    ];
    for l in lookalikes {
        fs::create_dir_all(root.join(l)).unwrap();
        fs::write(root.join(l).join("mine"), "x").unwrap();
    }
    write_all(&dir, "study", &[art("a.txt", "new")]).unwrap();
    assert_eq!(fs::read_to_string(dir.join("a.txt")).unwrap(), "new");
    assert_eq!(fs::read_to_string(dir.join("arm/x.csv")).unwrap(), "kept");
    assert!(!stage.exists());
    for l in lookalikes {
        assert!(root.join(l).join("mine").exists(), "{l} was touched");
        assert!(!dir.join(l).exists(), "{l} moved into the results");
    }
    let _ = fs::remove_dir_all(root);
}

#[test]
fn a_live_owners_stage_is_left_alone() {
    let root = tmp("live");
    let dir = root.join("out");
    write_all(&dir, "study", &[art("a.txt", "old")]).unwrap();
    // Our own pid: alive.
    let stage = root.join(format!(
        ".out.host-sim-stage.{}.0123456789abcdef",
        std::process::id()
    ));
    fs::create_dir_all(&stage).unwrap();
    write_all(&dir, "study", &[art("a.txt", "new")]).unwrap();
    assert!(stage.exists());
    let _ = fs::remove_dir_all(root);
}

#[test]
fn a_symbolic_link_is_written_through_and_kept() {
    let root = tmp("link");
    let target = root.join("real");
    write_all(&target, "study", &[art("a.txt", "old")]).unwrap();
    #[cfg(unix)]
    {
        let link = root.join("link");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_all(&link, "study", &[art("a.txt", "new")]).unwrap();
        assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
        assert_eq!(fs::read_to_string(target.join("a.txt")).unwrap(), "new");
    }
    let _ = fs::remove_dir_all(root);
}

#[test]
fn unusable_names_fail_before_anything_is_made() {
    let root = tmp("names");
    for bad in [root.join(".."), PathBuf::from("/"), PathBuf::from(".")] {
        let e = OutputDir::open(&bad, "study", 0).unwrap_err().to_string();
        assert!(e.contains("no usable name"), "{e}");
    }
    let long = root.join("a/b").join("x".repeat(220));
    let e = OutputDir::open(&long, "study", 0).unwrap_err().to_string();
    assert!(e.contains("too long"), "{e}");
    // The parents it would have made are not left behind.
    assert!(!root.join("a").exists());
    let e = OutputDir::open(&root.join("big"), "study", u64::MAX)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not enough free space"), "{e}");
    let _ = fs::remove_dir_all(root);
}

#[test]
fn a_streamed_file_is_swapped_in_with_the_others_or_not_at_all() {
    let root = tmp("stream");
    let dir = root.join("out");
    write_all(
        &dir,
        "study",
        &[art("trials.csv", "old"), art("a.txt", "old")],
    )
    .unwrap();
    // A run that streams its records and then fails (dropped before its
    // commit): the previous results, whole, and no stage.
    let mut run = OutputDir::open(&dir, "study", 0).unwrap();
    run.stream("trials.csv")
        .unwrap()
        .write_all(b"half")
        .unwrap();
    drop(run);
    assert_eq!(fs::read_to_string(dir.join("trials.csv")).unwrap(), "old");
    assert_eq!(entries(&root), vec!["out"]);
    // One that finishes: the streamed file and the others, together.
    let mut run = OutputDir::open(&dir, "study", 0).unwrap();
    run.stream("trials.csv").unwrap().write_all(b"new").unwrap();
    assert!(run.stream("trials.csv").is_err(), "streamed twice");
    let written = run.commit(&[art("a.txt", "new")]).unwrap();
    assert_eq!(written.len(), 2);
    assert_eq!(fs::read_to_string(dir.join("trials.csv")).unwrap(), "new");
    assert_eq!(fs::read_to_string(dir.join("a.txt")).unwrap(), "new");
    assert_eq!(entries(&dir), vec![MANIFEST, "a.txt", "trials.csv"]);
    // An artifact may not have a streamed file's name.
    let mut run = OutputDir::open(&dir, "study", 0).unwrap();
    run.stream("trials.csv").unwrap();
    assert!(run.commit(&[art("trials.csv", "x")]).is_err());
    assert_eq!(fs::read_to_string(dir.join("trials.csv")).unwrap(), "new");
    let _ = fs::remove_dir_all(root);
}
