//! A convex polytope in ℝ³ held in both representations: vertices and facets (outward unit
//! normal n, offset b, the facet's vertices in counter-clockwise order seen from outside), so
//! that `P = conv(vertices) = {x : n_f·x ≤ b_f ∀f}`.
//!
//! Lower-dimensional polytopes (empty, a point, a segment, a flat polygon) are values of the same
//! type with [`Polytope::dim`] < 3 and volume 0 — a rank-deficient platform is data, not a crash.
//!
//! Construction routes:
//! - [`Polytope::from_vertices_and_halfspaces`]: the *exact* route for polytopes whose
//!   H-representation is known in closed form (zonotopes, box slices); the builder keeps the
//!   points that are vertices (active normals of rank 3) and the half-spaces that are facets
//!   (≥ 3 non-collinear active vertices), and checks the boundary (V − E + F = 2, each edge in
//!   exactly two facets);
//! - [`Polytope::from_points`]: the *hull* route (an in-house Quickhull first, parry and brute
//!   force as fallbacks), validated (every input point must satisfy every facet within
//!   tolerance; the in-house polytope is built directly from its oriented facet polygons and
//!   its boundary checked for a consistently oriented closed 2-manifold with V − E + F = 2), see
//!   [`crate::hull`].
//!
//! Volume by the divergence theorem, `V = ⅓ Σ_f A_f n_f·(x_f − c)`.

use nalgebra::{Matrix3, Vector2, Vector3};

use crate::error::{PolytopeError, finite};

/// Relative tolerance of geometric predicates (on-plane, inside), multiplied by the polytope's
/// scale (largest vertex norm, at least its diameter). Inputs are products of O(1) trigonometric
/// terms and ~10² N magnitudes, with rounding ~1e−14 relative: 1e−9 leaves 5 orders of margin.
pub const GEOM_RTOL: f64 = 1e-9;

/// Relative thickness below which a point set counts as flat (lower-dimensional): a polytope
/// whose extent across some plane is under `FLAT_RTOL · scale` is stored as a polygon (or
/// segment) with volume 0. The volume so neglected is below `FLAT_RTOL · scale³`. Without this,
/// needle- or pancake-shaped polytopes of near-singular platforms (α ≈ 0, β ≈ ±90°) have facet
/// normals too ill-conditioned to intersect reliably.
pub const FLAT_RTOL: f64 = 1e-7;

/// Relative distance below which the hull route merges input points (see [`crate::hull`]).
pub const MERGE_RTOL: f64 = 1e-8;

/// An oriented plane `{x : n·x = b}` with unit normal; as a half-space it is `{x : n·x ≤ b}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Halfspace {
    normal: Vector3<f64>,
    offset: f64,
}

impl Halfspace {
    /// Half-space `{x : a·x ≤ c}`; the normal is normalised (offset scaled accordingly).
    ///
    /// # Errors
    /// [`PolytopeError::NonFinite`] or [`PolytopeError::ZeroNormal`].
    pub fn new(normal: Vector3<f64>, offset: f64) -> Result<Self, PolytopeError> {
        for v in normal.iter() {
            finite("normal", *v)?;
        }
        finite("offset", offset)?;
        let norm = normal.norm();
        if norm <= f64::MIN_POSITIVE || !norm.is_finite() {
            return Err(PolytopeError::ZeroNormal { norm });
        }
        Ok(Halfspace {
            normal: normal / norm,
            offset: offset / norm,
        })
    }

    /// Unchecked constructor for internal use with an already unit normal.
    pub(crate) fn unit(normal: Vector3<f64>, offset: f64) -> Self {
        Halfspace { normal, offset }
    }

    /// The hover half-space `{f : f_z ≥ weight}` (§2.6), as `−f_z ≤ −weight`.
    ///
    /// # Errors
    /// [`PolytopeError::NonFinite`] for a non-finite weight.
    pub fn above(weight: f64) -> Result<Self, PolytopeError> {
        Halfspace::new(Vector3::new(0.0, 0.0, -1.0), -weight)
    }

    /// Unit normal n.
    pub fn normal(&self) -> &Vector3<f64> {
        &self.normal
    }
    /// Offset b.
    pub fn offset(&self) -> f64 {
        self.offset
    }
    /// Signed distance `n·x − b` (> 0 outside).
    pub fn signed_distance(&self, x: &Vector3<f64>) -> f64 {
        self.normal.dot(x) - self.offset
    }
    /// The complementary half-space `{x : n·x ≥ b}`.
    pub fn complement(&self) -> Self {
        Halfspace {
            normal: -self.normal,
            offset: -self.offset,
        }
    }
}

/// A facet: outward unit normal, offset, vertex indices counter-clockwise seen from outside.
#[derive(Debug, Clone, PartialEq)]
pub struct Facet {
    /// Outward unit normal.
    pub normal: Vector3<f64>,
    /// Offset b: the facet lies in `n·x = b`.
    pub offset: f64,
    /// Indices into [`Polytope::vertices`], counter-clockwise seen from outside.
    pub vertices: Vec<usize>,
    /// A sliver triangle of a mesh-route hull: part of the boundary (topology, zero area) but
    /// without a reliable plane, so never used as a half-space.
    pub sliver: bool,
}

/// Smallest singular value σ_min(N) of the k × 3 matrix N of the unit normals active at a point
/// (within `GEOM_RTOL · scale`) for it to count as a vertex, per √(k/3) (redundant supporting
/// planes — up to 200 at one point — raise σ_min as √k).
///
/// Geometry: the active planes pin the point down to `tol / σ_min` along their weakest
/// direction, so a threshold c · `GEOM_RTOL` accepts points pinned to within scale/c. A solid of
/// relative thickness w has vertices with σ_min ≈ 0.3–0.6 · w (measured on a pancake: rim
/// vertices of a hexagonal bipyramid 1.6e−7 · scale thick have σ_min ≈ 9e−8), so c = 10 keeps
/// every vertex of every solid thicker than [`FLAT_RTOL`] · scale (5 × margin at w = FLAT_RTOL);
/// a point on an edge (rank-2 active set) has σ_min at the rounding level, ~ε√k. σ_min is
/// computed from a Givens QR of N (no Gram matrix NᵀN, whose eigenvalues carry an absolute
/// error ~kε ≈ σ_tol² and would blur the decision).
///
/// (Before, the test was λ_min(Σ n nᵀ) > 1e−14, i.e. σ_min > 1e−7 ≈ FLAT_RTOL: the rim
/// vertices of pancakes 1–2 × FLAT_RTOL thick were dropped and every hull route failed —
/// `HullFailed` for F_B of α = 0, β = π/2 − 1.5e−8.)
const VERTEX_SV_TOL: f64 = 10.0 * GEOM_RTOL;

/// σ_min of the matrix whose rows are `rows` (3 columns), by a row-wise Givens QR (R upper
/// triangular 3 × 3, then its SVD); 0 for fewer than 3 rows.
fn min_singular_value(rows: impl Iterator<Item = Vector3<f64>>) -> f64 {
    let mut r = Matrix3::<f64>::zeros();
    let mut k = 0usize;
    for n in rows {
        let mut x = n;
        for j in 0..3 {
            let h = r[(j, j)].hypot(x[j]);
            if h == 0.0 {
                continue;
            }
            let (c, s) = (r[(j, j)] / h, x[j] / h);
            for l in j..3 {
                let (a, b) = (r[(j, l)], x[l]);
                r[(j, l)] = c * a + s * b;
                x[l] = c * b - s * a;
            }
        }
        k += 1;
    }
    if k < 3 {
        return 0.0;
    }
    r.svd(false, false).singular_values.min()
}

/// Reusable buffers of [`Polytope::check_oriented_boundary`] (outgoing edges per vertex).
#[derive(Debug, Default, Clone)]
pub(crate) struct BoundaryScratch {
    /// Vertex `a`'s outgoing edges are `heads[first[a]..first[a + 1]]`.
    first: Vec<u32>,
    /// Edge heads, grouped by tail vertex.
    heads: Vec<u32>,
    /// Fill cursors per vertex.
    fill: Vec<u32>,
    /// Per vertex: the last facet it was seen on.
    seen: Vec<u32>,
}

/// A convex polytope in ℝ³ (possibly empty or lower-dimensional).
#[derive(Debug, Clone, PartialEq)]
pub struct Polytope {
    dim: Option<usize>,
    vertices: Vec<Vector3<f64>>,
    facets: Vec<Facet>,
    scale: f64,
}

