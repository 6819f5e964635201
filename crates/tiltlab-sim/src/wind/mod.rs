//! Wind, turbulence and atmosphere models of thesis §4.5.
//!
//! The thesis's scenario B (§4.5) adds, in MATLAB-Simulink, the Aerospace Blockset wind models:
//! a log wind shear and a Dryden turbulence along the world x axis with a wind speed of 10 m/s at
//! 20 ft ≈ 6 m, a 1 − cos gust starting at 25 s that reaches [2, 2, 1] m/s after 2 s, and the
//! air density of the 1976 US Standard Atmosphere (COESA). This module rebuilds them:
//!
//! - [`atmosphere`], [`air_density`], [`air_temperature`], [`air_pressure`]: the US Standard
//!   Atmosphere 1976 from −5 km to 20 km geopotential altitude (troposphere and the isothermal
//!   lower stratosphere);
//! - [`shear_speed`]: the MIL-F-8785C logarithmic mean-wind profile;
//! - [`dryden_low_altitude`], [`dryden_psd_longitudinal`], [`dryden_psd_transverse`]: the
//!   MIL-F-8785C / MIL-HDBK-1797 low-altitude Dryden turbulence parameters and spectra;
//! - [`GustConfig::velocity`]: the 1 − cos discrete gust (time-based);
//! - [`WindConfig::drag_force`]: the aerodynamic force on the vehicle;
//! - [`Wind`]: all of it together with the turbulence filter states, advanced once per plant
//!   step by [`Wind::advance`] and read by [`Wind::velocity`] and [`Wind::force`].
//!
//! # Frames and units
//! SI units at every public boundary (m, s, m/s, kg/m³, K, Pa, N); feet only inside the
//! MIL-F-8785C formulas that are stated in feet. The world frame has z up and the ground at
//! z = 0, so a position's `z` is its height above the ground; the altitude above sea level used
//! for the density is [`WindConfig::ground_altitude_m`] + z.
//!
//! The mean wind blows horizontally *towards* the heading ψ = [`WindConfig::heading_rad`],
//! measured from world +x towards +y (ψ = 0: along +x as in the thesis). Its unit vector is
//! e_u = (cos ψ, sin ψ, 0). Note that MATLAB's Wind Shear Model uses the meteorological
//! convention instead (direction the wind comes *from*, clockwise from north).
//!
//! The turbulence components are taken in the mean-wind axes: u along e_u (longitudinal),
//! v along e_v = (−sin ψ, cos ψ, 0) (lateral, horizontal, to the left of the wind) and w along
//! e_z = (0, 0, 1) (vertical, up). MIL-F-8785C defines u, v, w in the axes of the vehicle's
//! relative wind; for a near-hovering multirotor in a steady wind the mean wind is that relative
//! wind, and the spectra are symmetric in the sign of each component.
//!
//! # Randomness
//! The only randomness is the white noise of the Dryden filters, drawn from the
//! [`Stream`] handed to [`Wind::new`]. With turbulence disabled nothing is
//! ever drawn; the gust and the shear are deterministic and never draw, so enabling or disabling
//! them does not change the turbulence draws.

mod coesa;
mod config;
mod dryden;
mod gust;
mod shear;
#[cfg(test)]
mod tests;

pub use coesa::*;
pub use config::*;
pub use dryden::{
    DRYDEN_MAX_HEIGHT_M, DRYDEN_MIN_HEIGHT_M, DrydenParams, dryden_low_altitude,
    dryden_psd_longitudinal, dryden_psd_transverse,
};
pub use gust::*;
pub use shear::*;

use nalgebra::{Matrix3, Vector3};

use crate::error::SimError;
use crate::rng::Stream;
use dryden::{C2ND, DrydenState, first_order_step, second_order_step, step_second_order};

// ---------------------------------------------------------------------------------------------
// The wind of one run.
// ---------------------------------------------------------------------------------------------

/// The wind of one run: the configuration, the Dryden filter states and their random stream.
///
/// `Clone + Send`; [`Wind::advance`], [`Wind::velocity`] and [`Wind::force`] do not allocate.
/// A run is reproducible bit for bit from its configuration and stream.
#[derive(Debug, Clone, PartialEq)]
pub struct Wind {
    config: WindConfig,
    /// Unit vectors e_u (along the mean wind) and e_v (lateral), world frame.
    e_u: Vector3<f64>,
    e_v: Vector3<f64>,
    stream: Stream,
    state: DrydenState,
}

