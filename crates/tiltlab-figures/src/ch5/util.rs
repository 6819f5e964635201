//! Helpers shared by the Chapter 5 generators: the experiment (full or quick), formatting,
//! thinning, the state/error panels and the analytic metric's certificate.

use nalgebra::{SVector, Vector3};
use serde_json::{Value, json};
use std::sync::{Arc, Mutex, OnceLock};
use tiltlab_contraction::certificate::metric_bounds;
use tiltlab_contraction::certificate::{
    CertificateOptions, Samples, Theorem542Bound, assumption_5_3_2, certify, output_integrability,
    required_rho, theorem_5_4_2,
};
use tiltlab_contraction::controllers::ClosedLoopRun;
use tiltlab_contraction::lorenz::learned::{
    LearnedLorenz, LearnedLorenzConfig, Stage, train_lorenz,
};
use tiltlab_contraction::lorenz::{
    LorenzExperiment, LorenzRegressor, THETA_TRUE_ONE, THETA_TRUE_TWO, psi_sin,
};
use tiltlab_contraction::{CertificateReport, ContractionError};

use crate::FigureError;
use crate::plot::{LegendPosition, LinePlot, Marker, Series};
use crate::registry::{Context, Output, fmt_f64};

/// Most points per curve in a picture (the CSVs keep every sample).
pub(crate) const PLOT_POINTS: usize = 2100;
/// Number of initial conditions in quick mode.
const QUICK_RUNS: usize = 3;
/// Noise-free horizon in quick mode.
const QUICK_T_END: f64 = 5.0;
/// Noisy horizon in quick mode.
const QUICK_T_END_NOISY: f64 = 3.0;
/// Certificate grid points per axis (full / quick).
const CERT_PER_AXIS: (usize, usize) = (31, 11);
/// Floor of the exponential-bound check: below it the error sits at round-off.
pub(crate) const BOUND_FLOOR: f64 = 1e-13;

/// The experiment of [`LorenzExperiment::thesis_choice`]; quick mode keeps the first
/// [`QUICK_RUNS`] initial states and shortens the horizons to [`QUICK_T_END`] /
/// [`QUICK_T_END_NOISY`].
pub(crate) fn experiment(ctx: &Context<'_>) -> LorenzExperiment {
    let mut ex = LorenzExperiment::thesis_choice();
    if ctx.quick {
        ex.x0.truncate(QUICK_RUNS);
        ex.t_end = QUICK_T_END;
        ex.t_end_noisy = QUICK_T_END_NOISY;
    }
    ex
}

/// √(p̄/p̲) of the analytic metric: the overshoot factor of (5.33)/(5.40).
pub(crate) fn overshoot_factor(ex: &LorenzExperiment) -> f64 {
    let (lo, hi) = ex.metric.bounds();
    (hi / lo).sqrt()
}

/// Seed of the learned networks (every training stream).
pub(crate) const NN_SEED: u64 = 3;
/// Epochs of the quick-mode networks.
const NN_QUICK_EPOCHS: usize = 10;

/// The trained networks of one configuration, with what the figures report about them.
pub(crate) struct Learned {
    /// Networks and κ.
    pub net: LearnedLorenz,
    /// "small (2×64, 50 epochs)" etc.
    pub size: String,
    /// (stage, epoch, validation loss) after every epoch.
    pub history: Vec<(Stage, usize, f64)>,
    /// Wall time of the training (s).
    pub seconds: f64,
    /// (p̲, p̄) of the learned P on the certificate grid.
    pub p_bounds: (f64, f64),
}

type LearnedCache = Mutex<Vec<((bool, bool), Arc<Learned>)>>;

/// Trained networks shared by every learned-variant figure of a process (trained once per
/// (quick, thesis-size) pair).
static LEARNED: OnceLock<LearnedCache> = OnceLock::new();

