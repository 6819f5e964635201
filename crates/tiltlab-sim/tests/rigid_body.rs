//! The torque-free tumbling rigid body of tiltlab-model (quaternion form (1.17)): invariants
//! conserved by DOPRI5, determinism, and the timing of the docs/dependencies.md reference runs.

mod common;

use common::{FreeRigidBody, quat_norm, tumbling_inertia, tumbling_state};
use tiltlab_sim::{Dopri5, Dopri5Settings, Rk4};

const T_END: f64 = 10.0;

fn tight() -> Dopri5Settings {
    Dopri5Settings {
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    }
}

#[test]
fn dopri5_conserves_energy_momentum_and_unit_quaternion() {
    let sys = FreeRigidBody::ch4_with_inertia(tumbling_inertia());
    let x0 = tumbling_state();
    let e0 = sys.energy(&x0);
    let l0 = sys.momentum_norm(&x0);
    let lw0 = sys.momentum_world(&x0);
    let (mut de, mut dl, mut dlw, mut dq) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut w_change = 0.0f64;
    let sol = Dopri5::new(tight())
        .expect("settings")
        .integrate_with_observer(&sys, 0.0, &x0, T_END, |_, x| {
            de = de.max((sys.energy(x) - e0).abs() / e0);
            dl = dl.max((sys.momentum_norm(x) - l0).abs() / l0);
            dlw = dlw.max((sys.momentum_world(x) - lw0).norm() / l0);
            dq = dq.max((quat_norm(x) - 1.0).abs());
            let dw = (10..13).map(|i| (x[i] - x0[i]).powi(2)).sum::<f64>().sqrt();
            w_change = w_change.max(dw);
        })
        .expect("run");
    println!(
        "rtol 1e-10: {:?}\nmax rel. drift: energy {de:.2e}, |Jω| {dl:.2e}, world L {dlw:.2e}; \
         max ||q| − 1| {dq:.2e}",
        sol.info
    );
    // Tumbling really happens: ω moves far from its start during the run.
    println!("max |ω(t) − ω(0)| = {w_change:.3} rad/s");
    assert!(w_change > 0.5, "not tumbling: max |Δω| = {w_change}");
    // Gravity is cancelled: the body stays at the origin.
    assert!(
        sol.x[..6].iter().all(|v| v.abs() < 1e-9),
        "{:?}",
        &sol.x[..6]
    );
    // rtol 1e-10 over a few hundred steps: drift ~1e-9 at most.
    const CONSERVATION_TOL: f64 = 1e-8;
    assert!(de < CONSERVATION_TOL, "energy drift {de}");
    assert!(dl < CONSERVATION_TOL, "momentum drift {dl}");
    assert!(dlw < CONSERVATION_TOL, "world momentum drift {dlw}");
    assert!(dq < CONSERVATION_TOL, "quaternion norm drift {dq}");
}

#[test]
fn same_run_twice_is_bit_identical() {
    let sys = FreeRigidBody::ch4_with_inertia(tumbling_inertia());
    let x0 = tumbling_state();
    let bits = |x: &[f64; 13]| x.map(f64::to_bits);
    let mut solver = Dopri5::new(tight()).expect("settings");
    let a = solver.integrate(&sys, 0.0, &x0, T_END).expect("run");
    // The same solver reused, and a fresh one.
    let b = solver.integrate(&sys, 0.0, &x0, T_END).expect("run");
    let c = Dopri5::new(tight())
        .expect("settings")
        .integrate(&sys, 0.0, &x0, T_END)
        .expect("run");
    assert_eq!(bits(&a.x), bits(&b.x));
    assert_eq!(bits(&a.x), bits(&c.x));
    assert_eq!(a.info, b.info);
    assert_eq!(a.info, c.info);
    let r1 = Rk4::new()
        .integrate(&sys, 0.0, &x0, 1.0, 1e-3)
        .expect("run");
    let r2 = Rk4::new()
        .integrate(&sys, 0.0, &x0, 1.0, 1e-3)
        .expect("run");
    assert_eq!(bits(&r1), bits(&r2));
}

#[test]
fn rk4_and_dopri5_agree_on_the_tumble() {
    let sys = FreeRigidBody::ch4_with_inertia(tumbling_inertia());
    let x0 = tumbling_state();
    let reference = Dopri5::new(tight())
        .expect("settings")
        .integrate(&sys, 0.0, &x0, 2.0)
        .expect("run");
    let x = Rk4::new()
        .integrate(&sys, 0.0, &x0, 2.0, 1e-3)
        .expect("run");
    let diff = x
        .iter()
        .zip(&reference.x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // RK4 at 1 ms with |ω| ≈ 4 rad/s: global error ~ (ωh)⁴ ≈ 1e-10 scale.
    assert!(diff < 1e-8, "max |Δx| = {diff}");
}

/// Timing of the docs/dependencies.md reference runs; meaningful only in release:
/// `cargo test --release -p tiltlab-sim --test rigid_body -- --ignored --nocapture`.
#[test]
#[ignore = "timing; run in release with --ignored --nocapture"]
fn timing_10s_rigid_body() {
    use std::time::Instant;
    use tiltlab_sim::OdeSystem;
    let sys = FreeRigidBody::ch4_with_inertia(tumbling_inertia());
    let x0 = tumbling_state();
    let settings = Dopri5Settings {
        rtol: 1e-8,
        atol: 1e-10,
        ..Default::default()
    };
    let mut dopri = Dopri5::new(settings).expect("settings");
    let mut rk4 = Rk4::new();
    let reps = 50;
    let mut best = [f64::INFINITY; 3];
    let n_evals = 40_000;
    let mut info = None;
    for _ in 0..reps {
        let t = Instant::now();
        let sol = dopri
            .integrate(&sys, 0.0, std::hint::black_box(&x0), T_END)
            .expect("run");
        best[0] = best[0].min(t.elapsed().as_secs_f64());
        info = Some(sol.info);
        let t = Instant::now();
        let x = rk4
            .integrate(&sys, 0.0, std::hint::black_box(&x0), T_END, 1e-3)
            .expect("run");
        best[1] = best[1].min(t.elapsed().as_secs_f64());
        std::hint::black_box(x);
        // The right-hand side alone, as many evaluations as the RK4 run makes.
        let t = Instant::now();
        let mut dx = [0.0; 13];
        for _ in 0..n_evals {
            sys.rhs(0.0, std::hint::black_box(&x0), &mut dx)
                .expect("rhs");
            std::hint::black_box(&dx);
        }
        best[2] = best[2].min(t.elapsed().as_secs_f64());
    }
    println!(
        "DOPRI5 rtol 1e-8: {:.1} µs ({info:?}); RK4 h = 1 ms: {:.1} µs; \
         {n_evals} bare rhs calls: {:.1} µs (best of {reps})",
        best[0] * 1e6,
        best[1] * 1e6,
        best[2] * 1e6
    );
}
