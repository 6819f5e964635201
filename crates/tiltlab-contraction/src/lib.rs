//! # tiltlab-contraction
//!
//! Contraction theory of thesis Ch. 5 (see `contraction-notes.md`):
//!
//! - [`system`] — control-affine systems ẋ = f(x, t) + g(x, t) u, y = h(x), with Jacobians;
//! - [`lorenz`] — the Lorenz system (5.34) preset;
//! - [`metric`] — contraction metrics M(x) behind one interface (analytic Lorenz metric);
//! - [`certificate`] — condition checks with worst margin and location ("certificate report");
//! - [`controllers`] — synchronisation (5.13), adaptive (5.20), output feedback (5.37);
//! - [`learned`] — the learned Lorenz controllers of §5.4.5 (metric and controller networks
//!   trained, closed loops run with them, their certificate);
//! - [`nn`] — neural-network metrics and controllers (§5.4.4): hand-written MLP with exact
//!   JVPs, metric loss (5.52)–(5.53) with learnable ρ, λ, ε, p̲, controller loss (5.54),
//!   Adam/AdamW, seeded training, JSON weights.
//! - `sdp` (opt-in cargo feature `sdp`; links the system OpenBLAS, apt `libopenblas-dev`) —
//!   the convex route: Clarabel SDPs for a constant metric in straightening coordinates
//!   satisfying (5.14a) at sampled points, and the Lyapunov LMI.
//!
//! The meshless collocation of discrete-time metrics (App. B) is the crate
//! `tiltlab-collocation`.
//!
//! No IO, no plotting.

pub mod certificate;
pub mod controllers;
pub mod learned;
pub mod lorenz;
pub mod metric;
pub mod nn;
#[cfg(feature = "sdp")]
pub mod sdp;
pub mod system;

pub use certificate::{CertificateReport, Check, Samples};
pub use controllers::{
    AdaptiveController, ClosedLoopRun, LorenzExperiment, OutputFeedbackController,
    SynchronisationController,
};
pub use lorenz::{Lorenz, LorenzRegressor};
pub use metric::{FeedbackPotential, LorenzMetric, Metric, OutputPotential};
pub use system::{ControlAffine, MatchedUncertainty, VectorField};

/// Why a contraction computation was refused or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ContractionError {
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
    /// An iteration did not converge.
    #[error("{what} did not converge in {iterations} iterations")]
    NotConverged {
        /// Which iteration.
        what: &'static str,
        /// Iterations performed.
        iterations: usize,
    },
    /// A closed-loop integration failed.
    #[error(transparent)]
    Integration(#[from] tiltlab_sim::StepFailure),
}
