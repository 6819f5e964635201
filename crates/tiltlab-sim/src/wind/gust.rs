//! The 1 − cos discrete wind gust (MIL-F-8785C §3.7.4), time-based.

use nalgebra::Vector3;

// ---------------------------------------------------------------------------------------------
// Gust: MATLAB Aerospace Blockset "Discrete Wind Gust Model" (MIL-F-8785C §3.7.4), time-based.
// ---------------------------------------------------------------------------------------------

/// A 1 − cos discrete gust, in time (the MATLAB block is in distance travelled; for a hovering
/// vehicle time is the natural variable, and the thesis states the gust in time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GustConfig {
    /// Onset time t_s (s).
    pub t_start: f64,
    /// Rise time t_r (s), > 0: the gust reaches its amplitude at t_s + t_r.
    pub t_rise: f64,
    /// Amplitude A (m/s), world frame.
    pub amplitude: Vector3<f64>,
}

impl GustConfig {
    /// The thesis's gust (§4.5): onset at 25 s, amplitude [2, 2, 1] m/s (world axes) reached
    /// after 2 s.
    pub fn thesis() -> Self {
        GustConfig {
            t_start: 25.0,
            t_rise: 2.0,
            amplitude: Vector3::new(2.0, 2.0, 1.0),
        }
    }

    /// Gust velocity (m/s, world frame) at time `t` (s), per component
    ///
    /// - 0 for t ≤ t_s (and for a NaN `t`),
    /// - (A/2)(1 − cos(π (t − t_s)/t_r)) for t_s ≤ t ≤ t_s + t_r,
    /// - A for t ≥ t_s + t_r (the gust is held, it does not decay).
    ///
    /// Continuous with a continuous first derivative at both ends.
    pub fn velocity(&self, t: f64) -> Vector3<f64> {
        let s = t - self.t_start;
        if s >= self.t_rise {
            self.amplitude
        } else if s > 0.0 {
            let c = (std::f64::consts::PI * s / self.t_rise).cos();
            self.amplitude * (0.5 * (1.0 - c))
        } else {
            Vector3::zeros() // before the onset, and for a NaN time
        }
    }
}

impl Default for GustConfig {
    /// [`GustConfig::thesis`].
    fn default() -> Self {
        Self::thesis()
    }
}
