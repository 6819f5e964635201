//! Unit tests of the HC: allocation (4.8), the force and attitude loops, closed loops on the
//! ch4 platform.

use super::allocation::smallest_eigenvectors;
use super::*;
use crate::ReferenceSample;
use nalgebra::DMatrix;
use nalgebra::DVector;
use tiltlab_model::dynamics::{ExternalWrench, QuatState, RigidBody, quat_derivative};
use tiltlab_model::platform::numerical_rank;
use tiltlab_model::presets;

// ---------------------------------------------------------------- test reference

/// Quintic smoothstep on [t0, t0 + T]: (s, ṡ, s̈, s⃛) with s from 0 to 1.
fn smooth(t: f64, t0: f64, dur: f64) -> [f64; 4] {
    let x = (t - t0) / dur;
    if x <= 0.0 {
        return [0.0, 0.0, 0.0, 0.0];
    }
    if x >= 1.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let s = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
    let s1 = 30.0 * x * x * (1.0 - x) * (1.0 - x) / dur;
    let s2 = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (dur * dur);
    let s3 = 60.0 * (1.0 - 6.0 * x + 6.0 * x * x) / (dur * dur * dur);
    [s, s1, s2, s3]
}

/// Integral of the smoothstep from t0: ∫ s dt (for the circle's phase).
fn smooth_integral(t: f64, t0: f64, dur: f64) -> f64 {
    let x = (t - t0) / dur;
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        dur * 0.5 + (t - t0 - dur)
    } else {
        dur * x.powi(4) * (2.5 - 3.0 * x + x * x)
    }
}

/// Hover at (0, 0, 1) m, then a circle of radius `radius` about (−radius, 0, 1) whose angular
/// rate ramps smoothly to `rate` over [1, 4] s; roll, pitch and yaw smoothsteps.
struct TestRef {
    radius: f64,
    rate: f64,
    /// (start, duration, amplitude rad) for roll, pitch, yaw.
    steps: [(f64, f64, f64); 3],
    /// Yaw ramp (rad/s), reached smoothly over [0.5, 1.5] s.
    yaw_ramp: f64,
}

impl TestRef {
    fn standard() -> Self {
        TestRef {
            radius: 1.0,
            rate: 2.0 * std::f64::consts::PI / 10.0,
            steps: [
                (2.0, 2.0, 5f64.to_radians()),
                (5.0, 2.0, 3f64.to_radians()),
                (6.0, 4.0, 45f64.to_radians()),
            ],
            yaw_ramp: 0.0,
        }
    }

    /// Hover at (0, 0, 1) m with a yaw ramp of `rate` rad/s (§4.5 scenario C).
    fn yaw_ramp(rate: f64) -> Self {
        TestRef {
            radius: 1.0,
            rate: 0.0,
            steps: [(0.0, 1.0, 0.0); 3],
            yaw_ramp: rate,
        }
    }
}

impl Reference for TestRef {
    fn sample(&self, t: f64) -> ReferenceSample {
        let (t0, dur) = (1.0, 3.0);
        let sm = smooth(t, t0, dur);
        let phi = self.rate * smooth_integral(t, t0, dur);
        let (w1, w2, w3) = (self.rate * sm[0], self.rate * sm[1], self.rate * sm[2]);
        let (s, c) = phi.sin_cos();
        let rr = self.radius;
        let tang = Vector3::new(-s, c, 0.0);
        let rad = Vector3::new(c, s, 0.0);
        let p = Vector3::new(-rr, 0.0, 1.0) + rr * rad;
        let v = rr * w1 * tang;
        let a = rr * w2 * tang - rr * w1 * w1 * rad;
        let j = rr * w3 * tang - 3.0 * rr * w1 * w2 * rad - rr * w1 * w1 * w1 * tang;
        let mut delta = Vector3::zeros();
        let mut delta_dot = Vector3::zeros();
        let mut delta_ddot = Vector3::zeros();
        for (k, (ts, dd, amp)) in self.steps.iter().enumerate() {
            let q = smooth(t, *ts, *dd);
            delta[k] = amp * q[0];
            delta_dot[k] = amp * q[1];
            delta_ddot[k] = amp * q[2];
        }
        let yr = smooth(t, 0.5, 1.0);
        delta[2] += self.yaw_ramp * smooth_integral(t, 0.5, 1.0);
        delta_dot[2] += self.yaw_ramp * yr[0];
        delta_ddot[2] += self.yaw_ramp * yr[1];
        ReferenceSample::from_flat([p, v, a, j], delta, delta_dot, delta_ddot)
    }
}

