//! The convex route to contraction metrics: semidefinite programs (Clarabel's PSD cone) that
//! find a metric satisfying the LMIs of thesis Ch. 5 at sampled points (feature `sdp`; needs a
//! system OpenBLAS, apt `libopenblas-dev`).
//!
//! # Generic building block
//!
//! [`LmiProgram`]: minimise cᵀy subject to F₀ⁱ + Σₖ yₖ Fₖⁱ ⪰ 0 for every block i, solved by
//! Clarabel with one `PSDTriangleConeT` per block. Clarabel's cone constraint is s = b − A y ∈ K
//! with s the scaled upper triangle of the symmetric matrix, column by column,
//! (S₀₀, √2 S₀₁, S₁₁, √2 S₀₂, √2 S₁₂, S₂₂, …): so b = svec(F₀) and the k-th column of A is
//! −svec(Fₖ). Solver outcomes (solved, infeasible, iteration limit, …) come back as an
//! [`SdpStatus`] value, never as a panic or an error.
//!
//! # Constant metric of a linear system (Lyapunov LMI)
//!
//! [`lyapunov_sdp`]: for ẋ = A x, condition (5.9) with a constant M = P reads
//! AᵀP + PA ⪯ −2λP. With the normalisation I ⪯ P ⪯ tI and a margin μ ≥ 0 the SDP is
//!
//! ```text
//! min t   s.t.   −(AᵀP + PA + 2λP) − μI ⪰ 0,   P − I ⪰ 0,   tI − P ⪰ 0,
//! ```
//!
//! feasible iff every eigenvalue of A has real part < −λ (for μ > 0); t bounds cond(P).
//!
//! # Metrics that are constant in straightening coordinates (Lorenz, SPEC-NOTES Ch. 5)
//!
//! Let ξ = Φ(x) be a time-invariant diffeomorphism with DΦ(x) g(x, t) = B constant
//! ([`Straightening`]; for the Lorenz system (5.34), Φ of [`crate::lorenz::phi`] and B = e₁,
//! [`LorenzStraightening`]). Take P(x) = DΦ(x)ᵀ P̃ DΦ(x) with a constant P̃ = P̃ᵀ ≻ 0. Then:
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
//! - (5.14b) holds globally when DΦ is bounded with bounded inverse (for Lorenz DΦ depends on
//!   sin x₁ only, see [`LorenzMetric::bounds`]).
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
//! # What sampling covers (Lorenz)
//!
//! For the Lorenz system, DΦ depends on x₁ only and Ã is affine in (x₂, x₃) for fixed x₁
//! (∂f/∂x is affine in x and the correction term is −cos x₁ φ₁ e₂e₁ᵀ with
//! φ₁ = σ(x₂ − x₁) + ψ). (S2) is affine in Ã, so holding at the four corners of an (x₂, x₃)
//! rectangle it holds on the whole rectangle for that x₁; the x-space margin
//! −λ_max(DΦᵀ(S1)DΦ) is concave in (x₂, x₃) likewise. [`lorenz_sdp_samples`] therefore samples
//! only x₁ densely and the box corners in x₂, x₃; what a dense-grid certificate can still
//! find is a violation between the x₁ samples.
//!
//! Measured (tests `sdp_lorenz.rs`, λ = 2, cond(P̃) ≤ 50 like the analytic diag(1, 0.02, 0.02),
//! 201 x₁ values × 4 corners): min ρ ≈ 391 with μ = 10⁻³ (it then fails slightly between
//! samples, margin ≈ −2·10⁻³, repaired by ρ ≈ 471), ≈ 405 with μ = 10 (holds on a 20 011-value
//! x₁ scan); the analytic metric needs ρ ≈ 788 on the same scan (≈ 736 on the 41³ grid, which
//! misses its worst x₁). With 26 x₁ values the optimum fails between samples in a way no ρ
//! repairs (the B⊥ part of (S2)). λ ≥ β = 8/3 is infeasible (ξ₃ ⊥ g decays at rate β).
//!
//! The result is a [`MetricSdpSolution`]: status, P̃ and W, ρ, the condition bound, the margin
//! of (S2) recomputed on the samples, iterations and times; for Lorenz
//! [`MetricSdpSolution::lorenz_metric`] gives a [`LorenzMetric`] (metric, potential and the
//! output potential of §5.4 when P̃e₁ ∥ e₁).

use std::f64::consts::SQRT_2;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, SMatrix, SVector, Vector3};

