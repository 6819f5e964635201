//! The crate's error type: malformed input. Numerical outcomes (an empty section, a flat
//! polytope, an infeasible hover) are values, never errors.

/// Errors of `tiltlab-polytope`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolytopeError {
    /// Invalid platform parameters (from `tiltlab-model`).
    #[error(transparent)]
    Model(#[from] tiltlab_model::ModelError),
    /// A coordinate or parameter is NaN or infinite.
    #[error("`{field}` is not finite (got {value})")]
    NonFinite {
        /// Which input.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter is outside its admissible range.
    #[error("`{field}` = {value} is out of range: {expected}")]
    OutOfRange {
        /// Which input.
        field: &'static str,
        /// Offending value.
        value: f64,
        /// Admissible range.
        expected: &'static str,
    },
    /// A plane or half-space was given a zero normal.
    #[error("a plane needs a non-zero normal (got norm {norm})")]
    ZeroNormal {
        /// Norm of the normal given.
        norm: f64,
    },
    /// Vertices and half-spaces given to the exact builder are not one polytope.
    #[error(
        "inconsistent polytope representation: a point violates a half-space by {max_violation} \
         (tolerance {tolerance}), or the boundary is not a closed 2-manifold (Euler characteristic {euler})"
    )]
    Inconsistent {
        /// Largest violation of a half-space by a point.
        max_violation: f64,
        /// Tolerance used.
        tolerance: f64,
        /// V − E + F of the boundary found (2 for a valid polytope).
        euler: i64,
    },
    /// No hull route (parry, rotated parry retries, brute force) produced a hull that contains
    /// every input point.
    #[error(
        "convex hull failed validation: input points lie up to {max_violation} outside every hull \
         found ({n_points} points)"
    )]
    HullFailed {
        /// Largest distance of an input point outside the best hull found.
        max_violation: f64,
        /// Number of input points.
        n_points: usize,
    },
    /// The problem is too large for the exact enumeration.
    #[error("{what}: {size} exceeds the supported maximum {max}")]
    TooLarge {
        /// What is too large.
        what: &'static str,
        /// Size requested.
        size: usize,
        /// Supported maximum.
        max: usize,
    },
}

pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, PolytopeError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(PolytopeError::NonFinite { field, value })
    }
}
