//! Metrics that are constant in straightening coordinates: the SDP (S2) for (5.14a) at
//! sampled points.
//!
//! Let ξ = Φ(x) be a time-invariant diffeomorphism with DΦ(x) g(x, t) = B constant
//! ([`Straightening`]). Take P(x) = DΦ(x)ᵀ P̃ DΦ(x) with a constant P̃ = P̃ᵀ ≻ 0. Then:
//!
//! - Killing (5.15): L_g P = DΦᵀ (L_B P̃) DΦ = 0 exactly (a constant metric along a constant
//!   field), and integrability (5.16) holds exactly for u_f(x) = Bᵀ P̃ Φ(x):
//!   ∂u_f/∂x = Bᵀ P̃ DΦ = gᵀ DΦᵀ P̃ DΦ = gᵀ P ([`StraightenedMetric`]);
//! - the Lie derivative along the reference field φ = f + gψ of (5.10a) pulls back,
//!   L_φ P = DΦᵀ (ÃᵀP̃ + P̃Ã) DΦ, with Ã the Jacobian of φ in ξ,
//!
//!   ```text
//!   Ã(x, t) = [ DΦ ∂φ/∂x + Σₖ (∂DΦ/∂xₖ · φ) eₖᵀ ] DΦ⁻¹    (∂/∂x of DΦ(x) φ(x, t), times DΦ⁻¹)
//!   ```
//!
//!   (ψ drops out of Ã: ∂(DΦ g)/∂x = ∂B/∂x = 0), and P g = DΦᵀ P̃ B;
//! - so (5.14a), L_φP − ρ P g gᵀ P ⪯ −2λP, is the congruence by the invertible DΦ of
//!
//!   ```text
//!   (S1)   ÃᵀP̃ + P̃Ã − ρ P̃BBᵀP̃ + 2λP̃ ⪯ 0,
//!   ```
//!
//!   which is quadratic in P̃. The congruence by W = P̃⁻¹ turns it into the equivalent
//!
//!   ```text
//!   (S2)   ÃW + WÃᵀ − ρ BBᵀ + 2λW ⪯ 0,
//!   ```
//!
//!   linear in (W, ρ) jointly for a fixed λ (the dual/CCM form; by Finsler's lemma (S2) holds
//!   for some ρ at a point iff B⊥ᵀ(ÃW + WÃᵀ + 2λW)B⊥ ≺ 0 there);
//! - (5.14b) holds globally when DΦ is bounded with bounded inverse.
//!
//! (S2) is homogeneous: (W, ρ) → (cW, cρ) keeps it. We fix the scale by W ⪰ I, i.e. P̃ ⪯ I,
//! which also bounds the effective feedback gain κ P̃ = (ρ/2) P̃ ⪯ (ρ/2) I of u = −κ(u_f(x) −
//! u_f(z)). With a margin μ ≥ 0 and the sample points (xᵢ, tᵢ), [`straightened_metric_sdp`]
//! solves one of ([`MetricObjective`])
//!
//! ```text
//! MinConditionNumber{ρ}:  min t   s.t.  ρBBᵀ − ÃᵢW − WÃᵢᵀ − 2λW − μI ⪰ 0 ∀i,  I ⪯ W ⪯ tI;
//! MinRho{c̄}:              min ρ   s.t.  ρBBᵀ − ÃᵢW − WÃᵢᵀ − 2λW − μI ⪰ 0 ∀i,  I ⪯ W ⪯ c̄I, ρ ≥ 0;
//! ```
//!
//! t (or c̄) bounds cond(P̃) = λ_max(W)/λ_min(W). A margin μ in (S2) means
//! DΦᵀ(S1)DΦ = L_φP − ρPggᵀP + 2λP ⪯ −μ DΦᵀP̃²DΦ ≺ 0 in x, so the certificate
//! ([`crate::certificate::certify`]) holds on the samples with a positive (if small) margin.
//!
//! The result is a [`MetricSdpSolution`]: status, P̃ and W, ρ, the condition bound, the margin
//! of (S2) recomputed on the samples, iterations and times; [`MetricSdpSolution::metric`]
//! gives the [`StraightenedMetric`].

use std::time::{Duration, Instant};

use nalgebra::{DMatrix, SMatrix, SVector};

