//! The Lorenz instance of the straightened-metric SDP ([`crate::sdp::straightened`]; feature
//! `sdp`): the straightening ξ = Φ(x) of [`crate::lorenz`] with B = e₁
//! ([`LorenzStraightening`]), its samples, the SDP call and the certificate of the result.
//!
//! For the Lorenz system (5.34) the (5.14b) bounds of P(x) = DΦ(x)ᵀ P̃ DΦ(x) hold globally:
//! DΦ depends on sin x₁ only ([`LorenzMetric::bounds`]).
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
//! [`MetricSdpSolution::lorenz_metric`] turns a solution into a [`LorenzMetric`] (metric,
//! potential and the output potential of §5.4 when P̃e₁ ∥ e₁).

use nalgebra::{SMatrix, SVector, Vector3};

use super::experiment::LorenzExperiment;
use super::metric::LorenzMetric;
use super::system::{Lorenz, dphi, dphi_dx1, phi};
use crate::ContractionError;
use crate::certificate::{CertificateOptions, CertificateReport, Samples, certify};
use crate::sdp::{MetricSdpOptions, MetricSdpSolution, Straightening, straightened_metric_sdp};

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

impl MetricSdpSolution<3> {
    /// The solution as the crate's [`LorenzMetric`] (for a Lorenz solve).
    ///
    /// # Errors
    /// As [`MetricSdpSolution::solved_p_tilde`] and [`LorenzMetric::new`].
    pub fn lorenz_metric(&self) -> Result<LorenzMetric, ContractionError> {
        LorenzMetric::new(self.solved_p_tilde()?)
    }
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
        &super::system::psi_sin,
        samples,
        &options,
    )
}
