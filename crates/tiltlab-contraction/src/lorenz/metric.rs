//! The analytic Killing metric of the Lorenz system (5.34): P(x) = DΦ(x)ᵀ P̃ DΦ(x) with a
//! constant P̃ ≻ 0 in the straightening coordinates ξ = Φ(x) of [`crate::lorenz`], the
//! state-feedback potential u_f(x) = e₁ᵀ P̃ Φ(x), and the output potential u_f(y) = p̃₁₁ y.

use nalgebra::{Matrix3, SMatrix, Vector1, Vector3};

use super::system::{dphi, dphi_dx1, phi};
use crate::ContractionError;
use crate::metric::{
    ContractionMetric, FeedbackPotential, OutputPotential, check_spd, symmetric_eigenvalues,
};

/// The analytic Lorenz metric P(x) = DΦ(x)ᵀ P̃ DΦ(x) (docs/decisions.md, "Lorenz straightening coordinates"), with the
/// straightening map Φ of [`crate::lorenz`] (DΦ g = e₁) and a constant P̃ = P̃ᵀ ≻ 0:
///
/// - Killing (5.15): L_g P = DΦᵀ (L_{e₁} P̃) DΦ = 0 exactly (a constant metric along a
///   constant field);
/// - integrability (5.16): u_f(x) = e₁ᵀ P̃ Φ(x) has ∂u_f/∂x = e₁ᵀ P̃ DΦ = gᵀ DΦᵀ P̃ DΦ = gᵀ P;
/// - (5.38) with y = x₁ holds iff P̃ e₁ = p̃₁₁ e₁, with u_f(y) = p̃₁₁ y
///   ([`LorenzMetric::output_potential`]);
/// - partials: ∂P/∂x₁ = D′ᵀ P̃ DΦ + DΦᵀ P̃ D′ with D′ = ∂DΦ/∂x₁ = −cos x₁ e₂e₁ᵀ; ∂P/∂x₂ =
///   ∂P/∂x₃ = ∂P/∂t = 0;
/// - geodesics are straight lines in ξ, so the Riemannian distance is
///   d(x, z) = ‖Φ(x) − Φ(z)‖_P̃ ([`LorenzMetric::geodesic_distance`]);
/// - bounds (5.14b): p̲ I ⪯ P(x) ⪯ p̄ I hold globally because DΦ depends on sin x₁ only.
///
/// The default weights are [`LorenzMetric::thesis_choice`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LorenzMetric {
    p_tilde: Matrix3<f64>,
}

impl Default for LorenzMetric {
    /// [`LorenzMetric::thesis_choice`].
    fn default() -> Self {
        Self::thesis_choice()
    }
}

impl LorenzMetric {
    /// Weight of ξ₂ and ξ₃ in [`LorenzMetric::thesis_choice`].
    pub const DEFAULT_WEIGHT: f64 = 0.02;

    /// P̃ = diag(1, w, w) with w = [`LorenzMetric::DEFAULT_WEIGHT`] = 0.02 (our choice). In
    /// ξ the (ξ₂, ξ₃) block of the drift Jacobian has the negative-definite symmetric part
    /// diag(−1 − σ(2 + sin x₁), −β) for every x, so ρ only has to dominate the couplings of
    /// ξ₁ into ξ₂, ξ₃, which grow with the state; the weight w scales their contribution
    /// (≈ w·coupling²) against ξ₁'s own term. Smallest ρ certifying λ = 2 on a 41³ grid of
    /// the box [−25, 25]×[−35, 35]×[−5, 55]: w = 1: ≈ 1.1e4, 0.1: ≈ 1456, 0.05: ≈ 954,
    /// 0.03: ≈ 779, 0.02: ≈ 736, 0.01: ≈ 860. Smaller w also raises the overshoot factor √(p̄/p̲) of
    /// (5.33)/(5.40) (≈ 8.4 at w = 0.02).
    pub fn thesis_choice() -> Self {
        LorenzMetric {
            p_tilde: Matrix3::from_diagonal(&Vector3::new(
                1.0,
                Self::DEFAULT_WEIGHT,
                Self::DEFAULT_WEIGHT,
            )),
        }
    }

    /// P̃ = I (u_f = x₁).
    pub fn identity() -> Self {
        LorenzMetric {
            p_tilde: Matrix3::identity(),
        }
    }

