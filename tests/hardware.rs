//! The hardware backend against the controller emulator, over real UDP sockets on 127.0.0.1:
//! agreement with the direct rapier rig, every protocol fault, the decoder under random input,
//! and the 20 ms cycle's jitter.
//!
//! The emulator runs faster than real time at 8 ms ticks (the arm still advances 20 ms of
//! simulated time per tick), so that the 5-tick watchdog leaves the host 40 ms to answer on a
//! shared, loaded machine (real time leaves it 100 ms).

use nalgebra::Point3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::BufRead;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};
use visuomotor::emulator::{Emulator, EmulatorConfig, EmulatorHandle, FaultConfig, FaultDirection};
use visuomotor::hardware::protocol::{
    self, Command, Config, FaultCode, Feedback, Frame, Hello, Mode, Status,
};
use visuomotor::hardware::{HardwareConfig, HardwareRig, LampSource, LinkError, crc32};
use visuomotor::rig::{Rig, RigError, move_to};
use visuomotor::robot::rest_pose;
use visuomotor::robot::{ArmModel, Joints, MotionLimits};
use visuomotor::safety::{SafetyChecker, SafetyConfig};
use visuomotor::sim::{RapierArm, ServoConfig};

/// Tick period of the in-process emulators (s).
const TICK: f64 = 0.008;

fn emu_config(faults: FaultConfig) -> EmulatorConfig {
    EmulatorConfig {
        listen: "127.0.0.1:0".into(),
        tick_period: TICK,
        max_seconds: 120.0,
        faults,
        ..EmulatorConfig::default()
    }
}

fn emulator(faults: FaultConfig) -> EmulatorHandle {
    Emulator::spawn(emu_config(faults)).expect("emulator")
}

fn connect(addr: SocketAddr) -> Result<HardwareRig, RigError> {
    HardwareRig::connect(
        ArmModel::puma562().unwrap(),
        SafetyChecker::new(SafetyConfig::default()),
        MotionLimits::default(),
        &HardwareConfig {
            controller: addr.to_string(),
            ..HardwareConfig::default()
        },
    )
}

/// Set-target poses of one posture family (elbow up, in front of the robot).
/// A random target whose motion from `from` the default safety zones accept (the rigs would
/// refuse the others before any motion).
fn random_target(rng: &mut ChaCha8Rng, from: &Joints) -> Joints {
    let model = ArmModel::puma562().unwrap();
    let checker = SafetyChecker::new(SafetyConfig::default());
    loop {
        let t = Joints::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(0.1..1.1),
            rng.random_range(-3.5..-2.3),
        );
        if checker
            .check(&model, from, &t, &MotionLimits::default())
            .is_ok()
        {
            return t;
        }
    }
}

/// A protocol client without the host backend, to misbehave on purpose.
struct Raw {
    sock: UdpSocket,
    ctrl: SocketAddr,
    cfg: Config,
}

impl Raw {
    fn hello(ctrl: SocketAddr) -> Raw {
        let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
        sock.set_read_timeout(Some(Duration::from_millis(50)))
            .unwrap();
        let nonce = 77;
        for _ in 0..20 {
            sock.send_to(&Frame::Hello(Hello { nonce }).encode(), ctrl)
                .unwrap();
            let end = Instant::now() + Duration::from_millis(200);
            let mut buf = [0u8; 256];
            while Instant::now() < end {
                if let Ok((n, _)) = sock.recv_from(&mut buf)
                    && let Ok(Frame::Config(cfg)) = Frame::decode(&buf[..n])
                {
                    return Raw { sock, ctrl, cfg };
                }
            }
        }
        panic!("no config from the emulator");
    }

    fn scale(&self) -> protocol::EncoderScale {
        protocol::EncoderScale {
            counts_per_rad: self.cfg.counts_per_rad,
        }
    }

