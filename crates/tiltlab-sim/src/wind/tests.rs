//! Unit tests of the wind models: atmosphere, shear, Dryden spectra and filters, gust, drag,
//! and the wind of a run.

use super::dryden::*;
use super::*;
use crate::rng::Purpose;
use nalgebra::{Complex, Matrix2, Matrix4, Rotation3};
use std::f64::consts::{FRAC_1_SQRT_2, PI, SQRT_2};

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

// ----- atmosphere ----------------------------------------------------------------------

#[test]
fn coesa_table_values() {
    // U.S. Standard Atmosphere 1976, Part 4 tables (geometric altitude):
    // (Z m, T K, p Pa, ρ kg/m³)
    let table = [
        (-1000.0, 294.651, 1.13929e5, 1.3470),
        (0.0, 288.150, 1.01325e5, 1.2250),
        (1000.0, 281.651, 8.98763e4, 1.1117),
        (2000.0, 275.154, 7.95014e4, 1.0066),
        (5000.0, 255.676, 5.40482e4, 0.73643),
        (10000.0, 223.252, 2.64999e4, 0.41351),
        (11000.0, 216.774, 2.26999e4, 0.36480),
        (15000.0, 216.650, 1.21118e4, 0.19476),
        (20000.0, 216.650, 5.52929e3, 0.088910),
    ];
    for (z, t, p, rho) in table {
        let a = atmosphere(z);
        eprintln!(
            "COESA z = {z:>7} m: T {:.4} K, p {:.2} Pa, rho {:.6} kg/m3 (table {rho}), rel {:.1e}",
            a.temperature,
            a.pressure,
            a.density,
            rel(a.density, rho)
        );
        assert!(rel(a.density, rho) < 1e-4, "rho({z}) = {}", a.density);
        assert!(rel(a.temperature, t) < 1e-5, "T({z}) = {}", a.temperature);
        assert!(rel(a.pressure, p) < 1e-4, "p({z}) = {}", a.pressure);
        assert_eq!(air_density(z), a.density);
        assert_eq!(air_temperature(z), a.temperature);
        assert_eq!(air_pressure(z), a.pressure);
    }
    assert!(rel(atmosphere(0.0).speed_of_sound, 340.294) < 1e-5);
    assert!(rel(atmosphere(11000.0).speed_of_sound, 295.154) < 1e-5);
}

#[test]
fn atmosphere_is_continuous_at_the_tropopause_and_clamped_out_of_range() {
    let z11 = EARTH_RADIUS_M * 11_000.0 / (EARTH_RADIUS_M - 11_000.0);
    let below = atmosphere(z11 - 1e-6);
    let above = atmosphere(z11 + 1e-6);
    assert!(rel(below.pressure, above.pressure) < 1e-9);
    assert!(rel(below.temperature, above.temperature) < 1e-9);
    assert!((geopotential_altitude(ATMOSPHERE_MAX_ALTITUDE_M) - 20_000.0).abs() < 1e-6);
    assert_eq!(atmosphere(1e9), atmosphere(ATMOSPHERE_MAX_ALTITUDE_M));
    assert_eq!(
        atmosphere(f64::INFINITY),
        atmosphere(ATMOSPHERE_MAX_ALTITUDE_M)
    );
    assert_eq!(atmosphere(-1e7), atmosphere(ATMOSPHERE_MIN_ALTITUDE_M));
    assert_eq!(atmosphere(-7e6), atmosphere(ATMOSPHERE_MIN_ALTITUDE_M)); // near −r₀
    assert_eq!(atmosphere(f64::NAN), atmosphere(0.0));
    for z in [-1e300, -5000.0, 0.0, 3e4, f64::NEG_INFINITY] {
        let a = atmosphere(z);
        assert!(a.density.is_finite() && a.density > 0.0);
    }
    // Density decreases with altitude over the whole range.
    let mut last = f64::INFINITY;
    let mut z = ATMOSPHERE_MIN_ALTITUDE_M;
    while z <= ATMOSPHERE_MAX_ALTITUDE_M {
        let rho = air_density(z);
        assert!(rho < last);
        last = rho;
        z += 250.0;
    }
}

// ----- shear ---------------------------------------------------------------------------

