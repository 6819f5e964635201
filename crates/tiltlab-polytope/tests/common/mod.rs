//! Helpers shared by the property-test files of this crate (`properties_*.rs`) and its
//! regression tests (`regressions.rs`): the known-bug modes of the properties and their skips,
//! structural checks of a built polytope, and tolerances. The strategies (random platforms,
//! edge-biased angles) and the generic helpers come from `tiltlab-testkit`; each test binary
//! uses a part of this module, hence `dead_code` is allowed.

#![allow(dead_code, unreachable_pub)]

use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use tiltlab_model::platform::cant_sign;
use tiltlab_model::{Platform, PlatformBuilder, RotorOverride};
use tiltlab_polytope::hull::HullInfo;
use tiltlab_polytope::{
    BuildRoute, Method, Polytope, PolytopeError, ZeroMomentPolytope, zero_moment_polytope,
};
pub use tiltlab_testkit::{Overrides, Spec, SpecSpace, close};

/// The polytope crate's platforms ([`SpecSpace::polytope`]): `ns` rotors, β = 0 with
/// `beta_zero`, the `overrides` given.
pub fn spec(
    ns: std::ops::RangeInclusive<usize>,
    beta_zero: bool,
    overrides: Overrides,
) -> impl Strategy<Value = Spec> {
    tiltlab_testkit::spec(SpecSpace::polytope(ns, beta_zero, overrides))
}

/// A property body: one generated platform, checked in a [`Mode`].
pub type Body = fn(&Spec, Mode) -> Result<(), TestCaseError>;

