//! Reading a `checkpoint.json` of schema version 1: the JSON object turned into version 2 before
//! the typed read, with the same values bit for bit.
//!
//! Version 1 differs from version 2 only in how it wrote floats (the integers, strings and the
//! rest are the same):
//!
//! | key | version 1 | version 2 |
//! |---|---|---|
//! | `geometry` | `[segment, f64::to_bits]` | `[segment, metres]` |
//! | `averages` | `coarse`, `fine[k]`, `fine1_history[k]`, `step_errors[k][1..=2]` as `f64::to_bits` (or null) | numbers (or null) |
//! | `rig` | `f64_bits` (`f64::to_bits`), `f32_bits` (`f32::to_bits`) | `f64`, `f32` (numbers; an `f32` as the `f64` of its value) |
//! | `scenario` | the learner table's floats partly strings (`"-3.9269908169872414"`) | numbers |
//! | `learner` | `learner_state.json` version 2 (partly strings) | version 3; read by `LearnerState::from_value` in either |
//!
//! The scenario text is left as it is: the learner configuration reads a float written as a
//! string too, and a resumed run compares the scenario's values, not its text.

use serde_json::{Map, Number, Value};

/// Turn the checkpoint `cp` (a JSON object of schema version 1) into version 2, or say what
/// is wrong, naming the key (`averages.fine[2]: ...`).
pub(super) fn upgrade(cp: &mut Value) -> Result<(), String> {
    let obj = cp
        .as_object_mut()
        .ok_or_else(|| "not a JSON object".to_string())?;
    if let Some(Value::Array(changes)) = obj.get_mut("geometry") {
        for (k, change) in changes.iter_mut().enumerate() {
            if let Some(bits) = change.get_mut(1) {
                *bits = f64_of_bits(bits, &format!("geometry[{k}][1]"))?;
            }
        }
    }
    if let Some(Value::Object(avg)) = obj.get_mut("averages") {
        upgrade_averages(avg)?;
    }
    if let Some(Value::Object(rig)) = obj.get_mut("rig") {
        upgrade_rig(rig)?;
    }
    obj.insert("schema_version".into(), 2.into());
    Ok(())
}

/// `averages`: every float from its bit pattern (null stays null).
fn upgrade_averages(avg: &mut Map<String, Value>) -> Result<(), String> {
    if let Some(x) = avg.get_mut("coarse") {
        *x = optional_f64_of_bits(x, "averages.coarse")?;
    }
    for key in ["fine", "fine1_history"] {
        if let Some(Value::Array(v)) = avg.get_mut(key) {
            for (k, x) in v.iter_mut().enumerate() {
                *x = optional_f64_of_bits(x, &format!("averages.{key}[{k}]"))?;
            }
        }
    }
    if let Some(Value::Array(v)) = avg.get_mut("step_errors") {
        for (k, row) in v.iter_mut().enumerate() {
            if let Some(f1) = row.get_mut(1) {
                *f1 = f64_of_bits(f1, &format!("averages.step_errors[{k}][1]"))?;
            }
            if let Some(last) = row.get_mut(2) {
                *last = optional_f64_of_bits(last, &format!("averages.step_errors[{k}][2]"))?;
            }
        }
    }
    Ok(())
}

/// `rig`: `f64_bits` / `f32_bits` into `f64` / `f32`, the values themselves.
fn upgrade_rig(rig: &mut Map<String, Value>) -> Result<(), String> {
    for (old, new, f32) in [("f64_bits", "f64", false), ("f32_bits", "f32", true)] {
        let Some(map) = rig.remove(old) else {
            continue;
        };
        let Value::Object(map) = map else {
            return Err(format!("rig.{old}: not an object of named vectors"));
        };
        let mut values = Map::new();
        for (name, v) in map {
            let Value::Array(v) = v else {
                return Err(format!("rig.{old}.{name}: not an array"));
            };
            let v = v
                .iter()
                .enumerate()
                .map(|(k, b)| {
                    let at = format!("rig.{old}.{name}[{k}]");
                    if f32 {
                        f32_of_bits(b, &at)
                    } else {
                        f64_of_bits(b, &at)
                    }
                })
                .collect::<Result<Vec<_>, _>>()?;
            values.insert(name, Value::Array(v));
        }
        rig.insert(new.into(), Value::Object(values));
    }
    Ok(())
}

