//! Reading the floats that files of older versions wrote as strings. Nothing here writes.
//!
//! Until `learner_state.json` schema version 3 (and `checkpoint.json` version 2), the learner's
//! configuration and units wrote every float whose shortest round-trip decimal form an
//! approximate JSON parser might not read back exactly as a string holding that form (e.g.
//! `"0.30000000000000004"`, `"-3.9269908169872414"`), and the rest as plain numbers. This build
//! parses JSON with serde_json's `float_roundtrip` (exact), so every float is written as a plain
//! number; these readers keep the old files readable:
//!
//! - [`f64`] / [`option_array`]: the learner configuration's floats (a number, or a string
//!   holding one). The configuration is read from scenario files too, which have no schema
//!   version: a `scenario.toml` saved by an older run, and the scenario text inside a version 1
//!   checkpoint, still read.
//! - [`upgrade_units`]: the units of a learner state of schema version 1 or 2, strings turned
//!   into numbers before the typed read (the units of version 3 are numbers only).
//!
//! A string is parsed with `str::parse::<f64>` (correctly rounded), so an old file's floats come
//! back with the same bits as the values that wrote them.

use serde::Deserializer;
use serde::de::{self, Visitor};
use serde_json::Value;
use std::fmt;

/// Read one float written as a number or as a string holding one (use as
/// `#[serde(deserialize_with = "legacy::f64")]`).
pub(crate) fn f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    d.deserialize_any(F64Visitor)
}

/// Read an optional `[f64; N]` whose elements are numbers or strings (use with
/// `#[serde(default, deserialize_with = "legacy::option_array")]`): present is `Some`, exactly
/// `N` elements.
pub(crate) fn option_array<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    let v: Vec<NumberOrString> = serde::Deserialize::deserialize(d)?;
    let n = v.len();
    let v: [NumberOrString; N] = v
        .try_into()
        .map_err(|_| de::Error::invalid_length(n, &format!("an array of {N} numbers").as_str()))?;
    Ok(Some(v.map(|x| x.0)))
}

struct NumberOrString(f64);

impl<'de> serde::Deserialize<'de> for NumberOrString {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        f64(d).map(NumberOrString)
    }
}

struct F64Visitor;

impl Visitor<'_> for F64Visitor {
    type Value = f64;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number, or a string holding a number (as files before this version wrote)")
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

