//! Wendland's compactly supported radial functions ψ_{l,k} (notes A2).
//!
//! The scalar kernel of the collocation is φ(x − y) = ψ_{l,k}(‖x − y‖ / R), with R the support
//! radius (R = 1/c in the notes' notation). It is strictly positive definite on ℝⁿ for
//! l ≥ ⌊n/2⌋ + k + 1, lies in C^{2k}(ℝⁿ) and its native space is the Sobolev space
//! H^{n/2 + k + 1/2}(ℝⁿ) (Wendland 2005, Thm 9.13 and 10.35).
//!
//! Closed forms, with r ∈ [0, 1], (·)₊ = max(·, 0), e = l + k, **normalised so ψ(0) = 1** (the
//! notes drop constant factors; a common factor scales the Gram matrix and the coefficients
//! inversely and leaves the collocated metric S unchanged):
//!
//! | k | ψ_{l,k}(r) · ψ_{l,k}(0) | ψ(0) before normalising |
//! |---|---|---|
//! | 0 | (1−r)₊^l | 1 |
//! | 1 | (1−r)₊^{l+1} ((l+1) r + 1) | 1 |
//! | 2 | (1−r)₊^{l+2} ((l²+4l+3) r² + (3l+6) r + 3) | 3 |
//! | 3 | (1−r)₊^{l+3} ((l³+9l²+23l+15) r³ + (6l²+36l+45) r² + (15l+45) r + 15) | 15 |
//!
//! For n = 2 and the default k = 3 (l = 5) this is ψ_{5,3}(r) = (1−r)₊⁸ (32r³ + 25r² + 8r + 1).
//!
//! Writing ψ = (1−r)^e p(r), the derivative used by [`Wendland::dpsi`] is the product rule
//! ψ'(r) = (1−r)^{e−1} [(1−r) p'(r) − e p(r)] for r < 1 and 0 for r ≥ 1. (For k ≥ 1 it equals
//! −r · const · ψ_{l+1,k−1}(r), so ψ'(0) = 0.) The discrete-time operator L_ρ has no
//! derivatives, so the collocation itself needs kernel **values only**; ψ' is provided for
//! completeness and tests.

use crate::CollocationError;

/// A Wendland function ψ_{l,k} with its support radius R (units of the state x).
///
/// The kernel is φ(x − y) = ψ_{l,k}(‖x − y‖ / R); see the [module docs](self) for the closed
/// forms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wendland {
    dim: usize,
    l: u32,
    k: u32,
    support_radius: f64,
    /// Coefficients of p(r) in increasing powers, normalised so p(0) = 1.
    poly: [f64; 4],
}

impl Wendland {
    /// The Wendland function for state dimension `dim` with smoothness parameter `k` ∈ {0,1,2,3}
    /// and l = ⌊dim/2⌋ + k + 1 (the smallest l that is positive definite on ℝ^dim), with support
    /// radius `support_radius` (> 0, finite; the notes' 1/c).
    ///
    /// # Errors
    /// [`CollocationError::BadParameter`] for `dim` = 0, `k` > 3 or a support radius that is not
    /// finite and positive.
    pub fn new(dim: usize, k: u32, support_radius: f64) -> Result<Self, CollocationError> {
        if dim == 0 {
            return Err(CollocationError::BadParameter {
                name: "dim",
                value: 0.0,
                why: "the state dimension must be at least 1",
            });
        }
        if k > 3 {
            return Err(CollocationError::BadParameter {
                name: "k",
                value: f64::from(k),
                why: "Wendland smoothness k must be 0, 1, 2 or 3",
            });
        }
        if !(support_radius.is_finite() && support_radius > 0.0) {
            return Err(CollocationError::BadParameter {
                name: "support_radius",
                value: support_radius,
                why: "the support radius must be finite and > 0",
            });
        }
        let half = u32::try_from(dim / 2).map_err(|_| CollocationError::BadParameter {
            name: "dim",
            value: dim as f64,
            why: "the state dimension is too large",
        })?;
        let l = half + k + 1;
        let lf = f64::from(l);
        let poly = match k {
            0 => [1.0, 0.0, 0.0, 0.0],
            1 => [1.0, lf + 1.0, 0.0, 0.0],
            2 => [
                1.0,
                (3.0 * lf + 6.0) / 3.0,
                (lf * lf + 4.0 * lf + 3.0) / 3.0,
                0.0,
            ],
            _ => [
                1.0,
                (15.0 * lf + 45.0) / 15.0,
                (6.0 * lf * lf + 36.0 * lf + 45.0) / 15.0,
                (lf * lf * lf + 9.0 * lf * lf + 23.0 * lf + 15.0) / 15.0,
            ],
        };
        Ok(Self {
            dim,
            l,
            k,
            support_radius,
            poly,
        })
    }

