//! The thesis's reference platforms, one source of truth for the CLI, scenario files, tests,
//! docs, benches and figures.
//!
//! | [`Preset`] | name | source | n | α, β | ū (Hz²) |
//! |---|---|---|---|---|---|
//! | [`Preset::Table21`] ([`table_2_1`], [`hexarotor_table_2_1_params`]) | `table-2-1` | Table 2.1 (β = 0 in Ch. 2, given in Ch. 3) | 6 | given | 108² |
//! | [`Preset::Ch4`] ([`ch4_platform`]) | `ch4` | §4.5 + docs/decisions.md | 6 | 25°, 10° | 83.5² |
//! | [`Preset::Octarotor`] ([`octarotor`]) | `octarotor` | App. A | 8 | given | 108² |
//!
//! Table 2.1: m = 3.5 kg, ℓ = 0.385 m, c_f = 1.5e−3 N/Hz², c_τ = 4.59e−5 N·m/Hz², ū = 108² Hz².
//! The thesis gives no inertia; every preset carries the documented choice
//! J = diag(0.11, 0.11, 0.20) kg·m² (docs/decisions.md, "The Chapter 4 platform") so that dynamics can run.
//! The App. A octarotor uses Table 2.1's rotor, arm and mass: App. A does not list its
//! parameters (an assumption, stated in the issue note; it changes the scale
//! of Fig A.1, not its peaks).
//!
//! A preset is its [`PresetConstants`] (every parameter of the platform but the angles, plus
//! the angles it fixes, if any); [`PresetConstants::builder`] turns them into a
//! [`PlatformBuilder`] on which a caller applies its overrides, so a platform is always exactly
//! its preset plus its overrides.
//!
//! ```
//! # fn main() -> Result<(), tiltlab_model::ModelError> {
//! use tiltlab_model::Preset;
//! let preset: Preset = "ch4".parse()?;
//! let c = preset.constants();
//! assert_eq!((c.n_rotors, c.u_max), (6, 83.5 * 83.5));
//! // The preset's own angles (25°, 10°), then an override of the mass.
//! let (alpha, beta) = c.angles.unwrap_or((0.0, 0.0));
//! let platform = c.builder(alpha, beta).mass(4.0).build()?;
//! assert_eq!(platform.mass(), 4.0);
//! assert!(Preset::all().iter().all(|p| p.to_string().parse() == Ok(*p)));
//! # Ok(()) }
//! ```

use std::fmt;
use std::str::FromStr;

use nalgebra::{Matrix3, Vector3};

use crate::{ModelError, platform::Platform, platform::PlatformBuilder};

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
/// Standard gravity g₀ (m/s²); Table 2.3's printed V_FBh column matches it (docs/decisions.md).
pub const G_STANDARD: f64 = 9.80665;

/// Documented inertia (kg·m², body frame), the thesis gives none.
pub fn default_inertia() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(0.11, 0.11, 0.20))
}

/// Every parameter a preset fixes (SI units, angles in rad). Each is uniform over the rotors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetConstants {
    /// Number of rotors n.
    pub n_rotors: usize,
    /// The (cant α, dihedral β) the preset itself fixes (rad), `None` where the preset is a
    /// family over the angles (the caller gives them).
    pub angles: Option<(f64, f64)>,
    /// Arm length ℓ (m).
    pub arm_length: f64,
    /// Thrust coefficient c_f (N/Hz²).
    pub c_f: f64,
    /// Drag-moment coefficient c_τ (N·m/Hz²).
    pub c_tau: f64,
    /// Input bound ū (Hz²).
    pub u_max: f64,
    /// Total mass m (kg).
    pub mass: f64,
    /// Gravity g (m/s²).
    pub gravity: f64,
    /// Inertia J (kg·m², body frame).
    pub inertia: Matrix3<f64>,
}

impl PresetConstants {
    /// A builder holding every constant, at cant `alpha` and dihedral `beta` (rad); apply
    /// overrides to it, then [`PlatformBuilder::build`].
    pub fn builder(&self, alpha: f64, beta: f64) -> PlatformBuilder {
        self.builder_with_rotors(self.n_rotors, alpha, beta)
    }

    /// As [`PresetConstants::builder`] with `n_rotors` rotors instead of the preset's.
    pub fn builder_with_rotors(&self, n_rotors: usize, alpha: f64, beta: f64) -> PlatformBuilder {
        Platform::builder(n_rotors)
            .cant(alpha)
            .dihedral(beta)
            .arm_length(self.arm_length)
            .c_f(self.c_f)
            .c_tau(self.c_tau)
            .u_max(self.u_max)
            .mass(self.mass)
            .gravity(self.gravity)
            .inertia(self.inertia)
    }
}

/// Table 2.1's rotor, arm, mass, ū and gravity on an `n`-rotor star, J = [`default_inertia`];
/// the angles are the caller's.
pub fn table_2_1_constants(n_rotors: usize) -> PresetConstants {
    PresetConstants {
        n_rotors,
        angles: None,
        arm_length: TABLE_2_1_ARM,
        c_f: TABLE_2_1_CF,
        c_tau: TABLE_2_1_CTAU,
        u_max: TABLE_2_1_UMAX,
        mass: TABLE_2_1_MASS,
        gravity: G_THESIS,
        inertia: default_inertia(),
    }
}

/// The Chapter 4 platform (docs/decisions.md): Table 2.1's ℓ, c_f, c_τ, m and g, α = 25°, β = 10°,
/// ū = 83.5² Hz², J = [`default_inertia`].
pub fn ch4_constants() -> PresetConstants {
    PresetConstants {
        angles: Some((25f64.to_radians(), 10f64.to_radians())),
        u_max: CH4_UMAX,
        ..table_2_1_constants(6)
    }
}

