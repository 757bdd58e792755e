//! Ctrl-C during a run: the first one asks the run to stop after the current trial (the files
//! it wrote stay valid and the command exits with 2), the second one quits at once with 130.

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the first Ctrl-C of `run`; the experiment checks it between trials. `figures` passes
/// it too, but installs no handler (Ctrl-C ends it at once, as it always has).
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Install the two-stage Ctrl-C handler of `run`.
pub fn install() {
    ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: finishing the current trial and writing the files (Ctrl-C again to quit at once)");
    })
    .ok();
}
