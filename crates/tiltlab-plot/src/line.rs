//! Line plots with markers, shaded bands and vertical reference lines.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::{
    Bounds, DEFAULT_SIZE, DrawResult, Marker, Msg, PlotError, Render, anchored, axis_formatter,
    check_range, clip_polyline, draw_markers, halo_text, palette, text_style, write_both,
};

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// A connected line (broken at non-finite points).
    #[default]
    Line,
    /// Only a dot at each point.
    Markers,
    /// A line with a dot at each point.
    LineAndMarkers,
    /// A dashed near-black line, for reference signals (the colour index is ignored).
    Reference,
}

/// One data series of a [`LinePlot`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend label; an empty label gives no legend entry.
    pub label: String,
    /// The points `(x, y)`; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// Line and/or markers.
    pub style: SeriesStyle,
    /// Palette index (see [`palette`](crate::palette)); `None` uses the
    /// series' position in the plot.
    pub color: Option<usize>,
}

impl Series {
    /// A line series with an automatic colour.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: SeriesStyle::Line,
            color: None,
        }
    }

    /// A scatter (markers only) series with an automatic colour.
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: SeriesStyle::Markers,
            color: None,
        }
    }

    /// A dashed near-black reference line ([`SeriesStyle::Reference`]).
    pub fn reference(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: SeriesStyle::Reference,
            color: None,
        }
    }

    /// Sets the palette index.
    pub fn with_color(mut self, color: usize) -> Self {
        self.color = Some(color);
        self
    }
}

/// A shaded vertical band `x0..x1` with its label above the plot (used e.g. for
/// the hover cases A–D).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Band {
    /// Left edge (data units).
    pub x0: f64,
    /// Right edge (data units).
    pub x1: f64,
    /// Text drawn at the top of the band.
    pub label: String,
}

/// A dashed vertical reference line with a label near the top.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VLine {
    /// Position (data units).
    pub x: f64,
    /// Text drawn next to the line.
    pub label: String,
}

/// Where the legend of a [`LinePlot`] goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// Top right corner of the plotting area.
    #[default]
    UpperRight,
    /// Top left corner.
    UpperLeft,
    /// Bottom right corner.
    LowerRight,
    /// Bottom left corner.
    LowerLeft,
    /// No legend.
    Hidden,
}

/// A 2-D line / scatter plot.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    /// Title above the plot.
    pub title: String,
    /// x axis description.
    pub x_label: String,
    /// y axis description.
    pub y_label: String,
    /// Data series.
    pub series: Vec<Series>,
    /// Labelled points.
    pub markers: Vec<Marker>,
    /// Shaded vertical bands (drawn behind everything).
    pub bands: Vec<Band>,
    /// Vertical reference lines.
    pub vlines: Vec<VLine>,
    /// Picture size in pixels.
    pub size: (u32, u32),
    /// Fixed x range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` fits the data (with 5 % padding).
    pub y_range: Option<(f64, f64)>,
    /// Legend placement (only drawn when some series has a label).
    pub legend: LegendPosition,
}

impl Default for LinePlot {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            markers: Vec::new(),
            bands: Vec::new(),
            vlines: Vec::new(),
            size: DEFAULT_SIZE,
            x_range: None,
            y_range: None,
            legend: LegendPosition::default(),
        }
    }
}

/// Draws a [`LinePlot`] to `<stem>.svg` and `<stem>.png`.
///
/// Axis ranges fit all finite series points, markers, bands and vertical
/// lines unless fixed by `x_range` / `y_range` (data outside is clipped).
/// Returns [`PlotError::EmptyData`] when there is no finite data at all.
pub fn line_plot(stem: &Path, plot: &LinePlot) -> Result<Vec<PathBuf>, PlotError> {
    let prepared = prepare(plot)?;
    write_both(stem, plot.size, &prepared)
}

impl LinePlot {
    /// Draws `panels` as a grid of sub-plots with `columns` columns (rows follow) in one
    /// picture of `size` pixels, with an overall `title` (empty: none), to `<stem>.svg` and
    /// `<stem>.png`.
    ///
    /// Each panel is drawn exactly as [`line_plot`] would draw it in its cell (its own title,
    /// axis labels, ranges, bands, vertical lines and legend; its `size` is ignored). Give a
    /// legend to one panel only (set the others' `legend` to [`LegendPosition::Hidden`]) for a
    /// shared legend. Errors as [`line_plot`] for any panel; [`PlotError::EmptyData`] when
    /// `panels` is empty.
    pub fn draw_panels(
        stem: &Path,
        title: &str,
        panels: &[LinePlot],
        columns: usize,
        size: (u32, u32),
    ) -> Result<Vec<PathBuf>, PlotError> {
        if panels.is_empty() {
            return Err(PlotError::EmptyData { what: "panel grid" });
        }
        let prepared = panels.iter().map(prepare).collect::<Result<Vec<_>, _>>()?;
        let columns = columns.clamp(1, panels.len());
        write_both(
            stem,
            size,
            &PreparedGrid {
                title,
                columns,
                panels: prepared,
            },
        )
    }
}

