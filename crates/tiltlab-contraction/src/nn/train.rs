//! Training loops of thesis §5.4.4: first the metric network 𝒫 with Adam (§5.4.4.1), then,
//! with 𝒫 frozen, the controller network 𝒰 with AdamW (§5.4.4.2).
//!
//! # Data (`docs/decisions.md` B3)
//!
//! `count` points (x, t) are drawn once from [`SampleConfig`] with the stream
//! `Stream(seed, 0, `[`METRIC_DATA`]`)` (resp. [`POTENTIAL_DATA`]): per point the n state
//! components (Gaussian or uniform per axis), then t uniform in the time range. The last
//! ⌊fraction·count⌉ points are the validation set (reference code Z: 10k points
//! x ~ N(0, 10²I), 80/20 split). The network input is normalised with the mean and standard
//! deviation of the training inputs (per component; ψ inputs are left as they are), fixed
//! before training and stored with the weights. The controller network's output is scaled by
//! s_out = RMS(input std) · RMS(gᵀP entries) ([`PotentialTrainingConfig::normalise_outputs`]):
//! a potential with slope gᵀP over inputs spread σ has values of order σ·|gᵀP|, which a
//! network with unit output scale could only reach with weights that Adam (one learning rate
//! per step) takes many epochs to grow (observed: y = x₁ ~ N(0, 10²) on Lorenz).
//!
//! # Loop
//!
//! Each epoch e uses the learning rate of [`LrSchedule`] (default: cosine annealing with
//! T_max = epochs, as both codes), shuffles the training set with
//! `Stream(seed, e, `[`METRIC_SHUFFLE`]`)` (Fisher–Yates) and takes one optimiser step per
//! batch (the last batch may be smaller, PyTorch's `drop_last = false`). After the epoch the
//! validation loss is computed and reported to the progress callback as `(epoch, loss)`;
//! with `keep_best` the returned network is the one with the best validation loss (codes Z
//! and J keep their best test checkpoint).
//!
//! # Learnable constants (B2)
//!
//! [`ConstantsTraining::Fixed`] keeps ρ, λ, ε, p̲ at their initial values.
//! [`ConstantsTraining::Switching`] (default) is reference code J's objective: a batch
//! trains the constants alone on
//!
//! ```text
//! 𝓛_par = 10 ln(1 + ε²) + ln(1 + ρ²) − ln(1 + (2λ)²) − 0.01 ln(1 + p̲²)
//! ```
//!
//! (shrinks ε and ρ, grows λ and p̲) if both its own metric loss and the previous epoch's
//! validation metric loss are exactly 0; otherwise the batch trains the network and the
//! constants together on the metric loss (5.53). The constants have their own Adam state
//! with the network's learning rate (code Z's arrangement). With `keep_best`, ties of the
//! validation loss go to the later epoch, so that a run that stays at zero loss returns
//! the constants improved last.
//!
//! # Determinism
//!
//! Same seed and configuration → the same weights bit for bit, at any thread count: all
//! randomness comes from [`Stream`]s keyed by (seed, epoch, purpose), per-sample work is
//! collected in sample order and the matrix products never split their summations.

use nalgebra::SVector;
use rayon::prelude::*;
use tiltlab_sim::rng::{Purpose, Stream};

use crate::ContractionError;
use crate::metric::ContractionMetric;
use crate::nn::metric_net::{
    Condition, Constants, MetricGradient, MetricLoss, MetricNetwork, MetricSample, NeuralMetric,
    Parametrisation, metric_conditions, metric_loss,
};
use crate::nn::optim::{Adam, AdamConfig, LrSchedule};
use crate::nn::potential_net::{
    NeuralPotential, PotentialInput, PotentialNetwork, PotentialSample, potential_loss,
};
use crate::system::ControlAffine;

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

