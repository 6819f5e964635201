//! The hull route: convex hulls, **validated**. The first attempt is an in-house Quickhull; if it
//! is rejected, parry (`try_convex_hull`) on the points, then on rotated copies, then brute force.
//!
//! parry can silently return a wrong hull on structured point sets (parallel or dependent
//! generators; `docs/dependencies.md` measured 365 wrong hulls in 20 000 such sets), and any
//! floating-point hull can be wrong near degeneracies. Every hull here is checked: each input
//! point must satisfy each facet inequality within [`crate::polytope::GEOM_RTOL`] × scale, and the
//! boundary must close up (a 2-manifold with V − E + F = 2). A hull that fails is retried:
//! in-house → parry → parry on deterministically rotated copies of the points → brute-force
//! supporting-plane enumeration (O(N⁴), N ≤ [`BRUTE_FORCE_MAX_POINTS`]), at each of the
//! [`MERGE_STEPS`]; if all fail, as a last resort (so no hull accepted before changes), the
//! in-house kernel with compensated face planes at each merge step (sliver faces next to the
//! midpoints of doubled zonotope edges, see `in_house_precise`); if that fails too, the caller
//! gets [`PolytopeError::HullFailed`] — never a silently wrong volume.
//!
//! **The in-house hull** (`src/quickhull.rs`, Barber–Dobkin–Huhdanpaa Quickhull in `f64`):
//! points closer than 1e−11 · scale to a face count as on it (coplanar and duplicate points add
//! no faces), the faces visible from a new point must be bounded by one simple cycle, and
//! coplanar triangles (vertices within 1e−10 · scale of the plane of the facet's largest
//! triangle, convex union) are merged into the true facets, with points on facet edges dropped.
//! Its working memory is kept per thread (the hull itself allocates nothing per call once warm;
//! the point merging and the returned polytope still do). The [`Polytope`] is built **directly
//! from the merged facets** (the hull's vertices re-indexed, each facet with its plane and its
//! counter-clockwise polygon; no triangle mesh is rebuilt or re-merged), and its boundary is
//! checked on that facet structure in `O(E · degree)`: facet vertices within `GEOM_RTOL · scale`
//! of their planes, every polygon counter-clockwise about its outward normal (positive area),
//! every directed edge once and its reverse once (a closed, consistently oriented 2-manifold:
//! stricter than the mesh builders' undirected test, whose re-orienting of triangles would hide
//! a fold), V − E + F = 2. Then comes the point test of every hull: every input point inside
//! every facet within `GEOM_RTOL · scale` (all points against all facet planes, a vectorised
//! sweep over the points' structure of arrays). If the direct polytope fails either check, the
//! same facets go through the builders of the parry attempt (the merged fan-triangle mesh, else
//! the exact builder from the facet planes), each result held to the same two checks. If an
//! input point was outside, the kernel runs once more with its visibility tolerance at the
//! rounding level (1e−14 · scale, `QuickhullScratch::compute_fine`: on near-flat sets with clustered
//! points the usual 1e−11 can fold a sliver face) and that hull goes through the same checks,
//! before the route moves on to parry. The kernel hulls every set this route calls 3-D (it
//! declines only a simplex too thin for its predicates): flatness is decided once, here.
//!
//! **Volumes alone** ([`hull_volume`], what the sweeps' V_F by [`crate::Method::Hull`] uses) take
//! a shorter first attempt: a triangulated boundary — a recently accepted triangulation from a
//! small per-thread cache when it fits the new points, else a fresh beneath–beyond hull — is
//! *certified* for the points (every point at most 1e−11 · scale above every face plane, the
//! mean point inside every face, the ray from it crossing the boundary once, positive volume,
//! not near-flat; `src/tri_hull.rs`) and its volume is summed over its triangles, with no
//! polytope built. Where it declines, the full route above is taken. In a sweep the previous
//! cell's triangulation usually certifies, and the volume costs ≈ 1.6 µs instead of ≈ 10.7 µs.
//!
//! Point merging ([`MERGE_STEPS`]) is greedy in x order; the candidates (points with another
//! point within the merge distance) are found by bucketing x, so it is linear for the usual
//! inputs (see `geometry::dedupe`).

use std::cell::RefCell;

use nalgebra::{Matrix3, Rotation3, Vector3};
use parry3d_f64::math::Vector3 as PVec;

use crate::error::{PolytopeError, finite};
use crate::geometry::{affine_dim, dedupe};
use crate::polytope::{FLAT_RTOL, GEOM_RTOL, Halfspace, MERGE_RTOL, Polytope};
use crate::quickhull::{QuickhullScratch, Shape};
use crate::tri_hull::{Outcome, TriHull};

