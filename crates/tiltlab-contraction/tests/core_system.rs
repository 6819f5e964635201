//! Jacobians, Lie derivatives, coordinate maps and eigenvalues against independent
//! references (central differences, the flow definition, nalgebra), and typed errors on bad
//! input.

use nalgebra::{Matrix3, SMatrix, SVector, SymmetricEigen, Vector1, Vector3};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use tiltlab_contraction::ContractionError;
use tiltlab_contraction::lorenz::{
    Lorenz, LorenzMetric, LorenzRegressor, dphi, dphi_inverse, phi, phi_inverse, psi_sin,
};
use tiltlab_contraction::metric::{
    ConstantMetric, ContractionMetric, FeedbackPotential, lie_derivative, lie_derivative_fd,
    symmetric_eigenvalues,
};
use tiltlab_contraction::system::{
    ControlAffine, FD_STEP, MatchedUncertainty, VectorField, delta_transpose, drift_field,
    input_field, jacobian_discrepancy, reference_field, uncertain_reference_field,
};

const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/proptest-regressions/core_system.txt"
);

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..ProptestConfig::default()
    }
}

fn state() -> impl Strategy<Value = Vector3<f64>> {
    (-30.0..30.0f64, -40.0..40.0f64, -10.0..60.0f64).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

/// A metric with no analytic partials (FD defaults only), state- and time-dependent, to
/// exercise the generic route.
struct WobblyMetric;

impl ContractionMetric<3> for WobblyMetric {
    fn metric(&self, x: &Vector3<f64>, t: f64) -> Matrix3<f64> {
        let a = Matrix3::new(
            2.0 + x[0].sin(),
            0.3 * x[1].cos(),
            0.1 * x[2],
            0.0,
            1.5 + 0.2 * (x[0] * x[1] * 0.01).sin(),
            0.05 * t.sin(),
            0.0,
            0.0,
            1.0 + 0.1 * x[2].cos(),
        );
        a.transpose() * a
    }
}

/// Relative max-entry difference.
fn rel(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn lorenz_jacobians_match_central_differences(x in state(), t in -5.0..5.0f64) {
        let d = jacobian_discrepancy(&Lorenz::thesis(), &x, t, FD_STEP).expect("valid step");
        // Central differences with the relative step FD_STEP·max(1, |x|) have a truncation
        // error ≈ h²/6·|f‴|: 1.3e-8 for sin x₁ at |x₁| = 28.
        prop_assert!(d.max() < 1e-6, "{d:?} at {x:?}");
    }

    #[test]
    fn lie_derivatives_match_flow_definition(x in state(), t in 0.0..10.0f64) {
        let sys = Lorenz::thesis();
        let metric = LorenzMetric::thesis_choice();
        let psi = psi_sin;
        // L_φ P, φ = f + gψ (5.14a).
        let field = reference_field(&sys, &psi);
        let analytic = lie_derivative(&metric, &field, &x, t);
        let fd = lie_derivative_fd(&metric, &field, &x, t, 1e-6).expect("valid step");
        prop_assert!(rel(&analytic, &fd) < 1e-5, "L_phi P: {analytic} vs {fd}");
        // L_g P (5.15): exactly zero for the analytic metric, and the FD agrees.
        let g = input_field(&sys, 0).expect("column 0");
        let lg = lie_derivative(&metric, &g, &x, t);
        prop_assert!(lg.amax() < 1e-12, "L_g P = {lg}");
        let lg_fd = lie_derivative_fd(&metric, &g, &x, t, 1e-6).expect("valid step");
        prop_assert!(lg_fd.amax() < 1e-6, "FD L_g P = {lg_fd}");
        // The generic FD route of a metric without analytic partials, along the drift.
        let f = drift_field(&sys);
        let a = lie_derivative(&WobblyMetric, &f, &x, t);
        let b = lie_derivative_fd(&WobblyMetric, &f, &x, t, 1e-6).expect("valid step");
        prop_assert!(rel(&a, &b) < 1e-5, "wobbly: {a} vs {b}");
    }

    #[test]
    fn metric_partials_and_potential_gradient_match_fd(x in state()) {
        let metric = LorenzMetric::thesis_choice();
        let analytic = metric.partials(&x, 0.0);
        let fd = metric.partials_fd(&x, 0.0, FD_STEP).expect("valid step");
        for k in 0..3 {
            prop_assert!((analytic[k] - fd[k]).amax() < 1e-8, "dP/dx{k}");
        }
        let grad = FeedbackPotential::<3, 1>::gradient(&metric, &x, 0.0);
        let h = 1e-6;
        for k in 0..3 {
            let mut xp = x;
            let mut xm = x;
            xp[k] += h;
            xm[k] -= h;
            let d = (metric.potential(&xp, 0.0)[0] - metric.potential(&xm, 0.0)[0]) / (2.0 * h);
            prop_assert!((grad[k] - d).abs() < 1e-6, "du_f/dx{k}");
        }
    }

    #[test]
    fn regressor_and_uncertain_field_jacobians_match_fd(x in state(), t in 0.0..10.0f64) {
        let one = LorenzRegressor::one_parameter();
        let two = LorenzRegressor::two_parameters();
        let p1 = one.regressor_partials(&x);
        let p2 = two.regressor_partials(&x);
        let h = 1e-6;
        for k in 0..3 {
            let mut xp = x;
            let mut xm = x;
            xp[k] += h;
            xm[k] -= h;
            let d1 = (one.regressor(&xp) - one.regressor(&xm)) / (2.0 * h);
            let d2 = (two.regressor(&xp) - two.regressor(&xm)) / (2.0 * h);
            prop_assert!((p1[k] - d1).amax() < 1e-8);
            prop_assert!((p2[k] - d2).amax() < 1e-8);
        }
        let sys = Lorenz::thesis();
        let psi = psi_sin;
        let field = uncertain_reference_field(&sys, &two, SVector::<f64, 2>::new(1.0, 0.5), &psi);
        let analytic = field.jacobian(&x, t);
        let fd = SMatrix::<f64, 3, 3>::from_fn(|i, k| {
            let hk = 1e-6 * x[k].abs().max(1.0);
            let mut xp = x;
            let mut xm = x;
            xp[k] += hk;
            xm[k] -= hk;
            (field.value(&xp, t)[i] - field.value(&xm, t)[i]) / (2.0 * hk)
        });
        prop_assert!(rel(&analytic, &fd) < 1e-7, "{analytic} vs {fd}");
    }

    #[test]
    fn straightening_coordinates(x in state()) {
        let sys = Lorenz::thesis();
        prop_assert!((phi_inverse(&phi(&x)) - x).amax() < 1e-12);
        // DΦ g = e₁ and DΦ⁻¹ is the inverse of DΦ.
        let dg = dphi(&x) * sys.input_matrix(&x, 0.0);
        prop_assert!((dg - Vector3::x()).amax() < 1e-14);
        prop_assert!((dphi(&x) * dphi_inverse(&x) - Matrix3::identity()).amax() < 1e-14);
        // Δᵀ = g φᵀ from its definition (5.18).
        let d1 = delta_transpose(&sys, &LorenzRegressor::one_parameter(), &x, 0.0);
        let s = x[0].sin();
        prop_assert!((d1 - SMatrix::<f64, 3, 1>::new(-x[1], -(2.0 + s) * x[1], 0.0)).amax() < 1e-12);
        let d2 = delta_transpose(&sys, &LorenzRegressor::two_parameters(), &x, 0.0);
        let expected = SMatrix::<f64, 3, 2>::new(
            -x[1], x[1] - x[0],
            -(2.0 + s) * x[1], (2.0 + s) * (x[1] - x[0]),
            0.0, 0.0,
        );
        prop_assert!((d2 - expected).amax() < 1e-12);
    }

    #[test]
    fn jacobi_eigenvalues_match_nalgebra(v in proptest::collection::vec(-10.0..10.0f64, 16)) {
        let a = SMatrix::<f64, 4, 4>::from_column_slice(&v);
        let s = (a + a.transpose()) * 0.5;
        let ours = symmetric_eigenvalues(&a);
        let mut reference: Vec<f64> = SymmetricEigen::new(s).eigenvalues.iter().copied().collect();
        reference.sort_by(f64::total_cmp);
        for (o, r) in ours.iter().zip(&reference) {
            prop_assert!((o - r).abs() < 1e-10 * s.amax().max(1.0), "{ours} vs {reference:?}");
        }
    }
}

#[test]
fn lorenz_is_exactly_as_printed() {
    let sys = Lorenz::thesis();
    let x = Vector3::new(1.5, -2.0, 3.0);
    let f = sys.drift(&x, 0.0);
    assert_eq!(
        f,
        Vector3::new(10.0 * (-3.5), 1.5 * (28.0 - 3.0) + 2.0, -3.0 - 8.0)
    );
    assert_eq!(
        sys.input_matrix(&x, 0.0),
        SMatrix::<f64, 3, 1>::new(1.0, 2.0 + 1.5f64.sin(), 0.0)
    );
    assert_eq!(sys.output(&x), Vector1::new(1.5));
}

#[test]
fn bad_input_gives_typed_errors() {
    let sys = Lorenz::thesis();
    let x = Vector3::new(1.0, 2.0, 3.0);
    for h in [0.0, -1e-6, f64::NAN, 1.0] {
        assert!(matches!(
            sys.drift_jacobian_fd(&x, 0.0, h),
            Err(ContractionError::BadParameter { .. })
        ));
    }
    assert!(matches!(
        jacobian_discrepancy(&sys, &Vector3::new(f64::NAN, 0.0, 0.0), 0.0, FD_STEP),
        Err(ContractionError::BadParameter { .. })
    ));
    assert!(Lorenz::new(10.0, f64::INFINITY, 1.0).is_err());
    assert!(matches!(
        input_field(&sys, 1),
        Err(ContractionError::Dimension {
            expected: 1,
            got: 1,
            ..
        })
    ));
    assert!(matches!(
        LorenzMetric::new(Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0)),
        Err(ContractionError::Singular { .. })
    ));
    assert!(matches!(
        LorenzMetric::new(Matrix3::new(1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)),
        Err(ContractionError::BadParameter { .. })
    ));
    assert!(LorenzMetric::diagonal(0.0, 1.0).is_err());
    assert!(ConstantMetric::<2>::new(SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0)).is_err());
    // A metric with P̃ e₁ not parallel to e₁ has no output potential of y = x₁.
    let coupled =
        LorenzMetric::new(Matrix3::new(1.0, 0.1, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0, 1.0)).expect("SPD");
    assert!(coupled.output_potential().is_err());
    assert!(lie_derivative_fd(&coupled, &drift_field(&sys), &x, f64::NAN, 1e-6).is_err());
}
