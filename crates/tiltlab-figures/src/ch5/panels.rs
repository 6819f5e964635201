//! The Chapter 5 pictures' building blocks: curves thinned for drawing, log scales, the 2 × 3
//! state panels and the phase picture.

use crate::FigureError;
use crate::figure::{Context, Output};
use nalgebra::Vector3;
use tiltlab_plot::{LegendPosition, LinePlot, Marker, Series};

/// Most points per curve in a picture (the CSVs keep every sample).
pub(crate) const PLOT_POINTS: usize = 2100;

/// log₁₀ v for v > 0, NaN otherwise (breaks the line in a picture).
pub(crate) fn log10_pos(v: f64) -> f64 {
    if v > 0.0 && v.is_finite() {
        v.log10()
    } else {
        f64::NAN
    }
}

/// Every k-th point (and the last) so that at most about `max` remain.
pub(crate) fn thin(points: Vec<(f64, f64)>, max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max || max < 2 {
        return points;
    }
    let step = points.len().div_ceil(max);
    let last = points.len() - 1;
    points
        .iter()
        .enumerate()
        .filter(|(i, _)| i % step == 0 || *i == last)
        .map(|(_, p)| *p)
        .collect()
}

/// The points of `t`/`v` with t ≤ `t_max` (all of them for `t_max = ∞`), thinned.
pub(crate) fn curve(t: &[f64], v: impl Fn(usize) -> f64, t_max: f64) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .enumerate()
        .filter(|(_, ti)| **ti <= t_max + 1e-12)
        .map(|(i, &ti)| (ti, v(i)))
        .collect();
    thin(pts, PLOT_POINTS)
}

/// The polyline as separate two-point segments (NaN-separated): thick bitmap lines through
/// dense zigzags (noise) otherwise get long miter spikes at the acute joins.
pub(crate) fn segments(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(3 * points.len());
    for w in points.windows(2) {
        out.push(w[0]);
        out.push(w[1]);
        out.push((f64::NAN, f64::NAN));
    }
    if points.len() == 1 {
        out.extend(points);
    }
    out
}

/// Value `i` of a column, NaN past its end (runs of one figure share their time grid).
pub(crate) fn at(v: &[f64], i: usize) -> f64 {
    v.get(i).copied().unwrap_or(f64::NAN)
}

/// A padded y range of the finite values with t ≥ `t_from` of every series (`None` when
/// there are none).
pub(crate) fn y_range_from(series: &[Series], t_from: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(t, y) in &s.points {
            if t >= t_from && t.is_finite() && y.is_finite() {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    if lo > hi {
        return None;
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 };
    Some((lo - pad, hi + pad))
}

/// One plant trajectory of a state picture.
pub(crate) struct StateCurve<'a> {
    /// Legend label.
    pub label: String,
    /// Palette index.
    pub color: usize,
    /// Times.
    pub t: &'a [f64],
    /// States.
    pub x: &'a [Vector3<f64>],
}

/// The 2 × 3 state picture: x₁, x₂, x₃ of every curve against the reference z over the whole
/// horizon (top) and over [0, `t_zoom`] (bottom); the legend in the bottom-right panel.
#[allow(
    clippy::too_many_arguments,
    reason = "a picture of that many ingredients"
)]
pub(crate) fn state_picture(
    ctx: &Context<'_>,
    out: &mut Output,
    title: &str,
    curves: &[StateCurve<'_>],
    t_ref: &[f64],
    z: &[Vector3<f64>],
    t_zoom: f64,
) -> Result<(), FigureError> {
    let mut panels = Vec::new();
    for (row, t_max) in [f64::INFINITY, t_zoom].into_iter().enumerate() {
        for k in 0..3 {
            let mut series: Vec<Series> = curves
                .iter()
                .map(|c| {
                    Series::line(c.label.clone(), curve(c.t, |i| c.x[i][k], t_max))
                        .with_color(c.color)
                })
                .collect();
            series.push(Series::reference(
                "reference z",
                curve(t_ref, |i| z[i][k], t_max),
            ));
            let span = if row == 0 {
                "whole run".to_string()
            } else {
                format!("first {t_zoom} s")
            };
            panels.push(LinePlot {
                title: format!("x{} ({span})", ["₁", "₂", "₃"][k]),
                x_label: "t [s]".into(),
                y_label: format!("x{} [–]", ["₁", "₂", "₃"][k]),
                series,
                legend: if row == 1 && k == 2 {
                    LegendPosition::UpperRight
                } else {
                    LegendPosition::Hidden
                },
                ..Default::default()
            });
        }
    }
    out.picture(LinePlot::draw_panels(
        &ctx.dir.join("plot"),
        title,
        &panels,
        3,
        (1800, 1050),
    ))
}

/// The x₁–x₃ projection ("3-D-ish" view of the butterfly): the reference over the whole run
/// (dashed) and each plant curve over [0, `t_max`], with the initial states marked.
pub(crate) fn phase_picture(
    ctx: &Context<'_>,
    out: &mut Output,
    title: &str,
    curves: &[StateCurve<'_>],
    z: &[Vector3<f64>],
    t_max: f64,
) -> Result<(), FigureError> {
    let mut series: Vec<Series> = curves
        .iter()
        .map(|c| {
            let pts: Vec<(f64, f64)> =
                c.t.iter()
                    .zip(c.x)
                    .filter(|(t, _)| **t <= t_max + 1e-12)
                    .map(|(_, x)| (x[0], x[2]))
                    .collect();
            Series::line(c.label.clone(), thin(pts, 4 * PLOT_POINTS)).with_color(c.color)
        })
        .collect();
    series.push(Series::reference(
        "reference z",
        thin(z.iter().map(|v| (v[0], v[2])).collect(), 4 * PLOT_POINTS),
    ));
    let mut markers = Vec::new();
    if let Some(z0) = z.first() {
        markers.push(Marker::new(z0[0], z0[2], "z(0)"));
    }
    if curves.len() == 1
        && let Some(x0) = curves[0].x.first()
    {
        markers.push(Marker::new(x0[0], x0[2], "x(0)"));
    }
    out.picture(tiltlab_plot::line_plot(
        &ctx.dir.join("phase"),
        &LinePlot {
            title: title.to_string(),
            x_label: "x₁ [–]".into(),
            y_label: "x₃ [–]".into(),
            series,
            markers,
            size: (1000, 800),
            legend: LegendPosition::UpperRight,
            ..Default::default()
        },
    ))
}
