//! Units on the wire: encoder counts of the joints (with the PUMA's resolution) and
//! micrometres of the lamp position.

use crate::robot::Joints;
use nalgebra::Point3;

/// PUMA 560/562 encoder resolution of joints 1-3: 173.92, 239.59 and 149.18 counts per degree
/// (the conversion factors of the Mark III servo boards, as published for the 560 by Graves,
/// comp.robotics, 4 Oct 1990), i.e. about 9965, 13727 and 8547 counts per radian: steps of
/// 1.0e-4, 7.3e-5 and 1.17e-4 rad, a rounding error of at most 5.9e-5 rad.
pub const PUMA_COUNTS_PER_DEGREE: [f64; 3] = [173.92, 239.59, 149.18];

/// The PUMA encoder resolution in counts per radian.
pub fn puma_counts_per_rad() -> [f64; 3] {
    PUMA_COUNTS_PER_DEGREE.map(|c| c * 180.0 / std::f64::consts::PI)
}

/// Conversion between joint angles (rad) and encoder counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncoderScale {
    pub counts_per_rad: [f64; 3],
}

impl EncoderScale {
    /// Counts nearest to `q`; `None` if an angle is not finite or beyond the i32 range.
    pub fn to_counts(&self, q: &Joints) -> Option<[i32; 3]> {
        let mut c = [0i32; 3];
        for k in 0..3 {
            let v = (q[k] * self.counts_per_rad[k]).round();
            if !(v.is_finite() && v >= i32::MIN as f64 && v <= i32::MAX as f64) {
                return None;
            }
            c[k] = v as i32;
        }
        Some(c)
    }

    /// Angles (rad) of encoder counts.
    pub fn to_rad(&self, c: &[i32; 3]) -> Joints {
        Joints::from_fn(|k, _| c[k] as f64 / self.counts_per_rad[k])
    }

    /// Joint limits (rad) to counts, rounded inwards so that every count inside is inside.
    pub fn limits_to_counts(&self, limits: &[(f64, f64); 3]) -> [[i32; 2]; 3] {
        std::array::from_fn(|k| {
            let s = self.counts_per_rad[k];
            [
                (limits[k].0 * s).ceil() as i32,
                (limits[k].1 * s).floor() as i32,
            ]
        })
    }

    /// Counts limits to radians.
    pub fn limits_to_rad(&self, limits: &[[i32; 2]; 3]) -> [(f64, f64); 3] {
        std::array::from_fn(|k| {
            let s = self.counts_per_rad[k];
            (limits[k][0] as f64 / s, limits[k][1] as f64 / s)
        })
    }
}

/// A position (m) in micrometres, as the lamp field carries it; `None` beyond +-2147 m.
pub fn to_micrometres(p: &Point3<f64>) -> Option<[i32; 3]> {
    let mut out = [0i32; 3];
    for k in 0..3 {
        let v = (p[k] * 1e6).round();
        if !(v.is_finite() && v.abs() <= i32::MAX as f64) {
            return None;
        }
        out[k] = v as i32;
    }
    Some(out)
}

/// A lamp field (micrometres) in metres.
pub fn from_micrometres(um: &[i32; 3]) -> Point3<f64> {
    Point3::new(
        um[0] as f64 * 1e-6,
        um[1] as f64 * 1e-6,
        um[2] as f64 * 1e-6,
    )
}
