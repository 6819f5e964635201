//! The spherical hover constraint of §3.6 (Figs 3.7–3.8).
//!
//! A platform tilted so that gravity points along −d in the body frame hovers statically iff
//! `mg·d ∈ F_B`; since `0 ∈ F_B` and F_B is convex, iff the radial function `ρ(d) ≥ mg`
//! (docs/decisions.md). Provided here:
//!
//! - **dome volume** `V(F_B) − V(F_B ∩ B_mg)`, the part of F_B outside the ball `‖f‖ < mg`.
//!   `V(P ∩ B_R) = ⅓ ∫ min(ρ(d), R)³ dΩ` is evaluated facet by facet: over the cone from the
//!   origin to a facet at distance h, `⅓∫ min(ρ,R)³ dΩ = (h/3) ∫_facet min(1, R³/|x|³) dA`, a
//!   radial function about the facet's foot point, integrated exactly in the radius and by
//!   adaptive Gauss–Legendre along each edge (split where the edge crosses the sphere) —
//!   ~1e−12 relative. [`radial_quadrature_volume`] is the independent direct route (a product
//!   rule over the sphere of `⅓ min(ρ(d), R)³`), used to cross-check it;
//! - **maximum hover tilt**: the angle between d and e₃, maximised over feasible d (*best
//!   azimuth*), and the largest tilt feasible in *every* azimuth (the radius of the feasible cap
//!   around e₃). Both are exact: the best one is attained at a vertex, an edge point (the
//!   angle's one critical point on a segment, or where it crosses the sphere), the lowest point
//!   of a facet's circle `facet ∩ sphere`, or the south pole; the all-azimuth one is the angular
//!   distance from e₃ to `∂F_B ∩ sphere`, attained at the highest point of a facet circle or at
//!   an edge–sphere crossing. [`tilt_profile`] samples both on a grid for cross-checks and plots.

use nalgebra::Vector3;

use crate::polytope::{Facet, Polytope};
use crate::quadrature::{gauss_legendre, integrate};

fn g_radial(rho: f64, h: f64, r: f64) -> f64 {
    // G(ρ) = ∫_0^ρ min(1, R³/(h²+s²)^{3/2}) s ds, written without cancellation.
    let q = (h * h + rho * rho).sqrt();
    if r <= h {
        r * r * r * rho * rho / (h * q * (h + q))
    } else {
        let r0sq = r * r - h * h;
        if rho * rho <= r0sq {
            0.5 * rho * rho
        } else {
            0.5 * r0sq + r * r * (rho * rho - r0sq) / ((q + r) * q)
        }
    }
}

