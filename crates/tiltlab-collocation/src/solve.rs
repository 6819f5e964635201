//! Symmetric (Hermite–Birkhoff) collocation of L_ρ(M) = −ρ² C (notes A1, A3, A4).
//!
//! **Operator (App. B (B.1), corrected (B.2)).** For x_{k+1} = f(x_k), J = Df,
//!
//!   L_ρ(M)(x) = J(x)ᵀ M(f(x)) J(x) − ρ² M(x),                                         (A1)
//!
//! and we solve L_ρ(M) = −ρ² C with C = Cᵀ ≻ 0 constant and ρ ∈ (0, 1]. The thesis prints
//! F(M) = JᵀM(f)J − ρ²M − ρ²C (B.2), whose zero set is L_ρ(M) = +ρ²C ≻ 0 — the opposite of
//! (B.1); the sign of the C-term is a slip (docs/decisions.md). The exact solution is
//! M*(x) = Σ_{k≥0} ρ^{−2k} (Df^k(x))ᵀ C Df^k(x) ⪰ C.
//!
//! **Functionals.** With the basis E^{ab} = (e_a e_bᵀ + e_b e_aᵀ)/2 of Sym(n), a ≤ b, ordered
//! row-major ((0,0), (0,1), …, (0,n−1), (1,1), …; m = n(n+1)/2 of them), the collocation
//! conditions at the nodes x_1..x_N are
//!
//!   λ_{j,ab}(M) = [L_ρ(M)(x_j)]_{ab} = ⟨B_j^{ab}, M(f_j)⟩_F + ⟨−ρ² E^{ab}, M(x_j)⟩_F
//!               = −ρ² C_ab,      B_j^{ab} = J_j E^{ab} J_jᵀ,  f_j = f(x_j).          (A3)
//!
//! **Ansatz.** For the matrix kernel φ(x−y)·Id on Sym(n) (Frobenius inner product) the Riesz
//! representers of these functionals give
//!
//!   S(x) = Σ_j Σ_{a≤b} β_{j,ab} [ φ(x − f_j) B_j^{ab} − ρ² φ(x − x_j) E^{ab} ],        (A3)
//!
//! and the coefficients solve the symmetric positive definite Gram system A β = b,
//!
//!   A_{(i,cd),(j,ab)} = φ(f_i−f_j)⟨B_i^{cd},B_j^{ab}⟩ − ρ²φ(f_i−x_j)⟨B_i^{cd},E^{ab}⟩
//!                     − ρ²φ(x_i−f_j)⟨E^{cd},B_j^{ab}⟩ + ρ⁴φ(x_i−x_j)⟨E^{cd},E^{ab}⟩,
//!   b_{(i,cd)} = −ρ² C_cd,                                                              (A4)
//!
//! of size Nm × Nm, unknowns ordered point-major ((j, ab) ↦ j·m + index of ab). Appending nodes
//! appends rows/columns, which is what makes the bordered Cholesky update of
//! [`CollocatedMetric::grow`] possible (notes A6).
//!
//! **Linear algebra.** The system is dense (the kernel support is several fill distances wide,
//! notes A5) and solved by a dense Cholesky factorisation (faer). The factor is kept, so that
//! [`CollocatedMetric::grow`] appends k nodes in O((Nm)² km) — the triangular solve
//! L₂₁ᵀ = L⁻¹B and one back-substitution — instead of the O((Nm)³) of
//! [`CollocatedMetric::grow_by_rebuild`] (the full-rebuild route). The update reuses ("warm-
//! starts from") both the old factor and the old forward-substitution vector y = L⁻¹b: only
//! the k·m new entries of y are computed.

use std::time::{Duration, Instant};

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use crate::CollocationError;
use crate::factor::GrowableCholesky;
use crate::kernel::Wendland;
use crate::maps::{DiscreteMap, check_point, eval_checked};