fn optional_f64_of_bits(x: &Value, at: &str) -> Result<Value, String> {
    if x.is_null() {
        Ok(Value::Null)
    } else {
        f64_of_bits(x, at)
    }
}

/// The number whose `f64::to_bits` is `bits`.
fn f64_of_bits(bits: &Value, at: &str) -> Result<Value, String> {
    let b = bits
        .as_u64()
        .ok_or_else(|| format!("{at}: {bits} is not a bit pattern (an integer)"))?;
    number(f64::from_bits(b), at)
}

/// The number (an `f64`, exactly) whose `f32::to_bits` is `bits`.
fn f32_of_bits(bits: &Value, at: &str) -> Result<Value, String> {
    let b = bits
        .as_u64()
        .and_then(|b| u32::try_from(b).ok())
        .ok_or_else(|| format!("{at}: {bits} is not an f32 bit pattern"))?;
    number(f64::from(f32::from_bits(b)), at)
}

fn number(x: f64, at: &str) -> Result<Value, String> {
    Number::from_f64(x)
        .map(Value::Number)
        .ok_or_else(|| format!("{at}: {x} is not finite, and JSON numbers are"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn experiment_checkpoint_v1_floats_become_the_numbers_of_their_bits() {
        let x = 0.1f64 + 0.2;
        let y = -1.0e-300f64;
        let z = 0.1f32;
        let mut cp = serde_json::json!({
            "schema_version": 1,
            "geometry": [["tool", 0.1f64.to_bits()]],
            "averages": {
                "coarse": x.to_bits(), "fine": [null, y.to_bits()], "fine1_history": [null],
                "step_errors": [[3, x.to_bits(), null], [4, y.to_bits(), x.to_bits()]]
            },
            "rig": { "rig": "rapier", "lamp": true,
                     "f64_bits": { "q": [x.to_bits()] }, "f32_bits": { "v": [z.to_bits()] } }
        });
        upgrade(&mut cp).unwrap();
        let bits = |v: &Value| v.as_f64().unwrap().to_bits();
        assert_eq!(cp["schema_version"], 2);
        assert_eq!(bits(&cp["geometry"][0][1]), 0.1f64.to_bits());
        assert_eq!(bits(&cp["averages"]["coarse"]), x.to_bits());
        assert_eq!(cp["averages"]["fine"][0], Value::Null);
        assert_eq!(bits(&cp["averages"]["fine"][1]), y.to_bits());
        assert_eq!(bits(&cp["averages"]["step_errors"][1][1]), y.to_bits());
        assert_eq!(bits(&cp["averages"]["step_errors"][1][2]), x.to_bits());
        assert_eq!(cp["averages"]["step_errors"][0][2], Value::Null);
        assert_eq!(bits(&cp["rig"]["f64"]["q"][0]), x.to_bits());
        assert_eq!(bits(&cp["rig"]["f32"]["v"][0]), f64::from(z).to_bits());
        assert!(cp["rig"].get("f64_bits").is_none() && cp["rig"].get("f32_bits").is_none());
        // The text holds plain numbers, which read back to the same bits.
        let text = cp.to_string();
        assert!(text.contains("0.30000000000000004") && text.contains("0.10000000149011612"));
        let back: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(bits(&back["averages"]["coarse"]), x.to_bits());
    }

    #[test]
    fn experiment_checkpoint_v1_bad_floats_are_named() {
        for (cp, named) in [
            (
                serde_json::json!({"averages": {"fine": [1, "x"]}}),
                "averages.fine[1]",
            ),
            (
                serde_json::json!({"averages": {"coarse": f64::NAN.to_bits()}}),
                "averages.coarse",
            ),
            (
                serde_json::json!({"rig": {"f32_bits": {"v": [1, u64::MAX]}}}),
                "rig.f32_bits.v[1]",
            ),
            (
                serde_json::json!({"geometry": [["tool", -1]]}),
                "geometry[0][1]",
            ),
        ] {
            let mut cp = cp;
            let e = upgrade(&mut cp).unwrap_err();
            assert!(e.starts_with(named), "{named}: {e}");
        }
    }
}
