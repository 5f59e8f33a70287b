//! The controller under arbitrary construction input and tick sequences,
//! every space and the MICO arm, in f64 and f32: nothing panics; a rejected
//! tick or mode change leaves the controller as it was; an accepted tick's
//! outputs are valid.
#![no_main]

use fuzz_input::{Input, check_output};
use intent_core::arm::{Joints, mico};
use intent_core::{Controller, GoalSet, Kinematics, PointRobot, Pose, Real, Space};
use libfuzzer_sys::fuzz_target;

/// Runs up to 64 ticks and mode changes, comparing the controller before
/// and after each rejected one.
fn drive<R: Real, K: Kinematics<R> + Clone>(
    c: &mut Controller<R, K>,
    input: &mut Input,
    state: impl Fn(&mut Input) -> K::State,
) {
    let (n_goals, n_modes) = (c.goals().len(), c.modes().len());
    let mut steps = 0;
    while !input.done() && steps < 64 {
        steps += 1;
        let before = (c.mode(), c.ticks(), *c.distribution(), c.selecting());
        if input.u8() % 8 == 0 {
            if c.set_mode(input.u8() as usize).is_err() {
                assert_eq!(
                    before,
                    (c.mode(), c.ticks(), *c.distribution(), c.selecting())
                );
            }
            continue;
        }
        let u = input.command::<R>();
        let x = state(input);
        match c.tick(&u, &x) {
            Ok(out) => check_output(&out, n_goals, n_modes),
            Err(_) => assert_eq!(
                before,
                (c.mode(), c.ticks(), *c.distribution(), c.selecting())
            ),
        }
    }
}

fn run<R: Real>(input: &mut Input, kind: u8) {
    let config = input.config::<R>();
    let n = 1 + input.u8() as usize % 8;
    if kind % 5 == 4 {
        // The MICO arm: goals in SE(3), joint states.
        let goals: Vec<Pose<R>> = (0..n).map(|_| input.pose(Space::Se3)).collect();
        let Ok(goals) = GoalSet::new(&goals) else {
            return;
        };
        let modes = input.modes(6);
        let initial = input.u8() as usize % modes.len();
        let q = Joints::<R, 6>::from_fn(|_, _| input.real());
        let Ok(mut c) = Controller::new(mico::<R>(), config, goals, modes, initial, &q) else {
            return;
        };
        drive(&mut c, input, |i| Joints::<R, 6>::from_fn(|_, _| i.real()));
        return;
    }
    let space = Space::ALL[kind as usize % 4];
    let goals: Vec<Pose<R>> = (0..n).map(|_| input.pose(space)).collect();
    let Ok(goals) = GoalSet::new(&goals) else {
        return;
    };
    let modes = input.modes(space.n_dims());
    let start = input.pose(space);
    let initial = input.u8() as usize % modes.len();
    let robot = PointRobot { space };
    let built = match input.distribution::<R>(n) {
        Some(p) => Controller::with_distribution(robot, config, goals, modes, initial, &start, p),
        None => Controller::new(robot, config, goals, modes, initial, &start),
    };
    let Ok(mut c) = built else { return };
    drive(&mut c, input, |i| i.pose(space));
}

fuzz_target!(|data: &[u8]| {
    let mut input = Input::new(data);
    let kind = input.u8();
    if kind & 0x80 == 0 {
        run::<f64>(&mut input, kind);
    } else {
        run::<f32>(&mut input, kind);
    }
});
