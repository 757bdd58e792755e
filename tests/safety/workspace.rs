//! The workspace sphere segment of section III-C.

use crate::common::checker;

#[test]
fn workspace_volume_is_about_one_cubic_metre() {
    let ws = *checker().workspace();
    let v = ws.volume_monte_carlo(400_000, 1);
    println!("workspace volume {v:.3} m^3");
    assert!((0.85..1.15).contains(&v), "{v}");
    let c = ws.0.centre;
    assert!(ws.contains(&nalgebra::Point3::new(0.7, 0.0, 0.5)));
    assert!(
        !ws.contains(&nalgebra::Point3::new(0.1, 0.0, 0.5)),
        "behind the front cut"
    );
    assert!(
        !ws.contains(&nalgebra::Point3::new(0.7, 0.0, 0.1)),
        "below the bottom cut"
    );
    assert!(
        !ws.contains(&nalgebra::Point3::new(c[0] + 0.96, c[1], c[2])),
        "outside the sphere"
    );
}
