//! # tiltlab-control
//!
//! The Chapter 4 controllers of the thesis and what they are built from: reference trajectories,
//! the differential-flatness map, the flatness-based (FC) and hierarchical (HC) controllers, the
//! one list of controllers a scenario can choose from ([`choice`]), and an in-house solver of the
//! continuous-time algebraic Riccati equation (CARE) with the LQR gain built on it (see
//! `docs/dependencies.md`, "Riccati (for the FC's LQR): in-house").
//!
//! For a plant ẋ = A x + B u with cost ∫ (xᵀQx + uᵀRu) dt, the optimal state feedback is
//! u = −K x with
//!
//! ```text
//! K = R⁻¹ Bᵀ X,      Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0,
//! ```
//!
//! where X = Xᵀ is the *stabilising* solution of the CARE (all eigenvalues of A − BK in the open
//! left half-plane). [`solve_care`] computes it by the matrix sign function of the Hamiltonian
//! followed by Kleinman–Newton refinement; [`lqr`] is the same with [`CareSettings::default`].
//!
//! Modules:
//! - [`care`] — [`solve_care`], [`lqr`], [`CareSettings`], [`CareSolution`].
//! - [`trajectory`] — concrete references of §4.5 with analytic derivatives: [`PoseReference`]
//!   (presets [`PoseReference::ch4_scenario_ab`], [`PoseReference::ch4_scenario_c`]),
//!   [`TakeoffCircle`], [`SmoothstepSequence`], [`YawRamps`].
//! - [`flatness`] — the DF map (4.6)–(4.7): [`flat_state`], [`flat_input`],
//!   [`flat_rotor_inputs`], and the inversion of (4.4), [`FlatInverse`].
//! - [`fc`] — the flatness-based controller of §4.3.2, [`FlatnessController`] with [`FcConfig`].
//! - [`hc`] — the hierarchical controller of §4.4, [`HierarchicalController`] with [`HcGains`],
//!   [`HcOptions`]; allocation (4.8) [`HcAllocation`], per-update log [`HcStep`].
//! - [`choice`] — the one list of controllers: [`ControllerKind`], the `[controller]` table of a
//!   scenario file [`ControllerChoice`] (with [`FcSettings`], [`HcSettings`]) and the run's
//!   controller [`AnyController`].
//! - [`mod@reference`] — the [`Reference`] trait and [`ReferenceSample`].
//!
//! ```
//! # fn main() -> Result<(), tiltlab_control::ControlError> {
//! use nalgebra::DMatrix;
//! use tiltlab_control::lqr;
//!
//! // Double integrator: X = [[√3, 1], [1, √3]], K = [1, √3].
//! let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
//! let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
//! let sol = lqr(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1))?;
//! let s3 = 3.0f64.sqrt();
//! assert!((sol.x[(0, 0)] - s3).abs() < 1e-12 && (sol.x[(0, 1)] - 1.0).abs() < 1e-12);
//! assert!((sol.k[(0, 0)] - 1.0).abs() < 1e-12 && (sol.k[(0, 1)] - s3).abs() < 1e-12);
//! assert!(sol.residual < 1e-12);
//! assert!(sol.closed_loop_max_real < 0.0);
//! # Ok(()) }
//! ```

pub mod care;
pub mod choice;
pub mod fc;
pub mod flatness;
pub mod hc;
pub mod reference;
pub mod trajectory;

pub use care::{CareSettings, CareSolution, MAX_REFINE_N, lqr, solve_care};
pub use choice::{AnyController, ControllerChoice, ControllerKind, FcSettings, HcSettings};
pub use fc::{FcConfig, FlatnessController};
pub use flatness::{AngularRateMap, FlatInverse, flat_input, flat_rotor_inputs, flat_state};
pub use hc::{HcAllocation, HcGains, HcOptions, HcStep, HierarchicalController};
pub use reference::{Reference, ReferenceSample};
pub use trajectory::{
    PoseReference, PositionSignal, ScalarSignal, SmoothstepSequence, TakeoffCircle,
    TakeoffCircleParams, YawRamps,
};

/// Why a Riccati solve was refused or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// The platform model refused an input or is unsuitable.
    #[error(transparent)]
    Model(#[from] tiltlab_model::ModelError),
    /// A matrix the controller needs has too small a rank (e.g. rank(M F̄) < 3 for the HC, or a
    /// singular [F; M] for the FC's inversion of (4.4)).
    #[error("{what} has rank {rank}, needs {expected}")]
    RankDeficient {
        /// Which matrix.
        what: &'static str,
        /// Its numerical rank.
        rank: usize,
        /// The rank required.
        expected: usize,
    },
    /// A gain, trajectory or controller parameter is non-finite or out of its range.
    #[error("bad parameter `{name}` = {value}: {why}")]
    BadParameter {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// The range it must lie in.
        why: &'static str,
    },
    /// A matrix has the wrong shape (A must be n×n with n ≥ 1, B n×m with m ≥ 1, Q n×n, R m×m).
    #[error("{what} has shape {got:?}, expected {expected:?}")]
    Dimension {
        /// Which matrix (`"A"`, `"B"`, `"Q"`, `"R"`).
        what: &'static str,
        /// Expected (rows, columns).
        expected: (usize, usize),
        /// Actual (rows, columns).
        got: (usize, usize),
    },
    /// A matrix contains a NaN or infinite entry.
    #[error("{what} contains a non-finite entry")]
    NonFinite {
        /// Which matrix.
        what: &'static str,
    },
    /// Q or R is not symmetric (relative tolerance [`care::SYMMETRY_RTOL`]).
    #[error("{what} is not symmetric")]
    NotSymmetric {
        /// Which matrix (`"Q"` or `"R"`).
        what: &'static str,
    },
    /// R is not symmetric positive definite (its Cholesky factorisation failed).
    #[error("R is not positive definite")]
    RNotPositiveDefinite,
    /// A step of the method met a singular matrix. From the sign iteration or the subspace
    /// extraction this means the Hamiltonian has an eigenvalue on (or numerically at) the
    /// imaginary axis, so there is no stabilising solution — e.g. an uncontrollable or
    /// undetectable mode on or across the imaginary axis.
    #[error(
        "singular matrix in {what}: no stabilising solution (imaginary-axis Hamiltonian eigenvalue?)"
    )]
    Singular {
        /// Which step (`"sign iteration"`, `"stable invariant subspace"`).
        what: &'static str,
    },
    /// The sign iteration did not meet its tolerance within `max_iter` iterations (typically a
    /// Hamiltonian eigenvalue very close to the imaginary axis).
    #[error(
        "sign iteration did not converge in {iterations} iterations (last relative change {last_change:e})"
    )]
    NoConvergence {
        /// Iterations performed.
        iterations: usize,
        /// Last relative change ‖Z_{k+1} − Z_k‖₁ / ‖Z_k‖₁.
        last_change: f64,
    },
    /// Kleinman–Newton refinement was requested for a system too large for its dense
    /// Kronecker-form Lyapunov solve (an n² × n² LU); use `refine_steps = 0`.
    #[error("n = {n} exceeds the maximum {max} for Kronecker-form refinement")]
    TooLarge {
        /// State dimension.
        n: usize,
        /// Largest supported state dimension ([`MAX_REFINE_N`]).
        max: usize,
    },
    /// A controller name that no [`ControllerKind`] has.
    #[error("unknown controller `{name}`")]
    UnknownController {
        /// The name given.
        name: String,
    },
    /// A [`CareSettings`] field is out of range.
    #[error("invalid setting: {what}")]
    BadSettings {
        /// Which field and why.
        what: &'static str,
    },
}
