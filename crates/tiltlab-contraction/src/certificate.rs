//! Certificate reports: the conditions of thesis Ch. 5 checked pointwise over a sample set or
//! a grid, each reduced to its worst margin and where it occurs.
//!
//! Every [`ConditionCheck`] has a signed `margin` (positive means the condition holds there, with that
//! much slack), the sample `at` = (x₁, …, xₙ, t) where the worst margin occurs, and `holds` =
//! `margin ≥ 0`. NaN margins count as the worst and fail. This is a pointwise check on the
//! samples, not a proof over the region between them (as in `docs/decisions.md` A5).
//!
//! | function | condition | margin (min over samples) |
//! |---|---|---|
//! | [`positive_definiteness`] | (5.14b) lower, p̲ I ⪯ M | λ_min(M) − p̲ |
//! | [`upper_bound`] | (5.14b) upper, M ⪯ p̄ I | p̄ − λ_max(M) |
//! | [`euclidean_contraction`] | (5.6), ∂F/∂x + ∂F/∂xᵀ ⪯ −2λ I | −λ_max(∂F/∂x + ∂F/∂xᵀ + 2λ I) |
//! | [`metric_contraction`] | (5.9), Ṁ + M ∂F/∂x + ∂F/∂xᵀ M ⪯ −2λ M | −λ_max(L_F M + 2λ M) |
//! | [`assumption_5_2_1`] | (5.14a), L_φP − ρ P g gᵀ P ⪯ −2λ P | −λ_max(L_φP − ρPggᵀP + 2λP) |
//! | [`assumption_5_3_2`] | (5.19a), the same minus Pg ∂(φᵀϑ)/∂x + transpose | −λ_max(…) |
//! | [`killing`] | (5.15), L_{gⱼ} P = 0 (tolerance ε as in (5.52b,c)) | ε − max_j max\|eig(L_{gⱼ}P)\| |
//! | [`integrability`] | (5.16), ∂u_f/∂x = gᵀP | τ − ‖∂u_f/∂x − gᵀP‖₂ |
//! | [`output_integrability`] | (5.38), (∂u_f/∂y)(∂h/∂x) = gᵀP | τ − ‖(∂u_f/∂y)(∂h/∂x) − gᵀP‖₂ |
//! | [`theorem_5_4_2`] | (5.45)–(5.46), δ below the admissible residual | δ_max − δ (printed and corrected) |
//!
//! Here φ = f + gψ is the reference field of (5.10a), L_F M the Lie derivative of
//! [`crate::metric::lie_derivative`], ‖·‖₂ the spectral norm, and λ the rate in the thesis's
//! form "−2λP": (5.14a) with κ ≥ ρ/2 gives V̇ ≤ −2λV for the energy (5.24), hence
//! ‖x̃(t)‖ ≤ √(p̄/p̲) e^{−λ(t−t₀)} ‖x̃(t₀)‖ — the certified error decay rate is λ; the thesis's
//! (5.28g)/(5.40) write −λP and e^{−λt/2}, which is weaker than what (5.14a) gives.
//!
//! Theorem 5.4.2 as printed asks δ ≤ λ/(ρ ḡ); its step (5.49), "T₂ ⪯ −2κḡδP", has the wrong
//! sign and drops p̄/p̲: T₂ = −κ(P g R + Rᵀ gᵀ P) (R the residual of (5.45), ‖R‖₂ ≤ δ) only
//! satisfies T₂ ⪯ 2κ p̄ ḡ δ I ⪯ 2κ (p̄/p̲) ḡ δ P, so with κ = ρ/2 the corrected requirement is
//! δ < 2λ p̲ / (ρ p̄ ḡ), leaving the rate λ − (ρ/2)(p̄/p̲) ḡ δ. [`theorem_5_4_2`] reports both.
//!
//! [`certify`] assembles the state-feedback report (5.14b), (5.14a), closed-loop (5.9),
//! (5.15), (5.16); [`required_rho`] bisects the smallest ρ for which (5.14a) holds on the
//! samples.

