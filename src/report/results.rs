//! Reading a run's other results files back: `summary.json` and the network snapshots.

use super::ReportError;
use crate::experiment::RunSummary;
use std::path::Path;

fn read(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|source| ReportError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Read a run's `summary.json`.
pub fn read_summary(dir: &Path) -> Result<RunSummary, ReportError> {
    let p = dir.join("summary.json");
    let text = read(&p)?;
    // The version first, so that a summary of another version is reported as such.
    let probe: serde_json::Value =
        serde_json::from_str(&text).map_err(|source| ReportError::Summary {
            path: p.clone(),
            source,
        })?;
    let version = probe.get("schema_version").map_or(Some(1), |v| v.as_u64());
    let known = 1..=u64::from(crate::experiment::output::SUMMARY_SCHEMA_VERSION);
    if !version.is_some_and(|v| known.contains(&v)) {
        return Err(ReportError::Schema {
            path: p,
            found: probe["schema_version"].to_string(),
            supported: format!("1 to {}", known.end()),
        });
    }
    serde_json::from_str(&text).map_err(|source| ReportError::Summary { path: p, source })
}

/// Read `network/t<t>.csv`.
pub fn read_network(path: &Path) -> Result<Vec<[f64; 4]>, ReportError> {
    let text = read(path)?;
    text.lines()
        .enumerate()
        .skip(1)
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            let f: Vec<f64> = l
                .split(',')
                .skip(1)
                .map(|s| s.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|source| ReportError::Coordinate {
                    path: path.to_path_buf(),
                    line: i + 1,
                    source,
                })?;
            if f.len() != 4 {
                return Err(ReportError::Coordinates {
                    path: path.to_path_buf(),
                });
            }
            Ok([f[0], f[1], f[2], f[3]])
        })
        .collect()
}

/// Read `network/edges.csv` if present.
pub fn read_edges(path: &Path) -> Vec<(usize, usize)> {
    std::fs::read_to_string(path)
        .map(|t| {
            t.lines()
                .skip(1)
                .filter_map(|l| {
                    let (a, b) = l.split_once(',')?;
                    Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
                })
                .collect()
        })
        .unwrap_or_default()
}
