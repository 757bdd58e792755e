//! Grouped bar charts with interval whiskers ([`Bars`]), drawn with plotters into PNG and SVG:
//! the benchmark's figure per metric (groups: the scenarios; bars: the policies; the legend in
//! a column of its own; a log axis where positive means span more than 20x).

use super::ReportError;
use super::plot::{count_label, log_ticks, palette, register_font, rgb_len, write_file, write_png};
use plotters::prelude::*;
use std::path::Path;

/// A bar's value: its mean and, if known, its interval `(lo, hi)`; `None` leaves a gap.
pub type BarValue = Option<(f64, Option<(f64, f64)>)>;

/// One grouped bar chart: per group (x), one bar per series with its mean and, if known, its
/// interval `(lo, hi)`; a missing value leaves a gap.
#[derive(Debug, Clone, Default)]
pub struct Bars {
    pub title: String,
    pub y_label: String,
    pub groups: Vec<String>,
    /// (label, per group: `(mean, interval)`).
    pub series: Vec<(String, Vec<BarValue>)>,
    /// The values are counts: the y axis is labelled with integers ([`count_label`]).
    pub integer: bool,
}

fn err(path: &Path, e: impl std::fmt::Display) -> ReportError {
    ReportError::Plot {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// Means spanning more than this factor, all positive, get a log axis: the benchmark's
/// errors run from the learners' 1.5 mm to the servo's 90 mm, and on a linear axis the
/// learners' bars and whiskers were a few pixels high.
const LOG_SPAN: f64 = 20.0;

/// The finite values of `b`: the means, and the interval ends with them.
fn values(b: &Bars, with_intervals: bool) -> impl Iterator<Item = f64> + '_ {
    b.series
        .iter()
        .flat_map(|(_, v)| v.iter().flatten())
        .flat_map(move |(m, ci)| {
            let (a, z) = ci.filter(|_| with_intervals).unwrap_or((*m, *m));
            [*m, a, z]
        })
        .filter(|x| x.is_finite())
}

/// The smallest and largest of `values`.
fn span(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |r, x| {
        Some(r.map_or((x, x), |(lo, hi): (f64, f64)| (lo.min(x), hi.max(x))))
    })
}

/// Whether `b` is drawn on a log axis: not counts, every mean positive, the means spanning more
/// than [`LOG_SPAN`]. Interval ends below the axis (a t interval of few seeds may reach below
/// zero) are cut at its bottom; so on a linear axis at 0 when no mean is negative.
fn log_axis(b: &Bars) -> bool {
    !b.integer && span(values(b, false)).is_some_and(|(lo, hi)| lo > 0.0 && hi / lo > LOG_SPAN)
}

