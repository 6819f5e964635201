//! # tiltlab-plot
//!
//! The plotting layer of tiltlab: plain-data figure descriptions rendered to SVG and PNG.
//! `tiltlab-figures` draws every thesis picture through it; it is the only crate that links
//! `plotters` and embeds the font (`assets/fonts/DejaVuSans.ttf`, registered once per process).
//!
//! Every drawing function takes a *path stem* such as `figures/fig-2-3/plot`
//! and writes both `<stem>.svg` and `<stem>.png` (parent directories are
//! created), returning the list of files written.
//!
//! The inputs are plain data (vectors of `f64`, strings, palette indices), so
//! this crate has no dependency on the other tiltlab crates. Non-finite
//! values never cause a panic: they are skipped (line plots break the line,
//! heatmaps draw a grey "no data" cell). A figure with nothing drawable at
//! all is reported as [`PlotError::EmptyData`].
//!
//! Available figure kinds:
//!
//! * [`line_plot`] – curves, scatter markers, shaded vertical bands and
//!   vertical reference lines ([`LinePlot`]);
//! * [`heatmap`] – a scalar field on a rectilinear grid with a colour bar and
//!   iso-line overlays ([`Heatmap`], [`contour_segments`]);
//! * [`scene3d`] – translucent, shaded polyhedra in an orthographic 3-D view
//!   ([`Scene3d`]);
//! * [`polygon_plot`] – 2-D polygons and circles at equal aspect ratio
//!   ([`PolygonPlot`]);
//! * [`table_picture`] – a table rendered as an image ([`TablePicture`]).

mod contour;
pub mod ellipses;
mod font;
mod heatmap;
mod line;
mod polygon;
mod scene3d;
mod table;

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub use contour::contour_segments;
pub use heatmap::{ContourOverlay, Heatmap, heatmap};
pub use line::{Band, LegendPosition, LinePlot, Series, SeriesStyle, VLine, line_plot};
pub use polygon::{Circle, Polygon2, PolygonPlot, polygon_plot};
pub use scene3d::{Mesh, Scene3d, scene3d};
pub use table::{TablePicture, table_picture, table_picture_size};

/// Default picture size in pixels (width, height).
pub const DEFAULT_SIZE: (u32, u32) = (900, 650);

/// Largest accepted picture side in pixels.
pub const MAX_SIDE: u32 = 8_192;

/// Errors produced by the drawing functions.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// Creating an output directory failed.
    #[error("cannot create {}: {source}", path.display())]
    Io {
        /// The directory or file concerned.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The drawing backend reported an error (including failing to write the
    /// file).
    #[error("drawing {} failed: {message}", path.display())]
    Backend {
        /// The output file being drawn.
        path: PathBuf,
        /// The backend's error message.
        message: String,
    },
    /// There is nothing drawable in the figure.
    #[error("nothing to draw: {what} has no finite data")]
    EmptyData {
        /// Which part of the figure is empty.
        what: &'static str,
    },
    /// A data array has the wrong length.
    #[error("shape mismatch in {what}: expected {expected} values, got {got}")]
    Shape {
        /// Which array is wrong.
        what: &'static str,
        /// The expected number of elements.
        expected: usize,
        /// The actual number of elements.
        got: usize,
    },
    /// The requested picture size is zero or too large.
    #[error("invalid picture size {width}x{height} (each side must be 64..={MAX_SIDE})")]
    InvalidSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
    },
    /// An axis or grid is unusable (non-finite, not increasing, degenerate).
    #[error("invalid axis {what}: {reason}")]
    InvalidAxis {
        /// Which axis.
        what: &'static str,
        /// Why it is invalid.
        reason: &'static str,
    },
    /// The embedded font could not be registered with plotters.
    #[error("the embedded font could not be registered")]
    Font,
}

/// A labelled point drawn as a distinct dot with its text next to it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Marker {
    /// x coordinate (data units).
    pub x: f64,
    /// y coordinate (data units).
    pub y: f64,
    /// Text drawn next to the dot (may be empty).
    pub label: String,
}

impl Marker {
    /// Creates a marker.
    pub fn new(x: f64, y: f64, label: impl Into<String>) -> Self {
        Self {
            x,
            y,
            label: label.into(),
        }
    }
}