/// The distribution of the sampled states. A per-axis vector of length 1 applies to every
/// axis.
#[derive(Debug, Clone, PartialEq)]
pub enum StateDistribution {
    /// x_k ~ N(mean_k, std_k²).
    Gaussian {
        /// Means (length 1 or n).
        mean: Vec<f64>,
        /// Standard deviations (length 1 or n), ≥ 0.
        std: Vec<f64>,
    },
    /// x_k ~ U[lo_k, hi_k).
    Uniform {
        /// Lower bounds (length 1 or n).
        lo: Vec<f64>,
        /// Upper bounds (length 1 or n), ≥ lo.
        hi: Vec<f64>,
    },
}

/// How training points (x, t) are drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleConfig {
    /// The state distribution.
    pub states: StateDistribution,
    /// t ~ U(`time[0]`, `time[1]`) (the reference input ψ(t) enters φ = f + gψ).
    pub time: [f64; 2],
    /// Number of points (training + validation).
    pub count: usize,
    /// Fraction of the points held out for validation, in [0, 1). With 0 the training set is
    /// also the validation set.
    pub validation_fraction: f64,
}

impl Default for SampleConfig {
    /// Reference code Z's Lorenz data: x ~ N(0, 10²I), 10 000 points, 20 % validation; t ~
    /// U[0, 2π) (one period of the default ψ = sin t).
    fn default() -> Self {
        SampleConfig {
            states: StateDistribution::Gaussian {
                mean: vec![0.0],
                std: vec![10.0],
            },
            time: [0.0, std::f64::consts::TAU],
            count: 10_000,
            validation_fraction: 0.2,
        }
    }
}

fn axis(v: &[f64], k: usize) -> f64 {
    if v.len() == 1 { v[0] } else { v[k] }
}

fn check_axes(what: &'static str, v: &[f64], n: usize) -> Result<(), ContractionError> {
    if v.len() != 1 && v.len() != n {
        return Err(ContractionError::Dimension {
            what,
            expected: n,
            got: v.len(),
        });
    }
    if let Some(&value) = v.iter().find(|x| !x.is_finite()) {
        return Err(ContractionError::BadParameter {
            name: what,
            value,
            why: "sampling parameters must be finite",
        });
    }
    Ok(())
}

impl SampleConfig {
    /// Checks the configuration for n states.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for per-axis vectors of a length other than 1 or n;
    /// [`ContractionError::BadParameter`] for non-finite values, negative std, hi < lo, a bad
    /// time range, fewer than 2 points or a fraction outside [0, 1) that leaves no training
    /// point.
    pub fn validate(&self, n: usize) -> Result<(), ContractionError> {
        match &self.states {
            StateDistribution::Gaussian { mean, std } => {
                check_axes("Gaussian mean", mean, n)?;
                check_axes("Gaussian std", std, n)?;
                if let Some(&value) = std.iter().find(|s| **s < 0.0) {
                    return Err(ContractionError::BadParameter {
                        name: "Gaussian std",
                        value,
                        why: "standard deviations must be non-negative",
                    });
                }
            }
            StateDistribution::Uniform { lo, hi } => {
                check_axes("uniform lo", lo, n)?;
                check_axes("uniform hi", hi, n)?;
                for k in 0..n {
                    if axis(hi, k) < axis(lo, k) {
                        return Err(ContractionError::BadParameter {
                            name: "uniform hi",
                            value: axis(hi, k),
                            why: "each upper bound must be >= its lower bound",
                        });
                    }
                }
            }
        }
        if !(self.time[0].is_finite() && self.time[1].is_finite() && self.time[0] <= self.time[1]) {
            return Err(ContractionError::BadParameter {
                name: "time range",
                value: self.time[1],
                why: "the time range must be finite with time[0] <= time[1]",
            });
        }
        if self.count < 2 {
            return Err(ContractionError::BadParameter {
                name: "sample count",
                value: self.count as f64,
                why: "at least 2 points are needed",
            });
        }
        if !(self.validation_fraction.is_finite() && (0.0..1.0).contains(&self.validation_fraction))
            || self.split().0 == 0
        {
            return Err(ContractionError::BadParameter {
                name: "validation_fraction",
                value: self.validation_fraction,
                why: "must lie in [0, 1) and leave at least one training point",
            });
        }
        Ok(())
    }

