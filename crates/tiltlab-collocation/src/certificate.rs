//! The pointwise contraction certificate S ≻ 0 and L_ρ(S) ≺ 0 on a sample set (notes A5).
//!
//! For every sample y the check computes λ_min(S(y)), λ_max(L_ρ(S)(y)) and the collocation
//! residual e(y) = ‖L_ρ(S)(y) + ρ² C‖_F (0 at the nodes). The report's margins are signed so
//! that **positive means the condition holds**:
//!
//! - `pd_margin` = min_y λ_min(S(y)),
//! - `contraction_margin` = −max_y λ_max(L_ρ(S)(y)),
//!
//! each with the sample where it is attained. This is a check on a finite set (a dense grid 4–10×
//! finer per axis than the nodes, as the notes suggest), not a proof between samples.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use crate::CollocationError;
use crate::maps::{DiscreteMap, check_point, eval_checked};
use crate::solve::CollocatedMetric;

/// The certificate quantities at one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleEvaluation {
    /// The sample y.
    pub point: DVector<f64>,
    /// λ_min(S(y)).
    pub lambda_min_metric: f64,
    /// λ_max(L_ρ(S)(y)).
    pub lambda_max_operator: f64,
    /// e(y) = ‖L_ρ(S)(y) + ρ² C‖_F.
    pub residual: f64,
}

impl SampleEvaluation {
    /// The violation v(y) = max(λ_max(L_ρ(S)(y)), −λ_min(S(y))): negative where both conditions
    /// hold at y, positive where one fails.
    pub fn violation(&self) -> f64 {
        self.lambda_max_operator.max(-self.lambda_min_metric)
    }
}

/// Worst margins of the certificate over a sample set (positive = holds).
#[derive(Debug, Clone, PartialEq)]
pub struct CollocationCertificate {
    /// Number of samples checked.
    pub n_samples: usize,
    /// min_y λ_min(S(y)).
    pub pd_margin: f64,
    /// The sample attaining `pd_margin`.
    pub pd_worst_at: DVector<f64>,
    /// −max_y λ_max(L_ρ(S)(y)).
    pub contraction_margin: f64,
    /// The sample attaining `contraction_margin`.
    pub contraction_worst_at: DVector<f64>,
    /// max_y ‖L_ρ(S)(y) + ρ² C‖_F.
    pub max_residual: f64,
    /// The sample attaining `max_residual`.
    pub max_residual_at: DVector<f64>,
}

impl CollocationCertificate {
    /// Summarises per-sample evaluations.
    ///
    /// # Errors
    /// [`CollocationError::Dimension`] for an empty set (expected ≥ 1 sample, got 0).
    pub fn from_samples(samples: &[SampleEvaluation]) -> Result<Self, CollocationError> {
        let first = samples.first().ok_or(CollocationError::Dimension {
            what: "certificate samples (at least one)",
            expected: 1,
            got: 0,
        })?;
        let mut pd = first;
        let mut contraction = first;
        let mut residual = first;
        for s in samples {
            if s.lambda_min_metric < pd.lambda_min_metric {
                pd = s;
            }
            if s.lambda_max_operator > contraction.lambda_max_operator {
                contraction = s;
            }
            if s.residual > residual.residual {
                residual = s;
            }
        }
        Ok(Self {
            n_samples: samples.len(),
            pd_margin: pd.lambda_min_metric,
            pd_worst_at: pd.point.clone(),
            contraction_margin: -contraction.lambda_max_operator,
            contraction_worst_at: contraction.point.clone(),
            max_residual: residual.residual,
            max_residual_at: residual.point.clone(),
        })
    }

    /// Both margins are > 0.
    pub fn holds(&self) -> bool {
        self.holds_with_margin(0.0)
    }

    /// Both margins exceed `tau` (≥ 0 for a certificate with slack).
    pub fn holds_with_margin(&self, tau: f64) -> bool {
        self.pd_margin > tau && self.contraction_margin > tau
    }
}

fn eig_min_max(a: &DMatrix<f64>) -> (f64, f64) {
    let ev = a.clone().symmetric_eigenvalues();
    let min = ev.iter().copied().fold(f64::INFINITY, f64::min);
    let max = ev.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (min, max)
}

