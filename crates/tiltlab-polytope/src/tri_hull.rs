//! Triangulated hull kernel for volumes: the first attempt of [`crate::hull::hull_volume`].
//!
//! A volume needs neither merged facets nor a [`crate::polytope::Polytope`]: this kernel finds a
//! triangulated boundary of the convex hull of a small point set (4 to [`MAX_POINTS`] points),
//! **certifies** it for the points at hand, and returns its volume by the divergence theorem.
//! Whatever it cannot certify it declines ([`Outcome::Declined`]) and the caller takes the
//! general validated route ([`crate::hull::hull`]); nothing here is trusted unchecked.
//!
//! # Where the triangulation comes from
//! 1. **The cache.** The last [`CACHE_SIZE`] accepted triangulations (vertex indices into the
//!    input, with neighbours) are tried first, most recent first, for a call with as many points.
//!    In a sweep the point sets of neighbouring cells are small deformations of each other with,
//!    almost always, the same hull combinatorics, so the previous cell's triangulation usually
//!    certifies (Fig 3.2's 61 × 61 grid on one thread: a fresh hull on 10 of 3 721 cells). A
//!    cached triangulation is a *candidate* only: it is accepted exactly when it passes the same
//!    certificate as a freshly built one, computed from scratch from the new coordinates.
//! 2. **A fresh hull** (beneath–beyond, all faces tested) otherwise: an initial tetrahedron from
//!    the axis-extreme points (farthest pair, farthest from their line, farthest from their
//!    plane; a tetrahedron lower than `FLAT_MARGIN · FLAT_RTOL · scale` declines: flat and
//!    near-flat sets take the general route, so the flat decision at
//!    [`crate::polytope::FLAT_RTOL`], after point merging, is the general route's alone), then
//!    the other points farthest-first from its centroid. For each point the signed distances to
//!    **all** face planes are computed in one branch-free loop (dead face slots have the plane
//!    `0·x = +∞`); a point within ε = [`PLANE_RTOL`] · scale of the hull is skipped, otherwise
//!    the faces more than ε below it are *visible*, their edges towards non-visible faces form
//!    the *horizon*, which must be one simple cycle (each vertex starts at most one horizon edge,
//!    one walk visits every edge), and the visible faces are replaced by the cone of triangles
//!    from the point to the horizon. A pinched or split horizon or a zero-area triangle declines
//!    the hull. The result must be a closed, consistently oriented 2-manifold (every face's three
//!    neighbours alive and sharing its edges reversed) with V − E + F = 2.
//!
//! # The certificate ([`TriHull::certify`]; the contract of [`crate::hull`], for triangles)
//! For the current points, with `tol` = [`GEOM_RTOL`] · scale and `c` the mean point:
//! (a) every face has a positive area and `c` is more than `tol` below its plane; (b) **no
//! input point is more than ε above any face plane** — each plane is tested against every
//! point unless an earlier neighbouring face, itself tested, has a plane within `tol/2` of its
//! own (`|Δn|₁ · scale + |Δb| ≤ tol/2`), so no point is more than ε + tol/2 < tol above any
//! face; coplanar pairs (a zonotope's parallelograms) are so tested once; (c) the ray from `c`
//! through the centroid of face 0 crosses no other face: with every face facing away from `c`
//! the surface then covers the directions from `c` exactly once (degree 1), so it bounds the
//! hull and is not a multiple cover — a cached triangulation was not built by the algorithm, so
//! its closedness and orientation (checked when it was built) are not enough; (d) the volume
//! V = Σ det(a − c, b − c, d − c)/6 is positive and finite; (e) the set is not near-flat: its
//! width, at least 2V/S (S the surface area), exceeds `FLAT_MARGIN · FLAT_RTOL · scale`.
//! Normals are the cross products of each triangle's two edges at the vertex opposite its
//! longest edge (chosen when the triangulation was built), not normalised: the tests are scaled
//! by |n| instead (no division in a face's dependency chain). Coplanar triangles are not merged:
//! a volume does not need it.
//!
//! # Cost and allocation
//! For the 64 subset sums of a hexarotor (60 faces, 31 tested planes), on the development
//! machine (`cargo bench -p tiltlab-polytope --bench polytope -- hull_zonotope`): a certified
//! cached triangulation ≈ 1.6 µs; the worst case — four cached triangulations that fail, then a
//! fresh hull and its certificate — ≈ 10.5 µs (the full polytope route: ≈ 10.7 µs). The point tests
//! (planes × points) are a straight count loop compiled, through `pulp`'s run-time dispatch,
//! for the widest vector unit found (AVX2 here); no fused multiply–add is formed (Rust does not
//! contract `a * b + c`) and no floating-point sum is reordered, so results are the same bits on
//! every machine. All buffers live in a [`TriHull`] kept per thread by the caller; nothing is
//! allocated per call once they have grown (a fresh hull reuses the evicted cache entry's).