/// The units of a learner state of schema version 1 or 2 (`units` of the JSON object) with
/// every float that was written as a string turned into the number it holds. A string that is
/// not a number, or holds a non-finite one (`"NaN"`, `"inf"`: a broken state, which no
/// learner of this crate writes and which cannot be a JSON number), is an error: the element
/// (`units[3].w[1]`) and what is wrong. Anything else is left for the typed read to judge.
pub(crate) fn upgrade_units(units: &mut Value) -> Result<(), (String, String)> {
    let Some(units) = units.as_array_mut() else {
        return Ok(());
    };
    for (i, unit) in units.iter_mut().enumerate() {
        let Some(unit) = unit.as_object_mut() else {
            continue;
        };
        for (name, values) in unit.iter_mut() {
            let Some(values) = values.as_array_mut() else {
                continue;
            };
            for (k, x) in values.iter_mut().enumerate() {
                if let Value::String(s) = x {
                    let at = || format!("units[{i}].{name}[{k}]");
                    let v: f64 = s
                        .trim()
                        .parse()
                        .map_err(|_| (at(), format!("{s:?} is not a number")))?;
                    *x = serde_json::Number::from_f64(v)
                        .map(Value::Number)
                        .ok_or_else(|| (at(), format!("non-finite value {v}")))?;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A configuration-like struct: floats written as plain numbers, read leniently.
    #[derive(serde::Serialize, serde::Deserialize, Debug, PartialEq)]
    struct Probe {
        #[serde(deserialize_with = "super::f64")]
        x: f64,
        #[serde(
            default,
            deserialize_with = "super::option_array",
            skip_serializing_if = "Option::is_none"
        )]
        v: Option<[f64; 3]>,
    }

    #[test]
    fn learn_exact_json_roundtrip_is_bit_exact() {
        // Values whose 17-digit forms serde_json without `float_roundtrip` does not always
        // recover: now plain numbers, read back bit for bit (in JSON and TOML).
        let mut x = 0.1f64;
        for i in 0..2000 {
            x = (x * 3.7 + 0.123_456_789).fract() * 10f64.powi(i % 9 - 4);
            let p = Probe {
                x,
                v: Some([x.sqrt(), -x / 7.0, 1.0 / (x + 1.0)]),
            };
            let json = serde_json::to_string(&p).unwrap();
            assert_eq!(
                json.matches('"').count(),
                4,
                "only the keys are strings: {json}"
            );
            let back: Probe = serde_json::from_str(&json).unwrap();
            let toml_back: Probe = toml::from_str(&toml::to_string(&p).unwrap()).unwrap();
            for b in [&back, &toml_back] {
                assert_eq!(b.x.to_bits(), p.x.to_bits(), "{json}");
                for k in 0..3 {
                    assert_eq!(
                        b.v.unwrap()[k].to_bits(),
                        p.v.unwrap()[k].to_bits(),
                        "{json}"
                    );
                }
            }
            // The old encoding: the shortest form as a string reads back the same bits.
            let old = format!(
                r#"{{"x":"{:?}","v":["{:?}",{:?},"{:?}"]}}"#,
                p.x,
                p.v.unwrap()[0],
                p.v.unwrap()[1],
                p.v.unwrap()[2]
            );
            assert_eq!(serde_json::from_str::<Probe>(&old).unwrap(), p, "{old}");
        }
    }

    #[test]
    fn learn_exact_short_values_stay_numbers() {
        let p = Probe {
            x: 0.3,
            v: Some([150.0, 7.854e-4, 0.1 + 0.2]),
        };
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(
            json,
            r#"{"x":0.3,"v":[150.0,0.0007854,0.30000000000000004]}"#
        );
        let toml_text = toml::to_string(&p).unwrap();
        let back: Probe = toml::from_str(&toml_text).unwrap();
        assert_eq!(back, p);
        // Hand-written forms and the strings of older files are accepted.
        let back: Probe = serde_json::from_str(r#"{"x":"1e-3","v":[1,2,"3.5"]}"#).unwrap();
        assert_eq!(back.x, 1e-3);
        assert_eq!(back.v, Some([1.0, 2.0, 3.5]));
        let back: Probe =
            toml::from_str("x = \"0.30000000000000004\"\nv = [1, 2.5, \"3\"]").unwrap();
        assert_eq!(back.x.to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(back.v, Some([1.0, 2.5, 3.0]));
        assert_eq!(serde_json::from_str::<Probe>(r#"{"x":1}"#).unwrap().v, None);
        assert!(serde_json::from_str::<Probe>(r#"{"x":1,"v":[1,2]}"#).is_err());
        assert!(serde_json::from_str::<Probe>(r#"{"x":1,"v":[1,2,3,4]}"#).is_err());
        let e = serde_json::from_str::<Probe>(r#"{"x":"three"}"#).unwrap_err();
        assert!(e.to_string().contains("three"), "{e}");
    }

    #[test]
    fn learn_legacy_units_upgrade_turns_strings_into_numbers() {
        let mut v: Value = serde_json::from_str(
            r#"[{"w":[1.5,"0.30000000000000004"],"theta":["-3.9269908169872414"],"a":[2]}]"#,
        )
        .unwrap();
        upgrade_units(&mut v).unwrap();
        assert_eq!(v[0]["w"], serde_json::json!([1.5, 0.1 + 0.2]));
        assert_eq!(v[0]["theta"], serde_json::json!([-3.9269908169872414]));
        assert_eq!(v[0]["a"], serde_json::json!([2]));
        assert_eq!(
            v[0]["w"][1].as_f64().unwrap().to_bits(),
            (0.1f64 + 0.2).to_bits()
        );
        for (bad, named) in [
            (r#"[{"w":[1]},{"w":[1,"x"]}]"#, "units[1].w[1]"),
            (r#"[{"a":["NaN"]}]"#, "units[0].a[0]"),
            (r#"[{"theta":[1,"-inf"]}]"#, "units[0].theta[1]"),
        ] {
            let mut v: Value = serde_json::from_str(bad).unwrap();
            let (field, why) = upgrade_units(&mut v).unwrap_err();
            assert_eq!(field, named, "{bad}: {why}");
        }
    }
}
