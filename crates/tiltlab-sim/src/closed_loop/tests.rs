//! Unit tests of the closed loop: configuration checks, hover, ground contact, delay and
//! noise, saturation, divergence, indexes.

use super::*;
use crate::controller::ControllerError;
use nalgebra::{DVector, Vector6};
use tiltlab_model::presets;

/// A controller that returns a fixed command and records what it saw.
struct Fixed {
    u: Vec<f64>,
    seen: Vec<Measurement>,
}

impl Controller for Fixed {
    fn n_inputs(&self) -> usize {
        self.u.len()
    }
    fn update(
        &mut self,
        meas: &Measurement,
        _dt: f64,
        u_cmd: &mut [f64],
    ) -> Result<(), ControllerError> {
        self.seen.push(*meas);
        u_cmd.copy_from_slice(&self.u);
        Ok(())
    }
}

fn platform() -> Platform {
    presets::ch4_platform().expect("preset")
}

fn hover_input(p: &Platform) -> Vec<f64> {
    let a = p.allocation_matrix();
    let w = Vector6::new(0.0, 0.0, p.weight(), 0.0, 0.0, 0.0);
    let a = nalgebra::DMatrix::from_iterator(6, a.ncols(), a.iter().copied());
    let u: DVector<f64> = a
        .lu()
        .solve(&DVector::from_column_slice(w.as_slice()))
        .expect("invertible");
    u.iter().copied().collect()
}

fn still(_t: f64) -> (Vector3<f64>, UnitQuaternion<f64>) {
    (Vector3::new(0.0, 0.0, 1.0), UnitQuaternion::identity())
}

fn quiet(t_end: f64) -> LoopConfig {
    LoopConfig {
        sensors: SensorConfig::IDEAL,
        ground_contact: false,
        initial: QuatState::at_rest(Vector3::new(0.0, 0.0, 1.0)),
        ..LoopConfig::thesis(t_end)
    }
}

#[test]
fn hover_input_holds_hover_and_indexes_are_exact() {
    let p = platform();
    let u = hover_input(&p);
    let mut c = Fixed {
        u: u.clone(),
        seen: vec![],
    };
    let out = run(&p, &mut c, still, &quiet(5.0), 1, 0).expect("runs");
    assert!(out.divergence.is_none());
    assert_eq!(out.indexes.samples, 501);
    assert!(out.indexes.e_p_max_m < 1e-9, "{}", out.indexes.e_p_max_m);
    let un = u.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((out.indexes.u_n_mean - un).abs() < 1e-9 * un);
    assert_eq!(out.indexes.u_e_mean, 0.0);
    assert_eq!(c.seen.len(), 501);
}

#[test]
fn parked_body_stays_on_the_ground_and_lifts_off_under_thrust() {
    let p = platform();
    let mut cfg = LoopConfig::thesis(2.0);
    cfg.sensors = SensorConfig::IDEAL;
    let mut c = Fixed {
        u: vec![0.0; 6],
        seen: vec![],
    };
    let out = run(
        &p,
        &mut c,
        |_| (Vector3::zeros(), UnitQuaternion::identity()),
        &cfg,
        1,
        0,
    )
    .expect("runs");
    assert_eq!(out.final_state.p, Vector3::zeros());
    assert_eq!(out.final_state.v, Vector3::zeros());
    // 10 % above hover thrust: a_z = 0.1 g, so z(1 s) = 0.1 g / 2.
    let u: Vec<f64> = hover_input(&p).iter().map(|v| 1.1 * v).collect();
    let mut c = Fixed { u, seen: vec![] };
    cfg.t_end = 1.0;
    let out = run(
        &p,
        &mut c,
        |_| (Vector3::zeros(), UnitQuaternion::identity()),
        &cfg,
        1,
        0,
    )
    .expect("runs");
    let z = 0.05 * p.gravity();
    assert!(
        (out.final_state.p.z - z).abs() < 1e-9,
        "{} vs {z}",
        out.final_state.p.z
    );
}

#[test]
fn measurements_are_sampled_and_delayed() {
    // Free fall without ground: z(t) = 1 − g t²/2 exactly (RK4 integrates it exactly).
    let p = platform();
    let g = p.gravity();
    let mut cfg = quiet(0.2);
    cfg.sensors.delay_s = 0.012;
    let mut c = Fixed {
        u: vec![0.0; 6],
        seen: vec![],
    };
    run(&p, &mut c, still, &cfg, 1, 0).expect("runs");
    assert_eq!(c.seen.len(), 21);
    for (k, m) in c.seen.iter().enumerate() {
        let t = k as f64 * 0.01;
        assert!((m.t - t).abs() < 1e-12);
        let stamp = (t - 0.012).max(0.0);
        assert!((m.stamp - stamp).abs() < 1e-12, "{} vs {stamp}", m.stamp);
        let z = 1.0 - 0.5 * g * stamp * stamp;
        assert!((m.p.z - z).abs() < 1e-12, "{} vs {z}", m.p.z);
        assert!((m.v.z + g * stamp).abs() < 1e-12);
    }
}

