//! Tests of the in-house Quickhull kernel, checked against the validated hull route.

#![allow(clippy::unwrap_used)]

use super::*;
use crate::hull::{HullRoute, brute_force_planes, hull, in_house_hull};
use crate::polytope::{FLAT_RTOL, GEOM_RTOL, MERGE_RTOL, Polytope};
use crate::zonotope::{force_generators, subset_sums, zonotope, zonotope_volume};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use tiltlab_model::presets;

/// splitmix64: deterministic test inputs without a `rand` dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    fn unit(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
    fn in_ball(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(self.unit(), self.unit(), self.unit());
            if v.norm_squared() <= 1.0 {
                return v;
            }
        }
    }
}

fn cube_corners() -> Vec<Vector3<f64>> {
    (0..8)
        .map(|i| Vector3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
        .collect()
}

/// Volume of parry's hull of `points` (tetrahedra from the centroid): a reference only.
fn parry_volume(points: &[Vector3<f64>]) -> f64 {
    use parry3d_f64::math::Vector3 as PVec;
    let pv: Vec<PVec> = points.iter().map(|p| PVec::new(p.x, p.y, p.z)).collect();
    let (hv, tris) = parry3d_f64::transformation::try_convex_hull(&pv).unwrap();
    let c = hv.iter().fold(PVec::ZERO, |a, b| a + *b) / hv.len() as f64;
    tris.iter()
        .map(|t| {
            let (a, b, d) = (hv[t[0] as usize], hv[t[1] as usize], hv[t[2] as usize]);
            ((a - c).dot((b - c).cross(d - c)) / 6.0).abs()
        })
        .sum()
}

/// Every facet of the kernel's last hull: unit normal, ≥ 3 vertices on its plane, every
/// input point inside within `tol`; returns the facet count.
fn check_kernel_facets(s: &QuickhullScratch, points: &[Vector3<f64>], tol: f64) -> usize {
    for k in 0..s.facet_count() {
        let (n, b, verts) = s.facet(k);
        assert!((n.norm() - 1.0).abs() < 1e-12);
        assert!(verts.len() >= 3, "facet {k} has {} vertices", verts.len());
        for &v in verts {
            let d = n.dot(&points[v as usize]) - b;
            assert!(
                d.abs() <= tol,
                "vertex {v} of facet {k} off its plane by {d:e}"
            );
        }
        for (i, p) in points.iter().enumerate() {
            let d = n.dot(p) - b;
            assert!(d <= tol, "point {i} outside facet {k} by {d:e}");
        }
    }
    s.facet_count()
}

fn tol_of(points: &[Vector3<f64>]) -> f64 {
    GEOM_RTOL
        * points
            .iter()
            .map(|p| p.amax())
            .fold(f64::MIN_POSITIVE, f64::max)
}

#[test]
fn cube_with_face_edge_interior_and_duplicate_points() {
    let mut pts = cube_corners();
    // a 5×5 grid on every face (edges and corners included), twice, plus interior points
    for axis in 0..3 {
        for side in [0.0, 1.0] {
            for i in 0..5 {
                for j in 0..5 {
                    let mut p = Vector3::zeros();
                    p[axis] = side;
                    p[(axis + 1) % 3] = i as f64 / 4.0;
                    p[(axis + 2) % 3] = j as f64 / 4.0;
                    pts.push(p);
                    pts.push(p);
                }
            }
        }
    }
    let mut rng = Rng(7);
    for _ in 0..50 {
        pts.push(Vector3::new(rng.next(), rng.next(), rng.next()));
    }
    let mut s = QuickhullScratch::new();
    assert_eq!(s.compute(&pts), Ok(Shape::Solid));
    assert_eq!(check_kernel_facets(&s, &pts, 1e-12), 6);
    for k in 0..6 {
        assert_eq!(s.facet(k).2.len(), 4, "facet {k} is not a square");
    }
    let (p, info) = in_house_hull(&pts).unwrap();
    assert_eq!(info.route, HullRoute::InHouse);
    assert_eq!((p.vertices().len(), p.facets().len()), (8, 6));
    assert!((p.volume() - 1.0).abs() < 1e-14);
    // the full route takes the in-house hull
    assert_eq!(hull(&pts).unwrap().1.route, HullRoute::InHouse);
}

#[test]
fn tetrahedron() {
    let pts = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(0.1, 0.1, 0.1),
    ];
    let mut s = QuickhullScratch::new();
    assert_eq!(s.compute(&pts), Ok(Shape::Solid));
    assert_eq!(check_kernel_facets(&s, &pts, 1e-12), 4);
    assert_eq!(s.triangles().len(), 4);
    let (p, _) = in_house_hull(&pts).unwrap();
    assert_eq!((p.vertices().len(), p.facets().len()), (4, 4));
    assert!((p.volume() - 1.0 / 6.0).abs() < 1e-15);
}

