//! Closed-loop runs of the Lorenz experiment (thesis §5.3.2, §5.4.5) with the analytic metric:
//! certified decay, parameter convergence, noise-free accuracy, bounded noisy runs, and
//! typed errors.

use nalgebra::{SMatrix, SVector, Vector3};
use tiltlab_contraction::ContractionError;
use tiltlab_contraction::controllers::{
    AdaptiveController, DecayWindow, NoisySettings, OutputFeedbackController, SimSettings,
    SynchronisationController, fit_decay_rate, simulate_output_feedback_noisy,
    simulate_synchronisation, tight_dopri5_settings,
};
use tiltlab_contraction::lorenz::{LorenzExperiment, psi_sin};
use tiltlab_sim::{Dopri5, Rk4};

/// Below this the error is at the integrator's floor; bounds are checked above it.
const FLOOR: f64 = 1e-10;

fn inside_box(x: &Vector3<f64>) -> bool {
    (0..3).all(|k| x[k] >= LorenzExperiment::BOX_LO[k] && x[k] <= LorenzExperiment::BOX_HI[k])
}

#[test]
fn synchronisation_error_decays_at_least_at_the_certified_rate() {
    let ex = LorenzExperiment::thesis_choice();
    let (p_lo, p_hi) = ex.metric.bounds();
    let c = (p_hi / p_lo).sqrt();
    for run in 0..ex.x0.len() {
        let r = ex.run_synchronisation(run).expect("run");
        let fit = r.decay_fit.expect("decaying");
        let ratio = r.exponential_bound_ratio(ex.lambda, c, FLOOR);
        // Riemannian distance d = ‖Φ(x) − Φ(z)‖_P̃: contraction gives d(t) ≤ e^{−λt} d(0).
        let d0 = ex.metric.geodesic_distance(&r.x[0], &r.z[0]);
        let geodesic =
            r.t.iter()
                .zip(r.x.iter().zip(&r.z))
                .map(|(t, (x, z))| {
                    (
                        ex.metric.geodesic_distance(x, z),
                        d0 * (-ex.lambda * t).exp(),
                    )
                })
                .filter(|&(_, b)| b >= FLOOR)
                .map(|(d, b)| d / b)
                .fold(0.0, f64::max);
        println!(
            "sync run {run}: rate {:.3} (certified {}) over [{:.2}, {:.2}] s, bound ratio {ratio:.3}, \
             geodesic ratio {geodesic:.4}, final {:.2e}",
            fit.rate, ex.lambda, fit.t_start, fit.t_end, r.final_error
        );
        assert!(fit.rate >= ex.lambda, "run {run}: rate {} < λ", fit.rate);
        assert!(
            ratio <= 1.0,
            "run {run}: (5.33) bound violated, ratio {ratio}"
        );
        assert!(
            geodesic <= 1.0 + 1e-6,
            "run {run}: geodesic ratio {geodesic}"
        );
        assert!(r.final_error <= 1e-12);
        assert!(
            r.x.iter().chain(&r.z).all(inside_box),
            "run {run} left the certified box"
        );
    }
}

#[test]
fn adaptive_one_parameter_estimate_converges_to_the_true_value() {
    let ex = LorenzExperiment::thesis_choice();
    for run in [0, 3, 8] {
        let r = ex.run_adaptive_one(run, 0.0).expect("run");
        println!(
            "adaptive-1 run {run} (σ = 0): final error {:.2e}, rate {:.3?}, θ̂ = {:.12} (ϑ = {})",
            r.final_error, r.error_decay_rate, r.theta_hat[0], r.theta_true[0]
        );
        assert!(r.final_error <= 1e-7, "run {run}: {}", r.final_error);
        assert!(r.theta_error() <= 1e-6, "run {run}: θ̂ = {}", r.theta_hat);
    }
    // ⟨φ²⟩ = ⟨x₂²⟩ along the reference: the adaptation time scale κ/(γ⟨φ²⟩) of the docs.
    let r = ex.run_adaptive_one(0, 0.0).expect("run");
    let mean_phi2 = r.z.iter().map(|z| z[1] * z[1]).sum::<f64>() / r.z.len() as f64;
    println!("⟨x₂²⟩ along z: {mean_phi2:.1}");
    assert!((30.0..150.0).contains(&mean_phi2));
}

#[test]
fn adaptive_two_parameter_estimates_converge_to_the_true_values() {
    let ex = LorenzExperiment::thesis_choice();
    for run in [0, 5, 9] {
        let r = ex.run_adaptive_two(run, 0.0).expect("run");
        println!(
            "adaptive-2 run {run} (σ = 0): final error {:.2e}, rate {:.3?}, θ̂ = ({:.12}, {:.12}) (ϑ = {:?})",
            r.final_error,
            r.error_decay_rate,
            r.theta_hat[0],
            r.theta_hat[1],
            r.theta_true.as_slice()
        );
        assert!(r.final_error <= 1e-7, "run {run}: {}", r.final_error);
        assert!(r.theta_error() <= 1e-6, "run {run}: θ̂ = {}", r.theta_hat);
    }
}

