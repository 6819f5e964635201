//! The notes' A5 nonlinear example (regression numbers) and the Fig B.1 refinement sequence
//! (App. B.3, notes A5–A7).

/// Named so that `cargo test -p tiltlab-contraction collocation` selects these tests.
mod collocation {
    use nalgebra::DVector;
    use tiltlab_collocation::CollocationError;
    use tiltlab_collocation::{
        BoxDomain, CollocatedMetric, CollocationProblem, CollocationSettings, RefinementParams,
        RefinementStatus, SineQuadraticMap, SolveRoute, Wendland, check_certificate,
        fig_b1::margin_table, fig_b1_setup, metric_ellipse, refine, run_fig_b1,
    };

    type R = Result<(), CollocationError>;

    fn a5(
        per_axis: usize,
        support: f64,
    ) -> Result<CollocatedMetric<SineQuadraticMap>, CollocationError> {
        let omega = BoxDomain::cube(2.0, 2)?;
        let problem = CollocationProblem::with_identity(Wendland::default_k3(2, support)?, 0.9)?;
        CollocatedMetric::build(
            SineQuadraticMap,
            problem,
            &omega.grid(per_axis)?,
            CollocationSettings::default(),
        )
    }

    /// Notes A5: f = (0.5x₁ + 0.2 sin x₂, 0.4x₂ + 0.1x₁²), ρ = 0.9, C = I, ψ_{5,3}, 7×7 grid on
    /// [−2, 2]², Y = 41×41. c = 0.6 fails (λ_min S = −0.02, λ_max F = +0.14), c = 0.3 passes
    /// (λ_min S ≈ 1.03, λ_max F ≈ −0.77). Our values (to 4 digits, identical to an independent
    /// NumPy transcription): −0.02058 / +0.1400 and 1.0333 / −0.7723; tolerance 5e-4.
    #[test]
    fn notes_a5_support_radius_regression() -> R {
        let samples = BoxDomain::cube(2.0, 2)?.grid(41)?;
        let narrow = a5(7, 1.0 / 0.6)?;
        let r = check_certificate(&narrow, &samples)?;
        assert!(!r.holds());
        assert!(
            (r.pd_margin - (-0.02058)).abs() < 5e-4,
            "pd {}",
            r.pd_margin
        );
        assert!(
            (r.contraction_margin - (-0.1400)).abs() < 5e-4,
            "contraction {}",
            r.contraction_margin
        );
        let wide = a5(7, 1.0 / 0.3)?;
        let r = check_certificate(&wide, &samples)?;
        assert!(r.holds());
        assert!((r.pd_margin - 1.0333).abs() < 5e-4, "pd {}", r.pd_margin);
        assert!(
            (r.contraction_margin - 0.7723).abs() < 5e-4,
            "contraction {}",
            r.contraction_margin
        );
        assert!(
            wide.residual_at_nodes()? < 1e-10,
            "notes: residual at the nodes ~1e-15"
        );
        // The worst locations are reported and lie in Ω.
        let omega = BoxDomain::cube(2.0, 2)?;
        assert!(omega.contains(&r.pd_worst_at) && omega.contains(&r.contraction_worst_at));
        Ok(())
    }

    /// The notes' default refinement (1 node per step, residual cost, stop on the certificate)
    /// repairs the failing c = 0.6 start.
    #[test]
    fn default_refinement_certifies_failing_start() -> R {
        let samples = BoxDomain::cube(2.0, 2)?.grid(41)?;
        let h0 = 4.0 / 6.0;
        let out = refine(
            a5(7, 1.0 / 0.6)?,
            &samples,
            &[],
            &RefinementParams::for_spacing(h0),
        )?;
        assert_eq!(out.status, RefinementStatus::Certified);
        let last = out.steps.last().map(|s| s.report.clone());
        assert!(last.is_some_and(|r| r.holds()));
        assert!(!out.steps[0].report.holds());
        assert!(
            out.steps.len() > 1 && out.steps.len() < 40,
            "{} steps",
            out.steps.len()
        );
        Ok(())
    }

    /// Fig B.1's sequence (our documented choice, see `fig_b1`): 5×5 start with R = 2 fails the
    /// certificate, 8 steps of 4 nodes follow; the last frame is certified with margins > 0.5 and
    /// a residual below half the initial one. Every frame carries 121 positive definite metrics
    /// once certified, and timings.
    #[test]
    fn fig_b1_sequence() -> R {
        let setup = fig_b1_setup()?;
        let out = run_fig_b1()?;
        assert_eq!(out.status, RefinementStatus::MaxSteps);
        assert_eq!(out.steps.len(), setup.params.max_steps + 1);
        let table = margin_table(&out.steps);
        for (i, (s, (n, pd, cm, res))) in out.steps.iter().zip(&table).enumerate() {
            eprintln!(
                "step {i}: N = {n}, pd_margin = {pd:.4}, contraction_margin = {cm:.4}, max residual = {res:.4}, solve {:?} ({:?}), eval {:?}",
                s.solve.duration, s.solve.route, s.eval_duration
            );
            assert_eq!(*n, 25 + 4 * i);
            assert_eq!(s.frame_metrics.len(), 121);
            assert_eq!(
                s.added_next.len(),
                if i + 1 < out.steps.len() { 4 } else { 0 }
            );
            if i > 0 {
                assert_eq!(s.solve.route, SolveRoute::Incremental);
            }
        }
        let first = &out.steps[0].report;
        let last = &out.steps[out.steps.len() - 1].report;
        assert!(first.pd_margin < 0.0, "the sparse start must fail visibly");
        assert!(last.pd_margin > 0.5 && last.contraction_margin > 0.5);
        assert!(last.max_residual < 0.5 * first.max_residual);
        for s in &out.steps[out.steps.len() - 1].frame_metrics {
            metric_ellipse(s, 0.1)?;
        }
        // The added nodes are the ones of the next step.
        for w in out.steps.windows(2) {
            let mut expect: Vec<DVector<f64>> = w[0].nodes.clone();
            expect.extend(w[0].added_next.iter().cloned());
            assert_eq!(w[1].nodes, expect);
        }
        Ok(())
    }
}
