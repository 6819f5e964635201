//! Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797, low altitude): parameters, spectra and
//! the exact discretisation of the shaping filters with their stationary states.

use crate::rng::Stream;

use super::shear::FOOT_M;

// ---------------------------------------------------------------------------------------------
// Dryden turbulence: MIL-F-8785C §3.7.2 / MIL-HDBK-1797 low altitude (h < 1000 ft).
// ---------------------------------------------------------------------------------------------

/// Lowest height (m) at which the low-altitude Dryden scale lengths and intensities are
/// evaluated, 10 ft: below it the height is held at 10 ft so that L_w = h stays positive. The
/// 10 ft floor is the one of the MATLAB Aerospace Blockset Dryden blocks' low-altitude branch
/// (from their documentation's description; not checked against their source).
pub const DRYDEN_MIN_HEIGHT_M: f64 = 10.0 * FOOT_M;
/// Highest height (m) of the low-altitude Dryden model, 1000 ft: above it the 1000 ft values are
/// held (the medium/high-altitude model of MIL-F-8785C is not implemented).
pub const DRYDEN_MAX_HEIGHT_M: f64 = 1000.0 * FOOT_M;

/// Scale lengths and intensities of the Dryden turbulence at one height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrydenParams {
    /// Longitudinal scale length L_u (m).
    pub l_u: f64,
    /// Lateral scale length L_v (m).
    pub l_v: f64,
    /// Vertical scale length L_w (m).
    pub l_w: f64,
    /// Longitudinal intensity σ_u (m/s).
    pub sigma_u: f64,
    /// Lateral intensity σ_v (m/s).
    pub sigma_v: f64,
    /// Vertical intensity σ_w (m/s).
    pub sigma_w: f64,
}

/// Low-altitude Dryden parameters (MIL-F-8785C §3.7.2.3, MIL-HDBK-1797), with the height h in ft:
///
/// - L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2 (ft, converted to m);
/// - σ_w = 0.1 W₂₀, σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4.
///
/// `w20` is the wind speed at 20 ft (m/s), `height_m` the height above the ground (m), clamped
/// to [[`DRYDEN_MIN_HEIGHT_M`], [`DRYDEN_MAX_HEIGHT_M`]] = [10 ft, 1000 ft] (NaN: 10 ft).
pub fn dryden_low_altitude(w20: f64, height_m: f64) -> DrydenParams {
    let h_m = if height_m.is_nan() {
        DRYDEN_MIN_HEIGHT_M
    } else {
        height_m.clamp(DRYDEN_MIN_HEIGHT_M, DRYDEN_MAX_HEIGHT_M)
    };
    let h_ft = h_m / FOOT_M;
    let d = 0.177 + 0.000_823 * h_ft;
    let d04 = d.powf(0.4);
    let d12 = d04 * d04 * d04;
    let l_uv = h_ft / d12 * FOOT_M;
    let sigma_w = 0.1 * w20;
    let sigma_uv = sigma_w / d04;
    DrydenParams {
        l_u: l_uv,
        l_v: l_uv,
        l_w: h_m,
        sigma_u: sigma_uv,
        sigma_v: sigma_uv,
        sigma_w,
    }
}

/// One-sided power spectral density (m²/s² per rad/s) of the longitudinal Dryden component at
/// circular frequency `omega` (rad/s), MIL-F-8785C with Ω = ω/V:
///
/// Φ_u(ω) = σ² (2L/(πV)) / (1 + (Lω/V)²) = |H_u(jω)|², H_u(s) = σ √(2L/(πV)) / (1 + (L/V) s),
///
/// for intensity `sigma` (m/s), scale length `scale_length` L (m) and airspeed `airspeed` V
/// (m/s). Normalised so that ∫₀^∞ Φ_u dω = σ².
pub fn dryden_psd_longitudinal(omega: f64, sigma: f64, scale_length: f64, airspeed: f64) -> f64 {
    let x = scale_length * omega / airspeed;
    sigma * sigma * 2.0 * scale_length / (std::f64::consts::PI * airspeed) / (1.0 + x * x)
}

/// One-sided power spectral density (m²/s² per rad/s) of a transverse (lateral v or vertical w)
/// Dryden component at circular frequency `omega` (rad/s), MIL-F-8785C with Ω = ω/V:
///
/// Φ(ω) = σ² (L/(πV)) (1 + 3(Lω/V)²) / (1 + (Lω/V)²)² = |H(jω)|²,
/// H(s) = σ √(L/(πV)) (1 + (√3 L/V) s) / (1 + (L/V) s)²,
///
/// for intensity `sigma` (m/s), scale length `scale_length` L (m) and airspeed `airspeed` V
/// (m/s). Normalised so that ∫₀^∞ Φ dω = σ².
pub fn dryden_psd_transverse(omega: f64, sigma: f64, scale_length: f64, airspeed: f64) -> f64 {
    let x = scale_length * omega / airspeed;
    let d = 1.0 + x * x;
    sigma * sigma * scale_length / (std::f64::consts::PI * airspeed) * (1.0 + 3.0 * x * x) / (d * d)
}

