//! Contraction metrics behind one interface (thesis §5.1.1.3, Ass. 5.2.1–5.2.3, 5.4.1).
//!
//! - [`ContractionMetric`]: M(x, t) = M(x, t)ᵀ ≻ 0 ∈ ℝⁿˣⁿ with its partial derivatives ∂M/∂x_k and
//!   ∂M/∂t (finite-difference defaults); analytic, learned (NN) and SDP/collocation metrics
//!   all implement it, and the certificate checks ([`crate::certificate`]) and controllers
//!   ([`crate::controllers`]) take any of them.
//! - [`FeedbackPotential`]: the feedback part u_f(x, t) ∈ ℝᵐ of (5.13) with its gradient
//!   ∂u_f/∂x, which the integrability condition (5.16) ties to the metric, ∂u_f/∂x = gᵀP.
//! - [`OutputPotential`]: the output-feedback u_f(y, t) of (5.37) with ∂u_f/∂y, tied to the
//!   metric by (5.38), (∂u_f/∂y)(∂h/∂x) = gᵀP.
//! - [`lie_derivative`]: the Lie derivative of a metric along a vector field,
//!
//!   ```text
//!   L_F M(x, t) = ∂M/∂t + Σ_k F_k ∂M/∂x_k + (∂F/∂x)ᵀ M + M ∂F/∂x        (the matrix of (5.8))
//!   ```
//!
//!   and [`lie_derivative_fd`], the same from its flow definition by central differences
//!   (the independent check).
//! - [`ConstantMetric`]: a constant M (e.g. the identity, the Euclidean case (5.3)).
//! - [`symmetric_eigenvalues`]: allocation-free cyclic Jacobi eigenvalues for the checks.

use nalgebra::storage::RawStorage;
use nalgebra::{Dim, Matrix, SMatrix, SVector};

use crate::ContractionError;
use crate::system::{
    FD_STEP, VectorField, check_fd_step, check_finite_vec, fd_jacobian, fd_matrix_partials,
    fd_time_derivative,
};

/// A Riemannian metric M(x, t) = M(x, t)ᵀ ≻ 0 on ℝⁿ (thesis (5.7)).
pub trait ContractionMetric<const N: usize> {
    /// M(x, t).
    fn metric(&self, x: &SVector<f64, N>, t: f64) -> SMatrix<f64, N, N>;

    /// ∂M/∂x_k for k = 0..n. Default: central differences with [`FD_STEP`].
    fn partials(&self, x: &SVector<f64, N>, t: f64) -> [SMatrix<f64, N, N>; N] {
        fd_matrix_partials(|y| self.metric(y, t), x, FD_STEP)
    }

    /// ∂M/∂t. Default: a central difference in t (exactly zero for a metric that does not
    /// depend on t).
    fn time_partial(&self, x: &SVector<f64, N>, t: f64) -> SMatrix<f64, N, N> {
        fd_time_derivative(|s| self.metric(x, s), t, FD_STEP)
    }

    /// The directional derivative ∂_v M = Σ_k v_k ∂M/∂x_k.
    fn directional(&self, x: &SVector<f64, N>, t: f64, v: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let mut d = SMatrix::<f64, N, N>::zeros();
        for (k, pk) in self.partials(x, t).iter().enumerate() {
            d += pk * v[k];
        }
        d
    }

    /// ∂M/∂x_k by central differences with relative step `h` (the checked generic route).
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] unless `h` is finite and in (0, 0.1].
    fn partials_fd(
        &self,
        x: &SVector<f64, N>,
        t: f64,
        h: f64,
    ) -> Result<[SMatrix<f64, N, N>; N], ContractionError> {
        let h = check_fd_step(h)?;
        Ok(fd_matrix_partials(|y| self.metric(y, t), x, h))
    }
}

/// The state-feedback part u_f(x, t) ∈ ℝᵐ of the controller (5.13).
pub trait FeedbackPotential<const N: usize, const M: usize> {
    /// u_f(x, t).
    fn potential(&self, x: &SVector<f64, N>, t: f64) -> SVector<f64, M>;

