//! Helpers private to the Chapter 3 / Appendix A generators: platforms, swept fields with
//! progress, a 2-D Nelder–Mead maximiser for peak refinement, heatmap and 3-D surface builders.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::{Value, json};
use tiltlab_model::Platform;
use tiltlab_model::presets::{self, TABLE_2_1_CF, TABLE_2_1_UMAX};
use tiltlab_polytope::Method;
use tiltlab_polytope::metrics::{Metric, evaluate};
use tiltlab_polytope::sweep::{
    Grid, Peak, StarVolume, local_maxima, star_unconstrained_volume, sweep,
};

use crate::FigureError;
use crate::plot::{ContourOverlay, Heatmap, Marker, Mesh, Scene3d};
use crate::registry::Context;

/// Largest thrust of one rotor, `c_f ū` (N), of the Table 2.1 rotors.
pub(crate) fn thrust_max() -> f64 {
    TABLE_2_1_CF * TABLE_2_1_UMAX
}

/// The Table 2.1 star platform with `n_rotors` rotors at (α, β) given in degrees.
pub(crate) fn star(
    n_rotors: usize,
    alpha_deg: f64,
    beta_deg: f64,
) -> Result<Platform, FigureError> {
    Ok(presets::star_table_2_1_params(
        n_rotors,
        alpha_deg.to_radians(),
        beta_deg.to_radians(),
    )?)
}

/// A rectangular grid kept in degrees (for data files) and radians (for the sweep).
pub(crate) struct DegGrid {
    /// α values (deg), the fast index.
    pub alphas_deg: Vec<f64>,
    /// β values (deg), the slow index.
    pub betas_deg: Vec<f64>,
    /// The same grid in radians.
    pub grid: Grid,
}

impl DegGrid {
    /// `na × nb` evenly spaced nodes over `[a0, a1] × [b0, b1]` (deg, inclusive).
    pub fn new(a: (f64, f64), na: usize, b: (f64, f64), nb: usize) -> Self {
        let alphas_deg = crate::common::degrees(a.0, a.1, na);
        let betas_deg = crate::common::degrees(b.0, b.1, nb);
        let grid = Grid {
            alphas: alphas_deg.iter().map(|d| d.to_radians()).collect(),
            betas: betas_deg.iter().map(|d| d.to_radians()).collect(),
        };
        DegGrid {
            alphas_deg,
            betas_deg,
            grid,
        }
    }
    /// Number of α nodes.
    pub fn na(&self) -> usize {
        self.alphas_deg.len()
    }
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.grid.len()
    }
    /// (α, β) in degrees of cell `k` (row-major, α fastest).
    pub fn cell_deg(&self, k: usize) -> (f64, f64) {
        let na = self.na().max(1);
        (self.alphas_deg[k % na], self.betas_deg[k / na])
    }
    /// Index of β closest to `beta_deg`.
    pub fn nearest_beta(&self, beta_deg: f64) -> usize {
        nearest(&self.betas_deg, beta_deg)
    }
}

/// Index of the value of `xs` closest to `x` (0 for an empty slice).
pub(crate) fn nearest(xs: &[f64], x: f64) -> usize {
    xs.iter()
        .enumerate()
        .min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()))
        .map_or(0, |(i, _)| i)
}

/// A progress callback for [`sweep`]: reports `"<label> NN %"` to the context at most once per
/// percent.
pub(crate) fn progress_fn<'a>(
    ctx: &Context<'a>,
    label: &'a str,
    total: usize,
) -> impl Fn(usize) + Sync + 'a {
    let sink = ctx.progress;
    let last = AtomicUsize::new(usize::MAX);
    move |done: usize| {
        let pct = (done * 100).checked_div(total).unwrap_or(100);
        if last.swap(pct, Ordering::Relaxed) != pct {
            sink(&format!("{label} {pct} %"));
        }
    }
}

