//! Kernel closed forms, the exact Stein solver, input validation and a property test of the
//! collocation conditions (App. B, notes A2–A5).

mod collocation_common;

/// Named so that `cargo test -p tiltlab-contraction collocation` selects these tests.
mod collocation {
    use crate::collocation_common::compare_matrices;
    use nalgebra::{DMatrix, DVector};
    use proptest::prelude::*;
    use tiltlab_collocation::CollocationError;
    use tiltlab_collocation::{
        BoxDomain, CollocatedMetric, CollocationProblem, CollocationSettings, DiscreteMap,
        LinearMap, RefinementParams, SineQuadraticMap, Wendland, check_certificate, metric_ellipse,
        refine, solve_stein,
    };

    type R = Result<(), CollocationError>;

    fn v2(a: f64, b: f64) -> DVector<f64> {
        DVector::from_column_slice(&[a, b])
    }

    // ---------------------------------------------------------------- kernel

    #[test]
    fn wendland_5_3_matches_closed_form() -> R {
        let w = Wendland::default_k3(2, 1.0)?;
        assert_eq!((w.l(), w.k()), (5, 3));
        assert!((w.native_space_order() - 4.5).abs() < 1e-15);
        for i in 0..=100 {
            let r = f64::from(i) / 100.0;
            let exact = (1.0 - r).powi(8) * (32.0 * r.powi(3) + 25.0 * r * r + 8.0 * r + 1.0);
            assert!((w.psi(r) - exact).abs() <= 1e-15, "r = {r}");
        }
        assert_eq!(w.psi(1.0), 0.0);
        assert_eq!(w.psi(1.5), 0.0);
        assert_eq!(w.psi(f64::NAN), 0.0);
        // φ scales with the support radius.
        let w3 = Wendland::default_k3(2, 3.0)?;
        assert!((w3.phi(1.5) - w.psi(0.5)).abs() < 1e-15);
        Ok(())
    }

    #[test]
    fn wendland_other_closed_forms() -> R {
        // ψ_{3,1} (n = 3, k = 1): (1−r)⁴(4r + 1); ψ_{4,2} (n = 2, k = 2): (1−r)⁶(35r² + 18r + 3)/3;
        // ψ_{2,0} (n = 2, k = 0): (1−r)².
        let w31 = Wendland::new(3, 1, 1.0)?;
        let w42 = Wendland::new(2, 2, 1.0)?;
        let w20 = Wendland::new(2, 0, 1.0)?;
        assert_eq!((w31.l(), w42.l(), w20.l()), (3, 4, 2));
        for i in 0..=20 {
            let r = f64::from(i) / 20.0;
            let e31 = (1.0 - r).powi(4) * (4.0 * r + 1.0);
            let e42 = (1.0 - r).powi(6) * (35.0 * r * r + 18.0 * r + 3.0) / 3.0;
            let e20 = (1.0 - r).powi(2);
            assert!((w31.psi(r) - e31).abs() < 1e-15);
            assert!((w42.psi(r) - e42).abs() < 1e-15);
            assert!((w20.psi(r) - e20).abs() < 1e-15);
        }
        Ok(())
    }

    #[test]
    fn wendland_derivative_matches_finite_differences() -> R {
        for k in 0..=3 {
            let w = Wendland::new(2, k, 1.0)?;
            for i in 1..20 {
                let r = f64::from(i) / 20.0;
                let h = 1e-6;
                let fd = (w.psi(r + h) - w.psi(r - h)) / (2.0 * h);
                assert!(
                    (w.dpsi(r) - fd).abs() <= 1e-7 * (1.0 + fd.abs()),
                    "k = {k}, r = {r}: {} vs {fd}",
                    w.dpsi(r)
                );
            }
            if k >= 1 {
                assert!(w.dpsi(0.0).abs() < 1e-14, "C^2 kernels have ψ'(0) = 0");
            }
            assert_eq!(w.dpsi(1.0), 0.0);
        }
        Ok(())
    }

