//! Signals during `run` (and `run --resume`). The first Ctrl-C (SIGINT), SIGTERM or SIGHUP asks
//! the run to stop after the current trial: it writes its checkpoint and files, and the command
//! exits with 2, the exit status of an interrupted run (`main.rs`). A repeated SIGTERM or SIGHUP
//! does nothing more than the first: a plain `scancel`, a preemption or the hard end of a time
//! limit signals every process of a Slurm job, so the run gets SIGTERM from Slurm and again from
//! the batch script that passes it on (docs/cluster.md), often within one trial (a hardware-rig
//! trial lasts seconds). Only a second Ctrl-C quits at once, with 130: the person at the
//! terminal insists, and the trials since the last checkpoint are lost.
//!
//! `signal-hook` tells the signals apart (the `ctrlc` crate, used before, could not: any second
//! signal quit at once). Its handler only queues the signal; a thread of ours reads the queue,
//! sets [`STOP`] and writes the message above the progress bars.

use crate::progress::Display;
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::Signals;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the first signal of `run`; the experiment checks it between trials. `figures` passes
/// it too, but installs no handler (Ctrl-C ends it at once, as it always has).
pub static STOP: AtomicBool = AtomicBool::new(false);

/// What a signal does, given the Ctrl-Cs before it and whether a stop is under way.
#[derive(Debug, PartialEq)]
enum Action {
    /// The first signal: stop after the current trial, saying so.
    Stop(&'static str),
    /// A stop is under way: say that the signal came, nothing more.
    Again(&'static str),
    /// The second Ctrl-C: quit at once with 130.
    Quit,
}

/// What `signal` does when `ctrl_cs` Ctrl-Cs (this one included) have come and `stopping`
/// says whether an earlier signal already asked the run to stop.
fn action(signal: i32, ctrl_cs: usize, stopping: bool) -> Action {
    match (signal, stopping) {
        (SIGINT, _) if ctrl_cs >= 2 => Action::Quit,
        (SIGINT, false) => Action::Stop(
            "interrupted: finishing the current trial and writing the files (Ctrl-C again to quit at once)",
        ),
        (SIGINT, true) => Action::Again(
            "Ctrl-C: still finishing the current trial (Ctrl-C again to quit at once)",
        ),
        (SIGTERM, false) => Action::Stop(
            "interrupted (SIGTERM): finishing the current trial and writing the files (Ctrl-C twice to quit at once)",
        ),
        (_, false) => Action::Stop(
            "interrupted (SIGHUP): finishing the current trial and writing the files (Ctrl-C twice to quit at once)",
        ),
        (SIGTERM, true) => Action::Again("SIGTERM again: still finishing the current trial"),
        (_, true) => Action::Again("SIGHUP again: still finishing the current trial"),
    }
}

/// Install the handler of `run` for SIGINT, SIGTERM and SIGHUP; its messages go above the
/// progress bars. If the handler cannot be installed the signals keep their default action
/// (the run ends at once), as with no handler at all.
pub fn install(display: &Display) {
    let Ok(mut signals) = Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    let display = display.clone();
    let listen = move || {
        let mut ctrl_cs = 0;
        for signal in signals.forever() {
            if signal == SIGINT {
                ctrl_cs += 1;
            }
            let stopping = STOP.swap(true, Ordering::SeqCst);
            match action(signal, ctrl_cs, stopping) {
                Action::Quit => std::process::exit(130),
                Action::Stop(text) if !display.has_bars() => {
                    // A blank line first, as the log lines have always had it.
                    eprintln!("\n{text}");
                }
                Action::Stop(text) | Action::Again(text) => display.message(text),
            }
        }
    };
    let _ = std::thread::Builder::new()
        .name("signals".into())
        .spawn(listen);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_second_ctrl_c_quits_at_once() {
        assert!(matches!(action(SIGTERM, 0, false), Action::Stop(_)));
        assert!(matches!(action(SIGTERM, 0, true), Action::Again(_)));
        assert!(matches!(action(SIGHUP, 0, true), Action::Again(_)));
        // A Ctrl-C after a SIGTERM is the first Ctrl-C: the stop goes on.
        assert!(matches!(action(SIGINT, 1, true), Action::Again(_)));
        assert!(matches!(action(SIGINT, 1, false), Action::Stop(_)));
        assert_eq!(action(SIGINT, 2, true), Action::Quit);
        // Any number of SIGTERMs after one Ctrl-C still do not quit.
        assert!(matches!(action(SIGTERM, 1, true), Action::Again(_)));
    }
}