/// Point-merging distances tried in turn (relative to the scale); a hull is accepted at the first
/// that validates. Merging moves the boundary by at most that distance (≤ 1e−6 relative).
pub const MERGE_STEPS: [f64; 3] = [MERGE_RTOL, 1e-7, 1e-6];

/// Validated attempts per merge step that can be rejected: in-house, parry, 3 rotated parry.
const ATTEMPTS_PER_STEP: usize = 5;

/// Largest point count for the brute-force fallback.
pub const BRUTE_FORCE_MAX_POINTS: usize = 160;

/// Which route produced a validated hull.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HullRoute {
    /// Fewer than 3 dimensions: no 3-D hull needed.
    Flat,
    /// The in-house Quickhull (see the module docs), validated: the first attempt.
    InHouse,
    /// parry on the points as given (the in-house attempt failed validation).
    Parry,
    /// parry on the `k`-th rotated copy (the first attempt failed validation).
    ParryRotated(usize),
    /// parry's triangle mesh used directly as facets (its planes were too close to merge).
    ParryMesh,
    /// Brute-force supporting planes.
    BruteForce,
    /// The in-house Quickhull with compensated face planes, validated: the last resort, only
    /// where every route above was rejected at every merge step (see [`hull`]).
    InHousePrecise,
    /// The triangulated in-house kernel of [`hull_volume`] (volume only, no facets), validated.
    Triangulated,
}

/// Diagnostics of [`hull`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullInfo {
    /// Route that produced the returned polytope.
    pub route: HullRoute,
    /// Number of attempts (in-house, parry, rotated parry; over all merge steps; the last
    /// resort's passes) rejected by validation.
    pub rejected: usize,
    /// Largest violation (distance outside) of a rejected attempt, 0 if none (an attempt
    /// rejected before any point test, e.g. an inconsistent mesh, counts in `rejected` only;
    /// parry failing outright records +∞).
    pub worst_rejected_violation: f64,
    /// Point-merging distance (relative to scale) of the accepted attempt.
    pub merge_rtol: f64,
}

fn rotations() -> [Matrix3<f64>; 3] {
    [
        *Rotation3::from_euler_angles(0.3, 0.7, 1.1).matrix(),
        *Rotation3::from_euler_angles(1.9, 0.2, 2.6).matrix(),
        *Rotation3::from_euler_angles(0.61, 2.3, 0.37).matrix(),
    ]
}

/// A validated parry hull: triangle planes, hull vertices and triangles.
type ParryHull = (Vec<Halfspace>, Vec<Vector3<f64>>, Vec<[usize; 3]>);

/// Runs parry on `points` and returns the hull if every point is inside it, else the violation.
fn parry_attempt(points: &[Vector3<f64>], tol: f64) -> Result<ParryHull, f64> {
    let pv: Vec<PVec> = points.iter().map(|p| PVec::new(p.x, p.y, p.z)).collect();
    let Ok((hv, tris)) = parry3d_f64::transformation::try_convex_hull(&pv) else {
        return Err(f64::INFINITY);
    };
    let hv: Vec<Vector3<f64>> = hv.iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect();
    if hv.is_empty() || tris.is_empty() {
        return Err(f64::INFINITY);
    }
    let c = hv.iter().sum::<Vector3<f64>>() / hv.len() as f64;
    let mut planes = Vec::with_capacity(tris.len());
    let mut tri_idx = Vec::with_capacity(tris.len());
    for t in &tris {
        let idx = [t[0] as usize, t[1] as usize, t[2] as usize];
        if idx.iter().any(|&i| i >= hv.len()) {
            return Err(f64::INFINITY);
        }
        tri_idx.push(idx);
        let (a, b, cc) = (hv[idx[0]], hv[idx[1]], hv[idx[2]]);
        let n = (b - a).cross(&(cc - a));
        let norm = n.norm();
        if norm <= 0.0 || !norm.is_finite() {
            continue; // sliver triangle: its plane is carried by neighbours
        }
        let mut n = n / norm;
        let mut off = n.dot(&a);
        if n.dot(&c) > off {
            n = -n;
            off = -off;
        }
        planes.push(Halfspace::unit(n, off));
    }
    let mut worst: f64 = 0.0;
    for h in &planes {
        for p in points {
            worst = worst.max(h.signed_distance(p));
        }
    }
    if worst > tol {
        Err(worst)
    } else {
        Ok((planes, hv, tri_idx))
    }
}

