//! The Lorenz metric SDP (feature `sdp`): a constant P̃ in the straightening coordinates
//! ξ = Φ(x) satisfying (5.14a) at sampled points, certified on its samples and between them,
//! next to the analytic choice P̃ = diag(1, 0.02, 0.02) of [`LorenzMetric::thesis_choice`].
//!
//! "Between the samples" uses two dense sets of the certificate box
//! [−25, 25]×[−35, 35]×[−5, 55]: the 41³ grid of the other certificate tests, and an x₁ scan
//! (20 011 values, not aligned with the SDP samples) × the four (x₂, x₃) corners, which is
//! exact in x₂, x₃ because the (5.14a) margin is concave in them (module docs of `sdp`).
#![cfg(feature = "sdp")]

use nalgebra::{Matrix3, SMatrix, Vector3};
use tiltlab_contraction::certificate::{Samples, required_rho};
use tiltlab_contraction::lorenz::{
    Lorenz, LorenzMetric, LorenzStraightening, lorenz_certificate, lorenz_metric_sdp,
    lorenz_sdp_samples, psi_sin,
};
use tiltlab_contraction::metric::{ContractionMetric, FeedbackPotential};
use tiltlab_contraction::sdp::{
    MetricObjective, MetricSdpOptions, MetricSdpSolution, SdpSettings, SdpStatus,
    StraightenedMetric, Straightening, straightened_metric_sdp,
};
use tiltlab_contraction::{CertificateReport, ContractionError, LorenzExperiment};

/// The rate of [`LorenzExperiment::thesis_choice`].
const LAMBDA: f64 = 2.0;
/// The analytic metric's condition number (1/0.02): the SDP gets the same bound.
const COND: f64 = 50.0;

fn options(objective: MetricObjective, margin: f64) -> MetricSdpOptions {
    MetricSdpOptions {
        lambda: LAMBDA,
        objective,
        margin,
        settings: SdpSettings::default(),
        decouple: None,
    }
}

fn x1_scan() -> Samples<3> {
    Samples::grid(
        LorenzExperiment::BOX_LO,
        LorenzExperiment::BOX_HI,
        [20_011, 2, 2],
        &[0.0],
    )
    .expect("scan")
}

fn grid41() -> Samples<3> {
    LorenzExperiment::thesis_choice()
        .certificate_box(41)
        .expect("grid")
}

fn lmi(report: &CertificateReport) -> (f64, f64) {
    let c = report.get("Ass. 5.2.1").expect("(5.14a) check");
    (c.margin, c.at[0])
}

fn solve_min_rho(n_x1: usize, margin: f64) -> (Samples<3>, MetricSdpSolution<3>) {
    let samples = lorenz_sdp_samples(n_x1).expect("samples");
    let sol = lorenz_metric_sdp(
        &Lorenz::thesis(),
        &samples,
        &options(
            MetricObjective::MinRho {
                condition_max: COND,
            },
            margin,
        ),
    )
    .expect("sdp");
    println!(
        "SDP min ρ, cond ≤ {COND}, {} samples (x₁ × corners), μ = {margin}: {:?}, ρ = {:.2}, \
         cond(P̃) = {:.2}, (S2) sample margin {:.3e}, {} iterations, {:?} (clarabel), {:?} (wall)",
        sol.n_samples,
        sol.status,
        sol.rho,
        sol.condition_number,
        sol.sample_margin,
        sol.iterations,
        sol.solve_time,
        sol.wall_time
    );
    println!("  P̃ = {:.5}", sol.p_tilde.unwrap_or_else(Matrix3::zeros));
    (samples, sol)
}

