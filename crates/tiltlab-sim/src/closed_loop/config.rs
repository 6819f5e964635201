//! The configuration of a closed loop ([`LoopConfig`]: duration, plant step, sensors, noise,
//! saturation, ground, initial state, wind, divergence envelope) and its validation.

use nalgebra::Vector3;
use tiltlab_model::dynamics::QuatState;

use crate::error::{self, SimError};
use crate::wind::WindConfig;

use super::plant::pack;

/// Measurement-noise variances (Table 4.1), per component x, y, z. Units as in the thesis's
/// table: p in m², δ in deg², v in (m/s)², ω in (deg/s)².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseVariances {
    /// Position variance (m²).
    pub p_m2: [f64; 3],
    /// Euler-angle variance (deg²).
    pub delta_deg2: [f64; 3],
    /// Velocity variance ((m/s)²).
    pub v_m2_s2: [f64; 3],
    /// Angular-velocity variance ((deg/s)²).
    pub omega_deg2_s2: [f64; 3],
}

impl NoiseVariances {
    /// No noise.
    pub const ZERO: NoiseVariances = NoiseVariances {
        p_m2: [0.0; 3],
        delta_deg2: [0.0; 3],
        v_m2_s2: [0.0; 3],
        omega_deg2_s2: [0.0; 3],
    };

    /// Table 4.1 of the thesis.
    pub const TABLE_4_1: NoiseVariances = NoiseVariances {
        p_m2: [4.099e-7, 2.838e-7, 2.105e-8],
        delta_deg2: [0.0012, 0.0011, 0.0011],
        v_m2_s2: [2.050e-6, 1.419e-6, 1.050e-7],
        omega_deg2_s2: [0.0024, 0.0022, 0.0022],
    };

    pub(super) fn all(&self) -> impl Iterator<Item = f64> + '_ {
        self.p_m2
            .iter()
            .chain(&self.delta_deg2)
            .chain(&self.v_m2_s2)
            .chain(&self.omega_deg2_s2)
            .copied()
    }

    pub(super) fn is_zero(&self) -> bool {
        self.all().all(|v| v == 0.0)
    }
}

/// The sensing chain: sampling rate, delay and noise (thesis §4.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// Controller sampling rate (Hz); 1/rate must be a multiple of the plant step.
    pub rate_hz: f64,
    /// Feedback delay t_f (s); a multiple of the plant step, ≥ 0.
    pub delay_s: f64,
    /// Noise variances.
    pub noise: NoiseVariances,
}

impl SensorConfig {
    /// The thesis's sensors: 100 Hz, 12 ms delay, Table 4.1 noise.
    pub const THESIS: SensorConfig = SensorConfig {
        rate_hz: 100.0,
        delay_s: 0.012,
        noise: NoiseVariances::TABLE_4_1,
    };

    /// The FC-ideal configuration: 100 Hz, no delay, no noise.
    pub const IDEAL: SensorConfig = SensorConfig {
        rate_hz: 100.0,
        delay_s: 0.0,
        noise: NoiseVariances::ZERO,
    };
}

/// The sane envelope of a run; leaving it is a divergence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// Largest position error ‖p − p_r‖ (m).
    pub max_position_error_m: f64,
    /// Largest speed ‖v‖ (m/s).
    pub max_speed_m_s: f64,
    /// Largest angular rate ‖ω‖ (rad/s).
    pub max_rate_rad_s: f64,
    /// Largest attitude error e_a (rad); π disables the bound.
    pub max_attitude_error_rad: f64,
}

impl Default for Envelope {
    /// 5 m, 20 m/s, 20 rad/s, 90°: far outside anything a tracking STH does.
    fn default() -> Self {
        Envelope {
            max_position_error_m: 5.0,
            max_speed_m_s: 20.0,
            max_rate_rad_s: 20.0,
            max_attitude_error_rad: std::f64::consts::FRAC_PI_2,
        }
    }
}

/// Everything one closed-loop run needs besides the platform, the controller and the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopConfig {
    /// Duration (s), from t = 0.
    pub t_end: f64,
    /// Plant integration step (s).
    pub plant_dt: f64,
    /// Sensors.
    pub sensors: SensorConfig,
    /// Saturate the applied input to [0, ū] (the unsaturated command is kept for u_e).
    pub saturate: bool,
    /// Ground contact at z = 0.
    pub ground_contact: bool,
    /// Initial plant state (default: parked at the origin).
    pub initial: QuatState,
    /// Wind.
    pub wind: WindConfig,
    /// Divergence envelope.
    pub envelope: Envelope,
    /// Record a time-series sample every this many controller samples (0: none).
    pub record_every: usize,
}

impl LoopConfig {
    /// A `t_end`-second run with the thesis's sensors, saturation, ground contact, no wind,
    /// 1 ms plant step, parked at the origin.
    pub fn thesis(t_end: f64) -> Self {
        LoopConfig {
            t_end,
            plant_dt: 1e-3,
            sensors: SensorConfig::THESIS,
            saturate: true,
            ground_contact: true,
            initial: QuatState::at_rest(Vector3::zeros()),
            wind: WindConfig::none(),
            envelope: Envelope::default(),
            record_every: 0,
        }
    }
}

pub(super) fn multiple_of(field: &'static str, value: f64, step: f64) -> Result<usize, SimError> {
    let k = (value / step).round();
    if value.is_nan() || value < 0.0 || (k * step - value).abs() > 1e-9 * step.max(value) || k > 1e9
    {
        return Err(error::bad_config(field, value));
    }
    Ok(k as usize)
}

impl LoopConfig {
    /// Checks the configuration: finite positive durations and rates, sample period and delay
    /// multiples of the plant step, finite non-negative variances, a valid wind.
    ///
    /// # Errors
    /// [`SimError::BadConfig`] naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        error::positive("t_end", self.t_end)?;
        error::positive("plant_dt", self.plant_dt)?;
        error::positive("sensors.rate_hz", self.sensors.rate_hz)?;
        let k = multiple_of(
            "sensors.rate_hz (1/rate must be a multiple of plant_dt)",
            1.0 / self.sensors.rate_hz,
            self.plant_dt,
        )?;
        if k == 0 {
            return Err(SimError::BadConfig {
                field: "sensors.rate_hz (1/rate must be >= plant_dt)",
                value: self.sensors.rate_hz,
            });
        }
        multiple_of(
            "sensors.delay_s (must be a non-negative multiple of plant_dt)",
            self.sensors.delay_s,
            self.plant_dt,
        )?;
        if let Some(value) = self
            .sensors
            .noise
            .all()
            .find(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(SimError::BadConfig {
                field: "sensors.noise (variances must be finite and >= 0)",
                value,
            });
        }
        error::finite_state("initial", &pack(&self.initial))?;
        let e = &self.envelope;
        for (field, v) in [
            ("envelope.max_position_error_m", e.max_position_error_m),
            ("envelope.max_speed_m_s", e.max_speed_m_s),
            ("envelope.max_rate_rad_s", e.max_rate_rad_s),
            ("envelope.max_attitude_error_rad", e.max_attitude_error_rad),
        ] {
            error::positive(field, v)?;
        }
        self.wind.validate()
    }
}
