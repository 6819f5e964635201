//! Certificate reports: the analytic Lorenz metric passes every condition of Ch. 5 on a grid
//! of the certificate box with positive margins; the identity metric fails the ones it must;
//! Euclidean contraction (5.6) separates a contracting linear system from the Lorenz drift.

use nalgebra::{Matrix2, SMatrix, SVector, Vector1, Vector2};
use tiltlab_contraction::certificate::{
    CertificateOptions, Samples, assumption_5_2_1, assumption_5_3_2, certify,
    euclidean_contraction, killing, metric_bounds, metric_contraction, output_integrability,
    required_rho, theorem_5_4_2,
};
use tiltlab_contraction::controllers::{SynchronisationController, synchronisation_field};
use tiltlab_contraction::lorenz::{
    Lorenz, LorenzExperiment, LorenzMetric, LorenzRegressor, THETA_TRUE_ONE, THETA_TRUE_TWO,
    psi_sin,
};
use tiltlab_contraction::metric::{ConstantMetric, FeedbackPotential};
use tiltlab_contraction::system::{ControlAffine, drift_field};

fn options(ex: &LorenzExperiment, metric: &LorenzMetric) -> CertificateOptions {
    let (p_lower, p_upper) = metric.bounds();
    CertificateOptions {
        rho: ex.rho,
        lambda: ex.lambda,
        // 1% inside the global bounds, so the check has slack by construction.
        p_lower: 0.99 * p_lower,
        p_upper: 1.01 * p_upper,
        killing_tolerance: 1e-9,
        integrability_tolerance: 1e-9,
    }
}

#[test]
fn analytic_metric_passes_every_condition_on_the_box() {
    let ex = LorenzExperiment::thesis_choice();
    let sys = &ex.system;
    let metric = ex.metric;
    let samples = ex.certificate_box(31).expect("grid");
    let opts = options(&ex, &metric);
    let mut report = certify(sys, &metric, &metric, &psi_sin, &samples, &opts);
    let out = metric.output_potential().expect("P̃ e₁ ∥ e₁");
    report.push(output_integrability(sys, &metric, &out, &samples, 1e-9));
    let (bound, [printed, corrected]) =
        theorem_5_4_2(sys, &metric, &out, &samples, ex.rho, ex.lambda);
    report.push(printed);
    report.push(corrected);
    report.push(assumption_5_3_2(
        sys,
        &metric,
        &LorenzRegressor::one_parameter(),
        &SVector::from(THETA_TRUE_ONE),
        &psi_sin,
        &samples,
        ex.rho,
        ex.lambda,
    ));
    report.push(assumption_5_3_2(
        sys,
        &metric,
        &LorenzRegressor::two_parameters(),
        &SVector::from(THETA_TRUE_TWO),
        &psi_sin,
        &samples,
        ex.rho,
        ex.lambda,
    ));
    for c in &report.checks {
        println!("{:>75}: margin {:+.4e} at {:.2?}", c.name, c.margin, c.at);
    }
    println!("Thm 5.4.2 data: {bound:?}");
    assert!(report.all_hold(), "{report:#?}");
    for c in &report.checks {
        assert!(c.margin > 0.0, "{} has margin {}", c.name, c.margin);
        assert_eq!(c.at.len(), 4);
    }
    assert!(bound.delta < 1e-12);
}

#[test]
fn chosen_rho_exceeds_the_required_one_on_a_finer_grid() {
    let ex = LorenzExperiment::thesis_choice();
    let samples = ex.certificate_box(41).expect("grid");
    let rho = required_rho(&ex.system, &ex.metric, &psi_sin, &samples, ex.lambda, 1e6)
        .expect("some rho certifies");
    println!(
        "required rho for lambda = {}: {rho:.1} (chosen {})",
        ex.lambda, ex.rho
    );
    assert!(rho < 0.8 * ex.rho);
    assert!(ex.kappa >= 0.5 * ex.rho);
    // Beyond β = 8/3 no ρ helps: the ξ₃ direction decays at rate β whatever the input does.
    let coarse = ex.certificate_box(11).expect("grid");
    assert!(required_rho(&ex.system, &ex.metric, &psi_sin, &coarse, 2.7, 1e7).is_err());
}

