//! The Lorenz experiment of thesis §5.3.2 and §5.4.5: [`LorenzExperiment`] holds every choice
//! the thesis leaves open for the Lorenz runs (ψ, initial conditions, horizon, gains, noise
//! levels, step) and runs the synchronisation (5.13), adaptive (5.20) and output-feedback
//! (5.37) loops of [`crate::controllers`] with them.

use nalgebra::{SMatrix, SVector, Vector3};
use tiltlab_sim::{Dopri5, Rk4};

use super::metric::LorenzMetric;
use super::system::{Lorenz, LorenzRegressor, THETA_TRUE_ONE, THETA_TRUE_TWO, psi_sin};
use crate::ContractionError;
use crate::controllers::{
    AdaptiveController, ClosedLoopRun, DecayWindow, NoisySettings, OutputFeedbackController,
    SimSettings, SynchronisationController, simulate_adaptive, simulate_output_feedback,
    simulate_output_feedback_noisy, simulate_synchronisation, tight_dopri5_settings,
};
use crate::metric::{ContractionMetric, FeedbackPotential, OutputPotential};

/// Every choice the thesis leaves open for the Lorenz runs of §5.3.2 and §5.4.5 (all ours,
/// see the field docs); [`LorenzExperiment::thesis_choice`] is the documented default.
///
/// ```
/// use tiltlab_contraction::lorenz::LorenzExperiment;
///
/// let ex = LorenzExperiment::thesis_choice();
/// let run = ex.run_adaptive_one(0, 0.0)?; // σ = 0: exact identification
/// assert!(run.final_error < 1e-7);
/// assert!((run.theta_hat[0] - run.theta_true[0]).abs() < 1e-6);
/// assert!(run.error_decay_rate.is_some_and(|r| r >= ex.lambda));
/// # Ok::<(), tiltlab_contraction::ContractionError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LorenzExperiment {
    /// The plant/reference model (5.34), σ = 10, ρ = 28, β = 8/3.
    pub system: Lorenz,
    /// The analytic metric P = DΦᵀ P̃ DΦ and u_f = e₁ᵀ P̃ Φ.
    pub metric: LorenzMetric,
    /// The certified rate λ of (5.14a).
    pub lambda: f64,
    /// The contraction constant ρ of (5.14a) (certified on [`LorenzExperiment::certificate_box`]).
    pub rho: f64,
    /// The feedback gain κ (≥ ρ/2).
    pub kappa: f64,
    /// Adaptation gain Γ = γ I.
    pub gamma: f64,
    /// σ-modification of (5.20b) (docs/decisions.md: +0.01; the thesis prints −0.01).
    pub sigma_mod: f64,
    /// Reference initial state z₀.
    pub z0: Vector3<f64>,
    /// Plant initial states x₀ (one run each).
    pub x0: Vec<Vector3<f64>>,
    /// Horizon of the noise-free runs.
    pub t_end: f64,
    /// Horizon of the noisy runs.
    pub t_end_noisy: f64,
    /// RK4 step of the noisy runs.
    pub h_noisy: f64,
    /// Output-noise standard deviation σ_y.
    pub sigma_y: f64,
    /// Input-noise standard deviation σ_u.
    pub sigma_u: f64,
    /// Noise seed.
    pub seed: u64,
}

impl Default for LorenzExperiment {
    /// [`LorenzExperiment::thesis_choice`].
    fn default() -> Self {
        Self::thesis_choice()
    }
}

impl LorenzExperiment {
    /// The certificate region (a box in x): x₁ ∈ [−25, 25], x₂ ∈ [−35, 35], x₃ ∈ [−5, 55],
    /// which contains the forced attractor and the transients of the runs.
    pub const BOX_LO: [f64; 3] = [-25.0, -35.0, -5.0];
    /// Upper corner of the certificate box.
    pub const BOX_HI: [f64; 3] = [25.0, 35.0, 55.0];

