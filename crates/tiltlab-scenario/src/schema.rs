//! The TOML schema of a scenario file (serde). Every table but `controller` and `trajectory`
//! is optional and defaults to the thesis's §4.5 setting; unknown keys are errors (a typo is
//! reported with its line and column, never silently ignored).
//!
//! ```toml
//! name = "ch4-a"
//! description = "Scenario A: no wind"
//! duration_s = 60.0
//! runs = 500
//! seed = 1
//!
//! [platform]            # preset + overrides
//! preset = "ch4"        # tiltlab_model::Preset: "ch4" | "table-2-1" | ...
//! alpha_deg = 25.0
//!
//! [controller]          # tiltlab_control::ControllerChoice
//! kind = "hc"           # "fc" | "hc"; optional [controller.fc], [controller.hc] tables
//!
//! [trajectory]
//! kind = "ch4-ab"       # "ch4-ab" (optional transition_s) | "ch4-c" (yaw_slopes_deg_s = [...]) | "hover"
//!
//! [sensors]             # rate_hz, delay_s, noise = "table-4-1" | "none" | { p_m2 = [...], ... }
//! [actuators]           # saturate
//! [wind]                # enabled, w20_m_s, shear, turbulence, gust, drag, cd, areas
//! [plant]               # dt_s, ground_contact
//! [envelope]            # divergence bounds
//! ```

use serde::{Deserialize, Deserializer};
use tiltlab_control::ControllerChoice;
use tiltlab_model::Preset;

fn default_runs() -> u64 {
    1
}
fn yes() -> bool {
    true
}

/// The whole file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Scenario name (used in output names).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Simulated time per run (s).
    pub duration_s: f64,
    /// Number of Monte-Carlo runs.
    #[serde(default = "default_runs")]
    pub runs: u64,
    /// Campaign seed; run k uses the streams of (seed, k).
    #[serde(default)]
    pub seed: u64,
    /// Platform preset and overrides.
    #[serde(default)]
    pub platform: PlatformSpec,
    /// Controller and gains (the `[controller]` table, see [`ControllerChoice`]).
    pub controller: ControllerChoice,
    /// Reference trajectory.
    pub trajectory: TrajectorySpec,
    /// Sampling, delay, noise.
    #[serde(default)]
    pub sensors: SensorSpec,
    /// Saturation.
    #[serde(default)]
    pub actuators: ActuatorSpec,
    /// Wind.
    #[serde(default)]
    pub wind: WindSpec,
    /// Plant integration.
    #[serde(default)]
    pub plant: PlantSpec,
    /// Divergence envelope.
    #[serde(default)]
    pub envelope: EnvelopeSpec,
}

/// `[platform]`: a preset ([`Preset::all`]; default `ch4`) and optional overrides (SI units,
/// angles in degrees). The platform is exactly the preset's [`Preset::constants`] with these
/// overrides applied; the angles default to the preset's own, or to §4.5's α = 25°, β = 10°
/// ([`DEFAULT_ANGLES_DEG`]) for a preset that fixes none.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformSpec {
    /// Preset (default `ch4`).
    #[serde(default = "default_preset", deserialize_with = "preset_by_name")]
    pub preset: Preset,
    /// Number of rotors.
    pub rotors: Option<usize>,
    /// Cant angle α (deg).
    pub alpha_deg: Option<f64>,
    /// Dihedral angle β (deg).
    pub beta_deg: Option<f64>,
    /// Mass (kg).
    pub mass_kg: Option<f64>,
    /// Principal inertia diag(J_x, J_y, J_z) (kg·m²).
    pub inertia_diag_kg_m2: Option<[f64; 3]>,
    /// Input bound ū (Hz²).
    pub u_max_hz2: Option<f64>,
    /// Arm length ℓ (m).
    pub arm_length_m: Option<f64>,
    /// Thrust coefficient c_f (N/Hz²).
    pub c_f: Option<f64>,
    /// Drag-torque coefficient c_τ (N·m/Hz²).
    pub c_tau: Option<f64>,
    /// Gravity (m/s²).
    pub gravity_m_s2: Option<f64>,
}

/// The (α, β) of a scenario whose preset fixes no angles (deg): the §4.5 setting.
pub const DEFAULT_ANGLES_DEG: (f64, f64) = (25.0, 10.0);

fn default_preset() -> Preset {
    Preset::Ch4
}

/// A preset by its name ([`Preset`]'s `FromStr`).
fn preset_by_name<'de, D: Deserializer<'de>>(d: D) -> Result<Preset, D::Error> {
    let name = String::deserialize(d)?;
    name.parse().map_err(serde::de::Error::custom)
}

impl Default for PlatformSpec {
    fn default() -> Self {
        PlatformSpec {
            preset: default_preset(),
            rotors: None,
            alpha_deg: None,
            beta_deg: None,
            mass_kg: None,
            inertia_diag_kg_m2: None,
            u_max_hz2: None,
            arm_length_m: None,
            c_f: None,
            c_tau: None,
            gravity_m_s2: None,
        }
    }
}