#[test]
fn shear_profile() {
    let (w20, z0) = (10.0, Z0_CATEGORY_C_M);
    assert!((shear_speed(w20, z0, SHEAR_REFERENCE_HEIGHT_M) - w20).abs() < 1e-12);
    assert_eq!(shear_speed(w20, z0, 0.0), 0.0);
    assert_eq!(shear_speed(w20, z0, -3.0), 0.0);
    assert_eq!(shear_speed(w20, z0, z0), 0.0);
    assert_eq!(shear_speed(w20, z0, f64::NAN), 0.0);
    // Continuous at z0.
    assert!(shear_speed(w20, z0, z0 * (1.0 + 1e-9)) < 1e-8);
    // Monotone non-decreasing.
    let mut last = 0.0;
    for i in 0..=2000 {
        let h = f64::from(i) * 0.01;
        let u = shear_speed(w20, z0, h);
        assert!(u >= last, "h = {h}");
        last = u;
    }
    eprintln!(
        "shear: u(1 m) = {:.4} m/s, u(10 ft) = {:.4} m/s, u(20 ft) = {:.4} m/s",
        shear_speed(w20, z0, 1.0),
        shear_speed(w20, z0, 3.048),
        shear_speed(w20, z0, 6.096)
    );
    // Other flight phases, z0 = 2 ft.
    assert!((shear_speed(w20, Z0_OTHER_M, 6.096) - w20).abs() < 1e-12);
}

#[test]
fn mean_wind_follows_heading() {
    let cfg = WindConfig {
        shear_enabled: true,
        heading_rad: 0.5,
        ..WindConfig::none()
    };
    let wind = Wind::new(&cfg, Stream::new(1, 0, Purpose::Turbulence)).expect("config");
    let p = Vector3::new(3.0, -1.0, 6.096);
    let w = wind.velocity(0.0, &p);
    assert!((w - Vector3::new(0.5f64.cos(), 0.5f64.sin(), 0.0) * 10.0).norm() < 1e-12);
    let default = Wind::new(
        &WindConfig {
            shear_enabled: true,
            ..WindConfig::none()
        },
        Stream::new(1, 0, Purpose::Turbulence),
    )
    .expect("config");
    let w = default.velocity(0.0, &Vector3::new(0.0, 0.0, 1.0));
    assert!(w.x > 0.0 && w.y == 0.0 && w.z == 0.0);
}

// ----- gust ----------------------------------------------------------------------------

#[test]
fn gust_shape() {
    let g = GustConfig::thesis();
    let a = Vector3::new(2.0, 2.0, 1.0);
    assert_eq!(g.velocity(0.0), Vector3::zeros());
    assert_eq!(g.velocity(24.999), Vector3::zeros());
    assert_eq!(g.velocity(25.0), Vector3::zeros());
    assert_eq!(g.velocity(f64::NAN), Vector3::zeros());
    assert!((g.velocity(26.0) - a / 2.0).norm() < 1e-15);
    assert!((g.velocity(25.5) - a * 0.5 * (1.0 - (PI / 4.0).cos())).norm() < 1e-15);
    assert_eq!(g.velocity(27.0), a);
    assert_eq!(g.velocity(100.0), a);
    assert!((g.velocity(27.0 - 1e-9) - a).norm() < 1e-12);
    assert!(g.velocity(25.0 + 1e-9).norm() < 1e-12);
    // Monotone rise.
    let mut last = 0.0;
    for i in 0..=300 {
        let x = g.velocity(24.5 + f64::from(i) * 0.01).x;
        assert!(x >= last);
        last = x;
    }
}

// ----- force ---------------------------------------------------------------------------

fn force_config(drag: DragLaw) -> WindConfig {
    WindConfig {
        force_enabled: true,
        drag,
        ..WindConfig::none()
    }
}

#[test]
fn force_laws_and_area_limits() {
    let r = Rotation3::from_euler_angles(0.3, -0.2, 1.1).into_inner();
    let z_b: Vector3<f64> = r.column(2).into_owned();
    let x_b: Vector3<f64> = r.column(0).into_owned();
    let p = Vector3::new(0.0, 0.0, 1.0);
    let rho = air_density(1.0);
    for drag in [DragLaw::Quadratic { cd: 1.3 }, DragLaw::ThesisLinear] {
        let cfg = force_config(drag);
        let wind = Wind::new(&cfg, Stream::new(1, 0, Purpose::Turbulence)).expect("config");
        // Still air, vehicle at rest: zero.
        assert_eq!(wind.force(0.0, &p, &Vector3::zeros(), &r), Vector3::zeros());
        // Vehicle moving along -z_B: d_w = +z_B * 3, area A_u.
        for (dir, area) in [(z_b, 0.885), (-z_b, 0.885), (x_b, 0.111)] {
            let v = -dir * 3.0;
            let f = wind.force(0.0, &p, &v, &r);
            let d_w = dir * 3.0;
            assert!((cfg.invested_area(&d_w, &z_b) - area).abs() < 1e-12);
            let expect = match drag {
                DragLaw::Quadratic { cd } => d_w * (0.5 * rho * cd * area * 3.0),
                DragLaw::ThesisLinear => d_w * (rho * area),
            };
            assert!(
                (f - expect).norm() < 1e-12 * expect.norm(),
                "{f} vs {expect}"
            );
        }
        // Oblique: direction along d_w, area interpolated with |d_v|.
        let d_w = Vector3::new(1.0, -2.0, 0.5);
        let f = wind.force(0.0, &p, &(-d_w), &r);
        assert!(f.normalize().dot(&d_w.normalize()) > 1.0 - 1e-14);
        let dv = (d_w.normalize().dot(&z_b)).abs();
        let area = (1.0 - dv) * 0.111 + dv * 0.885;
        let mag = match drag {
            DragLaw::Quadratic { cd } => 0.5 * rho * cd * area * d_w.norm_squared(),
            DragLaw::ThesisLinear => rho * area * d_w.norm(),
        };
        assert!(rel(f.norm(), mag) < 1e-13);
    }
    // Zero relative velocity with wind: the vehicle moving with the air feels nothing.
    let cfg = WindConfig {
        shear_enabled: true,
        ..force_config(DragLaw::default())
    };
    let wind = Wind::new(&cfg, Stream::new(1, 0, Purpose::Turbulence)).expect("config");
    let v = wind.velocity(3.0, &p);
    let f = wind.force(3.0, &p, &v, &r);
    assert_eq!(f, Vector3::zeros());
    assert!(f.iter().all(|c| !c.is_nan()));
    // Bare law at d_w = 0.
    assert_eq!(
        cfg.drag_force(1.2, &Vector3::zeros(), &z_b),
        Vector3::zeros()
    );
}

