//! The host's projection of mode selection never changes a result: the
//! study's rows are byte for byte the same with rollouts across SIMD lanes
//! or one at a time (`--simd`), with or without the memo a trial's
//! conditions share (`--memo`), with or without their common ticks run
//! once (`--branch`), and with the sampled-user projection (more rollouts
//! per selection than one batch holds).

use std::path::{Path, PathBuf};
use std::process::Command;

fn study(out: &Path, flags: &[&str], config: Option<&Path>) -> Vec<u8> {
    let _ = std::fs::remove_dir_all(out);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_host-sim"));
    cmd.arg("--quiet")
        .args(flags)
        .args(["study", "--trials", "12", "--threads", "2", "--out"]);
    cmd.arg(out);
    if let Some(c) = config {
        cmd.arg("--config").arg(c);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read(out.join("trials.csv")).unwrap()
}

#[test]
fn every_projection_path_gives_the_same_rows() {
    let base: PathBuf =
        std::env::temp_dir().join(format!("host-sim-projection-{}", std::process::id()));
    let sampled = base.join("sampled.toml");
    std::fs::create_dir_all(&base).unwrap();
    // 2 samples for each of up to 6 goals, in each of 2-3 modes: batches
    // of 16 rollouts split groups.
    std::fs::write(
        &sampled,
        "[controller.selection.projection.SampledUser]\nkappa = 20.0\nsamples_per_goal = 2\nhorizon_steps = 10\n",
    )
    .unwrap();
    for config in [None, Some(sampled.as_path())] {
        let reference = study(
            &base.join("ref"),
            &["--simd", "off", "--memo", "off", "--branch", "off"],
            config,
        );
        assert!(reference.len() > 1000, "a study's rows");
        for flags in [
            &["--simd", "off"][..],
            &["--memo", "off"],
            &["--branch", "off"],
            &[],
        ] {
            let rows = study(&base.join("run"), flags, config);
            assert!(rows == reference, "{flags:?} {config:?}: rows differ");
        }
    }
    let _ = std::fs::remove_dir_all(&base);
}
