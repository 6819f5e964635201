//! A dense Cholesky factor A = L Lᵀ that can grow by bordering (notes A6 step 5).
//!
//! Appending k rows/columns to a symmetric positive definite A,
//!
//!   A' = [[A, B], [Bᵀ, D]],   L' = [[L, 0], [L₂₁, L₂₂]],
//!
//! needs only L₂₁ᵀ = L⁻¹ B (a triangular solve, O(N² k)), the Schur complement
//! D − L₂₁ L₂₁ᵀ (O(N k²)) and its Cholesky factor L₂₂ (O(k³)), instead of the O(N³) of a new
//! factorisation. The factor lives in a column-major buffer whose column stride is a
//! *capacity*, so appending does not move the existing factor unless the capacity is exceeded
//! (then it grows geometrically, amortised O(N²) per copy).
//!
//! Conditioning guard: for every pivot the ratio L_ii² / A_ii (the fraction of the new row's
//! squared norm not explained by the previous rows, ≤ 1) must exceed a relative tolerance;
//! otherwise the factorisation is reported as [`CollocationError::Singular`].

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Accum, MatMut, MatRef, Par};

use crate::CollocationError;

/// Dimension from which faer's rayon parallelism pays off (below it, `Par::Seq`; see
/// docs/dependencies.md's pitfall on small matrices).
const PAR_THRESHOLD: usize = 384;

pub(crate) fn par_for(dim: usize, parallel: bool) -> Par {
    if parallel && dim >= PAR_THRESHOLD && rayon::current_num_threads() > 1 {
        Par::rayon(0)
    } else {
        Par::Seq
    }
}

/// Factors the leading `dim`×`dim` block of a column-major buffer with column stride `stride`
/// in place (lower triangle in, L out; strict upper triangle zeroed) and returns the smallest
/// pivot ratio L_ii² / A_ii.
fn factor_in_place(
    buf: &mut [f64],
    dim: usize,
    stride: usize,
    pivot_rel_tol: f64,
    parallel: bool,
    what: &'static str,
) -> Result<f64, CollocationError> {
    if dim == 0 {
        return Ok(1.0);
    }
    let diag: Vec<f64> = (0..dim).map(|i| buf[i * stride + i]).collect();
    if diag.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(CollocationError::Singular { what });
    }
    let par = par_for(dim, parallel);
    let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(
        dim,
        par,
        Default::default(),
    ));
    let stack = MemStack::new(&mut mem);
    {
        let a = MatMut::from_column_major_slice_with_stride_mut(buf, dim, dim, stride);
        cholesky_in_place(
            a,
            LltRegularization::default(),
            par,
            stack,
            Default::default(),
        )
        .map_err(|_| CollocationError::Singular { what })?;
    }
    let mut min_ratio = f64::INFINITY;
    for (i, d) in diag.iter().enumerate() {
        let l = buf[i * stride + i];
        let ratio = l * l / d;
        if !ratio.is_finite() {
            return Err(CollocationError::Singular { what });
        }
        min_ratio = min_ratio.min(ratio);
        // Zero the strict upper triangle of column i (never read, kept clean).
        for v in &mut buf[i * stride..i * stride + i] {
            *v = 0.0;
        }
    }
    if min_ratio < pivot_rel_tol {
        return Err(CollocationError::Singular { what });
    }
    Ok(min_ratio)
}

/// The growable factor; see the [module docs](self).
#[derive(Debug, Clone)]
pub(crate) struct GrowableCholesky {
    dim: usize,
    cap: usize,
    buf: Vec<f64>,
    min_pivot_ratio: f64,
}

impl GrowableCholesky {
    /// Assembles with `fill(buf, stride)` (which must write the lower triangle of the leading
    /// `dim`×`dim` block of a zeroed column-major buffer with column stride `stride` = `cap`)
    /// and factors.
    pub(crate) fn factor_new(
        dim: usize,
        cap: usize,
        fill: impl FnOnce(&mut [f64], usize),
        pivot_rel_tol: f64,
        parallel: bool,
    ) -> Result<Self, CollocationError> {
        let cap = cap.max(dim);
        let len = cap.checked_mul(cap).ok_or(CollocationError::BadParameter {
            name: "capacity",
            value: cap as f64,
            why: "the dense Gram matrix would not fit in memory",
        })?;
        let mut buf = vec![0.0; len];
        fill(&mut buf, cap);
        let min_pivot_ratio = factor_in_place(
            &mut buf,
            dim,
            cap,
            pivot_rel_tol,
            parallel,
            "Cholesky factorisation of the collocation matrix",
        )?;
        Ok(Self {
            dim,
            cap,
            buf,
            min_pivot_ratio,
        })
    }