    /// ∂u_f/∂x (m×n). Default: central differences with [`FD_STEP`].
    fn gradient(&self, x: &SVector<f64, N>, t: f64) -> SMatrix<f64, M, N> {
        fd_jacobian(|y| self.potential(y, t), x, FD_STEP)
    }
}

/// The output-feedback part u_f(y, t) ∈ ℝᵐ of the controller (5.37), y ∈ ℝᵖ.
pub trait OutputPotential<const P: usize, const M: usize> {
    /// u_f(y, t).
    fn potential(&self, y: &SVector<f64, P>, t: f64) -> SVector<f64, M>;

    /// ∂u_f/∂y (m×p). Default: central differences with [`FD_STEP`].
    fn gradient(&self, y: &SVector<f64, P>, t: f64) -> SMatrix<f64, M, P> {
        fd_jacobian(|v| self.potential(v, t), y, FD_STEP)
    }
}

/// L_F M(x, t) = ∂M/∂t + ∂_F M + (∂F/∂x)ᵀ M + M ∂F/∂x (thesis (5.8), (5.14a), (5.15)).
pub fn lie_derivative<Mt, F, const N: usize>(
    metric: &Mt,
    field: &F,
    x: &SVector<f64, N>,
    t: f64,
) -> SMatrix<f64, N, N>
where
    Mt: ContractionMetric<N> + ?Sized,
    F: VectorField<N> + ?Sized,
{
    let m = metric.metric(x, t);
    let jac = field.jacobian(x, t);
    let v = field.value(x, t);
    metric.time_partial(x, t) + metric.directional(x, t, &v) + jac.transpose() * m + m * jac
}

/// L_F M(x, t) from its flow definition, d/dε [(Dψ_ε)ᵀ M(ψ_ε(x), t + ε) Dψ_ε] at ε = 0 with
/// the first-order flow ψ_ε(x) = x + ε F(x, t), by a central difference of step
/// ε = h · max(1, ‖x‖∞) / max(1, ‖F‖∞), with ∂F/∂x itself by central differences: it uses
/// neither the metric's partials nor the field's Jacobian, so it checks both.
///
/// # Errors
/// [`ContractionError::BadParameter`] for a bad step `h` or a non-finite `x`/`t`.
pub fn lie_derivative_fd<Mt, F, const N: usize>(
    metric: &Mt,
    field: &F,
    x: &SVector<f64, N>,
    t: f64,
    h: f64,
) -> Result<SMatrix<f64, N, N>, ContractionError>
where
    Mt: ContractionMetric<N> + ?Sized,
    F: VectorField<N> + ?Sized,
{
    let h = check_fd_step(h)?;
    check_finite_vec("x", x)?;
    if !t.is_finite() {
        return Err(ContractionError::BadParameter {
            name: "t",
            value: t,
            why: "must be finite",
        });
    }
    let v = field.value(x, t);
    let jac = fd_jacobian(|y| field.value(y, t), x, h);
    let eps = h * x.amax().max(1.0) / v.amax().max(1.0);
    let id = SMatrix::<f64, N, N>::identity();
    let pulled = |e: f64| {
        let d = id + jac * e;
        d.transpose() * metric.metric(&(x + v * e), t + e) * d
    };
    Ok((pulled(eps) - pulled(-eps)) / (2.0 * eps))
}

/// Eigenvalues of the symmetric part (A + Aᵀ)/2 of `a`, ascending, by cyclic Jacobi rotations
/// (at most 60 sweeps; allocation-free). NaN entries give NaN eigenvalues.
pub fn symmetric_eigenvalues<const N: usize>(a: &SMatrix<f64, N, N>) -> SVector<f64, N> {
    let m = jacobi_diagonalise(a, None);
    let mut ev = SVector::<f64, N>::from_fn(|i, _| m[(i, i)]);
    ev.as_mut_slice().sort_by(f64::total_cmp);
    ev
}

