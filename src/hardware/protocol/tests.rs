//! Round trips of every frame kind and the rejection of every single-bit error.

use super::*;

fn command() -> Frame {
    Frame::Command(Command {
        session: 7,
        tick: 42,
        mode: Mode::Setpoint,
        lamp: true,
        setpoint: [1000, -2000, 30000],
    })
}

#[test]
fn sizes_and_roundtrip() {
    let frames = [
        Frame::Hello(Hello { nonce: 5 }),
        Frame::Config(Config {
            session: 9,
            tick_period_us: 20_000,
            cycle_us: 20_000,
            max_lost: 5,
            capabilities: CAP_LAMP_POSITION,
            counts_per_rad: puma_counts_per_rad(),
            limits: [[-1, 1], [-2, 2], [-3, 3]],
            max_step: [10, 20, 30],
            nonce: 5,
        }),
        Frame::Feedback(Feedback {
            session: 9,
            tick: 3,
            encoders: [1, 2, 3],
            setpoint: [4, 5, 6],
            lamp_um: [7, -8, 9],
            status: Status(Status::POWER | Status::LAMP),
            fault: FaultCode::JointLimit,
            fault_joint: 2,
            applied_tick: 2,
            lost_total: 11,
            consecutive_lost: 1,
            late_total: 4,
        }),
        command(),
        Frame::Bye(Bye { session: 9 }),
    ];
    for f in frames {
        let b = f.encode();
        assert_eq!(b.len(), f.kind().frame_len());
        assert!(b.len() <= MAX_FRAME);
        assert_eq!(Frame::decode(&b).unwrap(), f);
    }
}

#[test]
fn every_single_bit_flip_is_rejected() {
    let b = command().encode();
    for bit in 0..b.len() * 8 {
        let mut c = b.clone();
        c[bit / 8] ^= 1 << (bit % 8);
        assert!(Frame::decode(&c).is_err(), "bit {bit}");
    }
}
