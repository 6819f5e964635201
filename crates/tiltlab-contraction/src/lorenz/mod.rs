//! The Lorenz case study of thesis Ch. 5: the Lorenz system with input (5.34), its
//! straightening coordinates and the structured uncertainty of §5.3.2 (this module), and
//! everything built on them for the Lorenz runs:
//!
//! - [`metric`] — the analytic Killing metric [`LorenzMetric`] and its output potential;
//! - [`experiment`] — [`LorenzExperiment`], every choice the thesis leaves open for the runs of
//!   §5.3.2 and §5.4.5, and the closed loops run with them;
//! - [`learned`] — the learned Lorenz controllers of §5.4.4–5.4.5 ([`LearnedLorenz`]);
//! - `sdp` (feature `sdp`) — the straightened-metric SDP for the Lorenz system: its
//!   straightening, samples and certificate.
//!
//! # The system (5.34a), exactly as printed
//!
//! ```text
//!      ⎡ σ (x₂ − x₁)       ⎤   ⎡ 1          ⎤
//! ẋ =  ⎢ x₁ (ρ − x₃) − x₂  ⎥ + ⎢ 2 + sin x₁ ⎥ u,        y = h(x) = x₁   (§5.4, our choice)
//!      ⎣ x₁ x₂ − β x₃      ⎦   ⎣ 0          ⎦
//! ```
//!
//! with σ = 10, ρ = 28, β = 8/3 ([`Lorenz::thesis`]); states and time are dimensionless. The
//! analytic Jacobians are
//!
//! ```text
//! ∂f/∂x = [[−σ, σ, 0], [ρ − x₃, −1, −x₁], [x₂, x₁, −β]],   ∂g/∂x = cos x₁ · e₂ e₁ᵀ,   ∂h/∂x = e₁ᵀ.
//! ```
//!
//! # Straightening coordinates (docs/decisions.md, "Lorenz straightening coordinates")
//!
//! ξ = Φ(x) = (x₁, x₂ − 2x₁ + cos x₁, x₃), with
//!
//! ```text
//! DΦ(x) = [[1, 0, 0], [−2 − sin x₁, 1, 0], [0, 0, 1]],   DΦ(x) g(x) = e₁,
//! Φ⁻¹(ξ) = (ξ₁, ξ₂ + 2ξ₁ − cos ξ₁, ξ₃),   DΦ⁻¹(x) = [[1, 0, 0], [2 + sin x₁, 1, 0], [0, 0, 1]].
//! ```
//!
//! In ξ the input field is the constant e₁, so every constant metric P̃ in ξ pulls back to an
//! exact Killing metric P(x) = DΦᵀ P̃ DΦ (5.15) with exactly integrable u_f = e₁ᵀ P̃ Φ(x)
//! (5.16); see [`LorenzMetric`].
//!
//! # Uncertainty (§5.3.2)
//!
//! [`LorenzRegressor`] gives φ(x) of (5.35) (one parameter, φᵀ = [−x₂]) and (5.36) (two
//! parameters, φᵀ = [−x₂, x₂ − x₁]); the regressor is Δᵀ = g φᵀ from its definition (5.18):
//!
//! ```text
//! one:  Δᵀ(x) = [−x₂, −(2 + sin x₁) x₂, 0]ᵀ
//! two:  Δᵀ(x) = [[−x₂, x₂ − x₁], [−(2 + sin x₁) x₂, (2 + sin x₁)(x₂ − x₁)], [0, 0]]
//! ```
//!
//! The thesis prints `−2x₂ + x₂ sin x₁` for the second row of (5.35) (sign of the sine term)
//! and `(x₂ − 2x₁)(2 − sin x₁)` for entry (2, 2) of (5.36); both contradict Δᵀ = g φᵀ. The true
//! parameters are not given; we choose ϑ = 1 ([`THETA_TRUE_ONE`]) and ϑ = (1, 0.5)
//! ([`THETA_TRUE_TWO`]): the plant (5.17b) then carries the extra drift −g φᵀ ϑ, i.e.
//! +g x₂ (one parameter) and +g (x₁ + x₂)/2 (two parameters).

pub mod experiment;
pub mod learned;
pub mod metric;
#[cfg(feature = "sdp")]
pub mod sdp;
pub mod system;

pub use experiment::LorenzExperiment;
pub use learned::{LearnedLorenz, LearnedLorenzConfig, train_lorenz};
pub use metric::{LorenzMetric, LorenzOutputPotential};
#[cfg(feature = "sdp")]
pub use sdp::{LorenzStraightening, lorenz_certificate, lorenz_metric_sdp, lorenz_sdp_samples};
pub use system::{
    Lorenz, LorenzRegressor, THETA_TRUE_ONE, THETA_TRUE_TWO, dphi, dphi_dx1, dphi_inverse, phi,
    phi_inverse, psi_sin,
};
