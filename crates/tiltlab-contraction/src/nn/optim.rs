//! Adam and AdamW (thesis §5.4.4: Adam \[37\] for the metric network, AdamW \[38\] for the
//! controller network) and the cosine learning-rate schedule of the reference codes.
//!
//! The update is PyTorch's (`torch.optim.Adam`/`AdamW`, non-`amsgrad`, non-fused), in its order
//! of operations, step t = 1, 2, …:
//!
//! ```text
//! θ ← θ (1 − lr·wd)                         (AdamW only: decoupled weight decay)
//! m ← β₁ m + (1 − β₁) g,   v ← β₂ v + (1 − β₂) g²
//! θ ← θ − (lr / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε)
//! ```
//!
//! with the defaults β₁ = 0.9, β₂ = 0.999, ε = 1e-8 and, for AdamW, wd = 0.01 (PyTorch's
//! default; the thesis gives no value, `docs/decisions.md` Q12).

use crate::ContractionError;

/// Hyper-parameters of [`Adam`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamConfig {
    /// β₁ (default 0.9).
    pub beta1: f64,
    /// β₂ (default 0.999).
    pub beta2: f64,
    /// ε (default 1e-8).
    pub eps: f64,
    /// Decoupled weight decay wd (0 = Adam; AdamW's default is 0.01).
    pub weight_decay: f64,
}

impl Default for AdamConfig {
    /// Adam: β = (0.9, 0.999), ε = 1e-8, no weight decay.
    fn default() -> Self {
        AdamConfig {
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay: 0.0,
        }
    }
}

impl AdamConfig {
    /// AdamW with PyTorch's default weight decay 0.01.
    pub fn adamw() -> Self {
        AdamConfig {
            weight_decay: 0.01,
            ..Self::default()
        }
    }

    /// Checks the ranges: β ∈ [0, 1), ε > 0, wd ≥ 0, all finite.
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] naming the first bad value.
    pub fn validate(&self) -> Result<(), ContractionError> {
        for (name, value) in [("beta1", self.beta1), ("beta2", self.beta2)] {
            if !(value.is_finite() && (0.0..1.0).contains(&value)) {
                return Err(ContractionError::BadParameter {
                    name,
                    value,
                    why: "Adam betas must lie in [0, 1)",
                });
            }
        }
        if !(self.eps.is_finite() && self.eps > 0.0) {
            return Err(ContractionError::BadParameter {
                name: "eps",
                value: self.eps,
                why: "Adam epsilon must be finite and positive",
            });
        }
        if !(self.weight_decay.is_finite() && self.weight_decay >= 0.0) {
            return Err(ContractionError::BadParameter {
                name: "weight_decay",
                value: self.weight_decay,
                why: "weight decay must be finite and non-negative",
            });
        }
        Ok(())
    }
}

/// Adam/AdamW state for a flat parameter vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    config: AdamConfig,
    m: Vec<f64>,
    v: Vec<f64>,
    t: u64,
}

impl Adam {
    /// Zero moments for `len` parameters.
    ///
    /// # Errors
    /// As [`AdamConfig::validate`].
    pub fn new(len: usize, config: AdamConfig) -> Result<Self, ContractionError> {
        config.validate()?;
        Ok(Adam {
            config,
            m: vec![0.0; len],
            v: vec![0.0; len],
            t: 0,
        })
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// One update of `params` with gradient `grad` at learning rate `lr`.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] if the lengths differ from the state's.
    pub fn step(
        &mut self,
        params: &mut [f64],
        grad: &[f64],
        lr: f64,
    ) -> Result<(), ContractionError> {
        if params.len() != self.m.len() {
            return Err(ContractionError::Dimension {
                what: "Adam parameter length",
                expected: self.m.len(),
                got: params.len(),
            });
        }
        if grad.len() != self.m.len() {
            return Err(ContractionError::Dimension {
                what: "Adam gradient length",
                expected: self.m.len(),
                got: grad.len(),
            });
        }
        self.t += 1;
        let c = self.config;
        let t = self.t as f64;
        let bc1 = 1.0 - c.beta1.powf(t);
        let bc2_sqrt = (1.0 - c.beta2.powf(t)).sqrt();
        let step_size = lr / bc1;
        let decay = 1.0 - lr * c.weight_decay;
        for (((p, &g), m), v) in params
            .iter_mut()
            .zip(grad)
            .zip(self.m.iter_mut())
            .zip(self.v.iter_mut())
        {
            if c.weight_decay != 0.0 {
                *p *= decay;
            }
            *m = c.beta1 * *m + (1.0 - c.beta1) * g;
            *v = c.beta2 * *v + (1.0 - c.beta2) * g * g;
            let denom = v.sqrt() / bc2_sqrt + c.eps;
            *p -= step_size * *m / denom;
        }
        Ok(())
    }
}

/// Learning-rate schedule over epochs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LrSchedule {
    /// lr_e = lr₀.
    Constant,
    /// PyTorch `CosineAnnealingLR` with T_max = the number of epochs and η_min = 0, stepped once
    /// per epoch (both reference codes): lr_e = lr₀ (1 + cos(π e / T_max)) / 2.
    Cosine,
}

impl LrSchedule {
    /// The learning rate of epoch `epoch` (0-based) of `epochs`.
    pub fn rate(&self, lr0: f64, epoch: usize, epochs: usize) -> f64 {
        match self {
            LrSchedule::Constant => lr0,
            LrSchedule::Cosine => {
                let tmax = epochs.max(1) as f64;
                0.5 * lr0 * (1.0 + (std::f64::consts::PI * epoch as f64 / tmax).cos())
            }
        }
    }
}
