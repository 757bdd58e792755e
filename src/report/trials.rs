//! `trials.csv` read back: one row per trial, and the paper's measures over them (the moving
//! average, eq. (19)'s P_t(R), failure rates, quantiles).

use super::ReportError;
use crate::experiment::output::move_key;
use crate::stats::{Rule, quantile};
use std::path::Path;

/// The paper's moving-average constant.
pub const ALPHA: f64 = crate::experiment::ALPHA;

/// One row of `trials.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub trial: usize,
    pub status: String,
    /// The `executed` column (`as_commanded`, `clamped`, `stopped_short`); `as_commanded` for
    /// files written before it existed.
    pub executed: String,
    pub coarse: Option<f64>,
    pub fine: Vec<Option<f64>>,
    /// The `learning_step` column: learning steps completed before the trial (the step
    /// clock); `None` for files written before it existed.
    pub learning_step: Option<usize>,
}

impl Row {
    pub fn ok(&self) -> bool {
        self.status == "ok"
    }

    /// Whether the coarse move or fine move 1 was executed other than commanded.
    pub fn adjusted(&self) -> bool {
        self.executed != "as_commanded"
    }
}

/// `trials.csv` read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Trials {
    pub fine_moves: usize,
    pub rows: Vec<Row>,
}

/// A CSV row's `schema_version` value `v` (at `line` of `path`): a version from 1 to
/// `supported`, or [`ReportError::Schema`] naming the file, the line and the versions.
pub(super) fn check_row_schema(
    path: &Path,
    v: &str,
    line: usize,
    supported: u32,
) -> Result<(), ReportError> {
    if v.parse::<u32>().is_ok_and(|v| (1..=supported).contains(&v)) {
        Ok(())
    } else {
        Err(ReportError::Schema {
            path: path.to_path_buf(),
            found: format!("{v:?} (line {line})"),
            supported: format!("1 to {supported}"),
        })
    }
}

pub(super) fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out
}

impl Trials {
    /// Read a run's `trials.csv`.
    pub fn read(path: &Path) -> Result<Trials, ReportError> {
        let text = std::fs::read_to_string(path).map_err(|source| ReportError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let mut lines = text.lines();
        let header = split_csv(lines.next().unwrap_or(""));
        let col = |name: &str| header.iter().position(|h| h == name);
        let mm_col = |m: usize| col(&format!("{}_mm", move_key(m)));
        let (Some(ct), Some(cs), Some(cc)) = (col("trial"), col("status"), mm_col(0)) else {
            return Err(ReportError::NotTrials {
                path: path.to_path_buf(),
                header,
            });
        };
        let ce = col("executed");
        let cl = col("learning_step");
        let cv = col("schema_version");
        let supported = crate::experiment::output::TRIALS_SCHEMA_VERSION;
        let fine_cols: Vec<usize> = (1..).map_while(mm_col).collect();
        let num = |s: &str| {
            if s.is_empty() {
                None
            } else {
                s.parse::<f64>().ok()
            }
        };
        let mut rows = Vec::new();
        for (i, l) in lines.enumerate() {
            if l.trim().is_empty() {
                continue;
            }
            let f = split_csv(l);
            // Files before the column are version 1.
            if let Some(v) = cv.and_then(|c| f.get(c)) {
                check_row_schema(path, v, i + 2, supported)?;
            }
            let trial =
                f.get(ct)
                    .and_then(|s| s.parse().ok())
                    .ok_or_else(|| ReportError::TrialNumber {
                        path: path.to_path_buf(),
                        line: i + 2,
                    })?;
            rows.push(Row {
                trial,
                status: f.get(cs).cloned().unwrap_or_default(),
                executed: ce
                    .and_then(|c| f.get(c).cloned())
                    .unwrap_or_else(|| "as_commanded".into()),
                coarse: f.get(cc).and_then(|s| num(s)),
                fine: fine_cols
                    .iter()
                    .map(|&c| f.get(c).and_then(|s| num(s)))
                    .collect(),
                learning_step: cl.and_then(|c| f.get(c)).and_then(|s| s.parse().ok()),
            });
        }
        Ok(Trials {
            fine_moves: fine_cols.len(),
            rows,
        })
    }

    /// The moving average (alpha = 0.03) of a column over successful trials: (trial, average).
    /// `which` = 0 is the coarse move, n the n-th fine move.
    pub fn moving_average(&self, which: usize) -> Vec<(f64, f64)> {
        let mut avg: Option<f64> = None;
        let mut out = Vec::new();
        for r in self.rows.iter().filter(|r| r.ok()) {
            let x = if which == 0 {
                r.coarse
            } else {
                r.fine.get(which - 1).copied().flatten()
            };
            if let Some(x) = x {
                let a = match avg {
                    None => x,
                    Some(a) => ALPHA * x + (1.0 - ALPHA) * a,
                };
                avg = Some(a);
                out.push((r.trial as f64, a));
            }
        }
        out
    }

    /// The moving average at (or just before) trial `t`.
    pub fn average_at(&self, which: usize, t: usize) -> Option<f64> {
        self.moving_average(which)
            .iter()
            .rev()
            .find(|(x, _)| *x <= t as f64)
            .map(|p| p.1)
    }

    /// The trial after which `step` learning steps were completed (the paper's clock: "after
    /// 3000 training steps"): the trial before the first one whose `learning_step` column is
    /// at least `step`. `None` if the run never got there; for files without the column the
    /// trial `step` itself (every trial taken as learning).
    pub fn trial_at_step(&self, step: usize) -> Option<usize> {
        if self.rows.iter().all(|r| r.learning_step.is_none()) {
            return self.rows.iter().find(|r| r.trial >= step).map(|r| r.trial);
        }
        let k = self
            .rows
            .iter()
            .position(|r| r.learning_step.is_some_and(|s| s >= step))?;
        Some(if k == 0 { 0 } else { self.rows[k - 1].trial })
    }

    /// Trials in `(t - window, t]`.
    pub fn window(&self, t: usize, window: usize) -> impl Iterator<Item = &Row> {
        self.rows
            .iter()
            .filter(move |r| r.trial <= t && r.trial + window > t)
    }

    /// Eq. (19): P_t(R), the fraction of trials in the window ending at `t` whose error after one
    /// fine move is within `R` (mm); failed trials count as outside every R.
    pub fn p_within(&self, t: usize, window: usize, r_mm: f64) -> f64 {
        let rows: Vec<&Row> = self.window(t, window).collect();
        if rows.is_empty() {
            return f64::NAN;
        }
        let inside = rows
            .iter()
            .filter(|r| r.ok() && r.fine.first().copied().flatten().is_some_and(|e| e <= r_mm))
            .count();
        inside as f64 / rows.len() as f64
    }

    /// Fraction of failed trials in the window ending at `t`.
    pub fn failure_rate(&self, t: usize, window: usize) -> f64 {
        let rows: Vec<&Row> = self.window(t, window).collect();
        rows.iter().filter(|r| !r.ok()).count() as f64 / rows.len().max(1) as f64
    }

    /// Median and 90th percentile of fine move 1's error in the window ending at `t`
    /// ([`Rule::Rounded`]).
    pub fn fine1_quantiles(&self, t: usize, window: usize) -> Option<(f64, f64)> {
        let mut v: Vec<f64> = self
            .window(t, window)
            .filter(|r| r.ok())
            .filter_map(|r| r.fine.first().copied().flatten())
            .collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| quantile(&v, p, Rule::Rounded);
        Some((q(0.5)?, q(0.9)?))
    }
}