use nalgebra::Vector3;

use crate::geometry::{P3, cross, dot, initial_simplex, sub};
use crate::polytope::{FLAT_RTOL, GEOM_RTOL};
use crate::quickhull::PLANE_RTOL;

/// Largest number of points this kernel takes (its all-faces test is O(points × faces));
/// larger sets are declined.
pub(crate) const MAX_POINTS: usize = 4096;

/// Sets whose tetrahedron height is below `FLAT_MARGIN · FLAT_RTOL · scale` are declined (the
/// general route decides flatness).
const FLAT_MARGIN: f64 = 100.0;

/// Twice a face's area below `AREA_RTOL · scale²` declines the hull (its plane would be noise).
const AREA_RTOL: f64 = 1e-18;

/// "No face" marker.
const NONE: u32 = u32::MAX;

/// Width of the unrolled distance loops (point and face-slot arrays are padded to a multiple).
const LANES: usize = 4;

/// Next edge index in a triangle.
const NEXT: [usize; 3] = [1, 2, 0];

/// Result of [`TriHull::volume`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Outcome {
    /// The validated hull's volume (units of the coordinates, cubed).
    Volume(f64),
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// Not handled here (flat or near-flat, too few or too many points, or a check failed):
    /// use the general route. `checked` is true when a hull was built and then failed
    /// validation (a rejected attempt, as opposed to a set this kernel does not take).
    Declined {
        /// Whether a built hull failed validation.
        checked: bool,
    },
}

/// Result of one insertion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Insert {
    /// The point is within ε of the hull or inside: nothing changed.
    Inside,
    /// The point is now a vertex.
    Added,
    /// A topology check failed: the hull is abandoned.
    Failed,
}

/// A triangle: vertices (counter-clockwise seen from outside) and the neighbours across
/// `v[k] → v[k+1]`.
#[derive(Debug, Clone, Copy)]
struct Tri {
    v: [u32; 3],
    adj: [u32; 3],
}

/// An accepted triangulation (faces with compact neighbour indices) and its number of points.
#[derive(Debug, Default, Clone)]
struct Cached {
    n: usize,
    tris: Vec<Tri>,
}

/// Number of recently accepted triangulations tried before a fresh hull is built.
const CACHE_SIZE: usize = 4;

/// Reusable working memory of the kernel (see the module docs).
#[derive(Debug, Default, Clone)]
pub(crate) struct TriHull {
    /// Points in local coordinates, as triples and as a structure of arrays.
    pts: Vec<P3>,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// Insertion order: (−key, index), sorted ascending.
    order: Vec<(f64, u32)>,
    /// Face planes (unit normal, offset) per slot; dead slots are `0·x = +∞`.
    nx: Vec<f64>,
    ny: Vec<f64>,
    nz: Vec<f64>,
    off: Vec<f64>,
    tri: Vec<Tri>,
    /// Dead slots to reuse.
    free: Vec<u32>,
    /// Signed distances of the current point to every slot.
    dist: Vec<f64>,
    visible: Vec<u32>,
    /// Horizon edges `(a, b, g)`: `a → b` as in the visible face, `g` the face across it.
    horizon: Vec<(u32, u32, u32)>,
    /// Per point: the cone face whose horizon edge starts there (`NONE` between insertions).
    start: Vec<u32>,
    /// Per point: stamp of the last vertex count.
    vmark: Vec<u32>,
    stamp: u32,
    /// Recently accepted triangulations, most recent first (at most [`CACHE_SIZE`]).
    cache: Vec<Cached>,
    /// Buffer of the fresh triangulation when it is not cached.
    spare: Vec<Tri>,
    /// Planes of the triangulation being certified (raw normal, offset, |normal|), whether each
    /// is tested, the tested ones (as `n·p > b + ε|n|` tests).
    wplanes: Vec<[f64; 5]>,
    is_checked: Vec<bool>,
    checked: Vec<[f64; 4]>,
    /// Slot → compact face index map of `build`.
    remap: Vec<u32>,
}

