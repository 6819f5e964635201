//! The metric network 𝒫 of §5.4.4: [`MetricNetwork`] (an MLP whose output is mapped to a
//! symmetric positive definite P(x)), its learnable constants ([`Constants`]), and
//! [`NeuralMetric`], the network as a [`crate::metric::ContractionMetric`].

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use tiltlab_sim::rng::Stream;

use crate::ContractionError;
use crate::certificate::{
    CertificateReport, Samples, assumption_5_2_1, killing, metric_bounds, positive_definiteness,
};
use crate::metric::ContractionMetric;
use crate::nn::mlp::{Activation, Mlp};
use crate::system::{ControlAffine, FD_STEP};

/// Offset of the positivity map of the learnable constants, value = |raw| + [`CONSTANT_FLOOR`].
pub const CONSTANT_FLOOR: f64 = 1e-3;

/// Samples per forward pass when a loss is evaluated without gradient on a large set
/// ([`metric_conditions`](super::metric_conditions)); keeps the tapes small.
pub const EVAL_CHUNK: usize = 1024;

/// Number N = n(n+1)/2 of upper-triangle entries of an n×n matrix.
pub fn triangle_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Index of entry (a, b), a ≤ b, in the row-major upper triangle of an n×n matrix:
/// a(2n − a + 1)/2 + (b − a).
pub fn triangle_index(n: usize, a: usize, b: usize) -> usize {
    a * (2 * n + 1 - a) / 2 + (b - a)
}

/// How the network output becomes P (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Parametrisation {
    /// P = UᵀU + δI, U upper triangular from the outputs (SPD by construction).
    Factor {
        /// δ > 0.
        floor: f64,
    },
    /// P's upper triangle is the output, mirrored (thesis (5.51)).
    Direct,
}

impl Default for Parametrisation {
    /// `Factor { floor: 1e-3 }`.
    fn default() -> Self {
        Parametrisation::Factor { floor: 1e-3 }
    }
}

/// The last term of W₁ (5.52a).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Condition {
    /// W₁ ends in 2λP, the thesis's (5.52a) (the resolution of docs/decisions.md; the default).
    #[default]
    TwoLambdaP,
    /// W₁ ends in 2λI, the reference codes' "+qI" with q = 2λ. Then
    /// L_φP − ρPggᵀP ⪯ −2λI ⪯ −(2λ/p̄)P, i.e. (5.14a) holds with rate λ/p̄.
    QIdentity,
}

/// The learnable constants ρ, λ, ε, p̲ of (5.52), stored raw; value = |raw| + 10⁻³.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constants {
    pub(super) raw: [f64; 4],
}

impl Default for Constants {
    /// ρ = 30, λ = 0.25, ε = 0.5, p̲ = 0.01 (notes, open question 7).
    fn default() -> Self {
        Constants {
            raw: [
                30.0 - CONSTANT_FLOOR,
                0.25 - CONSTANT_FLOOR,
                0.5 - CONSTANT_FLOOR,
                0.01 - CONSTANT_FLOOR,
            ],
        }
    }
}

impl Constants {
    /// Index of ρ in [`Constants::raw`] and in gradients.
    pub const RHO: usize = 0;
    /// Index of λ.
    pub const LAMBDA: usize = 1;
    /// Index of ε.
    pub const EPSILON: usize = 2;
    /// Index of p̲.
    pub const P_LOWER: usize = 3;

    /// Constants with these values (each must exceed 10⁻³).
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for a value that is not finite or ≤ 10⁻³.
    pub fn new(
        rho: f64,
        lambda: f64,
        epsilon: f64,
        p_lower: f64,
    ) -> Result<Self, ContractionError> {
        let mut raw = [0.0; 4];
        for (i, (name, value)) in [
            ("rho", rho),
            ("lambda", lambda),
            ("epsilon", epsilon),
            ("p_lower", p_lower),
        ]
        .into_iter()
        .enumerate()
        {
            if !(value.is_finite() && value > CONSTANT_FLOOR) {
                return Err(ContractionError::BadParameter {
                    name,
                    value,
                    why: "learnable constants must be finite and > 1e-3 (value = |raw| + 1e-3)",
                });
            }
            raw[i] = value - CONSTANT_FLOOR;
        }
        Ok(Constants { raw })
    }

    /// Constants from raw values (any finite numbers).
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for a non-finite raw value.
    pub fn from_raw(raw: [f64; 4]) -> Result<Self, ContractionError> {
        if let Some(&value) = raw.iter().find(|v| !v.is_finite()) {
            return Err(ContractionError::BadParameter {
                name: "raw constant",
                value,
                why: "must be finite",
            });
        }
        Ok(Constants { raw })
    }

