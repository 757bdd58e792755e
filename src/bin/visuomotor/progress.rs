//! The progress of `visuomotor run` on stderr.

use visuomotor::experiment::TrialRecord;
use visuomotor::experiment::output::Averages;

/// A one-line progress bar on stderr (only when stderr is a terminal; else a line per 10%).
pub struct Progress {
    total: usize,
    label: String,
    tty: bool,
    quiet: bool,
    last: std::time::Instant,
}

impl Progress {
    pub fn new(total: usize, label: &str, quiet: bool) -> Self {
        use std::io::IsTerminal;
        Progress {
            total,
            label: label.to_string(),
            tty: std::io::stderr().is_terminal(),
            quiet,
            last: std::time::Instant::now(),
        }
    }
    pub fn update(&mut self, rec: &TrialRecord, avg: &Averages) {
        if self.quiet {
            return;
        }
        let t = rec.trial;
        let fmt = |x: Option<f64>| {
            x.map(|v| format!("{v:7.2}"))
                .unwrap_or_else(|| "      -".into())
        };
        let line = format!(
            "{} {:>5}/{} coarse {} mm  fine1 {} mm  failed {}",
            self.label,
            t,
            self.total,
            fmt(avg.coarse),
            fmt(avg.fine.first().copied().flatten()),
            avg.failed.values().sum::<usize>()
        );
        if self.tty {
            if self.last.elapsed().as_millis() > 100 || t == self.total {
                let width = 24;
                let done = width * t / self.total.max(1);
                eprint!(
                    "\r[{}{}] {line}",
                    "#".repeat(done),
                    " ".repeat(width - done)
                );
                self.last = std::time::Instant::now();
            }
            if t == self.total {
                eprintln!();
            }
        } else if t.is_multiple_of((self.total / 10).max(1)) || t == self.total {
            eprintln!("{line}");
        }
    }
}
