//! In-house 3-D convex hull for small point sets (up to a few hundred points): Quickhull
//! (Barber, Dobkin & Huhdanpaa 1996) in `f64` with a scale-relative tolerance, followed by
//! coplanar-facet merging. It is the first attempt of the validated hull route
//! ([`crate::hull::hull`]); it is never trusted on its own.
//!
//! # Algorithm
//! 1. **Scale and degeneracy.** `scale` = the largest coordinate magnitude (at least the spread).
//!    Points are shifted to the centre of their bounding box. An initial simplex is grown from the
//!    extreme points along the axes: the farthest pair, the point farthest from their line, the
//!    point farthest from that plane. A step that gains less than [`SIMPLEX_RTOL`] · scale
//!    (too thin for the predicates) gives [`Shape::Flat`] with that affine dimension (0 for
//!    identical points or fewer than two), so the caller can use the crate's flat handling
//!    ([`crate::polytope::Polytope`]'s flat values). Whether a set is flat at
//!    [`crate::polytope::FLAT_RTOL`] · scale is decided by the caller before (the hull route's
//!    `affine_dim`), not here: the kernel hulls every set the route calls 3-D.
//!    Non-finite coordinates are [`QuickhullError::NonFinite`].
//! 2. **Quickhull.** Every point is put in the *outside set* of the first face it lies more than
//!    ε = [`PLANE_RTOL`] · scale above (intrusive linked lists, no per-face allocation). Faces
//!    are processed in creation order; a face with a non-empty outside set adds its farthest
//!    point `p`: the faces visible from `p` (signed distance > ε) are found by a depth-first
//!    search from that face over face adjacency, their boundary (the *horizon*) must be one
//!    simple cycle, the visible faces are replaced by the cone of triangles from `p` to the
//!    horizon, and the points of the removed outside sets are re-assigned to the new faces (or
//!    dropped as inside). Points within ε of a face are never added: coplanar and duplicate
//!    points do not create faces. A point whose visible region is not a disk (possible only
//!    through the tolerance) is left out if it is within [`SKIP_RTOL`] · scale of its face, else
//!    the hull is abandoned. Face planes are computed from the two shortest edges of each
//!    triangle (the smallest cross-product rounding).
//! 3. **Coplanar-facet merging.** Unassigned triangles (in creation order) seed a facet that
//!    grows across every edge where each triangle's far vertex lies within [`COPLANAR_RTOL`] ·
//!    scale of the other's plane (facing the same side). The facet's plane is that of its
//!    largest triangle, and the facet is kept only if every vertex lies within the same
//!    tolerance of that plane (no drift along a chain), its boundary is one simple cycle, and
//!    the polygon is convex (no vertex more than the tolerance to the right of its predecessor
//!    edge); otherwise its triangles stay separate facets. A polygon vertex on exactly two
//!    facets and on the line through its neighbours (a point on an edge, not a vertex) is then
//!    removed from both polygons; a triangle left with two vertices by that (a sliver whose third
//!    vertex lay on its opposite edge, merged with neither neighbour) is no facet and is
//!    removed, its neighbours then meeting along the remaining edge. The facets' polygons
//!    (outward normals, counter-clockwise seen from outside) are the output, as planes and vertex cycles ([`QuickhullScratch::facet`]) or as
//!    a [`crate::polytope::Polytope`] built from them directly ([`QuickhullScratch::polytope`]); the
//!    fan triangulation is built only on request ([`QuickhullScratch::triangles`], for the fallback
//!    builders).
//!
//! # Tolerances
//! - ε = [`PLANE_RTOL`] · scale = 1e−11 · scale: a point that close to a face is "on" it. The
//!   rounding of a signed distance is ~1e−15 · scale, so ε leaves four orders of margin; a point
//!   dropped within ε of the hull moves the boundary by at most ε, two orders below the
//!   validation tolerance [`crate::polytope::GEOM_RTOL`] · scale = 1e−9 · scale.
//! - Coplanar merging and the edge-point test at [`COPLANAR_RTOL`] · scale = 1e−10 · scale:
//!   merged facets are planar to a tenth of the validation tolerance.
//! - Left-out points ([`SKIP_RTOL`]): at most 1e−10 · scale outside.
//! - [`QuickhullScratch::compute_fine`] runs the same algorithm with ε = [`FINE_PLANE_RTOL`] · scale
//!   = 1e−14 · scale: with the usual ε a point up to ε above a horizon face can leave a sliver
//!   cone face (height h ≪ length L) folded by ε, i.e. its plane tilted by ~ε/h, with points L
//!   away ~ε·L/h outside it (1.7e−8 · scale measured on near-flat zero-moment polytopes). The
//!   hull route uses it only for a hull the plain kernel produced and the point test rejected.
//! - [`QuickhullScratch::compute_precise`] runs it (either ε) with every face plane from a
//!   compensated cross product ([`crate::geometry::cross_precise`]) instead of the plain one of
//!   the two shortest edges, which is off by ~1e−16 · L/h on a sliver face of height h and
//!   length L (the midpoint of a doubled zonotope edge ~1e−10 · scale off its segment left a
//!   sliver whose own vertices were 2–4 × the validation tolerance off its plain plane). The
//!   hull route uses it only as its last resort, after every other attempt was rejected.
//!
//! # Validation contract
//! Nothing here is returned to users unvalidated. The caller ([`crate::hull`]) first takes the
//! polytope built straight from the merged facets ([`QuickhullScratch::polytope`]); its boundary is
//! checked when it is built (`Polytope::check_oriented_boundary`: every facet vertex within
//! `GEOM_RTOL · scale` of its plane, every polygon counter-clockwise about its outward normal,
//! every directed edge once and its reverse once, V − E + F = 2), and it is accepted only if
//! **every input point satisfies every facet inequality** within `GEOM_RTOL · scale`
//! ([`QuickhullScratch::count_violations`]). If not, the builders of the parry attempt get the same
//! facets — from the fan triangles (`Polytope::from_triangles_merged`: closed 2-manifold,
//! V − E + F = 2, facet vertices on their planes), else from the facet planes
//! (`from_vertices_and_halfspaces`) — and their results must pass the same point test and
//! boundary check ([`QuickhullScratch::oriented_surface`]; the mesh builder turns every triangle
//! outward, which would hide a fold and count its area with the wrong sign). Any failure sends
//! the points on to the parry → rotated parry → brute-force chain. Numerical trouble inside the
//! algorithm (a horizon or facet boundary that is not one simple cycle, a zero-area triangle) is
//! reported as [`QuickhullError::Topology`], never papered over.
//!
//! # Cost
//! For the 64 subset sums of a hexarotor (63 distinct points, 32 hull vertices, 30
//! parallelogram facets) the kernel creates ~105 triangles in ~28 point insertions. The cone of
//! a new point is appended as consecutive faces (a zero-area cone face truncates them again
//! before anything else changed), and the orphaned outside points are re-assigned while the
//! visible faces' lists are walked, so an insertion pushes nothing but the new faces.