impl TriHull {
    /// Empty scratch; buffers grow on first use and are kept.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// The validated hull volume of `points`, or [`Outcome::Declined`] (see the module docs).
    /// `scale` is the tolerance scale (the largest coordinate magnitude of the points).
    /// With `cached`, the cache of recently accepted triangulations is tried first and a fresh
    /// hull is added to it; without, every call builds a fresh hull (the result then depends on
    /// `points` alone).
    pub(crate) fn volume(&mut self, points: &[Vector3<f64>], cached: bool) -> Outcome {
        const NOT_TAKEN: Outcome = Outcome::Declined { checked: false };
        let n = points.len();
        if !(4..=MAX_POINTS).contains(&n) {
            return NOT_TAKEN;
        }
        // local coordinates about the first point, as triples and (padded with copies of
        // point 0: a duplicate changes nothing) as a structure of arrays; the tolerance scale
        // (the largest coordinate magnitude, as the general route's) and finiteness (`0 · c` is
        // NaN exactly for a non-finite `c`)
        let origin = points[0];
        let padded = n.next_multiple_of(LANES);
        self.pts.resize(n, [0.0; 3]);
        // (three independent running maxima without NaN handling: non-finite input is caught
        // by `poison`, and one serial chain of NaN-aware maxima would dominate the pass)
        let mut m = [0.0f64; 3];
        let mut poison = 0.0;
        for (q, l) in points.iter().zip(self.pts.iter_mut()) {
            let a = [q.x.abs(), q.y.abs(), q.z.abs()];
            for k in 0..3 {
                m[k] = if a[k] > m[k] { a[k] } else { m[k] };
            }
            poison += 0.0 * (q.x + q.y + q.z);
            *l = [q.x - origin.x, q.y - origin.y, q.z - origin.z];
        }
        if poison.is_nan() {
            return Outcome::NonFinite;
        }
        let scale = m[0].max(m[1]).max(m[2]).max(f64::MIN_POSITIVE);
        for c in [&mut self.x, &mut self.y, &mut self.z] {
            c.clear();
            c.resize(padded, 0.0);
        }
        for (l, ((x, y), z)) in self.pts.iter().zip(
            self.x
                .iter_mut()
                .zip(self.y.iter_mut())
                .zip(self.z.iter_mut()),
        ) {
            (*x, *y, *z) = (l[0], l[1], l[2]);
        }
        // the recently accepted triangulations first, most recent first (a sweep's
        // neighbouring cells usually share one), each certified from scratch for these points
        for k in 0..if cached { self.cache.len() } else { 0 } {
            if self.cache[k].n != n {
                continue;
            }
            let tris = std::mem::take(&mut self.cache[k].tris);
            let v = self.certify(&tris, scale);
            self.cache[k].tris = tris;
            if let Some(v) = v {
                self.cache[..=k].rotate_right(1);
                return Outcome::Volume(v);
            }
        }
        // else a fresh hull, certified the same way (its buffer: the evicted entry's)
        let Ok(simplex) = initial_simplex(&self.pts, FLAT_MARGIN * FLAT_RTOL * scale) else {
            return NOT_TAKEN;
        };
        let mut tris = if cached && self.cache.len() >= CACHE_SIZE {
            self.cache.pop().map(|c| c.tris).unwrap_or_default()
        } else {
            std::mem::take(&mut self.spare)
        };
        tris.clear();
        let v = match self.build(simplex, scale, &mut tris) {
            Some(()) => self.certify(&tris, scale),
            None => None,
        };
        match v {
            Some(v) if cached => {
                self.cache.insert(0, Cached { n, tris });
                Outcome::Volume(v)
            }
            Some(v) => {
                self.spare = tris;
                Outcome::Volume(v)
            }
            None => {
                self.spare = tris;
                Outcome::Declined { checked: true }
            }
        }
    }

    /// Normal `n` of the triangle `(a, b, c)` (counter-clockwise about it; the cross product of
    /// the two edges at the vertex opposite its longest edge, the smallest rounding), offset
    /// `n·o` (o that vertex) and `|n|` (twice the area), or `None` when twice the area is at
    /// most `min_area2` (or not finite).
    #[inline]
    fn raw_plane(a: P3, b: P3, c: P3, min_area2: f64) -> Option<([f64; 4], f64)> {
        let (ab, bc, ca) = (sub(b, a), sub(c, b), sub(a, c));
        let (lab, lbc, lca) = (dot(ab, ab), dot(bc, bc), dot(ca, ca));
        let (e0, e1, o) = if lab >= lbc && lab >= lca {
            (bc, ca, c)
        } else if lbc >= lca {
            (ca, ab, a)
        } else {
            (ab, bc, b)
        };
        let nv = cross(e0, e1);
        let len = dot(nv, nv).sqrt();
        // `!(len > min)` also catches NaN
        if !(len > min_area2 && len < f64::INFINITY) {
            return None;
        }
        Some(([nv[0], nv[1], nv[2], dot(nv, o)], len))
    }

    /// As [`Self::raw_plane`], with the normal (and offset) divided by `|n|`.
    #[inline]
    fn plane(a: P3, b: P3, c: P3, min_area2: f64) -> Option<([f64; 4], f64)> {
        let (h, len) = Self::raw_plane(a, b, c, min_area2)?;
        let inv = 1.0 / len;
        Some(([h[0] * inv, h[1] * inv, h[2] * inv, h[3] * inv], len))
    }

