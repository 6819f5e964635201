//! # tiltlab-testkit
//!
//! Test support shared by the property tests of `tiltlab-model` and `tiltlab-polytope` (a
//! dev-dependency only, never published): the proptest configuration with a committed failure
//! file ([`config`]), edge-biased angles ([`edge_biased`], [`alpha_centres`],
//! [`beta_strategy`]), random platforms ([`Spec`], [`spec`] and its [`SpecSpace`]), and the
//! hybrid tolerance comparison and panic guard of the properties ([`close`], [`no_panic`]).
//!
//! **The strategies draw exactly what the per-crate copies they replace drew**, in the same
//! order, so every committed failure seed (`tests/proptest-regressions/*.txt` of each crate)
//! still replays the case it recorded: the fields a crate's space does not vary are `Just`
//! values, which consume no randomness (e.g. the model's platforms draw a rotor height and fix
//! the mass at 3.5 kg; the polytope's draw the mass and fix the height at 0).

use std::f64::consts::{FRAC_PI_2, PI};
use std::ops::RangeInclusive;
use std::panic::{AssertUnwindSafe, catch_unwind};

use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, TestCaseError};
use tiltlab_model::{Platform, PlatformBuilder, RotorOverride, SpinConvention};

/// Gravity used by every generated platform (the builder's default, the thesis's value), m/s².
pub const G: f64 = 9.81;

/// A proptest configuration with `cases` cases whose failure seeds are read from and written
/// to `regressions` (a path, usually `concat!(env!("CARGO_MANIFEST_DIR"),
/// "/tests/proptest-regressions/<test file>.txt")`, committed so that every run replays past
/// failures first).
///
/// proptest's default `SourceParallel` persistence looks for a `lib.rs`/`main.rs` above the
/// test file, finds none for `tests/*.rs`, warns and falls back to
/// `tests/<file>.proptest-regressions`; the explicit path avoids both.
pub fn config(regressions: &'static str, cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(regressions))),
        ..ProptestConfig::default()
    }
}

// ------------------------------------------------------------------------------------------
// Angles
// ------------------------------------------------------------------------------------------

/// An angle in `[lo, hi]` (rad): 60 % uniform, 10 % exactly one of `centres`, 30 % within
/// 10^(−12…−1) of one (clamped to `[lo, hi]`).
pub fn edge_biased(lo: f64, hi: f64, centres: Vec<f64>) -> BoxedStrategy<f64> {
    let near = (
        prop::sample::select(centres.clone()),
        any::<bool>(),
        -12.0..-1.0f64,
    )
        .prop_map(move |(c, up, e)| {
            let d = 10f64.powf(e);
            (if up { c + d } else { c - d }).clamp(lo, hi)
        });
    prop_oneof![
        6 => lo..=hi,
        1 => prop::sample::select(centres),
        3 => near,
    ]
    .boxed()
}

/// Cant angles (rad) where M loses rank at β = 0 (`a = −c_f ℓ s + ε c_τ c = 0` or
/// `b = c_f ℓ c + ε c_τ s = 0`, ε = ±1 by convention), plus 0, π/2, π.
pub fn alpha_centres(c_f: f64, arm: f64, c_tau: f64) -> Vec<f64> {
    let r = c_tau / (c_f * arm);
    let a1 = r.atan();
    let a2 = (1.0 / r).atan();
    vec![0.0, FRAC_PI_2, PI, a1, PI - a1, a2, PI - a2]
}

/// A dihedral angle β ∈ [−π/2, π/2] (rad), edge-biased towards −π/2, 0, π/2.
pub fn beta_strategy() -> BoxedStrategy<f64> {
    edge_biased(-FRAC_PI_2, FRAC_PI_2, vec![-FRAC_PI_2, 0.0, FRAC_PI_2])
}

/// Either spin convention, equally likely.
pub fn spin_strategy() -> impl Strategy<Value = SpinConvention> {
    prop_oneof![
        Just(SpinConvention::PrintedMatrix),
        Just(SpinConvention::Text)
    ]
}

// ------------------------------------------------------------------------------------------
// Platforms
// ------------------------------------------------------------------------------------------