/// Validates `plot` and fits its axis ranges.
fn prepare(plot: &LinePlot) -> Result<Prepared<'_>, PlotError> {
    let mut xb = Bounds::new();
    let mut yb = Bounds::new();
    for s in &plot.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                xb.add(x);
                yb.add(y);
            }
        }
    }
    for m in &plot.markers {
        if m.x.is_finite() && m.y.is_finite() {
            xb.add(m.x);
            yb.add(m.y);
        }
    }
    for b in &plot.bands {
        if b.x0.is_finite() && b.x1.is_finite() {
            xb.add(b.x0);
            xb.add(b.x1);
        }
    }
    for v in &plot.vlines {
        xb.add(v.x);
    }
    if xb.is_empty() {
        return Err(PlotError::EmptyData { what: "line plot" });
    }
    let xr = match plot.x_range {
        Some(r) => check_range(r, "x range")?,
        None => xb.padded(0.0, "x axis")?,
    };
    let yr = match plot.y_range {
        Some(r) => check_range(r, "y range")?,
        None if yb.is_empty() => (0.0, 1.0),
        None => yb.padded(0.05, "y axis")?,
    };
    Ok(Prepared { plot, xr, yr })
}

/// Several prepared line plots laid out on a grid.
struct PreparedGrid<'a> {
    title: &'a str,
    columns: usize,
    panels: Vec<Prepared<'a>>,
}

impl Render for PreparedGrid<'_> {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let area = if self.title.is_empty() {
            root.clone()
        } else {
            root.titled(self.title, text_style(24.0)).msg()?
        };
        let rows = self.panels.len().div_ceil(self.columns);
        let cells = area.split_evenly((rows, self.columns));
        for (panel, cell) in self.panels.iter().zip(cells.iter()) {
            panel.render(cell)?;
        }
        Ok(())
    }
}

struct Prepared<'a> {
    plot: &'a LinePlot,
    xr: (f64, f64),
    yr: (f64, f64),
}

