//! Resolution of the platform options into validated [`Platform`]s.

use anyhow::{Context, Result, bail};
use serde::Serialize;
use tiltlab_model::{Platform, Preset, PresetConstants};

use crate::cli::PlatformArgs;

/// The platform parameters after applying the overrides to the preset (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    /// Preset the constants came from.
    pub preset: Preset,
    /// Number of rotors n.
    pub n_rotors: usize,
    /// Mass m (kg).
    pub mass_kg: f64,
    /// Gravity g (m/s²).
    pub gravity: f64,
    /// Input bound ū (Hz²).
    pub u_max: f64,
    /// Thrust coefficient c_f (N/Hz²).
    pub c_f: f64,
    /// Drag coefficient c_τ (N·m/Hz²).
    pub c_tau: f64,
    /// Arm length ℓ (m).
    pub arm_length_m: f64,
    /// Stopped rotor, 1-based.
    pub failed_rotor: Option<usize>,
    /// The preset's constants (for what the options do not set: the inertia).
    constants: PresetConstants,
}

impl Resolved {
    /// Applies the options to their preset.
    pub fn from_args(a: &PlatformArgs) -> Self {
        let c = a.preset.constants();
        Resolved {
            preset: a.preset,
            n_rotors: a.rotors.unwrap_or(c.n_rotors),
            mass_kg: a.mass.unwrap_or(c.mass),
            gravity: a.gravity.unwrap_or(c.gravity),
            u_max: a.umax.unwrap_or(c.u_max),
            c_f: a.cf.unwrap_or(c.c_f),
            c_tau: a.ctau.unwrap_or(c.c_tau),
            arm_length_m: a.arm_length.unwrap_or(c.arm_length),
            failed_rotor: a.failed_rotor,
            constants: c,
        }
    }

    /// The validated platform at cant `alpha` and dihedral `beta` (rad), with the failed rotor
    /// (if any) stopped.
    ///
    /// # Errors
    /// A parameter out of range (n ∉ 3..=16, m, g, ℓ, c_f, ū ≤ 0, c_τ < 0, failed rotor ∉ 1..=n).
    pub fn platform(&self, alpha: f64, beta: f64) -> Result<Platform> {
        // The model accepts ū = 0 (a stopped rotor), but a platform with every rotor stopped
        // has no force polytope at all.
        if self.u_max.is_nan() || self.u_max <= 0.0 {
            bail!(
                "--umax must be > 0 Hz² (got {}): ū = 0 stops every rotor",
                self.u_max
            );
        }
        let platform: Platform = self
            .constants
            .builder_with_rotors(self.n_rotors, alpha, beta)
            .arm_length(self.arm_length_m)
            .c_f(self.c_f)
            .c_tau(self.c_tau)
            .u_max(self.u_max)
            .mass(self.mass_kg)
            .gravity(self.gravity)
            .build()
            .context("invalid platform parameters")?;
        match self.failed_rotor {
            None => Ok(platform),
            Some(i) => {
                let n = self.n_rotors;
                if i == 0 || i > n {
                    bail!(
                        "--failed-rotor {i} is out of range: rotors are numbered 1..={n} for a \
                         {n}-rotor platform"
                    );
                }
                platform
                    .with_stopped_rotor(i - 1)
                    .with_context(|| format!("cannot stop rotor {i}"))
            }
        }
    }

    /// `true` when every rotor has the same parameters and none is stopped, so the
    /// allocation-free V_F formula applies.
    pub fn is_uniform(&self) -> bool {
        self.failed_rotor.is_none()
    }

    /// The JSON echo of these parameters at the given angles.
    pub fn echo(&self, alpha_deg: f64, beta_deg: f64, method: &'static str) -> Inputs {
        Inputs {
            preset: self.preset.name(),
            method,
            n_rotors: self.n_rotors,
            alpha_deg,
            beta_deg,
            mass_kg: self.mass_kg,
            gravity: self.gravity,
            u_max: self.u_max,
            c_f: self.c_f,
            c_tau: self.c_tau,
            arm_length_m: self.arm_length_m,
            failed_rotor: self.failed_rotor,
        }
    }
}

/// The resolved inputs as echoed in `analyze --json` (SI units).
#[derive(Debug, Clone, Serialize)]
pub struct Inputs {
    /// Preset name.
    pub preset: &'static str,
    /// Construction method.
    pub method: &'static str,
    /// Number of rotors.
    pub n_rotors: usize,
    /// Cant α (deg).
    pub alpha_deg: f64,
    /// Dihedral β (deg).
    pub beta_deg: f64,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Gravity (m/s²).
    pub gravity: f64,
    /// Input bound (Hz²).
    pub u_max: f64,
    /// Thrust coefficient (N/Hz²).
    pub c_f: f64,
    /// Drag coefficient (N·m/Hz²).
    pub c_tau: f64,
    /// Arm length (m).
    pub arm_length_m: f64,
    /// Stopped rotor (1-based) or null.
    pub failed_rotor: Option<usize>,
}
