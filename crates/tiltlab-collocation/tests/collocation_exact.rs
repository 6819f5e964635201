//! Exactness checks: a linear map's collocated metric against the exact Stein solution, and the
//! grown (bordered Cholesky) system against a full rebuild (App. B.3, notes A6–A7).

mod collocation_common;

/// Named so that `cargo test -p tiltlab-contraction collocation` selects these tests.
mod collocation {
    use crate::collocation_common::compare_matrices;
    use nalgebra::{DMatrix, DVector};
    use tiltlab_collocation::CollocationError;
    use tiltlab_collocation::{
        BoxDomain, CollocatedMetric, CollocationProblem, CollocationSettings, LinearMap,
        RefinementParams, SineQuadraticMap, SolveRoute, Wendland, check_certificate,
        check_metric_fn, refine,
    };

    type R = Result<(), CollocationError>;

    const RHO: f64 = 0.9;

    fn v2(a: f64, b: f64) -> DVector<f64> {
        DVector::from_column_slice(&[a, b])
    }

    /// max over `samples` of ‖S(y) − M*‖_max / ‖M*‖_max.
    fn rel_error(
        metric: &CollocatedMetric<LinearMap>,
        exact: &DMatrix<f64>,
        samples: &[DVector<f64>],
    ) -> Result<f64, CollocationError> {
        let mut worst = 0.0_f64;
        for y in samples {
            worst = worst.max((metric.metric(y)? - exact).amax());
        }
        Ok(worst / exact.amax())
    }

    fn linear_metric(
        per_axis: usize,
        support: f64,
    ) -> Result<CollocatedMetric<LinearMap>, CollocationError> {
        let omega = BoxDomain::cube(2.0, 2)?;
        let problem = CollocationProblem::with_identity(Wendland::default_k3(2, support)?, RHO)?;
        CollocatedMetric::build(
            LinearMap::example_2d(),
            problem,
            &omega.grid(per_axis)?,
            CollocationSettings::default(),
        )
    }

    /// Collocation reproduces the exact constant metric of x⁺ = A x: with ψ_{5,3}, support radius
    /// R = 10 and the 9×9 grid on [−2, 2]², max_Ω |S − M*| / max|M*| < 1e-3 (measured 5.6e-4) and
    /// < 2e-4 on [−1, 1]² (measured 6.4e-5).
    #[test]
    fn linear_map_reproduces_exact_stein_metric() -> R {
        let lin = LinearMap::example_2d();
        let c = DMatrix::identity(2, 2);
        let exact = lin.exact_metric(RHO, &c)?;
        let metric = linear_metric(9, 10.0)?;
        let omega = BoxDomain::cube(2.0, 2)?;
        let inner = BoxDomain::cube(1.0, 2)?;
        let err = rel_error(&metric, &exact, &omega.grid(21)?)?;
        let err_inner = rel_error(&metric, &exact, &inner.grid(11)?)?;
        assert!(err < 1e-3, "relative error on [-2,2]^2: {err:.3e}");
        assert!(
            err_inner < 2e-4,
            "relative error on [-1,1]^2: {err_inner:.3e}"
        );
        assert!(metric.residual_at_nodes()? < 1e-10);
        // The collocated metric is a certificate, close to the exact margins
        // (λ_min M* and ρ²λ_min C = 0.81).
        let report = check_certificate(&metric, &omega.grid(21)?)?;
        let exact_report = check_metric_fn(&lin, RHO, &c, |_| exact.clone(), &omega.grid(21)?)?;
        assert!(report.holds());
        let lmin_exact = exact.clone().symmetric_eigenvalues().min();
        assert!((exact_report.pd_margin - lmin_exact).abs() < 1e-12);
        assert!((exact_report.contraction_margin - RHO * RHO).abs() < 1e-12);
        assert!(exact_report.max_residual < 1e-12);
        assert!((report.pd_margin - lmin_exact).abs() < 1e-3 * exact.amax());
        assert!((report.contraction_margin - RHO * RHO).abs() < 1e-2);
        Ok(())
    }

    /// With the kernel fixed, the error decreases as the grid is refined (5×5 → 7×7 → 9×9; measured
    /// 6.2e-3, 1.6e-3, 5.6e-4).
    #[test]
    fn linear_map_error_decreases_with_refinement() -> R {
        let exact = LinearMap::example_2d().exact_metric(RHO, &DMatrix::identity(2, 2))?;
        let samples = BoxDomain::cube(2.0, 2)?.grid(21)?;
        let errs: Vec<f64> = [5, 7, 9]
            .iter()
            .map(|&k| rel_error(&linear_metric(k, 10.0)?, &exact, &samples))
            .collect::<Result<_, _>>()?;
        assert!(
            errs[0] > 2.0 * errs[1] && errs[1] > 2.0 * errs[2],
            "errors {errs:?}"
        );
        Ok(())
    }

    fn a5_metric(
        per_axis: usize,
        support: f64,
    ) -> Result<CollocatedMetric<SineQuadraticMap>, CollocationError> {
        let omega = BoxDomain::cube(2.0, 2)?;
        let problem = CollocationProblem::with_identity(Wendland::default_k3(2, support)?, RHO)?;
        CollocatedMetric::build(
            SineQuadraticMap,
            problem,
            &omega.grid(per_axis)?,
            CollocationSettings::default(),
        )
    }

