//! The progress of `visuomotor run` on stderr, as one more observer of the run
//! ([`TrialObserver`]): on a terminal an `indicatif` bar per run (one per point of a sweep, in a
//! `MultiProgress`, and one for each oracle pass), elsewhere a plain line every 10% of the
//! trials (what the logs of batch jobs read), and nothing with `--quiet`.

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use visuomotor::camera::StereoCameras;
use visuomotor::experiment::output::Averages;
use visuomotor::experiment::{TrialObserver, TrialRecord};
use visuomotor::learn::Learner;
use visuomotor::rig::Rig;
use visuomotor::scenario::ResolvedScenario;

/// Where the progress goes; cloned into every observer (the bars share one `MultiProgress`).
#[derive(Clone)]
pub enum Display {
    /// `--quiet`: nothing.
    Hidden,
    /// stderr is not a terminal: a line every 10% of the trials.
    Lines,
    /// stderr is a terminal: live bars.
    Bars(MultiProgress),
}

impl Display {
    /// The display of a command run with or without `--quiet`.
    pub fn new(quiet: bool) -> Self {
        if quiet {
            Display::Hidden
        } else if std::io::stderr().is_terminal() {
            Display::Bars(MultiProgress::with_draw_target(ProgressDrawTarget::stderr()))
        } else {
            Display::Lines
        }
    }

    /// The display of the points of a sweep: the bars of a terminal, but no lines, since the
    /// lines of points running in parallel would interleave in a log (a sweep has always
    /// logged only its table).
    pub fn for_sweep(&self) -> Self {
        match self {
            Display::Lines => Display::Hidden,
            other => other.clone(),
        }
    }

    /// Whether live bars are drawn.
    pub fn has_bars(&self) -> bool {
        matches!(self, Display::Bars(_))
    }

    /// A line on stderr, above the bars if any.
    pub fn message(&self, text: &str) {
        match self {
            Display::Bars(multi) => multi.suspend(|| eprintln!("{text}")),
            _ => eprintln!("{text}"),
        }
    }

    /// The progress of a run of `total` trials called `label`, its bar shown at once (so that
    /// the bars of a sweep stand in the sweep's order); `width` aligns the labels of the bars.
    pub fn bar(&self, label: &str, width: usize, total: usize) -> TrialProgress {
        let mut progress = TrialProgress {
            display: self.clone(),
            label: label.to_string(),
            width,
            total,
            bar: None,
            after: None,
        };
        progress.show();
        progress
    }
}

/// The progress of one run (the learner's or the oracle's): an observer of its trials.
pub struct TrialProgress {
    display: Display,
    label: String,
    width: usize,
    total: usize,
    /// The bar, once shown (only for [`Display::Bars`]).
    bar: Option<ProgressBar>,
    /// The bar this one goes below when it is shown.
    after: Option<ProgressBar>,
}

impl TrialProgress {
    /// The progress of the run that follows this one (the oracle pass on the same targets),
    /// called `label`: its bar appears below this one when that run starts.
    pub fn then(&self, label: &str) -> TrialProgress {
        TrialProgress {
            display: self.display.clone(),
            label: label.to_string(),
            width: self.width,
            total: self.total,
            bar: None,
            after: self.bar.clone(),
        }
    }

    /// Add the bar to the display (once).
    fn show(&mut self) {
        let Display::Bars(multi) = &self.display else {
            return;
        };
        if self.bar.is_some() {
            return;
        }
        let style = ProgressStyle::with_template("[{bar:24}] {prefix} {pos:>5}/{len} {msg}")
            .expect("the progress template is valid")
            .progress_chars("# ");
        let bar = ProgressBar::new(self.total as u64)
            .with_style(style)
            .with_prefix(format!("{:<w$}", self.label, w = self.width));
        self.bar = Some(match &self.after {
            Some(after) => multi.insert_after(after, bar),
            None => multi.add(bar),
        });
    }

    /// Show trial `rec.trial` with the running averages.
    fn update(&mut self, rec: &TrialRecord, avg: &Averages) {
        let t = rec.trial;
        let fmt = |x: Option<f64>| {
            x.map(|v| format!("{v:7.2}"))
                .unwrap_or_else(|| "      -".into())
        };
        let state = format!(
            "coarse {} mm  fine1 {} mm  failed {}",
            fmt(avg.coarse),
            fmt(avg.fine.first().copied().flatten()),
            avg.failed.values().sum::<usize>()
        );
        match &self.display {
            Display::Hidden => {}
            Display::Lines => {
                if t.is_multiple_of((self.total / 10).max(1)) || t == self.total {
                    eprintln!("{} {:>5}/{} {state}", self.label, t, self.total);
                }
            }
            Display::Bars(_) => {
                if let Some(bar) = &self.bar {
                    bar.set_position(t as u64);
                    bar.set_message(state);
                }
            }
        }
    }
}

impl TrialObserver for TrialProgress {
    fn on_start(
        &mut self,
        _: &ResolvedScenario,
        _: &dyn Rig,
        _: &StereoCameras,
        _: Option<&dyn Learner>,
    ) {
        self.show();
    }

    fn on_trial(
        &mut self,
        rec: &TrialRecord,
        averages: &Averages,
        _: &dyn Rig,
        _: &StereoCameras,
        _: Option<&dyn Learner>,
    ) {
        self.update(rec, averages);
    }

    fn on_event(&mut self, _: usize, _: &str) {}

    /// The bar stays on screen with the last trial done (all of them, or where Ctrl-C stopped).
    fn on_finish(&mut self, _: &Averages) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
    }
}
