//! The learned Lorenz controllers of thesis §5.4.4–5.4.5: a metric network 𝒫 trained on
//! (5.52)–(5.53), then two controller networks 𝒰 trained on (5.54) against the frozen metric —
//! the state-feedback potential u_f(x) (y = x, for (5.13) and the adaptive law (5.20)) and the
//! output potential u_f(y), y = h(x) = x₁ (for (5.37)) — and the closed loops of
//! [`LorenzExperiment`] run with them instead of the analytic metric.
//!
//! # Choices (none are in the thesis)
//!
//! - **Data**: x ~ U(box) over [`LorenzExperiment::BOX_LO`]..[`LorenzExperiment::BOX_HI`] (the
//!   certificate box, which holds the forced attractor and the runs' transients), 10 000
//!   points, 20 % validation, t ~ U[0, 2π). Reference code Z's x ~ N(0, 10²I) leaves most of
//!   the attractor (x₃ up to ≈ 50) outside the data, and a metric trained on it does not
//!   certify there.
//! - **Inputs**: 𝒫(x) and 𝒰(y) without ψ(t) by default (code Z). For (5.34) ψ enters along g
//!   only and no condition depends on t, so a t-independent metric loses nothing; with ψ inputs
//!   the Killing check of [`crate::certificate::killing`] would also count ∂P/∂t
//!   ([`crate::nn::NeuralMetric::certificate`]). `reference_input` switches the thesis's
//!   𝒫(y, ψ(t)) on.
//! - **Sizes**: [`LearnedLorenzConfig::small`] 2×64 tanh, 50 epochs (minutes on 2 cores for
//!   everything); [`LearnedLorenzConfig::thesis`] 4×1024, 500 epochs (§5.4.5; hours).
//! - **Gain**: κ = `kappa_over_rho` · ρ with the *learned* ρ, default ½ (κ ≥ ρ/2, docs/decisions.md).
//!
//! # Certificate
//!
//! [`LearnedLorenz::certificate`] reports, with the learned constants (ρ, λ, ε, p̲) on the
//! caller's samples: (5.14b) lower, (5.14b) upper at 1.01 × the largest λ_max(P) seen,
//! (5.14a), the closed-loop contraction (5.9)/(5.28d) at κ = ρ/2, Killing (5.15) with ε, the
//! integrability residual δ of (5.16) for u_f(x) and of (5.38) for u_f(y) (tolerance 0: the
//! margin is −δ, never positive for a learned potential), and Thm 5.4.2's admissible residual
//! against δ (as printed and corrected). Negative margins are reported as they are.

use super::experiment::LorenzExperiment;
use super::system::psi_sin;
use crate::ContractionError;
use crate::certificate::{
    CertificateOptions, CertificateReport, Samples, certify, metric_bounds, output_integrability,
    theorem_5_4_2,
};
use crate::controllers::ClosedLoopRun;
use crate::nn::{
    FormatError, MetricNetwork, MetricTrainingConfig, NeuralMetric, NeuralPotential,
    PotentialNetwork, PotentialTrainingConfig, SampleConfig, StateDistribution,
    train_feedback_potential, train_metric, train_output_potential,
};

/// Which training stage a progress report is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Stage {
    /// The metric network 𝒫, (5.52)–(5.53).
    Metric,
    /// The state-feedback potential u_f(x), (5.54) with y = x.
    FeedbackPotential,
    /// The output potential u_f(y), y = x₁, (5.54).
    OutputPotential,
}

impl Stage {
    /// A short name ("metric", "feedback potential", "output potential").
    pub fn name(self) -> &'static str {
        match self {
            Stage::Metric => "metric",
            Stage::FeedbackPotential => "feedback potential",
            Stage::OutputPotential => "output potential",
        }
    }
}

/// Configuration of [`train_lorenz`].
#[derive(Debug, Clone, PartialEq)]
pub struct LearnedLorenzConfig {
    /// The metric network's training.
    pub metric: MetricTrainingConfig,
    /// Both controller networks' training (the output potential's data share it).
    pub potential: PotentialTrainingConfig,
    /// κ = `kappa_over_rho` · ρ (learned ρ); at least ½.
    pub kappa_over_rho: f64,
}

