//! Continuous-time algebraic Riccati equation (CARE) by the matrix sign function, with
//! Kleinman–Newton refinement, and the LQR gain.
//!
//! # Equation
//!
//! For A ∈ ℝⁿˣⁿ, B ∈ ℝⁿˣᵐ, Q = Qᵀ ∈ ℝⁿˣⁿ, R = Rᵀ ≻ 0 ∈ ℝᵐˣᵐ, find the stabilising X = Xᵀ with
//!
//! ```text
//! Aᵀ X + X A − X G X + Q = 0,      G = B R⁻¹ Bᵀ,
//! ```
//!
//! i.e. with K = R⁻¹BᵀX every eigenvalue of A − BK has negative real part. It exists (and is
//! ⪰ 0 for Q ⪰ 0) when (A, B) is stabilisable and (Q, A) has no unobservable mode on the
//! imaginary axis.
//!
//! # Method
//!
//! 1. **Sign function of the Hamiltonian** (Roberts 1971/1980; Byers 1987; Gardiner & Laub 1986;
//!    survey: Laub, "Invariant subspace methods for the numerical solution of Riccati
//!    equations", in *The Riccati Equation*, Springer 1991). With
//!
//!    ```text
//!    H = [  A   −G  ]
//!        [ −Q   −Aᵀ ]  ∈ ℝ²ⁿˣ²ⁿ,
//!    ```
//!
//!    the Newton iteration Z₀ = H, Z_{k+1} = (Z_k / c_k + c_k Z_k⁻¹) / 2 with determinant scaling
//!    c_k = |det Z_k|^{1/(2n)} converges quadratically to W = sign(H). It stops when
//!    ‖Z_{k+1} − Z_k‖₁ ≤ tol ‖Z_k‖₁, or — once the change is below √tol — when it stops
//!    decreasing (the round-off floor of an ill-conditioned H).
//! 2. **Stable invariant subspace.** Since (W + I) [I; X] = 0, partitioning W into n×n blocks
//!    gives the overdetermined, consistent system
//!
//!    ```text
//!    [ W₁₂     ]       [ W₁₁ + I ]
//!    [ W₂₂ + I ] X = − [ W₂₁     ],
//!    ```
//!
//!    solved in the least-squares sense by an SVD; its coefficient matrix must have full column
//!    rank (smallest singular value > [`RANK_RTOL`] × largest), else there is no stabilising
//!    solution. X is then symmetrised.
//! 3. **Kleinman–Newton refinement** (Kleinman 1968), `refine_steps` times: with K = R⁻¹BᵀX and
//!    A_K = A − BK solve the Lyapunov equation
//!
//!    ```text
//!    A_Kᵀ X⁺ + X⁺ A_K = −(Q + Kᵀ R K)
//!    ```
//!
//!    in Kronecker form (I ⊗ A_Kᵀ + A_Kᵀ ⊗ I) vec X⁺ = −vec(Q + KᵀRK) by LU (dense n² × n², so
//!    n ≤ [`MAX_REFINE_N`]). A step is kept only if it does not increase the residual; a singular
//!    Lyapunov operator ends the refinement and keeps the current X.
//!
//! The outcome's quality is reported, not judged: [`CareSolution::residual`] and
//! [`CareSolution::closed_loop_max_real`] (which must be < 0 for a stabilising solution).
//! `Err` is for malformed input and for a failure of the method itself.

use nalgebra::{DMatrix, DVector, SVD, Schur};

use crate::ControlError;

/// Relative tolerance of the symmetry check of Q and R: |M_ij − M_ji| ≤ tol · max(1, max|M|).
pub const SYMMETRY_RTOL: f64 = 1e-10;

/// Relative rank tolerance of the subspace extraction (smallest / largest singular value).
pub const RANK_RTOL: f64 = 1e-12;

/// Largest state dimension for which Kleinman–Newton refinement (an n² × n² LU) is done.
pub const MAX_REFINE_N: usize = 40;

/// Iteration cap of the (real) Schur decomposition used for the closed-loop eigenvalues.
const SCHUR_MAX_ITER: usize = 10_000;