/// Largest norm of the points and their spread, at least `f64::MIN_POSITIVE`.
fn scale_of(points: &[Vector3<f64>]) -> f64 {
    let mut s: f64 = 0.0;
    for p in points {
        s = s.max(p.amax());
    }
    if let Some(p0) = points.first() {
        for p in points {
            s = s.max((p - p0).amax());
        }
    }
    s.max(f64::MIN_POSITIVE)
}

/// Orthonormal `(u, w)` with `u × w = n` for a unit `n`.
pub(crate) fn plane_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let a = if n.x.abs() < 0.6 {
        Vector3::x()
    } else if n.y.abs() < 0.6 {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let u = (a - n * n.dot(&a)).normalize();
    let w = n.cross(&u);
    (u, w)
}

/// Removes points within `tol` (max-norm) of another kept point; survivors keep their input
/// order.
///
/// The rule is greedy in x order (ties by input index): each kept point removes the later points
/// within `tol` of it. Only points with a neighbour within `tol` can be removed or remove, so
/// those are found first, in O(n) for well-spread inputs: the points are bucketed by x (buckets
/// at least `2 tol` wide, so a pair within `tol` lies in one bucket or two adjacent ones; the
/// margin of half a bucket dwarfs the rounding of the bucket index `(x − min x) / width`) and
/// only pairs in the same or adjacent buckets are compared. The greedy rule then runs on those
/// points alone, sorted; the result is the one of the greedy rule over all points. Clusters of
/// equal x (subset sums of symmetric generators) share a bucket and cost a few compares per
/// pair.
pub(crate) fn dedupe(points: &[Vector3<f64>], tol: f64) -> Vec<Vector3<f64>> {
    let n = points.len();
    let near = |p: &Vector3<f64>, q: &Vector3<f64>| {
        (q.y - p.y).abs() <= tol && (q.z - p.z).abs() <= tol && (q.x - p.x).abs() <= tol
    };
    let (mut lo, mut hi, mut finite) = (f64::INFINITY, f64::NEG_INFINITY, true);
    for p in points {
        finite &= p.x.is_finite();
        lo = if p.x < lo { p.x } else { lo };
        hi = if p.x > hi { p.x } else { hi };
    }
    let width = (2.0 * tol).max((hi - lo) / n as f64);
    let inv_width = 1.0 / width;
    // (a subnormal width would overflow its reciprocal: then the plain sweep)
    if n < 2 || !(finite && width > 0.0 && width.is_finite() && inv_width.is_finite()) {
        return dedupe_sorted(points, (0..n).collect(), tol);
    }
    // counting sort into n + 1 buckets of x
    let bucket: Vec<usize> = points
        .iter()
        .map(|p| (((p.x - lo) * inv_width) as usize).min(n))
        .collect();
    let mut start = vec![0u32; n + 3];
    for &b in &bucket {
        start[b + 2] += 1;
    }
    for b in 2..n + 3 {
        start[b] += start[b - 1];
    }
    let mut ids = vec![0u32; n];
    for (i, &b) in bucket.iter().enumerate() {
        let slot = &mut start[b + 1];
        ids[*slot as usize] = i as u32;
        *slot += 1;
    }
    // bucket b is ids[start[b]..start[b + 1]]
    let mut involved: Vec<usize> = Vec::new();
    let mut flagged = vec![false; n];
    for b in 0..=n {
        let (s0, s1, s2) = (
            start[b] as usize,
            start[b + 1] as usize,
            start[(b + 2).min(n + 1)] as usize,
        );
        for k in s0..s1 {
            let i = ids[k] as usize;
            for &j in &ids[k + 1..s2] {
                let j = j as usize;
                if near(&points[i], &points[j]) {
                    for m in [i, j] {
                        if !flagged[m] {
                            flagged[m] = true;
                            involved.push(m);
                        }
                    }
                }
            }
        }
    }
    if involved.is_empty() {
        return points.to_vec();
    }
    dedupe_sorted(points, involved, tol)
}

/// The greedy rule of [`dedupe`] on the candidates `cand` (the other points are kept): sorted by
/// (x in the order of `f64::total_cmp`, input index), each kept candidate removes the later ones
/// within `tol`, sweeping while x is within `tol`.
fn dedupe_sorted(points: &[Vector3<f64>], mut cand: Vec<usize>, tol: f64) -> Vec<Vector3<f64>> {
    cand.sort_unstable_by(|&a, &b| points[a].x.total_cmp(&points[b].x).then(a.cmp(&b)));
    let mut removed = vec![false; points.len()];
    for (k, &i) in cand.iter().enumerate() {
        if removed[i] {
            continue;
        }
        let p = points[i];
        for &j in &cand[k + 1..] {
            let q = points[j];
            if q.x - p.x > tol {
                break;
            }
            if !removed[j] && (q - p).amax() <= tol {
                removed[j] = true;
            }
        }
    }
    let mut kept = Vec::with_capacity(points.len());
    kept.extend(
        (0..points.len())
            .filter(|&i| !removed[i])
            .map(|i| points[i]),
    );
    kept
}

/// Affine dimension of a point set and, for dimension 2, its plane's unit normal.
pub(crate) fn affine_dim(points: &[Vector3<f64>], tol: f64) -> (usize, Option<Vector3<f64>>) {
    let Some(p0) = points.first() else {
        return (0, None);
    };
    // farthest point from p0
    let mut far = None;
    let mut dmax = tol;
    for p in points {
        let d = (p - p0).norm();
        if d > dmax {
            dmax = d;
            far = Some(*p);
        }
    }
    let Some(p1) = far else {
        return (0, None);
    };
    let e = (p1 - p0).normalize();
    let mut best = None;
    let mut hmax = tol;
    for p in points {
        let r = p - p0;
        let h = (r - e * r.dot(&e)).norm();
        if h > hmax {
            hmax = h;
            best = Some(*p);
        }
    }
    let Some(p2) = best else {
        return (1, None);
    };
    let n = e.cross(&(p2 - p0)).normalize();
    let mut off = 0.0_f64;
    for p in points {
        off = off.max((p - p0).dot(&n).abs());
    }
    if off <= tol {
        return (2, Some(n));
    }
    // The greedy plane through p0, p1, p2 need not be the thinnest: for a pancake its extent can
    // exceed `tol` while the set's extent across its principal plane is below it (measured: a
    // zero-moment polytope 9.5e−8 · scale thick called 3-D, on which every hull route failed).
    // Flat means thinner than `tol` across *some* plane, so near the threshold the principal
    // plane is tried too (the least-squares normal: the scatter matrix's smallest eigenvector,
    // accurate to ~ε · λ_max / gap for such a well-separated eigenvalue).
    if off <= PRINCIPAL_PLANE_FACTOR * tol
        && let Some(np) = principal_normal(points)
    {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in points {
            let d = (p - p0).dot(&np);
            lo = lo.min(d);
            hi = hi.max(d);
        }
        if hi - lo <= tol {
            return (2, Some(np));
        }
    }
    (3, None)
}

/// [`affine_dim`] tries the principal plane only when the greedy plane's extent is below this
/// many times the tolerance (near-flat sets; ordinary solids never pay for it).
const PRINCIPAL_PLANE_FACTOR: f64 = 100.0;

/// Unit normal of the least-squares plane of `points` (the eigenvector of the smallest
/// eigenvalue of `Σ (p − c)(p − c)ᵀ`, c the centroid), `None` if it cannot be computed.
fn principal_normal(points: &[Vector3<f64>]) -> Option<Vector3<f64>> {
    let c = points.iter().sum::<Vector3<f64>>() / points.len().max(1) as f64;
    let mut m = Matrix3::<f64>::zeros();
    for p in points {
        let d = p - c;
        m += d * d.transpose();
    }
    let eig = m.try_symmetric_eigen(f64::EPSILON, 200)?;
    let k = eig.eigenvalues.imin();
    let n = eig.eigenvectors.column(k).into_owned();
    let len = n.norm();
    (len > 0.0 && len.is_finite()).then(|| n / len)
}

