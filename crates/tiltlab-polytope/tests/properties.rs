//! Property tests of the polytope crate's identities on bounded random platforms (STYLE "Tests"):
//! hull volume = zonotope formula, facet inequalities and Euler characteristic, closed forms =
//! general route, hover-section area by two routes, clip + complement = total, radial quadrature =
//! volume, spin-convention and rotation invariance, and "never panics" on arbitrary `f64`s.
//!
//! Inputs: α ∈ [0, π], β ∈ [−π/2, π/2], n ∈ 3..=8, random per-rotor overrides. Angles are drawn
//! *edge-biased*: 60 % uniformly, 10 % exactly at a special value (α ∈ {0, π/2, π} and the cant
//! angles where M loses rank at β = 0, `tan α = c_τ/(c_f ℓ)` or `cot α = c_τ/(c_f ℓ)` and their
//! mirrors; β ∈ {−π/2, 0, π/2}) and 30 % within 10^(−12…−1) of one.
//!
//! Known bugs found by these properties (see the `regression_*` tests at the end, `#[ignore]`d
//! until fixed): near-degenerate zero-moment polytopes (β within ~1e-8…1e-2 rad of 0, or α near
//! the rank-drop angles ≈ 85.5° / 175.5° for Table 2.1) made `zero_moment_polytope` return
//! `HullFailed` and `Polytope::clip` return `Inconsistent`. Fixed so far: the kernel basis (B2),
//! folded parry meshes accepted by `Polytope::from_triangles`, the exact builder's vertex test
//! dropping rim vertices of solids 1–2 × FLAT_RTOL thick, and the hull route on near-flat point
//! sets with clustered points (the in-house kernel's own flatness test, sliver facets collapsed
//! to an edge, folded sliver faces; `affine_dim` missing sets flat across their principal
//! plane), and flat containment (see the last regression tests). Each property runs twice: the
//! default test *rejects* (skips) cases that hit the known-bug error variants and degenerate
//! inputs, and its `*_strict` twin counts them as failures; the twins that still fail are
//! `#[ignore]`d with the reason (run with `cargo test -- --ignored`).
//!
//! Failure seeds are persisted to `tests/proptest-regressions/properties.txt` (committed; see the
//! README there). proptest's default `SourceParallel` persistence looks for a `lib.rs`/`main.rs`
//! above the test file, finds none for `tests/*.rs`, warns and falls back to
//! `tests/properties.proptest-regressions`; the explicit path below avoids both.

#![allow(clippy::unwrap_used)]

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::panic::{AssertUnwindSafe, catch_unwind};

use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, TestCaseError};
use tiltlab_model::platform::cant_sign;
use tiltlab_model::{Platform, PlatformBuilder, RotorOverride, SpinConvention, presets};
use tiltlab_polytope::closed_form::{self, HexParams, HoverCase};
use tiltlab_polytope::hover::{self, hover_section};
use tiltlab_polytope::hull::{HullInfo, MERGE_STEPS};
use tiltlab_polytope::sphere::{
    ball_intersection_volume, dome_volume, max_hover_tilt, radial_quadrature_volume,
};
use tiltlab_polytope::sweep::star_unconstrained_volume;
use tiltlab_polytope::zonotope::{
    force_generators, subset_sums, unconstrained_polytope, unconstrained_polytope_hull,
    unconstrained_volume,
};
use tiltlab_polytope::{
    BuildRoute, Halfspace, Method, Metric, Polytope, PolytopeError, ZeroMomentPolytope, analyze,
    evaluate, zero_moment_polytope,
};

// ------------------------------------------------------------------------------------------
// Configuration and helpers
// ------------------------------------------------------------------------------------------

/// Where proptest stores failure seeds (committed, see the directory's README).
const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/properties.txt"
);

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..ProptestConfig::default()
    }
}

/// Gravity used by every generated platform (the builder's default, the thesis's value).
const G: f64 = 9.81;

/// Whether the known robustness bug (near-degenerate F_B → `HullFailed`/`Inconsistent`) fails
/// the property or only rejects the case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Every `Err` is a failure.
    Strict,
    /// `HullFailed` and `Inconsistent` reject the case (known bug, see the module docs).
    SkipKnownBugs,
}

/// Smallest σ₃/σ₁ of M (running rotors' columns) below which [`Mode::SkipKnownBugs`] rejects a
/// case in the comparisons of *different* platforms (rotation, relabelling, convention). Bug B2
/// (the kernel basis from eig(MᵀM), accurate only to ~ε(σ₁/σ₃)²: 509.8 vs 497.4 N³ for two
/// labellings of one platform with σ₃/σ₁ = 2.5e-5) is fixed
/// (`regression_relabelling_changes_v_fb_near_a_rank_drop`); the skip stays because such
/// platforms have near-flat F_B with clustered slice vertices, on which the hull route can still
/// fail (`HullFailed`, the strict twins).
const MIN_MOMENT_CONDITIONING: f64 = 1e-2;

/// σ₃/σ₁ of the moment matrix restricted to running rotors (1 if fewer than 3 run).
fn moment_conditioning(p: &Platform) -> f64 {
    let cols: Vec<usize> = (0..p.n_rotors()).filter(|&k| p.u_max()[k] > 0.0).collect();
    if cols.len() < 3 {
        return 1.0;
    }
    let m = nalgebra::DMatrix::from_fn(3, cols.len(), |i, j| p.moment_matrix()[(i, cols[j])]);
    let mut sv: Vec<f64> = m
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    if sv[0] > 0.0 { sv[2] / sv[0] } else { 1.0 }
}

/// In [`Mode::SkipKnownBugs`], rejects platforms whose M is near a rank drop (see
/// [`MIN_MOMENT_CONDITIONING`]).
fn skip_ill_conditioned(p: &Platform, mode: Mode) -> Result<(), TestCaseError> {
    if mode == Mode::SkipKnownBugs && moment_conditioning(p) < MIN_MOMENT_CONDITIONING {
        return Err(TestCaseError::reject("known bug B2: M near a rank drop"));
    }
    Ok(())
}

/// Relative thickness `2V/(S · scale)` below which [`Mode::SkipKnownBugs`] rejects a solid as
/// *near-flat* (1e3 × the library's `FLAT_RTOL`): known issue B6 in the report — for such slivers
/// (β within ~1e-6 of ±π/2, α near π/2 or π) the validated hull can leave an input point outside
/// by more than its tolerance, miss the zonotope volume by a few %, or disagree with the exact
/// route.
const NEAR_FLAT: f64 = 1e-4;

/// Whether a polytope is a solid thinner than [`NEAR_FLAT`] (2V/S estimates the thickness),
/// claims to be solid with fewer than 4 vertices, or has sliver facets (area < 1e-6 of the
/// surface: the signature of known bug B1's near-duplicate vertices).
fn is_near_flat(p: &Polytope) -> bool {
    if !p.is_solid() {
        return false;
    }
    let s = p.surface_area();
    p.vertices().len() < 4
        || 2.0 * p.volume() / s < NEAR_FLAT * p.scale()
        || p.facets().iter().any(|f| p.facet_area(f) < 1e-6 * s)
}

/// [`skip_near_flat`] for the zero-moment polytopes of several platforms (cross-platform
/// comparisons); construction errors are left to the comparison itself.
fn skip_degenerate_fb(platforms: &[&Platform], mode: Mode) -> Result<(), TestCaseError> {
    if mode == Mode::SkipKnownBugs {
        for p in platforms {
            if let Ok(zm) = zero_moment_polytope(p, Method::Exact) {
                skip_near_flat(&[&zm.polytope], mode)?;
            }
        }
    }
    Ok(())
}

/// In [`Mode::SkipKnownBugs`], rejects near-flat solids (see [`NEAR_FLAT`]).
fn skip_near_flat(polys: &[&Polytope], mode: Mode) -> Result<(), TestCaseError> {
    if mode == Mode::SkipKnownBugs && polys.iter().any(|p| is_near_flat(p)) {
        return Err(TestCaseError::reject("known issue B6: near-flat polytope"));
    }
    Ok(())
}

/// In [`Mode::SkipKnownBugs`], rejects a clip result that claims to be solid with fewer than 4
/// vertices (known bug B9: clipping a clean near-β = 0 parallelepiped returns such a "solid" of
/// volume 0).
fn skip_bad_clip(p: &Polytope, mode: Mode) -> Result<(), TestCaseError> {
    if mode == Mode::SkipKnownBugs && p.is_solid() && p.vertices().len() < 4 {
        return Err(TestCaseError::reject(
            "known bug B9: degenerate clip result",
        ));
    }
    Ok(())
}

/// Unwraps a polytope result: `Err` fails the case, except the known-bug variants in
/// [`Mode::SkipKnownBugs`], which reject it.
fn built<T>(r: Result<T, PolytopeError>, mode: Mode, what: &str) -> Result<T, TestCaseError> {
    match r {
        Ok(v) => Ok(v),
        Err(e @ (PolytopeError::HullFailed { .. } | PolytopeError::Inconsistent { .. }))
            if mode == Mode::SkipKnownBugs =>
        {
            Err(TestCaseError::reject(format!("known bug ({what}): {e}")))
        }
        Err(e) => Err(TestCaseError::fail(format!(
            "{what}: unexpected error {e:?}"
        ))),
    }
}

