//! A dense multilayer perceptron in f64 with batched forward-mode tangents (JVPs) and a
//! manual reverse pass through both the primal and the tangent streams.
//!
//! # Network
//!
//! Layer l maps h_l ∈ ℝ^{d_l} to h_{l+1} = σ_l(W_l h_l + b_l), W_l ∈ ℝ^{d_{l+1}×d_l}, with
//! σ_l = tanh on the hidden layers and the identity on the output layer (the thesis's MLPs,
//! §5.4.5, and both reference codes). A fixed (not trained) affine input normalisation
//! h_0 = (x − c) ⊘ s comes first and a fixed output scale o = s_out ⊙ h_L last; c, s and
//! s_out are stored with the weights.
//!
//! # Tangents
//!
//! A tangent v of the input is pushed through alongside the primal:
//!
//! ```text
//! ḣ_0 = v ⊘ s,    u_l = W_l ḣ_l,    ḣ_{l+1} = σ_l'(z_l) ⊙ u_l,    σ' = 1 − tanh² (tanh) or 1,
//! ```
//!
//! so ḣ_L = (∂net/∂x) v exactly (no finite differences). K tangents and the primal of a batch of B
//! samples are stacked column-wise into one d_l × (K+1)B matrix per layer, so every layer is
//! one matrix product (nalgebra's `gemm`, which dispatches to `matrixmultiply::dgemm`;
//! with `matrixmultiply`'s `threading` feature that product runs on up to
//! `MATMUL_NUM_THREADS` threads, default the number of physical cores, at most 4).
//!
//! # Reverse pass
//!
//! Given cotangents ā of the output and t̄_k of each output tangent, each tanh layer gives
//!
//! ```text
//! z̄ = ā ⊙ σ' + Σ_k t̄_k ⊙ u_k ⊙ σ'',   ū_k = t̄_k ⊙ σ',   σ'' = −2 tanh (1 − tanh²),
//! W̄ += z̄ h_lᵀ + Σ_k ū_k ḣ_{l,k}ᵀ,     b̄ += Σ_batch z̄,     (h̄_l, ḣ̄_{l,k}) = Wᵀ (z̄, ū_k),
//! ```
//!
//! i.e. one product for W̄ and one for the cotangents of the layer below (the stacked layout
//! again). [`Tape::select`] restricts a tape to a few samples, so a loss that only reaches a
//! handful of samples (the batch-max metric loss) back-propagates through those alone.
//!
//! # Input Jacobians by reverse mode
//!
//! For losses on ∂o/∂x of a network with few outputs (the controller loss (5.54) of a scalar
//! potential), [`Mlp::input_jacobian`] runs one backward stream per output instead of one tangent
//! per input, and [`Mlp::input_jacobian_backward`] differentiates that backward sweep
//! (forward-over-reverse by hand): about half the matrix products of the tangent route for
//! d_out = 1 and three inputs.
//!
//! # Determinism
//!
//! Element-wise passes are split over rayon in fixed column chunks and the matrix products
//! split only the output (never the summation), so results are bit-identical at every thread
//! count; bias gradients are summed sequentially in sample order.
//!
//! # Parameters
//!
//! All parameters live in one flat vector ([`Mlp::params`]): for each layer its weight
//! W_l column-major (entry (o, i) at offset o + i·d_{l+1}) followed by its bias. The initial
//! values follow PyTorch's `nn.Linear` default, U(−1/√d_l, 1/√d_l) for weights and biases,
//! drawn from a [`Stream`] layer by layer, each weight in row-major order (o, then i), then the
//! bias.

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, Dyn, MatrixView};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tiltlab_sim::rng::Stream;

use crate::ContractionError;

/// Samples (columns) per rayon task in the element-wise passes (a fixed split: results do not
/// depend on the thread count).
const COLUMN_CHUNK: usize = 64;

/// Activation of a layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// σ(z) = tanh z (hidden layers).
    Tanh,
    /// σ(z) = z (the output layer).
    Linear,
}

/// A dense MLP with tanh hidden layers and a linear output layer (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    sizes: Vec<usize>,
    activations: Vec<Activation>,
    offsets: Vec<usize>,
    params: Vec<f64>,
    input_offset: Vec<f64>,
    input_scale: Vec<f64>,
    output_scale: Vec<f64>,
}

/// One layer's weight (d_out × d_in), bias and activation, as [`Mlp::from_layers`] takes
/// them.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// W (d_out × d_in).
    pub weight: DMatrix<f64>,
    /// b (d_out).
    pub bias: Vec<f64>,
    /// σ.
    pub activation: Activation,
}

fn dim_err(what: &'static str, expected: usize, got: usize) -> ContractionError {
    ContractionError::Dimension {
        what,
        expected,
        got,
    }
}

