//! The unconstrained force polytope F𝒰 (§3.3): a zonotope, the Minkowski sum of the segments
//! `[0, ū_k F e_k]` (docs/decisions.md).
//!
//! Exact volume: `V_F = Σ_{i<j<k} |det(g_i, g_j, g_k)|`, g_k = ū_k F e_k (N). Exact facets: the
//! normals ±(g_i × g_j) with support `h(n) = Σ_k max(0, n·g_k)`; the vertices of the facet with
//! normal n are `Σ_{n·g_k > 0} g_k` plus the subset sums of the generators parallel to it.

use nalgebra::Vector3;
use tiltlab_model::Platform;

use crate::PolytopeError;
use crate::geometry::dedupe;
use crate::hull::{HullInfo, VolumeCache, hull, hull_volume};
use crate::polytope::{GEOM_RTOL, Halfspace, Polytope};

/// Exact zonotope volume `Σ_{i<j<k} |det(g_i, g_j, g_k)|` (N³ for force generators).
/// Allocation-free; O(n³).
pub fn zonotope_volume(generators: &[Vector3<f64>]) -> f64 {
    let n = generators.len();
    let mut v = 0.0;
    for i in 0..n {
        for j in (i + 1)..n {
            let c = generators[i].cross(&generators[j]);
            for g in &generators[(j + 1)..] {
                v += c.dot(g).abs();
            }
        }
    }
    v
}

/// Generators `g_k = ū_k F e_k` of the platform's unconstrained force polytope (N).
pub fn force_generators(platform: &Platform) -> Vec<Vector3<f64>> {
    let f = platform.force_matrix();
    (0..platform.n_rotors())
        .map(|k| f.column(k) * platform.u_max()[k])
        .collect()
}

/// Largest number of generators for which subset sums are enumerated when the zonotope is flat.
const MAX_FLAT_ENUM: usize = 16;

/// The zonotope `Σ_k [0, g_k]` by the exact route (facets from generator pairs).
///
/// # Errors
/// [`PolytopeError::NonFinite`] for non-finite generators, [`PolytopeError::TooLarge`] for more
/// than 16 generators.
pub fn zonotope(generators: &[Vector3<f64>]) -> Result<Polytope, PolytopeError> {
    if generators.len() > MAX_FLAT_ENUM {
        return Err(PolytopeError::TooLarge {
            what: "zonotope generators",
            size: generators.len(),
            max: MAX_FLAT_ENUM,
        });
    }
    for g in generators {
        for v in g.iter() {
            crate::error::finite("generator", *v)?;
        }
    }
    let scale = generators
        .iter()
        .map(|g| g.amax())
        .sum::<f64>()
        .max(f64::MIN_POSITIVE);
    let tol = GEOM_RTOL * scale;
    let gens: Vec<Vector3<f64>> = generators
        .iter()
        .copied()
        .filter(|g| g.amax() > tol)
        .collect();
    let mut normals = Vec::new();
    for i in 0..gens.len() {
        for j in (i + 1)..gens.len() {
            let c = gens[i].cross(&gens[j]);
            let len = c.norm();
            if len > tol * (gens[i].norm() + gens[j].norm()) {
                let n = c / len;
                normals.push(n);
                normals.push(-n);
            }
        }
    }
    let mut points = Vec::new();
    let mut halfspaces = Vec::with_capacity(normals.len());
    for n in &normals {
        let mut base = Vector3::zeros();
        let mut inplane = Vec::new();
        let mut h = 0.0;
        for g in &gens {
            let d = n.dot(g);
            if d > tol {
                base += g;
                h += d;
            } else if d >= -tol {
                inplane.push(*g);
            }
        }
        halfspaces.push(Halfspace::unit(*n, h));
        let m = inplane.len().min(12);
        for mask in 0u32..(1u32 << m) {
            let mut p = base;
            for (k, g) in inplane.iter().take(m).enumerate() {
                if mask & (1 << k) != 0 {
                    p += g;
                }
            }
            points.push(p);
        }
    }
    if normals.is_empty() {
        // rank < 3: flat zonotope; enumerate subset sums
        let mut sums = vec![Vector3::zeros()];
        for g in &gens {
            let more: Vec<Vector3<f64>> = sums.iter().map(|s| s + g).collect();
            sums.extend(more);
            sums = Polytope::flat(&sums, scale).vertices().to_vec();
        }
        return Ok(Polytope::flat(&sums, scale));
    }
    let points = dedupe(&points, tol);
    Polytope::from_vertices_and_halfspaces(&points, &halfspaces)
}

