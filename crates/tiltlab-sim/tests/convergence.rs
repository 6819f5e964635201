//! Observed order of convergence of the fixed-step methods on problems with known solutions.

mod common;

use common::fitted_order;
use tiltlab_sim::{Dopri5, Dopri5Settings, OdeSystem, Rk4, ode_fn};

/// y' = −2 t y, y(0) = 1, y(t) = exp(−t²).
fn gaussian() -> impl OdeSystem<1> {
    ode_fn(|t, x: &[f64; 1], dx| {
        dx[0] = -2.0 * t * x[0];
        Ok(())
    })
}

/// Rotation x' = ω J x (ω = 1.5), x(t) = (cos ωt, sin ωt) from (1, 0).
fn rotation() -> impl OdeSystem<2> {
    ode_fn(|_, x: &[f64; 2], dx| {
        dx[0] = -1.5 * x[1];
        dx[1] = 1.5 * x[0];
        Ok(())
    })
}

const T_END: f64 = 2.0;

fn rk4_errors<const N: usize>(
    sys: &impl OdeSystem<N>,
    x0: [f64; N],
    exact: [f64; N],
    hs: &[f64],
) -> Vec<f64> {
    hs.iter()
        .map(|&h| {
            let x = Rk4::new().integrate(sys, 0.0, &x0, T_END, h).expect("run");
            max_abs_diff(&x, &exact)
        })
        .collect()
}

/// DOPRI5 with fixed steps through `step_fixed` on the rotation (T_END / h is an integer here).
fn dopri5_fixed_errors(hs: &[f64]) -> Vec<f64> {
    let sys = rotation();
    let w = 1.5 * T_END;
    let exact = [w.cos(), w.sin()];
    hs.iter()
        .map(|&h| {
            let n = (T_END / h).round() as usize;
            let mut solver = Dopri5::<2>::default();
            let mut x = [1.0, 0.0];
            for k in 0..n {
                solver
                    .step_fixed(&sys, k as f64 * h, &mut x, h)
                    .expect("step");
            }
            max_abs_diff(&x, &exact)
        })
        .collect()
}

fn max_abs_diff<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

#[test]
fn rk4_has_order_four() {
    let hs = [0.1, 0.05, 0.025, 0.0125];
    let e_gauss = rk4_errors(&gaussian(), [1.0], [(-T_END * T_END).exp()], &hs);
    let w = 1.5 * T_END;
    let e_rot = rk4_errors(&rotation(), [1.0, 0.0], [w.cos(), w.sin()], &hs);
    let p_gauss = fitted_order(&hs, &e_gauss);
    let p_rot = fitted_order(&hs, &e_rot);
    println!("RK4 errors exp(-t^2): {e_gauss:?} -> order {p_gauss:.3}");
    println!("RK4 errors rotation:  {e_rot:?} -> order {p_rot:.3}");
    assert!((3.8..=4.2).contains(&p_gauss), "order {p_gauss}");
    assert!((3.8..=4.2).contains(&p_rot), "order {p_rot}");
}

#[test]
fn dopri5_fixed_step_has_order_five() {
    let hs = [0.2, 0.1, 0.05, 0.025];
    let errs = dopri5_fixed_errors(&hs);
    let p = fitted_order(&hs, &errs);
    println!("DOPRI5 fixed-step errors: {errs:?} -> order {p:.3}");
    assert!((4.7..=5.3).contains(&p), "order {p}");
}

#[test]
fn dopri5_pinned_step_settings_reproduce_order_five() {
    // h_min = h_max = h and a huge rtol turn the controller off: every step is accepted at h.
    let hs = [0.2, 0.1, 0.05, 0.025];
    let sys = rotation();
    let w = 1.5 * T_END;
    let exact = [w.cos(), w.sin()];
    let errs: Vec<f64> = hs
        .iter()
        .map(|&h| {
            let settings = Dopri5Settings {
                rtol: 1e12,
                atol: 1e12,
                h_init: Some(h),
                h_min: h,
                h_max: h,
                ..Default::default()
            };
            let sol = Dopri5::new(settings)
                .expect("settings")
                .integrate(&sys, 0.0, &[1.0, 0.0], T_END)
                .expect("run");
            assert_eq!(sol.info.rejected_steps, 0);
            assert_eq!(sol.info.accepted_steps, (T_END / h).round() as usize);
            max_abs_diff(&sol.x, &exact)
        })
        .collect();
    let p = fitted_order(&hs, &errs);
    println!("DOPRI5 pinned-step errors: {errs:?} -> order {p:.3}");
    assert!((4.7..=5.3).contains(&p), "order {p}");
    // Same arithmetic as step_fixed up to the accumulated step times.
    let fixed = dopri5_fixed_errors(&hs);
    for (a, b) in errs.iter().zip(&fixed) {
        assert!((a - b).abs() <= 1e-3 * b, "{a} vs {b}");
    }
}
