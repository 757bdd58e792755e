//! The SIGKILL suite (issue 26): a run killed with SIGKILL at every write point that matters
//! and at 20 seeded random ones, on the kinematic and on the rapier rig, with an
//! `[evaluation]`, an elongation of the forearm and the oracle pass, resumed after each kill
//! (`visuomotor run --resume`; started again, as its user would, when it was killed before its
//! first checkpoint), ends with the files of the uninterrupted run: every file byte for byte
//! (`trials.csv`, `eval.csv`, `learner_state.json`, the snapshots, the oracle's), `summary.json`
//! and `checkpoint.json` but for their wall time; only `provenance.json` (times, commands, the
//! resumptions) differs.
//!
//! The kills come from the binary's test-only hook (`VISUOMOTOR_FAULT=<when>:<file>:<n>`,
//! src/experiment/output/fault.rs): the process SIGKILLs itself just before or just after the
//! `n`-th rename of an atomically replaced file or the `n`-th append of an as-you-go row. A
//! chain of processes runs one folder to its end, each killed at the next fault; a fault the
//! run ends before (it asked for a write the rest of the run does not make) ends the chain,
//! whose folder is then compared, and the fault is tried again on a new chain from scratch,
//! where it must come (else the test is wrong and fails).

use crate::common::{self, bin};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};