fn meas_of(
    t: f64,
    p: Vector3<f64>,
    v: Vector3<f64>,
    q: UnitQuaternion<f64>,
    w: Vector3<f64>,
) -> Measurement {
    let (r, pi, y) = q.euler_angles();
    Measurement {
        t,
        stamp: t,
        p,
        v,
        delta: Vector3::new(r, pi, y),
        q,
        omega: w,
    }
}

// ---------------------------------------------------------------- 1. allocation

fn check_identities(platform: &Platform, label: &str) -> HcAllocation {
    let a = HcAllocation::new(platform).expect("allocation");
    let n = platform.n_rotors();
    let f = platform.force_matrix();
    let m = platform.moment_matrix();
    let scale_f = f.amax();
    let scale_m = m.amax();
    // F F̄ = 0, F̄ orthonormal.
    assert!(
        (f * a.f_bar()).amax() < 1e-12 * scale_f * 10.0,
        "{label}: F F̄"
    );
    let gram = a.f_bar().transpose() * a.f_bar();
    assert!((gram - DMatrix::identity(n - 3, n - 3)).amax() < 1e-12);
    // F M_H^† = 0, M M_H^† = I.
    let fmh = f * a.m_h_pinv();
    let mmh = m * a.m_h_pinv();
    let fmh_rel = fmh.amax() * a.m_h_pinv().amax().recip() / scale_f;
    assert!(fmh_rel < 1e-12, "{label}: F M_H^† = {fmh}");
    assert!(
        (mmh - Matrix3::identity()).amax() < 1e-10,
        "{label}: M M_H^† = {mmh}"
    );
    // F G = I, M G = 0.
    let fg = f * a.u_bar_map();
    let mg = m * a.u_bar_map();
    assert!(
        (fg - Matrix3::identity()).amax() < 1e-10,
        "{label}: F G = {fg}"
    );
    assert!(
        mg.amax() / a.u_bar_map().amax() / scale_m < 1e-12,
        "{label}: M G = {mg}"
    );
    // The composed input realises the wrench.
    let tau = Vector3::new(0.3, -0.2, 0.1);
    let dstar = Vector3::new(0.1, -0.2, 1.0).normalize();
    let mut u = vec![0.0; n];
    a.input(&tau, &dstar, 30.0, &mut u);
    let uv = DVector::from_column_slice(&u);
    assert!((f * &uv - dstar * 30.0).norm() < 1e-9);
    assert!((m * &uv - tau).norm() < 1e-9);
    a
}

#[test]
fn hc_allocation_identities_ch4() {
    let p = presets::ch4_platform().expect("preset");
    let a = check_identities(&p, "ch4 (25°, 10°)");
    eprintln!(
        "ch4 (α, β) = (25°, 10°): σ(M F̄) = {:.4e}, {:.4e}, {:.4e} N·m/Hz²",
        a.m_fbar_singular_values()[0],
        a.m_fbar_singular_values()[1],
        a.m_fbar_singular_values()[2]
    );
    // Hover: ū m g is the zero-moment hover input; all positive on the symmetric platform.
    let mut u = [0.0; 6];
    a.input(&Vector3::zeros(), &Vector3::z(), p.weight(), &mut u);
    eprintln!("hover input u = {u:?} Hz² (ū = {} Hz²)", presets::CH4_UMAX);
    assert!(u.iter().all(|x| *x > 0.0 && *x < presets::CH4_UMAX));
}

#[test]
fn rank_m_fbar_is_three_at_beta_zero() {
    // docs/decisions.md: the thesis ties H to β ≠ 0, but rank(M F̄) = 3 already at β = 0.
    let p = presets::hexarotor_table_2_1_params(25f64.to_radians(), 0.0).expect("preset");
    let a = check_identities(&p, "(25°, 0°)");
    let sv = a.m_fbar_singular_values();
    eprintln!(
        "(α, β) = (25°, 0°): σ(M F̄) = {:.4e}, {:.4e}, {:.4e} N·m/Hz² (σ_min/σ_max = {:.3})",
        sv[0],
        sv[1],
        sv[2],
        sv[2] / sv[0]
    );
    assert_eq!(numerical_rank(sv.as_slice()), 3);
    assert!(sv[2] > 1e-3 * sv[0]);
}