/// Diagnostic (not a check): prints how many of 500 deterministic cases of `spec(n_min..=8,
/// false, Overrides::Any)` each body checks, rejects as a known bug, and fails.
pub fn print_rejection_rates(bodies: &[(&str, Body, usize)]) {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    for &(name, body, n_min) in bodies {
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

/// Whether the known robustness bug (near-degenerate F_B → `HullFailed`/`Inconsistent`) fails
/// the property or only rejects the case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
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
pub const MIN_MOMENT_CONDITIONING: f64 = 1e-2;

/// σ₃/σ₁ of the moment matrix restricted to running rotors (1 if fewer than 3 run).
pub fn moment_conditioning(p: &Platform) -> f64 {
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
pub fn skip_ill_conditioned(p: &Platform, mode: Mode) -> Result<(), TestCaseError> {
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
pub const NEAR_FLAT: f64 = 1e-4;

/// Whether a polytope is a solid thinner than [`NEAR_FLAT`] (2V/S estimates the thickness),
/// claims to be solid with fewer than 4 vertices, or has sliver facets (area < 1e-6 of the
/// surface: the signature of known bug B1's near-duplicate vertices).
pub fn is_near_flat(p: &Polytope) -> bool {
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
pub fn skip_degenerate_fb(platforms: &[&Platform], mode: Mode) -> Result<(), TestCaseError> {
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
pub fn skip_near_flat(polys: &[&Polytope], mode: Mode) -> Result<(), TestCaseError> {
    if mode == Mode::SkipKnownBugs && polys.iter().any(|p| is_near_flat(p)) {
        return Err(TestCaseError::reject("known issue B6: near-flat polytope"));
    }
    Ok(())
}

/// In [`Mode::SkipKnownBugs`], rejects a clip result that claims to be solid with fewer than 4
/// vertices (known bug B9: clipping a clean near-β = 0 parallelepiped returns such a "solid" of
/// volume 0).
pub fn skip_bad_clip(p: &Polytope, mode: Mode) -> Result<(), TestCaseError> {
    if mode == Mode::SkipKnownBugs && p.is_solid() && p.vertices().len() < 4 {
        return Err(TestCaseError::reject(
            "known bug B9: degenerate clip result",
        ));
    }
    Ok(())
}

/// Unwraps a polytope result: `Err` fails the case, except the known-bug variants in
/// [`Mode::SkipKnownBugs`], which reject it.
pub fn built<T>(r: Result<T, PolytopeError>, mode: Mode, what: &str) -> Result<T, TestCaseError> {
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

/// Shoelace area of an `(x, y)` polygon, signed (> 0 counter-clockwise).
pub fn signed_shoelace(poly: &[[f64; 2]]) -> f64 {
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
pub fn weights(seed: u64, count: usize) -> Vec<f64> {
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
pub fn check_structure(what: &str, p: &Polytope) -> Result<(), TestCaseError> {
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
pub fn check_contains(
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
pub fn hull_slack(info: Option<&HullInfo>, p: &Polytope) -> f64 {
    info.map_or(0.0, |i| 3f64.sqrt() * i.merge_rtol * p.scale())
}

/// [`hull_slack`] of a zero-moment polytope by its build route.
pub fn route_slack(zm: &ZeroMomentPolytope) -> f64 {
    match &zm.route {
        BuildRoute::Hull(info) => hull_slack(Some(info), &zm.polytope),
        _ => 0.0,
    }
}

/// Mirrors `tiltlab_polytope::polytope::FLAT_RTOL`: a point set thinner than `FLAT_RTOL · scale`
/// is stored flat (volume 0), neglecting a volume below `FLAT_RTOL · scale³`.
pub const FLAT_RTOL: f64 = 1e-7;

/// Absolute volume tolerance of a built polytope: a solid's facets may sit `tolerance()` off
/// (`tolerance · surface area`); a flat one may have dropped a slab thinner than
/// `FLAT_RTOL · scale` (at most `FLAT_RTOL · scale · 2·area`, at least `FLAT_RTOL · scale³`).
pub fn volume_atol(p: &Polytope) -> f64 {
    let s = p.scale();
    if p.is_solid() {
        p.tolerance() * p.surface_area().max(s * s)
    } else {
        FLAT_RTOL * s * (2.0 * p.surface_area()).max(s * s)
    }
}

/// `platform` with its rotors relabelled as in [`prop_relabel`]: rotor i gets every parameter of
/// rotor (i + k) mod n (`base` is the builder `platform` came from).
pub fn relabelled(mut base: PlatformBuilder, platform: &Platform, k: usize) -> Platform {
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
pub fn v_fb_from_kernel_hrep(p: &Platform) -> f64 {
    let (hs, det_h, radius) =
        tiltlab_polytope::slice::zero_moment_kernel_hrep(p).expect("3-dimensional kernel");
    det_h * tiltlab_polytope::polytope::hrep_volume(&hs, radius)
}

/// `zm`'s volume equals `reference` (N³) to 1e−9 relative, within the route's slack (merge
/// distance × surface area, plus the volume tolerance).
pub fn assert_volume_within_route_slack(label: &str, zm: &ZeroMomentPolytope, reference: f64) {
    let fb = &zm.polytope;
    let slack = route_slack(zm) * fb.surface_area() + volume_atol(fb);
    close(label, fb.volume(), reference, 1e-9, slack).unwrap();
}

/// F_B force points of `p` (the slice vertices mapped through F), as the hull route gets them.
pub fn f_b_points(p: &Platform) -> Vec<Vector3<f64>> {
    let f = p.force_matrix();
    tiltlab_polytope::slice::box_slice_vertices(p)
        .expect("small enumeration")
        .iter()
        .map(|u| (0..p.n_rotors()).map(|k| f.column(k) * u[k]).sum())
        .collect()
}

/// The failure message of a property body that is documented to fail at a degenerate input
/// (`Err(TestCaseError::Fail)`); panics if it passes or only rejects the case, so a change of
/// the documented behaviour (a fix included) turns the pinned test red.
pub fn documented_failure(what: &str, r: Result<(), TestCaseError>) -> String {
    match r {
        Err(TestCaseError::Fail(msg)) => msg.to_string(),
        other => panic!(
            "{what}: the documented failure changed (now {other:?}); if fixed, drop the \
             `#[ignore]` of the strict twin and this pin"
        ),
    }
}

/// A Table 2.1 hexarotor (ℓ, c_f, c_τ, ū, m = 3.5 kg of `tiltlab_model::presets`) at cant `alpha`
/// and dihedral `beta` (rad) in the spin convention `spin`, as a [`Spec`].
pub fn table_2_1_spec(alpha: f64, beta: f64, spin: tiltlab_model::SpinConvention) -> Spec {
    use tiltlab_model::presets;
    Spec {
        n: 6,
        alpha,
        beta,
        arm: presets::TABLE_2_1_ARM,
        height: 0.0,
        c_f: presets::TABLE_2_1_CF,
        c_tau: presets::TABLE_2_1_CTAU,
        u_max: presets::TABLE_2_1_UMAX,
        mass: 3.5,
        spin,
        overrides: Vec::new(),
    }
}
