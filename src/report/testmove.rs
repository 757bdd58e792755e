//! Fig. 5: a straight transversal test move of the lamp in small steps, on the rapier arm,
//! watched by the cameras: the image coordinates rise in 0.5-pixel plateaus, and repeating the
//! path (five round trips) broadens the flanks only by the arm's repeatability.
//!
//! The move itself is measured by `crate::study` (`study::test_move`, with either detector
//! method: `study::test_move_with`); here are its record
//! and its chart.

use super::plot::{Plot, Series, Style, palette};
use nalgebra::Vector4;

/// One observation of the test move.
#[derive(Debug, Clone, Copy)]
pub struct TestPoint {
    /// Commanded displacement along the path (m).
    pub commanded: f64,
    /// True displacement of the lamp along the path (m).
    pub displacement: f64,
    /// Detected image coordinates (pixels).
    pub u: Vector4<f64>,
}

/// The chart of Fig. 5: the four image coordinates against the lamp's displacement (mm), each
/// relative to the first point. Empty if there are no points.
pub fn test_move_plot(pts: &[TestPoint]) -> Plot {
    test_move_plot_titled(pts, "Fig. 5: straight transversal test move, 5 round trips")
}

/// [`test_move_plot`] with a title of one's own.
pub fn test_move_plot_titled(pts: &[TestPoint], title: &str) -> Plot {
    let u0 = pts.first().map(|p| p.u).unwrap_or_else(Vector4::zeros);
    // Offsets so the four curves lie apart, as in the paper ("with arbitrary offsets").
    let series = (0..4)
        .map(|i| Series {
            label: format!("u{}", i + 1),
            points: pts
                .iter()
                .map(|p| (p.displacement * 1e3, p.u[i] - u0[i] + 4.0 * i as f64))
                .collect(),
            color: palette(i),
            style: Style::Points { size: 2 },
        })
        .collect();
    Plot {
        title: title.into(),
        x_label: "displacement (mm)".into(),
        y_label: "image coordinate (pixel, arbitrary offsets)".into(),
        series,
        ..Default::default()
    }
}
