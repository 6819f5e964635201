//! The generic LMI program behind the convex route: [`LmiProgram`] (symmetric matrix variables,
//! linear matrix inequalities, a linear objective), its solve through Clarabel's PSD cone, the
//! settings and the status of the solution ([`LmiSolution`]).

use std::f64::consts::SQRT_2;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, SMatrix};

use crate::ContractionError;
use crate::metric::check_finite_symmetric;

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
pub struct SdpSettings {
    /// Iteration limit (Clarabel's default 200).
    pub max_iter: u32,
    /// Duality-gap (absolute and relative) and feasibility tolerance (default 1e-8).
    pub tolerance: f64,
    /// Time limit in seconds (default ∞).
    pub time_limit_s: f64,
    /// Print Clarabel's iteration log (default false).
    pub verbose: bool,
}

impl Default for SdpSettings {
    fn default() -> Self {
        SdpSettings {
            max_iter: 200,
            tolerance: 1e-8,
            time_limit_s: f64::INFINITY,
            verbose: false,
        }
    }
}

impl SdpSettings {
    pub(super) fn validate(&self) -> Result<(), ContractionError> {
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
    pub fn solve(&self, settings: &SdpSettings) -> Result<LmiSolution, ContractionError> {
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
pub(super) fn sym_pairs(n: usize) -> Vec<(usize, usize)> {
    let mut v = Vec::with_capacity(n * (n + 1) / 2);
    for j in 0..n {
        for i in 0..=j {
            v.push((i, j));
        }
    }
    v
}

/// The basis matrix of the unknown W_ij = W_ji.
pub(super) fn sym_basis<const N: usize>(i: usize, j: usize) -> SMatrix<f64, N, N> {
    let mut e = SMatrix::<f64, N, N>::zeros();
    e[(i, j)] = 1.0;
    e[(j, i)] = 1.0;
    e
}

/// The symmetric matrix whose unknown entries are `y[..N(N+1)/2]` (order of [`sym_pairs`]).
pub(super) fn sym_from<const N: usize>(y: &[f64]) -> SMatrix<f64, N, N> {
    sym_from_pairs::<N>(&sym_pairs(N), y)
}

/// The symmetric matrix whose entries `pairs[k]` are `y[k]` (the others 0).
pub(super) fn sym_from_pairs<const N: usize>(
    pairs: &[(usize, usize)],
    y: &[f64],
) -> SMatrix<f64, N, N> {
    let mut m = SMatrix::<f64, N, N>::zeros();
    for (k, &(i, j)) in pairs.iter().enumerate() {
        let v = y.get(k).copied().unwrap_or(f64::NAN);
        m[(i, j)] = v;
        m[(j, i)] = v;
    }
    m
}

pub(super) fn dense<const N: usize>(m: &SMatrix<f64, N, N>) -> DMatrix<f64> {
    DMatrix::from_column_slice(N, N, m.as_slice())
}

pub(super) fn check_finite(name: &'static str, value: f64) -> Result<f64, ContractionError> {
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

pub(super) fn check_margin(margin: f64) -> Result<f64, ContractionError> {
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