    /// The raw parameters (ρ, λ, ε, p̲ order).
    pub fn raw(&self) -> [f64; 4] {
        self.raw
    }

    /// The raw parameters, mutable (for an optimiser).
    pub fn raw_mut(&mut self) -> &mut [f64; 4] {
        &mut self.raw
    }

    /// Value i = |raw_i| + 10⁻³.
    pub fn value(&self, i: usize) -> f64 {
        self.raw
            .get(i)
            .map_or(f64::NAN, |r| r.abs() + CONSTANT_FLOOR)
    }

    /// d value_i / d raw_i = sign(raw_i) (0 at 0, as PyTorch's |·|).
    pub fn derivative(&self, i: usize) -> f64 {
        match self.raw.get(i) {
            Some(r) if *r > 0.0 => 1.0,
            Some(r) if *r < 0.0 => -1.0,
            _ => 0.0,
        }
    }

    /// ρ of (5.14a) (the ρ ↔ s of the codes).
    pub fn rho(&self) -> f64 {
        self.value(Self::RHO)
    }

    /// λ of (5.14a).
    pub fn lambda(&self) -> f64 {
        self.value(Self::LAMBDA)
    }

    /// ε of (5.52b,c).
    pub fn epsilon(&self) -> f64 {
        self.value(Self::EPSILON)
    }

    /// p̲ of (5.14b)/(5.52d).
    pub fn p_lower(&self) -> f64 {
        self.value(Self::P_LOWER)
    }
}

/// The metric network: an [`Mlp`] from [x, ψ(t)] to the N upper-triangle outputs, the output
/// map, the W₁ form and the learned constants (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct MetricNetwork {
    pub(super) mlp: Mlp,
    pub(super) states: usize,
    pub(super) reference_inputs: usize,
    pub(super) parametrisation: Parametrisation,
    pub(super) condition: Condition,
    pub(super) constants: Constants,
}

fn check_parametrisation(p: Parametrisation) -> Result<(), ContractionError> {
    if let Parametrisation::Factor { floor } = p
        && !(floor.is_finite() && floor > 0.0)
    {
        return Err(ContractionError::BadParameter {
            name: "factor floor",
            value: floor,
            why: "the floor δ of P = UᵀU + δI must be finite and positive",
        });
    }
    Ok(())
}

impl MetricNetwork {
    /// A freshly initialised network for n = `states` states with `reference_inputs` extra
    /// inputs ψ(t) (0, or m to give the network the reference input as the thesis does),
    /// hidden widths `hidden` (tanh), PyTorch-default initialisation from `rng`.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for n = 0; [`ContractionError::BadParameter`] for a bad
    /// floor; as [`Mlp::new`].
    pub fn new(
        states: usize,
        reference_inputs: usize,
        hidden: &[usize],
        parametrisation: Parametrisation,
        condition: Condition,
        constants: Constants,
        rng: &mut Stream,
    ) -> Result<Self, ContractionError> {
        if states == 0 {
            return Err(ContractionError::Dimension {
                what: "metric network states",
                expected: 1,
                got: 0,
            });
        }
        check_parametrisation(parametrisation)?;
        let mut sizes = vec![states + reference_inputs];
        sizes.extend_from_slice(hidden);
        sizes.push(triangle_len(states));
        let mlp = Mlp::new(&sizes, Activation::Tanh, rng)?;
        Ok(MetricNetwork {
            mlp,
            states,
            reference_inputs,
            parametrisation,
            condition,
            constants,
        })
    }

    /// A network from its parts (e.g. loaded weights).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] unless the MLP has n + r inputs and n(n+1)/2 outputs;
    /// [`ContractionError::BadParameter`] for a bad floor.
    pub fn from_parts(
        mlp: Mlp,
        states: usize,
        reference_inputs: usize,
        parametrisation: Parametrisation,
        condition: Condition,
        constants: Constants,
    ) -> Result<Self, ContractionError> {
        if states == 0 {
            return Err(ContractionError::Dimension {
                what: "metric network states",
                expected: 1,
                got: 0,
            });
        }
        if mlp.input_dim() != states + reference_inputs {
            return Err(ContractionError::Dimension {
                what: "metric MLP inputs (n + reference inputs)",
                expected: states + reference_inputs,
                got: mlp.input_dim(),
            });
        }
        if mlp.output_dim() != triangle_len(states) {
            return Err(ContractionError::Dimension {
                what: "metric MLP outputs (n(n+1)/2)",
                expected: triangle_len(states),
                got: mlp.output_dim(),
            });
        }
        check_parametrisation(parametrisation)?;
        Ok(MetricNetwork {
            mlp,
            states,
            reference_inputs,
            parametrisation,
            condition,
            constants,
        })
    }

