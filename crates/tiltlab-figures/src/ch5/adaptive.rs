//! Figs 5.1–5.6: the adaptive controller (5.20) on the Lorenz system (5.34) with one and two
//! unknown parameters.

use std::sync::Arc;

use serde_json::{Value, json};
use tiltlab_contraction::ContractionError;
use tiltlab_contraction::controllers::ClosedLoopRun;
use tiltlab_contraction::lorenz::{
    LorenzExperiment, LorenzRegressor, THETA_TRUE_ONE, THETA_TRUE_TWO,
};

use super::certificates::{BOUND_FLOOR, certificate, write_certificate, write_learned};
use super::panels::{StateCurve, at, curve, log10_pos, phase_picture, state_picture};
use super::sources::{Source, experiment, store_key};
use crate::FigureError;
use crate::figure::sig3;
use crate::figure::{Check, Context, Output};
use tiltlab_plot::{LegendPosition, LinePlot, Series};

/// Final-error threshold of the σ = 0 checks (the thesis's Fig 5.8 level is 1e-7–1e-10).
const FINAL_ERROR_MAX: f64 = 1e-7;
/// Tolerance of θ̂(T) = ϑ for σ = 0.
const THETA_TOL: f64 = 1e-6;

/// One variant of the adaptive law.
#[derive(Debug, Clone, Copy)]
struct Variant {
    /// σ of (5.20b).
    sigma: f64,
    /// Legend label.
    label: &'static str,
    /// Column key.
    key: &'static str,
}

/// σ = 0 (main curves), σ = +0.01 (docs/decisions.md), σ = −0.01 (as printed).
const VARIANTS: [Variant; 3] = [
    Variant {
        sigma: 0.0,
        label: "σ = 0",
        key: "sigma0",
    },
    Variant {
        sigma: 0.01,
        label: "σ = +0.01",
        key: "sigma_p0.01",
    },
    Variant {
        sigma: -0.01,
        label: "σ = −0.01 (as printed)",
        key: "sigma_m0.01",
    },
];

