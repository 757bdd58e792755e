//! The rig's configuration: defaults, TOML round trip, and errors that name the bad key.

use visuomotor::camera::{DetectionMethod, StereoCameras, StereoConfig};

#[test]
fn default_config_validates_and_names_bad_keys() {
    let c = StereoConfig::default();
    c.validate().unwrap();
    // Round trip through TOML, and partial files fill in defaults.
    let text = toml::to_string(&c).unwrap();
    assert_eq!(toml::from_str::<StereoConfig>(&text).unwrap(), c);
    let partial: StereoConfig = toml::from_str("[noise]\nsigma = 5.0\n").unwrap();
    assert_eq!(partial.noise.sigma, 5.0);
    assert_eq!(partial.cameras, c.cameras);
    assert!(toml::from_str::<StereoConfig>("[lamp]\nradius = 0.01\ncolour = 3\n").is_err());

    let mut bad = c.clone();
    bad.cameras[1].focal_px = [740.0, -1.0];
    let e = bad.validate().unwrap_err();
    assert_eq!(
        format!("{} {}", e.key, e.reason)
            .split(" (")
            .next()
            .unwrap(),
        "cameras[1].focal_px must be positive"
    );
    let mut bad = c.clone();
    bad.cameras[0].look_at = bad.cameras[0].position;
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("cameras[0].look_at")
    );
    let mut bad = c.clone();
    bad.cameras[0].up = [1.0, 0.0, 0.0];
    bad.cameras[0].position = [3.0, 0.0, 0.0];
    bad.cameras[0].look_at = [0.0, 0.0, 0.0];
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("cameras[0].up")
    );
    let mut bad = c.clone();
    bad.detector.max_set_size = 1;
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("detector.max_set_size")
    );
    // The centroid detector's keys: named on a bad value, an unknown method refused.
    let centroid: StereoConfig =
        toml::from_str("[detector]\nmethod = \"centroid\"\ncentroid_level = 0.4\n").unwrap();
    assert_eq!(centroid.detector.method, DetectionMethod::Centroid);
    assert_eq!(centroid.detector.centroid_level, 0.4);
    let e = toml::from_str::<StereoConfig>("[detector]\nmethod = \"blob\"\n").unwrap_err();
    assert!(e.to_string().contains("blob"), "{e}");
    for (level, ok) in [(0.0, false), (1.0, false), (f64::NAN, false), (0.5, true)] {
        let mut bad = c.clone();
        bad.detector.centroid_level = level;
        let r = bad.validate();
        assert_eq!(r.is_ok(), ok, "centroid_level {level}: {r:?}");
        if let Err(e) = r {
            assert!(e.to_string().starts_with("detector.centroid_level"), "{e}");
        }
    }
    let mut bad = c.clone();
    bad.detector.centroid_max_set_size = 2;
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("detector.centroid_max_set_size")
    );
    let mut bad = c.clone();
    bad.noise.sigma = f64::NAN;
    assert!(
        StereoCameras::new(bad)
            .unwrap_err()
            .to_string()
            .starts_with("noise.sigma")
    );
}
