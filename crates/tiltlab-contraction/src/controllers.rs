//! The contraction-based controllers of thesis Ch. 5 and their closed-loop simulations.
//!
//! # Control laws
//!
//! - [`SynchronisationController`], (5.13): u(x, z, t) = −κ [u_f(x, t) − u_f(z, t)];
//! - [`AdaptiveController`], (5.20) with the reading of docs/decisions.md of (5.20b):
//!
//!   ```text
//!   u = −κ [u_f(x, t) − u_f(z, t)] + φ(x)ᵀ θ̂                                   (5.20a)
//!   θ̂̇ = −Γ [φ(x) g(x, t)ᵀ P(x, t) (x − z) + σ θ̂]                             (5.20b)
//!   ```
//!
//!   (σ > 0 is a σ-modification; the thesis prints σ = −0.01, the destabilising sign);
//! - [`OutputFeedbackController`], (5.37): u(y_x, y_z, t) = −κ [u_f(y_x, t) − u_f(y_z, t)].
//!
//! Each takes any [`FeedbackPotential`]/[`OutputPotential`] (and, for (5.20b), any
//! [`ContractionMetric`]); the certificates of [`crate::certificate`] say for which κ (κ ≥ ρ/2) they are
//! contracting.
//!
//! # Closed loops
//!
//! The reference follows the nominal dynamics (5.10a), ż = f(z, t) + g(z, t) ψ(t); the plant
//! (5.10b)/(5.17b) is ẋ = f(x, t) + g(x, t) [ψ(t) + u − φ(x)ᵀ ϑ] (ϑ = 0 without uncertainty).
//! The integrators of `tiltlab-sim` run on the stacked state s = (z, e, θ̂) with the error
//! e = x − z integrated directly (ė = ẋ − ż; the same ODE in other coordinates), so that the
//! error tolerance of DOPRI5 resolves e itself down to its absolute tolerance instead of the
//! round-off of |x| — the noise-free runs reach errors of 1e-12 and below. The stacked size
//! `S` (2n, or 2n + d with adaptation) is fixed by the solver the caller passes, e.g.
//! `Dopri5::<7>` for the one-parameter adaptive Lorenz loop; a wrong `S` is a
//! [`ContractionError::Dimension`].
//!
//! - noise-free: [`simulate_synchronisation`], [`simulate_adaptive`],
//!   [`simulate_output_feedback`] with [`Dopri5`] (use [`tight_dopri5_settings`]), sampled on
//!   the output grid t₀ + k·dt_out (the integrator stops there exactly);
//! - noisy (§5.4.5.2): [`simulate_output_feedback_noisy`], fixed-step [`Rk4`] with seeded
//!   Gaussian noise on the fed-back output and on the applied input, each drawn once per step
//!   and held over it (zero-order hold): y_meas = h(x) + σ_y n_y and
//!   u_applied = u(y_meas, h(z)) + σ_u n_u, with n_y from `Stream(seed, run, MeasurementNoise)`
//!   and n_u from `Stream(seed, run, Other(1))`.
//!
//! A run returns a [`ClosedLoopRun`]: the time series t, x, z, ‖x − z‖, u, θ̂, and
//! `final_error`, `error_decay_rate` (a least-squares fit of ln‖e‖ against t over the window
//! of [`DecayWindow`]), `theta_hat`, `theta_true`.
//!
//! The Lorenz runs of §5.3.2 and §5.4.5 built on these loops are
//! [`crate::lorenz::LorenzExperiment`].

use nalgebra::{SMatrix, SVector};
use tiltlab_sim::{Dopri5, Dopri5Settings, Purpose, RhsError, Rk4, Stream, ode_fn};

use crate::ContractionError;
use crate::metric::{ContractionMetric, FeedbackPotential, OutputPotential, symmetric_eigenvalues};
use crate::system::{
    ControlAffine, FnField, MatchedUncertainty, VectorField, check_finite_vec, reference_jacobian,
};

fn check_gain(name: &'static str, value: f64) -> Result<f64, ContractionError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ContractionError::BadParameter {
            name,
            value,
            why: "must be finite and non-negative",
        })
    }
}

/// The synchronisation controller (5.13), u = −κ [u_f(x, t) − u_f(z, t)].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynchronisationController<U> {
    kappa: f64,
    potential: U,
}

impl<U> SynchronisationController<U> {
    /// A controller with gain κ ≥ 0 (contracting for κ ≥ ρ/2, see [`crate::certificate`]).
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for a negative or non-finite κ.
    pub fn new(kappa: f64, potential: U) -> Result<Self, ContractionError> {
        Ok(SynchronisationController {
            kappa: check_gain("kappa", kappa)?,
            potential,
        })
    }

