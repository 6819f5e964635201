//! Figs 5.7–5.10: the output-feedback controller (5.37) on the Lorenz system from ten initial
//! conditions, noise-free and with measurement and input noise.

use std::sync::Arc;

use serde_json::{Value, json};
use tiltlab_contraction::controllers::ClosedLoopRun;
use tiltlab_contraction::lorenz::LorenzExperiment;

use super::certificates::{BOUND_FLOOR, certificate};
use super::panels::{
    StateCurve, at, curve, log10_pos, phase_picture, segments, state_picture, y_range_from,
};
use super::sources::{Source, store_key};
use crate::FigureError;
use crate::figure::sig3;
use crate::figure::{Check, Context, Output};
use tiltlab_plot::{LegendPosition, LinePlot, Series};

/// Final-error threshold of the noise-free checks (the thesis's level is 1e-7–1e-10).
const FINAL_ERROR_MAX: f64 = 1e-7;
/// Zoom window of the pictures.
const T_ZOOM: f64 = 1.0;
/// Window of the plant curves in the phase picture.
const T_PHASE: f64 = 2.0;
/// The input kick at t = 0 is left out of the linear input panels' y range before this time.
const T_KICK: f64 = 0.05;

/// The runs of one scenario.
struct OutputSet {
    /// The experiment with the source's ρ, λ, κ.
    ex: LorenzExperiment,
    /// Metric and potentials.
    source: Source,
    /// √(p̄/p̲) of the source's metric.
    overshoot: f64,
    runs: Vec<ClosedLoopRun<3, 1, 0>>,
    noisy: bool,
}

/// The ten output-feedback runs (noise-free: Figs 5.7–5.8; noisy: Figs 5.9–5.10), simulated
/// once per run, scenario and source: the figures of a scenario share them through the store.
fn runs(ctx: &Context<'_>, noisy: bool, learned: bool) -> Result<Arc<OutputSet>, FigureError> {
    let what = if noisy {
        "output-feedback runs, noisy"
    } else {
        "output-feedback runs, noise-free"
    };
    ctx.store
        .get_or_compute(store_key(ctx, what, Some(learned)), || {
            simulate(ctx, noisy, learned)
        })
}

fn simulate(ctx: &Context<'_>, noisy: bool, learned: bool) -> Result<OutputSet, FigureError> {
    let source = Source::new(ctx, learned)?;
    let ex = source.experiment(ctx);
    (ctx.progress)(if noisy {
        "output-feedback runs with noise"
    } else {
        "output-feedback runs"
    });
    let runs = (0..ex.x0.len())
        .map(|i| source.run_output_feedback(&ex, i, noisy))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(OutputSet {
        overshoot: source.overshoot(&ex),
        ex,
        source,
        runs,
        noisy,
    })
}

