//! One training step of the §5.4.4 networks, for comparison with PyTorch/JAX on CPU.
//!
//! Run: `cargo bench -p tiltlab-contraction --bench nn -- --warm-up-time 1 --measurement-time 5`
//! (matrix products use `MATMUL_NUM_THREADS` threads, default the physical core count, ≤ 4;
//! element-wise and per-sample work uses rayon, `RAYON_NUM_THREADS`).
//!
//! # Problem (all f64)
//!
//! Lorenz system (5.34), σ = 10, ρ_L = 28, β = 8/3, g(x) = (1, 2 + sin x₁, 0)ᵀ, ψ(t) = sin t.
//! Batch B = 1024 points, x ~ N(0, 10² I₃), t ~ U[0, 2π), drawn once (`Stream(0, 0, Other(0x4E4E_0001))`).
//!
//! # Metric network (`metric_step/3x256`)
//!
//! ```text
//! h0 = x / 10                                        (input normalisation, fixed)
//! h1 = tanh(W1 h0 + b1)    W1: 256×3                 (PyTorch: nn.Linear(3, 256), nn.Tanh())
//! h2 = tanh(W2 h1 + b2)    W2: 256×256
//! h3 = tanh(W3 h2 + b3)    W3: 256×256
//! o  = W4 h3 + b4          W4: 6×256                 (linear output)
//! U  = [[sp(o1), o2, o3], [0, sp(o4), o5], [0, 0, sp(o6)]],   sp = softplus
//! P  = UᵀU + 1e-3·I
//! ```
//!
//! Per sample, with φ = f(x) + g(x) sin t, Dφ = ∂f/∂x + sin t · ∂g/∂x (∂g/∂x = cos x₁ e₂e₁ᵀ),
//! ∂_v P the JVP of P along v (torch.func.jvp of the network and the map o ↦ P):
//!
//! ```text
//! W1 = ∂_φP + DφᵀP + P Dφ − ρ P g gᵀ P + 2λ P,   ρ = 30, λ = 0.25
//! W2 = ∂_gP + DgᵀP + P Dg − ε I,  W3 = −(∂_gP + DgᵀP + P Dg) − ε I,   ε = 0.5
//! W4 = −P + p̲ I,   p̲ = 0.01
//! μ_i = max over the batch of λ_max(W_i)    (torch.linalg.eigvalsh(...)[..., -1].max())
//! L = 1·ln(1+relu(μ1)) + 10·ln(1+relu(μ2)) + 10·ln(1+relu(μ3)) + 20·ln(1+relu(μ4))
//! ```
//!
//! where ρ, λ, ε, p̲ are learnable (value = |raw| + 1e-3), then one Adam step (lr 1e-3,
//! β = (0.9, 0.999), ε = 1e-8) on the 134 150 network parameters and, separately, the 4
//! constants. The forward pass carries 2 tangents (φ and g) besides the primal, i.e. each
//! hidden layer is a 256×256 by 256×3072 product. Because of the batch max only the ≤ 4
//! samples attaining the μ_i receive gradient, and the reverse pass here runs on those
//! alone; PyTorch's autograd runs its backward over the whole batch. `mlp_dense/3x256`
//! times exactly that dense forward-with-2-tangents plus full reverse pass (random output
//! cotangents), the cost a generic autodiff implementation pays.
//!
//! # Controller network (`potential_step/3x256`)
//!
//! Same MLP shape 3→256→256→256→1 (tanh), input x/10, the Jacobian ∂u/∂x, target gᵀP(x)
//! of the analytic Lorenz metric, loss MSE(∂u/∂x, gᵀP) = mean over the 3B entries, its full
//! gradient, one AdamW step (lr 1e-3, weight decay 0.01). The Jacobian of the scalar u comes
//! from one reverse stream (`Mlp::input_jacobian`) and the gradient from differentiating that
//! sweep (forward-over-reverse), about half the products of three forward tangents
//! (torch.func.jacrev inside the loss, or jax.jacfwd: same function).
//!
//! `metric_step/4x1024` is the thesis's size (§5.4.5: 4 hidden layers of 1024).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, Vector3};
use std::hint::black_box;
use tiltlab_contraction::lorenz::{Lorenz, LorenzMetric, psi_sin};
use tiltlab_contraction::nn::{
    Adam, AdamConfig, Condition, Constants, METRIC_DATA, METRIC_INIT, MetricGradient,
    MetricNetwork, MetricSample, Parametrisation, PotentialInput, PotentialNetwork,
    PotentialSample, metric_loss, potential_loss,
};
use tiltlab_sim::rng::Stream;

const BATCH: usize = 1024;
const WEIGHTS: [f64; 4] = [1.0, 10.0, 10.0, 20.0];