fn sample_from(
    point: &DVector<f64>,
    s: &DMatrix<f64>,
    l: &DMatrix<f64>,
    c: &DMatrix<f64>,
    rho2: f64,
) -> SampleEvaluation {
    let (lmin, _) = eig_min_max(s);
    let (_, lmax) = eig_min_max(l);
    SampleEvaluation {
        point: point.clone(),
        lambda_min_metric: lmin,
        lambda_max_operator: lmax,
        residual: (l + c * rho2).norm(),
    }
}

/// Evaluates the certificate quantities of a collocated metric at every sample (in parallel).
///
/// # Errors
/// As [`CollocatedMetric::operator`] for any sample.
pub fn evaluate_samples<F: DiscreteMap>(
    metric: &CollocatedMetric<F>,
    samples: &[DVector<f64>],
) -> Result<Vec<SampleEvaluation>, CollocationError> {
    let rho = metric.problem().rho();
    let c = metric.problem().c();
    samples
        .par_iter()
        .map(|y| {
            let (l, s) = metric.operator(y)?;
            Ok(sample_from(y, &s, &l, c, rho * rho))
        })
        .collect()
}

/// The certificate report of a collocated metric on `samples`.
///
/// # Errors
/// As [`evaluate_samples`]; [`CollocationError::Dimension`] for an empty sample set.
pub fn check_certificate<F: DiscreteMap>(
    metric: &CollocatedMetric<F>,
    samples: &[DVector<f64>],
) -> Result<CollocationCertificate, CollocationError> {
    CollocationCertificate::from_samples(&evaluate_samples(metric, samples)?)
}

/// The certificate report of any metric function `metric(x)` (e.g. an exact one) for the map,
/// rate ρ and matrix C: the same quantities as [`check_certificate`], with
/// L_ρ(M)(y) = J(y)ᵀ M(f(y)) J(y) − ρ² M(y). The metric's values are symmetrised.
///
/// # Errors
/// [`CollocationError::Dimension`] for an empty sample set, wrong sizes of samples, C or metric
/// values; [`CollocationError::BadParameter`] for non-finite samples, ρ or metric values.
pub fn check_metric_fn<F, G>(
    map: &F,
    rho: f64,
    c: &DMatrix<f64>,
    metric: G,
    samples: &[DVector<f64>],
) -> Result<CollocationCertificate, CollocationError>
where
    F: DiscreteMap + ?Sized,
    G: Fn(&DVector<f64>) -> DMatrix<f64> + Sync,
{
    let n = map.dim();
    if !rho.is_finite() {
        return Err(CollocationError::BadParameter {
            name: "rho",
            value: rho,
            why: "must be finite",
        });
    }
    if c.nrows() != n || c.ncols() != n {
        return Err(CollocationError::Dimension {
            what: "C",
            expected: n * n,
            got: c.nrows() * c.ncols(),
        });
    }
    let checked = |x: &DVector<f64>| -> Result<DMatrix<f64>, CollocationError> {
        let s = metric(x);
        if s.nrows() != n || s.ncols() != n {
            return Err(CollocationError::Dimension {
                what: "metric value",
                expected: n * n,
                got: s.nrows() * s.ncols(),
            });
        }
        if let Some(v) = s.iter().find(|v| !v.is_finite()) {
            return Err(CollocationError::BadParameter {
                name: "metric value",
                value: *v,
                why: "the metric returned a non-finite value",
            });
        }
        Ok((&s + s.transpose()) * 0.5)
    };
    let evals: Vec<SampleEvaluation> = samples
        .par_iter()
        .map(|y| {
            check_point(y, n, "certificate sample")?;
            let (fy, jy) = eval_checked(map, y)?;
            let s_y = checked(y)?;
            let s_f = checked(&fy)?;
            let l = jy.transpose() * s_f * &jy - &s_y * (rho * rho);
            let l = (&l + l.transpose()) * 0.5;
            Ok(sample_from(y, &s_y, &l, c, rho * rho))
        })
        .collect::<Result<_, CollocationError>>()?;
    CollocationCertificate::from_samples(&evals)
}
