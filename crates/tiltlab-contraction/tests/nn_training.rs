//! Training runs: a tiny metric network on a stable linear system reaches exactly zero loss
//! and certifies on fresh samples; a small Lorenz run is deterministic by seed (its margins are
//! reported, not asserted).

use std::cell::RefCell;

use nalgebra::{Matrix2, SMatrix, SVector, Vector1, Vector2, Vector3};
use tiltlab_contraction::certificate::{
    CertificateOptions, Samples, certify, integrability, metric_bounds, output_integrability,
};
use tiltlab_contraction::lorenz::{Lorenz, LorenzMetric, psi_sin};
use tiltlab_contraction::metric::ContractionMetric;
use tiltlab_contraction::nn::{
    Constants, ConstantsTraining, MetricTrainingConfig, PotentialTrainingConfig, SampleConfig,
    StateDistribution, train_feedback_potential, train_metric, train_output_potential,
};
use tiltlab_contraction::system::ControlAffine;

/// ẋ = A x + B u with A = [[−1, 2], [0, −3]], B = (0, 1)ᵀ, y = x₁: stable, so P = I is a
/// contraction metric (A + Aᵀ ≺ 0) and g = B is a constant, hence Killing, field for any
/// constant P.
struct Linear;

const A: [[f64; 2]; 2] = [[-1.0, 2.0], [0.0, -3.0]];

impl ControlAffine<2, 1, 1> for Linear {
    fn drift(&self, x: &Vector2<f64>, _t: f64) -> Vector2<f64> {
        Matrix2::new(A[0][0], A[0][1], A[1][0], A[1][1]) * x
    }
    fn input_matrix(&self, _x: &Vector2<f64>, _t: f64) -> SMatrix<f64, 2, 1> {
        SMatrix::<f64, 2, 1>::new(0.0, 1.0)
    }
    fn output(&self, x: &Vector2<f64>) -> Vector1<f64> {
        Vector1::new(x[0])
    }
    fn drift_jacobian(&self, _x: &Vector2<f64>, _t: f64) -> Matrix2<f64> {
        Matrix2::new(A[0][0], A[0][1], A[1][0], A[1][1])
    }
    fn input_jacobians(&self, _x: &Vector2<f64>, _t: f64) -> [Matrix2<f64>; 1] {
        [Matrix2::zeros()]
    }
    fn output_jacobian(&self, _x: &Vector2<f64>) -> SMatrix<f64, 1, 2> {
        SMatrix::<f64, 1, 2>::new(1.0, 0.0)
    }
}

fn psi_zero(_t: f64) -> SVector<f64, 1> {
    SVector::<f64, 1>::zeros()
}

fn linear_config() -> MetricTrainingConfig {
    MetricTrainingConfig {
        hidden: vec![8, 8],
        initial: Constants::new(1.0, 0.25, 0.1, 0.05).expect("constants"),
        constants: ConstantsTraining::Fixed,
        samples: SampleConfig {
            states: StateDistribution::Uniform {
                lo: vec![-2.0],
                hi: vec![2.0],
            },
            time: [0.0, 1.0],
            count: 1000,
            validation_fraction: 0.2,
        },
        batch_size: 100,
        epochs: 20,
        learning_rate: 1e-2,
        seed: 7,
        ..MetricTrainingConfig::default()
    }
}

