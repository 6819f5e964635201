//! `tiltlab collocate`: the meshless Wendland-RBF collocation of a discrete-time contraction
//! metric (thesis App. B) with the adaptive refinement of App. B.3.
//!
//! - `linear`: the map x ↦ A x of [`LinearMap::example_2d`] on Ω = [−2, 2]², ψ_{5,3} with
//!   support radius 10, ρ = 0.9, C = I, initial nodes on a 7×7 grid, certificate samples on a
//!   21×21 grid; the collocated S(y) is compared with the exact constant (Stein) metric M,
//!   A ᵀ M A − ρ² M = −ρ² C, by the relative error max_y ‖S(y) − M‖_F / ‖M‖_F.
//! - `nonlinear`: the Fig B.1 run ([`fig_b1_setup`]): [`tiltlab_collocation::SineQuadraticMap`],
//!   support radius 2, ρ = 0.9, 5×5 initial nodes, 41×41 samples, 4 nodes per step, 8 steps.
//!
//! Both refine with the residual cost, 4 nodes per step for 8 steps, capped at `--max-points`.

use std::io::Write;

use anyhow::{Result, bail};
use serde_json::{Value, json};
use tiltlab_collocation::{
    BoxDomain, CollocatedMetric, CollocationProblem, CollocationSettings, DiscreteMap, LinearMap,
    RefinementOutcome, RefinementParams, Wendland, fig_b1_setup, refine,
};

use crate::cli::{CollocateArgs, CollocateMap};

/// ρ of the linear run.
const LINEAR_RHO: f64 = 0.9;
/// Kernel support radius of the linear run.
const LINEAR_SUPPORT_RADIUS: f64 = 10.0;

fn capped(
    params: RefinementParams,
    initial: usize,
    cap: Option<usize>,
) -> Result<RefinementParams> {
    match cap {
        Some(n) if n < initial => {
            bail!("--max-points {n} is below the {initial} nodes of the initial grid")
        }
        Some(n) => Ok(RefinementParams {
            max_points: n,
            ..params
        }),
        None => Ok(params),
    }
}

fn steps_json<F: DiscreteMap>(outcome: &RefinementOutcome<F>, rel_err: &[f64]) -> Value {
    Value::Array(
        outcome
            .steps
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let mut v = json!({
                    "step": s.step,
                    "points": s.nodes.len(),
                    "pd_margin": s.report.pd_margin,
                    "contraction_margin": s.report.contraction_margin,
                    "max_residual": s.report.max_residual,
                    "solve_seconds": s.solve.duration.as_secs_f64(),
                    "solve_route": format!("{:?}", s.solve.route),
                    "eval_seconds": s.eval_duration.as_secs_f64(),
                    "added_next": s.added_next.len(),
                });
                if let (Some(e), Value::Object(m)) = (rel_err.get(i), &mut v) {
                    m.insert("max_relative_error".into(), json!(e));
                }
                v
            })
            .collect(),
    )
}

