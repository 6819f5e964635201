//! The gravitation-compensation (hover-plane) analyses of §2.5–2.6 and §3.5.
//!
//! Hover plane `f_z = m g` (2.8; docs/decisions.md: the printed symbol ℱ_B means this plane).
//! - `conv(ℱ_B^h) = F_B ∩ {f_z = mg}`: area `A_FBh` (N²), inner radius `r_i` (distance from the
//!   plane's origin `(0, 0, mg)` to the nearest edge, 0 if outside) and outer radius `r_o`
//!   (distance to the farthest vertex) (§2.5; both circles centred at the origin);
//! - extra-hovering volume `V_FBh = vol{f ∈ F_B : f_z ≥ mg}` (N³, §2.6), by exact half-space
//!   clipping;
//! - hover feasibility: `max_{f∈F_B} f_z ≥ mg` (Fig 3.5's boundary).

use nalgebra::Vector3;

use crate::PolytopeError;
use crate::polytope::{Halfspace, Polytope};

/// The polygon `F_B ∩ {f_z = weight}` and its §2.5 metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct HoverSection {
    /// Polygon vertices `(f_x, f_y)` (N), counter-clockwise seen from above; empty if the plane
    /// misses the polytope.
    pub polygon: Vec<[f64; 2]>,
    /// Area A_FBh (N²).
    pub area: f64,
    /// Inner radius r_i (N).
    pub r_i: f64,
    /// Outer radius r_o (N).
    pub r_o: f64,
}

/// Hover-plane section of `p` at `f_z = weight` (N).
///
/// # Errors
/// [`PolytopeError::NonFinite`] for a non-finite weight.
pub fn hover_section(p: &Polytope, weight: f64) -> Result<HoverSection, PolytopeError> {
    let plane = Halfspace::new(Vector3::z(), weight)?;
    let s = p.section(&plane);
    let c = Vector3::new(0.0, 0.0, weight);
    Ok(HoverSection {
        polygon: s.xy(),
        area: s.area(),
        r_i: s.inner_radius(&c),
        r_o: s.outer_radius(&c),
    })
}

/// `{f ∈ p : f_z ≥ weight}` (exact clip).
///
/// # Errors
/// [`PolytopeError::NonFinite`] for a non-finite weight.
pub fn extra_hovering_polytope(p: &Polytope, weight: f64) -> Result<Polytope, PolytopeError> {
    p.clip(&Halfspace::above(weight)?)
}

/// V_FBh (N³): volume of `{f ∈ p : f_z ≥ weight}`.
///
/// # Errors
/// As [`extra_hovering_polytope`].
pub fn extra_hovering_volume(p: &Polytope, weight: f64) -> Result<f64, PolytopeError> {
    Ok(extra_hovering_polytope(p, weight)?.volume())
}

/// Largest vertical force `max_{f∈p} f_z` (N); the platform can hover iff it is ≥ m g.
pub fn max_vertical_force(p: &Polytope) -> f64 {
    p.vertices().iter().map(|v| v.z).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::{Method, zero_moment_polytope};
    use tiltlab_model::presets;

    #[test]
    fn clip_volume_plus_complement_is_total() {
        let p = presets::hexarotor_table_2_1_params(0.7, 0.3).expect("valid");
        let fb = zero_moment_polytope(&p, Method::Exact)
            .expect("ok")
            .polytope;
        let w = p.weight();
        let above = extra_hovering_volume(&fb, w).expect("ok");
        let below = fb
            .clip(&Halfspace::above(w).expect("ok").complement())
            .expect("ok")
            .volume();
        assert!((above + below - fb.volume()).abs() < 1e-9 * fb.volume());
    }

    #[test]
    fn plane_outside_gives_empty_section() {
        let p = presets::table_2_1(0.3).expect("valid");
        let fb = zero_moment_polytope(&p, Method::Exact)
            .expect("ok")
            .polytope;
        let s = hover_section(&fb, 1e6).expect("ok");
        assert!(s.polygon.is_empty());
        assert_eq!((s.area, s.r_i, s.r_o), (0.0, 0.0, 0.0));
        assert_eq!(extra_hovering_volume(&fb, 1e6).expect("ok"), 0.0);
    }
}
