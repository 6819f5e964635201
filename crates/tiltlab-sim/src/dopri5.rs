//! The adaptive Dormand–Prince 5(4) pair (Dormand & Prince 1980, "A family of embedded
//! Runge–Kutta formulae"; Hairer–Nørsett–Wanner I, §II.5, Table 5.2), with local extrapolation
//! (the 5th-order solution is propagated) and FSAL (the last stage of an accepted step is the
//! first stage of the next).
//!
//! Butcher tableau (c | A, then b of order 5, then b̂ of order 4):
//!
//! ```text
//!  0    |
//!  1/5  | 1/5
//!  3/10 | 3/40        9/40
//!  4/5  | 44/45      −56/15       32/9
//!  8/9  | 19372/6561 −25360/2187  64448/6561  −212/729
//!  1    | 9017/3168  −355/33      46732/5247  49/176   −5103/18656
//!  1    | 35/384      0           500/1113    125/192  −2187/6784    11/84
//! ------+---------------------------------------------------------------------------
//!  b    | 35/384      0           500/1113    125/192  −2187/6784    11/84     0
//!  b̂    | 5179/57600  0           7571/16695  393/640  −92097/339200 187/2100  1/40
//! ```
//!
//! Error estimate and norm (HNW I, §II.4, (4.11)):
//!
//! ```text
//! eᵢ  = h Σⱼ (bⱼ − b̂ⱼ) kⱼ,ᵢ
//! scᵢ = atol + rtol · max(|xᵢ|, |x_newᵢ|)
//! err = sqrt( (1/N) Σᵢ (eᵢ / scᵢ)² )          accept the step iff err ≤ 1
//! ```
//!
//! Step-size control: the PI controller of HNW's `DOPRI5` code (Gustafsson's, with the
//! parameters of HNW I §II.4 and IV.2 "Lund stabilization"); after an accepted step
//!
//! ```text
//! h_new = h · min(fac_max, max(0.2, 0.9 · err^(−α) · err_prev^β)),  α = 0.2 − 0.75 β, β = 0.04
//! ```
//!
//! with `err_prev` the error of the previous accepted step (at least 1e-4) and `fac_max = 10`,
//! or `1` right after a rejection; after a rejection `h_new = h · max(0.2, 0.9 · err^(−α))`
//! (β = 0 gives the classical `0.9 · err^(−1/5)` rule of HNW I (4.13)). The PI term damps the
//! accept/reject oscillation of the plain rule on solutions whose error grows along the
//! trajectory. `h` is kept in `[h_min, h_max]`. The
//! initial step, unless given, follows HNW I §II.4 "Starting step size" (one extra evaluation).
//! A step shorter than `10 ε |t|` (or `h_min`) that the controller asks for is a
//! [`StepFailure::StepTooSmall`]; the final step onto an end or output time may be shorter.

#![allow(
    clippy::needless_range_loop,
    reason = "the stage formulas index x, the stage buffer and several kⱼ in lockstep; \
              zipping up to seven iterators would hide the tableau"
)]

use crate::{
    StepFailure, finite, finite_state, positive,
    system::{OdeSystem, eval},
    time_span,
};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;

/// 5th-order weights b (= the last row of A, FSAL; b₂ = b₇ = 0).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;

/// Error weights b − b̂ (e₂ = 0).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Safety factor of the controller.
const SAFETY: f64 = 0.9;
/// Smallest step-size ratio per step.
const FAC_MIN: f64 = 0.2;
/// Largest step-size ratio per step.
const FAC_MAX: f64 = 10.0;
/// PI controller: weight β of the previous error (HNW's `DOPRI5`, `BETA = 0.04`).
const BETA: f64 = 0.04;
/// PI controller: exponent α = 1/5 − 0.75 β of the current error.
const ALPHA: f64 = 0.2 - 0.75 * BETA;
/// Floor of the previous error in the PI term.
const ERR_PREV_MIN: f64 = 1e-4;
/// A step below `ROUNDOFF · |t|` cannot advance `t` reliably.
const ROUNDOFF: f64 = 10.0 * f64::EPSILON;