/// The runs behind one experiment (one or two parameters).
struct AdaptiveSet<const D: usize> {
    /// The experiment with the source's ρ, λ, κ.
    ex: LorenzExperiment,
    /// Metric and potentials.
    source: Source,
    /// √(p̄/p̲) of the source's metric.
    overshoot: f64,
    /// The [`VARIANTS`] in order.
    runs: Vec<ClosedLoopRun<3, 1, D>>,
    /// Same loop with adaptation off (θ̂ ≡ 0).
    baseline: ClosedLoopRun<3, 1, D>,
    /// "one-parameter" / "two-parameter".
    name: &'static str,
    /// Thesis figure numbers (states, error, parameters).
    figs: [&'static str; 3],
}

/// Mean, min and max of each θ̂ⱼ over the second half of the run.
fn theta_stats<const D: usize>(r: &ClosedLoopRun<3, 1, D>) -> Vec<(f64, f64, f64)> {
    let tail = &r.theta_hat_series[r.theta_hat_series.len() / 2..];
    (0..D)
        .map(|j| {
            let n = tail.len().max(1) as f64;
            let mean = tail.iter().map(|v| v[j]).sum::<f64>() / n;
            let lo = tail.iter().map(|v| v[j]).fold(f64::INFINITY, f64::min);
            let hi = tail.iter().map(|v| v[j]).fold(f64::NEG_INFINITY, f64::max);
            (mean, lo, hi)
        })
        .collect()
}

/// The run index shown (x₀ = z₀ + (2, 2, 2)).
const RUN: usize = 0;

/// The one-parameter set (Figs 5.1–5.3), simulated once per run and source: the three figures
/// share it through the run's store.
fn one_parameter(ctx: &Context<'_>, learned: bool) -> Result<Arc<AdaptiveSet<1>>, FigureError> {
    let key = store_key(ctx, "adaptive runs, one parameter", Some(learned));
    ctx.store.get_or_compute(key, || {
        adaptive_set::<1, 7>(
            ctx,
            Source::new(ctx, learned)?,
            "adaptive runs, one parameter",
            Source::run_adaptive_one,
            LorenzRegressor::one_parameter(),
            THETA_TRUE_ONE,
            "one-parameter",
            ["Fig 5.1", "Fig 5.2", "Fig 5.3"],
        )
    })
}

/// The two-parameter set (Figs 5.4–5.6), simulated once per run and source (shared as
/// [`one_parameter`]).
fn two_parameters(ctx: &Context<'_>, learned: bool) -> Result<Arc<AdaptiveSet<2>>, FigureError> {
    let key = store_key(ctx, "adaptive runs, two parameters", Some(learned));
    ctx.store.get_or_compute(key, || {
        adaptive_set::<2, 8>(
            ctx,
            Source::new(ctx, learned)?,
            "adaptive runs, two parameters",
            Source::run_adaptive_two,
            LorenzRegressor::two_parameters(),
            THETA_TRUE_TWO,
            "two-parameter",
            ["Fig 5.4", "Fig 5.5", "Fig 5.6"],
        )
    })
}

/// The [`VARIANTS`] runs of `run_adaptive` (run [`RUN`]) and the same loop with adaptation off,
/// for D parameters (`S = 6 + D` stacked states).
#[allow(
    clippy::too_many_arguments,
    reason = "one set per (source, parameter count)"
)]
fn adaptive_set<const D: usize, const S: usize>(
    ctx: &Context<'_>,
    source: Source,
    progress: &str,
    run_adaptive: fn(
        &Source,
        &LorenzExperiment,
        usize,
        f64,
    ) -> Result<ClosedLoopRun<3, 1, D>, ContractionError>,
    regressor: LorenzRegressor<D>,
    theta_true: [f64; D],
    name: &'static str,
    figs: [&'static str; 3],
) -> Result<AdaptiveSet<D>, FigureError> {
    let ex = source.experiment(ctx);
    (ctx.progress)(progress);
    let runs = VARIANTS
        .iter()
        .map(|v| run_adaptive(&source, &ex, RUN, v.sigma))
        .collect::<Result<Vec<_>, _>>()?;
    let baseline = source.run_baseline::<D, S>(&ex, regressor, theta_true, RUN)?;
    Ok(AdaptiveSet {
        overshoot: source.overshoot(&ex),
        ex,
        source,
        runs,
        baseline,
        name,
        figs,
    })
}

impl<const D: usize> AdaptiveSet<D> {
    fn main(&self) -> &ClosedLoopRun<3, 1, D> {
        &self.runs[0]
    }

    fn t(&self) -> &[f64] {
        &self.main().t
    }

    /// ϑ as a list.
    fn theta_true(&self) -> Vec<f64> {
        self.main().theta_true.iter().copied().collect()
    }

    /// Common notes of every figure of the set.
    fn notes(&self, out: &mut Output) {
        let ex = &self.ex;
        let x0 = ex.x0[RUN];
        out.note(format!(
            "{} adaptive control (5.20) of the Lorenz system (5.34) (σ = 10, ρ = 28, β = 8/3, \
             g = (1, 2 + sin x₁, 0)ᵀ) with {}; λ = {}, ρ = {}, κ = {}, Γ = {} I; ψ(t) = sin t; \
             z₀ = ({}, {}, {}), \
             x₀ = ({}, {}, {}), θ̂(0) = 0, true ϑ = {:?}; DOPRI5 (rtol 1e-10, atol 1e-14) on \
             (z, e = x − z, θ̂), sampled every 0.01 s up to {} s. All of these are our choices \
             (LorenzExperiment::thesis_choice); the thesis gives only the model, the regressor, \
             Γ = I and σ = −0.01.",
            self.name,
            self.source.describe(),
            sig3(ex.lambda),
            sig3(ex.rho),
            sig3(ex.kappa),
            ex.gamma,
            ex.z0[0],
            ex.z0[1],
            ex.z0[2],
            x0[0],
            x0[1],
            x0[2],
            self.theta_true(),
            ex.t_end
        ));
        out.note(
            "Adaptive law θ̂̇ = −Γ[φ(x) gᵀP(x)(x − z) + σθ̂] (reading of docs/decisions.md of (5.20b)). \
             Three σ are run: σ = 0 (main curves: exact convergence and identification), \
             σ = +0.01 (docs/decisions.md: the σ-modification sign) and σ = −0.01 (the thesis's printed \
             value). With σ ≠ 0 the leakage σθ̂ balances the gradient term at a nonzero tracking \
             error, so the error stalls at 1e-4–1e-3 and θ̂ never settles: it oscillates with \
             the chaotic excitation φ(x), below ϑ for σ > 0 and above it for σ < 0 (second-half \
             means and ranges in data.json); only σ = 0 reproduces the thesis's \"estimated \
             parameter converges to its true value\".",
        );
        if !self.source.is_learned() {
            out.note(format!(
                "Γ = {} I instead of the printed Γ = I: with κ = {} the estimate's time scale \
                 is ≈ κ/(γ⟨φ²⟩), ≈ 7 s at γ = 1 (too slow for the horizon), ≈ 0.07 s at \
                 γ = 100.",
                ex.gamma, ex.kappa
            ));
        }
        out.note(
            "\"no adaptation\" is the same loop with θ̂ held at 0 (Γ = 1e-300 I): the baseline \
             that §5.3.2 compares against (\"orders of magnitude smaller than the non-adaptive \
             baseline\").",
        );
    }

    /// Per-variant summary.
    fn summary(&self) -> Value {
        let c = self.overshoot;
        let mut m = serde_json::Map::new();
        for (v, r) in VARIANTS.iter().zip(&self.runs) {
            m.insert(
                v.key.into(),
                json!({
                    "sigma": v.sigma,
                    "final_error": r.final_error,
                    "decay_rate_fit": r.error_decay_rate,
                    "decay_fit_window_s": r.decay_fit.map(|f| [f.t_start, f.t_end]),
                    "theta_hat_final": r.theta_hat.iter().copied().collect::<Vec<_>>(),
                    "theta_error_max": r.theta_error(),
                    "theta_hat_second_half_mean_min_max": theta_stats(r),
                    "bound_ratio_certified": r.exponential_bound_ratio(self.ex.lambda, c, BOUND_FLOOR),
                }),
            );
        }
        m.insert(
            "no_adaptation".into(),
            json!({
                "final_error": self.baseline.final_error,
                "theta_hat_final": self.baseline.theta_hat.iter().copied().collect::<Vec<_>>(),
            }),
        );
        json!({
            "experiment": self.name,
            "run": RUN,
            "x0": self.ex.x0[RUN].as_slice(),
            "z0": self.ex.z0.as_slice(),
            "theta_true": self.theta_true(),
            "lambda_certified": self.ex.lambda,
            "rho": self.ex.rho,
            "kappa": self.ex.kappa,
            "gamma": self.ex.gamma,
            "overshoot_factor": c,
            "t_end": self.ex.t_end,
            "dt_out": 0.01,
            "variants": Value::Object(m),
        })
    }

    fn states(&self, ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
        let t = self.t();
        let mut header: Vec<String> = vec!["t".into(), "z1".into(), "z2".into(), "z3".into()];
        let mut keys: Vec<&str> = VARIANTS.iter().map(|v| v.key).collect();
        keys.push("no_adaptation");
        for key in &keys {
            for k in 1..=3 {
                header.push(format!("x{k}_{key}"));
            }
        }
        let all: Vec<&ClosedLoopRun<3, 1, D>> = self.runs.iter().chain([&self.baseline]).collect();
        let rows: Vec<Vec<f64>> = (0..t.len())
            .map(|i| {
                let mut r = vec![t[i]];
                r.extend(self.main().z[i].iter());
                for run in &all {
                    match run.x.get(i) {
                        Some(x) => r.extend(x.iter()),
                        None => r.extend([f64::NAN; 3]),
                    }
                }
                r
            })
            .collect();
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        out.csv(&ctx.dir, "data.csv", &h, &rows)?;
        out.json(&ctx.dir, "data.json", &self.summary())?;
        let main = self.main();
        let curves = [StateCurve {
            label: "plant x (σ = 0)".into(),
            color: 0,
            t,
            x: &main.x,
        }];
        let fig = self.source.figure(self.figs[0]);
        state_picture(
            ctx,
            out,
            &format!(
                "{fig} – {} adaptive control: plant x vs reference z (σ = 0)",
                self.name
            ),
            &curves,
            t,
            &main.z,
            1.0,
        )?;
        phase_picture(
            ctx,
            out,
            &format!("{fig} – x₁–x₃ projection ({} adaptive, σ = 0)", self.name),
            &curves,
            &main.z,
            f64::INFINITY,
        )?;
        // Tracking over the second half of the run.
        let half = t.len() / 2;
        let late = main.error_norm[half..].iter().copied().fold(0.0, f64::max);
        out.check(Check::rule("the controlled trajectory tracks the reference (σ = 0): max ‖x − z‖ over the second half", "\"successful tracking of the reference trajectory\"", sig3(late), late <= FINAL_ERROR_MAX));
        let late_p = self.runs[1].error_norm[half..]
            .iter()
            .copied()
            .fold(0.0, f64::max);
        out.check(Check::rule(
            "tracking with σ = +0.01: max ‖x − z‖ over the second half ≤ 1e-7",
            "\"successful tracking\" (σ = −0.01 printed)",
            format!(
                "{} (σ = +0.01), {} (σ = −0.01): tracks to the eye, residual error remains",
                sig3(late_p),
                sig3(
                    self.runs[2].error_norm[half..]
                        .iter()
                        .copied()
                        .fold(0.0, f64::max)
                )
            ),
            late_p <= FINAL_ERROR_MAX,
        ));
        self.notes(out);
        out.note(
            "plot.svg: x₁, x₂, x₃ of the plant (σ = 0) against the reference, whole run (top) and \
             first 1 s (bottom); phase.svg: the x₁–x₃ projection. The σ = ±0.01 and \
             no-adaptation states are in data.csv only (indistinguishable from σ = 0 at this \
             scale).",
        );
        Ok(())
    }

    fn error(&self, ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
        let ex = &self.ex;
        let t = self.t();
        let main = self.main();
        let c = self.overshoot;
        let e0 = main.error_norm.first().copied().unwrap_or(f64::NAN);
        let bound = |ti: f64| c * (-ex.lambda * ti).exp() * e0;
        let mut header: Vec<String> = vec!["t".into()];
        header.extend(VARIANTS.iter().map(|v| format!("e_{}", v.key)));
        header.push("e_no_adaptation".into());
        header.push("bound_certified".into());
        let rows: Vec<Vec<f64>> = (0..t.len())
            .map(|i| {
                let mut r = vec![t[i]];
                r.extend(self.runs.iter().map(|run| at(&run.error_norm, i)));
                r.push(at(&self.baseline.error_norm, i));
                r.push(bound(t[i]));
                r
            })
            .collect();
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        out.csv(&ctx.dir, "data.csv", &h, &rows)?;
        out.json(&ctx.dir, "data.json", &self.summary())?;

        let mut series: Vec<Series> = VARIANTS
            .iter()
            .zip(&self.runs)
            .enumerate()
            .map(|(k, (v, run))| {
                Series::line(
                    v.label,
                    curve(&run.t, |i| log10_pos(run.error_norm[i]), f64::INFINITY),
                )
                .with_color(k)
            })
            .collect();
        series.push(
            Series::line(
                "no adaptation (estimate held at 0)",
                curve(
                    &self.baseline.t,
                    |i| log10_pos(self.baseline.error_norm[i]),
                    f64::INFINITY,
                ),
            )
            .with_color(7),
        );
        if let Some(fit) = main.decay_fit {
            // The fitted line through the window's samples: ln e = a − rate·t.
            let idx: Vec<usize> = (0..t.len())
                .filter(|&i| t[i] >= fit.t_start && t[i] <= fit.t_end)
                .collect();
            let n = idx.len() as f64;
            let a = idx
                .iter()
                .map(|&i| main.error_norm[i].ln() + fit.rate * t[i])
                .sum::<f64>()
                / n.max(1.0);
            let pts = [fit.t_start, fit.t_end]
                .iter()
                .map(|&ti| (ti, (a - fit.rate * ti) / std::f64::consts::LN_10))
                .collect();
            series.push(
                Series::line(format!("fit σ = 0: rate {} /s", sig3(fit.rate)), pts).with_color(4),
            );
        }
        let bound_pts: Vec<(f64, f64)> = t
            .iter()
            .map(|&ti| (ti, log10_pos(bound(ti))))
            .filter(|p| p.1 >= -17.0)
            .collect();
        series.push(Series::reference(
            format!(
                "certified bound c·e^(−λt)·‖e(0)‖ (λ = {}, c = {})",
                ex.lambda,
                sig3(c)
            ),
            bound_pts,
        ));
        let fig = self.source.figure(self.figs[1]);
        out.picture(tiltlab_plot::line_plot(
            &ctx.dir.join("plot"),
            &LinePlot {
                title: format!("{fig} – {} adaptive control: tracking error", self.name),
                x_label: "t [s]".into(),
                y_label: "log₁₀ ‖x − z‖ [–]".into(),
                series,
                x_range: Some((0.0, ex.t_end)),
                y_range: Some((-17.0, 5.5)),
                size: (1200, 750),
                legend: LegendPosition::UpperRight,
                ..Default::default()
            },
        ))?;

        // Checks.
        out.check(Check::rule(
            "final ‖x − z‖ with σ = 0 ≤ 1e-7",
            "exponential convergence down to a minimum residual error (1e-7–1e-10 in §5.4.5)",
            sig3(main.final_error),
            main.final_error <= FINAL_ERROR_MAX,
        ));
        out.check(Check::rule(
            "final ‖x − z‖ with σ = +0.01 (sign of docs/decisions.md) ≤ 1e-7",
            "exponential convergence (σ = −0.01 printed)",
            format!(
                "{} (σ = +0.01), {} (σ = −0.01): stalls, σ-modification leaks",
                sig3(self.runs[1].final_error),
                sig3(self.runs[2].final_error)
            ),
            self.runs[1].final_error <= FINAL_ERROR_MAX,
        ));
        let rate = main.error_decay_rate;
        out.check(Check::rule(
            "fitted decay rate of ‖x − z‖ (σ = 0) ≥ the certified λ",
            "exponential convergence (no rate printed)",
            format!(
                "{} /s over t ∈ [{}, {}] s vs λ = {}",
                rate.map_or("–".into(), sig3),
                main.decay_fit.map_or("–".into(), |f| sig3(f.t_start)),
                main.decay_fit.map_or("–".into(), |f| sig3(f.t_end)),
                ex.lambda
            ),
            rate.is_some_and(|r| r >= ex.lambda),
        ));
        let ratio = main.exponential_bound_ratio(ex.lambda, c, BOUND_FLOOR);
        out.check(Check::rule(
            "‖e(t)‖ ≤ √(p̄/p̲) e^(−λt) ‖e(0)‖ (σ = 0; max ratio, where the bound ≥ 1e-13)",
            "(5.33): ‖x̃‖² ≤ e^(−λt) (p̄/p̲) ‖x̃(0)‖²",
            format!("max ratio {}", sig3(ratio)),
            ratio <= 1.0,
        ));
        let improvement = self.baseline.final_error / main.final_error.max(f64::MIN_POSITIVE);
        out.check(Check::rule(
            "adaptive (σ = 0) vs no adaptation: final-error ratio ≥ 100",
            "orders of magnitude smaller than the non-adaptive baseline",
            format!(
                "no adaptation {}, σ = 0 {}, σ = +0.01 {} (ratio {} and {})",
                sig3(self.baseline.final_error),
                sig3(main.final_error),
                sig3(self.runs[1].final_error),
                sig3(improvement),
                sig3(self.baseline.final_error / self.runs[1].final_error)
            ),
            improvement >= 100.0,
        ));
        self.notes(out);
        out.note(format!(
            "The certified bound uses λ = {} and √(p̄/p̲) = {} of the {} (certificate \
             module docs: (5.14a) with κ ≥ ρ/2 gives V̇ ≤ −2λV, so ‖e‖ decays at λ; the thesis's \
             (5.33)/(5.40) state the weaker e^(−λt/2)). The decay-rate fit is the least-squares \
             slope of ln‖e‖ from 1 to 7 decades below the peak (floor 1e-11). Errors at 0 are \
             left out of the log plot; σ = 0 reaches the integrator's round-off floor ≈ 1e-15.",
            sig3(ex.lambda),
            sig3(c),
            if self.source.is_learned() {
                "learned metric (its learned λ; p̄, p̲ on the certificate grid — a bound only \
                 where the learned certificate holds, see fig-5-1-nn/certificate.json)"
            } else {
                "analytic metric"
            }
        ));
        Ok(())
    }

    fn parameters(&self, ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
        let t = self.t();
        let theta = self.theta_true();
        let mut header: Vec<String> = vec!["t".into()];
        for j in 1..=D {
            for v in &VARIANTS {
                header.push(format!("theta{j}_{}", v.key));
            }
            header.push(format!("theta{j}_true"));
        }
        let rows: Vec<Vec<f64>> = (0..t.len())
            .map(|i| {
                let mut r = vec![t[i]];
                for (j, th) in theta.iter().enumerate() {
                    for run in &self.runs {
                        r.push(run.theta_hat_series.get(i).map_or(f64::NAN, |s| s[j]));
                    }
                    r.push(*th);
                }
                r
            })
            .collect();
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        out.csv(&ctx.dir, "data.csv", &h, &rows)?;
        out.json(&ctx.dir, "data.json", &self.summary())?;
        let sub = ["₁", "₂"];
        let mut panels = Vec::new();
        for (j, th) in theta.iter().enumerate() {
            for (col, t_max) in [f64::INFINITY, 1.0].into_iter().enumerate() {
                let mut series: Vec<Series> = VARIANTS
                    .iter()
                    .zip(&self.runs)
                    .enumerate()
                    .map(|(k, (v, run))| {
                        Series::line(
                            v.label,
                            curve(&run.t, |i| run.theta_hat_series[i][j], t_max),
                        )
                        .with_color(k)
                    })
                    .collect();
                let end = if t_max.is_finite() {
                    t_max
                } else {
                    self.ex.t_end
                };
                let idx = if D == 1 { "" } else { sub[j] };
                series.push(Series::reference(
                    format!("true ϑ{idx} = {th}"),
                    vec![(0.0, *th), (end, *th)],
                ));
                let name = format!("estimate of ϑ{idx}");
                panels.push(LinePlot {
                    title: if col == 0 {
                        format!("{name} (whole run)")
                    } else {
                        format!("{name} (first 1 s)")
                    },
                    x_label: "t [s]".into(),
                    y_label: format!("{name} [–]"),
                    series,
                    legend: if j == 0 && col == 1 {
                        LegendPosition::LowerRight
                    } else {
                        LegendPosition::Hidden
                    },
                    ..Default::default()
                });
            }
        }
        let fig = self.source.figure(self.figs[2]);
        out.picture(LinePlot::draw_panels(
            &ctx.dir.join("plot"),
            &format!(
                "{fig} – {} adaptive control: parameter estimates",
                self.name
            ),
            &panels,
            2,
            (1600, if D == 1 { 650 } else { 1100 }),
        ))?;
        let main = self.main();
        let fmt = |r: &ClosedLoopRun<3, 1, D>| {
            let v: Vec<String> = r.theta_hat.iter().map(|x| sig3(*x)).collect();
            format!("({})", v.join(", "))
        };
        out.check(Check::rule(
            "θ̂(T) = ϑ with σ = 0 (max |θ̂ − ϑ| ≤ 1e-6)",
            "the estimate converges to its true value",
            format!(
                "θ̂ = {}, ϑ = {:?}, max error {}",
                fmt(main),
                theta,
                sig3(main.theta_error())
            ),
            main.theta_error() <= THETA_TOL,
        ));
        for (k, what, sign, thesis) in [
            (
                1,
                "σ = +0.01 (sign of docs/decisions.md)",
                "below",
                "the estimate converges to its true value (with σ = −0.01 printed)",
            ),
            (
                2,
                "σ = −0.01 as printed",
                "above",
                "the estimate converges to its true value",
            ),
        ] {
            let st = theta_stats(&self.runs[k]);
            let bias = st
                .iter()
                .zip(&theta)
                .map(|(s, th)| (s.0 - th).abs())
                .fold(0.0, f64::max);
            let desc: Vec<String> = st
                .iter()
                .map(|(mean, lo, hi)| format!("{} in [{}, {}]", sig3(*mean), sig3(*lo), sig3(*hi)))
                .collect();
            out.check(Check::rule(format!(
                    "θ̂ → ϑ with {what}: second-half mean of θ̂ within 1e-2 of ϑ"
                ), thesis, format!(
                    "second-half mean (range) {}; θ̂(T) = {}: does not converge, oscillates {sign} ϑ",
                    desc.join("; "),
                    fmt(&self.runs[k])
                ), bias <= 1e-2));
        }
        self.notes(out);
        Ok(())
    }
}

/// Fig 5.1: states of the one-parameter run, and the analytic metric's certificate.
pub(crate) fn fig_5_1(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let set = one_parameter(ctx, false)?;
    set.states(ctx, out)?;
    (ctx.progress)("certificate of the analytic metric");
    let cert = certificate(&set.ex, ctx.quick)?;
    write_certificate(ctx, out, &set.ex, &cert)?;
    out.note(format!(
        "certificate.json / certificate.csv: the analytic metric's certificate report behind \
         every Chapter 5 figure (Figs 5.1–5.10) — each condition with its worst margin, where it \
         occurs (x₁, x₂, x₃, t) and whether it holds — on a {0}³ grid of the box \
         x₁ ∈ [−25, 25], x₂ ∈ [−35, 35], x₃ ∈ [−5, 55]: (5.14b) lower/upper, (5.14a), the \
         closed-loop (5.9), Killing (5.15), integrability (5.16), output integrability (5.38), \
         Thm 5.4.2 as printed and corrected, (5.19a) for one and two parameters. The learned \
         networks' report is fig-5-1-nn/certificate.json.",
        cert.per_axis
    ));
    out.facts
        .insert("certificate_all_hold".into(), json!(cert.report.all_hold()));
    Ok(())
}

/// Fig 5.1 with the learned networks: states, the learned certificate next to the analytic
/// one, the training history and the weights.
pub(crate) fn fig_5_1_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let set = one_parameter(ctx, true)?;
    set.states(ctx, out)?;
    (ctx.progress)("certificates of the learned and the analytic metric");
    // The analytic metric's report with its own ρ, λ (set.ex carries the learned ones).
    let analytic = certificate(&experiment(ctx), ctx.quick)?;
    write_learned(ctx, out, &set.source, &analytic)
}