use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;

use crate::ContractionError;
use crate::metric::{
    ContractionMetric, FeedbackPotential, OutputPotential, lie_derivative, symmetric_eigenvalues,
};
use crate::system::{
    ControlAffine, FnField, MatchedUncertainty, VectorField, input_field, reference_field,
    reference_jacobian, regressor_gradient,
};

/// One checked condition: its worst margin over the samples and where it occurs.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionCheck {
    /// The condition and its thesis number.
    pub name: String,
    /// Worst (smallest) signed margin over the samples; positive means the condition holds.
    pub margin: f64,
    /// Where the worst margin occurs: (x₁, …, xₙ, t).
    pub at: Vec<f64>,
    /// `margin ≥ 0` (false for NaN).
    pub holds: bool,
}

impl ConditionCheck {
    fn new(name: impl Into<String>, margin: f64, at: Vec<f64>) -> Self {
        ConditionCheck {
            name: name.into(),
            margin,
            at,
            holds: margin >= 0.0,
        }
    }
}

/// A set of checks (a "certificate report").
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CertificateReport {
    /// The checks, in the order they were made.
    pub checks: Vec<ConditionCheck>,
}

impl CertificateReport {
    /// Whether every check holds.
    pub fn all_hold(&self) -> bool {
        self.checks.iter().all(|c| c.holds)
    }

    /// The first check whose name starts with `prefix`.
    pub fn get(&self, prefix: &str) -> Option<&ConditionCheck> {
        self.checks.iter().find(|c| c.name.starts_with(prefix))
    }

    /// The check with the smallest margin (NaN first).
    pub fn worst(&self) -> Option<&ConditionCheck> {
        self.checks
            .iter()
            .min_by(|a, b| worse_first(a.margin, b.margin))
    }

    /// Appends a check.
    pub fn push(&mut self, check: ConditionCheck) {
        self.checks.push(check);
    }
}

/// Orders margins worst first, NaN before everything.
fn worse_first(a: f64, b: f64) -> std::cmp::Ordering {
    match (a.is_nan(), b.is_nan()) {
        (true, true) => std::cmp::Ordering::Equal,
        (true, false) => std::cmp::Ordering::Less,
        (false, true) => std::cmp::Ordering::Greater,
        (false, false) => a.total_cmp(&b),
    }
}

/// Sample points (x, t) at which the conditions are checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples<const N: usize> {
    points: Vec<(SVector<f64, N>, f64)>,
}