use super::program::{
    LmiProgram, SdpSettings, SdpStatus, check_margin, dense, sym_basis, sym_from_pairs, sym_pairs,
};
use crate::ContractionError;
use crate::certificate::Samples;
use crate::metric::{ContractionMetric, FeedbackPotential, check_spd, symmetric_eigenvalues};
use crate::system::{ControlAffine, reference_jacobian};

/// A time-invariant coordinate change ξ = Φ(x) in which the input matrix is constant:
/// DΦ(x) g(x, t) = B for all x, t.
pub trait Straightening<const N: usize, const M: usize> {
    /// ξ = Φ(x).
    fn map(&self, x: &SVector<f64, N>) -> SVector<f64, N>;

    /// DΦ(x) (invertible).
    fn jacobian(&self, x: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// ∂DΦ/∂xₖ for k = 0..n.
    fn jacobian_partials(&self, x: &SVector<f64, N>) -> [SMatrix<f64, N, N>; N];

    /// The constant B = DΦ(x) g(x, t).
    fn straightened_input(&self) -> SMatrix<f64, N, M>;
}

/// P(x) = DΦ(x)ᵀ P̃ DΦ(x) with a constant P̃ ≻ 0, and u_f(x) = Bᵀ P̃ Φ(x): an exact Killing
/// metric (5.15) with an exactly integrable potential (5.16) (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightenedMetric<Phi, const N: usize, const M: usize> {
    map: Phi,
    p_tilde: SMatrix<f64, N, N>,
}

impl<Phi: Straightening<N, M>, const N: usize, const M: usize> StraightenedMetric<Phi, N, M> {
    /// The metric of a constant P̃ = P̃ᵀ ≻ 0 in ξ = Φ(x).
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for non-finite or asymmetric entries,
    /// [`ContractionError::Singular`] if P̃ is not positive definite.
    pub fn new(map: Phi, p_tilde: SMatrix<f64, N, N>) -> Result<Self, ContractionError> {
        check_spd("StraightenedMetric P̃", &p_tilde)?;
        Ok(StraightenedMetric { map, p_tilde })
    }

    /// P̃.
    pub fn p_tilde(&self) -> &SMatrix<f64, N, N> {
        &self.p_tilde
    }

    /// The coordinate map.
    pub fn map(&self) -> &Phi {
        &self.map
    }
}

impl<Phi: Straightening<N, M>, const N: usize, const M: usize> ContractionMetric<N>
    for StraightenedMetric<Phi, N, M>
{
    fn metric(&self, x: &SVector<f64, N>, _t: f64) -> SMatrix<f64, N, N> {
        let d = self.map.jacobian(x);
        d.transpose() * self.p_tilde * d
    }

    fn partials(&self, x: &SVector<f64, N>, _t: f64) -> [SMatrix<f64, N, N>; N] {
        let d = self.map.jacobian(x);
        let dd = self.map.jacobian_partials(x);
        std::array::from_fn(|k| {
            let a = dd[k].transpose() * self.p_tilde * d;
            a + a.transpose()
        })
    }

    fn time_partial(&self, _x: &SVector<f64, N>, _t: f64) -> SMatrix<f64, N, N> {
        SMatrix::zeros()
    }
}

impl<Phi: Straightening<N, M>, const N: usize, const M: usize> FeedbackPotential<N, M>
    for StraightenedMetric<Phi, N, M>
{
    /// u_f(x) = Bᵀ P̃ Φ(x).
    fn potential(&self, x: &SVector<f64, N>, _t: f64) -> SVector<f64, M> {
        self.map.straightened_input().transpose() * self.p_tilde * self.map.map(x)
    }

    /// ∂u_f/∂x = Bᵀ P̃ DΦ(x).
    fn gradient(&self, x: &SVector<f64, N>, _t: f64) -> SMatrix<f64, M, N> {
        self.map.straightened_input().transpose() * self.p_tilde * self.map.jacobian(x)
    }
}

/// What the metric SDP optimises (module docs); both fix the scale by W = P̃⁻¹ ⪰ I.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MetricObjective {
    /// Fixed ρ of (5.14a); minimise t with I ⪯ W ⪯ tI (t bounds cond(P̃)).
    MinConditionNumber {
        /// ρ > 0.
        rho: f64,
    },
    /// Minimise ρ ≥ 0 with I ⪯ W ⪯ c̄ I.
    MinRho {
        /// c̄ ≥ 1, the bound on cond(P̃).
        condition_max: f64,
    },
}

