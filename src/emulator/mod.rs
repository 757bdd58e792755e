//! An emulator of the arm's controller (the paper's reprogrammed LSI-11 main controller) that
//! speaks the protocol of [`crate::hardware::protocol`] from the rapier arm: the one module that
//! joins the protocol and the simulator ([`crate::sim`]), so that `hardware` and `sim` never
//! depend on each other.
//!
//! It owns the clock: every `tick_period` it applies the command that answered the previous
//! feedback (or holds, if there was none), advances the rapier arm one 20 ms control cycle (one
//! servo update per physics step) and sends the next feedback frame to the host that said hello.
//! On its side it enforces the joint limits, a per-tick step limit and the command watchdog: a
//! missing or stale command holds the previous setpoint, `max_lost_cycles` in a row stop the arm
//! at its measured position with a latched fault until the host sends a reset.
//!
//! Fault injection ([`FaultConfig`]) drops, delays, reorders or corrupts datagrams at given rates,
//! freezes the feedback or presses the e-stop at given times. Its random draws come from a
//! ChaCha8 RNG seeded from the configuration.
//!
//! The tick period is wall time and can be shorter than the 20 ms control cycle (tests run the
//! emulator ten times faster than real time); the arm always advances 20 ms of simulated time
//! per tick.
//!
//! - `config`, `faults`: [`EmulatorConfig`] and its `[faults]` table [`FaultConfig`].
//! - `controller`: the [`Emulator`]'s state, how it is built, its latched faults, its status.
//! - `session`: hello, bye and the commands of the host that said hello.
//! - `tick`: one tick (command or hold, watchdog, arm cycle, feedback).
//! - `misbehave`, `repair`: rules broken on purpose ([`Misbehaviour`]) for the conformance
//!   suite, and the lenient decoding some of them need.
//! - `injection`: fault injection on the datagrams (what it did: [`InjectedFaults`]).
//! - `serve`, `handle`: the clock loop and the in-process [`EmulatorHandle`].
//! - `status`: [`EmulatorCounts`] (what the emulator counts, kept as one value, fault
//!   injection's [`InjectedFaults`] among them), [`EmulatorStatus`] (the counts and the state
//!   after a tick), [`TickRecord`], [`EmulatorReport`]; `error`: [`EmulatorError`].

mod config;
mod controller;
mod error;
mod faults;
mod handle;
mod injection;
mod misbehave;
mod repair;
mod serve;
mod session;
mod status;
mod tick;

pub use config::EmulatorConfig;
pub use controller::Emulator;
pub use error::EmulatorError;
pub use faults::{FaultConfig, FaultDirection};
pub use handle::EmulatorHandle;
pub use misbehave::Misbehaviour;
pub use status::{EmulatorCounts, EmulatorReport, EmulatorStatus, InjectedFaults, TickRecord};