use crate::ContractionError;
use crate::certificate::{CertificateOptions, CertificateReport, Samples, certify};
use crate::controllers::LorenzExperiment;
use crate::lorenz::{Lorenz, dphi, dphi_dx1, phi};
use crate::metric::{
    FeedbackPotential, LorenzMetric, Metric, check_finite_symmetric, check_spd,
    symmetric_eigenvalues,
};
use crate::system::{ControlAffine, reference_jacobian};

/// How a solve ended (Clarabel's termination status).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SdpStatus {
    /// Solved to the requested tolerances.
    Solved,
    /// Solved to the reduced tolerances.
    AlmostSolved,
    /// The constraints are infeasible (a certificate of infeasibility was found).
    PrimalInfeasible,
    /// Infeasible to the reduced tolerances.
    AlmostPrimalInfeasible,
    /// The objective is unbounded below.
    DualInfeasible,
    /// Unbounded to the reduced tolerances.
    AlmostDualInfeasible,
    /// Iteration limit reached.
    MaxIterations,
    /// Time limit reached.
    MaxTime,
    /// The solver stopped on a numerical error.
    NumericalError,
    /// The solver stopped for lack of progress.
    InsufficientProgress,
    /// The solver did not run or stopped for another reason (including a panic inside the
    /// solver, which is caught).
    Other,
}

impl SdpStatus {
    /// `Solved` or `AlmostSolved`.
    pub fn is_solved(self) -> bool {
        matches!(self, SdpStatus::Solved | SdpStatus::AlmostSolved)
    }

    /// `PrimalInfeasible` or `AlmostPrimalInfeasible`.
    pub fn is_infeasible(self) -> bool {
        matches!(
            self,
            SdpStatus::PrimalInfeasible | SdpStatus::AlmostPrimalInfeasible
        )
    }

    fn from_clarabel(status: SolverStatus) -> Self {
        match status {
            SolverStatus::Solved => SdpStatus::Solved,
            SolverStatus::AlmostSolved => SdpStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible => SdpStatus::PrimalInfeasible,
            SolverStatus::AlmostPrimalInfeasible => SdpStatus::AlmostPrimalInfeasible,
            SolverStatus::DualInfeasible => SdpStatus::DualInfeasible,
            SolverStatus::AlmostDualInfeasible => SdpStatus::AlmostDualInfeasible,
            SolverStatus::MaxIterations => SdpStatus::MaxIterations,
            SolverStatus::MaxTime => SdpStatus::MaxTime,
            SolverStatus::NumericalError => SdpStatus::NumericalError,
            SolverStatus::InsufficientProgress => SdpStatus::InsufficientProgress,
            SolverStatus::Unsolved | SolverStatus::CallbackTerminated => SdpStatus::Other,
        }
    }
}

/// Interior-point settings passed to Clarabel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Iteration limit (Clarabel's default 200).
    pub max_iter: u32,
    /// Duality-gap (absolute and relative) and feasibility tolerance (default 1e-8).
    pub tolerance: f64,
    /// Time limit in seconds (default ∞).
    pub time_limit_s: f64,
    /// Print Clarabel's iteration log (default false).
    pub verbose: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            max_iter: 200,
            tolerance: 1e-8,
            time_limit_s: f64::INFINITY,
            verbose: false,
        }
    }
}

impl SolverSettings {
    fn validate(&self) -> Result<(), ContractionError> {
        if self.max_iter == 0 {
            return Err(ContractionError::BadParameter {
                name: "max_iter",
                value: 0.0,
                why: "at least one iteration",
            });
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(ContractionError::BadParameter {
                name: "tolerance",
                value: self.tolerance,
                why: "must lie in (0, 1)",
            });
        }
        if self.time_limit_s.is_nan() || self.time_limit_s <= 0.0 {
            return Err(ContractionError::BadParameter {
                name: "time_limit_s",
                value: self.time_limit_s,
                why: "must be positive (∞ allowed)",
            });
        }
        Ok(())
    }

    fn clarabel(&self) -> DefaultSettings<f64> {
        DefaultSettings {
            max_iter: self.max_iter,
            time_limit: self.time_limit_s,
            verbose: self.verbose,
            tol_gap_abs: self.tolerance,
            tol_gap_rel: self.tolerance,
            tol_feas: self.tolerance,
            ..DefaultSettings::default()
        }
    }
}

/// One block F₀ + Σₖ yₖ Fₖ ⪰ 0.
#[derive(Debug, Clone, PartialEq)]
struct LmiBlock {
    f0: DMatrix<f64>,
    terms: Vec<(usize, DMatrix<f64>)>,
}

