//! Ellipse fields: grids of equal-aspect panels with an ellipse glyph per point (the level sets
//! of a 2 × 2 metric field) and layers of dots, under one shared legend strip.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{
    DrawResult, Msg, PlotError, Render, axis_formatter, check_range, clip_polyline, equalize,
    palette, text_style, write_both,
};

/// Vertices of a drawn ellipse outline.
const ELLIPSE_VERTICES: usize = 72;

/// One ellipse: centre, semi-axes and orientation, in data units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EllipseGlyph {
    /// Centre (data units).
    pub center: (f64, f64),
    /// Semi-axis lengths (data units) along the rotated first and second axes; non-finite or
    /// non-positive values skip the glyph.
    pub semi_axes: (f64, f64),
    /// Angle of the first semi-axis from the x axis (radians, counter-clockwise).
    pub angle: f64,
}

impl EllipseGlyph {
    fn ok(&self) -> bool {
        let (a, b) = self.semi_axes;
        self.center.0.is_finite()
            && self.center.1.is_finite()
            && a.is_finite()
            && b.is_finite()
            && a > 0.0
            && b > 0.0
            && self.angle.is_finite()
    }

    /// The closed outline (first vertex repeated at the end).
    fn outline(&self) -> Vec<(f64, f64)> {
        let (a, b) = self.semi_axes;
        let (s, c) = self.angle.sin_cos();
        (0..=ELLIPSE_VERTICES)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / ELLIPSE_VERTICES as f64;
                let (u, v) = (a * t.cos(), b * t.sin());
                (self.center.0 + c * u - s * v, self.center.1 + s * u + c * v)
            })
            .collect()
    }
}

/// How a [`DotLayer`] marks its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DotStyle {
    /// A filled disc.
    #[default]
    Filled,
    /// An open ring.
    Ring,
    /// A diagonal cross.
    Cross,
}

/// A set of points drawn with one marker.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DotLayer {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// The points (data units); non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Palette index ([`palette`]).
    pub color: usize,
    /// Marker radius in pixels.
    pub radius: u32,
    /// Marker shape.
    pub style: DotStyle,
}

/// One panel of an ellipse-field grid, at equal x and y scales.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EllipsePanel {
    /// Title above the panel.
    pub title: String,
    /// x axis description.
    pub x_label: String,
    /// y axis description.
    pub y_label: String,
    /// Data range to show (widened in one direction for equal scales); outlines are clipped to
    /// it.
    pub x_range: (f64, f64),
    /// Data range to show (see `x_range`).
    pub y_range: (f64, f64),
    /// The ellipses (outlined, lightly filled when wholly inside the range).
    pub ellipses: Vec<EllipseGlyph>,
    /// Palette index of the ellipses.
    pub ellipse_color: usize,
    /// Point layers, drawn over the ellipses in order.
    pub dots: Vec<DotLayer>,
}

/// One entry of the shared legend strip.
#[derive(Debug, Clone, PartialEq)]
pub enum LegendItem {
    /// An ellipse glyph in a palette colour, with its label.
    Ellipse {
        /// Palette index.
        color: usize,
        /// Text.
        label: String,
    },
    /// A dot marker, with its label.
    Dot {
        /// Palette index.
        color: usize,
        /// Marker shape.
        style: DotStyle,
        /// Text.
        label: String,
    },
}

