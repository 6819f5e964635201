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
//! # Programs built on it
//!
//! - [`mod@lyapunov`] — [`lyapunov_sdp`], the constant metric of a linear system (Lyapunov LMI);
//! - [`mod@straightened`] — [`straightened_metric_sdp`], a metric that is constant in
//!   straightening coordinates ξ = Φ(x) in which the input matrix is constant (the dual/CCM
//!   form (S2) of (5.14a) at sampled points).
//!
//! The Lorenz instance of the straightened metric (its straightening, samples and
//! certificate) is [`crate::lorenz::sdp`].

pub mod lyapunov;
pub mod straightened;
pub use lyapunov::{LyapunovSolution, lyapunov_sdp};
pub use straightened::{
    MetricObjective, MetricSdpOptions, MetricSdpSolution, StraightenedMetric, Straightening,
    straightened_metric_sdp,
};
mod program;

pub use program::{LmiProgram, LmiSolution, SdpSettings, SdpStatus};
