//! A simulated rig's state between trials, for a run's checkpoint (`checkpoint.json`, see
//! `crate::experiment` and docs/scenarios.md `checkpoint_every`): every number as its bit
//! pattern, so that a restored rig goes on exactly where the saved one was.

use crate::rig::RigError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The state of a rig: named vectors of `f64` and `f32` values, each stored as its bit pattern
/// (`to_bits`: JSON parsers need not read 17-digit decimals back exactly, integers they do).
/// Which names a rig writes is its own affair ([`crate::rig::Rig::save_state`]); the geometry
/// changes are not part of it (the run rebuilds the rig with them).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigState {
    /// The rig's name ([`crate::rig::Rig::name`]): a state restores only the same kind of rig.
    pub rig: String,
    /// Whether the lamp is on.
    pub lamp: bool,
    /// `f64` vectors by name, as `f64::to_bits`.
    #[serde(default)]
    pub f64_bits: BTreeMap<String, Vec<u64>>,
    /// `f32` vectors by name, as `f32::to_bits`.
    #[serde(default)]
    pub f32_bits: BTreeMap<String, Vec<u32>>,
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
        self.f64_bits
            .insert(name.into(), v.iter().map(|x| x.to_bits()).collect());
    }

    /// Store the `f32` values `v` under `name`.
    pub fn put_f32(&mut self, name: &str, v: &[f32]) {
        self.f32_bits
            .insert(name.into(), v.iter().map(|x| x.to_bits()).collect());
    }

    /// The `n` `f64` values stored under `name`.
    pub fn get(&self, name: &str, n: usize) -> Result<Vec<f64>, RigError> {
        let v = self.f64_bits.get(name).ok_or_else(|| missing(name))?;
        check_len(name, v.len(), n)?;
        Ok(v.iter().map(|b| f64::from_bits(*b)).collect())
    }

    /// The `n` `f32` values stored under `name`.
    pub fn get_f32(&self, name: &str, n: usize) -> Result<Vec<f32>, RigError> {
        let v = self.f32_bits.get(name).ok_or_else(|| missing(name))?;
        check_len(name, v.len(), n)?;
        Ok(v.iter().map(|b| f32::from_bits(*b)).collect())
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