/// Options of [`straightened_metric_sdp`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricSdpOptions {
    /// The rate λ > 0 of (5.14a).
    pub lambda: f64,
    /// What to optimise.
    pub objective: MetricObjective,
    /// μ ≥ 0: (S2) is imposed as ⪯ −μI (in the normalisation W ⪰ I).
    pub margin: f64,
    /// Solver settings.
    pub settings: SdpSettings,
    /// `Some(k)`: the output-feedback form for y = ξ_k — W_kj = 0 for j ≠ k (the unknowns are
    /// left out), so W and P̃ = W⁻¹ are block diagonal with P̃ e_k = p̃_kk e_k and, when B = e_k,
    /// gᵀP = p̃_kk ∂ξ_k/∂x, i.e. (5.38) holds exactly with u_f(y) = p̃_kk y (e.g. `Some(0)`
    /// when ξ₁ = y). `None`: a full W.
    pub decouple: Option<usize>,
}

impl MetricSdpOptions {
    fn validate(&self) -> Result<(), ContractionError> {
        if !(self.lambda.is_finite() && self.lambda > 0.0) {
            return Err(ContractionError::BadParameter {
                name: "lambda",
                value: self.lambda,
                why: "must be finite and positive",
            });
        }
        check_margin(self.margin)?;
        match self.objective {
            MetricObjective::MinConditionNumber { rho } => {
                if !(rho.is_finite() && rho > 0.0) {
                    return Err(ContractionError::BadParameter {
                        name: "rho",
                        value: rho,
                        why: "must be finite and positive",
                    });
                }
            }
            MetricObjective::MinRho { condition_max } => {
                if !(condition_max.is_finite() && condition_max >= 1.0) {
                    return Err(ContractionError::BadParameter {
                        name: "condition_max",
                        value: condition_max,
                        why: "must be finite and at least 1",
                    });
                }
            }
        }
        self.settings.validate()
    }
}

/// The outcome of [`straightened_metric_sdp`].
#[derive(Debug, Clone, PartialEq)]
pub struct MetricSdpSolution<const N: usize> {
    /// How the solve ended.
    pub status: SdpStatus,
    /// P̃ = W⁻¹ (`None` unless solved).
    pub p_tilde: Option<SMatrix<f64, N, N>>,
    /// W as solved (`None` unless solved).
    pub w: Option<SMatrix<f64, N, N>>,
    /// ρ: the fixed value, or the optimum of `MinRho` (NaN unless solved).
    pub rho: f64,
    /// λ imposed.
    pub lambda: f64,
    /// μ imposed.
    pub margin: f64,
    /// t of `MinConditionNumber` (optimum) or c̄ of `MinRho` (NaN unless solved for t).
    pub condition_bound: f64,
    /// cond(P̃) = λ_max(W)/λ_min(W) of the solution (NaN unless solved).
    pub condition_number: f64,
    /// min over the samples of λ_min(ρBBᵀ − ÃW − WÃᵀ − 2λW), recomputed from the solution:
    /// ≥ μ up to the solver tolerance (NaN unless solved).
    pub sample_margin: f64,
    /// Number of sample points (one LMI block each).
    pub n_samples: usize,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Clarabel's reported time (setup and solve).
    pub solve_time: Duration,
    /// Wall time including the Jacobians and the assembly.
    pub wall_time: Duration,
}

impl<const N: usize> MetricSdpSolution<N> {
    /// P̃, or why there is none.
    ///
    /// # Errors
    /// [`ContractionError::NotConverged`] unless the status is solved.
    pub fn solved_p_tilde(&self) -> Result<SMatrix<f64, N, N>, ContractionError> {
        match (self.status.is_solved(), self.p_tilde) {
            (true, Some(p)) => Ok(p),
            _ => Err(ContractionError::NotConverged {
                what: "metric SDP (see the status)",
                iterations: self.iterations as usize,
            }),
        }
    }

