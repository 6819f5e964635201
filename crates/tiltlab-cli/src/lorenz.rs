//! `tiltlab lorenz`: the Lorenz closed loops of thesis Ch. 5 (adaptive (5.20), output feedback
//! (5.37), noisy output feedback of §5.4.5.2) from [`LorenzExperiment::thesis_choice`], and the
//! certificate report of the chosen contraction metric on the certificate box.
//!
//! `--metric analytic` runs [`LorenzExperiment`]'s analytic metric and potential, `--metric
//! sdp` (cargo feature `sdp`) the SDP metric P̃ in the straightening coordinates with its
//! potential, and `--metric nn` the learned networks of [`tiltlab_contraction::lorenz::learned`]
//! (trained, or loaded with `--load-nn`): the loop runs with the learned metric and potentials
//! at κ = ρ/2, and the learned certificate is reported honestly (negative margins included).

use std::io::Write;

use anyhow::{Result, bail};
use serde_json::{Value, json};
use tiltlab_contraction::certificate::{
    CertificateOptions, Samples, assumption_5_3_2, certify, output_integrability,
};
use tiltlab_contraction::controllers::ClosedLoopRun;
use tiltlab_contraction::lorenz::{
    LearnedLorenz, LearnedLorenzConfig, LorenzExperiment, LorenzRegressor, THETA_TRUE_ONE,
    THETA_TRUE_TWO, psi_sin, train_lorenz,
};
use tiltlab_contraction::{CertificateReport, ConditionCheck};

use crate::cli::{LorenzArgs, LorenzLoop, LorenzMetricArg};

/// The summary of a closed-loop run, independent of its parameter count.
struct RunSummary {
    final_error: f64,
    error_decay_rate: Option<f64>,
    theta_hat: Option<Vec<f64>>,
    theta_true: Option<Vec<f64>>,
}

fn summary<const N: usize, const M: usize, const D: usize>(
    run: &ClosedLoopRun<N, M, D>,
    adaptive: bool,
) -> RunSummary {
    RunSummary {
        final_error: run.final_error,
        error_decay_rate: run.error_decay_rate,
        theta_hat: adaptive.then(|| run.theta_hat.iter().copied().collect()),
        theta_true: adaptive.then(|| run.theta_true.iter().copied().collect()),
    }
}

/// The JSON key of a certificate check, from the start of its library name.
fn margin_key(name: &str) -> &'static str {
    const KEYS: [(&str, &str); 10] = [
        ("pd", "pd_margin"),
        ("bounded", "upper_bound_margin"),
        ("Ass. 5.2.1", "contraction_margin"),
        ("Ass. 5.3.2", "adaptive_contraction_margin"),
        ("closed-loop", "closed_loop_margin"),
        ("Killing", "killing_margin"),
        ("integrability", "integrability_margin"),
        ("output integrability", "output_integrability_margin"),
        ("Thm 5.4.2 as printed", "thm_5_4_2_printed_margin"),
        ("Thm 5.4.2 corrected", "thm_5_4_2_corrected_margin"),
    ];
    KEYS.iter()
        .find(|(prefix, _)| name.starts_with(prefix))
        .map_or("other_margin", |(_, key)| key)
}

fn check_json(c: &ConditionCheck) -> Value {
    json!({ "name": c.name, "margin": c.margin, "at": c.at, "holds": c.holds })
}