/// The colour palette used by all figures (a colour-blind friendly,
/// Tableau-10 like cycle); indices wrap around.
pub fn palette(i: usize) -> RGBColor {
    const COLORS: [RGBColor; 10] = [
        RGBColor(31, 119, 180),  // blue
        RGBColor(255, 127, 14),  // orange
        RGBColor(44, 160, 44),   // green
        RGBColor(214, 39, 40),   // red
        RGBColor(148, 103, 189), // purple
        RGBColor(140, 86, 75),   // brown
        RGBColor(227, 119, 194), // pink
        RGBColor(127, 127, 127), // grey
        RGBColor(188, 189, 34),  // olive
        RGBColor(23, 190, 207),  // cyan
    ];
    COLORS[i % COLORS.len()]
}

// ---------------------------------------------------------------------------
// Crate-internal rendering machinery.
// ---------------------------------------------------------------------------

/// Result of drawing onto one backend; errors are stringified.
pub(crate) type DrawResult = Result<(), String>;

/// A prepared (validated) figure that can draw itself onto any backend.
pub(crate) trait Render {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Converts any displayable error into a message.
pub(crate) trait Msg<T> {
    fn msg(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Display> Msg<T> for Result<T, E> {
    fn msg(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

/// `stem` + `.ext` (appended, so dots inside the stem are kept).
fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Checks a requested picture size.
pub(crate) fn check_size(size: (u32, u32)) -> Result<(), PlotError> {
    let ok = |v: u32| (64..=MAX_SIDE).contains(&v);
    if ok(size.0) && ok(size.1) {
        Ok(())
    } else {
        Err(PlotError::InvalidSize {
            width: size.0,
            height: size.1,
        })
    }
}

/// Writes `<stem>.svg` and `<stem>.png` using the same renderer.
pub(crate) fn write_both<R: Render>(
    stem: &Path,
    size: (u32, u32),
    figure: &R,
) -> Result<Vec<PathBuf>, PlotError> {
    font::ensure_font()?;
    check_size(size)?;
    if let Some(parent) = stem.parent()
        && !parent.as_os_str().is_empty()
    {
        std::fs::create_dir_all(parent).map_err(|source| PlotError::Io {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    let svg = with_suffix(stem, "svg");
    let png = with_suffix(stem, "png");
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_all(&root, figure).map_err(|message| PlotError::Backend {
            path: svg.clone(),
            message,
        })?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw_all(&root, figure).map_err(|message| PlotError::Backend {
            path: png.clone(),
            message,
        })?;
    }
    Ok(vec![svg, png])
}

fn draw_all<DB: DrawingBackend, R: Render>(
    root: &DrawingArea<DB, Shift>,
    figure: &R,
) -> DrawResult {
    root.fill(&WHITE).msg()?;
    figure.render(root)?;
    root.present().msg()
}

// ---------------------------------------------------------------------------
// Shared helpers.
// ---------------------------------------------------------------------------

/// Text style in the embedded sans-serif font.
pub(crate) fn text_style(size: f64) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", size).into_font()).color(&BLACK)
}

/// Text style with an anchor.
pub(crate) fn anchored(size: f64, h: HPos, v: VPos) -> TextStyle<'static> {
    text_style(size).pos(Pos::new(h, v))
}

/// Running min/max of finite values.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds {
    pub min: f64,
    pub max: f64,
}

impl Bounds {
    pub fn new() -> Self {
        Self {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }

    pub fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.min = self.min.min(v);
            self.max = self.max.max(v);
        }
    }

    pub fn is_empty(&self) -> bool {
        self.min > self.max
    }

    /// Range padded by `frac` of its span on both sides; a zero span gets a
    /// unit-ish padding. Fails when the span is not representable.
    pub fn padded(&self, frac: f64, what: &'static str) -> Result<(f64, f64), PlotError> {
        if self.is_empty() {
            return Err(PlotError::EmptyData { what });
        }
        let span = self.max - self.min;
        if !span.is_finite() {
            return Err(PlotError::InvalidAxis {
                what,
                reason: "data span is too large",
            });
        }
        let pad = if span > 0.0 {
            span * frac
        } else {
            (self.min.abs() * 0.1).max(0.5)
        };
        let lo = self.min - pad;
        let hi = self.max + pad;
        if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
            return Err(PlotError::InvalidAxis {
                what,
                reason: "data span is too large",
            });
        }
        Ok((lo, hi))
    }
}

/// Widens one of the ranges so that both have the same units per pixel.
pub(crate) fn equalize(
    xr: (f64, f64),
    yr: (f64, f64),
    pw: u32,
    ph: u32,
) -> ((f64, f64), (f64, f64)) {
    let (pw, ph) = (f64::from(pw.max(1)), f64::from(ph.max(1)));
    let upp = ((xr.1 - xr.0) / pw).max((yr.1 - yr.0) / ph);
    let (cx, cy) = ((xr.0 + xr.1) / 2.0, (yr.0 + yr.1) / 2.0);
    let (hx, hy) = (upp * pw / 2.0, upp * ph / 2.0);
    ((cx - hx, cx + hx), (cy - hy, cy + hy))
}

/// Validates a user-supplied axis range.
pub(crate) fn check_range(r: (f64, f64), what: &'static str) -> Result<(f64, f64), PlotError> {
    let (lo, hi) = r;
    if lo.is_finite() && hi.is_finite() && hi > lo && (hi - lo).is_finite() {
        Ok((lo, hi))
    } else {
        Err(PlotError::InvalidAxis {
            what,
            reason: "range must be finite and increasing",
        })
    }
}

/// A "nice" tick step for a span divided into about `target` intervals.
pub(crate) fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return 0.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let nice = if norm < 1.5 {
        1.0
    } else if norm < 3.0 {
        2.0
    } else if norm < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Nice tick values within `[lo, hi]` and the step used.
pub(crate) fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let step = nice_step(hi - lo, target);
    if step <= 0.0 || !step.is_finite() {
        return (Vec::new(), 0.0);
    }
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    if !(first.is_finite() && last.is_finite()) || last < first || last - first > 1000.0 {
        return (Vec::new(), step);
    }
    let n = (last - first) as i64;
    let ticks = (0..=n)
        .map(|k| {
            let v = (first + k as f64) * step;
            if v.abs() < step * 1e-6 { 0.0 } else { v }
        })
        .collect();
    (ticks, step)
}

/// Formats a tick value with a precision suited to `step`.
pub(crate) fn fmt_tick(v: f64, step: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let v = if v == 0.0 { 0.0 } else { v };
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e6).contains(&a) {
        return format!("{v:.1e}");
    }
    let dec = if step >= 1.0 || step <= 0.0 || !step.is_finite() {
        0
    } else {
        ((-step.log10()).ceil().max(0.0) as usize).min(8)
    };
    let s = format!("{v:.dec$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Formatter closure for a plotters mesh over `[lo, hi]`.
pub(crate) fn axis_formatter(lo: f64, hi: f64, n: usize) -> impl Fn(&f64) -> String {
    // plotters picks its own key points; we only pick the precision.
    let step = nice_step(hi - lo, n);
    move |v: &f64| fmt_tick(*v, step)
}

/// Clips the segment `a`–`b` to the rectangle (Liang–Barsky).
pub(crate) fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    let checks = [
        (-dx, a.0 - xr.0),
        (dx, xr.1 - a.0),
        (-dy, a.1 - yr.0),
        (dy, yr.1 - a.1),
    ];
    for (p, q) in checks {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Splits a polyline at non-finite points and clips it to the rectangle.
pub(crate) fn clip_polyline(
    pts: &[(f64, f64)],
    xr: (f64, f64),
    yr: (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let inside = |p: &(f64, f64)| p.0 >= xr.0 && p.0 <= xr.1 && p.1 >= yr.0 && p.1 <= yr.1;
    let mut prev: Option<(f64, f64)> = None;
    for p in pts {
        if !finite(p) {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            prev = None;
            continue;
        }
        match prev {
            None => {
                if inside(p) {
                    cur.push(*p);
                }
            }
            Some(a) => match clip_segment(a, *p, xr, yr) {
                Some((c0, c1)) => {
                    if cur.last() != Some(&c0) {
                        if cur.len() > 1 {
                            out.push(std::mem::take(&mut cur));
                        }
                        cur.clear();
                        cur.push(c0);
                    }
                    cur.push(c1);
                    if c1 != *p {
                        // Left the rectangle.
                        if cur.len() > 1 {
                            out.push(std::mem::take(&mut cur));
                        }
                        cur.clear();
                    }
                }
                None => {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            },
        }
        prev = Some(*p);
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// Cartesian 2-D chart over `f64` axes.
pub(crate) type Chart2d<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws labelled markers (dark dots with a white rim and text) inside the
/// chart; markers outside the axis ranges or non-finite are skipped.
pub(crate) fn draw_markers<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    markers: &[Marker],
    xr: (f64, f64),
    yr: (f64, f64),
) -> DrawResult {
    let (px_range, _) = chart.plotting_area().get_pixel_range();
    let x_split = px_range.start + (px_range.end - px_range.start) * 3 / 4;
    for m in markers {
        if !(m.x.is_finite() && m.y.is_finite()) {
            continue;
        }
        if m.x < xr.0 || m.x > xr.1 || m.y < yr.0 || m.y > yr.1 {
            continue;
        }
        let (px, _) = chart.backend_coord(&(m.x, m.y));
        let right = px > x_split;
        let style = if right {
            anchored(14.0, HPos::Right, VPos::Bottom)
        } else {
            anchored(14.0, HPos::Left, VPos::Bottom)
        };
        let dx = if right { -8 } else { 8 };
        let dot = EmptyElement::at((m.x, m.y))
            + plotters::element::Circle::new((0, 0), 7, WHITE.filled())
            + plotters::element::Circle::new((0, 0), 5, RGBColor(20, 20, 20).filled());
        chart.plotting_area().draw(&dot).msg()?;
        if m.label.is_empty() {
            continue;
        }
        halo_text(chart, (m.x, m.y), (dx, -6), &m.label, &style)?;
    }
    Ok(())
}

/// Draws `text` at data point `at` shifted by `offset` pixels, with a white
/// halo so it stays readable on dark or busy backgrounds.
pub(crate) fn halo_text<DB: DrawingBackend>(
    chart: &Chart2d<'_, DB>,
    at: (f64, f64),
    offset: (i32, i32),
    text: &str,
    style: &TextStyle<'static>,
) -> DrawResult {
    const HALO: [(i32, i32); 8] = [
        (-1, -1),
        (1, -1),
        (-1, 1),
        (1, 1),
        (0, -2),
        (0, 2),
        (-2, 0),
        (2, 0),
    ];
    let halo = style.color(&WHITE);
    for (ox, oy) in HALO {
        let elem = EmptyElement::at(at)
            + Text::new(
                text.to_string(),
                (offset.0 + ox, offset.1 + oy),
                halo.clone(),
            );
        chart.plotting_area().draw(&elem).msg()?;
    }
    let elem = EmptyElement::at(at) + Text::new(text.to_string(), offset, style.clone());
    chart.plotting_area().draw(&elem).msg()
}

#[cfg(test)]
pub(crate) mod test_util {
    use std::path::Path;

    /// Directory for a visual gallery of the test figures
    /// (`TILTLAB_PLOT_GALLERY=/tmp/gallery cargo test -p tiltlab-plot`).
    pub fn gallery(name: &str) -> Option<std::path::PathBuf> {
        std::env::var_os("TILTLAB_PLOT_GALLERY").map(|d| std::path::PathBuf::from(d).join(name))
    }

    /// Reads width and height from a PNG file's IHDR chunk.
    pub fn png_size(path: &Path) -> (u32, u32) {
        let bytes = std::fs::read(path).expect("read png");
        assert!(bytes.len() > 24, "png too short");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "png signature");
        assert_eq!(&bytes[12..16], b"IHDR");
        let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
        let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
        (w, h)
    }

    /// Checks the two written files of a figure.
    pub fn check_outputs(files: &[std::path::PathBuf], size: (u32, u32), title: &str) {
        assert_eq!(files.len(), 2, "{files:?}");
        let svg = files
            .iter()
            .find(|p| p.extension().is_some_and(|e| e == "svg"))
            .expect("svg listed");
        let png = files
            .iter()
            .find(|p| p.extension().is_some_and(|e| e == "png"))
            .expect("png listed");
        for f in files {
            let meta = std::fs::metadata(f).expect("file exists");
            assert!(meta.len() > 0, "{f:?} is empty");
        }
        assert_eq!(png_size(png), size);
        let text = std::fs::read_to_string(svg).expect("read svg");
        assert!(text.contains(title), "svg lacks title {title:?}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice() {
        let (t, step) = nice_ticks(0.0, 1.0, 5);
        assert_eq!(step, 0.2);
        assert_eq!(t.len(), 6);
        assert_eq!(fmt_tick(t[1], step), "0.2");
        assert_eq!(fmt_tick(-0.0, 0.1), "0.0");
        let (t, _) = nice_ticks(-3.0, 17.0, 4);
        assert_eq!(t, vec![0.0, 5.0, 10.0, 15.0]);
        assert!(nice_ticks(1.0, 1.0, 5).0.is_empty());
        assert!(nice_ticks(f64::NAN, 1.0, 5).0.is_empty());
    }

    #[test]
    fn suffix_keeps_dots() {
        assert_eq!(
            with_suffix(Path::new("a/fig-2.3"), "svg"),
            PathBuf::from("a/fig-2.3.svg")
        );
    }

    #[test]
    fn clipping() {
        let parts = clip_polyline(
            &[
                (-1.0, 0.5),
                (2.0, 0.5),
                (f64::NAN, 0.0),
                (0.2, 0.2),
                (0.8, 0.8),
            ],
            (0.0, 1.0),
            (0.0, 1.0),
        );
        assert_eq!(parts.len(), 2);
        assert_eq!(parts[0], vec![(0.0, 0.5), (1.0, 0.5)]);
        assert_eq!(parts[1], vec![(0.2, 0.2), (0.8, 0.8)]);
    }

    /// Extreme sizes and magnitudes must give a picture or an error, never
    /// a panic.
    #[test]
    fn edge_cases_do_not_panic() {
        let dir = tempfile::tempdir().expect("tempdir");
        let d = dir.path();
        for (k, size) in [(64, 64), (64, 2000), (2000, 64), (300, 200)]
            .into_iter()
            .enumerate()
        {
            let lp = LinePlot {
                title: "tiny".into(),
                series: vec![Series::line("a", vec![(0.0, 1.0), (1.0, 2.0)])],
                bands: vec![Band {
                    x0: 0.2,
                    x1: 0.4,
                    label: "A".into(),
                }],
                markers: vec![Marker::new(0.5, 1.5, "m")],
                size,
                ..Default::default()
            };
            line_plot(&d.join(format!("l{k}")), &lp).expect("edge case");
            let hm = Heatmap {
                title: "tiny".into(),
                xs: vec![0.0, 1.0],
                ys: vec![0.0, 1.0],
                values: vec![0.0, 1.0, 2.0, f64::NAN],
                colorbar_label: "v".into(),
                size,
                ..Default::default()
            };
            heatmap(&d.join(format!("h{k}")), &hm).expect("edge case");
            let pp = PolygonPlot {
                polygons: vec![Polygon2 {
                    vertices: vec![(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)],
                    ..Default::default()
                }],
                size,
                ..Default::default()
            };
            polygon_plot(&d.join(format!("p{k}")), &pp).expect("edge case");
            let sc = Scene3d {
                meshes: vec![Mesh {
                    faces: vec![vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 1.0]]],
                    label: "m".into(),
                    ..Default::default()
                }],
                size,
                ..Default::default()
            };
            scene3d(&d.join(format!("s{k}")), &sc).expect("edge case");
        }
        for (k, scale) in [1e-300, 1e-12, 1e12, 1e150, 1e300].into_iter().enumerate() {
            let lp = LinePlot {
                title: "scale".into(),
                series: vec![Series::line(
                    "a",
                    vec![(0.0, scale), (scale, -scale), (2.0 * scale, 0.0)],
                )],
                ..Default::default()
            };
            line_plot(&d.join(format!("ls{k}")), &lp).expect("edge case");
            let hm = Heatmap {
                xs: vec![0.0, scale],
                ys: vec![-scale, 0.0],
                values: vec![0.0, scale, -scale, 1.0],
                overlays: vec![ContourOverlay {
                    field: vec![0.0, scale, -scale, 1.0],
                    level: 0.5,
                    ..Default::default()
                }],
                ..Default::default()
            };
            heatmap(&d.join(format!("hs{k}")), &hm).expect("edge case");
            let pp = PolygonPlot {
                circles: vec![Circle {
                    center: (scale, 0.0),
                    radius: scale,
                    ..Default::default()
                }],
                ..Default::default()
            };
            polygon_plot(&d.join(format!("ps{k}")), &pp).expect("edge case");
            let sc = Scene3d {
                meshes: vec![Mesh {
                    faces: vec![vec![[0.0; 3], [scale, 0.0, 0.0], [0.0, scale, scale]]],
                    ..Default::default()
                }],
                ..Default::default()
            };
            scene3d(&d.join(format!("ss{k}")), &sc).expect("edge case");
        }
        // Large offset, tiny span (few representable values).
        for off in [1e12, 1e15, -1e17] {
            let lp = LinePlot {
                title: "offset".into(),
                series: vec![Series::line("a", vec![(off, off), (off + 1e-3, off + 1.0)])],
                ..Default::default()
            };
            let _ = line_plot(&d.join("off"), &lp);
            let hm = Heatmap {
                xs: vec![off, off + off.abs() * 1e-15],
                ys: vec![0.0],
                values: vec![1.0, 2.0],
                ..Default::default()
            };
            let _ = heatmap(&d.join("offh"), &hm);
        }
        // Markers only.
        let lp = LinePlot {
            title: "markers only".into(),
            markers: vec![Marker::new(1.0, 1.0, "a")],
            ..Default::default()
        };
        line_plot(&d.join("mo"), &lp).expect("markers only");
    }

    #[test]
    fn bad_sizes_rejected() {
        assert!(matches!(
            check_size((0, 10)),
            Err(PlotError::InvalidSize { .. })
        ));
        assert!(check_size(DEFAULT_SIZE).is_ok());
    }
}
