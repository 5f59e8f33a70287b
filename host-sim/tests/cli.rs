//! End-to-end tests of the `host-sim` command line.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_host-sim"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("host-sim-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_study(command: &str, out: &PathBuf, threads: &str) -> std::process::Output {
    bin()
        .args([
            "--quiet",
            command,
            "--trials",
            "12",
            "--seed",
            "7",
            "--threads",
            threads,
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap()
}

fn same_files_for_one_and_two_threads(command: &str, csv: &str) -> (PathBuf, String) {
    let (a, b) = (tmp(&format!("{command}1")), tmp(&format!("{command}2")));
    for (dir, threads) in [(&a, "1"), (&b, "2")] {
        let o = run_study(command, dir, threads);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let ca = std::fs::read(a.join(csv)).unwrap();
    assert_eq!(ca, std::fs::read(b.join(csv)).unwrap());
    let _ = std::fs::remove_dir_all(b);
    (a, String::from_utf8(ca).unwrap())
}

#[test]
fn trials_csv_is_byte_identical_for_any_thread_count() {
    let (a, text) = same_files_for_one_and_two_threads("study", "trials.csv");
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "space,trial,scheme,inference,n_goals,mode_set,intended_goal,steps,reached,onset,total_assistance,accuracy,onset_s,time_to_goal_s,mode_switches"
    );
    // 4 spaces x 12 trials x 7 conditions (GRD, ENT, KL, HEU, ADA, GRD-S,
    // ADA-S).
    assert_eq!(lines.count(), 4 * 12 * 7);
    for f in [
        "summary.json",
        "report.md",
        "fig3_onset.svg",
        "fig3_onset.png",
        "fig5_accuracy.png",
        "success_rate.png",
        "time_to_goal.svg",
    ] {
        assert!(a.join(f).exists(), "{f} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    let acc = &summary["spaces"]["r2"]["accuracy"];
    // 5 schemes in the omnibus tests: 10 Tukey-Kramer pairs; 4 signed-rank
    // tests against GRD, and 2 more for GRD-S and ADA-S (their own family).
    assert_eq!(acc["posthoc"].as_array().unwrap().len(), 10);
    let paired = acc["paired"].as_array().unwrap();
    assert_eq!(paired.len(), 6);
    for p in paired {
        assert_eq!(p["b"], "GRD");
        let n = p["wins"].as_u64().unwrap()
            + p["losses"].as_u64().unwrap()
            + p["ties"].as_u64().unwrap();
        assert_eq!(n, 12, "{p}");
        assert!(p["p_holm"].as_f64().unwrap() >= p["p"].as_f64().unwrap());
    }
    assert_eq!(acc["friedman"]["df"], 4);
    assert_eq!(summary["spaces"]["r2"]["success"]["GRD"]["n"], 12);
    // McNemar against GRD: the four schemes, then GRD-S and ADA-S.
    assert_eq!(
        summary["spaces"]["r2"]["mcnemar"].as_array().unwrap().len(),
        6
    );
    assert_eq!(summary["seed"], 7);
    let _ = std::fs::remove_dir_all(a);
}

#[test]
fn records_stream_in_trial_order_across_the_runners_chunks() {
    // 4100 trials: the runner's first chunk of 4096 and a second of 4. Rows
    // are written as each chunk completes, so one thread and two (which
    // finish the trials of a chunk in another order) must give the same
    // bytes, and the rows must run through every trial in order, each
    // trial's 7 conditions together.
    let (a, b) = (tmp("chunks1"), tmp("chunks2"));
    for (dir, threads) in [(&a, "1"), (&b, "2")] {
        let o = bin()
            .args(["--quiet", "study", "--spaces", "r2", "--trials", "4100"])
            .args(["--seed", "7", "--threads", threads, "--out"])
            .arg(dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let csv = std::fs::read(a.join("trials.csv")).unwrap();
    assert_eq!(csv, std::fs::read(b.join("trials.csv")).unwrap());
    let text = String::from_utf8(csv).unwrap();
    let trials: Vec<u32> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    let expected: Vec<u32> = (0..4100).flat_map(|t| [t; 7]).collect();
    assert_eq!(trials, expected);
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn arm_study_is_byte_identical_for_any_thread_count_and_writes_its_files() {
    let (out, csv) = same_files_for_one_and_two_threads("arm", "arm_trials.csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "task,trial,scheme,inference,n_goals,sparsity,steps,reached,onset,total_assistance,accuracy,onset_s,time_to_goal_s,mode_switches"
    );
    // 2 tasks x 12 trials x (5 schemes + GRD-S + ADA-S + the no-assistance
    // control).
    assert_eq!(lines.count(), 2 * 12 * 8);
    assert!(csv.lines().skip(1).any(|l| l.contains(",USER,")));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("arm_summary.json")).unwrap()).unwrap();
    let rs = &s["tasks"]["same_orientation"]["onset"]["rank_sum_vs_grd"]["KL"];
    for k in ["u", "z", "p"] {
        assert!(rs[k].is_number(), "{k}");
    }
    // The control has a success rate but is not among the tested schemes.
    assert!(s["tasks"]["same_orientation"]["success"]["USER"]["rate"].is_number());
    let paired = s["tasks"]["same_orientation"]["onset"]["paired"]
        .as_array()
        .unwrap();
    // ENT, KL, HEU, ADA, and GRD-S, ADA-S in their own family.
    assert_eq!(paired.len(), 6);
    for f in [
        "arm_report.md",
        "fig6_onset.svg",
        "fig6_accuracy.png",
        "fig6_success_rate.png",
        "fig6_time_to_goal.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(out);
}

fn fails_with(args: &[&str], needle: &str) {
    let out = tmp("bad");
    let o = bin().args(args).arg("--out").arg(&out).output().unwrap();
    assert!(!o.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(
        !out.join("trials.csv").exists(),
        "{args:?} wrote a results file"
    );
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn bad_input_gets_one_clear_line_and_writes_nothing() {
    fails_with(&["study", "--spaces", "r4"], "r4");
    fails_with(&["study", "--trials", "0"], "trials must be at least 1");
    fails_with(&["study", "--spaces", "r2,r2"], "twice");
    fails_with(&["study", "--threads", "0"], "--threads must be at least 1");
    fails_with(&["arm", "--threads", "0"], "--threads must be at least 1");
    let cfg = std::env::temp_dir().join(format!("host-sim-bad-{}.toml", std::process::id()));
    std::fs::write(&cfg, "[world]\nno_such_key = 1\n").unwrap();
    fails_with(&["study", "--config", cfg.to_str().unwrap()], "no_such_key");
    std::fs::write(&cfg, "[controller.ramp]\nrho1_ng = 1.5\nrho2_ng = 1.2\n").unwrap();
    fails_with(&["study", "--config", cfg.to_str().unwrap()], "rho1 < rho2");
    std::fs::write(&cfg, "schemes = [\"KL\"]\n").unwrap();
    fails_with(
        &["study", "--config", cfg.to_str().unwrap()],
        "must include GRD",
    );
    // The Rust variant names of earlier files still read (here as the same
    // refusal, so the alias was understood).
    std::fs::write(&cfg, "schemes = [\"Kl\"]\n").unwrap();
    fails_with(
        &["study", "--config", cfg.to_str().unwrap()],
        "must include GRD",
    );
    std::fs::write(&cfg, "[world.user]\nkind = \"vertex\"\nspeed = -1.0\n").unwrap();
    fails_with(
        &["study", "--config", cfg.to_str().unwrap()],
        "world.user.speed",
    );
    std::fs::write(
        &cfg,
        "[world.stop]\nkind = \"per-dimension\"\ntranslation = -1.0\nrotation = 0.02\n",
    )
    .unwrap();
    fails_with(&["study", "--config", cfg.to_str().unwrap()], "world.stop");
    std::fs::write(&cfg, "[user]\nkind = \"vertex\"\nspeed = -1.0\n").unwrap();
    fails_with(&["arm", "--config", cfg.to_str().unwrap()], "user.speed");
    std::fs::write(
        &cfg,
        "[stop]\nkind = \"norms\"\ntranslation = \"far\"\nrotation = 0.1\n",
    )
    .unwrap();
    fails_with(
        &["arm", "--config", cfg.to_str().unwrap()],
        "expected f64 in `stop`",
    );
    std::fs::write(&cfg, "[world.mode_sets]\nr3 = [[[1, 2]]]\n").unwrap();
    fails_with(
        &["study", "--config", cfg.to_str().unwrap()],
        "does not cover",
    );
    let _ = std::fs::remove_file(cfg);
}

#[test]
fn unwritable_output_is_named() {
    // A path below a regular file can never be created.
    let file = std::env::temp_dir().join(format!("host-sim-file-{}", std::process::id()));
    std::fs::write(&file, b"x").unwrap();
    let o = bin()
        .args(["--quiet", "study", "--trials", "1", "--out"])
        .arg(file.join("sub"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("cannot create output directory"), "{err}");
    let _ = std::fs::remove_file(file);
}

#[test]
fn default_config_prints_and_reads_back() {
    let o = bin().args(["config", "--print-default"]).output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("trials = 5000"));
    let cfg = std::env::temp_dir().join(format!("host-sim-default-{}.toml", std::process::id()));
    std::fs::write(&cfg, text.replace("trials = 5000", "trials = 2")).unwrap();
    let out = tmp("cfg");
    let o = bin()
        .args([
            "--quiet",
            "study",
            "--spaces",
            "r2",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    // 2 trials x 7 conditions (GRD, ENT, KL, HEU, ADA, GRD-S, ADA-S).
    assert_eq!(csv.lines().count(), 1 + 2 * 7);
    let _ = std::fs::remove_dir_all(out);
    let _ = std::fs::remove_file(cfg);
}

#[test]
fn arm_default_config_prints_and_reads_back() {
    let o = bin()
        .args(["config", "--arm", "--print-default"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("trials = 1000") && text.contains("rotation_length = 0.2"));
    let cfg =
        std::env::temp_dir().join(format!("host-sim-arm-default-{}.toml", std::process::id()));
    std::fs::write(&cfg, text.replace("trials = 1000", "trials = 2")).unwrap();
    let out = tmp("arm-cfg");
    let o = bin()
        .args(["--quiet", "arm", "--config", cfg.to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("arm_trials.csv")).unwrap();
    // 2 tasks x 2 trials x 8 conditions (the five schemes, GRD-S, ADA-S, USER).
    assert_eq!(csv.lines().count(), 1 + 2 * 2 * 8);
    // The sensitivity grids' three variants each, on both tasks, 2 trials:
    // the rotational weight, then the settle filter's two thresholds (in
    // user steps) for GRD, GRD-S and ADA-S.
    let report = std::fs::read_to_string(out.join("arm_report.md")).unwrap();
    for (key, levels) in [
        ("rotation_length", ["0.1", "0.2", "1"]),
        ("settle_steps", ["0.5", "1", "2"]),
        ("release_steps", ["1", "2", "4"]),
    ] {
        for l in levels {
            let row = format!("| {key} = {l} | 2 | ");
            assert_eq!(report.matches(&row).count(), 2, "{row}\n{report}");
        }
    }
    let settle_row = report
        .lines()
        .find(|l| l.starts_with("| settle_steps = 1 | 2 |"))
        .unwrap();
    assert!(
        settle_row.contains("GRD-S") && settle_row.contains("ADA-S") && !settle_row.contains("KL"),
        "{settle_row}"
    );
    let _ = std::fs::remove_dir_all(out);
    let _ = std::fs::remove_file(cfg);
}

#[test]
fn trial_command_draws_fig2() {
    let out = tmp("trial");
    let o = bin()
        .args(["trial", "--space", "r2", "--seed", "3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "fig2_trial.svg",
        "fig2_trial.pdf",
        "fig2_trial.png",
        "trial.json",
        "ticks.csv",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    // The console table is one table: every line the same width.
    let stdout = String::from_utf8_lossy(&o.stdout);
    let table: Vec<usize> = stdout
        .lines()
        .filter(|l| l.starts_with(['│', '┌', '└', '╞', '├']))
        .map(|l| l.chars().count())
        .collect();
    assert!(table.len() >= 7, "{stdout}");
    assert!(table.iter().all(|&w| w == table[0]), "{stdout}");
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn study_logs_the_ticks_of_chosen_trials() {
    let out = tmp("logticks");
    let o = bin()
        .args([
            "--quiet",
            "study",
            "--spaces",
            "r2,se2",
            "--trials",
            "3",
            "--log-ticks",
            "r2:2,se2:0",
            "--figure-width",
            "90",
            "--figure-height",
            "70",
            "--dpi",
            "100",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "ticks_r2_2.csv",
        "trial_r2_2.json",
        "ticks_se2_0.csv",
        "trial_se2_0.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let head = std::fs::read_to_string(out.join("ticks_se2_0.csv")).unwrap();
    assert!(
        head.starts_with("scheme,tick,time_s,x,y,heading,u_h_0,"),
        "{}",
        &head[..60]
    );
    // 90 mm x 70 mm at 100 dpi: 354 x 276 pixels (IHDR width, height).
    let png = std::fs::read(out.join("fig3_onset.png")).unwrap();
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    assert_eq!((be(&png[16..20]), be(&png[20..24])), (354, 276));
    assert!(
        std::fs::read(out.join("fig3_onset.pdf"))
            .unwrap()
            .starts_with(b"%PDF-")
    );
    // A trial the study does not run is refused before it runs.
    let o = bin()
        .args([
            "study",
            "--spaces",
            "r2",
            "--trials",
            "3",
            "--log-ticks",
            "r2:3",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("trials 0 to 2"));
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn help_shows_the_defaults_and_a_missing_flag_is_named() {
    let o = bin().args(["study", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "5000",
        "2018",
        "r2,r3,se2,se3",
        "[default: 160]",
        "[default: 300]",
    ] {
        assert!(help.contains(needle), "{needle} in\n{help}");
    }
    let o = bin().args(["fk"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--deg"));
}

#[test]
fn fk_prints_one_json_object() {
    // Candle pose (J2 = J3 = 180 deg): the arm points straight up, so the
    // tool z axis is the base z axis and the height is the sum of the
    // links along it (checked against the core's own FK in the core tests).
    let o = bin()
        .args(["fk", "--format", "json", "--deg", "0,180,180,0,0,0"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = v["position_m"].as_array().unwrap();
    assert_eq!(p.len(), 3);
    let z = p[2].as_f64().unwrap();
    assert!(z > 0.9 && z < 1.0, "{z}");
    assert!((v["rotation_matrix"][2][2].as_f64().unwrap() - 1.0).abs() < 1e-12);
    // The text form names its units, frames and the quaternion.
    let o = bin()
        .args(["fk", "--deg", "0,180,180,0,0,0"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in ["(m)", "base frame", "tip", "quaternion (w, x, y, z)"] {
        assert!(text.contains(needle), "{needle} in {text}");
    }
    // Negative angles parse (the list starts with a minus sign).
    let o = bin()
        .args(["fk", "--deg", "-30,40,-50,60,-70,80"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for bad in ["1,2,3", "a,b,c,d,e,f", "1,2,3,4,5,inf"] {
        let o = bin().args(["fk", "--deg", bad]).output().unwrap();
        assert!(!o.status.success(), "{bad}");
        assert_eq!(
            String::from_utf8_lossy(&o.stderr).trim().lines().count(),
            1,
            "{bad}"
        );
    }
}

fn one_line_exit_2(args: &[&str], needle: &str) {
    let o = bin().args(args).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {:?}", o.status);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn reproducers_of_the_reliability_report_exit_2_with_one_line() {
    // Each of these panicked, aborted, hung or was accepted before.
    let dir = std::env::temp_dir().join(format!("host-sim-rel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let ws = cfg("ws.toml", "[world]\nworkspace = 1e308\n");
    one_line_exit_2(&["study", "--config", &ws], "at most 100");
    one_line_exit_2(&["trial", "--config", &ws], "at most 100");
    let spread = cfg("spread.toml", "start_spread_deg = 1e308\n");
    one_line_exit_2(&["arm", "--config", &spread], "start_spread_deg");
    for cmd in ["study", "arm", "bench"] {
        one_line_exit_2(&[cmd, "--trials", "4294967295"], "at most 1000000");
    }
    let kappa = cfg(
        "kappa.toml",
        "[world.user]\nkind = \"noisy\"\nspeed = 0.2\nkappa = 5e-324\nmax_zero_probability = 0.1\nmax_scale_probability = 0.1\n",
    );
    one_line_exit_2(&["study", "--config", &kappa], "world.user.kappa");
    one_line_exit_2(&["bench", "--threads", "0"], "--threads must be at least 1");
    one_line_exit_2(&["study", "--config", "/dev/urandom"], "larger than");
    // The Boltzmann likelihood is selectable from a file.
    let boltz = cfg(
        "b.toml",
        "[inference.bayes.likelihood.Boltzmann]\nbeta = 2.0\n",
    );
    let o = bin().args(["config", "--print-default"]).output().unwrap();
    assert!(o.status.success());
    let out = dir.join("bz");
    let o = bin()
        .args([
            "--quiet", "study", "--trials", "2", "--spaces", "r2", "--config", &boltz, "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("Boltzmann"));
    // A full stdout is an error (exit 2), a closed pipe is not.
    let full = std::fs::File::create("/dev/full").unwrap();
    let o = bin()
        .args(["config", "--print-default"])
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot write to standard output"));
    // An error with stderr full still exits 2 (no panic, which is 101).
    let full = std::fs::File::create("/dev/full").unwrap();
    let o = bin()
        .args(["study", "--trials", "0"])
        .stderr(full)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(dir);
}

fn grid(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("host-sim-cli-{}-{name}.toml", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

const SMALL_GRID: &str = r#"
spaces = ["r2", "se3"]
trials = 5
[grid]
"controller.selection.horizon_steps" = [5, 10]
"inference.dnf.lambda" = [1.0, 10.0]
"#;

#[test]
fn a_sweep_run_whole_and_as_three_merged_shards_writes_the_same_files() {
    let g = grid("sweep", SMALL_GRID);
    let whole = tmp("sweep-whole");
    let o = bin()
        .args([
            "--quiet",
            "sweep",
            "--trials-csv",
            "--threads",
            "2",
            "--grid",
        ])
        .arg(&g)
        .arg("--out")
        .arg(&whole)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut shards = Vec::new();
    for k in 1..=3 {
        let d = tmp(&format!("sweep-shard{k}"));
        let o = bin()
            .args([
                "--quiet",
                "sweep",
                "--threads",
                "1",
                "--shard",
                &format!("{k}/3"),
                "--grid",
            ])
            .arg(&g)
            .arg("--out")
            .arg(&d)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        shards.push(d);
    }
    let merged = tmp("sweep-merged");
    let o = bin()
        .args(["merge", "--trials-csv"])
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // 4 cells x 2 spaces x 5 trials.
    let line = String::from_utf8_lossy(&o.stdout);
    assert!(
        line.contains("merged 3 shards: 4 cells, 40 trials"),
        "{line}"
    );
    let mut names: Vec<String> = std::fs::read_dir(&whole)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "cells.csv",
            "sweep.json",
            "sweep_effects.pdf",
            "sweep_effects.png",
            "sweep_effects.svg",
            "sweep_report.md",
            "trials.csv"
        ]
    );
    for n in &names {
        let a = std::fs::read(whole.join(n)).unwrap();
        let b = std::fs::read(merged.join(n)).unwrap();
        assert!(a == b, "{n} differs between the whole run and the merge");
    }
    // cells.csv: header + 4 cells x 2 spaces x 7 conditions (the five
    // schemes, GRD-S, ADA-S) x 6 metrics.
    let cells = std::fs::read_to_string(whole.join("cells.csv")).unwrap();
    assert_eq!(cells.lines().count(), 1 + 4 * 2 * 7 * 6);
    // trials.csv: header + 40 trials x 7 conditions.
    let trials = std::fs::read_to_string(whole.join("trials.csv")).unwrap();
    assert_eq!(trials.lines().count(), 1 + 40 * 7);
    // Shards of another sweep (another seed) do not merge with these.
    let other = tmp("sweep-other");
    let o = bin()
        .args([
            "--quiet", "sweep", "--seed", "9", "--shard", "3/3", "--grid",
        ])
        .arg(&g)
        .arg("--out")
        .arg(&other)
        .output()
        .unwrap();
    assert!(o.status.success());
    let bad = tmp("sweep-bad-merge");
    let o = bin()
        .args(["merge"])
        .args([&shards[0], &shards[1], &other])
        .arg("--out")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different sweeps"));
    assert!(!bad.exists());
}

#[test]
fn bad_grids_get_one_line_and_write_nothing() {
    let cases = [
        (
            "[grid]\n\"controller.nope\" = [1]\n",
            "not a configuration key",
        ),
        ("[grid]\n\"inference.dnf.lambda\" = []\n", "empty list"),
        (
            "[grid]\n\"inference.dnf.lambda\" = [1,2,3,4,5,6,7,8,9]\n\"controller.selection.horizon_steps\" = [1,2,3,4,5,6,7,8]\n",
            "more than --max-cells 64",
        ),
        (
            "[grid]\n\"controller.selection.horizon_steps\" = [0]\n",
            "grid cell 0",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let g = grid(&format!("bad{i}"), text);
        let out = tmp(&format!("sweep-bad{i}"));
        let o = bin()
            .args(["sweep", "--grid"])
            .arg(&g)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{text}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
        assert!(!out.exists());
    }
}

#[test]
fn a_sweep_starts_every_cell_from_its_base_config() {
    let g = grid(
        "sweep-base",
        "spaces = [\"r2\"]\ntrials = 3\n[grid]\n\"inference.dnf.lambda\" = [1.0, 2.0]\n",
    );
    let base = grid(
        "sweep-base-config",
        "[world.user]\nkind = \"deadband\"\ndeadband = 0.01\nspeed = 0.2\n",
    );
    let out = tmp("sweep-base");
    let o = bin()
        .args(["--quiet", "sweep", "--grid"])
        .arg(&g)
        .arg("--config")
        .arg(&base)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(doc["grid"]["base"]["world"]["user"]["kind"], "deadband");
    // A base that names a preset is refused: the grid file names it.
    let bad = grid("sweep-base-bad", "preset = \"paper\"\n");
    let o = bin()
        .args(["sweep", "--grid"])
        .arg(&g)
        .arg("--config")
        .arg(&bad)
        .arg("--out")
        .arg(tmp("sweep-base-bad"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("set `preset` in the grid file"));
}

#[test]
fn the_study_runs_in_f32_deterministically() {
    let (a, b) = (tmp("f32-1"), tmp("f32-2"));
    for (dir, threads) in [(&a, "1"), (&b, "2")] {
        let o = bin()
            .args([
                "--quiet",
                "study",
                "--precision",
                "f32",
                "--trials",
                "8",
                "--threads",
                threads,
                "--out",
            ])
            .arg(dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let ta = std::fs::read(a.join("trials.csv")).unwrap();
    assert_eq!(ta, std::fs::read(b.join("trials.csv")).unwrap());
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(doc["config"]["precision"], "f32");
    // Times are in the protocol's seconds (steps x 0.1 in f64), not in
    // steps x 0.1f32 widened.
    let text = String::from_utf8(ta).unwrap();
    let mut reached = 0;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        // Counted from the right (mode_set holds commas): steps is the 8th, time_to_goal_s the 2nd.
        let (steps, time) = (f[f.len() - 8], f[f.len() - 2]);
        if !time.is_empty() {
            let steps: f64 = steps.parse().unwrap();
            assert_eq!(time.parse::<f64>().unwrap(), steps * 0.1, "{line}");
            reached += 1;
        }
    }
    assert!(reached > 0);
}

#[test]
fn hil_without_qemu_or_image_says_what_to_install_or_build() {
    let out = tmp("hil-none");
    // No QEMU on the PATH: one line saying how to install it.
    let o = bin()
        .env("PATH", "/nonexistent")
        .args(["--quiet", "hil", "--trials", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("apt-get install qemu-system-arm"), "{err}");
    assert!(!out.exists(), "nothing may be written");
    // The board computes in f32 only.
    one_line_exit_2(&["hil", "--precision", "f64"], "f32");
    // With QEMU present, a missing image names the command that builds it.
    let qemu = Command::new("qemu-system-arm").arg("--version").output();
    if qemu.is_ok_and(|q| q.status.success()) {
        one_line_exit_2(
            &[
                "hil",
                "--target",
                "m3",
                "--image",
                "/nonexistent/control-loop",
            ],
            "cargo build --release -p firmware-example --bin control-loop --target thumbv7m-none-eabi",
        );
    }
}

#[test]
fn stall_aware_conditions_change_nothing_of_the_others() {
    // The same study with and without GRD-S and ADA-S: the other
    // conditions' rows are the same bytes, and their statistics the same
    // numbers (the stall-aware conditions are their own Holm family and stay
    // out of the omnibus tests), since every condition of a trial runs from
    // the same initial conditions and randomness.
    let (with, without) = (tmp("stall-with"), tmp("stall-without"));
    let config = tmp("stall-config.toml");
    std::fs::write(&config, "stall_aware_schemes = []\n").unwrap();
    for (dir, extra) in [(&with, None), (&without, Some(&config))] {
        let mut cmd = bin();
        cmd.args([
            "--quiet", "study", "--trials", "40", "--seed", "5", "--spaces", "r2,se2", "--out",
        ])
        .arg(dir);
        if let Some(c) = extra {
            cmd.arg("--config").arg(c);
        }
        let o = cmd.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let rows = |d: &PathBuf| std::fs::read_to_string(d.join("trials.csv")).unwrap();
    let kept: Vec<String> = rows(&with)
        .lines()
        .filter(|l| !l.contains(",GRD-S,") && !l.contains(",ADA-S,"))
        .map(str::to_owned)
        .collect();
    let plain: Vec<String> = rows(&without).lines().map(str::to_owned).collect();
    assert_eq!(kept, plain);
    // 2 spaces x 40 trials x 2 more conditions.
    assert_eq!(rows(&with).lines().count(), plain.len() + 160);
    let summary = |d: &PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
    };
    let (a, b) = (summary(&with), summary(&without));
    let spaces = |v: &serde_json::Value| v["spaces"].as_object().cloned().unwrap();
    let (sa, sb) = (spaces(&a), spaces(&b));
    assert_eq!(sa.len(), 2);
    let plain_rows = |v: &serde_json::Value| -> Vec<serde_json::Value> {
        v.as_array()
            .unwrap()
            .iter()
            .filter(|m| !m["a"].as_str().unwrap_or("").ends_with("-S"))
            .cloned()
            .collect()
    };
    for (name, ga) in &sa {
        let gb = &sb[name];
        assert_eq!(
            plain_rows(&ga["mcnemar"]),
            plain_rows(&gb["mcnemar"]),
            "{name}"
        );
        assert_eq!(
            ga["accuracy"]["kruskal_wallis"],
            gb["accuracy"]["kruskal_wallis"]
        );
        assert_eq!(ga["accuracy"]["friedman"], gb["accuracy"]["friedman"]);
        assert_eq!(
            plain_rows(&ga["accuracy"]["paired"]),
            plain_rows(&gb["accuracy"]["paired"])
        );
        // And the stall-aware rows exist.
        assert!(
            ga["mcnemar"]
                .as_array()
                .unwrap()
                .iter()
                .any(|m| m["a"] == "ADA-S")
        );
    }
    let report = std::fs::read_to_string(with.join("report.md")).unwrap();
    assert!(report.contains("## Stall-aware selection against GRD"));
    assert!(report.contains("| R2 | ADA-S |"));
}