/// All `2^n` subset sums `Σ_{k∈S} g_k` (the hull route's input), indexed by mask (bit k ↔
/// generator k), at most 20 generators.
///
/// Built by doubling — `sums[m + 2^k] = sums[m] + g_k` for `m < 2^k` — one vector addition per
/// sum. Each sum is accumulated in increasing generator order starting from its lowest
/// generator, the same operations as `0 + Σ_{k∈S, increasing} g_k`, so the values are bit for
/// bit those of the direct per-mask sum (a test checks this).
pub fn subset_sums(generators: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let n = generators.len().min(20);
    let mut out = Vec::with_capacity(1 << n);
    out.push(Vector3::zeros());
    for g in generators.iter().take(n) {
        for m in 0..out.len() {
            let s = out[m] + g;
            out.push(s);
        }
    }
    out
}

/// Unconstrained force polytope F𝒰 of a platform, exact route (falling back to the validated
/// hull when the exact facets cannot be separated at tolerance).
///
/// # Errors
/// As [`zonotope`].
pub fn unconstrained_polytope(platform: &Platform) -> Result<Polytope, PolytopeError> {
    let gens = force_generators(platform);
    match zonotope(&gens) {
        Ok(p) => Ok(p),
        // nearly parallel generators (β ≈ 0) can make the pairwise facet normals too close to
        // separate by tolerance: the validated hull of the subset sums is the same set
        Err(PolytopeError::Inconsistent { .. }) => hull(&subset_sums(&gens)).map(|(p, _)| p),
        Err(e) => Err(e),
    }
}

/// Unconstrained force polytope by the hull route (validated parry hull of the 2ⁿ sums).
///
/// # Errors
/// As [`hull`].
pub fn unconstrained_polytope_hull(
    platform: &Platform,
) -> Result<(Polytope, HullInfo), PolytopeError> {
    hull(&subset_sums(&force_generators(platform)))
}

/// V_F by the hull route without building the polytope (N³): [`hull_volume`] of the 2ⁿ subset
/// sums (the validated triangulated kernel, the full [`hull`] route where it declines).
///
/// # Errors
/// As [`hull_volume`].
pub fn unconstrained_volume_hull(platform: &Platform) -> Result<(f64, HullInfo), PolytopeError> {
    hull_volume(&subset_sums(&force_generators(platform)))
}

/// [`unconstrained_volume_hull`] through a [`VolumeCache`] (sweeps: the previous cells'
/// triangulations are tried first, each certified for the new points).
///
/// # Errors
/// As [`hull_volume`].
pub fn unconstrained_volume_hull_cached(
    platform: &Platform,
    cache: &mut VolumeCache,
) -> Result<(f64, HullInfo), PolytopeError> {
    cache.volume(&subset_sums(&force_generators(platform)))
}

/// V_F by the exact formula (N³).
pub fn unconstrained_volume(platform: &Platform) -> f64 {
    zonotope_volume(&force_generators(platform))
}

#[cfg(test)]
mod tests {
    use super::*;
    use tiltlab_model::presets;

    #[test]
    fn unit_cube_is_a_zonotope() {
        let g = [Vector3::x(), Vector3::y(), Vector3::z()];
        assert!((zonotope_volume(&g) - 1.0).abs() < 1e-15);
        let z = zonotope(&g).expect("cube");
        assert_eq!(z.facets().len(), 6);
        assert!((z.volume() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn exact_and_hull_routes_agree_on_hexarotor() {
        for (a, b) in [(0.3, 0.0), (0.9, 0.4), (1.3, -0.7), (2.0, 1.2)] {
            let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
            let formula = unconstrained_volume(&p);
            let exact = unconstrained_polytope(&p).expect("exact");
            let (h, _) = unconstrained_polytope_hull(&p).expect("hull");
            assert!(
                (exact.volume() - formula).abs() < 1e-10 * formula,
                "{a} {b}"
            );
            assert!((h.volume() - formula).abs() < 1e-10 * formula, "{a} {b}");
            assert_eq!(exact.euler_characteristic(), 2);
        }
    }

    #[test]
    fn subset_sums_equal_the_direct_per_mask_sums_bit_for_bit() {
        let gens: Vec<Vector3<f64>> = (0..7)
            .map(|k| {
                let t = k as f64;
                Vector3::new((1.3 * t).sin() * 0.7, (2.1 * t).cos() * 1e3, 0.1 + t.sqrt())
            })
            .collect();
        let sums = subset_sums(&gens);
        assert_eq!(sums.len(), 128);
        for (mask, s) in sums.iter().enumerate() {
            let mut p = Vector3::zeros();
            for (k, g) in gens.iter().enumerate() {
                if mask & (1 << k) != 0 {
                    p += g;
                }
            }
            assert_eq!(*s, p, "mask {mask}");
        }
    }

    #[test]
    fn collinear_platform_is_flat() {
        let p = presets::table_2_1(0.0).expect("valid");
        let z = unconstrained_polytope(&p).expect("flat");
        assert_eq!(z.dim(), Some(1));
        assert_eq!(z.volume(), 0.0);
        assert_eq!(unconstrained_volume(&p), 0.0);
    }
}
