//! The metric loss (5.52)–(5.53) of the [`MetricNetwork`] on a batch of [`MetricSample`]s,
//! and its exact gradient (`docs/decisions.md` B1/B6, docs/decisions.md).
//!
//! # Loss
//!
//! With φ = f + gψ (5.10a), L_F P = ∂P/∂t + ∂_F P + (∂F/∂x)ᵀP + P ∂F/∂x and, per sample,
//!
//! ```text
//! W₁ = L_φP − ρ P g gᵀ P + 2λ P        (5.52a)   (Condition::QIdentity: + 2λ I, the codes' "+qI", q = 2λ)
//! W₂ = L_{g_j}P − ε I                  (5.52b)   (one block per input column j)
//! W₃ = −L_{g_j}P − ε I                 (5.52c)
//! W₄ = −P + p̲ I                        (5.52d)
//! ```
//!
//! μᵢ = max over the batch (and j) of λ_max(Wᵢ) — the spectral abscissa of the symmetric Wᵢ,
//! worst case over the batch — and
//!
//! ```text
//! 𝓛_𝒫 = Σᵢ wᵢ ln(1 + ReLU(μᵢ))        (5.53) as docs/decisions.md reads it; default w = (1, 10, 10, 20) (code Z)
//! ```
//!
//! which is exactly 0 iff every condition holds (strictly or with equality) on every sample.
//! ∂P/∂t enters only through a ψ(t) network input: ∂P/∂t = (∂P/∂ψ) ψ̇(t), with ψ̇ by a central
//! difference of step 10⁻⁵·max(1, |t|) (as the crate's finite-difference defaults).
//!
//! # Gradient
//!
//! ∂_F P needs one JVP per field: the network is run with 1 + m tangents per sample (along φ
//! with ψ̇ on the ψ inputs, and along each g_j). Only the sample that attains each μᵢ receives
//! gradient, dλ_max(W)/dW = v vᵀ for the top eigenvector v (B6), so the reverse pass runs on at
//! most four samples ([`crate::nn::mlp::Tape::select`]). Per active term, with
//! c = wᵢ/(1 + μᵢ) and Ḡ = c v vᵀ, the cotangents of P and of the tangent outputs Ṗ are
//!
//! ```text
//! W₁:  Ṗ̄_φ = Ḡ,   P̄ = Dφ Ḡ + Ḡ Dφᵀ − ρ (Ḡ P g gᵀ + g gᵀ P Ḡ) + 2λ Ḡ,
//!      ∂/∂ρ = −c ‖gᵀ P v‖²,   ∂/∂λ = 2c vᵀPv (QIdentity: 2c)
//! W₂:  Ṗ̄_{g_j} = Ḡ,   P̄ = Dg_j Ḡ + Ḡ Dg_jᵀ,   ∂/∂ε = −c      (W₃: Ḡ = −c v vᵀ, v the bottom
//!                                                               eigenvector of L_{g_j}P)
//! W₄:  P̄ = −c v vᵀ (v the bottom eigenvector of P),   ∂/∂p̲ = c
//! ```
//!
//! pulled back through the output map (Factor: Ū = U(P̄ + P̄ᵀ) + Σ_k U̇_k(Ṗ̄_k + Ṗ̄_kᵀ),
//! U̇̄_k = U(Ṗ̄_k + Ṗ̄_kᵀ), upper triangle, then through the diagonal softplus:
//! ō_aa = Ū_aa sp'(o_aa) + Σ_k U̇̄_{k,aa} sp''(o_aa) ȯ_{k,aa}, ȱ_{k,aa} = U̇̄_{k,aa} sp'(o_aa))
//! and then through the MLP.

use nalgebra::{DMatrix, SMatrix, SVector};
use rayon::prelude::*;

use super::network::{
    Condition, Constants, EVAL_CHUNK, MetricNetwork, assemble, assemble_dot, pullback,
    reference_rate, triangle_len,
};
use crate::ContractionError;
use crate::metric::sym_eig;
use crate::metric::symmetric_eigenvalues;
use crate::nn::mlp::Tape;
use crate::system::{ControlAffine, reference_jacobian};

