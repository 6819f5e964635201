//! Heatmaps of a scalar field on a rectilinear grid, with a colour bar and
//! iso-line overlays.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontTransform;
use plotters::style::text_anchor::{HPos, VPos};

use crate::{
    Bounds, DEFAULT_SIZE, DrawResult, Marker, Msg, PlotError, Render, anchored, axis_formatter,
    check_range, contour_segments, draw_markers, fmt_tick, nice_ticks, palette, text_style,
    write_both,
};

/// An iso-line of a scalar field drawn over a [`Heatmap`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContourOverlay {
    /// Field on the heatmap's grid (row-major, same length as `values`).
    pub field: Vec<f64>,
    /// Iso-value to draw.
    pub level: f64,
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// Palette index; `None` picks red, orange, black, … in turn.
    pub color: Option<usize>,
}

/// A colour-coded scalar field on a rectilinear grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Title above the plot.
    pub title: String,
    /// x axis description.
    pub x_label: String,
    /// y axis description.
    pub y_label: String,
    /// Cell-centre x coordinates, strictly increasing.
    pub xs: Vec<f64>,
    /// Cell-centre y coordinates, strictly increasing.
    pub ys: Vec<f64>,
    /// Row-major values: `values[iy * xs.len() + ix]`. Non-finite values are
    /// drawn as grey "no data" cells.
    pub values: Vec<f64>,
    /// Description next to the colour bar.
    pub colorbar_label: String,
    /// Iso-lines drawn on top.
    pub overlays: Vec<ContourOverlay>,
    /// Labelled points drawn on top.
    pub points: Vec<Marker>,
    /// Picture size in pixels.
    pub size: (u32, u32),
    /// Fixed colour scale `(min, max)`; `None` uses the finite data range.
    /// Values outside are clamped to the end colours.
    pub value_range: Option<(f64, f64)>,
}

impl Default for Heatmap {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            xs: Vec::new(),
            ys: Vec::new(),
            values: Vec::new(),
            colorbar_label: String::new(),
            overlays: Vec::new(),
            points: Vec::new(),
            size: DEFAULT_SIZE,
            value_range: None,
        }
    }
}

/// Grey used for non-finite ("no data") cells.
const NO_DATA: RGBColor = RGBColor(190, 190, 190);