#[test]
fn nn_tiny_network_on_a_stable_linear_system_reaches_zero_loss_and_certifies() {
    let losses = RefCell::new(Vec::new());
    let progress = |epoch: usize, loss: f64| losses.borrow_mut().push((epoch, loss));
    let run = train_metric(&Linear, psi_zero, &linear_config(), &progress).expect("training");
    let losses = losses.into_inner();
    eprintln!("linear system: validation loss per epoch {losses:?}");
    eprintln!(
        "returned epoch {:?}: training loss {} (μ = {:?}), validation loss {}",
        run.epoch, run.training.loss, run.training.mu, run.validation.loss
    );
    assert_eq!(losses.len(), 20);
    assert_eq!(run.training.loss, 0.0, "training loss must be exactly 0");
    assert_eq!(
        run.validation.loss, 0.0,
        "validation loss must be exactly 0"
    );
    // Fresh samples: a 41×41 grid over the training box at three times.
    let fresh = Samples::grid([-2.0, -2.0], [2.0, 2.0], [41, 41], &[0.0, 0.5, 1.0]).expect("grid");
    let report = run.metric.certificate(&Linear, &psi_zero, &fresh);
    for c in &report.checks {
        eprintln!("  fresh grid: {} margin {:+.4e}", c.name, c.margin);
    }
    assert!(
        report.checks.iter().all(|c| c.margin > 0.0),
        "certificate on fresh samples"
    );

    // Controller network (5.54) against the frozen metric, then the full report (5.16).
    let pconfig = PotentialTrainingConfig {
        hidden: vec![8, 8],
        samples: linear_config().samples,
        batch_size: 100,
        epochs: 20,
        learning_rate: 1e-2,
        seed: 7,
        ..PotentialTrainingConfig::default()
    };
    let pot = train_feedback_potential(&Linear, &run.metric, psi_zero, &pconfig, &|_, _| {})
        .expect("controller training");
    let (p_lo, p_hi) = metric_bounds(&run.metric, &fresh);
    let c = run.metric.constants();
    let resid = integrability(&Linear, &run.metric, &pot.potential, &fresh, 0.0);
    eprintln!(
        "controller: validation MSE {:.3e} → {:.3e} (training {:.3e}), max ‖∂u_f/∂x − gᵀP‖ on the grid {:.3e}, P ∈ [{p_lo:.4}, {p_hi:.4}]",
        pot.initial_validation, pot.validation, pot.training, -resid.margin
    );
    let options = CertificateOptions {
        rho: c.rho(),
        lambda: c.lambda(),
        p_lower: c.p_lower(),
        p_upper: p_hi * 1.01,
        killing_tolerance: c.epsilon(),
        integrability_tolerance: 0.05 * p_hi,
    };
    let full = certify(
        &Linear,
        &run.metric,
        &pot.potential,
        &psi_zero,
        &fresh,
        &options,
    );
    for ch in &full.checks {
        eprintln!("  certify: {} margin {:+.4e}", ch.name, ch.margin);
    }
    // gᵀP is a gradient field only if P is, row by row, curl-free; the learned P is Killing
    // to within ε but not exactly integrable, so (5.16) keeps a residual δ (Thm 5.4.2's
    // setting). What is asserted: the MSE dropped tenfold and the closed loop (5.9)/(5.28d)
    // with the learned controller at κ = ρ/2 contracts on the fresh grid.
    assert!(
        pot.validation < 0.1 * pot.initial_validation,
        "controller MSE did not drop"
    );
    for ch in &full.checks {
        if !ch.name.starts_with("integrability") {
            assert!(ch.holds, "{} fails on the fresh grid", ch.name);
        }
    }
}

fn lorenz_config(seed: u64) -> MetricTrainingConfig {
    MetricTrainingConfig {
        hidden: vec![32, 32],
        samples: SampleConfig {
            count: 3000,
            ..SampleConfig::default()
        },
        batch_size: 128,
        epochs: 8,
        learning_rate: 3e-3,
        seed,
        ..MetricTrainingConfig::default()
    }
}

