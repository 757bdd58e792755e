//! The integration tests without real-time deadlines, in one binary (one link of rapier and
//! rerun instead of one per group): a group of tests per directory, each with its `mod.rs`. The
//! tests with real-time deadlines (the hardware backend against the controller emulator) are in
//! tests/realtime.rs.
//!
//! | module | what |
//! |---|---|
//! | `common` | helpers shared with tests/realtime.rs and the benches |
//! | `architecture` | the crate's shape: no import circle, the module map of `src/lib.rs` true |
//! | `camera` | placement, detection against the exact projection, reflexes, occlusion, Fig. 5, disturbances, PNG export |
//! | `experiment` | the experiment loop, scenario files, the `run` / `check` / `figures` commands, resume, SIGKILL at every write, a full disk, the order of writes and syncs, provenance, a policy of one's own, the floats of the state files, Slurm |
//! | `regression` | the error curves against `tests/reference/`, the paper's claims, the differential test of the learners |
//! | `robot` | the URDF, kinematics against rapier and the DH formula, servos, limits, geometry changes |
//! | `safety` | zones, the continuous motion check, the watchdog, the workspace, the target sampler |
//! | `viz` | a run saved to an `.rrd` and read back with Rerun's decoder |
//!
//! A group, a file or a test by its path: `cargo test --release --test tests camera::`,
//! `cargo test --release --test tests experiment::resume::`.

mod common;

mod architecture;
mod camera;
mod experiment;
mod regression;
mod robot;
mod safety;
mod viz;