#[test]
fn none_is_silent() {
    let cfg = WindConfig::none();
    assert_eq!(cfg, WindConfig::default());
    let stream = Stream::new(5, 2, Purpose::Turbulence);
    let mut wind = Wind::new(&cfg, stream.clone()).expect("config");
    let r = Rotation3::from_euler_angles(0.1, 0.2, 0.3).into_inner();
    for k in 0..100 {
        let t = f64::from(k) * 0.5;
        let p = Vector3::new(0.1 * t, 1.0, 0.2 * t);
        let v = Vector3::new(3.0, -4.0, 1.0);
        wind.advance(t, 0.5, &p, &v);
        assert_eq!(wind.force(t, &p, &v, &r), Vector3::zeros());
        assert_eq!(wind.velocity(t, &p), Vector3::zeros());
    }
    assert_eq!(wind.stream, stream, "none() must draw nothing");
}

#[test]
fn disabled_components_draw_nothing() {
    let stream = Stream::new(9, 4, Purpose::Turbulence);
    // Gust and shear only: nothing drawn.
    let cfg = WindConfig {
        turbulence_enabled: false,
        ..WindConfig::thesis_scenario_b()
    };
    let mut wind = Wind::new(&cfg, stream.clone()).expect("config");
    let p = Vector3::new(0.0, 0.0, 1.0);
    for k in 0..50 {
        wind.advance(f64::from(k) * 0.01, 0.01, &p, &Vector3::zeros());
    }
    assert_eq!(wind.stream, stream);
    // Turbulence with and without gust: identical turbulence.
    let with = WindConfig::thesis_scenario_b();
    let without = WindConfig { gust: None, ..with };
    let mut a = Wind::new(&with, stream.clone()).expect("config");
    let mut b = Wind::new(&without, stream.clone()).expect("config");
    for k in 0..3000 {
        let t = f64::from(k) * 0.01;
        a.advance(t, 0.01, &p, &Vector3::zeros());
        b.advance(t, 0.01, &p, &Vector3::zeros());
        assert_eq!(a.turbulence(&p), b.turbulence(&p));
    }
    assert_eq!(a.stream, b.stream);
    assert!(
        (a.velocity(30.0, &p) - b.velocity(30.0, &p) - Vector3::new(2.0, 2.0, 1.0)).norm() < 1e-12
    );
    // Non-positive / NaN dt: no draw.
    let before = a.clone();
    a.advance(0.0, 0.0, &p, &Vector3::zeros());
    a.advance(0.0, -1.0, &p, &Vector3::zeros());
    a.advance(0.0, f64::NAN, &p, &Vector3::zeros());
    assert_eq!(a, before);
}

#[test]
fn validate_rejects_bad_configs() {
    assert!(WindConfig::thesis_scenario_b().validate().is_ok());
    assert!(WindConfig::none().validate().is_ok());
    let b = WindConfig::thesis_scenario_b();
    let bad = [
        WindConfig { w20: -1.0, ..b },
        WindConfig { w20: f64::NAN, ..b },
        WindConfig { z0_m: 0.0, ..b },
        WindConfig { z0_m: 7.0, ..b },
        WindConfig {
            heading_rad: f64::INFINITY,
            ..b
        },
        WindConfig { v_min: 0.0, ..b },
        WindConfig {
            gust: Some(GustConfig {
                t_rise: 0.0,
                ..GustConfig::thesis()
            }),
            ..b
        },
        WindConfig {
            gust: Some(GustConfig {
                amplitude: Vector3::new(1.0, f64::NAN, 0.0),
                ..GustConfig::thesis()
            }),
            ..b
        },
        WindConfig {
            area_upper: -0.1,
            ..b
        },
        WindConfig {
            drag: DragLaw::Quadratic { cd: -1.0 },
            ..b
        },
        WindConfig {
            ground_altitude_m: f64::NAN,
            ..b
        },
    ];
    for c in bad {
        let e = c.validate();
        assert!(matches!(e, Err(SimError::BadConfig { .. })), "{c:?}");
        assert!(Wind::new(&c, Stream::new(0, 0, Purpose::Turbulence)).is_err());
    }
}