    /// κ.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// u_f.
    pub fn potential(&self) -> &U {
        &self.potential
    }

    /// u(x, z, t) = −κ [u_f(x, t) − u_f(z, t)].
    pub fn control<const N: usize, const M: usize>(
        &self,
        x: &SVector<f64, N>,
        z: &SVector<f64, N>,
        t: f64,
    ) -> SVector<f64, M>
    where
        U: FeedbackPotential<N, M>,
    {
        (self.potential.potential(x, t) - self.potential.potential(z, t)) * (-self.kappa)
    }
}

/// The adaptive controller (5.20) with `D` estimated parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveController<U, const D: usize> {
    kappa: f64,
    gamma: SMatrix<f64, D, D>,
    sigma: f64,
    potential: U,
}

impl<U, const D: usize> AdaptiveController<U, D> {
    /// A controller with gain κ ≥ 0, adaptation gain Γ = Γᵀ ≻ 0 and σ-modification σ (finite;
    /// σ > 0 is the usual leakage, σ = 0 the pure gradient law, σ < 0 the thesis's printed,
    /// destabilising sign).
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for a bad κ or σ or a non-finite/asymmetric Γ,
    /// [`ContractionError::Singular`] for a Γ that is not positive definite.
    pub fn new(
        kappa: f64,
        gamma: SMatrix<f64, D, D>,
        sigma: f64,
        potential: U,
    ) -> Result<Self, ContractionError> {
        let kappa = check_gain("kappa", kappa)?;
        if !sigma.is_finite() {
            return Err(ContractionError::BadParameter {
                name: "sigma",
                value: sigma,
                why: "must be finite",
            });
        }
        if let Some(&value) = gamma.iter().find(|v| !v.is_finite()) {
            return Err(ContractionError::BadParameter {
                name: "Gamma",
                value,
                why: "entries must be finite",
            });
        }
        let asym = (gamma - gamma.transpose()).amax();
        if asym > 1e-12 * gamma.amax().max(1.0) {
            return Err(ContractionError::BadParameter {
                name: "Gamma",
                value: asym,
                why: "must be symmetric",
            });
        }
        if D > 0 && symmetric_eigenvalues(&gamma)[0] <= 0.0 {
            return Err(ContractionError::Singular {
                what: "adaptation gain Gamma (must be positive definite)",
            });
        }
        Ok(AdaptiveController {
            kappa,
            gamma,
            sigma,
            potential,
        })
    }

    /// κ.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// Γ.
    pub fn gamma(&self) -> &SMatrix<f64, D, D> {
        &self.gamma
    }

    /// σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// u_f.
    pub fn potential(&self) -> &U {
        &self.potential
    }

    /// (5.20a): u = −κ [u_f(x, t) − u_f(z, t)] + φ(x)ᵀ θ̂, with `regressor` = φ(x) ∈ ℝ^{d×m}.
    pub fn control<const N: usize, const M: usize>(
        &self,
        x: &SVector<f64, N>,
        z: &SVector<f64, N>,
        t: f64,
        theta_hat: &SVector<f64, D>,
        regressor: &SMatrix<f64, D, M>,
    ) -> SVector<f64, M>
    where
        U: FeedbackPotential<N, M>,
    {
        (self.potential.potential(x, t) - self.potential.potential(z, t)) * (-self.kappa)
            + regressor.transpose() * theta_hat
    }

    /// (5.20b): θ̂̇ = −Γ [φ(x) g(x, t)ᵀ P(x, t) (x − z) + σ θ̂], with `g` = g(x, t),
    /// `p` = P(x, t) and `regressor` = φ(x).
    pub fn adaptation<const N: usize, const M: usize>(
        &self,
        g: &SMatrix<f64, N, M>,
        p: &SMatrix<f64, N, N>,
        error: &SVector<f64, N>,
        theta_hat: &SVector<f64, D>,
        regressor: &SMatrix<f64, D, M>,
    ) -> SVector<f64, D> {
        -(self.gamma * (regressor * (g.transpose() * (p * error)) + theta_hat * self.sigma))
    }
}

/// The output-feedback controller (5.37), u = −κ [u_f(y_x, t) − u_f(y_z, t)].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputFeedbackController<U> {
    kappa: f64,
    potential: U,
}

