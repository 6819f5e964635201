//! Failures are values: every way a run can fail returns a `StepFailure` with its data.

use tiltlab_sim::{Dopri5, Dopri5Settings, RhsError, Rk4, StepFailure, ode_fn};

#[test]
fn nan_derivative_is_non_finite_at_its_time() {
    // NaN from t = 0.5 on; RK4 with h = 0.25 first evaluates there as k₄ of the step at 0.25.
    let sys = ode_fn(|t, x: &[f64; 1], dx| {
        dx[0] = if t >= 0.5 { f64::NAN } else { -x[0] };
        Ok(())
    });
    let r = Rk4::new().integrate(&sys, 0.0, &[1.0], 1.0, 0.25);
    assert_eq!(r, Err(StepFailure::NonFinite { t: 0.5 }));

    let r = Dopri5::<1>::default().integrate(&sys, 0.0, &[1.0], 1.0);
    match r {
        Err(StepFailure::NonFinite { t }) => assert!((0.5..1.0).contains(&t), "t = {t}"),
        other => panic!("expected NonFinite, got {other:?}"),
    }

    // NaN everywhere: fails on the first evaluation, at t0.
    let always = ode_fn(|_, _: &[f64; 1], dx| {
        dx[0] = f64::NAN;
        Ok(())
    });
    assert_eq!(
        Dopri5::<1>::default().integrate(&always, 0.25, &[1.0], 1.0),
        Err(StepFailure::NonFinite { t: 0.25 })
    );
}

#[test]
fn rhs_error_is_reported_with_its_time_and_reason() {
    // y' = y leaves the "domain" y ≤ 2 at t = ln 2.
    let sys = ode_fn(|_, x: &[f64; 1], dx| {
        if x[0] > 2.0 {
            return Err(RhsError::Domain { what: "y <= 2" });
        }
        dx[0] = x[0];
        Ok(())
    });
    let ln2 = std::f64::consts::LN_2;
    let mut last_good = (0.0, 0.0);
    let r = Dopri5::<1>::default()
        .integrate_with_observer(&sys, 0.0, &[1.0], 2.0, |t, x| last_good = (t, x[0]));
    match r {
        Err(StepFailure::Rhs { t, source }) => {
            assert_eq!(source, RhsError::Domain { what: "y <= 2" });
            assert!((t - ln2).abs() < 0.2, "t = {t}");
            assert!(last_good.0 <= t && last_good.1 <= 2.0, "{last_good:?}");
        }
        other => panic!("expected Rhs, got {other:?}"),
    }
    // A failed RK4 step leaves the state untouched.
    let mut x = [1.9];
    let r = Rk4::new().step(&sys, 0.0, &mut x, 0.5);
    assert!(matches!(r, Err(StepFailure::Rhs { .. })), "{r:?}");
    assert_eq!(x, [1.9]);
}

#[test]
fn blow_up_is_step_too_small_near_the_singularity() {
    // y' = y², y(0) = 1 → 1/(1 − t) blows up at t = 1.
    let sys = ode_fn(|_, x: &[f64; 1], dx| {
        dx[0] = x[0] * x[0];
        Ok(())
    });
    let r = Dopri5::<1>::default().integrate(&sys, 0.0, &[1.0], 1.5);
    println!("blow-up: {r:?}");
    match r {
        Err(StepFailure::StepTooSmall { t, h }) => {
            assert!((t - 1.0).abs() < 1e-6, "t = {t}");
            assert!(h > 0.0 && h < 1e-6, "h = {h}");
        }
        Err(StepFailure::NonFinite { t }) => assert!((t - 1.0).abs() < 1e-6, "t = {t}"),
        other => panic!("expected StepTooSmall or NonFinite, got {other:?}"),
    }
    // With a floor on h, the controller gives up earlier, at h_min.
    let settings = Dopri5Settings {
        h_min: 1e-4,
        ..Default::default()
    };
    let r = Dopri5::new(settings)
        .expect("settings")
        .integrate(&sys, 0.0, &[1.0], 1.5);
    match r {
        Err(StepFailure::StepTooSmall { t, h }) => {
            assert!(h < 1e-4 && (t - 1.0).abs() < 1e-2, "t = {t}, h = {h}");
        }
        other => panic!("expected StepTooSmall, got {other:?}"),
    }
}