/// `∫_facet min(1, R³/|x|³) dA` for one facet (|x| from the origin), exact in the radius about
/// the facet's foot point, adaptive along the edges.
fn facet_ball_integral(p: &Polytope, f: &Facet, r: f64, rtol: f64) -> f64 {
    let h = f.offset;
    let c = f.normal * h;
    let k = f.vertices.len();
    let r0sq = r * r - h * h;
    let mut total = 0.0;
    for i in 0..k {
        let ya = p.vertices()[f.vertices[i]] - c;
        let yb = p.vertices()[f.vertices[(i + 1) % k]] - c;
        let s2 = ya.cross(&yb).dot(&f.normal);
        if s2 == 0.0 {
            continue;
        }
        let d = yb - ya;
        let integrand = |t: f64| {
            let y = ya + d * t;
            let rho2 = y.norm_squared();
            if rho2 <= 0.0 {
                return 0.5 * s2;
            }
            g_radial(rho2.sqrt(), h, r) * s2 / rho2
        };
        // split where |y(t)| = r0
        let mut cuts = vec![0.0, 1.0];
        if r0sq > 0.0 {
            let (qa, qb, qc) = (d.norm_squared(), 2.0 * ya.dot(&d), ya.norm_squared() - r0sq);
            let disc = qb * qb - 4.0 * qa * qc;
            if qa > 0.0 && disc > 0.0 {
                let sq = disc.sqrt();
                for t in [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)] {
                    if t > 0.0 && t < 1.0 {
                        cuts.push(t);
                    }
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        let scale = (0.5 * s2).abs().max(f64::MIN_POSITIVE);
        for w in cuts.windows(2) {
            total += integrate(&integrand, w[0], w[1], rtol * scale);
        }
    }
    total
}

/// `V(P ∩ B_R)` (N³), P containing the origin. 0 for non-solid P.
pub fn ball_intersection_volume(p: &Polytope, radius: f64) -> f64 {
    if !p.is_solid() || radius.is_nan() || radius <= 0.0 {
        return 0.0;
    }
    let tol = p.tolerance();
    let mut v = 0.0;
    for f in p.facets() {
        if f.offset <= tol {
            continue;
        }
        v += f.offset / 3.0 * facet_ball_integral(p, f, radius.min(1e300), 1e-13);
    }
    v
}

/// Dome volume `V(P) − V(P ∩ B_R)`: the part of P outside the open ball of radius R (N³).
pub fn dome_volume(p: &Polytope, radius: f64) -> f64 {
    if !p.is_solid() {
        return 0.0;
    }
    if radius.is_nan() || radius <= 0.0 {
        return p.volume();
    }
    (p.volume() - ball_intersection_volume(p, radius)).max(0.0)
}

/// Independent route: `⅓ ∫_{S²} min(ρ(d), R)³ dΩ` by a product rule (Gauss–Legendre in cos θ,
/// `n_theta` nodes; uniform in φ, `2 n_theta` nodes). `radius = ∞` gives V(P). Accuracy is
/// limited by the kinks of ρ (~1e−3 relative at n_theta = 200).
pub fn radial_quadrature_volume(p: &Polytope, radius: f64, n_theta: usize) -> f64 {
    if !p.is_solid() || n_theta == 0 {
        return 0.0;
    }
    let (x, w) = gauss_legendre(n_theta);
    let n_phi = 2 * n_theta;
    let dphi = std::f64::consts::TAU / n_phi as f64;
    let mut s = 0.0;
    for (u, wu) in x.iter().zip(&w) {
        let st = (1.0 - u * u).max(0.0).sqrt();
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) * dphi;
            let d = Vector3::new(st * phi.cos(), st * phi.sin(), *u);
            let rho = p.radial(&d).min(radius);
            s += wu * dphi * rho * rho * rho;
        }
    }
    s / 3.0
}

/// Maximum hover tilt (§3.6, Fig 3.8), both definitions (docs/decisions.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoverTilt {
    /// Largest angle (deg) between a feasible gravity direction d and e₃ (best azimuth);
    /// `None` if no direction is feasible (‖f‖ < mg everywhere in F_B).
    pub best_deg: Option<f64>,
    /// The direction d achieving `best_deg` (unit, body frame).
    pub best_direction: Option<Vector3<f64>>,
    /// Largest θ such that every direction within θ of e₃ is feasible (every azimuth); `None`
    /// if the upright hover itself is infeasible (ρ(e₃) < mg).
    pub all_deg: Option<f64>,
}

fn angle_deg(x: &Vector3<f64>) -> f64 {
    (x.x.hypot(x.y)).atan2(x.z).to_degrees()
}

fn inside_facet(p: &Polytope, f: &Facet, x: &Vector3<f64>, tol: f64) -> bool {
    let k = f.vertices.len();
    if k < 3 || p.facet_area(f) <= tol * tol {
        return false;
    }
    (0..k).all(|i| {
        let a = p.vertices()[f.vertices[i]];
        let b = p.vertices()[f.vertices[(i + 1) % k]];
        let out = (b - a).cross(&f.normal);
        let len = out.norm();
        len == 0.0 || (x - a).dot(&out) / len <= tol
    })
}