    /// Stores face `v` with plane `h` in a free slot; when none is free, `LANES` new dead slots
    /// are added first (the slot arrays stay a multiple of `LANES` long).
    fn put_face(&mut self, v: [u32; 3], h: [f64; 4]) -> u32 {
        let s = match self.free.pop() {
            Some(s) => s,
            None => {
                let base = self.nx.len();
                let len = base + LANES;
                self.nx.resize(len, 0.0);
                self.ny.resize(len, 0.0);
                self.nz.resize(len, 0.0);
                self.off.resize(len, f64::INFINITY);
                self.dist.resize(len, f64::NEG_INFINITY);
                self.tri.resize(
                    len,
                    Tri {
                        v: [0; 3],
                        adj: [NONE; 3],
                    },
                );
                // the lowest new slot is used now, the others are popped in increasing order
                self.free.extend((base as u32 + 1..len as u32).rev());
                base as u32
            }
        };
        let k = s as usize;
        self.nx[k] = h[0];
        self.ny[k] = h[1];
        self.nz[k] = h[2];
        self.off[k] = h[3];
        self.tri[k] = Tri { v, adj: [NONE; 3] };
        s
    }

    fn kill_face(&mut self, s: u32) {
        let k = s as usize;
        self.nx[k] = 0.0;
        self.ny[k] = 0.0;
        self.nz[k] = 0.0;
        self.off[k] = f64::INFINITY;
        self.free.push(s);
    }

    #[inline]
    fn alive(&self, f: usize) -> bool {
        self.off.get(f).is_some_and(|&o| o < f64::INFINITY)
    }

    /// Index of the edge `a → b` in face `g`.
    #[inline]
    fn edge_in(&self, g: u32, a: u32, b: u32) -> Option<usize> {
        let v = self.tri.get(g as usize)?.v;
        (0..3).find(|&k| v[k] == a && v[NEXT[k]] == b)
    }

    /// Builds the hull's triangulation into `out` (faces with compact neighbour indices; the
    /// topology checked); `None` when anything fails.
    fn build(&mut self, s: [u32; 4], scale: f64, out: &mut Vec<Tri>) -> Option<()> {
        let n = self.pts.len();
        for b in [
            &mut self.nx,
            &mut self.ny,
            &mut self.nz,
            &mut self.off,
            &mut self.dist,
        ] {
            b.clear();
        }
        self.tri.clear();
        self.free.clear();
        self.start.clear();
        self.start.resize(n, NONE);
        let eps = PLANE_RTOL * scale;
        let min_area2 = AREA_RTOL * scale * scale;

        // tetrahedron, counter-clockwise seen from outside
        let [a, mut b, mut c, d] = s;
        let p = |i: u32| self.pts[i as usize];
        let (pa, pb, pc, pd) = (p(a), p(b), p(c), p(d));
        if dot(cross(sub(pb, pa), sub(pc, pa)), sub(pd, pa)) > 0.0 {
            std::mem::swap(&mut b, &mut c);
        }
        let faces = [[a, b, c], [a, d, b], [b, d, c], [c, d, a]];
        let mut planes = [[0.0; 4]; 4];
        for (h, v) in planes.iter_mut().zip(faces) {
            *h = Self::plane(p(v[0]), p(v[1]), p(v[2]), min_area2)?.0;
        }
        for (h, v) in planes.into_iter().zip(faces) {
            self.put_face(v, h);
        }
        for f in 0..4u32 {
            for k in 0..3 {
                let v = self.tri[f as usize].v;
                let g =
                    (0..4u32).find(|&g| g != f && self.edge_in(g, v[NEXT[k]], v[k]).is_some())?;
                self.tri[f as usize].adj[k] = g;
            }
        }
        let centroid = [
            0.25 * (pa[0] + pb[0] + pc[0] + pd[0]),
            0.25 * (pa[1] + pb[1] + pc[1] + pd[1]),
            0.25 * (pa[2] + pb[2] + pc[2] + pd[2]),
        ];

        // farthest-first from the centroid
        self.order.clear();
        for (i, q) in self.pts.iter().enumerate() {
            let i = i as u32;
            if !s.contains(&i) {
                let r = sub(*q, centroid);
                self.order.push((-dot(r, r), i));
            }
        }
        self.order.sort_unstable_by(|u, w| u.0.total_cmp(&w.0));
        for k in 0..self.order.len() {
            if self.insert(self.order[k].1, eps, min_area2) == Insert::Failed {
                return None;
            }
        }
        self.check_topology()?;
        // the live faces, compacted (neighbour indices remapped) for `certify`
        self.remap.clear();
        self.remap.resize(self.tri.len(), NONE);
        for f in 0..self.tri.len() {
            if self.alive(f) {
                self.remap[f] = out.len() as u32;
                // rotated (with its neighbours) so that v[0] is opposite the longest edge:
                // `certify` takes the normal from the two edges at v[0]
                let t = self.tri[f];
                let [a, b, c] = t.v.map(|i| self.pts[i as usize]);
                let (ab, bc, ca) = (sub(b, a), sub(c, b), sub(a, c));
                let (lab, lbc, lca) = (dot(ab, ab), dot(bc, bc), dot(ca, ca));
                let r = if lbc >= lab && lbc >= lca {
                    0
                } else if lca >= lab {
                    1
                } else {
                    2
                };
                out.push(Tri {
                    v: [t.v[r], t.v[(r + 1) % 3], t.v[(r + 2) % 3]],
                    adj: [t.adj[r], t.adj[(r + 1) % 3], t.adj[(r + 2) % 3]],
                });
            }
        }
        for t in out.iter_mut() {
            for g in &mut t.adj {
                *g = *self.remap.get(*g as usize)?;
            }
        }
        Some(())
    }