#[test]
fn sigma_modification_leaves_a_bounded_residual_and_a_biased_estimate() {
    // σ = +0.01 (docs/decisions.md): the leakage pulls θ̂ towards 0, balanced by an adaptation
    // signal φ gᵀP e ≈ φ φᵀ θ̃/κ, so θ̃ ≈ −σ κ θ̂/⟨φ²⟩ does not vanish and neither does e.
    let ex = LorenzExperiment::thesis_choice();
    let one = ex.run_adaptive_one(0, ex.sigma_mod).expect("run");
    let two = ex.run_adaptive_two(0, ex.sigma_mod).expect("run");
    let tail = |e: &[f64]| e[e.len() / 4..].iter().fold(0.0f64, |a, &b| a.max(b));
    println!(
        "σ = {}: one parameter: final error {:.2e}, tail max {:.2e}, θ̂ = {:.4} (ϑ = 1)",
        ex.sigma_mod,
        one.final_error,
        tail(&one.error_norm),
        one.theta_hat[0]
    );
    println!(
        "σ = {}: two parameters: final error {:.2e}, tail max {:.2e}, θ̂ = ({:.4}, {:.4}) (ϑ = (1, 0.5))",
        ex.sigma_mod,
        two.final_error,
        tail(&two.error_norm),
        two.theta_hat[0],
        two.theta_hat[1]
    );
    for e in [&one.error_norm, &two.error_norm] {
        assert!(e.iter().all(|v| v.is_finite()));
        assert!(tail(e) < 0.05, "residual not small: {}", tail(e));
        assert!(
            tail(e) > 1e-6,
            "σ-modification should leave a visible residual"
        );
    }
    assert!(one.theta_error() > 1e-3 && one.theta_error() < 0.6);
    assert!(two.theta_error() > 1e-3 && two.theta_error() < 0.6);
}

#[test]
fn noise_free_output_feedback_reaches_the_thesis_accuracy() {
    let ex = LorenzExperiment::thesis_choice();
    for run in 0..ex.x0.len() {
        let r = ex.run_output_feedback(run).expect("run");
        let rate = r.error_decay_rate.expect("decaying");
        println!(
            "output feedback run {run}: final error {:.2e}, rate {rate:.3}, final |u| {:.2e}",
            r.final_error,
            r.u.last().map_or(f64::NAN, |u| u[0].abs())
        );
        assert!(r.final_error <= 1e-7, "run {run}: {}", r.final_error);
        assert!(rate >= ex.lambda);
        // The input vanishes with the error (Fig. 5.8).
        assert!(r.u.last().is_some_and(|u| u[0].abs() < 1e-9));
    }
}

#[test]
fn noisy_output_feedback_stays_bounded() {
    let ex = LorenzExperiment::thesis_choice();
    let mut worst = 0.0f64;
    for run in 0..ex.x0.len() {
        let r = ex.run_output_feedback_noisy(run).expect("run");
        let tail =
            r.t.iter()
                .zip(&r.error_norm)
                .filter(|(t, _)| **t >= 2.0)
                .fold(0.0f64, |a, (_, &e)| a.max(e));
        let mean = r.error_norm.iter().sum::<f64>() / r.error_norm.len() as f64;
        println!(
            "noisy run {run}: max error over t ≥ 2: {tail:.3}, mean {mean:.3}, final {:.3}",
            r.final_error
        );
        assert!(r.error_norm.iter().all(|e| e.is_finite()));
        worst = worst.max(tail);
    }
    assert!(worst < 1.0, "noisy error not bounded: {worst}");
    // Seeded: bit-identical on repetition, different for another run index.
    let a = ex.run_output_feedback_noisy(0).expect("run");
    let b = ex.run_output_feedback_noisy(0).expect("run");
    assert_eq!(a.error_norm, b.error_norm);
    let mut shifted = ex.clone();
    shifted.x0 = vec![ex.x0[0]; 2];
    let c = shifted.run_output_feedback_noisy(1).expect("run");
    assert_ne!(a.error_norm, c.error_norm);
}

#[test]
fn rk4_without_noise_agrees_with_dopri5() {
    let ex = LorenzExperiment::thesis_choice();
    let controller =
        OutputFeedbackController::new(ex.kappa, ex.metric.output_potential().expect("potential"))
            .expect("gain");
    let settings = NoisySettings {
        t0: 0.0,
        t_end: 4.0,
        h: 1e-3,
        record_every: 10,
        sigma_y: 0.0,
        sigma_u: 0.0,
        seed: 1,
        run: 0,
        window: DecayWindow::default(),
    };
    let r = simulate_output_feedback_noisy(
        &ex.system,
        &controller,
        &psi_sin,
        &ex.z0,
        &ex.x0[0],
        &settings,
        &mut Rk4::<6>::new(),
    )
    .expect("run");
    let d = ex.run_output_feedback(0).expect("run");
    println!(
        "RK4 noise-free: final {:.2e}, rate {:.3?}",
        r.final_error, r.error_decay_rate
    );
    assert_eq!(r.t.last().copied(), Some(4.0));
    // Same error history on the common grid t = 0.01 k up to t = 1 (before the floor); RK4
    // at κh = 0.5 is accurate to a few 1e-4 relative there.
    let worst =
        r.t.iter()
            .zip(&r.error_norm)
            .take(100)
            .map(|(t, e)| {
                let j = (t / 0.01).round() as usize;
                (e - d.error_norm[j]).abs() / d.error_norm[j]
            })
            .fold(0.0f64, f64::max);
    println!("RK4 vs DOPRI5 relative error difference over t ≤ 1: {worst:.2e}");
    assert!(worst < 1e-2);
}