/// The one critical point of the angle from e₃ along the segment `a + t d`, t ∈ [0, 1]:
/// `dz|a|² − z₀ a·d + t (dz a·d − z₀|d|²) = 0`.
fn angle_critical_point(a: &Vector3<f64>, d: &Vector3<f64>) -> Option<Vector3<f64>> {
    let (z0, dz) = (a.z, d.z);
    let den = dz * a.dot(d) - z0 * d.norm_squared();
    if den == 0.0 {
        return None;
    }
    let t = (z0 * a.dot(d) - dz * a.norm_squared()) / den;
    (0.0..=1.0).contains(&t).then(|| a + d * t)
}

/// Points where the segment `a + t d` crosses the sphere ‖x‖ = r, for t ∈ [−slack, 1 + slack]
/// (clamped to the segment).
fn sphere_crossings(
    a: &Vector3<f64>,
    d: &Vector3<f64>,
    r: f64,
    slack: f64,
) -> [Option<Vector3<f64>>; 2] {
    let (qa, qb, qc) = (d.norm_squared(), 2.0 * a.dot(d), a.norm_squared() - r * r);
    let disc = qb * qb - 4.0 * qa * qc;
    if qa <= 0.0 || disc < 0.0 {
        return [None, None];
    }
    let sq = disc.sqrt();
    [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)].map(|t| {
        (-slack..=1.0 + slack)
            .contains(&t)
            .then(|| a + d * t.clamp(0.0, 1.0))
    })
}

/// Exact maximum hover tilt of a force polytope `p` (containing 0) for weight `weight` (N).
pub fn max_hover_tilt(p: &Polytope, weight: f64) -> HoverTilt {
    let none = HoverTilt {
        best_deg: None,
        best_direction: None,
        all_deg: None,
    };
    if !weight.is_finite() || weight <= 0.0 {
        return none;
    }
    if p.dim() == Some(2) {
        return flat_hover_tilt(p, weight);
    }
    if !p.is_solid() {
        return none;
    }
    let r = weight;
    let tol = p.tolerance();
    let rlo = r * (1.0 - 1e-12);
    // candidates: (point, usable for best, usable for all)
    let mut best: Option<(f64, Vector3<f64>)> = None;
    let mut all: Option<f64> = None;
    // Every candidate is re-checked against all facet inequalities: the tolerance band of a
    // thin facet's edge test extends beyond the facet itself.
    let inside = |x: &Vector3<f64>| p.contains(x, 10.0 * tol);
    let mut push_best = |x: Vector3<f64>| {
        if x.norm() >= rlo && inside(&x) {
            let a = angle_deg(&x);
            if best.is_none_or(|(b, _)| a > b) {
                best = Some((a, x / x.norm()));
            }
        }
    };
    let mut push_all = |x: Vector3<f64>| {
        if !inside(&x) {
            return;
        }
        let a = angle_deg(&x);
        if all.is_none_or(|b| a < b) {
            all = Some(a);
        }
    };
    for v in p.vertices() {
        push_best(*v);
    }
    for (i, j) in p.edges() {
        let a = p.vertices()[i];
        let d = p.vertices()[j] - a;
        if let Some(x) = angle_critical_point(&a, &d) {
            push_best(x);
        }
        for x in sphere_crossings(&a, &d, r, 1e-12).into_iter().flatten() {
            push_best(x);
            push_all(x);
        }
    }
    for f in p.facets().iter().filter(|f| !f.sliver) {
        let b = f.offset;
        if b.abs() >= r {
            continue;
        }
        let c = f.normal * b;
        let rc = (r * r - b * b).sqrt();
        let up = Vector3::z() - f.normal * f.normal.z;
        let dirs: Vec<Vector3<f64>> = if up.norm() < 1e-12 {
            let (u, w) = crate::geometry::plane_basis(&f.normal);
            vec![u, -u, w, -w]
        } else {
            let u = up.normalize();
            vec![u, -u]
        };
        for (k, u) in dirs.iter().enumerate() {
            let x = c + u * rc;
            if inside_facet(p, f, &x, tol) {
                push_best(x);
                if k == 0 || up.norm() < 1e-12 {
                    push_all(x);
                }
            }
        }
    }
    if p.radial(&-Vector3::z()) >= rlo {
        push_best(-Vector3::z() * r);
    }
    let upright = p.radial(&Vector3::z()) >= rlo;
    HoverTilt {
        best_deg: best.map(|(a, _)| a),
        best_direction: best.map(|(_, d)| d),
        all_deg: if upright { all.or(Some(180.0)) } else { None },
    }
}