#[test]
fn octarotor_u_bar_is_minimum_norm() {
    let p = presets::octarotor(25f64.to_radians(), 10f64.to_radians()).expect("preset");
    let a = check_identities(&p, "octarotor");
    // ū = G d* ⟂ ker [F; M] (minimum norm among inputs with F ū = d*, M ū = 0).
    let c = p.allocation_matrix();
    let ctc = DMatrix::from_fn(8, 8, |i, j| c.column(i).dot(&c.column(j)));
    let null = smallest_eigenvectors(ctc, 2);
    let proj = null.transpose() * a.u_bar_map();
    assert!(proj.amax() < 1e-9 * a.u_bar_map().amax(), "{proj}");
}

#[test]
fn collinear_platform_is_refused() {
    let p = presets::table_2_1(0.0).expect("preset");
    match HcAllocation::new(&p) {
        Err(ControlError::RankDeficient {
            what: "F", rank: 1, ..
        }) => {}
        other => panic!("expected RankDeficient F, got {other:?}"),
    }
}

#[test]
fn gains_and_options_are_validated() {
    let p = presets::ch4_platform().expect("preset");
    let bad = [
        HcGains {
            k_pd: 0.0,
            ..Default::default()
        },
        HcGains {
            k_pp: -1.0,
            ..Default::default()
        },
        HcGains {
            k_r: f64::NAN,
            ..Default::default()
        },
        HcGains {
            k_omega: 0.0,
            ..Default::default()
        },
        HcGains {
            k_delta: f64::INFINITY,
            ..Default::default()
        },
    ];
    for gains in bad {
        let r = HierarchicalController::new(&p, TestRef::standard(), gains, HcOptions::default());
        assert!(
            matches!(r, Err(ControlError::BadParameter { .. })),
            "{gains:?}"
        );
    }
    let opts = HcOptions {
        f_c_min_ratio: 0.0,
        ..Default::default()
    };
    let r = HierarchicalController::new(&p, TestRef::standard(), HcGains::default(), opts);
    assert!(matches!(
        r,
        Err(ControlError::BadParameter {
            name: "f_c_min_ratio",
            ..
        })
    ));
    // Non-finite measurement → ControllerError::Failed.
    let mut hc = HierarchicalController::new(
        &p,
        TestRef::standard(),
        HcGains::default(),
        HcOptions::default(),
    )
    .expect("hc");
    let mut u = [0.0; 6];
    let mut meas = meas_of(
        0.0,
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::zeros(),
        UnitQuaternion::identity(),
        Vector3::zeros(),
    );
    meas.p.x = f64::NAN;
    assert!(matches!(
        hc.update(&meas, 0.01, &mut u),
        Err(ControllerError::Failed { .. })
    ));
    assert_eq!(hc.n_inputs(), 6);
}

// ---------------------------------------------------------------- 2. Remark 4.4.1

/// Runs the HC with a perfect-attitude translational plant m p̈ = R(q_d) F u − m g e₃ (= R(q_d)
/// d\* f_c − m g e₃), controller and plant at `dt`, from t0 with an f_c and q_d mismatch.
/// Returns (t, ‖F_Δ‖) samples.
fn mismatch_decay(opts: HcOptions, t0: f64, dur: f64, dt: f64) -> Vec<(f64, f64)> {
    let platform = presets::ch4_platform().expect("preset");
    let reference = TestRef::standard();
    let gains = HcGains::default();
    let mut hc =
        HierarchicalController::new(&platform, TestRef::standard(), gains, opts).expect("hc");
    let m = platform.mass();
    let ge3 = Vector3::new(0.0, 0.0, platform.gravity());
    let r0 = reference.sample(t0);
    let f_r0 = m * (ge3 + r0.a);
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 8f64.to_radians());
    hc.set_internal_state(f_r0.norm() + 5.0, r0.q * tilt)
        .expect("state");
    let (mut p, mut v) = (r0.p, r0.v);
    let f = platform.force_matrix();
    let mut u = [0.0; 6];
    let mut out = Vec::new();
    let steps = (dur / dt).round() as usize;
    for k in 0..steps {
        let t = t0 + k as f64 * dt;
        let rs = reference.sample(t);
        let meas = meas_of(t, p, v, rs.q, rs.omega);
        hc.update(&meas, dt, &mut u).expect("update");
        out.push((t - t0, hc.force_mismatch().norm()));
        let fu = f * DVector::from_column_slice(&u);
        let force = hc.q_d() * Vector3::new(fu[0], fu[1], fu[2]);
        assert!((force - hc.last_step().desired_force).norm() < 1e-9);
        let acc = force / m - ge3;
        p += v * dt + 0.5 * acc * dt * dt;
        v += acc * dt;
    }
    out
}

