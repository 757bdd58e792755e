//! A simulated rig's state between trials, for a run's checkpoint (`checkpoint.json`, see
//! `crate::experiment` and docs/scenarios.md `checkpoint_every`): every number a plain JSON
//! number that reads back to the same bits, so that a restored rig goes on exactly where the
//! saved one was.

use crate::rig::RigError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The state of a rig: named vectors of `f64` and of `f32` values. Which names a rig writes is
/// its own affair ([`crate::rig::Rig::save_state`]); the geometry changes are not part of it
/// (the run rebuilds the rig with them).
///
/// In JSON (`checkpoint.json` version 2) every value is a plain number: an `f64` in its
/// shortest round-trip form, which serde_json (built with `float_roundtrip`), Python's
/// `json.load` and any correctly rounding parser read back to the same bits; an `f32` as the
/// `f64` of the same value (every `f32` is exactly an `f64`, and its `f64` read back and cast
/// to `f32` is the same `f32`; e.g. `0.1f32` is written `0.10000000149011612`). A value that
/// is no `f32` is refused on reading. Values are finite (JSON has no number for the others;
/// the checkpoint refuses to write them, `non_finite`). Version 1 of the checkpoint wrote
/// `f64_bits` / `f32_bits`, the bit patterns as integers; the checkpoint's reader turns them
/// into these values.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigState {
    /// The rig's name ([`crate::rig::Rig::name`]): a state restores only the same kind of rig.
    pub rig: String,
    /// Whether the lamp is on.
    pub lamp: bool,
    /// `f64` vectors by name.
    #[serde(default, rename = "f64")]
    pub f64_values: BTreeMap<String, Vec<f64>>,
    /// `f32` vectors by name, each value held as the `f64` of the same value.
    #[serde(default, rename = "f32")]
    pub f32_values: BTreeMap<String, Vec<f64>>,
}

impl RigState {
    /// An empty state of the rig `rig`.
    pub fn new(rig: &str, lamp: bool) -> Self {
        RigState {
            rig: rig.into(),
            lamp,
            ..Default::default()
        }
    }

    /// Store the `f64` values `v` under `name`.
    pub fn put(&mut self, name: &str, v: &[f64]) {
        self.f64_values.insert(name.into(), v.to_vec());
    }

    /// Store the `f32` values `v` under `name` (as the `f64` of each, exactly).
    pub fn put_f32(&mut self, name: &str, v: &[f32]) {
        self.f32_values
            .insert(name.into(), v.iter().map(|&x| f64::from(x)).collect());
    }

    /// The `n` `f64` values stored under `name`.
    pub fn get(&self, name: &str, n: usize) -> Result<Vec<f64>, RigError> {
        let v = self.f64_values.get(name).ok_or_else(|| missing(name))?;
        check_len(name, v.len(), n)?;
        Ok(v.clone())
    }

    /// The `n` `f32` values stored under `name`; a value that is not exactly an `f32` (a file
    /// edited by hand, or not written by [`RigState::put_f32`]) is refused, naming it.
    pub fn get_f32(&self, name: &str, n: usize) -> Result<Vec<f32>, RigError> {
        let v = self.f32_values.get(name).ok_or_else(|| missing(name))?;
        check_len(name, v.len(), n)?;
        v.iter()
            .enumerate()
            .map(|(k, &x)| {
                let y = x as f32;
                if f64::from(y).to_bits() == x.to_bits() || (x.is_nan() && y.is_nan()) {
                    Ok(y)
                } else {
                    Err(RigError::Unsupported(format!(
                        "the saved rig state's `{name}[{k}]` = {x:?} is not an f32 value"
                    )))
                }
            })
            .collect()
    }

    /// The first value that is not finite, as `f64.<name>[k]` or `f32.<name>[k]` and the
    /// value; None if all are. JSON numbers are finite, so such a state cannot be saved.
    pub fn non_finite(&self) -> Option<(String, f64)> {
        [("f64", &self.f64_values), ("f32", &self.f32_values)]
            .into_iter()
            .flat_map(|(kind, map)| {
                map.iter().flat_map(move |(name, v)| {
                    v.iter()
                        .enumerate()
                        .map(move |(k, &x)| (format!("{kind}.{name}[{k}]"), x))
                })
            })
            .find(|(_, x)| !x.is_finite())
    }

    /// Refuse a state of another kind of rig.
    pub fn expect_rig(&self, rig: &str) -> Result<(), RigError> {
        if self.rig == rig {
            Ok(())
        } else {
            Err(RigError::Unsupported(format!(
                "the saved state is of the {} rig, this one is the {rig} rig",
                self.rig
            )))
        }
    }
}

