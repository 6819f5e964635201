//! Property tests of the spherical hover constraint and radial functions on bounded random
//! platforms: radial quadrature = volume (6a), ball-intersection volume bounded and monotone
//! (6b), the maximum-tilt direction feasible (6c).
//!
//! Each property runs twice: the default test *rejects* (skips) cases that hit the known-bug
//! error variants and degenerate inputs (`common::Mode::SkipKnownBugs`), and its `*_strict`
//! twin counts them as failures. A strict twin that still fails stays `#[ignore]`d with the
//! reason, and beside it a `*_pinned` test asserts today's behaviour at the documented
//! degenerate input, so a change of that behaviour (a fix included) turns it red.
//!
//! Failure seeds: `tests/proptest-regressions/properties_sphere.txt` (committed, a copy of the seeds that the
//! single `properties.rs` replayed for every property before the split, so each property still
//! replays them all; see the README there).

#![allow(clippy::unwrap_used)]

mod common;

use std::f64::consts::PI;

use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use tiltlab_polytope::sphere::{
    ball_intersection_volume, dome_volume, max_hover_tilt, radial_quadrature_volume,
};
use tiltlab_polytope::zonotope::unconstrained_polytope;
use tiltlab_polytope::{Method, Polytope, zero_moment_polytope};

use common::*;

/// Where proptest stores this file's failure seeds (committed, see the directory's README).
const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/properties_sphere.txt"
);

/// [`tiltlab_testkit::config`] with this file's failure seeds.
fn config(cases: u32) -> ProptestConfig {
    tiltlab_testkit::config(REGRESSIONS, cases)
}

// ------------------------------------------------------------------------------------------
// Property bodies (each run by a default test and a strict twin)
// ------------------------------------------------------------------------------------------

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
}

proptest! {
    #![proptest_config(config(32))]

    /// 6b, strict twin.
    #[test]
    fn ball_volume_bounded_and_monotone_strict(
        s in spec(6..=8, false, Overrides::Any),
        fractions in prop::array::uniform4(0.01..1.0f64),
    ) {
        prop_ball_volume(&s, fractions, Mode::Strict)?;
    }

    /// 6a. Radial quadrature (120 nodes) = volume within 1 % for re-centred, non-sliver polytopes.
    #[test]
    fn radial_quadrature_matches_volume_recentred(s in spec(6..=8, false, Overrides::Any)) {
        prop_radial_quadrature(&s, false, Mode::SkipKnownBugs)?;
    }

    /// 6a as stated (native polytopes, origin at a vertex): FAILS, e.g. Table 2.1 hexarotor at
    /// α = 0, β = 30°: F_B quadrature off by 84 %; at α = 20°, β = 0: F𝒰 and F_B off by 1.04 %.
    #[test]
    #[ignore = "strict twin, pinned by `radial_quadrature_matches_volume_native_strict_pinned`; fails: 120 nodes do not reach 1 % when the origin is a vertex (report)"]
    fn radial_quadrature_matches_volume_native_strict(s in spec(6..=8, false, Overrides::Any)) {
        prop_radial_quadrature(&s, true, Mode::Strict)?;
    }
}

/// Diagnostic (not a check, so ignored): how many generated cases each default property of this
/// file rejects as a known bug. `cargo test -p tiltlab-polytope --test properties_sphere rejection_rates --
/// --ignored --nocapture`
#[test]
#[ignore = "diagnostic, not a check: prints rejection rates"]
fn diagnostic_rejection_rates() {
    print_rejection_rates(&[
        ("tilt_feasible", prop_tilt_feasible, 6),
        (
            "radial (recentred)",
            |s, m| prop_radial_quadrature(s, false, m),
            6,
        ),
    ]);
}

/// Pin of `radial_quadrature_matches_volume_native_strict` (ignored: 120 nodes do not reach 1 %
/// when the origin is a vertex of the polytope, a property of the quadrature, not a bug): the
/// Table 2.1 hexarotor at α = 0, β = 30° (printed convention), where the native F_B quadrature
/// misses the volume by ≈ 84 %, while the re-centred property holds.
#[test]
fn radial_quadrature_matches_volume_native_strict_pinned() {
    let s = table_2_1_spec(
        0.0,
        30f64.to_radians(),
        tiltlab_model::SpinConvention::PrintedMatrix,
    );
    let msg = documented_failure(
        "radial quadrature, native",
        prop_radial_quadrature(&s, true, Mode::Strict),
    );
    assert!(msg.contains("F_B (native true"), "{msg}");
    prop_radial_quadrature(&s, false, Mode::Strict).expect("re-centred holds");
}