    /// (training, validation) point counts.
    pub fn split(&self) -> (usize, usize) {
        let val = ((self.count as f64) * self.validation_fraction).round() as usize;
        let val = val.min(self.count);
        (self.count - val, val)
    }
}

/// Draws the points (x, t) of `config` from `Stream(seed, 0, purpose)` (module docs).
///
/// # Errors
/// As [`SampleConfig::validate`].
pub fn sample_points<const N: usize>(
    config: &SampleConfig,
    seed: u64,
    purpose: Purpose,
) -> Result<Vec<(SVector<f64, N>, f64)>, ContractionError> {
    config.validate(N)?;
    let mut rng = Stream::new(seed, 0, purpose);
    let [t0, t1] = config.time;
    let mut points = Vec::with_capacity(config.count);
    for _ in 0..config.count {
        let x = match &config.states {
            StateDistribution::Gaussian { mean, std } => {
                SVector::<f64, N>::from_fn(|k, _| axis(mean, k) + axis(std, k) * rng.normal())
            }
            StateDistribution::Uniform { lo, hi } => SVector::<f64, N>::from_fn(|k, _| {
                axis(lo, k) + (axis(hi, k) - axis(lo, k)) * rng.uniform()
            }),
        };
        let t = t0 + (t1 - t0) * rng.uniform();
        points.push((x, t));
    }
    Ok(points)
}

/// Per-component mean and standard deviation (population, sequential sums; 1 where a
/// component is constant) of `inputs`, the input normalisation of the networks.
pub fn normalisation<const D: usize>(
    inputs: impl Iterator<Item = SVector<f64, D>> + Clone,
) -> (Vec<f64>, Vec<f64>) {
    let mut count = 0usize;
    let mut sum = SVector::<f64, D>::zeros();
    for v in inputs.clone() {
        sum += v;
        count += 1;
    }
    let mean = sum / count.max(1) as f64;
    let mut sq = SVector::<f64, D>::zeros();
    for v in inputs {
        let d = v - mean;
        sq += d.component_mul(&d);
    }
    let std: Vec<f64> = (sq / count.max(1) as f64)
        .iter()
        .map(|s| {
            let s = s.sqrt();
            if s.is_finite() && s > 0.0 { s } else { 1.0 }
        })
        .collect();
    (mean.iter().copied().collect(), std)
}

/// Fisher–Yates permutation of 0..n from `Stream(seed, epoch, purpose)`.
fn permutation(n: usize, seed: u64, epoch: usize, purpose: Purpose) -> Vec<usize> {
    let mut rng = Stream::new(seed, epoch as u64, purpose);
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = ((rng.uniform() * (i + 1) as f64) as usize).min(i);
        p.swap(i, j);
    }
    p
}

fn check_positive(name: &'static str, value: f64) -> Result<(), ContractionError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ContractionError::BadParameter {
            name,
            value,
            why: "must be finite and positive",
        })
    }
}

/// The checks shared by [`MetricTrainingConfig::validate`] and
/// `PotentialTrainingConfig::validate`: data, batch size, learning rate, Adam and the hidden
/// widths.
fn check_optimisation(
    samples: &SampleConfig,
    batch_size: usize,
    learning_rate: f64,
    adam: &AdamConfig,
    hidden: &[usize],
    n: usize,
) -> Result<(), ContractionError> {
    samples.validate(n)?;
    check_count("batch_size", batch_size)?;
    check_positive("learning_rate", learning_rate)?;
    adam.validate()?;
    if let Some(&w) = hidden.iter().find(|w| **w == 0) {
        return Err(ContractionError::BadParameter {
            name: "hidden width",
            value: w as f64,
            why: "hidden widths must be positive",
        });
    }
    Ok(())
}

fn check_count(name: &'static str, value: usize) -> Result<(), ContractionError> {
    if value == 0 {
        Err(ContractionError::BadParameter {
            name,
            value: 0.0,
            why: "must be at least 1",
        })
    } else {
        Ok(())
    }
}

/// How the learnable constants are trained (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ConstantsTraining {
    /// Not trained.
    Fixed,
    /// Reference code J's switching objective (default).
    #[default]
    Switching,
}