//! # Allocation
//! All working memory lives in a [`QuickhullScratch`] that the caller keeps (the hull route holds one
//! per thread), so a sweep allocates nothing per hull here once the buffers have grown, except
//! the returned [`crate::polytope::Polytope`] itself ([`QuickhullScratch::polytope`]: its vertex list,
//! its facet list and one index list per facet; the boundary check's buffers are in the
//! scratch).

use nalgebra::Vector3;

use crate::PolytopeError;
use crate::geometry::{P3, cross, cross_precise, dot, initial_simplex, norm2, sub};
use crate::polytope::build::BoundaryScratch;
use crate::polytope::{Facet, Polytope};

/// Relative visibility tolerance: a point counts as outside a face when its signed distance
/// exceeds `PLANE_RTOL · scale`.
pub(crate) const PLANE_RTOL: f64 = 1e-11;

/// Relative height below which the initial simplex is degenerate for the kernel's predicates
/// ([`Shape::Flat`]). Flatness at [`crate::polytope::FLAT_RTOL`] is the caller's decision
/// (the hull route's `affine_dim`, before the kernel runs): a second, greedy estimate here (from
/// axis-extreme points, with another scale) disagreed with it on sets just above that threshold
/// and declared 3-D pancakes flat, so the route fell through to parry and brute force, which
/// failed on them.
pub(crate) const SIMPLEX_RTOL: f64 = 1e-10;

/// Visibility tolerance of [`QuickhullScratch::compute_fine`], relative to the scale: the rounding
/// level of a signed distance (~1e−15 · scale) times ten.
pub(crate) const FINE_PLANE_RTOL: f64 = 1e-14;

/// Relative coplanarity tolerance of facet merging: neighbouring triangles merge when each one's
/// far vertex lies within `COPLANAR_RTOL · scale` of the other's plane, and a merged facet is
/// kept when all its vertices lie that close to the plane of its largest triangle.
pub(crate) const COPLANAR_RTOL: f64 = 1e-10;

/// Relative distance up to which a point whose visible region is not a disk is left out of the
/// hull (it lies at most that far outside; a tenth of the validation tolerance).
pub(crate) const SKIP_RTOL: f64 = 1e-10;

/// Largest number of points accepted (indices are `u32`; the algorithm is meant for far fewer).
pub(crate) const MAX_POINTS: usize = 1 << 24;

/// "No index" marker.
const NONE: u32 = u32::MAX;

/// Outcome of [`QuickhullScratch::compute`] on finite input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shape {
    /// A full-dimensional hull: facets and triangles are available from the scratch.
    Solid,
    /// The points span fewer than 3 dimensions within `SIMPLEX_RTOL · scale` (the caller decides
    /// flatness at `FLAT_RTOL`): `dim` is their affine dimension (0 also for an empty set).
    /// Nothing is computed; use the flat handling.
    Flat {
        /// Affine dimension, 0..=2.
        dim: usize,
    },
}

/// Failures of [`QuickhullScratch::compute`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum QuickhullError {
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// Index of the offending point.
        index: usize,
    },
    /// More than [`MAX_POINTS`] points.
    TooMany {
        /// Number of points given.
        n_points: usize,
    },
    /// Rounding made the tolerance-based predicates inconsistent (a horizon or a facet boundary
    /// that is not one simple cycle, a zero-area face): no hull is claimed.
    Topology {
        /// Which stage detected it.
        stage: &'static str,
    },
}

/// A triangle of the working hull.
#[derive(Debug, Clone, Copy)]
struct Face {
    /// Vertices, counter-clockwise seen from outside.
    v: [u32; 3],
    /// `adj[k]`: the face across edge `v[k] → v[k+1]`.
    adj: [u32; 3],
    /// `adj_e[k]`: the index of that edge in `adj[k]`.
    adj_e: [u8; 3],
    /// Outward unit normal (local coordinates).
    n: P3,
    /// Offset: the face lies in `n·x = off` (local coordinates).
    off: f64,
    /// Twice the area.
    area2: f64,
    /// Head of the outside-set list (into `QuickhullScratch::next`).
    head: u32,
    /// Farthest outside point and its distance.
    far: u32,
    far_d: f64,
    alive: bool,
    /// Visit mark of the visibility search.
    mark: u32,
}