pub(crate) fn brute_force_planes(points: &[Vector3<f64>], tol: f64) -> Vec<Halfspace> {
    let n = points.len();
    let mut planes = Vec::new();
    for i in 0..n {
        for j in (i + 1)..n {
            for k in (j + 1)..n {
                let nrm = (points[j] - points[i]).cross(&(points[k] - points[i]));
                let len = nrm.norm();
                if len <= tol * tol.max(1e-300).sqrt() || len == 0.0 {
                    continue;
                }
                let nrm = nrm / len;
                let off = nrm.dot(&points[i]);
                let (mut above, mut below) = (false, false);
                for p in points {
                    let d = nrm.dot(p) - off;
                    above |= d > tol;
                    below |= d < -tol;
                    if above && below {
                        break;
                    }
                }
                if !above {
                    planes.push(Halfspace::unit(nrm, off));
                } else if !below {
                    planes.push(Halfspace::unit(-nrm, -off));
                }
            }
        }
    }
    planes
}

/// Working memory of the hull route: the in-house Quickhull's buffers and the triangulated
/// volume kernel's buffers (no cache of earlier hulls: results depend on the points alone, never
/// on what a scratch was used for before).
///
/// [`hull`], [`hull_volume`] and [`in_house_hull`] use one per thread; [`hull_with`],
/// [`hull_volume_with`] and [`in_house_hull_with`] take one from the caller (to own the memory,
/// e.g. one per worker of a pool that is not rayon's, or to keep it out of thread-local storage).
/// The two give the same bits.
#[derive(Debug, Clone)]
pub struct HullScratch {
    /// The in-house Quickhull's working memory.
    quickhull: QuickhullScratch,
    /// The triangulated volume kernel's buffers (used without its cache).
    tri: TriHull,
}

impl HullScratch {
    /// Empty working memory (it grows to the largest point set hulled, then allocates nothing
    /// per call in the kernels).
    pub fn new() -> Self {
        Self {
            quickhull: QuickhullScratch::new(),
            tri: TriHull::new(),
        }
    }
}

impl Default for HullScratch {
    fn default() -> Self {
        Self::new()
    }
}

thread_local! {
    /// Per-thread working memory of [`hull`], [`hull_volume`] and [`in_house_hull`].
    static SCRATCH: RefCell<HullScratch> = RefCell::new(HullScratch::new());
}

/// Runs `f` on this thread's [`HullScratch`] (a fresh one if it is in use, which nothing in the
/// route does: the thread-local entries never re-enter).
fn with_thread_scratch<T>(f: impl FnOnce(&mut HullScratch) -> T) -> T {
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut s) => f(&mut s),
        // not reachable (nothing below re-enters the hull route), but never panic for it
        Err(_) => f(&mut HullScratch::new()),
    })
}

/// A solid's facet planes as `(unit normal, offset)`.
fn planes_of(p: &Polytope) -> impl Iterator<Item = (Vector3<f64>, f64)> + '_ {
    p.halfspaces().map(|h| (*h.normal(), h.offset()))
}

/// Keeps the smallest violation seen over the rejected builders (the best attempt's).
fn record(worst: &mut Option<f64>, w: f64) {
    *worst = Some(worst.map_or(w, |x| x.min(w)));
}

/// The in-house attempt: the plain kernel first; if its hull leaves an input point outside (the
/// point test, not a topology failure), once more with the kernel's visibility tolerance at the
/// rounding level ([`QuickhullScratch::compute_fine`]: sliver faces next to nearly coplanar points
/// fold without it), each result validated in full.
fn in_house_with(
    s: &mut QuickhullScratch,
    pts: &[Vector3<f64>],
    scale: f64,
    tol: f64,
) -> Result<Polytope, Option<f64>> {
    in_house_passes(s, pts, scale, tol, false)
}

/// The last resort of [`hull`], tried only where every other attempt at every merge step was
/// rejected (so no hull accepted before changes): [`in_house_with`] with every face plane of
/// the kernel from a compensated cross product ([`QuickhullScratch::compute_precise`]),
/// validated in full as every in-house hull.
///
/// Why: two nearly parallel generators of a zonotope (two rotors whose thrust directions differ
/// by ~1e−9 rad: opposite rotors at a dihedral β ≈ 0, or a pair made so by overrides) put the
/// midpoint of each doubled edge `a + g`, between `a` and `a + g + g′` (g ≈ g′), ~1e−10 · scale
/// off the segment of its ends: far inside the validation tolerance but farther than the
/// kernel's ε and edge-point tolerance, so it is a hull vertex, with a sliver triangle
/// (height h ~1e−10 · scale, length L ~ scale/2) between the two facets of that edge. The
/// plain plane of that sliver, a cross product of two nearly antiparallel edges, is off by
/// ~1e−16 · L/h: its own vertices lie up to 4 × the validation tolerance off it, so the
/// boundary check rejects the hull (and parry, its rotations and brute force fail on the same
/// slivers). The compensated product gives the sliver its plane to the rounding level.
fn in_house_precise(
    s: &mut QuickhullScratch,
    pts: &[Vector3<f64>],
    scale: f64,
    tol: f64,
) -> Result<Polytope, Option<f64>> {
    in_house_passes(s, pts, scale, tol, true)
}