/// Configuration of [`train_metric`].
#[derive(Debug, Clone, PartialEq)]
pub struct MetricTrainingConfig {
    /// Hidden widths (tanh).
    pub hidden: Vec<usize>,
    /// Output map.
    pub parametrisation: Parametrisation,
    /// W₁ form.
    pub condition: Condition,
    /// Give the network ψ(t) as extra inputs (the thesis's 𝒫(y, ψ(t))); default false (code
    /// Z: 𝒫(x)).
    pub reference_input: bool,
    /// wᵢ of (5.53), i = 1..4.
    pub weights: [f64; 4],
    /// Initial ρ, λ, ε, p̲.
    pub initial: Constants,
    /// Whether and how the constants are trained.
    pub constants: ConstantsTraining,
    /// Data.
    pub samples: SampleConfig,
    /// Normalise the state inputs by their training mean and std.
    pub normalise_inputs: bool,
    /// Batch size.
    pub batch_size: usize,
    /// Epochs.
    pub epochs: usize,
    /// Initial learning rate.
    pub learning_rate: f64,
    /// Learning-rate schedule.
    pub schedule: LrSchedule,
    /// Adam hyper-parameters (weight decay 0: Adam, thesis §5.4.4).
    pub adam: AdamConfig,
    /// Seed of every stream.
    pub seed: u64,
    /// Return the best-validation network instead of the last.
    pub keep_best: bool,
}

impl Default for MetricTrainingConfig {
    /// A small configuration after reference code Z's Lorenz run: 2×64 tanh, Factor output
    /// (floor 1e-3), +2λP, no ψ input, w = (1, 10, 10, 20), constants (30, 0.25, 0.5, 0.01)
    /// with J's switching objective, [`SampleConfig::default`], batch 128, 50 epochs,
    /// lr 1e-3 with cosine annealing, Adam, seed 0, best checkpoint.
    fn default() -> Self {
        MetricTrainingConfig {
            hidden: vec![64, 64],
            parametrisation: Parametrisation::default(),
            condition: Condition::TwoLambdaP,
            reference_input: false,
            weights: [1.0, 10.0, 10.0, 20.0],
            initial: Constants::default(),
            constants: ConstantsTraining::Switching,
            samples: SampleConfig::default(),
            normalise_inputs: true,
            batch_size: 128,
            epochs: 50,
            learning_rate: 1e-3,
            schedule: LrSchedule::Cosine,
            adam: AdamConfig::default(),
            seed: 0,
            keep_best: true,
        }
    }
}

impl MetricTrainingConfig {
    /// The thesis's size (§5.4.5): 4 hidden layers of 1024 neurons, 500 epochs; the rest as
    /// [`MetricTrainingConfig::default`] (the thesis gives no batch size, learning rate or
    /// data).
    pub fn thesis() -> Self {
        MetricTrainingConfig {
            hidden: vec![1024; 4],
            epochs: 500,
            ..Self::default()
        }
    }

    /// Checks the configuration for n states.
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] / [`ContractionError::Dimension`] for the first bad
    /// field.
    pub fn validate(&self, n: usize) -> Result<(), ContractionError> {
        check_optimisation(
            &self.samples,
            self.batch_size,
            self.learning_rate,
            &self.adam,
            &self.hidden,
            n,
        )?;
        if let Some(&value) = self.weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
            return Err(ContractionError::BadParameter {
                name: "loss weight",
                value,
                why: "the weights wᵢ of (5.53) must be finite and non-negative",
            });
        }
        Ok(())
    }
}

/// Statistics of one metric-training epoch.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricEpoch {
    /// Epoch index (0-based).
    pub epoch: usize,
    /// Learning rate used.
    pub learning_rate: f64,
    /// Mean of the batch metric losses.
    pub train_loss: f64,
    /// Batches that trained the constants on 𝓛_par (switching objective).
    pub constant_steps: usize,
    /// Validation loss after the epoch.
    pub validation: MetricLoss,
    /// Constants after the epoch.
    pub constants: Constants,
}