/// The data of the operator equation L_ρ(M) = −ρ² C and the kernel used to collocate it.
#[derive(Debug, Clone, PartialEq)]
pub struct CollocationProblem {
    kernel: Wendland,
    rho: f64,
    c: DMatrix<f64>,
}

impl CollocationProblem {
    /// Validates the data: ρ ∈ (0, 1] (the contraction rate per step), C an n×n symmetric
    /// positive definite matrix with n = `kernel.dim()`.
    ///
    /// # Errors
    /// [`CollocationError::BadParameter`] for ρ out of range, a non-finite or non-symmetric C
    /// (relative tolerance 1e-12); [`CollocationError::Dimension`] if C is not n×n;
    /// [`CollocationError::Singular`] if C is not positive definite.
    pub fn new(kernel: Wendland, rho: f64, c: DMatrix<f64>) -> Result<Self, CollocationError> {
        if !(rho.is_finite() && rho > 0.0 && rho <= 1.0) {
            return Err(CollocationError::BadParameter {
                name: "rho",
                value: rho,
                why: "the contraction rate must lie in (0, 1]",
            });
        }
        let n = kernel.dim();
        if c.nrows() != n || c.ncols() != n {
            return Err(CollocationError::Dimension {
                what: "C",
                expected: n * n,
                got: c.nrows() * c.ncols(),
            });
        }
        if let Some(v) = c.iter().find(|v| !v.is_finite()) {
            return Err(CollocationError::BadParameter {
                name: "C",
                value: *v,
                why: "entries must be finite",
            });
        }
        let asym = (&c - c.transpose()).amax();
        if asym > 1e-12 * c.amax() {
            return Err(CollocationError::BadParameter {
                name: "C",
                value: asym,
                why: "C must be symmetric",
            });
        }
        if c.clone().cholesky().is_none() {
            return Err(CollocationError::Singular {
                what: "C must be positive definite",
            });
        }
        Ok(Self { kernel, rho, c })
    }

    /// The problem with C = I.
    ///
    /// # Errors
    /// As [`CollocationProblem::new`].
    pub fn with_identity(kernel: Wendland, rho: f64) -> Result<Self, CollocationError> {
        let n = kernel.dim();
        Self::new(kernel, rho, DMatrix::identity(n, n))
    }

    /// The kernel.
    pub fn kernel(&self) -> &Wendland {
        &self.kernel
    }

    /// The contraction rate ρ.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// The right-hand-side matrix C.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// The state dimension n.
    pub fn dim(&self) -> usize {
        self.kernel.dim()
    }
}

/// Numerical safeguards of the collocation solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollocationSettings {
    /// Two nodes closer than `duplicate_rel_tol` × support radius are rejected as duplicates
    /// ([`CollocationError::BadParameter`]); must be finite and ≥ 0.
    pub duplicate_rel_tol: f64,
    /// Smallest admissible Cholesky pivot ratio L_ii² / A_ii (≤ 1; 1/ratio bounds cond(A) from
    /// below). Below it the factorisation reports [`CollocationError::Singular`].
    pub pivot_rel_tol: f64,
    /// Let faer and the assembly use the rayon pool for large systems (faer runs sequentially
    /// below 384 unknowns regardless, see docs/dependencies.md).
    pub parallel: bool,
}

impl Default for CollocationSettings {
    /// duplicate_rel_tol = 1e-9, pivot_rel_tol = 1e-13 (≈ 450 ε), parallel = true.
    fn default() -> Self {
        Self {
            duplicate_rel_tol: 1e-9,
            pivot_rel_tol: 1e-13,
            parallel: true,
        }
    }
}

impl CollocationSettings {
    fn validate(&self) -> Result<(), CollocationError> {
        if !(self.duplicate_rel_tol.is_finite() && self.duplicate_rel_tol >= 0.0) {
            return Err(CollocationError::BadParameter {
                name: "duplicate_rel_tol",
                value: self.duplicate_rel_tol,
                why: "must be finite and >= 0",
            });
        }
        if !(self.pivot_rel_tol.is_finite() && (0.0..1.0).contains(&self.pivot_rel_tol)) {
            return Err(CollocationError::BadParameter {
                name: "pivot_rel_tol",
                value: self.pivot_rel_tol,
                why: "must lie in [0, 1)",
            });
        }
        Ok(())
    }
}

