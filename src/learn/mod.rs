//! Self-organising networks of local linear maps for visuo-motor control: the neural gas and the
//! extended self-organising feature map of Walter & Schulten (1993), sections II-A and II-B.
//!
//! The module depends on nothing else of this crate: 4-D image coordinates (two cameras, pixels)
//! go in, 3 joint angles (rad) come out.
//!
//! # One trial (section II, "split brain" loop of section III-C)
//!
//! ```
//! use visuomotor::learn::{self, Learner, LearnerConfig, TrialData};
//! use nalgebra::{Vector3, Vector4};
//! # fn observe(theta: &Vector3<f64>) -> Vector4<f64> { Vector4::new(280.0 + 90.0 * theta.x,
//! #     240.0 + 80.0 * theta.y, 280.0 - 70.0 * theta.z, 240.0 + 60.0 * theta.x) }
//! let mut net = learn::build(&LearnerConfig::default(), 7)?;
//! let u_target = Vector4::new(300.0, 250.0, 270.0, 230.0);
//! let recall = net.recall(&u_target)?;          // ranking (2) / winner (11), once per trial
//! let theta0 = net.coarse(&recall);              // coarse move (16)-(17)
//! let v0 = observe(&theta0);                     // camera sees the end effector
//! let theta1 = net.fine(&recall, &theta0, &v0)?; // fine move (18), n = 1
//! let v1 = observe(&theta1);
//! let outcome = net.learn(&recall, &TrialData { theta0, v0, theta1, v1 })?; // (3)-(10)
//! assert_eq!(net.steps(), 1);
//! # let _ = outcome; Ok::<(), learn::LearnError>(())
//! ```
//!
//! More fine moves (18) for the error curves of Figs. 7 and 10 are further `fine` calls with the
//! same recall, before `learn`. A [`Recall`] is a snapshot: after `learn` it is stale and `fine`
//! and `learn` reject it ([`LearnError::StaleRecall`]).
//!
//! # Order of the updates inside one learning step
//!
//! For every unit of the output neighbourhood: `ΔA` of (9) with the old `A`; `A += ε' g' ΔA`
//! (5); then `Δθ` of (10) with the **updated** `A` and the old `w`; `θ += ε' g' Δθ` (4). Then, for
//! every unit of the input neighbourhood, `w += ε g (u - w)` (3). The same for the SOM with
//! (12)-(14). All units use the ranking made before any update (at recall time), and the
//! parameters `p(t)` of the step count `t` at recall time; `t` is then incremented. A unit's
//! updates read and write only that unit, so the neural gas does both sides per rank in one
//! pass (output, then input, for each unit), which gives the same values.
//!
//! # Truncation
//!
//! Units whose weight (`g`, `g'`, `g_mix`, `h`, `h'`, `h_mix`) is below the configured `cutoff`
//! (default 1e-6, relative to the winner's 1) are skipped; for the neural gas only those ranks
//! are sorted (a counting sort into buckets, then an insertion sort of the buckets that hold
//! the first `K`; see `rank::rank_closest`). `cutoff = 0` is the exact
//! untruncated algorithm; the tests bound the difference.
//!
//! # Robustness
//!
//! Non-finite inputs, inputs above [`INPUT_LIMIT`] and invalid configurations are rejected with a
//! typed [`LearnError`] before anything changes. The Widrow-Hoff step (9) divides by `‖Δv‖²`:
//! when `‖Δv‖ < min_dv_px` (default 0.5 pixel, the lamp detector's quantisation step) the
//! Jacobian update is skipped (in both output-learning schemes), (3) and (10) still apply, and
//! [`LearnOutcome::jacobian`] reports it.
//!
//! # A learner of one's own
//!
//! [`Learner`] is the extension point: its documentation says what a learner must do (the calls
//! of a trial in order, the invariants, determinism, the saved state) and how to run one through
//! the experiment; `examples/own_learner.rs` is a worked one, compared with the neural gas.

mod build;
mod check;
mod config;
mod error;
mod init;
mod learner;
mod legacy;
mod limits;
mod nearest_table;
mod neural_gas;
mod outcome;
mod rank;
mod recall;
mod schedule;
mod som;
mod state;
pub mod synthetic;
mod trial;
mod unit;
mod weights;

#[cfg(test)]
mod tests;

pub use build::{build, from_state};
pub use check::{check_finite, check_recall, check_trial};
pub use config::{
    ExtendedSomConfig, LearnerConfig, NearestTableConfig, NeuralGasConfig, OutputLearning, PAPER_N,
};
pub use error::LearnError;
pub use init::{FALLBACK_INPUT_BOX, FALLBACK_OUTPUT_BOX, InitRanges};
pub use learner::Learner;
pub use limits::{ARC_MINUTE, INPUT_LIMIT, MIN_DV_FLOOR};
pub use nearest_table::NearestTable;
pub use neural_gas::NeuralGas;
pub use outcome::{JacobianUpdate, LearnOutcome};
pub use recall::Recall;
pub use schedule::{Schedule, StepParams};
pub use som::ExtendedSom;
pub use state::{LearnerState, STATE_FORMAT_OLDEST, STATE_FORMAT_VERSION, UnitRecord};
pub use trial::TrialData;
pub use unit::Unit;
pub use weights::{lattice_weight, rank_weight};
