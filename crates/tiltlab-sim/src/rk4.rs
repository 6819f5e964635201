//! The classical fixed-step Runge–Kutta method of order 4 (Hairer–Nørsett–Wanner I, §II.1,
//! Table 1.2, "the" Runge–Kutta method):
//!
//! ```text
//! k₁ = f(t, x)
//! k₂ = f(t + h/2, x + h/2 k₁)
//! k₃ = f(t + h/2, x + h/2 k₂)
//! k₄ = f(t + h,   x + h k₃)
//! x(t + h) ≈ x + h/6 (k₁ + 2 k₂ + 2 k₃ + k₄)        local error O(h⁵), global O(h⁴)
//! ```

#![allow(
    clippy::needless_range_loop,
    reason = "the stage formulas index x, the stage buffer and several kⱼ in lockstep; \
              zipping up to seven iterators would hide the tableau"
)]

use crate::{
    StepFailure, finite, finite_state, positive, system::OdeSystem, system::eval, time_span,
};

/// Largest number of steps [`Rk4::integrate`] accepts: `(t_end − t0)/h` must stay exactly
/// representable as a step index (2⁵³).
const MAX_FIXED_STEPS: f64 = 9_007_199_254_740_992.0;

/// Fixed-step RK4 on `N` states. Holds its stage buffers, so stepping allocates nothing.
#[derive(Debug, Clone)]
pub struct Rk4<const N: usize> {
    k1: [f64; N],
    k2: [f64; N],
    k3: [f64; N],
    k4: [f64; N],
    stage: [f64; N],
}

impl<const N: usize> Default for Rk4<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Rk4<N> {
    /// An integrator with zeroed stage buffers.
    pub fn new() -> Self {
        Rk4 {
            k1: [0.0; N],
            k2: [0.0; N],
            k3: [0.0; N],
            k4: [0.0; N],
            stage: [0.0; N],
        }
    }