impl<const N: usize> Samples<N> {
    /// The tensor grid of `counts[k]` equispaced values in `[lo[k], hi[k]]` per axis (one value,
    /// the midpoint, for a count of 1), crossed with every time in `times`.
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for non-finite bounds or times, `lo > hi`, a zero
    /// count, no times, or more than 10⁸ points.
    pub fn grid(
        lo: [f64; N],
        hi: [f64; N],
        counts: [usize; N],
        times: &[f64],
    ) -> Result<Self, ContractionError> {
        for k in 0..N {
            if !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k]) {
                return Err(ContractionError::BadParameter {
                    name: "grid bounds",
                    value: if lo[k].is_finite() { hi[k] } else { lo[k] },
                    why: "bounds must be finite with lo <= hi",
                });
            }
            if counts[k] == 0 {
                return Err(ContractionError::BadParameter {
                    name: "grid count",
                    value: 0.0,
                    why: "every axis needs at least one point",
                });
            }
        }
        if times.is_empty() {
            return Err(ContractionError::BadParameter {
                name: "times",
                value: 0.0,
                why: "at least one sample time is needed",
            });
        }
        if let Some(&t) = times.iter().find(|t| !t.is_finite()) {
            return Err(ContractionError::BadParameter {
                name: "times",
                value: t,
                why: "sample times must be finite",
            });
        }
        let total = counts
            .iter()
            .try_fold(times.len(), |acc, &c| acc.checked_mul(c))
            .filter(|&n| n <= 100_000_000);
        let Some(total) = total else {
            return Err(ContractionError::BadParameter {
                name: "grid size",
                value: f64::INFINITY,
                why: "at most 1e8 sample points",
            });
        };
        let mut points = Vec::with_capacity(total);
        let mut idx = [0usize; N];
        'outer: loop {
            let x = SVector::<f64, N>::from_fn(|k, _| {
                if counts[k] == 1 {
                    0.5 * (lo[k] + hi[k])
                } else {
                    lo[k] + (hi[k] - lo[k]) * idx[k] as f64 / (counts[k] - 1) as f64
                }
            });
            for &t in times {
                points.push((x, t));
            }
            for k in 0..N {
                idx[k] += 1;
                if idx[k] < counts[k] {
                    continue 'outer;
                }
                idx[k] = 0;
            }
            break;
        }
        Ok(Samples { points })
    }

    /// Arbitrary sample points (e.g. states along simulated trajectories).
    ///
    /// # Errors
    /// [`ContractionError::BadParameter`] for an empty set or a non-finite entry.
    pub fn from_points(points: Vec<(SVector<f64, N>, f64)>) -> Result<Self, ContractionError> {
        if points.is_empty() {
            return Err(ContractionError::BadParameter {
                name: "points",
                value: 0.0,
                why: "at least one sample point is needed",
            });
        }
        for (x, t) in &points {
            if let Some(&v) = x.iter().chain(std::iter::once(t)).find(|v| !v.is_finite()) {
                return Err(ContractionError::BadParameter {
                    name: "points",
                    value: v,
                    why: "sample points must be finite",
                });
            }
        }
        Ok(Samples { points })
    }

    /// The points.
    pub fn points(&self) -> &[(SVector<f64, N>, f64)] {
        &self.points
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no points (never true for a constructed set).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// (x₁, …, xₙ, t) as a `Vec`.
fn location<const N: usize>(x: &SVector<f64, N>, t: f64) -> Vec<f64> {
    x.iter().copied().chain(std::iter::once(t)).collect()
}

/// The smallest value of `margin` over the samples (in parallel) and its sample index.
fn worst_over<const N: usize, F>(samples: &Samples<N>, margin: F) -> (f64, usize)
where
    F: Fn(&SVector<f64, N>, f64) -> f64 + Sync,
{
    samples
        .points
        .par_iter()
        .enumerate()
        .map(|(i, (x, t))| (margin(x, *t), i))
        .reduce(
            || (f64::INFINITY, usize::MAX),
            |a, b| match worse_first(a.0, b.0) {
                std::cmp::Ordering::Less => a,
                std::cmp::Ordering::Greater => b,
                std::cmp::Ordering::Equal => {
                    if a.1 <= b.1 {
                        a
                    } else {
                        b
                    }
                }
            },
        )
}

/// Runs `margin` over the samples and packs the worst value into a [`ConditionCheck`].
fn check_over<const N: usize, F>(
    name: impl Into<String>,
    samples: &Samples<N>,
    margin: F,
) -> ConditionCheck
where
    F: Fn(&SVector<f64, N>, f64) -> f64 + Sync,
{
    let (m, i) = worst_over(samples, margin);
    let at = samples
        .points
        .get(i)
        .map(|(x, t)| location(x, *t))
        .unwrap_or_default();
    ConditionCheck::new(name, m, at)
}

/// Largest eigenvalue of the symmetric part.
fn lambda_max<const N: usize>(a: &SMatrix<f64, N, N>) -> f64 {
    symmetric_eigenvalues(a)[N.saturating_sub(1)]
}

/// Spectral norm ‖A‖₂ of an m×n matrix, √λ_max(A Aᵀ).
fn spectral_norm<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> f64 {
    if R == 0 || C == 0 {
        return 0.0;
    }
    lambda_max(&(a * a.transpose())).max(0.0).sqrt()
}

/// (5.14b) lower bound: margin min λ_min(M) − p̲ (`p_lower = 0` gives plain positive
/// definiteness, the `pd_margin`).
pub fn positive_definiteness<Mt, const N: usize>(
    metric: &Mt,
    samples: &Samples<N>,
    p_lower: f64,
) -> ConditionCheck
where
    Mt: ContractionMetric<N> + Sync + ?Sized,
{
    check_over("pd (5.14b lower): λ_min(M) − p̲", samples, |x, t| {
        symmetric_eigenvalues(&metric.metric(x, t))[0] - p_lower
    })
}

/// (5.14b) upper bound: margin p̄ − max λ_max(M).
pub fn upper_bound<Mt, const N: usize>(
    metric: &Mt,
    samples: &Samples<N>,
    p_upper: f64,
) -> ConditionCheck
where
    Mt: ContractionMetric<N> + Sync + ?Sized,
{
    check_over(
        "bounded (5.14b upper): p̄ − λ_max(M)",
        samples,
        |x, t| p_upper - lambda_max(&metric.metric(x, t)),
    )
}

/// The extreme eigenvalues (min λ_min(M), max λ_max(M)) over the samples: the tightest p̲, p̄
/// of (5.14b) on them.
pub fn metric_bounds<Mt, const N: usize>(metric: &Mt, samples: &Samples<N>) -> (f64, f64)
where
    Mt: ContractionMetric<N> + Sync + ?Sized,
{
    let (lo, _) = worst_over(samples, |x, t| {
        symmetric_eigenvalues(&metric.metric(x, t))[0]
    });
    let (neg_hi, _) = worst_over(samples, |x, t| -lambda_max(&metric.metric(x, t)));
    (lo, -neg_hi)
}

/// (5.6), Euclidean contraction of `field` at rate λ: margin −max λ_max(∂F/∂x + ∂F/∂xᵀ + 2λI).
pub fn euclidean_contraction<F, const N: usize>(
    field: &F,
    samples: &Samples<N>,
    lambda: f64,
) -> ConditionCheck
where
    F: VectorField<N> + Sync + ?Sized,
{
    check_over("Euclidean contraction (5.6)", samples, |x, t| {
        let j = field.jacobian(x, t);
        -lambda_max(&(j + j.transpose() + SMatrix::<f64, N, N>::identity() * (2.0 * lambda)))
    })
}

/// (5.9), contraction of `field` in `metric` at rate λ: margin −max λ_max(L_F M + 2λM), where
/// L_F M = Ṁ + M ∂F/∂x + ∂F/∂xᵀ M with Ṁ = ∂M/∂t + ∂_F M.
pub fn metric_contraction<Mt, F, const N: usize>(
    metric: &Mt,
    field: &F,
    samples: &Samples<N>,
    lambda: f64,
) -> ConditionCheck
where
    Mt: ContractionMetric<N> + Sync + ?Sized,
    F: VectorField<N> + Sync + ?Sized,
{
    check_over("metric contraction (5.9)", samples, |x, t| {
        -lambda_max(&(lie_derivative(metric, field, x, t) + metric.metric(x, t) * (2.0 * lambda)))
    })
}

/// The matrix L_φP − ρ P g gᵀ P + 2λP of (5.14a) at (x, t).
fn lmi_5_14a<S, Mt, F, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    psi: &F,
    x: &SVector<f64, N>,
    t: f64,
    rho: f64,
    lambda: f64,
) -> SMatrix<f64, N, N>
where
    S: ControlAffine<N, M, P> + ?Sized,
    Mt: ContractionMetric<N> + ?Sized,
    F: Fn(f64) -> SVector<f64, M> + ?Sized,
{
    let p = metric.metric(x, t);
    let pg = p * system.input_matrix(x, t);
    let field = reference_field(system, psi);
    lie_derivative(metric, &field, x, t) - pg * pg.transpose() * rho + p * (2.0 * lambda)
}

