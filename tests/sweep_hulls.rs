//! No cell of the Fig 3.2 (V_F) and Fig 3.5 (V_FB) sweeps ends with a wrong volume: on every
//! cell the validated hull route (parry + validation + fallbacks) agrees with the exact route
//! (zonotope formula; box-slice H-representation). parry alone silently returns wrong hulls on
//! some of these structured point sets (`shared/DEPENDENCIES.md`); the count of rejected parry
//! attempts is printed (run with `--nocapture`) to show the validation at work.

use tiltlab_model::presets;
use tiltlab_polytope::hull::HullRoute;
use tiltlab_polytope::slice::{BuildRoute, Method, zero_moment_polytope};
use tiltlab_polytope::sweep::{Grid, sweep};
use tiltlab_polytope::zonotope::{unconstrained_polytope_hull, unconstrained_volume};

const CELLS: usize = 61; // 3° steps over the figures' full domains; the xtask runs 361 × 361

#[test]
fn fig_3_2_every_hull_volume_is_right() {
    let grid = Grid::from_degrees((0.0, 180.0, CELLS), (-90.0, 90.0, CELLS));
    let res = sweep(
        &grid,
        |a, b| {
            let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
            let exact = unconstrained_volume(&p);
            let (h, info) = unconstrained_polytope_hull(&p).expect("validated hull");
            (exact, h.volume(), info.route)
        },
        None,
    );
    let mut rejected = 0;
    for (i, (exact, hull, route)) in res.iter().enumerate() {
        let (a, b) = grid.cell(i);
        // relative to the cell's volume, floored at the sweep's peak (64 265 N³): degenerate cells
        // (all axes coplanar) have a formula volume of ~1e-11 N³ from rounding and a flat hull.
        let scale = exact.max(64265.0);
        assert!(
            (exact - hull).abs() <= 1e-9 * scale,
            "cell α = {:.1}°, β = {:.1}°: exact {exact}, hull {hull} ({route:?})",
            a.to_degrees(),
            b.to_degrees()
        );
        if !matches!(route, HullRoute::Parry | HullRoute::Flat) {
            rejected += 1;
        }
    }
    println!("Fig 3.2 grid: {rejected} of {} cells needed a hull fallback", res.len());
}

#[test]
fn fig_3_5_every_hull_volume_is_right() {
    let grid = Grid::from_degrees((0.0, 180.0, CELLS), (-90.0, 90.0, CELLS));
    let res = sweep(
        &grid,
        |a, b| {
            let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
            let e = zero_moment_polytope(&p, Method::Exact).expect("exact");
            let h = zero_moment_polytope(&p, Method::Hull).expect("hull");
            (e.polytope.volume(), h.polytope.volume(), e.route, h.route)
        },
        None,
    );
    let mut fallbacks = 0;
    for (i, (ve, vh, re, rh)) in res.iter().enumerate() {
        let (a, b) = grid.cell(i);
        assert!(
            (ve - vh).abs() <= 1e-9 * ve.max(42843.0),
            "cell α = {:.1}°, β = {:.1}°: exact {ve} ({re:?}), hull {vh} ({rh:?})",
            a.to_degrees(),
            b.to_degrees()
        );
        if let BuildRoute::Hull(info) = rh
            && info.route != HullRoute::Parry
        {
            fallbacks += 1;
        }
    }
    println!("Fig 3.5 grid: {fallbacks} of {} cells needed a hull fallback", res.len());
}
