//! Depth ordering of a [`Scene3d`](super::Scene3d)'s faces for the painter's algorithm.
//!
//! Faces are sorted back to front by the depth of their centroid. A large flat sheet (for
//! example a hover plane cutting through a force polytope) is badly ordered by its centroid
//! alone, so every mesh whose faces all lie in one plane is used as a splitting plane first: the
//! other faces are cut along it and drawn on the correct side of it (a small BSP tree). Also the
//! small 3-vector helpers the renderer shares.

/// A point or direction in world coordinates.
pub(super) type V3 = [f64; 3];

pub(super) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(super) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(super) fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub(super) fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
pub(super) fn lerp(a: V3, b: V3, t: f64) -> V3 {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

/// A (piece of a) face ready for ordering and drawing.
#[derive(Debug, Clone)]
pub(super) struct Frag {
    pub(super) pts: Vec<V3>,
    /// `orig[i]`: the edge `pts[i] → pts[i + 1]` is part of an original
    /// face edge (not a cut introduced by splitting).
    pub(super) orig: Vec<bool>,
    pub(super) mesh: usize,
    pub(super) normal: V3,
    /// Belongs to a planar mesh (used as splitting plane).
    pub(super) sheet: bool,
}

impl Frag {
    pub(super) fn centroid(&self) -> V3 {
        let n = self.pts.len().max(1) as f64;
        let s = self
            .pts
            .iter()
            .fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
        [s[0] / n, s[1] / n, s[2] / n]
    }
}

/// Newell normal (unit) of a polygon, `None` when degenerate. Computed on
/// coordinates relative to the first vertex and rescaled, so that neither
/// tiny nor huge magnitudes underflow or overflow.
pub(super) fn newell(pts: &[V3]) -> Option<V3> {
    let p0 = *pts.first()?;
    let s = pts
        .iter()
        .flat_map(|p| sub(*p, p0))
        .fold(0.0f64, |m, c| m.max(c.abs()));
    if !(s.is_finite() && s > 0.0) {
        return None;
    }
    let rel: Vec<V3> = pts
        .iter()
        .map(|p| {
            let d = sub(*p, p0);
            [d[0] / s, d[1] / s, d[2] / s]
        })
        .collect();
    let mut n = [0.0; 3];
    for (i, a) in rel.iter().enumerate() {
        let b = rel[(i + 1) % rel.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    let l = norm(n);
    (l.is_finite() && l > 1e-12).then(|| [n[0] / l, n[1] / l, n[2] / l])
}

/// Splits `f` by the plane `n·p = d` into (front, back) pieces.
fn split(f: &Frag, n: V3, d: f64, eps: f64) -> (Option<Frag>, Option<Frag>) {
    let s: Vec<f64> = f.pts.iter().map(|&p| dot(n, p) - d).collect();
    let side = |sign: f64| -> Option<Frag> {
        let mut pts = Vec::new();
        let mut orig = Vec::new();
        let k = f.pts.len();
        for i in 0..k {
            let j = (i + 1) % k;
            let (sa, sb) = (s[i] * sign, s[j] * sign);
            let (a, b) = (f.pts[i], f.pts[j]);
            let inside_a = sa >= -eps;
            let inside_b = sb >= -eps;
            let crossing = || lerp(a, b, s[i] / (s[i] - s[j]));
            if inside_a {
                if inside_b {
                    pts.push(a);
                    orig.push(f.orig[i]);
                } else if sa > eps {
                    pts.push(a);
                    orig.push(f.orig[i]);
                    pts.push(crossing());
                    orig.push(false);
                } else {
                    pts.push(a);
                    orig.push(false);
                }
            } else if sb > eps {
                pts.push(crossing());
                orig.push(f.orig[i]);
            }
        }
        (pts.len() >= 3).then_some(Frag {
            pts,
            orig,
            mesh: f.mesh,
            normal: f.normal,
            sheet: f.sheet,
        })
    };
    (side(1.0), side(-1.0))
}

/// Orders fragments back to front for a viewer at infinity along `view`.
pub(super) fn order(mut frags: Vec<Frag>, view: V3, eps: f64, budget: usize) -> Vec<Frag> {
    let splitter = if budget > 0 {
        frags.iter().position(|f| f.sheet)
    } else {
        None
    };
    let Some(idx) = splitter else {
        let mut keyed: Vec<(f64, Frag)> = frags
            .into_iter()
            .map(|f| (dot(f.centroid(), view), f))
            .collect();
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
        return keyed.into_iter().map(|(_, f)| f).collect();
    };
    let sp = frags.swap_remove(idx);
    let n = sp.normal;
    let d = dot(n, sp.pts[0]);
    let mut front = Vec::new();
    let mut back = Vec::new();
    let mut on = vec![sp];
    for f in frags {
        let s: Vec<f64> = f.pts.iter().map(|&p| dot(n, p) - d).collect();
        let max = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = s.iter().copied().fold(f64::INFINITY, f64::min);
        if max <= eps && min >= -eps {
            on.push(f);
        } else if min >= -eps {
            front.push(f);
        } else if max <= eps {
            back.push(f);
        } else {
            let (a, b) = split(&f, n, d, eps);
            front.extend(a);
            back.extend(b);
        }
    }
    // The pieces on coplanar sheets no longer need splitting.
    for f in &mut on {
        f.sheet = false;
    }
    let on = order(on, view, eps, 0);
    let front = order(front, view, eps, budget - 1);
    let back = order(back, view, eps, budget - 1);
    let (far, near) = if dot(n, view) >= 0.0 {
        (back, front)
    } else {
        (front, back)
    };
    let mut out = far;
    out.extend(on);
    out.extend(near);
    out
}