/// The module's training data: uniform over the certificate box, `count` points.
fn box_samples(count: usize) -> SampleConfig {
    SampleConfig {
        states: StateDistribution::Uniform {
            lo: LorenzExperiment::BOX_LO.to_vec(),
            hi: LorenzExperiment::BOX_HI.to_vec(),
        },
        count,
        ..SampleConfig::default()
    }
}

impl LearnedLorenzConfig {
    /// The default: 2×64 tanh networks, 50 epochs, 10 000 points uniform over the certificate
    /// box, no ψ inputs, κ = ρ/2; the rest as [`MetricTrainingConfig::default`] and
    /// [`PotentialTrainingConfig::default`]; every stream seeded by `seed`.
    pub fn small(seed: u64) -> Self {
        LearnedLorenzConfig {
            metric: MetricTrainingConfig {
                samples: box_samples(10_000),
                seed,
                ..MetricTrainingConfig::default()
            },
            potential: PotentialTrainingConfig {
                samples: box_samples(10_000),
                seed,
                ..PotentialTrainingConfig::default()
            },
            kappa_over_rho: 0.5,
        }
    }

    /// The thesis's size (§5.4.5): both networks 4×1024, 500 epochs; data and the rest as
    /// [`LearnedLorenzConfig::small`].
    pub fn thesis(seed: u64) -> Self {
        let mut c = Self::small(seed);
        c.metric.hidden = vec![1024; 4];
        c.metric.epochs = 500;
        c.potential.hidden = vec![1024; 4];
        c.potential.epochs = 500;
        c
    }

    /// A reduced run for tests and quick figures: 2×32, `epochs` epochs, 3000 points.
    pub fn reduced(seed: u64, epochs: usize) -> Self {
        let mut c = Self::small(seed);
        for (hidden, samples, e) in [
            (
                &mut c.metric.hidden,
                &mut c.metric.samples,
                &mut c.metric.epochs,
            ),
            (
                &mut c.potential.hidden,
                &mut c.potential.samples,
                &mut c.potential.epochs,
            ),
        ] {
            *hidden = vec![32, 32];
            samples.count = 3000;
            *e = epochs;
        }
        c
    }

    /// Gives both networks the reference input ψ(t) (the thesis's 𝒫(y, ψ(t)), 𝒰(y, ψ(t))).
    pub fn with_reference_input(mut self, on: bool) -> Self {
        self.metric.reference_input = on;
        self.potential.reference_input = on;
        self
    }
}

/// Loss summary of one trained network.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainingSummary {
    /// Epochs run.
    pub epochs: usize,
    /// The epoch whose network was kept (`None`: the initial one).
    pub returned_epoch: Option<usize>,
    /// Loss of the kept network on the training set.
    pub training_loss: f64,
    /// Loss of the kept network on the validation set.
    pub validation_loss: f64,
    /// Loss of the initial network on the validation set.
    pub initial_validation_loss: f64,
}

/// The trained networks and the gain of the learned Lorenz controllers.
#[derive(Debug, Clone)]
pub struct LearnedLorenz {
    /// The metric 𝒫 (a [`crate::metric::ContractionMetric`]) with its learned ρ, λ, ε, p̲.
    pub metric: NeuralMetric<3, 1>,
    /// u_f(x) for (5.13)/(5.20).
    pub feedback: NeuralPotential<3, 1>,
    /// u_f(y), y = x₁, for (5.37).
    pub output: NeuralPotential<1, 1>,
    /// κ of every loop.
    pub kappa: f64,
    /// The metric's training.
    pub metric_training: TrainingSummary,
    /// u_f(x)'s training (MSE of (5.54)).
    pub feedback_training: TrainingSummary,
    /// u_f(y)'s training (MSE of (5.54)).
    pub output_training: TrainingSummary,
}