    /// The metric P = DΦᵀ P̃ DΦ (and potential u_f = BᵀP̃Φ) for the map it was solved with.
    ///
    /// # Errors
    /// As [`MetricSdpSolution::solved_p_tilde`] and [`StraightenedMetric::new`].
    pub fn metric<Phi: Straightening<N, M>, const M: usize>(
        &self,
        map: Phi,
    ) -> Result<StraightenedMetric<Phi, N, M>, ContractionError> {
        StraightenedMetric::new(map, self.solved_p_tilde()?)
    }
}

/// Ã(x, t) = [DΦ ∂φ/∂x + Σₖ (∂DΦ/∂xₖ φ) eₖᵀ] DΦ⁻¹, the Jacobian of φ = f + gψ in ξ, after
/// checking DΦ g = B.
fn straightened_jacobian<S, Phi, F, const N: usize, const M: usize, const P: usize>(
    system: &S,
    map: &Phi,
    psi: &F,
    x: &SVector<f64, N>,
    t: f64,
) -> Result<SMatrix<f64, N, N>, ContractionError>
where
    S: ControlAffine<N, M, P> + ?Sized,
    Phi: Straightening<N, M> + ?Sized,
    F: Fn(f64) -> SVector<f64, M> + ?Sized,
{
    let d = map.jacobian(x);
    let b = map.straightened_input();
    let residual = (d * system.input_matrix(x, t) - b).amax();
    if residual.is_nan() || residual > 1e-9 * b.amax().max(1.0) {
        return Err(ContractionError::BadParameter {
            name: "straightening DΦ(x) g(x, t) − B",
            value: residual,
            why: "DΦ(x) g(x, t) must equal the constant B at every sample",
        });
    }
    let d_inv = d.try_inverse().ok_or(ContractionError::Singular {
        what: "DΦ(x) at a sample",
    })?;
    let w = psi(t);
    let value = system.vector_field(x, t, &w);
    let mut j = d * reference_jacobian(system, x, t, &w);
    for (k, dk) in map.jacobian_partials(x).iter().enumerate() {
        let col = j.column(k) + dk * value;
        j.set_column(k, &col);
    }
    let a = j * d_inv;
    if let Some(&value) = a.iter().find(|v| !v.is_finite()) {
        return Err(ContractionError::BadParameter {
            name: "straightened Jacobian Ã at a sample",
            value,
            why: "must be finite",
        });
    }
    Ok(a)
}