    /// Certifies the triangulation `tris` (indices into the current points; closed and
    /// consistently oriented, checked when it was built) for the current points and returns
    /// its volume, or `None` at the first failed check: every face has an area; the mean point
    /// `c` is more than `tol` below every face plane; no point is more than ε above a face plane
    /// — tested for each face unless an earlier neighbour, tested, has a plane within half the
    /// tolerance of its own (`|Δn|₁ · scale + |Δb| ≤ tol/2`, so no point is more than
    /// ε + tol/2 above it; coplanar pairs such as a zonotope's parallelograms are tested once);
    /// the ray from `c` through the centroid of face 0 crosses no other face (with every face
    /// facing away from `c`, the surface then covers the directions from `c` exactly once: it
    /// bounds the hull, not a multiple cover); the volume V = Σ det(a − c, b − c, d − c)/6 is
    /// positive and finite; and the set is not near-flat: its width, at least 2V/S (S the
    /// surface area), exceeds `FLAT_MARGIN · FLAT_RTOL · scale`.
    fn certify(&mut self, tris: &[Tri], scale: f64) -> Option<f64> {
        let eps = PLANE_RTOL * scale;
        let tol = GEOM_RTOL * scale;
        let half_tol = 0.5 * tol;
        let min_area2 = AREA_RTOL * scale * scale;
        let pts = &self.pts;
        // interior reference point
        let mut c = [0.0; 3];
        for q in pts {
            c = [c[0] + q[0], c[1] + q[1], c[2] + q[2]];
        }
        let inv = 1.0 / pts.len() as f64;
        let c = [c[0] * inv, c[1] * inv, c[2] * inv];
        self.wplanes.clear();
        self.is_checked.clear();
        self.checked.clear();
        let mut area2_sum = 0.0;
        for (f, t) in tris.iter().enumerate() {
            let [a, b, d] = t.v;
            let (a, b, d) = (
                *pts.get(a as usize)?,
                *pts.get(b as usize)?,
                *pts.get(d as usize)?,
            );
            // raw normals (|n| = twice the area): the tests below are scaled by |n| instead
            // of dividing, which keeps a division out of every face's dependency chain; the
            // normal from the edges at v[0] (opposite the longest edge when the triangulation
            // was built)
            let nv = cross(sub(b, a), sub(d, a));
            let len = dot(nv, nv).sqrt();
            if !(len > min_area2 && len < f64::INFINITY) {
                return None;
            }
            let h = [nv[0], nv[1], nv[2], dot(nv, a)];
            area2_sum += len;
            let c_inside = dot([h[0], h[1], h[2]], c) - h[3] < -tol * len;
            if !c_inside {
                return None;
            }
            // |n_f/l_f − n_g/l_g|₁ · scale + |b_f − b_g| ≤ tol/2, multiplied by l_f l_g
            let covered = t.adj.iter().any(|&g| {
                let g = g as usize;
                g < f
                    && self.is_checked.get(g).copied().unwrap_or(false)
                    && self.wplanes.get(g).is_some_and(|hg| {
                        let lg = hg[4];
                        ((h[0] * lg - hg[0] * len).abs()
                            + (h[1] * lg - hg[1] * len).abs()
                            + (h[2] * lg - hg[2] * len).abs())
                            * scale
                            + (h[3] * lg - hg[3] * len).abs()
                            <= half_tol * len * lg
                    })
            });
            self.wplanes.push([h[0], h[1], h[2], h[3], len]);
            self.is_checked.push(!covered);
            if !covered {
                // tested as n·p > b + ε |n|
                self.checked.push([h[0], h[1], h[2], h[3] + eps * len]);
            }
        }
        if any_above(&self.checked, &self.x, &self.y, &self.z) {
            return None;
        }
        // one crossing of the ray from c through the centroid of face 0 (only faces whose
        // plane the ray meets ahead, n·u > 0, can be crossed: c is below every plane), and the
        // volume
        let rel = |i: u32| sub(pts[i as usize], c);
        let t0 = tris.first()?.v.map(rel);
        let u = [
            t0[0][0] + t0[1][0] + t0[2][0],
            t0[0][1] + t0[1][1] + t0[2][1],
            t0[0][2] + t0[1][2] + t0[2][2],
        ];
        let delta = 1e-13 * dot(u, u).sqrt() * scale * scale;
        let mut six_v = 0.0;
        for (f, (t, h)) in tris.iter().zip(&self.wplanes).enumerate() {
            let [a, b, d] = t.v.map(rel);
            six_v += dot(a, cross(b, d));
            if f > 0 && dot([h[0], h[1], h[2]], u) > 0.0 {
                let s = [
                    dot(cross(u, a), b),
                    dot(cross(u, b), d),
                    dot(cross(u, d), a),
                ];
                // crossed: all three positive; clearly missed: one clearly negative
                if s.iter().all(|&v| v > -delta) {
                    return None;
                }
            }
        }
        let vol = six_v / 6.0;
        // not near-flat: the width is at least 2V/S (S = Σ areas), which must exceed
        // FLAT_MARGIN · FLAT_RTOL · scale (the general route decides thinner sets)
        let thick = 4.0 * vol > FLAT_MARGIN * FLAT_RTOL * scale * area2_sum;
        (vol.is_finite() && vol > 0.0 && thick).then_some(vol)
    }