/// The App. A octarotor: [`table_2_1_constants`] on n = 8 rotors (App. A does not list its
/// parameters, see the module docs); the angles are the caller's.
pub fn octarotor_constants() -> PresetConstants {
    table_2_1_constants(8)
}

/// A named reference platform. Adding one: a `*_constants` function above, a variant here,
/// its arm in [`Preset::info`] and its entry in [`Preset::all`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Preset {
    /// Table 2.1's hexarotor ([`table_2_1_constants`]); the angles are the caller's.
    Table21,
    /// The Chapter 4 platform ([`ch4_constants`]).
    Ch4,
    /// The App. A octarotor ([`octarotor_constants`]); the angles are the caller's.
    Octarotor,
}

/// What a [`Preset`] is: its name, its description and its constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetInfo {
    /// The name used on the command line, in scenario files and in JSON.
    pub name: &'static str,
    /// One line for help texts (no final period).
    pub description: &'static str,
    /// The platform's constants.
    pub constants: PresetConstants,
}

impl Preset {
    /// Every preset, in the order help texts list them.
    pub const fn all() -> &'static [Preset] {
        &[Preset::Table21, Preset::Ch4, Preset::Octarotor]
    }

    /// Name, description and constants: the one place a preset is defined.
    pub fn info(self) -> PresetInfo {
        match self {
            Preset::Table21 => PresetInfo {
                name: "table-2-1",
                description: "Thesis Table 2.1: m = 3.5 kg, ℓ = 0.385 m, c_f = 1.5e-3 N/Hz², \
                              c_τ = 4.59e-5 N·m/Hz², ū = 108² Hz², g = 9.81 m/s²",
                constants: table_2_1_constants(6),
            },
            Preset::Ch4 => PresetInfo {
                name: "ch4",
                description: "The Ch. 4 platform: Table 2.1's constants, α = 25°, β = 10°, \
                              ū = 83.5² Hz², J = diag(0.11, 0.11, 0.20) kg·m²",
                constants: ch4_constants(),
            },
            Preset::Octarotor => PresetInfo {
                name: "octarotor",
                description: "The App. A octarotor (n = 8) with Table 2.1's rotor, arm, mass \
                              and ū (App. A lists no parameters)",
                constants: octarotor_constants(),
            },
        }
    }

    /// The name used on the command line, in scenario files and in JSON.
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// One line for help texts.
    pub fn description(self) -> &'static str {
        self.info().description
    }

    /// The platform's constants.
    pub fn constants(self) -> PresetConstants {
        self.info().constants
    }

    /// The preset's platform at cant `alpha` and dihedral `beta` (rad).
    ///
    /// # Errors
    /// [`ModelError::NonFinite`] if an angle is not finite.
    pub fn platform(self, alpha: f64, beta: f64) -> Result<Platform, ModelError> {
        self.constants().builder(alpha, beta).build()
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = ModelError;

    /// Parses a preset's [`Preset::name`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Preset::all()
            .iter()
            .copied()
            .find(|p| p.name() == s)
            .ok_or_else(|| ModelError::UnknownPreset {
                name: s.to_string(),
                expected: Preset::all()
                    .iter()
                    .map(|p| format!("`{}`", p.name()))
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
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
    Preset::Table21.platform(alpha, beta)
}

/// An `n`-rotor star platform with Table 2.1's rotor, arm, mass and ū.
///
/// # Errors
/// [`ModelError`] for a bad count or non-finite angle.
pub fn star_table_2_1_params(n: usize, alpha: f64, beta: f64) -> Result<Platform, ModelError> {
    table_2_1_constants(n).builder(alpha, beta).build()
}

/// The App. A octarotor (n = 8) with cant `alpha` and dihedral `beta` (rad).
///
/// # Errors
/// [`ModelError::NonFinite`] if an angle is not finite.
pub fn octarotor(alpha: f64, beta: f64) -> Result<Platform, ModelError> {
    Preset::Octarotor.platform(alpha, beta)
}

/// The Chapter 4 platform (docs/decisions.md): α = 25°, β = 10°, Table 2.1's ℓ, c_f, c_τ, m,
/// ū = 83.5² Hz², J = [`default_inertia`] ([`Preset::Ch4`]).
///
/// # Errors
/// Never for these constants; the `Result` keeps the signature uniform.
pub fn ch4_platform() -> Result<Platform, ModelError> {
    let c = ch4_constants();
    let (alpha, beta) = c.angles.unwrap_or_default();
    c.builder(alpha, beta).build()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_round_trip() {
        let all = Preset::all();
        for (i, p) in all.iter().enumerate() {
            assert_eq!(p.name().parse::<Preset>(), Ok(*p));
            assert_eq!(p.to_string(), p.name());
            assert!(!p.description().is_empty());
            assert!(all[..i].iter().all(|q| q.name() != p.name()));
            assert!(p.platform(0.3, 0.1).is_ok(), "{p}");
        }
        let e = "hexa".parse::<Preset>().expect_err("unknown");
        assert!(e.to_string().contains("`table-2-1`"), "{e}");
    }

    #[test]
    fn ch4_is_table_2_1_with_its_own_input_bound_and_angles() {
        let (t, c) = (table_2_1_constants(6), ch4_constants());
        assert_eq!(
            PresetConstants {
                angles: None,
                u_max: TABLE_2_1_UMAX,
                ..c
            },
            t
        );
        let p = ch4_platform().expect("valid");
        assert_eq!(p.u_max()[0], CH4_UMAX);
        assert_eq!(p.rotors()[0].cant, 25f64.to_radians());
    }
}
