//! Test-only: a hook that kills the process with SIGKILL at a chosen write of the run's files,
//! so that the tests can show that a run killed anywhere resumes to the files of an
//! uninterrupted run (tests/experiment/faults.rs). Not for users, and not in the user docs.
//!
//! `VISUOMOTOR_FAULT=<when>:<file>:<n>` kills the process at the `n`-th (1-based) time, in
//! this process, that `<when>` happens to a file named `<file>` (the file name alone: the run's
//! and the oracle pass's `checkpoint.json` count together):
//!
//! | `<when>` | where |
//! |---|---|
//! | `before-rename` | an atomic replacement ([`super::write_atomic`]: `checkpoint.json`, `summary.json`, `learner_state.json`, a resume's cut-back of `trials.csv`, ...), its temporary file written and synced, not yet renamed |
//! | `after-rename` | the same, renamed, its folder not yet synced |
//! | `before-append` | an as-you-go row (`trials.csv`, `eval.csv`) about to be written |
//! | `after-append` | the row written and flushed, not synced (a checkpoint syncs it) |
//!
//! The variable is read once, at the first write point; unset, each write point costs one
//! load of a [`OnceLock`]. A value that is not of this form is an error at the first write
//! point (the write fails naming its file and the variable), so that a typo cannot pass for
//! a fault that never came. The process kills itself with `kill -KILL <pid>` (no unsafe code,
//! no new dependency) and waits for the signal; without a `kill` command it aborts (SIGABRT,
//! which likewise writes nothing more).

use std::path::Path;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The environment variable of the hook.
pub const FAULT_VAR: &str = "VISUOMOTOR_FAULT";

/// A write point (see the module's doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum When {
    BeforeRename,
    AfterRename,
    BeforeAppend,
    AfterAppend,
}

impl When {
    const ALL: [(When, &'static str); 4] = [
        (When::BeforeRename, "before-rename"),
        (When::AfterRename, "after-rename"),
        (When::BeforeAppend, "before-append"),
        (When::AfterAppend, "after-append"),
    ];
}

/// The fault asked for: at the `n`-th `when` of a file named `file`.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Fault {
    when: When,
    file: String,
    n: usize,
}

/// `<when>:<file>:<n>`, or why not.
fn parse(text: &str) -> Result<Fault, String> {
    let bad = |why: &str| {
        format!(
            "{FAULT_VAR}={text:?} (a test-only hook): {why}; expected <when>:<file>:<n>, \
             <when> one of {}",
            When::ALL.map(|(_, name)| name).join(", ")
        )
    };
    let (when, rest) = text.split_once(':').ok_or_else(|| bad("no `:`"))?;
    let (file, n) = rest.rsplit_once(':').ok_or_else(|| bad("no `:<n>`"))?;
    let when = When::ALL
        .iter()
        .find(|(_, name)| *name == when)
        .map(|(w, _)| *w)
        .ok_or_else(|| bad(&format!("unknown <when> `{when}`")))?;
    if file.is_empty() || file.contains('/') {
        return Err(bad("<file> is a file name (no folder)"));
    }
    let n = n
        .parse::<usize>()
        .ok()
        .filter(|&n| n >= 1)
        .ok_or_else(|| bad(&format!("<n> `{n}` is not a count from 1")))?;
    Ok(Fault {
        when,
        file: file.to_string(),
        n,
    })
}

/// The fault of this process's environment: None if unset, an error if malformed.
static FAULT: OnceLock<Result<Option<Fault>, String>> = OnceLock::new();

/// How many times the fault's write point has been reached so far.
static SEEN: AtomicUsize = AtomicUsize::new(0);

/// The write point `when` of the file at `path`: kills the process if it is the fault asked
/// for by [`FAULT_VAR`]; an error (naming the variable) if its value is malformed; else
/// nothing.
pub fn at(when: When, path: &Path) -> std::io::Result<()> {
    let fault = FAULT.get_or_init(|| {
        std::env::var(FAULT_VAR)
            .ok()
            .map(|text| parse(&text))
            .transpose()
    });
    let fault = match fault {
        Ok(None) => return Ok(()),
        Ok(Some(f)) => f,
        Err(why) => {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                why.clone(),
            ));
        }
    };
    if fault.when == when
        && path.file_name().is_some_and(|n| *n == *fault.file)
        && SEEN.fetch_add(1, Ordering::SeqCst) + 1 == fault.n
    {
        kill_self();
    }
    Ok(())
}

/// SIGKILL to this process (nothing more is written: no destructor, no flush), by the `kill`
/// command; abort if that is impossible.
fn kill_self() -> ! {
    let pid = std::process::id().to_string();
    let sent = std::process::Command::new("kill")
        .args(["-KILL", &pid])
        .status()
        .is_ok_and(|s| s.success());
    if sent {
        // The signal is on its way; it ends the process within this wait.
        std::thread::sleep(std::time::Duration::from_secs(30));
    }
    std::process::abort()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn experiment_fault_spec_is_read_or_refused_naming_the_variable() {
        assert_eq!(
            parse("after-append:trials.csv:17"),
            Ok(Fault {
                when: When::AfterAppend,
                file: "trials.csv".into(),
                n: 17
            })
        );
        assert_eq!(
            parse("before-rename:checkpoint.json:1").map(|f| f.when),
            Ok(When::BeforeRename)
        );
        for (bad, why) in [
            ("", "no `:`"),
            ("after-append:trials.csv", "no `:<n>`"),
            ("during:trials.csv:1", "unknown <when> `during`"),
            ("after-append:trials.csv:0", "<n> `0` is not a count from 1"),
            ("after-append:trials.csv:x", "<n> `x`"),
            ("after-rename:oracle/checkpoint.json:1", "a file name"),
        ] {
            let e = parse(bad).unwrap_err();
            assert!(e.contains(why) && e.contains(FAULT_VAR), "{bad}: {e}");
        }
    }
}
