//! The example frames of `docs/protocol.md` (appendix "Example frames"): each is decoded from
//! the document's hex and encoded back, byte for byte.

use super::*;

/// The example frames, by their name in the document's appendix.
pub(super) fn examples() -> Vec<(&'static str, Frame)> {
    let session = 0x6b8f_25c3;
    vec![
        ("hello", Frame::Hello(Hello { nonce: 0x0badcafe })),
        (
            "config",
            Frame::Config(Config {
                session,
                tick_period_us: 20_000,
                cycle_us: 20_000,
                max_lost: 5,
                capabilities: CAP_LAMP_POSITION,
                counts_per_rad: [9965.0, 13727.0, 8547.0],
                limits: [[-27_826, 27_826], [-31_142, 31_142], [-31_319, 7_459]],
                max_step: [378, 411, 410],
                nonce: 0x0badcafe,
            }),
        ),
        (
            "feedback",
            Frame::Feedback(Feedback {
                session,
                tick: 0x0000_1234,
                encoders: [0, 9_583, -24_610],
                setpoint: [1, 9_583, -24_611],
                lamp_um: [250_000, -15_000, 612_500],
                status: Status(
                    Status::POWER | Status::LAMP | Status::LAMP_POSITION | Status::ARMED,
                ),
                fault: FaultCode::None,
                fault_joint: 0,
                applied_tick: 0x0000_1233,
                lost_total: 2,
                consecutive_lost: 0,
                late_total: 1,
            }),
        ),
        (
            "command-setpoint",
            Frame::Command(Command {
                session,
                tick: 0x0000_1234,
                mode: Mode::Setpoint,
                lamp: true,
                setpoint: [120, 9_583, -24_611],
            }),
        ),
        (
            "command-hold",
            Frame::Command(Command {
                session,
                tick: 0x0000_1235,
                mode: Mode::Hold,
                lamp: false,
                setpoint: [0; 3],
            }),
        ),
        (
            "feedback-fault",
            Frame::Feedback(Feedback {
                session,
                tick: 0xffff_ffff,
                encoders: [27_827, 9_583, -24_611],
                setpoint: [27_826, 9_583, -24_611],
                lamp_um: [0; 3],
                status: Status(
                    Status::POWER | Status::FAULT | Status::HOLDING | Status::LAMP | Status::ARMED,
                ),
                fault: FaultCode::JointLimit,
                fault_joint: 1,
                applied_tick: 0xffff_fffd,
                lost_total: 0,
                consecutive_lost: 0,
                late_total: 0,
            }),
        ),
        ("bye", Frame::Bye(Bye { session })),
    ]
}

/// The hex blocks of the document's appendix: `(name, bytes)` for every fenced block whose
/// info string is `hex NAME`; each line is `OFFSET: byte byte ...`.
pub(super) fn document_frames(doc: &str) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut current: Option<(String, Vec<u8>)> = None;
    for line in doc.lines() {
        if let Some(name) = line.strip_prefix("```hex ") {
            current = Some((name.trim().to_string(), Vec::new()));
        } else if line.starts_with("```") {
            if let Some(c) = current.take() {
                out.push(c);
            }
        } else if let Some((_, bytes)) = current.as_mut() {
            let data = line.split_once(':').map_or(line, |(_, d)| d);
            for h in data.split_whitespace() {
                bytes.push(u8::from_str_radix(h, 16).expect("hex byte"));
            }
        }
    }
    out
}

/// A frame as the document shows it: 16 bytes a line, each line after its offset.
pub(super) fn hex_dump(bytes: &[u8]) -> String {
    bytes
        .chunks(16)
        .enumerate()
        .map(|(i, c)| {
            let hex: Vec<String> = c.iter().map(|b| format!("{b:02x}")).collect();
            format!("{:04x}: {}\n", i * 16, hex.join(" "))
        })
        .collect()
}

#[test]
fn document_examples_decode_and_encode_byte_for_byte() {
    let doc = include_str!("../../../docs/protocol.md");
    let in_doc = document_frames(doc);
    let want = examples();
    assert_eq!(
        in_doc.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
        want.iter().map(|(n, _)| *n).collect::<Vec<_>>(),
        "the appendix's examples"
    );
    for ((name, bytes), (_, frame)) in in_doc.iter().zip(&want) {
        assert_eq!(
            Frame::decode(bytes).as_ref(),
            Ok(frame),
            "example {name} does not decode to its frame"
        );
        assert_eq!(
            &frame.encode(),
            bytes,
            "example {name}: the encoder gives\n{}",
            hex_dump(&frame.encode())
        );
    }
}

#[test]
#[ignore = "prints the appendix's hex blocks (cargo test --lib print_examples -- --ignored)"]
fn print_examples() {
    for (name, f) in examples() {
        println!("```hex {name}\n{}```\n", hex_dump(&f.encode()));
    }
}