/// The cyclic Jacobi rotations (at most 60 sweeps) that bring the symmetric part
/// (A + Aᵀ)/2 of `a` to (nearly) diagonal form, which is returned; with `vectors`
/// (start it at I), the rotations are accumulated into it, so that its columns become the
/// eigenvectors of the diagonal entries.
pub(crate) fn jacobi_diagonalise<const N: usize>(
    a: &SMatrix<f64, N, N>,
    mut vectors: Option<&mut SMatrix<f64, N, N>>,
) -> SMatrix<f64, N, N> {
    let mut m = (a + a.transpose()) * 0.5;
    let scale = m.norm_squared();
    for _ in 0..60 {
        let mut off = 0.0;
        for p in 0..N {
            for q in (p + 1)..N {
                off += m[(p, q)] * m[(p, q)];
            }
        }
        if off <= 1e-34 * scale || off == 0.0 || off.is_nan() {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                let apq = m[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (m[(q, q)] - m[(p, p)]) / (2.0 * apq);
                let t = if theta >= 0.0 {
                    1.0 / (theta + (theta * theta + 1.0).sqrt())
                } else {
                    -1.0 / (-theta + (theta * theta + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..N {
                    let (mkp, mkq) = (m[(k, p)], m[(k, q)]);
                    m[(k, p)] = c * mkp - s * mkq;
                    m[(k, q)] = s * mkp + c * mkq;
                }
                if let Some(v) = vectors.as_deref_mut() {
                    for k in 0..N {
                        let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
                        v[(k, p)] = c * vkp - s * vkq;
                        v[(k, q)] = s * vkp + c * vkq;
                    }
                }
                for k in 0..N {
                    let (mpk, mqk) = (m[(p, k)], m[(q, k)]);
                    m[(p, k)] = c * mpk - s * mqk;
                    m[(q, k)] = s * mpk + c * mqk;
                }
            }
        }
    }
    m
}

/// Checks that the square matrix `m` is finite (else `BadParameter` with `why_finite`) and
/// symmetric to 1e-12 of its largest entry (else `BadParameter` with `why_symmetric` and the
/// largest |M − Mᵀ| entry).
#[cfg_attr(
    not(feature = "sdp"),
    allow(dead_code, reason = "generic; only sdp uses DMatrix")
)]
pub(crate) fn check_finite_symmetric<R: Dim, C: Dim, St: RawStorage<f64, R, C>>(
    what: &'static str,
    m: &Matrix<f64, R, C, St>,
    why_finite: &'static str,
    why_symmetric: &'static str,
) -> Result<(), ContractionError> {
    if let Some(&value) = m.iter().find(|v| !v.is_finite()) {
        return Err(ContractionError::BadParameter {
            name: what,
            value,
            why: why_finite,
        });
    }
    let n = m.nrows();
    let mut asym = 0.0_f64;
    for i in 0..n {
        for j in 0..n {
            asym = asym.max((m[(i, j)] - m[(j, i)]).abs());
        }
    }
    let amax = m.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    if asym > 1e-12 * amax.max(1.0) {
        return Err(ContractionError::BadParameter {
            name: what,
            value: asym,
            why: why_symmetric,
        });
    }
    Ok(())
}

/// Checks that `m` is finite, symmetric (to 1e-12 of its largest entry) and positive definite.
pub(crate) fn check_spd<const N: usize>(
    what: &'static str,
    m: &SMatrix<f64, N, N>,
) -> Result<(), ContractionError> {
    check_finite_symmetric(
        what,
        m,
        "entries must be finite",
        "must be symmetric (largest |M − Mᵀ| entry shown)",
    )?;
    if symmetric_eigenvalues(m)[0] > 0.0 {
        Ok(())
    } else {
        Err(ContractionError::Singular { what })
    }
}

/// A constant metric M (the Euclidean case (5.3) for M = I).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantMetric<const N: usize> {
    m: SMatrix<f64, N, N>,
}

impl<const N: usize> ConstantMetric<N> {
    /// M = I.
    pub fn identity() -> Self {
        ConstantMetric {
            m: SMatrix::identity(),
        }
    }