    fn assert_same_metric<F, G>(
        a: &CollocatedMetric<F>,
        b: &CollocatedMetric<G>,
        samples: &[DVector<f64>],
        rtol: f64,
    ) -> R
    where
        F: tiltlab_collocation::DiscreteMap,
        G: tiltlab_collocation::DiscreteMap,
    {
        let scale = a.coefficients().iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert_eq!(a.n_unknowns(), b.n_unknowns());
        for (i, (x, y)) in a.coefficients().iter().zip(b.coefficients()).enumerate() {
            assert!(
                (x - y).abs() <= rtol * scale,
                "beta[{i}]: {x} vs {y} (scale {scale})"
            );
        }
        for y in samples {
            let (sa, sb) = (a.metric(y)?, b.metric(y)?);
            if let Err(e) = compare_matrices(&sa, &sb, rtol * sa.amax(), 0.0) {
                panic!("S at {y:?}: {e}");
            }
        }
        Ok(())
    }

    /// The grown system's solution equals a full rebuild's: three bordered updates (4, 1 and 7
    /// nodes, the last one exceeding the reserved capacity) against building on all nodes at once.
    /// Tolerance: coefficients and S agree to 1e-10 relative (cond(A) ≈ 1e2 here).
    #[test]
    fn grown_system_equals_full_rebuild() -> R {
        let mut grown = a5_metric(5, 2.5)?;
        grown.reserve(5)?;
        let batches = [
            vec![v2(0.5, 0.5), v2(-0.5, 0.5), v2(0.5, -1.5), v2(-1.5, -0.5)],
            vec![v2(1.5, 1.5)],
            (0..7)
                .map(|i| v2(-1.75 + 0.5 * f64::from(i), 1.75 - 0.3 * f64::from(i)))
                .collect(),
        ];
        let mut all = grown.nodes();
        for batch in &batches {
            let info = grown.grow(batch)?;
            assert_eq!(info.route, SolveRoute::Incremental);
            assert_eq!(info.n_added, batch.len());
            all.extend(batch.iter().cloned());
        }
        assert_eq!(grown.nodes(), all);
        let rebuilt = CollocatedMetric::build(
            SineQuadraticMap,
            grown.problem().clone(),
            &all,
            CollocationSettings::default(),
        )?;
        let samples = BoxDomain::cube(2.0, 2)?.grid(17)?;
        assert_same_metric(&grown, &rebuilt, &samples, 1e-10)?;
        assert!(grown.residual_at_nodes()? < 1e-10);
        // The full-rebuild route of the same growth gives the same answer too.
        let mut by_rebuild = a5_metric(5, 2.5)?;
        for batch in &batches {
            let info = by_rebuild.grow_by_rebuild(batch)?;
            assert_eq!(info.route, SolveRoute::FullRebuild);
        }
        assert_same_metric(&grown, &by_rebuild, &samples, 1e-10)?;
        Ok(())
    }

    /// The same check on a wider support (denser, worse-conditioned Gram matrix, cond ≈ 1e5) and a
    /// system large enough for the parallel assembly/factor paths (≥ 384 unknowns):
    /// agreement to 1e-8 relative.
    #[test]
    fn grown_system_equals_full_rebuild_large_support() -> R {
        let mut grown = a5_metric(12, 3.0)?; // 144 nodes, 432 unknowns
        let new: Vec<_> = (0..10)
            .map(|i| v2(-1.9 + 0.37 * f64::from(i), -1.85 + 0.33 * f64::from(i)))
            .collect();
        grown.grow(&new[..6])?;
        grown.grow(&new[6..])?;
        let rebuilt = CollocatedMetric::build(
            SineQuadraticMap,
            grown.problem().clone(),
            &grown.nodes(),
            CollocationSettings::default(),
        )?;
        let samples = BoxDomain::cube(2.0, 2)?.grid(9)?;
        assert_same_metric(&grown, &rebuilt, &samples, 1e-8)
    }

    /// Refinement by the incremental route and by the full-rebuild route picks the same nodes and
    /// ends with the same metric (1e-9 relative).
    #[test]
    fn refinement_routes_agree() -> R {
        let omega = BoxDomain::cube(2.0, 2)?;
        let samples = omega.grid(21)?;
        let mut params = RefinementParams::for_spacing(1.0);
        params.points_per_step = 3;
        params.max_steps = 4;
        params.stop_when_certified = false;
        params.residual_tol = 0.0;
        let inc = refine(a5_metric(5, 2.0)?, &samples, &[], &params)?;
        params.route = SolveRoute::FullRebuild;
        let full = refine(a5_metric(5, 2.0)?, &samples, &[], &params)?;
        assert_eq!(inc.steps.len(), full.steps.len());
        for (a, b) in inc.steps.iter().zip(&full.steps) {
            assert_eq!(a.nodes, b.nodes, "step {}", a.step);
        }
        assert_eq!(inc.metric.n_points(), 25 + 3 * 4);
        assert!(
            inc.steps[1..]
                .iter()
                .all(|s| s.solve.route == SolveRoute::Incremental)
        );
        assert!(
            full.steps
                .iter()
                .all(|s| s.solve.route == SolveRoute::FullRebuild)
        );
        assert_same_metric(&inc.metric, &full.metric, &samples, 1e-9)
    }
}