/// How a collocation system was (re)solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveRoute {
    /// Bordered Cholesky update of the existing factor (O(N²k) per growth step).
    Incremental,
    /// Assemble and factor the whole system anew (O(N³)); also the initial build.
    FullRebuild,
}

/// Diagnostics of one (re)solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveInfo {
    /// Which route produced the current solution.
    pub route: SolveRoute,
    /// Nodes after the solve.
    pub n_points: usize,
    /// Unknowns N·m after the solve.
    pub n_unknowns: usize,
    /// Nodes added by this solve (all of them for an initial build).
    pub n_added: usize,
    /// Wall time of the solve: map evaluations, assembly, factorisation or update,
    /// substitutions and the coefficient post-processing.
    pub duration: Duration,
    /// Smallest pivot ratio L_ii² / A_ii of the whole current factor.
    pub min_pivot_ratio: f64,
}

/// A collocated metric S(x) for a map `F`: the nodes, the kept Cholesky factor of the Gram
/// matrix (A4) and the coefficients β, see the [module docs](self).
#[derive(Clone)]
pub struct CollocatedMetric<F> {
    map: F,
    problem: CollocationProblem,
    settings: CollocationSettings,
    n: usize,
    m: usize,
    /// Row-major N×n.
    nodes: Vec<f64>,
    /// f(x_j), row-major N×n.
    images: Vec<f64>,
    /// B_j^{ab} = J_j E^{ab} J_jᵀ, N·m blocks of n² (row-major n×n each).
    wf: Vec<f64>,
    /// −ρ² E^{ab}, m blocks of n².
    wx: Vec<f64>,
    /// b_{ab} = −ρ² C_ab, length m.
    rhs_unit: Vec<f64>,
    factor: GrowableCholesky,
    /// y = L⁻¹ b.
    fwd: Vec<f64>,
    /// β = L⁻ᵀ y.
    beta: Vec<f64>,
    /// P_j = Σ_ab β_{j,ab} B_j^{ab} (n² per node).
    eval_f: Vec<f64>,
    /// Q_j = −ρ² Σ_ab β_{j,ab} E^{ab} (n² per node).
    eval_x: Vec<f64>,
    last: SolveInfo,
}

impl<F> std::fmt::Debug for CollocatedMetric<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollocatedMetric")
            .field("problem", &self.problem)
            .field("n_points", &self.n_points())
            .field("n_unknowns", &self.beta.len())
            .field("last_solve", &self.last)
            .finish_non_exhaustive()
    }
}

/// Pairs (a, b), a ≤ b, in the documented order.
pub(crate) fn sym_pairs(n: usize) -> Vec<(usize, usize)> {
    let mut v = Vec::with_capacity(n * (n + 1) / 2);
    for a in 0..n {
        for b in a..n {
            v.push((a, b));
        }
    }
    v
}

/// The per-node data entering a Gram block.
#[derive(Clone, Copy)]
struct NodeRef<'a> {
    x: &'a [f64],
    f: &'a [f64],
    wf: &'a [f64],
}

fn dist2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// Validated nodes with their images and weights, not yet part of a system.
struct NewNodes {
    nodes: Vec<f64>,
    images: Vec<f64>,
    wf: Vec<f64>,
}

