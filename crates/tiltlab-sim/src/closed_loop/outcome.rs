//! What a run returns: the performance indexes of Table 4.2 ([`RunIndexes`], accumulated by
//! the loop), the divergence if any ([`Divergence`]), the optional trace ([`TraceSample`]).

use nalgebra::Vector3;
use tiltlab_model::dynamics::QuatState;

/// Why a run left the envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum DivergenceReason {
    /// ‖p − p_r‖ exceeded the bound.
    PositionError,
    /// ‖v‖ exceeded the bound.
    Speed,
    /// ‖ω‖ exceeded the bound.
    Rate,
    /// e_a exceeded the bound.
    AttitudeError,
    /// The controller returned a non-finite command or failed.
    Controller,
    /// The integrator failed (non-finite state).
    Integrator,
}

/// A divergence: when and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Time (s) of the sample at which the run left the envelope.
    pub t: f64,
    /// Which bound.
    pub reason: DivergenceReason,
    /// Details (the controller's or integrator's message, or the offending value).
    pub detail: String,
}

/// Running means of the indexes over the controller samples of one run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunIndexes {
    /// Number of samples averaged.
    pub samples: u64,
    /// Mean e_p (m).
    pub e_p_mean_m: f64,
    /// Mean e_a (deg).
    pub e_a_mean_deg: f64,
    /// Mean u_n (Hz²).
    pub u_n_mean: f64,
    /// Mean u_e (Hz²).
    pub u_e_mean: f64,
    /// Largest e_p (m).
    pub e_p_max_m: f64,
    /// Largest e_a (deg).
    pub e_a_max_deg: f64,
    /// Largest u_e (Hz²).
    pub u_e_max: f64,
    /// Fraction of samples with at least one saturated rotor.
    pub saturated_fraction: f64,
}

/// One recorded time-series sample (true state, reference, inputs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceSample {
    /// Time (s).
    pub t: f64,
    /// True position (m, 𝓕_W).
    pub p: Vector3<f64>,
    /// Reference position (m).
    pub p_r: Vector3<f64>,
    /// True ZYX Euler angles (rad, ψ unwrapped).
    pub delta: Vector3<f64>,
    /// Reference ZYX Euler angles (rad, from q_r, ψ unwrapped).
    pub delta_r: Vector3<f64>,
    /// e_p (m).
    pub e_p: f64,
    /// e_a (rad).
    pub e_a: f64,
    /// u_n (Hz², applied).
    pub u_n: f64,
    /// u_e (Hz²).
    pub u_e: f64,
    /// Wind velocity at the vehicle (m/s, 𝓕_W).
    pub wind: Vector3<f64>,
}

/// The result of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// Index means and maxima (over the samples before a divergence).
    pub indexes: RunIndexes,
    /// `Some` if the run left the envelope.
    pub divergence: Option<Divergence>,
    /// Recorded samples (empty unless `record_every > 0`).
    pub trace: Vec<TraceSample>,
    /// Final true state.
    pub final_state: QuatState,
}

#[derive(Default)]
pub(super) struct Accumulator {
    n: u64,
    e_p: f64,
    e_a: f64,
    u_n: f64,
    u_e: f64,
    e_p_max: f64,
    e_a_max: f64,
    u_e_max: f64,
    sat: u64,
}

impl Accumulator {
    pub(super) fn add(&mut self, e_p: f64, e_a: f64, u_n: f64, u_e: f64, saturated: bool) {
        self.n += 1;
        self.e_p += e_p;
        self.e_a += e_a;
        self.u_n += u_n;
        self.u_e += u_e;
        self.e_p_max = self.e_p_max.max(e_p);
        self.e_a_max = self.e_a_max.max(e_a);
        self.u_e_max = self.u_e_max.max(u_e);
        self.sat += u64::from(saturated);
    }

    pub(super) fn finish(&self) -> RunIndexes {
        if self.n == 0 {
            return RunIndexes::default();
        }
        let k = self.n as f64;
        RunIndexes {
            samples: self.n,
            e_p_mean_m: self.e_p / k,
            e_a_mean_deg: (self.e_a / k).to_degrees(),
            u_n_mean: self.u_n / k,
            u_e_mean: self.u_e / k,
            e_p_max_m: self.e_p_max,
            e_a_max_deg: self.e_a_max.to_degrees(),
            u_e_max: self.u_e_max,
            saturated_fraction: self.sat as f64 / k,
        }
    }
}
