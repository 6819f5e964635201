//! The boundary between a plant and the integrators: an autonomous or time-varying ODE
//! `ẋ = f(t, x)` on `x ∈ ℝᴺ`, evaluated into a caller-owned buffer (no allocation), whose
//! evaluation may fail with a structured reason.

/// Why a right-hand side could not be evaluated. Message-free on purpose: the variants are data
/// a caller can match on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RhsError {
    /// The right-hand side found a NaN or infinite value in component `index` of its input or
    /// output.
    #[error("non-finite value in component {index}")]
    NonFinite {
        /// Component index.
        index: usize,
    },
    /// The state lies outside the domain of the model (a parametrisation singularity such as
    /// gimbal lock, a negative rotor speed, …); `what` names the violated condition.
    #[error("state outside the model's domain: {what}")]
    Domain {
        /// The violated condition.
        what: &'static str,
    },
}

/// An ODE `ẋ = f(t, x)` with `N` states.
///
/// Implemented for every `Fn(f64, &[f64; N], &mut [f64; N]) -> Result<(), RhsError>`; wrap a
/// closure in [`ode_fn`] to get its argument types inferred.
pub trait OdeSystem<const N: usize> {
    /// Writes `f(t, x)` into `dx` (every entry must be written).
    ///
    /// # Errors
    /// A [`RhsError`] when `f` cannot be evaluated at `(t, x)`; the integrators report it as
    /// [`StepFailure::Rhs`](crate::StepFailure::Rhs) with the evaluation time.
    fn rhs(&self, t: f64, x: &[f64; N], dx: &mut [f64; N]) -> Result<(), RhsError>;
}

impl<const N: usize, F> OdeSystem<N> for F
where
    F: Fn(f64, &[f64; N], &mut [f64; N]) -> Result<(), RhsError>,
{
    fn rhs(&self, t: f64, x: &[f64; N], dx: &mut [f64; N]) -> Result<(), RhsError> {
        self(t, x, dx)
    }
}

/// Identity function that pins a closure's signature to the one [`OdeSystem`] needs, so that
/// `ode_fn(|t, x: &[f64; 2], dx| { … })` compiles without annotating every argument.
pub fn ode_fn<const N: usize, F>(f: F) -> F
where
    F: Fn(f64, &[f64; N], &mut [f64; N]) -> Result<(), RhsError>,
{
    f
}

/// Evaluates `sys` at `(t, x)` into `dx` and checks the result is finite.
pub(crate) fn eval<const N: usize, S: OdeSystem<N> + ?Sized>(
    sys: &S,
    t: f64,
    x: &[f64; N],
    dx: &mut [f64; N],
) -> Result<(), crate::StepFailure> {
    sys.rhs(t, x, dx)
        .map_err(|source| crate::StepFailure::Rhs { t, source })?;
    if dx.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(crate::StepFailure::NonFinite { t })
    }
}