/// Every file under `dir` (its path relative to `dir`), sorted.
fn file_list(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// A JSON file without its `wall_time_s`.
fn without_wall_time(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["wall_time_s"] = serde_json::Value::Null;
    v
}

/// The two run folders hold the same files, and each file the same bytes: but
/// `provenance.json` (times, the command line, the resumptions), and `summary.json` and
/// `checkpoint.json` but for their `wall_time_s`.
pub(super) fn assert_same_files(whole: &Path, other: &Path) {
    let names = file_list(whole);
    assert_eq!(
        names,
        file_list(other),
        "the files of {} and {}",
        whole.display(),
        other.display()
    );
    for name in &names {
        let (a, b) = (whole.join(name), other.join(name));
        match name.file_name().unwrap().to_str().unwrap() {
            "provenance.json" => {}
            "summary.json" | "checkpoint.json" => assert_eq!(
                without_wall_time(&a),
                without_wall_time(&b),
                "{} but for its wall time",
                b.display()
            ),
            _ => {
                let (x, y) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
                if x != y {
                    let (x, y) = (String::from_utf8_lossy(&x), String::from_utf8_lossy(&y));
                    let line = x
                        .lines()
                        .zip(y.lines())
                        .position(|(p, q)| p != q)
                        .unwrap_or(x.lines().count().min(y.lines().count()));
                    panic!(
                        "{} differs from {} first at line {}: {:?} against {:?}",
                        b.display(),
                        a.display(),
                        line + 1,
                        y.lines().nth(line),
                        x.lines().nth(line)
                    );
                }
            }
        }
    }
}

/// How one process of a chain ended.
#[derive(Debug, PartialEq)]
enum End {
    Killed,
    Finished,
}

/// One process on the folder `dir`: `visuomotor run --resume DIR` if it holds a checkpoint,
/// else `visuomotor run SCN --out DIR` (a run killed before its first checkpoint is started
/// again); killed at `fault` if given.
fn process(scn: &Path, dir: &Path, fault: Option<&str>) -> End {
    let mut c = bin();
    if dir.join("checkpoint.json").exists() {
        c.args(["run".as_ref(), "--resume".as_ref(), dir.as_os_str()]);
    } else {
        c.args([
            "run".as_ref(),
            scn.as_os_str(),
            "--out".as_ref(),
            dir.as_os_str(),
        ]);
    }
    c.arg("--quiet");
    match fault {
        Some(f) => c.env("VISUOMOTOR_FAULT", f),
        None => c.env_remove("VISUOMOTOR_FAULT"),
    };
    let o = c.output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    if o.status.signal() == Some(9) {
        End::Killed
    } else {
        assert!(
            o.status.success(),
            "{} at fault {fault:?}: {:?}: {text}",
            dir.display(),
            o.status
        );
        End::Finished
    }
}

/// The trials done at the checkpoints of `dir` (the run's, the oracle's), for the log.
fn checkpoints(dir: &Path) -> String {
    let trial = |d: PathBuf| {
        std::fs::read_to_string(d.join("checkpoint.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .map_or("-".to_string(), |v| {
                format!(
                    "{}{}",
                    v["trial"],
                    if v["finished"] == true { " done" } else { "" }
                )
            })
    };
    format!(
        "run {}, oracle {}",
        trial(dir.to_path_buf()),
        trial(dir.join("oracle"))
    )
}

/// The scenario at `scn` run into `whole` without a fault, then in chains of processes under
/// `dir` killed at each of `faults` in turn (module doc): every chain's folder ends with the
/// files of `whole`. The kills, one line each, on stderr.
fn killed_at_each(scn: &Path, dir: &Path, faults: &[String]) {
    let whole = dir.join("whole");
    assert_eq!(process(scn, &whole, None), End::Finished);
    let mut chains = 0;
    let mut folder = dir.join("chain-0");
    let mut fresh = true;
    let mut log = Vec::new();
    for fault in faults {
        loop {
            match process(scn, &folder, Some(fault)) {
                End::Killed => {
                    log.push(format!(
                        "{fault}: killed; checkpoints {}",
                        checkpoints(&folder)
                    ));
                    fresh = false;
                    break;
                }
                End::Finished => {
                    assert!(!fresh, "{fault}: a whole run never reaches it");
                    log.push(format!(
                        "{fault}: the run ended before it; chain {chains} done"
                    ));
                    assert_same_files(&whole, &folder);
                    chains += 1;
                    folder = dir.join(format!("chain-{chains}"));
                    fresh = true;
                }
            }
        }
    }
    assert_eq!(process(scn, &folder, None), End::Finished);
    assert_same_files(&whole, &folder);
    eprintln!(
        "{} kills in {} chains of {}, each ended with the files of the uninterrupted run:\n{}",
        faults.len(),
        chains + 1,
        scn.display(),
        log.join("\n")
    );
}

/// Every write point that matters, in the order a run and its resumptions reach them (the
/// counts are per process): the run started again after kills before its first checkpoint,
/// a checkpoint's rename, a resume's cut-back of `eval.csv` and `trials.csv` and the
/// provenance after it, rows and evaluations, the summary and a snapshot, the elongation
/// crossed, the learner's state and its pass's last checkpoint, then the oracle pass's.
fn every_write_point() -> Vec<String> {
    [
        "after-rename:provenance.json:1",
        "after-rename:scenario.toml:1",
        "after-append:trials.csv:5",
        "before-rename:checkpoint.json:1",
        "after-rename:checkpoint.json:2",
        "before-rename:eval.csv:1",
        "after-rename:eval.csv:1",
        "before-rename:trials.csv:1",
        "after-rename:trials.csv:1",
        "after-rename:provenance.json:1",
        "before-append:trials.csv:7",
        "before-append:eval.csv:1",
        "after-append:eval.csv:1",
        "before-rename:summary.json:1",
        "after-rename:summary.json:1",
        "before-rename:t00100.csv:1",
        "after-rename:t00100.csv:1",
        "after-append:trials.csv:25",
        "before-rename:learner_state.json:1",
        "after-rename:learner_state.json:1",
        "after-rename:checkpoint.json:1",
        "after-append:trials.csv:15",
        "before-rename:checkpoint.json:2",
        "after-rename:summary.json:1",
        "before-rename:checkpoint.json:10",
    ]
    .map(String::from)
    .to_vec()
}

/// 20 faults drawn from a seeded stream: a write point and which of its times in a process.
fn random_faults(seed: u64) -> Vec<String> {
    let pool: [(&str, usize); 10] = [
        ("before-append:trials.csv", 40),
        ("after-append:trials.csv", 40),
        ("before-rename:checkpoint.json", 4),
        ("after-rename:checkpoint.json", 4),
        ("before-append:eval.csv", 2),
        ("after-append:eval.csv", 2),
        ("before-rename:summary.json", 2),
        ("after-rename:summary.json", 2),
        ("before-rename:provenance.json", 2),
        ("after-rename:provenance.json", 2),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..20)
        .map(|_| {
            let (point, most) = pool[rng.random_range(0..pool.len())];
            format!("{point}:{}", rng.random_range(1..=most))
        })
        .collect()
}

/// A scenario with the oracle, an evaluation every `eval_every` steps, a forearm lengthened
/// by 30 mm at `at_trial`, snapshots at 0, 100 and the end, a checkpoint every 10 trials.
fn scenario(rig: &str, trials: usize, at_trial: usize, eval_every: usize) -> String {
    format!(
        "name = \"faults\"\ntrials = {trials}\nrig = \"{rig}\"\nseed = 11\noracle = true\n\
         checkpoint_every = 10\nsnapshots = [0, 100, {trials}]\n\
         [evaluation]\nevery = {eval_every}\ntargets = 6\nseed = 3\n\
         [learner]\nunits = 40\n\
         [[events]]\nkind = \"segment\"\nat_trial = {at_trial}\nsegment = \"forearm\"\n\
         delta_mm = 30\n"
    )
}

fn suite(rig: &str, text: &str) {
    let dir = common::scratch("visuomotor-faults", rig);
    let scn = dir.join(format!("{rig}.toml"));
    std::fs::write(&scn, text).unwrap();
    let mut faults = every_write_point();
    faults.extend(random_faults(26));
    killed_at_each(&scn, &dir, &faults);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_kinematic_run_killed_at_every_write_point_and_20_random_ones_resumes_to_the_same_files() {
    suite("kinematic", &scenario("kinematic", 200, 110, 40));
}

#[test]
fn a_rapier_run_killed_at_every_write_point_and_20_random_ones_resumes_to_the_same_files() {
    suite("rapier", &scenario("rapier", 120, 70, 30));
}

#[test]
fn a_malformed_fault_is_an_error_naming_the_variable_not_a_fault_that_never_comes() {
    let dir = common::scratch("visuomotor-faults", "malformed");
    let scn = dir.join("k.toml");
    std::fs::write(&scn, scenario("kinematic", 20, 10, 10)).unwrap();
    let o = bin()
        .args([
            "run".as_ref(),
            scn.as_os_str(),
            "--out".as_ref(),
            dir.join("o").as_os_str(),
            "--quiet".as_ref(),
        ])
        .env("VISUOMOTOR_FAULT", "after-appending:trials.csv:3")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("VISUOMOTOR_FAULT") && err.contains("unknown <when> `after-appending`"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
