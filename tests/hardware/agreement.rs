//! The hardware rig against the emulator process agrees with the direct rapier rig: the same
//! joints, lamp and cycles over 30 seeded moves.

use super::support::{EmulatorProcess, connect, random_target};
use crate::common::rapier_arm;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::io::BufRead;
use std::time::{Duration, Instant};
use visuomotor::rig::{Rig, move_to};
use visuomotor::robot::ArmModel;

#[test]
fn hardware_rig_agrees_with_direct_rapier_rig_over_30_seeded_moves() {
    let _realtime = super::support::realtime();
    // The emulator as a separate process, on a port it picks and prints (killed if the test
    // fails before it ends on its own).
    let mut emu = EmulatorProcess::spawn(120);
    let addr = emu.addr;

    let model = ArmModel::puma562().unwrap();
    let mut direct = rapier_arm(model.clone());
    let mut hw = connect(addr).expect("connect to the emulator process");
    assert_eq!(hw.name(), "hardware");
    assert!(hw.controller().lamp_position);

    // Tolerances: each rig settles within 1e-4 rad of the target; the encoders quantise to at
    // most 5.9e-5 rad; the emulated arm keeps servoing between moves. So 3e-4 rad per joint, and
    // for the lamp (up to 1.2 m from the axes) 0.5 mm.
    const TOL_Q: f64 = 3e-4;
    const TOL_LAMP: f64 = 5e-4;
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let (mut worst_q, mut worst_lamp) = (0.0f64, 0.0f64);
    let start = Instant::now();
    for i in 0..30 {
        let target = random_target(&mut rng, &direct.encoders().unwrap());
        let rd = move_to(&mut direct, &target).expect("direct move");
        let rh = move_to(&mut hw, &target).unwrap_or_else(|e| panic!("move {i}: {e}"));
        let qd = direct.encoders().unwrap();
        let qh = hw.encoders().unwrap();
        let ld = direct.lamp_truth().unwrap();
        let lh = hw.lamp_truth().unwrap();
        let dq = (qd - qh).amax();
        let dl = (ld - lh).norm();
        worst_q = worst_q.max(dq);
        worst_lamp = worst_lamp.max(dl);
        assert!(dq < TOL_Q, "move {i}: joints differ by {dq:.2e} rad");
        assert!(
            dl < TOL_LAMP,
            "move {i}: lamps differ by {:.3} mm",
            dl * 1e3
        );
        // The same setpoints: the move took about as many cycles.
        assert!(
            (rd.cycles as i64 - rh.cycles as i64).abs() <= 15,
            "move {i}: {} vs {} cycles",
            rd.cycles,
            rh.cycles
        );
        // The known geometry at the encoders agrees with the reported lamp (section III-D).
        assert!((model.lamp_position(&qh) - lh).norm() < 5e-4);
    }
    let stats = hw.stats();
    let timing = hw.timing();
    eprintln!(
        "30 moves in {:.1} s wall: worst joint difference {worst_q:.2e} rad, worst lamp difference {:.3} mm; host {stats:?}",
        start.elapsed().as_secs_f64(),
        worst_lamp * 1e3
    );
    eprintln!("host timing at 8 ms ticks: {timing:?}");
    assert!((hw.elapsed() - direct.elapsed()).abs() / direct.elapsed() < 0.05);
    hw.close(); // says bye: the emulator ends its single session
    let mut report = String::new();
    let end = Instant::now() + Duration::from_secs(10);
    let status = loop {
        if let Some(s) = emu.child.try_wait().unwrap() {
            break Some(s);
        }
        if Instant::now() > end {
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    emu.stdout.read_line(&mut report).unwrap();
    assert!(status.is_some_and(|s| s.success()), "emulator did not end");
    let v: serde_json::Value = serde_json::from_str(&report).unwrap();
    assert_eq!(v["status"]["fault"], "None");
    eprintln!("emulator process timing: {}", v["timing"]);
}
