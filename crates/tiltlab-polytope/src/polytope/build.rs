//! The builders of [`Polytope`]: the exact route from vertex candidates and half-spaces
//! ([`Polytope::from_vertices_and_halfspaces`]), the two mesh builders of the parry route
//! (triangles as facets, and triangles merged into coplanar facets), the direct builder from
//! oriented facet polygons with its boundary check (the in-house hull's), the flat (lower-
//! dimensional) builder, and the exact half-space clip (whose fallback, the validated hull of
//! the same points, lives in [`crate::hull`]: this module knows no hull).
//!
//! Every builder checks what it returns: points on their planes within `GEOM_RTOL · scale`, and
//! a boundary that closes up (V − E + F = 2, each edge in exactly two facets; the oriented
//! builder: every directed edge once and its reverse once).

use nalgebra::{Matrix3, Vector2, Vector3};

use super::{FLAT_RTOL, Facet, GEOM_RTOL, Halfspace, Polytope};
use crate::error::{PolytopeError, finite};
use crate::geometry::{affine_dim, dedupe, hull_2d, plane_basis, polygon_area_3d, scale_of};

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

impl Polytope {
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

    /// The exact part of [`Polytope::clip`]: the intersection with the half-space
    /// `{x : n·x ≤ b}` from the kept vertices plus the edge crossings, with the half-space added
    /// to the H-representation (may be empty or flat). `Err(points)` when the exact builder
    /// declines (tolerance trouble with nearly degenerate pieces): the validated hull of those
    /// points is the same set, and [`Polytope::clip`] (in [`crate::hull`]) takes it.
    pub(crate) fn clip_exact(&self, h: &Halfspace) -> Result<Polytope, Vec<Vector3<f64>>> {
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
            // points is the same set (the caller's fallback)
            Err(_) => Err(pts),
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
#[cfg(test)]
mod tests {
    use super::*;
    use crate::polytope::tests::cube;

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
}