/// Hover tilt of a flat (polygonal) force set, e.g. a hexarotor's F_B with a stopped rotor:
/// the feasible directions form an arc of the polygon's plane, so the every-azimuth tilt is 0
/// when upright hover is feasible (no cap around e₃ fits in a plane) and `None` otherwise; the
/// best-azimuth tilt is the largest angle among the polygon's points with ‖f‖ ≥ mg (vertices,
/// edge critical points and sphere crossings, the lowest point of the plane's circle).
fn flat_hover_tilt(p: &Polytope, r: f64) -> HoverTilt {
    let verts = p.vertices();
    let k = verts.len();
    let rlo = r * (1.0 - 1e-12);
    let tol = p.tolerance();
    let mut best: Option<(f64, Vector3<f64>)> = None;
    let mut consider = |x: Vector3<f64>| {
        if x.norm() >= rlo {
            let a = angle_deg(&x);
            if best.is_none_or(|(b, _)| a > b) {
                best = Some((a, x / x.norm()));
            }
        }
    };
    for v in verts {
        consider(*v);
    }
    for i in 0..k {
        let a = verts[i];
        let d = verts[(i + 1) % k] - a;
        if let Some(x) = angle_critical_point(&a, &d) {
            consider(x);
        }
        for x in sphere_crossings(&a, &d, r, 0.0).into_iter().flatten() {
            consider(x);
        }
    }
    // the plane's circle: its lowest point, if inside the polygon
    if k >= 3 {
        let n = (verts[1] - verts[0]).cross(&(verts[2] - verts[0]));
        if n.norm() > 0.0 {
            let n = n.normalize();
            let b = n.dot(&verts[0]);
            if b.abs() < r {
                let up = Vector3::z() - n * n.z;
                if up.norm() > 1e-12 {
                    let x = n * b - up.normalize() * (r * r - b * b).sqrt();
                    if p.contains(&x, tol) {
                        consider(x);
                    }
                }
            }
        }
    }
    let upright = p.contains(&(Vector3::z() * r), tol);
    HoverTilt {
        best_deg: best.map(|(a, _)| a),
        best_direction: best.map(|(_, d)| d),
        all_deg: upright.then_some(0.0),
    }
}