/// One training sample of the metric loss with everything the system contributes,
/// precomputed: x, t, ψ(t), ψ̇(t), φ = f + gψ, ∂φ/∂x = ∂f/∂x + Σ_j ψ_j ∂g_j/∂x, g and ∂g_j/∂x.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricSample<const N: usize, const M: usize> {
    /// x.
    pub x: SVector<f64, N>,
    /// t.
    pub t: f64,
    /// ψ(t).
    pub psi: SVector<f64, M>,
    /// ψ̇(t) (central difference, see the module docs).
    pub psi_rate: SVector<f64, M>,
    /// φ(x, t).
    pub phi: SVector<f64, N>,
    /// ∂φ/∂x.
    pub dphi: SMatrix<f64, N, N>,
    /// g(x, t).
    pub g: SMatrix<f64, N, M>,
    /// ∂g_j/∂x for each input column j.
    pub dg: [SMatrix<f64, N, N>; M],
}

impl<const N: usize, const M: usize> MetricSample<N, M> {
    /// The sample at (x, t) of `system` with reference input `psi`.
    pub fn new<S, const P: usize>(
        system: &S,
        psi: &dyn Fn(f64) -> SVector<f64, M>,
        x: SVector<f64, N>,
        t: f64,
    ) -> Self
    where
        S: ControlAffine<N, M, P> + ?Sized,
    {
        let w = psi(t);
        MetricSample {
            x,
            t,
            psi: w,
            psi_rate: reference_rate(psi, t),
            phi: system.vector_field(&x, t, &w),
            dphi: reference_jacobian(system, &x, t, &w),
            g: system.input_matrix(&x, t),
            dg: system.input_jacobians(&x, t),
        }
    }
}

/// Value of the metric loss (5.53) on a set of samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricLoss {
    /// 𝓛 = Σᵢ wᵢ ln(1 + ReLU(μᵢ)).
    pub loss: f64,
    /// μᵢ = max over the samples of λ_max(Wᵢ), i = 1..4 of (5.52a–d).
    pub mu: [f64; 4],
    /// Index of the sample attaining each μᵢ.
    pub worst: [usize; 4],
}

impl MetricLoss {
    /// The certificate margins −μᵢ: (5.14a) at the learned ρ, λ; Killing upper and lower side;
    /// p̲ I ⪯ P.
    pub fn margins(&self) -> [f64; 4] {
        self.mu.map(|m| -m)
    }
}

/// Gradient of the metric loss: the MLP parameters and the raw constants.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricGradient {
    /// ∂𝓛/∂θ for the MLP parameters ([`crate::nn::Mlp::params`] layout).
    pub network: Vec<f64>,
    /// ∂𝓛/∂raw for (ρ, λ, ε, p̲).
    pub constants: [f64; 4],
}

impl MetricGradient {
    /// Zeros sized for `network`.
    pub fn zeros(network: &MetricNetwork) -> Self {
        MetricGradient {
            network: vec![0.0; network.mlp.num_params()],
            constants: [0.0; 4],
        }
    }
}

/// Per-sample reductions of the four conditions.
#[derive(Debug, Clone, Copy)]
struct SampleEval {
    w1: f64,
    l_max: f64,
    l_max_j: usize,
    l_neg_min: f64,
    l_neg_min_j: usize,
    p_deficit: f64,
}

/// `a` is worse (larger, NaN largest) than `b`.
fn worse(a: f64, b: f64) -> bool {
    match (a.is_nan(), b.is_nan()) {
        (true, false) => true,
        (_, true) => false,
        _ => a > b,
    }
}

/// The stacked network input of a batch: primal [x, ψ], tangent along φ with ψ̇, one tangent
/// per g_j.
fn stacked_input<const N: usize, const M: usize>(
    network: &MetricNetwork,
    samples: &[MetricSample<N, M>],
) -> DMatrix<f64> {
    let r = network.reference_inputs;
    let d = N + r;
    let b = samples.len();
    let mut s = DMatrix::<f64>::zeros(d, (2 + M) * b);
    for (i, smp) in samples.iter().enumerate() {
        let mut col = s.column_mut(i);
        col.rows_mut(0, N).copy_from(&smp.x);
        if r > 0 {
            col.rows_mut(N, M).copy_from(&smp.psi);
        }
        let mut col = s.column_mut(b + i);
        col.rows_mut(0, N).copy_from(&smp.phi);
        if r > 0 {
            col.rows_mut(N, M).copy_from(&smp.psi_rate);
        }
        for j in 0..M {
            s.column_mut((2 + j) * b + i)
                .rows_mut(0, N)
                .copy_from(&smp.g.column(j));
        }
    }
    s
}