#[test]
fn random_points_in_a_ball_match_parry_and_brute_force() {
    let mut rng = Rng(42);
    let mut s = QuickhullScratch::new();
    for (trial, n) in [4usize, 5, 8, 13, 30, 64, 100, 300]
        .into_iter()
        .cycle()
        .take(40)
        .enumerate()
    {
        let scale = 10f64.powf(4.0 * rng.next() - 2.0);
        let shift = Vector3::new(rng.unit(), rng.unit(), rng.unit()) * 3.0 * scale;
        let pts: Vec<Vector3<f64>> = (0..n).map(|_| rng.in_ball() * scale + shift).collect();
        assert_eq!(s.compute(&pts), Ok(Shape::Solid), "trial {trial}");
        check_kernel_facets(&s, &pts, tol_of(&pts));
        let (p, info) = in_house_hull(&pts).unwrap();
        assert_eq!(info.route, HullRoute::InHouse);
        let v = p.volume();
        let vp = parry_volume(&pts);
        assert!(
            (v - vp).abs() <= 1e-12 * vp,
            "trial {trial}: {v} vs parry {vp}"
        );
        if n <= 30 {
            let tol = tol_of(&pts);
            let b = Polytope::from_vertices_and_halfspaces(&pts, &brute_force_planes(&pts, tol))
                .unwrap();
            assert!(
                (v - b.volume()).abs() <= 1e-12 * v,
                "trial {trial}: brute force"
            );
            assert_eq!(p.facets().len(), b.facets().len(), "trial {trial}");
            assert_eq!(p.vertices().len(), b.vertices().len(), "trial {trial}");
        }
    }
}

/// Zonotopes with parallel and dependent (coplanar) generators: many coplanar, collinear and
/// coincident subset sums; the facet count is that of the exact route.
#[test]
fn zonotopes_with_parallel_and_dependent_generators() {
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    let sets: Vec<Vec<Vector3<f64>>> = vec![
        vec![x, y, z],
        vec![x, 2.0 * x, y, z],
        vec![x, -x, y, 0.5 * y, z, 3.0 * z],
        vec![x, y, x + y, z],
        vec![x, y, x + y, x - y, z, z + x],
        vec![x, y, z, x + y + z, 2.0 * (x + y + z), x - z],
        vec![
            Vector3::new(1.0, 0.2, 0.1),
            Vector3::new(2.0, 0.4, 0.2),
            Vector3::new(0.3, 1.0, 0.0),
            Vector3::new(1.3, 1.2, 0.1),
            Vector3::new(0.0, 0.1, 1.0),
            Vector3::new(-0.5, 0.3, 0.7),
            Vector3::new(-1.0, 0.6, 1.4),
        ],
    ];
    let mut s = QuickhullScratch::new();
    for (k, gens) in sets.iter().enumerate() {
        let pts = subset_sums(gens);
        assert_eq!(s.compute(&pts), Ok(Shape::Solid), "set {k}");
        check_kernel_facets(&s, &pts, tol_of(&pts));
        let (p, info) = in_house_hull(&pts).unwrap();
        assert_eq!(info.route, HullRoute::InHouse, "set {k}");
        let formula = zonotope_volume(gens);
        assert!((p.volume() - formula).abs() <= 1e-12 * formula, "set {k}");
        let exact = zonotope(gens).unwrap();
        assert_eq!(p.facets().len(), exact.facets().len(), "set {k}: facets");
        assert_eq!(
            p.vertices().len(),
            exact.vertices().len(),
            "set {k}: vertices"
        );
    }
}

/// Hexarotor cells where parry's unvalidated hull leaves subset sums up to 0.07 N outside
/// (found on the Fig 3.2 grid, β = −89.5°): the in-house hull is right.
#[test]
fn hexarotor_cells_where_parry_is_wrong() {
    for (a, b) in [(81.0f64, -89.5f64), (84.5, -89.5)] {
        let p = presets::hexarotor_table_2_1_params(a.to_radians(), b.to_radians()).unwrap();
        let gens = force_generators(&p);
        let pts = subset_sums(&gens);
        let (h, info) = in_house_hull(&pts).unwrap();
        assert_eq!(info.route, HullRoute::InHouse);
        let formula = zonotope_volume(&gens);
        assert!((h.volume() - formula).abs() <= 1e-12 * formula, "{a} {b}");
    }
}

