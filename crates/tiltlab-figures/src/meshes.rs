//! Helpers shared by the generators: polytope meshes, the hover plane, the hover dome, grids.

use nalgebra::Vector3;
use tiltlab_polytope::Polytope;

use crate::plot::Mesh;

/// Green of the zero-moment polytope in the thesis's pictures.
pub const GREEN: (u8, u8, u8) = (60, 170, 90);
/// Blue of the hover plane / dome.
pub const BLUE: (u8, u8, u8) = (60, 110, 220);
/// Orange of highlighted items.
pub const ORANGE: (u8, u8, u8) = (240, 140, 30);
/// Red for comparison overlays.
pub const RED: (u8, u8, u8) = (210, 50, 50);

/// The boundary of a polytope as a mesh (flat polygons drawn as one face; empty otherwise).
pub fn polytope_mesh(p: &Polytope, rgb: (u8, u8, u8), alpha: f64, label: &str) -> Mesh {
    Mesh {
        faces: p.facet_polygons(),
        rgb,
        alpha,
        draw_edges: true,
        label: label.to_string(),
    }
}

/// A horizontal square `f_z = z` of half-width `half` centred on the z axis (the hover plane).
pub fn plane_mesh(z: f64, half: f64, rgb: (u8, u8, u8), alpha: f64, label: &str) -> Mesh {
    Mesh {
        faces: vec![vec![
            [-half, -half, z],
            [half, -half, z],
            [half, half, z],
            [-half, half, z],
        ]],
        rgb,
        alpha,
        draw_edges: true,
        label: label.to_string(),
    }
}

/// The part of the sphere ‖f‖ = `radius` inside `p` (the "dome" of Fig 3.7), tessellated on a
/// (θ, φ) grid of `n_theta × 2 n_theta` quads; a quad is kept when all its corners are in `p`.
pub fn dome_mesh(
    p: &Polytope,
    radius: f64,
    n_theta: usize,
    rgb: (u8, u8, u8),
    alpha: f64,
    label: &str,
) -> Mesh {
    let n_phi = 2 * n_theta.max(2);
    let n_theta = n_theta.max(2);
    let at = |i: usize, j: usize| {
        let th = std::f64::consts::PI * i as f64 / n_theta as f64;
        let ph = std::f64::consts::TAU * j as f64 / n_phi as f64;
        Vector3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()) * radius
    };
    let tol = p.tolerance() * 10.0;
    let mut faces = Vec::new();
    for i in 0..n_theta {
        for j in 0..n_phi {
            let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            if q.iter().all(|x| p.contains(x, tol)) {
                faces.push(q.iter().map(|x| [x.x, x.y, x.z]).collect());
            }
        }
    }
    Mesh {
        faces,
        rgb,
        alpha,
        draw_edges: false,
        label: label.to_string(),
    }
}

/// `count` evenly spaced degrees from `start` to `end` inclusive.
pub fn degrees(start: f64, end: f64, count: usize) -> Vec<f64> {
    tiltlab_polytope::sweep::Grid::linspace(start, end, count)
}

/// Finds all roots of `f` on `[a, b]` by scanning `n` intervals for sign changes and bisecting
/// each to 1e−12 relative. Used to locate e.g. the two tilts of equal V_FB (Fig 2.2).
pub fn roots(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> Vec<f64> {
    let mut out = Vec::new();
    let n = n.max(1);
    let mut x0 = a;
    let mut f0 = f(a);
    for k in 1..=n {
        let x1 = a + (b - a) * k as f64 / n as f64;
        let f1 = f(x1);
        if f0 == 0.0 {
            out.push(x0);
        } else if f0 * f1 < 0.0 {
            let (mut lo, mut hi, mut flo) = (x0, x1, f0);
            for _ in 0..200 {
                let m = 0.5 * (lo + hi);
                let fm = f(m);
                if (fm < 0.0) == (flo < 0.0) {
                    lo = m;
                    flo = fm;
                } else {
                    hi = m;
                }
                if (hi - lo).abs() <= 1e-12 * (1.0 + m.abs()) {
                    break;
                }
            }
            out.push(0.5 * (lo + hi));
        }
        x0 = x1;
        f0 = f1;
    }
    out
}

/// Maximises a unimodal `f` on `[a, b]` by golden-section search to `tol`; returns `(x, f(x))`.
pub fn golden_max(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (a, b);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..300 {
        if (b - a).abs() <= tol {
            break;
        }
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let x = 0.5 * (a + b);
    (x, f(x))
}