impl Mlp {
    /// A network with layer widths `sizes` = [d_in, d_1, …, d_out] (at least an input and an
    /// output), `hidden` on every hidden layer, a linear output layer, PyTorch-default
    /// initialisation drawn from `rng`, and the identity input normalisation.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for fewer than two sizes or a zero width.
    pub fn new(
        sizes: &[usize],
        hidden: Activation,
        rng: &mut Stream,
    ) -> Result<Self, ContractionError> {
        if sizes.len() < 2 {
            return Err(dim_err(
                "MLP layer sizes (at least input and output)",
                2,
                sizes.len(),
            ));
        }
        if sizes.contains(&0) {
            return Err(dim_err("MLP layer width (must be positive)", 1, 0));
        }
        let layers = sizes.len() - 1;
        let mut activations = vec![hidden; layers];
        activations[layers - 1] = Activation::Linear;
        let (offsets, total) = layout(sizes);
        let mut params = vec![0.0; total];
        for l in 0..layers {
            let (inp, out) = (sizes[l], sizes[l + 1]);
            let bound = 1.0 / (inp as f64).sqrt();
            let off = offsets[l];
            for o in 0..out {
                for i in 0..inp {
                    params[off + o + i * out] = bound * (2.0 * rng.uniform() - 1.0);
                }
            }
            for b in &mut params[off + out * inp..off + out * inp + out] {
                *b = bound * (2.0 * rng.uniform() - 1.0);
            }
        }
        Ok(Mlp {
            sizes: sizes.to_vec(),
            activations,
            offsets,
            params,
            input_offset: vec![0.0; sizes[0]],
            input_scale: vec![1.0; sizes[0]],
            output_scale: vec![1.0; sizes[sizes.len() - 1]],
        })
    }

    /// A network from explicit layers (e.g. loaded weights) and an input normalisation.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for no layers, mismatched consecutive sizes, a bias of
    /// the wrong length or a normalisation of the wrong length;
    /// [`ContractionError::BadParameter`] for a non-finite entry or a non-positive scale.
    pub fn from_layers(
        layers: &[Layer],
        input_offset: Vec<f64>,
        input_scale: Vec<f64>,
    ) -> Result<Self, ContractionError> {
        let Some(first) = layers.first() else {
            return Err(dim_err("MLP layers", 1, 0));
        };
        let mut sizes = vec![first.weight.ncols()];
        for layer in layers {
            let last = sizes[sizes.len() - 1];
            if layer.weight.ncols() != last {
                return Err(dim_err("MLP layer input width", last, layer.weight.ncols()));
            }
            if layer.bias.len() != layer.weight.nrows() {
                return Err(dim_err(
                    "MLP bias length",
                    layer.weight.nrows(),
                    layer.bias.len(),
                ));
            }
            if layer.weight.nrows() == 0 {
                return Err(dim_err("MLP layer width (must be positive)", 1, 0));
            }
            sizes.push(layer.weight.nrows());
        }
        if sizes[0] == 0 {
            return Err(dim_err("MLP input width (must be positive)", 1, 0));
        }
        let (offsets, total) = layout(&sizes);
        let mut params = Vec::with_capacity(total);
        for layer in layers {
            params.extend_from_slice(layer.weight.as_slice());
            params.extend_from_slice(&layer.bias);
        }
        if let Some(&value) = params.iter().find(|v| !v.is_finite()) {
            return Err(ContractionError::BadParameter {
                name: "MLP parameter",
                value,
                why: "weights and biases must be finite",
            });
        }
        let mut mlp = Mlp {
            activations: layers.iter().map(|l| l.activation).collect(),
            sizes,
            offsets,
            params,
            input_offset: Vec::new(),
            input_scale: Vec::new(),
            output_scale: Vec::new(),
        };
        mlp.output_scale = vec![1.0; mlp.output_dim()];
        mlp.set_input_normalisation(input_offset, input_scale)?;
        Ok(mlp)
    }