/// A random platform: uniform parameters, spin convention, ≤ 2 per-rotor overrides (SI units:
/// angles in rad, lengths in m, `c_f` in N/Hz², `c_τ` in N·m/Hz², `ū` in Hz², mass in kg).
#[derive(Debug, Clone)]
pub struct Spec {
    /// Number of rotors.
    pub n: usize,
    /// Cant angle α.
    pub alpha: f64,
    /// Dihedral angle β.
    pub beta: f64,
    /// Arm length ℓ.
    pub arm: f64,
    /// Rotor height above the CoM plane.
    pub height: f64,
    /// Thrust coefficient.
    pub c_f: f64,
    /// Drag-torque coefficient.
    pub c_tau: f64,
    /// Input bound ū.
    pub u_max: f64,
    /// Mass.
    pub mass: f64,
    /// Spin convention.
    pub spin: SpinConvention,
    /// Per-rotor overrides `(rotor index, override)`.
    pub overrides: Vec<(usize, RotorOverride)>,
}

impl Spec {
    /// The platform's builder (gravity [`G`]).
    pub fn builder(&self) -> PlatformBuilder {
        let mut b = Platform::builder(self.n)
            .cant(self.alpha)
            .dihedral(self.beta)
            .arm_length(self.arm)
            .height(self.height)
            .c_f(self.c_f)
            .c_tau(self.c_tau)
            .u_max(self.u_max)
            .mass(self.mass)
            .gravity(G)
            .spin_convention(self.spin);
        for (i, ov) in &self.overrides {
            b = b.rotor_override(*i, *ov);
        }
        b
    }

    /// The platform (generated parameters are always valid).
    ///
    /// # Panics
    /// If the builder rejects the generated parameters (a bug of the strategy).
    pub fn platform(&self) -> Platform {
        self.builder()
            .build()
            .expect("generated parameters are within the valid ranges")
    }

    /// Characteristic force scale `c_f ū n` (N) for absolute tolerances.
    pub fn force_scale(&self) -> f64 {
        self.c_f * self.u_max * self.n as f64
    }
}

/// Which per-rotor overrides a [`spec`] may carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overrides {
    /// Any field, the azimuth included (the model's properties).
    AnyWithAzimuth,
    /// Any field but the azimuth.
    Any,
    /// Any field but the azimuth and κ (κ overrides ignore the spin convention).
    NoKappa,
    /// Only ū (including stopped rotors).
    UMaxOnly,
}

/// A random per-rotor override: each field present with probability 0.3 (the azimuth only
/// with `azimuth`, κ only with `kappa`).
pub fn override_strategy(azimuth: bool, kappa: bool) -> impl Strategy<Value = RotorOverride> {
    let w = 0.3;
    (
        if azimuth {
            prop::option::weighted(w, -PI..PI).boxed()
        } else {
            Just(None).boxed()
        },
        prop::option::weighted(w, edge_biased(0.0, PI, vec![0.0, FRAC_PI_2, PI])),
        prop::option::weighted(w, beta_strategy()),
        prop::option::weighted(w, 0.1..1.0f64),
        prop::option::weighted(w, -0.1..0.1f64),
        prop::option::weighted(w, 5e-4..5e-3f64),
        prop::option::weighted(w, 0.0..2e-4f64),
        if kappa {
            prop::option::weighted(w, prop::sample::select(vec![-1.0, 1.0])).boxed()
        } else {
            Just(None).boxed()
        },
        prop::option::weighted(w, prop_oneof![1 => Just(0.0), 3 => 900.0..22_500.0f64]),
    )
        .prop_map(
            |(azimuth, cant, dihedral, arm_length, height, c_f, c_tau, kappa, u_max)| {
                RotorOverride {
                    azimuth,
                    cant,
                    dihedral,
                    arm_length,
                    height,
                    c_f,
                    c_tau,
                    kappa,
                    u_max,
                }
            },
        )
}

/// The space of platforms a [`spec`] draws from.
#[derive(Debug, Clone)]
pub struct SpecSpace {
    /// Rotor counts.
    pub ns: RangeInclusive<usize>,
    /// Draw a rotor height (0 w.p. 3/4, else uniform in ±0.1 m); otherwise 0.
    pub height: bool,
    /// Draw the mass uniformly in [0.3, 10] kg; otherwise 3.5 kg.
    pub mass: bool,
    /// β fixed at 0 instead of edge-biased.
    pub beta_zero: bool,
    /// Which overrides.
    pub overrides: Overrides,
}

impl SpecSpace {
    /// The polytope crate's platforms: `ns` rotors, random mass, height 0.
    pub fn polytope(ns: RangeInclusive<usize>, beta_zero: bool, overrides: Overrides) -> Self {
        Self {
            ns,
            height: false,
            mass: true,
            beta_zero,
            overrides,
        }
    }

