//! Property tests of the hull and exact routes on bounded random platforms (`tiltlab-testkit`'s
//! strategies; STYLE "Tests"): hull volume = zonotope formula (properties 1), and the structure
//! of every built polytope: facet inequalities, Euler characteristic 2, manifold edges, inputs
//! contained (2).
//!
//! Each property runs twice: the default test *rejects* (skips) cases that hit the known-bug
//! error variants and degenerate inputs (`common::Mode::SkipKnownBugs`), and its `*_strict`
//! twin counts them as failures. A strict twin that still fails stays `#[ignore]`d with the
//! reason, and beside it a `*_pinned` test asserts today's behaviour at the documented
//! degenerate input, so a change of that behaviour (a fix included) turns it red.
//!
//! Failure seeds: `tests/proptest-regressions/properties_hull.txt` (committed, a copy of the seeds that the
//! single `properties.rs` replayed for every property before the split, so each property still
//! replays them all; see the README there).

#![allow(clippy::unwrap_used)]

mod common;

use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use tiltlab_polytope::sweep::star_unconstrained_volume;
use tiltlab_polytope::zonotope::{
    force_generators, subset_sums, unconstrained_polytope, unconstrained_polytope_hull,
    unconstrained_volume,
};
use tiltlab_polytope::{Method, zero_moment_polytope};

use common::*;

/// Where proptest stores this file's failure seeds (committed, see the directory's README).
const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/properties_hull.txt"
);

/// [`tiltlab_testkit::config`] with this file's failure seeds.
fn config(cases: u32) -> ProptestConfig {
    tiltlab_testkit::config(REGRESSIONS, cases)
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
    match check_contains("F𝒰 exact", &fu_e, &sums, 0.0) {
        // the known bug of the strict twin (pinned by its `_pinned` test): the exact zonotope
        // route drops generators shorter than its tolerance, so subset sums with them can lie
        // just outside F𝒰 (found for an unpinned seed too: n = 6, β = π/2 − 3.8e−9, a rotor's
        // dihedral overridden to 0; the seed is committed)
        Err(TestCaseError::Fail(msg)) if mode == Mode::SkipKnownBugs => {
            return Err(TestCaseError::reject(format!(
                "known bug (exact F𝒰 drops short generators): {msg}"
            )));
        }
        r => r?,
    }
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

    /// FAILS (every seed, persisted case): n = 7, α = π − 6e−9, β = 0, dihedral overrides on rotors
    /// 0 and 1: the exact zonotope route (`zonotope::zonotope`) drops generators shorter than
    /// GEOM_RTOL · Σ‖g‖∞, so subset sums with them lie up to 1.4e−7 N outside F𝒰, 1.25 × the
    /// polytope's own tolerance GEOM_RTOL · max‖v‖∞ (1.1e−7 N). The hull route is right here.
    #[test]
    #[ignore = "strict twin, pinned by `vertices_satisfy_facets_and_euler_is_2_strict_pinned`; fails: exact zonotope route drops a generator shorter than its tolerance; subset sums 1.25 × tol outside F𝒰 (n = 7, α = π − 6e-9)"]
    fn vertices_satisfy_facets_and_euler_is_2_strict(s in spec(3..=8, false, Overrides::Any)) {
        prop_structure(&s, Mode::Strict)?;
    }
}

/// Diagnostic (not a check, so ignored): how many generated cases each default property of this
/// file rejects as a known bug. `cargo test -p tiltlab-polytope --test properties_hull rejection_rates --
/// --ignored --nocapture`
#[test]
#[ignore = "diagnostic, not a check: prints rejection rates"]
fn diagnostic_rejection_rates() {
    print_rejection_rates(&[
        ("hull_volume", prop_hull_volume_is_zonotope_formula, 3),
        ("structure", prop_structure, 3),
    ]);
}

/// Pin of `vertices_satisfy_facets_and_euler_is_2_strict` (ignored: the reason there) at its
/// persisted case: n = 7, α = π − 6e−9, β = 0, dihedral overrides on rotors 0 and 1. The exact
/// zonotope route drops generators shorter than its tolerance, so subset sums lie ≈ 1.25 × the
/// polytope's tolerance outside F𝒰 (the hull route is right here): the strict structure check
/// fails on an input point outside.
#[test]
fn vertices_satisfy_facets_and_euler_is_2_strict_pinned() {
    let s = Spec {
        n: 7,
        alpha: 3.1415926476082237,
        beta: 0.0,
        arm: 0.37531843474161547,
        height: 0.0,
        c_f: 0.004860168202918344,
        c_tau: 0.00015694209720091282,
        u_max: 3715.2511492906406,
        mass: 4.74105512065157,
        spin: tiltlab_model::SpinConvention::Text,
        overrides: vec![
            (
                1,
                tiltlab_model::RotorOverride {
                    dihedral: Some(1.3250918406277985),
                    ..Default::default()
                },
            ),
            (
                0,
                tiltlab_model::RotorOverride {
                    dihedral: Some(-0.5480402751085202),
                    ..Default::default()
                },
            ),
        ],
    };
    let msg = documented_failure("structure, strict", prop_structure(&s, Mode::Strict));
    assert!(msg.contains("outside"), "{msg}");
}
