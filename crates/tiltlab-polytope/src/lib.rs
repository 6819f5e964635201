//! # tiltlab-polytope
//!
//! Force polytopes of star-shaped tilted multirotors (thesis Ch. 2, Ch. 3, App. A).
//!
//! - [`polytope`]: the convex polytope type (vertices + facets) and its queries: volume, plane
//!   sections, radial function, OBJ export; its builders (exact, mesh, oriented-facet, flat, the
//!   exact clip) in a submodule;
//! - [`hull`]: validated hulls (an in-house Quickhull first, parry and brute force as fallbacks),
//!   with per-thread or caller-owned working memory ([`hull::HullScratch`]), and the
//!   constructions that need them ([`Polytope::from_points`], [`Polytope::clip`]); the kernels
//!   behind it (`quickhull`, `tri_hull`) and the point-set geometry (`geometry`) are private;
//! - [`zonotope`]: the unconstrained polytope F𝒰 (exact volume formula and both routes);
//! - [`mod@slice`]: the zero-moment polytope F_B = F(𝒰 ∩ ker M) for any n, α, β;
//! - [`hover`]: hover-plane section (A_FBh, r_i, r_o) and extra-hovering volume V_FBh;
//! - [`sphere`]: spherical hover constraint: dome volume and maximum hover tilt;
//! - [`closed_form`]: Chapter 2's closed forms (cases A–D, (2.7), (2.11), (2.12), Table 2.2);
//! - [`analysis`]: every metric of one platform; [`sweep`]: parallel (α, β) sweeps.
//!
//! Forces in N, volumes in N³, areas in N², angles in radians unless a name says `_deg`.
//!
//! Errors: one type, [`PolytopeError`] (malformed input, or a hull that failed validation);
//! the closed forms report theirs with it too.

pub mod analysis;
pub mod closed_form;
pub mod error;
mod geometry;
pub mod hover;
pub mod hull;
pub mod metrics;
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
