//! The order of a run's writes, syncs and renames, read from its system calls (issue 26, "crash
//! safety"): a checkpoint names the lengths of `trials.csv` and `eval.csv`, so their bytes must
//! be on the disk (`fdatasync`) before it is renamed into place; a rename is durable only once
//! its folder is synced; a file renamed into place must have been synced before. Without these,
//! a power loss or a node crash (no SIGKILL shows it: the page cache survives a killed process)
//! can leave a checkpoint that names more bytes than reached the disk, and `--resume` refuses.
//!
//! The run and a resumed run (whose cut-back of the as-you-go files is a rename too) are traced
//! with `strace -f -y -e trace=write,fsync,fdatasync,rename,renameat,renameat2,unlink,unlinkat`
//! (a run started again in the folder of a finished one, too: it removes the former
//! checkpoint); without strace
//! the test says it is skipped, except under CI (`CI=true`), where it fails.
//! `tools/strace-writes.sh` prints the same trace, condensed, for a person to read.

use crate::common::{self, bin, scenario_at};
use std::path::{Path, PathBuf};
use std::process::Command;
use visuomotor::experiment::output::Averages;
use visuomotor::experiment::{OnTrial, Run, TrialRecord};

/// One traced system call on a path.
#[derive(Debug, Clone, PartialEq)]
enum Call {
    Write(PathBuf),
    Sync(PathBuf),
    Rename(PathBuf, PathBuf),
    Remove(PathBuf),
}

/// The calls of an `strace -f -y` output, in order (a call split by another thread's is taken
/// at its start; `resumed` halves, signals, exits and failed calls are left out).
fn parse_trace(text: &str) -> Vec<Call> {
    let mut calls = Vec::new();
    for line in text.lines() {
        // `[pid] ` first with -f (and -o): digits and a space.
        let rest = line.trim_start_matches(|c: char| c.is_ascii_digit()).trim();
        let Some((name, args)) = rest.split_once('(') else {
            continue;
        };
        // A call that failed did nothing (the removal of a checkpoint that is not there).
        if args.contains(") = -1 ") {
            continue;
        }
        // The path of the first argument, a file descriptor shown as `3</a/b>` by -y.
        let fd_path = || {
            let open = args.find('<')?;
            let close = args[open..].find('>')? + open;
            Some(PathBuf::from(&args[open + 1..close]))
        };
        // The first two quoted strings (rename's old and new path).
        let quoted = || {
            let mut parts = args.split('"');
            parts.next()?;
            let a = parts.next()?;
            parts.next()?;
            let b = parts.next()?;
            Some((PathBuf::from(a), PathBuf::from(b)))
        };
        let call = match name {
            "write" => fd_path().map(Call::Write),
            "fsync" | "fdatasync" => fd_path().map(Call::Sync),
            "rename" | "renameat" | "renameat2" => quoted().map(|(a, b)| Call::Rename(a, b)),
            "unlink" | "unlinkat" => args
                .split('"')
                .nth(1)
                .map(|p| Call::Remove(PathBuf::from(p))),
            _ => None,
        };
        calls.extend(call);
    }
    calls
}

/// The files written as the run goes, whose length a checkpoint names.
const AS_YOU_GO: [&str; 2] = ["trials.csv", "eval.csv"];

