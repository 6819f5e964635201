//! Property 9: arbitrary `f64`s (NaN, ±∞, subnormals, huge and tiny values) to builders, presets,
//! analyses and polytope constructors give an `Err` or a value, never a panic.
//!
//! Failure seeds: `tests/proptest-regressions/properties_robustness.txt` (committed, a copy of the seeds that the
//! single `properties.rs` replayed for every property before the split, so each property still
//! replays them all; see the README there).

#![allow(clippy::unwrap_used)]

mod common;

use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use tiltlab_model::{Platform, RotorOverride, presets};
use tiltlab_polytope::hover::{self, hover_section};
use tiltlab_polytope::sphere::{dome_volume, max_hover_tilt};
use tiltlab_polytope::sweep::star_unconstrained_volume;
use tiltlab_polytope::{
    Halfspace, Method, Metric, Polytope, analyze, evaluate, zero_moment_polytope,
};

use common::*;
use tiltlab_testkit::{G, no_panic};

/// Where proptest stores this file's failure seeds (committed, see the directory's README).
const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/properties_robustness.txt"
);

/// [`tiltlab_testkit::config`] with this file's failure seeds.
fn config(cases: u32) -> ProptestConfig {
    tiltlab_testkit::config(REGRESSIONS, cases)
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