impl<F: DiscreteMap> CollocatedMetric<F> {
    /// Builds and solves the collocation system (A4) for `nodes` (full route).
    ///
    /// # Errors
    /// - [`CollocationError::Dimension`] if `map.dim()` ≠ the problem's dimension, a node has the
    ///   wrong length, `nodes` is empty (expected ≥ 1, got 0), or the map returns wrong sizes;
    /// - [`CollocationError::BadParameter`] for non-finite nodes or map values, duplicate nodes
    ///   (value = their distance), or invalid `settings`;
    /// - [`CollocationError::Singular`] if the Gram matrix is numerically singular (pivot ratio
    ///   below `settings.pivot_rel_tol`).
    pub fn build(
        map: F,
        problem: CollocationProblem,
        nodes: &[DVector<f64>],
        settings: CollocationSettings,
    ) -> Result<Self, CollocationError> {
        let start = Instant::now();
        settings.validate()?;
        let n = problem.dim();
        if map.dim() != n {
            return Err(CollocationError::Dimension {
                what: "map dimension",
                expected: n,
                got: map.dim(),
            });
        }
        if nodes.is_empty() {
            return Err(CollocationError::Dimension {
                what: "collocation nodes (at least one)",
                expected: 1,
                got: 0,
            });
        }
        let pairs = sym_pairs(n);
        let m = pairs.len();
        let rho2 = problem.rho * problem.rho;
        let mut wx = vec![0.0; m * n * n];
        let mut rhs_unit = vec![0.0; m];
        for (idx, &(a, b)) in pairs.iter().enumerate() {
            let w = &mut wx[idx * n * n..(idx + 1) * n * n];
            w[a * n + b] -= 0.5 * rho2;
            w[b * n + a] -= 0.5 * rho2;
            rhs_unit[idx] = -rho2 * problem.c[(a, b)];
        }
        let mut this = Self {
            map,
            problem,
            settings,
            n,
            m,
            nodes: Vec::new(),
            images: Vec::new(),
            wf: Vec::new(),
            wx,
            rhs_unit,
            factor: GrowableCholesky::factor_new(0, 0, |_, _| {}, 0.0, false)?,
            fwd: Vec::new(),
            beta: Vec::new(),
            eval_f: Vec::new(),
            eval_x: Vec::new(),
            last: SolveInfo {
                route: SolveRoute::FullRebuild,
                n_points: 0,
                n_unknowns: 0,
                n_added: 0,
                duration: Duration::ZERO,
                min_pivot_ratio: 1.0,
            },
        };
        let new = this.prepare_nodes(nodes)?;
        this.solve_full(new, nodes.len(), start)?;
        Ok(this)
    }

    /// Checks and evaluates candidate nodes: sizes, finiteness, pairwise and against the
    /// existing nodes distinctness; computes f, J and the weights B^{ab}.
    fn prepare_nodes(&self, nodes: &[DVector<f64>]) -> Result<NewNodes, CollocationError> {
        let (n, m) = (self.n, self.m);
        let tol = self.settings.duplicate_rel_tol * self.problem.kernel.support_radius();
        let tol2 = tol * tol;
        let pairs = sym_pairs(n);
        let mut out = NewNodes {
            nodes: Vec::with_capacity(nodes.len() * n),
            images: Vec::with_capacity(nodes.len() * n),
            wf: Vec::with_capacity(nodes.len() * m * n * n),
        };
        for x in nodes {
            check_point(x, n, "collocation node")?;
        }
        // Distinctness: new vs existing, then new vs new (O(N k + k²)).
        for (q, x) in nodes.iter().enumerate() {
            let xs = x.as_slice();
            let near_old = self.nodes.chunks_exact(n).map(|p| dist2(p, xs));
            let near_new = nodes[..q].iter().map(|p| dist2(p.as_slice(), xs));
            if let Some(d2) = near_old.chain(near_new).find(|d2| *d2 <= tol2) {
                return Err(CollocationError::BadParameter {
                    name: "collocation node distance",
                    value: d2.sqrt(),
                    why: "nodes must be distinct (farther apart than duplicate_rel_tol x support radius)",
                });
            }
        }
        let evals: Vec<_> = nodes
            .iter()
            .map(|x| eval_checked(&self.map, x))
            .collect::<Result<_, _>>()?;
        for (x, (fx, jac)) in nodes.iter().zip(evals) {
            out.nodes.extend_from_slice(x.as_slice());
            out.images.extend_from_slice(fx.as_slice());
            for &(a, b) in &pairs {
                for p in 0..n {
                    for q in 0..n {
                        out.wf
                            .push(0.5 * (jac[(p, a)] * jac[(q, b)] + jac[(p, b)] * jac[(q, a)]));
                    }
                }
            }
        }
        Ok(out)
    }