/// Validates the combination of options and resolves the defaults.
fn validate(args: &LorenzArgs) -> Result<()> {
    #[cfg(not(feature = "sdp"))]
    if args.metric == LorenzMetricArg::Sdp {
        bail!(
            "--metric sdp: this tiltlab was built without the sdp feature; build with \
             `cargo run -p tiltlab-cli --features sdp -- lorenz ...` (links the system OpenBLAS, \
             apt `libopenblas-dev`), or use --metric analytic|nn"
        );
    }
    let nn_only = args.nn_thesis_size
        || args.nn_epochs.is_some()
        || args.save_nn.is_some()
        || args.load_nn.is_some();
    if nn_only && args.metric != LorenzMetricArg::Nn {
        bail!("--nn-thesis-size, --nn-epochs, --save-nn and --load-nn apply to --metric nn only");
    }
    if args.load_nn.is_some() && (args.nn_thesis_size || args.nn_epochs.is_some()) {
        bail!("--load-nn loads trained networks: --nn-thesis-size/--nn-epochs do not apply");
    }
    if args.nn_epochs == Some(0) {
        bail!("--nn-epochs must be at least 1");
    }
    if args.noise < 0.0 {
        bail!("--noise must be >= 0, got {}", args.noise);
    }
    if args.sigma_mod < 0.0 {
        bail!("--sigma-mod must be >= 0, got {}", args.sigma_mod);
    }
    if args.grid < 2 {
        bail!("--grid must be at least 2, got {}", args.grid);
    }
    let runs = LorenzExperiment::thesis_choice().x0.len();
    if args.run >= runs {
        bail!("--run must be in 0..={}, got {}", runs - 1, args.run);
    }
    match args.r#loop {
        LorenzLoop::Adaptive => {
            if args.noise > 0.0 {
                bail!("--noise applies to output-feedback only (the noisy run is §5.4.5.2's)");
            }
        }
        LorenzLoop::OutputFeedback => {
            if args.params.is_some() {
                bail!("--params applies to adaptive only");
            }
            if args.sigma_mod != 0.0 {
                bail!("--sigma-mod applies to adaptive only");
            }
        }
    }
    Ok(())
}

/// The analytic metric's certificate for the loop: (5.14b), (5.14a), (5.9) closed loop, (5.15),
/// (5.16), plus (5.19a) for the adaptive loop and (5.38) for output feedback.
fn analytic_certificate(
    ex: &LorenzExperiment,
    args: &LorenzArgs,
    samples: &Samples<3>,
) -> Result<CertificateReport> {
    let metric = ex.metric;
    let (p_lower, p_upper) = metric.bounds();
    let opts = CertificateOptions {
        rho: ex.rho,
        lambda: ex.lambda,
        // 1 % inside the global bounds of the analytic metric.
        p_lower: 0.99 * p_lower,
        p_upper: 1.01 * p_upper,
        killing_tolerance: 1e-9,
        integrability_tolerance: 1e-9,
    };
    let mut report = certify(&ex.system, &metric, &metric, &psi_sin, samples, &opts);
    match args.r#loop {
        LorenzLoop::Adaptive => {
            let check = if args.params == Some(2) {
                let theta = THETA_TRUE_TWO.into();
                let reg = LorenzRegressor::two_parameters();
                assumption_5_3_2(
                    &ex.system, &metric, &reg, &theta, &psi_sin, samples, ex.rho, ex.lambda,
                )
            } else {
                let theta = THETA_TRUE_ONE.into();
                let reg = LorenzRegressor::one_parameter();
                assumption_5_3_2(
                    &ex.system, &metric, &reg, &theta, &psi_sin, samples, ex.rho, ex.lambda,
                )
            };
            report.push(check);
        }
        LorenzLoop::OutputFeedback => {
            let out = metric.output_potential()?;
            report.push(output_integrability(
                &ex.system, &metric, &out, samples, 1e-9,
            ));
        }
    }
    Ok(report)
}

