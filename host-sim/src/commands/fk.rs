//! `host-sim fk`: forward kinematics of the Kinova MICO, as text or JSON.

use anyhow::{Result, bail};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

/// How `fk` prints.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Labelled lines with units.
    Text,
    /// One JSON object.
    Json,
}

/// Flags of `fk`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Six joint angles in degrees (driver convention), comma-separated;
    /// negative values are fine (`--deg -30,40,...`).
    #[arg(
        long,
        required = true,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "DEG,DEG,DEG,DEG,DEG,DEG"
    )]
    pub deg: Vec<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
}

/// The tip's pose at joint angles `deg` (degrees): position in the base
/// frame (m), the rotation taking tip-frame vectors to the base frame, and
/// the same rotation as a unit quaternion `(w, x, y, z)`.
pub fn forward(deg: &[f64]) -> Result<([f64; 3], Matrix3<f64>, [f64; 4])> {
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
    let uq = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    // One sign of the double cover: w >= 0.
    let s = if uq.w < 0.0 { -1.0 } else { 1.0 };
    Ok((
        [p[0], p[1], p[2]],
        r,
        [s * uq.w, s * uq.i, s * uq.j, s * uq.k],
    ))
}

/// The JSON document of `fk --format json`.
pub fn json(deg: &[f64]) -> Result<serde_json::Value> {
    let (p, r, q) = forward(deg)?;
    let rows: Vec<[f64; 3]> = (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect();
    Ok(serde_json::json!({
        "robot": "Kinova MICO",
        "joints_deg": deg,
        "frame": "base",
        "child_frame": "tip",
        "position_m": p,
        "rotation_matrix": rows,
        "rotation_matrix_note": "rows of R; R maps tip-frame vectors to the base frame (its columns are the tip's axes in the base frame)",
        "quaternion_wxyz": q,
    }))
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    match a.format {
        Format::Json => say!("{}", json(&a.deg)?),
        Format::Text => {
            let (p, r, q) = forward(&a.deg)?;
            let joints: Vec<String> = a.deg.iter().map(|d| d.to_string()).collect();
            say!(
                "Kinova MICO at joints (deg, driver convention): {}",
                joints.join(", ")
            );
            say!("tip position in the base frame (m):");
            say!("  x = {:.6}  y = {:.6}  z = {:.6}", p[0], p[1], p[2]);
            say!("tip orientation, tip frame to base frame:");
            say!(
                "  quaternion (w, x, y, z) = ({:.6}, {:.6}, {:.6}, {:.6})",
                q[0],
                q[1],
                q[2],
                q[3]
            );
            say!("  rotation matrix (columns: the tip's x, y, z axes in the base frame):");
            for i in 0..3 {
                say!(
                    "    [{:>10.6} {:>10.6} {:>10.6}]",
                    r[(i, 0)],
                    r[(i, 1)],
                    r[(i, 2)]
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_has_a_unit_quaternion_that_is_the_rotation_matrix() {
        let deg = [275.0, 167.0, 57.0, 241.0, 83.0, 75.0];
        let doc = json(&deg).unwrap();
        assert_eq!(doc["frame"], "base");
        assert_eq!(doc["child_frame"], "tip");
        let q: Vec<f64> = doc["quaternion_wxyz"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-12, "|q| = {norm}");
        assert!(q[0] >= 0.0, "w >= 0 picks one of q, -q");
        // R(q) for a unit quaternion (w, x, y, z), Hamilton convention.
        let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
        let from_q = [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ];
        let rows = doc["rotation_matrix"].as_array().unwrap();
        for (i, row) in from_q.iter().enumerate() {
            for (j, &expected) in row.iter().enumerate() {
                let r = rows[i][j].as_f64().unwrap();
                assert!(
                    (r - expected).abs() < 1e-9,
                    "R[{i}][{j}] = {r}, from q {}",
                    expected
                );
            }
        }
        // The position is FK's, in metres (the MICO reaches under 1 m).
        let p = doc["position_m"].as_array().unwrap();
        let reach = p
            .iter()
            .map(|x| x.as_f64().unwrap().powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(reach > 0.1 && reach < 1.0, "{reach} m");
    }

    #[test]
    fn wrong_joint_counts_are_named() {
        let e = forward(&[1.0, 2.0]).unwrap_err().to_string();
        assert!(e.contains("--deg needs exactly 6"), "{e}");
    }
}