    /// Sets the input normalisation h₀ = (x − offset) ⊘ scale.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] unless both have d_in entries;
    /// [`ContractionError::BadParameter`] for a non-finite offset or a scale that is not finite
    /// and positive.
    pub fn set_input_normalisation(
        &mut self,
        offset: Vec<f64>,
        scale: Vec<f64>,
    ) -> Result<(), ContractionError> {
        let d = self.sizes[0];
        if offset.len() != d {
            return Err(dim_err("input normalisation offset", d, offset.len()));
        }
        if scale.len() != d {
            return Err(dim_err("input normalisation scale", d, scale.len()));
        }
        if let Some(&value) = offset.iter().find(|v| !v.is_finite()) {
            return Err(ContractionError::BadParameter {
                name: "input offset",
                value,
                why: "must be finite",
            });
        }
        if let Some(&value) = scale.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(ContractionError::BadParameter {
                name: "input scale",
                value,
                why: "must be finite and positive",
            });
        }
        self.input_offset = offset;
        self.input_scale = scale;
        Ok(())
    }

    /// Sets the fixed output scale: the network returns scale ⊙ (W_L h_L + b_L) (default all
    /// ones), so that targets of any magnitude need weights of order one.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] unless it has d_out entries;
    /// [`ContractionError::BadParameter`] for an entry that is not finite and positive.
    pub fn set_output_scale(&mut self, scale: Vec<f64>) -> Result<(), ContractionError> {
        let d = self.output_dim();
        if scale.len() != d {
            return Err(dim_err("output scale", d, scale.len()));
        }
        if let Some(&value) = scale.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(ContractionError::BadParameter {
                name: "output scale",
                value,
                why: "must be finite and positive",
            });
        }
        self.output_scale = scale;
        Ok(())
    }

    /// Output scale (see [`Mlp::set_output_scale`]).
    pub fn output_scale(&self) -> &[f64] {
        &self.output_scale
    }

    /// Input width d_in.
    pub fn input_dim(&self) -> usize {
        self.sizes[0]
    }

    /// Output width d_out.
    pub fn output_dim(&self) -> usize {
        self.sizes[self.sizes.len() - 1]
    }

    /// Layer widths [d_in, d_1, …, d_out].
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Activation of each layer (tanh … tanh, linear).
    pub fn activations(&self) -> &[Activation] {
        &self.activations
    }

    /// Number of layers (weight matrices).
    pub fn layers(&self) -> usize {
        self.activations.len()
    }

    /// Input normalisation offset c.
    pub fn input_offset(&self) -> &[f64] {
        &self.input_offset
    }

    /// Input normalisation scale s.
    pub fn input_scale(&self) -> &[f64] {
        &self.input_scale
    }

    /// Number of trainable parameters.
    pub fn num_params(&self) -> usize {
        self.params.len()
    }

    /// All parameters (layout in the module docs).
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// All parameters, mutable.
    pub fn params_mut(&mut self) -> &mut [f64] {
        &mut self.params
    }

    /// W_l (d_{l+1} × d_l). Panics-free: an out-of-range `l` gives an empty view.
    pub fn weight(&self, l: usize) -> DMatrixView<'_, f64> {
        if l >= self.layers() {
            return DMatrixView::from_slice(&[], 0, 0);
        }
        let (inp, out) = (self.sizes[l], self.sizes[l + 1]);
        let off = self.offsets[l];
        DMatrixView::from_slice(&self.params[off..off + out * inp], out, inp)
    }

    /// b_l. An out-of-range `l` gives an empty slice.
    pub fn bias(&self, l: usize) -> &[f64] {
        if l >= self.layers() {
            return &[];
        }
        let (inp, out) = (self.sizes[l], self.sizes[l + 1]);
        let off = self.offsets[l] + out * inp;
        &self.params[off..off + out]
    }

    /// The layers as [`Layer`] values (copies).
    pub fn to_layers(&self) -> Vec<Layer> {
        (0..self.layers())
            .map(|l| Layer {
                weight: self.weight(l).into_owned(),
                bias: self.bias(l).to_vec(),
                activation: self.activations[l],
            })
            .collect()
    }

    /// Batched forward pass with tangents. `inputs` is d_in × (K+1)B: columns 0..B are the
    /// primal inputs x (raw, before normalisation), columns (k+1)B..(k+2)B the input tangents
    /// v_k (k = 0..K). Returns the [`Tape`] with every layer's stacked values.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] if `inputs` has the wrong number of rows, `batch` is 0
    /// or the column count is not a multiple of `batch`.
    pub fn forward(&self, inputs: &DMatrix<f64>, batch: usize) -> Result<Tape, ContractionError> {
        let d_in = self.sizes[0];
        if inputs.nrows() != d_in {
            return Err(dim_err("MLP input rows", d_in, inputs.nrows()));
        }
        if batch == 0 || !inputs.ncols().is_multiple_of(batch) || inputs.ncols() == 0 {
            return Err(dim_err(
                "MLP stacked input columns (a positive multiple of the batch)",
                batch,
                inputs.ncols(),
            ));
        }
        let streams = inputs.ncols() / batch;
        let mut h0 = inputs.clone();
        for (c, col) in h0.as_mut_slice().chunks_mut(d_in).enumerate() {
            let primal = c < batch;
            for ((v, off), s) in col
                .iter_mut()
                .zip(&self.input_offset)
                .zip(&self.input_scale)
            {
                *v = if primal { (*v - off) / s } else { *v / s };
            }
        }
        let mut h = Vec::with_capacity(self.layers() + 1);
        let mut u = Vec::with_capacity(self.layers());
        h.push(h0);
        for l in 0..self.layers() {
            let out = self.sizes[l + 1];
            let w = self.weight(l);
            let bias = self.bias(l);
            let mut z = DMatrix::<f64>::zeros(out, streams * batch);
            z.gemm(1.0, &w, &h[l], 0.0);
            let (prim, tang) = z.as_mut_slice().split_at_mut(out * batch);
            match self.activations[l] {
                Activation::Tanh => {
                    prim.par_chunks_mut(out * COLUMN_CHUNK).for_each(|chunk| {
                        for col in chunk.chunks_mut(out) {
                            for (v, b) in col.iter_mut().zip(bias) {
                                *v = (*v + b).tanh();
                            }
                        }
                    });
                    let pre = if tang.is_empty() {
                        None
                    } else {
                        Some(DMatrix::from_column_slice(out, (streams - 1) * batch, tang))
                    };
                    scale_by_tanh_derivative(tang, prim, out);
                    u.push(pre);
                }
                Activation::Linear => {
                    for col in prim.chunks_mut(out) {
                        for (v, b) in col.iter_mut().zip(bias) {
                            *v += b;
                        }
                    }
                    u.push(None);
                }
            }
            h.push(z);
        }
        let mut out = h[h.len() - 1].clone();
        for col in out.as_mut_slice().chunks_mut(self.output_dim()) {
            for (v, s) in col.iter_mut().zip(&self.output_scale) {
                *v *= s;
            }
        }
        Ok(Tape {
            batch,
            streams,
            h,
            u,
            out,
        })
    }

    /// Reverse pass: adds to `grad` (length [`Mlp::num_params`]) the gradient of
    /// ⟨cotangent, tape output⟩, where `cotangent` is d_out × (K+1)B in the tape's stacked
    /// layout (primal cotangents first, then one block per tangent).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] if the cotangent, the tape or `grad` do not match the
    /// network.
    pub fn backward(
        &self,
        tape: &Tape,
        cotangent: &DMatrix<f64>,
        grad: &mut [f64],
    ) -> Result<(), ContractionError> {
        let cols = tape.streams * tape.batch;
        if tape.h.len() != self.layers() + 1 || tape.h[0].nrows() != self.sizes[0] {
            return Err(dim_err("tape layers", self.layers() + 1, tape.h.len()));
        }
        if cotangent.nrows() != self.output_dim() {
            return Err(dim_err(
                "cotangent rows",
                self.output_dim(),
                cotangent.nrows(),
            ));
        }
        if cotangent.ncols() != cols {
            return Err(dim_err("cotangent columns", cols, cotangent.ncols()));
        }
        if grad.len() != self.num_params() {
            return Err(dim_err("gradient length", self.num_params(), grad.len()));
        }
        let b = tape.batch;
        let mut g = cotangent.clone();
        for col in g.as_mut_slice().chunks_mut(self.output_dim()) {
            for (v, s) in col.iter_mut().zip(&self.output_scale) {
                *v *= s;
            }
        }
        for l in (0..self.layers()).rev() {
            let (inp, out) = (self.sizes[l], self.sizes[l + 1]);
            if self.activations[l] == Activation::Tanh {
                let a = &tape.h[l + 1].as_slice()[..out * b];
                let (gp, gt) = g.as_mut_slice().split_at_mut(out * b);
                let u: &[f64] = tape.u[l].as_ref().map_or(&[], |m| m.as_slice());
                {
                    let gt: &[f64] = gt;
                    gp.par_chunks_mut(out * COLUMN_CHUNK)
                        .enumerate()
                        .for_each(|(ci, gpc)| {
                            let start = ci * out * COLUMN_CHUNK;
                            let len = gpc.len();
                            let ac = &a[start..start + len];
                            for (e, (gv, av)) in gpc.iter_mut().zip(ac).enumerate() {
                                let s1 = 1.0 - av * av;
                                let s2 = -2.0 * av * s1;
                                let mut acc = *gv * s1;
                                for k in 0..tape.streams - 1 {
                                    let idx = k * out * b + start + e;
                                    acc += gt[idx] * u[idx] * s2;
                                }
                                *gv = acc;
                            }
                        });
                }
                scale_by_tanh_derivative(gt, a, out);
            }
            let woff = self.offsets[l];
            let boff = woff + out * inp;
            {
                let h = &tape.h[l];
                let wbar = &mut grad[woff..woff + out * inp];
                if out > 5 && inp > 5 && cols > 5 {
                    let ht = StridedView::from_slice_with_strides(h.as_slice(), cols, inp, inp, 1);
                    let gv = StridedView::from_slice_with_strides(g.as_slice(), out, cols, 1, out);
                    matmul(&gv, &ht, wbar, true);
                } else {
                    accumulate_abt(wbar, out, inp, g.as_slice(), h.as_slice(), cols);
                }
            }
            {
                let gb = &mut grad[boff..boff + out];
                for col in g.as_slice()[..out * b].chunks(out) {
                    for (acc, v) in gb.iter_mut().zip(col) {
                        *acc += v;
                    }
                }
            }
            if l > 0 {
                let wt = StridedView::from_slice_with_strides(
                    &self.params[woff..woff + out * inp],
                    inp,
                    out,
                    out,
                    1,
                );
                let gv = StridedView::from_slice_with_strides(g.as_slice(), out, cols, 1, out);
                let mut below = DMatrix::<f64>::zeros(inp, cols);
                matmul(&wt, &gv, below.as_mut_slice(), false);
                g = below;
            }
        }
        Ok(())
    }

    /// The output at one input x (no tangents).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] if x has the wrong length.
    pub fn eval(&self, x: &[f64]) -> Result<Vec<f64>, ContractionError> {
        let (out, _) = self.eval_jvp(x, &[])?;
        Ok(out)
    }

    /// The output at x and its directional derivatives (∂net/∂x) v_k along each `dirs[k]`.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] if x or a direction has the wrong length.
    pub fn eval_jvp(
        &self,
        x: &[f64],
        dirs: &[&[f64]],
    ) -> Result<(Vec<f64>, Vec<Vec<f64>>), ContractionError> {
        let d = self.sizes[0];
        if x.len() != d {
            return Err(dim_err("MLP input length", d, x.len()));
        }
        let mut stacked = DMatrix::<f64>::zeros(d, dirs.len() + 1);
        stacked.column_mut(0).copy_from_slice(x);
        for (k, v) in dirs.iter().enumerate() {
            if v.len() != d {
                return Err(dim_err("MLP tangent length", d, v.len()));
            }
            stacked.column_mut(k + 1).copy_from_slice(v);
        }
        let tape = self.forward(&stacked, 1)?;
        let o = tape.output();
        let primal = o.column(0).iter().copied().collect();
        let tangents = (0..dirs.len())
            .map(|k| o.column(k + 1).iter().copied().collect())
            .collect();
        Ok((primal, tangents))
    }
    /// Input Jacobians of a batch by **reverse mode**: one backward stream per output instead of
    /// one forward tangent per input (cheaper when d_out < the number of differentiated inputs,
    /// e.g. a scalar potential of a 3-state system). With a_{L} = s_out ⊙ e_m (stream m),
    ///
    /// ```text
    /// z̄_l = a_{l+1} ⊙ σ_l'(z_l),    a_l = W_lᵀ z̄_l,    ∂o_m/∂x = a_0 ⊘ s,
    /// ```
    ///
    /// `inputs` is d_in × B (raw inputs); the tape's [`JacobianTape::jacobian`] is
    /// d_in × d_out·B (column m·B + s: the gradient of output m at sample s). The output layer's
    /// primal is not computed (the Jacobian does not need it).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for a wrong input row count or an empty batch.
    pub fn input_jacobian(&self, inputs: &DMatrix<f64>) -> Result<JacobianTape, ContractionError> {
        let d_in = self.sizes[0];
        if inputs.nrows() != d_in {
            return Err(dim_err("MLP input rows", d_in, inputs.nrows()));
        }
        let batch = inputs.ncols();
        if batch == 0 {
            return Err(dim_err("MLP batch", 1, 0));
        }
        let n_l = self.layers();
        let m_out = self.output_dim();
        let mut h0 = inputs.clone();
        for col in h0.as_mut_slice().chunks_mut(d_in) {
            for ((v, off), s) in col
                .iter_mut()
                .zip(&self.input_offset)
                .zip(&self.input_scale)
            {
                *v = (*v - off) / s;
            }
        }
        // Primal activations h_1 … h_{L−1} (the hidden layers).
        let mut h = Vec::with_capacity(n_l);
        h.push(h0);
        for l in 0..n_l - 1 {
            let out = self.sizes[l + 1];
            let bias = self.bias(l);
            let mut z = DMatrix::<f64>::zeros(out, batch);
            z.gemm(1.0, &self.weight(l), &h[l], 0.0);
            let tanh = self.activations[l] == Activation::Tanh;
            z.as_mut_slice()
                .par_chunks_mut(out * COLUMN_CHUNK)
                .for_each(|chunk| {
                    for col in chunk.chunks_mut(out) {
                        for (v, b) in col.iter_mut().zip(bias) {
                            *v = if tanh { (*v + b).tanh() } else { *v + b };
                        }
                    }
                });
            h.push(z);
        }
        // Backward streams a_l (d_l × d_out·B), from a_L = s_out ⊙ e_m.
        let cols = m_out * batch;
        let mut a_top = DMatrix::<f64>::zeros(m_out, cols);
        for m in 0..m_out {
            for s_i in 0..batch {
                a_top[(m, m * batch + s_i)] = self.output_scale[m];
            }
        }
        let mut zbar: Vec<DMatrix<f64>> = vec![DMatrix::zeros(0, 0); n_l];
        let mut a: Vec<DMatrix<f64>> = vec![DMatrix::zeros(0, 0); n_l + 1];
        a[n_l] = a_top;
        for l in (0..n_l).rev() {
            let (inp, out) = (self.sizes[l], self.sizes[l + 1]);
            let mut zb = a[l + 1].clone();
            if l + 1 < n_l && self.activations[l] == Activation::Tanh {
                scale_by_tanh_derivative(zb.as_mut_slice(), h[l + 1].as_slice(), out);
            }
            let mut below = DMatrix::<f64>::zeros(inp, cols);
            below.gemm(1.0, &self.weight(l).transpose(), &zb, 0.0);
            zbar[l] = zb;
            a[l] = below;
        }
        let mut jac = std::mem::replace(&mut a[0], DMatrix::zeros(0, 0));
        for col in jac.as_mut_slice().chunks_mut(d_in) {
            for (v, s) in col.iter_mut().zip(&self.input_scale) {
                *v /= s;
            }
        }
        Ok(JacobianTape {
            batch,
            h,
            zbar,
            a,
            jac,
        })
    }

    /// Reverse pass of [`Mlp::input_jacobian`]: adds to `grad` (length [`Mlp::num_params`])
    /// the gradient of ⟨`jac_cotangent`, J⟩ with respect to the parameters, J̄ in the tape's
    /// layout (d_in × d_out·B). The adjoint of the backward sweep runs from the input upwards,
    ///
    /// ```text
    /// ā_0 = J̄ ⊘ s;   W̄_l += z̄_l ā_lᵀ,   z̿_l = W_l ā_l,   ā_{l+1} = z̿_l ⊙ σ_l',
    /// h̄_{l+1} += Σ_m z̿_l ⊙ a_{l+1} ⊙ (−2 h_{l+1})        (tanh: σ' = 1 − h²),
    /// ```
    ///
    /// then the ordinary reverse pass of the primal from the h̄: z̄ = h̄_{l+1} ⊙ σ_l',
    /// W̄_l += z̄ h_lᵀ, b̄_l += Σ_batch z̄, h̄_l += W_lᵀ z̄. The output bias gets no gradient
    /// (J does not depend on it).
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] if the cotangent, the tape or `grad` do not match.
    pub fn input_jacobian_backward(
        &self,
        tape: &JacobianTape,
        jac_cotangent: &DMatrix<f64>,
        grad: &mut [f64],
    ) -> Result<(), ContractionError> {
        let n_l = self.layers();
        let d_in = self.sizes[0];
        let b = tape.batch;
        let m_out = self.output_dim();
        let cols = m_out * b;
        if tape.a.len() != n_l + 1 || tape.h.len() != n_l || tape.h[0].nrows() != d_in {
            return Err(dim_err("Jacobian tape layers", n_l + 1, tape.a.len()));
        }
        if jac_cotangent.nrows() != d_in || jac_cotangent.ncols() != cols {
            return Err(dim_err(
                "Jacobian cotangent columns",
                cols,
                jac_cotangent.ncols(),
            ));
        }
        if grad.len() != self.num_params() {
            return Err(dim_err("gradient length", self.num_params(), grad.len()));
        }
        let mut abar = jac_cotangent.clone();
        for col in abar.as_mut_slice().chunks_mut(d_in) {
            for (v, s) in col.iter_mut().zip(&self.input_scale) {
                *v /= s;
            }
        }
        let mut hbar: Vec<DMatrix<f64>> =
            (0..n_l).map(|l| DMatrix::zeros(self.sizes[l], b)).collect();
        for l in 0..n_l {
            let (inp, out) = (self.sizes[l], self.sizes[l + 1]);
            let woff = self.offsets[l];
            // a_l = W_lᵀ z̄_l: W̄_l += z̄_l ā_lᵀ.
            accumulate_product_abt(
                &mut grad[woff..woff + out * inp],
                out,
                inp,
                &tape.zbar[l],
                &abar,
            );
            if l + 1 == n_l || self.activations[l] != Activation::Tanh {
                break;
            }
            let mut zbb = DMatrix::<f64>::zeros(out, cols);
            zbb.gemm(1.0, &self.weight(l), &abar, 0.0);
            let hp = tape.h[l + 1].as_slice();
            let al = tape.a[l + 1].as_slice();
            let hb = hbar[l + 1].as_mut_slice();
            for (ci, chunk) in zbb.as_slice().chunks(out * b).enumerate() {
                let ak = &al[ci * out * b..(ci + 1) * out * b];
                hb.par_chunks_mut(out * COLUMN_CHUNK)
                    .enumerate()
                    .for_each(|(cj, hc)| {
                        let start = cj * out * COLUMN_CHUNK;
                        for (e, hv) in hc.iter_mut().enumerate() {
                            let i = start + e;
                            *hv += chunk[i] * ak[i] * (-2.0 * hp[i]);
                        }
                    });
            }
            // ā_{l+1} = z̿_l ⊙ (1 − h²).
            scale_by_tanh_derivative(zbb.as_mut_slice(), hp, out);
            abar = zbb;
        }
        // Primal reverse through the hidden layers.
        for l in (0..n_l - 1).rev() {
            let (inp, out) = (self.sizes[l], self.sizes[l + 1]);
            let mut zp = std::mem::replace(&mut hbar[l + 1], DMatrix::zeros(0, 0));
            if self.activations[l] == Activation::Tanh {
                scale_by_tanh_derivative(zp.as_mut_slice(), tape.h[l + 1].as_slice(), out);
            }
            let woff = self.offsets[l];
            accumulate_product_abt(&mut grad[woff..woff + out * inp], out, inp, &zp, &tape.h[l]);
            let gb = &mut grad[woff + out * inp..woff + out * inp + out];
            for col in zp.as_slice().chunks(out) {
                for (acc, v) in gb.iter_mut().zip(col) {
                    *acc += v;
                }
            }
            if l > 0 {
                let mut below = DMatrix::<f64>::zeros(inp, b);
                below.gemm(1.0, &self.weight(l).transpose(), &zp, 0.0);
                hbar[l] += below;
            }
        }
        Ok(())
    }
}