impl Face {
    /// A live face with an empty outside set: vertices, neighbours and their edge indices, and
    /// its plane `(unit normal, offset, twice the area)`.
    #[inline]
    fn new(v: [u32; 3], adj: [u32; 3], adj_e: [u8; 3], plane: (P3, f64, f64)) -> Self {
        let (n, off, area2) = plane;
        Face {
            v,
            adj,
            adj_e,
            n,
            off,
            area2,
            head: NONE,
            far: NONE,
            far_d: 0.0,
            alive: true,
            mark: 0,
        }
    }
}

/// A horizon edge `a → b` (as in the visible face), the non-visible face `g` across it and the
/// index of that edge in `g`.
#[derive(Debug, Clone, Copy)]
struct HorizonEdge {
    a: u32,
    b: u32,
    g: u32,
    j: u8,
}

/// Reusable working memory and output of the in-house hull (see the module docs).
#[derive(Debug, Default, Clone)]
pub(crate) struct QuickhullScratch {
    /// Points in local (shifted) coordinates.
    p: Vec<P3>,
    /// Original coordinates, structure of arrays (for the validation sweep).
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    /// Shift: local = original − centre.
    centre: P3,
    scale: f64,
    /// Outside-set links, per point.
    next: Vec<u32>,
    faces: Vec<Face>,
    stack: Vec<u32>,
    visible: Vec<u32>,
    horizon: Vec<HorizonEdge>,
    /// Per vertex: the horizon edge starting at it (`NONE` between searches).
    hz_start: Vec<u32>,
    mark: u32,
    // ---- merging and output ----
    group: Vec<u32>,
    members: Vec<u32>,
    bedges: Vec<(u32, u32)>,
    /// Per-vertex marks of the facet-boundary check, and the current mark.
    vmark: Vec<u32>,
    vstamp: u32,
    /// Per vertex: number of facets whose boundary it is on.
    vcount: Vec<u32>,
    /// Facet polygons, concatenated; facet `k` is `cyc[cyc_start[k]..cyc_start[k+1]]`.
    cyc: Vec<u32>,
    cyc_start: Vec<u32>,
    tmp_cyc: Vec<u32>,
    tmp_starts: Vec<u32>,
    /// Facet planes (local coordinates).
    planes: Vec<(P3, f64)>,
    tris: Vec<[usize; 3]>,
    /// Per input point: its index among the hull's vertices (`NONE` if not a vertex).
    vmap: Vec<u32>,
    /// Buffers of the boundary check of a built polytope.
    boundary: BoundaryScratch,
    /// Whether the last `compute` gave a solid (the outputs are valid).
    solid: bool,
    /// Whether face planes are computed with [`cross_precise`] (the last `compute` was
    /// [`Self::compute_precise`]).
    precise: bool,
}

impl QuickhullScratch {
    /// Empty scratch; buffers grow on first use and are kept.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// Convex hull of `points` (see the module docs). On [`Shape::Solid`] the facets
    /// ([`Self::facet_count`], [`Self::facet`]) and their fan triangulation
    /// ([`Self::triangles`], indices into `points`) are available until the next call.
    ///
    /// # Errors
    /// [`QuickhullError::NonFinite`], [`QuickhullError::TooMany`], or
    /// [`QuickhullError::Topology`] when rounding defeats the tolerance-based predicates.
    pub(crate) fn compute(&mut self, points: &[Vector3<f64>]) -> Result<Shape, QuickhullError> {
        self.compute_with(points, PLANE_RTOL)
    }

    /// [`Self::compute`] with the visibility tolerance ε lowered to [`FINE_PLANE_RTOL`] · scale
    /// (the rounding level). With the usual ε a point up to ε above a face on the horizon
    /// leaves that face standing next to the new cone; where the cone face there is a sliver
    /// (height h ≪ its length L, as on the rims of near-flat sets with clustered points) the
    /// fold of ε tilts the sliver's plane by ~ε/h, and points L away end up ~ε·L/h outside it —
    /// measured 1.7e−8 · scale (17 × the validation tolerance) on a zero-moment polytope
    /// 1.5e−4 · scale thick. The hull route calls this only after the plain hull failed its
    /// point test (more coplanar points become vertices, so more faces to merge).
    ///
    /// # Errors
    /// As [`Self::compute`].
    pub(crate) fn compute_fine(
        &mut self,
        points: &[Vector3<f64>],
    ) -> Result<Shape, QuickhullError> {
        self.compute_with(points, FINE_PLANE_RTOL)
    }

    /// [`Self::compute`] (`fine`: [`Self::compute_fine`]) with every face plane computed from a
    /// compensated cross product ([`cross_precise`]) instead of the plain one of the two shortest
    /// edges: a sliver face (height h ≪ length L, e.g. next to the midpoint of a doubled
    /// zonotope edge a little off the segment of its ends) gets its plane to the rounding of
    /// the result, not ~1e−16 · L/h off (which left the sliver's own vertices more than the
    /// validation tolerance off its plane). Slower; the hull route's last resort only.
    ///
    /// # Errors
    /// As [`Self::compute`].
    pub(crate) fn compute_precise(
        &mut self,
        points: &[Vector3<f64>],
        fine: bool,
    ) -> Result<Shape, QuickhullError> {
        self.precise = true;
        let r = self.compute_with(points, if fine { FINE_PLANE_RTOL } else { PLANE_RTOL });
        self.precise = false;
        r
    }

