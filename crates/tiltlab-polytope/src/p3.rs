//! Small 3-vector helpers on `[f64; 3]` shared by the two in-house hull kernels
//! (`quickhull`, `tri_hull`): plain arrays keep their hot loops free of nalgebra's generic
//! code; and their common starting tetrahedron.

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
