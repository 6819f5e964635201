//! The controller network 𝒰 of thesis §5.4.4.2: the feedback potential u_f learned from the
//! integrability condition, with the metric frozen (`docs/decisions.md` B4).
//!
//! # Loss (5.54)
//!
//! With the output y = h(x) (or y = x for the state-feedback condition (5.16)) and the
//! targets T(x, t) = gᵀ(x, t) P(x, t) precomputed from the frozen metric,
//!
//! ```text
//! R(x, t) = (∂𝒰/∂y)(h(x), ψ(t)) · ∂h/∂x(x) − gᵀ(x, t) P(x, t)        (m × n)
//! 𝓛_𝒰 = MSE = Σ_samples Σ_entries R² / (B · m · n)                    (PyTorch's `mse_loss`, mean)
//! ```
//!
//! ∂𝒰/∂y comes from p JVPs along the unit vectors of the y inputs (exact), and the gradient of
//! 𝓛_𝒰 from the reverse pass through those tangents: R̄ = 2R/(Bmn), and the cotangent of the
//! k-th output tangent is column k of R̄ (∂h/∂x)ᵀ; the primal output gets none (the loss does
//! not see the constant offset of u_f, which the control law's difference u_f(y_x) − u_f(y_z)
//! cancels anyway).

use nalgebra::{DMatrix, SMatrix, SVector};
use serde::{Deserialize, Serialize};
use tiltlab_sim::rng::Stream;

use crate::ContractionError;
use crate::metric::{ContractionMetric, FeedbackPotential, OutputPotential};
use crate::nn::mlp::{Activation, Mlp};
use crate::system::ControlAffine;

/// What the potential network reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PotentialInput {
    /// The state x: u_f(x) with ∂u_f/∂x = gᵀP (5.16), state feedback (5.13).
    State,
    /// The output y = h(x): u_f(y) with (∂u_f/∂y)(∂h/∂x) = gᵀP (5.38), output feedback (5.37).
    Output,
}

/// The potential network: an [`Mlp`] from [y, ψ(t)] to u_f ∈ ℝᵐ.
#[derive(Debug, Clone, PartialEq)]
pub struct PotentialNetwork {
    mlp: Mlp,
    inputs: usize,
    outputs: usize,
    reference_inputs: usize,
    input: PotentialInput,
}

impl PotentialNetwork {
    /// A freshly initialised network with `inputs` = n (state) or p (output) inputs plus
    /// `reference_inputs` ψ(t) inputs (0 or m), m = `outputs`, tanh hidden widths `hidden`.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for zero inputs or outputs; as [`Mlp::new`].
    pub fn new(
        input: PotentialInput,
        inputs: usize,
        outputs: usize,
        reference_inputs: usize,
        hidden: &[usize],
        rng: &mut Stream,
    ) -> Result<Self, ContractionError> {
        if inputs == 0 || outputs == 0 {
            return Err(ContractionError::Dimension {
                what: "potential network inputs/outputs",
                expected: 1,
                got: 0,
            });
        }
        let mut sizes = vec![inputs + reference_inputs];
        sizes.extend_from_slice(hidden);
        sizes.push(outputs);
        Ok(PotentialNetwork {
            mlp: Mlp::new(&sizes, Activation::Tanh, rng)?,
            inputs,
            outputs,
            reference_inputs,
            input,
        })
    }

    /// A network from its parts (e.g. loaded weights).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] unless the MLP has `inputs + reference_inputs` inputs and
    /// `outputs` outputs.
    pub fn from_parts(
        mlp: Mlp,
        input: PotentialInput,
        inputs: usize,
        outputs: usize,
        reference_inputs: usize,
    ) -> Result<Self, ContractionError> {
        if inputs == 0 || mlp.input_dim() != inputs + reference_inputs {
            return Err(ContractionError::Dimension {
                what: "potential MLP inputs (y + reference inputs)",
                expected: inputs + reference_inputs,
                got: mlp.input_dim(),
            });
        }
        if mlp.output_dim() != outputs {
            return Err(ContractionError::Dimension {
                what: "potential MLP outputs (m)",
                expected: outputs,
                got: mlp.output_dim(),
            });
        }
        Ok(PotentialNetwork {
            mlp,
            inputs,
            outputs,
            reference_inputs,
            input,
        })
    }

