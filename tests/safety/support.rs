//! Helpers of the safety tests: random commands. (Joint angles in degrees and the default
//! checker are in `tests/common/`.)

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use visuomotor::robot::{ArmModel, Joints};
use visuomotor::safety::SamplerConfig;

/// Random joint commands, many deliberately bad: uniform over the full joint ranges (other IK
/// branches, behind the base, into the floor), the elbow-up family, low poses over the table,
/// small steps near the current pose, and invalid commands.
pub fn random_command(model: &ArmModel, current: &Joints, rng: &mut ChaCha8Rng) -> Joints {
    let lim = model.joint_limits();
    let fam = SamplerConfig::default().joint_ranges;
    let u = |rng: &mut ChaCha8Rng, r: [f64; 2]| rng.random_range(r[0]..r[1]);
    match rng.random_range(0..100) {
        0..35 => Joints::from_fn(|k, _| u(rng, [lim[k].0, lim[k].1])),
        35..70 => Joints::from_fn(|k, _| u(rng, fam[k])),
        70..82 => Joints::new(
            u(rng, fam[0]),
            u(rng, [-45f64.to_radians(), 20f64.to_radians()]),
            u(rng, fam[2]),
        ),
        82..96 => current + Joints::from_fn(|_, _| u(rng, [-0.3, 0.3])),
        96..98 => Joints::new(u(rng, [-4.0, 4.0]), 0.0, -1.5),
        _ => Joints::new(0.1, f64::NAN, -1.5),
    }
}