/// 2-D convex hull by gift wrapping (Jarvis march), counter-clockwise, collinear points dropped.
///
/// Robust to near-ties: collinearity is judged by the distance of a point from the current hull
/// edge (≤ `tol`), and among collinear candidates the farthest is taken. (A monotone chain with a
/// tolerance can drop an extreme vertex when x-coordinates nearly tie.) O(n h); n is small here.
pub(crate) fn hull_2d(points: &[Vector2<f64>], tol: f64) -> Vec<usize> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    // start: lowest y, then lowest x (an extreme point)
    let mut start = 0;
    for i in 1..n {
        let (p, q) = (points[i], points[start]);
        if p.y < q.y || (p.y == q.y && p.x < q.x) {
            start = i;
        }
    }
    let mut hull = vec![start];
    let mut cur = start;
    for _ in 0..n {
        let mut cand: Option<usize> = None;
        for q in 0..n {
            let dq = points[q] - points[cur];
            if dq.norm() <= tol {
                continue;
            }
            let Some(c) = cand else {
                cand = Some(q);
                continue;
            };
            let dc = points[c] - points[cur];
            let cross = dc.x * dq.y - dc.y * dq.x;
            let len = dc.norm().max(dq.norm());
            if cross < -tol * len {
                cand = Some(q); // q is to the right of cur→c: c is not a hull edge
            } else if cross.abs() <= tol * len && dq.norm() > dc.norm() {
                cand = Some(q); // collinear: keep the farther one
            }
        }
        let Some(next) = cand else {
            break; // all points coincide with cur
        };
        if next == start || hull.contains(&next) {
            break;
        }
        hull.push(next);
        cur = next;
    }
    hull
}

impl Polytope {
    /// The empty polytope.
    pub fn empty() -> Self {
        Polytope {
            dim: None,
            vertices: Vec::new(),
            facets: Vec::new(),
            scale: f64::MIN_POSITIVE,
        }
    }