    /// Adds point `i` if it is more than `eps` outside the current hull.
    fn insert(&mut self, i: u32, eps: f64, min_area2: f64) -> Insert {
        let count = distances(
            self.pts[i as usize],
            [&self.nx, &self.ny, &self.nz, &self.off],
            &mut self.dist,
            eps,
        );
        if count == 0 {
            return Insert::Inside;
        }
        self.visible.clear();
        for (k, &d) in self.dist.iter().enumerate() {
            if d > eps {
                self.visible.push(k as u32);
            }
        }
        // horizon: edges of visible faces towards non-visible ones
        self.horizon.clear();
        for &f in &self.visible {
            let t = self.tri[f as usize];
            for ((&g, &a), &next) in t.adj.iter().zip(&t.v).zip(&NEXT) {
                match self.dist.get(g as usize) {
                    Some(&dg) if dg > eps => {}
                    Some(_) => self.horizon.push((a, t.v[next], g)),
                    None => return Insert::Failed,
                }
            }
        }
        let h = self.horizon.len();
        if h < 3 {
            return Insert::Failed;
        }
        let pi = self.pts[i as usize];
        let ok = self.cone(i, pi, min_area2);
        // reset the per-vertex horizon marks whatever happened
        for &(a, _, _) in &self.horizon {
            if let Some(s) = self.start.get_mut(a as usize) {
                *s = NONE;
            }
        }
        if !ok {
            return Insert::Failed;
        }
        for k in 0..self.visible.len() {
            let f = self.visible[k];
            self.kill_face(f);
        }
        Insert::Added
    }

    /// Replaces the visible faces by the cone from point `i` (at `pi`) to the horizon: one face
    /// `(a, b, i)` per horizon edge `a → b`, linked to the face across it and to its two cone
    /// neighbours; `false` if the horizon is not one simple cycle or a face has no area.
    fn cone(&mut self, i: u32, pi: P3, min_area2: f64) -> bool {
        let h = self.horizon.len();
        for e in 0..h {
            let (a, b, g) = self.horizon[e];
            let Some((plane, _)) =
                Self::plane(self.pts[a as usize], self.pts[b as usize], pi, min_area2)
            else {
                return false;
            };
            let Some(j) = self.edge_in(g, b, a) else {
                return false;
            };
            let slot = self.put_face([a, b, i], plane);
            self.tri[g as usize].adj[j] = slot;
            self.tri[slot as usize].adj[0] = g;
            let st = &mut self.start[a as usize];
            if *st != NONE {
                return false; // pinched horizon: a vertex starts two edges
            }
            *st = slot;
        }
        for e in 0..h {
            let (a, b, _) = self.horizon[e];
            let f = self.start[a as usize];
            let g = self.start[b as usize];
            if g == NONE {
                return false;
            }
            self.tri[f as usize].adj[1] = g;
            self.tri[g as usize].adj[2] = f;
        }
        // one walk around the horizon visits every edge
        let first = self.horizon[0].0;
        let mut v = first;
        for steps in 1..=h {
            v = self.tri[self.start[v as usize] as usize].v[1];
            if v == first {
                return steps == h;
            }
        }
        false
    }