    /// A constant symmetric positive-definite M.
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for non-finite or asymmetric entries,
    /// [`ContractionError::Singular`] if M is not positive definite.
    pub fn new(m: SMatrix<f64, N, N>) -> Result<Self, ContractionError> {
        check_spd("ConstantMetric M", &m)?;
        Ok(ConstantMetric { m })
    }

    /// M.
    pub fn matrix(&self) -> &SMatrix<f64, N, N> {
        &self.m
    }
}

impl<const N: usize> ContractionMetric<N> for ConstantMetric<N> {
    fn metric(&self, _x: &SVector<f64, N>, _t: f64) -> SMatrix<f64, N, N> {
        self.m
    }

    fn partials(&self, _x: &SVector<f64, N>, _t: f64) -> [SMatrix<f64, N, N>; N] {
        [SMatrix::zeros(); N]
    }

    fn time_partial(&self, _x: &SVector<f64, N>, _t: f64) -> SMatrix<f64, N, N> {
        SMatrix::zeros()
    }
}

impl<const N: usize, T: ContractionMetric<N> + ?Sized> ContractionMetric<N> for &T {
    fn metric(&self, x: &SVector<f64, N>, t: f64) -> SMatrix<f64, N, N> {
        (**self).metric(x, t)
    }

    fn partials(&self, x: &SVector<f64, N>, t: f64) -> [SMatrix<f64, N, N>; N] {
        (**self).partials(x, t)
    }

    fn time_partial(&self, x: &SVector<f64, N>, t: f64) -> SMatrix<f64, N, N> {
        (**self).time_partial(x, t)
    }
}

impl<const N: usize, const M: usize, T: FeedbackPotential<N, M> + ?Sized> FeedbackPotential<N, M>
    for &T
{
    fn potential(&self, x: &SVector<f64, N>, t: f64) -> SVector<f64, M> {
        (**self).potential(x, t)
    }

    fn gradient(&self, x: &SVector<f64, N>, t: f64) -> SMatrix<f64, M, N> {
        (**self).gradient(x, t)
    }
}

impl<const P: usize, const M: usize, T: OutputPotential<P, M> + ?Sized> OutputPotential<P, M>
    for &T
{
    fn potential(&self, y: &SVector<f64, P>, t: f64) -> SVector<f64, M> {
        (**self).potential(y, t)
    }

    fn gradient(&self, y: &SVector<f64, P>, t: f64) -> SMatrix<f64, M, P> {
        (**self).gradient(y, t)
    }
}

/// Eigen-decomposition of the symmetric part of `a` by cyclic Jacobi rotations (at most 60
/// sweeps, the rotation of [`symmetric_eigenvalues`] with the rotations
/// accumulated): eigenvalues ascending and the matching orthonormal eigenvectors as columns.
pub(crate) fn sym_eig<const N: usize>(
    a: &SMatrix<f64, N, N>,
) -> (SVector<f64, N>, SMatrix<f64, N, N>) {
    let mut v = SMatrix::<f64, N, N>::identity();
    let m = jacobi_diagonalise(a, Some(&mut v));
    let mut order: [usize; N] = std::array::from_fn(|i| i);
    order.sort_by(|&i, &j| m[(i, i)].total_cmp(&m[(j, j)]));
    let values = SVector::<f64, N>::from_fn(|i, _| m[(order[i], order[i])]);
    let vectors = SMatrix::<f64, N, N>::from_fn(|r, c| v[(r, order[c])]);
    (values, vectors)
}

#[cfg(test)]
mod sym_eig_tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn sym_eig_matches_reconstruction() {
        let a = Matrix3::new(4.0, 1.0, -2.0, 1.0, 3.0, 0.5, -2.0, 0.5, -1.0);
        let (w, v) = sym_eig(&a);
        let rec = v * Matrix3::from_diagonal(&w) * v.transpose();
        assert!((rec - a).amax() < 1e-12);
        assert!((v.transpose() * v - Matrix3::identity()).amax() < 1e-12);
        assert!(w[0] <= w[1] && w[1] <= w[2]);
        let ev = symmetric_eigenvalues(&a);
        assert!((ev - w).amax() < 1e-12);
    }
}