/// Least-squares slope of ln y against t over samples with t in [t_a, t_b].
fn log_slope(s: &[(f64, f64)], t_a: f64, t_b: f64) -> f64 {
    let pts: Vec<(f64, f64)> = s
        .iter()
        .filter(|(t, _)| *t >= t_a && *t <= t_b)
        .map(|(t, y)| (*t, y.ln()))
        .collect();
    let nn = pts.len() as f64;
    let mt = pts.iter().map(|p| p.0).sum::<f64>() / nn;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / nn;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt) * (p.0 - mt)).sum();
    sxy / sxx
}

#[test]
fn remark_4_4_1_force_mismatch_decays_at_k_delta() {
    let k_delta = HcGains::default().k_delta;
    let dt = 5e-4;
    // t0 = 5.5 s: circling, rolling, pitching and yawing at once. Fit over six time
    // constants (‖F_Δ‖ falls by e⁶ ≈ 400, well above the O(dt) discretisation floor).
    let (t0, dur) = (5.5, 1.2);
    let t_fit = 6.0 / k_delta;
    let on = mismatch_decay(HcOptions::default(), t0, dur, dt);
    let rate_on = -log_slope(&on, 0.0, t_fit);
    let end_on = on.last().map(|x| x.1).unwrap_or(f64::NAN);
    // Largest deviation of ln ‖F_Δ‖ from the pure exponential ‖F_Δ(0)‖ e^{−k_Δ t}.
    let dev_on = on
        .iter()
        .filter(|(t, _)| *t <= t_fit)
        .map(|(t, y)| (y.ln() - on[0].1.ln() + k_delta * t).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "Remark 4.4.1, ḋ* compensated: ‖F_Δ‖ {:.3} N → {:.3e} N at {t_fit:.1} s ({:.3e} N at {dur} s), fitted decay rate {:.4} 1/s (k_Δ = {k_delta}, rel. dev. {:+.2} %), max |ln‖F_Δ‖ − ln(‖F_Δ(0)‖e^(−k_Δ t))| = {:.4}",
        on[0].1,
        on[(t_fit / dt).round() as usize].1,
        end_on,
        rate_on,
        100.0 * (rate_on / k_delta - 1.0),
        dev_on
    );
    assert!((rate_on / k_delta - 1.0).abs() < 0.02, "rate {rate_on}");
    assert!(dev_on < 0.05, "deviation {dev_on}");

    let off = mismatch_decay(
        HcOptions {
            compensate_d_star_rate: false,
            ..Default::default()
        },
        t0,
        dur,
        dt,
    );
    let rate_off = -log_slope(&off, 0.0, t_fit);
    let end_off = off.last().map(|x| x.1).unwrap_or(f64::NAN);
    eprintln!(
        "Remark 4.4.1, thesis law (ḋ* ignored): ‖F_Δ‖ {:.3} N → {:.3e} N at {t_fit:.1} s ({:.3e} N at {dur} s), fitted decay rate {:.4} 1/s (rel. dev. {:+.2} %)",
        off[0].1,
        off[(t_fit / dt).round() as usize].1,
        end_off,
        rate_off,
        100.0 * (rate_off / k_delta - 1.0)
    );
    assert!(end_off > 10.0 * end_on);
}

// ---------------------------------------------------------------- 3. closed loop

