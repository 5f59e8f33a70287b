//! End-to-end tests of sweeps and their shards: provenance in every
//! output, `merge` refusing damaged, altered or foreign shards, conditions
//! by name in every cell, and `--max-cells` before any work.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_host-sim"))
}

fn root(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("host-sim-shards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// Exit 2 and one line on stderr that contains `needle`.
fn refused(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err}");
}

const GRID: &str = r#"
spaces = ["r2", "se2"]
trials = 4
[grid]
"inference.dnf.lambda" = [1.0, 10.0]
"controller.selection.horizon_steps" = [5, 10]
"#;

fn sweep(grid: &Path, out: &Path, extra: &[&str]) -> Output {
    bin()
        .args(["--quiet", "sweep", "--grid"])
        .arg(grid)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn merge(shards: &[PathBuf], out: &Path) -> Output {
    bin()
        .arg("merge")
        .args(shards)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// Shards 1/2 and 2/2 of `text` under `r`.
fn shards(r: &Path, text: &str) -> (PathBuf, Vec<PathBuf>) {
    let grid = r.join("grid.toml");
    std::fs::write(&grid, text).unwrap();
    let dirs: Vec<PathBuf> = (1..=2).map(|k| r.join(format!("s{k}"))).collect();
    for (k, d) in dirs.iter().enumerate() {
        ok(sweep(&grid, d, &["--shard", &format!("{}/2", k + 1)]));
    }
    (grid, dirs)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn copy_dir(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

#[test]
fn tampered_shards_are_refused_with_one_line_and_nothing_written() {
    let r = root("tamper");
    let (_, good) = shards(&r, GRID);
    let out = r.join("merged");
    ok(merge(&good, &out));
    let _ = std::fs::remove_dir_all(&out);
    let bad = [r.join("t1"), r.join("t2")];
    // Each case alters copies of the two good shards, then merges them.
    type Tamper = fn(&[PathBuf; 2]);
    let cases: [(&str, Tamper, &str); 5] = [
        (
            "a flipped byte",
            |b| {
                let p = b[0].join("records.bin");
                let mut bytes = std::fs::read(&p).unwrap();
                let mid = bytes.len() / 2;
                bytes[mid] ^= 0x01;
                std::fs::write(&p, bytes).unwrap();
            },
            "does not match the digest",
        ),
        (
            "an appended byte",
            |b| {
                let p = b[1].join("records.bin");
                let mut bytes = std::fs::read(&p).unwrap();
                bytes.push(0);
                std::fs::write(&p, bytes).unwrap();
            },
            "does not match the digest",
        ),
        (
            "a lowered record count",
            |b| {
                let p = b[0].join("shard.json");
                let mut info = json(&p);
                let n = info["records"].as_u64().unwrap();
                info["records"] = (n - 1).into();
                std::fs::write(&p, serde_json::to_vec(&info).unwrap()).unwrap();
            },
            "holds",
        ),
        (
            "one shard's records over the other's",
            |b| {
                std::fs::copy(b[1].join("records.bin"), b[0].join("records.bin")).unwrap();
            },
            "does not match the digest",
        ),
        (
            "one shard's records and their digest and count over the other's",
            |b| {
                std::fs::copy(b[1].join("records.bin"), b[0].join("records.bin")).unwrap();
                let (mut to, from) = (
                    json(&b[0].join("shard.json")),
                    json(&b[1].join("shard.json")),
                );
                to["records"] = from["records"].clone();
                to["records_sha256"] = from["records_sha256"].clone();
                std::fs::write(b[0].join("shard.json"), serde_json::to_vec(&to).unwrap()).unwrap();
            },
            "expected cell 0, space 0, trial 0",
        ),
    ];
    for (what, tamper, needle) in cases {
        for (b, g) in bad.iter().zip(&good) {
            copy_dir(g, b);
        }
        tamper(&bad);
        let o = merge(&bad, &out);
        refused(&o, needle);
        assert!(!out.exists(), "{what}: the merge wrote its output");
    }
    let _ = std::fs::remove_dir_all(r);
}

#[test]
fn every_output_records_its_build_and_merge_refuses_another() {
    let r = root("build");
    let (grid, good) = shards(&r, GRID);
    // The build: a 64-digit source digest; the record format: 2.
    let check = |doc: &serde_json::Value, what: &str| {
        let digest = doc["build"]["source_sha256"].as_str().unwrap_or_default();
        assert_eq!(digest.len(), 64, "{what}: {}", doc["build"]);
        assert!(doc["build"]["version"].is_string(), "{what}");
        assert!(doc["build"]["commit"].is_string(), "{what}");
        assert_eq!(doc["record_format"], 2, "{what}");
    };
    let shard = json(&good[0].join("shard.json"));
    check(&shard, "shard.json");
    // The resolved configuration of every cell, not only the preset's name.
    assert_eq!(shard["configs"].as_array().unwrap().len(), 4);
    assert_eq!(shard["configs"][0]["controller"]["dt"], 0.1);
    let whole = r.join("whole");
    ok(sweep(&grid, &whole, &[]));
    let sweep_json = json(&whole.join("sweep.json"));
    check(&sweep_json, "sweep.json");
    assert_eq!(
        sweep_json["cells"][3]["config"]["inference"]["dnf"]["lambda"],
        10.0
    );
    let study = r.join("study");
    ok(bin()
        .args([
            "--quiet", "study", "--trials", "2", "--spaces", "r2", "--out",
        ])
        .arg(&study)
        .output()
        .unwrap());
    check(&json(&study.join("summary.json")), "summary.json");

    let out = r.join("merged");
    let bad = [r.join("b1"), good[1].clone()];
    type Edit = fn(&mut serde_json::Value);
    let cases: [(Edit, &str); 3] = [
        (
            |i| i["build"]["source_sha256"] = "0".repeat(64).into(),
            "merge with the build that ran the shards",
        ),
        (
            // What a build whose preset had another dt would have stored.
            |i| i["configs"][1]["controller"]["dt"] = 0.05.into(),
            "cell 1's configuration differs",
        ),
        (|i| i["record_format"] = 1.into(), "records in format 1"),
    ];
    for (edit, needle) in cases {
        copy_dir(&good[0], &bad[0]);
        let p = bad[0].join("shard.json");
        let mut info = json(&p);
        edit(&mut info);
        std::fs::write(&p, serde_json::to_vec(&info).unwrap()).unwrap();
        refused(&merge(&bad, &out), needle);
        assert!(!out.exists());
    }
    let _ = std::fs::remove_dir_all(r);
}

/// A factor over the scheme list and one over the no-assistance control:
/// the cells run different conditions.
const CONDITIONS_GRID: &str = r#"
spaces = ["r2"]
trials = 4
[grid]
schemes = [["GRD", "ENT"], ["GRD", "KL", "ADA"]]
no_assistance_control = [false, true]
"#;

#[test]
fn a_factor_that_changes_the_conditions_labels_each_cell_by_its_own() {
    let r = root("conditions");
    let (grid, parts) = shards(&r, CONDITIONS_GRID);
    let whole = r.join("whole");
    ok(sweep(&grid, &whole, &["--trials-csv"]));
    // Keys sort: no_assistance_control is the slower factor. Every cell
    // also runs the default stall-aware GRD-S and ADA-S, after the schemes
    // and before the user alone.
    let expect: [&[&str]; 4] = [
        &["GRD", "ENT", "GRD-S", "ADA-S"],
        &["GRD", "KL", "ADA", "GRD-S", "ADA-S"],
        &["GRD", "ENT", "GRD-S", "ADA-S", "USER"],
        &["GRD", "KL", "ADA", "GRD-S", "ADA-S", "USER"],
    ];
    let mut csv = csv::Reader::from_path(whole.join("cells.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (cell_col, scheme_col) = (col("cell"), col("scheme"));
    let mut seen: Vec<Vec<String>> = vec![Vec::new(); 4];
    for row in csv.records() {
        let row = row.unwrap();
        let cell: usize = row[cell_col].parse().unwrap();
        let scheme = row[scheme_col].to_string();
        if !seen[cell].contains(&scheme) {
            seen[cell].push(scheme);
        }
    }
    for (cell, want) in expect.iter().enumerate() {
        assert_eq!(seen[cell], *want, "cells.csv, cell {cell}");
    }
    let doc = json(&whole.join("sweep.json"));
    for (cell, want) in expect.iter().enumerate() {
        assert_eq!(
            doc["cells"][cell]["conditions"],
            serde_json::json!(want),
            "sweep.json"
        );
    }
    let report = std::fs::read_to_string(whole.join("sweep_report.md")).unwrap();
    assert!(
        report.contains("| GRD, KL, ADA, GRD-S, ADA-S, USER |"),
        "{report}"
    );
    assert!(report.contains("| GRD, ENT, GRD-S, ADA-S |"), "{report}");
    // Every run of trials.csv carries its own cell's condition: 4 trials x
    // (4 + 5 + 5 + 6) conditions.
    let trials = std::fs::read_to_string(whole.join("trials.csv")).unwrap();
    assert_eq!(trials.lines().count(), 1 + 4 * (4 + 5 + 5 + 6));
    // The shards, merged, write the same files byte for byte.
    let merged = r.join("merged");
    ok(bin()
        .args(["merge", "--trials-csv"])
        .args(&parts)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap());
    for n in ["cells.csv", "sweep.json", "sweep_report.md", "trials.csv"] {
        assert!(
            std::fs::read(whole.join(n)).unwrap() == std::fs::read(merged.join(n)).unwrap(),
            "{n} differs between the whole sweep and the merge"
        );
    }
    let _ = std::fs::remove_dir_all(r);
}

#[test]
fn max_cells_comes_first_and_cell_counts_never_overflow() {
    let r = root("cells");
    let out = r.join("out");
    let levels = |n: usize| {
        (1..=n)
            .map(|v| format!("{v}.0"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // 100^3 = a million cells, refused at once, before any cell is built:
    // cell 0 has an invalid horizon (0 steps), which building it would
    // report instead.
    let horizons: String = (0..100)
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let big = r.join("big.toml");
    std::fs::write(
        &big,
        format!(
            "[grid]\n\"controller.selection.horizon_steps\" = [{horizons}]\n\"controller.rotation_length\" = [{l}]\n\"controller.user_limit\" = [{l}]\n",
            l = levels(100)
        ),
    )
    .unwrap();
    let t0 = Instant::now();
    refused(
        &sweep(&big, &out, &[]),
        "1000000 cells, more than --max-cells 64",
    );
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    // 256^8 = 2^64 cells: a count that wraps to 0 in 64 bits; refused even
    // with --yes, and no (empty) shard is written.
    let keys = [
        "controller.dt",
        "controller.user_limit",
        "controller.rotation_length",
        "controller.select_every",
        "controller.selection_budget",
        "inference.dnf.lambda",
        "world.workspace",
        "world.min_separation",
    ];
    let text: String = std::iter::once("[grid]\n".to_string())
        .chain(
            keys.iter()
                .map(|k| format!("\"{k}\" = [{}]\n", levels(256))),
        )
        .collect();
    let huge = r.join("huge.toml");
    std::fs::write(&huge, text).unwrap();
    refused(
        &sweep(&huge, &out, &["--yes", "--shard", "1/1"]),
        "more cells than can be counted",
    );
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(r);
}

/// An arm grid: two levels of one key, three trials per task.
const ARM_GRID: &str = r#"
study = "arm"
trials = 3
[grid]
rotation_length = [0.1, 1.0]
"#;

#[test]
fn the_arm_is_swept_whole_and_in_merged_shards_alike() {
    let r = root("arm");
    let (grid, parts) = shards(&r, ARM_GRID);
    let whole = r.join("whole");
    ok(sweep(&grid, &whole, &["--trials-csv"]));
    let doc = json(&whole.join("sweep.json"));
    assert_eq!(doc["grid"]["study"], "arm");
    let cells = doc["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 2);
    assert_eq!(cells[1]["factors"]["rotation_length"], 1.0);
    assert_eq!(cells[1]["config"]["rotation_length"], 1.0);
    // The arm's defaults: every scheme, GRD-S, ADA-S and the user alone,
    // on both tasks.
    let conditions = ["GRD", "ENT", "KL", "HEU", "ADA", "GRD-S", "ADA-S", "USER"];
    assert_eq!(cells[0]["conditions"], serde_json::json!(conditions));
    for task in ["same_orientation", "different_orientations"] {
        assert!(cells[0]["tasks"][task].is_object(), "{task}");
    }
    // cells.csv: a row per cell, task, condition and metric (6);
    // trials.csv: a row per cell, task, trial and condition.
    let text = |n: &str| std::fs::read_to_string(whole.join(n)).unwrap();
    let cells_csv = text("cells.csv");
    assert!(cells_csv.starts_with("cell,rotation_length,task,scheme,metric,"));
    assert_eq!(cells_csv.lines().count(), 1 + 2 * 2 * conditions.len() * 6);
    assert_eq!(
        text("trials.csv").lines().count(),
        1 + 2 * 2 * 3 * conditions.len()
    );
    assert!(text("sweep_report.md").contains("3 trials per task and cell"));
    let shard = json(&parts[0].join("shard.json"));
    assert_eq!(shard["study"], "arm");
    assert_eq!(shard["configs"][1]["rotation_length"], 1.0);
    // The shards, merged, write the same files byte for byte.
    let merged = r.join("merged");
    ok(bin()
        .args(["merge", "--trials-csv"])
        .args(&parts)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap());
    for n in ["cells.csv", "sweep.json", "sweep_report.md", "trials.csv"] {
        assert!(
            std::fs::read(whole.join(n)).unwrap() == std::fs::read(merged.join(n)).unwrap(),
            "{n} differs between the whole arm sweep and the merge"
        );
    }
    // A point-robot shard does not merge with an arm one.
    std::fs::create_dir_all(r.join("point")).unwrap();
    let (_, point) = shards(&r.join("point"), GRID);
    refused(
        &merge(&[parts[0].clone(), point[1].clone()], &r.join("mixed")),
        "not of the arm study",
    );
    let _ = std::fs::remove_dir_all(r);
}