/// The values of [`Mlp::input_jacobian`] that its reverse pass needs.
#[derive(Debug, Clone, PartialEq)]
pub struct JacobianTape {
    batch: usize,
    /// h_0 (normalised input) … h_{L−1}, d_l × B.
    h: Vec<DMatrix<f64>>,
    /// z̄_l, d_{l+1} × d_out·B.
    zbar: Vec<DMatrix<f64>>,
    /// a_l, d_l × d_out·B.
    a: Vec<DMatrix<f64>>,
    jac: DMatrix<f64>,
}

impl JacobianTape {
    /// B.
    pub fn batch(&self) -> usize {
        self.batch
    }

    /// ∂o/∂x, d_in × d_out·B (column m·B + s: gradient of output m at sample s).
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.jac
    }
}

/// C (m×n, column-major) += A Bᵀ for A (m×k) and B (n×k) column-major matrices (k ≥ 1),
/// through `gemm` when every size exceeds 5, else by rank-one updates.
fn accumulate_product_abt(c: &mut [f64], m: usize, n: usize, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    let k = a.ncols();
    if m > 5 && n > 5 && k > 5 {
        let bt = StridedView::from_slice_with_strides(b.as_slice(), k, n, n, 1);
        let av = StridedView::from_slice_with_strides(a.as_slice(), m, k, 1, m);
        matmul(&av, &bt, c, true);
    } else {
        accumulate_abt(c, m, n, a.as_slice(), b.as_slice(), k);
    }
}

