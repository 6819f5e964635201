//! Finite-difference checks of the hand-written network derivatives: the JVPs, the reverse
//! pass, the metric loss (5.53) gradient (network and learnable constants) and the controller
//! loss (5.54) gradient, on tiny networks.

use nalgebra::{DMatrix, SVector, Vector3};
use tiltlab_contraction::certificate::{Samples, assumption_5_2_1, killing, positive_definiteness};
use tiltlab_contraction::lorenz::{Lorenz, LorenzMetric, psi_sin};
use tiltlab_contraction::metric::{ContractionMetric, FeedbackPotential, OutputPotential};
use tiltlab_contraction::nn::{
    Activation, Condition, Constants, MetricGradient, MetricNetwork, MetricSample, Mlp,
    NeuralMetric, NeuralPotential, Parametrisation, PotentialInput, PotentialNetwork,
    PotentialSample, metric_loss, potential_loss,
};
use tiltlab_sim::rng::{Purpose, Stream};

/// max |a − b| / max |b| over the vectors.
fn rel_err(analytic: &[f64], fd: &[f64]) -> f64 {
    let scale = fd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = analytic
        .iter()
        .zip(fd)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    diff / scale
}

fn random_vec(rng: &mut Stream, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| s * rng.normal()).collect()
}

#[test]
fn nn_mlp_jvp_matches_central_differences() {
    let mut rng = Stream::new(1, 0, Purpose::Other(900));
    let mlp = Mlp::new(&[3, 7, 5, 4], Activation::Tanh, &mut rng).expect("mlp");
    let x = random_vec(&mut rng, 3, 1.0);
    let v = random_vec(&mut rng, 3, 1.0);
    let (_, tang) = mlp.eval_jvp(&x, &[&v]).expect("jvp");
    let h = 1e-5;
    let xp: Vec<f64> = x.iter().zip(&v).map(|(a, b)| a + h * b).collect();
    let xm: Vec<f64> = x.iter().zip(&v).map(|(a, b)| a - h * b).collect();
    let (op, om) = (mlp.eval(&xp).expect("eval"), mlp.eval(&xm).expect("eval"));
    let fd: Vec<f64> = op
        .iter()
        .zip(&om)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect();
    let err = rel_err(&tang[0], &fd);
    eprintln!("JVP vs central difference: relative error {err:.2e}");
    assert!(err < 1e-8, "JVP error {err}");
}

#[test]
fn nn_mlp_backward_matches_central_differences() {
    let mut rng = Stream::new(2, 0, Purpose::Other(900));
    // 8→7 runs the strided `gemm` route of the reverse pass, 3→8 and 7→2 the thin-layer one.
    let mut mlp = Mlp::new(&[3, 8, 7, 2], Activation::Tanh, &mut rng).expect("mlp");
    mlp.set_input_normalisation(vec![0.5, -0.2, 1.0], vec![2.0, 1.5, 0.7])
        .expect("normalisation");
    let batch = 4;
    let streams = 3; // primal + 2 tangents
    let inputs = DMatrix::from_fn(3, streams * batch, |_, _| rng.normal());
    let cot = DMatrix::from_fn(2, streams * batch, |_, _| rng.normal());
    let value = |m: &Mlp| -> f64 {
        let tape = m.forward(&inputs, batch).expect("forward");
        tape.output().dot(&cot)
    };
    let tape = mlp.forward(&inputs, batch).expect("forward");
    let mut grad = vec![0.0; mlp.num_params()];
    mlp.backward(&tape, &cot, &mut grad).expect("backward");
    let h = 1e-6;
    let fd: Vec<f64> = (0..mlp.num_params())
        .map(|i| {
            let mut p = mlp.clone();
            p.params_mut()[i] += h;
            let up = value(&p);
            p.params_mut()[i] -= 2.0 * h;
            (up - value(&p)) / (2.0 * h)
        })
        .collect();
    let err = rel_err(&grad, &fd);
    eprintln!("MLP reverse pass (primal + 2 tangents) vs central differences: {err:.2e}");
    assert!(err < 1e-7, "backward error {err}");
    // A selected tape back-propagates the selected columns only.
    let rows = [2usize, 0];
    let sub = tape.select(&rows).expect("select");
    let sub_cot = DMatrix::from_fn(2, streams * rows.len(), |r, c| {
        cot[(r, (c / rows.len()) * batch + rows[c % rows.len()])]
    });
    let mut g_sub = vec![0.0; mlp.num_params()];
    mlp.backward(&sub, &sub_cot, &mut g_sub).expect("backward");
    let mut masked = cot.clone();
    for c in 0..streams * batch {
        if !rows.contains(&(c % batch)) {
            masked.column_mut(c).fill(0.0);
        }
    }
    let mut g_full = vec![0.0; mlp.num_params()];
    mlp.backward(&tape, &masked, &mut g_full).expect("backward");
    assert!(rel_err(&g_sub, &g_full) < 1e-12);
}