#[test]
fn nn_small_lorenz_run_is_deterministic_by_seed() {
    let lorenz = Lorenz::thesis();
    let config = lorenz_config(11);
    let a = train_metric(&lorenz, psi_sin, &config, &|_, _| {}).expect("run a");
    let b = train_metric(&lorenz, psi_sin, &config, &|_, _| {}).expect("run b");
    let (na, nb) = (a.metric.network(), b.metric.network());
    assert!(
        na.mlp()
            .params()
            .iter()
            .zip(nb.mlp().params())
            .all(|(x, y)| x.to_bits() == y.to_bits()),
        "same seed, same weights bit for bit"
    );
    assert_eq!(
        na.constants().raw().map(f64::to_bits),
        nb.constants().raw().map(f64::to_bits)
    );
    let hash = na
        .mlp()
        .params()
        .iter()
        .fold(0u64, |h, v| h.rotate_left(7) ^ v.to_bits());
    eprintln!("Lorenz 2×32 seed 11: parameter hash {hash:016x}");
    let other = train_metric(&lorenz, psi_sin, &lorenz_config(12), &|_, _| {}).expect("run c");
    assert_ne!(other.metric.network().mlp().params(), na.mlp().params());

    for e in &a.history {
        eprintln!(
            "  epoch {}: lr {:.2e}, train loss {:.4}, validation loss {:.4} (μ = {:?}), L_par steps {}, ρ {:.3} λ {:.4} ε {:.4} p̲ {:.4}",
            e.epoch,
            e.learning_rate,
            e.train_loss,
            e.validation.loss,
            e.validation.mu,
            e.constant_steps,
            e.constants.rho(),
            e.constants.lambda(),
            e.constants.epsilon(),
            e.constants.p_lower()
        );
    }
    // Honest report on fresh samples (not asserted): a 9³ grid of the attractor box.
    let fresh = Samples::grid(
        [-20.0, -25.0, 0.0],
        [20.0, 25.0, 50.0],
        [9, 9, 9],
        &[0.0, 1.5, 3.0, 4.5],
    )
    .expect("grid");
    let report = a.metric.certificate(&lorenz, &psi_sin, &fresh);
    eprintln!(
        "Lorenz returned epoch {:?}: training loss {:.4} (μ {:?}), validation loss {:.4}",
        a.epoch, a.training.loss, a.training.mu, a.validation.loss
    );
    for c in &report.checks {
        eprintln!(
            "  fresh grid: {} margin {:+.4e} at {:?}",
            c.name, c.margin, c.at
        );
    }
    // The analytic Killing metric as a yardstick on the same grid.
    let analytic = LorenzMetric::thesis_choice();
    let p = analytic.metric(&Vector3::new(1.0, 2.0, 3.0), 0.0);
    assert!(p[(0, 0)] > 0.0);
}

#[test]
fn nn_output_potential_learns_the_analytic_lorenz_potential() {
    // With P̃ = diag(1, w, w) the analytic Lorenz metric has gᵀP = e₁ᵀ (constant), so the
    // output-feedback potential of y = x₁ is exactly u_f(y) = y (5.38).
    let lorenz = Lorenz::thesis();
    let metric = LorenzMetric::thesis_choice();
    let config = PotentialTrainingConfig {
        hidden: vec![16, 16],
        samples: SampleConfig {
            count: 2000,
            ..SampleConfig::default()
        },
        epochs: 40,
        learning_rate: 1e-2,
        seed: 3,
        ..PotentialTrainingConfig::default()
    };
    let run =
        train_output_potential(&lorenz, &metric, psi_sin, &config, &|_, _| {}).expect("training");
    let grid =
        Samples::grid([-20.0, -25.0, 0.0], [20.0, 25.0, 50.0], [11, 3, 3], &[0.0]).expect("grid");
    let check = output_integrability(&lorenz, &metric, &run.potential, &grid, 0.0);
    eprintln!(
        "output potential y = x₁: validation MSE {:.3e} → {:.3e}, max |∂u_f/∂y − 1| on x₁ ∈ [−20, 20]: {:.3e} at {:?}",
        run.initial_validation, run.validation, -check.margin, check.at
    );
    assert!(run.validation < 1e-3 * run.initial_validation);
    assert!(-check.margin < 0.05);
}

/// A few full-size steps (3×256, batch 1024, Lorenz) and a hash of the weights, to compare by
/// hand across thread counts, e.g.
/// `MATMUL_NUM_THREADS=1 RAYON_NUM_THREADS=1 cargo test -p tiltlab-contraction --test nn_training -- --ignored nn_thread_count_probe --nocapture`
/// against `MATMUL_NUM_THREADS=4 RAYON_NUM_THREADS=2 …`: the hashes must agree.
#[test]
#[ignore = "manual determinism probe across thread counts"]
fn nn_thread_count_probe() {
    let lorenz = Lorenz::thesis();
    let config = MetricTrainingConfig {
        hidden: vec![256, 256, 256],
        samples: SampleConfig {
            count: 2048,
            validation_fraction: 0.5,
            ..SampleConfig::default()
        },
        batch_size: 1024,
        epochs: 3,
        seed: 5,
        ..MetricTrainingConfig::default()
    };
    let run = train_metric(&lorenz, psi_sin, &config, &|_, _| {}).expect("run");
    let hash = run
        .metric
        .network()
        .mlp()
        .params()
        .iter()
        .chain(run.metric.constants().raw().iter())
        .fold(0u64, |h, v| h.rotate_left(7) ^ v.to_bits());
    eprintln!(
        "thread probe: MATMUL_NUM_THREADS={:?} RAYON_NUM_THREADS={:?} hash {hash:016x} loss {}",
        std::env::var("MATMUL_NUM_THREADS").ok(),
        std::env::var("RAYON_NUM_THREADS").ok(),
        run.validation.loss
    );
}