#[test]
fn wind_is_clone_and_send() {
    fn check<T: Clone + Send + 'static>() {}
    check::<Wind>();
    check::<WindConfig>();
}

// ----- discretisation ------------------------------------------------------------------

/// Normalised continuous second-order system (A, B).
fn second_order_ab(a: f64) -> (Matrix2<f64>, nalgebra::Vector2<f64>) {
    (
        Matrix2::new(-a, SQRT_2 * a, 0.0, -a),
        nalgebra::Vector2::new(0.0, (2.0 * a).sqrt()),
    )
}

/// Van Loan (1978): exp([[−A, BBᵀ], [0, Aᵀ]] h) = [[·, F₁₂], [0, F₂₂]], Φ = F₂₂ᵀ, Q = Φ F₁₂.
fn van_loan(
    a_m: &Matrix2<f64>,
    b: &nalgebra::Vector2<f64>,
    h: f64,
) -> (Matrix2<f64>, Matrix2<f64>) {
    let mut m = Matrix4::zeros();
    m.fixed_view_mut::<2, 2>(0, 0).copy_from(&(-a_m * h));
    m.fixed_view_mut::<2, 2>(0, 2)
        .copy_from(&(b * b.transpose() * h));
    m.fixed_view_mut::<2, 2>(2, 2)
        .copy_from(&(a_m.transpose() * h));
    let f = m.exp();
    let phi = f.fixed_view::<2, 2>(2, 2).transpose();
    let q = phi * f.fixed_view::<2, 2>(0, 2);
    (phi, q)
}

/// Composite Simpson rule of ∫₀^h e^{As} B Bᵀ e^{Aᵀs} ds, e^{As} by nalgebra's `exp`.
fn simpson_q(a_m: &Matrix2<f64>, b: &nalgebra::Vector2<f64>, h: f64, n: usize) -> Matrix2<f64> {
    let f = |s: f64| {
        let e = (a_m * s).exp();
        let eb = e * b;
        eb * eb.transpose()
    };
    let ds = h / n as f64;
    let mut acc = f(0.0) + f(h);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        acc += f(i as f64 * ds) * w;
    }
    acc * (ds / 3.0)
}

#[test]
fn closed_form_discretisation_matches_van_loan_and_quadrature() {
    let cases = [
        (0.372, 0.01),
        (2.81, 0.01),
        (0.01, 0.001),
        (3.0, 2.0),
        (50.0, 0.01),
        (0.25, 1.0),
        (0.2501, 1.0),
        (0.8, 0.5),
        (1e3, 0.01),
    ];
    let mut worst: f64 = 0.0;
    for (a, h) in cases {
        let x = 2.0 * a * h;
        let s = second_order_step(x);
        let (am, b) = second_order_ab(a);
        let (phi_vl, q_vl) = van_loan(&am, &b, h);
        let phi_exp = (am * h).exp();
        let phi_cf = Matrix2::new(s.phi_diag, s.phi_12, 0.0, s.phi_diag);
        let q_cf = Matrix2::new(s.q[0], s.q[1], s.q[1], s.q[2]);
        let e_phi = (phi_cf - phi_exp)
            .abs()
            .max()
            .max((phi_cf - phi_vl).abs().max());
        let e_q = (q_cf - q_vl).abs().max();
        let q_simp = simpson_q(&am, &b, h, if x > 5.0 { 20_000 } else { 2000 });
        let e_simp = (q_cf - q_simp).abs().max();
        eprintln!(
            "2nd order a = {a}, dt = {h}: |dPhi| {e_phi:.1e}, |dQ| Van Loan {e_q:.1e}, Simpson {e_simp:.1e}"
        );
        assert!(e_phi < 1e-10 && e_q < 1e-10 && e_simp < 1e-10);
        worst = worst.max(e_phi).max(e_q).max(e_simp);
        // Cholesky factor reproduces Q.
        let [l11, l21, l22] = s.chol;
        let l = Matrix2::new(l11, 0.0, l21, l22);
        assert!((l * l.transpose() - q_cf).abs().max() < 1e-15);
        // Stationarity: Q = P∞ − Φ P∞ Φᵀ, and A P∞ + P∞ Aᵀ + B Bᵀ = 0.
        let p_inf = Matrix2::new(1.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2, 1.0);
        assert!(
            (p_inf - phi_cf * p_inf * phi_cf.transpose() - q_cf)
                .abs()
                .max()
                < 1e-14
        );
        assert!(
            (am * p_inf + p_inf * am.transpose() + b * b.transpose())
                .abs()
                .max()
                < 1e-12 * a
        );

        // First order: A = −a, B = √(2a).
        let (phi1, sq1) = first_order_step(x);
        let am1 = Matrix2::new(-a, 0.0, 0.0, -1.0); // decoupled dummy second state
        let b1 = nalgebra::Vector2::new((2.0 * a).sqrt(), 0.0);
        let (phi_vl1, q_vl1) = van_loan(&am1, &b1, h);
        assert!((phi1 - phi_vl1[(0, 0)]).abs() < 1e-10);
        assert!((sq1 * sq1 - q_vl1[(0, 0)]).abs() < 1e-10);
        assert!((1.0 - phi1 * phi1 - sq1 * sq1).abs() < 1e-15);
    }
    eprintln!("closed form vs numerical: worst abs error {worst:.1e}");
}

