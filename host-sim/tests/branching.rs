//! A trial's conditions that differ only in their mode-selection scheme run
//! as one episode until their choices differ
//! (`host_sim::engine::branch::run_episodes`). Each condition's outcome
//! is still the one its own episode gives, bit for bit (the path too), in
//! both studies; and the ticks one condition's tick serves for others are
//! a large share of the point study's.

use host_sim::engine::Study;
use host_sim::engine::branch::take_tick_counts;
use host_sim::studies::arm::ArmStudy;
use host_sim::studies::arm::config::ArmConfig;
use host_sim::studies::point::PointStudy;
use host_sim::studies::point::config::{Preset, StudyConfig};

fn same_outcomes<S: Study>(study: &S, trials: u32, record: bool) {
    let conditions = study.conditions();
    for g in study.groups() {
        for i in 0..trials {
            let t = study.draw(g, i).unwrap();
            let alone: Vec<_> = conditions
                .iter()
                .map(|&c| study.run(&t, c, record).unwrap())
                .collect();
            let together = study.run_conditions(&t, &conditions, record).unwrap();
            assert!(together == alone, "{g:?} trial {i}: outcomes differ");
        }
    }
}

// One test, so that no other test's episodes enter the tick counts.
#[test]
fn shared_ticks_change_no_outcome() {
    let points = PointStudy::new(StudyConfig::preset(Preset::Paper));
    take_tick_counts();
    same_outcomes(&points, 25, false);
    let (ticks, shared) = take_tick_counts();
    // Measured separately (tick by tick, each condition on its own): 36-44 %
    // of a point trial's ticks, in every space, repeat an earlier
    // condition's, and three in four of those ticks select no mode, so
    // about 30 % are served; a fifth is a safe floor.
    assert!(ticks > 10_000, "{ticks} ticks");
    assert!(5 * shared > ticks, "{shared} of {ticks} ticks shared");
    same_outcomes(&points, 3, true);
    same_outcomes(&ArmStudy::mico(ArmConfig::default()), 4, false);
    // Users whose commands draw on their noise stream (which every branch
    // copies), that idle, or that press the mode button (before the tick
    // whose state the members share), and the authors' preset.
    let configs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    for name in [
        "noisy-user.toml",
        "idle-user.toml",
        "vertex-switching-user.toml",
        "deadband-user.toml",
    ] {
        let config = StudyConfig::from_toml_file(Preset::Paper, &configs.join(name)).unwrap();
        same_outcomes(&PointStudy::new(config), 8, false);
    }
    same_outcomes(
        &PointStudy::new(StudyConfig::preset(Preset::AuthorsCode)),
        8,
        false,
    );
}
