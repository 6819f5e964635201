//! The wind configuration of a run ([`WindConfig`]: mean wind, shear, turbulence, gust, areas,
//! drag law) and the aerodynamic force law ([`DragLaw`], [`WindConfig::drag_force`]).

use nalgebra::Vector3;

use crate::error::{self, SimError};

use super::gust::GustConfig;
use super::shear::{SHEAR_REFERENCE_HEIGHT_M, Z0_CATEGORY_C_M};

// ---------------------------------------------------------------------------------------------
// Configuration and aerodynamic force.
// ---------------------------------------------------------------------------------------------

/// The law turning the relative air velocity d_w into a force (see [`WindConfig::drag_force`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum DragLaw {
    /// Quadratic drag F = ½ ρ C_d A ‖d_w‖ d_w (N), with the drag coefficient `cd` (≥ 0).
    Quadratic {
        /// Drag coefficient C_d (dimensionless), referred to the invested area A.
        cd: f64,
    },
    /// The thesis's law (§4.5) F = ρ A d_w, as written. It has units kg/s, not N: it is not a
    /// drag force dimensionally (a hidden 1 s/m factor), offered only to reproduce the thesis.
    ThesisLinear,
}

impl Default for DragLaw {
    /// `Quadratic { cd: 1.0 }`.
    fn default() -> Self {
        DragLaw::Quadratic { cd: 1.0 }
    }
}

/// Configuration of the wind, turbulence, gust and aerodynamic force (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindConfig {
    /// Wind speed W₂₀ measured at 20 ft = 6.096 m above the ground (m/s), ≥ 0. It sets the shear
    /// profile ([`shear_speed`](super::shear_speed)) and the turbulence intensity σ_w = 0.1 W₂₀
    /// ([`dryden_low_altitude`](super::dryden_low_altitude)), whether or not the shear is enabled.
    pub w20: f64,
    /// Surface roughness length z₀ (m), in (0, 20 ft); [`Z0_CATEGORY_C_M`](super::Z0_CATEGORY_C_M) = 0.15 ft by default.
    pub z0_m: f64,
    /// Heading ψ of the mean wind (rad): the wind blows towards (cos ψ, sin ψ, 0) in the world
    /// frame; 0 = along +x. Also orients the turbulence axes (u along the wind, v lateral).
    pub heading_rad: f64,
    /// Whether the mean wind (log shear) is added.
    pub shear_enabled: bool,
    /// Whether the Dryden turbulence is added (the only part that draws random numbers).
    pub turbulence_enabled: bool,
    /// Floor V_min (m/s, > 0) of the airspeed V that carries the frozen turbulence past the
    /// vehicle: V = max(‖mean wind − vehicle velocity‖, V_min). Keeps the filters' time scales
    /// L/V finite for a vehicle hovering in still air.
    pub v_min: f64,
    /// The discrete gust, if any.
    pub gust: Option<GustConfig>,
    /// Lateral area A_ℓ of the vehicle (m²), ≥ 0: the area invested by a wind in the body xy plane.
    pub area_lateral: f64,
    /// Upper area A_u of the vehicle (m²), ≥ 0: the area invested by a wind along body z.
    pub area_upper: f64,
    /// The force law.
    pub drag: DragLaw,
    /// Whether [`Wind::force`](super::Wind::force) applies the aerodynamic force at all. With `false` it returns
    /// exactly zero (scenario A of the thesis has no aerodynamic force); with `true` it applies
    /// the drag of the relative air velocity, which is nonzero also in still air for a moving
    /// vehicle.
    pub force_enabled: bool,
    /// Altitude of the ground (z = 0) above sea level (m), for the air density.
    pub ground_altitude_m: f64,
}

impl WindConfig {
    /// No wind and no aerodynamic force: every component disabled ([`Wind::force`](super::Wind::force) returns
    /// exactly zero, [`Wind::advance`](super::Wind::advance) draws nothing). The parameters keep the thesis's values,
    /// so enabling one component in a struct update (`WindConfig { shear_enabled: true,
    /// ..WindConfig::none() }`) gives the thesis's component.
    pub fn none() -> Self {
        WindConfig {
            shear_enabled: false,
            turbulence_enabled: false,
            gust: None,
            force_enabled: false,
            ..Self::thesis_scenario_b()
        }
    }

