//! Line and scatter plots as data ([`Plot`]), drawn with plotters into PNG and SVG alike.

use super::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Display;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

/// Register the bundled DejaVu Sans as plotters' "sans-serif" (no system fonts needed).
pub(crate) fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    Line { width: u32 },
    Dashed,
    Points { size: u32 },
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub style: Style,
}

/// One chart.
#[derive(Debug, Clone, Default)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    /// The x axis is a count (trials, units N): its ticks are labelled as integers
    /// ([`count_label`]).
    pub x_counts: bool,
    pub y_label: String,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub log_y: bool,
    /// y grows downwards (image coordinates).
    pub flip_y: bool,
    pub series: Vec<Series>,
    /// Vertical markers (x, label).
    pub vlines: Vec<(f64, String)>,
    /// Line segments drawn without legend (e.g. SOM lattice edges).
    pub segments: Vec<((f64, f64), (f64, f64))>,
}

/// A colour per curve index.
pub fn palette(i: usize) -> RGBColor {
    const C: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

fn ranges(p: &Plot) -> ((f64, f64), (f64, f64)) {
    let pts = p
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|(x, y)| x.is_finite() && y.is_finite() && (!p.log_y || *y > 0.0));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, if p.log_y { 0.1 } else { 0.0 }, 1.0);
    }
    if x1 - x0 < 1e-12 {
        x1 = x0 + 1.0;
    }
    if y1 - y0 < 1e-12 {
        y1 = y0 + 1.0;
    }
    let xr = p.x_range.unwrap_or((x0, x1));
    let yr = p.y_range.unwrap_or(if p.log_y {
        (y0 * 0.8, y1 * 1.25)
    } else {
        (y0 - 0.05 * (y1 - y0), y1 + 0.05 * (y1 - y0))
    });
    (xr, yr)
}

/// The label of a tick on an axis of counts (trials, units N, moves, steps): the count as an
/// integer (`500`, where plotters' own formatter writes `500.0`), and nothing at a tick between
/// two counts (the 0.2 steps plotters puts on a short axis), so that no two ticks read alike.
pub fn count_label(x: f64) -> String {
    let n = x.round();
    if (x - n).abs() <= 1e-6 {
        format!("{}", n as i64)
    } else {
        String::new()
    }
}

/// The 1-2-5 values of each decade between `lo` and `hi` (`lo > 0`), for a log axis's labels.
pub(super) fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mut decade = 10f64.powf(lo.log10().floor());
    while decade <= hi && ticks.len() < 60 {
        for m in [1.0, 2.0, 5.0] {
            let v = m * decade;
            if v >= lo && v <= hi {
                ticks.push(v);
            }
        }
        decade *= 10.0;
    }
    ticks
}

/// A plotters error, for the plot written to `path`.
fn plot_error(path: &Path, e: impl Display) -> ReportError {
    ReportError::Plot {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

macro_rules! draw_chart {
    ($area:expr, $p:expr, $path:expr, $xr:expr, $yspec:expr) => {{
        let p = $p;
        let path: &Path = $path;
        let mut chart = ChartBuilder::on($area)
            .caption(&p.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(38)
            .y_label_area_size(58)
            .build_cartesian_2d($xr, $yspec)
            .map_err(|e| plot_error(path, e))?;
        let counts = |x: &f64| count_label(*x);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(p.x_label.as_str())
            .y_desc(p.y_label.as_str())
            .label_style(("sans-serif", 13))
            .light_line_style(RGBColor(235, 235, 235));
        if p.x_counts {
            mesh.x_label_formatter(&counts);
        }
        mesh.draw().map_err(|e| plot_error(path, e))?;
        for &((ax, ay), (bx, by)) in &p.segments {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(ax, ay), (bx, by)],
                    RGBColor(170, 170, 170).stroke_width(1),
                )))
                .map_err(|e| plot_error(path, e))?;
        }
        for (x, label) in &p.vlines {
            let (y0, y1) = (chart.y_range().start, chart.y_range().end);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(*x, y0), (*x, y1)],
                    BLACK.stroke_width(1),
                )))
                .map_err(|e| plot_error(path, e))?
                .label(label.as_str());
        }
        for s in &p.series {
            let color = s.color;
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite() && (!p.log_y || *y > 0.0))
                .collect();
            let anno = match s.style {
                Style::Line { width } => {
                    chart.draw_series(LineSeries::new(pts, color.stroke_width(width)))
                }
                Style::Dashed => {
                    chart.draw_series(DashedLineSeries::new(pts, 6, 4, color.stroke_width(2)))
                }
                Style::Points { size } => chart.draw_series(
                    pts.into_iter()
                        .map(|(x, y)| Circle::new((x, y), size, color.filled())),
                ),
            }
            .map_err(|e| plot_error(path, e))?;
            if !s.label.is_empty() {
                anno.label(s.label.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
                });
            }
        }
        if p.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .label_font(("sans-serif", 12))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| plot_error(path, e))?;
        }
    }};
}