/// A matrix view with arbitrary row and column strides (used for transposes without copies).
type StridedView<'a> = MatrixView<'a, f64, Dyn, Dyn, Dyn, Dyn>;

/// `out` (column-major, a.nrows × b.ncols) = A B, or += A B with `accumulate`.
///
/// When every dimension exceeds 5 nalgebra hands the strided operands straight to
/// `matrixmultiply::dgemm`; below that it would take its small-matrix fallback, which does not
/// handle non-unit row strides correctly, so the operands are copied to contiguous matrices
/// first (cheap at those sizes).
fn matmul(a: &StridedView<'_>, b: &StridedView<'_>, out: &mut [f64], accumulate: bool) {
    let (m, k) = a.shape();
    let n = b.ncols();
    let beta = if accumulate { 1.0 } else { 0.0 };
    let mut c = DMatrixViewMut::from_slice(out, m, n);
    if m > 5 && n > 5 && k > 5 {
        c.gemm(1.0, a, b, beta);
    } else {
        let prod = a.clone_owned() * b.clone_owned();
        if accumulate {
            c += prod;
        } else {
            c.copy_from(&prod);
        }
    }
}

/// `streams` ⊙= σ'(h) = 1 − h² for the tanh activations `h` of one layer (`rows` × B,
/// column-major), broadcast over the stacked stream blocks of `streams` (each shaped as `h`):
/// the tangent and cotangent factor of every tanh layer, in fixed column chunks over rayon
/// (element-wise, so the split does not change the result).
fn scale_by_tanh_derivative(streams: &mut [f64], h: &[f64], rows: usize) {
    let chunk = (rows * COLUMN_CHUNK).max(1);
    for block in streams.chunks_mut(h.len().max(1)) {
        block
            .par_chunks_mut(chunk)
            .zip(h.par_chunks(chunk))
            .for_each(|(bc, hc)| {
                for (v, a) in bc.iter_mut().zip(hc) {
                    *v *= 1.0 - a * a;
                }
            });
    }
}

