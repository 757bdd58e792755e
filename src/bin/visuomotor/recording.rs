//! The Rerun recording of one run (`run --rerun`, docs/rerun.md).

use crate::progress::Display;
use anyhow::Result;
use std::path::Path;
use visuomotor::viz::{self, RerunTarget, Viz, VizConfig, VizError};

/// Open the Rerun recording of one run; without a viewer (or if it cannot be reached) the run
/// goes on without one, but a file that cannot be written is an error. Messages go above the
/// progress bars of `display`.
pub fn open(
    rerun: Option<&(RerunTarget, VizConfig)>,
    dir: &Path,
    name: &str,
    label: &str,
    display: &Display,
) -> Result<Option<Viz>> {
    let Some((target, config)) = rerun else {
        return Ok(None);
    };
    match viz::open(target, dir, name, label, *config) {
        Ok(v) => {
            if let Some(f) = v.file() {
                display.message(&format!("rerun: saving to {}", f.display()));
            }
            Ok(Some(v))
        }
        Err(e @ VizError::NoViewer) => {
            display.message(&e.to_string());
            Ok(None)
        }
        Err(e) if matches!(target, RerunTarget::Save(_)) => Err(e.into()),
        Err(e) => {
            display.message(&format!("{e}; the run goes on without Rerun"));
            Ok(None)
        }
    }
}