    #[cfg(test)]
    pub(crate) fn dim(&self) -> usize {
        self.dim
    }

    pub(crate) fn capacity(&self) -> usize {
        self.cap
    }

    pub(crate) fn min_pivot_ratio(&self) -> f64 {
        self.min_pivot_ratio
    }

    fn l(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice_with_stride(&self.buf, self.dim, self.dim, self.cap)
    }

    /// Makes room for `new_cap` rows/columns without changing the factor.
    pub(crate) fn reserve(&mut self, new_cap: usize) -> Result<(), CollocationError> {
        if new_cap <= self.cap {
            return Ok(());
        }
        let len = new_cap
            .checked_mul(new_cap)
            .ok_or(CollocationError::BadParameter {
                name: "capacity",
                value: new_cap as f64,
                why: "the dense Gram matrix would not fit in memory",
            })?;
        let mut buf = vec![0.0; len];
        for col in 0..self.dim {
            buf[col * new_cap..col * new_cap + self.dim]
                .copy_from_slice(&self.buf[col * self.cap..col * self.cap + self.dim]);
        }
        self.buf = buf;
        self.cap = new_cap;
        Ok(())
    }

    /// Solves L x = b in place for `k` right-hand sides (column-major `dim`×`k`).
    pub(crate) fn solve_lower(&self, rhs: &mut [f64], k: usize, parallel: bool) {
        if self.dim == 0 || k == 0 {
            return;
        }
        let par = par_for(self.dim, parallel);
        // Leading rows that are zero in every right-hand side stay zero (L is lower
        // triangular): solve only the trailing block from the first nonzero row. With the
        // compactly supported kernel a new node couples only to nearby old ones, so this skips
        // part of the factor.
        let first = (0..k)
            .filter_map(|c| {
                rhs[c * self.dim..(c + 1) * self.dim]
                    .iter()
                    .position(|v| *v != 0.0)
            })
            .min();
        let Some(from) = first else {
            return;
        };
        let len = self.dim - from;
        let l = self.l().submatrix(from, from, len, len);
        let x = MatMut::from_column_major_slice_with_stride_mut(&mut rhs[from..], len, k, self.dim);
        solve_lower_triangular_in_place(l, x, par);
    }

    /// Solves L[from.., from..] z = b in place (the trailing diagonal block).
    pub(crate) fn solve_lower_tail(&self, from: usize, rhs: &mut [f64], parallel: bool) {
        let len = self.dim.saturating_sub(from);
        if len == 0 || rhs.len() != len {
            return;
        }
        let par = par_for(len, parallel);
        let l = self.l().submatrix(from, from, len, len);
        let x = MatMut::from_column_major_slice_mut(rhs, len, 1);
        solve_lower_triangular_in_place(l, x, par);
    }

    /// Solves Lᵀ x = b in place for one right-hand side.
    pub(crate) fn solve_upper_t(&self, rhs: &mut [f64], parallel: bool) {
        if self.dim == 0 {
            return;
        }
        let par = par_for(self.dim, parallel);
        let x = MatMut::from_column_major_slice_mut(rhs, self.dim, 1);
        solve_upper_triangular_in_place(self.l().transpose(), x, par);
    }