    /// Affine dimension: `None` if empty, else 0..=3.
    pub fn dim(&self) -> Option<usize> {
        self.dim
    }
    /// `true` for the empty polytope.
    pub fn is_empty(&self) -> bool {
        self.dim.is_none()
    }
    /// `true` for a full-dimensional polytope (positive volume).
    pub fn is_solid(&self) -> bool {
        self.dim == Some(3)
    }
    /// Vertices. For a flat polygon they are in counter-clockwise order around its plane's
    /// normal; for a solid, in no particular order.
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }
    /// Facets (empty unless solid).
    pub fn facets(&self) -> &[Facet] {
        &self.facets
    }
    /// Geometric scale used by tolerances (largest coordinate magnitude / spread).
    pub fn scale(&self) -> f64 {
        self.scale
    }
    /// Absolute tolerance of predicates: `GEOM_RTOL · scale`.
    pub fn tolerance(&self) -> f64 {
        GEOM_RTOL * self.scale
    }

    /// Facet half-spaces `{x : n·x ≤ b}`.
    pub fn halfspaces(&self) -> impl Iterator<Item = Halfspace> + '_ {
        self.facets
            .iter()
            .filter(|f| !f.sliver)
            .map(|f| Halfspace::unit(f.normal, f.offset))
    }

    /// Exact route: the polytope with vertex candidates `points` and H-representation
    /// `halfspaces` (which must describe the same set; redundant half-spaces and non-vertex
    /// points are allowed and dropped).
    ///
    /// Lower-dimensional inputs (points spanning < 3 dimensions) give a flat polytope built from
    /// the points alone.
    ///
    /// # Errors
    /// [`PolytopeError::NonFinite`] for non-finite input, [`PolytopeError::Inconsistent`] if a
    /// point violates a half-space or the facets found do not close up.
    pub fn from_vertices_and_halfspaces(
        points: &[Vector3<f64>],
        halfspaces: &[Halfspace],
    ) -> Result<Self, PolytopeError> {
        Self::build_exact(points, halfspaces, 0.0)
    }

    /// [`Polytope::from_vertices_and_halfspaces`] with tolerances taken at least at `min_scale`
    /// (a clipped polytope inherits its parent's scale: its points carry the parent's rounding).
    fn build_exact(
        points: &[Vector3<f64>],
        halfspaces: &[Halfspace],
        min_scale: f64,
    ) -> Result<Self, PolytopeError> {
        for p in points {
            for v in p.iter() {
                finite("point", *v)?;
            }
        }
        let scale = scale_of(points).max(min_scale);
        let tol = GEOM_RTOL * scale;
        let pts = dedupe(points, tol);
        let (dim, _) = affine_dim(&pts, FLAT_RTOL * scale);
        if pts.is_empty() {
            return Ok(Polytope::empty());
        }
        if dim < 3 {
            return Ok(Self::flat(&pts, scale));
        }
        let mut max_violation: f64 = 0.0;
        for h in halfspaces {
            for p in &pts {
                max_violation = max_violation.max(h.signed_distance(p));
            }
        }
        if max_violation > tol {
            return Err(PolytopeError::Inconsistent {
                max_violation,
                tolerance: tol,
                euler: 0,
            });
        }
        // Vertex filter: active normals of rank 3.
        let mut verts = Vec::new();
        for p in &pts {
            let active = || {
                halfspaces
                    .iter()
                    .filter(|h| h.signed_distance(p) >= -tol)
                    .map(|h| h.normal)
            };
            let n_active = active().count();
            if n_active >= 3
                && min_singular_value(active()) > VERTEX_SV_TOL * (n_active as f64 / 3.0).sqrt()
            {
                verts.push(*p);
            }
        }
        let mut facets: Vec<Facet> = Vec::new();
        for h in halfspaces {
            let on: Vec<usize> = (0..verts.len())
                .filter(|&k| h.signed_distance(&verts[k]) >= -tol)
                .collect();
            if on.len() < 3 {
                continue;
            }
            if facets.iter().any(|f| {
                f.vertices.len() == on.len() && {
                    let mut a = f.vertices.clone();
                    a.sort_unstable();
                    a == on
                }
            }) {
                continue;
            }
            if let Some(ordered) = order_facet(&verts, &on, &h.normal, tol) {
                facets.push(Facet {
                    normal: h.normal,
                    offset: h.offset,
                    vertices: ordered,
                    sliver: false,
                });
            }
        }
        let p = Polytope {
            dim: Some(3),
            vertices: verts,
            facets,
            scale,
        };
        let euler = p.euler_characteristic();
        if euler != 2 || !p.edges_manifold() || p.facets.len() < 4 || p.vertices.len() < 4 {
            return Err(PolytopeError::Inconsistent {
                max_violation,
                tolerance: tol,
                euler,
            });
        }
        Ok(p)
    }

    /// A solid from a closed triangle mesh (e.g. a validated parry hull): each triangle becomes
    /// a facet, coplanar neighbours are not merged. The mesh's own winding is kept (one global
    /// flip if its signed volume `Σ (a − c)·((b − c) × (d − c))/6` about the vertex centroid c is
    /// negative) and each normal is that of its triangle's winding; the boundary must then pass
    /// [`Polytope::check_oriented_boundary`]: every directed edge once and its reverse once
    /// (a closed, consistently oriented 2-manifold), V − E + F = 2, positive area about each
    /// normal, every vertex on the boundary.
    ///
    /// (Turning each triangle outward from the centroid, as this builder did before, hides a
    /// fold: a mis-wound triangle is silently flipped and counted with the wrong sign, and its
    /// undirected edges still pair up. Found as a parry mesh of a thin near-degenerate F_B —
    /// 17 points in clusters 1e−7 · scale apart — built with volume 792.1 instead of 696.5 N³,
    /// which made V_FB depend on the rotor order.)
    ///
    /// # Errors
    /// [`PolytopeError::Inconsistent`] if the mesh has an invalid index or a degenerate triangle,
    /// is not a closed consistently oriented 2-manifold, or has no positive volume.
    pub(crate) fn from_triangles(
        vertices: &[Vector3<f64>],
        triangles: &[[usize; 3]],
        scale: f64,
    ) -> Result<Self, PolytopeError> {
        let n = vertices.len();
        let bad = |euler: i64| PolytopeError::Inconsistent {
            max_violation: 0.0,
            tolerance: GEOM_RTOL * scale,
            euler,
        };
        if n == 0 || triangles.iter().flatten().any(|&i| i >= n) {
            return Err(bad(0));
        }
        let c = vertices.iter().sum::<Vector3<f64>>() / n as f64;
        let signed: f64 = triangles
            .iter()
            .map(|t| {
                let (a, b, d) = (vertices[t[0]] - c, vertices[t[1]] - c, vertices[t[2]] - c);
                a.dot(&b.cross(&d))
            })
            .sum();
        let flip = signed < 0.0;
        let mut facets = Vec::with_capacity(triangles.len());
        for t in triangles {
            let w = if flip {
                [t[0], t[2], t[1]]
            } else {
                [t[0], t[1], t[2]]
            };
            let (a, b, d) = (vertices[w[0]], vertices[w[1]], vertices[w[2]]);
            let nrm = (b - a).cross(&(d - a));
            let len = nrm.norm();
            if !(len > 0.0 && len.is_finite()) {
                return Err(bad(0));
            }
            let normal = nrm / len;
            facets.push(Facet {
                normal,
                offset: normal.dot(&a),
                vertices: w.to_vec(),
                sliver: false,
            });
        }
        let mut p = Polytope {
            dim: Some(3),
            vertices: vertices.to_vec(),
            facets,
            scale,
        };
        p.check_oriented_boundary(&mut BoundaryScratch::default())?;
        if p.volume().is_nan() || p.volume() <= 0.0 {
            return Err(bad(p.euler_characteristic()));
        }
        // Sliver triangles (zero or tiny area) have no reliable plane: as half-spaces they could
        // cut the polytope (radial function, clipping, hover tilt). They stay in the boundary
        // (topology, volume: their contribution is nil) but are marked and never used as planes.
        let tol = GEOM_RTOL * scale;
        let verts = p.vertices.clone();
        for f in &mut p.facets {
            let area = polygon_area_3d(
                &f.vertices.iter().map(|&i| verts[i]).collect::<Vec<_>>(),
                &f.normal,
            );
            f.sliver =
                !(area > tol * tol && verts.iter().all(|v| f.normal.dot(v) - f.offset <= tol));
        }
        Ok(p)
    }

    /// A solid from a closed triangle mesh whose coplanar neighbouring triangles are merged
    /// into facets (the fast path of the hull route: no per-point active-set search). Triangles
    /// are merged across an edge when their unit normals agree to 1e−10 and their offsets to
    /// the tolerance; facet polygons are re-ordered by a 2-D hull, unreferenced points dropped.
    ///
    /// # Errors
    /// [`PolytopeError::Inconsistent`] if the merged boundary is not a closed 2-manifold.
    pub(crate) fn from_triangles_merged(
        vertices: &[Vector3<f64>],
        triangles: &[[usize; 3]],
        scale: f64,
    ) -> Result<Self, PolytopeError> {
        let tol = GEOM_RTOL * scale;
        let n = vertices.len();
        let c = if n > 0 {
            vertices.iter().sum::<Vector3<f64>>() / n as f64
        } else {
            Vector3::zeros()
        };
        let bad = || PolytopeError::Inconsistent {
            max_violation: 0.0,
            tolerance: tol,
            euler: 0,
        };
        let t = triangles.len();
        let mut normals = Vec::with_capacity(t);
        let mut areas = Vec::with_capacity(t);
        for tr in triangles {
            if tr.iter().any(|&i| i >= n) {
                return Err(bad());
            }
            let (a, b, cc) = (vertices[tr[0]], vertices[tr[1]], vertices[tr[2]]);
            let nrm = (b - a).cross(&(cc - a));
            let len = nrm.norm();
            if len <= 0.0 {
                return Err(bad());
            }
            let mut u = nrm / len;
            if u.dot(&(a - c)) < 0.0 {
                u = -u;
            }
            normals.push((u, u.dot(&a)));
            areas.push(0.5 * len);
        }
        // union-find over edge-adjacent coplanar triangles
        let mut parent: Vec<usize> = (0..t).collect();
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        let mut edges: Vec<((usize, usize), usize)> = Vec::with_capacity(3 * t);
        for (k, tr) in triangles.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (tr[e], tr[(e + 1) % 3]);
                edges.push(((a.min(b), a.max(b)), k));
            }
        }
        edges.sort_unstable();
        for w in edges.windows(2) {
            if w[0].0 == w[1].0 {
                let (i, j) = (w[0].1, w[1].1);
                let ((ni, bi), (nj, bj)) = (normals[i], normals[j]);
                if ni.dot(&nj) > 1.0 - 1e-10 && (bi - bj).abs() <= tol {
                    let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                    parent[ri] = rj;
                }
            }
        }
        let mut group_of = vec![usize::MAX; t];
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for k in 0..t {
            let r = find(&mut parent, k);
            if group_of[r] == usize::MAX {
                group_of[r] = groups.len();
                groups.push(Vec::new());
            }
            groups[group_of[r]].push(k);
        }
        let mut used = vec![usize::MAX; n];
        let mut verts: Vec<Vector3<f64>> = Vec::new();
        let mut facets = Vec::with_capacity(groups.len());
        let mut directed: Vec<(usize, usize)> = Vec::new();
        for tris in &groups {
            let best = tris
                .iter()
                .copied()
                .max_by(|&a, &b| areas[a].total_cmp(&areas[b]))
                .ok_or_else(bad)?;
            let (normal, offset) = normals[best];
            // boundary of the group: directed edges (triangles oriented counter-clockwise about
            // the outward normal) whose reverse is not in the group, chained into one cycle
            directed.clear();
            for &k in tris {
                let tr = triangles[k];
                let (a, b, cc) = (vertices[tr[0]], vertices[tr[1]], vertices[tr[2]]);
                let ccw = (b - a).cross(&(cc - a)).dot(&normal) > 0.0;
                let o = if ccw {
                    [tr[0], tr[1], tr[2]]
                } else {
                    [tr[0], tr[2], tr[1]]
                };
                for e in 0..3 {
                    directed.push((o[e], o[(e + 1) % 3]));
                }
            }
            let boundary: Vec<(usize, usize)> = directed
                .iter()
                .copied()
                .filter(|&(a, b)| !directed.contains(&(b, a)))
                .collect();
            let Some(&(start, mut next)) = boundary.first() else {
                return Err(bad());
            };
            let mut cycle = vec![start];
            while next != start {
                if cycle.len() > boundary.len() {
                    return Err(bad()); // not a simple cycle
                }
                cycle.push(next);
                next = boundary
                    .iter()
                    .find(|&&(a, _)| a == next)
                    .map(|&(_, b)| b)
                    .ok_or_else(bad)?;
            }
            if cycle.len() != boundary.len() {
                return Err(bad()); // the group's boundary has several loops
            }
            // merged chains of nearly coplanar triangles may drift: every vertex must lie on
            // the facet's plane, else the caller falls back to the active-set builder
            if cycle
                .iter()
                .any(|&i| (normal.dot(&vertices[i]) - offset).abs() > tol)
            {
                return Err(bad());
            }
            let mut out = Vec::with_capacity(cycle.len());
            for i in cycle {
                if used[i] == usize::MAX {
                    used[i] = verts.len();
                    verts.push(vertices[i]);
                }
                out.push(used[i]);
            }
            facets.push(Facet {
                normal,
                offset,
                vertices: out,
                sliver: false,
            });
        }
        let p = Polytope {
            dim: Some(3),
            vertices: verts,
            facets,
            scale,
        };
        let euler = p.euler_characteristic();
        if euler != 2 || !p.edges_manifold() || p.facets.len() < 4 {
            return Err(PolytopeError::Inconsistent {
                max_violation: 0.0,
                tolerance: tol,
                euler,
            });
        }
        // each group's cycle is counter-clockwise about its own normal, which was turned
        // outward from the centroid: a fold would still pair its undirected edges, but not its
        // directed ones (see `from_triangles`)
        p.check_oriented_boundary(&mut BoundaryScratch::default())?;
        Ok(p)
    }

    /// A solid from facet polygons that are already oriented: `facets[f].vertices` index
    /// `vertices` counter-clockwise about the outward `facets[f].normal` (the in-house hull's
    /// merged facets, see [`crate::quickhull`]). Nothing is re-oriented, merged or re-ordered;
    /// the boundary is checked by [`Polytope::check_oriented_boundary`] (the checks of the mesh
    /// builders, plus orientation), which is `O(E · degree)` on the facet structure.
    ///
    /// # Errors
    /// [`PolytopeError::Inconsistent`] if the check fails.
    pub(crate) fn from_oriented_facets(
        vertices: Vec<Vector3<f64>>,
        facets: Vec<Facet>,
        scale: f64,
        scratch: &mut BoundaryScratch,
    ) -> Result<Self, PolytopeError> {
        let p = Polytope {
            dim: Some(3),
            vertices,
            facets,
            scale,
        };
        p.check_oriented_boundary(scratch)?;
        Ok(p)
    }

    /// Whether a solid's boundary is a consistently oriented closed 2-manifold of genus 0:
    /// at least 4 facets and 4 vertices; every facet has ≥ 3 vertices (valid indices), each
    /// within `GEOM_RTOL · scale` of the facet's plane, and positive area about its outward
    /// normal (counter-clockwise seen from outside); every directed edge `a → b` occurs exactly
    /// once and its reverse `b → a` exactly once (so every edge joins exactly two facets, and
    /// they agree on its orientation); and V − E + F = 2 with every vertex on the boundary.
    ///
    /// This is stronger than the undirected test of the mesh builders (which turn every
    /// triangle outward and so would hide a fold, whose area would count with the wrong sign).
    /// Cost: one pass over the facet polygons plus `O(E · degree)` for the edge pairing (a
    /// per-vertex list of outgoing edges, in `scratch`), no sort.
    ///
    /// # Errors
    /// [`PolytopeError::Inconsistent`] naming the largest off-plane distance found (0 if the
    /// failure is topological) and the Euler characteristic (0 if not reached).
    pub(crate) fn check_oriented_boundary(
        &self,
        scratch: &mut BoundaryScratch,
    ) -> Result<(), PolytopeError> {
        let tol = GEOM_RTOL * self.scale;
        let nv = self.vertices.len();
        let bad = |max_violation: f64, euler: i64| PolytopeError::Inconsistent {
            max_violation,
            tolerance: tol,
            euler,
        };
        if self.dim != Some(3)
            || self.facets.len() < 4
            || self.facets.len() >= u32::MAX as usize
            || nv < 4
            || nv >= u32::MAX as usize
        {
            return Err(bad(0.0, 0));
        }
        // per facet: indices, on-plane, orientation; out-degree per vertex
        let verts = &self.vertices[..];
        let first = &mut scratch.first;
        first.clear();
        first.resize(nv + 1, 0);
        let seen = &mut scratch.seen;
        seen.clear();
        seen.resize(nv, u32::MAX);
        let mut n_directed = 0usize;
        for (fi, f) in self.facets.iter().enumerate() {
            let c = &f.vertices[..];
            let Some(&i0) = c.first() else {
                return Err(bad(0.0, 0));
            };
            if c.len() < 3 || i0 >= nv {
                return Err(bad(0.0, 0));
            }
            // one pass: valid index, none twice in this polygon, out-degree, distance from the
            // plane, and the fan Σ_k ((v_k − o) × (v_{k+1} − o)) · n from the first vertex o
            let [nx, ny, nz] = [f.normal.x, f.normal.y, f.normal.z];
            let o = verts[i0];
            let mut off_plane: f64 = 0.0;
            let mut twice_area = 0.0;
            let mut p = [0.0; 3];
            for &i in c {
                match seen.get_mut(i) {
                    Some(s) if *s != fi as u32 => *s = fi as u32,
                    _ => return Err(bad(0.0, 0)),
                }
                first[i + 1] += 1;
                let v = verts[i];
                off_plane = off_plane.max((nx * v.x + ny * v.y + nz * v.z - f.offset).abs());
                let r = [v.x - o.x, v.y - o.y, v.z - o.z];
                twice_area += nx * (p[1] * r[2] - p[2] * r[1])
                    + ny * (p[2] * r[0] - p[0] * r[2])
                    + nz * (p[0] * r[1] - p[1] * r[0]);
                p = r;
            }
            // NaN fails both tests
            if off_plane.is_nan() || off_plane > tol {
                return Err(bad(off_plane, 0));
            }
            if twice_area.is_nan() || twice_area <= 0.0 {
                return Err(bad(0.0, 0));
            }
            n_directed += c.len();
        }
        // outgoing edges grouped by tail (compressed rows)
        for a in 0..nv {
            if first[a + 1] == 0 {
                return Err(bad(0.0, 0)); // a vertex on no facet
            }
            first[a + 1] += first[a];
        }
        let heads = &mut scratch.heads;
        heads.clear();
        heads.resize(n_directed, u32::MAX);
        let fill = &mut scratch.fill;
        fill.clear();
        fill.extend_from_slice(&first[..nv]);
        for f in &self.facets {
            let c = &f.vertices;
            let mut a = c[c.len() - 1];
            for &b in c {
                heads[fill[a] as usize] = b as u32;
                fill[a] += 1;
                a = b;
            }
        }
        // Each directed edge once, its reverse once: no tail has a head twice, and every
        // "up" edge a → b (a < b) has its reverse; as many up edges as down edges then makes
        // the reversal a bijection, so every down edge has its reverse too.
        // (degrees are small: plain scans, not the vectorised `contains`, whose set-up costs
        // more than the search)
        #[allow(clippy::manual_contains)]
        let has = |list: &[u32], x: u32| list.iter().any(|&y| y == x);
        let (mut up, mut down) = (0usize, 0usize);
        for a in 0..nv {
            let out = &heads[first[a] as usize..first[a + 1] as usize];
            for (k, &b) in out.iter().enumerate() {
                if has(&out[k + 1..], b) {
                    return Err(bad(0.0, 0));
                }
                let b = b as usize;
                if b > a {
                    up += 1;
                    let back = &heads[first[b] as usize..first[b + 1] as usize];
                    if !has(back, a as u32) {
                        return Err(bad(0.0, 0));
                    }
                } else if b < a {
                    down += 1;
                } else {
                    return Err(bad(0.0, 0));
                }
            }
        }
        if up != down {
            return Err(bad(0.0, 0));
        }
        let euler = nv as i64 - (n_directed / 2) as i64 + self.facets.len() as i64;
        if !n_directed.is_multiple_of(2) || euler != 2 {
            return Err(bad(0.0, euler));
        }
        Ok(())
    }

    /// A lower-dimensional polytope from points spanning < 3 dimensions.
    pub(crate) fn flat(points: &[Vector3<f64>], scale: f64) -> Self {
        let tol = GEOM_RTOL * scale;
        let pts = dedupe(points, tol);
        let (dim, normal) = affine_dim(&pts, FLAT_RTOL * scale);
        match (dim, normal) {
            _ if pts.is_empty() => Polytope::empty(),
            (0, _) => Polytope {
                dim: Some(0),
                vertices: vec![pts[0]],
                facets: Vec::new(),
                scale,
            },
            (1, _) => {
                // extreme pair along the line
                let p0 = pts[0];
                let far = pts
                    .iter()
                    .copied()
                    .max_by(|a, b| (a - p0).norm().total_cmp(&(b - p0).norm()))
                    .unwrap_or(p0);
                let e = (far - p0).normalize();
                let (mut lo, mut hi) = (p0, p0);
                let (mut tlo, mut thi) = (0.0, 0.0);
                for p in &pts {
                    let t = (p - p0).dot(&e);
                    if t < tlo {
                        tlo = t;
                        lo = *p;
                    }
                    if t > thi {
                        thi = t;
                        hi = *p;
                    }
                }
                Polytope {
                    dim: Some(1),
                    vertices: vec![lo, hi],
                    facets: Vec::new(),
                    scale,
                }
            }
            (2, Some(n)) => {
                let (u, w) = plane_basis(&n);
                let p2: Vec<Vector2<f64>> = pts
                    .iter()
                    .map(|p| Vector2::new(p.dot(&u), p.dot(&w)))
                    .collect();
                let idx = hull_2d(&p2, tol);
                Polytope {
                    dim: Some(2),
                    vertices: idx.iter().map(|&i| pts[i]).collect(),
                    facets: Vec::new(),
                    scale,
                }
            }
            _ => Polytope::empty(),
        }
    }

    /// Edges as sorted vertex-index pairs (solids: from facet polygons; polygons: the cycle).
    pub fn edges(&self) -> Vec<(usize, usize)> {
        let mut e: Vec<(usize, usize)> = Vec::new();
        match self.dim {
            Some(3) => {
                for f in &self.facets {
                    let k = f.vertices.len();
                    for i in 0..k {
                        let a = f.vertices[i];
                        let b = f.vertices[(i + 1) % k];
                        e.push((a.min(b), a.max(b)));
                    }
                }
                e.sort_unstable();
                e.dedup();
            }
            Some(2) => {
                let k = self.vertices.len();
                for i in 0..k {
                    let (a, b) = (i, (i + 1) % k);
                    e.push((a.min(b), a.max(b)));
                }
            }
            Some(1) => e.push((0, 1)),
            _ => {}
        }
        e
    }

    fn edges_manifold(&self) -> bool {
        let mut e: Vec<(usize, usize)> = Vec::new();
        for f in &self.facets {
            let k = f.vertices.len();
            for i in 0..k {
                let a = f.vertices[i];
                let b = f.vertices[(i + 1) % k];
                e.push((a.min(b), a.max(b)));
            }
        }
        e.sort_unstable();
        let mut i = 0;
        while i < e.len() {
            let mut j = i;
            while j < e.len() && e[j] == e[i] {
                j += 1;
            }
            if j - i != 2 {
                return false;
            }
            i = j;
        }
        true
    }

    /// V − E + F of the boundary (2 for every valid solid; 0 for lower-dimensional ones).
    pub fn euler_characteristic(&self) -> i64 {
        if self.dim != Some(3) {
            return 0;
        }
        self.vertices.len() as i64 - self.edges().len() as i64 + self.facets.len() as i64
    }

    /// Centroid of the vertices (a point inside; not the centre of mass).
    pub fn vertex_centroid(&self) -> Vector3<f64> {
        if self.vertices.is_empty() {
            return Vector3::zeros();
        }
        self.vertices.iter().sum::<Vector3<f64>>() / self.vertices.len() as f64
    }

    /// Area of facet `f` (polygon area in its plane).
    pub fn facet_area(&self, f: &Facet) -> f64 {
        indexed_polygon_area_3d(
            f.vertices.len(),
            |k| self.vertices[f.vertices[k]],
            &f.normal,
        )
    }

    /// Volume (0 unless solid): `V = ⅓ Σ_f A_f n_f·(x_f − c)` (divergence theorem).
    pub fn volume(&self) -> f64 {
        if self.dim != Some(3) {
            return 0.0;
        }
        let c = self.vertex_centroid();
        let mut v = 0.0;
        for f in &self.facets {
            let h = f.offset - f.normal.dot(&c);
            v += self.facet_area(f) * h;
        }
        v / 3.0
    }

    /// Boundary area (solids), or the polygon's area (flat polygons, counted once).
    pub fn surface_area(&self) -> f64 {
        match self.dim {
            Some(3) => self.facets.iter().map(|f| self.facet_area(f)).sum(),
            Some(2) => {
                let (_, n) = affine_dim(&self.vertices, FLAT_RTOL * self.scale);
                n.map_or(0.0, |n| polygon_area_3d(&self.vertices, &n))
            }
            _ => 0.0,
        }
    }

    /// Whether `x` lies in the polytope within `tol` (solids: every facet inequality; points
    /// and segments: distance; flat polygons: the edge tests in the plane within `tol`, and
    /// across the plane within `tol` of the slab of width [`FLAT_RTOL`] · scale through the
    /// vertices — the thickness a flat polytope stands for, see the comment inside).
    pub fn contains(&self, x: &Vector3<f64>, tol: f64) -> bool {
        match self.dim {
            None => false,
            Some(3) => self
                .facets
                .iter()
                .filter(|f| !f.sliver)
                .all(|f| f.normal.dot(x) - f.offset <= tol),
            Some(0) => (x - self.vertices[0]).norm() <= tol,
            Some(1) => {
                let (a, b) = (self.vertices[0], self.vertices[1]);
                let d = b - a;
                let t = ((x - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                (a + d * t - x).norm() <= tol
            }
            Some(_) => {
                // normal oriented with the vertex order (Newell), so edge outward directions
                // point outward
                let k = self.vertices.len();
                let mut n = Vector3::zeros();
                for i in 0..k {
                    let a = self.vertices[i] - self.vertices[0];
                    let b = self.vertices[(i + 1) % k] - self.vertices[0];
                    n += a.cross(&b);
                }
                if n.norm() <= 0.0 {
                    return false;
                }
                let n = n.normalize();
                // A flat polytope stands for a set thinner than w = FLAT_RTOL · scale across its
                // plane (it was stored flat for that), whose vertices lie within w of the plane,
                // not on it; the points it dropped as not extreme in the plane (e.g. the origin
                // of a near-flat F_B, 3.7e−6 N below its polygon's vertices) lie within w too.
                // So across the plane x must be within `tol` of the widest slab of width w
                // through the vertices' own heights [lo, hi], i.e. in [hi − w, lo + w] (testing
                // against the plane through vertex 0 at `tol` alone rejected points of the set,
                // e.g. mg·d of `max_hover_tilt`'s best direction on such an F_B).
                let w = FLAT_RTOL * self.scale;
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for v in &self.vertices {
                    let h = (v - self.vertices[0]).dot(&n);
                    lo = lo.min(h);
                    hi = hi.max(h);
                }
                let h = (x - self.vertices[0]).dot(&n);
                if h < hi - w - tol || h > lo + w + tol {
                    return false;
                }
                let k = self.vertices.len();
                (0..k).all(|i| {
                    let a = self.vertices[i];
                    let b = self.vertices[(i + 1) % k];
                    let edge_out = (b - a).cross(&n).normalize();
                    (x - a).dot(&edge_out) <= tol
                })
            }
        }
    }

    /// Radial function `ρ(d) = max{t ≥ 0 : t d ∈ P}` for a direction `d` (normalised here),
    /// assuming the origin is in P (as for every force polytope: u = 0 ∈ 𝒰). For a solid,
    /// `ρ(d) = min_{f : n_f·d > 0} b_f / (n_f·d)`; facets through the origin give 0 in directions
    /// leaving P. Returns 0 for non-solid polytopes or a zero direction, `+∞` if unbounded.
    pub fn radial(&self, d: &Vector3<f64>) -> f64 {
        let norm = d.norm();
        if self.dim != Some(3) || norm <= 0.0 || !norm.is_finite() {
            return 0.0;
        }
        let d = d / norm;
        let tol = self.tolerance();
        let mut rho = f64::INFINITY;
        for f in self.facets.iter().filter(|f| !f.sliver) {
            let nd = f.normal.dot(&d);
            if nd > 1e-15 {
                let b = f.offset.max(0.0);
                let r = if b <= tol { 0.0 } else { b / nd };
                rho = rho.min(r);
            }
        }
        rho
    }

    /// Intersection with the half-space `{x : n·x ≤ b}` (exact: kept vertices plus edge
    /// crossings, with the half-space added to the H-representation). May be empty or flat.
    ///
    /// # Errors
    /// Only [`PolytopeError::Inconsistent`] on an internal inconsistency, which would be a bug.
    pub fn clip(&self, h: &Halfspace) -> Result<Polytope, PolytopeError> {
        let tol = self.tolerance();
        let mut pts: Vec<Vector3<f64>> = Vec::new();
        for v in &self.vertices {
            if h.signed_distance(v) <= tol {
                pts.push(*v);
            }
        }
        if pts.len() == self.vertices.len() {
            return Ok(self.clone());
        }
        pts.extend(self.edge_crossings(h, tol));
        if pts.is_empty() {
            return Ok(Polytope::empty());
        }
        if self.dim != Some(3) {
            return Ok(Polytope::flat(&pts, self.scale));
        }
        let mut hs: Vec<Halfspace> = self.halfspaces().collect();
        hs.push(*h);
        let (d, _) = affine_dim(&dedupe(&pts, tol), FLAT_RTOL * self.scale);
        if d < 3 {
            return Ok(Polytope::flat(&pts, self.scale));
        }
        match Polytope::build_exact(&pts, &hs, self.scale) {
            Ok(p) => Ok(p),
            // tolerance trouble with nearly degenerate pieces: the validated hull of the same
            // points is the same set
            Err(_) => crate::hull::hull(&pts).map(|(p, _)| p),
        }
    }

    /// Points where edges cross the plane of `h` strictly (endpoints more than `tol` on either
    /// side), by linear interpolation.
    fn edge_crossings<'a>(
        &'a self,
        h: &'a Halfspace,
        tol: f64,
    ) -> impl Iterator<Item = Vector3<f64>> + 'a {
        self.edges().into_iter().filter_map(move |(a, b)| {
            let (pa, pb) = (self.vertices[a], self.vertices[b]);
            let (da, db) = (h.signed_distance(&pa), h.signed_distance(&pb));
            ((da < -tol && db > tol) || (da > tol && db < -tol))
                .then(|| pa + (pb - pa) * (da / (da - db)))
        })
    }

    /// Section by the plane `{x : n·x = b}` (given as a [`Halfspace`]): a convex polygon
    /// (possibly degenerate or empty), see [`Section`].
    pub fn section(&self, plane: &Halfspace) -> Section {
        let tol = self.tolerance();
        let mut pts: Vec<Vector3<f64>> = Vec::new();
        for v in &self.vertices {
            if plane.signed_distance(v).abs() <= tol {
                pts.push(*v);
            }
        }
        pts.extend(self.edge_crossings(plane, tol));
        Section::from_points(*plane, &pts, tol)
    }

    /// Triangulated boundary (fan per facet) for meshes and plots: `(vertices, triangles)`.
    pub fn triangles(&self) -> Vec<[usize; 3]> {
        let mut t = Vec::new();
        for f in &self.facets {
            for k in 1..f.vertices.len().saturating_sub(1) {
                t.push([f.vertices[0], f.vertices[k], f.vertices[k + 1]]);
            }
        }
        t
    }

    /// Facet polygons as coordinate lists (for plotting).
    pub fn facet_polygons(&self) -> Vec<Vec<[f64; 3]>> {
        match self.dim {
            Some(3) => self
                .facets
                .iter()
                .map(|f| {
                    f.vertices
                        .iter()
                        .map(|&i| {
                            let v = self.vertices[i];
                            [v.x, v.y, v.z]
                        })
                        .collect()
                })
                .collect(),
            Some(2) => vec![self.vertices.iter().map(|v| [v.x, v.y, v.z]).collect()],
            _ => Vec::new(),
        }
    }

    /// Wavefront OBJ text of the boundary (`v x y z` lines, then `f i j k …` 1-based facet
    /// polygons). Returns text; writing it is the caller's business (this crate does no IO).
    pub fn to_obj(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from("# tiltlab polytope\n");
        for v in &self.vertices {
            let _ = writeln!(s, "v {:.17e} {:.17e} {:.17e}", v.x, v.y, v.z);
        }
        match self.dim {
            Some(3) => {
                for f in &self.facets {
                    s.push('f');
                    for i in &f.vertices {
                        let _ = write!(s, " {}", i + 1);
                    }
                    s.push('\n');
                }
            }
            Some(2) => {
                s.push('f');
                for i in 0..self.vertices.len() {
                    let _ = write!(s, " {}", i + 1);
                }
                s.push('\n');
            }
            _ => {}
        }
        s
    }

    /// Applies `x ↦ R x` for a rotation matrix R (used by tests and the hull retries).
    pub fn rotated(&self, r: &Matrix3<f64>) -> Polytope {
        Polytope {
            dim: self.dim,
            vertices: self.vertices.iter().map(|v| r * v).collect(),
            facets: self
                .facets
                .iter()
                .map(|f| Facet {
                    normal: r * f.normal,
                    offset: f.offset,
                    vertices: f.vertices.clone(),
                    sliver: f.sliver,
                })
                .collect(),
            scale: self.scale,
        }
    }
}