/// The learned networks for `ctx` (quick: [`LearnedLorenzConfig::reduced`] with
/// [`NN_QUICK_EPOCHS`]; `ctx.thesis_networks`: [`LearnedLorenzConfig::thesis`]; otherwise
/// [`LearnedLorenzConfig::small`]), trained on first use.
pub(crate) fn learned(ctx: &Context<'_>) -> Result<Arc<Learned>, FigureError> {
    let key = (ctx.quick, ctx.thesis_networks);
    let cache = LEARNED.get_or_init(Default::default);
    let mut guard = cache
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some((_, l)) = guard.iter().find(|(k, _)| *k == key) {
        return Ok(Arc::clone(l));
    }
    let (config, size) = if ctx.thesis_networks {
        (LearnedLorenzConfig::thesis(NN_SEED), "thesis size")
    } else if ctx.quick {
        (
            LearnedLorenzConfig::reduced(NN_SEED, NN_QUICK_EPOCHS),
            "reduced (quick mode)",
        )
    } else {
        (LearnedLorenzConfig::small(NN_SEED), "small (default)")
    };
    let size = format!(
        "{size}: metric {:?}, potentials {:?} tanh, {} / {} epochs, {} points",
        config.metric.hidden,
        config.potential.hidden,
        config.metric.epochs,
        config.potential.epochs,
        config.metric.samples.count
    );
    let ex = LorenzExperiment::thesis_choice();
    let history = Mutex::new(Vec::new());
    let t0 = std::time::Instant::now();
    let net = train_lorenz(&ex, &config, &|stage, epoch, loss| {
        (ctx.progress)(&format!(
            "training the {} network, epoch {}",
            stage.name(),
            epoch + 1
        ));
        history
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push((stage, epoch, loss));
    })?;
    let seconds = t0.elapsed().as_secs_f64();
    let grid = ex.certificate_box(cert_per_axis(ctx.quick))?;
    let p_bounds = metric_bounds(&net.metric, &grid);
    let l = Arc::new(Learned {
        net,
        size,
        history: history
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner),
        seconds,
        p_bounds,
    });
    guard.push((key, Arc::clone(&l)));
    Ok(l)
}

/// Where a Chapter 5 figure's metric and potentials come from.
#[derive(Clone)]
pub(crate) enum Source {
    /// The analytic metric of SPEC-NOTES and its exact potentials.
    Analytic,
    /// The learned networks (§5.4.4).
    Learned(Arc<Learned>),
}

impl Source {
    /// The analytic source, or the learned one (trained on first use).
    pub(crate) fn new(ctx: &Context<'_>, learned_nets: bool) -> Result<Self, FigureError> {
        Ok(if learned_nets {
            Source::Learned(learned(ctx)?)
        } else {
            Source::Analytic
        })
    }

    /// The experiment of `ctx` with this source's ρ, λ and κ (the learned constants and
    /// κ = ρ/2 for the networks).
    pub(crate) fn experiment(&self, ctx: &Context<'_>) -> LorenzExperiment {
        let mut ex = experiment(ctx);
        if let Source::Learned(l) = self {
            let c = l.net.metric.constants();
            ex.rho = c.rho();
            ex.lambda = c.lambda();
            ex.kappa = l.net.kappa;
        }
        ex
    }

    /// √(p̄/p̲) of the metric (learned: on the certificate grid).
    pub(crate) fn overshoot(&self, ex: &LorenzExperiment) -> f64 {
        match self {
            Source::Analytic => overshoot_factor(ex),
            Source::Learned(l) => (l.p_bounds.1 / l.p_bounds.0).sqrt(),
        }
    }

    /// Whether the networks are used.
    pub(crate) fn is_learned(&self) -> bool {
        matches!(self, Source::Learned(_))
    }

    /// The figure number as shown in picture titles ("Fig 5.8", "Fig 5.8 (learned networks)").
    pub(crate) fn figure(&self, fig: &str) -> String {
        match self {
            Source::Analytic => fig.to_string(),
            Source::Learned(_) => format!("{fig} (learned networks)"),
        }
    }

