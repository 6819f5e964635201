//! Hierarchical controller (HC), thesis §4.4: position tracking has priority, the attitude is
//! regulated towards an internal *desired* orientation q_d that the force loop is free to move
//! (Remark 4.4.2).
//!
//! # Allocation (4.8)
//!
//! With F̄ (n × (n−3)) an orthonormal basis of ker F and H = F̄F̄ᵀ,
//!
//! ```text
//! M_H^† = H Mᵀ (M H Mᵀ)⁻¹          (4.8)   needs rank(M F̄) = 3
//! ū(d*) = B (F B)⁺ d*                      B an orthonormal basis of ker M
//! u     = M_H^† τ_r + ū(d*) f_c    (4.8)   ⇒  F u = d* f_c,  M u = τ_r
//! ```
//!
//! F M_H^† = F F̄ (…) = 0 and M M_H^† = I, so the moment part produces no force; ū ∈ ker M with
//! F ū = d\* produces no moment. For n > 6, B (F B)⁺ d\* is the minimum-norm such ū (B is
//! orthonormal). rank(M F̄) = 3 already holds at β = 0 for the thesis hexarotor (the text ties
//! the existence of H to β ≠ 0; see the test `rank_m_fbar_is_three_at_beta_zero`).
//!
//! # Force loop (4.9)–(4.12)
//!
//! All vectors in 𝓕_W unless marked "body"; R_r = R(q_r), R_d = R(q_d), body → world.
//!
//! ```text
//! d   = R_rᵀ (m g e₃ + m p̈_r),   d* = d/‖d‖   (body of the reference frame)         (4.9)
//! F_r = m g e₃ + m p̈_r − k_pp e_p − k_pd e_v,  e_p = p − p_r, e_v = v − v_r           (4.10)
//! F_Δ = R_d d* f_c − F_r                                  (force mismatch)
//! ν   = (k_pd k_pp/m) e_p + (k_pd²/m − k_pp) e_v − (k_pd/m + k_Δ) F_Δ + m p⃛_r
//!       − R_d ḋ* f_c                       (last term: option)    (4.12), corrected below
//! ω_d = (1/f_c) [d*]× R_dᵀ ν − k_q d* d*ᵀ s′ε′_Δ,  q′_Δ = q_r⁻¹ ∘ q_d = [η′_Δ, ε′_Δ]    (4.11a)
//! ḟ_c = (R_d d*)ᵀ ν                                                                   (4.11b)
//! ```
//!
//! with s′ = sign(η′_Δ) (double cover) and ω_d the body-frame angular velocity of the desired
//! frame, Ṙ_d = R_d \[ω_d\]×.
//!
//! **(4.12) as printed is wrong.** Its last term reads −m p̈_r. Deriving Remark 4.4.1 again
//! ((4.13)–(4.14)): when q = q_d, m ė_v = F_Δ − k_pp e_p − k_pd e_v, so
//! Ḟ_r = m p⃛_r − k_pp e_v − (k_pd/m)(F_Δ − k_pp e_p − k_pd e_v). The choice (4.11) gives
//! d/dt(R_d d\* f_c) = ν + R_d ḋ\* f_c (the two parts are (4.14a) and (4.14b): R_d\[ω_d\]×d\* f_c =
//! (I − R_d d\* d\*ᵀ R_dᵀ) ν, and the k_q part is along d\*, so it does not move the force).
//! Hence Ḟ_Δ = ν + R_d ḋ\* f_c − Ḟ_r, and Ḟ_Δ = −k_Δ F_Δ requires the ν above: the feed-forward
//! is **+m p⃛_r (jerk)**, not −m p̈_r. (4.14c) has the same slip (+m p̈_r for −m p⃛_r), and the
//! Remark's "F_Δ = R(q_d) d\* ḟ_c − F_r" means f_c, not ḟ_c. The code implements the derived law.
//!
//! **ḋ\*.** The thesis treats d\* as constant, but it turns with q_r and p̈_r:
//! ḋ = −ω_r × d + R_rᵀ m p⃛_r, ḋ\* = (I − d\* d\*ᵀ) ḋ/‖d‖ (ω_r body). With
//! [`HcOptions::compensate_d_star_rate`] (default `true`) ν subtracts R_d ḋ\* f_c so that
//! Ḟ_Δ = −k_Δ F_Δ holds exactly under ideal conditions; with `false` the law is the thesis's and
//! Ḟ_Δ = −k_Δ F_Δ + R_d ḋ\* f_c.
//!
//! **Reference-rate feed-forward (option, not in the thesis).** Only the component of ω_d along
//! d\* is free (it does not move the force direction R_d d\*). The thesis fills it with the
//! proportional term −k_q d\*d\*ᵀε′_Δ alone, which makes q_d lag a rotating q_r (e.g. a yaw ramp)
//! by 2 asin(|ω_r·d\*|/k_q) ≈ 2ψ̇_r/k_q — the steady attitude error proportional to the ramp
//! slope of §4.5's scenario C (test `yaw_ramp_lag_is_two_asin_rate_over_k_q`).
//! [`HcOptions::reference_rate_feedforward`] (default `false`, the thesis's law) adds
//! d\* d\*ᵀ R(q′_Δ)ᵀ ω_r, the reference's angular velocity in the desired frame projected on d\*,
//! which removes that lag and leaves Remark 4.4.1 intact.
//!
//! # Attitude loop ("as in \[5\]", not given in the thesis; docs/decisions.md)
//!
//! A quaternion PD with feed-forward that drives q_Δ = q_d⁻¹ ∘ q = [η_Δ, ε_Δ] to the identity
//! (Remark 4.4.2: towards q_d, not q_r). With R_Δ = R(q_Δ) the desired rate in the body frame is
//! ω_d^B = R_Δᵀ ω_d and, s = sign(η_Δ),
//!
//! ```text
//! τ_r = ω × J ω + J (R_Δᵀ ω̇_d − ω × ω_d^B) − k_R s ε_Δ − k_ω (ω − ω_d^B)
//! ```
//!
//! This is the form of docs/decisions.md τ_r = ω×Jω + Jω̇_d − k_R ε_Δ − k_ω(ω − ω_d) written in the body
//! frame exactly (the two coincide when q = q_d). With ω̃ = ω − ω_d^B the closed loop is
//! J dω̃/dt = −k_R s ε_Δ − k_ω ω̃, and V = ½ ω̃ᵀJω̃ + 2 k_R (1 − s η_Δ) has V̇ = −k_ω ‖ω̃‖².
//! ω̇_d is the backward difference of ω_d between successive updates, (ω_d,k − ω_d,k−1)/dt
//! (0 at the first update after construction, [`HierarchicalController::reset`] or
//! [`HierarchicalController::set_internal_state`]); an analytic ω̇_d would need ν̇, i.e. the
//! plant's actual acceleration and the reference's snap, which [`crate::ReferenceSample`] does
//! not carry.
//!
//! # Sampled-data implementation
//!
//! At each [`Controller::update`] (sampling instant t = `meas.t`, period `dt`):
//!
//! 1. the reference is sampled at `meas.t` (not at the measurement stamp: the controller does not
//!    know the feedback delay);
//! 2. on the first update the internal states are initialised consistently, F_Δ = 0:
//!    f_c = ‖F_r‖ and q_d = q_a ∘ q₀ with q_a the smallest world rotation taking R(q₀) d\* to
//!    F_r/‖F_r‖ (so R_d d\* = F_r/‖F_r‖), q₀ the measured attitude (default) or q_r
//!    ([`HcOptions::init_q_d_from_measurement`]); at a consistent start q_d = q_r either way;
//! 3. F_r, F_Δ, ν, ω_d, ḟ_c, τ_r and u are computed from the current (f_c, q_d);
//! 4. the internal states advance to t + dt: f_c ← max(f_c + dt ḟ_c, f_min) (forward Euler;
//!    f_min = [`HcOptions::f_c_min_ratio`] · m g keeps 1/f_c in (4.11a) bounded, and while it is
//!    active the ideal-case property of Remark 4.4.1 does not hold), q_d ← q_d ∘ exp(½ ω_d dt)
//!    (the exact rotation for constant ω_d), renormalised.
//!
//! The command is the **unsaturated** u (the loop saturates it). `update` does not allocate: all
//! matrices are precomputed in [`HcAllocation`].

