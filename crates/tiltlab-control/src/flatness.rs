//! Differential-flatness (DF) map of the STH, thesis (4.2)–(4.7).
//!
//! With the state x = [p; v; δ; ω] ∈ ℝ¹² (p, v in 𝓕_W; δ = (φ, θ, ψ) ZYX; ω in 𝓕_B), the
//! model (1.12) reads (4.2)–(4.4)
//!
//! ```text
//! ṗ = v,   v̇ = μ₁/m − g e₃,   δ̇ = W(δ)⁻¹ ω,   ω̇ = J⁻¹ μ₂,
//! μ = [μ₁; μ₂] = [R(δ) F u;  M u − ω × J ω]                          (4.4)
//! ```
//!
//! (μ₁: total rotor force in 𝓕_W, N; μ₂: net body moment, N·m). With the flat output
//! y = [p; δ] (4.5) every state and input follows from y and its derivatives:
//!
//! ```text
//! x_r = [p_r; ṗ_r; δ_r; W(δ_r) δ̇_r]                                  (4.6), corrected
//! μ_r = [m (p̈_r + g e₃);  J ω̇_r]                                     (g_μ)
//! u_r = [F; M]⁺ [m R(δ_r)ᵀ (p̈_r + g e₃);  J ω̇_r + ω_r × J ω_r]       (4.7)
//! ```
//!
//! and, for any state x and flat input μ, the inversion of (4.4) is
//! u = [F; M]⁺ [R(δ)ᵀ μ₁; μ₂ + ω × J ω] ([`FlatInverse`]).
//!
//! **Thesis discrepancy.** (4.6) prints ω = W(δ)⁻¹ δ̇ in the angular-velocity block, but (1.11)
//! defines ω = W(δ) δ̇ (and (4.3) correctly has δ̇ = W(δ)⁻¹ ω). We use W(δ); the literal form is
//! available as [`AngularRateMap::ThesisLiteral`] for reproduction studies only. The two agree
//! whenever φ = θ = 0 (W = I).
//!
//! [F; M]⁺ is the inverse for n = 6 and the minimum-norm right inverse Cᵀ(CCᵀ)⁻¹ for n > 6
//! (rank [F; M] < 6 is refused). It is computed once in [`FlatInverse::new`]; the per-call
//! methods use fixed-size types and write into the caller's buffer (no allocation).

use nalgebra::{Dyn, Matrix3, OMatrix, U6, Vector3, Vector6};
use tiltlab_model::{
    EulerState, ModelError, Platform, RigidBody,
    dynamics::{euler_rate_matrix, rotation_from_euler},
};

use crate::{ControlError, ReferenceSample};

/// Which map from δ̇_r to the reference angular velocity ω_r the DF transformation uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AngularRateMap {
    /// ω_r = W(δ_r) δ̇_r (1.11), with ω̇_r = W δ̈_r + Ẇ δ̇_r — the consistent choice (default).
    #[default]
    Correct,
    /// ω_r = W(δ_r)⁻¹ δ̇_r as printed in (4.6), with ω̇_r its exact time derivative
    /// W⁻¹ (δ̈_r − Ẇ W⁻¹ δ̇_r). Not a valid DF map when φ_r or θ_r ≠ 0: with a yaw ramp at
    /// constant tilt it leaves a steady attitude error ∝ the ramp slope (cf. thesis Fig. 4.5).
    /// For reproduction studies only; singular at |cos θ_r| = 0.
    ThesisLiteral,
}

/// ω_r and ω̇_r (𝓕_B, rad/s, rad/s²) of a reference under `map`.
pub fn reference_rates(r: &ReferenceSample, map: AngularRateMap) -> (Vector3<f64>, Vector3<f64>) {
    match map {
        AngularRateMap::Correct => (r.omega, r.omega_dot),
        AngularRateMap::ThesisLiteral => {
            let w = euler_rate_matrix(&r.delta);
            let w_inv = w
                .try_inverse()
                .unwrap_or_else(|| Matrix3::from_element(f64::NAN));
            let w_dot = crate::reference::euler_rate_matrix_dot(&r.delta, &r.delta_dot);
            let omega = w_inv * r.delta_dot;
            // d/dt W⁻¹ = −W⁻¹ Ẇ W⁻¹.
            let omega_dot = w_inv * (r.delta_ddot - w_dot * omega);
            (omega, omega_dot)
        }
    }
}