#[test]
fn incomplete_gamma_branches_agree() {
    // Series (x < 0.5) and closed form agree around the switch, and the series keeps full
    // relative accuracy for tiny x.
    for x in [0.3, 0.45, 0.4999] {
        let s = gamma_p123(x);
        let e = (-x).exp();
        let closed = [
            1.0 - e,
            1.0 - e * (1.0 + x),
            1.0 - e * (1.0 + x + 0.5 * x * x),
        ];
        for n in 0..3 {
            assert!(rel(s[n], closed[n]) < 1e-13, "x {x}, n {}", n + 1);
        }
    }
    let x = 1e-6;
    let s = gamma_p123(x);
    // Leading terms of e^{−x} Σ_{k≥n} x^k/k!.
    assert!(rel(s[2], x * x * x / 6.0 * (1.0 - 0.75 * x)) < 1e-11);
    assert!(rel(s[1], x * x / 2.0 * (1.0 - 2.0 * x / 3.0)) < 1e-11);
    let big = second_order_step(f64::INFINITY);
    assert!(big.phi_diag < 1e-300 && big.phi_12 < 1e-300);
    assert!(big.q.iter().chain(big.chol.iter()).all(|v| v.is_finite()));
}

#[test]
fn realisation_has_the_dryden_transfer_functions() {
    // C (jω − A)⁻¹ B = √π H(jω) for the normalised realisations (unit-intensity noise).
    let (sigma, l, vel) = (1.7, 23.0, 8.6);
    let a = vel / l;
    let (am, b) = second_order_ab(a);
    for omega in [0.0, 0.01, 0.3, 1.0, 5.0, 40.0] {
        let s = Complex::new(0.0, omega);
        // (sI − A)⁻¹ for upper-triangular A: [[1/(s+a), √2a/(s+a)²], [0, 1/(s+a)]].
        let d = s + a;
        let r11 = d.inv();
        let r12 = Complex::new(am[(0, 1)], 0.0) / (d * d);
        let g =
            (Complex::new(C2ND[0], 0.0) * r12 + Complex::new(C2ND[1], 0.0) * r11) * b[1] * sigma;
        let tau = l / vel;
        let h = (1.0 + s * (SQRT_3 * tau)) / ((1.0 + s * tau) * (1.0 + s * tau))
            * (sigma * (l / (PI * vel)).sqrt());
        assert!(
            (g - h * PI.sqrt()).norm() < 1e-12 * h.norm(),
            "omega {omega}"
        );
        assert!(
            rel(
                g.norm_sqr(),
                PI * dryden_psd_transverse(omega, sigma, l, vel)
            ) < 1e-12
        );
        // First order.
        let g1 = (2.0 * a).sqrt() / d * sigma;
        let h1 = (sigma * (2.0 * l / (PI * vel)).sqrt()) / (1.0 + s * tau);
        assert!((g1 - h1 * PI.sqrt()).norm() < 1e-12 * h1.norm());
        assert!(
            rel(
                g1.norm_sqr(),
                PI * dryden_psd_longitudinal(omega, sigma, l, vel)
            ) < 1e-12
        );
    }
    // Output weights give unit stationary variance: Cᵀ P∞ C = 1.
    let c = nalgebra::Vector2::new(C2ND[0], C2ND[1]);
    let p_inf = Matrix2::new(1.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2, 1.0);
    assert!(((c.transpose() * p_inf * c)[(0, 0)] - 1.0).abs() < 1e-15);
    assert!((C2ND[1] - 1.5f64.sqrt()).abs() < 1e-16);
}