/// Cube faces with noise of 1e−14…1e−6 (near-coplanar points at and around the tolerances):
/// the in-house hull may be rejected (the caller falls back), but an accepted hull has the
/// volume of parry's mesh. Regression: non-convex merged facets gave inverted fan triangles
/// that the mesh builder turned outward, 0.1–0.5 % too much volume that passed the
/// point-in-facet check.
#[test]
fn noisy_cube_faces_are_rejected_or_right() {
    let mut rng = Rng(11);
    let (mut accepted, mut rejected) = (0, 0);
    for trial in 0..3000 {
        let n = 20 + (rng.next() * 180.0) as usize;
        let noise = 10f64.powf(-14.0 + 8.0 * rng.next());
        let pts: Vec<Vector3<f64>> = (0..n)
            .map(|_| {
                let mut v = Vector3::new(rng.next(), rng.next(), rng.next());
                let k = (rng.next() * 3.0) as usize % 3;
                v[k] = if rng.next() < 0.5 { 0.0 } else { 1.0 } + noise * rng.unit();
                v
            })
            .collect();
        match in_house_hull(&pts) {
            Ok((p, _)) if p.is_solid() => {
                accepted += 1;
                let vp = parry_volume(&pts);
                assert!(
                    (p.volume() - vp).abs() <= 1e-8 * vp,
                    "trial {trial}: {} vs parry {vp} (noise {noise:e})",
                    p.volume()
                );
                // the full route agrees
                let (q, _) = hull(&pts).unwrap();
                assert!((q.volume() - vp).abs() <= 1e-8 * vp, "trial {trial}");
            }
            Ok(_) => {}
            Err(_) => rejected += 1,
        }
    }
    assert!(accepted > 1500, "{accepted} accepted, {rejected} rejected");
}

#[test]
fn degenerate_inputs_are_reported() {
    let mut s = QuickhullScratch::new();
    let o = Vector3::zeros();
    assert_eq!(s.compute(&[]), Ok(Shape::Flat { dim: 0 }));
    assert_eq!(s.compute(&[o]), Ok(Shape::Flat { dim: 0 }));
    assert_eq!(s.compute(&[Vector3::x(); 5]), Ok(Shape::Flat { dim: 0 }));
    let line: Vec<Vector3<f64>> = (0..7)
        .map(|k| Vector3::new(1.0, 2.0, 3.0) * k as f64)
        .collect();
    assert_eq!(s.compute(&line), Ok(Shape::Flat { dim: 1 }));
    let mut plane = cube_corners();
    plane.retain(|p| p.z == 0.0);
    plane.push(Vector3::new(0.5, 0.5, 1e-12));
    assert_eq!(s.compute(&plane), Ok(Shape::Flat { dim: 2 }));
    let mut bad = cube_corners();
    bad[3].y = f64::NAN;
    assert_eq!(s.compute(&bad), Err(QuickhullError::NonFinite { index: 3 }));
    bad[3].y = f64::INFINITY;
    assert_eq!(s.compute(&bad), Err(QuickhullError::NonFinite { index: 3 }));
    // the scratch still works afterwards
    assert_eq!(s.compute(&cube_corners()), Ok(Shape::Solid));
    assert_eq!(s.facet_count(), 6);
    // through the route: flat values, never errors
    assert_eq!(in_house_hull(&plane).unwrap().0.dim(), Some(2));
    assert_eq!(in_house_hull(&line).unwrap().0.dim(), Some(1));
    assert!(in_house_hull(&[]).unwrap().0.is_empty());
}

#[test]
fn reused_scratch_gives_the_same_hulls() {
    let mut rng = Rng(3);
    let sets: Vec<Vec<Vector3<f64>>> = [200usize, 6, 64, 9, 150]
        .iter()
        .map(|&n| (0..n).map(|_| rng.in_ball()).collect())
        .collect();
    let mut reused = QuickhullScratch::new();
    for pts in &sets {
        let mut fresh = QuickhullScratch::new();
        assert_eq!(reused.compute(pts), Ok(Shape::Solid));
        assert_eq!(fresh.compute(pts), Ok(Shape::Solid));
        assert_eq!(reused.triangles(), fresh.triangles());
        assert_eq!(reused.facet_count(), fresh.facet_count());
    }
}