fn lorenz_samples(n: usize, seed: u64) -> Vec<MetricSample<3, 1>> {
    let lorenz = Lorenz::thesis();
    let mut rng = Stream::new(seed, 0, Purpose::Other(901));
    (0..n)
        .map(|_| {
            let x = Vector3::new(
                5.0 * rng.normal(),
                5.0 * rng.normal(),
                20.0 + 5.0 * rng.normal(),
            );
            let t = 6.0 * rng.uniform();
            MetricSample::new(&lorenz, &psi_sin, x, t)
        })
        .collect()
}

fn tiny_metric(
    param: Parametrisation,
    condition: Condition,
    reference: usize,
    constants: Constants,
) -> MetricNetwork {
    let mut rng = Stream::new(3, 0, Purpose::Other(902));
    let mut net = MetricNetwork::new(3, reference, &[6, 5], param, condition, constants, &mut rng)
        .expect("network");
    let mut offset = vec![0.0, 0.0, 20.0];
    let mut scale = vec![5.0, 5.0, 5.0];
    offset.extend(std::iter::repeat_n(0.0, reference));
    scale.extend(std::iter::repeat_n(1.0, reference));
    net.mlp_mut()
        .set_input_normalisation(offset, scale)
        .expect("normalisation");
    net
}

/// Gradient of (5.53) against central differences of the loss in every parameter.
fn check_metric_gradient(param: Parametrisation, condition: Condition, reference: usize) -> f64 {
    // Small ε and a large p̲ make every one of the four terms active.
    let constants = Constants::new(3.0, 0.4, 0.002, 2.0).expect("constants");
    let net = tiny_metric(param, condition, reference, constants);
    let samples = lorenz_samples(24, 5);
    let weights = [1.0, 10.0, 10.0, 20.0];
    let mut grad = MetricGradient::zeros(&net);
    let l = metric_loss(&net, &samples, &weights, Some(&mut grad)).expect("loss");
    assert!(
        l.mu.iter().all(|m| *m > 0.0),
        "all four terms active: {:?}",
        l.mu
    );
    let value = |n: &MetricNetwork| metric_loss(n, &samples, &weights, None).expect("loss");
    let h = 1e-6;
    let mut fd = Vec::new();
    for i in 0..net.mlp().num_params() {
        let mut p = net.clone();
        p.mlp_mut().params_mut()[i] += h;
        let up = value(&p);
        p.mlp_mut().params_mut()[i] -= 2.0 * h;
        let down = value(&p);
        assert_eq!(
            up.worst, l.worst,
            "argmax must not switch under the perturbation"
        );
        assert_eq!(
            down.worst, l.worst,
            "argmax must not switch under the perturbation"
        );
        fd.push((up.loss - down.loss) / (2.0 * h));
    }
    let mut fdc = Vec::new();
    for i in 0..4 {
        let mut p = net.clone();
        p.constants_mut().raw_mut()[i] += h;
        let up = value(&p).loss;
        p.constants_mut().raw_mut()[i] -= 2.0 * h;
        fdc.push((up - value(&p).loss) / (2.0 * h));
    }
    let err_net = rel_err(&grad.network, &fd);
    let err_const = rel_err(&grad.constants, &fdc);
    eprintln!(
        "metric loss gradient {param:?}, {condition:?}, ψ inputs {reference}: network {err_net:.2e}, constants {err_const:.2e} (loss {:.4}, μ = {:?})",
        l.loss, l.mu
    );
    err_net.max(err_const)
}