/// [`in_house_with`] (`precise`: [`in_house_precise`]): the plain pass, then the fine one if
/// an input point was outside.
fn in_house_passes(
    s: &mut QuickhullScratch,
    pts: &[Vector3<f64>],
    scale: f64,
    tol: f64,
    precise: bool,
) -> Result<Polytope, Option<f64>> {
    match in_house_pass(s, pts, scale, tol, precise, false) {
        Err(Some(first)) if first > tol => in_house_pass(s, pts, scale, tol, precise, true)
            .map_err(|w| Some(w.map_or(first, |w| w.min(first)))),
        r => r,
    }
}

/// One pass of [`in_house_passes`]: the kernel (`fine`: [`QuickhullScratch::compute_fine`]'s ε;
/// `precise`: [`QuickhullScratch::compute_precise`]'s planes), then the builders.
fn in_house_pass(
    s: &mut QuickhullScratch,
    pts: &[Vector3<f64>],
    scale: f64,
    tol: f64,
    precise: bool,
    fine: bool,
) -> Result<Polytope, Option<f64>> {
    let shape = match (precise, fine) {
        (false, false) => s.compute(pts),
        (false, true) => s.compute_fine(pts),
        (true, fine) => s.compute_precise(pts, fine),
    };
    match shape {
        Ok(Shape::Solid) => {}
        // (the route has decided that the points are 3-D; the kernel only declines a simplex
        // too thin for its predicates)
        Ok(Shape::Flat { .. }) | Err(_) => return Err(None),
    }
    let mut worst = None;
    // First the polytope straight from the kernel's facet polygons and planes: its boundary
    // (facet vertices on their planes, counter-clockwise polygons, every directed edge once and
    // its reverse once, V − E + F = 2) is checked when it is built; then every input point
    // against every facet.
    if let Ok(p) = s.polytope(scale) {
        if s.count_violations(planes_of(&p), tol) == 0 {
            return Ok(p);
        }
        record(&mut worst, s.worst_violation(planes_of(&p)));
    }
    // Else the builders of the parry route, in the same order: the merged mesh (closed
    // 2-manifold, V − E + F = 2, every facet vertex on its plane), else the exact builder from
    // the facet planes (if every point is inside them). The result must pass the same two
    // checks: every input point inside every facet, and the oriented boundary (stricter than
    // the parry route: the mesh builders re-orient triangles outward, which would hide a fold).
    let accept = |s: &mut QuickhullScratch, p: Polytope, worst: &mut Option<f64>| {
        if s.count_violations(planes_of(&p), tol) > 0 {
            record(worst, s.worst_violation(planes_of(&p)));
            return None;
        }
        s.oriented_surface(&p).then_some(p)
    };
    if let Ok(p) = Polytope::from_triangles_merged(pts, s.triangles(), scale)
        && let Some(p) = accept(s, p, &mut worst)
    {
        return Ok(p);
    }
    let facets = (0..s.facet_count()).map(|k| {
        let (n, b, _) = s.facet(k);
        (n, b)
    });
    if s.count_violations(facets.clone(), tol) == 0 {
        let halfspaces: Vec<Halfspace> = facets.map(|(n, b)| Halfspace::unit(n, b)).collect();
        if let Ok(p) = Polytope::from_vertices_and_halfspaces(pts, &halfspaces)
            && let Some(p) = accept(s, p, &mut worst)
        {
            return Ok(p);
        }
    } else {
        record(&mut worst, s.worst_violation(facets));
    }
    Err(worst)
}

/// The in-house route alone: the points merged at [`MERGE_RTOL`], the flat handling, then the
/// validated in-house hull, **without** the parry and brute-force fallbacks of [`hull`] (for
/// benchmarks and diagnostics; use [`hull`] for results).
///
/// # Errors
/// [`PolytopeError::NonFinite`] for non-finite coordinates; [`PolytopeError::HullFailed`] if the
/// in-house hull is rejected by validation (`max_violation` +∞ when rejected before the point
/// test).
pub fn in_house_hull(points: &[Vector3<f64>]) -> Result<(Polytope, HullInfo), PolytopeError> {
    with_thread_scratch(|s| in_house_hull_with(s, points))
}