/// The per-sample matrices: P, Ṗ along φ, Ṗ along each g_j.
struct SampleMatrices<const N: usize> {
    p: SMatrix<f64, N, N>,
    pdot: Vec<SMatrix<f64, N, N>>,
}

fn sample_matrices<const N: usize>(
    network: &MetricNetwork,
    tape: &Tape,
    s: usize,
    streams: usize,
) -> (SampleMatrices<N>, Vec<f64>, Vec<Vec<f64>>) {
    let out = tape.output();
    let o: Vec<f64> = out.column(tape.column(0, s)).iter().copied().collect();
    let od: Vec<Vec<f64>> = (1..streams)
        .map(|k| out.column(tape.column(k, s)).iter().copied().collect())
        .collect();
    let param = network.parametrisation;
    let p = assemble::<N>(param, &o);
    let pdot = od.iter().map(|d| assemble_dot::<N>(param, &o, d)).collect();
    (SampleMatrices { p, pdot }, o, od)
}

fn w1_matrix<const N: usize, const M: usize>(
    network: &MetricNetwork,
    m: &SampleMatrices<N>,
    smp: &MetricSample<N, M>,
) -> SMatrix<f64, N, N> {
    let c = network.constants;
    let p = m.p;
    let pg = p * smp.g;
    let last = match network.condition {
        Condition::TwoLambdaP => p * (2.0 * c.lambda()),
        Condition::QIdentity => SMatrix::<f64, N, N>::identity() * (2.0 * c.lambda()),
    };
    m.pdot[0] + smp.dphi.transpose() * p + p * smp.dphi - pg * pg.transpose() * c.rho() + last
}

fn killing_matrix<const N: usize, const M: usize>(
    m: &SampleMatrices<N>,
    smp: &MetricSample<N, M>,
    j: usize,
) -> SMatrix<f64, N, N> {
    m.pdot[1 + j] + smp.dg[j].transpose() * m.p + m.p * smp.dg[j]
}

fn forward_batch<const N: usize, const M: usize>(
    network: &MetricNetwork,
    samples: &[MetricSample<N, M>],
) -> Result<Tape, ContractionError> {
    if network.states != N {
        return Err(ContractionError::Dimension {
            what: "metric network states",
            expected: N,
            got: network.states,
        });
    }
    if network.reference_inputs != 0 && network.reference_inputs != M {
        return Err(ContractionError::Dimension {
            what: "metric network ψ inputs (0 or m)",
            expected: M,
            got: network.reference_inputs,
        });
    }
    if samples.is_empty() {
        return Err(ContractionError::Dimension {
            what: "metric loss samples",
            expected: 1,
            got: 0,
        });
    }
    network
        .mlp
        .forward(&stacked_input(network, samples), samples.len())
}