#[test]
fn nn_metric_loss_gradient_matches_central_differences() {
    let mut worst = 0.0f64;
    for param in [
        Parametrisation::Factor { floor: 1e-3 },
        Parametrisation::Direct,
    ] {
        for condition in [Condition::TwoLambdaP, Condition::QIdentity] {
            for reference in [0, 1] {
                worst = worst.max(check_metric_gradient(param, condition, reference));
            }
        }
    }
    assert!(worst < 1e-6, "worst relative gradient error {worst}");
}

#[test]
fn nn_neural_metric_partials_and_training_matrices_match_the_certificate() {
    let constants = Constants::new(3.0, 0.4, 0.02, 0.5).expect("constants");
    let lorenz = Lorenz::thesis();
    for reference in [0usize, 1] {
        let net = tiny_metric(
            Parametrisation::default(),
            Condition::TwoLambdaP,
            reference,
            constants,
        );
        let metric: NeuralMetric<3, 1> = if reference == 1 {
            NeuralMetric::with_reference(net.clone(), psi_sin).expect("metric")
        } else {
            NeuralMetric::new(net.clone()).expect("metric")
        };
        let x = Vector3::new(1.3, -2.0, 18.0);
        let t = 0.7;
        let exact = metric.partials(&x, t);
        let fd = metric.partials_fd(&x, t, 1e-5).expect("fd");
        let err = (0..3)
            .map(|k| (exact[k] - fd[k]).amax())
            .fold(0.0, f64::max)
            / fd.iter().map(|m| m.amax()).fold(0.0, f64::max);
        eprintln!("∂P/∂x (JVP) vs central differences, ψ inputs {reference}: {err:.2e}");
        assert!(err < 1e-7, "partials error {err}");
        if reference == 1 {
            let dt = metric.time_partial(&x, t);
            let h = 1e-5;
            let fdt = (metric.metric(&x, t + h) - metric.metric(&x, t - h)) / (2.0 * h);
            let e = (dt - fdt).amax() / fdt.amax();
            eprintln!("∂P/∂t = (∂P/∂ψ)ψ̇ vs central difference: {e:.2e}");
            assert!(e < 1e-7);
        }
        // The training matrices are the certificate's: margins = −μ on the same points.
        let samples = lorenz_samples(40, 11);
        let weights = [1.0; 4];
        let l = metric_loss(&net, &samples, &weights, None).expect("loss");
        let points =
            Samples::from_points(samples.iter().map(|s| (s.x, s.t)).collect()).expect("samples");
        let c = net.constants();
        let a = assumption_5_2_1(&lorenz, &metric, &psi_sin, &points, c.rho(), c.lambda());
        let k = killing(&lorenz, &metric, &points, c.epsilon());
        let pd = positive_definiteness(&metric, &points, c.p_lower());
        let tol = 1e-9 * (1.0 + l.mu[0].abs());
        assert!(
            (a.margin + l.mu[0]).abs() < tol,
            "{} vs {}",
            a.margin,
            -l.mu[0]
        );
        // certificate::killing builds L_gP with crate::metric::lie_derivative, which adds
        // ∂P/∂t; the Killing condition (5.15)/(5.52b,c) (and the loss) has no ∂P/∂t term, so
        // the two agree only for a metric without ψ(t) inputs.
        if reference == 0 {
            assert!((k.margin + l.mu[1].max(l.mu[2])).abs() < 1e-9);
        } else {
            eprintln!(
                "Killing margin with ψ input: certificate {:.6} (includes ∂P/∂t), loss {:.6}",
                k.margin,
                -l.mu[1].max(l.mu[2])
            );
        }
        assert!((pd.margin + l.mu[3]).abs() < 1e-12);
    }
}

