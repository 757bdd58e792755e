//! The safety configuration: the zones (table, behind the base, floor, extra boxes), the exempt
//! links, the clearance of the motion check, the watchdog's tolerance and the workspace segment,
//! with their validation.

use crate::robot::{LAMP_LINK, LINK_NAMES};
use crate::validate::{self, ConfigError};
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
/// With the defaults its volume is about 1.0 m^3 (Monte-Carlo, `tests/safety/workspace.rs`), as in the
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

impl TableConfig {
    /// Check the table; the error's key is relative to the table (`top_z`, `x`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate::finite("top_z", self.top_z)?;
        validate::non_negative("margin", self.margin)?;
        validate::ordered("x", self.x)?;
        validate::ordered("y", self.y)
    }
}

impl WorkspaceConfig {
    /// Check the workspace segment; the error's key is relative to it (`radius`, `min_x`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate::all_finite("centre", &self.centre)?;
        validate::positive("radius", self.radius)?;
        validate::finite("min_x", self.min_x)?;
        validate::finite("min_z", self.min_z)?;
        if self.min_x >= self.centre[0] + self.radius {
            return Err(ConfigError::new("min_x", "cuts away the whole sphere"));
        }
        if self.min_z >= self.centre[2] + self.radius {
            return Err(ConfigError::new("min_z", "cuts away the whole sphere"));
        }
        Ok(())
    }
}

impl SafetyConfig {
    /// Check the configuration; the error names the bad key, relative to this table
    /// (`table.top_z`, `extra_zones[2].name`, `clearance`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.table.validate().map_err(|e| e.under("table"))?;
        self.validate_half_spaces()?;
        self.validate_extra_zones()?;
        self.validate_exempt_links()?;
        self.validate_distances()?;
        self.workspace.validate().map_err(|e| e.under("workspace"))
    }

    /// `behind_base_x` and `floor_z`: finite, and inside the "unbounded" zones' boxes.
    fn validate_half_spaces(&self) -> Result<(), ConfigError> {
        validate::finite("behind_base_x", self.behind_base_x)?;
        validate::finite("floor_z", self.floor_z)?;
        for (key, v) in [
            ("behind_base_x", self.behind_base_x),
            ("floor_z", self.floor_z),
        ] {
            if v.abs() >= FAR {
                return Err(ConfigError::new(
                    key,
                    format!("must lie within +-{FAR} m, got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// Every extra zone has a name of its own and a proper box.
    fn validate_extra_zones(&self) -> Result<(), ConfigError> {
        for (i, z) in self.extra_zones.iter().enumerate() {
            if z.name.trim().is_empty() {
                return Err(ConfigError::new(
                    format!("extra_zones[{i}].name"),
                    "is empty",
                ));
            }
            if ["table", "behind_base", "floor"].contains(&z.name.as_str())
                || self.extra_zones[..i].iter().any(|o| o.name == z.name)
            {
                return Err(ConfigError::new(
                    format!("extra_zones[{i}].name"),
                    format!("`{}` is used twice", z.name),
                ));
            }
            for k in 0..3 {
                if !(z.min[k].is_finite() && z.max[k].is_finite() && z.min[k] < z.max[k]) {
                    return Err(ConfigError::new(
                        format!("extra_zones[{i}]"),
                        format!(
                            "zone `{}` needs finite min < max, got min {:?} max {:?}",
                            z.name, z.min, z.max
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Every exempt link exists, and the lamp is not among them.
    fn validate_exempt_links(&self) -> Result<(), ConfigError> {
        for (i, l) in self.exempt_links.iter().enumerate() {
            if !LINK_NAMES.contains(&l.as_str()) {
                return Err(ConfigError::new(
                    format!("exempt_links[{i}]"),
                    format!("unknown link `{l}` (links are {LINK_NAMES:?})"),
                ));
            }
        }
        if let Some(i) = self
            .exempt_links
            .iter()
            .position(|n| n == LINK_NAMES[LAMP_LINK])
        {
            return Err(ConfigError::new(
                format!("exempt_links[{i}]"),
                "must not be the lamp",
            ));
        }
        Ok(())
    }

    /// `clearance`, `resolution` and `watchdog_joint_tolerance`.
    fn validate_distances(&self) -> Result<(), ConfigError> {
        if !(self.clearance.is_finite() && self.clearance > 0.0 && self.clearance < 0.5) {
            return Err(ConfigError::new(
                "clearance",
                format!("must be in (0, 0.5) m, got {}", self.clearance),
            ));
        }
        if !(self.resolution.is_finite()
            && self.resolution > 0.0
            && self.resolution < self.clearance)
        {
            return Err(ConfigError::new(
                "resolution",
                format!(
                    "must be positive and below clearance ({}), got {}",
                    self.clearance, self.resolution
                ),
            ));
        }
        validate::non_negative("watchdog_joint_tolerance", self.watchdog_joint_tolerance)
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

/// Whether `link` is among the link `names`.
pub(super) fn l_exempt(names: &[String], link: usize) -> bool {
    names.iter().any(|n| n == LINK_NAMES[link])
}
