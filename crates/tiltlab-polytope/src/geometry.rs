//! The geometry kernels shared by the polytope type, its builders and the hull kernels: the
//! point-set kernel on nalgebra vectors (scale, greedy point merging, affine dimension, the 2-D
//! hull of a planar point set, planar polygon areas, an orthonormal basis of a plane) and the
//! small 3-vector helpers on `[f64; 3]` of the two in-house hull kernels (`quickhull`,
//! `tri_hull`: plain arrays keep their hot loops free of nalgebra's generic code) with their
//! common starting tetrahedron. Nothing here builds a polytope.

use nalgebra::{Matrix3, Vector2, Vector3};

// ------------------------------------------------------------------------------------------
// The point-set kernel (nalgebra vectors)
// ------------------------------------------------------------------------------------------

/// Largest norm of the points and their spread, at least `f64::MIN_POSITIVE`.
pub(crate) fn scale_of(points: &[Vector3<f64>]) -> f64 {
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

/// Area of a planar polygon in 3-D with unit normal `n` (absolute value).
pub(crate) fn polygon_area_3d(poly: &[Vector3<f64>], n: &Vector3<f64>) -> f64 {
    indexed_polygon_area_3d(poly.len(), |k| poly[k], n)
}

/// [`polygon_area_3d`] of the polygon `vertex(0), …, vertex(len − 1)` (no copy of the
/// vertices; the same operations in the same order, so the same value).
pub(crate) fn indexed_polygon_area_3d(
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

// ------------------------------------------------------------------------------------------
// 3-vector helpers of the hull kernels (`[f64; 3]`)
// ------------------------------------------------------------------------------------------

/// A point or vector.
pub(crate) type P3 = [f64; 3];

/// `a − b`.
#[inline]
pub(crate) fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a × b`.
#[inline]
pub(crate) fn cross(a: P3, b: P3) -> P3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a − b` exactly, as the rounded difference and its error (Knuth's TwoSum).
#[inline]
fn two_diff(a: f64, b: f64) -> (f64, f64) {
    let s = a - b;
    let bb = s - a;
    (s, (a - (s - bb)) - (b + bb))
}

/// `(b − a) × (c − a)` to ~1 ulp of the result (not of the products): the differences
/// exactly (rounded part and error), the products of the rounded parts exactly (FMA), the
/// rest of the terms (products with an error part, ~1e−16 of them) rounded, all summed with
/// compensation. For a sliver triangle (two nearly antiparallel edges of length L, height
/// h ≪ L) the plain product of rounded edges is off by ~1e−16 · L/h relative; this is not.
pub(crate) fn cross_precise(a: P3, b: P3, c: P3) -> P3 {
    let (mut u, mut ue, mut v, mut ve) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
    for k in 0..3 {
        (u[k], ue[k]) = two_diff(b[k], a[k]);
        (v[k], ve[k]) = two_diff(c[k], a[k]);
    }
    // component i = u_j v_k − u_k v_j
    let comp = |j: usize, k: usize| {
        let p1 = u[j] * v[k];
        let e1 = u[j].mul_add(v[k], -p1);
        let p2 = u[k] * v[j];
        let e2 = u[k].mul_add(v[j], -p2);
        let terms = [
            p1,
            -p2,
            e1,
            -e2,
            u[j] * ve[k],
            ue[j] * v[k],
            ue[j] * ve[k],
            -(u[k] * ve[j]),
            -(ue[k] * v[j]),
            -(ue[k] * ve[j]),
        ];
        // Neumaier's compensated sum
        let (mut sum, mut comp) = (0.0f64, 0.0f64);
        for t in terms {
            let s = sum + t;
            comp += if sum.abs() >= t.abs() {
                (sum - s) + t
            } else {
                (t - s) + sum
            };
            sum = s;
        }
        sum + comp
    };
    [comp(1, 2), comp(2, 0), comp(0, 1)]
}

/// `a · b`.
#[inline]
pub(crate) fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `|a|²`.
#[inline]
pub(crate) fn norm2(a: P3) -> f64 {
    dot(a, a)
}

/// A starting tetrahedron of the points `p` from their axis-extreme points: the farthest pair,
/// the point farthest from their line, the point farthest from their plane. A step that gains
/// no more than `min_height` (a distance) means the points span fewer dimensions: `Err(dim)`
/// with their affine dimension found so far (0 for identical points or an empty set).
pub(crate) fn initial_simplex(p: &[P3], min_height: f64) -> Result<[u32; 4], usize> {
    let Some(&first) = p.first() else {
        return Err(0);
    };
    let mut ext = [0u32; 6];
    let (mut lo, mut hi) = (first, first);
    for (i, q) in p.iter().enumerate() {
        for k in 0..3 {
            if q[k] < lo[k] {
                lo[k] = q[k];
                ext[2 * k] = i as u32;
            }
            if q[k] > hi[k] {
                hi[k] = q[k];
                ext[2 * k + 1] = i as u32;
            }
        }
    }
    let (mut i0, mut i1, mut best) = (0u32, 0u32, -1.0);
    for a in 0..6 {
        for b in (a + 1)..6 {
            let d = norm2(sub(p[ext[a] as usize], p[ext[b] as usize]));
            if d > best {
                (best, i0, i1) = (d, ext[a], ext[b]);
            }
        }
    }
    if best.sqrt() <= min_height {
        return Err(0);
    }
    let a = p[i0 as usize];
    let dir = sub(p[i1 as usize], a);
    let dlen = norm2(dir).sqrt();
    let (mut i2, mut best) = (0u32, -1.0);
    for (i, q) in p.iter().enumerate() {
        let d = norm2(cross(sub(*q, a), dir));
        if d > best {
            (best, i2) = (d, i as u32);
        }
    }
    if best.sqrt() / dlen <= min_height {
        return Err(1);
    }
    let nrm = cross(dir, sub(p[i2 as usize], a));
    let nlen = norm2(nrm).sqrt();
    let (mut i3, mut best) = (0u32, -1.0);
    for (i, q) in p.iter().enumerate() {
        let d = dot(sub(*q, a), nrm).abs();
        if d > best {
            (best, i3) = (d, i as u32);
        }
    }
    if best / nlen <= min_height {
        return Err(2);
    }
    Ok([i0, i1, i2, i3])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `cross_precise` on a generic triangle is the plain product (to rounding), and on the
    /// sliver of the `HullFailed` regression (a doubled zonotope edge's midpoint 3e−8 off the
    /// segment of its ends, length 110) it puts all three vertices on the plane to the rounding
    /// level, where the plain product of the two shortest edges leaves them ~1e−7 off.
    #[test]
    fn cross_precise_is_the_cross_product_and_exact_on_slivers() {
        let (a, b, c) = ([0.3, -1.2, 2.5], [1.7, 0.4, -0.9], [-2.2, 3.1, 0.6]);
        let (p, q) = (cross_precise(a, b, c), cross(sub(b, a), sub(c, a)));
        for k in 0..3 {
            assert!(
                (p[k] - q[k]).abs() <= 1e-14 * norm2(q).sqrt(),
                "{p:?} {q:?}"
            );
        }
        let v = [
            [-55.13510313919318, -31.83226661499633, -33.762730034583676],
            [
                2.097048331298279e-8,
                3.6321942557361464e-8,
                54.35516645882232,
            ],
            [-27.567551576109498, -15.916133259895522, 10.29621821211932],
        ];
        let spread = |n: P3| {
            let len = norm2(n).sqrt();
            let d: Vec<f64> = v.iter().map(|x| dot(n, *x) / len).collect();
            let (lo, hi) = d
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                    (l.min(x), h.max(x))
                });
            hi - lo
        };
        assert!(spread(cross_precise(v[0], v[1], v[2])) < 1e-12);
        assert!(spread(cross_precise(v[1], v[2], v[0])) < 1e-12);
        // (the plain product of the two shortest edges, as the kernel's plain planes)
        assert!(spread(cross(sub(v[2], v[1]), sub(v[0], v[2]))) > 1e-9);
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
}