/// Ass. 5.2.1 (5.14a): margin −max λ_max(L_φP − ρ P g gᵀ P + 2λP), φ = f + gψ.
pub fn assumption_5_2_1<S, Mt, F, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    psi: &F,
    samples: &Samples<N>,
    rho: f64,
    lambda: f64,
) -> ConditionCheck
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
    F: Fn(f64) -> SVector<f64, M> + Sync + ?Sized,
{
    check_over(
        format!("Ass. 5.2.1 (5.14a), rho = {rho}, lambda = {lambda}"),
        samples,
        |x, t| -lambda_max(&lmi_5_14a(system, metric, psi, x, t, rho, lambda)),
    )
}

/// Ass. 5.3.2 (5.19a) for the true parameters ϑ: margin −max λ_max of
/// L_φP − ρPggᵀP − P g ∂(φᵀϑ)/∂x − (∂(φᵀϑ)/∂x)ᵀ gᵀ P + 2λP. (Under the Killing condition this
/// is (5.14a) for the uncertain drift f + g(ψ − φᵀϑ).)
#[allow(
    clippy::too_many_arguments,
    reason = "the condition has that many ingredients"
)]
pub fn assumption_5_3_2<
    S,
    Mt,
    U,
    F,
    const N: usize,
    const M: usize,
    const P: usize,
    const D: usize,
