//! Shared helpers of the collocation tests.
#![allow(dead_code)]

use nalgebra::DMatrix;

/// Hybrid absolute/relative matrix comparison: |a_ij − b_ij| ≤ atol + rtol·max(|a_ij|, |b_ij|)
/// for every entry, NaN/inf never equal. Returns a message naming the worst entry on failure.
pub fn compare_matrices(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    atol: f64,
    rtol: f64,
) -> Result<(), String> {
    if a.shape() != b.shape() {
        return Err(format!("shape {:?} vs {:?}", a.shape(), b.shape()));
    }
    let mut worst: Option<(usize, usize, f64)> = None;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            let (x, y) = (a[(i, j)], b[(i, j)]);
            if !x.is_finite() || !y.is_finite() {
                return Err(format!("non-finite entry ({i},{j}): {x} vs {y}"));
            }
            let excess = (x - y).abs() - (atol + rtol * x.abs().max(y.abs()));
            if excess > 0.0 && worst.is_none_or(|w| excess > w.2) {
                worst = Some((i, j, excess));
            }
        }
    }
    match worst {
        None => Ok(()),
        Some((i, j, _)) => Err(format!(
            "entry ({i},{j}): {} vs {} (diff {:.3e}, atol {atol:e}, rtol {rtol:e})",
            a[(i, j)],
            b[(i, j)],
            (a[(i, j)] - b[(i, j)]).abs()
        )),
    }
}
