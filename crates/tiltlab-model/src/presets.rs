//! The thesis's reference platforms, shared by tests, docs, benches and figures.
//!
//! | preset | source | n | α, β | ū (Hz²) |
//! |---|---|---|---|---|
//! | [`table_2_1`] | Table 2.1 | 6 | given, 0 | 108² |
//! | [`hexarotor_table_2_1_params`] | Table 2.1 with β (Ch. 3) | 6 | given | 108² |
//! | [`ch4_platform`] | §4.5 + SPEC-NOTES | 6 | 25°, 10° | 83.5² |
//! | [`octarotor`] | App. A | 8 | given | 108² |
//!
//! Table 2.1: m = 3.5 kg, ℓ = 0.385 m, c_f = 1.5e−3 N/Hz², c_τ = 4.59e−5 N·m/Hz², ū = 108² Hz².
//! The thesis gives no inertia; every preset carries the documented choice
//! J = diag(0.11, 0.11, 0.20) kg·m² (SPEC-NOTES, Ch. 4) so that dynamics can run.
//! App. A does not list the octarotor's parameters: we use Table 2.1's rotor, arm and mass
//! (an assumption, stated in the issue note; it changes the scale of Fig A.1, not its peaks).

use nalgebra::{Matrix3, Vector3};

use crate::{ModelError, platform::Platform};

/// Table 2.1 mass (kg).
pub const TABLE_2_1_MASS: f64 = 3.5;
/// Table 2.1 arm length (m).
pub const TABLE_2_1_ARM: f64 = 0.385;
/// Table 2.1 thrust coefficient (N/Hz²).
pub const TABLE_2_1_CF: f64 = 1.5e-3;
/// Table 2.1 drag coefficient (N·m/Hz²).
pub const TABLE_2_1_CTAU: f64 = 4.59e-5;
/// Table 2.1 input bound ū = 108² (Hz²).
pub const TABLE_2_1_UMAX: f64 = 108.0 * 108.0;
/// Chapter 4 input bound ū = 83.5² (Hz²).
pub const CH4_UMAX: f64 = 83.5 * 83.5;
/// Thesis gravity (m/s²), used for Table 2.3.
pub const G_THESIS: f64 = 9.81;
/// Standard gravity g₀ (m/s²); Table 2.3's printed V_FBh column matches it (SPEC-NOTES).
pub const G_STANDARD: f64 = 9.80665;

/// Documented inertia (kg·m², body frame), the thesis gives none.
pub fn default_inertia() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(0.11, 0.11, 0.20))
}

/// The Table 2.1 hexarotor with cant `alpha` (rad) and β = 0 (Ch. 2).
///
/// # Errors
/// [`ModelError::NonFinite`] if `alpha` is not finite.
pub fn table_2_1(alpha: f64) -> Result<Platform, ModelError> {
    hexarotor_table_2_1_params(alpha, 0.0)
}

/// The Table 2.1 hexarotor with cant `alpha` and dihedral `beta` (rad) (Ch. 3).
///
/// # Errors
/// [`ModelError::NonFinite`] if an angle is not finite.
pub fn hexarotor_table_2_1_params(alpha: f64, beta: f64) -> Result<Platform, ModelError> {
    star_table_2_1_params(6, alpha, beta)
}

/// An `n`-rotor star platform with Table 2.1's rotor, arm, mass and ū.
///
/// # Errors
/// [`ModelError`] for a bad count or non-finite angle.
pub fn star_table_2_1_params(n: usize, alpha: f64, beta: f64) -> Result<Platform, ModelError> {
    Platform::builder(n)
        .cant(alpha)
        .dihedral(beta)
        .arm_length(TABLE_2_1_ARM)
        .c_f(TABLE_2_1_CF)
        .c_tau(TABLE_2_1_CTAU)
        .u_max(TABLE_2_1_UMAX)
        .mass(TABLE_2_1_MASS)
        .gravity(G_THESIS)
        .inertia(default_inertia())
        .build()
}

/// The App. A octarotor (n = 8) with cant `alpha` and dihedral `beta` (rad).
///
/// # Errors
/// [`ModelError::NonFinite`] if an angle is not finite.
pub fn octarotor(alpha: f64, beta: f64) -> Result<Platform, ModelError> {
    star_table_2_1_params(8, alpha, beta)
}

/// The Chapter 4 platform (SPEC-NOTES): α = 25°, β = 10°, Table 2.1's ℓ, c_f, c_τ, m,
/// ū = 83.5² Hz², J = [`default_inertia`].
///
/// # Errors
/// Never for these constants; the `Result` keeps the signature uniform.
pub fn ch4_platform() -> Result<Platform, ModelError> {
    Platform::builder(6)
        .cant(25f64.to_radians())
        .dihedral(10f64.to_radians())
        .arm_length(TABLE_2_1_ARM)
        .c_f(TABLE_2_1_CF)
        .c_tau(TABLE_2_1_CTAU)
        .u_max(CH4_UMAX)
        .mass(TABLE_2_1_MASS)
        .gravity(G_THESIS)
        .inertia(default_inertia())
        .build()
}
