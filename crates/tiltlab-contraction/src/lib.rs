//! # tiltlab-contraction
//!
//! Contraction theory of thesis Ch. 5 (see `docs/decisions.md`, Chapter 5 and Appendix B):
//!
//! - [`system`] — control-affine systems ẋ = f(x, t) + g(x, t) u, y = h(x), with Jacobians;
//! - [`metric`] — contraction metrics M(x) behind one interface;
//! - [`certificate`] — condition checks with worst margin and location ("certificate report");
//! - [`controllers`] — synchronisation (5.13), adaptive (5.20), output feedback (5.37), and
//!   the generic closed loops that run them;
//! - [`lorenz`] — the Lorenz case study: the system (5.34) and its straightening
//!   coordinates, the analytic metric, the experiment of §5.3.2/§5.4.5, the learned
//!   controllers of §5.4.5 and (feature `sdp`) the Lorenz SDP pieces;
//! - [`nn`] — neural-network metrics and controllers (§5.4.4): hand-written MLP with exact
//!   JVPs, metric loss (5.52)–(5.53) with learnable ρ, λ, ε, p̲, controller loss (5.54),
//!   Adam/AdamW, seeded training, JSON weights.
//! - `sdp` (opt-in cargo feature `sdp`; links the system OpenBLAS, apt `libopenblas-dev`) —
//!   the convex route: Clarabel SDPs for a constant metric in straightening coordinates
//!   satisfying (5.14a) at sampled points, and the Lyapunov LMI (generic; the Lorenz
//!   instance is `lorenz::sdp`).
//!
//! The meshless collocation of discrete-time metrics (App. B) is the crate
//! `tiltlab-collocation`.
//!
//! No IO, no plotting.

pub mod certificate;
pub mod controllers;
pub mod lorenz;
pub mod metric;
pub mod nn;
#[cfg(feature = "sdp")]
pub mod sdp;
pub mod system;

pub use certificate::{CertificateReport, ConditionCheck, Samples};
pub use controllers::{
    AdaptiveController, ClosedLoopRun, OutputFeedbackController, SynchronisationController,
};
pub use lorenz::{Lorenz, LorenzExperiment, LorenzMetric, LorenzRegressor};
pub use metric::{ContractionMetric, FeedbackPotential, OutputPotential};
pub use system::{ControlAffine, MatchedUncertainty, VectorField};

/// Why a contraction computation was refused or failed: the crate's one error type. The
/// network-file errors of [`nn::format`] convert into it ([`ContractionError::Format`]).
///
/// Equality compares the variants' data; two [`ContractionError::Format`] values are equal
/// only when they share the same underlying [`nn::FormatError`] (it holds a
/// `serde_json::Error`, which has no equality).
#[derive(Debug, Clone, thiserror::Error)]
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
    /// Saving or loading network weights failed (JSON, format tag or version, an
    /// inconsistent file).
    #[error(transparent)]
    Format(std::sync::Arc<nn::FormatError>),
}

impl From<nn::FormatError> for ContractionError {
    fn from(e: nn::FormatError) -> Self {
        ContractionError::Format(std::sync::Arc::new(e))
    }
}

impl PartialEq for ContractionError {
    fn eq(&self, other: &Self) -> bool {
        use ContractionError as E;
        match (self, other) {
            (
                E::BadParameter { name, value, why },
                E::BadParameter {
                    name: n,
                    value: v,
                    why: w,
                },
            ) => name == n && value == v && why == w,
            (
                E::Dimension {
                    what,
                    expected,
                    got,
                },
                E::Dimension {
                    what: w,
                    expected: e,
                    got: g,
                },
            ) => what == w && expected == e && got == g,
            (E::Singular { what }, E::Singular { what: w }) => what == w,
            (
                E::NotConverged { what, iterations },
                E::NotConverged {
                    what: w,
                    iterations: i,
                },
            ) => what == w && iterations == i,
            (E::Integration(a), E::Integration(b)) => a == b,
            (E::Format(a), E::Format(b)) => std::sync::Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}