    /// The MLP.
    pub fn mlp(&self) -> &Mlp {
        &self.mlp
    }

    /// The MLP, mutable.
    pub fn mlp_mut(&mut self) -> &mut Mlp {
        &mut self.mlp
    }

    /// Number of y (or x) inputs.
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// m.
    pub fn outputs(&self) -> usize {
        self.outputs
    }

    /// Number of ψ(t) inputs.
    pub fn reference_inputs(&self) -> usize {
        self.reference_inputs
    }

    /// State or output input.
    pub fn input(&self) -> PotentialInput {
        self.input
    }
}

/// A [`PotentialNetwork`] as u_f: [`FeedbackPotential<IN, M>`] (state input, IN = n) and
/// [`OutputPotential<IN, M>`] (output input, IN = p), with the exact Jacobian ∂u_f/∂y by IN
/// JVPs.
#[derive(Debug, Clone)]
pub struct NeuralPotential<const IN: usize, const M: usize> {
    network: PotentialNetwork,
    psi: Option<fn(f64) -> SVector<f64, M>>,
}

impl<const IN: usize, const M: usize> NeuralPotential<IN, M> {
    /// A potential from a network without ψ inputs.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] unless the network has IN inputs, M outputs and no ψ
    /// inputs.
    pub fn new(network: PotentialNetwork) -> Result<Self, ContractionError> {
        Self::build(network, None)
    }

    /// A potential from a network whose last M inputs are ψ(t).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] unless the network has IN inputs, M outputs and M ψ
    /// inputs.
    pub fn with_reference(
        network: PotentialNetwork,
        psi: fn(f64) -> SVector<f64, M>,
    ) -> Result<Self, ContractionError> {
        Self::build(network, Some(psi))
    }

    fn build(
        network: PotentialNetwork,
        psi: Option<fn(f64) -> SVector<f64, M>>,
    ) -> Result<Self, ContractionError> {
        let r = if psi.is_some() { M } else { 0 };
        for (what, expected, got) in [
            ("potential network inputs", IN, network.inputs),
            ("potential network outputs", M, network.outputs),
            ("potential network ψ inputs", r, network.reference_inputs),
        ] {
            if expected != got {
                return Err(ContractionError::Dimension {
                    what,
                    expected,
                    got,
                });
            }
        }
        Ok(NeuralPotential { network, psi })
    }

    /// The network.
    pub fn network(&self) -> &PotentialNetwork {
        &self.network
    }

    /// The network, by value.
    pub fn into_network(self) -> PotentialNetwork {
        self.network
    }

    fn input(&self, y: &SVector<f64, IN>, t: f64) -> Vec<f64> {
        crate::nn::mlp::network_input(y, self.psi, t)
    }

    fn value(&self, y: &SVector<f64, IN>, t: f64) -> SVector<f64, M> {
        match self.network.mlp.eval(&self.input(y, t)) {
            Ok(o) => SVector::<f64, M>::from_fn(|i, _| o[i]),
            Err(_) => SVector::from_element(f64::NAN),
        }
    }

    fn jacobian(&self, y: &SVector<f64, IN>, t: f64) -> SMatrix<f64, M, IN> {
        let d = IN + self.network.reference_inputs;
        let dirs: Vec<Vec<f64>> = (0..IN)
            .map(|k| (0..d).map(|i| if i == k { 1.0 } else { 0.0 }).collect())
            .collect();
        let refs: Vec<&[f64]> = dirs.iter().map(Vec::as_slice).collect();
        match self.network.mlp.eval_jvp(&self.input(y, t), &refs) {
            Ok((_, od)) => SMatrix::<f64, M, IN>::from_fn(|i, k| od[k][i]),
            Err(_) => SMatrix::from_element(f64::NAN),
        }
    }
}

