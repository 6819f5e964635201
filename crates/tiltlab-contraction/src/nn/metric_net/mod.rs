//! The metric network 𝒫(x) of thesis §5.4.4, its learnable constants and the metric loss
//! (5.52)–(5.53) in the reading of `docs/decisions.md` B1/B2.
//!
//! # Output map
//!
//! The MLP outputs N = n(n+1)/2 numbers o, the upper triangle of an n×n matrix in row-major
//! order (o₁ = (1,1), o₂ = (1,2), …, o_n = (1,n), o_{n+1} = (2,2), …, o_N = (n,n), the order
//! of (5.51) and of reference code Z). [`Parametrisation`] turns them into P:
//!
//! - [`Parametrisation::Factor`] (default): o fills an upper-triangular U, its diagonal through
//!   softplus (U_aa = ln(1 + e^{o_aa}) > 0, so U is never singular), and P = UᵀU + δI with the
//!   fixed floor δ > 0 (default 1e-3): symmetric positive definite by construction,
//!   λ_min(P) ≥ δ everywhere, not only on the samples. (With a plain U the gradient of
//!   λ_min(UᵀU), 2 (Uv) vᵀ, vanishes where U v = 0 and training stalls there with P at the
//!   floor — observed on the linear test system; the positive diagonal removes that trap.)
//! - [`Parametrisation::Direct`]: o are the entries of P itself, mirrored to the lower
//!   triangle — the thesis's (5.51) and both reference codes; P ≻ 0 then only holds where the
//!   W₄ term of the loss has enforced it.
//!
//! # Learnable constants (B2)
//!
//! ρ, λ, ε, p̲ of (5.52) are a learnable 4-vector with no input (the thesis's "very small neural
//! network trained in parallel"): value = |raw| + 10⁻³ (the notes' positivity map), initial
//! values ρ = 30, λ = 0.25, ε = 0.5, p̲ = 0.01 (notes, open question 7: reference code J's
//! (e, q, s, p_low) = (0.1 → 0.5, 0.5, 30, 0.01) with q ↔ 2λ, s ↔ ρ, e ↔ ε).
//!
//! # Loss and gradient
//!
//! The metric loss (5.52)–(5.53) and its exact gradient are [`mod@loss`] ([`metric_loss`],
//! [`metric_conditions`]).

pub mod loss;
pub use loss::{MetricGradient, MetricLoss, MetricSample, metric_conditions, metric_loss};
mod network;

pub use network::{
    CONSTANT_FLOOR, Condition, Constants, EVAL_CHUNK, MetricNetwork, NeuralMetric, Parametrisation,
    reference_rate, triangle_index, triangle_len,
};