/// A linear objective over linear matrix inequalities: minimise cᵀy subject to
/// F₀ⁱ + Σₖ yₖ Fₖⁱ ⪰ 0 for every block i (y ∈ ℝᵏ, symmetric Fs; a 1×1 block is a scalar
/// inequality).
#[derive(Debug, Clone, PartialEq)]
pub struct LmiProgram {
    n_vars: usize,
    cost: Vec<f64>,
    blocks: Vec<LmiBlock>,
}

/// Checks a matrix is square of size `dim` (or sets it), finite and symmetric.
fn check_block_matrix(
    what: &'static str,
    m: &DMatrix<f64>,
    dim: usize,
) -> Result<(), ContractionError> {
    if m.nrows() != dim || m.ncols() != dim {
        return Err(ContractionError::Dimension {
            what,
            expected: dim,
            got: if m.nrows() == dim {
                m.ncols()
            } else {
                m.nrows()
            },
        });
    }
    check_finite_symmetric(
        what,
        m,
        "LMI coefficients must be finite",
        "LMI coefficients must be symmetric (largest |F − Fᵀ| entry shown)",
    )
}

impl LmiProgram {
    /// A program in `n_vars` unknowns with zero cost and no constraints.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for `n_vars = 0`.
    pub fn new(n_vars: usize) -> Result<Self, ContractionError> {
        if n_vars == 0 {
            return Err(ContractionError::Dimension {
                what: "LMI program unknowns",
                expected: 1,
                got: 0,
            });
        }
        Ok(LmiProgram {
            n_vars,
            cost: vec![0.0; n_vars],
            blocks: Vec::new(),
        })
    }

    /// Number of unknowns.
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Number of LMI blocks.
    pub fn n_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// Sets the cost vector c (minimise cᵀy).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] unless `cost.len() == n_vars`;
    /// [`ContractionError::BadParameter`] for a non-finite entry.
    pub fn set_cost(&mut self, cost: &[f64]) -> Result<(), ContractionError> {
        if cost.len() != self.n_vars {
            return Err(ContractionError::Dimension {
                what: "LMI program cost",
                expected: self.n_vars,
                got: cost.len(),
            });
        }
        if let Some(&value) = cost.iter().find(|v| !v.is_finite()) {
            return Err(ContractionError::BadParameter {
                name: "LMI program cost",
                value,
                why: "must be finite",
            });
        }
        self.cost = cost.to_vec();
        Ok(())
    }

    /// Adds the block F₀ + Σ yₖ Fₖ ⪰ 0, with `terms` the pairs (k, Fₖ) of the unknowns that
    /// appear (repeated k add up).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for an empty or non-square F₀, an Fₖ of another size or
    /// k ≥ `n_vars`; [`ContractionError::BadParameter`] for non-finite or asymmetric entries.
    pub fn add_lmi(
        &mut self,
        f0: DMatrix<f64>,
        terms: Vec<(usize, DMatrix<f64>)>,
    ) -> Result<(), ContractionError> {
        let dim = f0.nrows();
        if dim == 0 {
            return Err(ContractionError::Dimension {
                what: "LMI block",
                expected: 1,
                got: 0,
            });
        }
        check_block_matrix("LMI constant term F₀", &f0, dim)?;
        for (k, fk) in &terms {
            if *k >= self.n_vars {
                return Err(ContractionError::Dimension {
                    what: "LMI unknown index (bound shown as expected)",
                    expected: self.n_vars,
                    got: *k,
                });
            }
            check_block_matrix("LMI coefficient Fₖ", fk, dim)?;
        }
        self.blocks.push(LmiBlock { f0, terms });
        Ok(())
    }