fn missing(name: &str) -> RigError {
    RigError::Unsupported(format!("the saved rig state has no `{name}`"))
}

fn check_len(name: &str, found: usize, n: usize) -> Result<(), RigError> {
    if found == n {
        Ok(())
    } else {
        Err(RigError::Unsupported(format!(
            "the saved rig state's `{name}` has {found} values, {n} expected"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every class of `f32` bit pattern: zeros, subnormals, the normal extremes, values next
    /// to powers of two, and many random patterns (a seeded stream).
    fn f32_cases() -> Vec<f32> {
        let mut v = vec![
            0.0,
            -0.0,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::from_bits(0x007f_ffff),
            f32::from_bits(0x0040_0000),
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::MAX,
            f32::MIN,
            f32::EPSILON,
            0.1,
            1.0 / 3.0,
            16_777_217.0,
            3.402_823_5e38,
        ];
        for e in -149..=127 {
            let p = 2f64.powi(e) as f32; // exact: 2^-149 is an f64 far from underflow
            for x in [p, -p] {
                v.extend([x, f32::from_bits(x.to_bits() + 1)]);
                if x.to_bits() & 0x7fff_ffff > 1 {
                    v.push(f32::from_bits(x.to_bits() - 1));
                }
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(0xf32);
        while v.len() < 200_000 {
            let x = f32::from_bits(rng.next_u32());
            if x.is_finite() {
                v.push(x);
            }
        }
        v
    }

    /// The same for `f64`.
    fn f64_cases() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            f64::from_bits(1),
            -f64::from_bits(1),
            f64::from_bits(0x000f_ffff_ffff_ffff),
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            0.1 + 0.2,
            -3.926_990_816_987_241_4,
            9_007_199_254_740_993.0,
        ];
        for e in -1074..=1023 {
            // 2^e, built from its bits (a subnormal below 2^-1022).
            let p = if e >= -1022 {
                f64::from_bits(((e + 1023) as u64) << 52)
            } else {
                f64::from_bits(1 << (e + 1074))
            };
            for x in [p, -p] {
                v.extend([x, f64::from_bits(x.to_bits() + 1)]);
                if x.to_bits() & 0x7fff_ffff_ffff_ffff > 1 {
                    v.push(f64::from_bits(x.to_bits() - 1));
                }
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(0xf64);
        while v.len() < 200_000 {
            let x = f64::from_bits(rng.next_u64());
            if x.is_finite() {
                v.push(x);
            }
        }
        v
    }

    #[test]
    fn sim_state_f32_and_f64_roundtrip_through_json_text_bit_for_bit() {
        let (f32s, f64s) = (f32_cases(), f64_cases());
        let mut s = RigState::new("test", true);
        s.put_f32("x", &f32s);
        s.put("y", &f64s);
        assert_eq!(s.non_finite(), None);
        let text = serde_json::to_string(&s).unwrap();
        // Plain numbers only: the strings are the keys and the rig's name.
        assert_eq!(text.matches('"').count(), 2 * 7, "{}", &text[..200]);
        let back: RigState = serde_json::from_str(&text).unwrap();
        let g32 = back.get_f32("x", f32s.len()).unwrap();
        let g64 = back.get("y", f64s.len()).unwrap();
        for (a, b) in f32s.iter().zip(&g32) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a:e}");
        }
        for (a, b) in f64s.iter().zip(&g64) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a:e}");
        }
        // Python's `json.load` reads the same numbers (the text of each one, parsed with a
        // correctly rounding parser: Rust's own `str::parse` stands in for it here).
        let plain: serde_json::Value = serde_json::from_str(&text).unwrap();
        let first = &plain["f32"]["x"][11];
        assert_eq!(first.to_string(), "0.10000000149011612");
        assert_eq!(
            first.to_string().parse::<f64>().unwrap() as f32,
            0.1f32,
            "0.1f32 as its f64"
        );
    }

    #[test]
    fn sim_state_refuses_a_value_that_is_no_f32_and_names_non_finite_ones() {
        let mut s = RigState::new("test", false);
        s.f32_values.insert("v".into(), vec![0.5, 0.1]);
        let e = s.get_f32("v", 2).unwrap_err().to_string();
        assert!(e.contains("`v[1]`") && e.contains("0.1"), "{e}");
        s.put_f32("v", &[0.5, f32::NAN]);
        s.put("q", &[1.0, f64::NEG_INFINITY]);
        let (at, x) = s.non_finite().unwrap();
        assert_eq!(at, "f64.q[1]");
        assert_eq!(x, f64::NEG_INFINITY);
        s.put("q", &[1.0]);
        assert_eq!(s.non_finite().unwrap().0, "f32.v[1]");
    }
}