mod allocation;
#[cfg(test)]
mod tests;

pub use allocation::{HcAllocation, MatrixNx3};

use nalgebra::{Matrix3, Unit, UnitQuaternion, Vector3};
use tiltlab_model::Platform;
use tiltlab_sim::{Controller, ControllerError, Measurement};

use crate::{ControlError, Reference};

/// Gains of the HC. The thesis gives none; the defaults are tuned for
/// [`tiltlab_model::presets::ch4_platform`] (m = 3.5 kg, J = diag(0.11, 0.11, 0.20) kg·m²),
/// see [`HcGains::default`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HcGains {
    /// k_pp (N/m), position gain of F_r (4.10). ≥ 0.
    pub k_pp: f64,
    /// k_pd (N·s/m), velocity gain of F_r (4.10). > 0.
    pub k_pd: f64,
    /// k_Δ (1/s), decay rate of the force mismatch, Ḟ_Δ = −k_Δ F_Δ (4.12, Remark 4.4.1). ≥ 0.
    pub k_delta: f64,
    /// k_q (rad/s per unit of ε′_Δ), regulation of q_d towards q_r about d\* (4.11a). ≥ 0.
    pub k_q: f64,
    /// k_R (N·m per unit of ε_Δ), attitude proportional gain. > 0.
    pub k_r: f64,
    /// k_ω (N·m·s/rad), attitude rate gain. > 0.
    pub k_omega: f64,
}

