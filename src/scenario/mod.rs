//! Scenario files (TOML): which rig, which learner with which parameters (defaults = the paper),
//! how many trials, the seed, the cameras, the safety zones, and timed events (the paper's
//! +100 mm elongation at trial 3000, calibration drift, camera noise, reflexes, dimming).
//!
//! Every key is documented in `docs/scenarios.md`. Unknown keys and bad values are rejected
//! with the file, line and column of the key (from the TOML reader's spans).
//!
//! - [`Scenario`] (`spec.rs`): the keys, their defaults, reading and checking a file: the
//!   scenario as written.
//! - [`ResolvedScenario`] (`resolved.rs`): the scenario as it runs, every default filled in,
//!   made once by [`Scenario::resolve`]; the only kind the experiment takes.
//! - [`RigKind`] (`kind.rs`): which arm.
//! - [`LearnerSection`] (`learner.rs`): `[learner]`, the learner's configuration and
//!   [`OnRejected`], what a trial does with a refused command.
//! - [`PolicySection`], [`BroydenConfig`] (`policy.rs`): `[policy]`, a built-in policy that is
//!   not a learner (uncalibrated visual servoing), run instead of `[learner]`.
//! - [`Evaluation`], [`Figures`] (`evaluation.rs`): `[evaluation]`, the held-out measurement
//!   during a run; `[figures]`, the seeds of `visuomotor figures`.
//! - [`Event`] (`event.rs`): timed events on the trial or the learning-step clock ([`When`]).
//! - [`Sweep`], [`Grid`] (`sweep.rs`): several runs of one scenario (one key, a grid of keys,
//!   seeds).
//! - [`SweepPlan`] (`plan.rs`): the points of a sweep, their order and labels,
//!   [`Scenario::expand`], `sweep-plan.json`.
//! - [`MemoryEstimate`] (`budget.rs`): what a run needs of the machine, and whether this machine
//!   holds it (asked by the run, never on reading a file).
//! - [`ScenarioError`] (`error.rs`): what is wrong, where.
//! - [`key_location`] (`span.rs`): where a dotted key is written in the file.

mod budget;
mod error;
mod evaluation;
mod event;
mod kind;
mod learner;
mod plan;
mod policy;
mod resolved;
mod span;
mod spec;
mod sweep;

pub use budget::{MemoryEstimate, gib, physical_memory};
pub use error::{ScenarioError, ScenarioErrorKind};
pub use evaluation::{EVAL_EVERY, EVAL_SEED, EVAL_TARGETS, EVAL_TARGETS_MAX, Evaluation, Figures};
pub use event::{Clock, Event, Now, When};
pub use kind::RigKind;
pub use learner::{LearnerSection, OnRejected};
pub use plan::{PlanError, SweepPlan, SweepPoint, value_text};
pub use policy::{BroydenConfig, PolicySection};
pub use resolved::ResolvedScenario;
pub use span::{key_location, line_col};
pub use spec::Scenario;
pub use sweep::{Grid, Sweep};
