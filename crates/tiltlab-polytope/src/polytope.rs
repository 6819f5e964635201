//! The convex polytope type: a convex polytope in ℝ³ held in both representations, vertices
//! and facets (outward unit normal n, offset b, the facet's vertices in counter-clockwise order
//! seen from outside), so that `P = conv(vertices) = {x : n_f·x ≤ b_f ∀f}`, and its queries
//! (volume, surface area, containment, radial function, plane sections, OBJ export, rotation),
//! plus the half-space type and the H-representation volume [`hrep_volume`].
//!
//! Lower-dimensional polytopes (empty, a point, a segment, a flat polygon) are values of the same
//! type with [`Polytope::dim`] < 3 and volume 0 — a rank-deficient platform is data, not a crash.
//!
//! Construction routes (this module knows no hull; see the submodule `build` and [`crate::hull`]):
//! - [`Polytope::from_vertices_and_halfspaces`] (submodule `build`): the *exact* route for
//!   polytopes whose H-representation is known in closed form (zonotopes, box slices); the
//!   builder keeps the points that are vertices (active normals of rank 3) and the half-spaces
//!   that are facets (≥ 3 non-collinear active vertices), and checks the boundary (V − E + F = 2,
//!   each edge in exactly two facets);
//! - [`Polytope::from_points`] ([`crate::hull`]): the *hull* route (an in-house Quickhull first,
//!   parry and brute force as fallbacks), validated (every input point must satisfy every facet
//!   within tolerance; the in-house polytope is built directly from its oriented facet polygons
//!   and its boundary checked for a consistently oriented closed 2-manifold with V − E + F = 2);
//! - [`Polytope::clip`] ([`crate::hull`]): the exact clip of the submodule `build` (kept vertices
//!   plus edge crossings, with the half-space added to the H-representation), falling back to
//!   the validated hull of the same points where the exact builder declines.
//!
//! Volume by the divergence theorem, `V = ⅓ Σ_f A_f n_f·(x_f − c)`.

pub(crate) mod build;

use nalgebra::{Matrix3, Vector2, Vector3};

use crate::error::{PolytopeError, finite};
use crate::geometry::{
    affine_dim, dedupe, hull_2d, indexed_polygon_area_3d, plane_basis, polygon_area_3d,
};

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

/// A convex polytope in ℝ³ (possibly empty or lower-dimensional).
#[derive(Debug, Clone, PartialEq)]
pub struct Polytope {
    dim: Option<usize>,
    vertices: Vec<Vector3<f64>>,
    facets: Vec<Facet>,
    scale: f64,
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
    /// 0 if `c` is not strictly inside (docs/decisions.md, "Hover-plane section and its radii"; for the hover plane `c = (0, 0, mg)`).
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
pub(crate) mod tests {
    use super::*;

    /// The cube `[0, s]³` by the exact builder.
    pub(crate) fn cube(s: f64) -> Polytope {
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
    fn hrep_volume_of_cube_with_duplicate_and_redundant_planes() {
        let c = cube(2.0);
        let mut hs: Vec<Halfspace> = c.halfspaces().collect();
        hs.push(hs[0]);
        hs.push(Halfspace::new(Vector3::new(1.0, 1.0, 1.0), 100.0).expect("valid"));
        assert!((hrep_volume(&hs, 4.0) - 8.0).abs() < 1e-12);
    }

    #[test]
    fn radial_function_of_cube() {
        let c = cube(1.0);
        assert!((c.radial(&Vector3::new(1.0, 1.0, 1.0)) - 3f64.sqrt()).abs() < 1e-12);
        assert!((c.radial(&Vector3::new(1.0, 0.5, 0.0)) - 1.25f64.sqrt()).abs() < 1e-12);
        assert_eq!(c.radial(&Vector3::new(-1.0, 0.0, 1.0)), 0.0);
    }
}
