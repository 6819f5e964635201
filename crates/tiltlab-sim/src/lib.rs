//! # tiltlab-sim
//!
//! The ODE integrators of the simulation harness (thesis Ch. 4 closed loops), in-house and
//! allocation-free on fixed-size arrays `[f64; N]` (see `docs/dependencies.md`, "ODE integration"):
//!
//! - [`Rk4`]: the classical fixed-step Runge–Kutta method of order 4;
//! - [`Dopri5`]: the adaptive Dormand–Prince 5(4) pair with local extrapolation and FSAL
//!   (Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//!   Equations I*, §II.4–II.5, Table 5.2).
//!
//! A plant enters through the one boundary trait [`OdeSystem`] (closures implement it, see
//! [`ode_fn`]). Its right-hand side may fail with a structured [`RhsError`]; every failure of
//! an integration is a [`StepFailure`] value carrying the time (and step size or step count)
//! where it happened. Nothing here panics on user data: NaN times, non-positive steps, `t_end <
//! t0` (integration is forward in time only) and invalid tolerances are
//! [`StepFailure::BadInput`].
//!
//! Errors: [`SimError`] is the crate's error (a malformed loop, wind or campaign configuration,
//! refused when it is built or checked). How a run ends numerically is a value: an integrator's
//! [`StepFailure`], a closed loop's [`closed_loop::Divergence`]. The two trait boundaries keep
//! their own small error types, which implementors return and [`SimError`] converts from:
//! [`RhsError`] ([`OdeSystem`]) and [`ControllerError`] ([`Controller`]).
//!
//! Modules:
//! - [`system`] — the [`OdeSystem`] trait and [`RhsError`];
//! - [`rk4`] — [`Rk4`];
//! - [`dopri5`] — [`Dopri5`], [`Dopri5Settings`], [`Dopri5Info`], [`Dopri5Solution`];
//! - [`error`] — [`SimError`];
//! - [`controller`] — the loop/controller seam: [`Controller`], [`Measurement`],
//!   [`ControllerError`];
//! - [`closed_loop`] — the sampled-data closed loop of Ch. 4 (delay, noise, saturation, wind,
//!   divergence envelope, performance indexes);
//! - [`wind`] — wind shear, Dryden turbulence, gust, US Standard Atmosphere and drag;
//! - [`rng`] — the seeded random streams ([`Stream`], [`Purpose`]);
//! - [`montecarlo`] — shards, parallel campaigns, merge and summary.
//!
//! ```
//! # fn main() -> Result<(), tiltlab_sim::StepFailure> {
//! use tiltlab_sim::{Dopri5, Dopri5Settings, Rk4, ode_fn};
//!
//! // y' = −2 t y, y(0) = 1, so y(t) = exp(−t²).
//! let sys = ode_fn(|t, x: &[f64; 1], dx: &mut [f64; 1]| {
//!     dx[0] = -2.0 * t * x[0];
//!     Ok(())
//! });
//! let exact = (-4.0f64).exp();
//!
//! let mut dopri = Dopri5::new(Dopri5Settings { rtol: 1e-10, ..Default::default() })?;
//! let sol = dopri.integrate(&sys, 0.0, &[1.0], 2.0)?;
//! assert_eq!(sol.t, 2.0);
//! assert!((sol.x[0] - exact).abs() < 1e-9);
//! assert!(sol.info.accepted_steps > 0);
//!
//! let x = Rk4::new().integrate(&sys, 0.0, &[1.0], 2.0, 1e-2)?;
//! assert!((x[0] - exact).abs() < 1e-8);
//! # Ok(()) }
//! ```

pub mod closed_loop;
pub mod controller;
pub mod dopri5;
pub mod error;
pub mod montecarlo;
pub mod rk4;
pub mod rng;
pub mod system;
pub mod wind;

pub use controller::{Controller, ControllerError, Measurement};
pub use dopri5::{Dopri5, Dopri5Info, Dopri5Settings, Dopri5Solution};
pub use error::SimError;
pub use rk4::Rk4;
pub use rng::{Purpose, Stream};
pub use system::{OdeSystem, RhsError, ode_fn};
pub use wind::{DragLaw, GustConfig, Wind, WindConfig, air_density};

/// Why an integration step or run did not complete. The state handed to
/// [`Rk4::step`]/[`Dopri5::step_fixed`] is left unchanged on failure; a whole-run method reports
/// its last accepted state through its observer.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepFailure {
    /// The right-hand side reported an error when evaluated at time `t`.
    #[error("right-hand side failed at t = {t}: {source}")]
    Rhs {
        /// Time of the failing evaluation.
        t: f64,
        /// What the right-hand side reported.
        source: RhsError,
    },
    /// The right-hand side returned a NaN or infinite derivative when evaluated at time `t`, or
    /// a step ending at `t` produced a non-finite state.
    #[error("non-finite derivative or state at t = {t}")]
    NonFinite {
        /// Time of the offending evaluation or step end.
        t: f64,
    },
    /// The step-size controller asked for a step `h` below the minimum (the settings' `h_min`
    /// or the floating-point resolution at `t`); typically a singularity near `t`.
    #[error("step size {h} too small at t = {t}")]
    StepTooSmall {
        /// Time of the last accepted state.
        t: f64,
        /// Step size the controller asked for.
        h: f64,
    },
    /// The run used up its step budget (accepted plus rejected steps).
    #[error("step budget of {steps} steps exhausted at t = {t}")]
    MaxSteps {
        /// Time of the last accepted state.
        t: f64,
        /// Number of steps attempted.
        steps: usize,
    },
    /// An argument or setting is malformed (NaN, out of range, `t_end < t0`, …).
    #[error("bad input `{field}` = {value}")]
    BadInput {
        /// Name of the argument or setting.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
}

/// `value` if it is finite, else [`StepFailure::BadInput`].
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, StepFailure> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(StepFailure::BadInput { field, value })
    }
}

/// `value` if it is finite and strictly positive, else [`StepFailure::BadInput`].
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, StepFailure> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(StepFailure::BadInput { field, value })
    }
}

/// Checks that every component of the initial state is finite.
pub(crate) fn finite_state<const N: usize>(
    field: &'static str,
    x: &[f64; N],
) -> Result<(), StepFailure> {
    match x.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(StepFailure::BadInput { field, value }),
        None => Ok(()),
    }
}

/// Checks `t0` and `t_end` of a forward run.
pub(crate) fn time_span(t0: f64, t_end: f64) -> Result<(), StepFailure> {
    finite("t0", t0)?;
    finite("t_end", t_end)?;
    if t_end < t0 {
        return Err(StepFailure::BadInput {
            field: "t_end (must be >= t0)",
            value: t_end,
        });
    }
    Ok(())
}
