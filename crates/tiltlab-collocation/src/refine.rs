//! Adaptive refinement of the node set (App. B.3, notes A6).
//!
//! Starting from a solved [`CollocatedMetric`] (e.g. on a sparse regular grid X₀), each step
//!
//! 1. evaluates the certificate quantities on the sample set Y ([`evaluate_samples`]);
//! 2. stops if the certificate holds with margin τ (optional), if max_Y e < `residual_tol`,
//!    after `max_steps` growth steps or at `max_points` nodes;
//! 3. ranks the samples by the cost — the residual e(y) = ‖L_ρ(S)(y) + ρ²C‖_F (default; 0 at the
//!    nodes) or the violation v(y) = max(λ_max L_ρ(S)(y), −λ_min S(y)) — and picks greedily, in
//!    decreasing cost, up to `points_per_step` samples that lie at least `min_separation` (δ_min,
//!    default h₀/4) from every node and `new_point_separation` from each other (this keeps the
//!    Gram matrix conditioned and spreads the new nodes over distinct error peaks);
//! 4. grows the system by those nodes, by the bordered Cholesky update ([`SolveRoute::Incremental`],
//!    warm-started from the kept factor) or by a full rebuild ([`SolveRoute::FullRebuild`]).
//!
//! The kernel (and its support radius) stays fixed, which is what lets the old Gram entries and
//! factor be reused. Every step is recorded with its nodes, margins, the metric at the caller's
//! frame points (ellipse fields for Fig B.1) and the wall times of the solve and the evaluation.

use std::time::{Duration, Instant};

use nalgebra::{DMatrix, DVector};

use crate::CollocationError;
use crate::certificate::{CollocationCertificate, SampleEvaluation, evaluate_samples};
use crate::maps::DiscreteMap;
use crate::solve::{CollocatedMetric, SolveInfo, SolveRoute};

/// What the refinement maximises to place new nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefinementCost {
    /// e(y) = ‖L_ρ(S)(y) + ρ² C‖_F, the error of the operator equation (notes A6 step 2).
    Residual,
    /// v(y) = max(λ_max(L_ρ(S)(y)), −λ_min(S(y))), the violation of the certificate.
    Violation,
}

/// Tuning knobs of [`refine`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefinementParams {
    /// Nodes added per step (q ≥ 1).
    pub points_per_step: usize,
    /// Growth steps at most.
    pub max_steps: usize,
    /// Nodes at most (growth stops before exceeding it).
    pub max_points: usize,
    /// δ_min: a candidate must be at least this far from every node (≥ 0).
    pub min_separation: f64,
    /// Candidates added in one step must be at least this far apart (≥ 0).
    pub new_point_separation: f64,
    /// Ranking of the candidates.
    pub cost: RefinementCost,
    /// Incremental (bordered Cholesky) or full rebuild.
    pub route: SolveRoute,
    /// Stop as soon as both margins exceed `certificate_margin`.
    pub stop_when_certified: bool,
    /// τ of the certified stop.
    pub certificate_margin: f64,
    /// Stop when max_Y e(y) ≤ this (0 disables).
    pub residual_tol: f64,
}

impl RefinementParams {
    /// The notes' recommendation (Open question 3) for an initial grid spacing `h0`: residual
    /// cost, 1 node per step, δ_min = h0/4, new-node separation h0/2, incremental route, stop
    /// when certified (τ = 0) or max e ≤ 1e-3, at most 50 steps and 10 000 nodes.
    pub fn for_spacing(h0: f64) -> Self {
        Self {
            points_per_step: 1,
            max_steps: 50,
            max_points: 10_000,
            min_separation: h0 / 4.0,
            new_point_separation: h0 / 2.0,
            cost: RefinementCost::Residual,
            route: SolveRoute::Incremental,
            stop_when_certified: true,
            certificate_margin: 0.0,
            residual_tol: 1e-3,
        }
    }

    fn validate(&self) -> Result<(), CollocationError> {
        let bad = |name, value: f64, why| Err(CollocationError::BadParameter { name, value, why });
        if self.points_per_step == 0 {
            return bad("points_per_step", 0.0, "must be >= 1");
        }
        if self.max_points == 0 {
            return bad("max_points", 0.0, "must be >= 1");
        }
        for (name, v) in [
            ("min_separation", self.min_separation),
            ("new_point_separation", self.new_point_separation),
            ("residual_tol", self.residual_tol),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v, "must be finite and >= 0");
            }
        }
        if !self.certificate_margin.is_finite() {
            return bad(
                "certificate_margin",
                self.certificate_margin,
                "must be finite",
            );
        }
        Ok(())
    }
}

/// Why [`refine`] stopped (a numerical outcome, not an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefinementStatus {
    /// Both margins exceed τ on the samples (only with `stop_when_certified`).
    Certified,
    /// max_Y e(y) ≤ `residual_tol`.
    ResidualBelowTolerance,
    /// `max_steps` growth steps were done.
    MaxSteps,
    /// `max_points` nodes reached.
    MaxPoints,
    /// No sample is far enough from the nodes to be added.
    NoAdmissibleCandidate,
    /// Growing by the chosen nodes would make the Gram matrix numerically singular; the metric
    /// of the last step is kept.
    IllConditioned,
}

