//! Certificates of the Chapter 5 metrics: the analytic metric's report on the certificate grid,
//! the learned networks' report next to it, and the files and checks written from them.

use super::sources::{NN_SEED, Source, cert_per_axis};
use crate::FigureError;
use crate::figure::sig3;
use crate::figure::{Check, Context, Output, fmt_f64};
use nalgebra::SVector;
use serde_json::{Value, json};
use tiltlab_contraction::certificate::{
    CertificateOptions, Samples, Theorem542Bound, assumption_5_3_2, certify, output_integrability,
    required_rho, theorem_5_4_2,
};
use tiltlab_contraction::lorenz::LorenzExperiment;
use tiltlab_contraction::lorenz::learned::Stage;
use tiltlab_contraction::lorenz::{LorenzRegressor, THETA_TRUE_ONE, THETA_TRUE_TWO, psi_sin};
use tiltlab_contraction::{CertificateReport, ContractionError};
use tiltlab_plot::{LegendPosition, LinePlot, Series};

/// Floor of the exponential-bound check: below it the error sits at round-off.
pub(crate) const BOUND_FLOOR: f64 = 1e-13;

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
    out.check(Check::rule(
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
        c.report.all_hold(),
    ));
    out.check(Check::rule(
        "ρ of (5.14a) above the smallest certifying ρ on the grid",
        "ρ not given (learned by the parameter network)",
        format!("ρ = {}, required {}", ex.rho, sig3(c.required_rho)),
        c.required_rho <= ex.rho,
    ));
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
            "metric": "learned metric network 𝒫(x) (tiltlab_contraction::lorenz::learned)",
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
        out.check(Check::rule(
            format!("learned networks: {} on a {per_axis}³ grid", k.name),
            "learned to zero loss on the training data (§5.4.4; residuals allowed, §5.4.3)",
            format!("margin {}", sig3(k.margin)),
            k.holds,
        ));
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
    out.picture(tiltlab_plot::line_plot(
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
         weights (tiltlab_contraction::lorenz::learned::LearnedLorenz::to_json; not written for the \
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