/// `[trajectory]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TrajectorySpec {
    /// Scenarios A/B: take-off, circle r = 2 m at 1 m, roll/pitch/yaw smoothstep sequences.
    #[serde(rename = "ch4-ab")]
    Ch4Ab {
        /// Duration of every attitude smootherstep (s), default 3.
        transition_s: Option<f64>,
    },
    /// Scenario C: constant roll/pitch, yaw ramps of the given slopes in sequence.
    #[serde(rename = "ch4-c")]
    Ch4C {
        /// Ramp slopes (deg/s).
        yaw_slopes_deg_s: Vec<f64>,
    },
    /// Hold a pose: position (m) and ZYX Euler angles (deg).
    Hover {
        /// Position (m).
        #[serde(default)]
        position_m: [f64; 3],
        /// Roll, pitch, yaw (deg).
        #[serde(default)]
        attitude_deg: [f64; 3],
    },
}

/// `noise = ...`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum NoiseSpec {
    /// `"table-4-1"` or `"none"`.
    Named(NamedNoise),
    /// Explicit variances.
    Explicit {
        /// Position (m²).
        p_m2: [f64; 3],
        /// Euler angles (deg²).
        delta_deg2: [f64; 3],
        /// Velocity ((m/s)²).
        v_m2_s2: [f64; 3],
        /// Angular velocity ((deg/s)²).
        omega_deg2_s2: [f64; 3],
    },
}

/// Named noise settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NamedNoise {
    /// Thesis Table 4.1.
    #[serde(rename = "table-4-1")]
    Table41,
    /// No noise.
    None,
}

impl Default for NoiseSpec {
    fn default() -> Self {
        NoiseSpec::Named(NamedNoise::Table41)
    }
}

/// `[sensors]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Controller sampling rate (Hz), default 100.
    #[serde(default = "SensorSpec::default_rate")]
    pub rate_hz: f64,
    /// Feedback delay (s), default 0.012.
    #[serde(default = "SensorSpec::default_delay")]
    pub delay_s: f64,
    /// Noise, default Table 4.1.
    #[serde(default)]
    pub noise: NoiseSpec,
}

impl SensorSpec {
    fn default_rate() -> f64 {
        100.0
    }
    fn default_delay() -> f64 {
        0.012
    }
}

impl Default for SensorSpec {
    fn default() -> Self {
        SensorSpec {
            rate_hz: 100.0,
            delay_s: 0.012,
            noise: NoiseSpec::default(),
        }
    }
}

/// `[actuators]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Saturate inputs to [0, ū] (default true).
    #[serde(default = "yes")]
    pub saturate: bool,
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        ActuatorSpec { saturate: true }
    }
}

/// Drag law of the wind force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DragSpec {
    /// F = ½ ρ C_d A ‖d_w‖ d_w.
    #[default]
    Quadratic,
    /// The thesis's F = ρ A d_w.
    ThesisLinear,
}

/// `[wind.gust]`: 1 − cos gust.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustSpec {
    /// Start time (s).
    pub t_start_s: f64,
    /// Rise time (s).
    pub rise_s: f64,
    /// Final amplitude (m/s, world axes).
    pub amplitude_m_s: [f64; 3],
}

/// `[wind]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WindSpec {
    /// Master switch (default false).
    #[serde(default)]
    pub enabled: bool,
    /// Wind speed at 20 ft (m/s), default 10.
    pub w20_m_s: Option<f64>,
    /// Mean wind heading in 𝓕_W (deg from x towards y), default 0.
    pub heading_deg: Option<f64>,
    /// Log shear on (default true when enabled).
    pub shear: Option<bool>,
    /// Dryden turbulence on (default true when enabled).
    pub turbulence: Option<bool>,
    /// Discrete gust (default: the thesis's, 25 s, 2 s, [2, 2, 1] m/s, when enabled; set
    /// `gust = false` to disable).
    pub gust: Option<GustOrOff>,
    /// Drag law (default quadratic).
    pub drag: Option<DragSpec>,
    /// Drag coefficient of the quadratic law (default 1).
    pub cd: Option<f64>,
    /// Lateral area A_ℓ (m²), default 0.111.
    pub area_lateral_m2: Option<f64>,
    /// Upper area A_u (m²), default 0.885.
    pub area_upper_m2: Option<f64>,
}

/// A gust table, or `false`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum GustOrOff {
    /// `gust = false` (or `true` for the default gust).
    Switch(bool),
    /// A gust table.
    Gust(GustSpec),
}

/// `[plant]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// RK4 step (s), default 0.001.
    #[serde(default = "PlantSpec::default_dt")]
    pub dt_s: f64,
    /// Ground contact at z = 0 (default true).
    #[serde(default = "yes")]
    pub ground_contact: bool,
}

impl PlantSpec {
    fn default_dt() -> f64 {
        1e-3
    }
}

impl Default for PlantSpec {
    fn default() -> Self {
        PlantSpec {
            dt_s: 1e-3,
            ground_contact: true,
        }
    }
}

/// `[envelope]`: divergence bounds (defaults of [`tiltlab_sim::closed_loop::Envelope`]).
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeSpec {
    /// Largest position error (m).
    pub max_position_error_m: Option<f64>,
    /// Largest speed (m/s).
    pub max_speed_m_s: Option<f64>,
    /// Largest angular rate (deg/s).
    pub max_rate_deg_s: Option<f64>,
    /// Largest attitude error (deg).
    pub max_attitude_error_deg: Option<f64>,
}