    /// Borders the factor with k new rows/columns. `x` = L⁻¹ B (column-major `dim`×`k`, from
    /// [`Self::solve_lower`]) and `d` = the new diagonal block D (column-major `k`×`k`, lower
    /// triangle at least). Atomic: on error the factor is unchanged. Returns the smallest new
    /// pivot ratio.
    pub(crate) fn append(
        &mut self,
        x: &[f64],
        mut d: Vec<f64>,
        k: usize,
        pivot_rel_tol: f64,
        parallel: bool,
    ) -> Result<f64, CollocationError> {
        if k == 0 {
            return Ok(f64::INFINITY);
        }
        // Symmetrise D from its lower triangle so the full-matrix product below is valid.
        for j in 0..k {
            for i in j + 1..k {
                d[i * k + j] = d[j * k + i];
            }
        }
        let par = par_for(self.dim.max(k), parallel);
        if self.dim > 0 {
            let xm = MatRef::from_column_major_slice(x, self.dim, k);
            let s = MatMut::from_column_major_slice_mut(&mut d, k, k);
            matmul(s, Accum::Add, xm.transpose(), xm, -1.0, par);
        }
        // Factor the Schur complement S = D − L₂₁L₂₁ᵀ. Its pivots are checked against the
        // original diagonal of D below, as (L₂₂)_ii² / A'_ii with
        // A'_ii = ‖row i of L₂₁‖² + ‖row i of L₂₂‖².
        factor_in_place(
            &mut d,
            k,
            k,
            0.0,
            parallel,
            "bordered Cholesky update (new points make the collocation matrix singular)",
        )?;
        let mut min_ratio = f64::INFINITY;
        for r in 0..k {
            let row_norm2: f64 = (0..self.dim)
                .map(|c| x[r * self.dim + c].powi(2))
                .sum::<f64>()
                + (0..r).map(|c| d[c * k + r].powi(2)).sum::<f64>();
            let l = d[r * k + r];
            let ratio = l * l / (row_norm2 + l * l);
            min_ratio = min_ratio.min(ratio);
        }
        if min_ratio.is_nan() || min_ratio < pivot_rel_tol {
            return Err(CollocationError::Singular {
                what: "bordered Cholesky update (new points make the collocation matrix singular)",
            });
        }
        let new_dim = self.dim + k;
        if new_dim > self.cap {
            let grown = (self.cap + self.cap / 2).max(new_dim);
            self.reserve(grown)?;
        }
        let (old, cap) = (self.dim, self.cap);
        // L₂₁ = Xᵀ: row old + r of column c is X[c, r].
        for c in 0..old {
            let col = &mut self.buf[c * cap..c * cap + new_dim];
            for r in 0..k {
                col[old + r] = x[r * old + c];
            }
        }
        for c in 0..k {
            let col = &mut self.buf[(old + c) * cap..(old + c) * cap + new_dim];
            col[..old + c].fill(0.0);
            col[old + c..].copy_from_slice(&d[c * k + c..c * k + k]);
        }
        self.dim = new_dim;
        self.min_pivot_ratio = self.min_pivot_ratio.min(min_ratio);
        Ok(min_ratio)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize) -> Vec<f64> {
        // A = I·n + ones·0.5 + small asymmetric-looking but symmetric perturbation.
        let mut a = vec![0.0; n * n];
        for j in 0..n {
            for i in 0..n {
                a[j * n + i] =
                    0.5 / (1.0 + (i as f64 - j as f64).abs()) + if i == j { n as f64 } else { 0.0 };
            }
        }
        a
    }

    #[test]
    fn bordered_factor_equals_full_factor() -> Result<(), CollocationError> {
        let n = 9;
        let a = spd(n);
        let full = GrowableCholesky::factor_new(
            n,
            n,
            |buf, s| {
                for j in 0..n {
                    for i in j..n {
                        buf[j * s + i] = a[j * n + i];
                    }
                }
            },
            1e-14,
            false,
        )?;
        let n0 = 5;
        let mut grown = GrowableCholesky::factor_new(
            n0,
            n0,
            |buf, s| {
                for j in 0..n0 {
                    for i in j..n0 {
                        buf[j * s + i] = a[j * n + i];
                    }
                }
            },
            1e-14,
            false,
        )?;
        let k = n - n0;
        let mut x = vec![0.0; n0 * k];
        for c in 0..k {
            for r in 0..n0 {
                x[c * n0 + r] = a[(n0 + c) * n + r];
            }
        }
        grown.solve_lower(&mut x, k, false);
        let mut d = vec![0.0; k * k];
        for c in 0..k {
            for r in 0..k {
                d[c * k + r] = a[(n0 + c) * n + n0 + r];
            }
        }
        grown.append(&x, d, k, 1e-14, false)?;
        assert_eq!(grown.dim(), n);
        for j in 0..n {
            for i in 0..n {
                let (g, f) = (grown.l()[(i, j)], full.l()[(i, j)]);
                assert!((g - f).abs() < 1e-13, "L[{i},{j}]: grown {g} vs full {f}");
            }
        }
        Ok(())
    }

    #[test]
    fn dependent_row_is_rejected_and_factor_unchanged() -> Result<(), CollocationError> {
        let n0 = 3;
        let a = spd(n0);
        let mut f = GrowableCholesky::factor_new(
            n0,
            n0,
            |buf, s| {
                for j in 0..n0 {
                    for i in j..n0 {
                        buf[j * s + i] = a[j * n0 + i];
                    }
                }
            },
            1e-14,
            false,
        )?;
        let before = f.clone();
        // Append a copy of row/column 0: exactly dependent.
        let mut x: Vec<f64> = (0..n0).map(|r| a[r]).collect();
        f.solve_lower(&mut x, 1, false);
        let res = f.append(&x, vec![a[0]], 1, 1e-12, false);
        assert!(matches!(res, Err(CollocationError::Singular { .. })));
        assert_eq!(f.dim(), before.dim());
        assert_eq!(f.buf, before.buf);
        Ok(())
    }
}