/// [`in_house_hull`] with caller-owned working memory (same bits).
///
/// # Errors
/// As [`in_house_hull`].
pub fn in_house_hull_with(
    scratch: &mut HullScratch,
    points: &[Vector3<f64>],
) -> Result<(Polytope, HullInfo), PolytopeError> {
    for p in points {
        for v in p.iter() {
            finite("point", *v)?;
        }
    }
    let (pts, scale, dim) = prepare(points, MERGE_RTOL);
    let mut info = HullInfo {
        route: HullRoute::Flat,
        rejected: 0,
        worst_rejected_violation: 0.0,
        merge_rtol: MERGE_RTOL,
    };
    if dim < 3 {
        return Ok((Polytope::flat(&pts, scale), info));
    }
    match in_house_with(&mut scratch.quickhull, &pts, scale, GEOM_RTOL * scale) {
        Ok(p) => {
            info.route = HullRoute::InHouse;
            Ok((p, info))
        }
        Err(v) => Err(PolytopeError::HullFailed {
            max_violation: v.unwrap_or(f64::INFINITY),
            n_points: pts.len(),
        }),
    }
}

/// Scale (largest coordinate magnitude), the points merged at `merge_rtol · scale`, and their
/// affine dimension at [`FLAT_RTOL`] · scale.
fn prepare(points: &[Vector3<f64>], merge_rtol: f64) -> (Vec<Vector3<f64>>, f64, usize) {
    let mut scale: f64 = f64::MIN_POSITIVE;
    for p in points {
        scale = scale.max(p.amax());
    }
    // Near-coincident points (closer than MERGE_RTOL · scale) come from nearly degenerate
    // vertices of box slices; kept apart they create micro-edges whose tolerance-based facet
    // detection is inconsistent. Merging moves the hull by at most that distance.
    let pts = dedupe(points, merge_rtol * scale);
    let (dim, _) = affine_dim(&pts, FLAT_RTOL * scale);
    (pts, scale, dim)
}

/// Validated convex hull of `points`.
///
/// # Errors
/// [`PolytopeError::NonFinite`] for non-finite coordinates; [`PolytopeError::HullFailed`] if
/// no route produced a valid hull.
pub fn hull(points: &[Vector3<f64>]) -> Result<(Polytope, HullInfo), PolytopeError> {
    with_thread_scratch(|s| hull_with(s, points))
}

/// [`hull`] with caller-owned working memory instead of the per-thread one (same bits).
///
/// # Errors
/// As [`hull`].
pub fn hull_with(
    scratch: &mut HullScratch,
    points: &[Vector3<f64>],
) -> Result<(Polytope, HullInfo), PolytopeError> {
    hull_quickhull_with(&mut scratch.quickhull, points)
}

/// The route of [`hull`] on the Quickhull's working memory alone.
fn hull_quickhull_with(
    s: &mut QuickhullScratch,
    points: &[Vector3<f64>],
) -> Result<(Polytope, HullInfo), PolytopeError> {
    for p in points {
        for v in p.iter() {
            finite("point", *v)?;
        }
    }
    // Escalating merge distances: nearly coincident points are the usual cause of failure.
    let mut last = None;
    let mut rejected = 0;
    for merge in MERGE_STEPS {
        match hull_attempt(s, points, merge) {
            Ok((p, mut info)) => {
                info.rejected += rejected;
                return Ok((p, info));
            }
            Err(e) => {
                rejected += ATTEMPTS_PER_STEP;
                last = Some(e);
            }
        }
    }
    // Last resort, only where every attempt above was rejected at every merge step (so no hull
    // accepted above changes): the in-house kernel with compensated face planes, validated in
    // full (see `in_house_precise`).
    for merge in MERGE_STEPS {
        let (pts, scale, dim) = prepare(points, merge);
        if dim < 3 {
            continue; // (not reached: a flat set was taken by the attempt at this step)
        }
        match in_house_precise(s, &pts, scale, GEOM_RTOL * scale) {
            Ok(p) => {
                let info = HullInfo {
                    route: HullRoute::InHousePrecise,
                    rejected,
                    worst_rejected_violation: match last {
                        Some(PolytopeError::HullFailed { max_violation, .. }) => max_violation,
                        _ => 0.0,
                    },
                    merge_rtol: merge,
                };
                return Ok((p, info));
            }
            Err(_) => rejected += 1,
        }
    }
    Err(last.unwrap_or(PolytopeError::HullFailed {
        max_violation: f64::INFINITY,
        n_points: points.len(),
    }))
}

