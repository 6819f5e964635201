//! Control-force decomposition of §1.2.2.3 (1.18–1.20).
//!
//! With full-rank A (n×r) spanning Im Mᵀ and B (n×(n−r)) spanning ker M, every input splits as
//! `u = A ũ_A + B ũ_B`; the moment comes from `u_A` only (`τ_c = M u_A`), and the force that can
//! be assigned without any moment is `f_c^B = F B ũ_B = H ũ_B` with `H = F B` (2.4).
//!
//! Both bases are orthonormal (from the symmetric eigen-decomposition of MᵀM). For the β = 0
//! hexarotor the thesis uses the non-orthonormal basis B = [I₃ I₃]ᵀ; both span the same space.

use nalgebra::{DMatrix, Matrix3xX};

use crate::platform::Platform;

/// Bases of Im Mᵀ and ker M and the zero-moment force map H = F B.
#[derive(Debug, Clone, PartialEq)]
#[allow(non_snake_case)]
pub struct Decomposition {
    /// Orthonormal basis of Im Mᵀ (n × rk M).
    pub A: DMatrix<f64>,
    /// Orthonormal basis of ker M (n × (n − rk M)).
    pub B: DMatrix<f64>,
    /// Zero-moment force map H = F B (3 × (n − rk M), N/Hz²).
    pub H: Matrix3xX<f64>,
    /// Numerical rank of M.
    pub moment_rank: usize,
}

impl Decomposition {
    /// Computes the decomposition of `platform`'s M.
    ///
    /// Always succeeds: a rank-deficient M simply gives a wider B (the rank is reported in
    /// [`Decomposition::moment_rank`]).
    pub fn new(platform: &Platform) -> Self {
        #[allow(non_snake_case)]
        let M = platform.moment_matrix();
        let n = platform.n_rotors();
        let mtm = DMatrix::from_fn(n, n, |i, j| M.column(i).dot(&M.column(j)));
        let eig = mtm.symmetric_eigen();
        // Rank from M's singular values (accurate to ε σ_max); the eigenvalues of MᵀM carry
        // absolute noise ~ε σ_max², so they only order the eigenvectors.
        let rank = platform.moment_rank();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
        let row_cols = order[..rank].to_vec();
        let ker_cols = order[rank..].to_vec();
        let a = DMatrix::from_fn(n, row_cols.len(), |i, j| eig.eigenvectors[(i, row_cols[j])]);
        let b = DMatrix::from_fn(n, ker_cols.len(), |i, j| eig.eigenvectors[(i, ker_cols[j])]);
        let f = platform.force_matrix();
        let h = Matrix3xX::from_fn(b.ncols(), |i, j| {
            (0..n).map(|k| f[(i, k)] * b[(k, j)]).sum::<f64>()
        });
        Decomposition {
            moment_rank: row_cols.len(),
            A: a,
            B: b,
            H: h,
        }
    }

    /// Splits `u` into `(u_A, u_B)` with `u_A ∈ Im A`, `u_B ∈ ker M` (1.18) by orthogonal
    /// projection. Returns `None` if `u` has the wrong length.
    pub fn split(&self, u: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = self.A.nrows();
        if u.len() != n {
            return None;
        }
        let uv = nalgebra::DVector::from_column_slice(u);
        let ua = &self.A * (self.A.transpose() * &uv);
        let ub = &uv - &ua;
        Some((ua.as_slice().to_vec(), ub.as_slice().to_vec()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;
    use nalgebra::DVector;

    #[test]
    fn kernel_is_kernel_and_bases_orthonormal() {
        for (a, b) in [(0.3, 0.0), (0.7, 0.2), (1.1, -0.4), (0.0, 0.0)] {
            let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
            let d = Decomposition::new(&p);
            assert_eq!(d.moment_rank, 3);
            assert_eq!(d.B.ncols(), 3);
            let mb = p.moment_matrix() * &d.B;
            assert!(mb.amax() < 1e-12 * p.moment_matrix().amax(), "MB = {mb}");
            let full = DMatrix::from_fn(
                6,
                6,
                |i, j| {
                    if j < 3 { d.A[(i, j)] } else { d.B[(i, j - 3)] }
                },
            );
            let gram = full.transpose() * &full;
            assert!((gram - DMatrix::identity(6, 6)).amax() < 1e-12);
        }
    }

    #[test]
    fn beta_zero_kernel_is_thesis_basis() {
        // Thesis §2.4: B = [I₃ I₃]ᵀ spans ker M for every α at β = 0.
        let p = presets::table_2_1(0.8).expect("valid");
        let b_thesis = DMatrix::from_fn(6, 3, |i, j| if i % 3 == j { 1.0 } else { 0.0 });
        let mb = p.moment_matrix() * &b_thesis;
        assert!(mb.amax() < 1e-15);
        // and H = F B_thesis is (2.4)
        let (s, c) = 0.8f64.sin_cos();
        let r3 = 3f64.sqrt();
        let h = p.force_matrix() * &b_thesis / 1.5e-3;
        let expected = [
            [0.0, r3 * s, -r3 * s],
            [2.0 * s, -s, -s],
            [2.0 * c, 2.0 * c, 2.0 * c],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!((h[(i, j)] - expected[i][j]).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn split_moment_comes_from_ua_only() {
        let p = presets::hexarotor_table_2_1_params(0.5, 0.3).expect("valid");
        let d = Decomposition::new(&p);
        let u = [100.0, 2000.0, 50.0, 7000.0, 300.0, 10.0];
        let (ua, ub) = d.split(&u).expect("length 6");
        let m = p.moment_matrix();
        let tau = m * DVector::from_column_slice(&u);
        let tau_a = m * DVector::from_column_slice(&ua);
        assert!((tau - tau_a).amax() < 1e-12 * tau.amax());
        let tau_b = m * DVector::from_column_slice(&ub);
        assert!(tau_b.amax() < 1e-12);
        assert!(d.split(&u[..5]).is_none());
    }
}
