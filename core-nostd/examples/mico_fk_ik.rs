//! Forward and differential inverse kinematics of the Kinova MICO arm: the
//! tip's position and orientation at the driver's home configuration, then a
//! damped-least-squares loop (`Arm::joint_rates`) that moves the tip 10 cm
//! along the base frame's x axis and prints how close it got.
//!
//! `cargo run -p intent-core --example mico_fk_ik`

use intent_core::Command;
use intent_core::arm::{Joints, mico};

fn main() {
    let arm = mico::<f64>();
    // The driver's home configuration (degrees, driver convention).
    let home_deg = [275.0f64, 167.0, 57.0, 241.0, 83.0, 75.0];
    let mut q = Joints::<f64, 6>::from_iterator(home_deg.iter().map(|d| d.to_radians()));
    let (p0, r0) = arm.forward(&q);
    println!(
        "home: tip at ({:.4}, {:.4}, {:.4}) m in the base frame",
        p0[0], p0[1], p0[2]
    );
    println!("      tip frame axes in the base frame (columns):");
    for i in 0..3 {
        println!(
            "      [{:>7.4} {:>7.4} {:>7.4}]",
            r0[(i, 0)],
            r0[(i, 1)],
            r0[(i, 2)]
        );
    }

    // Move the tip to p0 + 0.1 m x, orientation held: a proportional twist
    // on the position error, mapped to joint rates, integrated at 100 Hz.
    let target = p0 + nalgebra::Vector3::new(0.1, 0.0, 0.0);
    let dt = 0.01;
    for step in 0..400 {
        let (p, _) = arm.forward(&q);
        let err = target - p;
        if err.norm() < 5e-4 {
            println!("reached the target within 0.5 mm after {step} steps of 10 ms");
            break;
        }
        let mut u = Command::<f64>::zeros();
        for (uk, ek) in u.iter_mut().zip(err.iter()) {
            *uk = 2.0 * ek;
        }
        let qd = arm.joint_rates(&q, &u);
        q = arm.clamp(&(q + qd * dt));
    }
    let (p, r) = arm.forward(&q);
    println!(
        "end:  tip at ({:.4}, {:.4}, {:.4}) m, {:.2} mm from the target, orientation moved {:.3} deg",
        p[0],
        p[1],
        p[2],
        (target - p).norm() * 1000.0,
        // The angle of the rotation between the start and end orientations.
        (((r0.transpose() * r).trace() - 1.0) / 2.0)
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    );
}