fn hull_attempt(
    s: &mut QuickhullScratch,
    points: &[Vector3<f64>],
    merge_rtol: f64,
) -> Result<(Polytope, HullInfo), PolytopeError> {
    let (pts, scale, dim) = prepare(points, merge_rtol);
    let tol = GEOM_RTOL * scale;
    let mut info = HullInfo {
        route: HullRoute::Flat,
        rejected: 0,
        worst_rejected_violation: 0.0,
        merge_rtol,
    };
    if dim < 3 {
        return Ok((Polytope::flat(&pts, scale), info));
    }
    match in_house_with(s, &pts, scale, tol) {
        Ok(p) => {
            info.route = HullRoute::InHouse;
            return Ok((p, info));
        }
        Err(v) => {
            info.rejected += 1;
            if let Some(v) = v {
                info.worst_rejected_violation = info.worst_rejected_violation.max(v);
            }
        }
    }
    let try_planes = |planes: Vec<Halfspace>| Polytope::from_vertices_and_halfspaces(&pts, &planes);
    match parry_attempt(&pts, tol) {
        Ok((planes, hv, tris)) => {
            // fast path: merge parry's coplanar triangles (every input point is already known to
            // be inside every triangle plane)
            if let Ok(p) = Polytope::from_triangles_merged(&hv, &tris, scale) {
                info.route = HullRoute::Parry;
                return Ok((p, info));
            }
            if let Ok(p) = try_planes(planes) {
                info.route = HullRoute::Parry;
                return Ok((p, info));
            }
            // parry's mesh contains every point but its planes are too close to each other for
            // the tolerance-based facet merge: use its triangles as facets directly.
            if let Ok(p) = Polytope::from_triangles(&hv, &tris, scale) {
                info.route = HullRoute::ParryMesh;
                return Ok((p, info));
            }
            info.rejected += 1;
        }
        Err(v) => {
            info.rejected += 1;
            info.worst_rejected_violation = info.worst_rejected_violation.max(v);
        }
    }
    for (k, r) in rotations().iter().enumerate() {
        let rp: Vec<Vector3<f64>> = pts.iter().map(|p| r * p).collect();
        match parry_attempt(&rp, tol) {
            Ok((planes, hv, tris)) => {
                let rt = r.transpose();
                let back: Vec<Halfspace> = planes
                    .iter()
                    .map(|h| Halfspace::unit(rt * h.normal(), h.offset()))
                    .collect();
                if let Ok(p) = try_planes(back) {
                    info.route = HullRoute::ParryRotated(k);
                    return Ok((p, info));
                }
                let hv_back: Vec<Vector3<f64>> = hv.iter().map(|p| rt * p).collect();
                if let Ok(p) = Polytope::from_triangles(&hv_back, &tris, scale) {
                    info.route = HullRoute::ParryMesh;
                    return Ok((p, info));
                }
                info.rejected += 1;
            }
            Err(v) => {
                info.rejected += 1;
                info.worst_rejected_violation = info.worst_rejected_violation.max(v);
            }
        }
    }
    if pts.len() <= BRUTE_FORCE_MAX_POINTS {
        let planes = brute_force_planes(&pts, tol);
        if let Ok(p) = try_planes(planes) {
            info.route = HullRoute::BruteForce;
            return Ok((p, info));
        }
    }
    Err(PolytopeError::HullFailed {
        max_violation: info.worst_rejected_violation,
        n_points: pts.len(),
    })
}

/// Volume of the validated convex hull of `points` (units of the coordinates, cubed), without
/// building the polytope: a triangulated boundary is built and **certified** for the points
/// (every input point at most 1e−11 · scale above every face plane, the mean point inside every
/// face, the boundary covering the directions from it exactly once, positive volume, not
/// near-flat; see the module docs), and the full route of [`hull`] (with all its fallbacks) is
/// taken where that kernel declines — flat and near-flat sets always take the full route, so
/// the flat handling (volume 0 below [`crate::polytope::FLAT_RTOL`] · scale, after merging
/// points at [`MERGE_RTOL`] · scale) is the same as [`hull`]'s. The volume agrees with
/// `hull(points)?.0.volume()` to the kernels' tolerances (points within ~1e−11 · scale of the
/// boundary, merged points within [`MERGE_RTOL`] · scale), and depends on `points` alone. For
/// many similar point sets (a sweep), [`VolumeCache::volume`] reuses triangulations.
///
/// `info.route` is [`HullRoute::Triangulated`] when the first kernel's hull was accepted; when it
/// was built and rejected, `info.rejected` counts it.
///
/// # Errors
/// [`PolytopeError::NonFinite`] for non-finite coordinates; [`PolytopeError::HullFailed`] as
/// [`hull`].
pub fn hull_volume(points: &[Vector3<f64>]) -> Result<(f64, HullInfo), PolytopeError> {
    with_thread_scratch(|s| hull_volume_with(s, points))
}