/// Tuning knobs of [`solve_care`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CareSettings {
    /// Relative stopping tolerance of the sign iteration, ‖Z_{k+1} − Z_k‖₁ ≤ tol ‖Z_k‖₁; in
    /// (0, 1).
    pub tol: f64,
    /// Maximum number of sign iterations (≥ 1).
    pub max_iter: usize,
    /// Number of Kleinman–Newton refinement steps after the sign-function solution.
    pub refine_steps: usize,
}

impl Default for CareSettings {
    /// `tol = 1e-12`, `max_iter = 100`, `refine_steps = 2`.
    fn default() -> Self {
        Self {
            tol: 1e-12,
            max_iter: 100,
            refine_steps: 2,
        }
    }
}

/// Result of [`solve_care`].
#[derive(Debug, Clone, PartialEq)]
pub struct CareSolution {
    /// The (symmetrised) solution X = Xᵀ, n×n.
    pub x: DMatrix<f64>,
    /// The LQR gain K = R⁻¹BᵀX, m×n (control law u = −Kx).
    pub k: DMatrix<f64>,
    /// Relative residual ‖AᵀX + XA − XBR⁻¹BᵀX + Q‖_F / max(1, ‖Q‖_F).
    pub residual: f64,
    /// Number of sign (Newton) iterations performed.
    pub iterations: usize,
    /// max Re λ(A − BK); negative for a stabilising solution. NaN if the Schur decomposition
    /// did not converge.
    pub closed_loop_max_real: f64,
}

