//! The controller a board runs: a point robot or the MICO arm, built from a
//! start frame's header and ticked on states of the matching kind.

use intent_core::{ConfigError, Controller, PointRobot};

/// The controllers a firmware may run: the core's one builder of a start
/// frame's controller.
pub use intent_core::trace::Running;

/// Projection steps per tick when mode selection is sliced
/// ([`intent_core::ControllerConfig::selection_budget`]) on these boards: 10
/// steps, plus the tick's own work, keep every tick of the stress scenario
/// ([`budget_scenario`]) under 100 000 instructions (98 011 measured), and so
/// under 1 ms at 168 MHz at one cycle an instruction. `host-sim hil` runs
/// its trials with this budget.
pub const SELECTION_BUDGET: u32 = 10;

/// A controller, the robot state and the user's command of the budget run.
pub type BudgetRun = (
    Controller<f32, PointRobot>,
    intent_core::Pose<f32>,
    intent_core::Command<f32>,
);

/// The budget scenario of the firmware's timing run: 8 goals in SE(3), six
/// one-dimension modes, the DNF, and mode selection on every tick, so that
/// every tick pays for a full selection with `scheme` (or, with a non-zero
/// `selection_budget`, for at most that many projection steps of one). Returns the
/// controller, the robot state and the user's command.
pub fn budget_scenario(
    scheme: intent_core::SelectionScheme,
    selection_budget: u32,
) -> Result<BudgetRun, ConfigError> {
    use intent_core::rotation::exp_so3;
    use intent_core::{ControllerConfig, GoalSet, Inference, ModeSet, Pose, Space};
    use nalgebra::Vector3;
    let mut goals = [Pose::origin(Space::Se3); 8];
    for (i, g) in goals.iter_mut().enumerate() {
        let a = i as f32 * core::f32::consts::FRAC_PI_4;
        *g = Pose::Se3 {
            position: Vector3::new(0.4 * libm::cosf(a), 0.4 * libm::sinf(a), 0.05 * i as f32),
            rotation: exp_so3(&Vector3::new(0.3 * libm::sinf(a), 0.2, 0.4 * libm::cosf(a))),
        };
    }
    let goals = GoalSet::new(&goals).map_err(ConfigError::Pose)?;
    let modes = ModeSet::singles(6).map_err(ConfigError::Mode)?;
    let mut cfg = ControllerConfig::paper(Inference::paper_dnf(), scheme);
    cfg.select_every = 1;
    cfg.selection_budget = selection_budget;
    let start = Pose::Se3 {
        position: Vector3::new(0.05, -0.02, 0.1),
        rotation: exp_so3(&Vector3::new(0.1, -0.2, 0.05)),
    };
    let c = Controller::new(
        PointRobot { space: Space::Se3 },
        cfg,
        goals,
        modes,
        0,
        &start,
    )?;
    let mut u = intent_core::Command::zeros();
    u[0] = 0.2;
    Ok((c, start, u))
}