impl<U> OutputFeedbackController<U> {
    /// A controller with gain κ ≥ 0 (κ ≥ ρ/2 by the proof (5.44e); Theorem 5.4.1's "κ ≥ p̲/2"
    /// is a typo).
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for a negative or non-finite κ.
    pub fn new(kappa: f64, potential: U) -> Result<Self, ContractionError> {
        Ok(OutputFeedbackController {
            kappa: check_gain("kappa", kappa)?,
            potential,
        })
    }

    /// κ.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// u_f.
    pub fn potential(&self) -> &U {
        &self.potential
    }

    /// u(y_x, y_z, t) = −κ [u_f(y_x, t) − u_f(y_z, t)].
    pub fn control<const P: usize, const M: usize>(
        &self,
        y_x: &SVector<f64, P>,
        y_z: &SVector<f64, P>,
        t: f64,
    ) -> SVector<f64, M>
    where
        U: OutputPotential<P, M>,
    {
        (self.potential.potential(y_x, t) - self.potential.potential(y_z, t)) * (-self.kappa)
    }
}

/// The closed-loop virtual system of the synchronisation controller with the reference frozen
/// at `z`: F(x, t) = f(x, t) + g(x, t) [ψ(t) − κ (u_f(x, t) − u_f(z, t))], with
/// ∂F/∂x = ∂f/∂x + Σⱼ wⱼ ∂gⱼ/∂x − κ g ∂u_f/∂x (w the bracket). Its contraction (5.9) in P is
/// what the proof of Thm 5.3.1 shows, (5.28d).
pub fn synchronisation_field<'a, S, U, F, const N: usize, const M: usize, const P: usize>(
    system: &'a S,
    controller: &'a SynchronisationController<U>,
    psi: &'a F,
    z: SVector<f64, N>,
) -> impl VectorField<N> + 'a
where
    S: ControlAffine<N, M, P> + ?Sized,
    U: FeedbackPotential<N, M>,
    F: Fn(f64) -> SVector<f64, M> + ?Sized,
{
    FnField {
        value: move |x: &SVector<f64, N>, t: f64| {
            system.vector_field(x, t, &(psi(t) + controller.control(x, &z, t)))
        },
        jacobian: move |x: &SVector<f64, N>, t: f64| {
            let w = psi(t) + controller.control(x, &z, t);
            reference_jacobian(system, x, t, &w)
                - system.input_matrix(x, t) * controller.potential.gradient(x, t) * controller.kappa
        },
    }
}

/// DOPRI5 settings for the noise-free runs: rtol = 1e-10, atol = 1e-14 (on the stacked
/// (z, e, θ̂), so e is resolved to ~1e-14 absolute), at most 2·10⁶ steps.
pub fn tight_dopri5_settings() -> Dopri5Settings {
    Dopri5Settings {
        rtol: 1e-10,
        atol: 1e-14,
        max_steps: 2_000_000,
        ..Default::default()
    }
}

/// The part of ln‖e‖(t) that [`fit_decay_rate`] fits: from the first sample after the peak
/// ‖e‖_max at or below ‖e‖_max·10^(−`start_decades`) (skipping the overshoot and the fast
/// transient) to the first later sample at or below max(‖e‖_max·10^(−`end_decades`),
/// `floor`) (before the numerical floor or a residual plateau), or the last sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayWindow {
    /// Decades below the peak where the window starts.
    pub start_decades: f64,
    /// Decades below the peak where the window ends.
    pub end_decades: f64,
    /// Absolute error below which the window always ends.
    pub floor: f64,
}

impl Default for DecayWindow {
    /// 1 to 7 decades below the peak, floor 1e-11.
    fn default() -> Self {
        DecayWindow {
            start_decades: 1.0,
            end_decades: 7.0,
            floor: 1e-11,
        }
    }
}

/// A least-squares fit of ln e against t over a [`DecayWindow`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayFit {
    /// −slope of the fit (positive for a decaying error), in 1/time.
    pub rate: f64,
    /// Window start time.
    pub t_start: f64,
    /// Window end time.
    pub t_end: f64,
    /// Samples in the window.
    pub samples: usize,
}