    /// The MLP.
    pub fn mlp(&self) -> &Mlp {
        &self.mlp
    }

    /// The MLP, mutable (e.g. for the optimiser or an input normalisation).
    pub fn mlp_mut(&mut self) -> &mut Mlp {
        &mut self.mlp
    }

    /// n.
    pub fn states(&self) -> usize {
        self.states
    }

    /// Number of ψ(t) inputs (0 or m).
    pub fn reference_inputs(&self) -> usize {
        self.reference_inputs
    }

    /// The output map.
    pub fn parametrisation(&self) -> Parametrisation {
        self.parametrisation
    }

    /// The W₁ form the constants were trained for.
    pub fn condition(&self) -> Condition {
        self.condition
    }

    /// The learned constants.
    pub fn constants(&self) -> &Constants {
        &self.constants
    }

    /// The learned constants, mutable.
    pub fn constants_mut(&mut self) -> &mut Constants {
        &mut self.constants
    }
}

/// U (upper triangular) from the outputs.
fn factor<const N: usize>(o: &[f64]) -> SMatrix<f64, N, N> {
    let mut u = SMatrix::<f64, N, N>::zeros();
    let mut idx = 0;
    for a in 0..N {
        for b in a..N {
            u[(a, b)] = o[idx];
            idx += 1;
        }
    }
    u
}

/// softplus(z) = ln(1 + eᶻ) (= z above 20, PyTorch's threshold) with its first and second
/// derivatives.
fn softplus(z: f64) -> (f64, f64, f64) {
    if z > 20.0 {
        (z, 1.0, 0.0)
    } else {
        let s = 1.0 / (1.0 + (-z).exp());
        (z.exp().ln_1p(), s, s * (1.0 - s))
    }
}

/// U of the factor map: strict upper triangle = o, diagonal = softplus(o).
fn cholesky_factor<const N: usize>(o: &[f64]) -> SMatrix<f64, N, N> {
    let mut u = factor::<N>(o);
    for a in 0..N {
        u[(a, a)] = softplus(u[(a, a)]).0;
    }
    u
}

/// U̇ of the factor map along the output tangent ȯ.
fn cholesky_tangent<const N: usize>(o: &[f64], od: &[f64]) -> SMatrix<f64, N, N> {
    let mut ud = factor::<N>(od);
    for a in 0..N {
        ud[(a, a)] *= softplus(o[triangle_index(N, a, a)]).1;
    }
    ud
}

/// The symmetric matrix whose upper triangle is `o`.
fn mirrored<const N: usize>(o: &[f64]) -> SMatrix<f64, N, N> {
    let u = factor::<N>(o);
    let mut p = u + u.transpose();
    for a in 0..N {
        p[(a, a)] = u[(a, a)];
    }
    p
}

/// The upper triangle of `m` as a vector (row-major).
fn upper<const N: usize>(m: &SMatrix<f64, N, N>) -> Vec<f64> {
    let mut out = Vec::with_capacity(triangle_len(N));
    for a in 0..N {
        for b in a..N {
            out.push(m[(a, b)]);
        }
    }
    out
}

/// P from the outputs o.
pub(super) fn assemble<const N: usize>(param: Parametrisation, o: &[f64]) -> SMatrix<f64, N, N> {
    match param {
        Parametrisation::Direct => mirrored::<N>(o),
        Parametrisation::Factor { floor } => {
            let u = cholesky_factor::<N>(o);
            u.transpose() * u + SMatrix::<f64, N, N>::identity() * floor
        }
    }
}

/// Ṗ from the outputs o and the output tangent ȯ.
pub(super) fn assemble_dot<const N: usize>(
    param: Parametrisation,
    o: &[f64],
    od: &[f64],
) -> SMatrix<f64, N, N> {
    match param {
        Parametrisation::Direct => mirrored::<N>(od),
        Parametrisation::Factor { .. } => {
            let u = cholesky_factor::<N>(o);
            let ud = cholesky_tangent::<N>(o, od);
            let a = ud.transpose() * u;
            a + a.transpose()
        }
    }
}