/// Result of [`train_metric`].
#[derive(Debug, Clone)]
pub struct MetricTraining<const N: usize, const M: usize> {
    /// The trained metric (best checkpoint with `keep_best`).
    pub metric: NeuralMetric<N, M>,
    /// Per-epoch statistics.
    pub history: Vec<MetricEpoch>,
    /// The epoch whose network was returned (`None`: the initial network).
    pub epoch: Option<usize>,
    /// The returned network's loss on the whole training set.
    pub training: MetricLoss,
    /// The returned network's loss on the validation set.
    pub validation: MetricLoss,
    /// The initial network's loss on the validation set.
    pub initial_validation: MetricLoss,
}

/// 𝓛_par of reference code J (module docs).
pub fn constants_objective(c: &Constants) -> f64 {
    let q = 2.0 * c.lambda();
    10.0 * c.epsilon().powi(2).ln_1p() + c.rho().powi(2).ln_1p()
        - q.powi(2).ln_1p()
        - 0.01 * c.p_lower().powi(2).ln_1p()
}

/// ∂𝓛_par/∂raw (ρ, λ, ε, p̲ order).
pub fn constants_objective_gradient(c: &Constants) -> [f64; 4] {
    let d = |x: f64| 2.0 * x / (1.0 + x * x);
    let q = 2.0 * c.lambda();
    let mut g = [0.0; 4];
    g[Constants::RHO] = d(c.rho());
    g[Constants::LAMBDA] = -2.0 * d(q);
    g[Constants::EPSILON] = 10.0 * d(c.epsilon());
    g[Constants::P_LOWER] = -0.01 * d(c.p_lower());
    for (i, v) in g.iter_mut().enumerate() {
        *v *= c.derivative(i);
    }
    g
}

fn diverged(what: &'static str, iterations: usize) -> ContractionError {
    ContractionError::NotConverged { what, iterations }
}

