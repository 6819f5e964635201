//! The constant metric of a linear system: the Lyapunov LMI as an SDP.
//!
//! [`lyapunov_sdp`]: for ẋ = A x, condition (5.9) with a constant M = P reads
//! AᵀP + PA ⪯ −2λP. With the normalisation I ⪯ P ⪯ tI and a margin μ ≥ 0 the SDP is
//!
//! ```text
//! min t   s.t.   −(AᵀP + PA + 2λP) − μI ⪰ 0,   P − I ⪰ 0,   tI − P ⪰ 0,
//! ```
//!
//! feasible iff every eigenvalue of A has real part < −λ (for μ > 0); t bounds cond(P).

use std::time::Duration;

use nalgebra::{DMatrix, SMatrix};

use super::program::{
    LmiProgram, SdpSettings, SdpStatus, check_finite, check_margin, dense, sym_basis, sym_from,
    sym_pairs,
};
use crate::ContractionError;

/// The outcome of [`lyapunov_sdp`].
#[derive(Debug, Clone, PartialEq)]
pub struct LyapunovSolution<const N: usize> {
    /// How the solve ended.
    pub status: SdpStatus,
    /// P with I ⪯ P ⪯ tI and AᵀP + PA + 2λP ⪯ −μI (`None` unless solved).
    pub p: Option<SMatrix<f64, N, N>>,
    /// The optimal t (NaN unless solved).
    pub condition_bound: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Clarabel's reported time.
    pub solve_time: Duration,
    /// Wall time including assembly.
    pub wall_time: Duration,
}

/// A constant metric P for ẋ = A x by the Lyapunov LMI ((5.9) with M = P constant):
/// min t s.t. −(AᵀP + PA + 2λP) − μI ⪰ 0, I ⪯ P ⪯ tI (`margin` = μ).
///
/// ```
/// use nalgebra::Matrix3;
/// use tiltlab_contraction::sdp::{SdpSettings, lyapunov_sdp};
///
/// let a = Matrix3::new(-1.0, 2.0, 0.0, 0.0, -2.0, 1.0, 0.0, 0.0, -3.0);
/// let sol = lyapunov_sdp(&a, 0.5, 1e-3, &SdpSettings::default())?;
/// assert!(sol.status.is_solved());
/// let unstable = Matrix3::new(0.5, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
/// assert!(lyapunov_sdp(&unstable, 0.0, 1e-3, &SdpSettings::default())?.status.is_infeasible());
/// # Ok::<(), tiltlab_contraction::ContractionError>(())
/// ```
///
/// # Errors
/// [`ContractionError::BadParameter`] for a non-finite A or λ, a negative or non-finite μ,
/// or bad settings. Infeasibility is a status, not an error.
pub fn lyapunov_sdp<const N: usize>(
    a: &SMatrix<f64, N, N>,
    lambda: f64,
    margin: f64,
    settings: &SdpSettings,
) -> Result<LyapunovSolution<N>, ContractionError> {
    if let Some(&value) = a.iter().find(|v| !v.is_finite()) {
        return Err(ContractionError::BadParameter {
            name: "A",
            value,
            why: "entries must be finite",
        });
    }
    let lambda = check_finite("lambda", lambda)?;
    let margin = check_margin(margin)?;
    let pairs = sym_pairs(N);
    let nw = pairs.len();
    let t_idx = nw;
    let mut prog = LmiProgram::new(nw + 1)?;
    let mut cost = vec![0.0; nw + 1];
    cost[t_idx] = 1.0;
    prog.set_cost(&cost)?;
    let id = SMatrix::<f64, N, N>::identity();
    let basis: Vec<SMatrix<f64, N, N>> = pairs.iter().map(|&(i, j)| sym_basis(i, j)).collect();
    // −(AᵀP + PA + 2λP) − μI ⪰ 0
    prog.add_lmi(
        dense(&(-id * margin)),
        basis
            .iter()
            .enumerate()
            .map(|(k, e)| {
                (
                    k,
                    dense(&(-(a.transpose() * e + e * a + e * (2.0 * lambda)))),
                )
            })
            .collect(),
    )?;
    // P − I ⪰ 0
    prog.add_lmi(
        dense(&(-id)),
        basis
            .iter()
            .enumerate()
            .map(|(k, e)| (k, dense(e)))
            .collect(),
    )?;
    // tI − P ⪰ 0
    let mut upper: Vec<(usize, DMatrix<f64>)> = basis
        .iter()
        .enumerate()
        .map(|(k, e)| (k, dense(&(-e))))
        .collect();
    upper.push((t_idx, dense(&id)));
    prog.add_lmi(DMatrix::zeros(N, N), upper)?;
    let sol = prog.solve(settings)?;
    let solved = sol.status.is_solved();
    Ok(LyapunovSolution {
        status: sol.status,
        p: solved.then(|| sym_from::<N>(&sol.y)),
        condition_bound: if solved { sol.y[t_idx] } else { f64::NAN },
        iterations: sol.iterations,
        solve_time: sol.solve_time,
        wall_time: sol.wall_time,
    })
}
