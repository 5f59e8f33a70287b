//! `host-sim mechanism` end to end: both configurations and both tasks in
//! `arm_mechanism.md`, the same bytes on one thread and two, and a bad flag
//! refused with one line and exit status 2.

use std::path::Path;
use std::process::{Command, Output};

fn run(out: &Path, threads: &str) -> Output {
    let _ = std::fs::remove_dir_all(out);
    Command::new(env!("CARGO_BIN_EXE_host-sim"))
        .args([
            "--quiet",
            "mechanism",
            "--trials",
            "3",
            "--threads",
            threads,
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn mechanism_writes_both_configurations_and_tasks() {
    let base = std::env::temp_dir().join(format!("host-sim-mechanism-{}", std::process::id()));
    let (one, two) = (base.join("one"), base.join("two"));
    for (dir, threads) in [(&one, "1"), (&two, "2")] {
        let o = run(dir, threads);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let md = std::fs::read_to_string(one.join("arm_mechanism.md")).unwrap();
    assert_eq!(
        md,
        std::fs::read_to_string(two.join("arm_mechanism.md")).unwrap()
    );
    for heading in [
        "## The default configuration",
        "## The DNF's proximity term off",
        "### 4 goals, same orientation",
        "### 5 goals, different orientations",
    ] {
        assert!(md.contains(heading), "{heading}\n{md}");
    }
    // 2 configurations x 2 tasks, each a row per condition (the five
    // schemes, GRD-S, ADA-S, USER); the user alone is never assisted and
    // never "intended at onset".
    let user: Vec<&str> = md.lines().filter(|l| l.starts_with("| USER |")).collect();
    assert_eq!(user.len(), 4);
    for l in user {
        let cells: Vec<&str> = l.split('|').map(str::trim).collect();
        assert_eq!((cells[4], cells[7]), ("0.00", "-"), "{l}");
    }
    // A refused flag: one line, exit 2, nothing written.
    let bad = base.join("bad");
    let o = run(&bad, "0");
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    assert!(!bad.join("arm_mechanism.md").exists());
    let _ = std::fs::remove_dir_all(&base);
}