/// Sampled tilt per azimuth: for each of `n_phi` azimuths φ_j = 2πj/n_phi, scanning θ over
/// `n_theta + 1` values in [0°, 180°], returns `(φ_j deg, largest feasible θ deg, first
/// infeasible θ deg from the top)` — `None` where no θ is feasible / where θ = 0 is infeasible.
pub fn tilt_profile(
    p: &Polytope,
    weight: f64,
    n_phi: usize,
    n_theta: usize,
) -> Vec<(f64, Option<f64>, Option<f64>)> {
    let mut out = Vec::with_capacity(n_phi);
    let n_theta = n_theta.max(1);
    for j in 0..n_phi {
        let phi = std::f64::consts::TAU * j as f64 / n_phi as f64;
        let mut max_feasible = None;
        let mut connected = None;
        let mut still = true;
        for i in 0..=n_theta {
            let th = std::f64::consts::PI * i as f64 / n_theta as f64;
            let d = Vector3::new(th.sin() * phi.cos(), th.sin() * phi.sin(), th.cos());
            let ok = p.radial(&d) >= weight;
            if ok {
                max_feasible = Some(th.to_degrees());
                if still {
                    connected = Some(th.to_degrees());
                }
            } else {
                still = false;
            }
        }
        out.push((phi.to_degrees(), max_feasible, connected));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::{Method, zero_moment_polytope};
    use tiltlab_model::presets;

    fn fb(a_deg: f64, b_deg: f64) -> (Polytope, f64) {
        let p = presets::hexarotor_table_2_1_params(a_deg.to_radians(), b_deg.to_radians())
            .expect("valid");
        (
            zero_moment_polytope(&p, Method::Exact)
                .expect("ok")
                .polytope,
            p.weight(),
        )
    }

    #[test]
    fn ball_volume_limits() {
        let (p, _) = fb(34.4, 10.0);
        let v = p.volume();
        assert!((ball_intersection_volume(&p, 1e9) - v).abs() < 1e-10 * v);
        assert!(ball_intersection_volume(&p, 1e-3) < 1e-8);
        assert!((dome_volume(&p, 1e-9) - v).abs() < 1e-9 * v);
    }

    #[test]
    fn ball_volume_matches_direct_radial_quadrature() {
        let (p, w) = fb(34.4, 10.0);
        let exact = ball_intersection_volume(&p, w);
        // The direct product rule converges slowly (ρ has kinks): ~0.1 % at 300 × 600 nodes.
        // A 4e7-sample Monte Carlo run gave 7036 ± 3 N³ against the exact 7034.6 N³ here.
        let quad = radial_quadrature_volume(&p, w, 300);
        assert!((exact - quad).abs() < 3e-3 * exact, "{exact} vs {quad}");
        let vq = radial_quadrature_volume(&p, f64::INFINITY, 300);
        assert!((vq - p.volume()).abs() < 3e-3 * p.volume());
    }

    #[test]
    fn tilt_matches_sampling() {
        for (a, b) in [(34.4, 10.0), (20.0, 0.0), (50.0, 25.0)] {
            let (p, w) = fb(a, b);
            let t = max_hover_tilt(&p, w);
            let prof = tilt_profile(&p, w, 180, 360);
            let best_s = prof.iter().filter_map(|x| x.1).fold(f64::NAN, f64::max);
            let all_s = prof
                .iter()
                .map(|x| x.2.unwrap_or(0.0))
                .fold(f64::INFINITY, f64::min);
            let best = t.best_deg.expect("feasible");
            assert!(
                best >= best_s - 1e-9 && best - best_s < 1.5,
                "{a} {b}: {best} vs {best_s}"
            );
            let all = t.all_deg.expect("upright feasible");
            assert!((all - all_s).abs() < 1.5, "{a} {b}: {all} vs {all_s}");
        }
    }

    /// Regression: a flat F_B (hexarotor with a stopped rotor) reported no tilt at all although
    /// the hover plane cuts it; now the best-azimuth tilt comes from the polygon.
    #[test]
    fn flat_zero_moment_set_has_a_best_tilt() {
        let p = presets::hexarotor_table_2_1_params(0.6, 0.0)
            .and_then(|p| p.with_stopped_rotor(2))
            .expect("valid");
        let fb = zero_moment_polytope(&p, Method::Exact)
            .expect("ok")
            .polytope;
        assert_eq!(fb.dim(), Some(2));
        let t = max_hover_tilt(&fb, p.weight());
        let best = t.best_deg.expect("the polygon reaches ‖f‖ = mg");
        // brute force over the polygon: fine sampling of convex combinations of its vertices
        let v = fb.vertices();
        let mut bf: f64 = 0.0;
        for i in 0..v.len() {
            for j in 0..v.len() {
                for s in 0..=200 {
                    let x = v[i] + (v[j] - v[i]) * (s as f64 / 200.0);
                    if x.norm() >= p.weight() {
                        bf = bf.max(angle_deg(&x));
                    }
                }
            }
        }
        assert!(best >= bf - 1e-9 && best - bf < 0.5, "{best} vs {bf}");
    }

    #[test]
    fn infeasible_hover_gives_none() {
        let (p, _) = fb(85.0, 0.0);
        let t = max_hover_tilt(&p, 1e4);
        assert_eq!(t.best_deg, None);
        assert_eq!(t.all_deg, None);
    }
}