/// The reference state x_r = [p_r; ṗ_r; δ_r; ω_r] of (4.6) with ω_r = W(δ_r) δ̇_r (see the
/// [module docs](self) for the discrepancy with the printed (4.6)).
pub fn flat_state(r: &ReferenceSample) -> [f64; 12] {
    flat_state_with(r, AngularRateMap::Correct)
}

/// [`flat_state`] under a chosen [`AngularRateMap`].
pub fn flat_state_with(r: &ReferenceSample, map: AngularRateMap) -> [f64; 12] {
    let (omega, _) = reference_rates(r, map);
    let mut x = [0.0; 12];
    for (k, v) in [r.p, r.v, r.delta, omega].iter().enumerate() {
        x[3 * k..3 * k + 3].copy_from_slice(v.as_slice());
    }
    x
}

/// x_r of [`flat_state`] as an [`EulerState`] (the model's Euler-angle state (1.10)).
pub fn flat_euler_state(r: &ReferenceSample) -> EulerState {
    EulerState {
        p: r.p,
        v: r.v,
        delta: r.delta,
        omega: r.omega,
    }
}

/// The reference flat input μ_r = g_μ(y, ẏ, ÿ) = [m (p̈_r + g e₃); J ω̇_r] (N in 𝓕_W; N·m in
/// 𝓕_B): by (4.2)–(4.3), v̇ = μ₁/m − g e₃ and ω̇ = J⁻¹ μ₂.
pub fn flat_input(r: &ReferenceSample, body: &RigidBody) -> [f64; 6] {
    flat_input_with(r, body, AngularRateMap::Correct)
}

/// [`flat_input`] under a chosen [`AngularRateMap`].
pub fn flat_input_with(r: &ReferenceSample, body: &RigidBody, map: AngularRateMap) -> [f64; 6] {
    let (_, omega_dot) = reference_rates(r, map);
    let f = body.mass() * (r.a + Vector3::new(0.0, 0.0, body.gravity()));
    let tau = body.inertia() * omega_dot;
    [f.x, f.y, f.z, tau.x, tau.y, tau.z]
}

/// The reference rotor inputs u_r (Hz²) of (4.7). Convenience: builds a [`FlatInverse`] (and
/// allocates); in a loop use [`FlatInverse::reference_inputs`].
///
/// # Errors
/// As [`FlatInverse::new`].
pub fn flat_rotor_inputs(
    platform: &Platform,
    r: &ReferenceSample,
) -> Result<nalgebra::DVector<f64>, ControlError> {
    let inv = FlatInverse::new(platform)?;
    let mut u = nalgebra::DVector::zeros(inv.n_rotors());
    inv.reference_inputs(r, u.as_mut_slice())?;
    Ok(u)
}

/// The inversion of (4.4), u = [F; M]⁺ [R(δ)ᵀ μ₁; μ₂ + ω × J ω], with [F; M]⁺ precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatInverse {
    pinv: OMatrix<f64, Dyn, U6>,
    body: RigidBody,
}

impl FlatInverse {
    /// Precomputes [F; M]⁺ (n × 6) of `platform` by SVD: the inverse for n = 6, the
    /// minimum-norm right inverse for n > 6.
    ///
    /// # Errors
    /// [`ControlError::RankDeficient`] if rank [F; M] < 6 ([`Platform::allocation_rank`]);
    /// [`ControlError::Model`] if the platform has no inertia.
    pub fn new(platform: &Platform) -> Result<Self, ControlError> {
        let body = RigidBody::of_platform(platform)?;
        let rank = platform.allocation_rank();
        if rank < 6 {
            return Err(ControlError::RankDeficient {
                what: "[F; M]",
                rank,
                expected: 6,
            });
        }
        let pinv = platform
            .allocation_matrix()
            .svd(true, true)
            .pseudo_inverse(0.0)
            .map_err(|_| ControlError::Singular {
                what: "pseudo-inverse of [F; M]",
            })?;
        Ok(FlatInverse { pinv, body })
    }

    /// Number of rotors n.
    pub fn n_rotors(&self) -> usize {
        self.pinv.nrows()
    }
    /// [F; M]⁺ (n × 6, Hz²/N and Hz²/(N·m)).
    pub fn pseudo_inverse(&self) -> &OMatrix<f64, Dyn, U6> {
        &self.pinv
    }
    /// Mass, inertia and gravity used.
    pub fn body(&self) -> &RigidBody {
        &self.body
    }