/// Viridis colour map, `t` in `[0, 1]` (clamped; NaN gives the low end).
pub(crate) fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 9] = [
        (68.0, 1.0, 84.0),
        (71.0, 44.0, 122.0),
        (59.0, 81.0, 139.0),
        (44.0, 113.0, 142.0),
        (33.0, 144.0, 141.0),
        (39.0, 173.0, 129.0),
        (92.0, 200.0, 99.0),
        (170.0, 220.0, 50.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let f = t * (STOPS.len() - 1) as f64;
    let i = (f.floor() as usize).min(STOPS.len() - 2);
    let u = f - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * u).round().clamp(0.0, 255.0) as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Cell edges around strictly increasing centres.
fn cell_edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    if n == 1 {
        return vec![c[0] - 0.5, c[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - (c[1] - c[0]) / 2.0);
    for w in c.windows(2) {
        e.push((w[0] + w[1]) / 2.0);
    }
    e.push(c[n - 1] + (c[n - 1] - c[n - 2]) / 2.0);
    e
}

fn check_axis(c: &[f64], what: &'static str) -> Result<(), PlotError> {
    if c.is_empty() {
        return Err(PlotError::EmptyData { what });
    }
    if c.iter().any(|v| !v.is_finite()) {
        return Err(PlotError::InvalidAxis {
            what,
            reason: "coordinates must be finite",
        });
    }
    if c.windows(2).any(|w| w[1] <= w[0]) {
        return Err(PlotError::InvalidAxis {
            what,
            reason: "coordinates must be strictly increasing",
        });
    }
    let e = cell_edges(c);
    if e.iter().any(|v| !v.is_finite()) {
        return Err(PlotError::InvalidAxis {
            what,
            reason: "coordinates are too large",
        });
    }
    Ok(())
}

/// Draws a [`Heatmap`] to `<stem>.svg` and `<stem>.png`.
///
/// Errors: [`PlotError::EmptyData`] for an empty grid or no finite value,
/// [`PlotError::Shape`] when `values` or an overlay field does not have
/// `xs.len() * ys.len()` elements, [`PlotError::InvalidAxis`] for
/// non-increasing or non-finite coordinates.
pub fn heatmap(stem: &Path, map: &Heatmap) -> Result<Vec<PathBuf>, PlotError> {
    check_axis(&map.xs, "heatmap x axis")?;
    check_axis(&map.ys, "heatmap y axis")?;
    let n = map.xs.len().saturating_mul(map.ys.len());
    if map.values.len() != n {
        return Err(PlotError::Shape {
            what: "heatmap values",
            expected: n,
            got: map.values.len(),
        });
    }
    for o in &map.overlays {
        if o.field.len() != n {
            return Err(PlotError::Shape {
                what: "contour overlay field",
                expected: n,
                got: o.field.len(),
            });
        }
    }
    let mut vb = Bounds::new();
    map.values.iter().for_each(|&v| vb.add(v));
    if vb.is_empty() {
        return Err(PlotError::EmptyData {
            what: "heatmap values",
        });
    }
    let vr = match map.value_range {
        Some(r) => check_range(r, "heatmap value range")?,
        None if vb.max > vb.min && (vb.max - vb.min).is_finite() => (vb.min, vb.max),
        None => vb.padded(0.0, "heatmap values")?,
    };
    let xe = cell_edges(&map.xs);
    let ye = cell_edges(&map.ys);
    let prepared = Prepared {
        map,
        vr,
        xr: (xe[0], xe[xe.len() - 1]),
        yr: (ye[0], ye[ye.len() - 1]),
        xe,
        ye,
    };
    write_both(stem, map.size, &prepared)
}

struct Prepared<'a> {
    map: &'a Heatmap,
    vr: (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
    xe: Vec<f64>,
    ye: Vec<f64>,
}

impl Prepared<'_> {
    fn color(&self, v: f64) -> RGBColor {
        if v.is_finite() {
            viridis((v - self.vr.0) / (self.vr.1 - self.vr.0))
        } else {
            NO_DATA
        }
    }
}

fn overlay_color(o: &ContourOverlay, i: usize) -> RGBColor {
    const DEFAULTS: [RGBColor; 5] = [
        RGBColor(230, 30, 30),
        RGBColor(255, 150, 20),
        RGBColor(0, 0, 0),
        RGBColor(255, 255, 255),
        RGBColor(230, 60, 200),
    ];
    match o.color {
        Some(c) => palette(c),
        None => DEFAULTS[i % DEFAULTS.len()],
    }
}

impl Render for Prepared<'_> {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let map = self.map;
        let (xr, yr) = (self.xr, self.yr);
        let area = if map.title.is_empty() {
            root.margin(10, 0, 0, 0)
        } else {
            root.titled(&map.title, text_style(22.0)).msg()?
        };
        let (w, _) = area.dim_in_pixel();
        let bar_w = 135;
        let (left, right) = area.split_horizontally(w.saturating_sub(bar_w));
        let mut chart = ChartBuilder::on(&left)
            .margin(10)
            .x_label_area_size(55)
            .y_label_area_size(75)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .msg()?;
        let xf = axis_formatter(xr.0, xr.1, 10);
        let yf = axis_formatter(yr.0, yr.1, 10);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(map.x_label.as_str())
            .y_desc(map.y_label.as_str())
            .x_labels(10)
            .y_labels(10)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(text_style(14.0))
            .axis_desc_style(text_style(17.0))
            .draw()
            .msg()?;

        // Cells.
        let nx = map.xs.len();
        let cells = map.values.iter().enumerate().map(|(k, &v)| {
            let (ix, iy) = (k % nx, k / nx);
            Rectangle::new(
                [
                    (self.xe[ix], self.ye[iy + 1]),
                    (self.xe[ix + 1], self.ye[iy]),
                ],
                self.color(v).filled(),
            )
        });
        chart.draw_series(cells).msg()?;

        // Iso-lines.
        let mut any_label = false;
        for (i, o) in map.overlays.iter().enumerate() {
            let color = overlay_color(o, i);
            let segs = contour_segments(&map.xs, &map.ys, &o.field, o.level);
            let anno = chart
                .draw_series(
                    segs.iter()
                        .map(|s| PathElement::new(vec![s[0], s[1]], color.stroke_width(3))),
                )
                .msg()?;
            if !o.label.is_empty() {
                any_label = true;
                anno.label(o.label.clone()).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(-1, 0), (23, 0)], BLACK.stroke_width(5))
                        + PathElement::new(vec![(0, 0), (22, 0)], color.stroke_width(3))
                });
            }
        }

        draw_markers(&mut chart, &map.points, xr, yr)?;

        if any_label {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .margin(10)
                .legend_area_size(32)
                .label_font(text_style(14.0))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(120, 120, 120))
                .draw()
                .msg()?;
        }

        // Colour bar, vertically aligned with the plotting area.
        let (_, py) = chart.plotting_area().get_pixel_range();
        let (rx, _) = right.get_pixel_range();
        let (y0, y1) = (py.start, py.end.max(py.start + 1));
        let bx0 = rx.start + 12;
        let bx1 = bx0 + 22;
        let h = f64::from(y1 - y0);
        for y in y0..y1 {
            let t = 1.0 - (f64::from(y - y0) + 0.5) / h;
            root.draw(&Rectangle::new(
                [(bx0, y), (bx1, y + 1)],
                viridis(t).filled(),
            ))
            .msg()?;
        }
        root.draw(&Rectangle::new(
            [(bx0, y0), (bx1, y1)],
            BLACK.stroke_width(1),
        ))
        .msg()?;
        let (lo, hi) = self.vr;
        let (ticks, step) = nice_ticks(lo, hi, 6);
        let tick_style = anchored(14.0, HPos::Left, VPos::Center);
        let mut max_w = 0;
        for &t in &ticks {
            let y = y1 - ((t - lo) / (hi - lo) * h).round() as i32;
            root.draw(&PathElement::new(
                vec![(bx1, y), (bx1 + 5, y)],
                BLACK.stroke_width(1),
            ))
            .msg()?;
            let txt = fmt_tick(t, step);
            max_w = max_w.max(
                root.estimate_text_size(&txt, &tick_style)
                    .map_or(0, |s| s.0),
            );
            root.draw_text(&txt, &tick_style, (bx1 + 8, y)).msg()?;
        }
        if !map.colorbar_label.is_empty() {
            let style =
                anchored(16.0, HPos::Center, VPos::Center).transform(FontTransform::Rotate270);
            root.draw_text(
                &map.colorbar_label,
                &style,
                (bx1 + 22 + max_w as i32, (y0 + y1) / 2),
            )
            .msg()?;
        }
        if map.values.iter().any(|v| !v.is_finite()) {
            let sy = y1 + 16;
            root.draw(&Rectangle::new(
                [(bx0, sy), (bx1, sy + 14)],
                NO_DATA.filled(),
            ))
            .msg()?;
            root.draw(&Rectangle::new(
                [(bx0, sy), (bx1, sy + 14)],
                BLACK.stroke_width(1),
            ))
            .msg()?;
            root.draw_text(
                "no data",
                &anchored(14.0, HPos::Left, VPos::Center),
                (bx1 + 6, sy + 7),
            )
            .msg()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::check_outputs;

    fn lin(n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    }

    pub(crate) fn sample() -> Heatmap {
        let xs = lin(41, -2.0, 2.0);
        let ys = lin(31, -1.5, 1.5);
        let mut values: Vec<f64> = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| x * x + y * y))
            .collect();
        values[5] = f64::NAN;
        values[400] = f64::INFINITY;
        let field2: Vec<f64> = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| x - y))
            .collect();
        Heatmap {
            title: "Feasible thrust map".into(),
            x_label: "roll [deg]".into(),
            y_label: "pitch [deg]".into(),
            colorbar_label: "max thrust [N]".into(),
            overlays: vec![
                ContourOverlay {
                    field: values.clone(),
                    level: 1.0,
                    label: "unit circle".into(),
                    color: None,
                },
                ContourOverlay {
                    field: field2,
                    level: 0.0,
                    label: "x = y".into(),
                    color: Some(9),
                },
            ],
            points: vec![
                Marker::new(0.0, 0.0, "origin"),
                Marker::new(1.9, 1.0, "corner"),
            ],
            xs,
            ys,
            values,
            ..Default::default()
        }
    }

    #[test]
    fn writes_svg_and_png() {
        let dir = tempfile::tempdir().expect("tempdir");
        let map = sample();
        let files = heatmap(&dir.path().join("hm"), &map).expect("heatmap");
        check_outputs(&files, map.size, &map.title);
        if let Some(g) = crate::test_util::gallery("heatmap") {
            heatmap(&g, &map).expect("gallery");
        }
    }

    #[test]
    fn shape_mismatch() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut map = sample();
        map.values.pop();
        let err = heatmap(&dir.path().join("hm"), &map).expect_err("shape");
        assert!(
            matches!(
                err,
                PlotError::Shape {
                    expected: 1271,
                    got: 1270,
                    ..
                }
            ),
            "{err}"
        );
        let mut map = sample();
        map.overlays[1].field.push(0.0);
        let err = heatmap(&dir.path().join("hm"), &map).expect_err("shape");
        assert!(matches!(err, PlotError::Shape { .. }), "{err}");
    }

    #[test]
    fn empty_and_all_nan() {
        let dir = tempfile::tempdir().expect("tempdir");
        let err = heatmap(&dir.path().join("e"), &Heatmap::default()).expect_err("empty");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
        let map = Heatmap {
            xs: vec![0.0, 1.0],
            ys: vec![0.0],
            values: vec![f64::NAN, f64::NAN],
            ..Default::default()
        };
        let err = heatmap(&dir.path().join("n"), &map).expect_err("all nan");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
    }

    #[test]
    fn tiny_and_constant_grid() {
        let dir = tempfile::tempdir().expect("tempdir");
        let map = Heatmap {
            title: "constant".into(),
            xs: vec![3.0],
            ys: vec![1.0, 2.0],
            values: vec![5.0, f64::NAN],
            size: (500, 400),
            ..Default::default()
        };
        let files = heatmap(&dir.path().join("c"), &map).expect("constant");
        check_outputs(&files, (500, 400), "constant");
    }

    #[test]
    fn non_increasing_axis() {
        let dir = tempfile::tempdir().expect("tempdir");
        let map = Heatmap {
            xs: vec![0.0, 0.0],
            ys: vec![1.0],
            values: vec![1.0, 2.0],
            ..Default::default()
        };
        let err = heatmap(&dir.path().join("c"), &map).expect_err("axis");
        assert!(matches!(err, PlotError::InvalidAxis { .. }), "{err}");
    }

    #[test]
    fn viridis_ends() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), RGBColor(68, 1, 84));
        assert_eq!(viridis(7.0), RGBColor(253, 231, 37));
    }
}