#[derive(Debug, Default)]
struct LoopStats {
    ep_max: f64,
    ep_mean: f64,
    ea_max: f64,
    ea_mean: f64,
    /// Over t ≥ `late`.
    ep_max_late: f64,
    ea_max_late: f64,
    ea_mean_late: f64,
    un_mean: f64,
    u_max: f64,
    /// max angle of q_Δ = q_d⁻¹ ∘ q.
    ed_max: f64,
}

/// Full quaternion plant (1.17), RK4 at 1 ms, controller every 10 ms with zero-order hold,
/// no delay, noise or saturation; starts at rest-consistent reference state at t = 0
/// displaced by `dp` (m) and rotated by `dq` (body side).
fn closed_loop(
    mk: fn() -> TestRef,
    opts: HcOptions,
    t_end: f64,
    dp: Vector3<f64>,
    dq: UnitQuaternion<f64>,
    late: f64,
) -> LoopStats {
    let platform = presets::ch4_platform().expect("preset");
    let body = RigidBody::of_platform(&platform).expect("body");
    let reference = mk();
    let mut hc =
        HierarchicalController::new(&platform, mk(), HcGains::default(), opts).expect("hc");
    let r0 = reference.sample(0.0);
    let mut x = QuatState {
        p: r0.p + dp,
        v: r0.v,
        q: (r0.q * dq).into_inner(),
        omega: r0.omega,
    };
    let (h, ctrl_every) = (1e-3, 10usize);
    let dt_c = h * ctrl_every as f64;
    let steps = (t_end / h).round() as usize;
    let ext = ExternalWrench::default();
    let mut u = [0.0; 6];
    let mut st = LoopStats::default();
    let (mut count, mut count_late) = (0usize, 0usize);
    let add = |a: &QuatState, b: &QuatState, s: f64| QuatState {
        p: a.p + b.p * s,
        v: a.v + b.v * s,
        q: a.q + b.q * s,
        omega: a.omega + b.omega * s,
    };
    for k in 0..steps {
        let t = k as f64 * h;
        if k % ctrl_every == 0 {
            let q = UnitQuaternion::from_quaternion(x.q);
            let meas = meas_of(t, x.p, x.v, q, x.omega);
            hc.update(&meas, dt_c, &mut u).expect("update");
            let rs = reference.sample(t);
            let ep = (x.p - rs.p).norm();
            let ea = 2.0 * q.coords.dot(&rs.q.coords).abs().min(1.0).acos();
            st.ep_max = st.ep_max.max(ep);
            st.ea_max = st.ea_max.max(ea);
            st.ep_mean += ep;
            st.ea_mean += ea;
            st.un_mean += u.iter().map(|x| x * x).sum::<f64>().sqrt();
            st.u_max = u.iter().fold(st.u_max, |acc, x| acc.max(*x));
            st.ed_max = st.ed_max.max(hc.last_step().attitude_error_desired);
            if t >= late {
                st.ea_max_late = st.ea_max_late.max(ea);
                st.ep_max_late = st.ep_max_late.max(ep);
                st.ea_mean_late += ea;
                count_late += 1;
            }
            count += 1;
        }
        let f = |s: &QuatState| quat_derivative(&platform, &body, s, &u, &ext).expect("rhs");
        let k1 = f(&x);
        let k2 = f(&add(&x, &k1, 0.5 * h));
        let k3 = f(&add(&x, &k2, 0.5 * h));
        let k4 = f(&add(&x, &k3, h));
        x = QuatState {
            p: x.p + (k1.p + 2.0 * k2.p + 2.0 * k3.p + k4.p) * (h / 6.0),
            v: x.v + (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v) * (h / 6.0),
            q: x.q + (k1.q + k2.q * 2.0 + k3.q * 2.0 + k4.q) * (h / 6.0),
            omega: x.omega + (k1.omega + 2.0 * k2.omega + 2.0 * k3.omega + k4.omega) * (h / 6.0),
        };
        x.q /= x.q.norm();
        assert!(x.p.norm() < 100.0, "diverged at t = {t}");
    }
    let c = count as f64;
    st.ep_mean /= c;
    st.ea_mean /= c;
    st.un_mean /= c;
    st.ea_mean_late /= count_late.max(1) as f64;
    st
}

