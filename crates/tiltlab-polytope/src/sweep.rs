//! Parallel, deterministic sweeps over (α, β) grids.
//!
//! Cells are evaluated with rayon and collected in grid order, so the output does not depend on
//! the number of threads (each cell is a pure function of its (α, β); with [`sweep_blocks`], of
//! its (α, β) and the earlier cells of its fixed block). Row-major layout:
//! `index = i_beta · alphas.len() + i_alpha`. A progress callback receives the number of cells
//! finished so far (called from worker threads, at most every `alphas.len()` cells).

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::Vector3;
use rayon::prelude::*;
use tiltlab_model::platform::cant_sign;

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
            // the shared counter costs ~25 % at 2 threads on the fast V_F path: only with a sink
            if let Some(cb) = progress {
                let k = done.fetch_add(1, Ordering::Relaxed) + 1;
                if k.is_multiple_of(step) || k == grid.len() {
                    cb(k);
                }
            }
            out
        })
        .collect()
}

/// Cells per block of [`sweep_blocks`].
pub const SWEEP_BLOCK: usize = 256;

/// As [`sweep`], with a per-block state: the cells, in grid order, are cut into blocks of
/// [`SWEEP_BLOCK`] consecutive cells; the blocks run in parallel, each with a fresh state from
/// `init` and its cells in order through `f(&mut state, α, β)`. A cell's result depends on its
/// block's earlier cells only, and the blocks do not depend on the thread count: a state that
/// changes results at the rounding level (a [`crate::hull::VolumeCache`]) still gives the
/// same bits at any thread count.
pub fn sweep_blocks<T, S, I, F>(
    grid: &Grid,
    init: I,
    f: F,
    progress: Option<&(dyn Fn(usize) + Sync)>,
) -> Vec<T>
where
    T: Send,
    I: Fn() -> S + Sync,
    F: Fn(&mut S, f64, f64) -> T + Sync,
{
    let done = AtomicUsize::new(0);
    let n = grid.len();
    let blocks = n.div_ceil(SWEEP_BLOCK);
    let per_block: Vec<Vec<T>> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            let mut state = init();
            let cells = b * SWEEP_BLOCK..((b + 1) * SWEEP_BLOCK).min(n);
            let len = cells.len();
            let out: Vec<T> = cells
                .map(|i| {
                    let (a, be) = grid.cell(i);
                    f(&mut state, a, be)
                })
                .collect();
            if let Some(cb) = progress {
                cb(done.fetch_add(len, Ordering::Relaxed) + len);
            }
            out
        })
        .collect();
    per_block.into_iter().flatten().collect()
}

/// Largest rotor count of the allocation-free fast path.
pub const FAST_MAX_ROTORS: usize = 16;

/// V_F of a uniform n-rotor star platform by the exact zonotope formula, allocation-free:
/// generators `g_k = c_f ū z_Pk(α, β)` (N). `thrust_max = c_f ū` (N). For many cells, build one
/// [`StarVolume`] (the arm azimuths' sines and cosines once) and call [`StarVolume::volume`].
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
    StarVolume::new(n, thrust_max)?.volume(alpha, beta)
}

/// The exact V_F of uniform n-rotor star platforms (arm azimuths `k 2π/n`, cant `±α` by
/// [`cant_sign`], dihedral `β`, thrust `c_f ū` per rotor) at any (α, β), allocation-free: the
/// azimuths' sines and cosines are computed once here, and a cell costs three `sin_cos` (of α,
/// −α, β) and the C(n, 3) triple products of `V_F = Σ_{i<j<k} |det(g_i, g_j, g_k)|` (§3.3).
/// The generators are the same bits as [`tiltlab_model::platform::rotor_axis`]'s (a test checks
/// it), so the volumes are those of the platform route.
#[derive(Debug, Clone, Copy)]
pub struct StarVolume {
    n: usize,
    thrust_max: f64,
    /// `(sin, cos)` of each arm azimuth.
    azimuth: [(f64, f64); FAST_MAX_ROTORS],
}

