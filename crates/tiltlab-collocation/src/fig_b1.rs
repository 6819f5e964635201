//! The refinement sequence behind Fig B.1 ("progressive estimation of the contraction metric
//! matrix by adding collocation points based on estimation error") and the ellipse geometry the
//! figure draws.
//!
//! The thesis gives no system, domain, grid, ρ or C for Fig B.1 (notes A7), so this is **our
//! choice**, documented here:
//!
//! - map: [`SineQuadraticMap`] f(x) = (0.5x₁ + 0.2 sin x₂, 0.4x₂ + 0.1x₁²) (notes A5) on
//!   Ω = [−2, 2]²;
//! - ρ = 0.9, C = I, kernel ψ_{5,3} with support radius R = 2 (= 2h₀);
//! - X₀ = the 5×5 grid (h₀ = 1); Y = the 41×41 grid (spacing 0.1, 10× denser per axis);
//! - residual cost, q = 4 nodes per step, δ_min = h₀/4, new-node separation h₀/2,
//!   8 growth steps (9 frames), no early stop on the certificate, incremental route;
//! - frames: S on the 11×11 grid (spacing 0.4).
//!
//! R = 2h₀ is deliberately below the notes' recommended 5–8 h₀: with it the sparse start fails
//! the certificate (λ_min S < 0 somewhere) and the frames show the field becoming regular as
//! nodes are added, as the figure describes; with R = 6h₀ the 5×5 start is already certified and
//! the refinement only lowers the residual.

use nalgebra::{DMatrix, DVector};

use crate::CollocationError;
use crate::certificate::CollocationCertificate;
use crate::grid::BoxDomain;
use crate::kernel::Wendland;
use crate::maps::SineQuadraticMap;
use crate::refine::{RefinementCost, RefinementOutcome, RefinementParams, refine};
use crate::solve::{CollocatedMetric, CollocationProblem, CollocationSettings, SolveRoute};

/// Everything that defines the Fig B.1 run (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct FigB1Setup {
    /// The map.
    pub map: SineQuadraticMap,
    /// Kernel, ρ and C.
    pub problem: CollocationProblem,
    /// Ω.
    pub domain: BoxDomain,
    /// X₀.
    pub initial_nodes: Vec<DVector<f64>>,
    /// Y.
    pub samples: Vec<DVector<f64>>,
    /// Where S is recorded at every step (the ellipse centres).
    pub frame_points: Vec<DVector<f64>>,
    /// Refinement knobs.
    pub params: RefinementParams,
    /// Solver knobs.
    pub settings: CollocationSettings,
}

/// Contraction rate of the Fig B.1 run.
pub const FIG_B1_RHO: f64 = 0.9;
/// Kernel support radius R of the Fig B.1 run.
pub const FIG_B1_SUPPORT_RADIUS: f64 = 2.0;

/// The setup of the [module docs](self).
///
/// # Errors
/// None in practice (the data are fixed and valid); the constructors' errors are propagated.
pub fn fig_b1_setup() -> Result<FigB1Setup, CollocationError> {
    let domain = BoxDomain::cube(2.0, 2)?;
    let kernel = Wendland::default_k3(2, FIG_B1_SUPPORT_RADIUS)?;
    let problem = CollocationProblem::with_identity(kernel, FIG_B1_RHO)?;
    let h0 = 1.0;
    let params = RefinementParams {
        points_per_step: 4,
        max_steps: 8,
        max_points: 10_000,
        min_separation: h0 / 4.0,
        new_point_separation: h0 / 2.0,
        cost: RefinementCost::Residual,
        route: SolveRoute::Incremental,
        stop_when_certified: false,
        certificate_margin: 0.0,
        residual_tol: 0.0,
    };
    Ok(FigB1Setup {
        map: SineQuadraticMap,
        problem,
        initial_nodes: domain.grid(5)?,
        samples: domain.grid(41)?,
        frame_points: domain.grid(11)?,
        domain,
        params,
        settings: CollocationSettings::default(),
    })
}

/// Runs the Fig B.1 refinement: per step the nodes, S at the 11×11 frame grid, the margins and
/// the timings ([`RefinementOutcome::steps`]).
///
/// # Errors
/// As [`refine`] and [`CollocatedMetric::build`].
pub fn run_fig_b1() -> Result<RefinementOutcome<SineQuadraticMap>, CollocationError> {
    let setup = fig_b1_setup()?;
    let metric = CollocatedMetric::build(
        setup.map,
        setup.problem.clone(),
        &setup.initial_nodes,
        setup.settings,
    )?;
    refine(metric, &setup.samples, &setup.frame_points, &setup.params)
}

/// The margins of every step, for a table: (nodes, pd_margin, contraction_margin, max residual).
pub fn margin_table(steps: &[crate::refine::RefinementStep]) -> Vec<(usize, f64, f64, f64)> {
    steps
        .iter()
        .map(|s| {
            let r: &CollocationCertificate = &s.report;
            (
                s.nodes.len(),
                r.pd_margin,
                r.contraction_margin,
                r.max_residual,
            )
        })
        .collect()
}

/// The level set {x + ξ : ξᵀ S ξ = r²} of a 2×2 metric: semi-axes r/√λ_i along the eigenvectors
/// of S (notes A7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    /// Semi-axis lengths (major first), units of x.
    pub semi_axes: [f64; 2],
    /// Angle of the major axis from the x₁ axis, radians in (−π/2, π/2].
    pub angle: f64,
}

/// The ellipse of a symmetric positive definite 2×2 metric at level `r` > 0.
///
/// # Errors
/// [`CollocationError::Dimension`] if S is not 2×2; [`CollocationError::BadParameter`] for
/// non-finite entries or r not finite and > 0; [`CollocationError::Singular`] if S is not
/// positive definite (the level set is not an ellipse).
pub fn metric_ellipse(s: &DMatrix<f64>, r: f64) -> Result<Ellipse, CollocationError> {
    if s.nrows() != 2 || s.ncols() != 2 {
        return Err(CollocationError::Dimension {
            what: "metric (2x2)",
            expected: 4,
            got: s.nrows() * s.ncols(),
        });
    }
    if let Some(v) = s.iter().find(|v| !v.is_finite()) {
        return Err(CollocationError::BadParameter {
            name: "metric entry",
            value: *v,
            why: "must be finite",
        });
    }
    if !(r.is_finite() && r > 0.0) {
        return Err(CollocationError::BadParameter {
            name: "r",
            value: r,
            why: "the level must be finite and > 0",
        });
    }
    let (a, b, d) = (s[(0, 0)], 0.5 * (s[(0, 1)] + s[(1, 0)]), s[(1, 1)]);
    let mean = 0.5 * (a + d);
    let rad = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let (lmin, lmax) = (mean - rad, mean + rad);
    if lmin.is_nan() || lmin <= 0.0 {
        return Err(CollocationError::Singular {
            what: "metric ellipse (metric not positive definite)",
        });
    }
    // Eigenvector of λ_min (major axis): angle θ with tan 2θ = 2b/(a − d), shifted by π/2.
    let theta_max = 0.5 * (2.0 * b).atan2(a - d);
    let mut angle = theta_max + std::f64::consts::FRAC_PI_2;
    if angle > std::f64::consts::FRAC_PI_2 {
        angle -= std::f64::consts::PI;
    }
    Ok(Ellipse {
        semi_axes: [r / lmin.sqrt(), r / lmax.sqrt()],
        angle,
    })
}
