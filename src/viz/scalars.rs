//! The error scalars (raw and moving averages) and the failure count.

use super::recorder::Viz;
use super::style::curve_color;
use crate::experiment::TrialRecord;
use crate::experiment::output::Averages;
use rerun::{Scalars, SeriesLines, SeriesPoints};

impl Viz {
    /// Plot styles of the error curves (static): raw errors as dots, averages as lines.
    pub(super) fn log_series_styles(&mut self) {
        let fine = self.fine_moves;
        for n in 0..=fine {
            let name = if n == 0 {
                "coarse".to_string()
            } else {
                format!("fine{n}")
            };
            let color = curve_color(n, fine);
            self.put_static(
                &format!("error/raw/{name}"),
                &SeriesPoints::new()
                    .with_names([format!("{name} (raw)")])
                    .with_colors([color])
                    .with_marker_sizes([1.0]),
            );
            self.put_static(
                &format!("error/avg/{name}"),
                &SeriesLines::new()
                    .with_names([format!("{name} (average)")])
                    .with_colors([color])
                    .with_widths([if n == 1 { 3.0 } else { 1.5 }]),
            );
        }
        self.put_static(
            "failed/total",
            &SeriesLines::new().with_names(["failed trials"]),
        );
    }

    /// The errors of a successful trial, the moving averages and the failures so far.
    pub(super) fn log_scalars(&mut self, rec: &TrialRecord, averages: &Averages) {
        if rec.ok() {
            if let Some(c) = rec.coarse_mm {
                self.put("error/raw/coarse", &Scalars::single(c));
            }
            for (n, f) in rec.fine_mm.iter().enumerate() {
                if let Some(f) = f {
                    self.put(&format!("error/raw/fine{}", n + 1), &Scalars::single(*f));
                }
            }
        }
        if let Some(c) = averages.coarse {
            self.put("error/avg/coarse", &Scalars::single(c));
        }
        for (n, f) in averages.fine.iter().enumerate() {
            if let Some(f) = f {
                self.put(&format!("error/avg/fine{}", n + 1), &Scalars::single(*f));
            }
        }
        self.put("failed/total", &Scalars::single(self.failed as f64));
    }
}