    /// The kernel with visibility tolerance ε = `eps_rtol` · scale.
    fn compute_with(
        &mut self,
        points: &[Vector3<f64>],
        eps_rtol: f64,
    ) -> Result<Shape, QuickhullError> {
        self.solid = false;
        self.tris.clear();
        self.cyc.clear();
        self.cyc_start.clear();
        self.planes.clear();
        let n = points.len();
        if n > MAX_POINTS {
            return Err(QuickhullError::TooMany { n_points: n });
        }
        // bounding box; `0 · c` is NaN exactly for a NaN or infinite `c`, so one sum flags any
        // non-finite coordinate without a branch per coordinate (its index is then looked up)
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        let mut poison = 0.0;
        for q in points {
            for k in 0..3 {
                let c = q[k];
                poison += 0.0 * c;
                lo[k] = if c < lo[k] { c } else { lo[k] };
                hi[k] = if c > hi[k] { c } else { hi[k] };
            }
        }
        if poison.is_nan() {
            let index = points
                .iter()
                .position(|q| q.iter().any(|c| !c.is_finite()))
                .unwrap_or(0);
            return Err(QuickhullError::NonFinite { index });
        }
        if n < 2 {
            return Ok(Shape::Flat { dim: 0 });
        }
        let mut scale: f64 = f64::MIN_POSITIVE;
        for k in 0..3 {
            scale = scale.max(lo[k].abs()).max(hi[k].abs()).max(hi[k] - lo[k]);
        }
        self.scale = scale;
        let centre = [
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        ];
        self.centre = centre;
        self.p.clear();
        self.p.extend(
            points
                .iter()
                .map(|q| [q.x - centre[0], q.y - centre[1], q.z - centre[2]]),
        );
        self.xs.clear();
        self.xs.extend(points.iter().map(|q| q.x));
        self.ys.clear();
        self.ys.extend(points.iter().map(|q| q.y));
        self.zs.clear();
        self.zs.extend(points.iter().map(|q| q.z));
        self.next.clear();
        self.next.resize(n, NONE);
        self.hz_start.clear();
        self.hz_start.resize(n, NONE);
        self.faces.clear();
        let flat_tol = SIMPLEX_RTOL * scale;
        let simplex = match initial_simplex(&self.p, flat_tol) {
            Ok(s) => s,
            Err(dim) => return Ok(Shape::Flat { dim }),
        };
        let eps = eps_rtol * scale;
        self.build_simplex(simplex)?;
        // initial outside sets
        for i in 0..n as u32 {
            if simplex.contains(&i) {
                continue;
            }
            let q = self.p[i as usize];
            for f in 0..4u32 {
                let face = &self.faces[f as usize];
                let d = dot(face.n, q) - face.off;
                if d > eps {
                    self.push_outside(f, i, d);
                    break;
                }
            }
        }
        let max_faces = 8 * n + 16;
        let skip_tol = SKIP_RTOL * scale;
        self.main_loop(eps, skip_tol, max_faces)?;
        self.merge_facets(COPLANAR_RTOL * scale)?;
        self.solid = true;
        Ok(Shape::Solid)
    }

    /// The Quickhull main loop over the faces with non-empty outside sets (see the module docs).
    fn main_loop(
        &mut self,
        eps: f64,
        skip_tol: f64,
        max_faces: usize,
    ) -> Result<(), QuickhullError> {
        // faces are appended, points only move to newer faces, so one pass suffices
        let mut fi = 0;
        while fi < self.faces.len() {
            let f = &self.faces[fi];
            if !f.alive || f.head == NONE {
                fi += 1;
                continue;
            }
            let (far, far_d) = (f.far, f.far_d);
            match self.add_point(far, fi as u32, eps) {
                Ok(()) => fi += 1, // face `fi` is now inside
                // the visible region of a point barely outside is not a disk: leave the point out
                // (it is at most `skip_tol` outside) and go on with the face's other points
                Err(QuickhullError::Topology { .. }) if far_d <= skip_tol => {
                    self.drop_outside(fi as u32, far);
                }
                Err(e) => return Err(e),
            }
            if self.faces.len() > max_faces {
                return Err(QuickhullError::Topology {
                    stage: "face count",
                });
            }
        }
        Ok(())
    }

    /// Plane of the triangle `(a, b, c)` (counter-clockwise seen from the side the normal points
    /// to), from its two shortest edges (the smallest cross-product rounding): `(unit normal,
    /// offset, twice the area)`; twice the area is 0 for a degenerate triangle.
    #[inline]
    fn plane(&self, v: [u32; 3]) -> (P3, f64, f64) {
        let (a, b, c) = (
            self.p[v[0] as usize],
            self.p[v[1] as usize],
            self.p[v[2] as usize],
        );
        let (ab, bc, ca) = (sub(b, a), sub(c, b), sub(a, c));
        let (lab, lbc, lca) = (norm2(ab), norm2(bc), norm2(ca));
        // the cross product at the vertex opposite the longest edge (all three are the same
        // vector in exact arithmetic); the two edges are selected first, then one product
        let (e0, e1) = if lab >= lbc && lab >= lca {
            (bc, ca)
        } else if lbc >= lca {
            (ca, ab)
        } else {
            (ab, bc)
        };
        let n = if self.precise {
            cross_precise(a, b, c)
        } else {
            cross(e0, e1)
        };
        let len = norm2(n).sqrt();
        if len > 0.0 && len.is_finite() {
            let inv = 1.0 / len;
            let u = [n[0] * inv, n[1] * inv, n[2] * inv];
            let off = (dot(u, a) + dot(u, b) + dot(u, c)) * (1.0 / 3.0);
            (u, off, len)
        } else {
            ([0.0; 3], 0.0, 0.0)
        }
    }

    fn new_face(&mut self, v: [u32; 3]) -> Result<u32, QuickhullError> {
        let plane = self.plane(v);
        self.push_face(v, plane)
    }

    /// Appends a face with a precomputed plane.
    #[inline]
    fn push_face(&mut self, v: [u32; 3], plane: (P3, f64, f64)) -> Result<u32, QuickhullError> {
        let (n, off, area2) = plane;
        if area2 <= 0.0 {
            return Err(QuickhullError::Topology {
                stage: "zero-area face",
            });
        }
        let id = self.faces.len() as u32;
        self.faces
            .push(Face::new(v, [NONE; 3], [0; 3], (n, off, area2)));
        Ok(id)
    }