/// Certificates on the samples, the 41³ grid and the x₁ scan, printed; returns them.
fn certificates(
    label: &str,
    metric: &LorenzMetric,
    samples: &Samples<3>,
    rho: f64,
) -> [CertificateReport; 3] {
    let sys = Lorenz::thesis();
    let reports = [
        lorenz_certificate(&sys, metric, samples, rho, LAMBDA),
        lorenz_certificate(&sys, metric, &grid41(), rho, LAMBDA),
        lorenz_certificate(&sys, metric, &x1_scan(), rho, LAMBDA),
    ];
    for (set, r) in ["samples", "41³ grid", "x₁ scan"].iter().zip(&reports) {
        let (m, x1) = lmi(r);
        println!(
            "  {label}, ρ = {rho:.2}, on {set:>8}: (5.14a) margin {m:+.4e} (worst at x₁ = {x1:.3}), \
             worst check {:?}",
            r.worst().map(|c| (&c.name, c.margin))
        );
    }
    reports
}

#[test]
fn sdp_metric_passes_the_certificate_on_its_samples() {
    let sys = Lorenz::thesis();
    let (samples, sol) = solve_min_rho(201, 1e-3);
    assert_eq!(sol.status, SdpStatus::Solved);
    assert_eq!(sol.n_samples, 804);
    assert!(sol.sample_margin >= 0.99e-3, "{}", sol.sample_margin);
    assert!(sol.condition_number <= COND * (1.0 + 1e-6));
    let metric = sol.lorenz_metric().expect("metric");
    let [on_samples, on_grid, on_scan] = certificates("SDP μ=1e-3", &metric, &samples, sol.rho);
    // By construction: every condition holds on the samples, with a positive margin.
    assert!(on_samples.all_hold(), "{on_samples:#?}");
    for c in &on_samples.checks {
        assert!(c.margin > 0.0, "{} has margin {}", c.name, c.margin);
    }
    // The 41³ grid's x₁ values (step 1.25) are among the samples' (step 0.25), so it holds too.
    assert!(on_grid.all_hold(), "{on_grid:#?}");
    // Between the samples the optimum is violated, slightly: a few per cent more ρ repairs it.
    let (scan_margin, _) = lmi(&on_scan);
    assert!(scan_margin < 0.0 && scan_margin > -0.02, "{scan_margin}");
    let rho_scan = required_rho(&sys, &metric, &psi_sin, &x1_scan(), LAMBDA, 1e7).expect("ρ");
    println!("  ρ this metric needs on the x₁ scan: {rho_scan:.2}");
    assert!(rho_scan > sol.rho && rho_scan < 1.5 * sol.rho);
}

#[test]
fn sdp_coarse_sampling_fails_between_samples_beyond_repair_by_rho() {
    let sys = Lorenz::thesis();
    let (samples, sol) = solve_min_rho(26, 1e-3);
    assert_eq!(sol.status, SdpStatus::Solved);
    let metric = sol.lorenz_metric().expect("metric");
    let [on_samples, on_grid, on_scan] = certificates("SDP n=26", &metric, &samples, sol.rho);
    assert!(on_samples.all_hold(), "{on_samples:#?}");
    // Between x₁ samples (step 2) the orthogonal-complement part of (S2) fails, so no ρ helps.
    assert!(lmi(&on_grid).0 < -0.01);
    assert!(lmi(&on_scan).0 < -0.01);
    assert!(required_rho(&sys, &metric, &psi_sin, &x1_scan(), LAMBDA, 1e7).is_err());
}

#[test]
fn a_margin_makes_the_sdp_metric_hold_between_samples() {
    let (samples, sol) = solve_min_rho(201, 10.0);
    assert_eq!(sol.status, SdpStatus::Solved);
    let metric = sol.lorenz_metric().expect("metric");
    let [on_samples, on_grid, on_scan] = certificates("SDP μ=10", &metric, &samples, sol.rho);
    for r in [&on_samples, &on_grid, &on_scan] {
        assert!(r.all_hold(), "{r:#?}");
        assert!(lmi(r).0 > 0.0);
    }
    // Against the analytic metric, on the same (exact-in-x₂,x₃) scan: about half the ρ.
    let analytic = LorenzMetric::thesis_choice();
    let sys = Lorenz::thesis();
    let rho_analytic =
        required_rho(&sys, &analytic, &psi_sin, &x1_scan(), LAMBDA, 1e7).expect("analytic ρ");
    println!(
        "  ρ certified on the scan: SDP {:.2} vs analytic P̃ = diag(1, 0.02, 0.02) {rho_analytic:.2}",
        sol.rho
    );
    assert!(sol.rho < 0.6 * rho_analytic);
    let (lo, hi) = metric.bounds();
    let (alo, ahi) = analytic.bounds();
    println!(
        "  (5.14b) bounds: SDP ({lo:.4}, {hi:.4}), p̄/p̲ = {:.1}; analytic ({alo:.4}, {ahi:.4}), \
         p̄/p̲ = {:.1}",
        hi / lo,
        ahi / alo
    );
}