/// Orders the vertices `on` of a facet with normal `n` counter-clockwise around `n`; `None` if
/// they are collinear.
fn order_facet(
    verts: &[Vector3<f64>],
    on: &[usize],
    n: &Vector3<f64>,
    tol: f64,
) -> Option<Vec<usize>> {
    let (u, w) = plane_basis(n);
    let p2: Vec<Vector2<f64>> = on
        .iter()
        .map(|&k| Vector2::new(verts[k].dot(&u), verts[k].dot(&w)))
        .collect();
    let hull = hull_2d(&p2, tol);
    if hull.len() < 3 {
        return None;
    }
    // Every vertex of the facet must be a hull vertex (they are extreme points of P).
    if hull.len() != on.len() {
        // keep collinear-dropped ones out; the polygon is still the facet
    }
    Some(hull.iter().map(|&i| on[i]).collect())
}

/// Area of a planar polygon in 3-D with unit normal `n` (absolute value).
pub(crate) fn polygon_area_3d(poly: &[Vector3<f64>], n: &Vector3<f64>) -> f64 {
    indexed_polygon_area_3d(poly.len(), |k| poly[k], n)
}

/// [`polygon_area_3d`] of the polygon `vertex(0), …, vertex(len − 1)` (no copy of the
/// vertices; the same operations in the same order, so the same value).
fn indexed_polygon_area_3d(
    len: usize,
    vertex: impl Fn(usize) -> Vector3<f64>,
    n: &Vector3<f64>,
) -> f64 {
    if len < 3 {
        return 0.0;
    }
    let o = vertex(0);
    let mut s = Vector3::zeros();
    for k in 1..len - 1 {
        s += (vertex(k) - o).cross(&(vertex(k + 1) - o));
    }
    0.5 * s.dot(n).abs()
}