>(
    system: &S,
    metric: &Mt,
    uncertainty: &U,
    theta: &SVector<f64, D>,
    psi: &F,
    samples: &Samples<N>,
    rho: f64,
    lambda: f64,
) -> ConditionCheck
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
    U: MatchedUncertainty<N, M, D> + Sync + ?Sized,
    F: Fn(f64) -> SVector<f64, M> + Sync + ?Sized,
{
    check_over(
        format!("Ass. 5.3.2 (5.19a), rho = {rho}, lambda = {lambda}"),
        samples,
        |x, t| {
            let pg = metric.metric(x, t) * system.input_matrix(x, t);
            let cross = pg * regressor_gradient(uncertainty, x, theta);
            -lambda_max(
                &(lmi_5_14a(system, metric, psi, x, t, rho, lambda) - cross - cross.transpose()),
            )
        },
    )
}

/// Ass. 5.2.2 (5.15), g a Killing field of P: margin ε − max_j max|eig(L_{gⱼ}P)| (the two
/// one-sided conditions ±L_gP ⪯ εI of (5.52b,c) at once).
pub fn killing<S, Mt, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    samples: &Samples<N>,
    tolerance: f64,
) -> ConditionCheck
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
{
    check_over(
        format!("Killing (5.15), tolerance {tolerance:e}"),
        samples,
        |x, t| {
            let mut worst = 0.0f64;
            for j in 0..M {
                if let Ok(field) = input_field(system, j) {
                    // (5.15) is the spatial Lie derivative ∂_g M + (∂g/∂x)ᵀ M + M ∂g/∂x: the
                    // ∂M/∂t term of L_F M (5.8) belongs once to L_φ M, not to each g_j.
                    let lg = lie_derivative(metric, &field, x, t) - metric.time_partial(x, t);
                    let ev = symmetric_eigenvalues(&lg);
                    let r = ev[0].abs().max(ev[N.saturating_sub(1)].abs());
                    worst = if r.is_nan() { f64::NAN } else { worst.max(r) };
                }
            }
            tolerance - worst
        },
    )
}

/// Ass. 5.2.3 (5.16): margin τ − max ‖∂u_f/∂x − gᵀP‖₂.
pub fn integrability<S, Mt, U, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    potential: &U,
    samples: &Samples<N>,
    tolerance: f64,
) -> ConditionCheck
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
    U: FeedbackPotential<N, M> + Sync + ?Sized,
{
    check_over(
        format!("integrability (5.16), tolerance {tolerance:e}"),
        samples,
        |x, t| {
            let r = potential.gradient(x, t)
                - system.input_matrix(x, t).transpose() * metric.metric(x, t);
            tolerance - spectral_norm(&r)
        },
    )
}

