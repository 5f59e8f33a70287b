//! On Cortex-M: link with cortex-m-rt's `link.x`. Its `memory.x` is on the
//! link path twice, from the firmware library's build script and from the
//! lm3s6965 device crate's, with the same map (256 KiB of flash at 0, 64 KiB
//! of RAM at 0x2000_0000); its `device.x` (the interrupt handlers' names)
//! comes from the device crate.

fn main() {
    let target_os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if target_os != "none" {
        return;
    }
    let target = std::env::var("TARGET").unwrap_or_default();
    assert!(
        target.starts_with("thumbv7m"),
        "control-loop-rtic runs on the lm3s6965evb: build it with --target thumbv7m-none-eabi (not {target})"
    );
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
}