#[test]
fn bad_input_gives_typed_errors() {
    let ex = LorenzExperiment::thesis_choice();
    let controller = SynchronisationController::new(ex.kappa, ex.metric).expect("gain");
    let settings = SimSettings::new(1.0);
    // Wrong stacked size S.
    let mut wrong = Dopri5::<7>::new(tight_dopri5_settings()).expect("settings");
    let r = simulate_synchronisation(
        &ex.system,
        &controller,
        &psi_sin,
        &ex.z0,
        &ex.x0[0],
        &settings,
        &mut wrong,
    );
    assert!(matches!(
        r,
        Err(ContractionError::Dimension {
            expected: 6,
            got: 7,
            ..
        })
    ));
    let mut solver = Dopri5::<6>::new(tight_dopri5_settings()).expect("settings");
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        simulate_synchronisation(
            &ex.system,
            &controller,
            &psi_sin,
            &ex.z0,
            &nan,
            &settings,
            &mut solver
        ),
        Err(ContractionError::BadParameter { .. })
    ));
    for bad in [
        SimSettings {
            t_end: -1.0,
            ..settings
        },
        SimSettings {
            dt_out: 0.0,
            ..settings
        },
        SimSettings {
            t0: f64::NAN,
            ..settings
        },
    ] {
        assert!(matches!(
            simulate_synchronisation(
                &ex.system,
                &controller,
                &psi_sin,
                &ex.z0,
                &ex.x0[0],
                &bad,
                &mut solver
            ),
            Err(ContractionError::BadParameter { .. })
        ));
    }
    // A diverging plant is an integration error, not a panic.
    let unstable = |t: f64| SVector::<f64, 1>::new(1e300 * t);
    assert!(matches!(
        simulate_synchronisation(
            &ex.system,
            &controller,
            &unstable,
            &ex.z0,
            &ex.x0[0],
            &settings,
            &mut solver
        ),
        Err(ContractionError::Integration(_))
    ));
    assert!(SynchronisationController::new(-1.0, ex.metric).is_err());
    assert!(OutputFeedbackController::new(f64::NAN, ex.metric).is_err());
    assert!(matches!(
        AdaptiveController::new(1.0, SMatrix::<f64, 1, 1>::new(-1.0), 0.0, ex.metric),
        Err(ContractionError::Singular { .. })
    ));
    assert!(
        AdaptiveController::new(1.0, SMatrix::<f64, 1, 1>::new(1.0), f64::NAN, ex.metric).is_err()
    );
    assert!(ex.run_synchronisation(99).is_err());
    let noisy = NoisySettings {
        t0: 0.0,
        t_end: 1.0,
        h: 1e-3,
        record_every: 0,
        sigma_y: 0.1,
        sigma_u: 0.1,
        seed: 0,
        run: 0,
        window: DecayWindow::default(),
    };
    let of = OutputFeedbackController::new(1.0, ex.metric.output_potential().expect("potential"))
        .expect("gain");
    for bad in [
        noisy,
        NoisySettings {
            record_every: 1,
            h: 0.0,
            ..noisy
        },
        NoisySettings {
            record_every: 1,
            sigma_y: -1.0,
            ..noisy
        },
    ] {
        assert!(matches!(
            simulate_output_feedback_noisy(
                &ex.system,
                &of,
                &psi_sin,
                &ex.z0,
                &ex.x0[0],
                &bad,
                &mut Rk4::<6>::new()
            ),
            Err(ContractionError::BadParameter { .. })
        ));
    }
}

#[test]
fn decay_fit_recovers_a_synthetic_rate() {
    let t: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.01).collect();
    // Overshoot, then e^{−3t} decay onto a 1e-14 floor.
    let e: Vec<f64> = t
        .iter()
        .map(|&t| {
            if t < 0.2 {
                1.0 + 5.0 * t
            } else {
                2.0 * (-3.0 * (t - 0.2)).exp() + 1e-14
            }
        })
        .collect();
    let fit = fit_decay_rate(&t, &e, &DecayWindow::default()).expect("fit");
    println!("synthetic fit: {fit:?}");
    assert!((fit.rate - 3.0).abs() < 1e-6);
    assert!(fit.t_start > 0.2 && fit.t_end < 6.0);
    assert!(fit_decay_rate(&t, &vec![1.0; t.len()], &DecayWindow::default()).is_none());
    assert!(fit_decay_rate(&t[..3], &e, &DecayWindow::default()).is_none());
}
