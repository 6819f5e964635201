//! Parallel, deterministic sweeps over (α, β) grids.
//!
//! Cells are evaluated with rayon and collected in grid order, so the output does not depend on
//! the number of threads (each cell is a pure function of its (α, β)). Row-major layout:
//! `index = i_beta · alphas.len() + i_alpha`. A progress callback receives the number of cells
//! finished so far (called from worker threads, at most every `alphas.len()` cells).

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::Vector3;
use rayon::prelude::*;
use tiltlab_model::platform::{cant_sign, rotor_axis};

use crate::PolytopeError;
use crate::zonotope::zonotope_volume;

/// A rectangular (α, β) grid (rad).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Cant angles (rad), the fast index.
    pub alphas: Vec<f64>,
    /// Dihedral angles (rad), the slow index.
    pub betas: Vec<f64>,
}

impl Grid {
    /// `count` evenly spaced values from `start` to `end` inclusive (`count = 1` gives `start`).
    pub fn linspace(start: f64, end: f64, count: usize) -> Vec<f64> {
        match count {
            0 => Vec::new(),
            1 => vec![start],
            _ => (0..count)
                .map(|k| start + (end - start) * k as f64 / (count - 1) as f64)
                .collect(),
        }
    }
    /// Grid from degree ranges `(start, end, count)`.
    pub fn from_degrees(alpha: (f64, f64, usize), beta: (f64, f64, usize)) -> Self {
        Grid {
            alphas: Self::linspace(alpha.0.to_radians(), alpha.1.to_radians(), alpha.2),
            betas: Self::linspace(beta.0.to_radians(), beta.1.to_radians(), beta.2),
        }
    }
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.alphas.len() * self.betas.len()
    }
    /// `true` if the grid has no cell.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// (α, β) of cell `index`.
    pub fn cell(&self, index: usize) -> (f64, f64) {
        let na = self.alphas.len().max(1);
        (self.alphas[index % na], self.betas[index / na])
    }
}

/// Evaluates `f(α, β)` on every cell, in parallel, returning results in grid order.
pub fn sweep<T, F>(grid: &Grid, f: F, progress: Option<&(dyn Fn(usize) + Sync)>) -> Vec<T>
where
    T: Send,
    F: Fn(f64, f64) -> T + Sync,
{
    let done = AtomicUsize::new(0);
    let step = grid.alphas.len().max(1);
    (0..grid.len())
        .into_par_iter()
        .map(|i| {
            let (a, b) = grid.cell(i);
            let out = f(a, b);
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(cb) = progress
                && (k.is_multiple_of(step) || k == grid.len())
            {
                cb(k);
            }
            out
        })
        .collect()
}

/// Largest rotor count of the allocation-free fast path.
pub const FAST_MAX_ROTORS: usize = 16;

/// V_F of a uniform n-rotor star platform by the exact zonotope formula, allocation-free:
/// generators `g_k = c_f ū z_Pk(α, β)` (N). `thrust_max = c_f ū` (N).
///
/// # Errors
/// [`PolytopeError::OutOfRange`] if `n` ∉ 3..=16, [`PolytopeError::NonFinite`] for non-finite
/// inputs.
pub fn star_unconstrained_volume(
    n: usize,
    alpha: f64,
    beta: f64,
    thrust_max: f64,
) -> Result<f64, PolytopeError> {
    if !(3..=FAST_MAX_ROTORS).contains(&n) {
        return Err(PolytopeError::OutOfRange {
            field: "n_rotors",
            value: n as f64,
            expected: "3..=16",
        });
    }
    crate::error::finite("alpha", alpha)?;
    crate::error::finite("beta", beta)?;
    crate::error::finite("thrust_max", thrust_max)?;
    let mut g = [Vector3::zeros(); FAST_MAX_ROTORS];
    for (k, gk) in g.iter_mut().enumerate().take(n) {
        let az = k as f64 * std::f64::consts::TAU / n as f64;
        *gk = rotor_axis(az, beta, cant_sign(k) * alpha) * thrust_max;
    }
    Ok(zonotope_volume(&g[..n]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use tiltlab_model::presets;

    #[test]
    fn fast_path_equals_platform_route() {
        for (a, b) in [(0.3, 0.1), (1.7, -0.9), (2.9, 1.4)] {
            let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
            let v = crate::zonotope::unconstrained_volume(&p);
            let fast = star_unconstrained_volume(6, a, b, 1.5e-3 * 108.0 * 108.0).expect("ok");
            assert!((v - fast).abs() < 1e-12 * v);
        }
        assert!(star_unconstrained_volume(2, 0.0, 0.0, 1.0).is_err());
        assert!(star_unconstrained_volume(6, f64::NAN, 0.0, 1.0).is_err());
    }

    #[test]
    fn sweep_is_deterministic_across_thread_counts() {
        let grid = Grid::from_degrees((0.0, 180.0, 19), (-90.0, 90.0, 11));
        let f = |a: f64, b: f64| star_unconstrained_volume(6, a, b, 17.0).unwrap_or(f64::NAN);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("pool")
            .install(|| sweep(&grid, f, None));
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("pool")
            .install(|| sweep(&grid, f, None));
        assert_eq!(one.len(), grid.len());
        assert!(
            one.iter()
                .zip(&two)
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
    }
}
