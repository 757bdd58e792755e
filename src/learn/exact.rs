//! Bit-exact serde encoding of `f64` for saved states and configurations.
//!
//! Why: a resumed run must continue bit for bit, so every float of a saved state must come back
//! exactly. serde_json (as this crate builds it, without its `float_roundtrip` feature) parses
//! numbers with 16-17 significant digits only approximately. This encoding therefore writes a
//! float as a plain number when the digits of its shortest round-trip decimal form, read as an
//! integer, are below `2^53` and its decimal exponent is within ±22 (then every parser's exact
//! fast path recovers it: the significand and the power of ten are both exact doubles, one
//! rounding), and otherwise as a string holding Rust's shortest round-trip form (e.g.
//! `"0.30000000000000004"`), which is parsed with the correctly rounded `str::parse::<f64>`. Typical configuration values
//! (`0.3`, `150`, `7.854e-4`) thus stay plain numbers in JSON and TOML; random unit data mostly
//! become strings. Reading accepts numbers and strings alike, so hand-written files work.

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserializer, Serializer};
use std::fmt;

/// True when `x` survives any parser that is exact on its fast path (see the module docs):
/// its shortest round-trip digits `D` (as an integer) are below `2^53` and the decimal exponent
/// of `D` is within ±22, so `D` and the power of ten are exact doubles and one rounding remains.
fn plain_number_is_exact(x: f64) -> bool {
    if !x.is_finite() {
        return false;
    }
    let s = format!("{:e}", x.abs());
    let Some((mantissa, exp)) = s.split_once('e') else {
        return false;
    };
    let Ok(exp) = exp.parse::<i32>() else {
        return false;
    };
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let Ok(significand) = digits.parse::<u64>() else {
        return false;
    };
    let scale = exp - (digits.len() as i32 - 1);
    significand < (1u64 << 53) && (-22..=22).contains(&scale)
}

/// Serialize one float (use as `#[serde(with = "exact")]`).
pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if plain_number_is_exact(*x) {
        s.serialize_f64(*x)
    } else {
        s.serialize_str(&format!("{x:?}"))
    }
}

/// Deserialize one float written as a number or as a string.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    d.deserialize_any(F64Visitor)
}

struct F64Visitor;

impl Visitor<'_> for F64Visitor {
    type Value = f64;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number, or a string holding a number")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
        v.trim()
            .parse::<f64>()
            .map_err(|_| E::invalid_value(de::Unexpected::Str(v), &self))
    }
}

/// A float that serializes with this module's encoding (for use inside sequences).
struct Exact(f64);

impl serde::Serialize for Exact {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        serialize(&self.0, s)
    }
}

impl<'de> serde::Deserialize<'de> for Exact {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize(d).map(Exact)
    }
}

/// The same encoding for fixed-size arrays (use as `#[serde(with = "exact::array")]`).
pub mod array {
    use super::*;

    /// Serialize `[f64; N]` as a sequence of exactly encoded floats.
    pub fn serialize<S: Serializer, const N: usize>(v: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| Exact(*x)))
    }

    /// Deserialize `[f64; N]`, requiring exactly `N` elements.
    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
    ) -> Result<[f64; N], D::Error> {
        struct ArrayVisitor<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for ArrayVisitor<N> {
            type Value = [f64; N];
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "an array of {N} numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
                let mut out = [0.0; N];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element::<Exact>()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?
                        .0;
                }
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(N + 1, &self));
                }
                Ok(out)
            }
        }
        d.deserialize_seq(ArrayVisitor::<N>)
    }
}

/// The same encoding for optional fixed-size arrays (use as
/// `#[serde(with = "exact::option_array", skip_serializing_if = "Option::is_none")]` together
/// with `#[serde(default)]`): `Some` is written as [`array`] writes it, `None` is left out.
pub mod option_array {
    use super::*;

    /// Serialize `Some([f64; N])` as [`array::serialize`]; `None` as a unit (normally skipped).
    pub fn serialize<S: Serializer, const N: usize>(
        v: &Option<[f64; N]>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => super::array::serialize(v, s),
            None => s.serialize_none(),
        }
    }

    /// Deserialize a present array as `Some` (exactly `N` elements).
    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
    ) -> Result<Option<[f64; N]>, D::Error> {
        super::array::deserialize(d).map(Some)
    }
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize, Debug, PartialEq)]
    struct Probe {
        #[serde(with = "super")]
        x: f64,
        #[serde(with = "super::array")]
        v: [f64; 3],
    }

    #[test]
    fn learn_exact_json_roundtrip_is_bit_exact() {
        // Values whose 17-digit forms the default serde_json parser does not always recover.
        let mut x = 0.1f64;
        for i in 0..2000 {
            x = (x * 3.7 + 0.123_456_789).fract() * 10f64.powi(i % 9 - 4);
            let p = Probe {
                x,
                v: [x.sqrt(), -x / 7.0, 1.0 / (x + 1.0)],
            };
            let json = serde_json::to_string(&p).unwrap();
            let back: Probe = serde_json::from_str(&json).unwrap();
            assert_eq!(back.x.to_bits(), p.x.to_bits(), "{json}");
            for k in 0..3 {
                assert_eq!(back.v[k].to_bits(), p.v[k].to_bits(), "{json}");
            }
        }
    }

    #[test]
    fn learn_exact_short_values_stay_numbers() {
        let p = Probe {
            x: 0.3,
            v: [150.0, 7.854e-4, 0.1 + 0.2],
        };
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(
            json,
            r#"{"x":0.3,"v":[150.0,0.0007854,"0.30000000000000004"]}"#
        );
        let toml_text = toml::to_string(&p).unwrap();
        let back: Probe = toml::from_str(&toml_text).unwrap();
        assert_eq!(back, p);
        // Hand-written forms are accepted.
        let back: Probe = serde_json::from_str(r#"{"x":"1e-3","v":[1,2,3.5]}"#).unwrap();
        assert_eq!(back.x, 1e-3);
        assert_eq!(back.v, [1.0, 2.0, 3.5]);
        assert!(serde_json::from_str::<Probe>(r#"{"x":1,"v":[1,2]}"#).is_err());
        assert!(serde_json::from_str::<Probe>(r#"{"x":1,"v":[1,2,3,4]}"#).is_err());
    }
}