/// Hybrid comparison `|got − want| ≤ atol + rtol·max(|got|, |want|)`; NaN equals NaN, an
/// infinity equals only the same infinity. The message names both values and the difference.
fn close(what: &str, got: f64, want: f64, rtol: f64, atol: f64) -> Result<(), TestCaseError> {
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

/// Shoelace area of an `(x, y)` polygon, signed (> 0 counter-clockwise).
fn signed_shoelace(poly: &[[f64; 2]]) -> f64 {
    let k = poly.len();
    if k < 3 {
        return 0.0;
    }
    0.5 * (0..k)
        .map(|i| {
            let [x0, y0] = poly[i];
            let [x1, y1] = poly[(i + 1) % k];
            x0 * y1 - x1 * y0
        })
        .sum::<f64>()
}

/// A small deterministic generator for per-case weights (keeps shrunk cases short).
fn weights(seed: u64, count: usize) -> Vec<f64> {
    let mut s = seed | 1;
    (0..count)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            0.05 + (s >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

/// Structural validity of a polytope (property 2): for solids, unit normals, ≥ 3 vertices per
/// facet, each facet's own vertices on its plane, every vertex inside every facet half-space
/// (within `tolerance()`), V − E + F = 2, every edge in exactly two facets; for lower-dimensional
/// ones, volume 0 and Euler characteristic 0.
fn check_structure(what: &str, p: &Polytope) -> Result<(), TestCaseError> {
    if !p.is_solid() {
        prop_assert_eq!(p.volume(), 0.0, "{}: non-solid with volume", what);
        prop_assert_eq!(p.euler_characteristic(), 0, "{}", what);
        return Ok(());
    }
    let tol = p.tolerance();
    let v = p.vertices();
    prop_assert!(v.len() >= 4, "{}: solid with {} vertices", what, v.len());
    for (fi, f) in p.facets().iter().enumerate() {
        close(
            &format!("{what}: |n| of facet {fi}"),
            f.normal.norm(),
            1.0,
            0.0,
            1e-12,
        )?;
        prop_assert!(
            f.vertices.len() >= 3,
            "{}: facet {} has {} vertices",
            what,
            fi,
            f.vertices.len()
        );
        for &k in &f.vertices {
            let d = f.normal.dot(&v[k]) - f.offset;
            prop_assert!(
                d.abs() <= tol,
                "{}: vertex {} of facet {} off its plane by {:e} (tol {:e})",
                what,
                k,
                fi,
                d,
                tol
            );
        }
        for (k, x) in v.iter().enumerate() {
            let d = f.normal.dot(x) - f.offset;
            prop_assert!(
                d <= tol,
                "{}: vertex {} violates facet {} by {:e} (tol {:e})",
                what,
                k,
                fi,
                d,
                tol
            );
        }
    }
    prop_assert_eq!(p.euler_characteristic(), 2, "{}: V − E + F", what);
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for f in p.facets() {
        let k = f.vertices.len();
        for i in 0..k {
            let (a, b) = (f.vertices[i], f.vertices[(i + 1) % k]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    for chunk in edges.chunk_by(|a, b| a == b) {
        prop_assert_eq!(
            chunk.len(),
            2,
            "{}: edge {:?} is in {} facets",
            what,
            chunk[0],
            chunk.len()
        );
    }
    Ok(())
}

/// Every point of `points` lies in `p` within its tolerance plus `slack` (see [`hull_slack`]).
fn check_contains(
    what: &str,
    p: &Polytope,
    points: &[Vector3<f64>],
    slack: f64,
) -> Result<(), TestCaseError> {
    if !p.is_solid() {
        return Ok(());
    }
    let tol = p.tolerance() + slack;
    for (k, x) in points.iter().enumerate() {
        prop_assert!(
            p.contains(x, tol),
            "{}: input point {} = {:?} outside",
            what,
            k,
            x
        );
    }
    Ok(())
}

/// Distance by which a hull may miss its input points: the hull merges points closer than
/// `merge_rtol · scale` (max-norm) before hulling ("merging moves the hull by at most that
/// distance", `hull.rs`), so √3 · merge_rtol · scale; 0 for the exact routes.
fn hull_slack(info: Option<&HullInfo>, p: &Polytope) -> f64 {
    info.map_or(0.0, |i| 3f64.sqrt() * i.merge_rtol * p.scale())
}

/// [`hull_slack`] of a zero-moment polytope by its build route.
fn route_slack(zm: &ZeroMomentPolytope) -> f64 {
    match &zm.route {
        BuildRoute::Hull(info) => hull_slack(Some(info), &zm.polytope),
        _ => 0.0,
    }
}

/// Mirrors `tiltlab_polytope::polytope::FLAT_RTOL`: a point set thinner than `FLAT_RTOL · scale`
/// is stored flat (volume 0), neglecting a volume below `FLAT_RTOL · scale³`.
const FLAT_RTOL: f64 = 1e-7;

/// Absolute volume tolerance of a built polytope: a solid's facets may sit `tolerance()` off
/// (`tolerance · surface area`); a flat one may have dropped a slab thinner than
/// `FLAT_RTOL · scale` (at most `FLAT_RTOL · scale · 2·area`, at least `FLAT_RTOL · scale³`).
fn volume_atol(p: &Polytope) -> f64 {
    let s = p.scale();
    if p.is_solid() {
        p.tolerance() * p.surface_area().max(s * s)
    } else {
        FLAT_RTOL * s * (2.0 * p.surface_area()).max(s * s)
    }
}

// ------------------------------------------------------------------------------------------
// Strategies
// ------------------------------------------------------------------------------------------

/// An angle in `[lo, hi]`: uniform, exactly a special value, or within 10^(−12…−1) of one.
fn edge_biased(lo: f64, hi: f64, centres: Vec<f64>) -> BoxedStrategy<f64> {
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

/// Cant angles where M loses rank at β = 0 (`a = −c_f ℓ s + ε c_τ c = 0` or
/// `b = c_f ℓ c + ε c_τ s = 0`, ε = ±1 by convention), plus 0, π/2, π.
fn alpha_centres(c_f: f64, arm: f64, c_tau: f64) -> Vec<f64> {
    let r = c_tau / (c_f * arm);
    let a1 = r.atan();
    let a2 = (1.0 / r).atan();
    vec![0.0, FRAC_PI_2, PI, a1, PI - a1, a2, PI - a2]
}

fn beta_strategy() -> BoxedStrategy<f64> {
    edge_biased(-FRAC_PI_2, FRAC_PI_2, vec![-FRAC_PI_2, 0.0, FRAC_PI_2])
}

fn spin_strategy() -> impl Strategy<Value = SpinConvention> {
    prop_oneof![
        Just(SpinConvention::PrintedMatrix),
        Just(SpinConvention::Text)
    ]
}

/// A random platform: uniform parameters, spin convention, ≤ 2 per-rotor overrides.
#[derive(Debug, Clone)]
struct Spec {
    n: usize,
    alpha: f64,
    beta: f64,
    arm: f64,
    c_f: f64,
    c_tau: f64,
    u_max: f64,
    mass: f64,
    spin: SpinConvention,
    overrides: Vec<(usize, RotorOverride)>,
}

impl Spec {
    fn builder(&self) -> PlatformBuilder {
        let mut b = Platform::builder(self.n)
            .cant(self.alpha)
            .dihedral(self.beta)
            .arm_length(self.arm)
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
    fn platform(&self) -> Platform {
        self.builder()
            .build()
            .expect("generated parameters are within the valid ranges")
    }
    /// Characteristic force scale (N) for absolute tolerances.
    fn force_scale(&self) -> f64 {
        self.c_f * self.u_max * self.n as f64
    }
}

fn override_strategy(with_kappa: bool) -> impl Strategy<Value = RotorOverride> {
    let w = 0.3;
    (
        prop::option::weighted(w, edge_biased(0.0, PI, vec![0.0, FRAC_PI_2, PI])),
        prop::option::weighted(w, beta_strategy()),
        prop::option::weighted(w, 0.1..1.0f64),
        prop::option::weighted(w, -0.1..0.1f64),
        prop::option::weighted(w, 5e-4..5e-3f64),
        prop::option::weighted(w, 0.0..2e-4f64),
        if with_kappa {
            prop::option::weighted(w, prop::sample::select(vec![-1.0, 1.0])).boxed()
        } else {
            Just(None).boxed()
        },
        prop::option::weighted(w, prop_oneof![1 => Just(0.0), 3 => 900.0..22_500.0f64]),
    )
        .prop_map(
            |(cant, dihedral, arm_length, height, c_f, c_tau, kappa, u_max)| RotorOverride {
                azimuth: None,
                cant,
                dihedral,
                arm_length,
                height,
                c_f,
                c_tau,
                kappa,
                u_max,
            },
        )
}

/// Which per-rotor overrides a [`spec`] may carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Overrides {
    /// Any field but the azimuth.
    Any,
    /// Any field but the azimuth and κ (κ overrides ignore the spin convention).
    NoKappa,
    /// Only ū (including stopped rotors).
    UMaxOnly,
}

fn spec(
    ns: std::ops::RangeInclusive<usize>,
    beta_zero: bool,
    overrides: Overrides,
) -> impl Strategy<Value = Spec> {
    (
        ns,
        0.1..1.0f64,
        5e-4..5e-3f64,
        prop_oneof![1 => Just(0.0), 4 => 0.0..2e-4f64],
        900.0..22_500.0f64,
        0.3..10.0f64,
        spin_strategy(),
    )
        .prop_flat_map(move |(n, arm, c_f, c_tau, u_max, mass, spin)| {
            let beta = if beta_zero {
                Just(0.0).boxed()
            } else {
                beta_strategy()
            };
            let ovs = match overrides {
                Overrides::Any => {
                    prop::collection::vec((0..n, override_strategy(true)), 0..=2).boxed()
                }
                Overrides::NoKappa => {
                    prop::collection::vec((0..n, override_strategy(false)), 0..=2).boxed()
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
// Property bodies (each run by a default test and a strict twin)
// ------------------------------------------------------------------------------------------

/// 1. V(hull of the 2ⁿ subset sums) = V(exact zonotope) = Σ|det(g_i, g_j, g_k)|, and F_B's exact
///    and hull routes give the same volume.
fn prop_hull_volume_is_zonotope_formula(s: &Spec, mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let formula = unconstrained_volume(&p);
    let (hull, info) = built(unconstrained_polytope_hull(&p), mode, "F𝒰 hull")?;
    let exact = built(unconstrained_polytope(&p), mode, "F𝒰 exact")?;
    skip_near_flat(&[&hull, &exact], mode)?;
    close(
        "V(F𝒰 hull) vs formula",
        hull.volume(),
        formula,
        1e-9,
        volume_atol(&hull) + hull_slack(Some(&info), &hull) * hull.surface_area(),
    )?;
    close(
        "V(F𝒰 exact) vs formula",
        exact.volume(),
        formula,
        1e-9,
        volume_atol(&exact),
    )?;
    if s.overrides.is_empty() {
        let fast = star_unconstrained_volume(s.n, s.alpha, s.beta, s.c_f * s.u_max)
            .map_err(|e| TestCaseError::fail(format!("fast path: {e}")))?;
        close(
            "star_unconstrained_volume vs formula",
            fast,
            formula,
            1e-12,
            0.0,
        )?;
    }
    let zm_e = built(zero_moment_polytope(&p, Method::Exact), mode, "F_B exact")?;
    let zm_h = built(zero_moment_polytope(&p, Method::Hull), mode, "F_B hull")?;
    let (fb_e, fb_h) = (&zm_e.polytope, &zm_h.polytope);
    skip_near_flat(&[fb_e, fb_h], mode)?;
    close(
        "V(F_B exact) vs V(F_B hull)",
        fb_e.volume(),
        fb_h.volume(),
        1e-9,
        volume_atol(fb_e).max(volume_atol(fb_h))
            + (route_slack(&zm_e) + route_slack(&zm_h))
                * fb_e.surface_area().max(fb_h.surface_area()),
    )
}

/// 2. Every vertex satisfies every facet inequality, V − E + F = 2, edges manifold, for F𝒰 and F_B
///    by both routes; every input point (subset sums, slice images) is inside.
fn prop_structure(s: &Spec, mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let sums = subset_sums(&force_generators(&p));
    let (fu_h, fu_info) = built(unconstrained_polytope_hull(&p), mode, "F𝒰 hull")?;
    let fu_e = built(unconstrained_polytope(&p), mode, "F𝒰 exact")?;
    skip_near_flat(&[&fu_h, &fu_e], mode)?;
    check_structure("F𝒰 hull", &fu_h)?;
    check_structure("F𝒰 exact", &fu_e)?;
    check_contains("F𝒰 hull", &fu_h, &sums, hull_slack(Some(&fu_info), &fu_h))?;
    check_contains("F𝒰 exact", &fu_e, &sums, 0.0)?;
    for method in [Method::Exact, Method::Hull] {
        let zm = built(zero_moment_polytope(&p, method), mode, "F_B")?;
        let f = p.force_matrix();
        let images: Vec<Vector3<f64>> = zm
            .input_vertices
            .iter()
            .map(|u| (0..p.n_rotors()).map(|k| f.column(k) * u[k]).sum())
            .collect();
        let what = format!("F_B {method:?}");
        skip_near_flat(&[&zm.polytope], mode)?;
        check_structure(&what, &zm.polytope)?;
        check_contains(&what, &zm.polytope, &images, route_slack(&zm))?;
    }
    Ok(())
}

/// 4. Hover-section area by two routes. Route 1: `hover_section` (edge/plane crossings, 2-D hull,
///    3-D polygon area). Route 2, independent of the section code: the volume of the slab
///    `w − h ≤ f_z ≤ w + h` (two exact half-space clips, divergence-theorem volumes) divided by
///    2h is the mean of the section area A(z) over the slab. Between consecutive vertex heights
///    the section's combinatorial type is fixed and its vertices move linearly in z, so A is
///    quadratic there: mean_h = A(w) + c h²/3. With h = δ and 2δ, δ chosen so that no vertex lies
///    within 2δ of w, Richardson `(4 mean_δ − mean_2δ)/3` is exactly A(w) up to rounding. Also the
///    reported polygon is counter-clockwise and its shoelace area equals `.area`.
fn prop_hover_area_two_routes(s: &Spec, lambda: f64, mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let fb = built(zero_moment_polytope(&p, Method::Exact), mode, "F_B")?.polytope;
    prop_assume!(fb.is_solid(), "F_B flat");
    skip_near_flat(&[&fb], mode)?;
    let zs: Vec<f64> = fb.vertices().iter().map(|v| v.z).collect();
    let zmax = zs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let zmin = zs.iter().copied().fold(f64::INFINITY, f64::min);
    let w = zmin + lambda * (zmax - zmin);
    let dmin = zs
        .iter()
        .map(|z| (z - w).abs())
        .fold(f64::INFINITY, f64::min);
    prop_assume!(dmin > 1e-3 * (zmax - zmin), "plane too close to a vertex");
    let delta = 0.4 * dmin;
    // The slab must be much thicker than the library's flatness threshold, else it is stored
    // flat (test artefact, not a bug: found with β ≈ π/2, F_B 1.7e-4 N thick at scale ~200 N).
    prop_assume!(
        delta > 1e3 * FLAT_RTOL * fb.scale(),
        "slab thinner than the flat tolerance"
    );
    let sec = built(hover_section(&fb, w), mode, "hover_section")?;
    let slab_mean = |h: f64| -> Result<f64, TestCaseError> {
        let below = Halfspace::new(Vector3::z(), w + h).expect("finite");
        let above = Halfspace::new(-Vector3::z(), -(w - h)).expect("finite");
        let slab = built(fb.clip(&below), mode, "clip f_z ≤ w+h")?;
        skip_bad_clip(&slab, mode)?;
        let slab = built(slab.clip(&above), mode, "clip f_z ≥ w−h")?;
        Ok(slab.volume() / (2.0 * h))
    };
    let (m1, m2) = (slab_mean(delta)?, slab_mean(2.0 * delta)?);
    let richardson = (4.0 * m1 - m2) / 3.0;
    let scale = fb.scale();
    close(
        "hover area vs slab Richardson",
        sec.area,
        richardson,
        1e-7,
        FLAT_RTOL * scale * scale,
    )?;
    let signed = signed_shoelace(&sec.polygon);
    prop_assert!(signed >= 0.0, "polygon not counter-clockwise: {}", signed);
    close(
        "hover area vs shoelace(polygon)",
        sec.area,
        signed,
        1e-12,
        1e-12 * scale * scale,
    )?;
    prop_assert!(sec.r_i <= sec.r_o + 1e-12 * scale, "r_i > r_o");
    Ok(())
}

/// 5. For a plane through an interior point, V(P ∩ H) + V(P ∩ Hᶜ) = V(P), both parts positive and
///    structurally valid (F𝒰 exact and F_B exact).
fn prop_clip_complement(
    s: &Spec,
    seed: u64,
    normal: [f64; 3],
    mode: Mode,
) -> Result<(), TestCaseError> {
    let n = Vector3::from(normal);
    prop_assume!(n.norm() > 0.1, "normal too short");
    let p = s.platform();
    let fu = built(unconstrained_polytope(&p), mode, "F𝒰 exact")?;
    let fb = built(zero_moment_polytope(&p, Method::Exact), mode, "F_B exact")?.polytope;
    skip_near_flat(&[&fu, &fb], mode)?;
    for (what, poly) in [("F𝒰", &fu), ("F_B", &fb)] {
        if !poly.is_solid() {
            continue;
        }
        let wts = weights(seed, poly.vertices().len());
        let total: f64 = wts.iter().sum();
        let x: Vector3<f64> = poly
            .vertices()
            .iter()
            .zip(&wts)
            .map(|(v, w)| v * (*w / total))
            .sum();
        let h = Halfspace::new(n, n.dot(&x)).expect("finite, non-zero normal");
        let a = built(poly.clip(&h), mode, "clip")?;
        let b = built(poly.clip(&h.complement()), mode, "clip complement")?;
        skip_bad_clip(&a, mode)?;
        skip_bad_clip(&b, mode)?;
        check_structure(&format!("{what} ∩ H"), &a)?;
        check_structure(&format!("{what} ∩ Hᶜ"), &b)?;
        let v = poly.volume();
        // A part thinner than FLAT_RTOL · scale is stored flat (volume 0), so for polytopes
        // within a few FLAT_RTOL of flat both halves may vanish (found: β = π/2 − 6e-8): the
        // parts' own tolerances enter the sum, and positivity is required only well above flat.
        if v > 10.0 * (volume_atol(&a) + volume_atol(&b)) {
            prop_assert!(
                a.volume() > 0.0 && b.volume() > 0.0,
                "{}: a part of a cut through an interior point is empty: {} + {}",
                what,
                a.volume(),
                b.volume()
            );
        }
        close(
            &format!("{what}: V(P∩H) + V(P∩Hᶜ) vs V(P)"),
            a.volume() + b.volume(),
            v,
            1e-9,
            volume_atol(poly) + volume_atol(&a) + volume_atol(&b),
        )?;
    }
    Ok(())
}

/// Isoperimetric quotient 36πV²/S³ (1 for a ball, → 0 for slivers).
fn isoperimetric_quotient(p: &Polytope) -> f64 {
    let (v, s) = (p.volume(), p.surface_area());
    36.0 * PI * v * v / (s * s * s)
}

/// 6a. `radial_quadrature_volume(p, ∞, 120)` = V(p) within 1 %. With `native = true` for the
///     force polytopes as they are (origin at a vertex: ρ jumps to 0 across the tangent cone's
///     boundary); otherwise for the same polytope re-centred at its vertex centroid (ρ continuous)
///     and only when it is not a sliver (isoperimetric quotient ≥ 0.1).
fn prop_radial_quadrature(s: &Spec, native: bool, mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let fu = built(unconstrained_polytope(&p), mode, "F𝒰 exact")?;
    let fb = built(zero_moment_polytope(&p, Method::Exact), mode, "F_B exact")?.polytope;
    for (what, poly) in [("F𝒰", fu), ("F_B", fb)] {
        if !poly.is_solid() {
            continue;
        }
        let v = poly.volume();
        let target = if native {
            poly
        } else {
            if isoperimetric_quotient(&poly) < 0.1 {
                continue;
            }
            let c = poly.vertex_centroid();
            let moved: Vec<Vector3<f64>> = poly.vertices().iter().map(|x| x - c).collect();
            built(Polytope::from_points(&moved), mode, "re-centred hull")?
        };
        let q = radial_quadrature_volume(&target, f64::INFINITY, 120);
        close(
            &format!(
                "{what} (native {native}, IQ {:.3}): radial quadrature vs volume",
                isoperimetric_quotient(&target)
            ),
            q,
            v,
            1e-2,
            0.0,
        )?;
    }
    Ok(())
}

/// 6b. `ball_intersection_volume` ≤ V, ≤ (4/3)πr³, non-decreasing in r, = V once the ball holds
///     the polytope; `dome_volume` = V − V(P ∩ B_r).
fn prop_ball_volume(s: &Spec, fractions: [f64; 4], mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let fu = built(unconstrained_polytope(&p), mode, "F𝒰 exact")?;
    let fb = built(zero_moment_polytope(&p, Method::Exact), mode, "F_B exact")?.polytope;
    skip_near_flat(&[&fu, &fb], mode)?;
    let mut fr = fractions;
    fr.sort_by(f64::total_cmp);
    for (what, poly) in [("F𝒰", &fu), ("F_B", &fb)] {
        if !poly.is_solid() {
            continue;
        }
        let v = poly.volume();
        // B(r) sums origin-based facet cone volumes (h_f/3 ∫ …): for a thin polytope with the
        // origin at a vertex the O(scale · area) terms cancel, so the floor is absolute (found:
        // V = 2.3e-3 N³ at scale 17 N, B(∞) − V = 9.7e-10 N³).
        let atol = volume_atol(poly);
        let rmax = poly.vertices().iter().map(|x| x.norm()).fold(0.0, f64::max);
        let mut prev = 0.0;
        for f in fr {
            let r = f * rmax;
            let b = ball_intersection_volume(poly, r);
            prop_assert!(
                b >= 0.0 && b <= v * (1.0 + 1e-10) + atol,
                "{}: B({}) = {} > V = {}",
                what,
                r,
                b,
                v
            );
            prop_assert!(
                // (the adaptive edge quadrature reached 1.7e-10 relative, not the documented
                // ~1e-12, with the origin inside F𝒰 and the ball inside the polytope)
                b <= 4.0 / 3.0 * PI * r * r * r * (1.0 + 1e-9),
                "{}: B({}) = {} exceeds the ball",
                what,
                r,
                b
            );
            prop_assert!(
                b >= prev - 1e-10 * v - atol,
                "{}: not monotone at r = {}: {} < {}",
                what,
                r,
                b,
                prev
            );
            close(
                &format!("{what}: dome + ball"),
                dome_volume(poly, r) + b,
                v,
                1e-9,
                atol,
            )?;
            prev = b;
        }
        close(
            &format!("{what}: B(1.01 r_max) vs V"),
            ball_intersection_volume(poly, 1.01 * rmax),
            v,
            1e-9,
            atol,
        )?;
    }
    Ok(())
}

/// Per-metric absolute tolerances for metric comparisons (rotation, relabelling, convention):
/// a displacement δ = √3 · max(FLAT_RTOL, largest hull merge distance) · force scale, to the
/// metric's power. Two equivalent platforms may differ by that much: a polytope within
/// `FLAT_RTOL · scale` of flat may be stored flat for one and solid for the other, and the hull
/// route merges points up to `hull::MERGE_STEPS` · scale apart, keeping an arbitrary point of each
/// cluster (found: max f_z differing by 5.5e-6 N at scale 22 N on a hull-built n = 8 F_B). For tilt
/// angles, the angle δ subtends at the hover sphere, δ/mg rad (at least 1e-6°).
fn metric_atol(m: Metric, force_scale: f64, weight: f64) -> f64 {
    let merge = MERGE_STEPS.iter().copied().fold(FLAT_RTOL, f64::max);
    let f = 3f64.sqrt() * merge * force_scale;
    match m {
        Metric::VF | Metric::VFB | Metric::VFBh | Metric::VDome => f * force_scale * force_scale,
        Metric::AFBh => f * force_scale,
        Metric::TiltBestDeg | Metric::TiltAllDeg => (f / weight).to_degrees().max(1e-6),
        _ => f,
    }
}

/// Compares two `evaluate(.., &Metric::ALL)` rows. Tilt angles: NaN ("upright hover infeasible")
/// equals an angle within 1e-6° of 0 — the platform then sits exactly on the feasibility boundary
/// (e.g. α = 0 puts the z-axis in a facet of F_B) and rounding decides the side.
/// In [`Mode::SkipKnownBugs`], when F_B is flat for either platform the metrics read off the flat
/// polygon's vertices (r_o, f_z max, hover margin, tilts) are skipped: known bug B4, the 2-D hull
/// `hull_2d` can drop an extreme vertex (report).
fn metrics_equal(
    what: &str,
    a: &[f64],
    b: &[f64],
    force_scale: f64,
    weight: f64,
    mode: Mode,
) -> Result<(), TestCaseError> {
    let vfb = Metric::ALL
        .iter()
        .position(|m| *m == Metric::VFB)
        .expect("V_FB is a metric");
    let flat_floor = FLAT_RTOL * force_scale.powi(3);
    let flat = a[vfb] <= flat_floor || b[vfb] <= flat_floor;
    for ((m, x), y) in Metric::ALL.iter().zip(a).zip(b) {
        let vertex_metric = matches!(
            m,
            Metric::RO
                | Metric::FzMax
                | Metric::HoverMargin
                | Metric::TiltBestDeg
                | Metric::TiltAllDeg
        );
        if mode == Mode::SkipKnownBugs && flat && vertex_metric {
            continue;
        }
        if matches!(m, Metric::TiltBestDeg | Metric::TiltAllDeg)
            && ((x.is_nan() && y.abs() <= 1e-6) || (y.is_nan() && x.abs() <= 1e-6))
        {
            continue;
        }
        close(
            &format!("{what}: {m}"),
            *x,
            *y,
            1e-9,
            metric_atol(*m, force_scale, weight),
        )?;
    }
    Ok(())
}

/// Property 7: every metric is the same under `SpinConvention::PrintedMatrix` and `::Text`.
/// With `same_rank_only`, cases where rk M differs between the conventions are rejected (the
/// isolated rank-drop angles, where the invariance provably fails, see the report).
fn prop_spin_convention(s: &Spec, same_rank_only: bool, mode: Mode) -> Result<(), TestCaseError> {
    let printed = Spec {
        spin: SpinConvention::PrintedMatrix,
        ..s.clone()
    }
    .platform();
    let text = Spec {
        spin: SpinConvention::Text,
        ..s.clone()
    }
    .platform();
    if same_rank_only {
        prop_assume!(
            printed.moment_rank() == text.moment_rank(),
            "rank-drop angle: rk M differs between conventions"
        );
    }
    skip_ill_conditioned(&printed, mode)?;
    skip_ill_conditioned(&text, mode)?;
    skip_degenerate_fb(&[&printed, &text], mode)?;
    let a = built(
        evaluate(&printed, Method::Exact, &Metric::ALL),
        mode,
        "printed",
    )?;
    let b = built(evaluate(&text, Method::Exact, &Metric::ALL), mode, "text")?;
    metrics_equal("κ convention", &a, &b, s.force_scale(), s.mass * G, mode)
}

/// 8. Rotating the platform: every rotor's azimuth + k·2π/n. An azimuth override moves the rotor
///    *with* its index-bound cant sign (−1)^i and κ, so this is a rigid rotation about e₃ of the
///    whole platform (F → R F, M → R M, ker M unchanged, F_B → R F_B), for odd n as well: there
///    the (−1)^i pattern has a "seam" (rotors n and 1 share a sign) and the seam rotates with the
///    platform. Every metric is invariant under rotations about e₃. For even n and even k the
///    rotated platform is also the original with relabelled rotors (F's columns permuted),
///    checked too.
fn prop_rotation(s: &Spec, k: usize, mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let n = s.n;
    let k = k % n;
    let shift = k as f64 * TAU / n as f64;
    let mut b = s.builder();
    for (i, r) in p.rotors().iter().enumerate() {
        b = b.rotor_override(
            i,
            RotorOverride {
                azimuth: Some(r.azimuth + shift),
                ..RotorOverride::default()
            },
        );
    }
    let q = b.build().expect("valid");
    skip_ill_conditioned(&p, mode)?;
    skip_degenerate_fb(&[&p, &q], mode)?;
    if n.is_multiple_of(2) && k.is_multiple_of(2) && s.overrides.is_empty() {
        let (fp, fq) = (p.force_matrix(), q.force_matrix());
        for i in 0..n {
            let j = (i + k) % n;
            let d = (fq.column(i) - fp.column(j)).amax();
            prop_assert!(
                d <= 1e-12 * s.c_f,
                "column {} ≠ original column {}: {:e}",
                i,
                j,
                d
            );
        }
    }
    let a = built(evaluate(&p, Method::Exact, &Metric::ALL), mode, "original")?;
    let c = built(evaluate(&q, Method::Exact, &Metric::ALL), mode, "rotated")?;
    metrics_equal("rotation", &a, &c, s.force_scale(), s.mass * G, mode)
}

/// 8b. Relabelling: rotor i of the new platform gets every parameter of original rotor
///     (i + k) mod n (azimuth, signed cant via the cant override, κ, ...). Same physical
///     platform, so the same metrics: the algorithms do not depend on rotor order.
fn prop_relabel(s: &Spec, k: usize, mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let q = relabelled(s.builder(), &p, k);
    skip_ill_conditioned(&p, mode)?;
    skip_degenerate_fb(&[&p, &q], mode)?;
    let a = built(evaluate(&p, Method::Exact, &Metric::ALL), mode, "original")?;
    let c = built(
        evaluate(&q, Method::Exact, &Metric::ALL),
        mode,
        "relabelled",
    )?;
    metrics_equal("relabelling", &a, &c, s.force_scale(), s.mass * G, mode)
}

/// 6c. `max_hover_tilt`: the best direction is feasible, ρ(d) ≥ mg (1 − 1e-9), and its angle is
///     `best_deg`; the every-azimuth tilt does not exceed the best one; upright feasibility
///     (`all_deg` is `Some`) agrees with ρ(e₃) ≥ mg.
fn prop_tilt_feasible(s: &Spec, mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let fb = built(zero_moment_polytope(&p, Method::Exact), mode, "F_B exact")?.polytope;
    skip_near_flat(&[&fb], mode)?;
    if mode == Mode::SkipKnownBugs && !fb.is_solid() {
        // Known bug B8: `Polytope::contains` is wrong for flat polygons (the membership check).
        return Err(TestCaseError::reject("known bug B8: flat F_B"));
    }
    let w = p.weight();
    let t = max_hover_tilt(&fb, w);
    if let (Some(best), Some(d)) = (t.best_deg, t.best_direction) {
        // Membership of mg·d (F_B is convex and contains 0), not ρ(d): for d in a facet plane
        // through the origin the radial function from a vertex is 0 or not by rounding.
        let x = d * w;
        prop_assert!(
            fb.contains(&x, 10.0 * fb.tolerance()),
            "best direction {:?} ({}°) infeasible: mg·d = {:?} outside F_B",
            d,
            best,
            x
        );
        let angle = d.x.hypot(d.y).atan2(d.z).to_degrees();
        close("best_deg vs angle(best_direction)", best, angle, 0.0, 1e-9)?;
        if let Some(all) = t.all_deg {
            prop_assert!(
                all <= best + 1e-9,
                "all-azimuth tilt {} > best {}",
                all,
                best
            );
        }
    }
    // Upright feasibility: all_deg is Some iff mg·e₃ ∈ F_B (skipped within tolerance of ∂F_B).
    let top = Vector3::z() * w;
    let tol = 10.0 * fb.tolerance();
    if fb.contains(&top, -tol) || !fb.contains(&top, tol) {
        prop_assert_eq!(
            t.all_deg.is_some(),
            fb.contains(&top, 0.0),
            "upright feasibility vs all_deg"
        );
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------
// The properties
// ------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(64))]

    /// 1. Hull volume = zonotope formula (rel 1e-9), exact route too; F_B routes agree.
    #[test]
    fn hull_volume_is_zonotope_formula(s in spec(3..=8, false, Overrides::Any)) {
        prop_hull_volume_is_zonotope_formula(&s, Mode::SkipKnownBugs)?;
    }

    /// (Passes for the CI seed, seeds 1–6 and unseeded since the hull-kernel fixes, see
    /// `regression_near_flat_f_b_kernel_declared_flat` and the two after it.)
    #[test]
    fn hull_volume_is_zonotope_formula_strict(s in spec(3..=8, false, Overrides::Any)) {
        prop_hull_volume_is_zonotope_formula(&s, Mode::Strict)?;
    }

    /// 2. Facet inequalities, Euler characteristic 2, manifold edges, inputs contained.
    #[test]
    fn vertices_satisfy_facets_and_euler_is_2(s in spec(3..=8, false, Overrides::Any)) {
        prop_structure(&s, Mode::SkipKnownBugs)?;
    }

    #[test]
    /// FAILS (every seed, persisted case): n = 7, α = π − 6e−9, β = 0, dihedral overrides on rotors
    /// 0 and 1: the exact zonotope route (`zonotope::zonotope`) drops generators shorter than
    /// GEOM_RTOL · Σ‖g‖∞, so subset sums with them lie up to 1.4e−7 N outside F𝒰, 1.25 × the
    /// polytope's own tolerance GEOM_RTOL · max‖v‖∞ (1.1e−7 N). The hull route is right here.
    #[test]
    #[ignore = "fails: exact zonotope route drops a generator shorter than its tolerance; subset sums 1.25 × tol outside F𝒰 (n = 7, α = π − 6e-9)"]
    fn vertices_satisfy_facets_and_euler_is_2_strict(s in spec(3..=8, false, Overrides::Any)) {
        prop_structure(&s, Mode::Strict)?;
    }

    /// 4. Hover-section area = slab-volume Richardson extrapolation = shoelace of the polygon.
    #[test]
    fn hover_area_by_two_routes(s in spec(6..=8, false, Overrides::Any), lambda in 0.02..0.98f64) {
        prop_hover_area_two_routes(&s, lambda, Mode::SkipKnownBugs)?;
    }

    #[test]
    fn hover_area_by_two_routes_strict(s in spec(6..=8, false, Overrides::Any), lambda in 0.02..0.98f64) {
        prop_hover_area_two_routes(&s, lambda, Mode::Strict)?;
    }

    /// 5. Clip + complement = total for planes through interior points.
    #[test]
    fn clip_plus_complement_is_total(
        s in spec(6..=8, false, Overrides::Any),
        seed in any::<u64>(),
        normal in prop::array::uniform3(-1.0..1.0f64),
    ) {
        prop_clip_complement(&s, seed, normal, Mode::SkipKnownBugs)?;
    }

    #[test]
    /// FAILS (every seed, persisted case): n = 8, α = 2.956, β = 2.7e−12, rotor 1 canted
    /// π − 6e−9: clipping the exact F𝒰 by a plane through an interior point leaves vertex 32
    /// 2.2e−7 N outside facet 67 (tolerance 8.9e−8 N).
    #[test]
    #[ignore = "fails: clip of a near-degenerate exact F𝒰 leaves a vertex 2.4 × tol outside a facet (n = 8, α = 2.956, rotor cant π − 6e-9)"]
    fn clip_plus_complement_is_total_strict(
        s in spec(6..=8, false, Overrides::Any),
        seed in any::<u64>(),
        normal in prop::array::uniform3(-1.0..1.0f64),
    ) {
        prop_clip_complement(&s, seed, normal, Mode::Strict)?;
    }

    /// 6b. Ball-intersection volume bounded by V and the ball, monotone in r.
    #[test]
    fn ball_volume_bounded_and_monotone(
        s in spec(6..=8, false, Overrides::Any),
        fractions in prop::array::uniform4(0.01..1.0f64),
    ) {
        prop_ball_volume(&s, fractions, Mode::SkipKnownBugs)?;
    }

    /// 6c. The maximum-tilt direction is feasible.
    #[test]
    fn max_hover_tilt_direction_is_feasible(s in spec(6..=8, false, Overrides::Any)) {
        prop_tilt_feasible(&s, Mode::SkipKnownBugs)?;
    }

    /// 6c, strict. Bug B7 (n = 6, α = 0.0438, β = −2.82e-6: best_deg = 178.74° with ρ = 0) no
    /// longer fails (`regression_max_hover_tilt_infeasible_direction`), nor the flat F_B of n = 7,
    /// α = 0, β = π/2 − 1e−7 (mg·d "outside" by the flat containment test,
    /// `regression_flat_f_b_best_tilt_direction_is_feasible`).
    #[test]
    fn max_hover_tilt_direction_is_feasible_strict(s in spec(6..=8, false, Overrides::Any)) {
        prop_tilt_feasible(&s, Mode::Strict)?;
    }

    /// 8. Rigid rotation by k·2π/n changes no metric.
    #[test]
    fn rotation_by_multiples_of_2pi_over_n_changes_no_metric(
        s in spec(3..=8, false, Overrides::NoKappa),
        k in 1usize..8,
    ) {
        prop_rotation(&s, k, Mode::SkipKnownBugs)?;
    }

    /// 8b. Relabelling the rotors changes no metric.
    #[test]
    fn relabelling_rotors_changes_no_metric(s in spec(3..=8, false, Overrides::Any), k in 1usize..8) {
        prop_relabel(&s, k, Mode::SkipKnownBugs)?;
    }

    /// 7, on the domain where it provably holds: β = 0, uniform rotors (ū overrides, stopped
    /// rotors included). There M's column i is `a σ_i e₃ − b e_θ,i` with
    /// `a = −c_f ℓ sin α + ε c_τ cos α`, `b = c_f ℓ cos α + ε c_τ sin α` (ε = ±1 the convention),
    /// so ker M = {Σσ_i u_i = 0, Σ u_i e_θ,i = 0} does not depend on ε unless a or b vanishes —
    /// which happens for one convention only, at `tan α = ±c_τ/(c_f ℓ)` or
    /// `cot α = ±c_τ/(c_f ℓ)`; those cases (rk M differs) are rejected here. Counterexample found
    /// there: n = 3, ℓ = 0.1, c_f = 5e-4, c_τ = 1.577e-4, α = atan(c_τ/(c_f ℓ)) = 1.2638: F_B = {0}
    /// (printed) vs a segment up to f_z = 9.53 N (text).
    #[test]
    fn spin_convention_changes_no_metric_at_beta_zero(s in spec(3..=8, true, Overrides::UMaxOnly)) {
        prop_spin_convention(&s, true, Mode::SkipKnownBugs)?;
    }

    /// 7, as the SPEC states it (every platform). FAILS for β ≠ 0, see the report:
    /// e.g. Table 2.1, α = 0.5, β = 0.3 rad: V_FB = 20250.52 (printed) vs 21414.65 (text) N³
    /// (confirmed with an independent scipy half-space intersection). A mirror in the xz-plane
    /// maps P(α, β, κ) to P(−α, β, −κ), so convention invariance ⇔ evenness in α, which only
    /// holds at β = 0.
    #[test]
    #[ignore = "fails for β ≠ 0: the metrics depend on the spin convention (report)"]
    fn spin_convention_changes_no_metric_strict(s in spec(3..=8, false, Overrides::NoKappa)) {
        prop_spin_convention(&s, false, Mode::Strict)?;
    }
}

proptest! {
    #![proptest_config(config(32))]

    /// 6a. Radial quadrature (120 nodes) = volume within 1 % for re-centred, non-sliver polytopes.
    #[test]
    fn radial_quadrature_matches_volume_recentred(s in spec(6..=8, false, Overrides::Any)) {
        prop_radial_quadrature(&s, false, Mode::SkipKnownBugs)?;
    }

    /// 6a as stated (native polytopes, origin at a vertex): FAILS, e.g. Table 2.1 hexarotor at
    /// α = 0, β = 30°: F_B quadrature off by 84 %; at α = 20°, β = 0: F𝒰 and F_B off by 1.04 %.
    #[test]
    #[ignore = "fails: 120 nodes do not reach 1 % when the origin is a vertex (report)"]
    fn radial_quadrature_matches_volume_native_strict(s in spec(6..=8, false, Overrides::Any)) {
        prop_radial_quadrature(&s, true, Mode::Strict)?;
    }

    /// 8b, strict twin (relabelling). FAILS, e.g. n = 7, α = 0.390, β = −3.08e-6, rotor 4 with
    /// cant 0 and dihedral π/2 − 1.3e-4 (σ₃/σ₁ of M = 2.5e-5): V_FB = 509.78 vs 497.45 N³.
    #[test]
    fn relabelling_rotors_changes_no_metric_strict(s in spec(3..=8, false, Overrides::Any), k in 1usize..8) {
        prop_relabel(&s, k, Mode::Strict)?;
    }

    /// 8, strict twin (rotation).
    #[test]
    /// FAILS (every seed, persisted case): n = 4, α = π, β = π/2 exactly, rotor 1 with ℓ = 0.1,
    /// c_f = 5e−4: F_B (kernel dimension 2 for both) is the segment 0 → (0, 68.1, 0) N for the
    /// original and a 68 × 5 N quadrilateral for the platform rotated by π/2, i.e. the slice or
    /// its kernel basis is decided by rounding at this exactly degenerate geometry (`slice.rs`);
    /// `max_hover_tilt` also gives no direction on a segment (tilt_best_deg NaN vs 90°).
    #[test]
    #[ignore = "fails: F_B a segment vs a 68 x 5 N polygon for a rigid rotation at exactly α = π, β = π/2 (n = 4; slice rounding)"]
    fn rotation_changes_no_metric_strict(s in spec(3..=8, false, Overrides::NoKappa), k in 1usize..8) {
        prop_rotation(&s, k, Mode::Strict)?;
    }

    /// 6b, strict twin.
    #[test]
    fn ball_volume_bounded_and_monotone_strict(
        s in spec(6..=8, false, Overrides::Any),
        fractions in prop::array::uniform4(0.01..1.0f64),
    ) {
        prop_ball_volume(&s, fractions, Mode::Strict)?;
    }
}

// ------------------------------------------------------------------------------------------
// 3. Closed forms = general route, in each of the cases A, B, C
// ------------------------------------------------------------------------------------------

/// A β = 0 hexarotor with load ratio ρ = w/(2 c_f ū) < 1 (so that cases A, B and C all exist),
/// random c_f, ū, ℓ, c_τ, spin convention, and α drawn at fraction `t` inside case `case`.
#[derive(Debug, Clone)]
struct Ch2Case {
    c_f: f64,
    u_max: f64,
    rho: f64,
    arm: f64,
    c_tau: f64,
    spin: SpinConvention,
    case: HoverCase,
    t: f64,
}

fn ch2_case() -> impl Strategy<Value = Ch2Case> {
    (
        5e-4..5e-3f64,
        900.0..22_500.0f64,
        0.05..0.95f64,
        0.1..1.0f64,
        0.0..2e-4f64,
        spin_strategy(),
        prop::sample::select(vec![HoverCase::A, HoverCase::B, HoverCase::C]),
        1e-3..(1.0 - 1e-3),
    )
        .prop_map(|(c_f, u_max, rho, arm, c_tau, spin, case, t)| Ch2Case {
            c_f,
            u_max,
            rho,
            arm,
            c_tau,
            spin,
            case,
            t,
        })
}

fn prop_closed_forms(c: &Ch2Case, mode: Mode) -> Result<(), TestCaseError> {
    let k = c.c_f * c.u_max;
    let mass = 2.0 * k * c.rho / G;
    let p = Platform::builder(6)
        .cant(0.0)
        .arm_length(c.arm)
        .c_f(c.c_f)
        .c_tau(c.c_tau)
        .u_max(c.u_max)
        .mass(mass)
        .gravity(G)
        .spin_convention(c.spin);
    let w = mass * G;
    let b = closed_form::case_boundaries(c.c_f, c.u_max, w);
    let (lo, hi) = match c.case {
        HoverCase::A => (0.0, b[0]),
        HoverCase::B => (b[0], b[1]),
        _ => (b[1], b[2]),
    };
    let alpha = lo + c.t * (hi - lo);
    let platform = p.cant(alpha).build().expect("valid");
    // Case C lies near 84°–88°, where b = c_f ℓ cos α ∓ c_τ sin α = 0 for small c_τ/(c_f ℓ):
    // found V_FB off (2.7) by 4e-6 relative at α = 87.85° with ℓ = 0.85, c_τ/c_f = 0.032.
    skip_ill_conditioned(&platform, mode)?;
    let hp = HexParams::new(c.c_f, c.u_max, platform.weight(), alpha)
        .map_err(|e| TestCaseError::fail(format!("HexParams: {e}")))?;
    prop_assert_eq!(
        closed_form::hover_case(&hp),
        c.case,
        "α = {} not in its case",
        alpha
    );
    let (ri, ro) = closed_form::hover_radii(&hp)
        .ok_or_else(|| TestCaseError::fail("no radii in cases A–C"))?;
    // Absolute floors from the library's geometric tolerance τ = GEOM_RTOL · scale (F_B's scale
    // ≤ 6k): section vertices may sit ~τ off (radii), an area moves by ≤ τ · perimeter
    // (≤ 7 r_o), a volume by ≤ τ · surface area (≤ 24 k² for edges of length 2k); ×10 margin.
    // Found necessary near the C/D boundary, where the section is a tiny triangle (A = 0.158 N²
    // at k = 2.5 N, off by 1.6e-9 N² ≈ τ · perimeter).
    let tau = 10.0 * 1e-9 * 6.0 * k;
    for method in [Method::Exact, Method::Hull] {
        let a = built(analyze(&platform, method), mode, "analyze")?;
        let m = format!("{method:?} α = {alpha}");
        let atol_v = tau * 24.0 * k * k;
        close(
            &format!("{m}: V_FB"),
            a.v_fb,
            closed_form::v_fb(&hp),
            1e-9,
            atol_v,
        )?;
        close(
            &format!("{m}: A_FBh"),
            a.a_fbh,
            closed_form::hover_area(&hp),
            1e-9,
            tau * 7.0 * ro,
        )?;
        close(&format!("{m}: r_i"), a.r_i, ri, 1e-9, tau)?;
        close(&format!("{m}: r_o"), a.r_o, ro, 1e-9, tau)?;
        close(
            &format!("{m}: V_FBh"),
            a.v_fbh,
            closed_form::v_fbh(&hp),
            1e-9,
            atol_v,
        )?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(64))]

    /// 3. Closed forms (2.7), (2.11), radii, (2.12) = `analyze` (both methods) in cases A, B, C.
    #[test]
    fn closed_forms_equal_general_route(c in ch2_case()) {
        prop_closed_forms(&c, Mode::SkipKnownBugs)?;
    }

    /// 3, strict (no case near a rank drop of M is skipped). Failed before the B2 fix, e.g.
    /// c_f = 4.18e-3, ū = 1134.6, ρ = 0.219, ℓ = 0.2016, c_τ = 1.507e-4, case C (α ≈ 84.1°):
    /// `analyze` → HullFailed (13 slice points); passes for the CI seed and seeds 1–6.
    #[test]
    fn closed_forms_equal_general_route_strict(c in ch2_case()) {
        prop_closed_forms(&c, Mode::Strict)?;
    }
}

// ------------------------------------------------------------------------------------------
// 9. Arbitrary f64 inputs: an Err or a value, never a panic
// ------------------------------------------------------------------------------------------

fn weird() -> BoxedStrategy<f64> {
    prop_oneof![
        3 => prop::sample::select(vec![
            f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 5e-324, 1e-310, -1e-310,
            f64::MIN_POSITIVE, 1e-300, 1e300, -1e300, f64::MAX, f64::MIN, 1e150, 1e-150, 1.0, -1.0,
        ]),
        2 => prop::num::f64::ANY,
        3 => -10.0..10.0f64,
        1 => (-320.0..308.0f64, any::<bool>())
            .prop_map(|(e, s)| if s { 10f64.powf(e) } else { -(10f64.powf(e)) }),
    ]
    .boxed()
}

#[derive(Debug, Clone)]
struct Wild {
    n: usize,
    values: [f64; 9],
    override_idx: usize,
    override_values: [f64; 9],
    override_mask: u16,
    points: Vec<[f64; 3]>,
    weight: f64,
}

fn wild() -> impl Strategy<Value = Wild> {
    (
        0usize..=10,
        prop::array::uniform9(weird()),
        0usize..10,
        prop::array::uniform9(weird()),
        any::<u16>(),
        prop::collection::vec(prop::array::uniform3(weird()), 0..=12),
        weird(),
    )
        .prop_map(
            |(n, values, override_idx, override_values, override_mask, points, weight)| Wild {
                n,
                values,
                override_idx,
                override_values,
                override_mask,
                points,
                weight,
            },
        )
}

/// Runs `f`, turning a panic into a test failure naming `what`.
fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|e| {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_string()))
            .unwrap_or_default();
        TestCaseError::fail(format!("{what} panicked: {msg}"))
    })
}

fn exercise_polytope(tag: &str, p: &Polytope, weight: f64) -> Result<(), TestCaseError> {
    let _ = no_panic(&format!("{tag}: hover_section"), || {
        hover_section(p, weight).map(|s| s.area)
    })?;
    no_panic(&format!("{tag}: max_hover_tilt"), || {
        max_hover_tilt(p, weight)
    })?;
    let _ = no_panic(&format!("{tag}: extra_hovering_volume"), || {
        hover::extra_hovering_volume(p, weight)
    })?;
    no_panic(&format!("{tag}: dome_volume"), || dome_volume(p, weight))?;
    no_panic(&format!("{tag}: radial"), || {
        p.radial(&Vector3::new(weight, 1.0, 1.0))
    })?;
    Ok(())
}

fn prop_never_panics(x: &Wild, mode: Mode) -> Result<(), TestCaseError> {
    let v = x.values;
    let o = x.override_values;
    let m = x.override_mask;
    let pick = |bit: u16, val: f64| if m & (1 << bit) != 0 { Some(val) } else { None };
    let ov = RotorOverride {
        azimuth: pick(0, o[0]),
        cant: pick(1, o[1]),
        dihedral: pick(2, o[2]),
        arm_length: pick(3, o[3]),
        height: pick(4, o[4]),
        c_f: pick(5, o[5]),
        c_tau: pick(6, o[6]),
        kappa: pick(7, o[7]),
        u_max: pick(8, o[8]),
    };
    let built_platform = no_panic("Platform::builder", || {
        Platform::builder(x.n)
            .cant(v[0])
            .dihedral(v[1])
            .arm_length(v[2])
            .height(v[3])
            .c_f(v[4])
            .c_tau(v[5])
            .u_max(v[6])
            .mass(v[7])
            .gravity(if m & (1 << 9) != 0 { v[8] } else { G })
            .rotor_override(x.override_idx, ov)
            .build()
    })?;
    no_panic("presets", || {
        let _ = presets::table_2_1(v[0]);
        let _ = presets::hexarotor_table_2_1_params(v[0], v[1]);
        let _ = presets::star_table_2_1_params(x.n, v[0], v[1]);
        let _ = presets::octarotor(v[0], v[1]);
        let _ = presets::ch4_platform();
    })?;
    let _ = no_panic("star_unconstrained_volume", || {
        star_unconstrained_volume(x.n, v[0], v[1], v[2])
    })?;
    // Analyses only up to n = 8 (the enumeration grows as C(n,3)·2^(n−3)).
    if let Ok(p) = &built_platform
        && p.n_rotors() <= 8
    {
        if mode == Mode::SkipKnownBugs && p.u_max().iter().all(|u| *u <= 0.0) {
            // Known bug B5: every rotor stopped → SVD of a 3×0 matrix panics (report).
            return Err(TestCaseError::reject("known bug B5: all rotors stopped"));
        }
        for method in [Method::Exact, Method::Hull] {
            let _ = no_panic(&format!("analyze {method:?}"), || analyze(p, method))?;
            let _ = no_panic(&format!("evaluate {method:?}"), || {
                evaluate(p, method, &Metric::ALL)
            })?;
        }
        if let Ok(zm) = zero_moment_polytope(p, Method::Exact) {
            exercise_polytope("F_B", &zm.polytope, x.weight)?;
        }
    }
    // Also a well-formed platform under weird analysis inputs.
    let table = presets::table_2_1(0.7).expect("valid");
    if let Ok(zm) = zero_moment_polytope(&table, Method::Exact) {
        exercise_polytope("Table 2.1 F_B", &zm.polytope, x.weight)?;
    }
    let pts: Vec<Vector3<f64>> = x.points.iter().map(|a| Vector3::from(*a)).collect();
    let hs: Vec<Halfspace> = no_panic("Halfspace::new", || {
        x.points
            .iter()
            .zip(x.points.iter().cycle().skip(1))
            .filter_map(|(a, b)| Halfspace::new(Vector3::from(*a), b[0]).ok())
            .collect()
    })?;
    let _ = no_panic("Halfspace::above", || Halfspace::above(x.weight))?;
    if let Ok(p) = no_panic("Polytope::from_points", || Polytope::from_points(&pts))? {
        exercise_polytope("from_points", &p, x.weight)?;
        no_panic("volume/area", || (p.volume(), p.surface_area()))?;
        if let Some(h) = hs.first() {
            let _ = no_panic("clip", || p.clip(h))?;
            no_panic("section", || p.section(h).area())?;
        }
    }
    if let Ok(p) = no_panic("Polytope::from_vertices_and_halfspaces", || {
        Polytope::from_vertices_and_halfspaces(&pts, &hs)
    })? {
        exercise_polytope("from_vertices_and_halfspaces", &p, x.weight)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(128))]

    /// 9. Arbitrary f64s to builders, presets, analyses and polytope constructors: never a panic.
    #[test]
    fn arbitrary_f64_inputs_never_panic(x in wild()) {
        prop_never_panics(&x, Mode::SkipKnownBugs)?;
    }

    /// 9, strict: platforms with every rotor stopped are not skipped (bug B5 — `analyze`
    /// panicked on them — is fixed: `regression_all_rotors_stopped_panics`).
    #[test]
    fn arbitrary_f64_inputs_never_panic_strict(x in wild()) {
        prop_never_panics(&x, Mode::Strict)?;
    }
}

// ------------------------------------------------------------------------------------------
// Regression tests for the bugs found (ignored until fixed; each is a minimal reproducer)
// ------------------------------------------------------------------------------------------

/// Bug 1a: the thesis's own (α, β) grid (0.5° steps) hits it: at α = 85.5°, β = 0.5° the box-slice
/// enumeration returns near-duplicate vertices (the same degenerate vertex solved from
/// ill-conditioned bases, ~1e-5 Hz² apart, above its 1e-10·ū dedupe tolerance); the exact builder
/// rejects them (`Inconsistent`, Euler −4) and every hull retry fails: `HullFailed`.
#[test]
fn regression_zero_moment_polytope_hull_failed_at_alpha_85_5_beta_0_5_deg() {
    let p = presets::hexarotor_table_2_1_params(85.5f64.to_radians(), 0.5f64.to_radians())
        .expect("valid");
    for method in [Method::Exact, Method::Hull] {
        let r = zero_moment_polytope(&p, method);
        assert!(r.is_ok(), "{method:?}: {:?}", r.err());
    }
}

/// Bug 1b: at α = 0.5, β = 1e-6 rad F_B is built (8 vertices) but with 12 triangular facets (pairs
/// of nearly coincident half-spaces each claiming three vertices of a face); clipping it by the
/// hover half-space then fails with `Inconsistent { euler: −4 }`, so `analyze` is an `Err`.
#[test]
fn regression_clip_inconsistent_near_beta_zero() {
    let p = presets::hexarotor_table_2_1_params(0.5, 1e-6).expect("valid");
    let fb = zero_moment_polytope(&p, Method::Exact)
        .expect("F_B is built")
        .polytope;
    // β = 1e−6 splits each face of the β = 0 parallelepiped into two nearly coplanar facets
    // (the 12 slice constraints no longer pair up): a genuine 12-facet solid, not a bug.
    assert!(fb.is_solid() && fb.euler_characteristic() == 2);
    let v = hover::extra_hovering_volume(&fb, p.weight());
    assert!(v.is_ok(), "{v:?}");
    assert!(analyze(&p, Method::Exact).is_ok());
}

/// Bug B4: the 2-D monotone chain (`hull_2d`, used for flat polytopes, plane sections and facet
/// ordering) pops points whose turn is within tol² of collinear; when rounding puts a point of a
/// vertical edge at x = −1e-18 the sort order changes and an extreme vertex is dropped. Found as a
/// rigid rotation of an 8-rotor platform changing max f_z over F_B from 31.04 to 28.38 N.
#[test]
fn regression_flat_hull_drops_extreme_vertex() {
    let pts = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(-1e-18, 0.0, 0.9),
        Vector3::new(1.0, 0.0, 0.0),
    ];
    let p = Polytope::from_points(&pts).expect("flat triangle");
    let zmax = p.vertices().iter().map(|v| v.z).fold(0.0, f64::max);
    assert!(
        (p.surface_area() - 0.5).abs() < 1e-12,
        "area {}",
        p.surface_area()
    );
    assert_eq!(zmax, 1.0);
}

/// Bug B5: a platform with every rotor stopped (ū = 0 is accepted by the builder, and
/// `with_stopped_rotor` produces it) makes `analyze`/`evaluate`/`zero_moment_polytope` panic with
/// "Cannot compute the SVD of an empty matrix" (`slice::bases` on zero running columns).
#[test]
fn regression_all_rotors_stopped_panics() {
    let p = Platform::builder(3)
        .cant(0.0)
        .arm_length(1.0)
        .c_f(1.0)
        .c_tau(0.0)
        .u_max(0.0)
        .mass(1.0)
        .build()
        .expect("ū = 0 is valid");
    let r = catch_unwind(|| zero_moment_polytope(&p, Method::Exact).map(|z| z.polytope.volume()));
    assert!(matches!(r, Ok(Ok(v)) if v == 0.0), "{r:?}");
}

/// Bug B7: `max_hover_tilt` reports a best direction that is infeasible. The F_B of this
/// near-β = 0 hexarotor is built from near-duplicate slice vertices as 16 triangles (sliver facets
/// of area ~1e-5 next to faces of ~320 N²); the best tilt comes out as 178.74° with d ≈ −e₃ and
/// ρ(d) = 0, although every point of F_B has f_z ≥ 0. Rotating the platform gives 2.51°.
#[test]
fn regression_max_hover_tilt_infeasible_direction() {
    let p = Platform::builder(6)
        .cant(0.04379786046818359)
        .dihedral(-2.8184173831376213e-6)
        .arm_length(0.9122006427677688)
        .c_f(0.0023937046022499773)
        .c_tau(5.627372236289184e-5)
        .u_max(19187.948512102772)
        .mass(7.054981215307937)
        .build()
        .expect("valid");
    let fb = zero_moment_polytope(&p, Method::Exact)
        .expect("F_B")
        .polytope;
    let t = max_hover_tilt(&fb, p.weight());
    let d = t.best_direction.expect("some direction is feasible");
    assert!(
        fb.radial(&d) >= p.weight(),
        "{t:?}, ρ(d) = {}",
        fb.radial(&d)
    );
    assert!(t.best_deg.expect("feasible") < 90.0, "{t:?}");
}

/// Bug B8: `Polytope::contains` returns `false` for the centre of a flat square (both
/// orientations): the polygon's normal is recomputed from its vertices with a sign that need not
/// match their counter-clockwise order, which flips every edge test.
#[test]
fn regression_flat_polygon_contains_its_centre() {
    let pts = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(1.0, 1.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
    ];
    let q = Polytope::from_points(&pts).expect("flat square");
    assert_eq!(q.dim(), Some(2));
    assert!(q.contains(&Vector3::new(0.5, 0.5, 0.0), 1e-9));
}

/// Bug B9: clipping this clean parallelepiped (8 vertices, 6 facets: the exact F_B of a near-β = 0
/// hexarotor) by `f_z ≤ 60` returns a polytope with `dim() == Some(3)`, 2 vertices, no facets and
/// volume 0; by `f_z ≤ 100` it returns `Inconsistent { euler: 1 }`.
#[test]
fn regression_clip_parallelepiped_returns_two_vertex_solid() {
    let v = [
        [0.0, 0.0, 0.0],
        [110.23672551922273, 63.64520315310621, 159.5058991070319],
        [-110.23672551922286, -63.64520315310619, 79.75294972291023],
        [
            -1.0658141036401503e-13,
            4.263256414560601e-14,
            239.2588488299421,
        ],
        [
            3.552713678800501e-14,
            -127.29040630621245,
            159.50589910703204,
        ],
        [
            3.9232263907738334e-14,
            127.29040630621232,
            79.75294972291027,
        ],
        [110.23672551922276, -63.64520315310622, 79.75294972291019],
        [-110.23672551922283, 63.64520315310622, 159.50589910703195],
    ];
    let h = [
        [
            -9.58487790371736e-10,
            0.7816195684490801,
            0.6237554410323598,
            149.23900877281537,
        ],
        [
            9.58487790371736e-10,
            -0.7816195684490801,
            -0.6237554410323598,
            0.0,
        ],
        [
            0.6769024018926894,
            -0.3908097850546155,
            0.6237554410323596,
            149.2390087728154,
        ],
        [
            -0.6769024018926894,
            0.3908097850546155,
            -0.6237554410323596,
            0.0,
        ],
        [
            -0.6769024018926895,
            -0.39080978505461494,
            0.6237554410323598,
            149.23900877281534,
        ],
        [
            0.6769024018926895,
            0.39080978505461494,
            -0.6237554410323598,
            0.0,
        ],
    ];
    let pts: Vec<Vector3<f64>> = v.iter().map(|x| Vector3::from(*x)).collect();
    let hs: Vec<Halfspace> = h
        .iter()
        .map(|x| Halfspace::new(Vector3::new(x[0], x[1], x[2]), x[3]).expect("finite"))
        .collect();
    let p = Polytope::from_vertices_and_halfspaces(&pts, &hs).expect("parallelepiped");
    assert_eq!((p.vertices().len(), p.facets().len()), (8, 6));
    for c in [60.0, 100.0] {
        let q = p
            .clip(&Halfspace::new(Vector3::z(), c).expect("finite"))
            .expect("clip is a value");
        assert!(
            q.is_solid() && q.vertices().len() >= 4 && q.volume() > 0.0,
            "{q:?}"
        );
    }
}

/// SPEC-NOTES claims every polytope metric is independent of the spin convention; it is not for
/// β ≠ 0 (independently confirmed with scipy: 20250.52 vs 21414.65 N³). This pins the finding;
/// the identity that does hold (a mirror, (α, β) ↦ (−α, β)) is tested in `metrics.rs`.
#[test]
fn regression_spin_convention_changes_v_fb_with_dihedral() {
    let build = |spin| {
        Platform::builder(6)
            .cant(0.5)
            .dihedral(0.3)
            .arm_length(presets::TABLE_2_1_ARM)
            .c_f(presets::TABLE_2_1_CF)
            .c_tau(presets::TABLE_2_1_CTAU)
            .u_max(presets::TABLE_2_1_UMAX)
            .mass(presets::TABLE_2_1_MASS)
            .spin_convention(spin)
            .build()
            .expect("valid")
    };
    let v = |spin| {
        zero_moment_polytope(&build(spin), Method::Exact)
            .expect("ok")
            .polytope
            .volume()
    };
    let (a, b) = (v(SpinConvention::PrintedMatrix), v(SpinConvention::Text));
    assert!(
        (a - 20250.52).abs() < 0.01 && (b - 21414.65).abs() < 0.01,
        "{a} vs {b}"
    );
}

/// Diagnostic (not a check): how many generated cases each default property rejects as a known
/// bug. `cargo test -p tiltlab-polytope --test properties rejection_rates -- --ignored --nocapture`
#[test]
#[ignore = "diagnostic: prints rejection rates"]
fn diagnostic_rejection_rates() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    type Body = fn(&Spec, Mode) -> Result<(), TestCaseError>;
    let bodies: [(&str, Body, usize); 6] = [
        ("hull_volume", prop_hull_volume_is_zonotope_formula, 3),
        ("structure", prop_structure, 3),
        ("tilt_feasible", prop_tilt_feasible, 6),
        ("rotation k=1", |s, m| prop_rotation(s, 1, m), 3),
        ("relabel k=1", |s, m| prop_relabel(s, 1, m), 3),
        (
            "radial (recentred)",
            |s, m| prop_radial_quadrature(s, false, m),
            6,
        ),
    ];
    let mut runner = TestRunner::deterministic();
    for (name, body, n_min) in bodies {
        let strategy = spec(n_min..=8, false, Overrides::Any);
        let (mut ok, mut rejected, mut failed) = (0, 0, 0);
        for _ in 0..500 {
            let s = strategy.new_tree(&mut runner).expect("strategy").current();
            match body(&s, Mode::SkipKnownBugs) {
                Ok(()) => ok += 1,
                Err(TestCaseError::Reject(_)) => rejected += 1,
                Err(TestCaseError::Fail(_)) => failed += 1,
            }
        }
        println!("{name:>20}: {ok} checked, {rejected} rejected, {failed} failed (of 500)");
    }
}

/// `platform` with its rotors relabelled as in [`prop_relabel`]: rotor i gets every parameter of
/// rotor (i + k) mod n (`base` is the builder `platform` came from).
fn relabelled(mut base: PlatformBuilder, platform: &Platform, k: usize) -> Platform {
    let n = platform.n_rotors();
    for i in 0..n {
        let j = (i + k) % n;
        let r = platform.rotors()[j];
        base = base.rotor_override(
            i,
            RotorOverride {
                azimuth: Some(r.azimuth),
                cant: Some(r.signed_cant(j) * cant_sign(i)),
                dihedral: Some(r.dihedral),
                arm_length: Some(r.arm_length),
                height: Some(r.height),
                c_f: Some(r.c_f),
                c_tau: Some(r.c_tau),
                kappa: Some(r.kappa),
                u_max: Some(r.u_max),
            },
        );
    }
    base.build().expect("valid")
}

/// V_FB of a hexarotor by the route independent of vertex enumeration and hulls:
/// `|det H| · vol(S)`, S the box slice in kernel coordinates (`zero_moment_kernel_hrep`), its
/// volume from the half-spaces alone (`polytope::hrep_volume`).
fn v_fb_from_kernel_hrep(p: &Platform) -> f64 {
    let (hs, det_h, radius) =
        tiltlab_polytope::slice::zero_moment_kernel_hrep(p).expect("3-dimensional kernel");
    det_h * tiltlab_polytope::polytope::hrep_volume(&hs, radius)
}

/// `zm`'s volume equals `reference` (N³) to 1e−9 relative, within the route's slack (merge
/// distance × surface area, plus the volume tolerance).
fn assert_volume_within_route_slack(label: &str, zm: &ZeroMomentPolytope, reference: f64) {
    let fb = &zm.polytope;
    let slack = route_slack(zm) * fb.surface_area() + volume_atol(fb);
    close(label, fb.volume(), reference, 1e-9, slack).unwrap();
}

/// Bug B2: near a rank drop of M (Table 2.1 parameters, α = π − α* + 1e−7 with
/// `cot α* = c_τ/(c_f ℓ)` or `tan α* = c_τ/(c_f ℓ)`, σ₃/σ₁ ≈ 8e−8) V_FB depended on the rotor
/// order: 696.53 N³ for five labellings and 792.13 N³ for one (β = 1e−3, printed convention);
/// 8161.95 vs 8952.87 N³ (β = 1e−6, text convention). Two causes: the kernel basis from
/// eig(MᵀM) (‖M B‖/‖M‖ up to 7e−9 instead of ~1e−16, fixed by SVD + Householder QR in
/// `slice::bases`), and a folded parry mesh accepted by `Polytope::from_triangles`, which turned
/// every triangle outward from the centroid (fixed: the mesh's own winding, checked as an
/// oriented 2-manifold). Every labelling must now give the volume of the independent kernel
/// H-representation route, within the hull route's merge slack.
#[test]
fn regression_relabelling_changes_v_fb_near_a_rank_drop() {
    let r = presets::TABLE_2_1_CTAU / (presets::TABLE_2_1_CF * presets::TABLE_2_1_ARM);
    for (spin, alpha, beta) in [
        (SpinConvention::PrintedMatrix, PI - r.atan() + 1e-7, 1e-3),
        (SpinConvention::Text, PI - (1.0 / r).atan() + 1e-7, 1e-6),
    ] {
        let base = || {
            Platform::builder(6)
                .cant(alpha)
                .dihedral(beta)
                .arm_length(presets::TABLE_2_1_ARM)
                .c_f(presets::TABLE_2_1_CF)
                .c_tau(presets::TABLE_2_1_CTAU)
                .u_max(presets::TABLE_2_1_UMAX)
                .mass(presets::TABLE_2_1_MASS)
                .spin_convention(spin)
        };
        let p = base().build().expect("valid");
        assert!(moment_conditioning(&p) < 1e-6, "not near a rank drop");
        for k in 0..6 {
            let q = relabelled(base(), &p, k);
            let zm = zero_moment_polytope(&q, Method::Exact).expect("F_B is built");
            assert_volume_within_route_slack(
                &format!("{spin:?}, relabelled by {k}: V_FB vs kernel H-rep"),
                &zm,
                v_fb_from_kernel_hrep(&q),
            );
        }
    }
}

/// The exact builder's vertex test dropped the rim vertices of thin solids: this F_B (a hexagonal
/// bipyramid 3.9e−6 N thick at scale 24.6 N, 1.6 × FLAT_RTOL) had λ_min(Σ n nᵀ) ≈ 8e−15 at its
/// rim, below the old threshold 1.3e−14, so every hull route failed (`HullFailed`, found by the
/// hover-area and tilt strict twins; persisted seed). Now a value, with the volume of the
/// independent kernel H-representation route.
#[test]
fn regression_thin_f_b_rim_vertices_kept() {
    let p = Spec {
        n: 6,
        alpha: 0.0,
        beta: 1.5707962815742986,
        arm: 0.4700466698563918,
        c_f: 0.0006437714110607062,
        c_tau: 1.4643618852319994e-5,
        u_max: 22100.346868035384,
        mass: 9.90248749239627,
        spin: SpinConvention::Text,
        overrides: vec![],
    }
    .platform();
    for method in [Method::Exact, Method::Hull] {
        let zm = zero_moment_polytope(&p, method).expect("F_B is built");
        let fb = &zm.polytope;
        assert!(
            fb.is_solid() && fb.vertices().len() == 8,
            "{method:?}: {fb:?}"
        );
        check_structure("thin F_B", fb).unwrap();
        assert_volume_within_route_slack(
            &format!("{method:?}: V_FB vs kernel H-rep"),
            &zm,
            v_fb_from_kernel_hrep(&p),
        );
    }
}

/// F_B force points of `p` (the slice vertices mapped through F), as the hull route gets them.
fn f_b_points(p: &Platform) -> Vec<Vector3<f64>> {
    let f = p.force_matrix();
    tiltlab_polytope::slice::box_slice_vertices(p)
        .expect("small enumeration")
        .iter()
        .map(|u| (0..p.n_rotors()).map(|k| f.column(k) * u[k]).sum())
        .collect()
}

/// The hull route failed on near-flat sets: the in-house Quickhull declared a set *flat* that
/// the route had found 3-D (two greedy thickness estimates, one from axis-extreme points, one
/// from the first point, with different scales, on a pancake 2.4e−7 · scale thick, just above
/// FLAT_RTOL), so parry, rotated parry and brute force (306 near-duplicate planes, Euler 299) got
/// it, and all failed: `HullFailed { max_violation: 7.5e−6 }` (strict rotation/relabelling
/// twins). The kernel now declines only a simplex too thin for its own predicates; F_B is the
/// validated in-house hull, with the volume of the independent kernel H-representation route.
#[test]
fn regression_near_flat_f_b_kernel_declared_flat() {
    let p = Spec {
        n: 6,
        alpha: 1.5707962443213124,
        beta: 0.17319821581408598,
        arm: 0.3912961990819945,
        c_f: 0.002277939151000238,
        c_tau: 0.0,
        u_max: 13462.28906741512,
        mass: 9.514503507600764,
        spin: SpinConvention::PrintedMatrix,
        overrides: vec![],
    }
    .platform();
    for method in [Method::Exact, Method::Hull] {
        let zm = zero_moment_polytope(&p, method).expect("F_B is built");
        let fb = &zm.polytope;
        assert!(fb.is_solid(), "{method:?}: {fb:?}");
        check_structure("near-flat F_B", fb).unwrap();
        check_contains("near-flat F_B", fb, &f_b_points(&p), route_slack(&zm)).unwrap();
        assert_volume_within_route_slack(
            &format!("{method:?}: V_FB vs kernel H-rep"),
            &zm,
            v_fb_from_kernel_hrep(&p),
        );
    }
}

/// The in-house Quickhull gave up (`Topology { "facet collapsed to an edge" }`) on a needle-shaped
/// F_B (length 1.3 N, cross-section ~4e−5 N, clustered slice vertices; α ≈ π, β = −1.564): a
/// sliver triangle whose third vertex lies on its opposite edge merged with neither neighbour,
/// and dropping that edge point left it with two vertices; every fallback failed too
/// (`HullFailed`, strict hull-volume and structure twins). Such a facet is now removed (its
/// neighbours meet along the remaining edge; the boundary check confirms it). The hull route's
/// volume must match the exact builder's.
#[test]
fn regression_needle_f_b_sliver_facet_collapsed() {
    let p = Spec {
        n: 6,
        alpha: 3.1415924071642665,
        beta: -1.5642051694550279,
        arm: 0.1,
        c_f: 0.002277939151000238,
        c_tau: 0.0,
        u_max: 13462.28906741512,
        mass: 9.514503507600764,
        spin: SpinConvention::PrintedMatrix,
        overrides: vec![],
    }
    .platform();
    let exact = zero_moment_polytope(&p, Method::Exact).expect("exact F_B");
    let zm = zero_moment_polytope(&p, Method::Hull).expect("hull F_B");
    let fb = &zm.polytope;
    assert!(fb.is_solid(), "{fb:?}");
    check_structure("needle F_B", fb).unwrap();
    check_contains("needle F_B", fb, &f_b_points(&p), route_slack(&zm)).unwrap();
    assert_volume_within_route_slack("V_FB hull vs exact", &zm, exact.polytope.volume());
}

/// The in-house Quickhull's mesh was folded on this pancake F_B (1.3e−5 · scale thick, n = 7,
/// α ≈ π/2, rotor heights): a point within ε = 1e−11 · scale above a horizon face left that
/// face standing next to a sliver cone face (height 7e−3 N, length 45 N), whose plane is then
/// tilted by ~ε/h, so input points 45 N away were 3.5e−7 N (exactly computed) outside it, above
/// the validation tolerance; parry and brute force failed as well (`HullFailed { 1.7e−3 }`,
/// strict hover-area, ball and rotation twins). A rejected in-house hull is now retried with ε at
/// the rounding level (`compute_fine`) and validated the same way.
#[test]
fn regression_pancake_f_b_folded_sliver() {
    let p = Spec {
        n: 7,
        alpha: 1.5707851812878169,
        beta: 0.0,
        arm: 0.5297174467370754,
        c_f: 0.003606677388476311,
        c_tau: 0.0,
        u_max: 6458.167648913777,
        mass: 1.053479522014847,
        spin: SpinConvention::PrintedMatrix,
        overrides: vec![
            (
                3,
                RotorOverride {
                    height: Some(0.05011285440546532),
                    ..RotorOverride::default()
                },
            ),
            (
                6,
                RotorOverride {
                    height: Some(-0.012225415007924297),
                    ..RotorOverride::default()
                },
            ),
        ],
    }
    .platform();
    let pts = f_b_points(&p);
    let zm = zero_moment_polytope(&p, Method::Hull).expect("F_B is built");
    let fb = &zm.polytope;
    assert!(fb.is_solid(), "{fb:?}");
    check_structure("pancake F_B", fb).unwrap();
    check_contains("pancake F_B", fb, &pts, route_slack(&zm)).unwrap();
    // (n = 7: no kernel H-representation to compare with, and the exact builder takes this
    // same hull route) every vertex is an input point
    for v in fb.vertices() {
        assert!(
            pts.iter().any(|q| (q - v).amax() <= 1e-8 * fb.scale()),
            "{v:?}"
        );
    }
}

/// `max_hover_tilt`'s best direction was reported infeasible on a near-flat F_B (n = 7, α = 0,
/// β = π/2 − 1e−7, stored flat: its vertices within 4.4e−6 N of their plane, the origin — an
/// input point, not a polygon vertex — 3.7e−6 N below them; scale 148 N): the best direction
/// (89.99999°) is right, but `Polytope::contains` tested flat polygons against the plane through
/// vertex 0 at the caller's tolerance (1.5e−6 N here), so mg·d, on the segment from the origin,
/// was "outside" (strict tilt twin, seeds 2–6). A flat polytope stands for a set thinner than
/// FLAT_RTOL · scale: across its plane, membership is now judged against that slab.
#[test]
fn regression_flat_f_b_best_tilt_direction_is_feasible() {
    let p = Spec {
        n: 7,
        alpha: 0.0,
        beta: 1.5707962245918858,
        arm: 0.8906798280825288,
        c_f: 0.003600952258457927,
        c_tau: 0.00019857998503896798,
        u_max: 21074.03967094437,
        mass: 0.4143855760784939,
        spin: SpinConvention::Text,
        overrides: vec![(
            5,
            RotorOverride {
                u_max: Some(2304.7853520063413),
                ..RotorOverride::default()
            },
        )],
    }
    .platform();
    let fb = zero_moment_polytope(&p, Method::Exact)
        .expect("F_B")
        .polytope;
    assert_eq!(fb.dim(), Some(2), "{fb:?}");
    let t = max_hover_tilt(&fb, p.weight());
    let d = t.best_direction.expect("a feasible direction");
    assert!(
        fb.contains(&(d * p.weight()), 10.0 * fb.tolerance()),
        "{t:?}"
    );
    // every input point of the flat F_B (the origin included) is in it
    for x in f_b_points(&p) {
        assert!(fb.contains(&x, fb.tolerance()), "{x:?}");
    }
}

/// A zero-moment polytope 9.5e−8 · scale thick across its principal plane (n = 8, α = 2.749,
/// β = −π/2 + 3.7e−8) was called 3-D by the route's flatness test — the greedy plane through
/// the first point, the farthest one and the one farthest from their line has an extent above
/// FLAT_RTOL · scale — so it went to the hulls, whose rim slivers (height ~4e−6 N, length ~40 N)
/// no floating-point hull can place within GEOM_RTOL · scale: `HullFailed { 7.4e−4 }` (strict
/// ball, clip, hover-area and tilt twins, seeds 5–6 and unseeded). `affine_dim` now also measures
/// the extent across the least-squares plane when the greedy one is near the threshold: the set
/// is flat (volume 0) by both routes.
#[test]
fn regression_f_b_flat_across_its_principal_plane() {
    let p = Spec {
        n: 8,
        alpha: 2.7490974686093446,
        beta: -1.5707962895497882,
        arm: 0.21344942328977987,
        c_f: 0.0008312923327399607,
        c_tau: 7.345520301171702e-5,
        u_max: 18268.88384805849,
        mass: 6.4522576571188575,
        spin: SpinConvention::PrintedMatrix,
        overrides: vec![
            (
                0,
                RotorOverride {
                    c_f: Some(0.0006344196231742615),
                    ..RotorOverride::default()
                },
            ),
            (
                2,
                RotorOverride {
                    u_max: Some(16056.515008681583),
                    ..RotorOverride::default()
                },
            ),
        ],
    }
    .platform();
    let pts = f_b_points(&p);
    for method in [Method::Exact, Method::Hull] {
        let fb = zero_moment_polytope(&p, method)
            .expect("F_B is a value")
            .polytope;
        assert_eq!(fb.dim(), Some(2), "{method:?}: {fb:?}");
        assert_eq!(fb.volume(), 0.0);
        for x in &pts {
            assert!(fb.contains(x, fb.tolerance()), "{method:?}: {x:?}");
        }
    }
}
