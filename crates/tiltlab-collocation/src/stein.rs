//! An exact solver of the discrete Lyapunov (Stein) equation, the cross-check for linear maps.
//!
//! For x⁺ = A x the operator equation of notes A1, L_ρ(M) = −ρ² C, has the constant solution
//!
//!   Aᵀ M A − ρ² M = −ρ² C,                                                  (Stein)
//!
//! i.e. M = Σ_{k≥0} ρ^{−2k} (A^k)ᵀ C A^k when the spectral radius of A is below ρ. It is solved
//! exactly (up to rounding) in Kronecker form: with vec stacking columns,
//! vec(Aᵀ M A) = (Aᵀ ⊗ Aᵀ) vec M, so
//!
//!   (Aᵀ ⊗ Aᵀ − ρ² I_{n²}) vec M = −ρ² vec C,
//!
//! by a full-pivoting LU of the n² × n² matrix (O(n⁶) work: meant for the small n of the
//! examples). The system is singular iff λ_i λ_j = ρ² for two eigenvalues of A.

use nalgebra::DMatrix;

use crate::CollocationError;

/// Solves Aᵀ M A − ρ² M = −ρ² C for M (symmetric when C is), see the [module docs](self).
///
/// # Errors
/// - [`CollocationError::Dimension`] if A is not square or C does not match it;
/// - [`CollocationError::BadParameter`] for non-finite entries, ρ not finite and > 0, or a C that
///   is not symmetric (relative tolerance 1e-12);
/// - [`CollocationError::Singular`] if λ_i(A) λ_j(A) = ρ² numerically (relative LU pivot below
///   n² ε) or the solution's residual exceeds 1e-8 relative to ρ²‖C‖.
pub fn solve_stein(
    a: &DMatrix<f64>,
    rho: f64,
    c: &DMatrix<f64>,
) -> Result<DMatrix<f64>, CollocationError> {
    let n = a.nrows();
    if n == 0 || a.ncols() != n {
        return Err(CollocationError::Dimension {
            what: "A (square, non-empty)",
            expected: n.max(1) * n.max(1),
            got: a.nrows() * a.ncols(),
        });
    }
    if c.nrows() != n || c.ncols() != n {
        return Err(CollocationError::Dimension {
            what: "C",
            expected: n * n,
            got: c.nrows() * c.ncols(),
        });
    }
    if let Some(v) = a.iter().chain(c.iter()).find(|v| !v.is_finite()) {
        return Err(CollocationError::BadParameter {
            name: "A or C",
            value: *v,
            why: "entries must be finite",
        });
    }
    if !(rho.is_finite() && rho > 0.0) {
        return Err(CollocationError::BadParameter {
            name: "rho",
            value: rho,
            why: "the rate must be finite and > 0",
        });
    }
    let asym = (c - c.transpose()).amax();
    if asym > 1e-12 * c.amax().max(f64::MIN_POSITIVE) {
        return Err(CollocationError::BadParameter {
            name: "C",
            value: asym,
            why: "C must be symmetric",
        });
    }
    let rho2 = rho * rho;
    let at = a.transpose();
    let mut k = at.kronecker(&at);
    for i in 0..n * n {
        k[(i, i)] -= rho2;
    }
    let rhs = DMatrix::from_column_slice(n * n, 1, (c * (-rho2)).as_slice());
    let lu = k.clone().full_piv_lu();
    let u = lu.u();
    let (mut umin, mut umax) = (f64::INFINITY, 0.0_f64);
    for i in 0..n * n {
        let d = u[(i, i)].abs();
        umin = umin.min(d);
        umax = umax.max(d);
    }
    let nn = (n * n) as f64;
    if umax.is_nan() || umax <= 0.0 || umin < nn * f64::EPSILON * umax {
        return Err(CollocationError::Singular {
            what: "Stein equation (lambda_i lambda_j = rho^2)",
        });
    }
    let sol = lu.solve(&rhs).ok_or(CollocationError::Singular {
        what: "Stein equation (lambda_i lambda_j = rho^2)",
    })?;
    let m = DMatrix::from_column_slice(n, n, sol.as_slice());
    let m = (&m + m.transpose()) * 0.5;
    let residual = (a.transpose() * &m * a - &m * rho2 + c * rho2).amax();
    let scale = rho2 * c.amax().max(f64::MIN_POSITIVE) + m.amax() * (rho2 + a.amax() * a.amax());
    if !residual.is_finite() || residual > 1e-8 * scale {
        return Err(CollocationError::Singular {
            what: "Stein equation (residual check)",
        });
    }
    Ok(m)
}