#[test]
fn covariance_stays_stationary_while_parameters_change() {
    // Propagate P ← Φ P Φᵀ + Q with a different (h, V) every step: P stays P∞.
    let p_inf = Matrix2::new(1.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2, 1.0);
    let mut p = p_inf;
    let mut p1 = 1.0;
    let mut st = Stream::new(3, 0, Purpose::Other(7));
    for _ in 0..10_000 {
        let x = 10f64.powf(-6.0 + 7.0 * st.uniform());
        let s = second_order_step(x);
        let phi = Matrix2::new(s.phi_diag, s.phi_12, 0.0, s.phi_diag);
        p = phi * p * phi.transpose() + Matrix2::new(s.q[0], s.q[1], s.q[1], s.q[2]);
        let (f, q) = first_order_step(x);
        p1 = f * f * p1 + q * q;
    }
    eprintln!(
        "after 10000 random-parameter steps: |P - Pinf| = {:.1e}",
        (p - p_inf).abs().max()
    );
    assert!((p - p_inf).abs().max() < 1e-12);
    assert!((p1 - 1.0).abs() < 1e-12);
}

#[test]
fn dryden_parameters() {
    let d = dryden_low_altitude(10.0, 1000.0 * FOOT_M);
    // At 1000 ft: 0.177 + 0.823 = 1, so L_u = L_v = L_w = h and σ_u = σ_w.
    assert!(rel(d.l_u, 304.8) < 1e-12 && rel(d.l_w, 304.8) < 1e-12);
    assert!(rel(d.sigma_u, 1.0) < 1e-12 && rel(d.sigma_w, 1.0) < 1e-12);
    let d10 = dryden_low_altitude(10.0, 3.048);
    let expect_l = 10.0 / (0.177f64 + 0.00823).powf(1.2) * FOOT_M;
    assert!(rel(d10.l_u, expect_l) < 1e-12 && d10.l_v == d10.l_u);
    assert!(rel(d10.sigma_u, 1.0 / (0.177f64 + 0.00823).powf(0.4)) < 1e-12);
    assert!(rel(d10.l_w, 3.048) < 1e-12);
    // Clamp below 10 ft and above 1000 ft, NaN → 10 ft.
    assert_eq!(dryden_low_altitude(10.0, 0.0), d10);
    assert_eq!(dryden_low_altitude(10.0, -5.0), d10);
    assert_eq!(dryden_low_altitude(10.0, f64::NAN), d10);
    assert_eq!(dryden_low_altitude(10.0, 1e4), d);
    eprintln!(
        "Dryden at 10 ft, W20 = 10 m/s: L_u = L_v = {:.3} m, L_w = {:.3} m, sigma_u = sigma_v = {:.4} m/s, sigma_w = {:.4} m/s",
        d10.l_u, d10.l_w, d10.sigma_u, d10.sigma_w
    );
    // The PSDs integrate to σ² (trapezoid on a log grid).
    let (sigma, l, vel) = (1.3, 20.0, 7.0);
    let (mut iu, mut iv) = (0.0, 0.0);
    let n = 200_000;
    let (lo, hi): (f64, f64) = (1e-6, 1e6);
    let mut prev = (
        lo,
        dryden_psd_longitudinal(lo, sigma, l, vel),
        dryden_psd_transverse(lo, sigma, l, vel),
    );
    for i in 1..=n {
        let w = lo * (hi / lo).powf(f64::from(i) / f64::from(n));
        let cur = (
            w,
            dryden_psd_longitudinal(w, sigma, l, vel),
            dryden_psd_transverse(w, sigma, l, vel),
        );
        iu += 0.5 * (cur.1 + prev.1) * (cur.0 - prev.0);
        iv += 0.5 * (cur.2 + prev.2) * (cur.0 - prev.0);
        prev = cur;
    }
    assert!(rel(iu, sigma * sigma) < 1e-4, "{iu}");
    assert!(rel(iv, sigma * sigma) < 1e-4, "{iv}");
}

// ----- spectra -------------------------------------------------------------------------

/// In-place iterative radix-2 FFT (forward, e^{−2πikn/N}); `tw` = e^{−2πik/N}, k < N/2.
fn fft(re: &mut [f64], im: &mut [f64], tw: &[(f64, f64)]) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n && tw.len() == n / 2);
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let half = len / 2;
        let stride = n / len;
        for start in (0..n).step_by(len) {
            for k in 0..half {
                let (c, s) = tw[k * stride];
                let (i, j) = (start + k, start + k + half);
                let tr = re[j] * c - im[j] * s;
                let ti = re[j] * s + im[j] * c;
                re[j] = re[i] - tr;
                im[j] = im[i] - ti;
                re[i] += tr;
                im[i] += ti;
            }
        }
        len <<= 1;
    }
}