/// Light band colours (cycled).
fn band_color(i: usize) -> RGBColor {
    const C: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(214, 39, 40),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

impl Render for Prepared<'_> {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let plot = self.plot;
        let (xr, yr) = (self.xr, self.yr);
        let area = if plot.title.is_empty() {
            root.margin(10, 0, 0, 0)
        } else {
            root.titled(&plot.title, text_style(22.0)).msg()?
        };
        // Band labels go above the plotting area, clear of the legend.
        let band_labels = plot.bands.iter().any(|b| !b.label.is_empty());
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(25)
            .margin_top(if band_labels { 30 } else { 10 })
            .margin_bottom(10)
            .x_label_area_size(55)
            .y_label_area_size(75)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .msg()?;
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
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(215, 215, 215))
            .max_light_lines(1)
            .draw()
            .msg()?;

        // Bands, behind everything else.
        for (i, b) in plot.bands.iter().enumerate() {
            if !(b.x0.is_finite() && b.x1.is_finite()) {
                continue;
            }
            let lo = b.x0.min(b.x1).max(xr.0);
            let hi = b.x0.max(b.x1).min(xr.1);
            if lo > hi {
                continue;
            }
            let c = band_color(i);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(lo, yr.1), (hi, yr.0)],
                    c.mix(0.12).filled(),
                )))
                .msg()?;
            if !b.label.is_empty() {
                let elem = EmptyElement::at(((lo + hi) / 2.0, yr.1))
                    + Text::new(
                        b.label.clone(),
                        (0, -5),
                        anchored(16.0, HPos::Center, VPos::Bottom),
                    );
                chart.plotting_area().draw(&elem).msg()?;
            }
        }

        // Vertical reference lines.
        for v in &plot.vlines {
            if !v.x.is_finite() || v.x < xr.0 || v.x > xr.1 {
                continue;
            }
            let style = RGBColor(60, 60, 60).stroke_width(2);
            chart
                .plotting_area()
                .draw(&plotters::element::DashedPathElement::new(
                    vec![(v.x, yr.0), (v.x, yr.1)],
                    7,
                    5,
                    style,
                ))
                .msg()?;
        }

        // Series.
        let mut any_label = false;
        for (i, s) in plot.series.iter().enumerate() {
            let color = palette(s.color.unwrap_or(i));
            if s.style == SeriesStyle::Reference {
                let dark = RGBColor(20, 20, 20);
                let mut labelled = s.label.is_empty();
                for run in clip_polyline(&s.points, xr, yr) {
                    let anno = chart
                        .draw_series(std::iter::once(plotters::element::DashedPathElement::new(
                            run,
                            8,
                            5,
                            dark.stroke_width(2),
                        )))
                        .msg()?;
                    if !labelled {
                        labelled = true;
                        any_label = true;
                        anno.label(s.label.clone()).legend(move |(x, y)| {
                            plotters::element::DashedPathElement::new(
                                vec![(x, y), (x + 22, y)],
                                6,
                                4,
                                dark.stroke_width(2),
                            )
                        });
                    }
                }
                continue;
            }
            let line = matches!(s.style, SeriesStyle::Line | SeriesStyle::LineAndMarkers);
            let dots = matches!(s.style, SeriesStyle::Markers | SeriesStyle::LineAndMarkers);
            let mut labelled = s.label.is_empty();
            if line {
                for run in clip_polyline(&s.points, xr, yr) {
                    let anno = chart
                        .draw_series(std::iter::once(PathElement::new(
                            run,
                            color.stroke_width(2),
                        )))
                        .msg()?;
                    if !labelled {
                        labelled = true;
                        any_label = true;
                        anno.label(s.label.clone()).legend(move |(x, y)| {
                            let dot = if dots {
                                color.filled()
                            } else {
                                TRANSPARENT.filled()
                            };
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (22, 0)], color.stroke_width(2))
                                + plotters::element::Circle::new((11, 0), 3, dot)
                        });
                    }
                }
            }
            if dots {
                let inside = s.points.iter().copied().filter(|&(x, y)| {
                    x.is_finite()
                        && y.is_finite()
                        && x >= xr.0
                        && x <= xr.1
                        && y >= yr.0
                        && y <= yr.1
                });
                let anno = chart
                    .draw_series(
                        inside.map(|p| plotters::element::Circle::new(p, 3, color.filled())),
                    )
                    .msg()?;
                if !labelled {
                    any_label = true;
                    anno.label(s.label.clone()).legend(move |(x, y)| {
                        plotters::element::Circle::new((x + 11, y), 3, color.filled())
                    });
                }
            }
        }

        // Vertical line labels on top of the curves.
        for v in &plot.vlines {
            if v.label.is_empty() || !v.x.is_finite() || v.x < xr.0 || v.x > xr.1 {
                continue;
            }
            let style = anchored(14.0, HPos::Left, VPos::Top);
            halo_text(&chart, (v.x, yr.1), (6, 8), &v.label, &style)?;
        }

        draw_markers(&mut chart, &plot.markers, xr, yr)?;

        let pos = match plot.legend {
            LegendPosition::UpperRight => Some(SeriesLabelPosition::UpperRight),
            LegendPosition::UpperLeft => Some(SeriesLabelPosition::UpperLeft),
            LegendPosition::LowerRight => Some(SeriesLabelPosition::LowerRight),
            LegendPosition::LowerLeft => Some(SeriesLabelPosition::LowerLeft),
            LegendPosition::Hidden => None,
        };
        if let Some(pos) = pos
            && any_label
        {
            chart
                .configure_series_labels()
                .position(pos)
                .margin(12)
                .legend_area_size(30)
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

    fn sample() -> LinePlot {
        let xs: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
        let mut sin: Vec<(f64, f64)> = xs.iter().map(|&x| (x, x.sin())).collect();
        sin[40].1 = f64::NAN;
        sin[41].0 = f64::INFINITY;
        LinePlot {
            title: "Thrust margin versus tilt".into(),
            x_label: "tilt angle [deg]".into(),
            y_label: "margin [N]".into(),
            series: vec![
                Series::line("sin", sin),
                Series {
                    label: "cos".into(),
                    points: xs.iter().map(|&x| (x, x.cos())).collect(),
                    style: SeriesStyle::LineAndMarkers,
                    color: Some(3),
                },
                Series::markers("samples", vec![(1.0, 0.5), (5.0, -0.5), (f64::NAN, 1.0)]),
                Series::line("", vec![]),
            ],
            markers: vec![
                Marker::new(3.0, 0.2, "optimum"),
                Marker::new(9.8, 0.9, "edge"),
            ],
            bands: vec![
                Band {
                    x0: 0.0,
                    x1: 2.5,
                    label: "A".into(),
                },
                Band {
                    x0: 2.5,
                    x1: 5.0,
                    label: "B".into(),
                },
                Band {
                    x0: 5.0,
                    x1: 7.5,
                    label: "C".into(),
                },
                Band {
                    x0: 7.5,
                    x1: 10.0,
                    label: "D".into(),
                },
            ],
            vlines: vec![VLine {
                x: 6.2,
                label: "limit".into(),
            }],
            size: (900, 650),
            ..Default::default()
        }
    }

    #[test]
    fn writes_svg_and_png() {
        let dir = tempfile::tempdir().expect("tempdir");
        let stem = dir.path().join("nested/dir/line");
        let plot = sample();
        let files = line_plot(&stem, &plot).expect("line plot");
        check_outputs(&files, plot.size, &plot.title);
        if let Some(g) = crate::test_util::gallery("line") {
            line_plot(&g, &plot).expect("gallery");
        }
    }

    #[test]
    fn custom_size_and_fixed_range_with_nan() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut plot = sample();
        plot.size = (640, 480);
        plot.y_range = Some((-0.5, 0.5));
        plot.legend = LegendPosition::LowerLeft;
        plot.series
            .push(Series::line("all nan", vec![(f64::NAN, f64::NAN); 3]));
        let files = line_plot(&dir.path().join("clipped"), &plot).expect("line plot");
        check_outputs(&files, (640, 480), &plot.title);
    }

    #[test]
    fn empty_is_error() {
        let dir = tempfile::tempdir().expect("tempdir");
        let plot = LinePlot {
            title: "empty".into(),
            series: vec![Series::line("nan", vec![(f64::NAN, 1.0)])],
            ..Default::default()
        };
        let err = line_plot(&dir.path().join("e"), &plot).expect_err("empty");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
        assert!(!dir.path().join("e.svg").exists());
    }

    #[test]
    fn bad_range_is_error() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut plot = sample();
        plot.y_range = Some((1.0, f64::NAN));
        let err = line_plot(&dir.path().join("r"), &plot).expect_err("bad range");
        assert!(matches!(err, PlotError::InvalidAxis { .. }), "{err}");
    }

    #[test]
    fn panels_and_reference_style() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut a = sample();
        a.series.push(Series::reference(
            "reference",
            (0..=10).map(|i| (i as f64, 0.1 * i as f64)).collect(),
        ));
        let mut b = sample();
        b.title = String::new();
        b.legend = LegendPosition::Hidden;
        let panels = vec![a.clone(), b.clone(), b.clone(), a, b];
        let files = LinePlot::draw_panels(
            &dir.path().join("grid"),
            "Panel grid",
            &panels,
            3,
            (1500, 900),
        )
        .expect("grid");
        check_outputs(&files, (1500, 900), "Panel grid");
        let files = LinePlot::draw_panels(&dir.path().join("one"), "", &panels[..1], 0, (700, 500))
            .expect("one panel");
        check_outputs(&files, (700, 500), &panels[0].title);
        let err = LinePlot::draw_panels(&dir.path().join("none"), "t", &[], 2, (700, 500))
            .expect_err("empty");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
        let bad = LinePlot {
            series: vec![Series::line("nan", vec![(f64::NAN, 1.0)])],
            ..Default::default()
        };
        let err = LinePlot::draw_panels(&dir.path().join("bad"), "t", &[bad], 1, (700, 500))
            .expect_err("empty panel");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
        if let Some(g) = crate::test_util::gallery("line-panels") {
            LinePlot::draw_panels(&g, "Panel grid", &panels, 3, (1500, 900)).expect("gallery");
        }
    }

    #[test]
    fn single_point_and_vline_only() {
        let dir = tempfile::tempdir().expect("tempdir");
        let plot = LinePlot {
            title: "one point".into(),
            series: vec![Series::line("p", vec![(1.0, 1.0)])],
            ..Default::default()
        };
        let files = line_plot(&dir.path().join("p"), &plot).expect("one point");
        check_outputs(&files, DEFAULT_SIZE, "one point");
        let plot = LinePlot {
            title: "only vline".into(),
            vlines: vec![VLine {
                x: 2.0,
                label: "x".into(),
            }],
            ..Default::default()
        };
        line_plot(&dir.path().join("v"), &plot).expect("vline only");
    }
}