    /// Solves the program with Clarabel. A solver outcome (infeasible, iteration limit, …) is
    /// a [`SdpStatus`] in the result, not an error; a panic inside the solver is caught and
    /// reported as [`SdpStatus::Other`].
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for bad settings, a program without constraints,
    /// or problem data Clarabel rejects.
    pub fn solve(&self, settings: &SolverSettings) -> Result<LmiSolution, ContractionError> {
        settings.validate()?;
        if self.blocks.is_empty() {
            return Err(ContractionError::BadParameter {
                name: "LMI program blocks",
                value: 0.0,
                why: "at least one constraint is needed",
            });
        }
        let start = Instant::now();
        let (mut ri, mut ci, mut vals) = (Vec::new(), Vec::new(), Vec::new());
        let mut b = Vec::new();
        let mut cones = Vec::with_capacity(self.blocks.len());
        for block in &self.blocks {
            let dim = block.f0.nrows();
            for j in 0..dim {
                for i in 0..=j {
                    let scale = if i == j { 1.0 } else { SQRT_2 };
                    let row = b.len();
                    b.push(scale * block.f0[(i, j)]);
                    for (k, fk) in &block.terms {
                        let a = fk[(i, j)];
                        if a != 0.0 {
                            ri.push(row);
                            ci.push(*k);
                            vals.push(-scale * a);
                        }
                    }
                }
            }
            cones.push(SupportedConeT::PSDTriangleConeT(dim));
        }
        let a = CscMatrix::new_from_triplets(b.len(), self.n_vars, ri, ci, vals);
        let p = CscMatrix::<f64>::zeros((self.n_vars, self.n_vars));
        let clarabel_settings = settings.clarabel();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let mut solver = DefaultSolver::new(&p, &self.cost, &a, &b, &cones, clarabel_settings)
                .map_err(|_| ContractionError::BadParameter {
                    name: "clarabel problem data",
                    value: f64::NAN,
                    why: "the solver rejected the problem data or settings",
                })?;
            solver.solve();
            let s = &solver.solution;
            Ok::<_, ContractionError>((
                SdpStatus::from_clarabel(s.status),
                s.x.clone(),
                s.obj_val,
                s.iterations,
                s.solve_time,
            ))
        }));
        let wall_time = start.elapsed();
        Ok(match outcome {
            Ok(result) => {
                let (status, y, objective, iterations, solve_time) = result?;
                LmiSolution {
                    status,
                    y,
                    objective,
                    iterations,
                    solve_time: Duration::try_from_secs_f64(solve_time).unwrap_or_default(),
                    wall_time,
                }
            }
            Err(_) => LmiSolution {
                status: SdpStatus::Other,
                y: vec![f64::NAN; self.n_vars],
                objective: f64::NAN,
                iterations: 0,
                solve_time: Duration::ZERO,
                wall_time,
            },
        })
    }
}

/// The outcome of [`LmiProgram::solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct LmiSolution {
    /// How the solve ended.
    pub status: SdpStatus,
    /// The unknowns y (meaningful when `status.is_solved()`; for an infeasible status Clarabel
    /// returns a certificate, not a point).
    pub y: Vec<f64>,
    /// cᵀy.
    pub objective: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Clarabel's reported time (setup and solve).
    pub solve_time: Duration,
    /// Wall time including our assembly of the cone data.
    pub wall_time: Duration,
}

/// The (i ≤ j) index pairs of the unknown entries of a symmetric n×n matrix.
fn sym_pairs(n: usize) -> Vec<(usize, usize)> {
    let mut v = Vec::with_capacity(n * (n + 1) / 2);
    for j in 0..n {
        for i in 0..=j {
            v.push((i, j));
        }
    }
    v
}

/// The basis matrix of the unknown W_ij = W_ji.
fn sym_basis<const N: usize>(i: usize, j: usize) -> SMatrix<f64, N, N> {
    let mut e = SMatrix::<f64, N, N>::zeros();
    e[(i, j)] = 1.0;
    e[(j, i)] = 1.0;
    e
}

/// The symmetric matrix whose unknown entries are `y[..N(N+1)/2]` (order of [`sym_pairs`]).
fn sym_from<const N: usize>(y: &[f64]) -> SMatrix<f64, N, N> {
    sym_from_pairs::<N>(&sym_pairs(N), y)
}

/// The symmetric matrix whose entries `pairs[k]` are `y[k]` (the others 0).
fn sym_from_pairs<const N: usize>(pairs: &[(usize, usize)], y: &[f64]) -> SMatrix<f64, N, N> {
    let mut m = SMatrix::<f64, N, N>::zeros();
    for (k, &(i, j)) in pairs.iter().enumerate() {
        let v = y.get(k).copied().unwrap_or(f64::NAN);
        m[(i, j)] = v;
        m[(j, i)] = v;
    }
    m
}

fn dense<const N: usize>(m: &SMatrix<f64, N, N>) -> DMatrix<f64> {
    DMatrix::from_column_slice(N, N, m.as_slice())
}

fn check_finite(name: &'static str, value: f64) -> Result<f64, ContractionError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ContractionError::BadParameter {
            name,
            value,
            why: "must be finite",
        })
    }
}

fn check_margin(margin: f64) -> Result<f64, ContractionError> {
    if margin.is_finite() && margin >= 0.0 {
        Ok(margin)
    } else {
        Err(ContractionError::BadParameter {
            name: "margin",
            value: margin,
            why: "must be finite and non-negative",
        })
    }
}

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
/// use tiltlab_contraction::sdp::{SolverSettings, lyapunov_sdp};
///
/// let a = Matrix3::new(-1.0, 2.0, 0.0, 0.0, -2.0, 1.0, 0.0, 0.0, -3.0);
/// let sol = lyapunov_sdp(&a, 0.5, 1e-3, &SolverSettings::default())?;
/// assert!(sol.status.is_solved());
/// let unstable = Matrix3::new(0.5, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
/// assert!(lyapunov_sdp(&unstable, 0.0, 1e-3, &SolverSettings::default())?.status.is_infeasible());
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
    settings: &SolverSettings,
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