/// V_F of the uniform Table 2.1 star platform with `n_rotors` rotors on `g` (N³), by the exact
/// allocation-free zonotope formula (NaN where it fails, which it does not for n ∈ 3..=16).
pub(crate) fn vf_field(ctx: &Context<'_>, g: &DegGrid, n_rotors: usize, label: &str) -> Vec<f64> {
    let cb = progress_fn(ctx, label, g.len());
    let Ok(star) = StarVolume::new(n_rotors, thrust_max()) else {
        return vec![f64::NAN; g.len()];
    };
    sweep(
        &g.grid,
        |a, b| star.volume(a, b).unwrap_or(f64::NAN),
        Some(&cb),
    )
}

/// V_F at (α, β) in degrees (NaN on failure).
pub(crate) fn vf_at(n_rotors: usize, alpha_deg: f64, beta_deg: f64) -> f64 {
    star_unconstrained_volume(
        n_rotors,
        alpha_deg.to_radians(),
        beta_deg.to_radians(),
        thrust_max(),
    )
    .unwrap_or(f64::NAN)
}

/// A swept set of metrics.
pub(crate) struct MetricFields {
    /// One row-major field per metric (NaN where the cell failed).
    pub fields: Vec<Vec<f64>>,
    /// Cells with values from a fallback (none since the library handles every cell).
    pub fallback: Vec<usize>,
    /// Cells without values (failed, no fallback).
    pub failed: Vec<usize>,
}