    /// The model crate's platforms: 3–8 rotors, random height, mass 3.5 kg, any override.
    pub fn model() -> Self {
        Self {
            ns: 3..=8,
            height: true,
            mass: false,
            beta_zero: false,
            overrides: Overrides::AnyWithAzimuth,
        }
    }
}

/// A random platform from `space`: uniform `ℓ ∈ [0.1, 1)`, `c_f ∈ [5e−4, 5e−3)`,
/// `c_τ` 0 w.p. 1/5 else in `[0, 2e−4)`, `ū ∈ [900, 22 500)`, either spin convention,
/// edge-biased α ∈ [0, π] (towards [`alpha_centres`]) and β, ≤ 2 overrides.
pub fn spec(space: SpecSpace) -> impl Strategy<Value = Spec> {
    let SpecSpace {
        ns,
        height,
        mass,
        beta_zero,
        overrides,
    } = space;
    (
        ns,
        0.1..1.0f64,
        if height {
            prop_oneof![3 => Just(0.0), 1 => -0.1..0.1f64].boxed()
        } else {
            Just(0.0).boxed()
        },
        5e-4..5e-3f64,
        prop_oneof![1 => Just(0.0), 4 => 0.0..2e-4f64],
        900.0..22_500.0f64,
        if mass {
            (0.3..10.0f64).boxed()
        } else {
            Just(3.5).boxed()
        },
        spin_strategy(),
    )
        .prop_flat_map(move |(n, arm, height, c_f, c_tau, u_max, mass, spin)| {
            let beta = if beta_zero {
                Just(0.0).boxed()
            } else {
                beta_strategy()
            };
            let ovs = match overrides {
                Overrides::AnyWithAzimuth => {
                    prop::collection::vec((0..n, override_strategy(true, true)), 0..=2).boxed()
                }
                Overrides::Any => {
                    prop::collection::vec((0..n, override_strategy(false, true)), 0..=2).boxed()
                }
                Overrides::NoKappa => {
                    prop::collection::vec((0..n, override_strategy(false, false)), 0..=2).boxed()
                }
                Overrides::UMaxOnly => prop::collection::vec(
                    (
                        0..n,
                        prop_oneof![Just(0.0), 900.0..22_500.0f64].prop_map(|u| RotorOverride {
                            u_max: Some(u),
                            ..RotorOverride::default()
                        }),
                    ),
                    0..=2,
                )
                .boxed(),
            };
            (
                edge_biased(0.0, PI, alpha_centres(c_f, arm, c_tau)),
                beta,
                ovs,
            )
                .prop_map(move |(alpha, beta, overrides)| Spec {
                    n,
                    alpha,
                    beta,
                    arm,
                    height,
                    c_f,
                    c_tau,
                    u_max,
                    mass,
                    spin,
                    overrides,
                })
        })
}

// ------------------------------------------------------------------------------------------
// Comparisons
// ------------------------------------------------------------------------------------------

/// Hybrid comparison `|got − want| ≤ atol + rtol·max(|got|, |want|)`; NaN equals NaN, an
/// infinity equals only the same infinity. The message names both values and the difference.
///
/// # Errors
/// A failing [`TestCaseError`] naming `what` when the values differ.
pub fn close(what: &str, got: f64, want: f64, rtol: f64, atol: f64) -> Result<(), TestCaseError> {
    if got.is_nan() && want.is_nan() {
        return Ok(());
    }
    if got.is_infinite() || want.is_infinite() {
        let same = got.is_infinite()
            && want.is_infinite()
            && got.is_sign_positive() == want.is_sign_positive();
        return if same {
            Ok(())
        } else {
            Err(TestCaseError::fail(format!(
                "{what}: got {got:e}, want {want:e}"
            )))
        };
    }
    let diff = (got - want).abs();
    let tol = atol + rtol * got.abs().max(want.abs());
    if diff <= tol {
        Ok(())
    } else {
        Err(TestCaseError::fail(format!(
            "{what}: got {got:.17e}, want {want:.17e}, |diff| = {diff:e} > tol {tol:e}"
        )))
    }
}

/// Runs `f`, turning a panic into a test failure naming `what`.
///
/// # Errors
/// A failing [`TestCaseError`] with the panic message if `f` panics.
pub fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|e| {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_string()))
            .unwrap_or_default();
        TestCaseError::fail(format!("{what} panicked: {msg}"))
    })
}
