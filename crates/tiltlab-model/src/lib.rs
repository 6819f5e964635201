//! # tiltlab-model
//!
//! The actuation model and rigid-body dynamics of star-shaped tilted multirotors (STMs), thesis
//! §1.2.2, Ch. 2 (cant angle α), Ch. 3 (dihedral angle β) and App. A (octarotor).
//!
//! Rotor `i = 1..n` (0-based `rotor_idx = i − 1` in code) sits at
//! `p_i = ℓ R_z((i−1)2π/n) e₁ + h e₃` (1.3; `h` is an optional rotor height) and spins about
//! `z_Pi = R_z((i−1)2π/n) R_y(β) R_x((−1)^i α) e₃` (3.1; β = 0 gives (2.1)). With inputs
//! `u_i = ω_i² ∈ [0, ū]` (Hz²) the body-frame control force and moment are
//! `f_c = F u`, `τ_c = M u` (1.7–1.8, 3.5) with
//!
//! ```text
//! F[:, i] = c_f,i z_Pi                                   [N / Hz²]
//! M[:, i] = c_f,i p_i × z_Pi + κ_i c_τ,i z_Pi            [N·m / Hz²]
//! ```
//!
//! Every rotor parameter can be overridden per rotor (thesis §6.1.1, future work).
//!
//! Modules:
//! - [`platform`]: validated platform parameters, allocation matrices, rank and full actuation;
//! - [`decomposition`]: the control-force decomposition of §1.2.2.3 (A, B, H = F B);
//! - [`dynamics`]: rigid-body dynamics (1.12) and (1.17) as pure functions;
//! - [`presets`]: the thesis's reference platforms (Table 2.1, Ch. 4, App. A) and [`Preset`],
//!   the one list of named platforms the CLI, scenario files and figures share.
//!
//! Units: SI throughout (kg, m, s, N, N·m); inputs in Hz² (squared spin rate); angles in radians.
//! Frames: body frame 𝓕_B (z up through the rotor plane), world frame 𝓕_W (z up, gravity −g e₃).
//!
//! ```
//! # fn main() -> Result<(), tiltlab_model::ModelError> {
//! use tiltlab_model::presets;
//! let platform = presets::table_2_1(42f64.to_radians())?;
//! assert!(platform.is_fully_actuated());
//! let hover = platform.force_matrix() * nalgebra::DVector::from_element(6, 1000.0);
//! assert!(hover.z > 0.0);
//! # Ok(()) }
//! ```

pub mod decomposition;
pub mod dynamics;
pub mod platform;
pub mod presets;

pub use decomposition::Decomposition;
pub use dynamics::{EulerState, ExternalWrench, QuatState, RigidBody};
pub use platform::{
    Platform, PlatformBuilder, Rotor, RotorOverride, SpinConvention, rotor_axis, rotor_position,
};
pub use presets::{Preset, PresetConstants, PresetInfo};

/// Errors of the model crate: malformed parameters. A numerical outcome (a rank-deficient
/// platform, for instance) is reported as data where it can be, see [`Platform::allocation_rank`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter is NaN or infinite.
    #[error("parameter `{field}` is not finite (got {value})")]
    NonFinite {
        /// Name of the parameter.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter lies outside its admissible range.
    #[error("parameter `{field}` = {value} is out of range: {expected}")]
    OutOfRange {
        /// Name of the parameter.
        field: &'static str,
        /// Offending value.
        value: f64,
        /// Human-readable admissible range.
        expected: &'static str,
    },
    /// Too few or too many rotors.
    #[error("a star-shaped platform needs {min}..={max} rotors, got {n_rotors}")]
    RotorCount {
        /// Requested number of rotors.
        n_rotors: usize,
        /// Smallest supported count.
        min: usize,
        /// Largest supported count.
        max: usize,
    },
    /// A per-rotor override names a rotor that does not exist.
    #[error("rotor index {rotor_idx} is out of range for a {n_rotors}-rotor platform")]
    RotorIndex {
        /// 0-based rotor index given.
        rotor_idx: usize,
        /// Number of rotors.
        n_rotors: usize,
    },
    /// A matrix that must have full rank does not.
    #[error("{what} has rank {rank}, expected {expected}")]
    RankDeficient {
        /// Which matrix.
        what: &'static str,
        /// Numerical rank found.
        rank: usize,
        /// Rank required.
        expected: usize,
    },
    /// The state vector is at a singularity of its parametrisation.
    #[error("Euler-angle kinematics singular at pitch θ = {pitch} rad (|cos θ| < {tolerance})")]
    GimbalLock {
        /// Pitch angle (rad).
        pitch: f64,
        /// Tolerance on |cos θ|.
        tolerance: f64,
    },
    /// A preset name that no [`Preset`] has.
    #[error("unknown preset `{name}`, expected one of {expected}")]
    UnknownPreset {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        expected: String,
    },
    /// A state or input vector has the wrong length.
    #[error("`{field}` has length {got}, expected {expected}")]
    Dimension {
        /// Name of the vector.
        field: &'static str,
        /// Length given.
        got: usize,
        /// Length expected.
        expected: usize,
    },
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::NonFinite { field, value })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, ModelError> {
    let v = finite(field, value)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(ModelError::OutOfRange {
            field,
            value,
            expected: "> 0",
        })
    }
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, ModelError> {
    let v = finite(field, value)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(ModelError::OutOfRange {
            field,
            value,
            expected: ">= 0",
        })
    }
}
