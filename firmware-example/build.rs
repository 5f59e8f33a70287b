//! On Cortex-M: put `memory.x` on the linker path, link with cortex-m-rt's
//! `link.x`, and embed the golden trace named by `GOLDEN_TRACE` (default
//! `target/golden/golden_f32.bin`, made by `host-sim golden`).

use std::path::PathBuf;

fn main() {
    let target_os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-env-changed=GOLDEN_DIR");
    if target_os != "none" {
        return;
    }
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    // RAM: 16 KiB on the Cortex-M0 board (microbit), 64 KiB on the others
    // (the lm3s6965 has 64 KiB; the mps2-an386 more).
    let target = std::env::var("TARGET").unwrap_or_default();
    let ram = if target.starts_with("thumbv6m") {
        "16K"
    } else {
        "64K"
    };
    let map = std::fs::read_to_string("memory.x").expect("memory.x is in the crate");
    std::fs::write(
        out.join("memory.x"),
        map.replace("LENGTH = 16K", &format!("LENGTH = {ram}")),
    )
    .expect("OUT_DIR is writable");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    let dir = std::env::var("GOLDEN_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"))
                .join("../target/golden")
        });
    let file = if std::env::var_os("CARGO_FEATURE_F64").is_some() {
        "golden_f64.bin"
    } else {
        "golden_f32.bin"
    };
    let trace = dir.join(file);
    if !trace.exists() {
        panic!(
            "no golden trace at {}: run `cargo run --release -p host-sim -- golden` first, or set GOLDEN_DIR",
            trace.display()
        );
    }
    println!("cargo:rerun-if-changed={}", trace.display());
    println!(
        "cargo:rustc-env=GOLDEN_TRACE={}",
        trace.canonicalize().expect("exists").display()
    );
}
