//! Property tests of Chapter 2's closed forms (property 3): on random β = 0 hexarotors in each
//! of the hover cases A, B, C, the closed forms (V_FB (2.7), Table 2.2's section, A_FBh (2.11),
//! the radii, V_FBh (2.12)) equal the general polytope route.
//!
//! Failure seeds: `tests/proptest-regressions/properties_closed_forms.txt` (committed, a copy of the seeds that the
//! single `properties.rs` replayed for every property before the split, so each property still
//! replays them all; see the README there).

#![allow(clippy::unwrap_used)]

mod common;

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use tiltlab_model::{Platform, SpinConvention};
use tiltlab_polytope::closed_form::{self, HexParams, HoverCase};
use tiltlab_polytope::{Method, analyze};

use common::*;
use tiltlab_testkit::{G, spin_strategy};

/// Where proptest stores this file's failure seeds (committed, see the directory's README).
const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/properties_closed_forms.txt"
);

/// [`tiltlab_testkit::config`] with this file's failure seeds.
fn config(cases: u32) -> ProptestConfig {
    tiltlab_testkit::config(REGRESSIONS, cases)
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
