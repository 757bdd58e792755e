//! `visuomotor snapshot`: the arm posed kinematically (no dynamics needed for a still), what both
//! cameras see written as PNG, the lamp's exact and detected image coordinates printed as JSON.

use anyhow::{Context, Result};
use rand::SeedableRng;
use std::path::PathBuf;
use visuomotor::camera::{StereoCameras, StereoConfig};
use visuomotor::robot::ArmModel;

#[derive(clap::Args)]
pub struct SnapshotArgs {
    /// Joint angles J1,J2,J3 in degrees.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    joints: Vec<f64>,
    /// Output directory (created if needed).
    #[arg(long)]
    out: PathBuf,
    /// Camera configuration (TOML, a `camera::StereoConfig`) instead of the defaults.
    #[arg(long)]
    cameras: Option<PathBuf>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

pub fn run(args: SnapshotArgs) -> Result<()> {
    let q = crate::joints::from_degrees(&args.joints)?;
    let config: StereoConfig = match &args.cameras {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read camera config {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("camera config {}", p.display()))?
        }
        None => StereoConfig::default(),
    };
    let cams = StereoCameras::new(config).map_err(anyhow::Error::msg)?;
    let model = ArmModel::puma562()?;
    model.check_limits(&q).map_err(anyhow::Error::msg)?;
    let lamp = model.lamp_position(&q);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(args.seed);
    let snap = cams
        .snapshot(&model, &q, &lamp, &args.out, &mut rng)
        .with_context(|| format!("cannot write snapshot to {}", args.out.display()))?;
    println!("{}", serde_json::to_string_pretty(&snap)?);
    Ok(())
}