/// Trains the metric network on `system` with reference input ψ (module docs). The progress
/// callback receives (epoch, validation loss) after every epoch.
///
/// # Errors
/// [`ContractionError::BadParameter`]/[`ContractionError::Dimension`] for a bad
/// configuration; [`ContractionError::NotConverged`] if the loss becomes non-finite
/// (`iterations` = the optimiser step).
pub fn train_metric<S, const N: usize, const M: usize, const P: usize>(
    system: &S,
    psi: fn(f64) -> SVector<f64, M>,
    config: &MetricTrainingConfig,
    progress: &dyn Fn(usize, f64),
) -> Result<MetricTraining<N, M>, ContractionError>
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
{
    config.validate(N)?;
    let points = sample_points::<N>(&config.samples, config.seed, METRIC_DATA)?;
    let samples: Vec<MetricSample<N, M>> = points
        .par_iter()
        .map(|(x, t)| MetricSample::new(system, &psi, *x, *t))
        .collect();
    let (n_train, n_val) = config.samples.split();
    let (train, val) = samples.split_at(n_train);
    let val = if n_val == 0 { train } else { val };
    let reference = if config.reference_input { M } else { 0 };
    let mut rng = Stream::new(config.seed, 0, METRIC_INIT);
    let mut net = MetricNetwork::new(
        N,
        reference,
        &config.hidden,
        config.parametrisation,
        config.condition,
        config.initial,
        &mut rng,
    )?;
    if config.normalise_inputs {
        let (mut offset, mut scale) = normalisation(train.iter().map(|s| s.x));
        offset.extend(std::iter::repeat_n(0.0, reference));
        scale.extend(std::iter::repeat_n(1.0, reference));
        net.mlp_mut().set_input_normalisation(offset, scale)?;
    }
    let mut adam_net = Adam::new(net.mlp().num_params(), config.adam)?;
    let mut adam_const = Adam::new(4, config.adam)?;
    let mut grad = MetricGradient::zeros(&net);
    let initial_validation = metric_conditions(&net, val, &config.weights)?;
    let mut prev_val = initial_validation;
    let mut best: (MetricLoss, MetricNetwork, Option<usize>) = (prev_val, net.clone(), None);
    let mut history = Vec::with_capacity(config.epochs);
    let mut step = 0usize;
    let mut batch: Vec<MetricSample<N, M>> = Vec::with_capacity(config.batch_size);
    for epoch in 0..config.epochs {
        let lr = config
            .schedule
            .rate(config.learning_rate, epoch, config.epochs);
        let perm = permutation(train.len(), config.seed, epoch, METRIC_SHUFFLE);
        let mut loss_sum = 0.0;
        let mut batches = 0usize;
        let mut constant_steps = 0usize;
        for idx in perm.chunks(config.batch_size) {
            batch.clear();
            batch.extend(idx.iter().map(|&i| train[i].clone()));
            let l = metric_loss(&net, &batch, &config.weights, Some(&mut grad))?;
            if !l.loss.is_finite() {
                return Err(diverged("metric training: non-finite loss", step));
            }
            step += 1;
            loss_sum += l.loss;
            batches += 1;
            let switch = config.constants == ConstantsTraining::Switching
                && l.loss == 0.0
                && prev_val.loss == 0.0;
            if switch {
                let g = constants_objective_gradient(net.constants());
                adam_const.step(net.constants_mut().raw_mut(), &g, lr)?;
                constant_steps += 1;
            } else {
                adam_net.step(net.mlp_mut().params_mut(), &grad.network, lr)?;
                if config.constants != ConstantsTraining::Fixed {
                    adam_const.step(net.constants_mut().raw_mut(), &grad.constants, lr)?;
                }
            }
        }
        let v = metric_conditions(&net, val, &config.weights)?;
        if !v.loss.is_finite() {
            return Err(diverged(
                "metric training: non-finite validation loss",
                step,
            ));
        }
        history.push(MetricEpoch {
            epoch,
            learning_rate: lr,
            train_loss: loss_sum / batches.max(1) as f64,
            constant_steps,
            validation: v,
            constants: *net.constants(),
        });
        if !config.keep_best || v.loss <= best.0.loss {
            best = (v, net.clone(), Some(epoch));
        }
        prev_val = v;
        progress(epoch, v.loss);
    }
    let (validation, net, epoch) = best;
    let training = metric_conditions(&net, train, &config.weights)?;
    let metric = if config.reference_input {
        NeuralMetric::with_reference(net, psi)?
    } else {
        NeuralMetric::new(net)?
    };
    Ok(MetricTraining {
        metric,
        history,
        epoch,
        training,
        validation,
        initial_validation,
    })
}

/// Configuration of [`train_feedback_potential`] and [`train_output_potential`].
#[derive(Debug, Clone, PartialEq)]
pub struct PotentialTrainingConfig {
    /// Hidden widths (tanh).
    pub hidden: Vec<usize>,
    /// Give the network ψ(t) as extra inputs (the thesis's 𝒰(y, ψ(t))).
    pub reference_input: bool,
    /// Data (drawn with [`POTENTIAL_DATA`], independent of the metric's).
    pub samples: SampleConfig,
    /// Normalise the y inputs by their training mean and std.
    pub normalise_inputs: bool,
    /// Scale the output by s_out = RMS(std of the y inputs) · RMS(entries of gᵀP) over the
    /// training set, so that a potential of the targets' magnitude needs weights of order
    /// one (Adam moves each weight by about one learning rate per step).
    pub normalise_outputs: bool,
    /// Batch size.
    pub batch_size: usize,
    /// Epochs.
    pub epochs: usize,
    /// Initial learning rate.
    pub learning_rate: f64,
    /// Learning-rate schedule.
    pub schedule: LrSchedule,
    /// AdamW hyper-parameters (default weight decay 0.01).
    pub adam: AdamConfig,
    /// Seed of every stream.
    pub seed: u64,
    /// Return the best-validation network instead of the last.
    pub keep_best: bool,
}