/// C (m×n, column-major) += A Bᵀ for column-major A (m×k) and B (n×k), by rank-one updates in
/// k order (for the thin layers, where a transposed copy for `gemm` would cost more than the
/// product).
fn accumulate_abt(c: &mut [f64], m: usize, n: usize, a: &[f64], b: &[f64], k: usize) {
    for (ac, bc) in a.chunks(m).zip(b.chunks(n)).take(k) {
        for (cj, bj) in c.chunks_mut(m).zip(bc) {
            for (cv, av) in cj.iter_mut().zip(ac) {
                *cv += av * bj;
            }
        }
    }
}

/// Parameter offsets of each layer and the total count.
fn layout(sizes: &[usize]) -> (Vec<usize>, usize) {
    let mut offsets = Vec::with_capacity(sizes.len() - 1);
    let mut total = 0;
    for w in sizes.windows(2) {
        offsets.push(total);
        total += w[0] * w[1] + w[1];
    }
    (offsets, total)
}

/// The values of a forward pass that the reverse pass needs: every layer's stacked activations
/// h_l (primal and tangents, d_l × (K+1)B) and the tangent pre-activations u_l of the tanh
/// layers.
#[derive(Debug, Clone, PartialEq)]
pub struct Tape {
    batch: usize,
    streams: usize,
    h: Vec<DMatrix<f64>>,
    u: Vec<Option<DMatrix<f64>>>,
    out: DMatrix<f64>,
}