#[test]
fn nn_potential_loss_gradient_matches_central_differences() {
    let lorenz = Lorenz::thesis();
    let target = LorenzMetric::thesis_choice();
    let mut rng = Stream::new(4, 0, Purpose::Other(903));
    let points: Vec<(Vector3<f64>, f64)> = (0..20)
        .map(|_| {
            (
                Vector3::new(3.0 * rng.normal(), 3.0 * rng.normal(), 3.0 * rng.normal()),
                rng.uniform(),
            )
        })
        .collect();
    // State feedback (5.16), with ψ input.
    let state: Vec<PotentialSample<3, 3, 1>> = points
        .iter()
        .map(|(x, t)| PotentialSample::state(&lorenz, &target, &psi_sin, *x, *t))
        .collect();
    let net =
        PotentialNetwork::new(PotentialInput::State, 3, 1, 1, &[6, 5], &mut rng).expect("net");
    let err_state = check_potential(&net, &state);
    // Output feedback (5.38), y = x₁.
    let output: Vec<PotentialSample<1, 3, 1>> = points
        .iter()
        .map(|(x, t)| PotentialSample::output(&lorenz, &target, &psi_sin, *x, *t))
        .collect();
    let net_y =
        PotentialNetwork::new(PotentialInput::Output, 1, 1, 0, &[6, 5], &mut rng).expect("net");
    let err_output = check_potential(&net_y, &output);
    eprintln!("controller loss gradient: state {err_state:.2e}, output {err_output:.2e}");
    assert!(err_state < 1e-6 && err_output < 1e-6);
    // The potential's Jacobian by JVPs against central differences.
    let pot = NeuralPotential::<3, 1>::with_reference(net, psi_sin).expect("potential");
    let x = Vector3::new(0.3, -1.1, 2.0);
    let g = FeedbackPotential::gradient(&pot, &x, 0.4);
    let h = 1e-5;
    let fd = nalgebra::SMatrix::<f64, 1, 3>::from_fn(|_, k| {
        let mut xp = x;
        let mut xm = x;
        xp[k] += h;
        xm[k] -= h;
        (FeedbackPotential::potential(&pot, &xp, 0.4)[0]
            - FeedbackPotential::potential(&pot, &xm, 0.4)[0])
            / (2.0 * h)
    });
    assert!((g - fd).amax() < 1e-8 * fd.amax().max(1.0));
    let pot_y = NeuralPotential::<1, 1>::new(net_y).expect("potential");
    let y = SVector::<f64, 1>::new(0.8);
    let gy = OutputPotential::gradient(&pot_y, &y, 0.0)[0];
    let fdy = (OutputPotential::potential(&pot_y, &SVector::<f64, 1>::new(0.8 + h), 0.0)[0]
        - OutputPotential::potential(&pot_y, &SVector::<f64, 1>::new(0.8 - h), 0.0)[0])
        / (2.0 * h);
    assert!((gy - fdy).abs() < 1e-8);
}

fn check_potential<const IN: usize>(
    net: &PotentialNetwork,
    samples: &[PotentialSample<IN, 3, 1>],
) -> f64 {
    let mut grad = Vec::new();
    potential_loss(net, samples, Some(&mut grad)).expect("loss");
    let h = 1e-6;
    let fd: Vec<f64> = (0..net.mlp().num_params())
        .map(|i| {
            let mut p = net.clone();
            p.mlp_mut().params_mut()[i] += h;
            let up = potential_loss(&p, samples, None).expect("loss");
            p.mlp_mut().params_mut()[i] -= 2.0 * h;
            (up - potential_loss(&p, samples, None).expect("loss")) / (2.0 * h)
        })
        .collect();
    rel_err(&grad, &fd)
}