#[test]
fn closed_loop_field_contracts_off_the_reference_too() {
    // (5.9) for the virtual system with the reference frozen at a point z ≠ x: the terms in
    // u_f(x) − u_f(z) multiply L_g P = 0, so the margin does not depend on z.
    let ex = LorenzExperiment::thesis_choice();
    let controller = SynchronisationController::new(ex.kappa, ex.metric).expect("gain");
    let samples = ex.certificate_box(15).expect("grid");
    for z in [
        SVector::<f64, 3>::new(1.0, 1.0, 20.0),
        SVector::<f64, 3>::new(-10.0, 5.0, 40.0),
    ] {
        let field = synchronisation_field(&ex.system, &controller, &psi_sin, z);
        let c = metric_contraction(&ex.metric, &field, &samples, ex.lambda);
        println!(
            "(5.9) with z = {:?}: margin {:+.4e}",
            z.as_slice(),
            c.margin
        );
        assert!(c.holds && c.margin > 0.0, "{c:?}");
    }
}

#[test]
fn identity_metric_fails_the_conditions_it_must() {
    let ex = LorenzExperiment::thesis_choice();
    let sys = &ex.system;
    let id = ConstantMetric::<3>::identity();
    let samples = ex.certificate_box(15).expect("grid");
    let opts = CertificateOptions {
        p_lower: 0.5,
        p_upper: 2.0,
        ..options(&ex, &ex.metric)
    };
    // u_f = x₁ is the potential of the analytic metric; with M = I it violates (5.16).
    let report = certify(
        sys,
        &id,
        &LorenzMetric::identity(),
        &psi_sin,
        &samples,
        &opts,
    );
    for c in &report.checks {
        println!(
            "identity {:>70}: margin {:+.4e} at {:.2?}",
            c.name, c.margin, c.at
        );
    }
    let kill = report.get("Killing").expect("Killing check");
    assert!(!kill.holds && kill.margin < -0.5, "{kill:?}");
    let integ = report.get("integrability").expect("integrability check");
    assert!(!integ.holds && integ.margin < -0.5, "{integ:?}");
    let ass = report.get("Ass. 5.2.1").expect("(5.14a) check");
    assert!(!ass.holds && ass.margin < 0.0, "{ass:?}");
    // No ρ rescues (5.14a) for M = I: the directions orthogonal to g are not contracting.
    assert!(required_rho(sys, &id, &psi_sin, &samples, ex.lambda, 1e8).is_err());
    // The PD and bound checks do hold for I.
    assert!(report.get("pd").is_some_and(|c| c.holds));
    assert!(report.get("bounded").is_some_and(|c| c.holds));
}

#[test]
fn killing_detects_a_metric_that_is_not_killing() {
    // A constant P̃ with an x₁-independent but non-straightened metric: P = diag(1, 0.02, 0.02)
    // in x directly (not pulled back by DΦ) is not invariant along g.
    let ex = LorenzExperiment::thesis_choice();
    let m = ConstantMetric::new(SMatrix::<f64, 3, 3>::from_diagonal(
        &SVector::<f64, 3>::new(1.0, 0.02, 0.02),
    ))
    .expect("SPD");
    let samples = ex.certificate_box(9).expect("grid");
    let c = killing(&ex.system, &m, &samples, 1e-9);
    println!("Killing for the unstraightened metric: {:+.4e}", c.margin);
    assert!(!c.holds && c.margin < -1e-3);
}