impl Tape {
    /// B, the number of samples.
    pub fn batch(&self) -> usize {
        self.batch
    }

    /// K, the number of tangents per sample.
    pub fn tangents(&self) -> usize {
        self.streams - 1
    }

    /// The network output, d_out × (K+1)B (primal columns first, then each tangent block).
    pub fn output(&self) -> &DMatrix<f64> {
        &self.out
    }

    /// Output column of sample `s` in stream `k` (0 = primal, k ≥ 1 = tangent k − 1).
    pub fn column(&self, stream: usize, s: usize) -> usize {
        stream * self.batch + s
    }

    /// The tape restricted to the samples `rows` (in that order, repeats allowed), so that a
    /// reverse pass costs |rows| instead of B samples.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for an empty `rows` or an index ≥ B.
    pub fn select(&self, rows: &[usize]) -> Result<Tape, ContractionError> {
        if rows.is_empty() {
            return Err(dim_err("selected rows", 1, 0));
        }
        if let Some(&r) = rows.iter().find(|&&r| r >= self.batch) {
            return Err(dim_err(
                "selected row index (must be < batch)",
                self.batch,
                r,
            ));
        }
        let gather = |m: &DMatrix<f64>, streams: usize| {
            let d = m.nrows();
            let mut out = DMatrix::<f64>::zeros(d, streams * rows.len());
            for q in 0..streams {
                for (j, &r) in rows.iter().enumerate() {
                    out.column_mut(q * rows.len() + j)
                        .copy_from(&m.column(q * self.batch + r));
                }
            }
            out
        };
        Ok(Tape {
            batch: rows.len(),
            streams: self.streams,
            h: self.h.iter().map(|m| gather(m, self.streams)).collect(),
            u: self
                .u
                .iter()
                .map(|m| m.as_ref().map(|m| gather(m, self.streams - 1)))
                .collect(),
            out: gather(&self.out, self.streams),
        })
    }
}
/// The network input [y, ψ(t)] of the neural metric and potential (y alone without ψ).
pub(crate) fn network_input<const K: usize, const M: usize>(
    y: &nalgebra::SVector<f64, K>,
    psi: Option<fn(f64) -> nalgebra::SVector<f64, M>>,
    t: f64,
) -> Vec<f64> {
    let mut v: Vec<f64> = y.iter().copied().collect();
    if let Some(psi) = psi {
        v.extend(psi(t).iter());
    }
    v
}