#[test]
fn analytic_metric_next_to_the_sdp_on_the_same_samples() {
    let sys = Lorenz::thesis();
    let analytic = LorenzMetric::thesis_choice();
    let (samples, sol) = solve_min_rho(201, 1e-3);
    let rho_samples = required_rho(&sys, &analytic, &psi_sin, &samples, LAMBDA, 1e7).expect("ρ");
    let rho_grid = required_rho(&sys, &analytic, &psi_sin, &grid41(), LAMBDA, 1e7).expect("ρ");
    let rho_scan = required_rho(&sys, &analytic, &psi_sin, &x1_scan(), LAMBDA, 1e7).expect("ρ");
    println!(
        "analytic P̃ = diag(1, 0.02, 0.02) (cond 50): smallest ρ for λ = 2 on the SDP samples \
         {rho_samples:.2}, on the 41³ grid {rho_grid:.2}, on the x₁ scan {rho_scan:.2}; \
         SDP (cond ≤ 50) on the samples {:.2}",
        sol.rho
    );
    // The analytic W = diag(1, 50, 50) is feasible for the SDP, so the optimum is below.
    assert!(sol.rho < rho_samples);
    // The 41³ grid misses the analytic metric's worst x₁; the chosen ρ = 1000 covers both.
    assert!(rho_grid < rho_scan && rho_scan < 1000.0);
    let ex = LorenzExperiment::thesis_choice();
    let reports = certificates("analytic", &analytic, &samples, ex.rho);
    for r in &reports {
        assert!(r.all_hold(), "{r:#?}");
    }
}

#[test]
fn sdp_fixed_rho_minimises_the_condition_number() {
    let ex = LorenzExperiment::thesis_choice();
    let samples = lorenz_sdp_samples(201).expect("samples");
    let sol = lorenz_metric_sdp(
        &ex.system,
        &samples,
        &options(MetricObjective::MinConditionNumber { rho: ex.rho }, 10.0),
    )
    .expect("sdp");
    println!(
        "SDP min cond at ρ = {}, μ = 10: {:?}, t = {:.3}, cond(P̃) = {:.3}, {} iterations, {:?}",
        ex.rho,
        sol.status,
        sol.condition_bound,
        sol.condition_number,
        sol.iterations,
        sol.solve_time
    );
    assert!(sol.status.is_solved(), "{:?}", sol.status);
    assert!((sol.condition_bound - sol.condition_number).abs() < 1e-3 * sol.condition_bound);
    assert!(sol.condition_number < COND);
    let metric = sol.lorenz_metric().expect("metric");
    let [on_samples, _, on_scan] = certificates("SDP min cond", &metric, &samples, ex.rho);
    assert!(on_samples.all_hold(), "{on_samples:#?}");
    let (lo, hi) = metric.bounds();
    let (alo, ahi) = ex.metric.bounds();
    println!(
        "  overshoot factor √(p̄/p̲): SDP {:.2}, analytic {:.2}; scan (5.14a) margin {:+.3e}",
        (hi / lo).sqrt(),
        (ahi / alo).sqrt(),
        lmi(&on_scan).0
    );
    assert!(hi / lo < ahi / alo);
}

