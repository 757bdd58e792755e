//! The Rerun recording of one run (`run --rerun`, docs/rerun.md).

use anyhow::Result;
use std::path::Path;
use visuomotor::viz::{self, RerunTarget, Viz, VizConfig, VizError};

/// Open the Rerun recording of one run; without a viewer (or if it cannot be reached) the run
/// goes on without one, but a file that cannot be written is an error.
pub fn open(
    rerun: Option<&(RerunTarget, VizConfig)>,
    dir: &Path,
    name: &str,
    label: &str,
) -> Result<Option<Viz>> {
    let Some((target, config)) = rerun else {
        return Ok(None);
    };
    match viz::open(target, dir, name, label, *config) {
        Ok(v) => {
            if let Some(f) = v.file() {
                eprintln!("rerun: saving to {}", f.display());
            }
            Ok(Some(v))
        }
        Err(e @ VizError::NoViewer) => {
            eprintln!("{e}");
            Ok(None)
        }
        Err(e) if matches!(target, RerunTarget::Save(_)) => Err(e.into()),
        Err(e) => {
            eprintln!("{e}; the run goes on without Rerun");
            Ok(None)
        }
    }
}
