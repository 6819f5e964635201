//! Small 3-vector helpers on `[f64; 3]` shared by the two in-house hull kernels
//! (`quickhull`, `tri_hull`): plain arrays keep their hot loops free of nalgebra's generic
//! code.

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
