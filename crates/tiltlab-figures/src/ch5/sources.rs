//! Where the Chapter 5 figures' metric and potentials come from: the experiment (full or quick),
//! the analytic metric or the learned networks (trained once per run, shared through the run's
//! store), and the closed-loop runs of either.

use crate::FigureError;
use crate::figure::Context;
use crate::figure::sig3;
use std::sync::{Arc, Mutex};
use tiltlab_contraction::ContractionError;
use tiltlab_contraction::certificate::metric_bounds;
use tiltlab_contraction::controllers::ClosedLoopRun;
use tiltlab_contraction::lorenz::LorenzExperiment;
use tiltlab_contraction::lorenz::LorenzRegressor;
use tiltlab_contraction::lorenz::learned::{
    LearnedLorenz, LearnedLorenzConfig, Stage, train_lorenz,
};

/// Number of initial conditions in quick mode.
const QUICK_RUNS: usize = 3;

/// Noise-free horizon in quick mode.
const QUICK_T_END: f64 = 5.0;

/// Noisy horizon in quick mode.
const QUICK_T_END_NOISY: f64 = 3.0;

/// The experiment of [`LorenzExperiment::thesis_choice`]; quick mode keeps the first
/// [`QUICK_RUNS`] initial states and shortens the horizons to [`QUICK_T_END`] /
/// [`QUICK_T_END_NOISY`].
pub(crate) fn experiment(ctx: &Context<'_>) -> LorenzExperiment {
    let mut ex = LorenzExperiment::thesis_choice();
    if ctx.quick {
        ex.x0.truncate(QUICK_RUNS);
        ex.t_end = QUICK_T_END;
        ex.t_end_noisy = QUICK_T_END_NOISY;
    }
    ex
}

/// √(p̄/p̲) of the analytic metric: the overshoot factor of (5.33)/(5.40).
pub(crate) fn overshoot_factor(ex: &LorenzExperiment) -> f64 {
    let (lo, hi) = ex.metric.bounds();
    (hi / lo).sqrt()
}

/// Seed of the learned networks (every training stream).
pub(crate) const NN_SEED: u64 = 3;

/// Epochs of the quick-mode networks.
const NN_QUICK_EPOCHS: usize = 10;

/// The trained networks of one configuration, with what the figures report about them.
pub(crate) struct Learned {
    /// Networks and κ.
    pub net: LearnedLorenz,
    /// "small (2×64, 50 epochs)" etc.
    pub size: String,
    /// (stage, epoch, validation loss) after every epoch.
    pub history: Vec<(Stage, usize, f64)>,
    /// Wall time of the training (s).
    pub seconds: f64,
    /// (p̲, p̄) of the learned P on the certificate grid.
    pub p_bounds: (f64, f64),
}

/// The [`Store`](crate::figure::Store) key of an artefact `what` of the Chapter 5 figures that
/// depends on the run's sizes (quick mode, thesis-size networks) and, for `learned: Some(_)`,
/// on the metric's source.
pub(crate) fn store_key(ctx: &Context<'_>, what: &str, learned: Option<bool>) -> String {
    let source = match learned {
        Some(true) => " source=learned",
        Some(false) => " source=analytic",
        None => "",
    };
    format!(
        "ch5/{what}{source} quick={} thesis_size={}",
        ctx.quick, ctx.thesis_networks
    )
}

/// The learned networks for `ctx` (quick: [`LearnedLorenzConfig::reduced`] with
/// [`NN_QUICK_EPOCHS`]; `ctx.thesis_networks`: [`LearnedLorenzConfig::thesis`]; otherwise
/// [`LearnedLorenzConfig::small`]), trained on first use in a run and shared through the run's
/// store by every learned-variant figure.
pub(crate) fn learned(ctx: &Context<'_>) -> Result<Arc<Learned>, FigureError> {
    ctx.store
        .get_or_compute(store_key(ctx, "learned networks", None), || train(ctx))
}

/// Trains the networks of [`learned`].
fn train(ctx: &Context<'_>) -> Result<Learned, FigureError> {
    let (config, size) = if ctx.thesis_networks {
        (LearnedLorenzConfig::thesis(NN_SEED), "thesis size")
    } else if ctx.quick {
        (
            LearnedLorenzConfig::reduced(NN_SEED, NN_QUICK_EPOCHS),
            "reduced (quick mode)",
        )
    } else {
        (LearnedLorenzConfig::small(NN_SEED), "small (default)")
    };
    let size = format!(
        "{size}: metric {:?}, potentials {:?} tanh, {} / {} epochs, {} points",
        config.metric.hidden,
        config.potential.hidden,
        config.metric.epochs,
        config.potential.epochs,
        config.metric.samples.count
    );
    let ex = LorenzExperiment::thesis_choice();
    let history = Mutex::new(Vec::new());
    let t0 = std::time::Instant::now();
    let net = train_lorenz(&ex, &config, &|stage, epoch, loss| {
        (ctx.progress)(&format!(
            "training the {} network, epoch {}",
            stage.name(),
            epoch + 1
        ));
        history
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push((stage, epoch, loss));
    })?;
    let seconds = t0.elapsed().as_secs_f64();
    let grid = ex.certificate_box(cert_per_axis(ctx.quick))?;
    let p_bounds = metric_bounds(&net.metric, &grid);
    Ok(Learned {
        net,
        size,
        history: history
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner),
        seconds,
        p_bounds,
    })
}

/// Where a Chapter 5 figure's metric and potentials come from.
#[derive(Clone)]
pub(crate) enum Source {
    /// The analytic metric of docs/decisions.md and its exact potentials.
    Analytic,
    /// The learned networks (§5.4.4).
    Learned(Arc<Learned>),
}