    /// Checks (a) and (b) of the module docs: every live face's neighbours are live and share
    /// its edges reversed, and V − E + F = 2.
    fn check_topology(&mut self) -> Option<()> {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.vmark.clear();
            self.stamp = 1;
        }
        self.vmark.resize(self.pts.len(), 0);
        let (mut faces, mut verts) = (0usize, 0usize);
        for f in 0..self.tri.len() {
            if !self.alive(f) {
                continue;
            }
            let t = self.tri[f];
            faces += 1;
            for ((&g, &a), &next) in t.adj.iter().zip(&t.v).zip(&NEXT) {
                if !self.alive(g as usize) {
                    return None;
                }
                let j = self.edge_in(g, t.v[next], a)?;
                if self.tri[g as usize].adj[j] != f as u32 {
                    return None;
                }
                let m = self.vmark.get_mut(a as usize)?;
                if *m != self.stamp {
                    *m = self.stamp;
                    verts += 1;
                }
            }
        }
        (faces % 2 == 0 && verts + faces == 3 * faces / 2 + 2).then_some(())
    }
}

/// Signed distances `dist[k] = n_k·p − b_k` of the point `p` to the face slots' planes
/// (`planes` = the slots' n_x, n_y, n_z, b), and how many exceed `eps`; compiled for the widest
/// vector unit found at run time, as [`any_above`].
fn distances(p: P3, planes: [&[f64]; 4], dist: &mut [f64], eps: f64) -> u32 {
    pulp::Arch::new().dispatch(
        #[inline(always)]
        || {
            let [nx, ny, nz, off] = planes;
            let len = dist
                .len()
                .min(nx.len())
                .min(ny.len())
                .min(nz.len())
                .min(off.len());
            let (nx, ny, nz, off) = (&nx[..len], &ny[..len], &nz[..len], &off[..len]);
            let mut count = 0u32;
            for (k, d) in dist[..len].iter_mut().enumerate() {
                let s = nx[k] * p[0] + ny[k] * p[1] + nz[k] * p[2] - off[k];
                *d = s;
                count += u32::from(s > eps);
            }
            count
        },
    )
}

