//! The Lorenz case study of thesis Ch. 5: the Lorenz system with input (5.34), its
//! straightening coordinates and the structured uncertainty of §5.3.2 (this module), and
//! everything built on them for the Lorenz runs:
//!
//! - [`metric`] — the analytic Killing metric [`LorenzMetric`] and its output potential;
//! - [`experiment`] — [`LorenzExperiment`], every choice the thesis leaves open for the runs of
//!   §5.3.2 and §5.4.5, and the closed loops run with them;
//! - [`learned`] — the learned Lorenz controllers of §5.4.4–5.4.5 ([`LearnedLorenz`]);
//! - `sdp` (feature `sdp`) — the straightened-metric SDP for the Lorenz system: its
//!   straightening, samples and certificate.
//!
//! # The system (5.34a), exactly as printed
//!
//! ```text
//!      ⎡ σ (x₂ − x₁)       ⎤   ⎡ 1          ⎤
//! ẋ =  ⎢ x₁ (ρ − x₃) − x₂  ⎥ + ⎢ 2 + sin x₁ ⎥ u,        y = h(x) = x₁   (§5.4, our choice)
//!      ⎣ x₁ x₂ − β x₃      ⎦   ⎣ 0          ⎦
//! ```
//!
//! with σ = 10, ρ = 28, β = 8/3 ([`Lorenz::thesis`]); states and time are dimensionless. The
//! analytic Jacobians are
//!
//! ```text
//! ∂f/∂x = [[−σ, σ, 0], [ρ − x₃, −1, −x₁], [x₂, x₁, −β]],   ∂g/∂x = cos x₁ · e₂ e₁ᵀ,   ∂h/∂x = e₁ᵀ.
//! ```
//!
//! # Straightening coordinates (SPEC-NOTES, "Chapter 5")
//!
//! ξ = Φ(x) = (x₁, x₂ − 2x₁ + cos x₁, x₃), with
//!
//! ```text
//! DΦ(x) = [[1, 0, 0], [−2 − sin x₁, 1, 0], [0, 0, 1]],   DΦ(x) g(x) = e₁,
//! Φ⁻¹(ξ) = (ξ₁, ξ₂ + 2ξ₁ − cos ξ₁, ξ₃),   DΦ⁻¹(x) = [[1, 0, 0], [2 + sin x₁, 1, 0], [0, 0, 1]].
//! ```
//!
//! In ξ the input field is the constant e₁, so every constant metric P̃ in ξ pulls back to an
//! exact Killing metric P(x) = DΦᵀ P̃ DΦ (5.15) with exactly integrable u_f = e₁ᵀ P̃ Φ(x)
//! (5.16); see [`LorenzMetric`].
//!
//! # Uncertainty (§5.3.2)
//!
//! [`LorenzRegressor`] gives φ(x) of (5.35) (one parameter, φᵀ = [−x₂]) and (5.36) (two
//! parameters, φᵀ = [−x₂, x₂ − x₁]); the regressor is Δᵀ = g φᵀ from its definition (5.18):
//!
//! ```text
//! one:  Δᵀ(x) = [−x₂, −(2 + sin x₁) x₂, 0]ᵀ
//! two:  Δᵀ(x) = [[−x₂, x₂ − x₁], [−(2 + sin x₁) x₂, (2 + sin x₁)(x₂ − x₁)], [0, 0]]
//! ```
//!
//! The thesis prints `−2x₂ + x₂ sin x₁` for the second row of (5.35) (sign of the sine term)
//! and `(x₂ − 2x₁)(2 − sin x₁)` for entry (2, 2) of (5.36); both contradict Δᵀ = g φᵀ. The true
//! parameters are not given; we choose ϑ = 1 ([`THETA_TRUE_ONE`]) and ϑ = (1, 0.5)
//! ([`THETA_TRUE_TWO`]): the plant (5.17b) then carries the extra drift −g φᵀ ϑ, i.e.
//! +g x₂ (one parameter) and +g (x₁ + x₂)/2 (two parameters).

use nalgebra::{Matrix3, SMatrix, SVector, Vector1, Vector3};

use crate::ContractionError;
use crate::system::{ControlAffine, MatchedUncertainty};

pub mod experiment;
pub mod learned;
pub mod metric;
#[cfg(feature = "sdp")]
pub mod sdp;

pub use experiment::LorenzExperiment;
pub use learned::{LearnedLorenz, LearnedLorenzConfig, train_lorenz};
pub use metric::{LorenzMetric, LorenzOutputPotential};
#[cfg(feature = "sdp")]
pub use sdp::{LorenzStraightening, lorenz_certificate, lorenz_metric_sdp, lorenz_sdp_samples};

/// True parameter of the one-parameter case (our choice; the thesis gives none).
pub const THETA_TRUE_ONE: [f64; 1] = [1.0];

/// True parameters of the two-parameter case (our choice; the thesis gives none).
pub const THETA_TRUE_TWO: [f64; 2] = [1.0, 0.5];

/// The Lorenz system with input (5.34a) and output y = x₁ (3 states, 1 input, 1 output).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lorenz {
    sigma: f64,
    rho: f64,
    beta: f64,
}

impl Default for Lorenz {
    /// [`Lorenz::thesis`].
    fn default() -> Self {
        Self::thesis()
    }
}

impl Lorenz {
    /// σ = 10, ρ = 28, β = 8/3 (thesis §5.3.2.1; the chaotic regime).
    pub fn thesis() -> Self {
        Lorenz {
            sigma: 10.0,
            rho: 28.0,
            beta: 8.0 / 3.0,
        }
    }