impl Default for HcGains {
    /// Defaults for the ch4 platform (m = 3.5 kg, J = diag(0.11, 0.11, 0.20) kg·m²):
    ///
    /// - translational PD: m ë_p = F_Δ − k_pp e_p − k_pd ė_p with k_pp = m ω_p², k_pd = 2ζ m ω_p,
    ///   ω_p = 3 rad/s, ζ = 0.7: k_pp = 31.5 N/m, k_pd = 14.7 N·s/m;
    /// - k_Δ = 10 s⁻¹: F_Δ decays faster than the position loop. Under a constant external force
    ///   f_w the steady error is e_p = f_w (1 + k_pd/(m k_Δ))/k_pp (≈ 45 mm/N here): the HC has no
    ///   integral action, and a small k_pd/(m k_Δ) keeps the stiffness;
    /// - attitude: for small errors ε_Δ ≈ θ/2, so J θ̈ + k_ω θ̇ + (k_R/2) θ = 0; k_R = 50 N·m,
    ///   k_ω = 3.3 N·m·s give ω_n ≈ 15 rad/s, ζ ≈ 1.0 about x, y and ω_n ≈ 11 rad/s, ζ ≈ 0.74 about
    ///   z — a decade above the position loop (hierarchy), with ≈ 15° of lag at the crossover
    ///   from the 100 Hz sampling and 12 ms feedback delay of §4.5;
    /// - k_q = 20 rad/s: q_d returns to q_r about d\* at the rate k_q/2 = 10 s⁻¹ (θ′ ≈ 2ε′); a
    ///   reference turning at ω about d\* is followed with the lag 2 asin(ω/k_q) ≈ 2ω/k_q (thesis's
    ///   law, [`HcOptions::reference_rate_feedforward`] off). ε′_Δ = vec(q_r⁻¹ ∘ q_d) involves no
    ///   measurement, so k_q is not limited by noise, only by the attitude loop having to follow
    ///   q_d (ω_d and ω̇_d are fed forward, so it does). On the §4.5 reference
    ///   (`PoseReference::ch4_scenario_ab`, 90°/45° yaw steps in 3 s) with
    ///   12 ms delay, 100 Hz, Table 4.1 noise and saturation it gives a mean e_a ≈ 0.42° (Table 4.2,
    ///   HC-A: 0.439°); k_q = 8 gave 1.1°.
    ///
    /// The position and attitude gains were chosen by sweeping the ch4 platform on a
    /// hover–circle–attitude-step reference with those non-idealities: stiffer position loops
    /// (ω_p = 4 rad/s or k_Δ ≥ 12) lowered the wind error but let the measurement noise, amplified
    /// by the backward difference ω̇_d, push commands above ū; these kept them below ū in that
    /// sweep.
    fn default() -> Self {
        HcGains {
            k_pp: 31.5,
            k_pd: 14.7,
            k_delta: 10.0,
            k_q: 20.0,
            k_r: 50.0,
            k_omega: 3.3,
        }
    }
}

