//! Peaks of the Chapter 3 / Appendix A fields: grid peaks refined by the Nelder–Mead maximiser of
//! `tiltlab_polytope::search`, as JSON and as labelled markers.

use super::fields::DegGrid;
use serde_json::{Value, json};
use std::f64::consts::PI;
use tiltlab_plot::Marker;
use tiltlab_polytope::search::{RefinedPeak, refine_peaks};
use tiltlab_polytope::sweep::local_maxima;

/// Grid peaks of `field` (α-periodic with period π when the grid spans it) refined by
/// [`nelder_mead_max`](tiltlab_polytope::search::nelder_mead_max) on `f(α_deg, β_deg)` (initial
/// simplex half a grid step, x tolerance 1e−9°), β kept in [β_min, β_max] of the grid.
pub(crate) fn refined_peaks(
    g: &DegGrid,
    field: &[f64],
    f: impl Fn(f64, f64) -> f64,
) -> Vec<RefinedPeak> {
    let peaks = local_maxima(&g.grid, field, 2, 0.0, Some(PI));
    let (bmin, bmax) = (
        g.betas_deg.first().copied().unwrap_or(-90.0),
        g.betas_deg.last().copied().unwrap_or(90.0),
    );
    let step = g
        .alphas_deg
        .windows(2)
        .map(|w| w[1] - w[0])
        .next()
        .unwrap_or(1.0);
    refine_peaks(peaks, (bmin, bmax), step / 2.0, 1e-9, f)
}

/// JSON of refined peaks: count and, per peak, grid and refined position/value.
pub(crate) fn peaks_json(peaks: &[RefinedPeak], what: &str) -> Value {
    json!({
        "quantity": what,
        "count": peaks.len(),
        "method": "grid: tiltlab_polytope::sweep::local_maxima(grid, field, ring 2, prominence 0, alpha_period π) \
                   (α = 0° and 180° columns identified); refined: Nelder–Mead on the exact formula from the grid peak \
                   (initial simplex half a grid step, restarts, x tolerance 1e-9°)",
        "peaks": peaks.iter().map(|p| json!({
            "grid": {
                "alpha_deg": p.grid.alpha.to_degrees(),
                "beta_deg": p.grid.beta.to_degrees(),
                "value": p.grid.value,
            },
            "refined": {
                "alpha_deg": p.alpha_deg + 0.0,
                "beta_deg": p.beta_deg + 0.0,
                "value": p.value,
                "evaluations": p.evaluations,
                "gain_over_grid": p.value - p.grid.value,
            },
        })).collect::<Vec<_>>(),
    })
}

/// α (deg) of a refined peak shown in [0°, 180°), with values within 1e−6° of 180° shown as 0°.
pub(crate) fn display_alpha(alpha_deg: f64) -> f64 {
    let a = alpha_deg.rem_euclid(180.0);
    if 180.0 - a < 1e-6 { 0.0 } else { a + 0.0 }
}

/// Markers for refined peaks, labelled with their position.
pub(crate) fn peak_markers(peaks: &[RefinedPeak]) -> Vec<Marker> {
    let mut out = Vec::new();
    for p in peaks {
        let (a, b) = (display_alpha(p.alpha_deg), p.beta_deg + 0.0);
        let b_shown = if b.abs() < 0.05 { 0.0 } else { b };
        out.push(Marker::new(a, b, format!("({a:.1}°, {b_shown:.1}°)")));
        // a peak on the α = 0 ≡ 180° edge is drawn on both edges
        if a < 1e-6 {
            out.push(Marker::new(180.0, b, ""));
        }
    }
    out
}