/// A plane section of a polytope: a convex polygon in the plane (vertices counter-clockwise
/// around the plane's normal), possibly a segment, a point, or empty.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    plane: Halfspace,
    vertices: Vec<Vector3<f64>>,
}

impl Section {
    fn from_points(plane: Halfspace, pts: &[Vector3<f64>], tol: f64) -> Self {
        let pts = dedupe(pts, tol);
        let (u, w) = plane_basis(&plane.normal);
        let p2: Vec<Vector2<f64>> = pts
            .iter()
            .map(|p| Vector2::new(p.dot(&u), p.dot(&w)))
            .collect();
        let idx = hull_2d(&p2, tol);
        Section {
            plane,
            vertices: idx.iter().map(|&i| pts[i]).collect(),
        }
    }

    /// The cutting plane.
    pub fn plane(&self) -> &Halfspace {
        &self.plane
    }
    /// Polygon vertices (3-D), counter-clockwise around the plane normal.
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }
    /// `true` if the plane misses the polytope.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }
    /// Polygon area (0 for degenerate sections).
    pub fn area(&self) -> f64 {
        polygon_area_3d(&self.vertices, &self.plane.normal)
    }
    /// Vertices as `(x, y)` when the plane is horizontal (`n = ±e₃`), in counter-clockwise
    /// order seen from above; for other planes, coordinates in the plane basis.
    pub fn xy(&self) -> Vec<[f64; 2]> {
        let n = self.plane.normal;
        let horizontal = n.x.abs() < 1e-12 && n.y.abs() < 1e-12;
        let mut out: Vec<[f64; 2]> = if horizontal {
            self.vertices.iter().map(|v| [v.x, v.y]).collect()
        } else {
            let (u, w) = plane_basis(&n);
            self.vertices
                .iter()
                .map(|v| [v.dot(&u), v.dot(&w)])
                .collect()
        };
        if horizontal && n.z < 0.0 {
            out.reverse();
        }
        out
    }
    /// Inner radius about the plane point `c`: distance from `c` to the nearest polygon edge,
    /// 0 if `c` is not strictly inside (SPEC-NOTES §2.5; for the hover plane `c = (0, 0, mg)`).
    pub fn inner_radius(&self, c: &Vector3<f64>) -> f64 {
        let k = self.vertices.len();
        if k < 3 {
            return 0.0;
        }
        let n = self.plane.normal;
        let mut r = f64::INFINITY;
        for i in 0..k {
            let a = self.vertices[i];
            let b = self.vertices[(i + 1) % k];
            let out = (b - a).cross(&n);
            let len = out.norm();
            if len <= 0.0 {
                continue;
            }
            let d = -(c - a).dot(&(out / len));
            if d <= 0.0 {
                return 0.0;
            }
            r = r.min(d);
        }
        if r.is_finite() { r } else { 0.0 }
    }
    /// Outer radius about `c`: distance to the farthest vertex (0 if empty).
    pub fn outer_radius(&self, c: &Vector3<f64>) -> f64 {
        self.vertices
            .iter()
            .map(|v| (v - c).norm())
            .fold(0.0, f64::max)
    }
}