    /// Scenario B of thesis §4.5: log shear with W₂₀ = 10 m/s along world x (z₀ = 0.15 ft),
    /// low-altitude Dryden turbulence, the gust of [`GustConfig::thesis`](super::GustConfig::thesis), A_ℓ = 0.111 m²,
    /// A_u = 0.885 m², quadratic drag with C_d = 1, V_min = 1 m/s, ground at sea level.
    pub fn thesis_scenario_b() -> Self {
        WindConfig {
            w20: 10.0,
            z0_m: Z0_CATEGORY_C_M,
            heading_rad: 0.0,
            shear_enabled: true,
            turbulence_enabled: true,
            v_min: 1.0,
            gust: Some(GustConfig::thesis()),
            area_lateral: 0.111,
            area_upper: 0.885,
            drag: DragLaw::default(),
            force_enabled: true,
            ground_altitude_m: 0.0,
        }
    }

    /// Checks every parameter (also those of disabled components).
    ///
    /// # Errors
    /// [`SimError::BadConfig`](super::SimError::BadConfig) naming the first offending field: non-finite values, W₂₀ < 0,
    /// z₀ ∉ (0, 20 ft), V_min ≤ 0, t_rise ≤ 0, negative areas or C_d.
    pub fn validate(&self) -> Result<(), SimError> {
        error::non_negative("wind.w20", self.w20)?;
        error::positive("wind.z0_m", self.z0_m)?;
        if self.z0_m >= SHEAR_REFERENCE_HEIGHT_M {
            return Err(error::bad_config("wind.z0_m (must be < 20 ft)", self.z0_m));
        }
        error::finite("wind.heading_rad", self.heading_rad)?;
        error::positive("wind.v_min", self.v_min)?;
        if let Some(g) = &self.gust {
            error::finite("wind.gust.t_start", g.t_start)?;
            error::positive("wind.gust.t_rise", g.t_rise)?;
            for &a in g.amplitude.iter() {
                error::finite("wind.gust.amplitude", a)?;
            }
        }
        error::non_negative("wind.area_lateral", self.area_lateral)?;
        error::non_negative("wind.area_upper", self.area_upper)?;
        match self.drag {
            DragLaw::Quadratic { cd } => {
                error::non_negative("wind.drag.cd", cd)?;
            }
            DragLaw::ThesisLinear => {}
        }
        error::finite("wind.ground_altitude_m", self.ground_altitude_m)?;
        Ok(())
    }

    /// Area A (m²) invested by the relative air velocity `d_w` (world frame) for the body z axis
    /// `z_b` (world frame, unit): A = (1 − |d_v|) A_ℓ + |d_v| A_u with d_v = (d_w/‖d_w‖)·z_B.
    ///
    /// The thesis (§4.5) writes d_v without the absolute value; a wind from below the rotor plane
    /// (d_v < 0) would then give an area below A_ℓ, or negative. |d_v| makes A symmetric and
    /// keeps it in [A_ℓ, A_u]; |d_v| is also clamped to 1 against a slightly non-orthonormal
    /// rotation. ‖d_w‖ = 0 gives A_ℓ.
    pub fn invested_area(&self, d_w: &Vector3<f64>, z_b: &Vector3<f64>) -> f64 {
        let n = d_w.norm();
        let dv = if n > 0.0 {
            (d_w.dot(z_b) / n).abs().min(1.0)
        } else {
            0.0
        };
        (1.0 - dv) * self.area_lateral + dv * self.area_upper
    }

    /// Aerodynamic force (world frame) of the relative air velocity `d_w` = wind − vehicle
    /// velocity (m/s, world frame) at density `rho` (kg/m³), body z axis `z_b` (world frame),
    /// with the area A of [`WindConfig::invested_area`]:
    ///
    /// - [`DragLaw::Quadratic`]: F = ½ ρ C_d A ‖d_w‖ d_w (N);
    /// - [`DragLaw::ThesisLinear`]: F = ρ A d_w (thesis §4.5, units kg/s; see [`DragLaw`]).
    ///
    /// The force is along d_w (the air pushes the vehicle the way it moves relative to it) and
    /// exactly zero for d_w = 0. This is the bare law: it ignores
    /// [`WindConfig::force_enabled`] (which [`Wind::force`](super::Wind::force) honours). Non-finite inputs give
    /// non-finite outputs.
    pub fn drag_force(&self, rho: f64, d_w: &Vector3<f64>, z_b: &Vector3<f64>) -> Vector3<f64> {
        let n = d_w.norm();
        if n == 0.0 {
            return Vector3::zeros();
        }
        let area = self.invested_area(d_w, z_b);
        match self.drag {
            DragLaw::Quadratic { cd } => d_w * (0.5 * rho * cd * area * n),
            DragLaw::ThesisLinear => d_w * (rho * area),
        }
    }
}

impl Default for WindConfig {
    /// [`WindConfig::none`].
    fn default() -> Self {
        Self::none()
    }
}