/// Draw `p` into `area` of the file `path` (named in errors).
fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Plot,
    path: &Path,
) -> Result<(), ReportError>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = ranges(p);
    if p.log_y {
        // plotters labels a log axis from the first power of ten inside it: Fig. 9, from 1.1
        // to 60 mm, had labels only from 10 mm up, where no fine-move curve lies. Give it
        // 1-2-5 ticks over the whole range instead.
        let ticks = log_ticks(y0, y1);
        draw_chart!(
            area,
            p,
            path,
            x0..x1,
            (y0..y1).log_scale().with_key_points(ticks)
        );
    } else if p.flip_y {
        draw_chart!(area, p, path, x0..x1, y1..y0);
    } else {
        draw_chart!(area, p, path, x0..x1, y0..y1);
    }
    Ok(())
}

/// Draw `plots` in a grid of `cols` columns into `<base>.png` and `<base>.svg`.
pub fn save_grid(
    plots: &[Plot],
    cols: usize,
    cell: (u32, u32),
    base: &Path,
) -> Result<(), ReportError> {
    register_font();
    let cols = cols.max(1);
    let rows = plots.len().div_ceil(cols);
    let size = (cell.0 * cols as u32, cell.1 * rows as u32);
    let png = base.with_extension("png");
    let svg = base.with_extension("svg");
    let mut rgb = vec![0u8; rgb_len(size)];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(&png, e))?;
        for (area, p) in root.split_evenly((rows, cols)).iter().zip(plots) {
            draw(area, p, &png)?;
        }
        root.present().map_err(|e| plot_error(&png, e))?;
    }
    write_png(&png, &rgb, size)?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(&svg, e))?;
        for (area, p) in root.split_evenly((rows, cols)).iter().zip(plots) {
            draw(area, p, &svg)?;
        }
        root.present().map_err(|e| plot_error(&svg, e))?;
    }
    write_file(&svg, text.as_bytes())
}

/// The bytes of an RGB image of `size` pixels, as plotters draws into it.
pub(super) fn rgb_len(size: (u32, u32)) -> usize {
    size.0 as usize * size.1 as usize * 3
}

/// Encode an RGB image that plotters drew in memory as a PNG (with the `image` crate the
/// camera snapshots use, rather than plotters' own encoder, which would build a second version of
/// `image` and `png`) and write it atomically, like every results file.
pub(super) fn write_png(path: &Path, rgb: &[u8], size: (u32, u32)) -> Result<(), ReportError> {
    use image::ImageEncoder;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(rgb, size.0, size.1, image::ExtendedColorType::Rgb8)
        .map_err(|e| plot_error(path, e))?;
    write_file(path, &bytes)
}

/// Write a figure file atomically (`experiment::output::write_atomic`).
pub(super) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    crate::experiment::output::write_atomic(path, bytes).map_err(|source| ReportError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// One plot into `<base>.png` and `<base>.svg`.
pub fn save(plot: &Plot, base: &Path) -> Result<(), ReportError> {
    save_grid(std::slice::from_ref(plot), 1, (900, 560), base)
}

#[cfg(test)]
mod tests {
    use super::count_label;

    #[test]
    fn a_count_is_labelled_as_an_integer_and_a_tick_between_counts_not_at_all() {
        assert_eq!(count_label(500.0), "500");
        assert_eq!(count_label(4000.0), "4000");
        assert_eq!(count_label(100.0), "100");
        assert_eq!(count_label(0.0), "0");
        assert_eq!(count_label(-0.0), "0");
        // A tick that is a count but for rounding in plotters' arithmetic (3 x 0.1 x 10).
        assert_eq!(count_label(0.1 * 3.0 * 10.0), "3");
        assert_eq!(count_label(2999.9999999), "3000");
        // Between two counts: no label (a short axis ticked every 0.2 reads 0, 1, 2).
        assert_eq!(count_label(0.2), "");
        assert_eq!(count_label(2.5), "");
        assert_eq!(count_label(1.0 - 1e-3), "");
    }
}
