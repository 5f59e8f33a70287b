//! End-to-end tests of `hil`'s QEMU boards: they never outlive the run,
//! whatever signal ends it, and what can be checked of the image and the
//! thread count is checked before any board starts.
//!
//! The tests that run boards need `qemu-system-arm` and the M4F image
//! (`cargo build --release -p firmware-example --bin control-loop --target
//! thumbv7em-none-eabihf`, which `scripts/hil` builds); without them they
//! say so and pass, unless `HOST_SIM_REQUIRE_HIL=1` (set by `.ci/run`)
//! makes that a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_host-sim"))
}

fn root(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("host-sim-hil-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn refused(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err}");
}

/// The M4F image, if QEMU and the image are there.
fn board() -> Option<PathBuf> {
    let image = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../target/thumbv7em-none-eabihf/release/control-loop");
    let qemu = Command::new("qemu-system-arm")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if qemu && image.exists() {
        return Some(image);
    }
    let why = format!(
        "needs qemu-system-arm ({}) and {} ({})",
        if qemu { "found" } else { "missing" },
        image.display(),
        if image.exists() { "found" } else { "missing" }
    );
    assert!(std::env::var_os("HOST_SIM_REQUIRE_HIL").is_none(), "{why}");
    eprintln!("skipped: {why}");
    None
}

/// The pids of the live QEMU boards (`qemu-system-arm ... -kernel IMAGE`;
/// not the `--version` probe that precedes them) whose parent is `parent`.
fn children(parent: u32) -> Vec<u32> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
            continue;
        };
        // pid (comm) state ppid ...: after the last ')'.
        let rest: Vec<&str> = stat
            .rsplit_once(')')
            .map_or("", |(_, r)| r)
            .split_whitespace()
            .collect();
        if rest.get(1).and_then(|p| p.parse::<u32>().ok()) != Some(parent) || rest[0] == "Z" {
            continue;
        }
        let cmdline = std::fs::read(e.path().join("cmdline")).unwrap_or_default();
        let args: Vec<&[u8]> = cmdline.split(|&b| b == 0).collect();
        if args
            .first()
            .is_some_and(|a| a.ends_with(b"qemu-system-arm"))
            && args.contains(&&b"-kernel"[..])
        {
            out.push(pid);
        }
    }
    out
}

/// Whether `pid` is gone (or a zombie nobody has reaped yet: dead).
fn gone(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(stat) => stat
            .rsplit_once(')')
            .is_some_and(|(_, r)| r.split_whitespace().next() == Some("Z")),
    }
}

#[cfg(target_os = "linux")]
#[test]
fn no_board_outlives_hil_whatever_signal_ends_it() {
    let Some(image) = board() else { return };
    let r = root("signals");
    for (name, sig) in [("TERM", 15), ("HUP", 1), ("INT", 2), ("KILL", 9)] {
        let out = r.join(name);
        let mut hil = bin()
            .args([
                "--quiet",
                "hil",
                "--trials",
                "5000",
                "--threads",
                "1",
                "--image",
            ])
            .arg(&image)
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        let qemu = loop {
            let c = children(hil.id());
            if !c.is_empty() {
                break c;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "SIG{name}: no board started"
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        // Let the board connect and run a little.
        std::thread::sleep(Duration::from_millis(500));
        let status = Command::new("kill")
            .args([&format!("-{sig}"), &hil.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
        let _ = hil.wait().unwrap();
        let t1 = Instant::now();
        while !qemu.iter().all(|&p| gone(p)) {
            assert!(
                t1.elapsed() < Duration::from_secs(5),
                "SIG{name}: QEMU {qemu:?} still running after hil ended"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        // No results: the run did not finish.
        assert!(!out.join("trials.csv").exists(), "SIG{name}");
    }
    let _ = std::fs::remove_dir_all(r);
}

#[test]
fn threads_are_capped_at_the_cores_and_images_are_checked_before_any_board() {
    let r = root("checks");
    let out = r.join("out");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let o = bin()
        .args(["--quiet", "hil", "--trials", "1", "--threads"])
        .arg((cores + 1).to_string())
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    refused(&o, "more than the");
    let Some(image) = board() else { return };
    // An x86 program, a soft-float image for the M4F, and an ELF header
    // with nothing behind it (QEMU's own complaint is shown).
    let sh = PathBuf::from("/bin/sh");
    let header = r.join("header.elf");
    let mut bytes = std::fs::read(&image).unwrap()[..52].to_vec();
    bytes.resize(4096, 0);
    std::fs::write(&header, &bytes).unwrap();
    let soft = r.join("soft.elf");
    let mut bytes = std::fs::read(&image).unwrap();
    bytes[37] &= !0x04; // e_flags bit 0x400: EF_ARM_ABI_FLOAT_HARD
    std::fs::write(&soft, &bytes).unwrap();
    for (img, needle) in [
        (&sh, "not a control-loop image for thumbv7em-none-eabihf"),
        (&soft, "built without the FPU"),
        (&header, "qemu"),
    ] {
        let o = bin()
            .args([
                "--quiet",
                "hil",
                "--trials",
                "1",
                "--threads",
                "1",
                "--image",
            ])
            .arg(img)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        refused(&o, needle);
        assert!(
            !out.exists(),
            "{}: a directory was left behind",
            img.display()
        );
    }
    let _ = std::fs::remove_dir_all(r);
}

#[test]
fn a_later_study_removes_hil_json() {
    let Some(image) = board() else { return };
    let r = root("later");
    let out = r.join("out");
    let o = bin()
        .args([
            "--quiet",
            "hil",
            "--trials",
            "1",
            "--spaces",
            "r2",
            "--threads",
            "1",
        ])
        .arg("--image")
        .arg(&image)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("hil.json").exists());
    let o = bin()
        .args([
            "--quiet", "study", "--trials", "1", "--spaces", "r2", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success());
    // The study replaced the hil run (they share trials.csv): hil.json
    // described boards that did not compute these results.
    assert!(!out.join("hil.json").exists());
    assert!(out.join("trials.csv").exists());
    let _ = std::fs::remove_dir_all(r);
}