impl Default for PotentialTrainingConfig {
    /// 2×64 tanh, no ψ input, [`SampleConfig::default`], batch 128, 50 epochs, lr 1e-3 with
    /// cosine annealing, AdamW (wd 0.01), seed 0, best checkpoint.
    fn default() -> Self {
        PotentialTrainingConfig {
            hidden: vec![64, 64],
            reference_input: false,
            samples: SampleConfig::default(),
            normalise_inputs: true,
            normalise_outputs: true,
            batch_size: 128,
            epochs: 50,
            learning_rate: 1e-3,
            schedule: LrSchedule::Cosine,
            adam: AdamConfig::adamw(),
            seed: 0,
            keep_best: true,
        }
    }
}

impl PotentialTrainingConfig {
    /// The thesis's size (§5.4.5): 4×1024, 500 epochs; the rest as the default.
    pub fn thesis() -> Self {
        PotentialTrainingConfig {
            hidden: vec![1024; 4],
            epochs: 500,
            ..Self::default()
        }
    }

    fn validate(&self, n: usize) -> Result<(), ContractionError> {
        check_optimisation(
            &self.samples,
            self.batch_size,
            self.learning_rate,
            &self.adam,
            &self.hidden,
            n,
        )?;
        Ok(())
    }
}

/// Statistics of one controller-training epoch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PotentialEpoch {
    /// Epoch index (0-based).
    pub epoch: usize,
    /// Learning rate used.
    pub learning_rate: f64,
    /// Mean of the batch losses (5.54).
    pub train_loss: f64,
    /// Validation loss after the epoch.
    pub validation: f64,
}

/// Result of the controller training.
#[derive(Debug, Clone)]
pub struct PotentialTraining<const IN: usize, const M: usize> {
    /// The trained potential.
    pub potential: NeuralPotential<IN, M>,
    /// Per-epoch statistics.
    pub history: Vec<PotentialEpoch>,
    /// The epoch whose network was returned (`None`: the initial network).
    pub epoch: Option<usize>,
    /// The returned network's loss on the whole training set.
    pub training: f64,
    /// The returned network's loss on the validation set.
    pub validation: f64,
    /// The initial network's loss on the validation set.
    pub initial_validation: f64,
}

fn full_loss<const IN: usize, const N: usize, const M: usize>(
    net: &PotentialNetwork,
    samples: &[PotentialSample<IN, N, M>],
) -> Result<f64, ContractionError> {
    // MSE over all samples = weighted mean of chunk MSEs (equal weights per sample).
    let mut total = 0.0;
    for chunk in samples.chunks(crate::nn::metric_net::EVAL_CHUNK) {
        total += potential_loss(net, chunk, None)? * chunk.len() as f64;
    }
    Ok(total / samples.len() as f64)
}

