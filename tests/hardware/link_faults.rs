//! A faulty link: corrupted, lost, delayed, reordered and late frames.

use super::raw::Raw;
use super::support::{TICK, connect, emulator, random_target};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Duration;
use visuomotor::emulator::{FaultConfig, FaultDirection};
use visuomotor::hardware::LinkError;
use visuomotor::hardware::protocol::{FaultCode, Mode};
use visuomotor::rig::{Rig, move_to};
use visuomotor::robot::Joints;

#[test]
fn corrupted_frames_are_rejected_and_never_acted_on() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig::default());
    let raw = Raw::hello(emu.addr());
    let scale = raw.scale();
    let fb = raw.feedback();
    let q = scale.to_rad(&fb.encoders);
    let target = scale
        .to_counts(&Joints::new(q[0] + 0.02, q[1], q[2]))
        .unwrap();
    // Every command is sent twice: once corrupted (first), once as a harmless hold.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut fb = fb;
    for _ in 0..30 {
        let mut bad = raw.command(&fb, Mode::Setpoint, target);
        let bit = rng.random_range(0..bad.len() * 8);
        bad[bit / 8] ^= 1 << (bit % 8);
        raw.send(&bad);
        raw.send(&raw.command(&fb, Mode::Hold, [0; 3]));
        fb = raw.feedback();
    }
    let s = emu.status();
    assert!(s.counts.rejected_checksum >= 25, "{s:?}");
    assert_ne!(fb.setpoint, target, "a corrupted setpoint was applied");
    assert_eq!(s.fault, FaultCode::None);
    assert!(
        emu.history()
            .iter()
            .all(|r| r.command != Some(Mode::Setpoint))
    );

    // Corruption injected both ways at 5%: the host drops bad feedback, the emulator bad
    // commands, and the moves complete.
    drop(raw);
    let emu = emulator(FaultConfig {
        seed: 3,
        corrupt_rate: 0.05,
        ..FaultConfig::default()
    });
    let mut hw = connect(emu.addr()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for _ in 0..4 {
        let t = random_target(&mut rng, &hw.encoders().unwrap());
        let r = move_to(&mut hw, &t).expect("move over a corrupting link");
        assert!((r.joints - t).amax() < 1e-3);
    }
    let (hs, es) = (hw.stats(), emu.status());
    assert!(hs.checksum_errors > 0, "{hs:?}");
    assert!(es.counts.rejected_checksum > 0, "{es:?}");
    assert_eq!(es.fault, FaultCode::None);
}

#[test]
fn five_percent_packet_loss_still_completes() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig {
        seed: 1,
        drop_rate: 0.05,
        ..FaultConfig::default()
    });
    let mut hw = connect(emu.addr()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for i in 0..8 {
        let t = random_target(&mut rng, &hw.encoders().unwrap());
        let r = move_to(&mut hw, &t).unwrap_or_else(|e| panic!("move {i}: {e}"));
        assert!((r.joints - t).amax() < 1e-3);
    }
    let (hs, es) = (hw.stats(), emu.status());
    eprintln!(
        "5% loss: host {hs:?}, emulator lost {} injected {:?}",
        es.counts.lost_total, es.counts.injected
    );
    assert!(es.counts.injected.dropped > 20);
    assert!(hs.missed > 0 && hs.resent > 0);
    assert!(es.counts.lost_total > 0);
    assert_eq!(es.fault, FaultCode::None);
}

#[test]
fn delayed_and_reordered_packets_still_complete() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig {
        seed: 4,
        delay: 1.5 * TICK,
        delay_rate: 0.03,
        reorder_rate: 0.03,
        ..FaultConfig::default()
    });
    let mut hw = connect(emu.addr()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for i in 0..4 {
        let t = random_target(&mut rng, &hw.encoders().unwrap());
        move_to(&mut hw, &t).unwrap_or_else(|e| panic!("move {i}: {e}"));
    }
    let (hs, es) = (hw.stats(), emu.status());
    assert!(
        es.counts.injected.delayed > 0 && es.counts.injected.reordered > 0,
        "{es:?}"
    );
    assert!(es.counts.late_frames > 0, "{es:?}");
    assert!(hs.stale > 0, "{hs:?}");
}

#[test]
fn late_commands_stop_the_arm_with_a_typed_late_error() {
    let _realtime = super::support::realtime();
    // Every command from the host arrives one and a half ticks late.
    let emu = emulator(FaultConfig {
        direction: FaultDirection::Inbound,
        delay: 1.5 * TICK,
        delay_rate: 1.0,
        ..FaultConfig::default()
    });
    let mut hw = connect(emu.addr()).unwrap();
    let (s, _) = emu.wait_for(Duration::from_secs(2), |s| s.fault != FaultCode::None);
    assert_eq!(s.fault, FaultCode::CommandsLate);
    std::thread::sleep(Duration::from_millis(20));
    let e = move_to(&mut hw, &Joints::new(0.2, 0.6, -2.9)).unwrap_err();
    assert!(
        matches!(e.backend::<LinkError>(), Some(LinkError::Late { .. })),
        "{e}"
    );
}