/// Mean, RMS and max of `v[from..]`.
fn stats(v: &[f64], from: usize) -> (f64, f64, f64) {
    let tail = &v[from.min(v.len())..];
    let n = tail.len().max(1) as f64;
    let mean = tail.iter().sum::<f64>() / n;
    let rms = (tail.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    let max = tail.iter().copied().fold(0.0, f64::max);
    (mean, rms, max)
}

impl OutputSet {
    fn t(&self) -> &[f64] {
        self.runs.first().map_or(&[], |r| r.t.as_slice())
    }

    fn horizon(&self) -> f64 {
        if self.noisy {
            self.ex.t_end_noisy
        } else {
            self.ex.t_end
        }
    }

    fn figs(&self) -> [&'static str; 2] {
        if self.noisy {
            ["Fig 5.9", "Fig 5.10"]
        } else {
            ["Fig 5.7", "Fig 5.8"]
        }
    }

    fn scenario(&self) -> &'static str {
        if self.noisy { "noisy" } else { "noise-free" }
    }

    fn notes(&self, out: &mut Output) {
        let ex = &self.ex;
        let potential = if self.source.is_learned() {
            format!(
                "{}; its integrability residual δ of (5.38) is in fig-5-1-nn/certificate.json",
                self.source.describe()
            )
        } else {
            "the analytic metric's exact output potential u_f(y) = y (it satisfies the \
             integrability condition (5.38) to round-off, δ ≈ 1e-16 in \
             fig-5-1/certificate.json) instead of the thesis's two 4 × 1024 MLPs (the learned \
             variant is fig-5-7-nn … fig-5-10-nn)"
                .to_string()
        };
        out.note(format!(
            "Output feedback (5.37) u = −κ[u_f(y_x) − u_f(y_z)] on the Lorenz system (5.34) with \
             y = h(x) = x₁ and {potential}; κ = {}, ψ(t) = sin t, z₀ = ({}, {}, {}), {} plant \
             starts x₀ = z₀ + d with d the eight corners (±2, ±2, ±2), (1, −3, 1) and \
             (−3, 1, 3) (each run's x₀ in data.json); our choices \
             (LorenzExperiment::thesis_choice).",
            sig3(ex.kappa),
            ex.z0[0],
            ex.z0[1],
            ex.z0[2],
            ex.x0.len()
        ));
        if self.noisy {
            out.note(format!(
                "Noise (§5.4.5.2, levels ours): y fed back = x₁ + σ_y n_y, applied input = u + \
                 σ_u n_u, σ_y = {}, σ_u = {}, standard normal draws held over each RK4 step \
                 (h = {} s), seed {} with run k's own streams; horizon {} s, recorded every \
                 0.01 s. Deterministic (seeded).",
                ex.sigma_y, ex.sigma_u, ex.h_noisy, ex.seed, ex.t_end_noisy
            ));
        } else {
            out.note(format!(
                "Noise-free: DOPRI5 (rtol 1e-10, atol 1e-14) on (z, e = x − z), sampled every \
                 0.01 s up to {} s.",
                ex.t_end
            ));
        }
    }

    fn summary(&self) -> Value {
        let ex = &self.ex;
        let c = self.overshoot;
        let half = self.t().len() / 2;
        let runs: Vec<Value> = self
            .runs
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let e0 = r.error_norm.first().copied().unwrap_or(f64::NAN);
                let peak = r.error_norm.iter().copied().fold(0.0, f64::max);
                let u: Vec<f64> = r.u.iter().map(|v| v[0]).collect();
                let (e_mean, e_rms, e_max) = stats(&r.error_norm, half);
                let (_, u_rms, _) = stats(&u, half);
                json!({
                    "run": k,
                    "x0": ex.x0[k].as_slice(),
                    "e0": e0,
                    "final_error": r.final_error,
                    "peak_over_e0": peak / e0,
                    "decay_rate_fit": r.error_decay_rate,
                    "bound_ratio_certified": r.exponential_bound_ratio(ex.lambda, c, BOUND_FLOOR),
                    "u_final": u.last().copied(),
                    "u_max_abs": u.iter().map(|v| v.abs()).fold(0.0, f64::max),
                    "second_half": {"e_mean": e_mean, "e_rms": e_rms, "e_max": e_max, "u_rms": u_rms},
                })
            })
            .collect();
        json!({
            "scenario": self.scenario(),
            "z0": ex.z0.as_slice(),
            "kappa": ex.kappa,
            "lambda_certified": ex.lambda,
            "overshoot_factor": c,
            "t_end": self.horizon(),
            "sigma_y": if self.noisy { ex.sigma_y } else { 0.0 },
            "sigma_u": if self.noisy { ex.sigma_u } else { 0.0 },
            "seed": if self.noisy { Some(ex.seed) } else { None },
            "runs": runs,
        })
    }

    fn states(&self, ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
        let t = self.t();
        let z = &self.runs[0].z;
        let mut header: Vec<String> = vec!["t".into(), "z1".into(), "z2".into(), "z3".into()];
        for k in 0..self.runs.len() {
            for j in 1..=3 {
                header.push(format!("x{j}_run{k}"));
            }
        }
        let rows: Vec<Vec<f64>> = (0..t.len())
            .map(|i| {
                let mut r = vec![t[i]];
                r.extend(z[i].iter());
                for run in &self.runs {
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
        let curves: Vec<StateCurve<'_>> = self
            .runs
            .iter()
            .enumerate()
            .map(|(k, r)| StateCurve {
                label: format!("run {k}"),
                color: k,
                t: &r.t,
                x: &r.x,
            })
            .collect();
        let fig = self.source.figure(self.figs()[0]);
        state_picture(
            ctx,
            out,
            &format!(
                "{fig} – output feedback ({}): {} plant runs vs reference z",
                self.scenario(),
                self.runs.len()
            ),
            &curves,
            t,
            z,
            T_ZOOM,
        )?;
        phase_picture(
            ctx,
            out,
            &format!(
                "{fig} – x₁–x₃ projection: plants over the first {T_PHASE} s, reference over the whole run"
            ),
            &curves,
            z,
            T_PHASE,
        )?;
        let half = t.len() / 2;
        if self.noisy {
            let worst = self
                .runs
                .iter()
                .map(|r| stats(&r.error_norm, half).2)
                .fold(0.0, f64::max);
            let e0_min = self
                .runs
                .iter()
                .filter_map(|r| r.error_norm.first().copied())
                .fold(f64::INFINITY, f64::min);
            out.check(Check::rule("synchronisation with noise: max ‖x − z‖ over the second half (all runs) below the smallest ‖e(0)‖", "trajectories stay in a neighbourhood of the reference", format!("{} vs ‖e(0)‖ ≥ {}", sig3(worst), sig3(e0_min)), worst < e0_min));
        } else {
            let worst = self.runs.iter().map(|r| r.final_error).fold(0.0, f64::max);
            out.check(Check::rule(
                "every run converges to the reference: max final ‖x − z‖ ≤ 1e-7",
                "convergence of multiple trajectories to the reference",
                sig3(worst),
                worst <= FINAL_ERROR_MAX,
            ));
        }
        self.notes(out);
        out.note(format!(
            "plot.svg: x₁, x₂, x₃ of every run against the reference, whole run (top) and first \
             {T_ZOOM} s (bottom); phase.svg: x₁–x₃ projection (plants over the first {T_PHASE} s)."
        ));
        Ok(())
    }

    fn errors_inputs(&self, ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
        let ex = &self.ex;
        let t = self.t();
        let c = self.overshoot;
        let e0_max = self
            .runs
            .iter()
            .filter_map(|r| r.error_norm.first().copied())
            .fold(0.0, f64::max);
        let bound = |ti: f64| c * (-ex.lambda * ti).exp() * e0_max;
        let mut header: Vec<String> = vec!["t".into()];
        header.extend((0..self.runs.len()).map(|k| format!("e_run{k}")));
        header.extend((0..self.runs.len()).map(|k| format!("u_run{k}")));
        if !self.noisy {
            header.push("bound_certified_max_e0".into());
        }
        let rows: Vec<Vec<f64>> = (0..t.len())
            .map(|i| {
                let mut r = vec![t[i]];
                r.extend(self.runs.iter().map(|run| at(&run.error_norm, i)));
                r.extend(
                    self.runs
                        .iter()
                        .map(|run| run.u.get(i).map_or(f64::NAN, |u| u[0])),
                );
                if !self.noisy {
                    r.push(bound(t[i]));
                }
                r
            })
            .collect();
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        out.csv(&ctx.dir, "data.csv", &h, &rows)?;
        out.json(&ctx.dir, "data.json", &self.summary())?;

        // Panels: error (top) and input (bottom); whole run (left), first T_ZOOM s (right).
        let log_u = !self.noisy;
        let mk = |quantity: usize, t_max: f64, log: bool| -> Vec<Series> {
            let mut s: Vec<Series> = self
                .runs
                .iter()
                .enumerate()
                .map(|(k, r)| {
                    let v = |i: usize| {
                        let raw = if quantity == 0 {
                            r.error_norm[i]
                        } else {
                            r.u[i][0]
                        };
                        if log { log10_pos(raw.abs()) } else { raw }
                    };
                    let pts = curve(&r.t, v, t_max);
                    let pts = if self.noisy { segments(pts) } else { pts };
                    Series::line(format!("run {k}"), pts).with_color(k)
                })
                .collect();
            if quantity == 0 && !self.noisy {
                let pts: Vec<(f64, f64)> = t
                    .iter()
                    .filter(|&&ti| ti <= t_max + 1e-12)
                    .map(|&ti| {
                        let b = bound(ti);
                        (ti, if log { log10_pos(b) } else { b })
                    })
                    .filter(|p| !log || p.1 >= -17.0)
                    .collect();
                s.push(Series::reference(
                    format!(
                        "certified bound c·e^(−λt)·max‖e(0)‖ (λ = {}, c = {})",
                        sig3(ex.lambda),
                        sig3(c)
                    ),
                    pts,
                ));
            }
            s
        };
        let zoom = format!("first {T_ZOOM} s");
        let horizon = Some((0.0, self.horizon()));
        let e_full_series = mk(0, f64::INFINITY, !self.noisy);
        let e_full = LinePlot {
            title: "tracking error (whole run)".into(),
            x_label: "t [s]".into(),
            y_label: if self.noisy {
                "‖x − z‖ [–]".into()
            } else {
                "log₁₀ ‖x − z‖ [–]".into()
            },
            y_range: if self.noisy {
                y_range_from(&e_full_series, 0.0).map(|(_, hi)| (0.0, hi))
            } else {
                Some((-17.0, 2.0))
            },
            series: e_full_series,
            x_range: horizon,
            legend: if self.noisy {
                LegendPosition::Hidden
            } else {
                LegendPosition::UpperRight
            },
            ..Default::default()
        };
        let e_zoom_series = mk(0, T_ZOOM, false);
        // The runs' own range: the bound (≈ 10 × larger at t = 0) is clipped.
        let runs_only = &e_zoom_series[..self.runs.len()];
        let e_zoom = LinePlot {
            title: format!("tracking error ({zoom})"),
            x_label: "t [s]".into(),
            y_label: "‖x − z‖ [–]".into(),
            y_range: y_range_from(runs_only, 0.0).map(|(_, hi)| (0.0, hi)),
            series: e_zoom_series,
            x_range: Some((0.0, T_ZOOM)),
            legend: if self.noisy {
                LegendPosition::UpperRight
            } else {
                LegendPosition::Hidden
            },
            ..Default::default()
        };
        let u_full_series = mk(1, f64::INFINITY, log_u);
        let u_full = LinePlot {
            title: if log_u {
                "feedback input (whole run)".into()
            } else {
                format!("feedback input (whole run; y range from t ≥ {T_KICK} s)")
            },
            x_label: "t [s]".into(),
            y_label: if log_u {
                "log₁₀ |u| [–]".into()
            } else {
                "u [–]".into()
            },
            y_range: if log_u {
                None
            } else {
                y_range_from(&u_full_series, T_KICK)
            },
            series: u_full_series,
            x_range: horizon,
            legend: LegendPosition::Hidden,
            ..Default::default()
        };
        let u_zoom_series = mk(1, T_ZOOM, false);
        let u_zoom = LinePlot {
            title: format!("feedback input ({zoom}; y range from t ≥ {T_KICK} s)"),
            x_label: "t [s]".into(),
            y_label: "u [–]".into(),
            y_range: y_range_from(&u_zoom_series, T_KICK),
            series: u_zoom_series,
            x_range: Some((0.0, T_ZOOM)),
            legend: LegendPosition::Hidden,
            ..Default::default()
        };
        let fig = self.source.figure(self.figs()[1]);
        out.picture(LinePlot::draw_panels(
            &ctx.dir.join("plot"),
            &format!(
                "{fig} – output feedback ({}): error (top) and input (bottom)",
                self.scenario()
            ),
            &[e_full, e_zoom, u_full, u_zoom],
            2,
            (1700, 1100),
        ))?;

        let half = t.len() / 2;
        if self.noisy {
            let (mut e_rms, mut e_max, mut u_rms) = (0.0f64, 0.0f64, f64::INFINITY);
            for r in &self.runs {
                let (_, rms, max) = stats(&r.error_norm, half);
                let u: Vec<f64> = r.u.iter().map(|v| v[0]).collect();
                e_rms = e_rms.max(rms);
                e_max = e_max.max(max);
                u_rms = u_rms.min(stats(&u, half).1);
            }
            out.check(Check::rule(
                "bounded error with noise: max over runs of RMS / max ‖x − z‖ on the second half",
                "the error remains bounded (no number printed)",
                format!(
                    "RMS ≤ {}, max ≤ {} (σ_y = {}, ‖e(0)‖ ≈ 3.3–4.4)",
                    sig3(e_rms),
                    sig3(e_max),
                    ex.sigma_y
                ),
                e_max < 1.0,
            ));
            out.check(Check::rule("the input keeps acting: min over runs of RMS u on the second half ≥ 1", "keeps acting for the whole duration (text); \"convergence to a neighbourhood of zero\" (caption)", format!(
                    "{} (κσ_y = {}: the fed-back noise dominates)",
                    sig3(u_rms),
                    sig3(ex.kappa * ex.sigma_y)
                ), u_rms >= 1.0));
            out.note(
                "Caption vs text: the Fig 5.10 caption says the input converges to a \
                 neighbourhood of zero, the text says it keeps acting for the whole run; both \
                 hold here — u stays centred on 0 with an RMS of about κσ_y, because u = −κ(y \
                 noise) passes the measurement noise through the gain.",
            );
        } else {
            let worst = self.runs.iter().map(|r| r.final_error).fold(0.0, f64::max);
            let best = self
                .runs
                .iter()
                .map(|r| r.final_error)
                .fold(f64::INFINITY, f64::min);
            out.check(Check::rule(
                "final ‖x − z‖ of every run ≤ 1e-7",
                "10^-7 – 10^-10 (\"numerical precision limitations\")",
                format!("{} – {}", sig3(best), sig3(worst)),
                worst <= FINAL_ERROR_MAX,
            ));
            let rates: Vec<f64> = self
                .runs
                .iter()
                .map(|r| r.error_decay_rate.unwrap_or(f64::NAN))
                .collect();
            let rmin = rates.iter().copied().fold(f64::INFINITY, f64::min);
            let rmax = rates.iter().copied().fold(0.0, f64::max);
            out.check(Check::rule(
                "fitted decay rates ≥ the certified λ",
                "exponential error decay (no rate printed)",
                format!(
                    "{} – {} /s vs λ = {}",
                    sig3(rmin),
                    sig3(rmax),
                    sig3(ex.lambda)
                ),
                rates.iter().all(|r| *r >= ex.lambda),
            ));
            let ratio = self
                .runs
                .iter()
                .map(|r| r.exponential_bound_ratio(ex.lambda, c, BOUND_FLOOR))
                .fold(0.0, f64::max);
            out.check(Check::rule(
                "‖e(t)‖ ≤ √(p̄/p̲) e^(−λt) ‖e(0)‖ for every run (max ratio where the bound ≥ 1e-13)",
                "(5.40): ‖x̃(t)‖ ≤ √(p̄/p̲) e^(−λt/2) ‖x̃(0)‖",
                format!("max ratio {}", sig3(ratio)),
                ratio <= 1.0,
            ));
            let peak = self
                .runs
                .iter()
                .map(|r| {
                    let e0 = r.error_norm.first().copied().unwrap_or(f64::NAN);
                    r.error_norm.iter().copied().fold(0.0, f64::max) / e0
                })
                .fold(0.0, f64::max);
            out.check(Check::rule(
                "initial overshoot max ‖e‖/‖e(0)‖ within √(p̄/p̲)",
                "\"after an initial, expected overshoot\"",
                format!("{} ≤ {}", sig3(peak), sig3(c)),
                peak <= c,
            ));
            let u_end = self
                .runs
                .iter()
                .map(|r| r.u.last().map_or(f64::NAN, |u| u[0].abs()))
                .fold(0.0, f64::max);
            out.check(Check::rule(
                "the feedback input ceases: max |u(T)| ≤ 1e-6",
                "the input converges to a neighbourhood of zero",
                sig3(u_end),
                u_end <= 1e-6,
            ));
            out.note(
                "Our errors reach the double-precision floor (≈ 1e-16) rather than the thesis's \
                 1e-7–1e-10, with the analytic potential and with the learned networks alike: \
                 u = −κ[u_f(y_x) − u_f(y_z)] vanishes at x = z for any u_f, so the reference is \
                 an exact solution of the closed loop and an integrability residual δ > 0 \
                 (Thm 5.4.2) changes the rate and the region of convergence, not the limit; \
                 e = x − z is integrated directly (DOPRI5, atol 1e-14). The thesis's floor is \
                 most likely its integrator's.",
            );
        }
        self.notes(out);
        let kick = self
            .runs
            .iter()
            .filter_map(|r| r.u.first().map(|u| u[0].abs()))
            .fold(0.0, f64::max);
        out.note(format!(
            "plot.svg: left the whole run ({}), right the first {T_ZOOM} s (linear). u is the feedback part (ψ excluded) as applied{}; the linear \
             input panels take their y range from t ≥ {T_KICK} s, so the initial kick \
             u(0) = −κ(x₁(0) − z₁(0)) (|u(0)| up to {}) runs off the top/bottom.",
            if log_u {
                "log₁₀ ‖e‖ and log₁₀ |u|"
            } else {
                "linear; the noisy curves are drawn as separate segments"
            },
            if self.noisy {
                ", input noise included"
            } else {
                ""
            },
            sig3(kick)
        ));
        Ok(())
    }
}

/// Fig 5.7: states of the noise-free output-feedback runs.
pub(crate) fn fig_5_7(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let set = runs(ctx, false, false)?;
    set.states(ctx, out)?;
    let cert = certificate(&set.ex, true)?;
    for prefix in ["output integrability", "Thm 5.4.2 corrected", "Ass. 5.2.1"] {
        if let Some(k) = cert.report.get(prefix) {
            out.check(Check::rule(
                format!("{} on an 11³ grid of the box", k.name),
                "Ass. 5.2.1, 5.2.2, 5.4.1 (assumed; the learned networks' residuals not given)",
                format!("margin {}", sig3(k.margin)),
                k.holds,
            ));
        }
    }
    out.note("The full certificate (31³ grid) is fig-5-1/certificate.json.");
    Ok(())
}

/// Fig 5.7 with the learned networks.
pub(crate) fn fig_5_7_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    runs(ctx, false, true)?.states(ctx, out)?;
    out.note("The learned networks' certificate is fig-5-1-nn/certificate.json.");
    Ok(())
}

/// Fig 5.8: errors and inputs of the noise-free output-feedback runs.
pub(crate) fn fig_5_8(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    runs(ctx, false, false)?.errors_inputs(ctx, out)
}

/// Fig 5.8 with the learned networks.
pub(crate) fn fig_5_8_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    runs(ctx, false, true)?.errors_inputs(ctx, out)
}

/// Fig 5.9: states of the noisy output-feedback runs.
pub(crate) fn fig_5_9(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    runs(ctx, true, false)?.states(ctx, out)
}

/// Fig 5.9 with the learned networks.
pub(crate) fn fig_5_9_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    runs(ctx, true, true)?.states(ctx, out)
}

/// Fig 5.10: errors and inputs of the noisy output-feedback runs.
pub(crate) fn fig_5_10(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    runs(ctx, true, false)?.errors_inputs(ctx, out)
}

/// Fig 5.10 with the learned networks.
pub(crate) fn fig_5_10_nn(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    runs(ctx, true, true)?.errors_inputs(ctx, out)
}