    fn build_simplex(&mut self, s: [u32; 4]) -> Result<(), QuickhullError> {
        let [a, mut b, mut c, d] = s;
        let (pa, pb, pc, pd) = (
            self.p[a as usize],
            self.p[b as usize],
            self.p[c as usize],
            self.p[d as usize],
        );
        if dot(cross(sub(pb, pa), sub(pc, pa)), sub(pd, pa)) > 0.0 {
            std::mem::swap(&mut b, &mut c);
        }
        // d is below (a, b, c): these four are counter-clockwise seen from outside
        for v in [[a, b, c], [a, d, b], [b, d, c], [c, d, a]] {
            self.new_face(v)?;
        }
        for f in 0..4 {
            for k in 0..3 {
                let (va, vb) = (self.faces[f].v[k], self.faces[f].v[(k + 1) % 3]);
                for g in 0..4 {
                    if g == f {
                        continue;
                    }
                    let gv = self.faces[g].v;
                    if let Some(j) = (0..3).find(|&j| gv[j] == vb && gv[(j + 1) % 3] == va) {
                        self.faces[f].adj[k] = g as u32;
                        self.faces[f].adj_e[k] = j as u8;
                    }
                }
            }
        }
        if self.faces.iter().any(|f| f.adj.contains(&NONE)) {
            return Err(QuickhullError::Topology { stage: "simplex" });
        }
        Ok(())
    }

    #[inline]
    fn push_outside(&mut self, f: u32, i: u32, d: f64) {
        let face = &mut self.faces[f as usize];
        self.next[i as usize] = face.head;
        face.head = i;
        if face.far == NONE || d > face.far_d {
            face.far = i;
            face.far_d = d;
        }
    }

    /// Removes point `i` from the outside set of face `f` and recomputes its farthest point.
    fn drop_outside(&mut self, f: u32, i: u32) {
        let (mut prev, mut cur) = (NONE, self.faces[f as usize].head);
        let (mut far, mut far_d) = (NONE, 0.0);
        while cur != NONE {
            let nx = self.next[cur as usize];
            if cur == i {
                if prev == NONE {
                    self.faces[f as usize].head = nx;
                } else {
                    self.next[prev as usize] = nx;
                }
            } else {
                let face = &self.faces[f as usize];
                let d = dot(face.n, self.p[cur as usize]) - face.off;
                if far == NONE || d > far_d {
                    (far, far_d) = (cur, d);
                }
                prev = cur;
            }
            cur = nx;
        }
        let face = &mut self.faces[f as usize];
        (face.far, face.far_d) = (far, far_d);
    }

    /// Adds point `eye` (outside face `f0`) to the hull; on error nothing has changed.
    fn add_point(&mut self, eye: u32, f0: u32, eps: f64) -> Result<(), QuickhullError> {
        let q = self.p[eye as usize];
        self.mark = self.mark.wrapping_add(2);
        if self.mark < 2 {
            // wrapped: clear the marks
            for f in &mut self.faces {
                f.mark = 0;
            }
            self.mark = 2;
        }
        let (vis, hid) = (self.mark, self.mark + 1);
        self.visible.clear();
        self.horizon.clear();
        self.stack.clear();
        self.stack.push(f0);
        self.faces[f0 as usize].mark = vis;
        while let Some(f) = self.stack.pop() {
            self.visible.push(f);
            let (fv, fadj, fadj_e) = {
                let face = &self.faces[f as usize];
                (face.v, face.adj, face.adj_e)
            };
            for k in 0..3 {
                let g = fadj[k];
                let gm = self.faces[g as usize].mark;
                if gm == vis {
                    continue;
                }
                let is_visible = gm != hid && {
                    let gf = &self.faces[g as usize];
                    dot(gf.n, q) - gf.off > eps
                };
                if is_visible {
                    self.faces[g as usize].mark = vis;
                    self.stack.push(g);
                } else {
                    self.faces[g as usize].mark = hid;
                    let j = fadj_e[k];
                    self.horizon.push(HorizonEdge {
                        a: fv[k],
                        b: fv[(k + 1) % 3],
                        g,
                        j,
                    });
                }
            }
        }
        let result = self.replace_visible(eye, eps);
        for h in &self.horizon {
            self.hz_start[h.a as usize] = NONE;
        }
        result
    }

