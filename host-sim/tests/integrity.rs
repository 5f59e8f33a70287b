//! End-to-end tests of the results directory's integrity: one writer at a
//! time, a run owning its files, symbolic links, look-alikes of stages,
//! and everything that can be checked being checked before the run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_host-sim"))
}

/// A fresh directory of its own for one test.
fn root(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("host-sim-int-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Exit 2 and one line on stderr that contains `needle`.
fn refused(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err}");
}

fn study(out: &Path, extra: &[&str]) -> Output {
    let trials = if extra.contains(&"--trials") {
        &[][..]
    } else {
        &["--trials", "3"][..]
    };
    bin()
        .args(["--quiet", "study", "--spaces", "r2"])
        .args(trials)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn a_second_writer_fails_with_one_line_and_touches_nothing() {
    let r = root("two");
    let out = r.join("out");
    assert!(study(&out, &[]).status.success());
    let before = std::fs::read(out.join("trials.csv")).unwrap();
    // This test holds the directory's lock, as a run in progress does
    // (flock on the file beside it; scripts/fault-injection races two real
    // processes 40 times).
    let lock = std::fs::File::create(r.join(".out.host-sim-lock")).unwrap();
    fs4::FileExt::try_lock(&lock).unwrap();
    // A run's stage while it runs: this process is its live owner.
    let stage = r.join(format!(
        ".out.host-sim-stage.{}.0123456789abcdef",
        std::process::id()
    ));
    std::fs::create_dir(&stage).unwrap();
    // Another study, and an arm study (which may share the directory), are
    // refused; neither touches the results or the live run's stage.
    refused(
        &study(&out, &["--seed", "5"]),
        "in use by another host-sim run",
    );
    let arm = bin()
        .args(["--quiet", "arm", "--trials", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    refused(&arm, "in use by another host-sim run");
    assert_eq!(std::fs::read(out.join("trials.csv")).unwrap(), before);
    assert!(stage.is_dir());
    // Once the holder is done, the next run goes ahead.
    drop(lock);
    std::fs::remove_file(r.join(".out.host-sim-lock")).unwrap();
    std::fs::remove_dir(&stage).unwrap();
    assert!(study(&out, &["--seed", "5"]).status.success());
    assert_ne!(std::fs::read(out.join("trials.csv")).unwrap(), before);
    // No stage and no lock file left beside it.
    assert_eq!(entries(&r), vec!["out"]);
    let _ = std::fs::remove_dir_all(r);
}

#[test]
fn a_run_removes_the_files_of_the_run_it_replaces_and_keeps_the_rest() {
    let r = root("own");
    let out = r.join("out");
    let grid = r.join("grid.toml");
    std::fs::write(
        &grid,
        "spaces = [\"r2\"]\ntrials = 2\n[grid]\n\"inference.dnf.lambda\" = [1.0, 10.0]\n",
    )
    .unwrap();
    let sweep = |extra: &[&str]| {
        let o = bin()
            .args(["--quiet", "sweep", "--grid"])
            .arg(&grid)
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    sweep(&["--trials-csv"]);
    assert!(out.join("trials.csv").exists());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    // A sweep without --trials-csv replaces the earlier sweep: its
    // trials.csv goes, the user's file stays.
    sweep(&[]);
    assert!(
        !out.join("trials.csv").exists(),
        "an earlier sweep's trials.csv stayed"
    );
    assert!(out.join("cells.csv").exists());
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );

    // An arm study shares no file with a study: both stay, whatever order.
    let both = r.join("both");
    assert!(study(&both, &[]).status.success());
    let arm = bin()
        .args(["--quiet", "arm", "--trials", "2", "--out"])
        .arg(&both)
        .output()
        .unwrap();
    assert!(arm.status.success());
    assert!(study(&both, &["--seed", "5"]).status.success());
    assert!(both.join("arm_trials.csv").exists());
    assert!(both.join("trials.csv").exists());
    let _ = std::fs::remove_dir_all(r);
}

#[cfg(unix)]
#[test]
fn an_output_link_is_written_through_and_kept() {
    let r = root("link");
    let target = r.join("real");
    std::fs::create_dir_all(&target).unwrap();
    std::fs::write(target.join("keep.txt"), "kept").unwrap();
    let link = r.join("link");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    assert!(study(&link, &[]).status.success());
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    assert!(target.join("trials.csv").exists());
    assert_eq!(
        std::fs::read_to_string(target.join("keep.txt")).unwrap(),
        "kept"
    );
    assert_eq!(entries(&r), vec!["link", "real"]);
    let _ = std::fs::remove_dir_all(r);
}

#[test]
fn directories_that_only_look_like_stages_are_never_touched() {
    let r = root("lookalike");
    let out = r.join("out");
    assert!(study(&out, &[]).status.success());
    let names = [
        ".out.new-1",
        ".out.new-99999",
        ".out.host-sim-stage.1.notahextoken0000",
        ".out.host-sim-stage.x.0123456789abcdef",
        ".out.host-sim-stage-backup",
    ];
    for n in names {
        std::fs::create_dir_all(r.join(n)).unwrap();
        std::fs::write(r.join(n).join("mine.txt"), n).unwrap();
    }
    assert!(study(&out, &["--seed", "9"]).status.success());
    for n in names {
        assert_eq!(
            std::fs::read_to_string(r.join(n).join("mine.txt")).unwrap(),
            n
        );
        assert!(!out.join(n).exists(), "{n} was moved into the results");
    }
    let _ = std::fs::remove_dir_all(r);
}

#[test]
fn what_can_be_checked_is_checked_before_the_run() {
    let r = root("early");
    // 20000 trials of R2: many seconds of work that must not start.
    let long = ["--trials", "20000"];
    let t0 = Instant::now();
    refused(&study(&r.join("sub/.."), &long), "no usable name");
    let name = "x".repeat(230);
    refused(&study(&r.join("new").join(&name), &long), "too long");
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    // Nothing was made: no empty directory, no parent, no stage, no lock.
    assert_eq!(entries(&r), Vec::<String>::new());
    let _ = std::fs::remove_dir_all(r);
}

#[test]
fn toml_errors_are_short_and_meaningless_values_are_refused() {
    let r = root("values");
    let cfg = r.join("c.toml");
    let out = r.join("out");
    let run = |text: &str| {
        std::fs::write(&cfg, text).unwrap();
        bin()
            .args(["study", "--trials", "2", "--config"])
            .arg(&cfg)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    // A 10 KB line is quoted in at most 60 characters.
    let o = run(&format!("trials = \"{}\n", "a".repeat(10_000)));
    refused(&o, "TOML parse error");
    assert!(o.stderr.len() < 400, "{} bytes", o.stderr.len());
    refused(
        &run("[controller]\ndt = 1e9\n"),
        "controller.dt must lie in",
    );
    refused(
        &run("[controller]\ndt = 5e-324\n"),
        "controller.dt must lie in",
    );
    refused(
        &run("[world.user]\nkind = \"vertex\"\nspeed = 1e308\n"),
        "world.user.speed",
    );
    refused(
        &run("[world.stop]\nkind = \"per-dimension\"\ntranslation = 10.0\nrotation = 0.02\n"),
        "not goal tolerances",
    );
    refused(
        &run("[world.stop]\nkind = \"norms\"\ntranslation = 0.02\nrotation = 4.0\n"),
        "not goal tolerances",
    );
    // A grid factor inside another factor's table.
    let grid = r.join("g.toml");
    std::fs::write(
        &grid,
        "[grid]\n\"controller.ramp\" = [{ rho3 = 0.5 }]\n\"controller.ramp.rho3\" = [0.4]\n",
    )
    .unwrap();
    let o = bin()
        .args(["sweep", "--grid"])
        .arg(&grid)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    refused(&o, "overlap");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(r);
}