    /// One RK4 step of size `h` from `(t, x)`; on success `x` holds the state at `t + h`, on
    /// failure it is unchanged.
    ///
    /// # Errors
    /// [`StepFailure::BadInput`] for a non-finite `t` or `h ≤ 0`/non-finite;
    /// [`StepFailure::Rhs`] or [`StepFailure::NonFinite`] (with the stage time) when an
    /// evaluation fails, [`StepFailure::NonFinite`] at `t + h` if the new state overflows.
    pub fn step<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        x: &mut [f64; N],
        h: f64,
    ) -> Result<(), StepFailure> {
        finite("t", t)?;
        positive("h", h)?;
        self.step_unchecked(sys, t, x, h)
    }

    fn step_unchecked<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        x: &mut [f64; N],
        h: f64,
    ) -> Result<(), StepFailure> {
        let half = 0.5 * h;
        let t_mid = t + half;
        eval(sys, t, x, &mut self.k1)?;
        for i in 0..N {
            self.stage[i] = x[i] + half * self.k1[i];
        }
        eval(sys, t_mid, &self.stage, &mut self.k2)?;
        for i in 0..N {
            self.stage[i] = x[i] + half * self.k2[i];
        }
        eval(sys, t_mid, &self.stage, &mut self.k3)?;
        for i in 0..N {
            self.stage[i] = x[i] + h * self.k3[i];
        }
        eval(sys, t + h, &self.stage, &mut self.k4)?;
        let sixth = h / 6.0;
        for i in 0..N {
            self.stage[i] =
                x[i] + sixth * (self.k1[i] + 2.0 * (self.k2[i] + self.k3[i]) + self.k4[i]);
        }
        if self.stage.iter().all(|v| v.is_finite()) {
            *x = self.stage;
            Ok(())
        } else {
            Err(StepFailure::NonFinite { t: t + h })
        }
    }

    /// Integrates from `(t0, x0)` to `t_end` with steps of size `h`; the last step is shortened
    /// so that the run ends exactly at `t_end` (step `k` starts at `t0 + k h`, so times do not
    /// accumulate rounding). `t_end = t0` returns `x0`.
    ///
    /// # Errors
    /// [`StepFailure::BadInput`] for non-finite `t0`, `t_end` or `x0`, `t_end < t0` (forward
    /// only), `h ≤ 0` or more than 2⁵³ steps; otherwise as [`Rk4::step`].
    pub fn integrate<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t0: f64,
        x0: &[f64; N],
        t_end: f64,
        h: f64,
    ) -> Result<[f64; N], StepFailure> {
        self.integrate_with_observer(sys, t0, x0, t_end, h, |_, _| {})
    }

    /// As [`Rk4::integrate`], calling `observer(t, x)` at `t0` and after every step.
    ///
    /// # Errors
    /// As [`Rk4::integrate`]; the last state passed to `observer` is the last good one.
    pub fn integrate_with_observer<S, O>(
        &mut self,
        sys: &S,
        t0: f64,
        x0: &[f64; N],
        t_end: f64,
        h: f64,
        mut observer: O,
    ) -> Result<[f64; N], StepFailure>
    where
        S: OdeSystem<N> + ?Sized,
        O: FnMut(f64, &[f64; N]),
    {
        time_span(t0, t_end)?;
        positive("h", h)?;
        finite_state("x0", x0)?;
        let mut x = *x0;
        observer(t0, &x);
        let ratio = (t_end - t0) / h;
        if ratio > MAX_FIXED_STEPS {
            return Err(StepFailure::BadInput {
                field: "h",
                value: h,
            });
        }
        // (t_end − t0)/h carries a relative rounding error of a few ε: a ratio that is an
        // integer up to that error must not produce an extra sliver step.
        let n_steps = (ratio * (1.0 - 8.0 * f64::EPSILON)).ceil() as u64;
        for k in 0..n_steps {
            let t = t0 + k as f64 * h;
            let t_next = if k + 1 == n_steps {
                t_end
            } else {
                t0 + (k + 1) as f64 * h
            };
            self.step_unchecked(sys, t, &mut x, t_next - t)?;
            observer(t_next, &x);
        }
        Ok(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode_fn;

    #[test]
    fn one_step_matches_taylor_series_of_exponential() {
        // x' = x: one RK4 step gives the degree-4 Taylor polynomial of e^h exactly.
        let sys = ode_fn(|_, x: &[f64; 1], dx| {
            dx[0] = x[0];
            Ok(())
        });
        let h = 0.1;
        let mut x = [1.0];
        Rk4::new().step(&sys, 0.0, &mut x, h).expect("step");
        let taylor = 1.0 + h + h * h / 2.0 + h.powi(3) / 6.0 + h.powi(4) / 24.0;
        assert!(
            (x[0] - taylor).abs() <= 4.0 * f64::EPSILON,
            "{} vs {taylor}",
            x[0]
        );
    }

    #[test]
    fn lands_exactly_on_t_end_without_sliver_step() {
        let sys = ode_fn(|_, _: &[f64; 1], dx| {
            dx[0] = 1.0;
            Ok(())
        });
        let mut times = Vec::new();
        let x = Rk4::new()
            .integrate_with_observer(&sys, 0.0, &[0.0], 1.0, 0.1, |t, _| times.push(t))
            .expect("run");
        assert_eq!(times.len(), 11, "{times:?}");
        assert_eq!(times.last().copied(), Some(1.0));
        assert!((x[0] - 1.0).abs() <= 16.0 * f64::EPSILON);
        // A step that does not divide the span: last step shortened.
        let mut times = Vec::new();
        Rk4::new()
            .integrate_with_observer(&sys, 0.0, &[0.0], 1.0, 0.3, |t, _| times.push(t))
            .expect("run");
        assert_eq!(times.len(), 5, "{times:?}");
        assert_eq!(times.last().copied(), Some(1.0));
    }
}