/// Whether a point `p` has `n·p > b` for one of the planes `(n, b)`: a straight count over the points
/// per plane (stopping at the first plane with one), compiled for the widest vector unit found
/// at run time (`pulp`: AVX2 where available). No fused multiply–add is formed (Rust does not
/// contract `a * b + c`), so the answer is the same on every machine.
fn any_above(planes: &[[f64; 4]], x: &[f64], y: &[f64], z: &[f64]) -> bool {
    pulp::Arch::new().dispatch(
        #[inline(always)]
        || {
            planes.iter().any(|h| {
                let lim = h[3];
                let mut above = 0u32;
                for ((&x, &y), &z) in x.iter().zip(y).zip(z) {
                    above += u32::from(h[0] * x + h[1] * y + h[2] * z > lim);
                }
                above > 0
            })
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vol(p: &[Vector3<f64>]) -> Outcome {
        TriHull::new().volume(p, true)
    }

    fn cube() -> Vec<Vector3<f64>> {
        (0..8)
            .map(|i| Vector3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect()
    }

    /// Deterministic pseudo-random numbers in [−1, 1) (an LCG).
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (*state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    #[test]
    fn cube_with_interior_face_and_duplicate_points() {
        let mut pts = cube();
        pts.push(Vector3::new(0.5, 0.5, 0.5));
        pts.push(Vector3::new(0.5, 0.5, 1.0)); // on a face
        pts.push(Vector3::new(1.0, 0.5, 1.0)); // on an edge
        pts.push(Vector3::new(1.0, 1.0, 1.0)); // duplicate
        match vol(&pts) {
            Outcome::Volume(v) => assert!((v - 1.0).abs() < 1e-14, "{v}"),
            o => panic!("{o:?}"),
        }
    }

    #[test]
    fn random_clouds_match_the_general_route() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut s = TriHull::new();
        for n in [4usize, 5, 10, 40, 200, 40, 10] {
            let pts: Vec<Vector3<f64>> = (0..n)
                .map(|_| Vector3::new(lcg(&mut state), lcg(&mut state), lcg(&mut state)) * 3.0)
                .collect();
            let general = crate::hull::hull(&pts).expect("hull").0.volume();
            match s.volume(&pts, true) {
                Outcome::Volume(v) => assert!(
                    (v - general).abs() <= 1e-12 * general,
                    "n = {n}: {v} vs {general}"
                ),
                o => panic!("n = {n}: {o:?}"),
            }
        }
    }

    /// A cached triangulation is reused only when it certifies for the new points: moving one
    /// cube corner outward (a new shape, same point count) must not reuse the cube's faces, and
    /// the volumes stay those of the general route.
    #[test]
    fn cached_triangulations_are_certified_not_trusted() {
        let mut s = TriHull::new();
        let mut pts = cube();
        pts.push(Vector3::new(0.5, 0.5, 0.5));
        assert_eq!(s.volume(&pts, true), Outcome::Volume(1.0));
        // the same cube again: the cache certifies (same faces)
        assert_eq!(s.volume(&pts, true), Outcome::Volume(1.0));
        // the interior point pulled far out: the cube's faces no longer contain it
        pts[8] = Vector3::new(0.5, 0.5, 3.0);
        let general = crate::hull::hull(&pts).expect("hull").0.volume();
        match s.volume(&pts, true) {
            Outcome::Volume(v) => assert!((v - general).abs() <= 1e-13 * general, "{v} {general}"),
            o => panic!("{o:?}"),
        }
        // a relabelling of the points (same set, permuted indices) with the cache full of
        // triangulations of the original labels: still the right volume
        pts.swap(0, 7);
        pts.swap(2, 8);
        match s.volume(&pts, true) {
            Outcome::Volume(v) => assert!((v - general).abs() <= 1e-13 * general, "{v} {general}"),
            o => panic!("{o:?}"),
        }
    }

    /// Smooth motion of the points (as in a sweep) is served by the cache, and every volume
    /// matches the general route.
    #[test]
    fn slowly_moving_points_reuse_and_agree() {
        let mut s = TriHull::new();
        let mut state = 7u64;
        let base: Vec<Vector3<f64>> = (0..30)
            .map(|_| Vector3::new(lcg(&mut state), lcg(&mut state), lcg(&mut state)))
            .collect();
        for step in 0..20 {
            let t = step as f64 * 1e-3;
            let pts: Vec<Vector3<f64>> = base
                .iter()
                .map(|p| Vector3::new(p.x * (1.0 + t), p.y + t * p.z, p.z - t * p.y))
                .collect();
            let general = crate::hull::hull(&pts).expect("hull").0.volume();
            match s.volume(&pts, true) {
                Outcome::Volume(v) => assert!((v - general).abs() <= 1e-12 * general),
                o => panic!("step {step}: {o:?}"),
            }
        }
        // one triangulation built, then certified for every step
        assert_eq!(s.cache.len(), 1);
    }

    /// Without the cache the result depends on the points alone: the same bits whatever was
    /// computed before; with it, the volume agrees to rounding.
    #[test]
    fn uncached_results_do_not_depend_on_history() {
        let mut state = 11u64;
        let sets: Vec<Vec<Vector3<f64>>> = (0..4)
            .map(|k| {
                (0..20 + k)
                    .map(|_| Vector3::new(lcg(&mut state), lcg(&mut state), lcg(&mut state)))
                    .collect()
            })
            .collect();
        let alone: Vec<Outcome> = sets
            .iter()
            .map(|p| TriHull::new().volume(p, false))
            .collect();
        let mut s = TriHull::new();
        for round in 0..3 {
            for (k, p) in sets.iter().enumerate().rev() {
                assert_eq!(s.volume(p, false), alone[k], "round {round}, set {k}");
                let (Outcome::Volume(a), Outcome::Volume(c)) = (alone[k], s.volume(p, true)) else {
                    panic!("set {k}: not a volume");
                };
                assert!((a - c).abs() <= 1e-13 * a);
            }
        }
    }

    #[test]
    fn flat_nonfinite_and_small_sets_are_declined() {
        let flat: Vec<Vector3<f64>> = (0..10)
            .map(|k| Vector3::new(k as f64, (k * k) as f64, 0.0))
            .collect();
        let mut s = TriHull::new();
        assert_eq!(s.volume(&flat, true), Outcome::Declined { checked: false });
        // with a solid triangulation of as many points in the cache
        let mut solid = flat.clone();
        solid[9].z = 5.0;
        assert!(matches!(s.volume(&solid, true), Outcome::Volume(_)));
        assert_eq!(s.volume(&flat, true), Outcome::Declined { checked: false });
        let mut bad = flat.clone();
        bad[3].z = f64::NAN;
        assert_eq!(s.volume(&bad, true), Outcome::NonFinite);
        bad[3].z = f64::INFINITY;
        assert_eq!(s.volume(&bad, true), Outcome::NonFinite);
        assert_eq!(
            s.volume(&flat[..3], true),
            Outcome::Declined { checked: false }
        );
        // a slab 1e-7 of its size thick: near-flat, left to the general route
        let mut slab = cube();
        for p in &mut slab {
            p.z *= 1e-7;
        }
        assert_eq!(s.volume(&slab, true), Outcome::Declined { checked: false });
    }
}