#[test]
fn step_budget_is_max_steps() {
    let sys = ode_fn(|t, _: &[f64; 1], dx| {
        dx[0] = (50.0 * t).cos();
        Ok(())
    });
    let settings = Dopri5Settings {
        max_steps: 5,
        ..Default::default()
    };
    let r = Dopri5::new(settings)
        .expect("settings")
        .integrate(&sys, 0.0, &[0.0], 10.0);
    match r {
        Err(StepFailure::MaxSteps { t, steps }) => assert!(steps == 5 && t < 10.0, "t = {t}"),
        other => panic!("expected MaxSteps, got {other:?}"),
    }
}

#[test]
fn bad_inputs_are_bad_input() {
    let sys = ode_fn(|_, x: &[f64; 1], dx| {
        dx[0] = -x[0];
        Ok(())
    });
    let is_bad = |r: Result<[f64; 1], StepFailure>| matches!(r, Err(StepFailure::BadInput { .. }));
    let mut rk4 = Rk4::new();
    assert!(is_bad(rk4.integrate(&sys, 0.0, &[1.0], f64::NAN, 0.1)));
    assert!(is_bad(rk4.integrate(&sys, f64::INFINITY, &[1.0], 1.0, 0.1)));
    assert!(is_bad(rk4.integrate(&sys, 1.0, &[1.0], 0.0, 0.1)));
    assert!(is_bad(rk4.integrate(&sys, 0.0, &[1.0], 1.0, 0.0)));
    assert!(is_bad(rk4.integrate(&sys, 0.0, &[1.0], 1.0, -0.1)));
    assert!(is_bad(rk4.integrate(&sys, 0.0, &[1.0], 1.0, f64::NAN)));
    assert!(is_bad(rk4.integrate(&sys, 0.0, &[f64::NAN], 1.0, 0.1)));
    assert!(is_bad(rk4.integrate(&sys, 0.0, &[1.0], 1e300, 1e-300)));
    let mut x = [1.0];
    assert!(matches!(
        rk4.step(&sys, 0.0, &mut x, -1.0),
        Err(StepFailure::BadInput { field: "h", .. })
    ));

    let mut dopri = Dopri5::<1>::default();
    let is_bad_d = |r: Result<_, StepFailure>| matches!(r, Err(StepFailure::BadInput { .. }));
    assert!(is_bad_d(dopri.integrate(&sys, 0.0, &[1.0], f64::NAN)));
    assert!(is_bad_d(dopri.integrate(&sys, 1.0, &[1.0], 0.0)));
    assert!(is_bad_d(dopri.integrate(&sys, 0.0, &[f64::INFINITY], 1.0)));
    assert!(is_bad_d(dopri.integrate_to_times(
        &sys,
        0.0,
        &[1.0],
        &[0.5, 0.2],
        |_, _| {}
    )));
    assert!(is_bad_d(dopri.integrate_to_times(
        &sys,
        0.0,
        &[1.0],
        &[-0.1],
        |_, _| {}
    )));
    assert!(matches!(
        dopri.step_fixed(&sys, 0.0, &mut x, 0.0),
        Err(StepFailure::BadInput { field: "h", .. })
    ));
    // An empty span is not an error: the initial state comes back.
    let sol = dopri.integrate(&sys, 1.0, &[3.0], 1.0).expect("empty span");
    assert_eq!((sol.t, sol.x, sol.info.accepted_steps), (1.0, [3.0], 0));
    assert_eq!(rk4.integrate(&sys, 1.0, &[3.0], 1.0, 0.1), Ok([3.0]));
}
