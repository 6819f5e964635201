//! Integration tests of the CARE solver: closed forms, a multirotor hover model, random
//! stabilisable systems and malformed input.

use nalgebra::DMatrix;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use tiltlab_control::{CareSettings, CareSolution, ControlError, lqr, solve_care};

/// Hybrid absolute/relative matrix comparison: |a − e| ≤ tol · max(1, |e|) entrywise, NaN never
/// equal; panics with index, both values and the difference.
fn assert_matrix_close(actual: &DMatrix<f64>, expected: &DMatrix<f64>, tol: f64) {
    assert_eq!(actual.shape(), expected.shape(), "shape mismatch");
    for j in 0..expected.ncols() {
        for i in 0..expected.nrows() {
            let (a, e) = (actual[(i, j)], expected[(i, j)]);
            let diff = (a - e).abs();
            assert!(
                diff <= tol * e.abs().max(1.0),
                "entry ({i}, {j}): actual {a:e}, expected {e:e}, difference {diff:e} > tol {tol:e}"
            );
        }
    }
}

fn scalar(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

/// Largest real part of the eigenvalues of A − BK.
fn closed_loop_max_real(a: &DMatrix<f64>, b: &DMatrix<f64>, sol: &CareSolution) -> f64 {
    (a - b * &sol.k)
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn assert_symmetric_positive_definite(x: &DMatrix<f64>) {
    let asym = (x - x.transpose()).amax();
    assert!(
        asym <= 1e-12 * x.amax().max(1.0),
        "X asymmetric by {asym:e}"
    );
    assert!(x.clone().cholesky().is_some(), "X not positive definite");
}

#[test]
fn scalar_care_matches_closed_form() {
    for &(a, b, q, r) in &[
        (1.0, 1.0, 1.0, 1.0),
        (-2.0, 0.5, 3.0, 0.2),
        (0.0, 2.0, 1.0, 4.0),
        (5.0, 1.5, 0.1, 2.0),
    ] {
        let sol = lqr(&scalar(a), &scalar(b), &scalar(q), &scalar(r)).expect("solvable");
        let x: f64 = (a * r + (a * a * r * r + b * b * q * r).sqrt()) / (b * b);
        assert_matrix_close(&sol.x, &scalar(x), 1e-12);
        assert_matrix_close(&sol.k, &scalar(b * x / r), 1e-12);
        assert!(sol.residual <= 1e-13, "residual {:e}", sol.residual);
        assert!(sol.closed_loop_max_real < 0.0);
    }
}

#[test]
fn double_integrator_matches_known_solution() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let sol = lqr(&a, &b, &DMatrix::identity(2, 2), &scalar(1.0)).expect("solvable");
    let s3 = 3.0f64.sqrt();
    assert_matrix_close(
        &sol.x,
        &DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3]),
        1e-12,
    );
    assert_matrix_close(&sol.k, &DMatrix::from_row_slice(1, 2, &[1.0, s3]), 1e-12);
    println!(
        "double integrator: residual {:e}, {} iterations",
        sol.residual, sol.iterations
    );
    assert!(sol.residual <= 1e-13);
    assert!(closed_loop_max_real(&a, &b, &sol) < 0.0);
}

/// Hover linearisation of a fully actuated multirotor, states (p, v, δ, ω), inputs (u_f, u_τ):
/// ṗ = v, v̇ = u_f / m, δ̇ = ω, ω̇ = J⁻¹ u_τ with m = 3.5 kg, J = diag(0.11, 0.11, 0.20) kg m².
fn hover_model() -> (DMatrix<f64>, DMatrix<f64>) {
    let mass = 3.5;
    let inertia = [0.11, 0.11, 0.20];
    let mut a = DMatrix::zeros(12, 12);
    let mut b = DMatrix::zeros(12, 6);
    for i in 0..3 {
        a[(i, 3 + i)] = 1.0;
        a[(6 + i, 9 + i)] = 1.0;
        b[(3 + i, i)] = 1.0 / mass;
        b[(9 + i, 3 + i)] = 1.0 / inertia[i];
    }
    (a, b)
}