impl<const IN: usize, const M: usize> FeedbackPotential<IN, M> for NeuralPotential<IN, M> {
    fn potential(&self, x: &SVector<f64, IN>, t: f64) -> SVector<f64, M> {
        self.value(x, t)
    }

    fn gradient(&self, x: &SVector<f64, IN>, t: f64) -> SMatrix<f64, M, IN> {
        self.jacobian(x, t)
    }
}

impl<const IN: usize, const M: usize> OutputPotential<IN, M> for NeuralPotential<IN, M> {
    fn potential(&self, y: &SVector<f64, IN>, t: f64) -> SVector<f64, M> {
        self.value(y, t)
    }

    fn gradient(&self, y: &SVector<f64, IN>, t: f64) -> SMatrix<f64, M, IN> {
        self.jacobian(y, t)
    }
}

/// One sample of the controller loss: the network input y (and ψ(t)), ∂h/∂x and the target
/// gᵀP(x, t) of the frozen metric.
#[derive(Debug, Clone, PartialEq)]
pub struct PotentialSample<const IN: usize, const N: usize, const M: usize> {
    /// y = h(x) (or x).
    pub input: SVector<f64, IN>,
    /// ψ(t).
    pub psi: SVector<f64, M>,
    /// ∂h/∂x (the identity for state input).
    pub dh: SMatrix<f64, IN, N>,
    /// gᵀ(x, t) P(x, t).
    pub target: SMatrix<f64, M, N>,
}

impl<const N: usize, const M: usize> PotentialSample<N, N, M> {
    /// The state-feedback sample at (x, t): y = x, ∂h/∂x = I, target gᵀP.
    pub fn state<S, Mt, const P: usize>(
        system: &S,
        metric: &Mt,
        psi: &dyn Fn(f64) -> SVector<f64, M>,
        x: SVector<f64, N>,
        t: f64,
    ) -> Self
    where
        S: ControlAffine<N, M, P> + ?Sized,
        Mt: ContractionMetric<N> + ?Sized,
    {
        PotentialSample {
            input: x,
            psi: psi(t),
            dh: SMatrix::identity(),
            target: system.input_matrix(&x, t).transpose() * metric.metric(&x, t),
        }
    }
}

impl<const P: usize, const N: usize, const M: usize> PotentialSample<P, N, M> {
    /// The output-feedback sample at (x, t): y = h(x), ∂h/∂x, target gᵀP.
    pub fn output<S, Mt>(
        system: &S,
        metric: &Mt,
        psi: &dyn Fn(f64) -> SVector<f64, M>,
        x: SVector<f64, N>,
        t: f64,
    ) -> Self
    where
        S: ControlAffine<N, M, P> + ?Sized,
        Mt: ContractionMetric<N> + ?Sized,
    {
        PotentialSample {
            input: system.output(&x),
            psi: psi(t),
            dh: system.output_jacobian(&x),
            target: system.input_matrix(&x, t).transpose() * metric.metric(&x, t),
        }
    }
}