    /// The newest feedback frame: those queued up are skipped (bounded wait).
    fn feedback(&self) -> Feedback {
        let mut buf = [0u8; 256];
        let end = Instant::now() + Duration::from_secs(2);
        let mut latest = None;
        while Instant::now() < end {
            self.sock.set_nonblocking(latest.is_some()).unwrap();
            match self.sock.recv_from(&mut buf) {
                Ok((n, _)) => {
                    if let Ok(Frame::Feedback(f)) = Frame::decode(&buf[..n]) {
                        latest = Some(f);
                    }
                }
                Err(_) if latest.is_some() => break,
                Err(_) => {}
            }
        }
        self.sock.set_nonblocking(false).unwrap();
        latest.expect("no feedback from the emulator")
    }

    fn command(&self, fb: &Feedback, mode: Mode, setpoint: [i32; 3]) -> Vec<u8> {
        Frame::Command(Command {
            session: self.cfg.session,
            tick: fb.tick,
            mode,
            lamp: true,
            setpoint,
        })
        .encode()
    }

    fn send(&self, bytes: &[u8]) {
        self.sock.send_to(bytes, self.ctrl).unwrap();
    }

    /// Answer `n` feedback frames with `f(feedback)`; returns the last feedback.
    fn answer(&self, n: usize, mut f: impl FnMut(&Feedback) -> (Mode, [i32; 3])) -> Feedback {
        let mut fb = self.feedback();
        for _ in 0..n {
            let (mode, sp) = f(&fb);
            self.send(&self.command(&fb, mode, sp));
            fb = self.feedback();
        }
        fb
    }
}

fn setpoint_of(m: Mode, sp: [i32; 3]) -> (Mode, [i32; 3]) {
    (m, if m == Mode::Setpoint { sp } else { [0; 3] })
}

#[test]
fn crc32_standard_check_value() {
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
}

#[test]
fn frame_decoder_never_panics_and_random_bytes_never_decode_to_a_command() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let valid = Frame::Command(Command {
        session: 99,
        tick: 1234,
        mode: Mode::Setpoint,
        lamp: true,
        setpoint: [5000, 9000, -25000],
    })
    .encode();
    let mut decoded_ok = 0;
    for i in 0..200_000 {
        let bytes: Vec<u8> = match i % 4 {
            // Pure noise of any length.
            0 => {
                let n = rng.random_range(0..=120usize);
                (0..n).map(|_| rng.random()).collect()
            }
            // A valid command header, random rest: only the CRC stands in the way.
            1 => {
                let mut b = valid.clone();
                for x in b.iter_mut().skip(protocol::HEADER_LEN) {
                    *x = rng.random();
                }
                b
            }
            // A valid command with one to four bits flipped.
            2 => {
                let mut b = valid.clone();
                let mut flipped = Vec::new();
                let k = rng.random_range(1..=4usize);
                while flipped.len() < k {
                    let bit = rng.random_range(0..b.len() * 8);
                    if !flipped.contains(&bit) {
                        flipped.push(bit);
                        b[bit / 8] ^= 1 << (bit % 8);
                    }
                }
                b
            }
            // Truncated or extended valid frames.
            _ => {
                let mut b = valid.clone();
                if rng.random_bool(0.5) {
                    b.truncate(rng.random_range(0..b.len()));
                } else {
                    let extra = rng.random_range(1..8usize);
                    b.extend((0..extra).map(|_| rng.random::<u8>()));
                }
                b
            }
        };
        match Frame::decode(&bytes) {
            Ok(Frame::Command(c)) => panic!("case {i}: {bytes:02x?} decoded to {c:?}"),
            Ok(_) => decoded_ok += 1,
            Err(_) => {}
        }
    }
    assert_eq!(decoded_ok, 0, "random bytes decoded to frames");
    assert!(Frame::decode(&valid).is_ok());
}