fn twiddles(n: usize) -> Vec<(f64, f64)> {
    (0..n / 2)
        .map(|k| {
            let (s, c) = (-2.0 * PI * k as f64 / n as f64).sin_cos();
            (c, s)
        })
        .collect()
}

#[test]
fn fft_matches_naive_dft() {
    let n = 16;
    let x: Vec<f64> = (0..n)
        .map(|i| ((i * i) as f64 * 0.37).sin() + 0.1 * i as f64)
        .collect();
    let mut re = x.clone();
    let mut im = vec![0.0; n];
    fft(&mut re, &mut im, &twiddles(n));
    for k in 0..n {
        let (mut sr, mut si) = (0.0, 0.0);
        for (i, xi) in x.iter().enumerate() {
            let ang = -2.0 * PI * (k * i) as f64 / n as f64;
            sr += xi * ang.cos();
            si += xi * ang.sin();
        }
        assert!((re[k] - sr).abs() < 1e-12 && (im[k] - si).abs() < 1e-12);
    }
}

/// Welch estimate of the one-sided PSD per rad/s (Hann window, 50 % overlap), at
/// ω_k = 2πk/(M dt), k = 0..=M/2: Φ̂_k = dt ⟨|X_k|²⟩ / (π Σ w²).
fn welch(x: &[f64], m: usize, dt: f64) -> Vec<f64> {
    let tw = twiddles(m);
    let win: Vec<f64> = (0..m)
        .map(|i| 0.5 * (1.0 - (2.0 * PI * i as f64 / m as f64).cos()))
        .collect();
    let u: f64 = win.iter().map(|w| w * w).sum();
    let mut acc = vec![0.0; m / 2 + 1];
    let mut segments = 0usize;
    let mut re = vec![0.0; m];
    let mut im = vec![0.0; m];
    let mut start = 0;
    while start + m <= x.len() {
        for i in 0..m {
            re[i] = x[start + i] * win[i];
            im[i] = 0.0;
        }
        fft(&mut re, &mut im, &tw);
        for (k, a) in acc.iter_mut().enumerate() {
            *a += re[k] * re[k] + im[k] * im[k];
        }
        segments += 1;
        start += m / 2;
    }
    acc.iter()
        .map(|a| dt * a / (segments as f64 * PI * u))
        .collect()
}

/// Turbulence components (u, v, w) in the mean-wind axes of `n` steps at fixed p, v.
fn turbulence_series(
    cfg: &WindConfig,
    stream: Stream,
    n: usize,
    dt: f64,
    p: &Vector3<f64>,
    v: &Vector3<f64>,
) -> [Vec<f64>; 3] {
    let mut wind = Wind::new(cfg, stream).expect("config");
    let (e_u, e_v) = (wind.e_u, wind.e_v);
    let mut out = [
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    ];
    for k in 0..n {
        let t = k as f64 * dt;
        let w = wind.turbulence(p);
        out[0].push(w.dot(&e_u));
        out[1].push(w.dot(&e_v));
        out[2].push(w.z);
        wind.advance(t, dt, p, v);
    }
    out
}