    /// Full route: replaces the system by nodes ∪ `new`, assembled and factored anew. Atomic.
    fn solve_full(
        &mut self,
        new: NewNodes,
        n_added: usize,
        start: Instant,
    ) -> Result<(), CollocationError> {
        let (n, m) = (self.n, self.m);
        let mut all = CollocatedMetric::<()> {
            map: (),
            problem: self.problem.clone(),
            settings: self.settings,
            n,
            m,
            nodes: [self.nodes.as_slice(), new.nodes.as_slice()].concat(),
            images: [self.images.as_slice(), new.images.as_slice()].concat(),
            wf: [self.wf.as_slice(), new.wf.as_slice()].concat(),
            wx: self.wx.clone(),
            rhs_unit: self.rhs_unit.clone(),
            factor: GrowableCholesky::factor_new(0, 0, |_, _| {}, 0.0, false)?,
            fwd: Vec::new(),
            beta: Vec::new(),
            eval_f: Vec::new(),
            eval_x: Vec::new(),
            last: self.last,
        };
        let n_points = all.nodes.len() / n;
        let dim = n_points * m;
        let cap = dim.max(self.factor.capacity());
        let parallel = self.settings.parallel;
        let factor = GrowableCholesky::factor_new(
            dim,
            cap,
            |buf, stride| {
                let fill_col_block = |(j, chunk): (usize, &mut [f64])| {
                    let bj = all.node_ref(j);
                    for i in j..n_points {
                        let bi = all.node_ref(i);
                        all.gram_block(bi, bj, &mut chunk[i * m..], stride);
                    }
                };
                if parallel && dim >= 256 {
                    buf.par_chunks_mut(stride * m)
                        .take(n_points)
                        .enumerate()
                        .for_each(fill_col_block);
                } else {
                    buf.chunks_mut(stride * m)
                        .take(n_points)
                        .enumerate()
                        .for_each(fill_col_block);
                }
            },
            self.settings.pivot_rel_tol,
            parallel,
        )?;
        let mut fwd: Vec<f64> = (0..n_points).flat_map(|_| all.rhs_unit.clone()).collect();
        factor.solve_lower(&mut fwd, 1, parallel);
        // Commit.
        self.nodes = std::mem::take(&mut all.nodes);
        self.images = std::mem::take(&mut all.images);
        self.wf = std::mem::take(&mut all.wf);
        self.factor = factor;
        self.fwd = fwd;
        self.finish_solve(SolveRoute::FullRebuild, n_added, start);
        Ok(())
    }