/// The controller loss (5.54) on one batch and, if `gradient` is given, its gradient with
/// respect to the MLP parameters (overwritten; [`Mlp::params`] layout). With fewer outputs than
/// inputs (M < IN) the Jacobian comes from M reverse streams ([`Mlp::input_jacobian`]), else
/// from IN forward tangents ([`Mlp::forward`]); both routes are the same function (unit test).
///
/// # Errors
/// [`ContractionError::Dimension`] for an empty batch or a network that does not fit the
/// samples.
pub fn potential_loss<const IN: usize, const N: usize, const M: usize>(
    network: &PotentialNetwork,
    samples: &[PotentialSample<IN, N, M>],
    gradient: Option<&mut Vec<f64>>,
) -> Result<f64, ContractionError> {
    if network.inputs != IN {
        return Err(ContractionError::Dimension {
            what: "potential network inputs",
            expected: IN,
            got: network.inputs,
        });
    }
    if network.outputs != M {
        return Err(ContractionError::Dimension {
            what: "potential network outputs",
            expected: M,
            got: network.outputs,
        });
    }
    if network.reference_inputs != 0 && network.reference_inputs != M {
        return Err(ContractionError::Dimension {
            what: "potential network ψ inputs (0 or m)",
            expected: M,
            got: network.reference_inputs,
        });
    }
    let b = samples.len();
    if b == 0 {
        return Err(ContractionError::Dimension {
            what: "potential loss samples",
            expected: 1,
            got: 0,
        });
    }
    if M < IN {
        loss_reverse(network, samples, gradient)
    } else {
        loss_tangent(network, samples, gradient)
    }
}

/// (5.54) through IN forward tangents ([`crate::nn::Mlp::forward`]): cheaper when IN ≤ M.
fn loss_tangent<const IN: usize, const N: usize, const M: usize>(
    network: &PotentialNetwork,
    samples: &[PotentialSample<IN, N, M>],
    gradient: Option<&mut Vec<f64>>,
) -> Result<f64, ContractionError> {
    let b = samples.len();
    let r = network.reference_inputs;
    let d = IN + r;
    let mut stacked = DMatrix::<f64>::zeros(d, (1 + IN) * b);
    for (i, smp) in samples.iter().enumerate() {
        let mut col = stacked.column_mut(i);
        col.rows_mut(0, IN).copy_from(&smp.input);
        if r > 0 {
            col.rows_mut(IN, M).copy_from(&smp.psi);
        }
        for k in 0..IN {
            stacked[(k, (1 + k) * b + i)] = 1.0;
        }
    }
    let tape = network.mlp.forward(&stacked, b)?;
    let out = tape.output();
    let scale = 1.0 / (b * M * N) as f64;
    let mut sum = 0.0;
    let mut cot = gradient
        .as_ref()
        .map(|_| DMatrix::<f64>::zeros(M, (1 + IN) * b));
    for (i, smp) in samples.iter().enumerate() {
        let ju = SMatrix::<f64, M, IN>::from_fn(|row, k| out[(row, (1 + k) * b + i)]);
        let res = ju * smp.dh - smp.target;
        sum += res.norm_squared();
        if let Some(cot) = cot.as_mut() {
            let jbar = res * smp.dh.transpose() * (2.0 * scale);
            for k in 0..IN {
                cot.column_mut((1 + k) * b + i).copy_from(&jbar.column(k));
            }
        }
    }
    if let (Some(grad), Some(cot)) = (gradient, cot) {
        grad.clear();
        grad.resize(network.mlp.num_params(), 0.0);
        network.mlp.backward(&tape, &cot, grad)?;
    }
    Ok(sum * scale)
}