/// The residual R = (∂u_f/∂y)(h(x)) ∂h/∂x − gᵀP of (5.38)/(5.45) at (x, t).
fn output_residual<S, Mt, U, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    potential: &U,
    x: &SVector<f64, N>,
    t: f64,
) -> SMatrix<f64, M, N>
where
    S: ControlAffine<N, M, P> + ?Sized,
    Mt: ContractionMetric<N> + ?Sized,
    U: OutputPotential<P, M> + ?Sized,
{
    potential.gradient(&system.output(x), t) * system.output_jacobian(x)
        - system.input_matrix(x, t).transpose() * metric.metric(x, t)
}

/// Ass. 5.4.1 (5.38): margin τ − max ‖(∂u_f/∂y)(∂h/∂x) − gᵀP‖₂.
pub fn output_integrability<S, Mt, U, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    potential: &U,
    samples: &Samples<N>,
    tolerance: f64,
) -> ConditionCheck
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
    U: OutputPotential<P, M> + Sync + ?Sized,
{
    check_over(
        format!("output integrability (5.38), tolerance {tolerance:e}"),
        samples,
        |x, t| tolerance - spectral_norm(&output_residual(system, metric, potential, x, t)),
    )
}

/// The quantities of Theorem 5.4.2 on a sample set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Theorem542Bound {
    /// δ of (5.45): max ‖(∂u_f/∂y)(∂h/∂x) − gᵀP‖₂.
    pub delta: f64,
    /// ḡ of (5.46): max ‖g‖₂.
    pub g_bar: f64,
    /// min λ_min(P).
    pub p_lower: f64,
    /// max λ_max(P).
    pub p_upper: f64,
    /// The thesis's admissible residual λ/(ρ ḡ).
    pub delta_max_printed: f64,
    /// The corrected admissible residual 2λ p̲/(ρ p̄ ḡ) (for κ = ρ/2).
    pub delta_max_corrected: f64,
}

/// Theorem 5.4.2 (relaxed integrability): measures δ, ḡ, p̲, p̄ on the samples and returns
/// the bound data and two checks, "as printed" (margin λ/(ρḡ) − δ) and "corrected" (margin
/// 2λp̲/(ρp̄ḡ) − δ, see the module docs); `at` is where the residual δ is largest.
pub fn theorem_5_4_2<S, Mt, U, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    potential: &U,
    samples: &Samples<N>,
    rho: f64,
    lambda: f64,
) -> (Theorem542Bound, [ConditionCheck; 2])
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
    U: OutputPotential<P, M> + Sync + ?Sized,
{
    let (neg_delta, i_delta) = worst_over(samples, |x, t| {
        -spectral_norm(&output_residual(system, metric, potential, x, t))
    });
    let (neg_g, _) = worst_over(samples, |x, t| -spectral_norm(&system.input_matrix(x, t)));
    let (p_lower, p_upper) = metric_bounds(metric, samples);
    let delta = -neg_delta;
    let g_bar = -neg_g;
    let delta_max_printed = lambda / (rho * g_bar);
    let delta_max_corrected = 2.0 * lambda * p_lower / (rho * p_upper * g_bar);
    let at = samples
        .points
        .get(i_delta)
        .map(|(x, t)| location(x, *t))
        .unwrap_or_default();
    let bound = Theorem542Bound {
        delta,
        g_bar,
        p_lower,
        p_upper,
        delta_max_printed,
        delta_max_corrected,
    };
    (
        bound,
        [
            ConditionCheck::new(
                "Thm 5.4.2 as printed: λ/(ρḡ) − δ",
                delta_max_printed - delta,
                at.clone(),
            ),
            ConditionCheck::new(
                "Thm 5.4.2 corrected: 2λp̲/(ρp̄ḡ) − δ",
                delta_max_corrected - delta,
                at,
            ),
        ],
    )
}

/// Thresholds of a [`certify`] report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertificateOptions {
    /// ρ of (5.14a).
    pub rho: f64,
    /// λ of (5.14a)/(5.9).
    pub lambda: f64,
    /// p̲ of (5.14b).
    pub p_lower: f64,
    /// p̄ of (5.14b).
    pub p_upper: f64,
    /// ε of the Killing check.
    pub killing_tolerance: f64,
    /// τ of the integrability checks.
    pub integrability_tolerance: f64,
}