    /// Appends `new_nodes` by the bordered Cholesky update (the incremental route, notes A6
    /// steps 4–5) and re-solves. Costs O((Nm)² km) for k new nodes. Atomic: on error the metric
    /// is unchanged.
    ///
    /// # Errors
    /// As [`CollocatedMetric::build`] (duplicates are also checked against the existing nodes);
    /// [`CollocationError::Singular`] if the new nodes make the system numerically singular.
    pub fn grow(&mut self, new_nodes: &[DVector<f64>]) -> Result<SolveInfo, CollocationError> {
        let start = Instant::now();
        let new = self.prepare_nodes(new_nodes)?;
        let k = new_nodes.len();
        if k == 0 {
            return Ok(self.last);
        }
        let (n, m) = (self.n, self.m);
        let nn = n * n;
        let n_old = self.n_points();
        let old_dim = n_old * m;
        let km = k * m;
        let parallel = self.settings.parallel;
        let new_ref = |q: usize| NodeRef {
            x: &new.nodes[q * n..(q + 1) * n],
            f: &new.images[q * n..(q + 1) * n],
            wf: &new.wf[q * m * nn..(q + 1) * m * nn],
        };
        // B: old rows × new columns, column-major (old_dim × km).
        let mut b = vec![0.0; old_dim * km];
        {
            let fill = |(q, chunk): (usize, &mut [f64])| {
                let bq = new_ref(q);
                for i in 0..n_old {
                    self.gram_block(self.node_ref(i), bq, &mut chunk[i * m..], old_dim);
                }
            };
            if old_dim > 0 {
                if parallel && old_dim * km >= 1 << 16 {
                    b.par_chunks_mut(old_dim * m).enumerate().for_each(fill);
                } else {
                    b.chunks_mut(old_dim * m).enumerate().for_each(fill);
                }
            }
        }
        // D: new × new, lower blocks (column-major km × km).
        let mut d = vec![0.0; km * km];
        for q in 0..k {
            for p in q..k {
                let off = q * m * km + p * m;
                self.gram_block(new_ref(p), new_ref(q), &mut d[off..], km);
            }
        }
        // X = L⁻¹ B, then border the factor (atomic).
        self.factor.solve_lower(&mut b, km, parallel);
        self.factor
            .append(&b, d, km, self.settings.pivot_rel_tol, parallel)?;
        // Warm start of the substitution: y_old is kept, y_new = L₂₂⁻¹ (b_new − L₂₁ y_old).
        let mut y_new: Vec<f64> = (0..k).flat_map(|_| self.rhs_unit.clone()).collect();
        for (r, y) in y_new.iter_mut().enumerate() {
            *y -= dot(&b[r * old_dim..(r + 1) * old_dim], &self.fwd);
        }
        self.factor.solve_lower_tail(old_dim, &mut y_new, parallel);
        self.fwd.extend_from_slice(&y_new);
        self.nodes.extend_from_slice(&new.nodes);
        self.images.extend_from_slice(&new.images);
        self.wf.extend_from_slice(&new.wf);
        self.finish_solve(SolveRoute::Incremental, k, start);
        Ok(self.last)
    }

    /// Appends `new_nodes` by assembling and factoring the whole system anew (the full-rebuild
    /// route, O((Nm)³)). Same result as [`CollocatedMetric::grow`] up to rounding. Atomic.
    ///
    /// # Errors
    /// As [`CollocatedMetric::grow`].
    pub fn grow_by_rebuild(
        &mut self,
        new_nodes: &[DVector<f64>],
    ) -> Result<SolveInfo, CollocationError> {
        let start = Instant::now();
        let new = self.prepare_nodes(new_nodes)?;
        self.solve_full(new, new_nodes.len(), start)?;
        Ok(self.last)
    }

    /// Reserves factor storage for `additional` more nodes, so that growing by up to that many
    /// does not copy the factor.
    ///
    /// # Errors
    /// [`CollocationError::BadParameter`] if the requested size overflows.
    pub fn reserve(&mut self, additional: usize) -> Result<(), CollocationError> {
        let want = self
            .n_points()
            .checked_add(additional)
            .and_then(|p| p.checked_mul(self.m))
            .ok_or(CollocationError::BadParameter {
                name: "additional",
                value: additional as f64,
                why: "too many nodes",
            })?;
        self.factor.reserve(want)
    }