impl HcGains {
    /// Checks the gains: all finite and ≥ 0, and k_pd, k_R, k_ω > 0.
    ///
    /// # Errors
    /// [`ControlError::BadParameter`] naming the first offending gain.
    pub fn validate(&self) -> Result<(), ControlError> {
        let nonneg = [
            ("k_pp", self.k_pp),
            ("k_delta", self.k_delta),
            ("k_q", self.k_q),
        ];
        for (name, value) in nonneg {
            if !value.is_finite() || value < 0.0 {
                return Err(ControlError::BadParameter {
                    name,
                    value,
                    why: "must be finite and ≥ 0",
                });
            }
        }
        let pos = [
            ("k_pd", self.k_pd),
            ("k_r", self.k_r),
            ("k_omega", self.k_omega),
        ];
        for (name, value) in pos {
            if !value.is_finite() || value <= 0.0 {
                return Err(ControlError::BadParameter {
                    name,
                    value,
                    why: "must be finite and > 0",
                });
            }
        }
        Ok(())
    }
}

/// Options of the HC that select between the thesis's law and its corrections.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HcOptions {
    /// Subtract R(q_d) ḋ\* f_c from ν so that Ḟ_Δ = −k_Δ F_Δ holds exactly under ideal conditions
    /// (d\* turns with q_r and p̈_r; the thesis ignores it). `false`: the thesis's law. Default
    /// `true`.
    pub compensate_d_star_rate: bool,
    /// Add d\* d\*ᵀ R(q′_Δ)ᵀ ω_r to ω_d, so that q_d follows a rotating q_r about d\* without the lag
    /// ≈ 2|ω_r·d\*|/k_q of the thesis's proportional term (not in the thesis). Default `false`.
    pub reference_rate_feedforward: bool,
    /// Floor of the internal thrust, f_c ≥ `f_c_min_ratio` · m g (1/f_c appears in (4.11a)).
    /// Finite, > 0 and < 1. Default 0.05 (≈ 1.7 N on the ch4 platform).
    pub f_c_min_ratio: f64,
    /// How the first update (or the first after [`HierarchicalController::reset`]) initialises
    /// q_d; in both cases R(q_d) d\* = F_r/‖F_r‖, so F_Δ = 0, and the two differ only by a
    /// rotation about d\*. `true` (default): q_d = q_a ∘ q with q_a the smallest rotation taking
    /// R(q) d\* to F_r/‖F_r‖ — q_d starts at the measured attitude up to the tilt F_r asks for, and
    /// the k_q term of (4.11a) turns it towards q_r about d\* (at the rate k_q/2, with ω_d fed
    /// forward to the attitude loop). `false`: the same from q_r, q_d = q_a ∘ q_r — the attitude
    /// loop meets the whole error about d\* as a step. At a consistent start (q = q_r,
    /// F_r ∥ R(q_r) d\*) both give q_d = q_r.
    pub init_q_d_from_measurement: bool,
}

impl Default for HcOptions {
    fn default() -> Self {
        HcOptions {
            compensate_d_star_rate: true,
            reference_rate_feedforward: false,
            f_c_min_ratio: 0.05,
            init_q_d_from_measurement: true,
        }
    }
}

/// What the HC computed at its last update (sampling instant `t`), for logging. Vectors in 𝓕_W
/// unless marked body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HcStep {
    /// Sampling instant (s).
    pub t: f64,
    /// Position error e_p = p − p_r (m).
    pub e_p: Vector3<f64>,
    /// Velocity error e_v = v − v_r (m/s).
    pub e_v: Vector3<f64>,
    /// Zero-moment preferential direction d\* (4.9) (unit, body frame of the reference).
    pub d_star: Vector3<f64>,
    /// ḋ\* (1/s, body frame of the reference).
    pub d_star_dot: Vector3<f64>,
    /// Reference force F_r (4.10) (N).
    pub f_r: Vector3<f64>,
    /// Desired control force R(q_d) d\* f_c (N).
    pub desired_force: Vector3<f64>,
    /// Force mismatch F_Δ = R(q_d) d\* f_c − F_r (N).
    pub force_mismatch: Vector3<f64>,
    /// Virtual input ν (4.12) (N/s).
    pub nu: Vector3<f64>,
    /// Internal thrust f_c used for this command (N).
    pub f_c: f64,
    /// ḟ_c (4.11b) (N/s).
    pub f_c_dot: f64,
    /// Desired orientation q_d used for this command (body → world).
    pub q_d: UnitQuaternion<f64>,
    /// ω_d (4.11a) (rad/s, desired frame).
    pub omega_d: Vector3<f64>,
    /// ω̇_d, backward difference (rad/s², desired frame).
    pub omega_d_dot: Vector3<f64>,
    /// Reference moment τ_r (N·m, body frame).
    pub tau_r: Vector3<f64>,
    /// Rotation angle of q_Δ = q_d⁻¹ ∘ q (rad, in [0, π]).
    pub attitude_error_desired: f64,
    /// Rotation angle of q′_Δ = q_r⁻¹ ∘ q_d (rad, in [0, π]).
    pub desired_to_reference: f64,
}