/// (5.54) through M reverse streams ([`crate::nn::Mlp::input_jacobian`]): cheaper when
/// M < IN (a scalar potential of a 3-state system: one backward stream instead of three
/// tangents, about half the matrix products).
fn loss_reverse<const IN: usize, const N: usize, const M: usize>(
    network: &PotentialNetwork,
    samples: &[PotentialSample<IN, N, M>],
    gradient: Option<&mut Vec<f64>>,
) -> Result<f64, ContractionError> {
    let b = samples.len();
    let r = network.reference_inputs;
    let d = IN + r;
    let mut inputs = DMatrix::<f64>::zeros(d, b);
    for (i, smp) in samples.iter().enumerate() {
        let mut col = inputs.column_mut(i);
        col.rows_mut(0, IN).copy_from(&smp.input);
        if r > 0 {
            col.rows_mut(IN, M).copy_from(&smp.psi);
        }
    }
    let tape = network.mlp.input_jacobian(&inputs)?;
    let jac = tape.jacobian();
    let scale = 1.0 / (b * M * N) as f64;
    let mut sum = 0.0;
    let mut cot = gradient.as_ref().map(|_| DMatrix::<f64>::zeros(d, M * b));
    for (i, smp) in samples.iter().enumerate() {
        let ju = SMatrix::<f64, M, IN>::from_fn(|row, k| jac[(k, row * b + i)]);
        let res = ju * smp.dh - smp.target;
        sum += res.norm_squared();
        if let Some(cot) = cot.as_mut() {
            let jbar = res * smp.dh.transpose() * (2.0 * scale);
            for row in 0..M {
                for k in 0..IN {
                    cot[(k, row * b + i)] = jbar[(row, k)];
                }
            }
        }
    }
    if let (Some(grad), Some(cot)) = (gradient, cot) {
        grad.clear();
        grad.resize(network.mlp.num_params(), 0.0);
        network.mlp.input_jacobian_backward(&tape, &cot, grad)?;
    }
    Ok(sum * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random network with normalisation and output scale, and random samples.
    fn case<const IN: usize, const N: usize, const M: usize>(
        r: usize,
        seed: u64,
    ) -> (PotentialNetwork, Vec<PotentialSample<IN, N, M>>) {
        let mut rng = Stream::new(seed, 0, crate::nn::POTENTIAL_INIT);
        let mut net = PotentialNetwork::new(PotentialInput::State, IN, M, r, &[7, 9, 5], &mut rng)
            .expect("network");
        let d = IN + r;
        net.mlp_mut()
            .set_input_normalisation(
                (0..d).map(|k| 0.3 * k as f64 - 0.2).collect(),
                (0..d).map(|k| 1.5 + 0.5 * k as f64).collect(),
            )
            .expect("normalisation");
        net.mlp_mut()
            .set_output_scale((0..M).map(|m| 0.7 + 0.4 * m as f64).collect())
            .expect("scale");
        let samples = (0..23)
            .map(|_| PotentialSample {
                input: SVector::<f64, IN>::from_fn(|_, _| 2.0 * rng.normal()),
                psi: SVector::<f64, M>::from_fn(|_, _| rng.normal()),
                dh: SMatrix::<f64, IN, N>::from_fn(|_, _| rng.normal()),
                target: SMatrix::<f64, M, N>::from_fn(|_, _| rng.normal()),
            })
            .collect();
        (net, samples)
    }

    fn compare<const IN: usize, const N: usize, const M: usize>(r: usize, seed: u64) {
        let (net, samples) = case::<IN, N, M>(r, seed);
        let (mut ga, mut gb) = (Vec::new(), Vec::new());
        let la = loss_tangent(&net, &samples, Some(&mut ga)).expect("tangent route");
        let lb = loss_reverse(&net, &samples, Some(&mut gb)).expect("reverse route");
        assert!(
            (la - lb).abs() <= 1e-13 * la.abs().max(1e-300),
            "{la} vs {lb}"
        );
        let scale = ga.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = ga
            .iter()
            .zip(&gb)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            worst <= 1e-12 * scale,
            "IN {IN} M {M} r {r}: gradient routes differ by {worst:e} (scale {scale:e})"
        );
        assert_eq!(
            la.to_bits(),
            loss_reverse(&net, &samples, None).expect("loss").to_bits()
        );
    }

    /// The reverse (one backward stream per output) and the tangent (one JVP per input) routes
    /// of (5.54) are the same function with the same gradient.
    #[test]
    fn reverse_and_tangent_routes_agree() {
        compare::<3, 3, 1>(0, 1);
        compare::<3, 3, 1>(1, 2);
        compare::<3, 4, 2>(2, 3);
        compare::<1, 3, 1>(1, 4);
        compare::<4, 4, 1>(1, 5);
    }
}