/// Pulls the cotangents P̄ and Ṗ̄_k back to the outputs: (ō, ȱ_k).
pub(super) fn pullback<const N: usize>(
    param: Parametrisation,
    o: &[f64],
    od: &[Vec<f64>],
    pbar: &SMatrix<f64, N, N>,
    pdbar: &[SMatrix<f64, N, N>],
) -> (Vec<f64>, Vec<Vec<f64>>) {
    match param {
        Parametrisation::Direct => {
            let fold = |m: &SMatrix<f64, N, N>| {
                let mut s = m + m.transpose();
                for a in 0..N {
                    s[(a, a)] = m[(a, a)];
                }
                upper::<N>(&s)
            };
            (fold(pbar), pdbar.iter().map(fold).collect())
        }
        Parametrisation::Factor { .. } => {
            let u = cholesky_factor::<N>(o);
            let mut ubar = u * (pbar + pbar.transpose());
            let mut udbars = Vec::with_capacity(pdbar.len());
            for (k, tb) in pdbar.iter().enumerate() {
                let s = tb + tb.transpose();
                let ud = cholesky_tangent::<N>(o, &od[k]);
                ubar += ud * s;
                udbars.push(u * s);
            }
            // Through the diagonal map U_aa = sp(o_aa), U̇_aa = sp'(o_aa) ȯ_aa.
            let mut obar = upper::<N>(&ubar);
            let mut odbars: Vec<Vec<f64>> = udbars.iter().map(upper::<N>).collect();
            for a in 0..N {
                let i = triangle_index(N, a, a);
                let (_, d1, d2) = softplus(o[i]);
                obar[i] *= d1;
                for (k, udb) in udbars.iter().enumerate() {
                    obar[i] += udb[(a, a)] * d2 * od[k][i];
                    odbars[k][i] *= d1;
                }
            }
            (obar, odbars)
        }
    }
}

/// ψ̇(t) by a central difference of step 10⁻⁵·max(1, |t|).
pub fn reference_rate<const M: usize>(
    psi: &dyn Fn(f64) -> SVector<f64, M>,
    t: f64,
) -> SVector<f64, M> {
    let h = FD_STEP * t.abs().max(1.0);
    let (tp, tm) = (t + h, t - h);
    (psi(tp) - psi(tm)) / (tp - tm)
}

/// A [`MetricNetwork`] as a [`ContractionMetric`] on ℝᴺ: M(x, t) = P(net([x, ψ(t)])), with exact partials
/// ∂P/∂x_k (one JVP each) and ∂P/∂t = (∂P/∂ψ) ψ̇(t) (zero without ψ inputs). `M` is the number
/// of system inputs (the size of ψ).
#[derive(Debug, Clone)]
pub struct NeuralMetric<const N: usize, const M: usize> {
    pub(super) network: MetricNetwork,
    pub(super) psi: Option<fn(f64) -> SVector<f64, M>>,
}

impl<const N: usize, const M: usize> NeuralMetric<N, M> {
    /// A metric from a network without ψ inputs.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] unless the network has N states and no ψ inputs.
    pub fn new(network: MetricNetwork) -> Result<Self, ContractionError> {
        Self::build(network, None)
    }

    /// A metric from a network whose last M inputs are ψ(t).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] unless the network has N states and M ψ inputs.
    pub fn with_reference(
        network: MetricNetwork,
        psi: fn(f64) -> SVector<f64, M>,
    ) -> Result<Self, ContractionError> {
        Self::build(network, Some(psi))
    }

    fn build(
        network: MetricNetwork,
        psi: Option<fn(f64) -> SVector<f64, M>>,
    ) -> Result<Self, ContractionError> {
        if network.states != N {
            return Err(ContractionError::Dimension {
                what: "metric network states",
                expected: N,
                got: network.states,
            });
        }
        let r = if psi.is_some() { M } else { 0 };
        if network.reference_inputs != r {
            return Err(ContractionError::Dimension {
                what: "metric network ψ inputs",
                expected: r,
                got: network.reference_inputs,
            });
        }
        Ok(NeuralMetric { network, psi })
    }

    /// The network.
    pub fn network(&self) -> &MetricNetwork {
        &self.network
    }

    /// The network, by value.
    pub fn into_network(self) -> MetricNetwork {
        self.network
    }

    /// ψ, if the network takes it.
    pub fn reference(&self) -> Option<fn(f64) -> SVector<f64, M>> {
        self.psi
    }

    /// The learned constants.
    pub fn constants(&self) -> &Constants {
        &self.network.constants
    }

