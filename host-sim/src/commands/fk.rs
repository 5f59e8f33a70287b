//! `host-sim fk`: forward kinematics of the Kinova MICO as JSON.

use anyhow::{Result, bail};

/// Flags of `fk`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Six joint angles in degrees (driver convention), comma-separated;
    /// negative values are fine (`--deg -30,40,...`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub deg: Vec<f64>,
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    let deg = &a.deg;
    if deg.len() != 6 {
        bail!(
            "--deg needs exactly 6 joint angles in degrees, got {}",
            deg.len()
        );
    }
    if let Some(bad) = deg.iter().find(|d| !d.is_finite()) {
        bail!("--deg: joint angle {bad} is not a finite number");
    }
    let arm = intent_core::arm::mico::<f64>();
    let q = intent_core::arm::Joints::<f64, 6>::from_iterator(deg.iter().map(|d| d.to_radians()));
    let (p, r) = arm.forward(&q);
    let rows: Vec<[f64; 3]> = (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect();
    say!(
        "{}",
        serde_json::json!({"position": [p[0], p[1], p[2]], "rotation": rows})
    );
    Ok(())
}
