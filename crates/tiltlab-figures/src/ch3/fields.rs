//! Swept fields of the Chapter 3 / Appendix A generators: the Table 2.1 platforms, (α, β)
//! grids kept in degrees, V_F and metric sweeps with progress, and small field statistics.

use crate::FigureError;
use crate::figure::Context;
use std::sync::atomic::{AtomicUsize, Ordering};
use tiltlab_model::Platform;
use tiltlab_model::presets::{self, TABLE_2_1_CF, TABLE_2_1_UMAX};
use tiltlab_polytope::Method;
use tiltlab_polytope::metrics::{Metric, evaluate};
use tiltlab_polytope::sweep::{Grid, StarVolume, star_unconstrained_volume, sweep};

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
        let alphas_deg = degrees(a.0, a.1, na);
        let betas_deg = degrees(b.0, b.1, nb);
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

/// `count` evenly spaced degrees from `start` to `end` inclusive.
pub(crate) fn degrees(start: f64, end: f64, count: usize) -> Vec<f64> {
    Grid::linspace(start, end, count)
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
    out: &mut crate::figure::Output,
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
