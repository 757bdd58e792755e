//! The set-target sampler: seeded, resumable, and its targets are safe and in the workspace.

use crate::common::checker;
use visuomotor::robot::ArmModel;
use visuomotor::safety::{SamplerConfig, TargetSampler};

#[test]
fn sampler_is_seeded_and_keeps_safe_targets_in_the_workspace() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    let cfg = SamplerConfig::default();
    let mut a = TargetSampler::new(cfg, 42);
    let mut b = TargetSampler::new(cfg, 42);
    let mut lamp_min = [f64::INFINITY; 3];
    let mut lamp_max = [f64::NEG_INFINITY; 3];
    for _ in 0..2000 {
        let q = a.sample(&model, &c).unwrap();
        assert_eq!(q, b.sample(&model, &c).unwrap());
        for k in 0..3 {
            assert!(q[k] >= cfg.joint_ranges[k][0] && q[k] < cfg.joint_ranges[k][1]);
        }
        let p = model.lamp_position(&q);
        assert!(c.workspace().contains(&p));
        c.check_pose(&model, &q).unwrap();
        for k in 0..3 {
            lamp_min[k] = lamp_min[k].min(p[k]);
            lamp_max[k] = lamp_max[k].max(p[k]);
        }
    }
    println!(
        "sampler acceptance {:.1}% ({} draws for {} targets); lamp spans {lamp_min:.2?} .. {lamp_max:.2?}",
        100.0 * a.acceptance_rate(),
        a.draws(),
        a.accepted()
    );
    assert!(a.acceptance_rate() > 0.1);
    // The state survives serialisation (bit-identical resume).
    let saved = serde_json::to_string(&a).unwrap();
    let mut resumed: TargetSampler = serde_json::from_str(&saved).unwrap();
    assert_eq!(
        resumed.sample(&model, &c).unwrap(),
        a.sample(&model, &c).unwrap()
    );
    // Another seed, other targets.
    let mut d = TargetSampler::new(cfg, 43);
    assert_ne!(
        d.sample(&model, &c).unwrap(),
        TargetSampler::new(cfg, 42).sample(&model, &c).unwrap()
    );
    // An impossible configuration fails with an error instead of looping.
    let mut none = TargetSampler::new(
        SamplerConfig {
            joint_ranges: [[2.9, 3.0], [0.0, 0.5], [-2.0, -1.5]], // waist beyond its limits
            max_draws: 200,
        },
        1,
    );
    let e = none.sample(&model, &c).unwrap_err();
    assert!(e.to_string().contains("200 draws"), "{e}");
}