    /// P̃ = diag(1, w₂, w₃).
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] unless both weights are finite and positive.
    pub fn diagonal(w2: f64, w3: f64) -> Result<Self, ContractionError> {
        for (name, value) in [("w2", w2), ("w3", w3)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ContractionError::BadParameter {
                    name,
                    value,
                    why: "metric weights must be finite and positive",
                });
            }
        }
        Ok(LorenzMetric {
            p_tilde: Matrix3::from_diagonal(&Vector3::new(1.0, w2, w3)),
        })
    }

    /// Any constant P̃ = P̃ᵀ ≻ 0 in ξ.
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for non-finite or asymmetric entries,
    /// [`ContractionError::Singular`] if P̃ is not positive definite.
    pub fn new(p_tilde: Matrix3<f64>) -> Result<Self, ContractionError> {
        check_spd("LorenzMetric P̃", &p_tilde)?;
        Ok(LorenzMetric { p_tilde })
    }

    /// P̃.
    pub fn p_tilde(&self) -> &Matrix3<f64> {
        &self.p_tilde
    }

    /// d(x, z) = √((Φ(x) − Φ(z))ᵀ P̃ (Φ(x) − Φ(z))), the Riemannian distance of P.
    pub fn geodesic_distance(&self, x: &Vector3<f64>, z: &Vector3<f64>) -> f64 {
        let d = phi(x) - phi(z);
        (d.transpose() * self.p_tilde * d)[0].max(0.0).sqrt()
    }

    /// Global bounds (p̲, p̄) of (5.14b): the extreme eigenvalues of P(x) over x₁ (P depends on
    /// sin x₁ only), from a scan of 2001 values of sin x₁ ∈ [−1, 1].
    pub fn bounds(&self) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for i in 0..=2000 {
            let s = -1.0 + 2.0 * f64::from(i) / 2000.0;
            let x1 = s.asin();
            let ev = symmetric_eigenvalues(&self.metric(&Vector3::new(x1, 0.0, 0.0), 0.0));
            lo = lo.min(ev[0]);
            hi = hi.max(ev[2]);
        }
        (lo, hi)
    }

    /// The output-feedback potential u_f(y) = p̃₁₁ y for y = h(x) = x₁, which satisfies
    /// (5.38) exactly.
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] if P̃ e₁ is not parallel to e₁ (then e₁ᵀ P̃ Φ(x)
    /// depends on x₂ or x₃ and no u_f(x₁) is integrable).
    pub fn output_potential(&self) -> Result<LorenzOutputPotential, ContractionError> {
        let p11 = self.p_tilde[(0, 0)];
        for value in [self.p_tilde[(0, 1)], self.p_tilde[(0, 2)]] {
            if value.abs() > 1e-12 * p11 {
                return Err(ContractionError::BadParameter {
                    name: "P̃ off-diagonal entry of row 1",
                    value,
                    why: "output feedback with y = x₁ needs P̃ e₁ parallel to e₁",
                });
            }
        }
        Ok(LorenzOutputPotential { gain: p11 })
    }
}

impl ContractionMetric<3> for LorenzMetric {
    fn metric(&self, x: &Vector3<f64>, _t: f64) -> Matrix3<f64> {
        let d = dphi(x);
        d.transpose() * self.p_tilde * d
    }

    fn partials(&self, x: &Vector3<f64>, _t: f64) -> [Matrix3<f64>; 3] {
        let d = dphi(x);
        let dd = dphi_dx1(x);
        let a = dd.transpose() * self.p_tilde * d;
        [a + a.transpose(), Matrix3::zeros(), Matrix3::zeros()]
    }

    fn time_partial(&self, _x: &Vector3<f64>, _t: f64) -> Matrix3<f64> {
        Matrix3::zeros()
    }
}

impl FeedbackPotential<3, 1> for LorenzMetric {
    /// u_f(x) = e₁ᵀ P̃ Φ(x).
    fn potential(&self, x: &Vector3<f64>, _t: f64) -> Vector1<f64> {
        Vector1::new((self.p_tilde.row(0) * phi(x))[0])
    }

    /// ∂u_f/∂x = e₁ᵀ P̃ DΦ(x).
    fn gradient(&self, x: &Vector3<f64>, _t: f64) -> SMatrix<f64, 1, 3> {
        self.p_tilde.row(0) * dphi(x)
    }
}

/// u_f(y) = k y for the Lorenz output y = x₁ (k = p̃₁₁ of the metric it came from).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LorenzOutputPotential {
    gain: f64,
}

impl LorenzOutputPotential {
    /// k.
    pub fn gain(&self) -> f64 {
        self.gain
    }
}

impl OutputPotential<1, 1> for LorenzOutputPotential {
    fn potential(&self, y: &Vector1<f64>, _t: f64) -> Vector1<f64> {
        Vector1::new(self.gain * y[0])
    }

    fn gradient(&self, _y: &Vector1<f64>, _t: f64) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(self.gain)
    }
}
