//! The safety configuration: the zones (table, behind the base, floor, extra boxes), the exempt
//! links, the clearance of the motion check, the watchdog's tolerance and the workspace segment,
//! with their validation.

use crate::robot::{LAMP_LINK, LINK_NAMES};
use serde::{Deserialize, Serialize};

/// Half-size (m) of the "unbounded" zones (behind the base, floor): far beyond the arm's reach.
const FAR: f64 = 5.0;

/// The table in front of the robot. The zone `table` is the box `x` x `y` x
/// `[floor, top_z + margin]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TableConfig {
    /// Height of the table top (m). Default 0.10.
    pub top_z: f64,
    /// Safety margin above the top (m): the zone reaches up to `top_z + margin`. Default 0.03.
    pub margin: f64,
    /// Extent along x (m), `[min, max]`. Default `[0.25, 1.6]`.
    pub x: [f64; 2],
    /// Extent along y (m), `[min, max]`. Default `[-1.0, 1.0]`.
    pub y: [f64; 2],
}

impl Default for TableConfig {
    fn default() -> Self {
        TableConfig {
            top_z: 0.10,
            margin: 0.03,
            x: [0.25, 1.6],
            y: [-1.0, 1.0],
        }
    }
}

/// A named box zone in the base frame (m): `min` and `max` corners.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxZone {
    pub name: String,
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// The workspace of section III-C: a sphere segment around the shoulder, in front of the robot
/// and above the table zone. The lamp of every set-target pose lies inside it.
///
/// With the defaults its volume is about 1.0 m^3 (Monte-Carlo, `tests/safety.rs`), as in the
/// paper ("approximately 1 m^3", radius about 10 cm less than the possible maximum).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorkspaceConfig {
    /// Centre of the sphere (m). Default: the shoulder, `[0, 0, 0.6718]`.
    pub centre: [f64; 3],
    /// Radius (m). Default 0.95: about 10 cm less than the lamp's reach from the shoulder
    /// (1.06 m), away from the elbow singularity.
    pub radius: f64,
    /// Front cut: only `x >= min_x` (m). Default 0.25 (the table's near edge).
    pub min_x: f64,
    /// Bottom cut: only `z >= min_z` (m). Default 0.18: 5 cm above the table zone's top.
    pub min_z: f64,
}

impl Default for WorkspaceConfig {
    fn default() -> Self {
        WorkspaceConfig {
            centre: [0.0, 0.0, 0.6718],
            radius: 0.95,
            min_x: 0.25,
            min_z: 0.18,
        }
    }
}

/// Safety configuration (embedded in scenario files; lengths in metres, angles in radians).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SafetyConfig {
    /// The table zone. Default: top at 0.10 m, margin 0.03 m, x in [0.25, 1.6], y in [-1, 1].
    pub table: TableConfig,
    /// Zone `behind_base`: everything with `x < behind_base_x` (m). Default -0.25: beyond what
    /// the shoulder hub (0.175 m from the waist axis) and an upright forearm (0.20 m) sweep, so
    /// that turning the waist alone never enters it (at -0.15 the shoulder hub would for
    /// q1 < -30 deg); the arm does when it reaches behind the base.
    pub behind_base_x: f64,
    /// Zone `floor`: everything with `z < floor_z` (m). Default 0.02.
    pub floor_z: f64,
    /// More box zones. Default none.
    pub extra_zones: Vec<BoxZone>,
    /// Links not checked against the zones. Default `["base_link", "link1"]` (pedestal and
    /// turret: fixed, or turning about the vertical axis, where they stand by construction).
    pub exempt_links: Vec<String>,
    /// Distance (m) every commanded motion keeps from every zone, so that servo tracking errors
    /// do not trip the watchdog. Default 0.005.
    pub clearance: f64,
    /// Smallest displacement (m) between checked poses near a zone: the path may come
    /// `resolution` closer than `clearance` between checked poses. Must be below `clearance`.
    /// Default 0.0005.
    pub resolution: f64,
    /// The watchdog stops the arm when a joint is more than this (rad) beyond its limits.
    /// Default 0.02 (about 1.1 deg).
    pub watchdog_joint_tolerance: f64,
    /// The workspace sphere segment used for target sampling.
    pub workspace: WorkspaceConfig,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        SafetyConfig {
            table: TableConfig::default(),
            behind_base_x: -0.25,
            floor_z: 0.02,
            extra_zones: Vec::new(),
            exempt_links: vec!["base_link".into(), "link1".into()],
            clearance: 0.005,
            resolution: 0.0005,
            watchdog_joint_tolerance: 0.02,
            workspace: WorkspaceConfig::default(),
        }
    }
}

