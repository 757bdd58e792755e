//! Ctrl-C during a run: the first one asks the run to stop after the current trial (the files
//! it wrote stay valid and the command exits with 2), the second one quits at once with 130.
//! SIGTERM (what Slurm sends at a time limit or on `scancel`) and SIGHUP do the same (ctrlc's
//! `termination` feature).

use crate::progress::Display;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the first Ctrl-C of `run`; the experiment checks it between trials. `figures` passes
/// it too, but installs no handler (Ctrl-C ends it at once, as it always has).
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Install the two-stage Ctrl-C handler of `run`; its message goes above the progress bars.
pub fn install(display: &Display) {
    let display = display.clone();
    ctrlc::set_handler(move || {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        let text = "interrupted: finishing the current trial and writing the files (Ctrl-C again to quit at once)";
        if display.has_bars() {
            display.message(text);
        } else {
            // A blank line first, as the log lines have always had it.
            eprintln!("\n{text}");
        }
    })
    .ok();
}