/// Trains the metric, then both potentials against it (module docs). `progress` receives
/// (stage, epoch, validation loss) after every epoch.
///
/// # Errors
/// [`ContractionError::BadParameter`] for `kappa_over_rho` < ½ or non-finite; otherwise as
/// [`train_metric`] and [`train_feedback_potential`].
pub fn train_lorenz(
    ex: &LorenzExperiment,
    config: &LearnedLorenzConfig,
    progress: &dyn Fn(Stage, usize, f64),
) -> Result<LearnedLorenz, ContractionError> {
    if !(config.kappa_over_rho.is_finite() && config.kappa_over_rho >= 0.5) {
        return Err(ContractionError::BadParameter {
            name: "kappa_over_rho",
            value: config.kappa_over_rho,
            why: "must be finite and at least 1/2 (kappa >= rho/2)",
        });
    }
    let m = train_metric(&ex.system, psi_sin, &config.metric, &|e, l| {
        progress(Stage::Metric, e, l)
    })?;
    let metric_training = TrainingSummary {
        epochs: config.metric.epochs,
        returned_epoch: m.epoch,
        training_loss: m.training.loss,
        validation_loss: m.validation.loss,
        initial_validation_loss: m.initial_validation.loss,
    };
    let metric = m.metric;
    let f = train_feedback_potential(&ex.system, &metric, psi_sin, &config.potential, &|e, l| {
        progress(Stage::FeedbackPotential, e, l)
    })?;
    let o = train_output_potential(&ex.system, &metric, psi_sin, &config.potential, &|e, l| {
        progress(Stage::OutputPotential, e, l)
    })?;
    let summary = |epoch, training, validation, initial| TrainingSummary {
        epochs: config.potential.epochs,
        returned_epoch: epoch,
        training_loss: training,
        validation_loss: validation,
        initial_validation_loss: initial,
    };
    Ok(LearnedLorenz {
        kappa: config.kappa_over_rho * metric.constants().rho(),
        feedback_training: summary(f.epoch, f.training, f.validation, f.initial_validation),
        output_training: summary(o.epoch, o.training, o.validation, o.initial_validation),
        metric,
        feedback: f.potential,
        output: o.potential,
        metric_training,
    })
}

impl LearnedLorenz {
    /// The synchronisation run (5.13) from `ex.x0[run]` with u_f(x) and κ.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_synchronisation_with`].
    pub fn run_synchronisation(
        &self,
        ex: &LorenzExperiment,
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        ex.run_synchronisation_with(self.feedback.clone(), self.kappa, run)
    }

