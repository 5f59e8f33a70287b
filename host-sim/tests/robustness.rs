//! `host-sim robustness` end to end: five users (the noisy one twice),
//! four spaces, GRD, ADA, GRD-S and ADA-S; what it counts, and that a thread count changes nothing.

use std::path::PathBuf;
use std::process::Command;

fn run(out: &PathBuf, threads: &str) {
    let _ = std::fs::remove_dir_all(out);
    let o = Command::new(env!("CARGO_BIN_EXE_host-sim"))
        .args([
            "--quiet",
            "robustness",
            "--trials",
            "20",
            "--threads",
            threads,
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn robustness_writes_a_row_per_user_space_and_condition() {
    let base = std::env::temp_dir().join(format!("host-sim-robustness-{}", std::process::id()));
    let (one, two) = (base.join("one"), base.join("two"));
    run(&one, "1");
    run(&two, "2");
    let csv = std::fs::read_to_string(one.join("robustness.csv")).unwrap();
    assert_eq!(
        csv,
        std::fs::read_to_string(two.join("robustness.csv")).unwrap()
    );
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    // 6 runs (5 users, the noisy one twice) x 4 spaces x 4 conditions.
    assert_eq!(rows.len(), 96);
    let settles = |user: &str, space: &str, condition: &str| -> f64 {
        let r = rows
            .iter()
            .find(|r| r[0] == user && r[1] == space && r[2] == condition)
            .unwrap();
        r[6].parse().unwrap()
    };
    // The paper's user oscillates only at the goal, so its filter never
    // settles a dimension far from it. The noisy user's minor components
    // flip sign in SE(3)'s multi-dimensional modes, which the filter
    // misreads when it counts them (SPEC §12: about 3 per trial at 1000
    // trials); as no evidence (the default) they settle far less.
    for space in ["r2", "r3", "se2", "se3"] {
        assert_eq!(settles("paper", space, "ADA-S"), 0.0, "{space}");
    }
    let all = settles("noisy (minor_share 0)", "se3", "ADA-S");
    assert!(all > 0.5, "{all}");
    assert!(settles("noisy", "se3", "ADA-S") < all);
    // Plain schemes have no filter: no false-settle column.
    let grd = rows
        .iter()
        .find(|r| r[0] == "idle" && r[2] == "GRD")
        .unwrap();
    assert_eq!(grd[6], "");
    let md = std::fs::read_to_string(one.join("robustness.md")).unwrap();
    assert!(md.contains("| vertex-switching | SE(3) |"), "{md}");
    let _ = std::fs::remove_dir_all(&base);
}