#[test]
fn sdp_rates_beyond_beta_are_reported_infeasible() {
    // The ξ₃ direction decays at rate β = 8/3 whatever the input does (it is ⊥ g in ξ).
    let samples = lorenz_sdp_samples(51).expect("samples");
    let sys = Lorenz::thesis();
    let ok = lorenz_metric_sdp(
        &sys,
        &samples,
        &MetricSdpOptions {
            lambda: 2.6,
            ..options(MetricObjective::MinRho { condition_max: 1e4 }, 1e-3)
        },
    )
    .expect("sdp");
    let bad = lorenz_metric_sdp(
        &sys,
        &samples,
        &MetricSdpOptions {
            lambda: 2.7,
            ..options(MetricObjective::MinRho { condition_max: 1e4 }, 1e-3)
        },
    )
    .expect("sdp");
    println!(
        "λ = 2.6: {:?} (ρ = {:.1}, {} it., {:?}); λ = 2.7: {:?} ({} it., {:?})",
        ok.status, ok.rho, ok.iterations, ok.solve_time, bad.status, bad.iterations, bad.solve_time
    );
    assert!(ok.status.is_solved());
    assert_eq!(bad.status, SdpStatus::PrimalInfeasible);
    assert!(bad.p_tilde.is_none() && bad.w.is_none() && bad.rho.is_nan());
    assert!(matches!(
        bad.lorenz_metric(),
        Err(ContractionError::NotConverged { .. })
    ));
}

#[test]
fn sdp_bad_options_are_refused() {
    let sys = Lorenz::thesis();
    let samples = lorenz_sdp_samples(5).expect("samples");
    let good = options(
        MetricObjective::MinRho {
            condition_max: 10.0,
        },
        0.0,
    );
    for bad in [
        MetricSdpOptions {
            lambda: 0.0,
            ..good
        },
        MetricSdpOptions {
            margin: -1.0,
            ..good
        },
        options(MetricObjective::MinRho { condition_max: 0.5 }, 0.0),
        options(MetricObjective::MinConditionNumber { rho: f64::NAN }, 0.0),
    ] {
        assert!(matches!(
            lorenz_metric_sdp(&sys, &samples, &bad),
            Err(ContractionError::BadParameter { .. })
        ));
    }
}

/// Φ = identity with B = e₁: not a straightening of the Lorenz g = (1, 2 + sin x₁, 0).
struct NotStraightening;

impl Straightening<3, 1> for NotStraightening {
    fn map(&self, x: &Vector3<f64>) -> Vector3<f64> {
        *x
    }
    fn jacobian(&self, _x: &Vector3<f64>) -> Matrix3<f64> {
        Matrix3::identity()
    }
    fn jacobian_partials(&self, _x: &Vector3<f64>) -> [Matrix3<f64>; 3] {
        [Matrix3::zeros(); 3]
    }
    fn straightened_input(&self) -> SMatrix<f64, 3, 1> {
        SMatrix::<f64, 3, 1>::new(1.0, 0.0, 0.0)
    }
}

