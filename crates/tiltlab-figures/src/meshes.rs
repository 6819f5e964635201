//! Meshes and colours of the force-space pictures shared by the Chapter 2 and 3 generators: a
//! polytope's boundary, the hover plane, the hover dome.

use nalgebra::Vector3;
use tiltlab_polytope::Polytope;

use tiltlab_plot::Mesh;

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
