//! Optimisers and peak finders over (α, β) metrics, next to [`sweep`](crate::sweep): a
//! sign-change root finder ([`roots`]), a golden-section maximiser ([`golden_max`]), a 2-D
//! Nelder–Mead maximiser with restarts ([`nelder_mead_max`]) and the continuous refinement of a
//! sweep's grid peaks ([`refine_peaks`]).
//!
//! They take plain closures `f64 → f64` / `[f64; 2] → f64` and never panic: a NaN value counts as
//! "no value" (−∞ for the maximisers), and a non-finite interval or start is reported in the
//! result (no roots; a NaN maximiser; a `converged: false` status) instead of iterating on it.

use crate::sweep::Peak;

/// Finds all roots of `f` on `[a, b]` by scanning `n` intervals (at least 1) for sign changes and
/// bisecting each to 1e−12 relative (at most 200 halvings). A scan node where `f` is exactly 0 is
/// a root too. Used to locate e.g. the two tilts of equal V_FB (Fig 2.2).
///
/// Returns no roots when `a` or `b` is not finite.
pub fn roots(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> Vec<f64> {
    let mut out = Vec::new();
    if !(a.is_finite() && b.is_finite()) {
        return out;
    }
    let n = n.max(1);
    let mut x0 = a;
    let mut f0 = f(a);
    for k in 1..=n {
        let x1 = a + (b - a) * k as f64 / n as f64;
        let f1 = f(x1);
        if f0 == 0.0 {
            out.push(x0);
        } else if f0 * f1 < 0.0 {
            let (mut lo, mut hi, mut flo) = (x0, x1, f0);
            for _ in 0..200 {
                let m = 0.5 * (lo + hi);
                let fm = f(m);
                if (fm < 0.0) == (flo < 0.0) {
                    lo = m;
                    flo = fm;
                } else {
                    hi = m;
                }
                if (hi - lo).abs() <= 1e-12 * (1.0 + m.abs()) {
                    break;
                }
            }
            out.push(0.5 * (lo + hi));
        }
        x0 = x1;
        f0 = f1;
    }
    out
}

/// Maximises a unimodal `f` on `[a, b]` by golden-section search until the bracket is at most
/// `tol` wide (at most 300 steps); returns `(x, f(x))` at the bracket's midpoint.
///
/// Returns `(NaN, NaN)` when `a` or `b` is not finite (nothing is evaluated).
pub fn golden_max(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
    if !(a.is_finite() && b.is_finite()) {
        return (f64::NAN, f64::NAN);
    }
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (a, b);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..300 {
        if (b - a).abs() <= tol {
            break;
        }
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let x = 0.5 * (a + b);
    (x, f(x))
}

/// Result of [`nelder_mead_max`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NmResult {
    /// Maximiser.
    pub x: [f64; 2],
    /// Maximum (−∞ when `f` had no value anywhere it looked).
    pub value: f64,
    /// Function evaluations used.
    pub evaluations: usize,
    /// Whether the last restart's simplex shrank to `xtol` (false: the iteration cap was hit,
    /// or the start or step was not finite and nothing was searched).
    pub converged: bool,
}

/// Maximises `f` over ℝ² by Nelder–Mead (reflection 1, expansion 2, contraction ½, shrink ½)
/// from `x0` with initial simplex size `step`, restarted from the best point with a quarter of
/// the previous size until a restart no longer improves (at most 6 runs). Stops a run when the
/// simplex diameter is below `xtol` or 2000 iterations pass. NaN counts as −∞.
///
/// A non-finite `x0`, `step` or `xtol` is not searched: the result is `x0` with `f(x0)` and
/// `converged: false`.
pub fn nelder_mead_max(
    f: impl Fn([f64; 2]) -> f64,
    x0: [f64; 2],
    step: f64,
    xtol: f64,
) -> NmResult {
    let g = |x: [f64; 2]| {
        let v = f(x);
        if v.is_nan() { f64::NEG_INFINITY } else { v }
    };
    let mut evals = 0usize;
    let mut best = (x0, g(x0));
    evals += 1;
    if !(x0.iter().all(|c| c.is_finite()) && step.is_finite() && xtol.is_finite()) {
        return NmResult {
            x: best.0,
            value: best.1,
            evaluations: evals,
            converged: false,
        };
    }
    let mut size = step;
    let mut converged = false;
    for _restart in 0..6 {
        let start = best;
        let mut s: Vec<([f64; 2], f64)> = vec![
            start,
            ([start.0[0] + size, start.0[1]], 0.0),
            ([start.0[0], start.0[1] + size], 0.0),
        ];
        for p in s.iter_mut().skip(1) {
            p.1 = g(p.0);
            evals += 1;
        }
        converged = false;
        for _ in 0..2000 {
            s.sort_by(|a, b| b.1.total_cmp(&a.1));
            let diam = s
                .iter()
                .skip(1)
                .map(|p| (p.0[0] - s[0].0[0]).hypot(p.0[1] - s[0].0[1]))
                .fold(0.0, f64::max);
            if diam <= xtol {
                converged = true;
                break;
            }
            let c = [(s[0].0[0] + s[1].0[0]) / 2.0, (s[0].0[1] + s[1].0[1]) / 2.0];
            let along = |t: f64| [c[0] + t * (s[2].0[0] - c[0]), c[1] + t * (s[2].0[1] - c[1])];
            let xr = along(-1.0);
            let fr = g(xr);
            evals += 1;
            if fr > s[0].1 {
                let xe = along(-2.0);
                let fe = g(xe);
                evals += 1;
                s[2] = if fe > fr { (xe, fe) } else { (xr, fr) };
            } else if fr > s[1].1 {
                s[2] = (xr, fr);
            } else {
                let t = if fr > s[2].1 { -0.5 } else { 0.5 };
                let xc = along(t);
                let fc = g(xc);
                evals += 1;
                if fc > s[2].1.max(if t < 0.0 { fr } else { f64::NEG_INFINITY }) {
                    s[2] = (xc, fc);
                } else {
                    for k in 1..3 {
                        let x = [
                            s[0].0[0] + 0.5 * (s[k].0[0] - s[0].0[0]),
                            s[0].0[1] + 0.5 * (s[k].0[1] - s[0].0[1]),
                        ];
                        s[k] = (x, g(x));
                        evals += 1;
                    }
                }
            }
        }
        s.sort_by(|a, b| b.1.total_cmp(&a.1));
        let improved = s[0].1 > best.1;
        if improved {
            best = s[0];
        }
        if !improved && size <= 4.0 * xtol {
            break;
        }
        size = (size / 4.0).max(xtol);
    }
    NmResult {
        x: best.0,
        value: best.1,
        evaluations: evals,
        converged,
    }
}

/// A grid peak and its continuous refinement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefinedPeak {
    /// The grid peak.
    pub grid: Peak,
    /// Refined α (deg), within 90° of the grid α (no wrapping into [0°, 180°)).
    pub alpha_deg: f64,
    /// Refined β (deg).
    pub beta_deg: f64,
    /// Refined value.
    pub value: f64,
    /// Function evaluations of the refinement.
    pub evaluations: usize,
}

