//! No cell of the Fig 3.2 (V_F) and Fig 3.5 (V_FB) sweeps ends with a wrong volume, on the full
//! 361 × 361 grids the figures use (α ∈ [0°, 180°], β ∈ [−90°, 90°], 0.5° steps).
//!
//! - Fig 3.2: the validated hull route (parry + validation + fallbacks) against the exact
//!   zonotope formula Σ|det(g_i, g_j, g_k)|.
//! - Fig 3.5: the validated hull route and the exact route (box-slice vertices + H-rep) against
//!   an independent third route, Lasserre's pyramid decomposition of the slice's
//!   H-representation in kernel coordinates, `V_FB = |det H| · vol{ũ : 0 ≤ B ũ ≤ ū}` (facet
//!   areas by 2-D clipping; no vertices, no hull; B orthonormal keeps it well conditioned where
//!   H is nearly singular).
//!
//! parry alone silently returns wrong hulls on some of these structured point sets
//! (`docs/dependencies.md`); the number of cells where a fallback was needed is printed (run
//! with `--nocapture`) to show the validation at work.

use tiltlab_model::presets;
use tiltlab_polytope::hull::HullRoute;
use tiltlab_polytope::hull::VolumeCache;
use tiltlab_polytope::polytope::hrep_volume;
use tiltlab_polytope::slice::{BuildRoute, Method, zero_moment_kernel_hrep, zero_moment_polytope};
use tiltlab_polytope::sweep::{Grid, sweep, sweep_blocks};
use tiltlab_polytope::zonotope::{
    unconstrained_polytope_hull, unconstrained_volume, unconstrained_volume_hull,
    unconstrained_volume_hull_cached,
};

const CELLS: usize = 361;
/// Peak volumes of the sweeps (N³): tolerances are relative to the cell's volume, floored at
/// these, because degenerate cells (all axes coplanar) have formula volumes of ~1e−11 N³ from
/// rounding and flat hulls.
const VF_PEAK: f64 = 64_267.0;
const VFB_PEAK: f64 = 42_846.0;

fn grid() -> Grid {
    Grid::from_degrees((0.0, 180.0, CELLS), (-90.0, 90.0, CELLS))
}

#[test]
fn fig_3_2_every_hull_volume_is_right() {
    let grid = grid();
    let res = sweep(
        &grid,
        |a, b| {
            let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
            let exact = unconstrained_volume(&p);
            let (h, info) = unconstrained_polytope_hull(&p).expect("validated hull");
            let (vol, vinfo) = unconstrained_volume_hull(&p).expect("validated hull volume");
            (exact, h.volume(), info, vol, vinfo)
        },
        None,
    );
    let (mut fallbacks, mut triangulated, mut tri_rejected) = (0, 0, 0);
    for (i, (exact, hull, info, vol, vinfo)) in res.iter().enumerate() {
        let route = info.route;
        let (a, b) = grid.cell(i);
        let at = format!(
            "cell α = {:.1}°, β = {:.1}°",
            a.to_degrees(),
            b.to_degrees()
        );
        assert!(
            (exact - hull).abs() <= 1e-9 * exact.max(VF_PEAK),
            "{at}: exact {exact}, hull {hull} ({route:?})"
        );
        // the volume-only route (the sweeps' V_F by `Method::Hull`)
        assert!(
            (exact - vol).abs() <= 1e-9 * exact.max(VF_PEAK),
            "{at}: exact {exact}, hull_volume {vol} ({:?})",
            vinfo.route
        );
        // A repaired cell: the first attempt (the in-house hull) was rejected by validation.
        if info.rejected > 0 {
            fallbacks += 1;
        }
        if vinfo.route == HullRoute::Triangulated {
            triangulated += 1;
        }
        if vinfo.rejected > 0 {
            tri_rejected += 1;
        }
    }
    println!(
        "Fig 3.2 grid: {fallbacks} of {} cells needed a hull fallback (first attempt rejected); \
         hull_volume: triangulated kernel accepted on {triangulated}, built and rejected on \
         {tri_rejected}",
        res.len()
    );
    // the fast kernel is the route actually taken off the degenerate rows (α = 0°, 180°)
    assert!(triangulated >= res.len() * 9 / 10, "{triangulated}");

    // the same volumes through a `VolumeCache` per block of cells (as `tiltlab sweep --method
    // hull`): cached triangulations certified for each new cell
    let cached = sweep_blocks(
        &grid,
        VolumeCache::new,
        |cache, a, b| {
            let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
            unconstrained_volume_hull_cached(&p, cache).expect("validated hull volume")
        },
        None,
    );
    let mut cached_triangulated = 0;
    for (i, ((exact, _, _, _, _), (vol, info))) in res.iter().zip(&cached).enumerate() {
        let (a, b) = grid.cell(i);
        assert!(
            (exact - vol).abs() <= 1e-9 * exact.max(VF_PEAK),
            "cell α = {:.1}°, β = {:.1}°: exact {exact}, cached hull_volume {vol} ({:?})",
            a.to_degrees(),
            b.to_degrees(),
            info.route
        );
        if info.route == HullRoute::Triangulated {
            cached_triangulated += 1;
        }
    }
    assert_eq!(cached_triangulated, triangulated);
}

#[test]
fn fig_3_5_every_volume_is_right_by_three_routes() {
    let grid = grid();
    let res = sweep(
        &grid,
        |a, b| {
            let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
            let e = zero_moment_polytope(&p, Method::Exact).expect("exact");
            let h = zero_moment_polytope(&p, Method::Hull).expect("hull");
            let lasserre =
                zero_moment_kernel_hrep(&p).map(|(hs, det, r)| det * hrep_volume(&hs, r));
            (
                e.polytope.volume(),
                h.polytope.volume(),
                lasserre,
                e.route,
                h.route,
            )
        },
        None,
    );
    let (mut fallbacks, mut no_hrep, mut exact_fell_back) = (0, 0, 0);
    for (i, (ve, vh, vl, re, rh)) in res.iter().enumerate() {
        let (a, b) = grid.cell(i);
        let tol = 1e-9 * ve.max(VFB_PEAK);
        let at = format!(
            "cell α = {:.1}°, β = {:.1}°",
            a.to_degrees(),
            b.to_degrees()
        );
        assert!(
            (ve - vh).abs() <= tol,
            "{at}: exact route {ve} ({re:?}), hull {vh} ({rh:?})"
        );
        match vl {
            Some(vl) => assert!(
                (ve - vl).abs() <= tol,
                "{at}: {ve} ({re:?}) vs Lasserre {vl}"
            ),
            None => no_hrep += 1,
        }
        if let BuildRoute::Hull(info) = rh
            && info.rejected > 0
        {
            fallbacks += 1;
        }
        if matches!(re, BuildRoute::Hull(_)) {
            exact_fell_back += 1;
        }
    }
    println!(
        "Fig 3.5 grid: hull fallbacks on {fallbacks} of {} cells; exact builder fell back to the \
         hull on {exact_fell_back}; no H-rep (H singular) on {no_hrep}",
        res.len()
    );
}