#[test]
fn fully_actuated_hover_model() {
    let (a, b) = hover_model();
    let sol = lqr(&a, &b, &DMatrix::identity(12, 12), &DMatrix::identity(6, 6)).expect("solvable");
    println!(
        "hover 12/6: residual {:e}, {} sign iterations",
        sol.residual, sol.iterations
    );
    assert!(sol.residual <= 1e-10, "residual {:e}", sol.residual);
    let max_re = closed_loop_max_real(&a, &b, &sol);
    assert!(max_re < 0.0, "closed loop max Re λ = {max_re}");
    assert!((max_re - sol.closed_loop_max_real).abs() <= 1e-9 * max_re.abs().max(1.0));
    assert_symmetric_positive_definite(&sol.x);
}

#[test]
#[ignore = "timing; run with --release -- --ignored --nocapture"]
fn time_hover_solve() {
    let (a, b) = hover_model();
    let (q, r) = (DMatrix::identity(12, 12), DMatrix::identity(6, 6));
    let settings = CareSettings::default();
    let no_refine = CareSettings {
        refine_steps: 0,
        ..settings
    };
    for (label, s) in [
        ("default (2 refinements)", settings),
        ("no refinement", no_refine),
    ] {
        let reps = 200;
        let mut last = None;
        let start = std::time::Instant::now();
        for _ in 0..reps {
            last = Some(solve_care(&a, &b, &q, &r, &s).expect("solvable"));
        }
        let per = start.elapsed().as_secs_f64() / f64::from(reps) * 1e6;
        let res = last.map_or(f64::NAN, |s| s.residual);
        println!("hover 12/6 {label}: {per:.1} µs per solve, residual {res:e}");
    }
}

#[test]
fn wrong_shapes_are_dimension_errors() {
    let a = DMatrix::<f64>::identity(2, 2);
    let b = DMatrix::from_element(2, 1, 1.0);
    let q = DMatrix::<f64>::identity(2, 2);
    let r = scalar(1.0);
    let cases = [
        (DMatrix::zeros(2, 3), b.clone(), q.clone(), r.clone(), "A"),
        (
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 1),
            DMatrix::zeros(0, 0),
            r.clone(),
            "A",
        ),
        (a.clone(), DMatrix::zeros(3, 1), q.clone(), r.clone(), "B"),
        (
            a.clone(),
            DMatrix::zeros(2, 0),
            q.clone(),
            DMatrix::zeros(0, 0),
            "B",
        ),
        (
            a.clone(),
            b.clone(),
            DMatrix::identity(3, 3),
            r.clone(),
            "Q",
        ),
        (
            a.clone(),
            b.clone(),
            q.clone(),
            DMatrix::identity(2, 2),
            "R",
        ),
    ];
    for (a, b, q, r, which) in cases {
        match lqr(&a, &b, &q, &r) {
            Err(ControlError::Dimension { what, .. }) => assert_eq!(what, which),
            other => panic!("expected Dimension error for {which}, got {other:?}"),
        }
    }
}

#[test]
fn nan_is_non_finite() {
    let mut a = DMatrix::<f64>::identity(2, 2);
    a[(1, 0)] = f64::NAN;
    let b = DMatrix::from_element(2, 1, 1.0);
    let r = lqr(&a, &b, &DMatrix::identity(2, 2), &scalar(1.0));
    assert!(
        matches!(r, Err(ControlError::NonFinite { what: "A" })),
        "{r:?}"
    );
    let r = lqr(
        &scalar(1.0),
        &scalar(1.0),
        &scalar(f64::INFINITY),
        &scalar(1.0),
    );
    assert!(
        matches!(r, Err(ControlError::NonFinite { what: "Q" })),
        "{r:?}"
    );
}