    /// Checks the horizon, replaces the visible faces by the cone from `eye`, re-assigns the
    /// orphaned outside points.
    fn replace_visible(&mut self, eye: u32, eps: f64) -> Result<(), QuickhullError> {
        let bad = |stage| Err(QuickhullError::Topology { stage });
        // one simple cycle
        for (k, h) in self.horizon.iter().enumerate() {
            let s = &mut self.hz_start[h.a as usize];
            if *s != NONE {
                return bad("horizon pinched");
            }
            *s = k as u32;
        }
        let Some(first) = self.horizon.first() else {
            return bad("empty horizon");
        };
        let (start, mut cur, mut steps) = (first.a, first.b, 1usize);
        while cur != start {
            let h = self.hz_start[cur as usize];
            if h == NONE || steps > self.horizon.len() {
                return bad("horizon open");
            }
            cur = self.horizon[h as usize].b;
            steps += 1;
        }
        if steps != self.horizon.len() {
            return bad("horizon has several loops");
        }
        // The cone, appended after the existing faces (so its faces have the consecutive ids
        // `base + k`, k the horizon edge); a zero-area cone face truncates them again before
        // anything else has changed.
        let base = self.faces.len();
        for k in 0..self.horizon.len() {
            let h = self.horizon[k];
            let (n, off, area2) = self.plane([h.a, h.b, eye]);
            if area2 <= 0.0 {
                self.faces.truncate(base);
                return bad("zero-area face");
            }
            self.faces.push(Face::new(
                [h.a, h.b, eye],
                [h.g, NONE, NONE],
                [h.j, 0, 0],
                (n, off, area2),
            ));
        }
        let new_faces = base as u32..self.faces.len() as u32;
        for (k, nf) in new_faces.clone().enumerate() {
            let h = self.horizon[k];
            let g = &mut self.faces[h.g as usize];
            g.adj[h.j as usize] = nf;
            g.adj_e[h.j as usize] = 0;
            // the cone face after this one shares the edge (b, eye)
            let m = base as u32 + self.hz_start[h.b as usize];
            let face = &mut self.faces[nf as usize];
            face.adj[1] = m;
            face.adj_e[1] = 2;
            let face = &mut self.faces[m as usize];
            face.adj[2] = nf;
            face.adj_e[2] = 1;
        }
        // remove the visible faces; their outside points (the orphans, in list order) go to the
        // first new face they are outside of, or are dropped as inside
        for v in 0..self.visible.len() {
            let face = &mut self.faces[self.visible[v] as usize];
            face.alive = false;
            let mut i = face.head;
            face.head = NONE;
            while i != NONE {
                let after = self.next[i as usize];
                if i != eye {
                    let q = self.p[i as usize];
                    for nf in new_faces.clone() {
                        let face = &self.faces[nf as usize];
                        let d = dot(face.n, q) - face.off;
                        if d > eps {
                            self.push_outside(nf, i, d);
                            break;
                        }
                    }
                }
                i = after;
            }
        }
        Ok(())
    }

    /// Groups coplanar triangles into facets, extracts their boundary polygons, drops vertices
    /// on only two facets that lie on their common edge, and fan-triangulates the polygons.
    ///
    /// A group grows across an edge when each triangle's far vertex lies within `ctol` of the
    /// other's plane (facing the same side); the group's plane is then that of its largest
    /// triangle, and every vertex of the group must lie within `ctol` of it (no drift along a
    /// chain), else the group is split back into its triangles.
    fn merge_facets(&mut self, ctol: f64) -> Result<(), QuickhullError> {
        self.group.clear();
        self.group.resize(self.faces.len(), NONE);
        self.vmark.resize(self.p.len(), 0);
        self.cyc.clear();
        self.cyc_start.clear();
        self.planes.clear();
        // group ids are distinct from facet indices: a group that is split keeps its id
        let mut next_gid = 0u32;
        for seed in 0..self.faces.len() as u32 {
            let sf = &self.faces[seed as usize];
            if !sf.alive || self.group[seed as usize] != NONE {
                continue;
            }
            let gid = next_gid;
            next_gid += 1;
            self.group[seed as usize] = gid;
            self.members.clear();
            self.stack.clear();
            self.stack.push(seed);
            let mut best = seed;
            while let Some(f) = self.stack.pop() {
                self.members.push(f);
                let face = &self.faces[f as usize];
                let (fv, fadj, fadj_e, fn_, foff) =
                    (face.v, face.adj, face.adj_e, face.n, face.off);
                if face.area2 > self.faces[best as usize].area2 {
                    best = f;
                }
                for k in 0..3 {
                    let g = fadj[k];
                    if self.group[g as usize] != NONE {
                        continue;
                    }
                    let gf = &self.faces[g as usize];
                    // far vertices: of f opposite edge k, of g opposite the shared edge
                    let vf = fv[(k + 2) % 3];
                    let vg = gf.v[(fadj_e[k] as usize + 2) % 3];
                    let on = dot(gf.n, fn_) > 0.0
                        && (dot(fn_, self.p[vg as usize]) - foff).abs() <= ctol
                        && (dot(gf.n, self.p[vf as usize]) - gf.off).abs() <= ctol;
                    if on {
                        self.group[g as usize] = gid;
                        self.stack.push(g);
                    }
                }
            }
            let (bn, boff) = (self.faces[best as usize].n, self.faces[best as usize].off);
            let planar = self.members.len() == 1
                || self.members.iter().all(|&f| {
                    self.faces[f as usize]
                        .v
                        .iter()
                        .all(|&v| (dot(bn, self.p[v as usize]) - boff).abs() <= ctol)
                });
            if self.members.len() > 1 && planar && self.push_group_cycle(gid, bn, ctol) {
                self.planes.push((bn, boff));
            } else {
                // a single triangle, a drifting chain, or a group that is not a disk: its
                // triangles are facets
                for m in 0..self.members.len() {
                    let f = self.faces[self.members[m] as usize];
                    self.cyc_start.push(self.cyc.len() as u32);
                    self.cyc.extend_from_slice(&f.v);
                    self.planes.push((f.n, f.off));
                }
            }
        }
        self.cyc_start.push(self.cyc.len() as u32);
        self.drop_edge_points(ctol)?;
        Ok(())
    }

