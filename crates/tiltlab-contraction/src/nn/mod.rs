//! The neural-network route to contraction metrics and controllers of thesis §5.4.4
//! (`docs/decisions.md` B1–B6 and "Resolutions in brief"): a hand-written MLP with exact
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
    ConstantsTraining, METRIC_DATA, METRIC_INIT, METRIC_SHUFFLE, MetricEpoch, MetricTraining,
    MetricTrainingConfig, POTENTIAL_DATA, POTENTIAL_INIT, POTENTIAL_SHUFFLE, PotentialEpoch,
    PotentialTraining, PotentialTrainingConfig, SampleConfig, StateDistribution,
    train_feedback_potential, train_metric, train_output_potential,
};