    /// β = L⁻ᵀ y and the per-node evaluation matrices P_j, Q_j.
    fn finish_solve(&mut self, route: SolveRoute, n_added: usize, start: Instant) {
        let (n, m) = (self.n, self.m);
        let nn = n * n;
        let mut beta = self.fwd.clone();
        self.factor.solve_upper_t(&mut beta, self.settings.parallel);
        let n_points = self.n_points();
        let mut eval_f = vec![0.0; n_points * nn];
        let mut eval_x = vec![0.0; n_points * nn];
        for j in 0..n_points {
            let pf = &mut eval_f[j * nn..(j + 1) * nn];
            let px = &mut eval_x[j * nn..(j + 1) * nn];
            for ab in 0..m {
                let bv = beta[j * m + ab];
                let wf = &self.wf[(j * m + ab) * nn..(j * m + ab + 1) * nn];
                let wx = &self.wx[ab * nn..(ab + 1) * nn];
                for t in 0..nn {
                    pf[t] += bv * wf[t];
                    px[t] += bv * wx[t];
                }
            }
        }
        self.beta = beta;
        self.eval_f = eval_f;
        self.eval_x = eval_x;
        self.last = SolveInfo {
            route,
            n_points,
            n_unknowns: n_points * m,
            n_added,
            duration: start.elapsed(),
            min_pivot_ratio: self.factor.min_pivot_ratio(),
        };
    }

    /// S(x) = Σ_j φ(x − f_j) P_j + φ(x − x_j) Q_j (the ansatz (A3)).
    ///
    /// # Errors
    /// [`CollocationError::Dimension`] / [`CollocationError::BadParameter`] for a point of the
    /// wrong length or with non-finite coordinates.
    pub fn metric(&self, x: &DVector<f64>) -> Result<DMatrix<f64>, CollocationError> {
        check_point(x, self.n, "evaluation point")?;
        Ok(self.metric_unchecked(x.as_slice()))
    }

    pub(crate) fn metric_unchecked(&self, x: &[f64]) -> DMatrix<f64> {
        let n = self.n;
        let nn = n * n;
        let kernel = &self.problem.kernel;
        let r = kernel.support_radius();
        let r2 = r * r;
        let mut s = vec![0.0; nn];
        for j in 0..self.n_points() {
            let pf = kernel.phi_sq(dist2(x, &self.images[j * n..(j + 1) * n]), r2);
            if pf != 0.0 {
                for (acc, v) in s.iter_mut().zip(&self.eval_f[j * nn..(j + 1) * nn]) {
                    *acc += pf * v;
                }
            }
            let px = kernel.phi_sq(dist2(x, &self.nodes[j * n..(j + 1) * n]), r2);
            if px != 0.0 {
                for (acc, v) in s.iter_mut().zip(&self.eval_x[j * nn..(j + 1) * nn]) {
                    *acc += px * v;
                }
            }
        }
        let s = DMatrix::from_row_slice(n, n, &s);
        (&s + s.transpose()) * 0.5
    }

    /// L_ρ(S)(y) = J(y)ᵀ S(f(y)) J(y) − ρ² S(y) (A1) and S(y), for the collocated S.
    ///
    /// # Errors
    /// As [`CollocatedMetric::metric`], plus the map-value checks of
    /// [`CollocatedMetric::build`].
    pub fn operator(
        &self,
        y: &DVector<f64>,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), CollocationError> {
        check_point(y, self.n, "evaluation point")?;
        let (fy, jy) = eval_checked(&self.map, y)?;
        let s_y = self.metric_unchecked(y.as_slice());
        let s_f = self.metric_unchecked(fy.as_slice());
        let rho2 = self.problem.rho * self.problem.rho;
        let l = jy.transpose() * s_f * &jy - &s_y * rho2;
        Ok(((&l + l.transpose()) * 0.5, s_y))
    }

    /// max_j ‖L_ρ(S)(x_j) + ρ² C‖_F over the nodes: the collocation conditions' residual
    /// (≈ rounding level when the solve is accurate).
    ///
    /// # Errors
    /// As [`CollocatedMetric::operator`].
    pub fn residual_at_nodes(&self) -> Result<f64, CollocationError> {
        let rho2 = self.problem.rho * self.problem.rho;
        let mut worst = 0.0_f64;
        for x in self.nodes() {
            let (l, _) = self.operator(&x)?;
            worst = worst.max((l + self.problem.c() * rho2).norm());
        }
        Ok(worst)
    }

