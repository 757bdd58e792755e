//! [`ResolvedScenario`]: the scenario as it runs, every default filled in, produced once by
//! [`Scenario::resolve`]. Only this type reaches the experiment (`experiment::Run::new`), so a
//! run never resolves again and a resumed run compares resolved values, not TOML text.

use super::spec::Scenario;
use serde::Serialize;
use std::ops::Deref;

/// A [`Scenario`] with every default filled in, including the ones that derive from the
/// scenario itself (the learner's initial boxes, from the cameras and the sampler).
///
/// It reads as a `Scenario` (it derefs to one) but cannot be changed: a change to the cameras
/// or the sampler after resolving would leave the derived defaults stale. Change the
/// `Scenario`, then [`Scenario::resolve`] again.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct ResolvedScenario(Scenario);

impl Deref for ResolvedScenario {
    type Target = Scenario;
    fn deref(&self) -> &Scenario {
        &self.0
    }
}

impl ResolvedScenario {
    /// The scenario as written out: `scenario.toml` of a run, `visuomotor check`'s output, the
    /// scenario held in `checkpoint.json`.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(&self.0)
            .unwrap_or_else(|e| format!("# could not serialise the scenario: {e}\n"))
    }

    /// The scenario behind it (every default filled in).
    pub fn scenario(&self) -> &Scenario {
        &self.0
    }
}

impl Scenario {
    /// The scenario as it is run: the defaults that derive from the scenario itself filled in.
    /// The learner's initial boxes (section IV-A-1) that the file does not give: `w` in the
    /// cameras' images (`[0, width]` × `[0, height]` for each), `θ` in the target sampler's
    /// joint ranges (the paper: initialised "by a similar procedure", at random over the arm's
    /// working range). Values the file gives stay, so resolving is idempotent. (Not done on
    /// reading, so that a sweep over the cameras or the sampler derives per point.)
    pub fn resolve(&self) -> ResolvedScenario {
        let mut s = self.clone();
        let images = s
            .cameras
            .cameras
            .each_ref()
            .map(|c| (f64::from(c.width), f64::from(c.height)));
        s.learner
            .config
            .init_mut()
            .derive_missing(images, &s.sampler.joint_ranges);
        ResolvedScenario(s)
    }
}