/// Draws `panels` as a grid with `columns` columns in one picture of `size` pixels, with an
/// overall `title` (empty: none) and a legend strip under it (empty `legend`: none), to
/// `<stem>.svg` and `<stem>.png`.
///
/// # Errors
/// [`PlotError::EmptyData`] for no panels or a panel with nothing drawable (no valid ellipse
/// and no finite point); [`PlotError::InvalidAxis`] for a bad range;
/// [`PlotError::InvalidSize`] and the backend's errors as every drawing function.
pub fn ellipse_panels(
    stem: &Path,
    title: &str,
    panels: &[EllipsePanel],
    legend: &[LegendItem],
    columns: usize,
    size: (u32, u32),
) -> Result<Vec<PathBuf>, PlotError> {
    if panels.is_empty() {
        return Err(PlotError::EmptyData {
            what: "ellipse panel grid",
        });
    }
    for p in panels {
        check_range(p.x_range, "x range")?;
        check_range(p.y_range, "y range")?;
        let any = p.ellipses.iter().any(EllipseGlyph::ok)
            || p.dots
                .iter()
                .flat_map(|d| &d.points)
                .any(|q| q.0.is_finite() && q.1.is_finite());
        if !any {
            return Err(PlotError::EmptyData {
                what: "ellipse panel",
            });
        }
    }
    write_both(
        stem,
        size,
        &Grid {
            title,
            panels,
            legend,
            columns: columns.clamp(1, panels.len()),
        },
    )
}

struct Grid<'a> {
    title: &'a str,
    panels: &'a [EllipsePanel],
    legend: &'a [LegendItem],
    columns: usize,
}

fn inside(p: (f64, f64), xr: (f64, f64), yr: (f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite() && p.0 >= xr.0 && p.0 <= xr.1 && p.1 >= yr.0 && p.1 <= yr.1
}

/// Draws one marker at a pixel position (used by the legend strip).
fn pixel_dot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    color: RGBColor,
    style: DotStyle,
    radius: i32,
) -> DrawResult {
    match style {
        DotStyle::Filled => area
            .draw(&plotters::element::Circle::new(at, radius, color.filled()))
            .msg(),
        DotStyle::Ring => area
            .draw(&plotters::element::Circle::new(
                at,
                radius,
                color.stroke_width(2),
            ))
            .msg(),
        DotStyle::Cross => area
            .draw(&plotters::element::Cross::new(
                at,
                radius,
                color.stroke_width(2),
            ))
            .msg(),
    }
}

impl Grid<'_> {
    fn draw_legend<DB: DrawingBackend>(&self, strip: &DrawingArea<DB, Shift>) -> DrawResult {
        let (w, h) = strip.dim_in_pixel();
        let style = text_style(16.0);
        let y = (h / 2) as i32;
        let widths: Vec<i32> = self
            .legend
            .iter()
            .map(|item| {
                let label = match item {
                    LegendItem::Ellipse { label, .. } | LegendItem::Dot { label, .. } => label,
                };
                let tw = style
                    .font
                    .box_size(label)
                    .map(|(tw, _)| tw as i32)
                    .unwrap_or(9 * label.chars().count() as i32);
                36 + tw
            })
            .collect();
        let gap = 28;
        let total: i32 = widths.iter().sum::<i32>() + gap * (widths.len() as i32 - 1).max(0);
        let mut x = ((w as i32 - total) / 2).max(10);
        for (item, width) in self.legend.iter().zip(&widths) {
            let label = match item {
                LegendItem::Ellipse { color, label } => {
                    let c = palette(*color);
                    let pts: Vec<(i32, i32)> = (0..=ELLIPSE_VERTICES)
                        .map(|k| {
                            let t = std::f64::consts::TAU * k as f64 / ELLIPSE_VERTICES as f64;
                            (
                                x + 13 + (12.0 * t.cos()).round() as i32,
                                y + (7.0 * t.sin()).round() as i32,
                            )
                        })
                        .collect();
                    strip
                        .draw(&Polygon::new(pts.clone(), c.mix(0.2).filled()))
                        .msg()?;
                    strip
                        .draw(&PathElement::new(pts, c.stroke_width(2)))
                        .msg()?;
                    label
                }
                LegendItem::Dot {
                    color,
                    style: dot,
                    label,
                } => {
                    let c = palette(*color);
                    pixel_dot(strip, (x + 13, y), c, *dot, 5)?;
                    label
                }
            };
            strip
                .draw(&Text::new(label.clone(), (x + 32, y - 9), style.clone()))
                .msg()?;
            x += width + gap;
        }
        Ok(())
    }
}