impl StarVolume {
    /// `n` rotors of thrust `thrust_max = c_f ū` (N) each.
    ///
    /// # Errors
    /// [`PolytopeError::OutOfRange`] if `n` ∉ 3..=16, [`PolytopeError::NonFinite`] for a
    /// non-finite `thrust_max`.
    pub fn new(n: usize, thrust_max: f64) -> Result<Self, PolytopeError> {
        if !(3..=FAST_MAX_ROTORS).contains(&n) {
            return Err(PolytopeError::OutOfRange {
                field: "n_rotors",
                value: n as f64,
                expected: "3..=16",
            });
        }
        crate::error::finite("thrust_max", thrust_max)?;
        let mut azimuth = [(0.0, 1.0); FAST_MAX_ROTORS];
        for (k, sc) in azimuth.iter_mut().enumerate().take(n) {
            *sc = (k as f64 * std::f64::consts::TAU / n as f64).sin_cos();
        }
        Ok(Self {
            n,
            thrust_max,
            azimuth,
        })
    }

    /// V_F (N³) at cant `alpha` and dihedral `beta` (rad).
    ///
    /// # Errors
    /// [`PolytopeError::NonFinite`] for a non-finite angle.
    pub fn volume(&self, alpha: f64, beta: f64) -> Result<f64, PolytopeError> {
        crate::error::finite("alpha", alpha)?;
        crate::error::finite("beta", beta)?;
        // rotor_axis(az, β, ±α): R_z(az) R_y(β) R_x(±α) e₃, the same operations
        let plus = alpha.sin_cos();
        let minus = (-alpha).sin_cos();
        let (sb, cb) = beta.sin_cos();
        let mut g = [Vector3::zeros(); FAST_MAX_ROTORS];
        for (k, (gk, &(sz, cz))) in g.iter_mut().zip(&self.azimuth).enumerate().take(self.n) {
            let (sa, ca) = if cant_sign(k) > 0.0 { plus } else { minus };
            let (x, y, z) = (sb * ca, -sa, cb * ca);
            *gk = Vector3::new(cz * x - sz * y, sz * x + cz * y, z) * self.thrust_max;
        }
        Ok(zonotope_volume(&g[..self.n]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tiltlab_model::platform::rotor_axis;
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

    /// The generators of `StarVolume` are `rotor_axis`'s bits: the volume equals
    /// `zonotope_volume` of the `rotor_axis` generators exactly, for n = 3..=16 on a grid.
    #[test]
    fn star_volume_is_bit_identical_to_the_rotor_axis_route() {
        for n in [3, 4, 6, 7, 8, 12, 16] {
            let sv = StarVolume::new(n, 17.0).expect("valid");
            for ia in 0..=24 {
                for ib in 0..=12 {
                    let (a, b) = (ia as f64 * 0.13 - 0.2, ib as f64 * 0.26 - 1.57);
                    let g: Vec<Vector3<f64>> = (0..n)
                        .map(|k| {
                            let az = k as f64 * std::f64::consts::TAU / n as f64;
                            rotor_axis(az, b, cant_sign(k) * a) * 17.0
                        })
                        .collect();
                    let v = sv.volume(a, b).expect("finite");
                    assert_eq!(
                        v.to_bits(),
                        zonotope_volume(&g).to_bits(),
                        "n {n}, {a}, {b}"
                    );
                }
            }
        }
        assert!(StarVolume::new(17, 1.0).is_err());
        assert!(StarVolume::new(6, f64::INFINITY).is_err());
        assert!(
            StarVolume::new(6, 1.0)
                .expect("valid")
                .volume(0.0, f64::NAN)
                .is_err()
        );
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

    /// V_F by the cached hull route in blocks: the same bits at 1, 2 and 3 threads, and the
    /// exact formula's value to 1e−9.
    #[test]
    fn cached_hull_blocks_are_deterministic_across_thread_counts() {
        use crate::hull::VolumeCache;
        use crate::zonotope::{unconstrained_volume, unconstrained_volume_hull_cached};
        // 600 cells: three blocks, the last one partial
        let grid = Grid::from_degrees((0.0, 180.0, 30), (-90.0, 90.0, 20));
        assert_eq!(grid.len().div_ceil(SWEEP_BLOCK), 3);
        let f = |cache: &mut VolumeCache, a: f64, b: f64| {
            let p = tiltlab_model::presets::hexarotor_table_2_1_params(a, b).expect("valid");
            let v = unconstrained_volume_hull_cached(&p, cache).expect("hull").0;
            (v, unconstrained_volume(&p))
        };
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool")
                .install(|| sweep_blocks(&grid, VolumeCache::new, f, None))
        };
        let one = run(1);
        assert_eq!(one.len(), grid.len());
        for (v, exact) in &one {
            assert!((v - exact).abs() <= 1e-9 * exact.max(1.0), "{v} vs {exact}");
        }
        for threads in [2, 3] {
            let other = run(threads);
            assert!(
                one.iter()
                    .zip(&other)
                    .all(|(x, y)| x.0.to_bits() == y.0.to_bits()),
                "{threads} threads"
            );
        }
    }
}

/// A located peak of a gridded field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// α index.
    pub i_alpha: usize,
    /// β index.
    pub i_beta: usize,
    /// α (rad).
    pub alpha: f64,
    /// β (rad).
    pub beta: f64,
    /// Field value.
    pub value: f64,
}

/// Strict local maxima of a row-major field on `grid` (8-neighbourhood; ties broken by index so
/// a flat-topped peak counts once; NaN cells are ignored), keeping those at least
/// `min_prominence_rel · max(field)` above the lowest value on the square ring of radius `ring`
/// cells around them (which removes ripples). Cells on the grid boundary count when they beat
/// their in-grid neighbours.
///
/// With `alpha_period = Some(T)` and a grid whose α values span exactly one period (last =
/// first + T, as V_F's α ∈ [0, π]: z_P(α + π) = −z_P(α) leaves every volume unchanged), the
/// last α column is identified with the first and neighbourhoods wrap around in α, so a peak
/// on the α = 0 / α = π edge is counted once.
pub fn local_maxima(
    grid: &Grid,
    field: &[f64],
    ring: usize,
    min_prominence_rel: f64,
    alpha_period: Option<f64>,
) -> Vec<Peak> {
    let (na, nb) = (grid.alphas.len(), grid.betas.len());
    if field.len() != na * nb || na == 0 || nb == 0 {
        return Vec::new();
    }
    let periodic = match (alpha_period, grid.alphas.first(), grid.alphas.last()) {
        (Some(t), Some(a0), Some(a1)) if na > 2 => (a1 - a0 - t).abs() <= 1e-9 * t.abs().max(1.0),
        _ => false,
    };
    // number of distinct α columns
    let nc = if periodic { na - 1 } else { na };
    let fmax = field
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let at = |ia: usize, ib: usize| field[ib * na + ia];
    // neighbour column index, or None off-grid
    let col = |ia: usize, da: i64| -> Option<usize> {
        let j = ia as i64 + da;
        if periodic {
            Some(j.rem_euclid(nc as i64) as usize)
        } else if j < 0 || j >= na as i64 {
            None
        } else {
            Some(j as usize)
        }
    };
    let row = |ib: usize, db: i64| -> Option<usize> {
        let j = ib as i64 + db;
        (j >= 0 && j < nb as i64).then_some(j as usize)
    };
    let mut peaks = Vec::new();
    for ib in 0..nb {
        for ia in 0..nc {
            let v = at(ia, ib);
            if !v.is_finite() {
                continue;
            }
            let idx = ib * na + ia;
            let mut is_max = true;
            'n: for db in -1i64..=1 {
                for da in -1i64..=1 {
                    if da == 0 && db == 0 {
                        continue;
                    }
                    let (Some(ja), Some(jb)) = (col(ia, da), row(ib, db)) else {
                        continue;
                    };
                    if ja == ia && jb == ib {
                        continue;
                    }
                    let w = at(ja, jb);
                    let jdx = jb * na + ja;
                    if w > v || (w == v && jdx < idx) {
                        is_max = false;
                        break 'n;
                    }
                }
            }
            if !is_max {
                continue;
            }
            let r = ring.max(1) as i64;
            let mut ring_min = f64::INFINITY;
            for db in -r..=r {
                for da in -r..=r {
                    if da.abs() != r && db.abs() != r {
                        continue;
                    }
                    let (Some(ja), Some(jb)) = (col(ia, da), row(ib, db)) else {
                        continue;
                    };
                    let w = at(ja, jb);
                    if w.is_finite() {
                        ring_min = ring_min.min(w);
                    }
                }
            }
            if !ring_min.is_finite() || v - ring_min >= min_prominence_rel * fmax {
                peaks.push(Peak {
                    i_alpha: ia,
                    i_beta: ib,
                    alpha: grid.alphas[ia],
                    beta: grid.betas[ib],
                    value: v,
                });
            }
        }
    }
    peaks
}