/// Solves the CARE AᵀX + XA − XBR⁻¹BᵀX + Q = 0 for the stabilising X (see the [module
/// docs](self) for the method).
///
/// # Errors
///
/// - [`ControlError::Dimension`]: A not square or empty, B without columns or with a row count
///   other than n, Q not n×n, R not m×m;
/// - [`ControlError::NonFinite`]: a NaN or infinite entry;
/// - [`ControlError::NotSymmetric`]: Q or R not symmetric within [`SYMMETRY_RTOL`];
/// - [`ControlError::RNotPositiveDefinite`];
/// - [`ControlError::BadSettings`]: `tol` not in (0, 1) or `max_iter = 0`;
/// - [`ControlError::TooLarge`]: `refine_steps > 0` and n > [`MAX_REFINE_N`];
/// - [`ControlError::Singular`]: a singular iterate or a rank-deficient stable subspace — no
///   stabilising solution;
/// - [`ControlError::NoConvergence`]: the sign iteration did not converge in `max_iter`.
#[allow(non_snake_case)]
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    settings: &CareSettings,
) -> Result<CareSolution, ControlError> {
    let n = a.nrows();
    let m = b.ncols();
    check_shape("A", a, (n.max(1), n.max(1)))?;
    check_shape("B", b, (n, m.max(1)))?;
    check_shape("Q", q, (n, n))?;
    check_shape("R", r, (m, m))?;
    for (what, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        if mat.iter().any(|v| !v.is_finite()) {
            return Err(ControlError::NonFinite { what });
        }
    }
    let q = symmetrised("Q", q)?;
    let r = symmetrised("R", r)?;
    if !(settings.tol > 0.0 && settings.tol < 1.0) {
        return Err(ControlError::BadSettings {
            what: "tol must lie in (0, 1)",
        });
    }
    if settings.max_iter == 0 {
        return Err(ControlError::BadSettings {
            what: "max_iter must be at least 1",
        });
    }
    if settings.refine_steps > 0 && n > MAX_REFINE_N {
        return Err(ControlError::TooLarge {
            n,
            max: MAX_REFINE_N,
        });
    }
    let chol = r
        .clone()
        .cholesky()
        .ok_or(ControlError::RNotPositiveDefinite)?;

    // R⁻¹Bᵀ (m×n) and G = B R⁻¹ Bᵀ (n×n, symmetric).
    let rinv_bt = chol.solve(&b.transpose());
    let G = symmetric_part(&(b * &rinv_bt));

    let mut H = DMatrix::zeros(2 * n, 2 * n);
    H.view_mut((0, 0), (n, n)).copy_from(a);
    H.view_mut((0, n), (n, n)).copy_from(&(-&G));
    H.view_mut((n, 0), (n, n)).copy_from(&(-&q));
    H.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));

    let (W, iterations) = matrix_sign(H, settings)?;
    let mut x = stable_subspace_solution(&W, n)?;

    let q_norm = q.norm().max(1.0);
    let residual_of = |x: &DMatrix<f64>| care_residual(a, &G, &q, x).norm() / q_norm;
    let mut residual = residual_of(&x);

    for _ in 0..settings.refine_steps {
        let k = &rinv_bt * &x;
        let a_k = a - b * &k;
        let rhs = &q + k.transpose() * &r * &k;
        let Some(x_new) = lyapunov_kron(&a_k, &rhs) else {
            break;
        };
        let x_new = symmetric_part(&x_new);
        let res_new = residual_of(&x_new);
        if res_new.is_nan() || res_new > residual {
            break;
        }
        x = x_new;
        residual = res_new;
    }

    let k = &rinv_bt * &x;
    let a_k = a - b * &k;
    let closed_loop_max_real = Schur::try_new(a_k, f64::EPSILON, SCHUR_MAX_ITER)
        .map(|s| {
            s.complex_eigenvalues()
                .iter()
                .map(|z| z.re)
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .unwrap_or(f64::NAN);

    Ok(CareSolution {
        x,
        k,
        residual,
        iterations,
        closed_loop_max_real,
    })
}

/// LQR gain with [`CareSettings::default`]: [`solve_care`] for the plant ẋ = Ax + Bu and cost
/// ∫ (xᵀQx + uᵀRu) dt; the control law is u = −[`CareSolution::k`] x.
///
/// # Errors
///
/// As [`solve_care`].
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<CareSolution, ControlError> {
    solve_care(a, b, q, r, &CareSettings::default())
}

fn check_shape(
    what: &'static str,
    mat: &DMatrix<f64>,
    expected: (usize, usize),
) -> Result<(), ControlError> {
    if mat.shape() == expected {
        Ok(())
    } else {
        Err(ControlError::Dimension {
            what,
            expected,
            got: mat.shape(),
        })
    }
}

/// (M + Mᵀ)/2 after checking |M_ij − M_ji| ≤ [`SYMMETRY_RTOL`] · max(1, max|M|).
fn symmetrised(what: &'static str, mat: &DMatrix<f64>) -> Result<DMatrix<f64>, ControlError> {
    let tol = SYMMETRY_RTOL * mat.amax().max(1.0);
    if (mat - mat.transpose()).amax() > tol {
        return Err(ControlError::NotSymmetric { what });
    }
    Ok(symmetric_part(mat))
}

fn symmetric_part(mat: &DMatrix<f64>) -> DMatrix<f64> {
    (mat + mat.transpose()) * 0.5
}

/// Induced 1-norm (largest absolute column sum).
fn norm1(mat: &DMatrix<f64>) -> f64 {
    mat.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// AᵀX + XA − XGX + Q.
fn care_residual(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> DMatrix<f64> {
    a.transpose() * x + x * a - x * g * x + q
}

/// Newton iteration with determinant scaling for sign(Z₀); returns the limit and the number of
/// iterations.
fn matrix_sign(
    mut z: DMatrix<f64>,
    settings: &CareSettings,
) -> Result<(DMatrix<f64>, usize), ControlError> {
    const WHAT: &str = "sign iteration";
    let dim = z.nrows() as f64;
    let stagnation_level = settings.tol.sqrt();
    let mut prev_change = f64::INFINITY;
    for iter in 1..=settings.max_iter {
        let lu = z.clone().lu();
        // log|det Z| from the diagonal of U (avoids over/underflow of det itself).
        let u = lu.u();
        let mut log_det = 0.0;
        for d in u.diagonal().iter() {
            if *d == 0.0 || !d.is_finite() {
                return Err(ControlError::Singular { what: WHAT });
            }
            log_det += d.abs().ln();
        }
        let z_inv = lu
            .try_inverse()
            .ok_or(ControlError::Singular { what: WHAT })?;
        let c = (log_det / dim).exp();
        if !c.is_finite() || c == 0.0 || z_inv.iter().any(|v| !v.is_finite()) {
            return Err(ControlError::Singular { what: WHAT });
        }
        let z_new = (&z / c + z_inv * c) * 0.5;
        let change = norm1(&(&z_new - &z)) / norm1(&z);
        if !change.is_finite() {
            return Err(ControlError::Singular { what: WHAT });
        }
        z = z_new;
        if change <= settings.tol || (change >= prev_change && prev_change <= stagnation_level) {
            return Ok((z, iter));
        }
        prev_change = change;
    }
    Err(ControlError::NoConvergence {
        iterations: settings.max_iter,
        last_change: prev_change,
    })
}

/// X from [W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁] (least squares via SVD), symmetrised.
fn stable_subspace_solution(w: &DMatrix<f64>, n: usize) -> Result<DMatrix<f64>, ControlError> {
    const WHAT: &str = "stable invariant subspace";
    let eye = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + &eye));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(w.view((0, 0), (n, n)) + &eye)));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-w.view((n, 0), (n, n))));

    let svd = SVD::try_new(lhs, true, true, f64::EPSILON, 10_000)
        .ok_or(ControlError::Singular { what: WHAT })?;
    let s_max = svd.singular_values.max();
    let s_min = svd.singular_values.min();
    if s_max.is_nan() || s_max <= 0.0 || s_min <= RANK_RTOL * s_max {
        return Err(ControlError::Singular { what: WHAT });
    }
    let x = svd
        .solve(&rhs, 0.0)
        .map_err(|_| ControlError::Singular { what: WHAT })?;
    if x.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::Singular { what: WHAT });
    }
    Ok(symmetric_part(&x))
}