/// The default (reference code Z sized) Lorenz run, reported, not asserted:
/// `cargo test --release -p tiltlab-contraction --test nn_training -- --ignored nn_lorenz_default_run_report --nocapture`.
#[test]
#[ignore = "long run for the report"]
fn nn_lorenz_default_run_report() {
    let lorenz = Lorenz::thesis();
    let config = MetricTrainingConfig::default();
    let t0 = std::time::Instant::now();
    let run = train_metric(&lorenz, psi_sin, &config, &|e, l| {
        eprintln!("  epoch {e}: validation loss {l:.5}");
    })
    .expect("run");
    eprintln!("training took {:.1} s", t0.elapsed().as_secs_f64());
    let c = run.metric.constants();
    eprintln!(
        "returned epoch {:?}: training loss {:.5} μ {:?}; validation loss {:.5} μ {:?}; ρ {:.4} λ {:.4} ε {:.4} p̲ {:.4}",
        run.epoch,
        run.training.loss,
        run.training.mu,
        run.validation.loss,
        run.validation.mu,
        c.rho(),
        c.lambda(),
        c.epsilon(),
        c.p_lower()
    );
    let steps: usize = run.history.iter().map(|e| e.constant_steps).sum();
    eprintln!("L_par batches over the run: {steps}");
    // Fresh Gaussian samples from another seed, and the attractor box grid.
    let fresh_cfg = SampleConfig {
        count: 20_000,
        validation_fraction: 0.0,
        ..SampleConfig::default()
    };
    let pts = tiltlab_contraction::nn::train::sample_points::<3>(
        &fresh_cfg,
        999,
        tiltlab_sim::rng::Purpose::Other(77),
    )
    .expect("points");
    let fresh = Samples::from_points(pts).expect("samples");
    for c in &run.metric.certificate(&lorenz, &psi_sin, &fresh).checks {
        eprintln!(
            "  fresh N(0,10²) samples: {} margin {:+.4e} at {:?}",
            c.name, c.margin, c.at
        );
    }
    let grid = Samples::grid(
        [-20.0, -25.0, 0.0],
        [20.0, 25.0, 50.0],
        [15, 15, 15],
        &[0.0, 1.5, 3.0, 4.5],
    )
    .expect("grid");
    for c in &run.metric.certificate(&lorenz, &psi_sin, &grid).checks {
        eprintln!(
            "  attractor-box grid: {} margin {:+.4e} at {:?}",
            c.name, c.margin, c.at
        );
    }
    let json = run.metric.network().to_json().expect("json");
    eprintln!("saved metric: {} bytes of JSON", json.len());
    // The controller on the learned metric, state feedback (5.16).
    let pot = train_feedback_potential(
        &lorenz,
        &run.metric,
        psi_sin,
        &PotentialTrainingConfig::default(),
        &|_, _| {},
    )
    .expect("controller");
    let resid = integrability(&lorenz, &run.metric, &pot.potential, &fresh, 0.0);
    let (p_lo, p_hi) = metric_bounds(&run.metric, &fresh);
    eprintln!(
        "controller: validation MSE {:.4e} → {:.4e}; max ‖∂u_f/∂x − gᵀP‖ on fresh samples {:.4e}; P ∈ [{p_lo:.4}, {p_hi:.4}]",
        pot.initial_validation, pot.validation, -resid.margin
    );
}