    fn input(&self, x: &SVector<f64, N>, t: f64) -> Vec<f64> {
        crate::nn::mlp::network_input(x, self.psi, t)
    }

    fn tangent_input(&self, v: &SVector<f64, N>) -> Vec<f64> {
        let mut d: Vec<f64> = v.iter().copied().collect();
        d.extend(std::iter::repeat_n(0.0, self.network.reference_inputs));
        d
    }

    /// P and the Ṗ along each input direction (already in network-input space).
    fn eval_dirs(
        &self,
        x: &SVector<f64, N>,
        t: f64,
        dirs: &[Vec<f64>],
    ) -> (SMatrix<f64, N, N>, Vec<SMatrix<f64, N, N>>) {
        let refs: Vec<&[f64]> = dirs.iter().map(Vec::as_slice).collect();
        match self.network.mlp.eval_jvp(&self.input(x, t), &refs) {
            Ok((o, od)) => {
                let p = self.network.parametrisation;
                (
                    assemble::<N>(p, &o),
                    od.iter().map(|d| assemble_dot::<N>(p, &o, d)).collect(),
                )
            }
            // Unreachable: the dimensions are checked at construction.
            Err(_) => (
                SMatrix::from_element(f64::NAN),
                vec![SMatrix::from_element(f64::NAN); dirs.len()],
            ),
        }
    }

    /// The learned-constant certificate on `samples`: (5.14b) lower with p̲, (5.14a) with the
    /// learned ρ, λ (for [`Condition::QIdentity`] with the implied rate λ/p̄, p̄ the largest
    /// λ_max(P) on the samples) and the Killing condition (5.15) with tolerance ε (5.52b,c).
    /// Margins are −μ₄, −μ₁ and −max(μ₂, μ₃) of the loss on these samples — except the
    /// Killing margin of a network with ψ(t) inputs: [`crate::certificate::killing`] builds
    /// L_gP with [`crate::metric::lie_derivative`], which adds ∂P/∂t, a term the Killing
    /// condition (5.15)/(5.52b,c) and the loss do not have.
    pub fn certificate<S, F, const P: usize>(
        &self,
        system: &S,
        psi: &F,
        samples: &Samples<N>,
    ) -> CertificateReport
    where
        S: ControlAffine<N, M, P> + Sync + ?Sized,
        F: Fn(f64) -> SVector<f64, M> + Sync + ?Sized,
    {
        let c = self.network.constants;
        let lambda = match self.network.condition {
            Condition::TwoLambdaP => c.lambda(),
            Condition::QIdentity => c.lambda() / metric_bounds(self, samples).1,
        };
        CertificateReport {
            checks: vec![
                positive_definiteness(self, samples, c.p_lower()),
                assumption_5_2_1(system, self, psi, samples, c.rho(), lambda),
                killing(system, self, samples, c.epsilon()),
            ],
        }
    }
}

impl<const N: usize, const M: usize> ContractionMetric<N> for NeuralMetric<N, M> {
    fn metric(&self, x: &SVector<f64, N>, t: f64) -> SMatrix<f64, N, N> {
        self.eval_dirs(x, t, &[]).0
    }

    fn partials(&self, x: &SVector<f64, N>, t: f64) -> [SMatrix<f64, N, N>; N] {
        let dirs: Vec<Vec<f64>> = (0..N)
            .map(|k| {
                self.tangent_input(&SVector::<f64, N>::from_fn(
                    |i, _| if i == k { 1.0 } else { 0.0 },
                ))
            })
            .collect();
        let (_, d) = self.eval_dirs(x, t, &dirs);
        std::array::from_fn(|k| {
            d.get(k)
                .copied()
                .unwrap_or_else(|| SMatrix::from_element(f64::NAN))
        })
    }

    fn time_partial(&self, x: &SVector<f64, N>, t: f64) -> SMatrix<f64, N, N> {
        let Some(psi) = self.psi else {
            return SMatrix::zeros();
        };
        let mut dir = vec![0.0; N];
        dir.extend(reference_rate(&psi, t).iter());
        let (_, d) = self.eval_dirs(x, t, &[dir]);
        d.first()
            .copied()
            .unwrap_or_else(|| SMatrix::from_element(f64::NAN))
    }

    fn directional(&self, x: &SVector<f64, N>, t: f64, v: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let (_, d) = self.eval_dirs(x, t, &[self.tangent_input(v)]);
        d.first()
            .copied()
            .unwrap_or_else(|| SMatrix::from_element(f64::NAN))
    }
}