    /// The dense Gram matrix A (A4), assembled anew: diagnostics only ((Nm)² memory).
    pub fn gram_matrix(&self) -> DMatrix<f64> {
        let m = self.m;
        let n_points = self.n_points();
        let dim = n_points * m;
        let mut buf = vec![0.0; dim * dim];
        for j in 0..n_points {
            for i in 0..n_points {
                let off = j * m * dim + i * m;
                self.gram_block(self.node_ref(i), self.node_ref(j), &mut buf[off..], dim);
            }
        }
        DMatrix::from_column_slice(dim, dim, &buf)
    }
}

impl<F> CollocatedMetric<F> {
    /// The m×m Gram block of nodes i (rows) and j (columns), column-major into `out`
    /// (`out[ab * ld + cd]`).
    fn gram_block(&self, bi: NodeRef<'_>, bj: NodeRef<'_>, out: &mut [f64], ld: usize) {
        let (n, m) = (self.n, self.m);
        let nn = n * n;
        let kernel = &self.problem.kernel;
        let r = kernel.support_radius();
        let r2 = r * r;
        let phi_ff = kernel.phi_sq(dist2(bi.f, bj.f), r2);
        let phi_fx = kernel.phi_sq(dist2(bi.f, bj.x), r2);
        let phi_xf = kernel.phi_sq(dist2(bi.x, bj.f), r2);
        let phi_xx = kernel.phi_sq(dist2(bi.x, bj.x), r2);
        for ab in 0..m {
            let wfj = &bj.wf[ab * nn..(ab + 1) * nn];
            let wxj = &self.wx[ab * nn..(ab + 1) * nn];
            for cd in 0..m {
                let wfi = &bi.wf[cd * nn..(cd + 1) * nn];
                let wxi = &self.wx[cd * nn..(cd + 1) * nn];
                let mut v = 0.0;
                if phi_ff != 0.0 {
                    v += phi_ff * dot(wfi, wfj);
                }
                if phi_fx != 0.0 {
                    v += phi_fx * dot(wfi, wxj);
                }
                if phi_xf != 0.0 {
                    v += phi_xf * dot(wxi, wfj);
                }
                if phi_xx != 0.0 {
                    v += phi_xx * dot(wxi, wxj);
                }
                out[ab * ld + cd] = v;
            }
        }
    }

    fn node_ref(&self, j: usize) -> NodeRef<'_> {
        let (n, m) = (self.n, self.m);
        NodeRef {
            x: &self.nodes[j * n..(j + 1) * n],
            f: &self.images[j * n..(j + 1) * n],
            wf: &self.wf[j * m * n * n..(j + 1) * m * n * n],
        }
    }

    /// Number of nodes N.
    pub fn n_points(&self) -> usize {
        self.nodes.len() / self.n.max(1)
    }

    /// Number of unknowns N·m, m = n(n+1)/2.
    pub fn n_unknowns(&self) -> usize {
        self.beta.len()
    }

    /// The state dimension n.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The nodes x_j, in insertion order.
    pub fn nodes(&self) -> Vec<DVector<f64>> {
        self.nodes
            .chunks_exact(self.n.max(1))
            .map(DVector::from_column_slice)
            .collect()
    }

    /// The coefficients β, ordered point-major: β[j·m + idx(a,b)] with the pairs a ≤ b
    /// row-major (see the [module docs](self)).
    pub fn coefficients(&self) -> &[f64] {
        &self.beta
    }

    /// The problem data.
    pub fn problem(&self) -> &CollocationProblem {
        &self.problem
    }

    /// The map.
    pub fn map(&self) -> &F {
        &self.map
    }

    /// The solver settings.
    pub fn settings(&self) -> &CollocationSettings {
        &self.settings
    }

    /// Diagnostics of the solve that produced the current coefficients.
    pub fn last_solve(&self) -> SolveInfo {
        self.last
    }

    /// Nodes the factor storage holds without reallocation.
    pub fn capacity_points(&self) -> usize {
        self.factor.capacity() / self.m.max(1)
    }
}