/// Refines each grid peak (e.g. of [`local_maxima`](crate::sweep::local_maxima)) by
/// [`nelder_mead_max`] on `f(α_deg, β_deg)` from the peak, with initial simplex `step_deg` and x
/// tolerance `xtol_deg`, β kept in `[beta_min_deg, beta_max_deg]` (outside: no value).
pub fn refine_peaks(
    peaks: Vec<Peak>,
    (beta_min_deg, beta_max_deg): (f64, f64),
    step_deg: f64,
    xtol_deg: f64,
    f: impl Fn(f64, f64) -> f64,
) -> Vec<RefinedPeak> {
    peaks
        .into_iter()
        .map(|p| {
            let a0 = p.alpha.to_degrees();
            let b0 = p.beta.to_degrees();
            let r = nelder_mead_max(
                |x| {
                    if x[1] < beta_min_deg || x[1] > beta_max_deg {
                        f64::NAN
                    } else {
                        f(x[0], x[1])
                    }
                },
                [a0, b0],
                step_deg,
                xtol_deg,
            );
            RefinedPeak {
                grid: p,
                alpha_deg: r.x[0],
                beta_deg: r.x[1],
                value: r.value,
                evaluations: r.evaluations,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_a_polynomial_and_exact_nodes() {
        // (x − 1)(x − 2.5)(x + 3) on [−4, 4].
        let f = |x: f64| (x - 1.0) * (x - 2.5) * (x + 3.0);
        let r = roots(f, -4.0, 4.0, 100);
        assert_eq!(r.len(), 3, "{r:?}");
        for (got, want) in r.iter().zip([-3.0, 1.0, 2.5]) {
            assert!(
                (got - want).abs() <= 1e-11 * (1.0 + want.abs()),
                "{got} vs {want}"
            );
        }
        // A root exactly on a scan node is found once.
        assert_eq!(roots(|x| x, -1.0, 1.0, 2), vec![0.0]);
        // No sign change, no root.
        assert!(roots(|x| x * x + 1.0, -2.0, 2.0, 50).is_empty());
    }

    #[test]
    fn roots_bad_input_never_panics() {
        assert!(roots(|x| x, f64::NAN, 1.0, 10).is_empty());
        assert!(roots(|x| x, 0.0, f64::INFINITY, 10).is_empty());
        assert!(roots(|_| f64::NAN, -1.0, 1.0, 10).is_empty());
        // n = 0 scans one interval.
        assert_eq!(roots(|x| x - 0.5, 0.0, 1.0, 0).len(), 1);
    }

    #[test]
    fn golden_section_reaches_tolerance() {
        // Near a smooth maximum f is flat to round-off within ~√ε of it: the bracket still
        // shrinks to `tol`, the maximiser is found to ~1e-8.
        let (x, v) = golden_max(|x| -(x - 0.3).powi(2) + 2.0, -1.0, 2.0, 1e-10);
        assert!((x - 0.3).abs() <= 1e-7, "{x}");
        assert!((v - 2.0).abs() <= 1e-15);
        // A coarse tolerance stops early, within it.
        let (x, _) = golden_max(|x| -(x - 0.3).powi(2), -1.0, 2.0, 1e-2);
        assert!((x - 0.3).abs() <= 1e-2, "{x}");
        // The maximum at an end of the interval.
        let (x, _) = golden_max(|x| x, 0.0, 1.0, 1e-12);
        assert!((x - 1.0).abs() <= 1e-11, "{x}");
    }

    #[test]
    fn golden_section_bad_input_never_panics() {
        assert!(golden_max(|x| x, f64::NAN, 1.0, 1e-9).0.is_nan());
        assert!(golden_max(|x| x, 0.0, f64::NEG_INFINITY, 1e-9).0.is_nan());
        let (x, _) = golden_max(|_| f64::NAN, 0.0, 1.0, 1e-9);
        assert!(x.is_finite());
        let (x, _) = golden_max(|x| -x * x, -1.0, 1.0, f64::NAN);
        assert!(x.is_finite(), "NaN tolerance runs the step cap");
    }

    #[test]
    fn nelder_mead_finds_known_maxima() {
        // A tilted paraboloid with its maximum 3 at (1, −2).
        let f = |x: [f64; 2]| 3.0 - (x[0] - 1.0).powi(2) - 2.0 * (x[1] + 2.0).powi(2);
        let r = nelder_mead_max(f, [0.0, 0.0], 0.5, 1e-9);
        assert!(r.converged);
        assert!(
            (r.x[0] - 1.0).abs() < 1e-6 && (r.x[1] + 2.0).abs() < 1e-6,
            "{r:?}"
        );
        assert!((r.value - 3.0).abs() < 1e-12);
        assert!(r.evaluations > 3);
        // Rosenbrock (negated): maximum 0 at (1, 1).
        let rb = |x: [f64; 2]| -((1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2));
        let r = nelder_mead_max(rb, [-1.2, 1.0], 0.1, 1e-12);
        assert!(
            (r.x[0] - 1.0).abs() < 1e-5 && (r.x[1] - 1.0).abs() < 1e-5,
            "{r:?}"
        );
    }

    #[test]
    fn nelder_mead_respects_nan_regions_and_bad_input() {
        // Maximum of −|x − (2, 0)|² constrained to x₀ ≤ 1 (NaN outside): on the boundary.
        let f = |x: [f64; 2]| {
            if x[0] > 1.0 {
                f64::NAN
            } else {
                -((x[0] - 2.0).powi(2) + x[1] * x[1])
            }
        };
        let r = nelder_mead_max(f, [0.0, 0.5], 0.25, 1e-10);
        assert!(
            r.x[0] <= 1.0 && (r.x[0] - 1.0).abs() < 1e-6 && r.x[1].abs() < 1e-6,
            "{r:?}"
        );
        let bad = nelder_mead_max(|x| x[0], [f64::NAN, 0.0], 1.0, 1e-9);
        assert!(!bad.converged && bad.evaluations == 1);
        let bad = nelder_mead_max(|x| x[0], [0.0, 0.0], f64::INFINITY, 1e-9);
        assert!(!bad.converged);
        let none = nelder_mead_max(|_| f64::NAN, [0.0, 0.0], 1.0, 1e-9);
        assert_eq!(none.value, f64::NEG_INFINITY);
    }

    #[test]
    fn refine_peaks_moves_grid_peaks_to_the_maximum() {
        let peak = Peak {
            i_alpha: 0,
            i_beta: 0,
            alpha: 40f64.to_radians(),
            beta: 10f64.to_radians(),
            value: 0.0,
        };
        let f = |a: f64, b: f64| 5.0 - (a - 42.5).powi(2) - (b - 12.0).powi(2);
        let r = refine_peaks(vec![peak], (-30.0, 30.0), 1.0, 1e-9, f);
        assert_eq!(r.len(), 1);
        assert!((r[0].alpha_deg - 42.5).abs() < 1e-6 && (r[0].beta_deg - 12.0).abs() < 1e-6);
        assert!((r[0].value - 5.0).abs() < 1e-12);
        // β bounds hold: from a grid peak at β = 0°, the maximum at β = 12° is outside
        // [−30°, 5°], so the refinement stops on the bound.
        let inside = Peak { beta: 0.0, ..peak };
        let r = refine_peaks(vec![inside], (-30.0, 5.0), 1.0, 1e-9, f);
        assert!(
            r[0].beta_deg <= 5.0 && (r[0].beta_deg - 5.0).abs() < 1e-5,
            "{r:?}"
        );
    }
}