fn finite(key: &str, v: f64) -> Result<(), String> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(format!("safety.{key} must be finite, got {v}"))
    }
}

fn range(key: &str, r: [f64; 2]) -> Result<(), String> {
    if r[0].is_finite() && r[1].is_finite() && r[0] < r[1] {
        Ok(())
    } else {
        Err(format!(
            "safety.{key} must be [min, max] with min < max, got {r:?}"
        ))
    }
}

impl SafetyConfig {
    /// Check the configuration; the error names the bad key.
    pub fn validate(&self) -> Result<(), String> {
        let t = &self.table;
        finite("table.top_z", t.top_z)?;
        if !(t.margin.is_finite() && t.margin >= 0.0) {
            return Err(format!(
                "safety.table.margin must be >= 0, got {}",
                t.margin
            ));
        }
        range("table.x", t.x)?;
        range("table.y", t.y)?;
        finite("behind_base_x", self.behind_base_x)?;
        finite("floor_z", self.floor_z)?;
        if self.behind_base_x.abs() >= FAR || self.floor_z.abs() >= FAR {
            return Err(format!(
                "safety.behind_base_x and safety.floor_z must lie within +-{FAR} m"
            ));
        }
        for (i, z) in self.extra_zones.iter().enumerate() {
            if z.name.trim().is_empty() {
                return Err(format!("safety.extra_zones[{i}].name is empty"));
            }
            if ["table", "behind_base", "floor"].contains(&z.name.as_str())
                || self.extra_zones[..i].iter().any(|o| o.name == z.name)
            {
                return Err(format!(
                    "safety.extra_zones[{i}].name `{}` is used twice",
                    z.name
                ));
            }
            for k in 0..3 {
                if !(z.min[k].is_finite() && z.max[k].is_finite() && z.min[k] < z.max[k]) {
                    return Err(format!(
                        "safety.extra_zones[{i}] (`{}`) needs finite min < max, got min {:?} max {:?}",
                        z.name, z.min, z.max
                    ));
                }
            }
        }
        for l in &self.exempt_links {
            if !LINK_NAMES.contains(&l.as_str()) {
                return Err(format!(
                    "safety.exempt_links: unknown link `{l}` (links are {LINK_NAMES:?})"
                ));
            }
        }
        if l_exempt(&self.exempt_links, LAMP_LINK) {
            return Err("safety.exempt_links must not contain the lamp".into());
        }
        if !(self.clearance.is_finite() && self.clearance > 0.0 && self.clearance < 0.5) {
            return Err(format!(
                "safety.clearance must be in (0, 0.5) m, got {}",
                self.clearance
            ));
        }
        if !(self.resolution.is_finite()
            && self.resolution > 0.0
            && self.resolution < self.clearance)
        {
            return Err(format!(
                "safety.resolution must be positive and below safety.clearance ({}), got {}",
                self.clearance, self.resolution
            ));
        }
        if !(self.watchdog_joint_tolerance.is_finite() && self.watchdog_joint_tolerance >= 0.0) {
            return Err(format!(
                "safety.watchdog_joint_tolerance must be >= 0, got {}",
                self.watchdog_joint_tolerance
            ));
        }
        let w = &self.workspace;
        for k in 0..3 {
            finite("workspace.centre", w.centre[k])?;
        }
        if !(w.radius.is_finite() && w.radius > 0.0) {
            return Err(format!(
                "safety.workspace.radius must be positive, got {}",
                w.radius
            ));
        }
        finite("workspace.min_x", w.min_x)?;
        finite("workspace.min_z", w.min_z)?;
        if w.min_x >= w.centre[0] + w.radius || w.min_z >= w.centre[2] + w.radius {
            return Err("safety.workspace: min_x / min_z cut away the whole sphere".into());
        }
        Ok(())
    }

    /// The zones this configuration describes, in checking order.
    pub fn zones(&self) -> Vec<BoxZone> {
        let t = &self.table;
        let mut z = vec![
            BoxZone {
                name: "table".into(),
                min: [t.x[0], t.y[0], -FAR],
                max: [t.x[1], t.y[1], t.top_z + t.margin],
            },
            BoxZone {
                name: "behind_base".into(),
                min: [-FAR, -FAR, -FAR],
                max: [self.behind_base_x, FAR, FAR],
            },
            BoxZone {
                name: "floor".into(),
                min: [-FAR, -FAR, -FAR],
                max: [FAR, FAR, self.floor_z],
            },
        ];
        z.extend(self.extra_zones.iter().cloned());
        z
    }
}

pub(super) fn l_exempt(names: &[String], link: usize) -> bool {
    names.iter().any(|n| n == LINK_NAMES[link])
}