/// Fig 5.2: error of the one-parameter run.
pub(crate) fn fig_5_2(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    one_parameter(ctx, false)?.error(ctx, out)
}

/// Fig 5.2 with the learned networks.
pub(crate) fn fig_5_2_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    one_parameter(ctx, true)?.error(ctx, out)
}

/// Fig 5.3: parameter estimate of the one-parameter run.
pub(crate) fn fig_5_3(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    fig_5_3_with(ctx, out, false)
}

/// Fig 5.3 with the learned networks.
pub(crate) fn fig_5_3_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    fig_5_3_with(ctx, out, true)
}

fn fig_5_3_with(ctx: &Context<'_>, out: &mut Output, learned: bool) -> Result<(), FigureError> {
    one_parameter(ctx, learned)?.parameters(ctx, out)?;
    out.note(
        "Caption discrepancy: the thesis captions Fig 5.3 \"Parameters evolution for two \
         parameter\", but the figure sits in the one-parameter subsection (φᵀ = [−x₂]) and the \
         text calls it \"the estimated parameter\"; it is reproduced as the one-parameter \
         estimate (the two-parameter one is Fig 5.6).",
    );
    out.note(
        "Regressor φᵀ = [−x₂]; Δᵀ = gφᵀ is computed from its definition. Printed discrepancy: \
         (5.35)'s second row reads −2x₂ + x₂ sin x₁, where g₂φ = (2 + sin x₁)(−x₂) = \
         −2x₂ − x₂ sin x₁.",
    );
    Ok(())
}