/// Tuning knobs of [`Dopri5`], checked by [`Dopri5::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Settings {
    /// Relative tolerance, `≥ 0`.
    pub rtol: f64,
    /// Absolute tolerance, `> 0` (keeps the error scale positive at zero components).
    pub atol: f64,
    /// First step size; `None` chooses it automatically (HNW I, §II.4).
    pub h_init: Option<f64>,
    /// Smallest step the controller may ask for, `≥ 0` (a shorter final step is allowed).
    pub h_min: f64,
    /// Largest step, `> 0`, may be `f64::INFINITY`.
    pub h_max: f64,
    /// Budget of attempted (accepted + rejected) steps per run.
    pub max_steps: usize,
}

impl Default for Dopri5Settings {
    /// `rtol = 1e-6`, `atol = 1e-9`, automatic first step, `h_min = 0`, `h_max = ∞`,
    /// `max_steps = 100 000`.
    fn default() -> Self {
        Dopri5Settings {
            rtol: 1e-6,
            atol: 1e-9,
            h_init: None,
            h_min: 0.0,
            h_max: f64::INFINITY,
            max_steps: 100_000,
        }
    }
}

impl Dopri5Settings {
    fn validate(&self) -> Result<(), StepFailure> {
        let bad = |field, value| Err(StepFailure::BadInput { field, value });
        if !(self.rtol.is_finite() && self.rtol >= 0.0) {
            return bad("rtol", self.rtol);
        }
        positive("atol", self.atol)?;
        if let Some(h) = self.h_init {
            positive("h_init", h)?;
        }
        if !(self.h_min.is_finite() && self.h_min >= 0.0) {
            return bad("h_min", self.h_min);
        }
        if !(self.h_max > 0.0 && self.h_max >= self.h_min) {
            return bad("h_max", self.h_max);
        }
        Ok(())
    }
}

/// Diagnostics of a [`Dopri5`] run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dopri5Info {
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected steps.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations, including the initial-step heuristic.
    pub rhs_evals: usize,
    /// Size of the last accepted step (0 if none).
    pub h_last: f64,
    /// Step size the controller proposes next.
    pub h_next: f64,
}

/// Final time, state and diagnostics of a successful [`Dopri5`] run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Solution<const N: usize> {
    /// Final time (exactly the requested end time).
    pub t: f64,
    /// State at `t`.
    pub x: [f64; N],
    /// Step and evaluation counts.
    pub info: Dopri5Info,
}

/// Mutable state of one run: the current point, the proposed step and the counters.
struct Run<const N: usize> {
    t: f64,
    x: [f64; N],
    h: f64,
    rejected_last: bool,
    /// Error norm of the previous accepted step (PI controller).
    err_prev: f64,
    info: Dopri5Info,
}

/// Adaptive Dormand–Prince 5(4) on `N` states. Holds its settings and stage buffers, so a run
/// allocates nothing.
#[derive(Debug, Clone)]
pub struct Dopri5<const N: usize> {
    settings: Dopri5Settings,
    /// Stages k₁…k₇; k₁ holds f(t, x) at the current point between steps (FSAL).
    k: [[f64; N]; 7],
    stage: [f64; N],
    x_new: [f64; N],
}

impl<const N: usize> Default for Dopri5<N> {
    /// With [`Dopri5Settings::default`].
    fn default() -> Self {
        Self::with_checked(Dopri5Settings::default())
    }
}

impl<const N: usize> Dopri5<N> {
    /// An integrator with checked settings.
    ///
    /// # Errors
    /// [`StepFailure::BadInput`] naming the first invalid setting.
    pub fn new(settings: Dopri5Settings) -> Result<Self, StepFailure> {
        settings.validate()?;
        Ok(Self::with_checked(settings))
    }

    fn with_checked(settings: Dopri5Settings) -> Self {
        Dopri5 {
            settings,
            k: [[0.0; N]; 7],
            stage: [0.0; N],
            x_new: [0.0; N],
        }
    }

    /// The settings.
    pub fn settings(&self) -> &Dopri5Settings {
        &self.settings
    }