/// Runs `tiltlab collocate`.
///
/// # Errors
/// A `--max-points` below the initial grid; solver failures; output errors.
pub fn run(args: &CollocateArgs) -> Result<()> {
    let mut obj = serde_json::Map::new();
    obj.insert("map".into(), json!(args.map.name()));
    let (status, steps, final_report, points_used, rho) = match args.map {
        CollocateMap::Linear => {
            let map = LinearMap::example_2d();
            let omega = BoxDomain::cube(2.0, 2)?;
            let kernel = Wendland::default_k3(2, LINEAR_SUPPORT_RADIUS)?;
            let problem = CollocationProblem::with_identity(kernel, LINEAR_RHO)?;
            let exact = map.exact_metric(LINEAR_RHO, problem.c())?;
            let initial = omega.grid(7)?;
            let samples = omega.grid(21)?;
            let params = RefinementParams {
                points_per_step: 4,
                max_steps: 8,
                stop_when_certified: false,
                residual_tol: 0.0,
                ..RefinementParams::for_spacing(4.0 / 6.0)
            };
            let params = capped(params, initial.len(), args.max_points)?;
            let metric = CollocatedMetric::build(
                map.clone(),
                problem,
                &initial,
                CollocationSettings::default(),
            )?;
            // S is recorded at every sample, so the error against M is per step.
            let outcome = refine(metric, &samples, &samples, &params)?;
            let exact_norm = exact.norm();
            let rel_err: Vec<f64> = outcome
                .steps
                .iter()
                .map(|s| {
                    s.frame_metrics
                        .iter()
                        .map(|m| (m - &exact).norm() / exact_norm)
                        .fold(0.0, f64::max)
                })
                .collect();
            let rows: Vec<Vec<f64>> = (0..exact.nrows())
                .map(|i| exact.row(i).iter().copied().collect())
                .collect();
            obj.insert("exact_metric".into(), json!(rows));
            obj.insert(
                "max_relative_error".into(),
                json!(rel_err.last().copied().unwrap_or(f64::NAN)),
            );
            obj.insert(
                "settings".into(),
                json!({
                    "rho": LINEAR_RHO,
                    "support_radius": LINEAR_SUPPORT_RADIUS,
                    "domain": [[-2.0, 2.0], [-2.0, 2.0]],
                    "initial_grid": 7,
                    "sample_grid": 21,
                    "points_per_step": params.points_per_step,
                    "max_steps": params.max_steps,
                    "max_points": params.max_points,
                }),
            );
            let report = outcome.steps.last().map(|s| s.report.clone());
            (
                outcome.status,
                steps_json(&outcome, &rel_err),
                report,
                outcome.metric.n_points(),
                LINEAR_RHO,
            )
        }
        CollocateMap::Nonlinear => {
            let setup = fig_b1_setup()?;
            let params = capped(setup.params, setup.initial_nodes.len(), args.max_points)?;
            let rho = setup.problem.rho();
            let metric = CollocatedMetric::build(
                setup.map,
                setup.problem.clone(),
                &setup.initial_nodes,
                setup.settings,
            )?;
            let outcome = refine(metric, &setup.samples, &[], &params)?;
            obj.insert(
                "settings".into(),
                json!({
                    "rho": rho,
                    "support_radius": tiltlab_collocation::fig_b1::FIG_B1_SUPPORT_RADIUS,
                    "domain": [[-2.0, 2.0], [-2.0, 2.0]],
                    "initial_grid": 5,
                    "sample_grid": 41,
                    "points_per_step": params.points_per_step,
                    "max_steps": params.max_steps,
                    "max_points": params.max_points,
                }),
            );
            let report = outcome.steps.last().map(|s| s.report.clone());
            (
                outcome.status,
                steps_json(&outcome, &[]),
                report,
                outcome.metric.n_points(),
                rho,
            )
        }
    };
    let Some(report) = final_report else {
        bail!("the refinement returned no step");
    };
    obj.insert("points_used".into(), json!(points_used));
    obj.insert("rho".into(), json!(rho));
    obj.insert("status".into(), json!(format!("{status:?}")));
    obj.insert("pd_margin".into(), json!({ "margin": report.pd_margin, "holds": report.pd_margin > 0.0, "at": report.pd_worst_at.iter().collect::<Vec<_>>() }));
    obj.insert("contraction_margin".into(), json!({ "margin": report.contraction_margin, "holds": report.contraction_margin > 0.0, "at": report.contraction_worst_at.iter().collect::<Vec<_>>() }));
    obj.insert("max_residual".into(), json!(report.max_residual));
    obj.insert("certificate_holds".into(), json!(report.holds()));
    obj.insert("samples".into(), json!(report.n_samples));
    obj.insert("steps".into(), steps.clone());

    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&Value::Object(obj))?
        )?;
        return Ok(());
    }
    writeln!(
        out,
        "collocate {}: {} points, status {status:?}, ρ = {rho}",
        args.map.name(),
        points_used
    )?;
    if let Some(e) = obj.get("max_relative_error").and_then(Value::as_f64) {
        writeln!(out, "max relative error vs the exact Stein metric: {e:.3e}")?;
    }
    writeln!(
        out,
        "{:>4} {:>6} {:>13} {:>13} {:>12} {:>10}",
        "step", "points", "pd_margin", "contraction", "max_resid", "solve_s"
    )?;
    for s in steps.as_array().into_iter().flatten() {
        let f = |k: &str| s.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN);
        writeln!(
            out,
            "{:>4} {:>6} {:>+13.4e} {:>+13.4e} {:>12.4e} {:>10.4}",
            s.get("step").and_then(Value::as_u64).unwrap_or(0),
            s.get("points").and_then(Value::as_u64).unwrap_or(0),
            f("pd_margin"),
            f("contraction_margin"),
            f("max_residual"),
            f("solve_seconds"),
        )?;
    }
    writeln!(
        out,
        "certificate on {} samples: pd_margin {:+.4e}, contraction_margin {:+.4e} ({})",
        report.n_samples,
        report.pd_margin,
        report.contraction_margin,
        if report.holds() { "holds" } else { "fails" }
    )?;
    Ok(())
}
