//! # tiltlab-polytope
//!
//! Force polytopes of star-shaped tilted multirotors (thesis Ch. 2, Ch. 3, App. A).
//!
//! - [`polytope`]: the convex polytope type (vertices + facets), volume, plane sections,
//!   half-space clipping, radial function, OBJ export;
//! - [`hull`]: validated parry hulls with fallbacks;
//! - [`zonotope`]: the unconstrained polytope F𝒰 (exact volume formula and both routes);
//! - [`slice`]: the zero-moment polytope F_B = F(𝒰 ∩ ker M) for any n, α, β.
//!
//! Forces in N, volumes in N³, areas in N², angles in radians unless a name says `_deg`.

pub mod error;
pub mod hull;
pub mod polytope;
pub mod slice;
pub mod zonotope;

pub use error::PolytopeError;
pub use polytope::{Facet, Halfspace, Polytope, Section};
pub use slice::{BuildRoute, Method, ZeroMomentPolytope, zero_moment_polytope};