/// Solves A_Kᵀ X + X A_K = −C by the Kronecker form (I ⊗ A_Kᵀ + A_Kᵀ ⊗ I) vec X = −vec C
/// (column-major vec). `None` if the operator is singular (λᵢ + λⱼ = 0 for eigenvalues of A_K).
fn lyapunov_kron(a_k: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a_k.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let a_t = a_k.transpose();
    let op = eye.kronecker(&a_t) + a_t.kronecker(&eye);
    let rhs = -DVector::from_column_slice(c.as_slice());
    let sol = op.lu().solve(&rhs)?;
    if sol.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Some(DMatrix::from_column_slice(n, n, sol.as_slice()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lyapunov_kron_solves_scalar_and_matrix_equations() {
        // a x + x a = −c ⇒ x = −c / (2a).
        let x = lyapunov_kron(
            &DMatrix::from_element(1, 1, -2.0),
            &DMatrix::from_element(1, 1, 3.0),
        );
        let x = x.expect("nonsingular");
        assert!((x[(0, 0)] - 0.75).abs() < 1e-15);

        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.0, 0.0, -3.0, 1.0, 0.5, 0.0, -2.0]);
        let c = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 1.0, 3.0, 0.5, 0.0, 0.5, 1.0]);
        let x = lyapunov_kron(&a, &c).expect("nonsingular");
        let res = a.transpose() * &x + &x * &a + &c;
        assert!(res.amax() < 1e-13, "residual {}", res.amax());
    }

    #[test]
    fn sign_of_diagonal_matrix() {
        let z = DMatrix::from_diagonal(&DVector::from_vec(vec![3.0, -0.5, 20.0, -7.0]));
        let (w, iters) = matrix_sign(z, &CareSettings::default()).expect("converges");
        let expected = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, -1.0, 1.0, -1.0]));
        assert!((w - expected).amax() < 1e-14);
        assert!(iters < 20);
    }

    #[test]
    fn bad_settings_are_rejected() {
        let one = DMatrix::from_element(1, 1, 1.0);
        for s in [
            CareSettings {
                tol: 0.0,
                ..Default::default()
            },
            CareSettings {
                tol: f64::NAN,
                ..Default::default()
            },
            CareSettings {
                max_iter: 0,
                ..Default::default()
            },
        ] {
            assert!(matches!(
                solve_care(&one, &one, &one, &one, &s),
                Err(ControlError::BadSettings { .. })
            ));
        }
    }
}