/// What is wrong with the order of `calls` for the files under `root`, one line each: a
/// checkpoint renamed into place while an as-you-go file of its folder had bytes written since
/// its last sync; a file renamed into place without a sync of its last written bytes; a rename
/// (or the removal of a former run's checkpoint) not followed by a sync of its folder before
/// the next write or rename; a former run's checkpoint removed after `trials.csv` was started
/// afresh beside it (a kill between the two leaves a checkpoint that names the old rows).
fn order_problems(calls: &[Call], root: &Path) -> Vec<String> {
    let mine = |p: &Path| p.starts_with(root);
    let short = |p: &Path| match p.strip_prefix(root) {
        Ok(r) if r.as_os_str().is_empty() => "the run folder".to_string(),
        Ok(r) => r.display().to_string(),
        Err(_) => p.display().to_string(),
    };
    // Whether the file has bytes written since its last sync.
    let mut dirty: std::collections::BTreeMap<PathBuf, bool> = Default::default();
    let mut problems = Vec::new();
    // A rename whose folder is not synced yet: (its index, the folder).
    let mut pending: Option<(usize, PathBuf)> = None;
    for (i, call) in calls.iter().enumerate() {
        match call {
            Call::Write(p) if mine(p) => {
                if let Some((at, dir)) = pending.take() {
                    problems.push(format!(
                        "call {at}: rename into {} not followed by a sync of the folder before \
                         the write of {}",
                        short(&dir),
                        short(p)
                    ));
                }
                dirty.insert(p.clone(), true);
            }
            Call::Sync(p) if mine(p) => {
                dirty.insert(p.clone(), false);
                if pending.as_ref().is_some_and(|(_, dir)| dir == p) {
                    pending = None;
                }
            }
            Call::Remove(p) if mine(p) && p.ends_with("checkpoint.json") => {
                let dir = p.parent().unwrap().to_path_buf();
                if dirty.contains_key(&dir.join("trials.csv")) {
                    problems.push(format!(
                        "call {i}: {} of a former run removed after {} was started afresh",
                        short(p),
                        short(&dir.join("trials.csv"))
                    ));
                }
                if let Some((at, d)) = pending.replace((i, dir)) {
                    problems.push(format!(
                        "call {at}: rename into {} not followed by a sync of the folder before \
                         a removal",
                        short(&d)
                    ));
                }
            }
            Call::Rename(from, to) if mine(to) => {
                if let Some((at, dir)) = pending.take() {
                    problems.push(format!(
                        "call {at}: rename into {} not followed by a sync of the folder before \
                         the rename of {}",
                        short(&dir),
                        short(to)
                    ));
                }
                if dirty.get(from) == Some(&true) {
                    problems.push(format!(
                        "call {i}: {} renamed to {} with bytes written since its last sync",
                        short(from),
                        short(to)
                    ));
                }
                let dir = to.parent().unwrap().to_path_buf();
                if to.file_name().is_some_and(|n| n == "checkpoint.json") {
                    for f in AS_YOU_GO {
                        if dirty.get(&dir.join(f)) == Some(&true) {
                            problems.push(format!(
                                "call {i}: {} renamed into place while {} had bytes written \
                                 since its last sync",
                                short(to),
                                short(&dir.join(f))
                            ));
                        }
                    }
                }
                // The file now at `to` is the one written as `from`.
                let was = dirty.remove(from).unwrap_or(false);
                dirty.insert(to.clone(), was);
                pending = Some((i, dir));
            }
            _ => {}
        }
    }
    if let Some((at, dir)) = pending {
        problems.push(format!(
            "call {at}: rename into {} not followed by a sync of the folder before the end",
            short(&dir)
        ));
    }
    problems
}

/// Whether strace can trace here; if not, the test is skipped (said on stderr), except under
/// CI (`CI=true`), where it fails.
fn strace_or_skip(test: &str) -> bool {
    let why = match Command::new("strace")
        .args(["-qq", "-e", "trace=none", "true"])
        .output()
    {
        Ok(o) if o.status.success() => return true,
        Ok(o) => format!(
            "strace cannot trace here: {}",
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Err(e) => format!("strace is not there ({e})"),
    };
    assert_ne!(
        std::env::var("CI").as_deref(),
        Ok("true"),
        "{test}: CI=true but {why}"
    );
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "SKIPPED {test}: {why}");
    false
}

/// `visuomotor ARGS --quiet` under strace: its calls.
fn traced(dir: &Path, name: &str, args: &[&std::ffi::OsStr]) -> Vec<Call> {
    let log = dir.join(format!("{name}.strace"));
    let o = Command::new("strace")
        .args(["-f", "-y", "-qq", "-e"])
        .arg("trace=write,fsync,fdatasync,rename,renameat,renameat2,unlink,unlinkat")
        .arg("-o")
        .arg(&log)
        .arg(bin().get_program())
        .args(args)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    parse_trace(&std::fs::read_to_string(&log).unwrap())
}

/// Kinematic, with the oracle, an evaluation, a segment change and snapshots (a folder of its
/// own), a checkpoint every 10 trials.
const SCENARIO: &str = "name = \"order\"\ntrials = 30\nrig = \"kinematic\"\nseed = 5\n\
    oracle = true\ncheckpoint_every = 10\nsnapshots = [0, 30]\n\
    [evaluation]\nevery = 10\ntargets = 3\nseed = 3\n[learner]\nunits = 20\n\
    [[events]]\nkind = \"segment\"\nat_trial = 15\nsegment = \"forearm\"\ndelta_mm = 30\n";