    /// Our documented choices (the thesis gives none of them):
    ///
    /// - ψ(t) = sin t ([`psi_sin`]);
    /// - metric [`LorenzMetric::thesis_choice`] (P̃ = diag(1, 0.02, 0.02)), rate λ = 2,
    ///   ρ = 1000 (the smallest ρ certifying λ = 2 on a 41³ grid of the box is ≈ 736),
    ///   κ = ρ/2 = 500;
    /// - Γ = 100 I: near the reference the estimate error obeys θ̃̇ ≈ −Γ φ φᵀ θ̃ / κ, so its
    ///   time scale is κ/(γ⟨φ²⟩) ≈ 500/(100·70) ≈ 0.07 (with Γ = I as printed it would be
    ///   ≈ 7, too slow for the horizon at the certified κ); σ = +0.01 (docs/decisions.md), with
    ///   σ = 0 offered by the run methods' `sigma` argument;
    /// - z₀ = (1, 1, 20) (near the attractor); ten plant initial states (Fig. 5.7 shows ten
    ///   runs) x₀ = z₀ + d with d the eight corners (±2, ±2, ±2) and (1, −3, 1), (−3, 1, 3);
    ///   θ̂(0) = 0;
    /// - horizon 20 (noise-free), 10 (noisy); RK4 step h = 1e-3; σ_y = σ_u = 0.1; seed 5.
    pub fn thesis_choice() -> Self {
        let z0 = Vector3::new(1.0, 1.0, 20.0);
        let offsets = [
            Vector3::new(2.0, 2.0, 2.0),
            Vector3::new(-2.0, 2.0, -2.0),
            Vector3::new(2.0, -2.0, -2.0),
            Vector3::new(-2.0, -2.0, 2.0),
            Vector3::new(2.0, 2.0, -2.0),
            Vector3::new(-2.0, 2.0, 2.0),
            Vector3::new(2.0, -2.0, 2.0),
            Vector3::new(-2.0, -2.0, -2.0),
            Vector3::new(1.0, -3.0, 1.0),
            Vector3::new(-3.0, 1.0, 3.0),
        ];
        LorenzExperiment {
            system: Lorenz::thesis(),
            metric: LorenzMetric::thesis_choice(),
            lambda: 2.0,
            rho: 1000.0,
            kappa: 500.0,
            gamma: 100.0,
            sigma_mod: 0.01,
            z0,
            x0: offsets.iter().map(|d| z0 + d).collect(),
            t_end: 20.0,
            t_end_noisy: 10.0,
            h_noisy: 1e-3,
            sigma_y: 0.1,
            sigma_u: 0.1,
            seed: 5,
        }
    }

    /// The reference input ψ(t) = sin t.
    pub fn psi(&self) -> fn(f64) -> SVector<f64, 1> {
        psi_sin
    }

    fn x0_at(&self, run: usize) -> Result<Vector3<f64>, ContractionError> {
        self.x0
            .get(run)
            .copied()
            .ok_or(ContractionError::Dimension {
                what: "run index (must be < number of initial states)",
                expected: self.x0.len(),
                got: run,
            })
    }

    /// The synchronisation run (5.13) from `x0[run]` (noise-free, DOPRI5) with the analytic
    /// metric's potential and κ.
    ///
    /// # Errors
    /// [`ContractionError::Dimension`] for a run index out of range; otherwise as
    /// [`simulate_synchronisation`].
    pub fn run_synchronisation(
        &self,
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        self.run_synchronisation_with(self.metric, self.kappa, run)
    }