#[test]
fn r_not_positive_definite_and_asymmetric_q() {
    let a = DMatrix::<f64>::identity(2, 2);
    let b = DMatrix::<f64>::identity(2, 2);
    let q = DMatrix::<f64>::identity(2, 2);
    let r_indef = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    assert!(matches!(
        lqr(&a, &b, &q, &r_indef),
        Err(ControlError::RNotPositiveDefinite)
    ));
    assert!(matches!(
        lqr(&a, &b, &q, &DMatrix::zeros(2, 2)),
        Err(ControlError::RNotPositiveDefinite)
    ));
    let q_asym = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
    assert!(matches!(
        lqr(&a, &b, &q_asym, &DMatrix::identity(2, 2)),
        Err(ControlError::NotSymmetric { what: "Q" })
    ));
}

#[test]
fn too_large_for_refinement() {
    let n = 41;
    let (a, q) = (
        -DMatrix::<f64>::identity(n, n),
        DMatrix::<f64>::identity(n, n),
    );
    let b = DMatrix::from_element(n, 1, 1.0);
    let r = lqr(&a, &b, &q, &scalar(1.0));
    assert!(
        matches!(r, Err(ControlError::TooLarge { n: 41, max: 40 })),
        "{r:?}"
    );
}

#[test]
fn uncontrollable_unstable_system_is_an_error() {
    let r = lqr(&scalar(1.0), &scalar(0.0), &scalar(1.0), &scalar(1.0));
    assert!(
        matches!(
            r,
            Err(ControlError::Singular { .. } | ControlError::NoConvergence { .. })
        ),
        "{r:?}"
    );
    // Uncontrollable, undetectable imaginary-axis mode: H has eigenvalues 0, 0.
    let r = lqr(&scalar(0.0), &scalar(0.0), &scalar(0.0), &scalar(1.0));
    assert!(
        matches!(
            r,
            Err(ControlError::Singular { .. } | ControlError::NoConvergence { .. })
        ),
        "{r:?}"
    );
}

const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/care.txt"
);

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..ProptestConfig::default()
    }
}

/// Worst residual seen by the property test (bits of an f64), printed with `--nocapture`.
static WORST_RESIDUAL: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn random_system() -> impl Strategy<Value = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    (2usize..=6, 1usize..=3).prop_flat_map(|(n, m)| {
        (
            proptest::collection::vec(-2.0..2.0f64, n * n),
            proptest::collection::vec(-2.0..2.0f64, n * m),
            proptest::collection::vec(-2.0..2.0f64, n * n),
        )
            .prop_map(move |(a, b, c)| {
                let a = DMatrix::from_vec(n, n, a);
                let b = DMatrix::from_vec(n, m, b);
                let c = DMatrix::from_vec(n, n, c);
                let q = c.transpose() * &c + DMatrix::identity(n, n) * 1e-2;
                (a, b, q)
            })
    })
}

proptest! {
    #![proptest_config(config(32))]

    #[test]
    fn random_stabilisable_systems((a, b, q) in random_system()) {
        let (n, m) = (a.nrows(), b.ncols());
        let g = &b * b.transpose();
        let mut h = DMatrix::zeros(2 * n, 2 * n);
        h.view_mut((0, 0), (n, n)).copy_from(&a);
        h.view_mut((0, n), (n, n)).copy_from(&(-&g));
        h.view_mut((n, 0), (n, n)).copy_from(&(-&q));
        h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
        let min_abs_re =
            h.complex_eigenvalues().iter().map(|z| z.re.abs()).fold(f64::INFINITY, f64::min);
        prop_assume!(min_abs_re > 1e-6);

        let sol = lqr(&a, &b, &q, &DMatrix::identity(m, m));
        prop_assert!(sol.is_ok(), "{sol:?}");
        let sol = sol.expect("checked");
        prop_assert!(sol.residual <= 1e-8, "residual {:e}", sol.residual);
        let prev = WORST_RESIDUAL.fetch_max(sol.residual.to_bits(), std::sync::atomic::Ordering::Relaxed);
        if sol.residual.to_bits() > prev {
            println!("random n = {n}, m = {m}: new worst residual {:e} ({} iterations)", sol.residual, sol.iterations);
        }
        let max_re = closed_loop_max_real(&a, &b, &sol);
        prop_assert!(max_re < 0.0, "closed loop max Re λ = {max_re}");
        prop_assert!(sol.x.clone().cholesky().is_some(), "X not positive definite");
    }
}
