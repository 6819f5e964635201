//! Discrete-time maps x_{k+1} = f(x_k) with Jacobians, and the two reference maps of notes A7.

use nalgebra::{DMatrix, DVector};

use crate::CollocationError;
use crate::stein::solve_stein;

/// An autonomous discrete-time system x_{k+1} = f(x_k) on ℝⁿ with its Jacobian J(x) = Df(x).
///
/// Implementations may return anything; the collocation code checks sizes and finiteness of
/// every value it uses and reports [`CollocationError::Dimension`] or
/// [`CollocationError::BadParameter`] instead of panicking.
pub trait DiscreteMap: Sync {
    /// State dimension n.
    fn dim(&self) -> usize;
    /// f(x), a vector of length n.
    fn map(&self, x: &DVector<f64>) -> DVector<f64>;
    /// J(x) = Df(x), the n×n matrix with J_{ij} = ∂f_i/∂x_j.
    fn jacobian(&self, x: &DVector<f64>) -> DMatrix<f64>;
}

impl<T: DiscreteMap + ?Sized> DiscreteMap for &T {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn map(&self, x: &DVector<f64>) -> DVector<f64> {
        (**self).map(x)
    }
    fn jacobian(&self, x: &DVector<f64>) -> DMatrix<f64> {
        (**self).jacobian(x)
    }
}

/// Checks that `x` is a finite point of the right dimension.
pub(crate) fn check_point(
    x: &DVector<f64>,
    dim: usize,
    what: &'static str,
) -> Result<(), CollocationError> {
    if x.len() != dim {
        return Err(CollocationError::Dimension {
            what,
            expected: dim,
            got: x.len(),
        });
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(CollocationError::BadParameter {
            name: what,
            value: *v,
            why: "points must have finite coordinates",
        });
    }
    Ok(())
}

/// f(x) and Df(x), with their sizes and finiteness checked.
pub(crate) fn eval_checked<F: DiscreteMap + ?Sized>(
    map: &F,
    x: &DVector<f64>,
) -> Result<(DVector<f64>, DMatrix<f64>), CollocationError> {
    let n = map.dim();
    let fx = map.map(x);
    if fx.len() != n {
        return Err(CollocationError::Dimension {
            what: "f(x)",
            expected: n,
            got: fx.len(),
        });
    }
    if let Some(v) = fx.iter().find(|v| !v.is_finite()) {
        return Err(CollocationError::BadParameter {
            name: "f(x)",
            value: *v,
            why: "the map returned a non-finite value",
        });
    }
    let jac = map.jacobian(x);
    if jac.nrows() != n || jac.ncols() != n {
        return Err(CollocationError::Dimension {
            what: "Df(x)",
            expected: n * n,
            got: jac.nrows() * jac.ncols(),
        });
    }
    if let Some(v) = jac.iter().find(|v| !v.is_finite()) {
        return Err(CollocationError::BadParameter {
            name: "Df(x)",
            value: *v,
            why: "the Jacobian returned a non-finite value",
        });
    }
    Ok((fx, jac))
}

/// The linear map x⁺ = A x (notes A7, first test). Its exact contraction metric is constant: the
/// solution M of the discrete Lyapunov/Stein equation Aᵀ M A − ρ² M = −ρ² C
/// ([`LinearMap::exact_metric`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearMap {
    a: DMatrix<f64>,
}

impl LinearMap {
    /// The map x ↦ A x for a square, finite A.
    ///
    /// # Errors
    /// [`CollocationError::Dimension`] if A is not square or empty,
    /// [`CollocationError::BadParameter`] if it has a non-finite entry.
    pub fn new(a: DMatrix<f64>) -> Result<Self, CollocationError> {
        if a.nrows() == 0 || a.nrows() != a.ncols() {
            return Err(CollocationError::Dimension {
                what: "A (square, non-empty)",
                expected: a.nrows().max(1) * a.nrows().max(1),
                got: a.nrows() * a.ncols(),
            });
        }
        if let Some(v) = a.iter().find(|v| !v.is_finite()) {
            return Err(CollocationError::BadParameter {
                name: "A",
                value: *v,
                why: "entries must be finite",
            });
        }
        Ok(Self { a })
    }

    /// The 2-D example used in the tests and docs: A = [[0.6, 0.4], [−0.1, 0.5]] (complex
    /// eigenvalues of modulus √0.34 ≈ 0.583, non-normal, ‖A‖_∞ = 1 so it maps [−2, 2]² into
    /// itself).
    pub fn example_2d() -> Self {
        Self {
            a: DMatrix::from_row_slice(2, 2, &[0.6, 0.4, -0.1, 0.5]),
        }
    }

    /// The matrix A.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// The exact (constant) metric M with Aᵀ M A − ρ² M = −ρ² C, from [`solve_stein`].
    ///
    /// # Errors
    /// As [`solve_stein`].
    pub fn exact_metric(
        &self,
        rho: f64,
        c: &DMatrix<f64>,
    ) -> Result<DMatrix<f64>, CollocationError> {
        solve_stein(&self.a, rho, c)
    }
}

impl DiscreteMap for LinearMap {
    fn dim(&self) -> usize {
        self.a.nrows()
    }
    fn map(&self, x: &DVector<f64>) -> DVector<f64> {
        if x.len() == self.a.ncols() {
            &self.a * x
        } else {
            // Wrong-size input: return a wrong-size output so the caller's check reports it.
            DVector::zeros(0)
        }
    }
    fn jacobian(&self, _x: &DVector<f64>) -> DMatrix<f64> {
        self.a.clone()
    }
}

/// The nonlinear map of notes A5/A7, used for Fig B.1 (our choice — the thesis gives none):
///
/// f(x) = (0.5 x₁ + 0.2 sin x₂, 0.4 x₂ + 0.1 x₁²),
/// Df(x) = [[0.5, 0.2 cos x₂], [0.2 x₁, 0.4]].
///
/// Fixed point 0 with Df(0) of spectral radius 0.5; f maps [−2, 2]² into
/// [−1.2, 1.2] × [−0.8, 1.2] ⊂ [−2, 2]².
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SineQuadraticMap;

impl DiscreteMap for SineQuadraticMap {
    fn dim(&self) -> usize {
        2
    }
    fn map(&self, x: &DVector<f64>) -> DVector<f64> {
        if x.len() != 2 {
            return DVector::zeros(0);
        }
        DVector::from_column_slice(&[
            0.5 * x[0] + 0.2 * x[1].sin(),
            0.4 * x[1] + 0.1 * x[0] * x[0],
        ])
    }
    fn jacobian(&self, x: &DVector<f64>) -> DMatrix<f64> {
        if x.len() != 2 {
            return DMatrix::zeros(0, 0);
        }
        DMatrix::from_row_slice(2, 2, &[0.5, 0.2 * x[1].cos(), 0.2 * x[0], 0.4])
    }
}