    /// u = [F; M]⁺ w for a body wrench w = [f_c; τ_c] (N, N·m, 𝓕_B), into `u` (Hz²).
    ///
    /// # Errors
    /// [`ControlError::Model`] ([`ModelError::Dimension`]) if `u.len() ≠ n`.
    pub fn wrench_inputs(&self, wrench: &Vector6<f64>, u: &mut [f64]) -> Result<(), ControlError> {
        let n = self.n_rotors();
        if u.len() != n {
            return Err(ModelError::Dimension {
                field: "u",
                got: u.len(),
                expected: n,
            }
            .into());
        }
        for (i, ui) in u.iter_mut().enumerate() {
            *ui = self.pinv.row(i).transpose().dot(wrench);
        }
        Ok(())
    }

    /// The inversion of (4.4) at state `x` = [p; v; δ; ω]: u = [F; M]⁺ [R(δ)ᵀ μ₁; μ₂ + ω × J ω],
    /// into `u` (Hz²). Only δ and ω of `x` are used.
    ///
    /// # Errors
    /// As [`FlatInverse::wrench_inputs`].
    pub fn rotor_inputs(
        &self,
        x: &[f64; 12],
        mu: &[f64; 6],
        u: &mut [f64],
    ) -> Result<(), ControlError> {
        let delta = Vector3::new(x[6], x[7], x[8]);
        let omega = Vector3::new(x[9], x[10], x[11]);
        let r_wb = rotation_from_euler(&delta);
        self.inputs_at(&r_wb, &omega, mu, u)
    }

    /// As [`FlatInverse::rotor_inputs`] with the attitude given as the rotation R (body →
    /// world) and ω (𝓕_B, rad/s).
    ///
    /// # Errors
    /// As [`FlatInverse::wrench_inputs`].
    pub fn inputs_at(
        &self,
        r_wb: &Matrix3<f64>,
        omega: &Vector3<f64>,
        mu: &[f64; 6],
        u: &mut [f64],
    ) -> Result<(), ControlError> {
        let f_body = r_wb.transpose() * Vector3::new(mu[0], mu[1], mu[2]);
        let tau = Vector3::new(mu[3], mu[4], mu[5]) + omega.cross(&(self.body.inertia() * omega));
        let w = Vector6::new(f_body.x, f_body.y, f_body.z, tau.x, tau.y, tau.z);
        self.wrench_inputs(&w, u)
    }

