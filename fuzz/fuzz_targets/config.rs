//! host-sim's configuration parsing: any text over either preset, and over
//! the arm's defaults, is accepted (and then valid) or refused with an
//! error; nothing panics.
#![no_main]

use host_sim::studies::arm::config::ArmConfig;
use host_sim::studies::point::config::{Preset, StudyConfig};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for preset in [Preset::Paper, Preset::AuthorsCode] {
        if let Ok(c) = StudyConfig::from_toml_over(preset, text) {
            assert!(c.validate().is_ok());
            // What it accepts it can print and read back to the same value.
            let back = StudyConfig::from_toml_over(preset, &c.to_toml()).unwrap();
            assert_eq!(back, c);
        }
    }
    if let Ok(c) = ArmConfig::from_toml_over_default(text) {
        assert!(c.validate().is_ok());
    }
});