/// One refinement step: the system after its growth and the certificate evaluated on it.
#[derive(Debug, Clone, PartialEq)]
pub struct RefinementStep {
    /// Step index (0 = the initial system).
    pub step: usize,
    /// All nodes of this step's system.
    pub nodes: Vec<DVector<f64>>,
    /// How this step's system was solved (route, wall time, pivot ratio).
    pub solve: SolveInfo,
    /// The certificate on the sample set.
    pub report: CollocationCertificate,
    /// S at the frame points passed to [`refine`], in their order.
    pub frame_metrics: Vec<DMatrix<f64>>,
    /// Wall time of the certificate evaluation, frame evaluation and candidate selection.
    pub eval_duration: Duration,
    /// The nodes chosen to grow into the next step (empty at the last step).
    pub added_next: Vec<DVector<f64>>,
}

/// The result of [`refine`].
#[derive(Debug, Clone)]
pub struct RefinementOutcome<F> {
    /// The final collocated metric.
    pub metric: CollocatedMetric<F>,
    /// Every step, the initial system first.
    pub steps: Vec<RefinementStep>,
    /// Why it stopped.
    pub status: RefinementStatus,
}

fn select_candidates(
    evals: &[SampleEvaluation],
    nodes: &[DVector<f64>],
    params: &RefinementParams,
    room: usize,
) -> Vec<DVector<f64>> {
    let cost = |e: &SampleEvaluation| match params.cost {
        RefinementCost::Residual => e.residual,
        RefinementCost::Violation => e.violation(),
    };
    let mut order: Vec<usize> = (0..evals.len()).collect();
    order.sort_by(|&a, &b| cost(&evals[b]).total_cmp(&cost(&evals[a])));
    let want = params.points_per_step.min(room);
    let d_old = params.min_separation;
    let d_new = params.new_point_separation;
    let mut chosen: Vec<DVector<f64>> = Vec::new();
    for i in order {
        if chosen.len() >= want {
            break;
        }
        let y = &evals[i].point;
        // A sample coinciding with a node is never admissible (it would duplicate it).
        let far_old = nodes
            .iter()
            .all(|x| (x - y).norm() >= d_old && (x - y).norm() > 0.0);
        let far_new = chosen
            .iter()
            .all(|x| (x - y).norm() >= d_new.max(f64::MIN_POSITIVE));
        if far_old && far_new {
            chosen.push(y.clone());
        }
    }
    chosen
}

/// Runs the adaptive refinement of the [module docs](self) from `metric` on the sample set
/// `samples`, recording S at `frame_points` (may be empty) at every step.
///
/// # Errors
/// [`CollocationError::BadParameter`] for invalid `params`; the errors of
/// [`evaluate_samples`] and [`CollocatedMetric::metric`] for invalid samples or frame points
/// (an empty sample set is [`CollocationError::Dimension`]); any error of the growth other than
/// [`CollocationError::Singular`] (which ends the run with
/// [`RefinementStatus::IllConditioned`]).
pub fn refine<F: DiscreteMap>(
    mut metric: CollocatedMetric<F>,
    samples: &[DVector<f64>],
    frame_points: &[DVector<f64>],
    params: &RefinementParams,
) -> Result<RefinementOutcome<F>, CollocationError> {
    params.validate()?;
    let mut steps: Vec<RefinementStep> = Vec::new();
    let status = loop {
        let t0 = Instant::now();
        let evals = evaluate_samples(&metric, samples)?;
        let report = CollocationCertificate::from_samples(&evals)?;
        let frame_metrics = frame_points
            .iter()
            .map(|x| metric.metric(x))
            .collect::<Result<Vec<_>, _>>()?;
        let nodes = metric.nodes();
        let n_steps = steps.len();
        let stop =
            if params.stop_when_certified && report.holds_with_margin(params.certificate_margin) {
                Some(RefinementStatus::Certified)
            } else if report.max_residual <= params.residual_tol {
                Some(RefinementStatus::ResidualBelowTolerance)
            } else if n_steps >= params.max_steps {
                Some(RefinementStatus::MaxSteps)
            } else if nodes.len() >= params.max_points {
                Some(RefinementStatus::MaxPoints)
            } else {
                None
            };
        let added = match stop {
            Some(_) => Vec::new(),
            None => select_candidates(
                &evals,
                &nodes,
                params,
                params.max_points.saturating_sub(nodes.len()),
            ),
        };
        let stop = stop.or(if added.is_empty() {
            Some(RefinementStatus::NoAdmissibleCandidate)
        } else {
            None
        });
        steps.push(RefinementStep {
            step: n_steps,
            nodes,
            solve: metric.last_solve(),
            report,
            frame_metrics,
            eval_duration: t0.elapsed(),
            added_next: added.clone(),
        });
        if let Some(s) = stop {
            break s;
        }
        let grown = match params.route {
            SolveRoute::Incremental => metric.grow(&added),
            SolveRoute::FullRebuild => metric.grow_by_rebuild(&added),
        };
        match grown {
            Ok(_) => {}
            Err(CollocationError::Singular { .. }) => {
                if let Some(last) = steps.last_mut() {
                    last.added_next.clear();
                }
                break RefinementStatus::IllConditioned;
            }
            Err(e) => return Err(e),
        }
    };
    Ok(RefinementOutcome {
        metric,
        steps,
        status,
    })
}
