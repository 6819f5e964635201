//! The neural-network route to contraction metrics and controllers of thesis §5.4.4
//! (`contraction-notes.md` B1–B6, SPEC-NOTES "Chapter 5"): a hand-written MLP with exact
//! forward-mode tangents and a manual reverse pass, the metric network 𝒫 with its learnable
//! constants (ρ, λ, ε, p̲) and the loss (5.52)–(5.53), the controller network 𝒰 with the loss
//! (5.54), Adam/AdamW, seeded data and training loops, and a JSON weight format.
//!
//! - [`mlp`] — [`Mlp`]: tanh hidden layers, linear output, batched forward with K tangents
//!   (JVPs ∂net/∂x · v), reverse pass through primal and tangents;
//! - [`metric_net`] — [`MetricNetwork`] (upper-triangle output, P = UᵀU + δI by default or the
//!   thesis's direct (5.51)), [`NeuralMetric`] (a [`crate::metric::ContractionMetric`]), the loss
//!   [`metric_loss`] with its gradient;
//! - [`potential_net`] — [`PotentialNetwork`], [`NeuralPotential`] (a
//!   [`crate::metric::FeedbackPotential`] and [`crate::metric::OutputPotential`]), the loss
//!   [`potential_loss`];
//! - [`optim`] — [`Adam`] (AdamW with weight decay), [`LrSchedule`];
//! - [`train`] — [`train_metric`], [`train_feedback_potential`], [`train_output_potential`];
//! - [`mod@format`] — JSON save/load ([`MetricNetwork::to_json`], [`MetricNetwork::from_json`]).
//!
//! # Thesis sizes
//!
//! §5.4.5: both networks are MLPs with 4 hidden layers of 1024 neurons, trained for 500 epochs
//! ([`MetricTrainingConfig::thesis`], [`PotentialTrainingConfig::thesis`]); the defaults are
//! 2×64 and 50 epochs (reference code Z's Lorenz run). The thesis gives no batch size,
//! learning rate, data set or loss weights; the defaults follow code Z (batch 128,
//! lr 1e-3 cosine-annealed, x ~ N(0, 10²I), w = (1, 10, 10, 20)).
//!
//! # Randomness
//!
//! Every random draw comes from `tiltlab_sim::rng::Stream(seed, run, purpose)` with the
//! purposes below (`Purpose::Other(0x4E4E_00kk)`), so a training run is a function of its
//! configuration and seed only, bit for bit, at any thread count.
//!
//! No IO (the JSON functions work on strings), no printing: progress goes to a callback
//! `&dyn Fn(epoch, loss)`.

pub mod format;
pub mod metric_net;
pub mod mlp;
pub mod optim;
pub mod potential_net;
pub mod train;

use nalgebra::{SMatrix, SVector};
use tiltlab_sim::rng::Purpose;

pub use format::FormatError;
pub use metric_net::{
    Condition, Constants, MetricGradient, MetricLoss, MetricNetwork, MetricSample, NeuralMetric,
    Parametrisation, metric_conditions, metric_loss,
};
pub use mlp::{Activation, Mlp, Tape};
pub use optim::{Adam, AdamConfig, LrSchedule};
pub use potential_net::{
    NeuralPotential, PotentialInput, PotentialNetwork, PotentialSample, potential_loss,
};
pub use train::{
    ConstantsTraining, MetricEpoch, MetricTraining, MetricTrainingConfig, PotentialEpoch,
    PotentialTraining, PotentialTrainingConfig, SampleConfig, StateDistribution,
    train_feedback_potential, train_metric, train_output_potential,
};

/// Stream purpose of the metric network's initial weights.
pub const METRIC_INIT: Purpose = Purpose::Other(0x4E4E_0000);
/// Stream purpose of the metric training/validation points.
pub const METRIC_DATA: Purpose = Purpose::Other(0x4E4E_0001);
/// Stream purpose of the metric training's per-epoch shuffles (run = epoch).
pub const METRIC_SHUFFLE: Purpose = Purpose::Other(0x4E4E_0002);
/// Stream purpose of the potential network's initial weights.
pub const POTENTIAL_INIT: Purpose = Purpose::Other(0x4E4E_0010);
/// Stream purpose of the potential training/validation points.
pub const POTENTIAL_DATA: Purpose = Purpose::Other(0x4E4E_0011);
/// Stream purpose of the potential training's per-epoch shuffles (run = epoch).
pub const POTENTIAL_SHUFFLE: Purpose = Purpose::Other(0x4E4E_0012);

/// The network input [y, ψ(t)] of the neural metric and potential (y alone without ψ).
pub(crate) fn network_input<const K: usize, const M: usize>(
    y: &SVector<f64, K>,
    psi: Option<fn(f64) -> SVector<f64, M>>,
    t: f64,
) -> Vec<f64> {
    let mut v: Vec<f64> = y.iter().copied().collect();
    if let Some(psi) = psi {
        v.extend(psi(t).iter());
    }
    v
}

/// Eigen-decomposition of the symmetric part of `a` by cyclic Jacobi rotations (at most 60
/// sweeps, the rotation of [`crate::metric::symmetric_eigenvalues`] with the rotations
/// accumulated): eigenvalues ascending and the matching orthonormal eigenvectors as columns.
pub(crate) fn sym_eig<const N: usize>(
    a: &SMatrix<f64, N, N>,
) -> (SVector<f64, N>, SMatrix<f64, N, N>) {
    let mut v = SMatrix::<f64, N, N>::identity();
    let m = crate::metric::jacobi_diagonalise(a, Some(&mut v));
    let mut order: [usize; N] = std::array::from_fn(|i| i);
    order.sort_by(|&i, &j| m[(i, i)].total_cmp(&m[(j, j)]));
    let values = SVector::<f64, N>::from_fn(|i, _| m[(order[i], order[i])]);
    let vectors = SMatrix::<f64, N, N>::from_fn(|r, c| v[(r, order[c])]);
    (values, vectors)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn sym_eig_matches_reconstruction() {
        let a = Matrix3::new(4.0, 1.0, -2.0, 1.0, 3.0, 0.5, -2.0, 0.5, -1.0);
        let (w, v) = sym_eig(&a);
        let rec = v * Matrix3::from_diagonal(&w) * v.transpose();
        assert!((rec - a).amax() < 1e-12);
        assert!((v.transpose() * v - Matrix3::identity()).amax() < 1e-12);
        assert!(w[0] <= w[1] && w[1] <= w[2]);
        let ev = crate::metric::symmetric_eigenvalues(&a);
        assert!((ev - w).amax() < 1e-12);
    }
}
