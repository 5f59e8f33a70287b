//! Every public constructor and validator on arbitrary input, and mode
//! selection run in slices against the one-shot selection: nothing panics,
//! and a sliced selection chooses exactly what the one-shot one does.
#![no_main]

use fuzz_input::Input;
use intent_core::selection::{SelectionContext, SelectionJob};
use intent_core::{
    ControlMode, GoalDistribution, GoalSet, MAX_DIMS, MAX_GOALS, ModeSet, PointRobot, Pose, Space,
    select_mode_seeded,
};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut input = Input::new(data);
    let n = input.u8() as usize % 12;
    let w: Vec<f64> = (0..n).map(|_| input.f64()).collect();
    let _ = GoalDistribution::from_weights(&w);
    let _ = GoalDistribution::from_probabilities(&w);
    let _ = GoalDistribution::from_weights_floored(&w, input.f64());
    let _ = GoalDistribution::<f64>::uniform(n);
    let dims: Vec<usize> = (0..input.u8() % 8)
        .map(|_| input.u8() as usize % 10)
        .collect();
    let _ = ControlMode::from_dims(&dims);
    let _ = ControlMode::from_bits(input.u8());
    let _ = ControlMode::single(input.u8() as usize);
    let space = input.space();
    let poses: Vec<Pose<f64>> = (0..n).map(|_| input.pose(space)).collect();
    let goals = GoalSet::new(&poses);
    let start: Pose<f64> = input.pose(space);
    let _ = start.validate();
    let config = input.config::<f64>();
    let _ = config.validate();
    let modes = input.modes(space.n_dims());
    let _ = ModeSet::singles(input.u8() as usize % 9);

    // Sliced against one-shot, on inputs the controller would accept.
    let Ok(goals) = goals else { return };
    if config.validate().is_err() || start.validate().is_err() {
        return;
    }
    let Some(p) = input.distribution::<f64>(goals.len()) else {
        return;
    };
    let robot = PointRobot { space };
    let scale = [[1.0; MAX_DIMS]; MAX_GOALS];
    let seed = input.u64();
    let current = input.u8() as usize % modes.len();
    let ctx = SelectionContext {
        kinematics: &robot,
        goals: &goals,
        inference: &config.inference,
        dt: config.dt,
        params: &config.selection,
        modes: &modes,
        greedy_scale: &scale,
        weights: None,
    };
    let one = select_mode_seeded(&ctx, config.scheme, &p, &start, current, seed);
    let budget = 1 + u32::from(input.u8() % 16);
    let mut job = SelectionJob::new(config.scheme, p, start, current, seed);
    let sliced = loop {
        if let Some(c) = job.run(&ctx, budget) {
            break c;
        }
    };
    assert_eq!(one.mode, sliced.mode);
    assert_eq!(
        one.scores.map(f64::to_bits),
        sliced.scores.map(f64::to_bits),
        "{:?} {:?}",
        one.scores,
        sliced.scores
    );
    let _ = Space::ALL;
});