    /// The one-parameter adaptive run (5.20) (ϑ = 1) with the learned P in (5.20b), u_f(x)
    /// and κ.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_adaptive_one_with`].
    pub fn run_adaptive_one(
        &self,
        ex: &LorenzExperiment,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 1>, ContractionError> {
        ex.run_adaptive_one_with(&self.metric, self.feedback.clone(), self.kappa, run, sigma)
    }

    /// The two-parameter adaptive run (5.20) (ϑ = (1, 0.5)) with the learned networks.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_adaptive_two_with`].
    pub fn run_adaptive_two(
        &self,
        ex: &LorenzExperiment,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 2>, ContractionError> {
        ex.run_adaptive_two_with(&self.metric, self.feedback.clone(), self.kappa, run, sigma)
    }

    /// The output-feedback run (5.37), y = x₁, with u_f(y) and κ.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_output_feedback_with`].
    pub fn run_output_feedback(
        &self,
        ex: &LorenzExperiment,
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        ex.run_output_feedback_with(self.output.clone(), self.kappa, run)
    }

    /// The noisy output-feedback run of §5.4.5.2 with u_f(y) and κ.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_output_feedback_noisy_with`].
    pub fn run_output_feedback_noisy(
        &self,
        ex: &LorenzExperiment,
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        ex.run_output_feedback_noisy_with(self.output.clone(), self.kappa, run)
    }

    /// The learned certificate on `samples` (module docs), negative margins included.
    pub fn certificate(&self, ex: &LorenzExperiment, samples: &Samples<3>) -> CertificateReport {
        let c = *self.metric.constants();
        let (_, p_upper) = metric_bounds(&self.metric, samples);
        let options = CertificateOptions {
            rho: c.rho(),
            lambda: c.lambda(),
            p_lower: c.p_lower(),
            p_upper: 1.01 * p_upper,
            killing_tolerance: c.epsilon(),
            integrability_tolerance: 0.0,
        };
        let mut report = certify(
            &ex.system,
            &self.metric,
            &self.feedback,
            &psi_sin,
            samples,
            &options,
        );
        report.push(output_integrability(
            &ex.system,
            &self.metric,
            &self.output,
            samples,
            0.0,
        ));
        let (_, thm) = theorem_5_4_2(
            &ex.system,
            &self.metric,
            &self.output,
            samples,
            c.rho(),
            c.lambda(),
        );
        for check in thm {
            report.push(check);
        }
        report
    }

    /// The three networks and κ as one JSON document
    /// `{"format": "tiltlab-learned-lorenz", "version": 1, "kappa": κ, "metric": …,
    /// "feedback": …, "output": …}` whose members are the files of [`crate::nn::format`].
    ///
    /// # Errors
    /// As [`MetricNetwork::to_json`].
    pub fn to_json(&self) -> Result<String, FormatError> {
        let parse = |s: String| serde_json::from_str::<serde_json::Value>(&s);
        let doc = serde_json::json!({
            "format": LEARNED_FORMAT,
            "version": 1,
            "kappa": self.kappa,
            "metric": parse(self.metric.network().to_json()?)?,
            "feedback": parse(self.feedback.network().to_json()?)?,
            "output": parse(self.output.network().to_json()?)?,
        });
        Ok(serde_json::to_string_pretty(&doc)?)
    }

    /// Networks and κ from [`LearnedLorenz::to_json`]'s document (training summaries are not
    /// stored: they come back as NaN losses and 0 epochs).
    ///
    /// # Errors
    /// [`FormatError`] for a malformed document or networks of the wrong shape.
    pub fn from_json(json: &str) -> Result<Self, FormatError> {
        let doc: serde_json::Value = serde_json::from_str(json)?;
        let found = doc
            .get("format")
            .and_then(serde_json::Value::as_str)
            .unwrap_or_default();
        if found != LEARNED_FORMAT {
            return Err(FormatError::Format {
                expected: LEARNED_FORMAT,
                found: found.to_string(),
            });
        }
        let version = doc
            .get("version")
            .and_then(serde_json::Value::as_u64)
            .unwrap_or(0);
        if version != 1 {
            return Err(FormatError::Version {
                found: u32::try_from(version).unwrap_or(u32::MAX),
                supported: 1,
            });
        }
        let kappa = doc
            .get("kappa")
            .and_then(serde_json::Value::as_f64)
            .filter(|k| k.is_finite() && *k > 0.0)
            .ok_or_else(|| FormatError::Inconsistent("kappa missing or not positive".into()))?;
        let member = |name: &str| {
            doc.get(name)
                .map(|v| v.to_string())
                .ok_or_else(|| FormatError::Inconsistent(format!("member {name:?} missing")))
        };
        let metric_net = MetricNetwork::from_json(&member("metric")?)?;
        let feedback_net = PotentialNetwork::from_json(&member("feedback")?)?;
        let output_net = PotentialNetwork::from_json(&member("output")?)?;
        let metric = with_psi(
            metric_net.reference_inputs(),
            NeuralMetric::new,
            |n| NeuralMetric::with_reference(n, psi_sin),
            metric_net,
        )?;
        let feedback = with_psi(
            feedback_net.reference_inputs(),
            NeuralPotential::new,
            |n| NeuralPotential::with_reference(n, psi_sin),
            feedback_net,
        )?;
        let output = with_psi(
            output_net.reference_inputs(),
            NeuralPotential::new,
            |n| NeuralPotential::with_reference(n, psi_sin),
            output_net,
        )?;
        let none = TrainingSummary {
            epochs: 0,
            returned_epoch: None,
            training_loss: f64::NAN,
            validation_loss: f64::NAN,
            initial_validation_loss: f64::NAN,
        };
        Ok(LearnedLorenz {
            metric,
            feedback,
            output,
            kappa,
            metric_training: none,
            feedback_training: none,
            output_training: none,
        })
    }
}

/// Format tag of [`LearnedLorenz::to_json`].
pub const LEARNED_FORMAT: &str = "tiltlab-learned-lorenz";

/// Wraps a network with or without ψ = sin t inputs, by its ψ-input count.
fn with_psi<N, T>(
    reference_inputs: usize,
    plain: impl FnOnce(N) -> Result<T, ContractionError>,
    reference: impl FnOnce(N) -> Result<T, ContractionError>,
    net: N,
) -> Result<T, FormatError> {
    let r = if reference_inputs == 0 {
        plain(net)
    } else {
        reference(net)
    };
    r.map_err(|e| FormatError::Inconsistent(e.to_string()))
}