#[test]
fn measurement_noise_has_the_table_4_1_variance() {
    let p = platform();
    let mut cfg = quiet(40.0);
    cfg.sensors.noise = NoiseVariances::TABLE_4_1;
    let mut c = Fixed {
        u: hover_input(&p),
        seen: vec![],
    };
    run(&p, &mut c, still, &cfg, 5, 2).expect("runs");
    let n = c.seen.len() as f64;
    let var =
        |f: &dyn Fn(&Measurement) -> f64| c.seen.iter().map(|m| f(m).powi(2)).sum::<f64>() / n;
    let vx = var(&|m| m.p.x);
    let vpsi = var(&|m| m.delta.z.to_degrees());
    let vw = var(&|m| m.omega.y.to_degrees());
    eprintln!(
        "noise variances: p_x {vx:e} (4.099e-7), psi {vpsi:e} deg² (0.0011), omega_y {vw:e} (0.0022)"
    );
    // 4001 samples: relative standard error of a variance √(2/n) ≈ 2.2 %.
    assert!((vx / 4.099e-7 - 1.0).abs() < 0.1);
    assert!((vpsi / 0.0011 - 1.0).abs() < 0.1);
    assert!((vw / 0.0022 - 1.0).abs() < 0.1);
}

#[test]
fn runs_are_reproducible_by_seed_and_run() {
    let p = platform();
    let mut cfg = quiet(1.0);
    cfg.sensors = SensorConfig::THESIS;
    cfg.record_every = 1;
    let go = |seed, k| {
        let mut c = Fixed {
            u: hover_input(&p),
            seen: vec![],
        };
        run(&p, &mut c, still, &cfg, seed, k).expect("runs");
        c.seen
    };
    assert_eq!(go(3, 1), go(3, 1));
    assert_ne!(go(3, 1), go(3, 2));
    assert_ne!(go(3, 1), go(4, 1));
}

#[test]
fn saturation_keeps_the_unsaturated_excess() {
    let p = platform();
    let umax = presets::CH4_UMAX;
    let mut c = Fixed {
        u: vec![2.0 * umax; 6],
        seen: vec![],
    };
    let out = run(&p, &mut c, still, &quiet(0.5), 1, 0).expect("runs");
    assert_eq!(out.indexes.u_e_mean, umax);
    assert!((out.indexes.u_n_mean - 6f64.sqrt() * umax).abs() < 1e-9 * umax);
    assert_eq!(out.indexes.saturated_fraction, 1.0);
}

#[test]
fn a_spinning_body_is_reported_diverged_with_its_time() {
    let p = platform();
    let mut u = hover_input(&p);
    u[0] *= 1.6;
    let mut c = Fixed { u, seen: vec![] };
    let out = run(&p, &mut c, still, &quiet(30.0), 1, 0).expect("runs");
    let d = out.divergence.expect("diverges");
    assert!(d.t > 0.0 && d.t < 30.0, "{d:?}");
    assert!(out.indexes.e_p_mean_m.is_finite());
    assert_eq!(out.indexes.samples, (d.t / 0.01).round() as u64);
}

#[test]
fn bad_configurations_are_typed_errors() {
    let p = platform();
    let mut c = Fixed {
        u: vec![0.0; 6],
        seen: vec![],
    };
    let mut bad = quiet(1.0);
    bad.sensors.delay_s = 0.0125;
    assert!(matches!(
        run(&p, &mut c, still, &bad, 0, 0),
        Err(SimError::BadConfig { .. })
    ));
    let mut bad = quiet(1.0);
    bad.sensors.rate_hz = 300.0;
    assert!(matches!(
        run(&p, &mut c, still, &bad, 0, 0),
        Err(SimError::BadConfig { .. })
    ));
    let mut bad = quiet(f64::NAN);
    bad.plant_dt = 1e-3;
    assert!(run(&p, &mut c, still, &bad, 0, 0).is_err());
    let mut bad = quiet(1.0);
    bad.sensors.noise.p_m2[1] = -1.0;
    assert!(run(&p, &mut c, still, &bad, 0, 0).is_err());
    let mut c5 = Fixed {
        u: vec![0.0; 5],
        seen: vec![],
    };
    assert!(run(&p, &mut c5, still, &quiet(1.0), 0, 0).is_err());
}

#[test]
fn euler_quaternion_round_trip_with_unwrapping() {
    let d = Vector3::new(0.1, -0.2, 3.0);
    let q = quaternion_from_euler(&d);
    let r = tiltlab_model::dynamics::rotation_from_euler(&d);
    assert!((q.to_rotation_matrix().matrix() - r).norm() < 1e-12);
    let back = euler_from_quaternion(&q, 0.0);
    assert!((back - d).norm() < 1e-12);
    // ψ = 3 + 2π is recovered on the branch nearest the previous value.
    let back = euler_from_quaternion(
        &quaternion_from_euler(&Vector3::new(0.1, -0.2, 3.0 + std::f64::consts::TAU)),
        9.0,
    );
    assert!((back.z - (3.0 + std::f64::consts::TAU)).abs() < 1e-12);
}