/// The state-feedback certificate: (5.14b) lower and upper, (5.14a), (5.9) for the
/// closed-loop virtual system at the reference (x = z, κ = ρ/2: ∂F/∂x = ∂φ/∂x − κ g ∂u_f/∂x,
/// the matrix of (5.28d)), (5.15) and (5.16).
pub fn certify<S, Mt, U, F, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    potential: &U,
    psi: &F,
    samples: &Samples<N>,
    options: &CertificateOptions,
) -> CertificateReport
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
    U: FeedbackPotential<N, M> + Sync + ?Sized,
    F: Fn(f64) -> SVector<f64, M> + Sync + ?Sized,
{
    let kappa = 0.5 * options.rho;
    let closed_loop = check_over(
        format!(
            "closed-loop metric contraction (5.9)/(5.28d), kappa = {kappa}, lambda = {}",
            options.lambda
        ),
        samples,
        |x, t| {
            let field = FnField {
                value: |y: &SVector<f64, N>, s: f64| system.vector_field(y, s, &psi(s)),
                jacobian: |y: &SVector<f64, N>, s: f64| {
                    reference_jacobian(system, y, s, &psi(s))
                        - system.input_matrix(y, s) * potential.gradient(y, s) * kappa
                },
            };
            -lambda_max(
                &(lie_derivative(metric, &field, x, t)
                    + metric.metric(x, t) * (2.0 * options.lambda)),
            )
        },
    );
    CertificateReport {
        checks: vec![
            positive_definiteness(metric, samples, options.p_lower),
            upper_bound(metric, samples, options.p_upper),
            assumption_5_2_1(system, metric, psi, samples, options.rho, options.lambda),
            closed_loop,
            killing(system, metric, samples, options.killing_tolerance),
            integrability(
                system,
                metric,
                potential,
                samples,
                options.integrability_tolerance,
            ),
        ],
    }
}

/// The smallest ρ ∈ (0, `rho_max`] for which (5.14a) holds at rate λ on every sample, by
/// bisection to a relative width of 1e-6 (the margin is non-increasing in −ρ, so the set of
/// admissible ρ is an interval [ρ*, ∞)).
///
/// # Errors
/// [`ContractionError::BadParameter`] for a non-finite or non-positive `rho_max` or a
/// non-finite `lambda`; [`ContractionError::NotConverged`] if (5.14a) fails even at `rho_max`
/// (then no ρ ≤ `rho_max` certifies rate λ with this metric on these samples).
pub fn required_rho<S, Mt, F, const N: usize, const M: usize, const P: usize>(
    system: &S,
    metric: &Mt,
    psi: &F,
    samples: &Samples<N>,
    lambda: f64,
    rho_max: f64,
) -> Result<f64, ContractionError>
where
    S: ControlAffine<N, M, P> + Sync + ?Sized,
    Mt: ContractionMetric<N> + Sync + ?Sized,
    F: Fn(f64) -> SVector<f64, M> + Sync + ?Sized,
{
    if !(rho_max.is_finite() && rho_max > 0.0) {
        return Err(ContractionError::BadParameter {
            name: "rho_max",
            value: rho_max,
            why: "must be finite and positive",
        });
    }
    if !lambda.is_finite() {
        return Err(ContractionError::BadParameter {
            name: "lambda",
            value: lambda,
            why: "must be finite",
        });
    }
    let holds = |rho: f64| assumption_5_2_1(system, metric, psi, samples, rho, lambda).holds;
    if !holds(rho_max) {
        return Err(ContractionError::NotConverged {
            what: "required_rho: (5.14a) fails at rho_max",
            iterations: 0,
        });
    }
    let (mut lo, mut hi) = (0.0, rho_max);
    let mut iterations = 0;
    while hi - lo > 1e-6 * hi && iterations < 200 {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
        iterations += 1;
    }
    Ok(hi)
}