impl HcStep {
    fn empty() -> Self {
        HcStep {
            t: f64::NAN,
            e_p: Vector3::zeros(),
            e_v: Vector3::zeros(),
            d_star: Vector3::z(),
            d_star_dot: Vector3::zeros(),
            f_r: Vector3::zeros(),
            desired_force: Vector3::zeros(),
            force_mismatch: Vector3::zeros(),
            nu: Vector3::zeros(),
            f_c: 0.0,
            f_c_dot: 0.0,
            q_d: UnitQuaternion::identity(),
            omega_d: Vector3::zeros(),
            omega_d_dot: Vector3::zeros(),
            tau_r: Vector3::zeros(),
            attitude_error_desired: 0.0,
            desired_to_reference: 0.0,
        }
    }
}

/// The hierarchical controller of thesis §4.4 for a reference `R`; see the module docs for the
/// equations. Implements [`Controller`].
#[derive(Debug, Clone)]
pub struct HierarchicalController<R: Reference> {
    reference: R,
    gains: HcGains,
    options: HcOptions,
    alloc: HcAllocation,
    mass: f64,
    gravity: f64,
    inertia: Matrix3<f64>,
    f_c_min: f64,
    // Internal states at the next update.
    initialized: bool,
    f_c: f64,
    q_d: UnitQuaternion<f64>,
    prev_omega_d: Option<Vector3<f64>>,
    last: HcStep,
}

/// Smallest rotation taking the unit vector `from` to the unit vector `to` (a half turn about an
/// axis ⟂ `from` when they are opposite).
fn align(from: &Vector3<f64>, to: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(from, to).unwrap_or_else(|| {
        let helper = if from.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let axis = Unit::new_normalize(from.cross(&helper));
        UnitQuaternion::from_axis_angle(&axis, std::f64::consts::PI)
    })
}

/// (sign(η)·ε) of a unit quaternion, sign(0) = +1 (double cover: the shorter rotation).
fn signed_vector_part(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let s = if q.w >= 0.0 { 1.0 } else { -1.0 };
    q.imag() * s
}

impl<R: Reference> HierarchicalController<R> {
    /// Builds the HC for `platform` (which must carry an inertia) tracking `reference`.
    ///
    /// # Errors
    /// [`ControlError::BadParameter`] for invalid gains or options, or a platform without
    /// inertia; the errors of [`HcAllocation::new`] (rank condition rank(M F̄) = 3 of §4.4).
    pub fn new(
        platform: &Platform,
        reference: R,
        gains: HcGains,
        options: HcOptions,
    ) -> Result<Self, ControlError> {
        gains.validate()?;
        let ratio = options.f_c_min_ratio;
        if !ratio.is_finite() || ratio <= 0.0 || ratio >= 1.0 {
            return Err(ControlError::BadParameter {
                name: "f_c_min_ratio",
                value: ratio,
                why: "must be finite and in (0, 1)",
            });
        }
        let inertia = *platform.inertia().ok_or(ControlError::BadParameter {
            name: "inertia",
            value: f64::NAN,
            why: "the platform must be built with an inertia",
        })?;
        let alloc = HcAllocation::new(platform)?;
        let mass = platform.mass();
        let gravity = platform.gravity();
        Ok(HierarchicalController {
            reference,
            gains,
            options,
            alloc,
            mass,
            gravity,
            inertia,
            f_c_min: ratio * mass * gravity,
            initialized: false,
            f_c: 0.0,
            q_d: UnitQuaternion::identity(),
            prev_omega_d: None,
            last: HcStep::empty(),
        })
    }

    /// The gains.
    pub fn gains(&self) -> &HcGains {
        &self.gains
    }

    /// The options.
    pub fn options(&self) -> &HcOptions {
        &self.options
    }

    /// The allocation matrices (4.8).
    pub fn allocation(&self) -> &HcAllocation {
        &self.alloc
    }

    /// The reference being tracked.
    pub fn reference(&self) -> &R {
        &self.reference
    }