    /// Appends the boundary of group `gid` (its triangles in `members`, plane normal `n`) to the
    /// facet polygons if it is one simple cycle and convex (no vertex more than `ctol` to the
    /// right of the line through its predecessors); returns `false` (appending nothing)
    /// otherwise. A non-convex polygon would give inverted fan triangles.
    fn push_group_cycle(&mut self, gid: u32, n: P3, ctol: f64) -> bool {
        let begin = self.cyc.len();
        let n_boundary = match self.push_pair_cycle() {
            Some(len) => len,
            None => {
                self.bedges.clear();
                for &f in &self.members {
                    let face = &self.faces[f as usize];
                    for k in 0..3 {
                        if self.group[face.adj[k] as usize] != gid {
                            self.bedges.push((face.v[k], face.v[(k + 1) % 3]));
                        }
                    }
                }
                let Some(&(start, mut cur)) = self.bedges.first() else {
                    return false;
                };
                self.cyc.push(start);
                while cur != start {
                    let next = self.bedges.iter().find(|e| e.0 == cur).map(|e| e.1);
                    match next {
                        Some(nx) if self.cyc.len() - begin < self.bedges.len() => {
                            self.cyc.push(cur);
                            cur = nx;
                        }
                        _ => {
                            self.cyc.truncate(begin);
                            return false;
                        }
                    }
                }
                self.bedges.len()
            }
        };
        // one loop through every boundary edge, no vertex twice
        self.vstamp = self.vstamp.wrapping_add(1);
        if self.vstamp == 0 {
            self.vmark.iter_mut().for_each(|m| *m = 0);
            self.vstamp = 1;
        }
        let mut ok = self.cyc.len() - begin == n_boundary;
        for &v in &self.cyc[begin..] {
            let m = &mut self.vmark[v as usize];
            ok &= *m != self.vstamp;
            *m = self.vstamp;
        }
        let c = &self.cyc[begin..];
        if ok && c.len() >= 3 {
            // consecutive triples (u, v, w) around the cycle, without index arithmetic
            let m = c.len();
            let (mut u, mut v) = (self.p[c[m - 2] as usize], self.p[c[m - 1] as usize]);
            for &wi in c {
                let w = self.p[wi as usize];
                let e = sub(v, u);
                // signed distance of w left of the line u → v, in the facet's plane
                let left = dot(cross(e, sub(w, v)), n);
                // (the square root only when the turn is not already to the left)
                ok &= left >= 0.0 || left >= -ctol * norm2(e).sqrt();
                (u, v) = (v, w);
            }
        }
        if ok {
            self.cyc_start.push(begin as u32);
        } else {
            self.cyc.truncate(begin);
        }
        ok
    }

    /// The boundary of a group of two triangles that share exactly one edge (a parallelogram
    /// facet of a zonotope, the usual case), pushed onto the facet polygons without collecting
    /// and chaining its edges: the seed's vertices from its first boundary edge on, with the
    /// other triangle's far vertex after the shared edge's tail, which is the cycle the general
    /// chaining in [`Self::push_group_cycle`] produces. Returns its length (4), or `None` for
    /// any other group.
    fn push_pair_cycle(&mut self) -> Option<usize> {
        let &[f, g] = &self.members[..] else {
            return None;
        };
        let (ff, gf) = (&self.faces[f as usize], &self.faces[g as usize]);
        let shared = |face: &Face, other: u32| face.adj.iter().filter(|&&a| a == other).count();
        if shared(ff, g) != 1 || shared(gf, f) != 1 {
            return None;
        }
        let ks = ff.adj.iter().position(|&a| a == g)?;
        let far = gf.v[(ff.adj_e[ks] as usize + 2) % 3];
        let first = if ks == 0 { 1 } else { 0 };
        let v = ff.v;
        for j in 0..3 {
            let k = (first + j) % 3;
            self.cyc.push(v[k]);
            if k == ks {
                self.cyc.push(far);
            }
        }
        Some(4)
    }

    /// Removes, from both of its facets, every polygon vertex that is on exactly two facets and
    /// within `ctol` of the line through its two polygon neighbours (a point on an edge).
    fn drop_edge_points(&mut self, ctol: f64) -> Result<(), QuickhullError> {
        const KEEP: u32 = 3;
        const DROP: u32 = 0;
        self.vcount.clear();
        self.vcount.resize(self.p.len(), 0);
        for &v in &self.cyc {
            self.vcount[v as usize] += 1;
        }
        if self.cyc.iter().any(|&v| self.vcount[v as usize] < 2) {
            return Err(QuickhullError::Topology {
                stage: "vertex on one facet",
            });
        }
        let mut any = false;
        for w in self.cyc_start.windows(2) {
            let c = &self.cyc[w[0] as usize..w[1] as usize];
            let m = c.len();
            for k in 0..m {
                let v = c[k] as usize;
                if self.vcount[v] != 2 {
                    continue;
                }
                let (u, x) = (
                    self.p[c[(k + m - 1) % m] as usize],
                    self.p[c[(k + 1) % m] as usize],
                );
                let line = sub(x, u);
                let len2 = norm2(line);
                let d2 = norm2(cross(sub(self.p[v], u), line));
                let on_edge = len2 > 0.0 && d2 <= ctol * ctol * len2;
                self.vcount[v] = if on_edge { DROP } else { KEEP };
                any |= on_edge;
            }
        }
        if !any {
            return Ok(());
        }
        self.tmp_cyc.clear();
        self.tmp_starts.clear();
        let mut kept_planes = 0;
        for (f, w) in self.cyc_start.windows(2).enumerate() {
            let begin = self.tmp_cyc.len();
            for k in w[0]..w[1] {
                let v = self.cyc[k as usize];
                if self.vcount[v as usize] != DROP {
                    self.tmp_cyc.push(v);
                }
            }
            match self.tmp_cyc.len() - begin {
                // a sliver triangle whose third vertex lies on the edge of its other two (its
                // plane, from a near-degenerate cross product, merged with neither neighbour):
                // it has no area, so it is no facet; its two neighbours across the dropped
                // vertex now meet along the remaining edge (the boundary check of every
                // result confirms it)
                2 => self.tmp_cyc.truncate(begin),
                0 | 1 => {
                    return Err(QuickhullError::Topology {
                        stage: "facet collapsed to a point",
                    });
                }
                _ => {
                    self.tmp_starts.push(begin as u32);
                    self.planes[kept_planes] = self.planes[f];
                    kept_planes += 1;
                }
            }
        }
        self.planes.truncate(kept_planes);
        self.tmp_starts.push(self.tmp_cyc.len() as u32);
        std::mem::swap(&mut self.cyc_start, &mut self.tmp_starts);
        std::mem::swap(&mut self.cyc, &mut self.tmp_cyc);
        Ok(())
    }