/// √3.
pub(super) const SQRT_3: f64 = 1.732_050_807_568_877_2;
/// Output weights of the normalised second-order filter: y = σ (C₁ ξ₁ + C₂ ξ₂) with
/// C₁ = (1 − √3)/2, C₂ = √(3/2) (derivation at [`Wind::advance`](super::Wind::advance)).
pub(super) const C2ND: [f64; 2] = [(1.0 - SQRT_3) / 2.0, 1.224_744_871_391_589];
/// Cap on x = 2 a dt: beyond it e^{−x/2} underflows and the step is white noise anyway.
pub(super) const X_CAP: f64 = 1_400.0;

/// Regularised lower incomplete gamma functions [P(1, x), P(2, x), P(3, x)] for x ≥ 0:
/// P(n, x) = 1 − e^{−x} Σ_{k<n} x^k/k! = e^{−x} Σ_{k≥n} x^k/k!.
///
/// Small x (< 0.5) by the series on the right (no cancellation; relative accuracy ~1e-16),
/// otherwise by the closed form on the left (P(1, x) always by `expm1`).
pub(super) fn gamma_p123(x: f64) -> [f64; 3] {
    let e = (-x).exp();
    let p1 = -(-x).exp_m1();
    if x < 0.5 {
        // s3 = Σ_{k≥3} x^k/k!
        let mut term = x * x * x / 6.0;
        let mut s3 = 0.0;
        let mut k = 3.0;
        while term > 1e-18 * s3 || s3 == 0.0 {
            s3 += term;
            k += 1.0;
            term *= x / k;
            if term == 0.0 {
                break;
            }
        }
        let p3 = e * s3;
        let p2 = e * (s3 + 0.5 * x * x);
        [p1, p2, p3]
    } else {
        let p2 = 1.0 - e * (1.0 + x);
        let p3 = 1.0 - e * (1.0 + x + 0.5 * x * x);
        [p1, p2, p3]
    }
}

/// Exact one-step transition of the normalised first-order filter (see [`Wind::advance`](super::Wind::advance)):
/// returns (φ, √q) with φ = e^{−x/2}, q = 1 − e^{−x} = P(1, x), x = 2 a dt.
pub(super) fn first_order_step(x: f64) -> (f64, f64) {
    let x = x.min(X_CAP);
    ((-0.5 * x).exp(), (-(-x).exp_m1()).sqrt())
}

/// Exact one-step transition of the normalised second-order filter over x = 2 a dt
/// (see [`Wind::advance`](super::Wind::advance)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SecondOrderStep {
    /// Φ = e^{−x/2} [[1, x/√2], [0, 1]]: stored as (Φ₁₁ = Φ₂₂, Φ₁₂).
    pub(super) phi_diag: f64,
    pub(super) phi_12: f64,
    /// Q_d = [[P(3,x), P(2,x)/√2], [P(2,x)/√2, P(1,x)]].
    pub(super) q: [f64; 3],
    /// Lower Cholesky factor of Q_d: [l₁₁, l₂₁, l₂₂].
    pub(super) chol: [f64; 3],
}

pub(super) fn second_order_step(x: f64) -> SecondOrderStep {
    let x = x.min(X_CAP);
    let e = (-0.5 * x).exp();
    let [p1, p2, p3] = gamma_p123(x);
    let q12 = p2 * std::f64::consts::FRAC_1_SQRT_2;
    let l11 = p3.sqrt();
    let l21 = if l11 > 0.0 { q12 / l11 } else { 0.0 };
    let l22 = (p1 - l21 * l21).max(0.0).sqrt();
    SecondOrderStep {
        phi_diag: e,
        phi_12: e * x * std::f64::consts::FRAC_1_SQRT_2,
        q: [p3, q12, p1],
        chol: [l11, l21, l22],
    }
}

/// Normalised states of the three Dryden filters (each with a parameter-independent stationary
/// covariance; see [`Wind::advance`](super::Wind::advance)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct DrydenState {
    pub(super) u: f64,
    pub(super) v: [f64; 2],
    pub(super) w: [f64; 2],
}

impl DrydenState {
    /// A draw from the stationary distribution: u ~ N(0, 1), (ξ₁, ξ₂) ~ N(0, [[1, 1/√2],
    /// [1/√2, 1]]) for v and w. Draws 5 normals in the order u, v₁, v₂, w₁, w₂.
    pub(super) fn stationary(stream: &mut Stream) -> Self {
        let u = stream.normal();
        let mut pair = || {
            let n1 = stream.normal();
            let n2 = stream.normal();
            let r = std::f64::consts::FRAC_1_SQRT_2;
            [n1, r * n1 + r * n2]
        };
        let v = pair();
        let w = pair();
        DrydenState { u, v, w }
    }
}

/// Advances a normalised second-order state by one exact step, drawing two normals.
pub(super) fn step_second_order(xi: &mut [f64; 2], s: &SecondOrderStep, stream: &mut Stream) {
    let n1 = stream.normal();
    let n2 = stream.normal();
    let [l11, l21, l22] = s.chol;
    let x1 = s.phi_diag * xi[0] + s.phi_12 * xi[1] + l11 * n1;
    let x2 = s.phi_diag * xi[1] + l21 * n1 + l22 * n2;
    *xi = [x1, x2];
}