/// Solves the Lorenz metric SDP (min cond(P̃) at the experiment's ρ, λ, margin μ = 10, on 201
/// values of x₁ × the (x₂, x₃) corners of the box; for output feedback in the decoupled form
/// P̃ e₁ ∥ e₁, so that u_f(y) = p̃₁₁ y is exact) and puts the metric into `ex`.
#[cfg(feature = "sdp")]
fn solve_sdp(ex: &mut LorenzExperiment, output_feedback: bool) -> Result<Value> {
    use tiltlab_contraction::lorenz::{lorenz_metric_sdp, lorenz_sdp_samples};
    use tiltlab_contraction::sdp::{MetricObjective, MetricSdpOptions, SdpSettings};
    let samples = lorenz_sdp_samples(201)?;
    let options = MetricSdpOptions {
        lambda: ex.lambda,
        objective: MetricObjective::MinConditionNumber { rho: ex.rho },
        margin: 10.0,
        settings: SdpSettings::default(),
        decouple: output_feedback.then_some(0),
    };
    let sol = lorenz_metric_sdp(&ex.system, &samples, &options)?;
    ex.metric = sol.lorenz_metric()?;
    let p = ex.metric.p_tilde();
    let rows: Vec<Vec<f64>> = (0..3)
        .map(|i| (0..3).map(|j| p[(i, j)]).collect())
        .collect();
    Ok(json!({
        "status": format!("{:?}", sol.status),
        "p_tilde": rows,
        "rho": sol.rho,
        "lambda": sol.lambda,
        "lmi_margin_mu": sol.margin,
        "condition_number": sol.condition_number,
        "sample_margin": sol.sample_margin,
        "samples": sol.n_samples,
        "iterations": sol.iterations,
        "decoupled_output_form": output_feedback,
        "solve_seconds": sol.solve_time.as_secs_f64(),
        "wall_seconds": sol.wall_time.as_secs_f64(),
    }))
}

/// The learned networks: loaded from `--load-nn`, or trained (`--nn-thesis-size`,
/// `--nn-epochs`, seed `seed`) with a progress line per epoch on stderr, and saved to
/// `--save-nn`; plus the training summary for the JSON output.
fn learned_networks(
    ex: &LorenzExperiment,
    args: &LorenzArgs,
    seed: u64,
) -> Result<(LearnedLorenz, Value)> {
    if let Some(path) = &args.load_nn {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("--load-nn {}: {e}", path.display()))?;
        let l = LearnedLorenz::from_json(&text)
            .map_err(|e| anyhow::anyhow!("--load-nn {}: {e}", path.display()))?;
        let c = l.metric.constants();
        let t = json!({
            "loaded_from": path.display().to_string(),
            "rho": c.rho(), "lambda": c.lambda(), "epsilon": c.epsilon(),
            "p_lower": c.p_lower(), "kappa": l.kappa,
        });
        return Ok((l, t));
    }
    let mut config = if args.nn_thesis_size {
        LearnedLorenzConfig::thesis(seed)
    } else {
        LearnedLorenzConfig::small(seed)
    };
    if let Some(e) = args.nn_epochs {
        config.metric.epochs = e;
        config.potential.epochs = e;
    }
    let quiet = args.json;
    let t0 = std::time::Instant::now();
    let l = train_lorenz(ex, &config, &|stage, epoch, loss| {
        if !quiet {
            eprintln!(
                "training {} network: epoch {}, validation loss {loss:.4e}",
                stage.name(),
                epoch + 1
            );
        }
    })?;
    let seconds = t0.elapsed().as_secs_f64();
    if let Some(path) = &args.save_nn {
        std::fs::write(path, l.to_json()?)
            .map_err(|e| anyhow::anyhow!("--save-nn {}: {e}", path.display()))?;
    }
    let c = l.metric.constants();
    let summary = |s: &tiltlab_contraction::lorenz::learned::TrainingSummary| {
        json!({
            "returned_epoch": s.returned_epoch,
            "training_loss": s.training_loss,
            "validation_loss": s.validation_loss,
            "initial_validation_loss": s.initial_validation_loss,
        })
    };
    let t = json!({
        "hidden": config.metric.hidden,
        "epochs": config.metric.epochs,
        "seed": seed,
        "seconds": seconds,
        "metric": summary(&l.metric_training),
        "feedback_potential": summary(&l.feedback_training),
        "output_potential": summary(&l.output_training),
        "rho": c.rho(),
        "lambda": c.lambda(),
        "epsilon": c.epsilon(),
        "p_lower": c.p_lower(),
        "kappa": l.kappa,
        "saved_to": args.save_nn.as_ref().map(|p| p.display().to_string()),
    });
    Ok((l, t))
}

