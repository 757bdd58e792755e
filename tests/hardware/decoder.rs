//! The frame format: the CRC-32 and the decoder under random input.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use visuomotor::hardware::crc32;
use visuomotor::hardware::protocol::{self, Command, Frame, Mode};

#[test]
fn crc32_standard_check_value() {
    let _no_deadline = super::support::no_deadline();
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
}

#[test]
fn frame_decoder_never_panics_and_random_bytes_never_decode_to_a_command() {
    let _no_deadline = super::support::no_deadline();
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
