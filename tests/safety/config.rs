//! The configuration: defaults, TOML round trip, validation naming the bad key.

use visuomotor::safety::{
    BoxZone, SafetyChecker, SafetyConfig, SamplerConfig, TableConfig, WorkspaceConfig,
};

#[test]
fn defaults_validate_round_trip_through_toml_and_bad_keys_are_named() {
    let d = SafetyConfig::default();
    d.validate().unwrap();
    SamplerConfig::default().validate().unwrap();
    let text = toml::to_string(&d).unwrap();
    assert_eq!(toml::from_str::<SafetyConfig>(&text).unwrap(), d);
    // Partial files take the defaults for the rest.
    let c: SafetyConfig = toml::from_str("clearance = 0.01\n[table]\ntop_z = 0.2\n").unwrap();
    assert_eq!(c.clearance, 0.01);
    assert_eq!(c.table.top_z, 0.2);
    assert_eq!(c.table.margin, d.table.margin);
    assert_eq!(c.floor_z, d.floor_z);
    // Unknown keys are errors.
    assert!(toml::from_str::<SafetyConfig>("tabel = 1").is_err());
    assert!(toml::from_str::<SafetyConfig>("[table]\nhieght = 1").is_err());
    // Validation names the key.
    for (c, key) in [
        (
            SafetyConfig {
                resolution: 0.01,
                ..d.clone()
            },
            "safety.resolution",
        ),
        (
            SafetyConfig {
                clearance: -1.0,
                ..d.clone()
            },
            "safety.clearance",
        ),
        (
            SafetyConfig {
                table: TableConfig {
                    x: [1.0, 0.5],
                    ..d.table
                },
                ..d.clone()
            },
            "safety.table.x",
        ),
        (
            SafetyConfig {
                exempt_links: vec!["link9".into()],
                ..d.clone()
            },
            "safety.exempt_links",
        ),
        (
            SafetyConfig {
                floor_z: f64::NAN,
                ..d.clone()
            },
            "safety.floor_z",
        ),
        (
            SafetyConfig {
                extra_zones: vec![BoxZone {
                    name: "table".into(),
                    min: [0.0; 3],
                    max: [1.0; 3],
                }],
                ..d.clone()
            },
            "safety.extra_zones[0]",
        ),
        (
            SafetyConfig {
                workspace: WorkspaceConfig {
                    radius: 0.0,
                    ..d.workspace
                },
                ..d.clone()
            },
            "safety.workspace.radius",
        ),
    ] {
        let e = c.validate().unwrap_err().under("safety").to_string();
        assert!(e.contains(key), "{e} should name {key}");
        assert!(SafetyChecker::try_new(c).is_err());
    }
    let bad = SamplerConfig {
        joint_ranges: [[1.0, 0.0]; 3],
        ..Default::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .under("sampler")
            .to_string()
            .contains("sampler.joint_ranges[0]")
    );
}