    /// A Lorenz system with the given (finite) parameters.
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for a non-finite parameter.
    pub fn new(sigma: f64, rho: f64, beta: f64) -> Result<Self, ContractionError> {
        for (name, value) in [("sigma", sigma), ("rho", rho), ("beta", beta)] {
            if !value.is_finite() {
                return Err(ContractionError::BadParameter {
                    name,
                    value,
                    why: "Lorenz parameters must be finite",
                });
            }
        }
        Ok(Lorenz { sigma, rho, beta })
    }

    /// σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// ρ (the Lorenz parameter, not the contraction constant of (5.14a)).
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// β.
    pub fn beta(&self) -> f64 {
        self.beta
    }
}

impl ControlAffine<3, 1, 1> for Lorenz {
    fn drift(&self, x: &Vector3<f64>, _t: f64) -> Vector3<f64> {
        Vector3::new(
            self.sigma * (x[1] - x[0]),
            x[0] * (self.rho - x[2]) - x[1],
            x[0] * x[1] - self.beta * x[2],
        )
    }

    fn input_matrix(&self, x: &Vector3<f64>, _t: f64) -> SMatrix<f64, 3, 1> {
        SMatrix::<f64, 3, 1>::new(1.0, 2.0 + x[0].sin(), 0.0)
    }

    fn output(&self, x: &Vector3<f64>) -> Vector1<f64> {
        Vector1::new(x[0])
    }

    fn drift_jacobian(&self, x: &Vector3<f64>, _t: f64) -> Matrix3<f64> {
        Matrix3::new(
            -self.sigma,
            self.sigma,
            0.0,
            self.rho - x[2],
            -1.0,
            -x[0],
            x[1],
            x[0],
            -self.beta,
        )
    }

    fn input_jacobians(&self, x: &Vector3<f64>, _t: f64) -> [Matrix3<f64>; 1] {
        let mut dg = Matrix3::zeros();
        dg[(1, 0)] = x[0].cos();
        [dg]
    }

    fn output_jacobian(&self, _x: &Vector3<f64>) -> SMatrix<f64, 1, 3> {
        SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0)
    }
}

/// ξ = Φ(x) = (x₁, x₂ − 2x₁ + cos x₁, x₃).
pub fn phi(x: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(x[0], x[1] - 2.0 * x[0] + x[0].cos(), x[2])
}

/// x = Φ⁻¹(ξ) = (ξ₁, ξ₂ + 2ξ₁ − cos ξ₁, ξ₃).
pub fn phi_inverse(xi: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(xi[0], xi[1] + 2.0 * xi[0] - xi[0].cos(), xi[2])
}

/// DΦ(x) = [[1, 0, 0], [−2 − sin x₁, 1, 0], [0, 0, 1]] (depends on x₁ only).
pub fn dphi(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, -2.0 - x[0].sin(), 1.0, 0.0, 0.0, 0.0, 1.0)
}

/// ∂DΦ/∂x₁ = −cos x₁ · e₂ e₁ᵀ (the other partials of DΦ vanish).
pub fn dphi_dx1(x: &Vector3<f64>) -> Matrix3<f64> {
    let mut d = Matrix3::zeros();
    d[(1, 0)] = -x[0].cos();
    d
}

/// DΦ(x)⁻¹ = [[1, 0, 0], [2 + sin x₁, 1, 0], [0, 0, 1]]; its first column is g(x).
pub fn dphi_inverse(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 2.0 + x[0].sin(), 1.0, 0.0, 0.0, 0.0, 1.0)
}

/// The regressor φ(x) of (5.35) (`D = 1`) or (5.36) (`D = 2`); build it with
/// [`LorenzRegressor::one_parameter`] or [`LorenzRegressor::two_parameters`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LorenzRegressor<const D: usize> {
    _private: (),
}

impl LorenzRegressor<1> {
    /// φᵀ(x) = [−x₂] (5.35).
    pub fn one_parameter() -> Self {
        LorenzRegressor { _private: () }
    }
}

impl LorenzRegressor<2> {
    /// φᵀ(x) = [−x₂, x₂ − x₁] (5.36).
    pub fn two_parameters() -> Self {
        LorenzRegressor { _private: () }
    }
}

impl<const D: usize> MatchedUncertainty<3, 1, D> for LorenzRegressor<D> {
    fn regressor(&self, x: &Vector3<f64>) -> SMatrix<f64, D, 1> {
        // Only D ∈ {1, 2} can be constructed; entries beyond the second stay zero.
        SMatrix::<f64, D, 1>::from_fn(|k, _| match k {
            0 => -x[1],
            1 => x[1] - x[0],
            _ => 0.0,
        })
    }

    fn regressor_partials(&self, _x: &Vector3<f64>) -> [SMatrix<f64, D, 1>; 3] {
        // ∂(−x₂) = −e₂, ∂(x₂ − x₁) = e₂ − e₁.
        let mut d = [SMatrix::<f64, D, 1>::zeros(); 3];
        if D >= 1 {
            d[1][0] = -1.0;
        }
        if D >= 2 {
            d[0][1] = -1.0;
            d[1][1] = 1.0;
        }
        d
    }
}

/// The thesis's reference input (our choice; not given in the thesis): ψ(t) = sin t.
pub fn psi_sin(t: f64) -> SVector<f64, 1> {
    SVector::<f64, 1>::new(t.sin())
}