#[test]
fn hardware_rig_agrees_with_direct_rapier_rig_over_30_seeded_moves() {
    // The emulator as a separate process, on a port it picks and prints.
    /// Kills the emulator process if the test fails before it ends on its own.
    struct Reap(std::process::Child);
    impl Drop for Reap {
        fn drop(&mut self) {
            if self.0.try_wait().ok().flatten().is_none() {
                let _ = self.0.kill();
                let _ = self.0.wait();
            }
        }
    }
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_visuomotor"))
        .args([
            "emulate-controller",
            "--listen",
            "127.0.0.1:0",
            "--tick-ms",
            "8",
            "--once",
            "--max-seconds",
            "120",
        ])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("start the emulator");
    let mut child = Reap(child);
    let mut out = std::io::BufReader::new(child.0.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    let addr: SocketAddr = line
        .trim()
        .strip_prefix("listening ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .parse()
        .unwrap();

    let model = ArmModel::puma562().unwrap();
    let mut direct = RapierArm::new(
        model.clone(),
        SafetyChecker::new(SafetyConfig::default()),
        MotionLimits::default(),
        ServoConfig::default(),
        rest_pose(),
    )
    .unwrap();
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
        if let Some(s) = child.0.try_wait().unwrap() {
            break Some(s);
        }
        if Instant::now() > end {
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    out.read_line(&mut report).unwrap();
    assert!(status.is_some_and(|s| s.success()), "emulator did not end");
    let v: serde_json::Value = serde_json::from_str(&report).unwrap();
    assert_eq!(v["status"]["fault"], "None");
    eprintln!("emulator process timing: {}", v["timing"]);
}

#[test]
fn host_silence_holds_within_one_tick_and_latches_a_fault_after_five() {
    let emu = emulator(FaultConfig::default());
    let raw = Raw::hello(emu.addr());
    let scale = raw.scale();
    // Move joint 1 by 0.01 rad per tick for 20 ticks, then fall silent.
    let mut q = scale.to_rad(&raw.feedback().encoders);
    let mut last_sp = [0; 3];
    let fb = raw.answer(20, |_| {
        q[0] += 0.01;
        last_sp = scale.to_counts(&q).unwrap();
        (Mode::Setpoint, last_sp)
    });
    let silent_from = fb.tick; // this feedback is not answered
    let (s, latched) = emu.wait_for(Duration::from_secs(2), |s| s.fault != FaultCode::None);
    assert!(latched, "no fault after silence: {s:?}");
    assert_eq!(s.fault, FaultCode::CommandsLost);
    let hist = emu.history();
    let at = |t: u32| hist.iter().find(|r| r.tick == t).copied().unwrap();
    let held = scale.to_rad(&last_sp);
    // The tick that produced `fb` applied the last setpoint; the next five had no command.
    assert_eq!(at(silent_from).command, Some(Mode::Setpoint));
    for k in 1..=4 {
        let r = at(silent_from + k);
        assert_eq!(r.command, None);
        assert!(r.status.has(Status::HOLDING), "tick +{k} not holding");
        assert_eq!(r.fault, FaultCode::None, "tick +{k} faulted early");
        assert!(
            (r.setpoint - held).amax() < 1e-12,
            "tick +{k} moved the setpoint"
        );
    }
    let stop = at(silent_from + 5);
    assert_eq!(
        stop.fault,
        FaultCode::CommandsLost,
        "fault at the fifth lost tick"
    );
    assert!(stop.status.has(Status::FAULT));
    // The arm comes to rest and stays there.
    std::thread::sleep(Duration::from_millis(100));
    let a = emu.status();
    std::thread::sleep(Duration::from_millis(60));
    let b = emu.status();
    let moved = (0..3)
        .map(|k| (a.joints[k] - b.joints[k]).abs())
        .fold(0.0, f64::max);
    assert!(moved < 1e-4, "arm still moving by {moved:.2e} rad");

    // Latched: setpoints are ignored until a reset.
    let before = emu.status().setpoint;
    let far = scale
        .to_counts(&Joints::new(b.joints[0] + 0.02, b.joints[1], b.joints[2]))
        .unwrap();
    let fb = raw.answer(10, |_| (Mode::Setpoint, far));
    assert_eq!(fb.fault, FaultCode::CommandsLost);
    assert_eq!(emu.status().setpoint, before);
    // Reset, then the same setpoint is accepted.
    let fb = raw.answer(3, |_| setpoint_of(Mode::Reset, far));
    assert_eq!(fb.fault, FaultCode::None);
    let fb = raw.answer(5, |_| (Mode::Setpoint, far));
    assert_eq!(fb.setpoint, far);
    assert_eq!(fb.fault, FaultCode::None);
}

#[test]
fn corrupted_frames_are_rejected_and_never_acted_on() {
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
    assert!(s.rejected_checksum >= 25, "{s:?}");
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
    assert!(es.rejected_checksum > 0, "{es:?}");
    assert_eq!(es.fault, FaultCode::None);
}

#[test]
fn estop_gives_a_typed_error_and_no_further_motion() {
    let emu = emulator(FaultConfig::default());
    let mut hw = connect(emu.addr()).unwrap();
    let start = hw.encoders().unwrap();
    let target = Joints::new(1.2, start[1], start[2]);
    let err = std::thread::scope(|s| {
        s.spawn(|| {
            let (_, moving) = emu.wait_for(Duration::from_secs(5), |s| s.joints[0] > 0.3);
            assert!(moving);
            emu.press_estop();
        });
        move_to(&mut hw, &target).unwrap_err()
    });
    assert!(
        matches!(err.backend::<LinkError>(), Some(LinkError::EStop { .. })),
        "{err}"
    );
    assert!(err.to_string().contains("emergency stop"), "{err}");
    let s = emu.status();
    assert_eq!(s.fault, FaultCode::EStop);
    assert!(s.status_word().has(Status::ESTOP) && s.status_word().has(Status::BRAKES));
    assert!(
        s.joints[0] < 1.0,
        "the move was not stopped: {:?}",
        s.joints
    );

    // From the e-stop on, the setpoint never changes and the arm comes to rest.
    std::thread::sleep(Duration::from_millis(150));
    let after = emu.status();
    let again = move_to(&mut hw, &Joints::new(-0.5, start[1], start[2])).unwrap_err();
    assert!(
        matches!(again.backend::<LinkError>(), Some(LinkError::EStop { .. })),
        "{again}"
    );
    assert!(
        hw.reset_fault().is_err(),
        "reset while the e-stop is pressed"
    );
    std::thread::sleep(Duration::from_millis(100));
    let later = emu.status();
    assert_eq!(after.setpoint, later.setpoint);
    let moved = (0..3)
        .map(|k| (after.joints[k] - later.joints[k]).abs())
        .fold(0.0, f64::max);
    assert!(moved < 1e-4, "moved {moved:.2e} rad after the e-stop");
    let hist = emu.history();
    let first = hist
        .iter()
        .position(|r| r.fault == FaultCode::EStop)
        .unwrap();
    assert!(
        hist[first..]
            .windows(2)
            .all(|w| w[0].setpoint == w[1].setpoint)
    );

    // Released and reset, the arm moves again.
    emu.release_estop();
    hw.reset_fault().expect("reset after release");
    let q = hw.encoders().unwrap();
    let r = move_to(&mut hw, &Joints::new(q[0] - 0.2, q[1], q[2])).expect("move after reset");
    assert!((r.joints[0] - (q[0] - 0.2)).abs() < 1e-3);
}

#[test]
fn estop_from_the_fault_configuration() {
    let emu = emulator(FaultConfig {
        estop_at: Some(0.05),
        ..FaultConfig::default()
    });
    let mut hw = connect(emu.addr()).unwrap();
    let (_, pressed) = emu.wait_for(Duration::from_secs(2), |s| s.fault == FaultCode::EStop);
    assert!(pressed);
    std::thread::sleep(Duration::from_millis(20));
    let e = move_to(&mut hw, &Joints::new(0.3, 0.5, -2.8)).unwrap_err();
    assert!(
        matches!(e.backend::<LinkError>(), Some(LinkError::EStop { .. })),
        "{e}"
    );
}

#[test]
fn command_beyond_a_joint_limit_is_refused_on_both_sides() {
    // The controller enforces narrower limits on joint 1 than the URDF's +-160 deg.
    let urdf = ArmModel::puma562().unwrap().joint_limits();
    let emu = Emulator::spawn(EmulatorConfig {
        joint_limits: Some([[-1.0, 1.0], [urdf[1].0, urdf[1].1], [urdf[2].0, urdf[2].1]]),
        ..emu_config(FaultConfig::default())
    })
    .unwrap();
    let mut hw = connect(emu.addr()).unwrap();
    let sp0 = emu.status().setpoint;
    // Host side, by the safety module: beyond the URDF's limit.
    let e = move_to(&mut hw, &Joints::new(3.0, 0.5, -2.8)).unwrap_err();
    assert!(matches!(e, RigError::Rejected(_)), "{e}");
    // Host side, by the controller's announced limits: nothing is sent.
    let e = move_to(&mut hw, &Joints::new(1.2, 0.5, -2.8)).unwrap_err();
    match e.backend::<LinkError>() {
        Some(LinkError::LimitViolation { joint: 1, reason }) => {
            assert!(reason.contains("refused by the host"), "{reason}")
        }
        _ => panic!("{e}"),
    }
    std::thread::sleep(Duration::from_millis(20));
    assert_eq!(emu.status().setpoint, sp0);
    assert!(
        emu.history()
            .iter()
            .all(|r| r.command != Some(Mode::Setpoint))
    );
    assert_eq!(emu.status().fault, FaultCode::None);
    // Within the controller's limits it moves.
    move_to(&mut hw, &Joints::new(0.9, 0.5, -2.8)).expect("move within limits");
    drop(hw);

    // Controller side: a raw setpoint beyond joint 1's limit is refused and latches a fault.
    let raw = Raw::hello(emu.addr());
    let scale = raw.scale();
    let fb = raw.feedback();
    let here = fb.setpoint;
    let beyond = scale.to_counts(&Joints::new(1.01, 0.5, -2.8)).unwrap();
    let mut near = here;
    near[0] = beyond[0]; // only joint 1 is beyond; the step from 0.9 rad is 0.11 rad
    let fb = raw.answer(3, |_| (Mode::Setpoint, near));
    assert_eq!(fb.fault, FaultCode::JointLimit);
    assert_eq!(fb.fault_joint, 1);
    assert!(
        (scale.to_rad(&fb.setpoint)[0] - 0.9).abs() < 0.01,
        "refused setpoint applied"
    );
    // A step beyond the per-tick limit is refused as well.
    let fb = raw.answer(3, |_| setpoint_of(Mode::Reset, [0; 3]));
    assert_eq!(fb.fault, FaultCode::None);
    let mut jump = fb.setpoint;
    jump[1] += (0.1 * scale.counts_per_rad[1]) as i32; // 0.1 rad in one 20 ms tick
    let fb = raw.answer(3, |_| (Mode::Setpoint, jump));
    assert_eq!(fb.fault, FaultCode::StepLimit);
    assert_eq!(fb.fault_joint, 2);
    assert_ne!(fb.setpoint, jump);
}

#[test]
fn five_percent_packet_loss_still_completes() {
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
        es.lost_total, es.injected
    );
    assert!(es.injected.dropped > 20);
    assert!(hs.missed > 0 && hs.resent > 0);
    assert!(es.lost_total > 0);
    assert_eq!(es.fault, FaultCode::None);
}

#[test]
fn delayed_and_reordered_packets_still_complete() {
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
        es.injected.delayed > 0 && es.injected.reordered > 0,
        "{es:?}"
    );
    assert!(es.late_frames > 0, "{es:?}");
    assert!(hs.stale > 0, "{hs:?}");
}

#[test]
fn late_commands_stop_the_arm_with_a_typed_late_error() {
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

#[test]
fn frozen_feedback_is_detected_and_both_sides_stop() {
    let emu = emulator(FaultConfig {
        freeze_feedback_at: Some(0.1),
        ..FaultConfig::default()
    });
    let mut hw = connect(emu.addr()).unwrap();
    let (_, faulted) = emu.wait_for(Duration::from_secs(2), |s| s.fault != FaultCode::None);
    assert!(
        faulted,
        "the controller did not notice the host stopped answering"
    );
    assert_eq!(emu.status().fault, FaultCode::CommandsLost);
    let end = Instant::now() + Duration::from_secs(2);
    let e = loop {
        match hw.encoders() {
            Err(e) => break e,
            Ok(_) if Instant::now() < end => std::thread::sleep(Duration::from_millis(10)),
            Ok(_) => panic!("the host did not notice frozen feedback"),
        }
    };
    assert!(
        matches!(
            e.backend::<LinkError>(),
            Some(LinkError::FeedbackFrozen { .. })
        ),
        "{e}"
    );
}

#[test]
fn controller_silence_is_a_timeout_and_a_missing_controller_a_handshake_error() {
    let emu = emulator(FaultConfig::default());
    let mut hw = connect(emu.addr()).unwrap();
    emu.stop();
    let end = Instant::now() + Duration::from_secs(2);
    let e = loop {
        match hw.encoders() {
            Err(e) => break e,
            Ok(_) if Instant::now() < end => std::thread::sleep(Duration::from_millis(10)),
            Ok(_) => panic!("no timeout"),
        }
    };
    assert!(
        matches!(e.backend::<LinkError>(), Some(LinkError::Timeout { .. })),
        "{e}"
    );
    assert!(matches!(
        move_to(&mut hw, &Joints::new(0.0, 0.5, -2.8))
            .as_ref()
            .map_err(|e| e.backend::<LinkError>()),
        Err(Some(LinkError::Timeout { .. }))
    ));

    // Nobody answers at all.
    let mute = UdpSocket::bind("127.0.0.1:0").unwrap();
    let e = HardwareRig::connect(
        ArmModel::puma562().unwrap(),
        SafetyChecker::new(SafetyConfig::default()),
        MotionLimits::default(),
        &HardwareConfig {
            controller: mute.local_addr().unwrap().to_string(),
            hello_attempts: 2,
            hello_timeout: 0.05,
            ..HardwareConfig::default()
        },
    )
    .err()
    .unwrap();
    assert!(
        matches!(
            e.backend::<LinkError>(),
            Some(LinkError::Handshake { attempts: 2, .. })
        ),
        "{e}"
    );
}

#[test]
fn other_protocol_version_is_refused() {
    let fake = UdpSocket::bind("127.0.0.1:0").unwrap();
    fake.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    let addr = fake.local_addr().unwrap();
    let server = std::thread::spawn(move || {
        let mut buf = [0u8; 256];
        let (n, from) = fake.recv_from(&mut buf).expect("hello");
        let Ok(Frame::Hello(h)) = Frame::decode(&buf[..n]) else {
            panic!("not a hello")
        };
        let mut b = Frame::Config(Config {
            session: 1,
            tick_period_us: 20_000,
            cycle_us: 20_000,
            max_lost: 5,
            capabilities: 0,
            counts_per_rad: protocol::puma_counts_per_rad(),
            limits: [[-1000, 1000]; 3],
            max_step: [100; 3],
            nonce: h.nonce,
        })
        .encode();
        b[4..6].copy_from_slice(&2u16.to_le_bytes());
        let body = b.len() - 4;
        let crc = crc32(&b[..body]);
        b[body..].copy_from_slice(&crc.to_le_bytes());
        fake.send_to(&b, from).unwrap();
    });
    let e = connect(addr).err().unwrap();
    server.join().unwrap();
    assert!(
        matches!(
            e.backend::<LinkError>(),
            Some(LinkError::Version { got: 2, ours: 1 })
        ),
        "{e}"
    );
}

#[test]
fn emulator_talks_only_to_the_host_that_said_hello() {
    let emu = emulator(FaultConfig::default());
    let a = Raw::hello(emu.addr());
    // A second host gets no configuration ...
    let b = UdpSocket::bind("127.0.0.1:0").unwrap();
    b.set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    b.send_to(&Frame::Hello(Hello { nonce: 1 }).encode(), emu.addr())
        .unwrap();
    let mut buf = [0u8; 256];
    assert!(b.recv_from(&mut buf).is_err(), "second host was answered");
    // ... and its commands, even with the right session and tick, are ignored.
    let fb = a.feedback();
    let far = a
        .scale()
        .to_counts(&(a.scale().to_rad(&fb.encoders) + Joints::new(0.02, 0.0, 0.0)))
        .unwrap();
    let foreign_before = emu.status().foreign_frames;
    for _ in 0..5 {
        b.send_to(&a.command(&fb, Mode::Setpoint, far), emu.addr())
            .unwrap();
    }
    let fb2 = a.answer(5, |_| setpoint_of(Mode::Hold, [0; 3]));
    assert_ne!(fb2.setpoint, far);
    assert!(emu.status().foreign_frames >= foreign_before + 5);
    // After a bye, another host may say hello.
    a.send(
        &Frame::Bye(protocol::Bye {
            session: a.cfg.session,
        })
        .encode(),
    );
    let (_, ended) = emu.wait_for(Duration::from_secs(1), |s| !s.session_active);
    assert!(ended);
    let c = Raw::hello(emu.addr());
    assert_ne!(c.cfg.session, 0);
    let (s, _) = emu.wait_for(Duration::from_secs(1), |s| s.sessions == 2);
    assert_eq!(s.sessions, 2);
}

#[test]
fn lamp_switch_position_and_fallback_to_known_geometry() {
    let emu = emulator(FaultConfig::default());
    let mut hw = connect(emu.addr()).unwrap();
    assert!(hw.lamp_on());
    hw.set_lamp(false).unwrap();
    assert!(!hw.lamp_on());
    assert!(!hw.reading().unwrap().status.has(Status::LAMP));
    hw.set_lamp(true).unwrap();
    assert!(hw.reading().unwrap().status.has(Status::LAMP));
    let p = hw.lamp_position().unwrap();
    let q = hw.encoders().unwrap();
    let fk = hw.model().lamp_position(&q);
    assert!((p - fk).norm() < 5e-4, "reported lamp {p} vs FK {fk}");
    assert!(matches!(
        hw.change_segment(visuomotor::robot::Segment::Tool, 0.1),
        Err(RigError::Unsupported(_))
    ));
    drop(hw);
    drop(emu);

    // A controller that does not report the lamp: the truth is the known geometry at the
    // encoders, and simulated cameras have nothing to render from.
    let emu = Emulator::spawn(EmulatorConfig {
        report_lamp_position: false,
        ..emu_config(FaultConfig::default())
    })
    .unwrap();
    let mut hw = connect(emu.addr()).unwrap();
    let q = hw.encoders().unwrap();
    let truth: Point3<f64> = hw.lamp_truth().unwrap();
    assert!((truth - hw.model().lamp_position(&q)).norm() < 1e-12);
    assert!(matches!(hw.lamp_position(), Err(RigError::Unsupported(_))));
}

#[test]
fn configurations_name_the_bad_key() {
    let e = toml::from_str::<HardwareConfig>("controler = \"127.0.0.1:1\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("controler"), "{e}");
    let c: HardwareConfig = toml::from_str("controller = \"127.0.0.1:9000\"").unwrap();
    assert!(c.validate().is_ok());
    let bad = HardwareConfig {
        controller: "puma:9000".into(),
        ..HardwareConfig::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .under("hardware")
            .to_string()
            .contains("hardware.controller")
    );
    let bad = HardwareConfig {
        link_timeout: -1.0,
        ..HardwareConfig::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .under("hardware")
            .to_string()
            .contains("hardware.link_timeout")
    );
    let e = toml::from_str::<EmulatorConfig>("[faults]\ndrop = 0.1")
        .unwrap_err()
        .to_string();
    assert!(e.contains("drop"), "{e}");
    let f = FaultConfig {
        drop_rate: 1.5,
        ..FaultConfig::default()
    };
    assert!(
        f.validate()
            .unwrap_err()
            .under("faults")
            .to_string()
            .contains("faults.drop_rate")
    );
    let remote = EmulatorConfig {
        listen: "0.0.0.0:0".into(),
        ..EmulatorConfig::default()
    };
    assert!(
        remote
            .validate()
            .unwrap_err()
            .to_string()
            .contains("loopback")
    );
    // The CLI says the same and exits with 2.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_visuomotor"))
        .args([
            "emulate-controller",
            "--listen",
            "127.0.0.1:0",
            "--drop-rate",
            "2",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("faults.drop_rate"));
}