/// Metrics of the Table 2.1 hexarotor swept over `g`. A cell where `evaluate` fails (it never
/// does on the thesis grids, see `tests/sweep_hulls.rs`) is NaN and listed as failed.
pub(crate) fn metric_fields(
    ctx: &Context<'_>,
    g: &DegGrid,
    metrics: &[Metric],
    label: &str,
) -> MetricFields {
    let cb = progress_fn(ctx, label, g.len());
    let cells: Vec<(u8, Vec<f64>)> = sweep(
        &g.grid,
        |a, b| {
            let Ok(p) = presets::hexarotor_table_2_1_params(a, b) else {
                return (2, vec![f64::NAN; metrics.len()]);
            };
            match evaluate(&p, Method::Exact, metrics) {
                Ok(v) => (0, v),
                Err(_) => (2, vec![f64::NAN; metrics.len()]),
            }
        },
        Some(&cb),
    );
    let pick = |s: u8| {
        cells
            .iter()
            .enumerate()
            .filter(|(_, c)| c.0 == s)
            .map(|(k, _)| k)
            .collect::<Vec<_>>()
    };
    let fields = (0..metrics.len())
        .map(|m| {
            cells
                .iter()
                .map(|c| c.1.get(m).copied().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    MetricFields {
        fields,
        fallback: pick(1),
        failed: pick(2),
    }
}

/// Writes `failed_cells.csv` (α, β, 1 = fallback values / 0 = no values) when some cells
/// needed a fallback or failed, and notes it.
pub(crate) fn report_failures(
    ctx: &Context<'_>,
    out: &mut crate::registry::Output,
    g: &DegGrid,
    mf: &MetricFields,
) -> Result<(), FigureError> {
    if mf.fallback.is_empty() && mf.failed.is_empty() {
        return Ok(());
    }
    let mut rows: Vec<Vec<f64>> = mf
        .fallback
        .iter()
        .map(|&k| (k, 1.0))
        .chain(mf.failed.iter().map(|&k| (k, 0.0)))
        .map(|(k, f)| {
            let (a, b) = g.cell_deg(k);
            vec![a, b, f]
        })
        .collect();
    rows.sort_by(|x, y| x[1].total_cmp(&y[1]).then(x[0].total_cmp(&y[0])));
    out.csv(
        &ctx.dir,
        "failed_cells.csv",
        &["alpha_deg", "beta_deg", "fallback_used"],
        &rows,
    )?;
    out.note(format!(
        "tiltlab_polytope::evaluate returned an error on {} of {} cells (listed in failed_cells.csv); \
         they have no value (NaN, grey).",
        mf.fallback.len() + mf.failed.len(),
        g.len(),
    ));
    Ok(())
}

/// Metrics of the Table 2.1 hexarotor at one (α, β) in degrees (NaN on failure).
pub(crate) fn metrics_at(alpha_deg: f64, beta_deg: f64, metrics: &[Metric]) -> Vec<f64> {
    presets::hexarotor_table_2_1_params(alpha_deg.to_radians(), beta_deg.to_radians())
        .ok()
        .and_then(|p| evaluate(&p, Method::Exact, metrics).ok())
        .unwrap_or_else(|| vec![f64::NAN; metrics.len()])
}

/// Result of [`nelder_mead_max`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct NmResult {
    /// Maximiser.
    pub x: [f64; 2],
    /// Maximum.
    pub value: f64,
    /// Function evaluations used.
    pub evaluations: usize,
}

/// Maximises `f` over ℝ² by Nelder–Mead (reflection 1, expansion 2, contraction ½, shrink ½)
/// from `x0` with initial simplex size `step`, restarted from the best point with a quarter of
/// the previous size until a restart no longer improves. Stops a run when the simplex diameter
/// is below `xtol` or 2000 iterations pass. NaN counts as −∞.
pub(crate) fn nelder_mead_max(
    f: impl Fn([f64; 2]) -> f64,
    x0: [f64; 2],
    step: f64,
    xtol: f64,
) -> NmResult {
    let g = |x: [f64; 2]| {
        let v = f(x);
        if v.is_nan() { f64::NEG_INFINITY } else { v }
    };
    let mut evals = 0usize;
    let mut best = (x0, g(x0));
    evals += 1;
    let mut size = step;
    for _restart in 0..6 {
        let start = best;
        let mut s: Vec<([f64; 2], f64)> = vec![
            start,
            ([start.0[0] + size, start.0[1]], 0.0),
            ([start.0[0], start.0[1] + size], 0.0),
        ];
        for p in s.iter_mut().skip(1) {
            p.1 = g(p.0);
            evals += 1;
        }
        for _ in 0..2000 {
            s.sort_by(|a, b| b.1.total_cmp(&a.1));
            let diam = s
                .iter()
                .skip(1)
                .map(|p| (p.0[0] - s[0].0[0]).hypot(p.0[1] - s[0].0[1]))
                .fold(0.0, f64::max);
            if diam <= xtol {
                break;
            }
            let c = [(s[0].0[0] + s[1].0[0]) / 2.0, (s[0].0[1] + s[1].0[1]) / 2.0];
            let along = |t: f64| [c[0] + t * (s[2].0[0] - c[0]), c[1] + t * (s[2].0[1] - c[1])];
            let xr = along(-1.0);
            let fr = g(xr);
            evals += 1;
            if fr > s[0].1 {
                let xe = along(-2.0);
                let fe = g(xe);
                evals += 1;
                s[2] = if fe > fr { (xe, fe) } else { (xr, fr) };
            } else if fr > s[1].1 {
                s[2] = (xr, fr);
            } else {
                let t = if fr > s[2].1 { -0.5 } else { 0.5 };
                let xc = along(t);
                let fc = g(xc);
                evals += 1;
                if fc > s[2].1.max(if t < 0.0 { fr } else { f64::NEG_INFINITY }) {
                    s[2] = (xc, fc);
                } else {
                    for k in 1..3 {
                        let x = [
                            s[0].0[0] + 0.5 * (s[k].0[0] - s[0].0[0]),
                            s[0].0[1] + 0.5 * (s[k].0[1] - s[0].0[1]),
                        ];
                        s[k] = (x, g(x));
                        evals += 1;
                    }
                }
            }
        }
        s.sort_by(|a, b| b.1.total_cmp(&a.1));
        let improved = s[0].1 > best.1;
        if improved {
            best = s[0];
        }
        if !improved && size <= 4.0 * xtol {
            break;
        }
        size = (size / 4.0).max(xtol);
    }
    NmResult {
        x: best.0,
        value: best.1,
        evaluations: evals,
    }
}

/// A grid peak and its continuous refinement.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RefinedPeak {
    /// The grid peak.
    pub grid: Peak,
    /// Refined α (deg), within 90° of the grid α (no wrapping into [0°, 180°)).
    pub alpha_deg: f64,
    /// Refined β (deg).
    pub beta_deg: f64,
    /// Refined value.
    pub value: f64,
    /// Function evaluations of the refinement.
    pub evaluations: usize,
}

/// Grid peaks of `field` (α-periodic with period π when the grid spans it) refined by
/// [`nelder_mead_max`] on `f(α_deg, β_deg)`, β kept in [β_min, β_max] of the grid.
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
    peaks
        .into_iter()
        .map(|p| {
            let a0 = p.alpha.to_degrees();
            let b0 = p.beta.to_degrees();
            let r = nelder_mead_max(
                |x| {
                    if x[1] < bmin || x[1] > bmax {
                        f64::NAN
                    } else {
                        f(x[0], x[1])
                    }
                },
                [a0, b0],
                step / 2.0,
                1e-9,
            );
            RefinedPeak {
                grid: p,
                alpha_deg: r.x[0],
                beta_deg: r.x[1],
                value: r.value,
                evaluations: r.evaluations,
            }
        })
        .collect()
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

/// Rows `alpha_deg, beta_deg, field…` of a swept grid.
pub(crate) fn grid_rows(g: &DegGrid, fields: &[&[f64]]) -> Vec<Vec<f64>> {
    (0..g.len())
        .map(|k| {
            let (a, b) = g.cell_deg(k);
            let mut r = vec![a, b];
            r.extend(fields.iter().map(|f| f.get(k).copied().unwrap_or(f64::NAN)));
            r
        })
        .collect()
}

/// A heatmap over `g` (α on x, β on y, degrees).
pub(crate) fn heatmap_of(g: &DegGrid, values: &[f64], title: &str, colorbar: &str) -> Heatmap {
    Heatmap {
        title: title.to_string(),
        x_label: "cant angle α (deg)".into(),
        y_label: "dihedral angle β (deg)".into(),
        xs: g.alphas_deg.clone(),
        ys: g.betas_deg.clone(),
        values: values.to_vec(),
        colorbar_label: colorbar.to_string(),
        ..Default::default()
    }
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

/// An iso-line overlay.
pub(crate) fn overlay(field: Vec<f64>, level: f64, label: &str, color: usize) -> ContourOverlay {
    ContourOverlay {
        field,
        level,
        label: label.to_string(),
        color: Some(color),
    }
}

/// Small circles (radius `r_deg` in grid units) around points, drawn as iso-lines of the
/// distance field; a workaround for heatmap markers having one fixed colour.
pub(crate) fn ring_overlay(
    g: &DegGrid,
    pts: &[(f64, f64)],
    r_deg: f64,
    label: &str,
    color: usize,
) -> ContourOverlay {
    let field = (0..g.len())
        .map(|k| {
            let (a, b) = g.cell_deg(k);
            pts.iter()
                .map(|(pa, pb)| (a - pa).hypot(b - pb))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    overlay(field, r_deg, label, color)
}

/// Viridis-like colour bands for a 3-D height-field picture.
const BANDS: [(u8, u8, u8); 16] = [
    (68, 1, 84),
    (72, 26, 108),
    (71, 47, 125),
    (65, 68, 135),
    (57, 86, 140),
    (49, 104, 142),
    (42, 120, 142),
    (35, 137, 142),
    (31, 153, 138),
    (34, 168, 132),
    (53, 183, 121),
    (84, 197, 104),
    (122, 209, 81),
    (165, 219, 54),
    (210, 226, 27),
    (253, 231, 37),
];

/// A height-field surface `z = field / z_scale` over `g`, subsampled to at most `max_nodes`
/// per axis, as quads split into colour bands by height (one mesh per band).
pub(crate) fn surface_meshes(
    g: &DegGrid,
    field: &[f64],
    z_scale: f64,
    max_nodes: usize,
) -> Vec<Mesh> {
    let (na, nb) = (g.na(), g.betas_deg.len());
    let stride = |n: usize| (n.saturating_sub(1)).div_ceil(max_nodes.max(2) - 1).max(1);
    let (sa, sb) = (stride(na), stride(nb));
    let ia: Vec<usize> = (0..na).step_by(sa).chain(std::iter::once(na - 1)).collect();
    let ib: Vec<usize> = (0..nb).step_by(sb).chain(std::iter::once(nb - 1)).collect();
    let dedup = |mut v: Vec<usize>| {
        v.dedup();
        v
    };
    let (ia, ib) = (dedup(ia), dedup(ib));
    let zmax = field
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let zmin = field
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    let mut bands: Vec<Vec<Vec<[f64; 3]>>> = vec![Vec::new(); BANDS.len()];
    let at = |i: usize, j: usize| [g.alphas_deg[i], g.betas_deg[j], field[j * na + i] / z_scale];
    for wj in ib.windows(2) {
        for wi in ia.windows(2) {
            let q = [
                at(wi[0], wj[0]),
                at(wi[1], wj[0]),
                at(wi[1], wj[1]),
                at(wi[0], wj[1]),
            ];
            if q.iter().any(|p| !p[2].is_finite()) {
                continue;
            }
            let zc = q.iter().map(|p| p[2]).sum::<f64>() / 4.0 * z_scale;
            let t = if zmax > zmin {
                (zc - zmin) / (zmax - zmin)
            } else {
                0.0
            };
            let k = ((t * BANDS.len() as f64) as usize).min(BANDS.len() - 1);
            bands[k].push(q.to_vec());
        }
    }
    bands
        .into_iter()
        .zip(BANDS)
        .filter(|(f, _)| !f.is_empty())
        .map(|(faces, rgb)| Mesh {
            faces,
            rgb,
            alpha: 1.0,
            draw_edges: false,
            label: String::new(),
        })
        .collect()
}

/// A 3-D scene with force axes in newtons.
pub(crate) fn force_scene(title: &str, meshes: Vec<Mesh>) -> Scene3d {
    Scene3d {
        title: title.to_string(),
        axis_labels: ["f_x (N)".into(), "f_y (N)".into(), "f_z (N)".into()],
        meshes,
        ..Default::default()
    }
}

/// Relative difference `|a − b| / |b|` (absolute when b = 0).
pub(crate) fn rel_diff(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        (a - b).abs()
    } else {
        ((a - b) / b).abs()
    }
}

/// Height unit of a 3-D surface over degree axes (all axes share one scale): the smallest
/// `m · 10^k`, m ∈ {1, 2, 5}, with `max / unit ≤ 100`, as (unit, label such as "2e3").
pub(crate) fn surface_unit(max: f64) -> (f64, String) {
    if !(max > 0.0 && max.is_finite()) {
        return (1.0, "1".into());
    }
    let k = (max.log10() - 2.0).floor() as i32;
    for kk in [k, k + 1] {
        for m in [1.0, 2.0, 5.0] {
            let unit = m * 10f64.powi(kk);
            if max / unit <= 100.0 {
                return (unit, format!("{m}e{kk}"));
            }
        }
    }
    (10f64.powi(k + 2), format!("1e{}", k + 2))
}

/// Maximum of the finite values with its index.
pub(crate) fn argmax(v: &[f64]) -> Option<(usize, f64)> {
    v.iter()
        .copied()
        .enumerate()
        .filter(|(_, x)| x.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// Compresses sorted α values into ranges "a–b" at grid step `step`.
pub(crate) fn ranges(xs: &[f64], step: f64) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < xs.len() {
        let mut j = i;
        while j + 1 < xs.len() && xs[j + 1] - xs[j] <= 1.5 * step {
            j += 1;
        }
        out.push(if i == j {
            format!("{:.1}°", xs[i])
        } else {
            format!("{:.1}°–{:.1}°", xs[i], xs[j])
        });
        i = j + 1;
    }
    if out.is_empty() {
        "none".into()
    } else {
        out.join(", ")
    }
}

/// `x` for display, with |x| < 1e−9 shown as 0 (no "−0.000").
pub(crate) fn clean(x: f64) -> f64 {
    if x.abs() < 1e-9 { 0.0 } else { x }
}
