//! The qualitative claims of thesis §4.5 on single seeded runs of the shipped scenarios (the
//! 500-run campaigns are `cargo xtask reproduce-figures --only table-4-2`).

use tiltlab_control::trajectory::{CH4_C_FIRST_RAMP_S, CH4_C_SEGMENT_S};
use tiltlab_scenario::{ControllerKind, Scenario};

fn load(text: &str, kind: ControllerKind) -> Scenario {
    let mut sc = Scenario::from_toml(text, "shipped.toml").expect("parses");
    sc.controller.kind = kind;
    sc
}

const A: &str = include_str!("../../../scenarios/ch4-a.toml");
const B: &str = include_str!("../../../scenarios/ch4-b.toml");
const C: &str = include_str!("../../../scenarios/ch4-c.toml");
const IDEAL: &str = include_str!("../../../scenarios/ch4-fc-ideal.toml");

#[test]
fn scenario_a_both_controllers_track_and_fc_ideal_is_best() {
    let ideal = load(IDEAL, ControllerKind::Fc)
        .run_one(0, false)
        .expect("runs");
    let fc = load(A, ControllerKind::Fc).run_one(0, false).expect("runs");
    let hc = load(A, ControllerKind::Hc).run_one(0, false).expect("runs");
    for (name, o) in [("FC-ideal", &ideal), ("FC-A", &fc), ("HC-A", &hc)] {
        eprintln!(
            "{name}: e_p {:.4} m (max {:.4}), e_a {:.3}°, u_n {:.0}, u_e {:.3}",
            o.indexes.e_p_mean_m,
            o.indexes.e_p_max_m,
            o.indexes.e_a_mean_deg,
            o.indexes.u_n_mean,
            o.indexes.u_e_mean
        );
        assert!(o.divergence.is_none(), "{name}: {:?}", o.divergence);
        assert!(o.indexes.e_p_mean_m < 0.02, "{name}");
        assert!(o.indexes.e_a_mean_deg < 1.0, "{name}");
        assert_eq!(o.indexes.samples, 6001, "{name}");
    }
    assert!(ideal.indexes.e_p_mean_m < fc.indexes.e_p_mean_m);
    assert!(ideal.indexes.e_p_mean_m < hc.indexes.e_p_mean_m);
    let ratio = fc.indexes.e_p_mean_m / hc.indexes.e_p_mean_m;
    assert!((0.5..2.0).contains(&ratio), "FC/HC e_p ratio {ratio}");
}

#[test]
fn scenario_b_hc_stays_bounded_and_fc_saturates_far_more() {
    let hc = load(B, ControllerKind::Hc).run_one(0, false).expect("runs");
    let fc = load(B, ControllerKind::Fc).run_one(0, false).expect("runs");
    eprintln!("HC-B: {:?} {:?}", hc.indexes, hc.divergence);
    eprintln!("FC-B: {:?} {:?}", fc.indexes, fc.divergence);
    assert!(hc.divergence.is_none(), "{:?}", hc.divergence);
    assert!(hc.indexes.e_p_mean_m < 0.2);
    // FC's input excess is more than an order of magnitude above HC's (over FC's run, up to its
    // divergence if it diverges).
    assert!(fc.indexes.u_e_mean > 10.0 * hc.indexes.u_e_mean);
}

#[test]
fn scenario_c_steady_yaw_error_of_the_hc_grows_with_the_ramp_slope() {
    let mut sc = load(C, ControllerKind::Hc);
    let slopes = match &sc.spec.trajectory {
        tiltlab_scenario::schema::TrajectorySpec::Ch4C { yaw_slopes_deg_s } => {
            yaw_slopes_deg_s.clone()
        }
        other => panic!("{other:?}"),
    };
    sc.loop_config.sensors = tiltlab_sim::closed_loop::SensorConfig::IDEAL;
    let out = sc.run_one(0, true).expect("runs");
    assert!(out.divergence.is_none());
    let mut ratios = Vec::new();
    for (k, slope) in slopes.iter().enumerate() {
        let t1 = CH4_C_FIRST_RAMP_S + CH4_C_SEGMENT_S * (k as f64 + 1.0);
        let window: Vec<f64> = out
            .trace
            .iter()
            .filter(|s| s.t > t1 - 5.0 && s.t <= t1)
            .map(|s| (s.delta.z - s.delta_r.z).to_degrees())
            .collect();
        let mean = window.iter().sum::<f64>() / window.len() as f64;
        eprintln!("slope {slope} °/s: steady ψ − ψ_r = {mean:.4}°");
        ratios.push(mean / slope);
    }
    // The lag is 2 asin(ψ̇/k_q) ≈ 2ψ̇/k_q: proportional to the slope within 5 %.
    let r0 = ratios[0];
    assert!(r0.abs() > 1e-3, "a visible steady error: {ratios:?}");
    for r in &ratios {
        assert!((r / r0 - 1.0).abs() < 0.05, "{ratios:?}");
    }
}