/// Fits ln e(t) = a − rate·t by least squares over the window of `window` (see
/// [`DecayWindow`]); `None` with fewer than 3 positive samples in the window or mismatched
/// lengths.
pub fn fit_decay_rate(t: &[f64], e: &[f64], window: &DecayWindow) -> Option<DecayFit> {
    if t.len() != e.len() || t.is_empty() {
        return None;
    }
    let (i_peak, &e_peak) = e
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    let start = e_peak * 10f64.powf(-window.start_decades);
    let end = (e_peak * 10f64.powf(-window.end_decades)).max(window.floor);
    let i_a = (i_peak..e.len()).find(|&i| e[i] <= start)?;
    let i_b = (i_a..e.len()).find(|&i| e[i] <= end).unwrap_or(e.len() - 1);
    let (mut n, mut st, mut sl, mut stt, mut stl) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in i_a..=i_b {
        if e[i] > 0.0 && e[i].is_finite() {
            let l = e[i].ln();
            n += 1.0;
            st += t[i];
            sl += l;
            stt += t[i] * t[i];
            stl += t[i] * l;
        }
    }
    if n < 3.0 {
        return None;
    }
    let denom = n * stt - st * st;
    if denom <= 0.0 {
        return None;
    }
    let slope = (n * stl - st * sl) / denom;
    Some(DecayFit {
        rate: -slope,
        t_start: t[i_a],
        t_end: t[i_b],
        samples: n as usize,
    })
}

/// Time span, output grid and decay window of a noise-free run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Initial time t₀.
    pub t0: f64,
    /// Final time.
    pub t_end: f64,
    /// Output spacing (the last output is exactly `t_end`).
    pub dt_out: f64,
    /// Window of the decay-rate fit.
    pub window: DecayWindow,
}

impl SimSettings {
    /// t ∈ [0, `t_end`], dt_out = 0.01, the default window.
    pub fn new(t_end: f64) -> Self {
        SimSettings {
            t0: 0.0,
            t_end,
            dt_out: 0.01,
            window: DecayWindow::default(),
        }
    }

    fn output_times(&self) -> Result<Vec<f64>, ContractionError> {
        let span = self.t_end - self.t0;
        if !(self.t0.is_finite() && self.t_end.is_finite() && span > 0.0) {
            return Err(ContractionError::BadParameter {
                name: "t_end",
                value: self.t_end,
                why: "t0 and t_end must be finite with t_end > t0",
            });
        }
        if !(self.dt_out.is_finite() && self.dt_out > 0.0 && span / self.dt_out <= 1e7) {
            return Err(ContractionError::BadParameter {
                name: "dt_out",
                value: self.dt_out,
                why: "must be positive with at most 1e7 outputs",
            });
        }
        let n = (span / self.dt_out * (1.0 - 1e-12)).ceil() as usize;
        Ok((1..=n)
            .map(|k| {
                if k == n {
                    self.t_end
                } else {
                    self.t0 + k as f64 * self.dt_out
                }
            })
            .collect())
    }
}

/// Time span, step, noise and seeds of a noisy fixed-step run (§5.4.5.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoisySettings {
    /// Initial time t₀.
    pub t0: f64,
    /// Final time.
    pub t_end: f64,
    /// RK4 step h (the last step is shortened to land on `t_end`).
    pub h: f64,
    /// Record every this many steps (and the last one).
    pub record_every: usize,
    /// Standard deviation of the output noise on y_x.
    pub sigma_y: f64,
    /// Standard deviation of the input noise on u.
    pub sigma_u: f64,
    /// Campaign seed.
    pub seed: u64,
    /// Run index.
    pub run: u64,
    /// Window of the decay-rate fit.
    pub window: DecayWindow,
}

/// A closed-loop run: time series and summary (n states, m inputs, d estimated parameters;
/// d = 0 without adaptation).
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopRun<const N: usize, const M: usize, const D: usize> {
    /// Sample times.
    pub t: Vec<f64>,
    /// Plant states x(t).
    pub x: Vec<SVector<f64, N>>,
    /// Reference states z(t).
    pub z: Vec<SVector<f64, N>>,
    /// ‖x(t) − z(t)‖ (Euclidean).
    pub error_norm: Vec<f64>,
    /// The feedback input u(t) (as applied, noise included; without ψ).
    pub u: Vec<SVector<f64, M>>,
    /// θ̂(t).
    pub theta_hat_series: Vec<SVector<f64, D>>,
    /// ‖x − z‖ at the final time.
    pub final_error: f64,
    /// Fitted exponential decay rate of ‖x − z‖ ([`fit_decay_rate`]); `None` if the error
    /// does not decay over the window.
    pub error_decay_rate: Option<f64>,
    /// The full fit behind `error_decay_rate`.
    pub decay_fit: Option<DecayFit>,
    /// θ̂ at the final time.
    pub theta_hat: SVector<f64, D>,
    /// The true ϑ of the plant.
    pub theta_true: SVector<f64, D>,
}

