//! 2-D polygons and circles at equal aspect ratio.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{
    Bounds, DEFAULT_SIZE, DrawResult, Marker, Msg, PlotError, Render, axis_formatter, draw_markers,
    equalize, palette, text_style, write_both,
};

/// A closed polygon (outlined and lightly filled).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polygon2 {
    /// Vertices in order; the polygon is closed automatically. Non-finite
    /// vertices are dropped.
    pub vertices: Vec<(f64, f64)>,
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// Palette index; `None` uses the polygon's position.
    pub color: Option<usize>,
}

/// A circle drawn as a dashed outline.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Circle {
    /// Centre (data units).
    pub center: (f64, f64),
    /// Radius (data units); non-finite or non-positive radii are skipped.
    pub radius: f64,
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// Palette index; `None` uses red, purple, brown, … in turn.
    pub color: Option<usize>,
}

/// Polygons, circles and points in a plot with equal x and y scales.
#[derive(Debug, Clone, PartialEq)]
pub struct PolygonPlot {
    /// Title above the plot.
    pub title: String,
    /// x axis description.
    pub x_label: String,
    /// y axis description.
    pub y_label: String,
    /// Polygons.
    pub polygons: Vec<Polygon2>,
    /// Circles.
    pub circles: Vec<Circle>,
    /// Labelled points.
    pub points: Vec<Marker>,
    /// Picture size in pixels.
    pub size: (u32, u32),
}

impl Default for PolygonPlot {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            polygons: Vec::new(),
            circles: Vec::new(),
            points: Vec::new(),
            size: DEFAULT_SIZE,
        }
    }
}

fn circle_ok(c: &Circle) -> bool {
    c.center.0.is_finite() && c.center.1.is_finite() && c.radius.is_finite() && c.radius > 0.0
}

fn finite_vertices(p: &Polygon2) -> Vec<(f64, f64)> {
    p.vertices
        .iter()
        .copied()
        .filter(|v| v.0.is_finite() && v.1.is_finite())
        .collect()
}

/// Draws a [`PolygonPlot`] to `<stem>.svg` and `<stem>.png`.
///
/// The axis ranges fit all finite geometry and are widened so that one unit
/// has the same length on both axes. Returns [`PlotError::EmptyData`] when
/// nothing finite is given.
pub fn polygon_plot(stem: &Path, plot: &PolygonPlot) -> Result<Vec<PathBuf>, PlotError> {
    let mut xb = Bounds::new();
    let mut yb = Bounds::new();
    for p in &plot.polygons {
        for v in finite_vertices(p) {
            xb.add(v.0);
            yb.add(v.1);
        }
    }
    for c in plot.circles.iter().filter(|c| circle_ok(c)) {
        xb.add(c.center.0 - c.radius);
        xb.add(c.center.0 + c.radius);
        yb.add(c.center.1 - c.radius);
        yb.add(c.center.1 + c.radius);
    }
    for m in &plot.points {
        if m.x.is_finite() && m.y.is_finite() {
            xb.add(m.x);
            yb.add(m.y);
        }
    }
    if xb.is_empty() || yb.is_empty() {
        return Err(PlotError::EmptyData {
            what: "polygon plot",
        });
    }
    // Use a common padding so that degenerate (zero-span) directions get
    // room proportional to the other one.
    let span = (xb.max - xb.min).max(yb.max - yb.min);
    if !span.is_finite() {
        return Err(PlotError::InvalidAxis {
            what: "polygon plot",
            reason: "data span is too large",
        });
    }
    let pad = if span > 0.0 { span * 0.06 } else { 1.0 };
    let xr = (xb.min - pad, xb.max + pad);
    let yr = (yb.min - pad, yb.max + pad);
    write_both(stem, plot.size, &Prepared { plot, xr, yr })
}

struct Prepared<'a> {
    plot: &'a PolygonPlot,
    xr: (f64, f64),
    yr: (f64, f64),
}