impl Source {
    /// The analytic source, or the learned one (trained on first use).
    pub(crate) fn new(ctx: &Context<'_>, learned_nets: bool) -> Result<Self, FigureError> {
        Ok(if learned_nets {
            Source::Learned(learned(ctx)?)
        } else {
            Source::Analytic
        })
    }

    /// The experiment of `ctx` with this source's ρ, λ and κ (the learned constants and
    /// κ = ρ/2 for the networks).
    pub(crate) fn experiment(&self, ctx: &Context<'_>) -> LorenzExperiment {
        let mut ex = experiment(ctx);
        if let Source::Learned(l) = self {
            let c = l.net.metric.constants();
            ex.rho = c.rho();
            ex.lambda = c.lambda();
            ex.kappa = l.net.kappa;
        }
        ex
    }

    /// √(p̄/p̲) of the metric (learned: on the certificate grid).
    pub(crate) fn overshoot(&self, ex: &LorenzExperiment) -> f64 {
        match self {
            Source::Analytic => overshoot_factor(ex),
            Source::Learned(l) => (l.p_bounds.1 / l.p_bounds.0).sqrt(),
        }
    }

    /// Whether the networks are used.
    pub(crate) fn is_learned(&self) -> bool {
        matches!(self, Source::Learned(_))
    }

    /// The figure number as shown in picture titles ("Fig 5.8", "Fig 5.8 (learned networks)").
    pub(crate) fn figure(&self, fig: &str) -> String {
        match self {
            Source::Analytic => fig.to_string(),
            Source::Learned(_) => format!("{fig} (learned networks)"),
        }
    }

    /// One sentence for the notes: what the metric and u_f are.
    pub(crate) fn describe(&self) -> String {
        match self {
            Source::Analytic => "the analytic metric P = DΦᵀP̃DΦ, P̃ = diag(1, 0.02, 0.02), with its                  exact potentials u_f(x) = x₁ and u_f(y) = y"
                .into(),
            Source::Learned(l) => {
                let c = l.net.metric.constants();
                format!(
                    "the learned networks of §5.4.4 (tiltlab_contraction::lorenz::learned): metric 𝒫(x)                      trained on (5.52)–(5.53), then u_f(x) and u_f(y), y = x₁, trained on (5.54)                      against the frozen metric; {}; data x ~ U(certificate box), seed {NN_SEED};                      learned ρ = {}, λ = {}, ε = {}, p̲ = {}, κ = ρ/2 = {}; training {} s; the                      learned certificate is fig-5-1-nn/certificate.json",
                    l.size,
                    sig3(c.rho()),
                    sig3(c.lambda()),
                    sig3(c.epsilon()),
                    sig3(c.p_lower()),
                    sig3(l.net.kappa),
                    sig3(l.seconds)
                )
            }
        }
    }

    /// The one-parameter adaptive run.
    pub(crate) fn run_adaptive_one(
        &self,
        ex: &LorenzExperiment,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 1>, ContractionError> {
        match self {
            Source::Analytic => ex.run_adaptive_one(run, sigma),
            Source::Learned(l) => l.net.run_adaptive_one(ex, run, sigma),
        }
    }

    /// The two-parameter adaptive run.
    pub(crate) fn run_adaptive_two(
        &self,
        ex: &LorenzExperiment,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 2>, ContractionError> {
        match self {
            Source::Analytic => ex.run_adaptive_two(run, sigma),
            Source::Learned(l) => l.net.run_adaptive_two(ex, run, sigma),
        }
    }

    /// The adaptive loop with adaptation off (Γ ≈ 0, θ̂ ≡ 0): the §5.3.2 baseline.
    pub(crate) fn run_baseline<const D: usize, const S: usize>(
        &self,
        ex: &LorenzExperiment,
        regressor: LorenzRegressor<D>,
        theta_true: [f64; D],
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, D>, ContractionError> {
        let mut off = ex.clone();
        off.gamma = GAMMA_OFF;
        match self {
            Source::Analytic => off.run_adaptive_with::<_, _, D, S>(
                &ex.metric, ex.metric, ex.kappa, regressor, theta_true, run, 0.0,
            ),
            Source::Learned(l) => off.run_adaptive_with::<_, _, D, S>(
                &l.net.metric,
                l.net.feedback.clone(),
                l.net.kappa,
                regressor,
                theta_true,
                run,
                0.0,
            ),
        }
    }

    /// The noise-free or noisy output-feedback run.
    pub(crate) fn run_output_feedback(
        &self,
        ex: &LorenzExperiment,
        run: usize,
        noisy: bool,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        match (self, noisy) {
            (Source::Analytic, false) => ex.run_output_feedback(run),
            (Source::Analytic, true) => ex.run_output_feedback_noisy(run),
            (Source::Learned(l), false) => l.net.run_output_feedback(ex, run),
            (Source::Learned(l), true) => l.net.run_output_feedback_noisy(ex, run),
        }
    }
}

/// Γ of the non-adaptive baseline: θ̂ stays at 0 to round-off (≈ 1e-297).
pub(crate) const GAMMA_OFF: f64 = 1e-300;

/// Certificate grid points per axis (full / quick).
const CERT_PER_AXIS: (usize, usize) = (31, 11);

/// Certificate grid points per axis.
pub(crate) fn cert_per_axis(quick: bool) -> usize {
    if quick {
        CERT_PER_AXIS.1
    } else {
        CERT_PER_AXIS.0
    }
}