#[test]
fn the_files_a_checkpoint_names_are_synced_before_it_and_every_rename_is_followed_by_a_sync_of_its_folder()
 {
    let test = "experiment::write_order";
    if !strace_or_skip(test) {
        return;
    }
    let dir = common::scratch("visuomotor-order", "")
        .canonicalize()
        .unwrap();
    let p = dir.join("o.toml");
    std::fs::write(&p, SCENARIO).unwrap();
    // A whole run.
    let whole = dir.join("whole");
    let calls = traced(
        &dir,
        "run",
        &[
            "run".as_ref(),
            p.as_os_str(),
            "--out".as_ref(),
            whole.as_os_str(),
        ],
    );
    let renames = |calls: &[Call], name: &str| {
        calls
            .iter()
            .filter(|c| matches!(c, Call::Rename(_, to) if to.ends_with(name)))
            .count()
    };
    // Both passes' checkpoints: every 10 trials but the last, and at the end.
    assert_eq!(renames(&calls, "checkpoint.json"), 6, "{calls:?}");
    let mut problems = order_problems(&calls, &whole);
    // The same run again in the same folder: the former run's checkpoint is removed first.
    let calls = traced(
        &dir,
        "again",
        &[
            "run".as_ref(),
            p.as_os_str(),
            "--out".as_ref(),
            whole.as_os_str(),
        ],
    );
    assert!(
        calls.contains(&Call::Remove(whole.join("checkpoint.json"))),
        "{calls:?}"
    );
    problems.extend(
        order_problems(&calls, &whole)
            .into_iter()
            .map(|p| format!("again: {p}")),
    );
    // A resumed run: from the checkpoint after trial 10 of a run that went on to its end, so
    // that the resume cuts trials.csv and eval.csv back (a rename each) before going on.
    let part = dir.join("part");
    let kept = dir.join("checkpoint-10.json");
    let scn = scenario_at(SCENARIO, &p);
    let mut obs = OnTrial(|r: &TrialRecord, _: &Averages| {
        if r.trial == 11 {
            std::fs::copy(part.join("checkpoint.json"), &kept).unwrap();
        }
    });
    Run::new(&scn.resolve())
        .out(&part)
        .observe(&mut obs)
        .start()
        .unwrap();
    std::fs::copy(&kept, part.join("checkpoint.json")).unwrap();
    let calls = traced(
        &dir,
        "resume",
        &["run".as_ref(), "--resume".as_ref(), part.as_os_str()],
    );
    assert_eq!(renames(&calls, "trials.csv"), 1, "the cut-back: {calls:?}");
    problems.extend(
        order_problems(&calls, &part)
            .into_iter()
            .map(|p| format!("resumed: {p}")),
    );
    assert!(
        problems.is_empty(),
        "{} problems in the order of writes, syncs and renames (traces in {}):\n{}",
        problems.len(),
        dir.display(),
        problems.join("\n")
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_order_check_finds_an_unsynced_file_and_an_unsynced_folder() {
    // The checker itself, on a made-up trace: it must not pass an order that loses data.
    let root = Path::new("/r");
    let w = |p: &str| Call::Write(root.join(p));
    let s = |p: &str| Call::Sync(root.join(p));
    let r = |a: &str, b: &str| Call::Rename(root.join(a), root.join(b));
    let good = vec![
        w("trials.csv"),
        s("trials.csv"),
        w("checkpoint.json.tmp"),
        s("checkpoint.json.tmp"),
        r("checkpoint.json.tmp", "checkpoint.json"),
        Call::Sync(root.to_path_buf()),
        w("trials.csv"),
    ];
    assert_eq!(order_problems(&good, root), Vec::<String>::new());
    let mut bad = good.clone();
    bad.remove(1);
    let p = order_problems(&bad, root);
    assert!(
        p.len() == 1 && p[0].contains("while trials.csv had bytes written"),
        "{p:?}"
    );
    let mut bad = good.clone();
    bad.remove(5);
    let p = order_problems(&bad, root);
    assert!(
        p.len() == 1 && p[0].contains("not followed by a sync of the folder"),
        "{p:?}"
    );
    let mut bad = good.clone();
    bad.remove(3);
    let p = order_problems(&bad, root);
    assert!(
        p.len() == 1 && p[0].contains("checkpoint.json.tmp renamed to checkpoint.json with bytes"),
        "{p:?}"
    );
    let again = vec![
        w("trials.csv"),
        Call::Remove(root.join("checkpoint.json")),
        Call::Sync(root.to_path_buf()),
    ];
    let p = order_problems(&again, root);
    assert!(
        p.len() == 1 && p[0].contains("removed after trials.csv was started afresh"),
        "{p:?}"
    );
    assert_eq!(order_problems(&again[1..], root), Vec::<String>::new());
    // The parser, on strace's own lines.
    let text = "12 write(3</r/trials.csv>, \"1,ok\"..., 99) = 99\n\
        12 fdatasync(3</r/trials.csv>) = 0\n\
        13 write(5</r/eval.csv>, \"x\", 1 <unfinished ...>\n\
        12 rename(\"/r/a.tmp\", \"/r/a\") = 0\n\
        13 <... write resumed>) = 1\n\
        12 renameat2(AT_FDCWD, \"/r/b.tmp\", AT_FDCWD, \"/r/b\", 0) = 0\n\
        12 fsync(4</r>) = 0\n\
        12 unlinkat(AT_FDCWD, \"/r/checkpoint.json\", 0) = 0\n\
        12 unlink(\"/r/x\") = -1 ENOENT (No such file or directory)\n\
        12 --- SIGCHLD {si_signo=SIGCHLD} ---\n";
    assert_eq!(
        parse_trace(text),
        vec![
            w("trials.csv"),
            s("trials.csv"),
            w("eval.csv"),
            r("a.tmp", "a"),
            r("b.tmp", "b"),
            Call::Sync(root.to_path_buf()),
            Call::Remove(root.join("checkpoint.json")),
        ]
    );
}