#[test]
fn dryden_spectrum_and_variance_match_the_model() {
    // Constant h = 10 ft (shortest scale lengths), vehicle hovering in the W20 = 10 m/s shear
    // (V = u_shear(10 ft) ≈ 8.58 m/s), dt = 0.01 s, 2^19 samples (≈ 87 min).
    let cfg = WindConfig {
        shear_enabled: true,
        turbulence_enabled: true,
        heading_rad: 0.4,
        ..WindConfig::none()
    };
    let dt = 0.01;
    let n = 1 << 19;
    let h = 10.0 * FOOT_M;
    let p = Vector3::new(0.0, 0.0, h);
    let vveh = Vector3::zeros();
    let series = turbulence_series(
        &cfg,
        Stream::new(2024, 0, Purpose::Turbulence),
        n,
        dt,
        &p,
        &vveh,
    );
    let params = dryden_low_altitude(cfg.w20, h);
    let vel = shear_speed(cfg.w20, cfg.z0_m, h).max(cfg.v_min);
    let m = 1 << 13;
    let d_omega = 2.0 * PI / (m as f64 * dt);
    // Segments of M = 2^13 samples (81.92 s, bin width 0.0122 Hz), 127 half-overlapping.
    // 8 roughly log-spaced bands from bin 4 (0.049 Hz) to bin 410 (5.0 Hz = Nyquist / 10,
    // where aliasing adds < 0.6 % to the continuous PSD); the lowest band has 6 bins so that
    // each band's estimate has a relative standard error of about 6 % or less.
    let edges: [usize; 9] = [4, 10, 18, 32, 56, 100, 180, 320, 410];
    let n_bands = edges.len() - 1;
    let names = ["u", "v", "w"];
    let sig = [params.sigma_u, params.sigma_v, params.sigma_w];
    let len = [params.l_u, params.l_v, params.l_w];
    let mut worst_band: f64 = 0.0;
    for c in 0..3 {
        let x = &series[c];
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|y| (y - mean) * (y - mean)).sum::<f64>() / n as f64;
        let var_ratio = var / (sig[c] * sig[c]);
        let psd = welch(x, m, dt);
        let model = |k: usize| {
            let w = k as f64 * d_omega;
            if c == 0 {
                dryden_psd_longitudinal(w, sig[c], len[c], vel)
            } else {
                dryden_psd_transverse(w, sig[c], len[c], vel)
            }
        };
        let mut ratios = Vec::new();
        for b in 0..n_bands {
            let (k0, k1) = (edges[b], edges[b + 1]);
            let est: f64 = (k0..k1).map(|k| psd[k]).sum();
            let mdl: f64 = (k0..k1).map(model).sum();
            ratios.push(est / mdl);
        }
        eprintln!(
            "Dryden {}: sigma {:.4} m/s, L {:.3} m, V {:.3} m/s; var/sigma^2 = {:.4}; band PSD ratios (bins {:?}): {:?}",
            names[c],
            sig[c],
            len[c],
            vel,
            var_ratio,
            edges,
            ratios
                .iter()
                .map(|r| (r * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>()
        );
        assert!(
            (var_ratio - 1.0).abs() < 0.10,
            "{} variance ratio {var_ratio}",
            names[c]
        );
        for (b, r) in ratios.iter().enumerate() {
            worst_band = worst_band.max((r - 1.0).abs());
            assert!((r - 1.0).abs() < 0.20, "{} band {b}: ratio {r}", names[c]);
        }
    }
    eprintln!("Dryden PSD: worst band deviation {:.3}", worst_band);
}

#[test]
fn turbulence_is_deterministic_per_stream() {
    let cfg = WindConfig::thesis_scenario_b();
    let p = Vector3::new(0.5, -0.2, 1.0);
    let v = Vector3::new(0.3, 0.1, 0.0);
    let a = turbulence_series(
        &cfg,
        Stream::new(11, 3, Purpose::Turbulence),
        2000,
        0.001,
        &p,
        &v,
    );
    let b = turbulence_series(
        &cfg,
        Stream::new(11, 3, Purpose::Turbulence),
        2000,
        0.001,
        &p,
        &v,
    );
    let c = turbulence_series(
        &cfg,
        Stream::new(11, 4, Purpose::Turbulence),
        2000,
        0.001,
        &p,
        &v,
    );
    for comp in 0..3 {
        let bits = |s: &Vec<f64>| s.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a[comp]), bits(&b[comp]));
        assert_ne!(bits(&a[comp]), bits(&c[comp]));
    }
    // Clones continue identically.
    let mut w1 = Wind::new(&cfg, Stream::new(1, 1, Purpose::Turbulence)).expect("config");
    w1.advance(0.0, 0.01, &p, &v);
    let mut w2 = w1.clone();
    for k in 0..100 {
        let t = f64::from(k) * 0.01;
        w1.advance(t, 0.01, &p, &v);
        w2.advance(t, 0.01, &p, &v);
    }
    assert_eq!(w1, w2);
    let r = Matrix3::identity();
    assert_eq!(w1.force(1.0, &p, &v, &r), w2.force(1.0, &p, &v, &r));
}

#[test]
fn scenario_b_force_is_finite_and_plausible() {
    let cfg = WindConfig::thesis_scenario_b();
    let mut wind = Wind::new(&cfg, Stream::new(42, 0, Purpose::Turbulence)).expect("config");
    let r = Matrix3::identity();
    let mut max_f: f64 = 0.0;
    let mut mean_fx = 0.0;
    let steps = 60_000;
    for k in 0..steps {
        let t = f64::from(k) * 1e-3;
        let p = Vector3::new(2.0 * (0.5 * t).cos(), 2.0 * (0.5 * t).sin(), 1.0);
        let v = Vector3::new(-(0.5 * t).sin(), (0.5 * t).cos(), 0.0);
        let f = wind.force(t, &p, &v, &r);
        assert!(f.iter().all(|c| c.is_finite()));
        max_f = max_f.max(f.norm());
        mean_fx += f.x / f64::from(steps);
        wind.advance(t, 1e-3, &p, &v);
    }
    eprintln!("scenario B, 60 s circle at 1 m: mean F_x = {mean_fx:.3} N, max |F| = {max_f:.3} N");
    // Mean wind ≈ 8.1 m/s at 1 m: ½ρC_dA_ℓ u² ≈ 4.5 N.
    assert!(mean_fx > 1.0 && mean_fx < 20.0);
}
