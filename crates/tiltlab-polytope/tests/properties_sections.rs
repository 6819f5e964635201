//! Property tests of plane sections and clipping on bounded random platforms: the hover-section
//! area by two routes (slab volumes, shoelace; property 4) and clip + complement = total for
//! planes through interior points (5).
//!
//! Each property runs twice: the default test *rejects* (skips) cases that hit the known-bug
//! error variants and degenerate inputs (`common::Mode::SkipKnownBugs`), and its `*_strict`
//! twin counts them as failures. A strict twin that still fails stays `#[ignore]`d with the
//! reason, and beside it a `*_pinned` test asserts today's behaviour at the documented
//! degenerate input, so a change of that behaviour (a fix included) turns it red.
//!
//! Failure seeds: `tests/proptest-regressions/properties_sections.txt` (committed, a copy of the seeds that the
//! single `properties.rs` replayed for every property before the split, so each property still
//! replays them all; see the README there).

#![allow(clippy::unwrap_used)]

mod common;

use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use tiltlab_polytope::hover::hover_section;
use tiltlab_polytope::zonotope::unconstrained_polytope;
use tiltlab_polytope::{Halfspace, Method, zero_moment_polytope};

use common::*;

/// Where proptest stores this file's failure seeds (committed, see the directory's README).
const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/properties_sections.txt"
);

/// [`tiltlab_testkit::config`] with this file's failure seeds.
fn config(cases: u32) -> ProptestConfig {
    tiltlab_testkit::config(REGRESSIONS, cases)
}

// ------------------------------------------------------------------------------------------
// Property bodies (each run by a default test and a strict twin)
// ------------------------------------------------------------------------------------------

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

// ------------------------------------------------------------------------------------------
// The properties
// ------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(64))]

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

    /// FAILS (every seed, persisted case): n = 8, α = 2.956, β = 2.7e−12, rotor 1 canted
    /// π − 6e−9: clipping the exact F𝒰 by a plane through an interior point leaves vertex 32
    /// 2.2e−7 N outside facet 67 (tolerance 8.9e−8 N).
    #[test]
    #[ignore = "strict twin, pinned by `clip_plus_complement_is_total_strict_pinned`; fails: clip of a near-degenerate exact F𝒰 leaves a vertex 2.4 × tol outside a facet (n = 8, α = 2.956, rotor cant π − 6e-9)"]
    fn clip_plus_complement_is_total_strict(
        s in spec(6..=8, false, Overrides::Any),
        seed in any::<u64>(),
        normal in prop::array::uniform3(-1.0..1.0f64),
    ) {
        prop_clip_complement(&s, seed, normal, Mode::Strict)?;
    }
}

/// Pin of `clip_plus_complement_is_total_strict` (ignored: the reason there) at its failing case
/// (a committed seed replays it): n = 8, α = 2.956, β = 2.7e−12, rotor 1 canted π − 6e−9.
/// Clipping the near-degenerate exact F𝒰 by a plane through an interior point leaves vertex 32
/// 2.2e−7 N outside facet 67 (tolerance 8.9e−8 N).
#[test]
fn clip_plus_complement_is_total_strict_pinned() {
    let s = Spec {
        n: 8,
        alpha: 2.9557664187688077,
        beta: 2.721411878630245e-12,
        arm: 0.37531843474161547,
        height: 0.0,
        c_f: 0.004860168202918344,
        c_tau: 0.00015694209720091282,
        u_max: 3715.2511492906406,
        mass: 4.74105512065157,
        spin: tiltlab_model::SpinConvention::Text,
        overrides: vec![(
            1,
            tiltlab_model::RotorOverride {
                cant: Some(3.141592647325192),
                ..Default::default()
            },
        )],
    };
    let normal = [0.968377513024568, -0.10779135536878119, -0.511645142482364];
    let msg = documented_failure(
        "clip + complement, strict",
        prop_clip_complement(&s, 4214087244536931880, normal, Mode::Strict),
    );
    assert!(msg.contains("violates facet"), "{msg}");
}