/// Per-sample evaluation and the batch reduction (μ and argmax).
fn reduce<const N: usize, const M: usize>(
    network: &MetricNetwork,
    tape: &Tape,
    samples: &[MetricSample<N, M>],
) -> (Vec<SampleEval>, [f64; 4], [usize; 4]) {
    let streams = 2 + M;
    let evals: Vec<SampleEval> = (0..samples.len())
        .into_par_iter()
        .map(|s| {
            let (m, _, _) = sample_matrices::<N>(network, tape, s, streams);
            let smp = &samples[s];
            let w1 = symmetric_eigenvalues(&w1_matrix(network, &m, smp))[N - 1];
            let mut e = SampleEval {
                w1,
                l_max: f64::NEG_INFINITY,
                l_max_j: 0,
                l_neg_min: f64::NEG_INFINITY,
                l_neg_min_j: 0,
                p_deficit: -symmetric_eigenvalues(&m.p)[0],
            };
            for j in 0..M {
                let ev = symmetric_eigenvalues(&killing_matrix(&m, smp, j));
                if worse(ev[N - 1], e.l_max) {
                    e.l_max = ev[N - 1];
                    e.l_max_j = j;
                }
                if worse(-ev[0], e.l_neg_min) {
                    e.l_neg_min = -ev[0];
                    e.l_neg_min_j = j;
                }
            }
            e
        })
        .collect();
    let mut mu = [f64::NEG_INFINITY; 4];
    let mut worst = [0usize; 4];
    for (s, e) in evals.iter().enumerate() {
        for (i, v) in [e.w1, e.l_max, e.l_neg_min, e.p_deficit]
            .into_iter()
            .enumerate()
        {
            if worse(v, mu[i]) {
                mu[i] = v;
                worst[i] = s;
            }
        }
    }
    let c = network.constants;
    mu[1] -= c.epsilon();
    mu[2] -= c.epsilon();
    mu[3] += c.p_lower();
    if M == 0 {
        // No input columns: the Killing conditions are vacuous.
        mu[1] = f64::NEG_INFINITY;
        mu[2] = f64::NEG_INFINITY;
    }
    (evals, mu, worst)
}

fn total_loss(mu: &[f64; 4], weights: &[f64; 4]) -> f64 {
    mu.iter()
        .zip(weights)
        .map(|(m, w)| {
            if m.is_nan() {
                f64::NAN
            } else {
                w * m.max(0.0).ln_1p()
            }
        })
        .sum()
}

fn check_weights(weights: &[f64; 4]) -> Result<(), ContractionError> {
    if let Some(&value) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
        return Err(ContractionError::BadParameter {
            name: "loss weight",
            value,
            why: "the weights wᵢ of (5.53) must be finite and non-negative",
        });
    }
    Ok(())
}

/// The metric loss (5.53) on one batch and, if `gradient` is given, its gradient (overwritten)
/// with respect to the MLP parameters and the raw constants (module docs).
///
/// # Errors
/// [`ContractionError::Dimension`] for an empty batch or a network that does not fit the
/// samples; [`ContractionError::BadParameter`] for a negative or non-finite weight.
pub fn metric_loss<const N: usize, const M: usize>(
    network: &MetricNetwork,
    samples: &[MetricSample<N, M>],
    weights: &[f64; 4],
    gradient: Option<&mut MetricGradient>,
) -> Result<MetricLoss, ContractionError> {
    check_weights(weights)?;
    let tape = forward_batch(network, samples)?;
    let (evals, mu, worst) = reduce(network, &tape, samples);
    let loss = total_loss(&mu, weights);
    if let Some(grad) = gradient {
        backward(network, samples, &tape, &evals, &mu, &worst, weights, grad)?;
    }
    Ok(MetricLoss { loss, mu, worst })
}

/// The metric loss (5.53) without gradient on any number of samples (evaluated in chunks of
/// [`EVAL_CHUNK`]; μᵢ is still the maximum over all samples, `worst` indexes `samples`).
///
/// # Errors
/// As [`metric_loss`].
pub fn metric_conditions<const N: usize, const M: usize>(
    network: &MetricNetwork,
    samples: &[MetricSample<N, M>],
    weights: &[f64; 4],
) -> Result<MetricLoss, ContractionError> {
    check_weights(weights)?;
    if samples.is_empty() {
        return Err(ContractionError::Dimension {
            what: "metric loss samples",
            expected: 1,
            got: 0,
        });
    }
    let mut mu = [f64::NEG_INFINITY; 4];
    let mut worst = [0usize; 4];
    for (ci, chunk) in samples.chunks(EVAL_CHUNK).enumerate() {
        let tape = forward_batch(network, chunk)?;
        let (_, m, w) = reduce(network, &tape, chunk);
        for i in 0..4 {
            if worse(m[i], mu[i]) {
                mu[i] = m[i];
                worst[i] = ci * EVAL_CHUNK + w[i];
            }
        }
    }
    Ok(MetricLoss {
        loss: total_loss(&mu, weights),
        mu,
        worst,
    })
}

