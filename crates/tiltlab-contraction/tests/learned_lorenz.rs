//! The learned Lorenz controllers (thesis §5.4.4–5.4.5): reduced networks trained on the
//! certificate box drive the adaptive and output-feedback loops to the reference; the
//! learned certificate reports its margins; the bundle round-trips through JSON.

use tiltlab_contraction::ContractionError;
use tiltlab_contraction::lorenz::{
    LearnedLorenz, LearnedLorenzConfig, LorenzExperiment, train_lorenz,
};
use tiltlab_contraction::nn::FormatError;

fn experiment() -> LorenzExperiment {
    let mut ex = LorenzExperiment::thesis_choice();
    ex.t_end = 8.0;
    ex.x0.truncate(3);
    ex
}

fn trained() -> LearnedLorenz {
    train_lorenz(
        &experiment(),
        &LearnedLorenzConfig::reduced(3, 25),
        &|_, _, _| {},
    )
    .expect("training")
}

#[test]
fn learned_networks_drive_the_loops_to_the_reference() {
    let ex = experiment();
    let l = trained();
    let c = l.metric.constants();
    eprintln!(
        "learned: rho {:.4} lambda {:.4} eps {:.4} p_lower {:.4} kappa {:.4}; metric loss {} (val {}), u_f(x) MSE {:.3e} (from {:.3e}), u_f(y) MSE {:.3e} (from {:.3e})",
        c.rho(),
        c.lambda(),
        c.epsilon(),
        c.p_lower(),
        l.kappa,
        l.metric_training.training_loss,
        l.metric_training.validation_loss,
        l.feedback_training.validation_loss,
        l.feedback_training.initial_validation_loss,
        l.output_training.validation_loss,
        l.output_training.initial_validation_loss
    );
    assert!((l.kappa - 0.5 * c.rho()).abs() <= 1e-12 * c.rho());
    // Both controller networks learned: the MSE of (5.54) dropped tenfold for u_f(x); u_f(y)
    // with y = x₁ can only fit the first column of gᵀP (the rest of gᵀP is its floor), so
    // its MSE must halve at least.
    let (f, o) = (&l.feedback_training, &l.output_training);
    assert!(f.validation_loss < 0.1 * f.initial_validation_loss, "{f:?}");
    assert!(o.validation_loss < 0.5 * o.initial_validation_loss, "{o:?}");
    for run in 0..ex.x0.len() {
        let r = l.run_output_feedback(&ex, run).expect("output feedback");
        eprintln!(
            "output feedback run {run}: final {:.3e}, rate {:?}",
            r.final_error, r.error_decay_rate
        );
        assert!(r.final_error <= 1e-7, "run {run}: {}", r.final_error);
    }
    let a = l.run_adaptive_one(&ex, 0, 0.0).expect("adaptive");
    eprintln!(
        "adaptive one parameter: final {:.3e}, theta {:?}",
        a.final_error, a.theta_hat
    );
    assert!(a.final_error <= 1e-7, "{}", a.final_error);
    assert!((a.theta_hat[0] - 1.0).abs() <= 1e-5, "{:?}", a.theta_hat);
    let noisy = l.run_output_feedback_noisy(&ex, 0).expect("noisy");
    let e0 = noisy.error_norm[0];
    let tail = &noisy.error_norm[noisy.error_norm.len() / 2..];
    let tail_max = tail.iter().copied().fold(0.0, f64::max);
    eprintln!("noisy: e0 {e0:.3}, second-half max {tail_max:.3e}");
    assert!(
        tail_max < 0.5 * e0,
        "noisy run not bounded near the reference"
    );

    // The learned certificate: every margin finite; the integrability residual is reported
    // as a failure (a learned u_f is never exactly integrable), not hidden.
    let report = l.certificate(&ex, &ex.certificate_box(7).expect("grid"));
    for k in &report.checks {
        eprintln!("  {}: margin {:+.4e}", k.name, k.margin);
        assert!(k.margin.is_finite(), "{}", k.name);
    }
    let integ = report.get("integrability").expect("integrability check");
    assert!(integ.margin < 0.0 && !integ.holds);
    assert_eq!(report.checks.len(), 9);

    // JSON round trip: the same networks, the same closed loop bit for bit.
    let text = l.to_json().expect("to json");
    let back = LearnedLorenz::from_json(&text).expect("from json");
    assert_eq!(back.kappa.to_bits(), l.kappa.to_bits());
    let r1 = l.run_output_feedback(&ex, 1).expect("run");
    let r2 = back.run_output_feedback(&ex, 1).expect("run");
    assert_eq!(r1.error_norm.len(), r2.error_norm.len());
    assert!(
        r1.error_norm
            .iter()
            .zip(&r2.error_norm)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

#[test]
fn learned_configuration_and_files_are_checked() {
    let ex = experiment();
    let mut bad = LearnedLorenzConfig::reduced(1, 1);
    bad.kappa_over_rho = 0.4;
    assert!(matches!(
        train_lorenz(&ex, &bad, &|_, _, _| {}),
        Err(ContractionError::BadParameter {
            name: "kappa_over_rho",
            ..
        })
    ));
    bad.kappa_over_rho = f64::NAN;
    assert!(train_lorenz(&ex, &bad, &|_, _, _| {}).is_err());
    assert!(matches!(
        LearnedLorenz::from_json(r#"{"format": "other", "version": 1}"#),
        Err(FormatError::Format { .. })
    ));
    assert!(matches!(
        LearnedLorenz::from_json(r#"{"format": "tiltlab-learned-lorenz", "version": 9}"#),
        Err(FormatError::Version { found: 9, .. })
    ));
    assert!(
        LearnedLorenz::from_json(
            r#"{"format": "tiltlab-learned-lorenz", "version": 1, "kappa": 1.0}"#
        )
        .is_err()
    );
    assert!(LearnedLorenz::from_json("not json").is_err());
    let thesis = LearnedLorenzConfig::thesis(0);
    assert_eq!(thesis.metric.hidden, vec![1024; 4]);
    assert_eq!(thesis.potential.epochs, 500);
}
