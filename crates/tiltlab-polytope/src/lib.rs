//! # tiltlab-polytope
//!
//! Force polytopes of star-shaped tilted multirotors (thesis Ch. 2, Ch. 3, App. A).
//!
//! - [`polytope`]: the convex polytope type (vertices + facets), volume, plane sections,
//!   half-space clipping, radial function, OBJ export;
//! - [`hull`]: validated hulls (an in-house Quickhull first, parry and brute force as fallbacks);
//! - [`zonotope`]: the unconstrained polytope F𝒰 (exact volume formula and both routes);
//! - [`mod@slice`]: the zero-moment polytope F_B = F(𝒰 ∩ ker M) for any n, α, β;
//! - [`hover`]: hover-plane section (A_FBh, r_i, r_o) and extra-hovering volume V_FBh;
//! - [`sphere`]: spherical hover constraint: dome volume and maximum hover tilt;
//! - [`closed_form`]: Chapter 2's closed forms (cases A–D, (2.7), (2.11), (2.12), Table 2.2);
//! - [`analysis`]: every metric of one platform; [`sweep`]: parallel (α, β) sweeps.
//!
//! Forces in N, volumes in N³, areas in N², angles in radians unless a name says `_deg`.

pub mod analysis;
pub mod closed_form;
pub mod error;
pub mod hover;
pub mod hull;
pub mod metrics;
mod p3;
pub mod polytope;
pub mod quadrature;
mod quickhull;
pub mod search;
pub mod slice;
pub mod sphere;
pub mod sweep;
mod tri_hull;
pub mod zonotope;

pub use analysis::{Analysis, analyze};
pub use error::PolytopeError;
pub use metrics::{Metric, evaluate, evaluate_with};
pub use polytope::{Facet, Halfspace, Polytope, Section};
pub use slice::{BuildRoute, Method, ZeroMomentPolytope, zero_moment_polytope};
