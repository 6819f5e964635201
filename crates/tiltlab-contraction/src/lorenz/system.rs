//! The Lorenz system with input (5.34), its straightening coordinates ξ = Φ(x), the matched
//! uncertainty regressors of (5.35)/(5.36) and the excitation ψ(t) = sin t (see the family's
//! overview in [`crate::lorenz`]).

use nalgebra::{Matrix3, SMatrix, SVector, Vector1, Vector3};

use crate::ContractionError;
use crate::system::{ControlAffine, MatchedUncertainty};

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