    /// Internal thrust f_c (N) used for the last command (NaN-free; 0 before the first update).
    pub fn f_c(&self) -> f64 {
        self.last.f_c
    }

    /// Desired orientation q_d (body → world) used for the last command (identity before the
    /// first update).
    pub fn q_d(&self) -> UnitQuaternion<f64> {
        self.last.q_d
    }

    /// Force mismatch F_Δ = R(q_d) d\* f_c − F_r (N, world frame) at the last update.
    pub fn force_mismatch(&self) -> Vector3<f64> {
        self.last.force_mismatch
    }

    /// ω_d (4.11a) (rad/s, desired frame) at the last update.
    pub fn omega_d(&self) -> Vector3<f64> {
        self.last.omega_d
    }

    /// Everything computed at the last update.
    pub fn last_step(&self) -> &HcStep {
        &self.last
    }

    /// Forgets the internal states: the next update re-initialises them from F_r (F_Δ = 0) and
    /// takes ω̇_d = 0.
    pub fn reset(&mut self) {
        self.initialized = false;
        self.prev_omega_d = None;
    }

    /// Sets the internal states f_c (N) and q_d used by the next update (e.g. to start with a
    /// force mismatch); the next ω̇_d is 0.
    ///
    /// # Errors
    /// [`ControlError::BadParameter`] unless `f_c` is finite and ≥ the floor
    /// `f_c_min_ratio · m g`, or if `q_d` is not finite.
    pub fn set_internal_state(
        &mut self,
        f_c: f64,
        q_d: UnitQuaternion<f64>,
    ) -> Result<(), ControlError> {
        if !f_c.is_finite() || f_c < self.f_c_min {
            return Err(ControlError::BadParameter {
                name: "f_c",
                value: f_c,
                why: "must be finite and ≥ f_c_min_ratio · m g",
            });
        }
        if !q_d.coords.iter().all(|c| c.is_finite()) {
            return Err(ControlError::BadParameter {
                name: "q_d",
                value: f64::NAN,
                why: "must be a finite unit quaternion",
            });
        }
        self.f_c = f_c;
        self.q_d = q_d;
        self.initialized = true;
        self.prev_omega_d = None;
        Ok(())
    }