/// Top (`top`) or bottom eigenvector of a symmetric matrix.
fn extreme_vector<const N: usize>(a: &SMatrix<f64, N, N>, top: bool) -> SVector<f64, N> {
    let (_, vecs) = sym_eig(a);
    let k = if top { N - 1 } else { 0 };
    vecs.column(k).into_owned()
}

#[allow(
    clippy::too_many_arguments,
    reason = "internal: the pieces of one forward pass"
)]
fn backward<const N: usize, const M: usize>(
    network: &MetricNetwork,
    samples: &[MetricSample<N, M>],
    tape: &Tape,
    evals: &[SampleEval],
    mu: &[f64; 4],
    worst: &[usize; 4],
    weights: &[f64; 4],
    grad: &mut MetricGradient,
) -> Result<(), ContractionError> {
    grad.network.clear();
    grad.network.resize(network.mlp.num_params(), 0.0);
    grad.constants = [0.0; 4];
    let coef: [f64; 4] = std::array::from_fn(|i| {
        if mu[i] > 0.0 && weights[i] > 0.0 {
            weights[i] / (1.0 + mu[i])
        } else {
            0.0
        }
    });
    let mut rows: Vec<usize> = (0..4)
        .filter(|&i| coef[i] > 0.0)
        .map(|i| worst[i])
        .collect();
    rows.sort_unstable();
    rows.dedup();
    if rows.is_empty() {
        return Ok(());
    }
    let c = network.constants;
    let streams = 2 + M;
    let ntri = triangle_len(N);
    let mut cot = DMatrix::<f64>::zeros(ntri, streams * rows.len());
    let mut dconst = [0.0f64; 4];
    for (jr, &s) in rows.iter().enumerate() {
        let (m, o, od) = sample_matrices::<N>(network, tape, s, streams);
        let smp = &samples[s];
        let mut pbar = SMatrix::<f64, N, N>::zeros();
        let mut pdbar = vec![SMatrix::<f64, N, N>::zeros(); streams - 1];
        if coef[0] > 0.0 && worst[0] == s {
            let v = extreme_vector(&w1_matrix(network, &m, smp), true);
            let gb = v * v.transpose() * coef[0];
            pdbar[0] += gb;
            let pg = m.p * smp.g;
            pbar += smp.dphi * gb + gb * smp.dphi.transpose();
            pbar -= (gb * pg * smp.g.transpose() + smp.g * pg.transpose() * gb) * c.rho();
            dconst[Constants::RHO] -= coef[0] * (pg.transpose() * v).norm_squared();
            match network.condition {
                Condition::TwoLambdaP => {
                    pbar += gb * (2.0 * c.lambda());
                    dconst[Constants::LAMBDA] += coef[0] * 2.0 * (v.transpose() * m.p * v)[0];
                }
                Condition::QIdentity => dconst[Constants::LAMBDA] += coef[0] * 2.0,
            }
        }
        for (term, top) in [(1usize, true), (2usize, false)] {
            if coef[term] > 0.0 && worst[term] == s {
                let j = if top {
                    evals[s].l_max_j
                } else {
                    evals[s].l_neg_min_j
                };
                let v = extreme_vector(&killing_matrix(&m, smp, j), top);
                let sign = if top { 1.0 } else { -1.0 };
                let gb = v * v.transpose() * (sign * coef[term]);
                pdbar[1 + j] += gb;
                pbar += smp.dg[j] * gb + gb * smp.dg[j].transpose();
                dconst[Constants::EPSILON] -= coef[term];
            }
        }
        if coef[3] > 0.0 && worst[3] == s {
            let v = extreme_vector(&m.p, false);
            pbar -= v * v.transpose() * coef[3];
            dconst[Constants::P_LOWER] += coef[3];
        }
        let (obar, odbar) = pullback::<N>(network.parametrisation, &o, &od, &pbar, &pdbar);
        cot.column_mut(jr).copy_from_slice(&obar);
        for (k, ob) in odbar.iter().enumerate() {
            cot.column_mut((k + 1) * rows.len() + jr)
                .copy_from_slice(ob);
        }
    }
    let sub = tape.select(&rows)?;
    network.mlp.backward(&sub, &cot, &mut grad.network)?;
    for (i, d) in dconst.iter().enumerate() {
        grad.constants[i] = d * c.derivative(i);
    }
    Ok(())
}