#[test]
fn sdp_generic_route_checks_the_straightening_and_matches_the_lorenz_metric() {
    let sys = Lorenz::thesis();
    let samples = lorenz_sdp_samples(5).expect("samples");
    let opts = options(
        MetricObjective::MinRho {
            condition_max: 50.0,
        },
        1e-3,
    );
    assert!(matches!(
        straightened_metric_sdp(&sys, &NotStraightening, &psi_sin, &samples, &opts),
        Err(ContractionError::BadParameter { .. })
    ));
    // ψ does not enter Ã: the generic route with ψ = sin t gives the Lorenz result.
    let generic = straightened_metric_sdp(&sys, &LorenzStraightening, &psi_sin, &samples, &opts)
        .expect("sdp");
    let lorenz = lorenz_metric_sdp(&sys, &samples, &opts).expect("sdp");
    assert!((generic.rho - lorenz.rho).abs() < 1e-6 * lorenz.rho);
    let m_generic: StraightenedMetric<LorenzStraightening, 3, 1> =
        generic.metric(LorenzStraightening).expect("metric");
    let m_lorenz = lorenz.lorenz_metric().expect("metric");
    let m_same = LorenzMetric::new(*m_generic.p_tilde()).expect("metric");
    for x in [
        Vector3::new(1.0, -2.0, 3.0),
        Vector3::new(-20.0, 30.0, 50.0),
    ] {
        assert!((m_generic.metric(&x, 0.0) - m_same.metric(&x, 0.0)).amax() < 1e-12);
        for (a, b) in m_generic
            .partials(&x, 0.0)
            .iter()
            .zip(m_same.partials(&x, 0.0).iter())
        {
            assert!((a - b).amax() < 1e-12);
        }
        assert!((m_generic.potential(&x, 0.0) - m_same.potential(&x, 0.0)).amax() < 1e-12);
        assert!((m_lorenz.metric(&x, 0.0) - m_same.metric(&x, 0.0)).amax() < 1e-5);
    }
}

/// The output-feedback form (`decouple: Some(0)`): W₀₁ = W₀₂ = 0 are left out of the SDP, so
/// P̃ e₁ ∥ e₁ and u_f(y) = p̃₁₁ y satisfies (5.38) exactly; the metric still certifies (5.14a)
/// between its samples, and the output-feedback loop runs with it.
#[test]
fn sdp_output_feedback_form_decouples_the_output_coordinate() {
    let samples = lorenz_sdp_samples(201).expect("samples");
    let ex = LorenzExperiment::thesis_choice();
    let sol = lorenz_metric_sdp(
        &Lorenz::thesis(),
        &samples,
        &MetricSdpOptions {
            decouple: Some(0),
            ..options(MetricObjective::MinConditionNumber { rho: ex.rho }, 10.0)
        },
    )
    .expect("sdp");
    println!(
        "decoupled SDP at ρ = {}: {:?}, cond(P̃) = {:.3}, sample margin {:.3e}, {} iterations",
        ex.rho, sol.status, sol.condition_number, sol.sample_margin, sol.iterations
    );
    assert_eq!(sol.status, SdpStatus::Solved);
    let p = sol.p_tilde.expect("P̃");
    println!("  P̃ = {p:.6}");
    // Left-out unknowns are exactly 0 in W, so in P̃ = W⁻¹ to round-off.
    assert!(p[(0, 1)].abs() <= 1e-12 * p[(0, 0)] && p[(0, 2)].abs() <= 1e-12 * p[(0, 0)]);
    let metric = sol.lorenz_metric().expect("metric");
    let potential = metric.output_potential().expect("output potential exists");
    let grid = grid41();
    let sys = Lorenz::thesis();
    let out = tiltlab_contraction::certificate::output_integrability(
        &sys, &metric, &potential, &grid, 1e-9,
    );
    println!("  output integrability (5.38) margin {:+.3e}", out.margin);
    assert!(out.holds, "{out:?}");
    let [_, on_grid, on_scan] = certificates("decoupled SDP", &metric, &samples, ex.rho);
    assert!(lmi(&on_grid).0 > 0.0 && lmi(&on_scan).0 > 0.0);
    // The full-W solve at the same ρ can only do better in condition number.
    let full = lorenz_metric_sdp(
        &sys,
        &samples,
        &options(MetricObjective::MinConditionNumber { rho: ex.rho }, 10.0),
    )
    .expect("sdp");
    println!("  full W: cond(P̃) = {:.3}", full.condition_number);
    assert!(full.condition_number <= sol.condition_number * (1.0 + 1e-6));
    // An out-of-range coordinate is a dimension error.
    assert!(matches!(
        lorenz_metric_sdp(
            &sys,
            &samples,
            &MetricSdpOptions {
                decouple: Some(3),
                ..options(MetricObjective::MinConditionNumber { rho: ex.rho }, 10.0)
            },
        ),
        Err(ContractionError::Dimension { .. })
    ));
}
