//! The 20 ms cycle of the emulator and the host, with its jitter reported (median and 99th
//! percentile). It holds `support::alone()`: nothing else of tests/realtime.rs runs beside it, so
//! it has the machine's cores as it had in the test binary of its own it was in before (cargo
//! runs test binaries one after another); the bounds are the ones it had there.

use super::support::{connect, emu_config};
use std::time::{Duration, Instant};
use visuomotor::emulator::{Emulator, FaultConfig};
use visuomotor::hardware::protocol::FaultCode;
use visuomotor::rig::{Rig, move_to};
use visuomotor::robot::Joints;

#[test]
fn twenty_ms_cycle_jitter_is_reported() {
    let _alone = super::support::alone();
    let emu = Emulator::spawn(emu_config(0.020, FaultConfig::default())).unwrap();
    let mut hw = connect(emu.addr()).unwrap();
    hw.clear_timing();
    let t0 = Instant::now();
    let q = hw.encoders().unwrap();
    // One move of about 1.5 s, then idle to 2 s.
    move_to(&mut hw, &Joints::new(q[0] + 0.8, q[1], q[2])).unwrap();
    while t0.elapsed() < Duration::from_secs(2) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let host = hw.timing();
    let ctrl = emu.timing();
    let ms = |x: f64| x * 1e3;
    let (hp, hj, hl) = (
        host.period.unwrap(),
        host.jitter.unwrap(),
        host.latency.unwrap(),
    );
    let (cp, cj) = (ctrl.period.unwrap(), ctrl.jitter.unwrap());
    eprintln!(
        "20 ms cycle over {:.1} s: controller period median {:.3} ms p99 {:.3} ms (jitter median {:.3} p99 {:.3} ms); host feedback interval median {:.3} p99 {:.3} ms (jitter median {:.3} p99 {:.3} ms); host answer time median {:.3} p99 {:.3} ms",
        t0.elapsed().as_secs_f64(),
        ms(cp.median),
        ms(cp.p99),
        ms(cj.median),
        ms(cj.p99),
        ms(hp.median),
        ms(hp.p99),
        ms(hj.median),
        ms(hj.p99),
        ms(hl.median),
        ms(hl.p99)
    );
    assert!(hp.samples >= 80, "{host:?}");
    assert!((cp.median - 0.020).abs() < 1e-3 && (hp.median - 0.020).abs() < 1e-3);
    // Loose bounds: the machine is shared; the figures are what this test reports.
    assert!(cj.p99 < 0.010 && hj.p99 < 0.010, "{ctrl:?} {host:?}");
    assert!(hl.p99 < 0.005, "{host:?}");
    assert_eq!(emu.status().fault, FaultCode::None);
}