impl Wind {
    /// The wind of `config`, driven by `stream` (for reproducible Monte-Carlo runs, the
    /// [`Purpose::Turbulence`](crate::rng::Purpose::Turbulence) stream of the run).
    ///
    /// With turbulence enabled the filter states are drawn from their stationary distribution
    /// (5 normals), so the turbulence is stationary from the first sample on; otherwise nothing
    /// is drawn and the states are zero.
    ///
    /// # Errors
    /// [`SimError::BadConfig`] when [`WindConfig::validate`] fails.
    pub fn new(config: &WindConfig, mut stream: Stream) -> Result<Self, SimError> {
        config.validate()?;
        let (s, c) = config.heading_rad.sin_cos();
        let state = if config.turbulence_enabled {
            DrydenState::stationary(&mut stream)
        } else {
            DrydenState::default()
        };
        Ok(Wind {
            config: *config,
            e_u: Vector3::new(c, s, 0.0),
            e_v: Vector3::new(-s, c, 0.0),
            stream,
            state,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &WindConfig {
        &self.config
    }

    /// Advance the turbulence filters from t to t + dt at the vehicle's position/velocity (call
    /// once per plant step; dt > 0).
    ///
    /// `p` (m) and `v` (m/s) are the vehicle's world position and velocity at `t`: they fix the
    /// height h = p.z (Dryden parameters [`dryden_low_altitude`]) and the airspeed
    /// V = max(‖u_shear(h) e_u − v‖, V_min) carrying the frozen turbulence field past the
    /// vehicle (u_shear = 0 with the shear disabled; the gust and the turbulence itself are not
    /// included in V). The filters are time-invariant, so `t` is not used. Does nothing (and
    /// draws nothing) with turbulence disabled or for a non-positive or non-finite `dt`; draws
    /// 5 normals otherwise (u, v₁, v₂, w₁, w₂).
    ///
    /// # Discretisation
    /// Each component is written as a linear system driven by white noise η of unit intensity,
    /// E[η(t)η(t′)] = δ(t − t′), in *normalised* coordinates whose stationary covariance does not
    /// depend on L, V or σ, with a = V/L:
    ///
    /// - u: ξ′ = −a ξ + √(2a) η, u = σ_u ξ, i.e. transfer function σ√(2a)/(s + a) = √π H_u(s)
    ///   (MIL-F-8785C's H_u is driven by noise of one-sided PSD 1 per rad/s, intensity π);
    ///   stationary variance 1;
    /// - v and w: ξ′ = A ξ + B η with A = [[−a, √2 a], [0, −a]], B = [0, √(2a)]ᵀ and output
    ///   y = σ ((1 − √3)/2 ξ₁ + √(3/2) ξ₂), whose transfer function is
    ///   σ√a (a + √3 s)/(s + a)² = √π H_v(s); stationary covariance P∞ = [[1, 1/√2], [1/√2, 1]]
    ///   (A P∞ + P∞ Aᵀ + B Bᵀ = 0), so Var y = σ².
    ///
    /// The exact discretisation over dt is ξ_{k+1} = Φ ξ_k + w_k, Φ = e^{A dt},
    /// w_k ~ N(0, Q_d), Q_d = ∫₀^dt e^{As} B Bᵀ e^{Aᵀs} ds. With x = 2 a dt and the regularised
    /// incomplete gamma functions P(n, x) = 1 − e^{−x} Σ_{k<n} x^k/k!:
    ///
    /// - first order: Φ = e^{−x/2}, Q_d = P(1, x) = 1 − e^{−2a dt} (the AR(1) with unit
    ///   stationary variance);
    /// - second order (double pole −a, e^{At} = e^{−at} [[1, √2 a t], [0, 1]]):
    ///   Φ = e^{−x/2} [[1, x/√2], [0, 1]],
    ///   Q_d = [[P(3, x), P(2, x)/√2], [P(2, x)/√2, P(1, x)]] (from ∫₀^dt e^{−2as} s^k ds),
    ///   drawn as w = L n with the 2×2 Cholesky factor L of Q_d and n ~ N(0, I₂).
    ///
    /// Both satisfy Q_d = P∞ − Φ P∞ Φᵀ: since P∞ is the same for every (h, V), recomputing Φ and
    /// Q_d each step from the current h and V keeps the states exactly in their stationary
    /// distribution while the parameters change; the amplitude σ(h) is applied at the output
    /// ([`Wind::turbulence`]).
    pub fn advance(&mut self, t: f64, dt: f64, p: &Vector3<f64>, v: &Vector3<f64>) {
        let _ = t;
        if !(self.config.turbulence_enabled && dt > 0.0 && dt.is_finite()) {
            return;
        }
        let params = dryden_low_altitude(self.config.w20, p.z);
        let speed = (self.mean_velocity(p) - v).norm();
        // NaN → V_min; +∞ stays (x is capped in the step functions).
        let airspeed = if speed >= self.config.v_min {
            speed
        } else {
            self.config.v_min
        };
        let x_of = |l: f64| 2.0 * airspeed * dt / l;

        let (phi, sq) = first_order_step(x_of(params.l_u));
        let n = self.stream.normal();
        self.state.u = phi * self.state.u + sq * n;

        let sv = second_order_step(x_of(params.l_v));
        step_second_order(&mut self.state.v, &sv, &mut self.stream);
        let sw = second_order_step(x_of(params.l_w));
        step_second_order(&mut self.state.w, &sw, &mut self.stream);
    }

    /// Wind velocity (world frame, m/s) at time t and position p with the current turbulence
    /// state: shear + turbulence + gust.
    ///
    /// Each disabled component contributes exactly zero. The result is finite for any finite
    /// input, and also for a NaN height (zero shear, the 10 ft turbulence intensities) or a NaN
    /// time (no gust).
    pub fn velocity(&self, t: f64, p: &Vector3<f64>) -> Vector3<f64> {
        let mut w = self.mean_velocity(p) + self.turbulence(p);
        if let Some(g) = &self.config.gust {
            w += g.velocity(t);
        }
        w
    }

    /// Mean wind (m/s, world frame) at position `p`: u_shear(p.z) e_u ([`shear_speed`]), zero
    /// with the shear disabled.
    pub fn mean_velocity(&self, p: &Vector3<f64>) -> Vector3<f64> {
        if self.config.shear_enabled {
            self.e_u * shear_speed(self.config.w20, self.config.z0_m, p.z)
        } else {
            Vector3::zeros()
        }
    }

    /// Turbulence velocity (m/s, world frame) at position `p` with the current filter states:
    /// σ_u ξ_u e_u + σ_v y_v e_v + σ_w y_w e_z, the intensities σ of [`dryden_low_altitude`] at
    /// the height p.z and y the normalised filter outputs (unit variance; see
    /// [`Wind::advance`]). Zero with the turbulence disabled.
    pub fn turbulence(&self, p: &Vector3<f64>) -> Vector3<f64> {
        if !self.config.turbulence_enabled {
            return Vector3::zeros();
        }
        let params = dryden_low_altitude(self.config.w20, p.z);
        let s = &self.state;
        let u = params.sigma_u * s.u;
        let v = params.sigma_v * (C2ND[0] * s.v[0] + C2ND[1] * s.v[1]);
        let w = params.sigma_w * (C2ND[0] * s.w[0] + C2ND[1] * s.w[1]);
        self.e_u * u + self.e_v * v + Vector3::new(0.0, 0.0, w)
    }

    /// Air density ρ (kg/m³) at position `p`: [`air_density`] at
    /// [`WindConfig::ground_altitude_m`] + p.z.
    pub fn density(&self, p: &Vector3<f64>) -> f64 {
        air_density(self.config.ground_altitude_m + p.z)
    }

    /// Aerodynamic force on the vehicle, world frame (N); `r` = rotation body → world.
    ///
    /// F = [`WindConfig::drag_force`] of d_w = [`Wind::velocity`]`(t, p)` − `v` at the density
    /// [`Wind::density`]`(p)` with z_B the third column of `r`. Exactly zero with
    /// [`WindConfig::force_enabled`] false, and for d_w = 0.
    pub fn force(
        &self,
        t: f64,
        p: &Vector3<f64>,
        v: &Vector3<f64>,
        r: &Matrix3<f64>,
    ) -> Vector3<f64> {
        if !self.config.force_enabled {
            return Vector3::zeros();
        }
        let d_w = self.velocity(t, p) - v;
        let z_b: Vector3<f64> = r.column(2).into_owned();
        self.config.drag_force(self.density(p), &d_w, &z_b)
    }
}