    /// The synchronisation run (5.13) from `x0[run]` with any potential u_f and gain κ (e.g.
    /// a learned one, [`crate::lorenz::learned::LearnedLorenz`]).
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_synchronisation`]; [`ContractionError::BadParameter`] for a
    /// bad κ.
    pub fn run_synchronisation_with<U: FeedbackPotential<3, 1>>(
        &self,
        potential: U,
        kappa: f64,
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        let controller = SynchronisationController::new(kappa, potential)?;
        let mut solver = Dopri5::<6>::new(tight_dopri5_settings())?;
        simulate_synchronisation(
            &self.system,
            &controller,
            &psi_sin,
            &self.z0,
            &self.x0_at(run)?,
            &SimSettings::new(self.t_end),
            &mut solver,
        )
    }

    /// The one-parameter adaptive run (5.20) with φᵀ = [−x₂], ϑ = 1 and σ-modification `sigma`
    /// (pass [`LorenzExperiment::sigma_mod`] for value of docs/decisions.md), analytic metric.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_synchronisation`] and [`simulate_adaptive`].
    pub fn run_adaptive_one(
        &self,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 1>, ContractionError> {
        self.run_adaptive_one_with(&self.metric, self.metric, self.kappa, run, sigma)
    }

    /// [`LorenzExperiment::run_adaptive_one`] with any metric, potential and gain.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_adaptive_with`].
    pub fn run_adaptive_one_with<Mt, U>(
        &self,
        metric: &Mt,
        potential: U,
        kappa: f64,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 1>, ContractionError>
    where
        Mt: ContractionMetric<3> + ?Sized,
        U: FeedbackPotential<3, 1>,
    {
        self.run_adaptive_with::<_, _, 1, 7>(
            metric,
            potential,
            kappa,
            LorenzRegressor::one_parameter(),
            THETA_TRUE_ONE,
            run,
            sigma,
        )
    }

    /// The two-parameter adaptive run (5.20) with φᵀ = [−x₂, x₂ − x₁], ϑ = (1, 0.5), analytic
    /// metric.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_adaptive_one`].
    pub fn run_adaptive_two(
        &self,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 2>, ContractionError> {
        self.run_adaptive_two_with(&self.metric, self.metric, self.kappa, run, sigma)
    }

    /// [`LorenzExperiment::run_adaptive_two`] with any metric, potential and gain.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_adaptive_with`].
    pub fn run_adaptive_two_with<Mt, U>(
        &self,
        metric: &Mt,
        potential: U,
        kappa: f64,
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, 2>, ContractionError>
    where
        Mt: ContractionMetric<3> + ?Sized,
        U: FeedbackPotential<3, 1>,
    {
        self.run_adaptive_with::<_, _, 2, 8>(
            metric,
            potential,
            kappa,
            LorenzRegressor::two_parameters(),
            THETA_TRUE_TWO,
            run,
            sigma,
        )
    }

    /// The adaptive run (5.20) with any metric P (in (5.20b)), potential u_f and gain κ, `D`
    /// parameters (`S = 6 + D` stacked states), Γ = [`LorenzExperiment::gamma`] I, θ̂(0) = 0.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_adaptive_one`].
    #[allow(
        clippy::too_many_arguments,
        reason = "metric, potential, gain, regressor, truth, run, σ"
    )]
    pub fn run_adaptive_with<Mt, U, const D: usize, const S: usize>(
        &self,
        metric: &Mt,
        potential: U,
        kappa: f64,
        regressor: LorenzRegressor<D>,
        theta_true: [f64; D],
        run: usize,
        sigma: f64,
    ) -> Result<ClosedLoopRun<3, 1, D>, ContractionError>
    where
        Mt: ContractionMetric<3> + ?Sized,
        U: FeedbackPotential<3, 1>,
    {
        let controller = AdaptiveController::new(
            kappa,
            SMatrix::<f64, D, D>::identity() * self.gamma,
            sigma,
            potential,
        )?;
        let mut solver = Dopri5::<S>::new(tight_dopri5_settings())?;
        simulate_adaptive(
            &self.system,
            metric,
            &controller,
            &regressor,
            &SVector::from(theta_true),
            &psi_sin,
            &self.z0,
            &self.x0_at(run)?,
            &SVector::zeros(),
            &SimSettings::new(self.t_end),
            &mut solver,
        )
    }

    /// The output-feedback run (5.37), y = x₁ (noise-free, DOPRI5), analytic potential.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_synchronisation`]; [`ContractionError::BadParameter`] if the
    /// metric has no output potential.
    pub fn run_output_feedback(
        &self,
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        self.run_output_feedback_with(self.metric.output_potential()?, self.kappa, run)
    }

    /// The output-feedback run (5.37), y = x₁, with any output potential u_f(y) and gain κ.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_synchronisation`].
    pub fn run_output_feedback_with<U: OutputPotential<1, 1>>(
        &self,
        potential: U,
        kappa: f64,
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        let controller = OutputFeedbackController::new(kappa, potential)?;
        let mut solver = Dopri5::<6>::new(tight_dopri5_settings())?;
        simulate_output_feedback(
            &self.system,
            &controller,
            &psi_sin,
            &self.z0,
            &self.x0_at(run)?,
            &SimSettings::new(self.t_end),
            &mut solver,
        )
    }

    /// The noisy output-feedback run of §5.4.5.2 (RK4, h = `h_noisy`, σ_y, σ_u, seed, run
    /// index = `run`), recorded every 10 steps, analytic potential.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_output_feedback`] and [`simulate_output_feedback_noisy`].
    pub fn run_output_feedback_noisy(
        &self,
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        self.run_output_feedback_noisy_with(self.metric.output_potential()?, self.kappa, run)
    }

    /// The noisy output-feedback run with any output potential u_f(y) and gain κ.
    ///
    /// # Errors
    /// As [`LorenzExperiment::run_output_feedback_noisy`].
    pub fn run_output_feedback_noisy_with<U: OutputPotential<1, 1>>(
        &self,
        potential: U,
        kappa: f64,
        run: usize,
    ) -> Result<ClosedLoopRun<3, 1, 0>, ContractionError> {
        let settings = NoisySettings {
            t0: 0.0,
            t_end: self.t_end_noisy,
            h: self.h_noisy,
            record_every: 10,
            sigma_y: self.sigma_y,
            sigma_u: self.sigma_u,
            seed: self.seed,
            run: run as u64,
            window: DecayWindow::default(),
        };
        simulate_output_feedback_noisy(
            &self.system,
            &OutputFeedbackController::new(kappa, potential)?,
            &psi_sin,
            &self.z0,
            &self.x0_at(run)?,
            &settings,
            &mut Rk4::<6>::new(),
        )
    }

    /// The certificate sample grid: [`LorenzExperiment::BOX_LO`]..[`LorenzExperiment::BOX_HI`]
    /// with `per_axis` points per axis, at t = 0 (the Lorenz conditions do not depend on t:
    /// ψ enters only along g, and L_g P = 0).
    ///
    /// # Errors
    /// As [`crate::certificate::Samples::grid`].
    pub fn certificate_box(
        &self,
        per_axis: usize,
    ) -> Result<crate::certificate::Samples<3>, ContractionError> {
        crate::certificate::Samples::grid(Self::BOX_LO, Self::BOX_HI, [per_axis; 3], &[0.0])
    }
}