#[test]
fn closed_loop_ideal_tracks_reference() {
    for opts in [
        HcOptions::default(),
        HcOptions {
            reference_rate_feedforward: true,
            ..Default::default()
        },
    ] {
        let s = closed_loop(
            TestRef::standard,
            opts,
            14.0,
            Vector3::zeros(),
            UnitQuaternion::identity(),
            11.0,
        );
        eprintln!(
            "HC ideal, ω_r feed-forward {}: e_p max {:.2} mm mean {:.2} mm; e_a max {:.3}° mean {:.3}° (t ≥ 11 s: max {:.4}°); max ∠(q_d, q) {:.3}°; mean ‖u‖ {:.0} Hz², max u {:.0} Hz²",
            opts.reference_rate_feedforward,
            1e3 * s.ep_max,
            1e3 * s.ep_mean,
            s.ea_max.to_degrees(),
            s.ea_mean.to_degrees(),
            s.ea_max_late.to_degrees(),
            s.ed_max.to_degrees(),
            s.un_mean,
            s.u_max
        );
        assert!(s.ep_max < 0.01, "e_p max {}", s.ep_max);
        assert!(
            s.ea_max_late < 0.2f64.to_radians(),
            "late e_a {}",
            s.ea_max_late
        );
        assert!(s.ed_max < 0.5f64.to_radians(), "∠(q_d, q) {}", s.ed_max);
        if opts.reference_rate_feedforward {
            assert!(s.ea_max < 0.2f64.to_radians(), "e_a max {}", s.ea_max);
        }
    }
}

#[test]
fn yaw_ramp_lag_is_two_asin_rate_over_k_q() {
    // §4.5 scenario C: with the thesis's law q_d lags a yaw ramp by 2 asin(ψ̇/k_q).
    let rate = 0.2;
    let mk: fn() -> TestRef = || TestRef::yaw_ramp(0.2);
    let k_q = HcGains::default().k_q;
    let expected = 2.0 * (rate / k_q).asin();
    let thesis = closed_loop(
        mk,
        HcOptions::default(),
        10.0,
        Vector3::zeros(),
        UnitQuaternion::identity(),
        6.0,
    );
    let ff = closed_loop(
        mk,
        HcOptions {
            reference_rate_feedforward: true,
            ..Default::default()
        },
        10.0,
        Vector3::zeros(),
        UnitQuaternion::identity(),
        6.0,
    );
    eprintln!(
        "yaw ramp {rate} rad/s: steady e_a (t ≥ 6 s) thesis law {:.3}° (2 asin(ψ̇/k_q) = {:.3}°), with ω_r feed-forward {:.4}°; e_p max {:.2} / {:.2} mm",
        thesis.ea_mean_late.to_degrees(),
        expected.to_degrees(),
        ff.ea_mean_late.to_degrees(),
        1e3 * thesis.ep_max,
        1e3 * ff.ep_max
    );
    assert!((thesis.ea_mean_late / expected - 1.0).abs() < 0.05);
    assert!(ff.ea_max_late < 0.02 * expected);
}

#[test]
fn closed_loop_recovers_from_initial_offset() {
    let dq = UnitQuaternion::from_euler_angles(0.15, -0.1, 0.3);
    for init_meas in [true, false] {
        let opts = HcOptions {
            init_q_d_from_measurement: init_meas,
            ..Default::default()
        };
        let s = closed_loop(
            TestRef::standard,
            opts,
            14.0,
            Vector3::new(0.3, -0.2, 0.2),
            dq,
            11.0,
        );
        eprintln!(
            "HC from offset (0.3, −0.2, 0.2) m and {:.1}°, q_d from {}: e_p max {:.3} m, t ≥ 11 s max {:.2} mm; e_a max {:.2}°, t ≥ 11 s max {:.4}°; max u {:.0} Hz² (ū = {:.0})",
            dq.angle().to_degrees(),
            if init_meas { "q" } else { "q_r" },
            s.ep_max,
            1e3 * s.ep_max_late,
            s.ea_max.to_degrees(),
            s.ea_max_late.to_degrees(),
            s.u_max,
            presets::CH4_UMAX
        );
        assert!(s.ep_max_late < 0.01);
        assert!(s.ea_max_late < 0.5f64.to_radians());
    }
}