    /// One sentence for the notes: what the metric and u_f are.
    pub(crate) fn describe(&self) -> String {
        match self {
            Source::Analytic => "the analytic metric P = DΦᵀP̃DΦ, P̃ = diag(1, 0.02, 0.02), with its                  exact potentials u_f(x) = x₁ and u_f(y) = y"
                .into(),
            Source::Learned(l) => {
                let c = l.net.metric.constants();
                format!(
                    "the learned networks of §5.4.4 (tiltlab_contraction::learned): metric 𝒫(x)                      trained on (5.52)–(5.53), then u_f(x) and u_f(y), y = x₁, trained on (5.54)                      against the frozen metric; {}; data x ~ U(certificate box), seed {NN_SEED};                      learned ρ = {}, λ = {}, ε = {}, p̲ = {}, κ = ρ/2 = {}; training {} s; the                      learned certificate is fig-5-1-nn/certificate.json",
                    l.size,
                    sig3(c.rho()),
                    sig3(c.lambda()),
                    sig3(c.epsilon()),
                    sig3(c.p_lower()),
                    sig3(l.net.kappa),
                    sig3(l.seconds)
                )
            }
        }
    }

    /// The one-parameter adaptive run.
    pub(crate) fn run_adaptive_one(
        &self,
        ex: &LorenzExperiment,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 1>, ContractionError> {
        match self {
            Source::Analytic => ex.run_adaptive_one(run, sigma),
            Source::Learned(l) => l.net.run_adaptive_one(ex, run, sigma),
        }
    }

    /// The two-parameter adaptive run.
    pub(crate) fn run_adaptive_two(
        &self,
        ex: &LorenzExperiment,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 2>, ContractionError> {
        match self {
            Source::Analytic => ex.run_adaptive_two(run, sigma),
            Source::Learned(l) => l.net.run_adaptive_two(ex, run, sigma),
        }
    }

    /// The adaptive loop with adaptation off (Γ ≈ 0, θ̂ ≡ 0): the §5.3.2 baseline.
    pub(crate) fn run_baseline<const D: usize, const S: usize>(
        &self,
        ex: &LorenzExperiment,
        regressor: LorenzRegressor<D>,
        theta_true: [f64; D],
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, D>, ContractionError> {
        let mut off = ex.clone();
        off.gamma = GAMMA_OFF;
        match self {
            Source::Analytic => off.run_adaptive_with::<_, _, D, S>(
                &ex.metric, ex.metric, ex.kappa, regressor, theta_true, run, 0.0,
            ),
            Source::Learned(l) => off.run_adaptive_with::<_, _, D, S>(
                &l.net.metric,
                l.net.feedback.clone(),
                l.net.kappa,
                regressor,
                theta_true,
                run,
                0.0,
            ),
        }
    }

    /// The noise-free or noisy output-feedback run.
    pub(crate) fn run_output_feedback(
        &self,
        ex: &LorenzExperiment,
        run: usize,
        noisy: bool,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        match (self, noisy) {
            (Source::Analytic, false) => ex.run_output_feedback(run),
            (Source::Analytic, true) => ex.run_output_feedback_noisy(run),
            (Source::Learned(l), false) => l.net.run_output_feedback(ex, run),
            (Source::Learned(l), true) => l.net.run_output_feedback_noisy(ex, run),
        }
    }
}

/// Γ of the non-adaptive baseline: θ̂ stays at 0 to round-off (≈ 1e-297).
pub(crate) const GAMMA_OFF: f64 = 1e-300;

/// Three significant digits (scientific outside 1e-3..1e6); shared with chapter 4.
pub(crate) use crate::ch4::util::sig3;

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
    out.picture(crate::plot::line_plot(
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

/// The analytic metric's certificate on the box grid, with the data behind it.
pub(crate) struct Certificate {
    /// Every check.
    pub report: CertificateReport,
    /// Thresholds.
    pub options: CertificateOptions,
    /// Grid points per axis.
    pub per_axis: usize,
    /// Theorem 5.4.2's quantities.
    pub bound: Theorem542Bound,
    /// The smallest ρ certifying λ on the grid.
    pub required_rho: f64,
    /// Global (p̲, p̄) of the metric.
    pub p_bounds: (f64, f64),
}

/// Certificate grid points per axis.
pub(crate) fn cert_per_axis(quick: bool) -> usize {
    if quick {
        CERT_PER_AXIS.1
    } else {
        CERT_PER_AXIS.0
    }
}

/// Certifies the analytic metric of `ex` (state feedback (5.14a,b), (5.9), (5.15), (5.16);
/// output feedback (5.38) and Thm 5.4.2; the adaptive (5.19a) for both regressors) on the
/// certificate box with 31 (quick: 11) points per axis.
pub(crate) fn certificate(
    ex: &LorenzExperiment,
    quick: bool,
) -> Result<Certificate, ContractionError> {
    let per_axis = cert_per_axis(quick);
    let samples: Samples<3> = ex.certificate_box(per_axis)?;
    let p_bounds = ex.metric.bounds();
    let options = CertificateOptions {
        rho: ex.rho,
        lambda: ex.lambda,
        // 1 % inside the global bounds.
        p_lower: 0.99 * p_bounds.0,
        p_upper: 1.01 * p_bounds.1,
        killing_tolerance: 1e-9,
        integrability_tolerance: 1e-9,
    };
    let sys = &ex.system;
    let metric = ex.metric;
    let mut report = certify(sys, &metric, &metric, &psi_sin, &samples, &options);
    let potential = metric.output_potential()?;
    report.push(output_integrability(
        sys, &metric, &potential, &samples, 1e-9,
    ));
    let (bound, [printed, corrected]) =
        theorem_5_4_2(sys, &metric, &potential, &samples, ex.rho, ex.lambda);
    report.push(printed);
    report.push(corrected);
    let mut one = assumption_5_3_2(
        sys,
        &metric,
        &LorenzRegressor::one_parameter(),
        &SVector::from(THETA_TRUE_ONE),
        &psi_sin,
        &samples,
        ex.rho,
        ex.lambda,
    );
    one.name.push_str(", one parameter (ϑ = 1)");
    report.push(one);
    let mut two = assumption_5_3_2(
        sys,
        &metric,
        &LorenzRegressor::two_parameters(),
        &SVector::from(THETA_TRUE_TWO),
        &psi_sin,
        &samples,
        ex.rho,
        ex.lambda,
    );
    two.name.push_str(", two parameters (ϑ = (1, 0.5))");
    report.push(two);
    let required_rho = required_rho(sys, &metric, &psi_sin, &samples, ex.lambda, 1e6)?;
    Ok(Certificate {
        report,
        options,
        per_axis,
        bound,
        required_rho,
        p_bounds,
    })
}

/// `certificate.json`'s content.
pub(crate) fn certificate_json(ex: &LorenzExperiment, c: &Certificate) -> Value {
    let o = &c.options;
    json!({
        "metric": "analytic Lorenz metric P(x) = DΦ(x)ᵀ P̃ DΦ(x), ξ = Φ(x) = (x₁, x₂ − 2x₁ + cos x₁, x₃)",
        "p_tilde_diagonal": [ex.metric.p_tilde()[(0, 0)], ex.metric.p_tilde()[(1, 1)], ex.metric.p_tilde()[(2, 2)]],
        "feedback_potential": "u_f(x) = e₁ᵀ P̃ Φ(x) = x₁ (state), u_f(y) = y with y = h(x) = x₁ (output)",
        "psi": "ψ(t) = sin t",
        "samples": {
            "kind": "tensor grid at t = 0 (the conditions do not depend on t)",
            "box_lo": LorenzExperiment::BOX_LO,
            "box_hi": LorenzExperiment::BOX_HI,
            "per_axis": c.per_axis,
            "count": c.per_axis.pow(3),
        },
        "options": {
            "rho": o.rho,
            "lambda": o.lambda,
            "kappa": ex.kappa,
            "p_lower": o.p_lower,
            "p_upper": o.p_upper,
            "killing_tolerance": o.killing_tolerance,
            "integrability_tolerance": o.integrability_tolerance,
        },
        "metric_bounds_global": {"p_lower": c.p_bounds.0, "p_upper": c.p_bounds.1,
            "overshoot_factor_sqrt_pbar_over_plower": (c.p_bounds.1 / c.p_bounds.0).sqrt()},
        "required_rho_on_grid": c.required_rho,
        "theorem_5_4_2": {
            "delta": c.bound.delta,
            "g_bar": c.bound.g_bar,
            "p_lower": c.bound.p_lower,
            "p_upper": c.bound.p_upper,
            "delta_max_printed": c.bound.delta_max_printed,
            "delta_max_corrected": c.bound.delta_max_corrected,
        },
        "all_hold": c.report.all_hold(),
        "checks": c.report.checks.iter().map(|k| json!({
            "name": k.name,
            "margin": k.margin,
            "location_x1_x2_x3_t": k.at,
            "holds": k.holds,
        })).collect::<Vec<_>>(),
        "note": "A pointwise check on the grid, not a proof between its points (certificate module docs). Margin > 0: the condition holds with that slack.",
    })
}

/// Writes `certificate.csv`: each check's name, margin, location (x₁, x₂, x₃, t) and verdict.
fn write_certificate_csv(
    ctx: &Context<'_>,
    out: &mut Output,
    report: &CertificateReport,
) -> Result<(), FigureError> {
    let rows: Vec<Vec<String>> = report
        .checks
        .iter()
        .map(|k| {
            let mut r = vec![k.name.clone(), fmt_f64(k.margin)];
            r.extend((0..4).map(|i| k.at.get(i).map_or("NaN".into(), |v| fmt_f64(*v))));
            r.push(k.holds.to_string());
            r
        })
        .collect();
    out.csv_cells(
        &ctx.dir,
        "certificate.csv",
        &["check", "margin", "x1", "x2", "x3", "t", "holds"],
        &rows,
    )?;
    Ok(())
}

/// Writes `certificate.json` and `certificate.csv` and records the summary check.
pub(crate) fn write_certificate(
    ctx: &Context<'_>,
    out: &mut Output,
    ex: &LorenzExperiment,
    c: &Certificate,
) -> Result<(), FigureError> {
    out.json(&ctx.dir, "certificate.json", &certificate_json(ex, c))?;
    write_certificate_csv(ctx, out, &c.report)?;
    // Equality conditions (Killing, integrability) are checked as "residual ≤ tolerance":
    // their margin is tolerance − residual. The inequalities carry their own slack.
    let is_equality = |name: &str| name.contains("tolerance");
    let worst = c
        .report
        .checks
        .iter()
        .filter(|k| !is_equality(&k.name))
        .min_by(|a, b| a.margin.total_cmp(&b.margin));
    let tol = c.options.integrability_tolerance;
    let residual = c
        .report
        .checks
        .iter()
        .filter(|k| is_equality(&k.name))
        .map(|k| tol - k.margin)
        .fold(0.0, f64::max);
    out.check(
        format!(
            "analytic metric certificate on a {0}³ grid of the box: every condition holds",
            c.per_axis
        ),
        "assumed (Ass. 5.2.1–5.2.3, 5.3.2, 5.4.1; the thesis shows no certificate)",
        format!(
            "{} of {} hold; smallest inequality margin {} ({}); largest equality residual {} \
             (Killing, integrability; tolerance {tol:e})",
            c.report.checks.iter().filter(|k| k.holds).count(),
            c.report.checks.len(),
            worst.map_or("–".into(), |w| sig3(w.margin)),
            worst.map_or("–", |w| w.name.as_str()),
            sig3(residual),
        ),
        Some(c.report.all_hold()),
    );
    out.check(
        "ρ of (5.14a) above the smallest certifying ρ on the grid",
        "ρ not given (learned by the parameter network)",
        format!("ρ = {}, required {}", ex.rho, sig3(c.required_rho)),
        Some(c.required_rho <= ex.rho),
    );
    Ok(())
}

/// The condition a certificate check is about: its name up to the first ',' or ':' (so the
/// learned and analytic reports, whose names carry their own constants, line up).
fn condition_key(name: &str) -> &str {
    name.split([',', ':']).next().unwrap_or(name).trim()
}

/// Writes the learned networks' certificate (`certificate.json`, `certificate.csv`), the
/// side-by-side `certificate_vs_analytic.csv`, the training history (`training.csv`,
/// `training.svg/png`) and, for the small sizes, the weights (`networks.json`), and records
/// both reports in the manifest facts.
pub(crate) fn write_learned(
    ctx: &Context<'_>,
    out: &mut Output,
    source: &Source,
    analytic: &Certificate,
) -> Result<(), FigureError> {
    let Source::Learned(l) = source else {
        return Ok(());
    };
    let ex = LorenzExperiment::thesis_choice();
    let per_axis = cert_per_axis(ctx.quick);
    let samples = ex.certificate_box(per_axis)?;
    let report = l.net.certificate(&ex, &samples);
    let c = *l.net.metric.constants();
    let checks: Vec<Value> = report
        .checks
        .iter()
        .map(|k| {
            json!({
                "name": k.name,
                "margin": k.margin,
                "location_x1_x2_x3_t": k.at,
                "holds": k.holds,
            })
        })
        .collect();
    let margins = |r: &CertificateReport| -> serde_json::Map<String, Value> {
        r.checks
            .iter()
            .map(|k| (condition_key(&k.name).to_string(), json!(k.margin)))
            .collect()
    };
    out.json(
        &ctx.dir,
        "certificate.json",
        &json!({
            "metric": "learned metric network 𝒫(x) (tiltlab_contraction::learned)",
            "networks": l.size,
            "seed": NN_SEED,
            "constants": {"rho": c.rho(), "lambda": c.lambda(), "epsilon": c.epsilon(),
                "p_lower": c.p_lower(), "kappa": l.net.kappa},
            "metric_bounds_on_grid": {"p_lower": l.p_bounds.0, "p_upper": l.p_bounds.1},
            "training": {
                "seconds": l.seconds,
                "metric": summary_json(&l.net.metric_training),
                "feedback_potential": summary_json(&l.net.feedback_training),
                "output_potential": summary_json(&l.net.output_training),
            },
            "samples": {
                "kind": "tensor grid at t = 0",
                "box_lo": LorenzExperiment::BOX_LO,
                "box_hi": LorenzExperiment::BOX_HI,
                "per_axis": per_axis,
                "count": per_axis.pow(3),
            },
            "all_hold": report.all_hold(),
            "checks": checks,
            "analytic_margins": margins(&analytic.report),
            "note": "Margin > 0: the condition holds with that slack on the grid; negative \
                     margins are failures, reported as they are. Integrability residuals δ \
                     are checked against tolerance 0 (margin −δ).",
        }),
    )?;
    write_certificate_csv(ctx, out, &report)?;
    let analytic_margins = margins(&analytic.report);
    let side: Vec<Vec<String>> = report
        .checks
        .iter()
        .map(|k| {
            let key = condition_key(&k.name);
            vec![
                key.to_string(),
                analytic_margins
                    .get(key)
                    .and_then(Value::as_f64)
                    .map_or("NaN".into(), fmt_f64),
                fmt_f64(k.margin),
            ]
        })
        .collect();
    out.csv_cells(
        &ctx.dir,
        "certificate_vs_analytic.csv",
        &["condition", "analytic_margin", "learned_margin"],
        &side,
    )?;
    out.facts.insert(
        "certificate_learned".into(),
        Value::Object(margins(&report)),
    );
    out.facts.insert(
        "certificate_analytic".into(),
        Value::Object(analytic_margins),
    );
    out.facts.insert(
        "certificate_learned_all_hold".into(),
        json!(report.all_hold()),
    );
    for k in &report.checks {
        out.check(
            format!("learned networks: {} on a {per_axis}³ grid", k.name),
            "learned to zero loss on the training data (§5.4.4; residuals allowed, §5.4.3)",
            format!("margin {}", sig3(k.margin)),
            Some(k.holds),
        );
    }
    // Training history.
    let history_rows: Vec<Vec<String>> = l
        .history
        .iter()
        .map(|(s, e, v)| vec![s.name().to_string(), e.to_string(), fmt_f64(*v)])
        .collect();
    out.csv_cells(
        &ctx.dir,
        "training.csv",
        &["stage", "epoch", "validation_loss"],
        &history_rows,
    )?;
    let stages = [
        (Stage::Metric, "metric loss (5.53)"),
        (Stage::FeedbackPotential, "u_f(x) MSE (5.54)"),
        (Stage::OutputPotential, "u_f(y) MSE (5.54)"),
    ];
    let series: Vec<Series> = stages
        .iter()
        .map(|(stage, label)| {
            Series::line(
                *label,
                l.history
                    .iter()
                    .filter(|(s, _, _)| s == stage)
                    .map(|(_, e, v)| ((*e + 1) as f64, *v))
                    .collect(),
            )
        })
        .collect();
    out.picture(crate::plot::line_plot(
        &ctx.dir.join("training"),
        &LinePlot {
            title: "Learned networks: validation loss per epoch".into(),
            x_label: "epoch".into(),
            y_label: "validation loss [–]".into(),
            series,
            size: (1000, 600),
            legend: LegendPosition::UpperRight,
            ..Default::default()
        },
    ))?;
    if !ctx.thesis_networks {
        out.text(&ctx.dir, "networks.json", &l.net.to_json()?)?;
    }
    out.note(format!(
        "certificate.json / certificate.csv: the learned networks' certificate report on a \
         {per_axis}³ grid of the certificate box, with the learned constants — (5.14b) lower \
         with p̲, (5.14b) upper at 1.01 × the largest λ_max(P) on the grid, (5.14a) with ρ, λ, \
         the closed-loop (5.9)/(5.28d) at κ = ρ/2, Killing (5.15) with ε, the integrability \
         residuals δ of (5.16) (u_f(x)) and (5.38) (u_f(y)) against tolerance 0, and Thm 5.4.2's \
         admissible residual; certificate_vs_analytic.csv puts each margin next to the analytic \
         metric's (fig-5-1/certificate.json). Negative margins are failures, reported as they \
         are: a learned u_f is never exactly integrable (δ > 0), so the closed-loop (5.9) is not \
         certified even where the metric conditions hold; the runs converge nonetheless. \
         training.csv/svg: validation loss per epoch of the three networks; networks.json: the \
         weights (tiltlab_contraction::learned::LearnedLorenz::to_json; not written for the \
         thesis size)."
    ));
    Ok(())
}

/// A training summary as JSON.
fn summary_json(s: &tiltlab_contraction::lorenz::learned::TrainingSummary) -> Value {
    json!({
        "epochs": s.epochs,
        "returned_epoch": s.returned_epoch,
        "training_loss": s.training_loss,
        "validation_loss": s.validation_loss,
        "initial_validation_loss": s.initial_validation_loss,
    })
}
