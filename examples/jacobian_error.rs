//! Diagnose a trained network against the true geometry: for every unit whose reference
//! vector lies on the camera image of the workspace, how far its Jacobian `A` is from the true
//! inverse image Jacobian (`|A J - I|`, Frobenius, where `J = du/dtheta` of the true arm and
//! cameras at the joint angles that the true cameras see at `w`), and how far its `theta` puts
//! the lamp from where `w` is seen (mm). Also the singular values of `A J - I` and the lamp
//! direction of its largest one: is the error spread over all directions or concentrated in one
//! that the fine moves rarely excite (Widrow-Hoff (9) corrects `A` only along `dv`)?
//!
//! `cargo run --release --example jacobian_error -- out/fig7-neural-gas/learner_state.json`
use visuomotor::camera::{StereoCameras, StereoConfig};
use visuomotor::experiment::oracle::{self, Oracle};
use visuomotor::learn;
use visuomotor::robot::ArmModel;
use visuomotor::stats::{Rule, quantile};
fn main() {
    let path = std::env::args().nth(1).unwrap();
    // from_json reads every schema version (older ones wrote some floats as strings).
    let state = learn::LearnerState::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let net = learn::from_state(state).unwrap();
    let model = ArmModel::puma562().unwrap();
    let cams = StereoCameras::new(StereoConfig::default()).unwrap();
    let (mut ea, mut et, mut n) = (Vec::new(), Vec::new(), 0);
    let mut sv_all: Vec<[f64; 3]> = Vec::new();
    let mut dirs: Vec<[f64; 6]> = Vec::new();
    for i in 0..net.unit_count() {
        let u = net.unit(i).unwrap();
        let Some(q) = Oracle::inverse(&model, &cams, &u.w) else {
            continue;
        };
        let r = (cams.project_stereo(&model.lamp_position(&q)).unwrap() - u.w).norm();
        if r > 0.5 {
            continue;
        } // w off the manifold
        let Some(j) = oracle::jacobian(&model, &cams, &q) else {
            continue;
        };
        // compare A J (should be identity 3x3)
        let aj = u.a * j;
        let e = aj - nalgebra::Matrix3::identity();
        ea.push(e.norm());
        let svd = e.svd(true, true);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
        let sv = order.map(|i| svd.singular_values[i]);
        sv_all.push(sv);
        // The joint-space direction that A gets most wrong, as a lamp displacement direction.
        let vt = svd.v_t.unwrap();
        let dq = vt.row(order[0]).transpose();
        let p0 = model.lamp_position(&q);
        let dp = (model.lamp_position(&(q + dq * 1e-4)) - p0).normalize();
        let look0 = (p0 - cams.camera(0).position()).normalize();
        let look1 = (p0 - cams.camera(1).position()).normalize();
        let radial = (p0 - nalgebra::Point3::new(0.0, 0.0, 0.6718)).normalize();
        dirs.push([
            dp.x.abs(),
            dp.y.abs(),
            dp.z.abs(),
            dp.dot(&look0).abs(),
            dp.dot(&look1).abs(),
            dp.dot(&radial).abs(),
        ]);
        // theta error as lamp distance
        et.push((model.lamp_position(&u.theta) - model.lamp_position(&q)).norm() * 1e3);
        n += 1;
    }
    let mean_sv = sv_all
        .iter()
        .fold([0.0; 3], |a, s| [a[0] + s[0], a[1] + s[1], a[2] + s[2]])
        .map(|v| v / sv_all.len().max(1) as f64);
    println!(
        "singular values of A J - I (mean, sorted): {:.3} {:.3} {:.3}",
        mean_sv[0], mean_sv[1], mean_sv[2]
    );
    let md = dirs
        .iter()
        .fold([0.0; 6], |a, d| std::array::from_fn(|i| a[i] + d[i]))
        .map(|v| v / dirs.len().max(1) as f64);
    println!(
        "worst direction as a lamp displacement, mean |cos| with x {:.2} y {:.2} z {:.2}, camera 0 axis {:.2}, camera 1 axis {:.2}, radial from the shoulder {:.2}",
        md[0], md[1], md[2], md[3], md[4], md[5]
    );
    let q = |v: &[f64], p: f64| quantile(v, p, Rule::Rounded).unwrap_or(f64::NAN);
    println!(
        "{n} units on the manifold; |A J - I|: median {:.3} p90 {:.3}; theta error (mm at lamp): median {:.2} p90 {:.2}",
        q(&ea, 0.5),
        q(&ea, 0.9),
        q(&et, 0.5),
        q(&et, 0.9)
    );
}