/// The metric SDP of the module docs: a constant P̃ in the straightening coordinates of `map`
/// satisfying (5.14a) (as (S2), with margin μ) at every sample, with the objective of
/// `options`. Each sample (x, t) gives one N×N PSD block.
///
/// # Errors
/// [`ContractionError::BadParameter`] for bad options, or a sample where DΦ g ≠ B or Ã is not
/// finite; [`ContractionError::Singular`] where DΦ is not invertible or the solved W has no
/// positive-definite inverse. Solver outcomes (infeasible, …) are a status, not an error.
pub fn straightened_metric_sdp<S, Phi, F, const N: usize, const M: usize, const P: usize>(
    system: &S,
    map: &Phi,
    psi: &F,
    samples: &Samples<N>,
    options: &MetricSdpOptions,
) -> Result<MetricSdpSolution<N>, ContractionError>
where
    S: ControlAffine<N, M, P> + ?Sized,
    Phi: Straightening<N, M> + ?Sized,
    F: Fn(f64) -> SVector<f64, M> + ?Sized,
{
    options.validate()?;
    if let Some(k) = options.decouple
        && k >= N
    {
        return Err(ContractionError::Dimension {
            what: "decoupled coordinate index (must be < number of states)",
            expected: N,
            got: k,
        });
    }
    let start = Instant::now();
    let lambda = options.lambda;
    let mu = options.margin;
    // Output-feedback form: the unknowns W_kj, j ≠ k, are left out (fixed at 0).
    let pairs: Vec<(usize, usize)> = sym_pairs(N)
        .into_iter()
        .filter(|&(i, j)| {
            options
                .decouple
                .is_none_or(|k| i == j || (i != k && j != k))
        })
        .collect();
    let nw = pairs.len();
    let s_idx = nw; // t or ρ
    let b = map.straightened_input();
    let bbt = b * b.transpose();
    let id = SMatrix::<f64, N, N>::identity();
    let basis: Vec<SMatrix<f64, N, N>> = pairs.iter().map(|&(i, j)| sym_basis(i, j)).collect();

    let jacobians = samples
        .points()
        .iter()
        .map(|(x, t)| straightened_jacobian(system, map, psi, x, *t))
        .collect::<Result<Vec<_>, _>>()?;

    let mut prog = LmiProgram::new(nw + 1)?;
    let mut cost = vec![0.0; nw + 1];
    cost[s_idx] = 1.0;
    prog.set_cost(&cost)?;
    for a in &jacobians {
        // ρBBᵀ − ÃW − WÃᵀ − 2λW − μI ⪰ 0
        let mut terms: Vec<(usize, DMatrix<f64>)> = basis
            .iter()
            .enumerate()
            .map(|(k, e)| {
                (
                    k,
                    dense(&(-(a * e + e * a.transpose() + e * (2.0 * lambda)))),
                )
            })
            .collect();
        let f0 = match options.objective {
            MetricObjective::MinConditionNumber { rho } => bbt * rho - id * mu,
            MetricObjective::MinRho { .. } => {
                terms.push((s_idx, dense(&bbt)));
                -id * mu
            }
        };
        prog.add_lmi(dense(&f0), terms)?;
    }
    // W − I ⪰ 0
    prog.add_lmi(
        dense(&(-id)),
        basis
            .iter()
            .enumerate()
            .map(|(k, e)| (k, dense(e)))
            .collect(),
    )?;
    let minus_w: Vec<(usize, DMatrix<f64>)> = basis
        .iter()
        .enumerate()
        .map(|(k, e)| (k, dense(&(-e))))
        .collect();
    match options.objective {
        MetricObjective::MinConditionNumber { .. } => {
            // tI − W ⪰ 0
            let mut terms = minus_w;
            terms.push((s_idx, dense(&id)));
            prog.add_lmi(DMatrix::zeros(N, N), terms)?;
        }
        MetricObjective::MinRho { condition_max } => {
            // c̄I − W ⪰ 0, ρ ≥ 0
            prog.add_lmi(dense(&(id * condition_max)), minus_w)?;
            prog.add_lmi(DMatrix::zeros(1, 1), vec![(s_idx, DMatrix::identity(1, 1))])?;
        }
    }
    let sol = prog.solve(&options.settings)?;

    let mut out = MetricSdpSolution {
        status: sol.status,
        p_tilde: None,
        w: None,
        rho: match options.objective {
            MetricObjective::MinConditionNumber { rho } => rho,
            MetricObjective::MinRho { .. } => f64::NAN,
        },
        lambda,
        margin: mu,
        condition_bound: match options.objective {
            MetricObjective::MinConditionNumber { .. } => f64::NAN,
            MetricObjective::MinRho { condition_max } => condition_max,
        },
        condition_number: f64::NAN,
        sample_margin: f64::NAN,
        n_samples: samples.len(),
        iterations: sol.iterations,
        solve_time: sol.solve_time,
        wall_time: Duration::ZERO,
    };
    if sol.status.is_solved() {
        let w = sym_from_pairs::<N>(&pairs, &sol.y);
        let s = sol.y.get(s_idx).copied().unwrap_or(f64::NAN);
        match options.objective {
            MetricObjective::MinConditionNumber { .. } => out.condition_bound = s,
            // ρ ≥ 0 holds to the solver tolerance; clip the round-off.
            MetricObjective::MinRho { .. } => out.rho = s.max(0.0),
        }
        let p_tilde = w.try_inverse().map(|p| (p + p.transpose()) * 0.5).ok_or(
            ContractionError::Singular {
                what: "solved W = P̃⁻¹",
            },
        )?;
        check_spd("solved P̃ = W⁻¹", &p_tilde)?;
        let ev = symmetric_eigenvalues(&w);
        out.condition_number = ev[N - 1] / ev[0];
        out.sample_margin = jacobians
            .iter()
            .map(|a| {
                let lmi = bbt * out.rho - a * w - w * a.transpose() - w * (2.0 * lambda);
                symmetric_eigenvalues(&lmi)[0]
            })
            .fold(f64::INFINITY, f64::min);
        out.w = Some(w);
        out.p_tilde = Some(p_tilde);
    }
    out.wall_time = start.elapsed();
    Ok(out)
}