    #[test]
    fn wendland_gram_is_positive_definite() -> R {
        // Distinct scattered points in the plane: the kernel matrix is strictly positive definite.
        let pts: Vec<[f64; 2]> = (0..40)
            .map(|i| {
                let t = f64::from(i);
                [
                    (t * 0.7548776662).fract() * 2.0,
                    (t * 0.5698402910).fract() * 2.0,
                ]
            })
            .collect();
        for k in 0..=3 {
            let w = Wendland::new(2, k, 1.2)?;
            let g = DMatrix::from_fn(pts.len(), pts.len(), |i, j| {
                w.phi(((pts[i][0] - pts[j][0]).powi(2) + (pts[i][1] - pts[j][1]).powi(2)).sqrt())
            });
            assert!(g.cholesky().is_some(), "k = {k}");
        }
        Ok(())
    }

    #[test]
    fn wendland_rejects_bad_parameters() {
        assert!(matches!(
            Wendland::new(0, 3, 1.0),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            Wendland::new(2, 4, 1.0),
            Err(CollocationError::BadParameter { .. })
        ));
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                Wendland::new(2, 3, r),
                Err(CollocationError::BadParameter { .. })
            ));
        }
    }

    // ---------------------------------------------------------------- Stein solver

    fn stein_series(a: &DMatrix<f64>, rho: f64, c: &DMatrix<f64>) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(a.nrows(), a.nrows());
        let mut ak = DMatrix::identity(a.nrows(), a.nrows());
        let mut w = 1.0;
        for _ in 0..400 {
            m += ak.transpose() * c * &ak * w;
            ak = a * ak;
            w /= rho * rho;
        }
        m
    }

    #[test]
    fn stein_solver_matches_series_and_residual() -> R {
        let rho = 0.9;
        let c = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
        let lin = LinearMap::example_2d();
        let m = solve_stein(lin.a(), rho, &c)?;
        let residual = lin.a().transpose() * &m * lin.a() - &m * (rho * rho) + &c * (rho * rho);
        assert!(residual.amax() < 1e-13, "residual {}", residual.amax());
        if let Err(e) = compare_matrices(&m, &stein_series(lin.a(), rho, &c), 1e-12, 1e-12) {
            panic!("{e}");
        }
        // 3-D, non-normal.
        let a3 = DMatrix::from_row_slice(3, 3, &[0.5, 0.3, 0.0, -0.2, 0.4, 0.6, 0.0, 0.1, -0.3]);
        let c3 = DMatrix::identity(3, 3);
        let m3 = solve_stein(&a3, 0.95, &c3)?;
        if let Err(e) = compare_matrices(&m3, &stein_series(&a3, 0.95, &c3), 1e-11, 1e-11) {
            panic!("{e}");
        }
        assert!((&m3 - m3.transpose()).amax() == 0.0);
        Ok(())
    }

    #[test]
    fn stein_solver_reports_singular_and_bad_input() {
        // λ₁λ₁ = 0.81 = ρ²: the Stein operator is singular.
        let a = DMatrix::from_row_slice(2, 2, &[0.9, 0.0, 0.0, 0.5]);
        let c = DMatrix::identity(2, 2);
        assert!(matches!(
            solve_stein(&a, 0.9, &c),
            Err(CollocationError::Singular { .. })
        ));
        let rect = DMatrix::zeros(2, 3);
        assert!(matches!(
            solve_stein(&rect, 0.9, &c),
            Err(CollocationError::Dimension { .. })
        ));
        let c3 = DMatrix::identity(3, 3);
        assert!(matches!(
            solve_stein(&a, 0.9, &c3),
            Err(CollocationError::Dimension { .. })
        ));
        let mut nan = a.clone();
        nan[(0, 1)] = f64::NAN;
        assert!(matches!(
            solve_stein(&nan, 0.9, &c),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            solve_stein(&a, -1.0, &c),
            Err(CollocationError::BadParameter { .. })
        ));
        let asym = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
        assert!(matches!(
            solve_stein(&a, 0.8, &asym),
            Err(CollocationError::BadParameter { .. })
        ));
    }

    // ---------------------------------------------------------------- input validation

    fn a5_problem(support: f64) -> Result<CollocationProblem, CollocationError> {
        CollocationProblem::with_identity(Wendland::default_k3(2, support)?, 0.9)
    }

    #[test]
    fn problem_rejects_bad_rho_and_c() -> R {
        let k = Wendland::default_k3(2, 2.0)?;
        for rho in [0.0, -0.5, 1.5, f64::NAN] {
            assert!(matches!(
                CollocationProblem::with_identity(k, rho),
                Err(CollocationError::BadParameter { .. })
            ));
        }
        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        assert!(matches!(
            CollocationProblem::new(k, 0.9, indefinite),
            Err(CollocationError::Singular { .. })
        ));
        let asym = DMatrix::from_row_slice(2, 2, &[1.0, 0.2, 0.0, 1.0]);
        assert!(matches!(
            CollocationProblem::new(k, 0.9, asym),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            CollocationProblem::new(k, 0.9, DMatrix::identity(3, 3)),
            Err(CollocationError::Dimension { .. })
        ));
        let mut nan = DMatrix::identity(2, 2);
        nan[(1, 1)] = f64::INFINITY;
        assert!(matches!(
            CollocationProblem::new(k, 0.9, nan),
            Err(CollocationError::BadParameter { .. })
        ));
        // ρ = 1 (the paper's presumed form) is allowed.
        CollocationProblem::with_identity(k, 1.0)?;
        Ok(())
    }

    /// A map that returns NaN on the right half-plane.
    struct NanMap;
    impl DiscreteMap for NanMap {
        fn dim(&self) -> usize {
            2
        }
        fn map(&self, x: &DVector<f64>) -> DVector<f64> {
            if x[0] > 0.0 {
                v2(f64::NAN, 0.0)
            } else {
                x * 0.5
            }
        }
        fn jacobian(&self, _x: &DVector<f64>) -> DMatrix<f64> {
            DMatrix::identity(2, 2) * 0.5
        }
    }

    /// A map whose Jacobian has the wrong size.
    struct BadJacobian;
    impl DiscreteMap for BadJacobian {
        fn dim(&self) -> usize {
            2
        }
        fn map(&self, x: &DVector<f64>) -> DVector<f64> {
            x * 0.5
        }
        fn jacobian(&self, _x: &DVector<f64>) -> DMatrix<f64> {
            DMatrix::identity(3, 3)
        }
    }

    #[test]
    fn build_rejects_degenerate_and_non_finite_input() -> R {
        let p = a5_problem(2.0)?;
        let s = CollocationSettings::default();
        let build =
            |nodes: &[DVector<f64>]| CollocatedMetric::build(SineQuadraticMap, p.clone(), nodes, s);
        assert!(matches!(
            build(&[]),
            Err(CollocationError::Dimension {
                expected: 1,
                got: 0,
                ..
            })
        ));
        assert!(matches!(
            build(&[v2(0.0, 1.0), v2(0.5, 0.5), v2(0.0, 1.0)]),
            Err(CollocationError::BadParameter { value, .. }) if value == 0.0
        ));
        assert!(matches!(
            build(&[v2(0.0, 1.0), v2(0.0, 1.0 + 1e-12)]),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            build(&[v2(0.0, f64::NAN)]),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            build(&[DVector::from_column_slice(&[1.0, 2.0, 3.0])]),
            Err(CollocationError::Dimension {
                expected: 2,
                got: 3,
                ..
            })
        ));
        // Map / problem dimension mismatch.
        let lin3 = LinearMap::new(DMatrix::identity(3, 3) * 0.5)?;
        assert!(matches!(
            CollocatedMetric::build(lin3, p.clone(), &[v2(0.0, 0.0)], s),
            Err(CollocationError::Dimension { .. })
        ));
        // Non-finite and wrong-size map values.
        assert!(matches!(
            CollocatedMetric::build(NanMap, p.clone(), &[v2(-1.0, 0.0), v2(1.0, 0.0)], s),
            Err(CollocationError::BadParameter { name: "f(x)", .. })
        ));
        assert!(matches!(
            CollocatedMetric::build(BadJacobian, p.clone(), &[v2(-1.0, 0.0)], s),
            Err(CollocationError::Dimension { what: "Df(x)", .. })
        ));
        // Invalid settings.
        let bad = CollocationSettings {
            pivot_rel_tol: f64::NAN,
            ..s
        };
        assert!(matches!(
            CollocatedMetric::build(SineQuadraticMap, p.clone(), &[v2(0.0, 0.0)], bad),
            Err(CollocationError::BadParameter { .. })
        ));
        Ok(())
    }

    #[test]
    fn nearly_dependent_nodes_are_singular_and_growth_is_atomic() -> R {
        let p = a5_problem(2.0)?;
        let omega = BoxDomain::cube(2.0, 2)?;
        let mut metric = CollocatedMetric::build(
            SineQuadraticMap,
            p,
            &omega.grid(4)?,
            CollocationSettings::default(),
        )?;
        let beta = metric.coefficients().to_vec();
        let n0 = metric.n_points();
        // Exact duplicate of an existing node: BadParameter, state unchanged.
        let dup = metric.nodes()[3].clone();
        assert!(matches!(
            metric.grow(std::slice::from_ref(&dup)),
            Err(CollocationError::BadParameter { .. })
        ));
        // Above the duplicate tolerance but numerically dependent (1e-8 × support): Singular.
        let near = &dup + v2(2e-8, 0.0);
        assert!(matches!(
            metric.grow(std::slice::from_ref(&near)),
            Err(CollocationError::Singular { .. })
        ));
        assert!(matches!(
            metric.grow_by_rebuild(&[near]),
            Err(CollocationError::Singular { .. })
        ));
        assert_eq!(metric.n_points(), n0);
        assert_eq!(metric.coefficients(), beta.as_slice());
        // Growing by nothing is a no-op.
        metric.grow(&[])?;
        assert_eq!(metric.coefficients(), beta.as_slice());
        Ok(())
    }

    #[test]
    fn single_and_collinear_node_sets_work() -> R {
        let p = a5_problem(2.0)?;
        let s = CollocationSettings::default();
        let one = CollocatedMetric::build(SineQuadraticMap, p.clone(), &[v2(0.3, -0.4)], s)?;
        assert_eq!(one.n_unknowns(), 3);
        assert!(one.residual_at_nodes()? < 1e-12);
        let line: Vec<_> = (0..9)
            .map(|i| v2(-2.0 + 0.5 * f64::from(i), 0.25))
            .collect();
        let col = CollocatedMetric::build(SineQuadraticMap, p, &line, s)?;
        assert!(col.residual_at_nodes()? < 1e-10);
        // The fixed point itself (f(0) = 0) is an admissible node.
        let p2 = a5_problem(2.0)?;
        let fixed =
            CollocatedMetric::build(SineQuadraticMap, p2, &[v2(0.0, 0.0), v2(1.0, 0.0)], s)?;
        assert!(fixed.residual_at_nodes()? < 1e-12);
        Ok(())
    }

    #[test]
    fn evaluation_rejects_bad_points_and_empty_samples() -> R {
        let p = a5_problem(2.0)?;
        let omega = BoxDomain::cube(2.0, 2)?;
        let metric = CollocatedMetric::build(
            SineQuadraticMap,
            p,
            &omega.grid(3)?,
            CollocationSettings::default(),
        )?;
        assert!(matches!(
            metric.metric(&v2(f64::NAN, 0.0)),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            metric.metric(&DVector::zeros(3)),
            Err(CollocationError::Dimension { .. })
        ));
        assert!(matches!(
            check_certificate(&metric, &[]),
            Err(CollocationError::Dimension { .. })
        ));
        assert!(matches!(
            check_certificate(&metric, &[v2(0.0, f64::INFINITY)]),
            Err(CollocationError::BadParameter { .. })
        ));
        let bad = RefinementParams {
            points_per_step: 0,
            ..RefinementParams::for_spacing(1.0)
        };
        assert!(matches!(
            refine(metric.clone(), &omega.grid(5)?, &[], &bad),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            refine(metric, &[], &[], &RefinementParams::for_spacing(1.0)),
            Err(CollocationError::Dimension { .. })
        ));
        Ok(())
    }

    #[test]
    fn grid_and_box_validation() -> R {
        let omega = BoxDomain::new(vec![-1.0, 0.0], vec![1.0, 2.0])?;
        let g = omega.grid(3)?;
        assert_eq!(g.len(), 9);
        assert_eq!(g[0], v2(-1.0, 0.0));
        assert_eq!(g[1], v2(-1.0, 1.0));
        assert_eq!(g[8], v2(1.0, 2.0));
        assert!(g.iter().all(|x| omega.contains(x)));
        assert!(matches!(
            omega.grid(1),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            BoxDomain::new(vec![0.0], vec![0.0]),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            BoxDomain::new(vec![0.0, f64::NAN], vec![1.0, 1.0]),
            Err(CollocationError::BadParameter { .. })
        ));
        assert!(matches!(
            BoxDomain::new(vec![], vec![]),
            Err(CollocationError::Dimension { .. })
        ));
        assert!(matches!(
            BoxDomain::cube(1.0, 8)?.grid(1000),
            Err(CollocationError::BadParameter { .. })
        ));
        Ok(())
    }

    #[test]
    fn ellipse_geometry() -> R {
        let e = metric_ellipse(&DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 4.0]), 1.0)?;
        assert!((e.semi_axes[0] - 1.0).abs() < 1e-15 && (e.semi_axes[1] - 0.5).abs() < 1e-15);
        assert!(e.angle.abs() < 1e-15);
        // Rotate by 30°: S = R diag(1, 4) Rᵀ has its major axis (λ = 1) at 30°.
        let t = 30f64.to_radians();
        let rot = DMatrix::from_row_slice(2, 2, &[t.cos(), -t.sin(), t.sin(), t.cos()]);
        let s = &rot * DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 4.0]) * rot.transpose();
        let e = metric_ellipse(&s, 2.0)?;
        assert!((e.semi_axes[0] - 2.0).abs() < 1e-12 && (e.semi_axes[1] - 1.0).abs() < 1e-12);
        assert!((e.angle - t).abs() < 1e-12, "angle {}", e.angle);
        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        assert!(matches!(
            metric_ellipse(&indefinite, 1.0),
            Err(CollocationError::Singular { .. })
        ));
        assert!(matches!(
            metric_ellipse(&DMatrix::identity(3, 3), 1.0),
            Err(CollocationError::Dimension { .. })
        ));
        assert!(matches!(
            metric_ellipse(&DMatrix::identity(2, 2), 0.0),
            Err(CollocationError::BadParameter { .. })
        ));
        Ok(())
    }

    // ---------------------------------------------------------------- property test

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// The collocated S reproduces its conditions: L_ρ(S)(x_j) = −ρ²C at every node, and the
        /// Gram matrix is symmetric, for scattered node sets, rates and support radii.
        #[test]
        fn collocation_reproduces_its_conditions(
            raw in prop::collection::vec((-2.0f64..2.0, -2.0f64..2.0), 3..14),
            rho in 0.5f64..1.0,
            support in 1.5f64..4.0,
        ) {
            // Keep nodes 0.2 apart (conditioning), as the refinement's δ_min does.
            let mut nodes: Vec<DVector<f64>> = Vec::new();
            for (a, b) in raw {
                let x = v2(a, b);
                if nodes.iter().all(|y| (y - &x).norm() >= 0.2) {
                    nodes.push(x);
                }
            }
            let kernel = Wendland::default_k3(2, support).map_err(|e| TestCaseError::fail(e.to_string()))?;
            let problem = CollocationProblem::with_identity(kernel, rho).map_err(|e| TestCaseError::fail(e.to_string()))?;
            let metric = CollocatedMetric::build(SineQuadraticMap, problem, &nodes, CollocationSettings::default())
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            let res = metric.residual_at_nodes().map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert!(res < 1e-9, "residual at nodes {res}");
            let g = metric.gram_matrix();
            prop_assert!((&g - g.transpose()).amax() <= 1e-14 * g.amax());
        }
    }
}
