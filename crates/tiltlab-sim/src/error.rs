//! The crate's error type, [`SimError`]: what a caller did wrong (a malformed loop, wind or
//! campaign configuration), found when the value is built or checked, never in the middle of a
//! run. How a run ended numerically is data instead: [`StepFailure`] for an integration,
//! [`crate::closed_loop::Divergence`] for a closed loop.

use crate::StepFailure;
use crate::controller::ControllerError;

/// Why a simulation could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A configuration value is malformed: NaN, out of range, a delay that is not a multiple
    /// of the plant step, a controller whose input count differs from the platform's, …
    #[error("bad input `{field}` = {value}")]
    BadConfig {
        /// Name of the field, with the rule it breaks where that helps.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A shard specification is not `i/N` with `0 ≤ i < N`, `N ≥ 1`.
    #[error("bad shard `{spec}`: expected i/N with 0 <= i < N (e.g. 0/4)")]
    BadShard {
        /// The text given.
        spec: String,
    },
    /// The same run index appears in two records being merged.
    #[error("run {run} appears more than once in the merged records")]
    DuplicateRun {
        /// The run index.
        run: u64,
    },
    /// An integration failed or was refused ([`StepFailure`], the integrators' own outcome).
    #[error(transparent)]
    Step(#[from] StepFailure),
    /// A controller could not produce a command ([`ControllerError`], the error of the
    /// [`crate::Controller`] trait).
    #[error(transparent)]
    Controller(#[from] ControllerError),
}

/// [`SimError::BadConfig`].
pub(crate) fn bad_config(field: &'static str, value: f64) -> SimError {
    SimError::BadConfig { field, value }
}

/// `value` if it is finite, else [`SimError::BadConfig`].
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(bad_config(field, value))
    }
}

/// `value` if it is finite and strictly positive, else [`SimError::BadConfig`].
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(bad_config(field, value))
    }
}

/// `value` if it is finite and ≥ 0, else [`SimError::BadConfig`].
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(bad_config(field, value))
    }
}

/// Checks that every component of a state is finite.
pub(crate) fn finite_state<const N: usize>(
    field: &'static str,
    x: &[f64; N],
) -> Result<(), SimError> {
    match x.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(bad_config(field, value)),
        None => Ok(()),
    }
}