    /// Number of facets of the last hull (0 unless the last [`Self::compute`] gave
    /// [`Shape::Solid`]).
    pub(crate) fn facet_count(&self) -> usize {
        if self.solid { self.planes.len() } else { 0 }
    }

    /// Facet `k < facet_count()` of the last solid hull: outward unit normal, offset (in the
    /// input's coordinates: the facet lies in `n·x = b`) and its vertex indices into the input,
    /// counter-clockwise seen from outside.
    pub(crate) fn facet(&self, k: usize) -> (Vector3<f64>, f64, &[u32]) {
        let (n, off) = self.planes[k];
        let b = off + dot(n, self.centre);
        let c = &self.cyc[self.cyc_start[k] as usize..self.cyc_start[k + 1] as usize];
        (Vector3::new(n[0], n[1], n[2]), b, c)
    }

    /// Fan triangulation of the facets of the last solid hull (indices into the input points,
    /// counter-clockwise seen from outside; empty unless the last result was [`Shape::Solid`]).
    /// Built on first request (only the fallback builders need it).
    pub(crate) fn triangles(&mut self) -> &[[usize; 3]] {
        if !self.solid {
            return &[];
        }
        if self.tris.is_empty() {
            for w in self.cyc_start.windows(2) {
                let c = &self.cyc[w[0] as usize..w[1] as usize];
                for k in 1..c.len().saturating_sub(1) {
                    self.tris
                        .push([c[0] as usize, c[k] as usize, c[k + 1] as usize]);
                }
            }
        }
        &self.tris
    }

    /// Scale of the last input (largest coordinate magnitude, at least the spread).
    #[cfg(test)]
    pub(crate) fn scale(&self) -> f64 {
        self.scale
    }

    /// Number of (input point, plane) pairs of the last input with `n·x − b > tol`, over the
    /// given planes (unit normal, offset): the validation sweep over the points' structure of
    /// arrays, no early exit, so it vectorises (SSE2: two points per instruction; blocking
    /// several planes per point measured no faster, the sweep is bound by the arithmetic).
    pub(crate) fn count_violations<I>(&self, planes: I, tol: f64) -> usize
    where
        I: IntoIterator<Item = (Vector3<f64>, f64)>,
    {
        let (xs, ys, zs) = (&self.xs[..], &self.ys[..], &self.zs[..]);
        let mut count = 0usize;
        for (n, b) in planes {
            let (nx, ny, nz, thr) = (n.x, n.y, n.z, b + tol);
            count += xs
                .iter()
                .zip(ys)
                .zip(zs)
                .map(|((x, y), z)| usize::from(nx * x + ny * y + nz * z > thr))
                .sum::<usize>();
        }
        count
    }

    /// The [`Polytope`] of the last solid hull, built directly from the merged facets: the
    /// hull's vertices (the input points on some facet polygon, in order of first appearance),
    /// each facet with its plane (input coordinates) and its counter-clockwise polygon, no
    /// re-triangulation or re-merging. The boundary is checked as for every in-house result
    /// ([`Polytope::check_oriented_boundary`]: facet vertices on their planes, positive
    /// counter-clockwise area, every directed edge once and its reverse once, V − E + F = 2);
    /// the caller still checks every input point against every facet.
    ///
    /// # Errors
    /// [`PolytopeError::Inconsistent`] if the last result was not solid or the check fails.
    pub(crate) fn polytope(&mut self, scale: f64) -> Result<Polytope, PolytopeError> {
        let n_facets = self.facet_count();
        if n_facets == 0 {
            return Err(PolytopeError::Inconsistent {
                max_violation: 0.0,
                tolerance: 0.0,
                euler: 0,
            });
        }
        self.vmap.clear();
        self.vmap.resize(self.p.len(), NONE);
        let mut vertices: Vec<Vector3<f64>> = Vec::with_capacity(self.p.len());
        let mut facets = Vec::with_capacity(n_facets);
        for k in 0..n_facets {
            let (n, off) = self.planes[k];
            let cyc = &self.cyc[self.cyc_start[k] as usize..self.cyc_start[k + 1] as usize];
            let mut poly = Vec::with_capacity(cyc.len());
            for &v in cyc {
                let m = &mut self.vmap[v as usize];
                if *m == NONE {
                    *m = vertices.len() as u32;
                    let i = v as usize;
                    vertices.push(Vector3::new(self.xs[i], self.ys[i], self.zs[i]));
                }
                poly.push(*m as usize);
            }
            facets.push(Facet {
                normal: Vector3::new(n[0], n[1], n[2]),
                offset: off + dot(n, self.centre),
                vertices: poly,
                sliver: false,
            });
        }
        Polytope::from_oriented_facets(vertices, facets, scale, &mut self.boundary)
    }

    /// Whether a polytope built by another builder from the last hull passes the boundary
    /// check of the in-house results ([`Polytope::check_oriented_boundary`]; the mesh builders
    /// turn every triangle outward, which would hide a fold and count its area with the wrong
    /// sign).
    pub(crate) fn oriented_surface(&mut self, p: &Polytope) -> bool {
        p.check_oriented_boundary(&mut self.boundary).is_ok()
    }

    /// Largest `n·x − b` over the last input's points and the given planes (0 if none).
    pub(crate) fn worst_violation<I>(&self, planes: I) -> f64
    where
        I: IntoIterator<Item = (Vector3<f64>, f64)>,
    {
        let mut worst: f64 = 0.0;
        for (n, b) in planes {
            for ((x, y), z) in self.xs.iter().zip(&self.ys).zip(&self.zs) {
                worst = worst.max(n.x * x + n.y * y + n.z * z - b);
            }
        }
        worst
    }
}

#[cfg(test)]
mod tests;