    /// The reference inputs u_r of (4.7) for the sample `r`, into `u` (Hz²).
    ///
    /// # Errors
    /// As [`FlatInverse::wrench_inputs`].
    pub fn reference_inputs(&self, r: &ReferenceSample, u: &mut [f64]) -> Result<(), ControlError> {
        let mu = flat_input(r, &self.body);
        self.rotor_inputs(&flat_state(r), &mu, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::PoseReference;
    use crate::{Reference, reference::euler_rate_matrix_dot};
    use nalgebra::DMatrix;
    use tiltlab_model::{ExternalWrench, dynamics::euler_derivative, presets};
    use tiltlab_sim::{Purpose, Stream};

    fn ch4() -> Platform {
        presets::ch4_platform().expect("preset")
    }

    /// A random smooth reference: every flat-output component a sum of two sinusoids with
    /// analytic derivatives; roll/pitch amplitudes ≤ 0.5 rad, yaw unbounded.
    struct Sinusoids {
        coef: [[f64; 6]; 6],
    }
    impl Sinusoids {
        fn random(rng: &mut Stream) -> Self {
            let mut coef = [[0.0; 6]; 6];
            for (axis, c) in coef.iter_mut().enumerate() {
                let amp = match axis {
                    0..=2 => 3.0,
                    3 | 4 => 0.25,
                    _ => 2.0,
                };
                for k in 0..2 {
                    c[3 * k] = amp * (2.0 * rng.uniform() - 1.0);
                    c[3 * k + 1] = 0.2 + 2.0 * rng.uniform();
                    c[3 * k + 2] = 6.0 * rng.uniform();
                }
            }
            Sinusoids { coef }
        }
        /// `[x, ẋ, ẍ, x⃛]` of component `axis`.
        fn axis(&self, axis: usize, t: f64) -> [f64; 4] {
            let mut out = [0.0; 4];
            for k in 0..2 {
                let [a, w, ph] = [
                    self.coef[axis][3 * k],
                    self.coef[axis][3 * k + 1],
                    self.coef[axis][3 * k + 2],
                ];
                let (s, c) = (w * t + ph).sin_cos();
                out[0] += a * s;
                out[1] += a * w * c;
                out[2] -= a * w * w * s;
                out[3] -= a * w * w * w * c;
            }
            out
        }
    }
    impl Reference for Sinusoids {
        fn sample(&self, t: f64) -> ReferenceSample {
            let c: [[f64; 4]; 6] = std::array::from_fn(|axis| self.axis(axis, t));
            let v =
                |base: usize, k: usize| Vector3::new(c[base][k], c[base + 1][k], c[base + 2][k]);
            ReferenceSample::from_flat(
                [v(0, 0), v(0, 1), v(0, 2), v(0, 3)],
                v(3, 0),
                v(3, 1),
                v(3, 2),
            )
        }
    }

    /// |got − want| ≤ rtol · max(scale, |want|) componentwise.
    fn assert_close(what: &str, got: &Vector3<f64>, want: &Vector3<f64>, scale: f64, rtol: f64) {
        for i in 0..3 {
            let tol = rtol * scale.max(want[i].abs());
            assert!(
                (got[i] - want[i]).abs() <= tol,
                "{what}[{i}]: got {}, want {}, diff {:e} > {tol:e}",
                got[i],
                want[i],
                got[i] - want[i]
            );
        }
    }

    /// The model's derivative at (x_r, u_r) must be [ṗ_r, p̈_r, δ̇_r, ω̇_r].
    fn round_trip(platform: &Platform, inv: &FlatInverse, r: &ReferenceSample) -> f64 {
        let mut u = vec![0.0; platform.n_rotors()];
        inv.reference_inputs(r, &mut u).expect("u_r");
        let x = flat_euler_state(r);
        let xs = flat_state(r);
        assert_eq!(&xs[9..12], r.omega.as_slice());
        let body = inv.body();
        let d = euler_derivative(platform, body, &x, &u, &ExternalWrench::default()).expect("f");
        let g = body.gravity();
        assert_close("ṗ", &d.p, &r.v, 1.0, 1e-12);
        assert_close("v̇", &d.v, &r.a, g, 1e-9);
        assert_close("δ̇", &d.delta, &r.delta_dot, 1.0, 1e-9);
        assert_close("ω̇", &d.omega, &r.omega_dot, 1.0, 1e-9);
        // And (4.4) maps (x_r, u_r) back to μ_r.
        let (fc, tc) = tiltlab_model::dynamics::control_wrench(platform, &u).expect("wrench");
        let r_wb = rotation_from_euler(&r.delta);
        let mu = [r_wb * fc, tc - r.omega.cross(&(body.inertia() * r.omega))];
        let mu_r = flat_input(r, body);
        assert_close(
            "μ₁",
            &mu[0],
            &Vector3::new(mu_r[0], mu_r[1], mu_r[2]),
            10.0,
            1e-9,
        );
        assert_close(
            "μ₂",
            &mu[1],
            &Vector3::new(mu_r[3], mu_r[4], mu_r[5]),
            1.0,
            1e-9,
        );
        ((d.v - r.a).norm() / g).max((d.omega - r.omega_dot).norm())
    }

    #[test]
    fn df_round_trip_reproduces_model_derivatives() {
        let mut worst = 0.0_f64;
        for platform in [ch4(), presets::octarotor(0.4, 0.1).expect("preset")] {
            let inv = FlatInverse::new(&platform).expect("full rank");
            let refs = [
                PoseReference::ch4_scenario_ab().expect("AB"),
                PoseReference::ch4_scenario_c(&[15.0, 30.0, -20.0]).expect("C"),
            ];
            for reference in &refs {
                for k in 0..=600 {
                    let t = 0.1 * k as f64 + 0.0137;
                    worst = worst.max(round_trip(&platform, &inv, &reference.sample(t)));
                }
            }
            let mut rng = Stream::new(7, 0, Purpose::Other(41));
            for _ in 0..20 {
                let s = Sinusoids::random(&mut rng);
                for k in 0..50 {
                    let t = 0.37 * k as f64;
                    worst = worst.max(round_trip(&platform, &inv, &s.sample(t)));
                }
            }
        }
        eprintln!("DF round trip: worst |Δv̇|/g, |Δω̇| = {worst:e}");
    }

    #[test]
    fn pseudo_inverse_is_right_inverse_min_norm_and_rank_checked() {
        for platform in [ch4(), presets::octarotor(0.4, 0.1).expect("preset")] {
            let inv = FlatInverse::new(&platform).expect("full rank");
            let c = platform.allocation_matrix();
            let n = platform.n_rotors();
            let prod = &c * inv.pseudo_inverse();
            let scale = c.norm() * inv.pseudo_inverse().norm();
            assert!(
                (prod - nalgebra::Matrix6::identity()).amax() < 1e-12 * scale,
                "C C⁺ ≠ I"
            );
            // Minimum norm: C⁺ = Cᵀ (C Cᵀ)⁻¹ (rows of C⁺ in the row space of C).
            let cd = DMatrix::from_column_slice(6, n, c.as_slice());
            let gram = (&cd * cd.transpose()).try_inverse().expect("invertible");
            let mn = cd.transpose() * gram;
            let pd = DMatrix::from_column_slice(n, 6, inv.pseudo_inverse().as_slice());
            assert!((&mn - &pd).amax() < 1e-9 * pd.amax(), "not minimum-norm");
        }
        // Collinear hexarotor (α = 0): rank [F; M] = 4.
        let flat = presets::table_2_1(0.0).expect("preset");
        assert!(matches!(
            FlatInverse::new(&flat),
            Err(ControlError::RankDeficient { expected: 6, .. })
        ));
        let inv = FlatInverse::new(&ch4()).expect("ok");
        assert!(inv.wrench_inputs(&Vector6::zeros(), &mut [0.0; 5]).is_err());
    }

    #[test]
    fn hover_inputs_are_equal_thrust_split() {
        let platform = ch4();
        let s = ReferenceSample::from_flat(
            [
                Vector3::new(1.0, -2.0, 1.0),
                Vector3::zeros(),
                Vector3::zeros(),
                Vector3::zeros(),
            ],
            Vector3::zeros(),
            Vector3::zeros(),
            Vector3::zeros(),
        );
        let u = flat_rotor_inputs(&platform, &s).expect("u_r");
        let (fc, tc) = tiltlab_model::dynamics::control_wrench(&platform, u.as_slice()).expect("w");
        assert!((fc - Vector3::new(0.0, 0.0, platform.weight())).norm() < 1e-10);
        assert!(tc.norm() < 1e-12);
        let mean = u.mean();
        assert!(u.iter().all(|ui| (ui - mean).abs() < 1e-8 * mean), "{u}");
        eprintln!("hover u_h = {mean:.3} Hz², ‖u_h‖ = {:.3} Hz²", u.norm());
    }

    #[test]
    fn thesis_literal_map_agrees_at_zero_tilt_and_is_differentiated_exactly() {
        let d = Vector3::new(0.0, 0.0, 1.3);
        let dd = Vector3::new(0.0, 0.0, 0.4);
        let s = ReferenceSample::from_flat([Vector3::zeros(); 4], d, dd, Vector3::zeros());
        let (w, wd) = reference_rates(&s, AngularRateMap::ThesisLiteral);
        assert!((w - s.omega).norm() < 1e-15 && (wd - s.omega_dot).norm() < 1e-15);
        // With tilt, ω̇ of the literal map is the derivative of its ω.
        let delta = |t: f64| Vector3::new(0.2 * t.sin(), 0.1 + 0.1 * t.cos(), t);
        let delta_d = |t: f64| Vector3::new(0.2 * t.cos(), -0.1 * t.sin(), 1.0);
        let delta_dd = |t: f64| Vector3::new(-0.2 * t.sin(), -0.1 * t.cos(), 0.0);
        let sample = |t: f64| {
            ReferenceSample::from_flat([Vector3::zeros(); 4], delta(t), delta_d(t), delta_dd(t))
        };
        let lit = |t: f64| reference_rates(&sample(t), AngularRateMap::ThesisLiteral);
        let (t, h) = (0.8, 1e-5);
        let fd = (lit(t + h).0 - lit(t - h).0) / (2.0 * h);
        assert!((fd - lit(t).1).norm() < 1e-8, "{fd} vs {}", lit(t).1);
        assert!((lit(t).0 - sample(t).omega).norm() > 1e-3);
        // The literal ω is W⁻¹ δ̇, so W ω_lit = δ̇.
        let w = euler_rate_matrix(&delta(t));
        assert!((w * lit(t).0 - delta_d(t)).norm() < 1e-14);
        let _ = euler_rate_matrix_dot(&delta(t), &delta_d(t));
        let x = flat_state_with(&sample(t), AngularRateMap::ThesisLiteral);
        assert_eq!(&x[9..12], lit(t).0.as_slice());
    }
}