impl<const N: usize, const M: usize, const D: usize> ClosedLoopRun<N, M, D> {
    fn with_capacity(n: usize, theta_true: SVector<f64, D>) -> Self {
        ClosedLoopRun {
            t: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            z: Vec::with_capacity(n),
            error_norm: Vec::with_capacity(n),
            u: Vec::with_capacity(n),
            theta_hat_series: Vec::with_capacity(n),
            final_error: f64::NAN,
            error_decay_rate: None,
            decay_fit: None,
            theta_hat: SVector::zeros(),
            theta_true,
        }
    }

    fn record(
        &mut self,
        t: f64,
        z: SVector<f64, N>,
        e: SVector<f64, N>,
        theta: SVector<f64, D>,
        u: SVector<f64, M>,
    ) {
        self.t.push(t);
        self.x.push(z + e);
        self.z.push(z);
        self.error_norm.push(e.norm());
        self.theta_hat_series.push(theta);
        self.u.push(u);
    }

    fn finish(mut self, window: &DecayWindow) -> Self {
        self.final_error = self.error_norm.last().copied().unwrap_or(f64::NAN);
        self.theta_hat = self
            .theta_hat_series
            .last()
            .copied()
            .unwrap_or_else(SVector::zeros);
        self.decay_fit = fit_decay_rate(&self.t, &self.error_norm, window);
        self.error_decay_rate = self.decay_fit.map(|f| f.rate);
        self
    }

    /// max ‖e(t)‖ / (c e^{−rate (t − t₀)} ‖e(t₀)‖) over the samples where the bound
    /// c e^{−rate (t − t₀)} ‖e(t₀)‖ is at least `floor` (below it the error sits at the
    /// integrator's round-off floor, which no exponential bound survives): at most 1 iff the
    /// run satisfies the bound ‖e(t)‖ ≤ c e^{−rate(t − t₀)} ‖e(t₀)‖ of (5.33)/(5.40) there
    /// (c = √(p̄/p̲)). NaN for an empty run or e(t₀) = 0.
    pub fn exponential_bound_ratio(&self, rate: f64, c: f64, floor: f64) -> f64 {
        let (Some(&t0), Some(&e0)) = (self.t.first(), self.error_norm.first()) else {
            return f64::NAN;
        };
        if e0 <= 0.0 {
            return f64::NAN;
        }
        self.t
            .iter()
            .zip(&self.error_norm)
            .map(|(&t, &e)| (e, c * (-rate * (t - t0)).exp() * e0))
            .filter(|&(_, bound)| bound >= floor)
            .map(|(e, bound)| e / bound)
            .fold(0.0, f64::max)
    }

    /// max ‖θ̂(t_final) − ϑ‖∞.
    pub fn theta_error(&self) -> f64 {
        (self.theta_hat - self.theta_true).amax()
    }
}

fn check_stack(what: &'static str, expected: usize, got: usize) -> Result<(), ContractionError> {
    if expected == got {
        Ok(())
    } else {
        Err(ContractionError::Dimension {
            what,
            expected,
            got,
        })
    }
}

fn read<const N: usize, const S: usize>(s: &[f64; S], offset: usize) -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|i, _| s.get(offset + i).copied().unwrap_or(f64::NAN))
}

fn write<const N: usize, const S: usize>(v: &SVector<f64, N>, out: &mut [f64; S], offset: usize) {
    for (i, &vi) in v.iter().enumerate() {
        if let Some(o) = out.get_mut(offset + i) {
            *o = vi;
        }
    }
}

fn finite_or_err(values: &[f64]) -> Result<(), RhsError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(RhsError::NonFinite { index }),
        None => Ok(()),
    }
}

/// Integrates `rhs` with DOPRI5 from `s0` through the output grid of `settings`, calling
/// `record` at t₀ and every output time.
fn run_dopri<const S: usize, R, O>(
    solver: &mut Dopri5<S>,
    rhs: R,
    s0: [f64; S],
    settings: &SimSettings,
    mut record: O,
) -> Result<(), ContractionError>
where
    R: Fn(f64, &[f64; S], &mut [f64; S]) -> Result<(), RhsError>,
    O: FnMut(f64, &[f64; S]),
{
    let times = settings.output_times()?;
    let sys = ode_fn(rhs);
    record(settings.t0, &s0);
    solver.integrate_to_times(&sys, settings.t0, &s0, &times, |t, s| record(t, s))?;
    Ok(())
}

