//! The constant matrices of the HC allocation (4.8) (see the [parent module](super)):
//! F̄, M_H^† = H Mᵀ (M H Mᵀ)⁻¹ and the map d* ↦ ū(d*) = B (F B)⁺ d*, computed once per platform.

use nalgebra::{DMatrix, Dyn, Matrix3, OMatrix, U3, Vector3};
use tiltlab_model::platform::numerical_rank;
use tiltlab_model::{Decomposition, Platform};

use crate::ControlError;

/// An n × 3 matrix (n = number of rotors).
pub type MatrixNx3 = OMatrix<f64, Dyn, U3>;

/// The constant matrices of the HC allocation (4.8), computed once per platform.
#[derive(Debug, Clone, PartialEq)]
pub struct HcAllocation {
    f_bar: DMatrix<f64>,
    m_h_pinv: MatrixNx3,
    u_bar_map: MatrixNx3,
    m_fbar_singular_values: Vector3<f64>,
}

/// Orthonormal basis of the `dim` eigenvectors of the symmetric `s` with smallest eigenvalues.
pub(super) fn smallest_eigenvectors(s: DMatrix<f64>, dim: usize) -> DMatrix<f64> {
    let n = s.nrows();
    let eig = s.symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    DMatrix::from_fn(n, dim, |i, j| eig.eigenvectors[(i, order[j])])
}

/// Singular values of a 3 × k matrix (k ≥ 3), in decreasing order.
fn singular_values_3(a: &nalgebra::Matrix3xX<f64>) -> Vector3<f64> {
    let sv = a.clone().svd(false, false).singular_values;
    let mut v = [0.0; 3];
    for (k, s) in sv.iter().take(3).enumerate() {
        v[k] = *s;
    }
    v.sort_by(|a, b| b.total_cmp(a));
    Vector3::new(v[0], v[1], v[2])
}

impl HcAllocation {
    /// Computes F̄, M_H^† = H Mᵀ (M H Mᵀ)⁻¹ with H = F̄F̄ᵀ (4.8), and the map G = B (F B)⁺ with
    /// ū = G d\* (B an orthonormal basis of ker M).
    ///
    /// # Errors
    /// [`ControlError::RankDeficient`] if rank F < 3 (e.g. α = β = 0), rank M < 3, rank(F B) < 3
    /// (no zero-moment force in every direction) or rank(M F̄) < 3 (the condition of §4.4; always
    /// for n < 6, where M F̄ has n − 3 < 3 columns — `rank` then reports that bound);
    /// [`ControlError::Singular`] if an inversion fails numerically.
    pub fn new(platform: &Platform) -> Result<Self, ControlError> {
        let n = platform.n_rotors();
        let f = platform.force_matrix();
        let m = platform.moment_matrix();
        let rank_f = platform.force_rank();
        if rank_f < 3 {
            return Err(ControlError::RankDeficient {
                what: "F",
                rank: rank_f,
                expected: 3,
            });
        }
        let rank_m = platform.moment_rank();
        if rank_m < 3 {
            return Err(ControlError::RankDeficient {
                what: "M",
                rank: rank_m,
                expected: 3,
            });
        }
        if n < 6 {
            return Err(ControlError::RankDeficient {
                what: "M F̄ (at most n − 3 columns)",
                rank: n.saturating_sub(3),
                expected: 3,
            });
        }
        // ker F: eigenvectors of FᵀF for its n − 3 zero eigenvalues.
        let ftf = DMatrix::from_fn(n, n, |i, j| f.column(i).dot(&f.column(j)));
        let f_bar = smallest_eigenvectors(ftf, n - 3);
        let m_fbar = m * &f_bar;
        let m_fbar_singular_values = singular_values_3(&m_fbar);
        let rank = numerical_rank(m_fbar_singular_values.as_slice());
        if rank < 3 {
            return Err(ControlError::RankDeficient {
                what: "M F̄ (§4.4)",
                rank,
                expected: 3,
            });
        }
        // (4.8) literally: H = F̄F̄ᵀ, M_H^† = H Mᵀ (M H Mᵀ)⁻¹.
        let h = &f_bar * f_bar.transpose();
        let h_mt = &h * m.transpose();
        let mhmt: Matrix3<f64> = Matrix3::from_fn(|i, j| m.row(i).dot(&h_mt.column(j).transpose()));
        let mhmt_inv = mhmt
            .cholesky()
            .map(|c| c.inverse())
            .ok_or(ControlError::Singular { what: "M H Mᵀ" })?;
        let m_h_pinv =
            MatrixNx3::from_fn(n, |i, j| h_mt.row(i).dot(&mhmt_inv.column(j).transpose()));
        // ū = B (F B)⁺ d*.
        let dec = Decomposition::new(platform);
        let fb = &dec.H;
        let fb_sv = singular_values_3(fb);
        let rank_fb = numerical_rank(fb_sv.as_slice());
        if rank_fb < 3 {
            return Err(ControlError::RankDeficient {
                what: "F B (zero-moment force map)",
                rank: rank_fb,
                expected: 3,
            });
        }
        let fbfbt: Matrix3<f64> = Matrix3::from_fn(|i, j| fb.row(i).dot(&fb.row(j)));
        let fbfbt_inv = fbfbt
            .cholesky()
            .map(|c| c.inverse())
            .ok_or(ControlError::Singular {
                what: "(F B)(F B)ᵀ",
            })?;
        let b_fbt = &dec.B * fb.transpose();
        let u_bar_map =
            MatrixNx3::from_fn(n, |i, j| b_fbt.row(i).dot(&fbfbt_inv.column(j).transpose()));
        Ok(HcAllocation {
            f_bar,
            m_h_pinv,
            u_bar_map,
            m_fbar_singular_values,
        })
    }

    /// F̄: orthonormal basis of ker F (n × (n − 3)).
    pub fn f_bar(&self) -> &DMatrix<f64> {
        &self.f_bar
    }

    /// M_H^† = H Mᵀ (M H Mᵀ)⁻¹ (n × 3, Hz²/(N·m)) (4.8): F M_H^† = 0, M M_H^† = I.
    pub fn m_h_pinv(&self) -> &MatrixNx3 {
        &self.m_h_pinv
    }

    /// G = B (F B)⁺ (n × 3, Hz²/N): ū = G d\* lies in ker M with F ū = d\* (4.8).
    pub fn u_bar_map(&self) -> &MatrixNx3 {
        &self.u_bar_map
    }

    /// Singular values of M F̄ (N·m/Hz²), decreasing; the last is the margin of the rank
    /// condition of §4.4.
    pub fn m_fbar_singular_values(&self) -> &Vector3<f64> {
        &self.m_fbar_singular_values
    }

    /// Number of rotors n.
    pub fn n_rotors(&self) -> usize {
        self.m_h_pinv.nrows()
    }

    /// Writes u = M_H^† τ_r + G d\* f_c (4.8) into `u` (length n), without allocating.
    ///
    /// # Panics
    /// Never; extra entries of a longer `u` are left untouched, a shorter `u` is filled up to
    /// its length.
    pub fn input(&self, tau_r: &Vector3<f64>, d_star: &Vector3<f64>, f_c: f64, u: &mut [f64]) {
        let ubar_f = d_star * f_c;
        for (i, ui) in u.iter_mut().enumerate().take(self.n_rotors()) {
            let mut acc = 0.0;
            for j in 0..3 {
                acc += self.m_h_pinv[(i, j)] * tau_r[j] + self.u_bar_map[(i, j)] * ubar_f[j];
            }
            *ui = acc;
        }
    }
}