    /// One HC step: writes the unsaturated input u (Hz²) for the sampling instant `meas.t` and
    /// advances the internal states by `dt` (s). This is [`Controller::update`] with the
    /// crate's error type.
    ///
    /// # Errors
    /// [`ControlError::BadParameter`] for a non-finite measurement, `dt` ≤ 0 or a wrong
    /// `u.len()`; [`ControlError::Singular`] if d = 0 (reference free fall, (4.9)) or F_r = 0 at
    /// initialisation; [`ControlError::NonFinite`] if the command is not finite.
    pub fn compute(
        &mut self,
        meas: &Measurement,
        dt: f64,
        u: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = self.alloc.n_rotors();
        if u.len() != n {
            return Err(ControlError::BadParameter {
                name: "u_cmd.len()",
                value: u.len() as f64,
                why: "must equal the number of rotors",
            });
        }
        if !dt.is_finite() || dt <= 0.0 {
            return Err(ControlError::BadParameter {
                name: "dt",
                value: dt,
                why: "must be finite and > 0",
            });
        }
        let finite = meas.t.is_finite()
            && meas.p.iter().all(|x| x.is_finite())
            && meas.v.iter().all(|x| x.is_finite())
            && meas.omega.iter().all(|x| x.is_finite())
            && meas.q.coords.iter().all(|x| x.is_finite());
        if !finite {
            return Err(ControlError::BadParameter {
                name: "measurement",
                value: f64::NAN,
                why: "t, p, v, q and ω must be finite",
            });
        }
        let g = &self.gains;
        let (m, grav) = (self.mass, self.gravity);
        let r = self.reference.sample(meas.t);
        let rot_r = *r.q.to_rotation_matrix().matrix();

        // (4.9)
        let b = m * (Vector3::new(0.0, 0.0, grav) + r.a);
        let d = rot_r.transpose() * b;
        let d_norm = d.norm();
        if !d_norm.is_finite() || d_norm <= 1e-9 * m * grav {
            return Err(ControlError::Singular {
                what: "d = R(q_r)ᵀ(m g e₃ + m p̈_r) (4.9), reference in free fall",
            });
        }
        let d_star = d / d_norm;
        let d_dot = -r.omega.cross(&d) + rot_r.transpose() * (m * r.j);
        let d_star_dot = (d_dot - d_star * d_star.dot(&d_dot)) / d_norm;

        // (4.10)
        let e_p = meas.p - r.p;
        let e_v = meas.v - r.v;
        let f_r = b - g.k_pp * e_p - g.k_pd * e_v;

        if !self.initialized {
            let f_r_norm = f_r.norm();
            if !f_r_norm.is_finite() || f_r_norm <= 1e-9 * m * grav {
                return Err(ControlError::Singular {
                    what: "F_r (4.10) at initialisation",
                });
            }
            self.f_c = f_r_norm.max(self.f_c_min);
            let base = if self.options.init_q_d_from_measurement {
                meas.q
            } else {
                r.q
            };
            self.q_d = align(&(base * d_star), &(f_r / f_r_norm)) * base;
            self.initialized = true;
            self.prev_omega_d = None;
        }
        let (f_c, q_d) = (self.f_c, self.q_d);
        let rot_d = *q_d.to_rotation_matrix().matrix();
        let thrust_dir = rot_d * d_star;
        let desired_force = thrust_dir * f_c;
        let f_delta = desired_force - f_r;

        // (4.12), corrected (module docs).
        let mut nu = (g.k_pd * g.k_pp / m) * e_p + (g.k_pd * g.k_pd / m - g.k_pp) * e_v
            - (g.k_pd / m + g.k_delta) * f_delta
            + m * r.j;
        if self.options.compensate_d_star_rate {
            nu -= rot_d * d_star_dot * f_c;
        }

        // (4.11a)
        let q_dr = r.q.inverse() * q_d;
        let eps_dr = signed_vector_part(&q_dr);
        let mut omega_d =
            d_star.cross(&(rot_d.transpose() * nu)) / f_c - g.k_q * d_star * d_star.dot(&eps_dr);
        if self.options.reference_rate_feedforward {
            let omega_r_in_d = q_dr.inverse_transform_vector(&r.omega);
            omega_d += d_star * d_star.dot(&omega_r_in_d);
        }
        // (4.11b)
        let f_c_dot = thrust_dir.dot(&nu);
        let omega_d_dot = match self.prev_omega_d {
            Some(prev) => (omega_d - prev) / dt,
            None => Vector3::zeros(),
        };

        // Attitude loop.
        let q_delta = q_d.inverse() * meas.q;
        let eps = signed_vector_part(&q_delta);
        let omega_d_body = q_delta.inverse_transform_vector(&omega_d);
        let omega_d_dot_body = q_delta.inverse_transform_vector(&omega_d_dot);
        let w = meas.omega;
        let jw = self.inertia * w;
        let tau_r = w.cross(&jw) + self.inertia * (omega_d_dot_body - w.cross(&omega_d_body))
            - g.k_r * eps
            - g.k_omega * (w - omega_d_body);

        // (4.8)
        self.alloc.input(&tau_r, &d_star, f_c, u);
        if !u.iter().all(|x| x.is_finite()) || !tau_r.iter().all(|x| x.is_finite()) {
            return Err(ControlError::NonFinite {
                what: "HC command u",
            });
        }

        self.last = HcStep {
            t: meas.t,
            e_p,
            e_v,
            d_star,
            d_star_dot,
            f_r,
            desired_force,
            force_mismatch: f_delta,
            nu,
            f_c,
            f_c_dot,
            q_d,
            omega_d,
            omega_d_dot,
            tau_r,
            attitude_error_desired: q_delta.angle(),
            desired_to_reference: q_dr.angle(),
        };

        // Propagate the internal states to t + dt.
        self.f_c = (f_c + dt * f_c_dot).max(self.f_c_min);
        let mut q_next = q_d * UnitQuaternion::from_scaled_axis(omega_d * dt);
        q_next.renormalize();
        self.q_d = q_next;
        self.prev_omega_d = Some(omega_d);
        Ok(())
    }
}

impl<R: Reference> Controller for HierarchicalController<R> {
    fn n_inputs(&self) -> usize {
        self.alloc.n_rotors()
    }

    fn update(
        &mut self,
        meas: &Measurement,
        dt: f64,
        u_cmd: &mut [f64],
    ) -> Result<(), ControllerError> {
        self.compute(meas, dt, u_cmd)
            .map_err(|e| ControllerError::Failed {
                t: meas.t,
                reason: format!("HC: {e}"),
            })
    }
}