#[test]
fn validation_sweep_counts_violations() {
    let pts = cube_corners();
    let mut s = QuickhullScratch::new();
    assert_eq!(s.compute(&pts), Ok(Shape::Solid));
    let planes = [(Vector3::x(), 1.0), (Vector3::x(), 0.5)];
    let many: Vec<(Vector3<f64>, f64)> = (0..9).map(|k| (Vector3::y(), k as f64 / 8.0)).collect();
    // y = 1 is outside y ≤ k/8 for k < 8, y = 0 never: 4 corners × 8 planes
    assert_eq!(s.count_violations(many, 1e-12), 32);
    assert_eq!(s.count_violations(planes, 1e-12), 4);
    assert!((s.worst_violation(planes) - 0.5).abs() < 1e-15);
    assert_eq!(s.scale(), 1.0);
}

// ---------------------------------------------------------------------------------------
// Property: in-house hull volume = exact zonotope formula; every input point in every facet
// ---------------------------------------------------------------------------------------

/// How a generator is drawn: a random vector, a multiple of an earlier generator
/// (parallel), or a combination of two earlier ones (dependent: three coplanar).
#[derive(Debug, Clone)]
enum Gen {
    Free([f64; 3]),
    Parallel(usize, f64),
    Combination(usize, usize, f64, f64),
}

fn gen_strategy() -> impl Strategy<Value = Gen> {
    let coef = prop_oneof![-2.0..2.0f64, Just(1.0), Just(-1.0), Just(0.5), Just(2.0)];
    prop_oneof![
        4 => prop::array::uniform3(-1.0..1.0f64).prop_map(Gen::Free),
        2 => (0usize..8, coef.clone()).prop_map(|(k, t)| Gen::Parallel(k, t)),
        2 => (0usize..8, 0usize..8, coef.clone(), coef)
            .prop_map(|(i, j, s, t)| Gen::Combination(i, j, s, t)),
    ]
}

/// Generators from the recipe (references wrap to earlier generators), scaled.
fn generators(recipe: &[Gen], scale: f64) -> Vec<Vector3<f64>> {
    let mut g: Vec<Vector3<f64>> = Vec::new();
    for r in recipe {
        let m = g.len();
        let v = match *r {
            Gen::Free(a) => Vector3::from(a) * scale,
            Gen::Parallel(..) | Gen::Combination(..) if m == 0 => {
                Vector3::new(0.3, -0.7, 0.2) * scale
            }
            Gen::Parallel(k, t) => g[k % m] * t,
            Gen::Combination(i, j, s, t) => g[i % m] * s + g[j % m] * t,
        };
        g.push(v);
    }
    g
}

const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/quickhull.txt"
);

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 512,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn in_house_volume_is_zonotope_formula(
        recipe in prop::collection::vec(gen_strategy(), 3..=8),
        log_scale in -2.0..3.0f64,
        shift in prop::array::uniform3(-2.0..2.0f64),
    ) {
        let scale = 10f64.powf(log_scale);
        let gens = generators(&recipe, scale);
        let shift = Vector3::from(shift) * scale;
        let pts: Vec<Vector3<f64>> = subset_sums(&gens).iter().map(|p| p + shift).collect();
        let formula = zonotope_volume(&gens);
        let (p, info) = in_house_hull(&pts)
            .map_err(|e| TestCaseError::fail(format!("in-house hull rejected: {e}")))?;
        let s = p.scale();
        let diam: f64 = gens.iter().map(|g| g.norm()).sum();
        if p.is_solid() {
            prop_assert_eq!(info.route, HullRoute::InHouse);
            // facets may sit `tolerance` off; merged points move by √3 · MERGE_RTOL · scale
            let slack = p.tolerance() + 3f64.sqrt() * MERGE_RTOL * s;
            let atol = slack * p.surface_area();
            prop_assert!(
                (p.volume() - formula).abs() <= 1e-9 * formula + atol,
                "volume {} vs formula {} (atol {:e})", p.volume(), formula, atol
            );
            for (i, x) in pts.iter().enumerate() {
                for (k, f) in p.facets().iter().enumerate() {
                    let d = f.normal.dot(x) - f.offset;
                    prop_assert!(d <= slack, "point {} outside facet {} by {:e}", i, k, d);
                }
            }
            prop_assert_eq!(p.euler_characteristic(), 2);
        } else {
            // flat at FLAT_RTOL · scale: the neglected volume is a slab that thin
            prop_assert!(
                formula <= 2.0 * FLAT_RTOL * s * diam * diam + 1e-12 * diam.powi(3),
                "flat hull but formula volume {}", formula
            );
        }
    }
}