#[test]
fn euclidean_contraction_separates_systems() {
    // Lorenz drift: not contracting in the identity metric, anywhere near the attractor.
    let ex = LorenzExperiment::thesis_choice();
    let samples = ex.certificate_box(9).expect("grid");
    let lorenz = euclidean_contraction(&drift_field(&ex.system), &samples, 0.0);
    println!(
        "(5.6) Lorenz drift: margin {:+.4e} at {:.2?}",
        lorenz.margin, lorenz.at
    );
    assert!(!lorenz.holds && lorenz.margin < -10.0);

    // A damped linear system ẋ = A x with A + Aᵀ = −2 I: contracting at rate 1 exactly.
    struct Linear;
    impl ControlAffine<2, 1, 1> for Linear {
        fn drift(&self, x: &Vector2<f64>, _t: f64) -> Vector2<f64> {
            Matrix2::new(-1.0, 3.0, -3.0, -1.0) * x
        }
        fn input_matrix(&self, _x: &Vector2<f64>, _t: f64) -> SMatrix<f64, 2, 1> {
            SMatrix::<f64, 2, 1>::new(0.0, 1.0)
        }
        fn output(&self, x: &Vector2<f64>) -> Vector1<f64> {
            Vector1::new(x[0])
        }
    }
    let grid = Samples::grid([-5.0, -5.0], [5.0, 5.0], [11, 11], &[0.0]).expect("grid");
    let field = drift_field(&Linear);
    let ok = euclidean_contraction(&field, &grid, 0.9);
    let tight = euclidean_contraction(&field, &grid, 1.1);
    println!(
        "(5.6) linear: λ = 0.9 margin {:+.4e}, λ = 1.1 margin {:+.4e}",
        ok.margin, tight.margin
    );
    assert!(ok.holds && (ok.margin - 0.2).abs() < 1e-6);
    assert!(!tight.holds && (tight.margin + 0.2).abs() < 1e-6);
    // (5.9) with M = I is the same condition with margin in the units of M: 2(1 − λ).
    let m = metric_contraction(&ConstantMetric::<2>::identity(), &field, &grid, 0.9);
    assert!((m.margin - 0.2).abs() < 1e-6);
    // (5.14a) for it with M = I and ρ = 0: a plain Lyapunov inequality.
    let zero = |_t: f64| SVector::<f64, 1>::zeros();
    assert!(
        assumption_5_2_1(
            &Linear,
            &ConstantMetric::<2>::identity(),
            &zero,
            &grid,
            0.0,
            0.9
        )
        .holds
    );
}

#[test]
fn metric_bounds_match_the_global_scan() {
    let m = LorenzMetric::thesis_choice();
    let (lo, hi) = m.bounds();
    let samples =
        Samples::grid([-4.0, 0.0, 0.0], [4.0, 0.0, 0.0], [801, 1, 1], &[0.0]).expect("grid");
    let (glo, ghi) = metric_bounds(&m, &samples);
    println!(
        "P bounds: scan ({lo:.5}, {hi:.5}), grid ({glo:.5}, {ghi:.5}), sqrt ratio {:.3}",
        (hi / lo).sqrt()
    );
    assert!((glo - lo).abs() < 1e-4 && (ghi - hi).abs() < 1e-4);
    // u_f = x₁ for P̃ with first row e₁ᵀ.
    let x = SVector::<f64, 3>::new(3.0, -2.0, 7.0);
    assert_eq!(m.potential(&x, 0.0)[0], 3.0);
    assert!(Lorenz::thesis().sigma() == 10.0);
}

#[test]
fn samples_reject_bad_input() {
    assert!(Samples::<2>::grid([0.0, 1.0], [1.0, 0.0], [2, 2], &[0.0]).is_err());
    assert!(Samples::<2>::grid([0.0, 0.0], [1.0, 1.0], [0, 2], &[0.0]).is_err());
    assert!(Samples::<2>::grid([0.0, 0.0], [1.0, 1.0], [2, 2], &[]).is_err());
    assert!(Samples::<2>::grid([0.0, f64::NAN], [1.0, 1.0], [2, 2], &[0.0]).is_err());
    assert!(Samples::<1>::from_points(vec![]).is_err());
    assert!(Samples::<1>::from_points(vec![(SVector::<f64, 1>::new(f64::NAN), 0.0)]).is_err());
    let g = Samples::<2>::grid([0.0, 0.0], [1.0, 2.0], [3, 1], &[0.0, 1.0]).expect("grid");
    assert_eq!(g.len(), 6);
    assert_eq!(g.points()[1], (SVector::<f64, 2>::new(0.0, 1.0), 1.0));
}