/// The synchronisation loop (5.10) with (5.13), noise-free, integrated by `solver`
/// (`S = 2n`): reference ż = f(z) + g(z)ψ, plant ẋ = f(x) + g(x)[ψ + u(x, z, t)].
///
/// # Errors
/// [`ContractionError::Dimension`] if `S ≠ 2n`; [`ContractionError::BadParameter`] for
/// non-finite initial states or a bad time grid; [`ContractionError::Integration`] if the
/// integration fails.
pub fn simulate_synchronisation<
    Sys,
    U,
    F,
    const N: usize,
    const M: usize,
    const P: usize,
    const S: usize,
>(
    system: &Sys,
    controller: &SynchronisationController<U>,
    psi: &F,
    z0: &SVector<f64, N>,
    x0: &SVector<f64, N>,
    settings: &SimSettings,
    solver: &mut Dopri5<S>,
) -> Result<ClosedLoopRun<N, M, 0>, ContractionError>
where
    Sys: ControlAffine<N, M, P> + ?Sized,
    U: FeedbackPotential<N, M>,
    F: Fn(f64) -> SVector<f64, M> + ?Sized,
{
    simulate_error_loop(system, psi, z0, x0, settings, solver, |x, z, t| {
        controller.control(x, z, t)
    })
}

/// The noise-free reference/plant pair shared by [`simulate_synchronisation`] and
/// [`simulate_output_feedback`] (`S = 2n`): reference ż = f(z) + g(z)ψ, plant
/// ẋ = f(x) + g(x)[ψ + u] with u = `control(x, z, t)`, stacked as (z, x − z).
fn simulate_error_loop<Sys, F, C, const N: usize, const M: usize, const P: usize, const S: usize>(
    system: &Sys,
    psi: &F,
    z0: &SVector<f64, N>,
    x0: &SVector<f64, N>,
    settings: &SimSettings,
    solver: &mut Dopri5<S>,
    control: C,
) -> Result<ClosedLoopRun<N, M, 0>, ContractionError>
where
    Sys: ControlAffine<N, M, P> + ?Sized,
    F: Fn(f64) -> SVector<f64, M> + ?Sized,
    C: Fn(&SVector<f64, N>, &SVector<f64, N>, f64) -> SVector<f64, M>,
{
    check_stack("stacked state size S (= 2n) of the solver", 2 * N, S)?;
    check_finite_vec("z0", z0)?;
    check_finite_vec("x0", x0)?;
    let mut s0 = [0.0; S];
    write(z0, &mut s0, 0);
    write(&(x0 - z0), &mut s0, N);
    let rhs = |t: f64, s: &[f64; S], ds: &mut [f64; S]| {
        finite_or_err(s)?;
        let z: SVector<f64, N> = read(s, 0);
        let e: SVector<f64, N> = read(s, N);
        let x = z + e;
        let w = psi(t);
        let u = control(&x, &z, t);
        let dz = system.vector_field(&z, t, &w);
        let dx = system.vector_field(&x, t, &(w + u));
        write(&dz, ds, 0);
        write(&(dx - dz), ds, N);
        Ok(())
    };
    let mut run =
        ClosedLoopRun::with_capacity(1 + settings.output_times()?.len(), SVector::zeros());
    run_dopri(solver, rhs, s0, settings, |t, s| {
        let z: SVector<f64, N> = read(s, 0);
        let e: SVector<f64, N> = read(s, N);
        let u = control(&(z + e), &z, t);
        run.record(t, z, e, SVector::zeros(), u);
    })?;
    Ok(run.finish(&settings.window))
}

/// The adaptive loop (5.17) with (5.20), noise-free, integrated by `solver` (`S = 2n + d`):
/// reference ż = f(z) + g(z)ψ (nominal), plant ẋ = f(x) + g(x)[ψ + u − φ(x)ᵀϑ] with
/// u = −κ[u_f(x) − u_f(z)] + φ(x)ᵀθ̂ and θ̂̇ = −Γ[φ(x) gᵀ(x) P(x)(x − z) + σθ̂], from θ̂(t₀) =
/// `theta0`.
///
/// # Errors
/// [`ContractionError::Dimension`] if `S ≠ 2n + d`; [`ContractionError::BadParameter`] for
/// non-finite initial states, parameters or a bad time grid;
/// [`ContractionError::Integration`] if the integration fails.
#[allow(
    clippy::too_many_arguments,
    reason = "the loop has that many ingredients"
)]
pub fn simulate_adaptive<
    Sys,
    Mt,
    U,
    Unc,
    F,
    const N: usize,
    const M: usize,
    const P: usize,
    const D: usize,
    const S: usize,