impl Render for Grid<'_> {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let area = if self.title.is_empty() {
            root.clone()
        } else {
            root.titled(self.title, text_style(24.0)).msg()?
        };
        let body = if self.legend.is_empty() {
            area
        } else {
            let (strip, body) = area.split_vertically(36);
            self.draw_legend(&strip)?;
            body
        };
        let rows = self.panels.len().div_ceil(self.columns);
        let cells = body.split_evenly((rows, self.columns));
        for (panel, cell) in self.panels.iter().zip(cells.iter()) {
            render_panel(panel, cell)?;
        }
        Ok(())
    }
}

fn render_panel<DB: DrawingBackend>(p: &EllipsePanel, root: &DrawingArea<DB, Shift>) -> DrawResult {
    let area = if p.title.is_empty() {
        root.margin(8, 0, 0, 0)
    } else {
        root.titled(&p.title, text_style(17.0)).msg()?
    };
    let build = |xr: (f64, f64), yr: (f64, f64)| {
        ChartBuilder::on(&area)
            .margin_left(6)
            .margin_right(16)
            .margin_top(4)
            .margin_bottom(6)
            .x_label_area_size(44)
            .y_label_area_size(52)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
    };
    // First pass only measures the plotting area (nothing is drawn).
    let (pw, ph) = build(p.x_range, p.y_range)
        .msg()?
        .plotting_area()
        .dim_in_pixel();
    let (xr, yr) = equalize(p.x_range, p.y_range, pw, ph);
    let mut chart = build(xr, yr).msg()?;
    let xf = axis_formatter(xr.0, xr.1, 6);
    let yf = axis_formatter(yr.0, yr.1, 6);
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style(text_style(13.0))
        .axis_desc_style(text_style(15.0))
        .light_line_style(RGBColor(242, 242, 242))
        .bold_line_style(RGBColor(222, 222, 222))
        .max_light_lines(1)
        .draw()
        .msg()?;

    let color = palette(p.ellipse_color);
    for e in p.ellipses.iter().filter(|e| e.ok()) {
        let outline = e.outline();
        if outline.iter().all(|&q| inside(q, xr, yr)) {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    outline.clone(),
                    color.mix(0.18).filled(),
                )))
                .msg()?;
        }
        for run in clip_polyline(&outline, xr, yr) {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    run,
                    color.stroke_width(1),
                )))
                .msg()?;
        }
    }
    for layer in &p.dots {
        let c = palette(layer.color);
        let r = layer.radius.max(1) as i32;
        let pts = layer.points.iter().copied().filter(|&q| inside(q, xr, yr));
        match layer.style {
            DotStyle::Filled => chart
                .draw_series(pts.map(|q| plotters::element::Circle::new(q, r, c.filled())))
                .map(|_| ())
                .msg()?,
            DotStyle::Ring => chart
                .draw_series(pts.map(|q| plotters::element::Circle::new(q, r, c.stroke_width(2))))
                .map(|_| ())
                .msg()?,
            DotStyle::Cross => chart
                .draw_series(pts.map(|q| plotters::element::Cross::new(q, r, c.stroke_width(2))))
                .map(|_| ())
                .msg()?,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::check_outputs;

    fn panel(k: usize) -> EllipsePanel {
        let mut ellipses = Vec::new();
        for i in 0..5 {
            for j in 0..5 {
                ellipses.push(EllipseGlyph {
                    center: (i as f64 - 2.0, j as f64 - 2.0),
                    semi_axes: (0.4 / (1.0 + k as f64), 0.2),
                    angle: 0.3 * (i + j) as f64,
                });
            }
        }
        // One oversized glyph (clipped) and one invalid one (skipped).
        ellipses.push(EllipseGlyph {
            center: (2.0, 2.0),
            semi_axes: (3.0, 0.5),
            angle: 0.5,
        });
        ellipses.push(EllipseGlyph {
            center: (0.0, 0.0),
            semi_axes: (f64::NAN, 1.0),
            angle: 0.0,
        });
        EllipsePanel {
            title: format!("step {k}"),
            x_label: "x₁".into(),
            y_label: "x₂".into(),
            x_range: (-2.5, 2.5),
            y_range: (-2.5, 2.5),
            ellipses,
            ellipse_color: 0,
            dots: vec![
                DotLayer {
                    label: "nodes".into(),
                    points: vec![(-1.0, -1.0), (1.0, 1.0), (f64::NAN, 0.0)],
                    color: 7,
                    radius: 3,
                    style: DotStyle::Filled,
                },
                DotLayer {
                    label: "next".into(),
                    points: vec![(0.5, -0.5)],
                    color: 3,
                    radius: 6,
                    style: DotStyle::Ring,
                },
                DotLayer {
                    label: "bad".into(),
                    points: vec![(-0.5, 0.5)],
                    color: 3,
                    radius: 6,
                    style: DotStyle::Cross,
                },
            ],
        }
    }

    #[test]
    fn grid_writes_svg_and_png() {
        let dir = tempfile::tempdir().expect("tempdir");
        let panels: Vec<EllipsePanel> = (0..5).map(panel).collect();
        let legend = vec![
            LegendItem::Ellipse {
                color: 0,
                label: "metric".into(),
            },
            LegendItem::Dot {
                color: 7,
                style: DotStyle::Filled,
                label: "nodes".into(),
            },
            LegendItem::Dot {
                color: 3,
                style: DotStyle::Ring,
                label: "next".into(),
            },
            LegendItem::Dot {
                color: 3,
                style: DotStyle::Cross,
                label: "not PD".into(),
            },
        ];
        let files = ellipse_panels(
            &dir.path().join("ellipses"),
            "Ellipse grid",
            &panels,
            &legend,
            3,
            (1500, 1100),
        )
        .expect("grid");
        check_outputs(&files, (1500, 1100), "Ellipse grid");
        let files = ellipse_panels(
            &dir.path().join("one"),
            "",
            &panels[..1],
            &[],
            0,
            (500, 500),
        )
        .expect("one panel");
        check_outputs(&files, (500, 500), "step 0");
        if let Some(g) = crate::test_util::gallery("ellipses") {
            ellipse_panels(&g, "Ellipse grid", &panels, &legend, 3, (1500, 1100)).expect("gallery");
        }
    }

    #[test]
    fn empty_and_bad_ranges_are_errors() {
        let dir = tempfile::tempdir().expect("tempdir");
        let err =
            ellipse_panels(&dir.path().join("e"), "t", &[], &[], 1, (500, 500)).expect_err("empty");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
        let blank = EllipsePanel {
            x_range: (0.0, 1.0),
            y_range: (0.0, 1.0),
            ..Default::default()
        };
        let err = ellipse_panels(&dir.path().join("b"), "t", &[blank], &[], 1, (500, 500))
            .expect_err("nothing drawable");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
        let mut bad = panel(0);
        bad.x_range = (1.0, 0.0);
        let err = ellipse_panels(&dir.path().join("r"), "t", &[bad], &[], 1, (500, 500))
            .expect_err("bad range");
        assert!(matches!(err, PlotError::InvalidAxis { .. }), "{err}");
    }

    #[test]
    fn outline_is_closed_and_rotated() {
        let e = EllipseGlyph {
            center: (1.0, 2.0),
            semi_axes: (2.0, 1.0),
            angle: std::f64::consts::FRAC_PI_2,
        };
        let o = e.outline();
        assert_eq!(o.len(), ELLIPSE_VERTICES + 1);
        let (first, last) = (o[0], o[ELLIPSE_VERTICES]);
        assert!((first.0 - last.0).abs() < 1e-12 && (first.1 - last.1).abs() < 1e-12);
        // The major axis points along y after a quarter turn.
        assert!((first.0 - 1.0).abs() < 1e-12 && (first.1 - 4.0).abs() < 1e-12);
    }
}