    /// One Dormand–Prince step of size `h` from `(t, x)` without step-size control (7 fresh
    /// evaluations, no FSAL reuse); on success `x` holds the 5th-order state at `t + h` and the
    /// scaled error estimate `err` of the module docs is returned. For fixed-step use and for
    /// testing the order of the method.
    ///
    /// # Errors
    /// [`StepFailure::BadInput`] for a non-finite `t` or `h ≤ 0`/non-finite; otherwise
    /// [`StepFailure::Rhs`] or [`StepFailure::NonFinite`], with `x` unchanged.
    pub fn step_fixed<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        x: &mut [f64; N],
        h: f64,
    ) -> Result<f64, StepFailure> {
        finite("t", t)?;
        positive("h", h)?;
        eval(sys, t, x, &mut self.k[0])?;
        let err = self.trial(sys, t, x, h, t + h)?;
        *x = self.x_new;
        Ok(err)
    }

    /// Integrates from `(t0, x0)` to exactly `t_end` (forward only; `t_end = t0` returns `x0`).
    ///
    /// # Errors
    /// [`StepFailure::BadInput`] for non-finite `t0`, `t_end`, `x0` or `t_end < t0`;
    /// [`StepFailure::Rhs`], [`StepFailure::NonFinite`], [`StepFailure::StepTooSmall`] or
    /// [`StepFailure::MaxSteps`] when the run cannot be completed.
    pub fn integrate<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t0: f64,
        x0: &[f64; N],
        t_end: f64,
    ) -> Result<Dopri5Solution<N>, StepFailure> {
        self.integrate_with_observer(sys, t0, x0, t_end, |_, _| {})
    }

    /// As [`Dopri5::integrate`], calling `observer(t, x)` at `t0` and after every accepted step
    /// (the last call is at `t_end`).
    ///
    /// # Errors
    /// As [`Dopri5::integrate`]; on failure the last state passed to `observer` is the last
    /// accepted one.
    pub fn integrate_with_observer<S, O>(
        &mut self,
        sys: &S,
        t0: f64,
        x0: &[f64; N],
        t_end: f64,
        mut observer: O,
    ) -> Result<Dopri5Solution<N>, StepFailure>
    where
        S: OdeSystem<N> + ?Sized,
        O: FnMut(f64, &[f64; N]),
    {
        time_span(t0, t_end)?;
        finite_state("x0", x0)?;
        observer(t0, x0);
        let mut run = self.start(sys, t0, x0, t_end - t0)?;
        self.advance_to(sys, &mut run, t_end, &mut observer)?;
        Ok(Self::solution(&run))
    }

    /// Integrates from `(t0, x0)` through the non-decreasing output times `times` (all `≥ t0`),
    /// stopping at each one exactly (no interpolation) and calling `on_output(t, x)` there; the
    /// step-size controller carries over between outputs. Returns the state at the last time
    /// (`t0` and `x0` if `times` is empty).
    ///
    /// # Errors
    /// [`StepFailure::BadInput`] for a non-finite or decreasing time, a time before `t0` or a
    /// non-finite `x0`; otherwise as [`Dopri5::integrate`].
    pub fn integrate_to_times<S, O>(
        &mut self,
        sys: &S,
        t0: f64,
        x0: &[f64; N],
        times: &[f64],
        mut on_output: O,
    ) -> Result<Dopri5Solution<N>, StepFailure>
    where
        S: OdeSystem<N> + ?Sized,
        O: FnMut(f64, &[f64; N]),
    {
        finite("t0", t0)?;
        finite_state("x0", x0)?;
        let mut previous = t0;
        for &t in times {
            if !(t.is_finite() && t >= previous) {
                return Err(StepFailure::BadInput {
                    field: "times (finite, non-decreasing, >= t0)",
                    value: t,
                });
            }
            previous = t;
        }
        let mut run = self.start(sys, t0, x0, previous - t0)?;
        for &t in times {
            self.advance_to(sys, &mut run, t, &mut |_, _| {})?;
            on_output(t, &run.x);
        }
        Ok(Self::solution(&run))
    }

    fn solution(run: &Run<N>) -> Dopri5Solution<N> {
        let mut info = run.info;
        info.h_next = run.h;
        Dopri5Solution {
            t: run.t,
            x: run.x,
            info,
        }
    }

    /// Evaluates k₁ at `(t0, x0)` and chooses the first step for a run of length `span`.
    fn start<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t0: f64,
        x0: &[f64; N],
        span: f64,
    ) -> Result<Run<N>, StepFailure> {
        let mut info = Dopri5Info::default();
        eval(sys, t0, x0, &mut self.k[0])?;
        info.rhs_evals += 1;
        let s = self.settings;
        let h = match s.h_init {
            Some(h) => h,
            None if span > 0.0 => {
                info.rhs_evals += 1;
                self.initial_step(sys, t0, x0, span)?
            }
            None => s.h_max.min(1.0),
        };
        Ok(Run {
            t: t0,
            x: *x0,
            h: h.min(s.h_max).max(s.h_min),
            rejected_last: false,
            err_prev: ERR_PREV_MIN,
            info,
        })
    }

    /// HNW I, §II.4 "Starting step size" for order p = 5 (uses k₁ = f(t0, x0); one
    /// evaluation).
    fn initial_step<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t0: f64,
        x0: &[f64; N],
        span: f64,
    ) -> Result<f64, StepFailure> {
        let s = self.settings;
        let scale = |i: usize| s.atol + s.rtol * x0[i].abs();
        let d0 = rms(N, |i| x0[i] / scale(i));
        let d1 = rms(N, |i| self.k[0][i] / scale(i));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(span)
        .min(s.h_max);
        for i in 0..N {
            self.stage[i] = x0[i] + h0 * self.k[0][i];
        }
        eval(sys, t0 + h0, &self.stage, &mut self.k[1])?;
        let d2 = rms(N, |i| (self.k[1][i] - self.k[0][i]) / scale(i)) / h0;
        let d_max = d1.max(d2);
        let h1 = if d_max <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d_max).powf(1.0 / 5.0)
        };
        Ok((100.0 * h0).min(h1))
    }

    /// Advances `run` to exactly `t_target` with controlled steps; needs k₁ = f(run.t, run.x).
    fn advance_to<S, O>(
        &mut self,
        sys: &S,
        run: &mut Run<N>,
        t_target: f64,
        observer: &mut O,
    ) -> Result<(), StepFailure>
    where
        S: OdeSystem<N> + ?Sized,
        O: FnMut(f64, &[f64; N]),
    {
        let s = self.settings;
        while run.t < t_target {
            let steps = run.info.accepted_steps + run.info.rejected_steps;
            if steps >= s.max_steps {
                return Err(StepFailure::MaxSteps { t: run.t, steps });
            }
            let remaining = t_target - run.t;
            // Stretch a step by up to 1 % rather than leave a sliver (HNW's dopri5 does the
            // same).
            let last = 1.01 * run.h >= remaining;
            let h = if last { remaining } else { run.h };
            if !last && h < s.h_min.max(ROUNDOFF * run.t.abs()) {
                return Err(StepFailure::StepTooSmall { t: run.t, h });
            }
            let t_new = if last { t_target } else { run.t + h };
            let err = self.trial(sys, run.t, &run.x, h, t_new)?;
            run.info.rhs_evals += 6;
            // err^(−α); a NaN (not expected: all stages are finite) falls to FAC_MIN in `bounded`.
            let fac = SAFETY * err.powf(-ALPHA);
            if err <= 1.0 {
                run.t = t_new;
                run.x = self.x_new;
                self.k[0] = self.k[6];
                run.info.accepted_steps += 1;
                run.info.h_last = h;
                let fac_max = if run.rejected_last { 1.0 } else { FAC_MAX };
                let fac_pi = fac * run.err_prev.powf(BETA);
                run.err_prev = err.max(ERR_PREV_MIN);
                let mut h_next = h * bounded(fac_pi, FAC_MIN, fac_max);
                if last {
                    // A step shortened to hit t_target says nothing against the proposal.
                    h_next = h_next.max(run.h);
                }
                run.h = h_next.min(s.h_max).max(s.h_min);
                run.rejected_last = false;
                observer(run.t, &run.x);
            } else {
                run.info.rejected_steps += 1;
                run.h = h * bounded(fac, FAC_MIN, 1.0);
                run.rejected_last = true;
            }
        }
        Ok(())
    }

    /// Stages k₂…k₇ of a step of size `h` from `(t, x)` (k₁ must hold f(t, x)), the 5th-order
    /// state in `self.x_new` and the scaled error norm. `t_new` is `t + h`, passed in so that
    /// the last step evaluates exactly at the end time.
    fn trial<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        x: &[f64; N],
        h: f64,
        t_new: f64,
    ) -> Result<f64, StepFailure> {
        let k = &mut self.k;
        let y = &mut self.stage;
        for i in 0..N {
            y[i] = x[i] + h * A21 * k[0][i];
        }
        let [k1, k2, k3, k4, k5, k6, k7] = k;
        eval(sys, t + C2 * h, y, k2)?;
        for i in 0..N {
            y[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        eval(sys, t + C3 * h, y, k3)?;
        for i in 0..N {
            y[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        eval(sys, t + C4 * h, y, k4)?;
        for i in 0..N {
            y[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        eval(sys, t + C5 * h, y, k5)?;
        for i in 0..N {
            y[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        eval(sys, t_new, y, k6)?;
        let x_new = &mut self.x_new;
        for i in 0..N {
            x_new[i] = x[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
        }
        if !x_new.iter().all(|v| v.is_finite()) {
            return Err(StepFailure::NonFinite { t: t_new });
        }
        eval(sys, t_new, x_new, k7)?;
        let s = self.settings;
        Ok(rms(N, |i| {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            e / (s.atol + s.rtol * x[i].abs().max(x_new[i].abs()))
        }))
    }
}

/// `fac` limited to `[lo, hi]`, with NaN mapped to `lo` (unlike `f64::clamp`) so that a
/// corrupted error estimate shrinks the step.
fn bounded(fac: f64, lo: f64, hi: f64) -> f64 {
    if fac.is_nan() { lo } else { fac.clamp(lo, hi) }
}

/// `sqrt((1/n) Σᵢ vᵢ²)` of `v(0..n)`; 0 for `n = 0`.
fn rms(n: usize, v: impl Fn(usize) -> f64) -> f64 {
    if n == 0 {
        return 0.0;
    }
    ((0..n).map(|i| v(i).powi(2)).sum::<f64>() / n as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tolerance for identities between tableau rationals: a few ulps of the largest entry.
    const TABLEAU_TOL: f64 = 64.0 * f64::EPSILON;

    #[test]
    fn tableau_rows_sum_to_nodes_and_weights_are_consistent() {
        let rows: [(f64, &[f64]); 5] = [
            (C2, &[A21]),
            (C3, &[A31, A32]),
            (C4, &[A41, A42, A43]),
            (C5, &[A51, A52, A53, A54]),
            (1.0, &[A61, A62, A63, A64, A65]),
        ];
        for (c, row) in rows {
            let sum: f64 = row.iter().sum();
            assert!((sum - c).abs() < TABLEAU_TOL, "row sum {sum} vs c = {c}");
        }
        let b = [B1, 0.0, B3, B4, B5, B6, 0.0];
        assert!((b.iter().sum::<f64>() - 1.0).abs() < TABLEAU_TOL);
        let e = [E1, 0.0, E3, E4, E5, E6, E7];
        assert!(e.iter().sum::<f64>().abs() < TABLEAU_TOL);
        // b̂ = b − e against the printed 4th-order weights.
        let b_hat = [
            5179.0 / 57600.0,
            0.0,
            7571.0 / 16695.0,
            393.0 / 640.0,
            -92097.0 / 339200.0,
            187.0 / 2100.0,
            1.0 / 40.0,
        ];
        for j in 0..7 {
            assert!((b[j] - e[j] - b_hat[j]).abs() < TABLEAU_TOL, "b̂[{j}]");
        }
        // Order-5 condition Σ bᵢ cᵢ⁴ = 1/5.
        let c = [0.0, C2, C3, C4, C5, 1.0, 1.0];
        let q: f64 = (0..7).map(|j| b[j] * c[j].powi(4)).sum();
        assert!((q - 0.2).abs() < TABLEAU_TOL);
    }

    #[test]
    fn bad_settings_are_rejected() {
        let bad = [
            Dopri5Settings {
                rtol: -1.0,
                ..Default::default()
            },
            Dopri5Settings {
                atol: 0.0,
                ..Default::default()
            },
            Dopri5Settings {
                h_init: Some(f64::NAN),
                ..Default::default()
            },
            Dopri5Settings {
                h_min: 1.0,
                h_max: 0.5,
                ..Default::default()
            },
            Dopri5Settings {
                h_max: f64::NAN,
                ..Default::default()
            },
        ];
        for s in bad {
            assert!(
                matches!(Dopri5::<1>::new(s), Err(StepFailure::BadInput { .. })),
                "{s:?}"
            );
        }
    }
}