/// Runs `tiltlab lorenz`.
///
/// # Errors
/// Invalid option combinations, a failed integration or training; output errors.
pub fn run(args: &LorenzArgs) -> Result<()> {
    validate(args)?;
    let mut ex = LorenzExperiment::thesis_choice();
    let noise_seed = args.seed.unwrap_or(ex.seed);
    let nn_seed = args.seed.unwrap_or(3);
    let mut notes: Vec<String> = Vec::new();
    let params = match args.r#loop {
        LorenzLoop::Adaptive => Some(args.params.unwrap_or(1)),
        LorenzLoop::OutputFeedback => None,
    };

    #[cfg(not(feature = "sdp"))]
    let sdp = Value::Null;
    #[cfg(feature = "sdp")]
    let sdp = if args.metric == LorenzMetricArg::Sdp {
        solve_sdp(&mut ex, args.r#loop == LorenzLoop::OutputFeedback)?
    } else {
        Value::Null
    };
    #[cfg(feature = "sdp")]
    if args.metric == LorenzMetricArg::Sdp {
        notes.push(
            "the closed loop ran with the SDP metric P = DΦᵀ P̃ DΦ (min cond(P̃) at the \
             experiment's ρ and λ; for output feedback in the decoupled form P̃ e₁ ∥ e₁) and \
             its potential u_f = e₁ᵀ P̃ Φ (output feedback: u_f(y) = p̃₁₁ y)"
                .to_string(),
        );
    }

    let (learned, training) = if args.metric == LorenzMetricArg::Nn {
        let (l, t) = learned_networks(&ex, args, nn_seed)?;
        notes.push(format!(
            "the closed loop ran with the learned networks (metric 𝒫, u_f(x), u_f(y) with \
             y = x₁) at kappa = rho/2 = {} of the learned rho; the certificate is the learned \
             one with the learned rho, lambda, epsilon, p_lower",
            l.kappa
        ));
        (Some(l), t)
    } else {
        (None, Value::Null)
    };
    if let Some(l) = &learned {
        let c = l.metric.constants();
        ex.rho = c.rho();
        ex.lambda = c.lambda();
        ex.kappa = l.kappa;
    }
    if args.r#loop == LorenzLoop::OutputFeedback && args.noise > 0.0 {
        ex.sigma_y = args.noise;
        ex.sigma_u = args.noise;
        ex.seed = noise_seed;
    }
    let summary = match (&learned, args.r#loop) {
        (Some(l), LorenzLoop::Adaptive) if params == Some(2) => {
            summary(&l.run_adaptive_two(&ex, args.run, args.sigma_mod)?, true)
        }
        (Some(l), LorenzLoop::Adaptive) => {
            summary(&l.run_adaptive_one(&ex, args.run, args.sigma_mod)?, true)
        }
        (Some(l), LorenzLoop::OutputFeedback) if args.noise > 0.0 => {
            summary(&l.run_output_feedback_noisy(&ex, args.run)?, false)
        }
        (Some(l), LorenzLoop::OutputFeedback) => {
            summary(&l.run_output_feedback(&ex, args.run)?, false)
        }
        (None, LorenzLoop::Adaptive) if params == Some(2) => {
            summary(&ex.run_adaptive_two(args.run, args.sigma_mod)?, true)
        }
        (None, LorenzLoop::Adaptive) => {
            summary(&ex.run_adaptive_one(args.run, args.sigma_mod)?, true)
        }
        (None, LorenzLoop::OutputFeedback) if args.noise > 0.0 => {
            summary(&ex.run_output_feedback_noisy(args.run)?, false)
        }
        (None, LorenzLoop::OutputFeedback) => summary(&ex.run_output_feedback(args.run)?, false),
    };
    if args.sigma_mod > 0.0 {
        notes.push(format!(
            "sigma-modification {} leaks theta_hat towards 0: theta_hat is biased and the error \
             does not converge exactly",
            args.sigma_mod
        ));
    }
    let samples = ex.certificate_box(args.grid)?;
    let report = match &learned {
        Some(l) => l.certificate(&ex, &samples),
        None => analytic_certificate(&ex, args, &samples)?,
    };

    let mut obj = serde_json::Map::new();
    obj.insert("loop".into(), json!(args.r#loop.name()));
    obj.insert("metric".into(), json!(args.metric.name()));
    obj.insert("final_error".into(), json!(summary.final_error));
    obj.insert("error_decay_rate".into(), json!(summary.error_decay_rate));
    obj.insert("certified_rate".into(), json!(ex.lambda));
    obj.insert("theta_hat".into(), json!(summary.theta_hat));
    obj.insert("theta_true".into(), json!(summary.theta_true));
    for c in &report.checks {
        obj.entry(margin_key(&c.name))
            .or_insert_with(|| check_json(c));
    }
    obj.insert("certificate_holds".into(), json!(report.all_hold()));
    obj.insert(
        "certificate".into(),
        Value::Array(report.checks.iter().map(check_json).collect()),
    );
    obj.insert(
        "settings".into(),
        json!({
            "loop": args.r#loop.name(),
            "metric": args.metric.name(),
            "params": params,
            "noise": args.noise,
            "sigma_mod": args.sigma_mod,
            "noise_seed": (args.noise > 0.0).then_some(noise_seed),
            "nn_seed": (args.metric == LorenzMetricArg::Nn).then_some(nn_seed),
            "run": args.run,
            "x0": ex.x0[args.run].iter().collect::<Vec<_>>(),
            "z0": ex.z0.iter().collect::<Vec<_>>(),
            "t_end": if args.noise > 0.0 { ex.t_end_noisy } else { ex.t_end },
            "rho": ex.rho,
            "lambda": ex.lambda,
            "kappa": ex.kappa,
            "gamma": ex.gamma,
            "grid_per_axis": args.grid,
            "box_lo": LorenzExperiment::BOX_LO,
            "box_hi": LorenzExperiment::BOX_HI,
        }),
    );
    if !sdp.is_null() {
        obj.insert("sdp".into(), sdp);
    }
    if !training.is_null() {
        obj.insert("training".into(), training);
    }
    obj.insert("notes".into(), json!(notes));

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
    let num = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.6e}"));
    let vec = |v: &Option<Vec<f64>>| {
        v.as_ref().map_or_else(
            || "-".to_string(),
            |v| {
                let parts: Vec<String> = v.iter().map(|x| format!("{x:.9}")).collect();
                format!("[{}]", parts.join(", "))
            },
        )
    };
    writeln!(
        out,
        "loop {}   metric {}   run {}",
        args.r#loop.name(),
        args.metric.name(),
        args.run
    )?;
    writeln!(
        out,
        "{:<22} {}",
        "final_error",
        num(Some(summary.final_error))
    )?;
    writeln!(
        out,
        "{:<22} {}   (certified λ = {})",
        "error_decay_rate",
        num(summary.error_decay_rate),
        ex.lambda
    )?;
    writeln!(out, "{:<22} {}", "theta_hat", vec(&summary.theta_hat))?;
    writeln!(out, "{:<22} {}", "theta_true", vec(&summary.theta_true))?;
    writeln!(out)?;
    writeln!(out, "{:>13}  {:<5}  condition", "margin", "holds")?;
    for c in &report.checks {
        writeln!(out, "{:>+13.4e}  {:<5}  {}", c.margin, c.holds, c.name)?;
    }
    for n in &notes {
        writeln!(out, "note: {n}")?;
    }
    Ok(())
}