>(
    system: &Sys,
    metric: &Mt,
    controller: &AdaptiveController<U, D>,
    uncertainty: &Unc,
    theta_true: &SVector<f64, D>,
    psi: &F,
    z0: &SVector<f64, N>,
    x0: &SVector<f64, N>,
    theta0: &SVector<f64, D>,
    settings: &SimSettings,
    solver: &mut Dopri5<S>,
) -> Result<ClosedLoopRun<N, M, D>, ContractionError>
where
    Sys: ControlAffine<N, M, P> + ?Sized,
    Mt: ContractionMetric<N> + ?Sized,
    U: FeedbackPotential<N, M>,
    Unc: MatchedUncertainty<N, M, D> + ?Sized,
    F: Fn(f64) -> SVector<f64, M> + ?Sized,
{
    check_stack(
        "stacked state size S (= 2n + d) of the solver",
        2 * N + D,
        S,
    )?;
    check_finite_vec("z0", z0)?;
    check_finite_vec("x0", x0)?;
    check_finite_vec("theta0", theta0)?;
    check_finite_vec("theta_true", theta_true)?;
    let mut s0 = [0.0; S];
    write(z0, &mut s0, 0);
    write(&(x0 - z0), &mut s0, N);
    write(theta0, &mut s0, 2 * N);
    let theta_true_v = *theta_true;
    let rhs = |t: f64, s: &[f64; S], ds: &mut [f64; S]| {
        finite_or_err(s)?;
        let z: SVector<f64, N> = read(s, 0);
        let e: SVector<f64, N> = read(s, N);
        let th: SVector<f64, D> = read(s, 2 * N);
        let x = z + e;
        let w = psi(t);
        let phi_x = uncertainty.regressor(&x);
        let u = controller.control(&x, &z, t, &th, &phi_x);
        let dz = system.vector_field(&z, t, &w);
        let dx = system.vector_field(&x, t, &(w + u - phi_x.transpose() * theta_true_v));
        let g = system.input_matrix(&x, t);
        let dth = controller.adaptation(&g, &metric.metric(&x, t), &e, &th, &phi_x);
        write(&dz, ds, 0);
        write(&(dx - dz), ds, N);
        write(&dth, ds, 2 * N);
        Ok(())
    };
    let mut run = ClosedLoopRun::with_capacity(1 + settings.output_times()?.len(), theta_true_v);
    run_dopri(solver, rhs, s0, settings, |t, s| {
        let z: SVector<f64, N> = read(s, 0);
        let e: SVector<f64, N> = read(s, N);
        let th: SVector<f64, D> = read(s, 2 * N);
        let x = z + e;
        let u = controller.control(&x, &z, t, &th, &uncertainty.regressor(&x));
        run.record(t, z, e, th, u);
    })?;
    Ok(run.finish(&settings.window))
}

/// The output-feedback loop (5.10) with (5.37), noise-free, integrated by `solver`
/// (`S = 2n`): plant ẋ = f(x) + g(x)[ψ + u(h(x), h(z), t)].
///
/// # Errors
/// As [`simulate_synchronisation`].
pub fn simulate_output_feedback<
    Sys,
    U,
    F,
    const N: usize,
    const M: usize,
    const P: usize,
    const S: usize,
>(
    system: &Sys,
    controller: &OutputFeedbackController<U>,
    psi: &F,
    z0: &SVector<f64, N>,
    x0: &SVector<f64, N>,
    settings: &SimSettings,
    solver: &mut Dopri5<S>,
) -> Result<ClosedLoopRun<N, M, 0>, ContractionError>
where
    Sys: ControlAffine<N, M, P> + ?Sized,
    U: OutputPotential<P, M>,
    F: Fn(f64) -> SVector<f64, M> + ?Sized,
{
    simulate_error_loop(system, psi, z0, x0, settings, solver, |x, z, t| {
        controller.control(&system.output(x), &system.output(z), t)
    })
}

/// The output-feedback loop of §5.4.5.2 with measurement and input noise, fixed-step RK4
/// (`S = 2n`); see the module docs for the noise model.
///
/// # Errors
/// [`ContractionError::Dimension`] if `S ≠ 2n`; [`ContractionError::BadParameter`] for
/// non-finite initial states, a bad span/step (at most 10⁸ steps), `record_every = 0` or
/// negative/non-finite noise levels; [`ContractionError::Integration`] if a step fails.
pub fn simulate_output_feedback_noisy<
    Sys,
    U,
    F,
    const N: usize,
    const M: usize,
    const P: usize,
    const S: usize,