fn train_potential<const IN: usize, const N: usize, const M: usize>(
    samples: Vec<PotentialSample<IN, N, M>>,
    input: PotentialInput,
    psi: fn(f64) -> SVector<f64, M>,
    config: &PotentialTrainingConfig,
    progress: &dyn Fn(usize, f64),
) -> Result<PotentialTraining<IN, M>, ContractionError> {
    let (n_train, n_val) = config.samples.split();
    let (train, val) = samples.split_at(n_train);
    let val = if n_val == 0 { train } else { val };
    let reference = if config.reference_input { M } else { 0 };
    let mut rng = Stream::new(config.seed, 0, POTENTIAL_INIT);
    let mut net = PotentialNetwork::new(input, IN, M, reference, &config.hidden, &mut rng)?;
    let (mut offset, mut scale) = normalisation(train.iter().map(|s| s.input));
    if config.normalise_outputs {
        let rms_std = (scale.iter().map(|s| s * s).sum::<f64>() / scale.len() as f64).sqrt();
        let sq: f64 = train.iter().map(|s| s.target.norm_squared()).sum();
        let rms_target = (sq / (train.len() * M * N) as f64).sqrt();
        let s_out = rms_std * rms_target;
        if s_out.is_finite() && s_out > 0.0 {
            net.mlp_mut().set_output_scale(vec![s_out; M])?;
        }
    }
    if config.normalise_inputs {
        offset.extend(std::iter::repeat_n(0.0, reference));
        scale.extend(std::iter::repeat_n(1.0, reference));
        net.mlp_mut().set_input_normalisation(offset, scale)?;
    }
    let mut adam = Adam::new(net.mlp().num_params(), config.adam)?;
    let mut grad = vec![0.0; net.mlp().num_params()];
    let initial = full_loss(&net, val)?;
    let mut best: (f64, PotentialNetwork, Option<usize>) = (initial, net.clone(), None);
    let mut history = Vec::with_capacity(config.epochs);
    let mut step = 0usize;
    let mut batch: Vec<PotentialSample<IN, N, M>> = Vec::with_capacity(config.batch_size);
    for epoch in 0..config.epochs {
        let lr = config
            .schedule
            .rate(config.learning_rate, epoch, config.epochs);
        let perm = permutation(train.len(), config.seed, epoch, POTENTIAL_SHUFFLE);
        let mut loss_sum = 0.0;
        let mut batches = 0usize;
        for idx in perm.chunks(config.batch_size) {
            batch.clear();
            batch.extend(idx.iter().map(|&i| train[i].clone()));
            let l = potential_loss(&net, &batch, Some(&mut grad))?;
            if !l.is_finite() {
                return Err(diverged("controller training: non-finite loss", step));
            }
            step += 1;
            loss_sum += l;
            batches += 1;
            adam.step(net.mlp_mut().params_mut(), &grad, lr)?;
        }
        let v = full_loss(&net, val)?;
        if !v.is_finite() {
            return Err(diverged(
                "controller training: non-finite validation loss",
                step,
            ));
        }
        history.push(PotentialEpoch {
            epoch,
            learning_rate: lr,
            train_loss: loss_sum / batches.max(1) as f64,
            validation: v,
        });
        if !config.keep_best || v < best.0 {
            best = (v, net.clone(), Some(epoch));
        }
        progress(epoch, v);
    }
    let (validation, net, epoch) = best;
    let training = full_loss(&net, train)?;
    let potential = if config.reference_input {
        NeuralPotential::with_reference(net, psi)?
    } else {
        NeuralPotential::new(net)?
    };
    Ok(PotentialTraining {
        potential,
        history,
        epoch,
        training,
        validation,
        initial_validation: initial,
    })
}

/// Trains the state-feedback potential u_f(x) on (5.54) with y = x, i.e. on the
/// integrability condition (5.16) ∂u_f/∂x = gᵀP, against the frozen `metric` (any
/// [`ContractionMetric`], e.g. a [`NeuralMetric`] or the analytic one).
///
/// # Errors
/// As [`train_metric`].
pub fn train_feedback_potential<S, Mt, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    psi: fn(f64) -> SVector<f64, M>,
    config: &PotentialTrainingConfig,
    progress: &dyn Fn(usize, f64),
) -> Result<PotentialTraining<N, M>, ContractionError>
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
{
    config.validate(N)?;
    let points = sample_points::<N>(&config.samples, config.seed, POTENTIAL_DATA)?;
    let samples: Vec<PotentialSample<N, N, M>> = points
        .par_iter()
        .map(|(x, t)| PotentialSample::state(system, metric, &psi, *x, *t))
        .collect();
    train_potential(samples, PotentialInput::State, psi, config, progress)
}

/// Trains the output-feedback potential u_f(y), y = h(x), on (5.54), i.e. on (5.38)
/// (∂u_f/∂y)(∂h/∂x) = gᵀP, against the frozen `metric`.
///
/// # Errors
/// As [`train_metric`].
pub fn train_output_potential<S, Mt, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    psi: fn(f64) -> SVector<f64, M>,
    config: &PotentialTrainingConfig,
    progress: &dyn Fn(usize, f64),
) -> Result<PotentialTraining<P, M>, ContractionError>
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
{
    config.validate(N)?;
    let points = sample_points::<N>(&config.samples, config.seed, POTENTIAL_DATA)?;
    let samples: Vec<PotentialSample<P, N, M>> = points
        .par_iter()
        .map(|(x, t)| PotentialSample::output(system, metric, &psi, *x, *t))
        .collect();
    train_potential(samples, PotentialInput::Output, psi, config, progress)
}