/// The Lorenz straightening ξ = Φ(x) = (x₁, x₂ − 2x₁ + cos x₁, x₃) of [`crate::lorenz`],
/// with B = e₁.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LorenzStraightening;

impl Straightening<3, 1> for LorenzStraightening {
    fn map(&self, x: &Vector3<f64>) -> Vector3<f64> {
        phi(x)
    }

    fn jacobian(&self, x: &Vector3<f64>) -> SMatrix<f64, 3, 3> {
        dphi(x)
    }

    fn jacobian_partials(&self, x: &Vector3<f64>) -> [SMatrix<f64, 3, 3>; 3] {
        [dphi_dx1(x), SMatrix::zeros(), SMatrix::zeros()]
    }

    fn straightened_input(&self) -> SMatrix<f64, 3, 1> {
        SMatrix::<f64, 3, 1>::new(1.0, 0.0, 0.0)
    }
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

impl<Phi: Straightening<N, M>, const N: usize, const M: usize> Metric<N>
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
    pub settings: SolverSettings,
    /// `Some(k)`: the output-feedback form for y = ξ_k — W_kj = 0 for j ≠ k (the unknowns are
    /// left out), so W and P̃ = W⁻¹ are block diagonal with P̃ e_k = p̃_kk e_k and, when B = e_k,
    /// gᵀP = p̃_kk ∂ξ_k/∂x, i.e. (5.38) holds exactly with u_f(y) = p̃_kk y. For the Lorenz
    /// system (ξ₁ = x₁ = y) use `Some(0)`. `None`: a full W.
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

impl MetricSdpSolution<3> {
    /// The solution as the crate's [`LorenzMetric`] (for a Lorenz solve).
    ///
    /// # Errors
    /// As [`MetricSdpSolution::solved_p_tilde`] and [`LorenzMetric::new`].
    pub fn lorenz_metric(&self) -> Result<LorenzMetric, ContractionError> {
        LorenzMetric::new(self.solved_p_tilde()?)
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

/// [`straightened_metric_sdp`] for the Lorenz system (5.34) with [`LorenzStraightening`]
/// (ψ does not enter Ã, so none is asked for).
///
/// # Errors
/// As [`straightened_metric_sdp`].
pub fn lorenz_metric_sdp(
    system: &Lorenz,
    samples: &Samples<3>,
    options: &MetricSdpOptions,
) -> Result<MetricSdpSolution<3>, ContractionError> {
    straightened_metric_sdp(
        system,
        &LorenzStraightening,
        &|_t: f64| SVector::<f64, 1>::zeros(),
        samples,
        options,
    )
}

/// SDP samples on the certificate box of [`LorenzExperiment`]: `n_x1` equispaced values of
/// x₁ crossed with the four (x₂, x₃) corners, at t = 0. Ã is affine in (x₂, x₃) for fixed x₁,
/// so (S2) at the corners implies it on the whole (x₂, x₃) rectangle (module docs).
///
/// # Errors
/// As [`Samples::grid`] (`n_x1 = 0`).
pub fn lorenz_sdp_samples(n_x1: usize) -> Result<Samples<3>, ContractionError> {
    Samples::grid(
        LorenzExperiment::BOX_LO,
        LorenzExperiment::BOX_HI,
        [n_x1, 2, 2],
        &[0.0],
    )
}

/// The state-feedback certificate ([`certify`]) of a Lorenz metric with ψ(t) = sin t, ρ, λ,
/// κ = ρ/2, p̲, p̄ 1 % inside the metric's global bounds, and Killing/integrability tolerances
/// 1e-9 (both hold exactly for a constant P̃ in ξ).
pub fn lorenz_certificate(
    system: &Lorenz,
    metric: &LorenzMetric,
    samples: &Samples<3>,
    rho: f64,
    lambda: f64,
) -> CertificateReport {
    let (p_lower, p_upper) = metric.bounds();
    let options = CertificateOptions {
        rho,
        lambda,
        p_lower: 0.99 * p_lower,
        p_upper: 1.01 * p_upper,
        killing_tolerance: 1e-9,
        integrability_tolerance: 1e-9,
    };
    certify(
        system,
        metric,
        metric,
        &crate::lorenz::psi_sin,
        samples,
        &options,
    )
}
