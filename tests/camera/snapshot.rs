//! PNG export of a stereo frame pair.

use super::support::cams;
use nalgebra::Vector2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::robot::{ArmModel, rest_pose};

#[test]
fn snapshot_writes_two_pngs_with_the_lamp_where_the_arm_is() {
    let model = ArmModel::puma562().unwrap();
    let cams = cams();
    let q = rest_pose();
    let lamp = model.lamp_position(&q);
    let dir = crate::common::temp_path("visuomotor-camera-test", "");
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let snap = cams.snapshot(&model, &q, &lamp, &dir, &mut rng).unwrap();
    for k in 0..2 {
        let img = image::open(&snap.files[k]).unwrap().to_luma8();
        assert_eq!(img.dimensions(), (560, 480));
        let exact = snap.projections[k].unwrap();
        let det = snap.detections[k].as_ref().unwrap();
        assert!((det.position - Vector2::from(exact)).amax() <= 1.0);
        // The saturated pixels are at the lamp, and the arm is drawn: many pixels well above
        // the background near the lamp.
        let sat: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|p| p.2.0[0] == 255)
            .map(|p| (p.0, p.1))
            .collect();
        assert_eq!(sat.len(), det.set_size);
        let arm = img.pixels().filter(|p| (50..200).contains(&p.0[0])).count();
        assert!(arm > 2000, "arm silhouette covers only {arm} pixels");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