fn points() -> Vec<(Vector3<f64>, f64)> {
    let mut rng = Stream::new(0, 0, METRIC_DATA);
    (0..BATCH)
        .map(|_| {
            let x = Vector3::new(
                10.0 * rng.normal(),
                10.0 * rng.normal(),
                10.0 * rng.normal(),
            );
            (x, std::f64::consts::TAU * rng.uniform())
        })
        .collect()
}

fn metric_net(hidden: &[usize]) -> MetricNetwork {
    let mut rng = Stream::new(0, 0, METRIC_INIT);
    let mut net = MetricNetwork::new(
        3,
        0,
        hidden,
        Parametrisation::Factor { floor: 1e-3 },
        Condition::TwoLambdaP,
        Constants::default(),
        &mut rng,
    )
    .expect("network");
    net.mlp_mut()
        .set_input_normalisation(vec![0.0; 3], vec![10.0; 3])
        .expect("normalisation");
    net
}

fn metric_step(c: &mut Criterion, name: &str, hidden: &[usize], samples_n: usize) {
    let lorenz = Lorenz::thesis();
    let samples: Vec<MetricSample<3, 1>> = points()
        .into_iter()
        .map(|(x, t)| MetricSample::new(&lorenz, &psi_sin, x, t))
        .collect();
    let mut net = metric_net(hidden);
    let mut adam = Adam::new(net.mlp().num_params(), AdamConfig::default()).expect("adam");
    let mut adam_c = Adam::new(4, AdamConfig::default()).expect("adam");
    let mut grad = MetricGradient::zeros(&net);
    let mut group = c.benchmark_group(name);
    group.sample_size(samples_n);
    group.bench_function("b1024", |b| {
        b.iter(|| {
            let l = metric_loss(&net, &samples, &WEIGHTS, Some(&mut grad)).expect("loss");
            adam.step(net.mlp_mut().params_mut(), &grad.network, 1e-3)
                .expect("step");
            adam_c
                .step(net.constants_mut().raw_mut(), &grad.constants, 1e-3)
                .expect("step");
            black_box(l.loss)
        })
    });
    group.bench_function("b1024_loss_only", |b| {
        b.iter(|| {
            black_box(
                metric_loss(&net, &samples, &WEIGHTS, None)
                    .expect("loss")
                    .loss,
            )
        })
    });
    group.finish();
}

fn bench_metric(c: &mut Criterion) {
    metric_step(c, "metric_step/3x256", &[256, 256, 256], 20);
}

fn bench_metric_thesis(c: &mut Criterion) {
    metric_step(c, "metric_step/4x1024", &[1024; 4], 10);
}

fn bench_dense(c: &mut Criterion) {
    let net = metric_net(&[256, 256, 256]);
    let mlp = net.mlp();
    let mut rng = Stream::new(1, 0, METRIC_DATA);
    let inputs = DMatrix::from_fn(3, 3 * BATCH, |_, _| 10.0 * rng.normal());
    let cot = DMatrix::from_fn(6, 3 * BATCH, |_, _| rng.normal());
    let mut grad = vec![0.0; mlp.num_params()];
    let mut group = c.benchmark_group("mlp_dense/3x256");
    group.sample_size(20);
    group.bench_function("b1024_k2_forward_backward", |b| {
        b.iter(|| {
            let tape = mlp.forward(&inputs, BATCH).expect("forward");
            grad.fill(0.0);
            mlp.backward(&tape, &cot, &mut grad).expect("backward");
            black_box(grad[0])
        })
    });
    group.finish();
}

fn bench_potential(c: &mut Criterion) {
    let lorenz = Lorenz::thesis();
    let target = LorenzMetric::thesis_choice();
    let samples: Vec<PotentialSample<3, 3, 1>> = points()
        .into_iter()
        .map(|(x, t)| PotentialSample::state(&lorenz, &target, &psi_sin, x, t))
        .collect();
    let mut rng = Stream::new(0, 0, METRIC_INIT);
    let mut net = PotentialNetwork::new(PotentialInput::State, 3, 1, 0, &[256, 256, 256], &mut rng)
        .expect("network");
    net.mlp_mut()
        .set_input_normalisation(vec![0.0; 3], vec![10.0; 3])
        .expect("normalisation");
    let mut adam = Adam::new(net.mlp().num_params(), AdamConfig::adamw()).expect("adam");
    let mut grad = Vec::new();
    let mut group = c.benchmark_group("potential_step/3x256");
    group.sample_size(20);
    group.bench_function("b1024", |b| {
        b.iter(|| {
            let l = potential_loss(&net, &samples, Some(&mut grad)).expect("loss");
            adam.step(net.mlp_mut().params_mut(), &grad, 1e-3)
                .expect("step");
            black_box(l)
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_metric,
    bench_dense,
    bench_potential,
    bench_metric_thesis
);
criterion_main!(benches);
