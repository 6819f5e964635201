//! # tiltlab-collocation
//!
//! Meshless Wendland-RBF collocation of discrete-time contraction metrics (thesis App. B,
//! `docs/decisions.md` A1–A7). Independent of the continuous-time tools of
//! `tiltlab-contraction` (Ch. 5): it shares no types with them, and is the workspace's only
//! user of faer (the dense Cholesky factor of the Gram system).
//!
//! For x_{k+1} = f(x_k) a contraction metric is a field M(x) = M(x)ᵀ ≻ 0 with
//!
//!   Df(x)ᵀ M(f(x)) Df(x) ⪯ ρ² M(x),   ρ ∈ (0, 1)                                     (B.1)
//!
//! (metric distances shrink by at least ρ per step). Following Pokkakkilath–Giesl–Hafstein
//! (thesis ref. \[8\]) it is constructed by solving the **linear** operator equation
//!
//!   L_ρ(M)(x) := Df(x)ᵀ M(f(x)) Df(x) − ρ² M(x) = −ρ² C,   C = Cᵀ ≻ 0               (B.2*)
//!
//! by symmetric collocation with a compactly supported Wendland kernel — no LMIs. (B.2*) is the
//! thesis' (B.2) with the sign slip fixed: the printed F(M) = JᵀM(f)J − ρ²M − ρ²C = 0 would
//! demand L_ρ(M) = +ρ²C ≻ 0, contradicting (B.1).
//!
//! Pieces:
//! - [`kernel`] — ψ_{l,k} closed forms and derivatives ([`Wendland`]);
//! - [`maps`] — the [`DiscreteMap`] trait and the reference maps [`LinearMap`] (exact answer by
//!   [`stein`]) and [`SineQuadraticMap`] (notes A5, used for Fig B.1);
//! - [`solve`] — the Gram system (A4), its solve and growth ([`CollocatedMetric`]): the bordered
//!   Cholesky update [`CollocatedMetric::grow`] and the full-rebuild route
//!   [`CollocatedMetric::grow_by_rebuild`];
//! - [`certificate`] — S ≻ 0 and L_ρ(S) ≺ 0 on a sample set, worst margins and locations;
//! - [`mod@refine`] — the adaptive refinement of App. B.3 / notes A6;
//! - [`fig_b1`] — the App. B case study: the (chosen) system and refinement sequence of
//!   Fig B.1, and the ellipse geometry of its frames;
//! - [`grid`] — boxes and regular grids.
//!
//! # Example
//! ```
//! use tiltlab_collocation::{
//!     BoxDomain, CollocatedMetric, CollocationProblem, CollocationSettings, LinearMap, Wendland,
//!     check_certificate,
//! };
//! # fn main() -> Result<(), tiltlab_collocation::CollocationError> {
//! let map = LinearMap::example_2d();
//! let omega = BoxDomain::cube(2.0, 2)?;
//! let kernel = Wendland::default_k3(2, 10.0)?; // ψ_{5,3}, support radius 10
//! let problem = CollocationProblem::with_identity(kernel, 0.9)?;
//! let metric = CollocatedMetric::build(
//!     map.clone(),
//!     problem,
//!     &omega.grid(7)?,
//!     CollocationSettings::default(),
//! )?;
//! let report = check_certificate(&metric, &omega.grid(21)?)?;
//! assert!(report.holds());
//! let exact = map.exact_metric(0.9, &nalgebra::DMatrix::identity(2, 2))?;
//! let s0 = metric.metric(&nalgebra::DVector::zeros(2))?;
//! assert!((s0 - exact).amax() < 1e-2);
//! # Ok(())
//! # }
//! ```

pub mod certificate;
mod factor;
pub mod fig_b1;
pub mod grid;
pub mod kernel;
pub mod maps;
pub mod refine;
pub mod solve;
pub mod stein;

pub use certificate::{
    CollocationCertificate, SampleEvaluation, check_certificate, check_metric_fn, evaluate_samples,
};
pub use fig_b1::{Ellipse, FigB1Setup, fig_b1_setup, metric_ellipse, run_fig_b1};
pub use grid::BoxDomain;
pub use kernel::Wendland;
pub use maps::{DiscreteMap, LinearMap, SineQuadraticMap};
pub use refine::{
    RefinementCost, RefinementOutcome, RefinementParams, RefinementStatus, RefinementStep, refine,
};
pub use solve::{CollocatedMetric, CollocationProblem, CollocationSettings, SolveInfo, SolveRoute};
pub use stein::solve_stein;

/// Why a collocation computation was refused or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CollocationError {
    /// A parameter is non-finite or out of its range.
    #[error("bad parameter `{name}` = {value}: {why}")]
    BadParameter {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// The range it must lie in.
        why: &'static str,
    },
    /// A vector or matrix has the wrong size.
    #[error("{what} has size {got}, expected {expected}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        got: usize,
    },
    /// A matrix that must be invertible or positive definite is not (numerically).
    #[error("singular or indefinite matrix in {what}")]
    Singular {
        /// Which step.
        what: &'static str,
    },
}