/// Draw the bars, whiskers and axes of `b` on `$area` with the y coordinate `$y` (a linear or
/// a log range), the bars rising from `$base`, the whiskers cut at `$floor` (the axis's bottom
/// where it is cut).
macro_rules! draw_bars {
    ($area:expr, $b:expr, $path:expr, $y:expr, $base:expr, $floor:expr) => {{
        let (b, path, base, floor): (&Bars, &Path, f64, f64) = ($b, $path, $base, $floor);
        let n = b.groups.len().max(1) as f64;
        let groups = b.groups.clone();
        let integer = b.integer;
        let mut chart = ChartBuilder::on($area)
            .caption(&b.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(60)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..n, $y)
            .map_err(|e| err(path, e))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(groups.len() * 2 + 1)
            .x_label_formatter(&|x| {
                let k = x - x.floor();
                if (k - 0.5).abs() < 1e-6 {
                    groups.get(x.floor() as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|y| {
                if integer {
                    count_label(*y)
                } else {
                    format!("{y}")
                }
            })
            .y_desc(b.y_label.as_str())
            .label_style(("sans-serif", 12))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| err(path, e))?;
        let k = b.series.len().max(1) as f64;
        let width = 0.8 / k;
        for (s, (_, v)) in b.series.iter().enumerate() {
            let color = palette(s);
            let x0 = |g: usize| g as f64 + 0.1 + s as f64 * width;
            let rects = v.iter().enumerate().filter_map(|(g, m)| {
                m.map(|(mean, _)| {
                    Rectangle::new([(x0(g), base), (x0(g) + width * 0.9, mean)], color.filled())
                })
            });
            chart.draw_series(rects).map_err(|e| err(path, e))?;
            let whiskers = v.iter().enumerate().filter_map(|(g, m)| {
                let (_, ci) = (*m)?;
                let (a, z) = ci?;
                let c = x0(g) + width * 0.45;
                Some(PathElement::new(
                    vec![(c, a.max(floor)), (c, z)],
                    BLACK.stroke_width(2),
                ))
            });
            chart.draw_series(whiskers).map_err(|e| err(path, e))?;
        }
    }};
}

/// Width (pixels) of the legend's column right of the chart: outside it, so that it covers no
/// bar.
const LEGEND_WIDTH: u32 = 150;

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    b: &Bars,
    path: &Path,
) -> Result<(), ReportError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let (w, _) = root.dim_in_pixel();
    let (chart_area, legend_area) = root.split_horizontally(w.saturating_sub(LEGEND_WIDTH));
    let (lo, hi) = span(values(b, true)).unwrap_or((0.0, 1.0));
    if log_axis(b) {
        // From half the smallest mean (or positive interval end) to a factor above
        // the largest value, the 1-2-5 ticks of every decade between.
        let lo = span(values(b, true).filter(|x| *x > 0.0)).map_or(1.0, |r| r.0);
        let (y0, y1) = (lo / 2.0, hi * 1.3);
        let ticks = log_ticks(y0, y1);
        draw_bars!(
            &chart_area,
            b,
            path,
            (y0..y1).log_scale().with_key_points(ticks),
            y0,
            y0
        );
    } else {
        // Means that are all non-negative (errors, counts) put the axis at 0, and an
        // interval reaching below (a t interval of few seeds) is cut there.
        let nonnegative = span(values(b, false)).is_none_or(|(m, _)| m >= 0.0);
        let lo = if nonnegative { 0.0 } else { lo.min(0.0) };
        let (lo, mut hi) = (lo, hi.max(0.0));
        if hi <= lo {
            hi = lo + 1.0;
        }
        let pad = 0.08 * (hi - lo);
        draw_bars!(
            &chart_area,
            b,
            path,
            (lo - if lo < 0.0 { pad } else { 0.0 })..(hi + pad),
            0.0,
            if nonnegative { 0.0 } else { f64::NEG_INFINITY }
        );
    }
    // The legend: a swatch and the policy's name per series, top to bottom.
    for (s, (label, _)) in b.series.iter().enumerate() {
        let y = 48 + 22 * s as i32;
        legend_area
            .draw(&Rectangle::new([(8, y), (20, y + 12)], palette(s).filled()))
            .map_err(|e| err(path, e))?;
        legend_area
            .draw(&Text::new(
                label.as_str(),
                (26, y - 1),
                ("sans-serif", 13).into_font().color(&BLACK),
            ))
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))?;
    Ok(())
}

/// Draw `b` into `<base>.png` and `<base>.svg`.
pub fn save_bars(b: &Bars, base: &Path) -> Result<(), ReportError> {
    register_font();
    let size = (220 + LEGEND_WIDTH + 160 * b.groups.len() as u32, 520);
    let png = base.with_extension("png");
    let mut rgb = vec![0u8; rgb_len(size)];
    draw(
        BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area(),
        b,
        &png,
    )?;
    write_png(&png, &rgb, size)?;
    let svg = base.with_extension("svg");
    let mut text = String::new();
    draw(
        SVGBackend::with_string(&mut text, size).into_drawing_area(),
        b,
        &svg,
    )?;
    write_file(&svg, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::{Bars, log_axis};

    fn bars(values: &[f64], integer: bool) -> Bars {
        Bars {
            series: values
                .iter()
                .map(|&v| ("p".to_string(), vec![Some((v, Some((0.9 * v, 1.1 * v))))]))
                .collect(),
            groups: vec!["g".into()],
            integer,
            ..Bars::default()
        }
    }

    #[test]
    fn errors_spanning_more_than_twenty_times_get_a_log_axis_and_counts_never_do() {
        // The learners' 1.6 mm beside the servo's 80 mm: log.
        assert!(log_axis(&bars(&[1.6, 1.7, 80.0], false)));
        // Means within 20x: linear.
        assert!(!log_axis(&bars(&[1.6, 25.0], false)));
        // A zero (no failed trial) cannot go on a log axis.
        assert!(!log_axis(&bars(&[0.0, 1.6, 80.0], false)));
        // An interval reaching below zero does not keep positive means off it.
        let mut b = bars(&[1.6, 80.0], false);
        b.series[0].1[0] = Some((1.6, Some((-3.0, 6.2))));
        assert!(log_axis(&b));
        // Counts stay on their integer axis.
        assert!(!log_axis(&bars(&[2.0, 900.0], true)));
    }
}