    /// The notes' default for state dimension `dim`: k = 3 (ψ_{5,3} for dim = 2, 3).
    ///
    /// # Errors
    /// As [`Wendland::new`].
    pub fn default_k3(dim: usize, support_radius: f64) -> Result<Self, CollocationError> {
        Self::new(dim, 3, support_radius)
    }

    /// The state dimension the kernel was built for.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Wendland index l = ⌊dim/2⌋ + k + 1.
    pub fn l(&self) -> u32 {
        self.l
    }

    /// Smoothness index k (the kernel is C^{2k}).
    pub fn k(&self) -> u32 {
        self.k
    }

    /// Support radius R (= 1/c): φ(x − y) = 0 for ‖x − y‖ ≥ R.
    pub fn support_radius(&self) -> f64 {
        self.support_radius
    }

    /// Order τ = dim/2 + k + 1/2 of the Sobolev space H^τ(ℝ^dim) that is the kernel's native
    /// space.
    pub fn native_space_order(&self) -> f64 {
        self.dim as f64 / 2.0 + f64::from(self.k) + 0.5
    }

    fn exponent(&self) -> i32 {
        // l + k ≤ dim/2 + 7 fits i32 for any realistic dimension; saturate otherwise.
        i32::try_from(self.l + self.k).unwrap_or(i32::MAX)
    }

    /// ψ_{l,k}(r) on the unit support (normalised, ψ(0) = 1); 0 for r ≥ 1. Negative or
    /// non-finite r give NaN-free results: r is taken as |r|, NaN maps to 0.
    pub fn psi(&self, r: f64) -> f64 {
        let r = r.abs();
        if r.is_nan() || r >= 1.0 {
            return 0.0;
        }
        let p = &self.poly;
        let poly = p[0] + r * (p[1] + r * (p[2] + r * p[3]));
        (1.0 - r).powi(self.exponent()) * poly
    }

    /// dψ_{l,k}/dr on the unit support; 0 for r ≥ 1 (taken at |r|, NaN maps to 0).
    pub fn dpsi(&self, r: f64) -> f64 {
        let r = r.abs();
        if r.is_nan() || r >= 1.0 {
            return 0.0;
        }
        let p = &self.poly;
        let e = self.exponent();
        let poly = p[0] + r * (p[1] + r * (p[2] + r * p[3]));
        let dpoly = p[1] + r * (2.0 * p[2] + r * 3.0 * p[3]);
        (1.0 - r).powi(e - 1) * ((1.0 - r) * dpoly - f64::from(e) * poly)
    }

    /// φ at distance `dist` = ‖x − y‖: ψ(dist / R).
    pub fn phi(&self, dist: f64) -> f64 {
        self.psi(dist / self.support_radius)
    }

    /// φ from the squared distance, with an early exit outside the support (no square root).
    #[inline]
    pub(crate) fn phi_sq(&self, dist2: f64, support2: f64) -> f64 {
        if dist2 >= support2 {
            0.0
        } else {
            self.psi(dist2.sqrt() / self.support_radius)
        }
    }
}