/// Volume of the bounded H-polytope `{x : n_i·x ≤ b_i}` by an independent route (Lasserre's
/// pyramid decomposition): `V = ⅓ Σ_i b_i A_i`, where A_i is the area of facet i, obtained by
/// clipping a square of half-side `2·radius` in the plane `n_i·x = b_i` with every other
/// half-space (Sutherland–Hodgman in the plane). No vertex enumeration and no hull: a
/// cross-check for the hull and exact routes. `radius` must bound `|x|` over the polytope.
/// Duplicate half-spaces (same plane to 1e−9 in direction and 1e−8 · radius in offset: the
/// H-representations tiltlab builds carry rounding noise ~1e−10 relative) count once; two
/// near-coincident planes must not both contribute, since their facets would overlap.
pub fn hrep_volume(halfspaces: &[Halfspace], radius: f64) -> f64 {
    let r = 2.0 * radius;
    let mut v = 0.0;
    'facets: for (i, hi) in halfspaces.iter().enumerate() {
        let n = hi.normal;
        let c = n * hi.offset;
        let (u, w) = plane_basis(&n);
        let mut poly: Vec<Vector2<f64>> = vec![
            Vector2::new(-r, -r),
            Vector2::new(r, -r),
            Vector2::new(r, r),
            Vector2::new(-r, r),
        ];
        for (j, hj) in halfspaces.iter().enumerate() {
            if j == i {
                continue;
            }
            let same_dir = hj.normal.dot(&n) > 1.0 - 1e-9;
            if same_dir && (hj.offset - hi.offset).abs() <= 1e-8 * radius.max(1.0) {
                if j < i {
                    continue 'facets; // the same facet, counted at j
                }
                continue;
            }
            // (n_j·u) s + (n_j·w) t ≤ b_j − n_j·c
            let (a, b, k) = (
                hj.normal.dot(&u),
                hj.normal.dot(&w),
                hj.offset - hj.normal.dot(&c),
            );
            let inside = |p: &Vector2<f64>| a * p.x + b * p.y - k;
            let mut out = Vec::with_capacity(poly.len() + 2);
            for m in 0..poly.len() {
                let p = poly[m];
                let q = poly[(m + 1) % poly.len()];
                let (dp, dq) = (inside(&p), inside(&q));
                if dp <= 0.0 {
                    out.push(p);
                }
                if (dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0) {
                    out.push(p + (q - p) * (dp / (dp - dq)));
                }
            }
            poly = out;
            if poly.len() < 3 {
                continue 'facets;
            }
        }
        let mut area = 0.0;
        for m in 0..poly.len() {
            let p = poly[m];
            let q = poly[(m + 1) % poly.len()];
            area += p.x * q.y - q.x * p.y;
        }
        v += hi.offset * 0.5 * area.abs();
    }
    v / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(s: f64) -> Polytope {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(Vector3::new(
                (i & 1) as f64 * s,
                ((i >> 1) & 1) as f64 * s,
                ((i >> 2) & 1) as f64 * s,
            ));
        }
        let mut hs = Vec::new();
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = 1.0;
            hs.push(Halfspace::new(e, s).expect("valid"));
            hs.push(Halfspace::new(-e, 0.0).expect("valid"));
        }
        Polytope::from_vertices_and_halfspaces(&pts, &hs).expect("cube")
    }

    #[test]
    fn cube_volume_area_euler() {
        let c = cube(2.0);
        assert_eq!(c.vertices().len(), 8);
        assert_eq!(c.facets().len(), 6);
        assert_eq!(c.euler_characteristic(), 2);
        assert!((c.volume() - 8.0).abs() < 1e-12);
        assert!((c.surface_area() - 24.0).abs() < 1e-12);
    }

    #[test]
    fn clip_and_complement_sum_to_total() {
        let c = cube(1.0);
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
    fn section_of_cube_is_hexagon() {
        let c = cube(1.0);
        let plane = Halfspace::new(Vector3::new(1.0, 1.0, 1.0), 1.5).expect("valid");
        let s = c.section(&plane);
        assert_eq!(s.vertices().len(), 6);
        // regular hexagon with side √2/2: area 3√3/2 · (1/2)
        let expected = 3.0 * 3f64.sqrt() / 2.0 * 0.5;
        assert!((s.area() - expected).abs() < 1e-12);
        let miss = c.section(&Halfspace::new(Vector3::z(), 5.0).expect("valid"));
        assert!(miss.is_empty() && miss.area() == 0.0);
    }

    #[test]
    fn inconsistent_representation_is_error() {
        let pts = [
            Vector3::zeros(),
            Vector3::x(),
            Vector3::y(),
            Vector3::z() * 2.0,
        ];
        let hs = [Halfspace::new(Vector3::z(), 1.0).expect("valid")];
        assert!(matches!(
            Polytope::from_vertices_and_halfspaces(&pts, &hs),
            Err(PolytopeError::Inconsistent { .. })
        ));
    }

    #[test]
    fn flat_inputs_are_values() {
        let pts = [
            Vector3::zeros(),
            Vector3::x(),
            Vector3::y(),
            Vector3::new(1.0, 1.0, 0.0),
        ];
        let p = Polytope::from_vertices_and_halfspaces(&pts, &[]).expect("flat");
        assert_eq!(p.dim(), Some(2));
        assert_eq!(p.volume(), 0.0);
        assert!((p.surface_area() - 1.0).abs() < 1e-14);
        let e = Polytope::from_vertices_and_halfspaces(&[], &[]).expect("empty");
        assert!(e.is_empty());
        assert_eq!(e.radial(&Vector3::z()), 0.0);
    }

    #[test]
    fn hrep_volume_of_cube_with_duplicate_and_redundant_planes() {
        let c = cube(2.0);
        let mut hs: Vec<Halfspace> = c.halfspaces().collect();
        hs.push(hs[0]);
        hs.push(Halfspace::new(Vector3::new(1.0, 1.0, 1.0), 100.0).expect("valid"));
        assert!((hrep_volume(&hs, 4.0) - 8.0).abs() < 1e-12);
    }

    /// The oriented-boundary check of the direct hull constructor accepts a cube and rejects a
    /// reversed facet (a fold), a missing facet (an open surface), a facet vertex off its plane,
    /// a vertex listed twice in a polygon and an unused vertex (V − E + F ≠ 2).
    #[test]
    fn oriented_boundary_check_rejects_folds_holes_and_off_plane_vertices() {
        let c = cube(1.0);
        let mut scratch = BoundaryScratch::default();
        let build = |verts: Vec<Vector3<f64>>, facets: Vec<Facet>, s: &mut BoundaryScratch| {
            Polytope::from_oriented_facets(verts, facets, 1.0, s)
        };
        let (v, f) = (c.vertices().to_vec(), c.facets().to_vec());
        let p = build(v.clone(), f.clone(), &mut scratch).expect("cube");
        assert!((p.volume() - 1.0).abs() < 1e-15);
        let mut folded = f.clone();
        folded[2].vertices.reverse();
        assert!(build(v.clone(), folded, &mut scratch).is_err());
        let mut open = f.clone();
        open.pop();
        assert!(build(v.clone(), open, &mut scratch).is_err());
        let mut moved = v.clone();
        moved[f[0].vertices[0]] += f[0].normal * 1e-6;
        assert!(build(moved, f.clone(), &mut scratch).is_err());
        let mut twice = f.clone();
        let first = twice[1].vertices[0];
        twice[1].vertices.push(first);
        assert!(build(v.clone(), twice, &mut scratch).is_err());
        let mut extra = v.clone();
        extra.push(Vector3::new(0.5, 0.5, 0.5));
        assert!(build(extra, f.clone(), &mut scratch).is_err());
        // the scratch still works afterwards
        assert!(build(v, f, &mut scratch).is_ok());
    }

    /// The bucketed candidate search of `dedupe` gives the greedy rule over all points (the
    /// plain sorted sweep, `dedupe_sorted` on every point): clusters of equal x, exact and near
    /// duplicates at distances around `tol`, a subnormal tolerance, a single point.
    #[test]
    fn dedupe_matches_the_greedy_sweep_over_all_points() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let tol = 1e-3;
        for trial in 0..400 {
            let n = 1 + (next() * 70.0) as usize;
            let mut pts: Vec<Vector3<f64>> = Vec::new();
            for _ in 0..n {
                let p = match pts.len() {
                    0 => Vector3::new(next(), next(), next()),
                    m => {
                        let q = pts[(next() * m as f64) as usize % m];
                        match (next() * 5.0) as usize {
                            0 => q,                                                    // duplicate
                            1 => q + Vector3::new(0.0, next(), next()),                // equal x
                            2 => q + Vector3::new(next(), next(), next()) * tol * 1.5, // near
                            3 => q + Vector3::new(tol, -tol, tol) * (next() * 2.0),    // at ±tol
                            _ => Vector3::new(next(), next(), next()),
                        }
                    }
                };
                pts.push(p);
            }
            let all: Vec<usize> = (0..pts.len()).collect();
            assert_eq!(
                dedupe(&pts, tol),
                dedupe_sorted(&pts, all, tol),
                "trial {trial}"
            );
        }
        let tiny = f64::MIN_POSITIVE * 1e-9;
        let pts = [
            Vector3::zeros(),
            Vector3::zeros(),
            Vector3::new(tiny, 0.0, 0.0),
        ];
        assert_eq!(dedupe(&pts, tiny).len(), 1);
        assert_eq!(dedupe(&pts[..1], tol).len(), 1);
        assert!(dedupe(&[], tol).is_empty());
    }

    #[test]
    fn radial_function_of_cube() {
        let c = cube(1.0);
        assert!((c.radial(&Vector3::new(1.0, 1.0, 1.0)) - 3f64.sqrt()).abs() < 1e-12);
        assert!((c.radial(&Vector3::new(1.0, 0.5, 0.0)) - 1.25f64.sqrt()).abs() < 1e-12);
        assert_eq!(c.radial(&Vector3::new(-1.0, 0.0, 1.0)), 0.0);
    }
}