>(
    system: &Sys,
    controller: &OutputFeedbackController<U>,
    psi: &F,
    z0: &SVector<f64, N>,
    x0: &SVector<f64, N>,
    settings: &NoisySettings,
    solver: &mut Rk4<S>,
) -> Result<ClosedLoopRun<N, M, 0>, ContractionError>
where
    Sys: ControlAffine<N, M, P> + ?Sized,
    U: OutputPotential<P, M>,
    F: Fn(f64) -> SVector<f64, M> + ?Sized,
{
    check_stack("stacked state size S (= 2n) of the solver", 2 * N, S)?;
    check_finite_vec("z0", z0)?;
    check_finite_vec("x0", x0)?;
    let span = settings.t_end - settings.t0;
    if !(settings.t0.is_finite() && settings.t_end.is_finite() && span > 0.0) {
        return Err(ContractionError::BadParameter {
            name: "t_end",
            value: settings.t_end,
            why: "t0 and t_end must be finite with t_end > t0",
        });
    }
    if !(settings.h.is_finite() && settings.h > 0.0 && span / settings.h <= 1e8) {
        return Err(ContractionError::BadParameter {
            name: "h",
            value: settings.h,
            why: "must be positive with at most 1e8 steps",
        });
    }
    if settings.record_every == 0 {
        return Err(ContractionError::BadParameter {
            name: "record_every",
            value: 0.0,
            why: "must be at least 1",
        });
    }
    let sigma_y = check_gain("sigma_y", settings.sigma_y)?;
    let sigma_u = check_gain("sigma_u", settings.sigma_u)?;
    let mut noise_y = Stream::new(settings.seed, settings.run, Purpose::MeasurementNoise);
    let mut noise_u = Stream::new(settings.seed, settings.run, Purpose::Other(1));
    let n_steps = (span / settings.h * (1.0 - 1e-12)).ceil() as usize;
    let mut run =
        ClosedLoopRun::with_capacity(2 + n_steps / settings.record_every, SVector::zeros());
    let mut s = [0.0; S];
    write(z0, &mut s, 0);
    write(&(x0 - z0), &mut s, N);
    let draw = |ny: &mut Stream, nu: &mut Stream| {
        let dy = SVector::<f64, P>::from_fn(|_, _| sigma_y * ny.normal());
        let du = SVector::<f64, M>::from_fn(|_, _| sigma_u * nu.normal());
        (dy, du)
    };
    let (mut dy, mut du) = draw(&mut noise_y, &mut noise_u);
    let applied = |s: &[f64; S], t: f64, dy: &SVector<f64, P>, du: &SVector<f64, M>| {
        let z: SVector<f64, N> = read(s, 0);
        let e: SVector<f64, N> = read(s, N);
        controller.control(&(system.output(&(z + e)) + dy), &system.output(&z), t) + du
    };
    {
        let z: SVector<f64, N> = read(&s, 0);
        let e: SVector<f64, N> = read(&s, N);
        run.record(
            settings.t0,
            z,
            e,
            SVector::zeros(),
            applied(&s, settings.t0, &dy, &du),
        );
    }
    for k in 0..n_steps {
        let t = settings.t0 + k as f64 * settings.h;
        let t_next = if k + 1 == n_steps {
            settings.t_end
        } else {
            settings.t0 + (k + 1) as f64 * settings.h
        };
        let (hold_y, hold_u) = (dy, du);
        let rhs = ode_fn(move |t: f64, s: &[f64; S], ds: &mut [f64; S]| {
            finite_or_err(s)?;
            let z: SVector<f64, N> = read(s, 0);
            let e: SVector<f64, N> = read(s, N);
            let x = z + e;
            let w = psi(t);
            let u =
                controller.control(&(system.output(&x) + hold_y), &system.output(&z), t) + hold_u;
            let dz = system.vector_field(&z, t, &w);
            let dx = system.vector_field(&x, t, &(w + u));
            write(&dz, ds, 0);
            write(&(dx - dz), ds, N);
            Ok(())
        });
        solver.step(&rhs, t, &mut s, t_next - t)?;
        (dy, du) = draw(&mut noise_y, &mut noise_u);
        if (k + 1) % settings.record_every == 0 || k + 1 == n_steps {
            let z: SVector<f64, N> = read(&s, 0);
            let e: SVector<f64, N> = read(&s, N);
            run.record(
                t_next,
                z,
                e,
                SVector::zeros(),
                applied(&s, t_next, &dy, &du),
            );
        }
    }
    Ok(run.finish(&settings.window))
}