/// [`hull_volume`] with caller-owned working memory instead of the per-thread one (same bits;
/// the triangulated kernel's buffers only, as [`hull_volume`]: no cache of earlier hulls).
///
/// # Errors
/// As [`hull_volume`].
pub fn hull_volume_with(
    scratch: &mut HullScratch,
    points: &[Vector3<f64>],
) -> Result<(f64, HullInfo), PolytopeError> {
    let outcome = scratch.tri.volume(points, false);
    finish_volume(points, outcome, || {
        hull_quickhull_with(&mut scratch.quickhull, points)
    })
}

/// [`hull_volume`] for a sequence of similar point sets (the cells of a sweep): the last few
/// accepted triangulations are kept and tried first, each **certified from scratch** for the
/// new points exactly as a freshly built one (a triangulation that does not fit is rejected,
/// never trusted), so a volume costs ≈ 1.6 µs instead of ≈ 10–12 µs when the hull's combinatorics
/// did not change (a hexarotor's 64 subset sums; `cargo bench -p tiltlab-polytope --bench
/// polytope -- hull_zonotope`).
///
/// Which earlier triangulation is reused can change the result at the rounding level (a
/// coplanar quadrilateral split along the other diagonal; a point within 1e−11 · scale of the
/// boundary counted as a vertex or not): for results that depend on the input alone, use one
/// cache per fixed unit of work, as [`crate::sweep::sweep_blocks`] does (one per block of
/// cells, so sweeps are the same bits at any thread count).
#[derive(Debug, Default, Clone)]
pub struct VolumeCache {
    tri: TriHull,
}

impl VolumeCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The validated hull volume of `points`, as [`hull_volume`], trying the cached
    /// triangulations first.
    ///
    /// # Errors
    /// As [`hull_volume`].
    pub fn volume(&mut self, points: &[Vector3<f64>]) -> Result<(f64, HullInfo), PolytopeError> {
        let outcome = self.tri.volume(points, true);
        finish_volume(points, outcome, || hull(points))
    }
}

/// The kernel's outcome as a result: its volume, or the flat decision, or the full route.
/// `full_route` is [`hull`] of `points` (on the caller's working memory).
fn finish_volume(
    points: &[Vector3<f64>],
    outcome: Outcome,
    full_route: impl FnOnce() -> Result<(Polytope, HullInfo), PolytopeError>,
) -> Result<(f64, HullInfo), PolytopeError> {
    let rejected = match outcome {
        Outcome::Volume(v) => {
            return Ok((
                v,
                HullInfo {
                    route: HullRoute::Triangulated,
                    rejected: 0,
                    worst_rejected_violation: 0.0,
                    merge_rtol: 0.0,
                },
            ));
        }
        Outcome::Declined { checked } => usize::from(checked),
        Outcome::NonFinite => {
            for p in points {
                for v in p.iter() {
                    finite("point", *v)?;
                }
            }
            0
        }
    };
    if rejected == 0 {
        // declined untried (flat or near-flat, or a size the kernel does not take): the flat
        // decision of `hull`'s first attempt, without building the flat polytope
        let (_, _, dim) = prepare(points, MERGE_STEPS[0]);
        if dim < 3 {
            let info = HullInfo {
                route: HullRoute::Flat,
                rejected: 0,
                worst_rejected_violation: 0.0,
                merge_rtol: MERGE_STEPS[0],
            };
            return Ok((0.0, info));
        }
    }
    let (p, mut info) = full_route()?;
    info.rejected += rejected;
    Ok((p.volume(), info))
}

/// The constructions of [`Polytope`] that need the validated hull (the type and its builders
/// know no hull: the hull route depends on them, never the reverse).
impl Polytope {
    /// Validated convex hull of arbitrary points (the hull route, see [`hull`]).
    ///
    /// # Errors
    /// As [`hull`].
    pub fn from_points(points: &[Vector3<f64>]) -> Result<Polytope, PolytopeError> {
        hull(points).map(|(p, _)| p)
    }

