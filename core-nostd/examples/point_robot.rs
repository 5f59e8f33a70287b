//! A tick loop for a point robot in R2: three goals, a simulated user who
//! wants goal 2 and pushes toward it along whatever axes the controller's
//! current mode reaches, and the controller choosing modes by KL divergence.
//!
//! `cargo run -p intent-core --example point_robot`

use intent_core::*;
use nalgebra::Vector2;

fn main() -> Result<(), ConfigError> {
    let goals = GoalSet::<f64>::new(&[
        Pose::R2(Vector2::new(0.5, 0.4)),
        Pose::R2(Vector2::new(0.5, -0.4)),
        Pose::R2(Vector2::new(-0.4, 0.3)),
    ])
    .map_err(ConfigError::Pose)?;
    let config = ControllerConfig::paper(Inference::paper_bayes(), SelectionScheme::Kl);
    let mut robot = Pose::<f64>::R2(Vector2::new(0.0, 0.0));
    let modes = ModeSet::singles(2).map_err(ConfigError::Mode)?;
    let mut c = Controller::new(
        PointRobot { space: Space::R2 },
        config,
        goals,
        modes,
        0,
        &robot,
    )?;
    let wanted = 2;
    let dt = 0.1;
    println!("tick  x (m)   y (m)   mode  g*  p(g*)  alpha");
    for tick in 0..80 {
        // The user: full speed toward the wanted goal on each axis the
        // current mode reaches, nothing on the others.
        let Some(mode) = c.modes().get(c.mode()) else {
            break;
        };
        let Ok(delta) = robot.delta_to(&c.goals().poses()[wanted]) else {
            break;
        };
        let mut u = Command::zeros();
        for k in mode.dims() {
            if delta[k].abs() > 0.01 {
                u[k] = 0.2f64.copysign(delta[k]);
            }
        }
        let Ok(out) = c.tick(&u, &robot) else {
            break;
        };
        robot = robot.step(&out.command, dt);
        let p = robot.position3();
        let (g, pg) = out.distribution.argmax();
        if tick % 5 == 0 || delta.norm() < 0.02 {
            println!(
                "{tick:>4}  {:>6.3}  {:>6.3}  {:>4}  {g:>2}  {pg:>5.3}  {:>5.3}",
                p[0], p[1], out.mode, out.alpha
            );
        }
        if delta.norm() < 0.02 {
            println!("reached goal {wanted} after {} s", f64::from(tick + 1) * dt);
            break;
        }
    }
    Ok(())
}