impl Render for Prepared<'_> {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let plot = self.plot;
        let area = if plot.title.is_empty() {
            root.margin(10, 0, 0, 0)
        } else {
            root.titled(&plot.title, text_style(22.0)).msg()?
        };
        let build = |xr: (f64, f64), yr: (f64, f64)| {
            ChartBuilder::on(&area)
                .margin_left(10)
                .margin_right(25)
                .margin_top(10)
                .margin_bottom(10)
                .x_label_area_size(55)
                .y_label_area_size(75)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        };
        // First pass only measures the plotting area (nothing is drawn).
        let (pw, ph) = build(self.xr, self.yr)
            .msg()?
            .plotting_area()
            .dim_in_pixel();
        let (xr, yr) = equalize(self.xr, self.yr, pw, ph);
        let mut chart = build(xr, yr).msg()?;
        let xf = axis_formatter(xr.0, xr.1, 10);
        let yf = axis_formatter(yr.0, yr.1, 10);
        chart
            .configure_mesh()
            .x_desc(plot.x_label.as_str())
            .y_desc(plot.y_label.as_str())
            .x_labels(10)
            .y_labels(10)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(text_style(14.0))
            .axis_desc_style(text_style(17.0))
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(215, 215, 215))
            .max_light_lines(1)
            .draw()
            .msg()?;

        let mut any_label = false;
        for (i, p) in plot.polygons.iter().enumerate() {
            let color = palette(p.color.unwrap_or(i));
            let verts = finite_vertices(p);
            if verts.len() >= 3 {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        verts.clone(),
                        color.mix(0.15).filled(),
                    )))
                    .msg()?;
            }
            if verts.is_empty() {
                continue;
            }
            let mut outline = verts.clone();
            if verts.len() >= 3 {
                outline.push(verts[0]);
            }
            let anno = chart
                .draw_series(std::iter::once(PathElement::new(
                    outline,
                    color.stroke_width(2),
                )))
                .msg()?;
            if !p.label.is_empty() {
                any_label = true;
                anno.label(p.label.clone()).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + Rectangle::new([(0, -6), (22, 6)], color.mix(0.15).filled())
                        + Rectangle::new([(0, -6), (22, 6)], color.stroke_width(2))
                });
            }
        }

        for (i, c) in plot.circles.iter().enumerate() {
            if !circle_ok(c) {
                continue;
            }
            let color = palette(c.color.unwrap_or(3 + i));
            let n = 360;
            let pts: Vec<(f64, f64)> = (0..=n)
                .map(|k| {
                    let t = std::f64::consts::TAU * f64::from(k) / f64::from(n);
                    (
                        c.center.0 + c.radius * t.cos(),
                        c.center.1 + c.radius * t.sin(),
                    )
                })
                .collect();
            let anno = chart
                .draw_series(std::iter::once(plotters::element::DashedPathElement::new(
                    pts,
                    9,
                    5,
                    color.stroke_width(2),
                )))
                .msg()?;
            if !c.label.is_empty() {
                any_label = true;
                anno.label(c.label.clone()).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (8, 0)], color.stroke_width(2))
                        + PathElement::new(vec![(13, 0), (22, 0)], color.stroke_width(2))
                });
            }
        }

        draw_markers(&mut chart, &plot.points, xr, yr)?;

        if any_label {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .margin(12)
                .legend_area_size(32)
                .label_font(text_style(14.0))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(150, 150, 150))
                .draw()
                .msg()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::check_outputs;

    pub(crate) fn sample() -> PolygonPlot {
        let hex: Vec<(f64, f64)> = (0..6)
            .map(|k| {
                let t = std::f64::consts::PI / 3.0 * f64::from(k) + 0.2;
                (3.0 * t.cos() + 0.3, 2.0 * t.sin())
            })
            .collect();
        PolygonPlot {
            title: "Hover plane polygon".into(),
            x_label: "f_x [N]".into(),
            y_label: "f_y [N]".into(),
            polygons: vec![Polygon2 {
                vertices: hex,
                label: "feasible set".into(),
                color: None,
            }],
            circles: vec![
                Circle {
                    center: (0.3, 0.0),
                    radius: 1.6,
                    label: "inner circle".into(),
                    color: None,
                },
                Circle {
                    center: (0.3, 0.0),
                    radius: 3.0,
                    label: "outer circle".into(),
                    color: None,
                },
            ],
            points: vec![Marker::new(0.3, 0.0, "centre")],
            ..Default::default()
        }
    }

    #[test]
    fn writes_svg_and_png() {
        let dir = tempfile::tempdir().expect("tempdir");
        let plot = sample();
        let files = polygon_plot(&dir.path().join("poly"), &plot).expect("polygon plot");
        check_outputs(&files, plot.size, &plot.title);
        if let Some(g) = crate::test_util::gallery("polygon") {
            polygon_plot(&g, &plot).expect("gallery");
        }
    }

    #[test]
    fn equal_aspect() {
        let (xr, yr) = equalize((0.0, 1.0), (0.0, 4.0), 800, 400);
        let ux = (xr.1 - xr.0) / 800.0;
        let uy = (yr.1 - yr.0) / 400.0;
        assert!((ux - uy).abs() < 1e-12);
        assert!(xr.0 <= 0.0 && xr.1 >= 1.0 && yr.0 <= 0.0 && yr.1 >= 4.0);
    }

    #[test]
    fn nan_and_empty() {
        let dir = tempfile::tempdir().expect("tempdir");
        let plot = PolygonPlot {
            title: "nan".into(),
            polygons: vec![Polygon2 {
                vertices: vec![(0.0, 0.0), (f64::NAN, 1.0), (1.0, 0.0), (1.0, 1.0)],
                ..Default::default()
            }],
            circles: vec![Circle {
                radius: f64::NAN,
                ..Default::default()
            }],
            ..Default::default()
        };
        let files = polygon_plot(&dir.path().join("nan"), &plot).expect("nan tolerated");
        check_outputs(&files, DEFAULT_SIZE, "nan");
        let empty = PolygonPlot {
            circles: vec![Circle {
                radius: -1.0,
                ..Default::default()
            }],
            ..Default::default()
        };
        let err = polygon_plot(&dir.path().join("e"), &empty).expect_err("empty");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
    }
}