    /// Intersection with the half-space `{x : n·x ≤ b}` (exact: kept vertices plus edge
    /// crossings, with the half-space added to the H-representation). May be empty or flat.
    /// Where the exact builder declines (tolerance trouble with nearly degenerate pieces), the
    /// validated hull of the same points ([`hull`]), which is the same set.
    ///
    /// # Errors
    /// Only [`PolytopeError::Inconsistent`] on an internal inconsistency, which would be a bug,
    /// or [`PolytopeError::HullFailed`] from the fallback.
    pub fn clip(&self, h: &Halfspace) -> Result<Polytope, PolytopeError> {
        match self.clip_exact(h) {
            Ok(p) => Ok(p),
            Err(points) => hull(&points).map(|(p, _)| p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_cube_corners_plus_interior() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(Vector3::new(
                (i & 1) as f64,
                ((i >> 1) & 1) as f64,
                ((i >> 2) & 1) as f64,
            ));
        }
        pts.push(Vector3::new(0.5, 0.5, 0.5));
        pts.push(Vector3::new(0.5, 0.5, 1.0)); // on a face
        let (p, info) = hull(&pts).expect("hull");
        assert_ne!(info.route, HullRoute::Flat);
        assert_eq!(p.vertices().len(), 8);
        assert_eq!(p.facets().len(), 6);
        assert!((p.volume() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn brute_force_matches_parry() {
        let pts: Vec<Vector3<f64>> = (0..30)
            .map(|k| {
                let t = k as f64;
                Vector3::new(
                    (t * 1.3).sin(),
                    (t * 2.1).cos(),
                    (t * 0.7).sin() * (t * 0.3).cos(),
                )
            })
            .collect();
        let (a, _) = hull(&pts).expect("parry");
        let b = Polytope::from_vertices_and_halfspaces(&pts, &brute_force_planes(&pts, 1e-12))
            .expect("brute");
        assert!((a.volume() - b.volume()).abs() < 1e-12 * a.volume());
    }

    /// The caller-owned entries give the same bits as the thread-local ones, with a fresh
    /// scratch and with one reused across differently sized sets.
    #[test]
    fn scratch_entries_match_thread_local_ones() {
        let mut reused = HullScratch::new();
        for n in [4usize, 30, 9, 64, 12] {
            let pts: Vec<Vector3<f64>> = (0..n)
                .map(|k| {
                    let t = k as f64 + 0.5 * n as f64;
                    Vector3::new((t * 1.3).sin(), (t * 2.1).cos(), (t * 0.7).sin() * t.cos())
                })
                .collect();
            let (a, ia) = hull(&pts).expect("hull");
            for s in [&mut HullScratch::new(), &mut reused] {
                let (b, ib) = hull_with(s, &pts).expect("hull_with");
                assert_eq!((&a, ia), (&b, ib));
                let (va, via) = hull_volume(&pts).expect("volume");
                let (vb, vib) = hull_volume_with(s, &pts).expect("volume_with");
                assert_eq!((va.to_bits(), via), (vb.to_bits(), vib));
                let (c, ic) = in_house_hull(&pts).expect("in-house");
                let (d, id) = in_house_hull_with(s, &pts).expect("in-house with");
                assert_eq!((&c, ic), (&d, id));
            }
        }
    }

    /// The clip's exact part and its hull fallback (in this module) agree with the plain
    /// arithmetic of a unit cube cut by `x + y + z ≤ 1.2`.
    #[test]
    fn clip_and_complement_sum_to_total() {
        let c = crate::polytope::tests::cube(1.0);
        let h = Halfspace::new(Vector3::new(1.0, 1.0, 1.0), 1.2).expect("valid");
        let a = c.clip(&h).expect("clip");
        let b = c.clip(&h.complement()).expect("clip");
        assert!((a.volume() + b.volume() - 1.0).abs() < 1e-12);
        // x+y+z ≥ 1.2 in the unit cube: 1 − IrwinHall₃(1.2) with F(s) = (−2s³+9s²−9s+3)/6.
        let s: f64 = 1.2;
        let cdf = (-2.0 * s.powi(3) + 9.0 * s * s - 9.0 * s + 3.0) / 6.0;
        assert!((b.volume() - (1.0 - cdf)).abs() < 1e-12);
    }

    #[test]
    fn degenerate_inputs_are_values_or_errors() {
        assert!(hull(&[]).expect("empty ok").0.is_empty());
        let flat = [Vector3::zeros(), Vector3::x(), Vector3::y()];
        assert_eq!(hull(&flat).expect("flat").0.dim(), Some(2));
        assert!(matches!(
            hull(&[Vector3::new(f64::NAN, 0.0, 0.0)]),
            Err(PolytopeError::NonFinite { .. })
        ));
    }
}