/// Fig 5.4: states of the two-parameter run.
pub(crate) fn fig_5_4(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    two_parameters(ctx, false)?.states(ctx, out)?;
    out.note("The analytic metric's certificate (including (5.19a) for ϑ = (1, 0.5)) is fig-5-1/certificate.json.");
    Ok(())
}

/// Fig 5.4 with the learned networks.
pub(crate) fn fig_5_4_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    two_parameters(ctx, true)?.states(ctx, out)?;
    out.note("The learned networks' certificate is fig-5-1-nn/certificate.json.");
    Ok(())
}

/// Fig 5.5: error of the two-parameter run.
pub(crate) fn fig_5_5(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    two_parameters(ctx, false)?.error(ctx, out)
}

/// Fig 5.5 with the learned networks.
pub(crate) fn fig_5_5_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    two_parameters(ctx, true)?.error(ctx, out)
}

/// Fig 5.6: parameter estimates of the two-parameter run.
pub(crate) fn fig_5_6(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    fig_5_6_with(ctx, out, false)
}

/// Fig 5.6 with the learned networks.
pub(crate) fn fig_5_6_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    fig_5_6_with(ctx, out, true)
}

fn fig_5_6_with(ctx: &Context<'_>, out: &mut Output, learned: bool) -> Result<(), FigureError> {
    two_parameters(ctx, learned)?.parameters(ctx, out)?;
    out.note(
        "Regressor φᵀ = [−x₂, x₂ − x₁]; Δᵀ = gφᵀ is computed from its definition. Printed \
         discrepancy: (5.36)'s second row, second column reads (x₂ − 2x₁)(2 − sin x₁), where \
         g₂φ₂ = (2 + sin x₁)(x₂ − x₁).",
    );
    Ok(())
}
