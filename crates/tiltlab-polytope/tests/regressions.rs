//! Regression tests for the bugs the property tests found (each a minimal reproducer, most of
//! them fixed; see each test's doc), on fixed inputs: near-degenerate zero-moment polytopes
//! (β within ~1e-8…1e-2 rad of 0, or α near the rank-drop angles ≈ 85.5° / 175.5° for Table
//! 2.1) made `zero_moment_polytope` return `HullFailed` and `Polytope::clip` return
//! `Inconsistent`. Fixed so far: the kernel basis (B2), folded parry meshes accepted by
//! `Polytope::from_triangles`, the exact builder's vertex test dropping rim vertices of solids
//! 1–2 × FLAT_RTOL thick, and the hull route on near-flat point sets with clustered points (the
//! in-house kernel's own flatness test, sliver facets collapsed to an edge, folded sliver faces;
//! `affine_dim` missing sets flat across their principal plane), and flat containment.

#![allow(clippy::unwrap_used)]

mod common;

use std::f64::consts::PI;
use std::panic::catch_unwind;

use nalgebra::Vector3;
use tiltlab_model::{Platform, RotorOverride, SpinConvention, presets};
use tiltlab_polytope::hover::{self};
use tiltlab_polytope::sphere::max_hover_tilt;
use tiltlab_polytope::{Halfspace, Method, Polytope, analyze, zero_moment_polytope};

use common::*;

// ------------------------------------------------------------------------------------------
// Regression tests for the bugs found (each a minimal reproducer)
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

/// The thesis implies that every polytope metric is independent of the spin convention (docs/decisions.md, "Spin directions κ"); it is not for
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
        height: 0.0,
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
        height: 0.0,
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
        height: 0.0,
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
        height: 0.0,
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
        height: 0.0,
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
        height: 0.0,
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

/// `HullFailed` on F𝒰 (strict hull-volume twin, an unpinned seed; the seed is committed): n = 6,
/// α = 2.516, β = −7.7e−10, rotor 0's ū raised, rotor 4's cant 0. Rotors 2 and 5 have thrust
/// directions ~1e−9 rad apart, so the subset sums hold doubled zonotope edges whose midpoints lie
/// ~1.4e−10 · scale off the segment of their ends: hull vertices, each with a sliver triangle
/// (height ~3e−8 N, length ~110 N) whose plain plane (cross product of two nearly antiparallel
/// edges) had its own vertices 5e−7 N off it, 2 × the validation tolerance: the in-house hull
/// failed its boundary check, parry, rotated parry and brute force (near-duplicate planes)
/// failed too, at every merge step. The same on a plain hexarotor at β = 3.75e−9 (the case the
/// property shrank it to: three such pairs, 27 points). The hull route's last resort is now the
/// in-house kernel with compensated face planes, validated as every hull.
#[test]
fn regression_hull_failed_sliver_planes_of_near_parallel_generators() {
    use tiltlab_polytope::zonotope::{
        force_generators, subset_sums, unconstrained_polytope, unconstrained_polytope_hull,
        unconstrained_volume, unconstrained_volume_hull,
    };
    let base = |alpha: f64, beta: f64| {
        Platform::builder(6)
            .cant(alpha)
            .dihedral(beta)
            .arm_length(0.13181890540318836)
            .height(0.0)
            .c_f(0.003635321101217723)
            .c_tau(0.00016091826514631408)
            .u_max(14951.957459993004)
            .mass(9.910376963103596)
            .gravity(tiltlab_testkit::G)
            .spin_convention(SpinConvention::PrintedMatrix)
    };
    let found = base(2.515929905194596, -7.71609570136054e-10)
        .rotor_override(
            0,
            RotorOverride {
                u_max: Some(21884.88397963674),
                ..RotorOverride::default()
            },
        )
        .rotor_override(
            4,
            RotorOverride {
                cant: Some(0.0),
                ..RotorOverride::default()
            },
        )
        .build()
        .expect("valid platform");
    let shrunk = base(2.0572466131519933, 3.750626135429638e-9)
        .build()
        .expect("valid platform");
    for (what, p) in [("found", &found), ("shrunk", &shrunk)] {
        let sums = subset_sums(&force_generators(p));
        let formula = unconstrained_volume(p);
        let (hull, info) = unconstrained_polytope_hull(p).expect("F𝒰 hull is built");
        assert!(hull.is_solid(), "{what}: {hull:?}");
        check_structure(what, &hull).unwrap();
        check_contains(what, &hull, &sums, hull_slack(Some(&info), &hull)).unwrap();
        let atol = volume_atol(&hull) + hull_slack(Some(&info), &hull) * hull.surface_area();
        let dv = (hull.volume() - formula).abs();
        assert!(dv <= 1e-9 * formula + atol, "{what}: {dv} ({info:?})");
        let (v, _) = unconstrained_volume_hull(p).expect("V_F by the hull route");
        assert!((v - formula).abs() <= 1e-9 * formula + atol, "{what}: {v}");
        let exact = unconstrained_polytope(p).expect("F𝒰 exact is built");
        assert!(
            (exact.volume() - formula).abs() <= 1e-9 * formula + volume_atol(&exact),
            "{what}"
        );
        for method in [Method::Exact, Method::Hull] {
            let zm = zero_moment_polytope(p, method).expect("F_B is built");
            check_structure(what, &zm.polytope).unwrap();
        }
    }
}
