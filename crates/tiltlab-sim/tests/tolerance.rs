//! The adaptive DOPRI5 run meets its requested tolerance, and its cost scales like
//! rtol^(−1/5).

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use tiltlab_sim::{Dopri5, Dopri5Settings, ode_fn};

mod common;

/// y' = y², y(0) = 1, y(t) = 1/(1 − t): nonlinear, with a blow-up at t = 1.
fn riccati_scalar() -> impl tiltlab_sim::OdeSystem<1> {
    ode_fn(|_, x: &[f64; 1], dx| {
        dx[0] = x[0] * x[0];
        Ok(())
    })
}

/// Absolute tolerance kept far below rtol·|y| so that the relative tolerance is what is tested.
const ATOL: f64 = 1e-14;

const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/tolerance.txt"
);

#[test]
fn adaptive_error_tracks_rtol_and_steps_scale_like_rtol_to_minus_one_fifth() {
    let sys = riccati_scalar();
    let t_end = 0.9;
    let exact = 1.0 / (1.0 - t_end);
    let rtols = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
    let mut steps = Vec::new();
    println!("rtol      rel. error   error/rtol  accepted rejected rhs_evals");
    for &rtol in &rtols {
        let settings = Dopri5Settings {
            rtol,
            atol: ATOL,
            ..Default::default()
        };
        let sol = Dopri5::new(settings)
            .expect("settings")
            .integrate(&sys, 0.0, &[1.0], t_end)
            .expect("run");
        assert_eq!(sol.t, t_end);
        let rel = (sol.x[0] - exact).abs() / exact;
        println!(
            "{rtol:.0e}  {rel:.3e}    {:.3}       {:>4}     {:>4}     {:>5}",
            rel / rtol,
            sol.info.accepted_steps,
            sol.info.rejected_steps,
            sol.info.rhs_evals
        );
        assert!(rel <= 10.0 * rtol, "rtol {rtol}: relative error {rel}");
        steps.push(sol.info.accepted_steps as f64);
    }
    // slope of log(steps) vs log(rtol) ≈ −1/5.
    let slope = common::fitted_order(&rtols, &steps);
    println!("steps ~ rtol^{slope:.3}");
    assert!((-0.25..=-0.15).contains(&slope), "slope {slope}");
}

#[test]
fn output_times_are_hit_exactly_and_agree_with_single_runs() {
    let sys = riccati_scalar();
    let times = [0.1, 0.25, 0.25, 0.5, 0.8, 0.9];
    let settings = Dopri5Settings {
        rtol: 1e-9,
        atol: ATOL,
        ..Default::default()
    };
    let mut solver = Dopri5::new(settings).expect("settings");
    let mut seen = Vec::new();
    let sol = solver
        .integrate_to_times(&sys, 0.0, &[1.0], &times, |t, x| seen.push((t, x[0])))
        .expect("run");
    assert_eq!(sol.t, 0.9);
    assert_eq!(seen.len(), times.len());
    for ((t, y), &t_req) in seen.iter().zip(&times) {
        assert_eq!(*t, t_req);
        let exact = 1.0 / (1.0 - t);
        assert!(
            (y - exact).abs() <= 10.0 * 1e-9 * exact,
            "t = {t}: {y} vs {exact}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..ProptestConfig::default()
    })]

    /// y' = a y from y0 over [0, T]: the relative error stays within 10 rtol.
    #[test]
    fn linear_scalar_meets_tolerance(
        a in -3.0f64..1.0,
        y0 in 0.1f64..5.0,
        sign in prop::bool::ANY,
        t_end in 0.1f64..3.0,
        rtol_exp in 4i32..11,
    ) {
        let y0 = if sign { y0 } else { -y0 };
        let rtol = 10f64.powi(-rtol_exp);
        let sys = ode_fn(move |_, x: &[f64; 1], dx| {
            dx[0] = a * x[0];
            Ok(())
        });
        let settings = Dopri5Settings { rtol, atol: ATOL, ..Default::default() };
        let sol = Dopri5::new(settings).expect("settings").integrate(&sys, 0.0, &[y0], t_end);
        prop_assert!(sol.is_ok(), "{sol:?}");
        let sol = sol.expect("checked");
        let exact = y0 * (a * t_end).exp();
        prop_assert!((sol.x[0] - exact).abs() <= 10.0 * rtol * exact.abs() + 10.0 * ATOL,
            "{} vs {exact}", sol.x[0]);
    }
}
