//! On Cortex-M: put `memory.x` (with the board's RAM size) on the linker
//! path, link with cortex-m-rt's `link.x`, and set `cfg(board = ...)` to the
//! QEMU board this target runs on.

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo::rustc-check-cfg=cfg(board, values(\"lm3s6965\", \"mps2\", \"microbit\"))");
    let target_os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if target_os != "none" {
        return;
    }
    let target = std::env::var("TARGET").unwrap_or_default();
    // Cortex-M0: the microbit (nRF51, 16 KiB RAM); Cortex-M3: the
    // lm3s6965evb (64 KiB); Cortex-M4F: the mps2-an386 (more).
    let (board, ram) = if target.starts_with("thumbv6m") {
        ("microbit", "16K")
    } else if target.starts_with("thumbv7em") {
        ("mps2", "64K")
    } else {
        ("lm3s6965", "64K")
    };
    println!("cargo:rustc-cfg=board=\"{board}\"");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let map = std::fs::read_to_string("memory.x").expect("memory.x is in the crate");
    std::fs::write(
        out.join("memory.x"),
        map.replace("LENGTH = 16K", &format!("LENGTH = {ram}")),
    )
    .expect("OUT_DIR is writable");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
}
