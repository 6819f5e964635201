//! Generators of Chapter 5 (contraction-based adaptive and output-feedback control of the
//! Lorenz system, Figs 5.1–5.10) and Appendix B (meshless collocation of a discrete-time
//! contraction metric, Fig B.1), driving `tiltlab-contraction`.
//!
//! | id | thesis | writes |
//! |---|---|---|
//! | `fig-5-1` | Fig 5.1 | `data.csv` (t, z, x for σ = 0, ±0.01 and without adaptation), `data.json`, `plot.svg/png` (2 × 3: x₁, x₂, x₃, whole run and first 2 s), `phase.svg/png` (x₁–x₃), `certificate.json/csv` (the analytic metric's certificate report) |
//! | `fig-5-2` | Fig 5.2 | `data.csv` (‖x − z‖ per variant, certified bound), `data.json` (final errors, fitted rates, bound ratios), `plot.svg/png` (log₁₀ ‖e‖) |
//! | `fig-5-3` | Fig 5.3 | `data.csv` (θ̂ per variant, ϑ), `data.json`, `plot.svg/png` (whole run, first 1 s) |
//! | `fig-5-4` | Fig 5.4 | as `fig-5-1` for two parameters (no certificate) |
//! | `fig-5-5` | Fig 5.5 | as `fig-5-2` for two parameters |
//! | `fig-5-6` | Fig 5.6 | as `fig-5-3` for θ̂₁, θ̂₂ (2 × 2) |
//! | `fig-5-7` | Fig 5.7 | `data.csv` (t, z, x of the ten runs), `data.json`, `plot.svg/png` (2 × 3), `phase.svg/png` |
//! | `fig-5-8` | Fig 5.8 | `data.csv` (‖e‖, u of the ten runs, certified bound), `data.json`, `plot.svg/png` (error top, input bottom; whole run log₁₀, first 3 s linear) |
//! | `fig-5-9` | Fig 5.9 | as `fig-5-7` with output and input noise |
//! | `fig-5-10` | Fig 5.10 | as `fig-5-8` with noise (linear scales) |
//! | `fig-5-1-nn` … `fig-5-10-nn` | Figs 5.1–5.10 with the learned networks | as the analytic ids; `fig-5-1-nn` also writes the learned `certificate.json/csv`, `certificate_vs_analytic.csv` (each margin next to the analytic metric's), `training.csv/svg/png` (validation loss per epoch) and `networks.json` (the weights) |
//! | `fig-b-1` | Fig B.1 | `plot.svg/png` (ellipse fields per refinement step), `margins.csv/json`, `margins.svg/png`, `frames.csv`, `nodes.csv` |
//!
//! # Choices
//!
//! - **Experiment**: [`LorenzExperiment::thesis_choice`](tiltlab_contraction::lorenz::LorenzExperiment::thesis_choice)
//!   (none of these are in the thesis): analytic metric P = DΦᵀP̃DΦ with P̃ = diag(1, 0.02, 0.02)
//!   and u_f = x₁ (state) / u_f(y) = y, y = x₁ (output) instead of the learned networks;
//!   λ = 2, ρ = 1000, κ = 500, Γ = 100 I (the thesis prints Γ = I), ψ(t) = sin t,
//!   z₀ = (1, 1, 20), ten plant starts z₀ + d, θ̂(0) = 0, ϑ = 1 and (1, 0.5); horizons 20 s
//!   (noise-free, DOPRI5 rtol 1e-10 / atol 1e-14, output every 0.01 s) and 10 s (noisy, RK4
//!   h = 1e-3, σ_y = σ_u = 0.1, seed 5).
//! - **Adaptive runs** (Figs 5.1–5.6) show run 0 (x₀ = z₀ + (2, 2, 2)) with three σ of (5.20b):
//!   σ = 0 (main curves), σ = +0.01 (the sign of docs/decisions.md) and σ = −0.01 (as printed), plus the
//!   same loop without adaptation (θ̂ ≡ 0, Γ = 1e-300 I) as the baseline §5.3.2 compares to.
//!   With σ ≠ 0 the estimate is biased and the error stalls at 1e-4–1e-3; the checks say so.
//! - **Certified rate**: ‖e(t)‖ ≤ √(p̄/p̲) e^(−λt) ‖e(0)‖ with λ and (p̄, p̲) of the analytic
//!   metric (the thesis's (5.33)/(5.40) state the weaker e^(−λt/2)); decay rates are the
//!   library's least-squares fit of ln‖e‖ from 1 to 7 decades below the peak.
//! - **Certificate** (`fig-5-1/certificate.json`): every condition of Ch. 5 for the analytic
//!   metric on a 31³ grid of x₁ ∈ [−25, 25], x₂ ∈ [−35, 35], x₃ ∈ [−5, 55] (name, margin,
//!   location, holds), plus the smallest certifying ρ on that grid.
//! - **Fig B.1**: the refinement of `tiltlab_collocation::fig_b1` (our system and
//!   settings; the thesis gives none), 9 frames (5 × 5 start, 4 nodes per step, 8 steps); one
//!   ellipse level r for every frame, set so that the final frame's largest semi-axis is 0.45 of
//!   the 0.4 frame spacing.
//! - **Learned networks** (`-nn` ids; the thesis's own route, §5.4.4–5.4.5):
//!   [`tiltlab_contraction::lorenz::learned`] trains the metric 𝒫(x) on (5.52)–(5.53), then u_f(x) and
//!   u_f(y), y = x₁, on (5.54) against the frozen metric, on x ~ U(certificate box), seed 3,
//!   once per process (shared by every `-nn` figure); the loops use the learned ρ, λ and
//!   κ = ρ/2. Default size 2×64 tanh, 50 epochs (tens of seconds); `cargo xtask
//!   reproduce-figures --nn-thesis-size` trains the thesis's 4×1024, 500 epochs (hours).
//! - **Quick mode**: three initial conditions, horizons 5 s / 3 s, an 11³ certificate grid,
//!   two refinement steps, learned networks 2×32 with 10 epochs on 3000 points.
//! - Pictures show at most about 1000 points per curve; the CSVs keep every sample. Lorenz
//!   states and time are the model's dimensionless units (time labelled in s as in the thesis).

use crate::figure::FigureSpec;

mod adaptive;
mod certificates;
mod collocation;
mod output;
mod panels;
mod sources;

/// Registry entries of this module, in thesis order.
pub fn specs() -> Vec<FigureSpec> {
    vec![
        FigureSpec {
            id: "fig-5-1",
            reproduces: "Fig 5.1",
            title: "One-parameter adaptive control: state evolution (and the metric's certificate)",
            tolerance: "qualitative: x tracks z (σ = 0: max ‖x − z‖ on the second half ≤ 1e-7); certificate: every condition holds on the grid",
            generate: adaptive::fig_5_1,
        },
        FigureSpec {
            id: "fig-5-2",
            reproduces: "Fig 5.2",
            title: "One-parameter adaptive control: tracking error",
            tolerance: "σ = 0: final ‖x − z‖ ≤ 1e-7, fitted rate ≥ certified λ, below the certified bound; ≥ 100× below the non-adaptive baseline",
            generate: adaptive::fig_5_2,
        },
        FigureSpec {
            id: "fig-5-3",
            reproduces: "Fig 5.3",
            title: "One-parameter adaptive control: parameter estimate",
            tolerance: "σ = 0: |θ̂(T) − ϑ| ≤ 1e-6; σ = ±0.01 reported against 1e-2",
            generate: adaptive::fig_5_3,
        },
        FigureSpec {
            id: "fig-5-4",
            reproduces: "Fig 5.4",
            title: "Two-parameter adaptive control: state evolution",
            tolerance: "qualitative: x tracks z (σ = 0: max ‖x − z‖ on the second half ≤ 1e-7)",
            generate: adaptive::fig_5_4,
        },
        FigureSpec {
            id: "fig-5-5",
            reproduces: "Fig 5.5",
            title: "Two-parameter adaptive control: tracking error",
            tolerance: "σ = 0: final ‖x − z‖ ≤ 1e-7, fitted rate ≥ certified λ, below the certified bound; ≥ 100× below the non-adaptive baseline",
            generate: adaptive::fig_5_5,
        },
        FigureSpec {
            id: "fig-5-6",
            reproduces: "Fig 5.6",
            title: "Two-parameter adaptive control: parameter estimates",
            tolerance: "σ = 0: max |θ̂(T) − ϑ| ≤ 1e-6; σ = ±0.01 reported against 1e-2",
            generate: adaptive::fig_5_6,
        },
        FigureSpec {
            id: "fig-5-7",
            reproduces: "Fig 5.7",
            title: "Output feedback: state evolution from ten initial conditions",
            tolerance: "every run's final ‖x − z‖ ≤ 1e-7",
            generate: output::fig_5_7,
        },
        FigureSpec {
            id: "fig-5-8",
            reproduces: "Fig 5.8",
            title: "Output feedback: error and control input",
            tolerance: "final ‖x − z‖ ≤ 1e-7 (thesis 1e-7–1e-10), rates ≥ λ, below the certified bound, |u(T)| ≤ 1e-6",
            generate: output::fig_5_8,
        },
        FigureSpec {
            id: "fig-5-9",
            reproduces: "Fig 5.9",
            title: "Output feedback with noise: state evolution",
            tolerance: "qualitative: ‖x − z‖ on the second half below every ‖e(0)‖",
            generate: output::fig_5_9,
        },
        FigureSpec {
            id: "fig-5-10",
            reproduces: "Fig 5.10",
            title: "Output feedback with noise: error and control input",
            tolerance: "qualitative: bounded error (max < 1 on the second half), input keeps acting (RMS ≥ 1)",
            generate: output::fig_5_10,
        },
        FigureSpec {
            id: "fig-5-1-nn",
            reproduces: "Fig 5.1 (learned networks)",
            title: "One-parameter adaptive control with the learned metric and controller: states, and the learned certificate next to the analytic one",
            tolerance: "qualitative: x tracks z; certificate: reported margin by margin (negative margins are failures)",
            generate: adaptive::fig_5_1_nn,
        },
        FigureSpec {
            id: "fig-5-2-nn",
            reproduces: "Fig 5.2 (learned networks)",
            title: "One-parameter adaptive control with the learned networks: tracking error",
            tolerance: "σ = 0: final ‖x − z‖ ≤ 1e-7, fitted rate ≥ learned λ; ≥ 100× below the non-adaptive baseline",
            generate: adaptive::fig_5_2_nn,
        },
        FigureSpec {
            id: "fig-5-3-nn",
            reproduces: "Fig 5.3 (learned networks)",
            title: "One-parameter adaptive control with the learned networks: parameter estimate",
            tolerance: "σ = 0: |θ̂(T) − ϑ| ≤ 1e-6",
            generate: adaptive::fig_5_3_nn,
        },
        FigureSpec {
            id: "fig-5-4-nn",
            reproduces: "Fig 5.4 (learned networks)",
            title: "Two-parameter adaptive control with the learned networks: state evolution",
            tolerance: "qualitative: x tracks z (σ = 0: max ‖x − z‖ on the second half ≤ 1e-7)",
            generate: adaptive::fig_5_4_nn,
        },
        FigureSpec {
            id: "fig-5-5-nn",
            reproduces: "Fig 5.5 (learned networks)",
            title: "Two-parameter adaptive control with the learned networks: tracking error",
            tolerance: "σ = 0: final ‖x − z‖ ≤ 1e-7, fitted rate ≥ learned λ; ≥ 100× below the non-adaptive baseline",
            generate: adaptive::fig_5_5_nn,
        },
        FigureSpec {
            id: "fig-5-6-nn",
            reproduces: "Fig 5.6 (learned networks)",
            title: "Two-parameter adaptive control with the learned networks: parameter estimates",
            tolerance: "σ = 0: max |θ̂(T) − ϑ| ≤ 1e-6",
            generate: adaptive::fig_5_6_nn,
        },
        FigureSpec {
            id: "fig-5-7-nn",
            reproduces: "Fig 5.7 (learned networks)",
            title: "Output feedback with the learned metric and controller: states from ten initial conditions",
            tolerance: "every run's final ‖x − z‖ ≤ 1e-7",
            generate: output::fig_5_7_nn,
        },
        FigureSpec {
            id: "fig-5-8-nn",
            reproduces: "Fig 5.8 (learned networks)",
            title: "Output feedback with the learned networks: error and control input",
            tolerance: "final ‖x − z‖ ≤ 1e-7 (thesis 1e-7–1e-10), rates ≥ learned λ, |u(T)| ≤ 1e-6",
            generate: output::fig_5_8_nn,
        },
        FigureSpec {
            id: "fig-5-9-nn",
            reproduces: "Fig 5.9 (learned networks)",
            title: "Output feedback with the learned networks and noise: state evolution",
            tolerance: "qualitative: ‖x − z‖ on the second half below every ‖e(0)‖",
            generate: output::fig_5_9_nn,
        },
        FigureSpec {
            id: "fig-5-10-nn",
            reproduces: "Fig 5.10 (learned networks)",
            title: "Output feedback with the learned networks and noise: error and control input",
            tolerance: "qualitative: bounded error (max < 1 on the second half), input keeps acting (RMS ≥ 1)",
            generate: output::fig_5_10_nn,
        },
        FigureSpec {
            id: "fig-b-1",
            reproduces: "Fig B.1",
            title: "Collocated contraction metric: ellipse fields over refinement steps",
            tolerance: "final step certified (both margins > 0); residual lower than at the start",
            generate: collocation::fig_b_1,
        },
    ]
}

/// Test helpers shared by the chapter 4 and chapter 5 generator tests (quick mode).
#[cfg(test)]
pub(crate) mod test_support {
    use crate::figure::{Check, FigureRun, FigureSpec, Output, Store, run_one_with};
    use std::path::Path;
    use std::sync::LazyLock;

    /// One store for the tests of this process, as `reproduce-figures` has one per run (the
    /// quick learned networks are trained once, not per test).
    static STORE: LazyLock<Store> = LazyLock::new(Store::new);

    /// Runs the spec `id` of `specs` in quick mode into a fresh temporary folder.
    pub(crate) fn run_spec(specs: Vec<FigureSpec>, id: &str) -> (tempfile::TempDir, FigureRun) {
        let dir = tempfile::tempdir().expect("tempdir");
        let spec = specs.into_iter().find(|s| s.id == id).expect("spec exists");
        let rec = run_one_with(&spec, dir.path(), true, false, &STORE, &|_| {});
        (dir, rec)
    }

    /// The run's output, after checking it wrote non-empty files, notes and checks.
    pub(crate) fn check_files(rec: &FigureRun) -> &Output {
        let out = match &rec.result {
            Ok(o) => o,
            Err(e) => panic!("{} failed: {e}", rec.id),
        };
        for f in &out.files {
            let len = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
            assert!(len > 0, "{}: {} missing or empty", rec.id, f.display());
        }
        assert!(!out.notes.is_empty(), "{}: no notes", rec.id);
        assert!(!out.checks.is_empty(), "{}: no checks", rec.id);
        out
    }

    /// Whether the output lists a file called `name`.
    pub(crate) fn has(out: &Output, name: &str) -> bool {
        out.files
            .iter()
            .any(|f| f.file_name().is_some_and(|n| n == name))
    }

    /// Header and rows of a CSV (no quoted cells).
    pub(crate) fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
        let text = std::fs::read_to_string(path).expect("csv");
        let mut lines = text.lines();
        let header = lines
            .next()
            .expect("header")
            .split(',')
            .map(String::from)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        (header, rows)
    }

    /// The cells of a CSV row as numbers.
    pub(crate) fn numbers(row: &[String]) -> Vec<f64> {
        row.iter()
            .map(|c| c.parse::<f64>().expect("number"))
            .collect()
    }

    /// A parsed JSON file.
    pub(crate) fn json(path: &Path) -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(path).expect("json")).expect("valid json")
    }

    /// The check whose description starts with `what`.
    pub(crate) fn check<'a>(out: &'a Output, what: &str) -> &'a Check {
        out.checks
            .iter()
            .find(|c| c.what.starts_with(what))
            .unwrap_or_else(|| panic!("no check {what:?} in {:?}", out.checks))
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::*;
    use super::*;

    fn run(id: &str) -> (tempfile::TempDir, crate::figure::FigureRun) {
        run_spec(specs(), id)
    }

    #[test]
    fn ids_are_unique_and_in_thesis_order() {
        let ids: Vec<&str> = specs().iter().map(|s| s.id).collect();
        assert_eq!(
            ids,
            [
                "fig-5-1",
                "fig-5-2",
                "fig-5-3",
                "fig-5-4",
                "fig-5-5",
                "fig-5-6",
                "fig-5-7",
                "fig-5-8",
                "fig-5-9",
                "fig-5-10",
                "fig-5-1-nn",
                "fig-5-2-nn",
                "fig-5-3-nn",
                "fig-5-4-nn",
                "fig-5-5-nn",
                "fig-5-6-nn",
                "fig-5-7-nn",
                "fig-5-8-nn",
                "fig-5-9-nn",
                "fig-5-10-nn",
                "fig-b-1"
            ]
        );
    }

    #[test]
    fn fig_5_1_states_and_certificate() {
        let (dir, rec) = run("fig-5-1");
        let out = check_files(&rec);
        for f in [
            "data.csv",
            "data.json",
            "plot.png",
            "plot.svg",
            "phase.png",
            "certificate.json",
            "certificate.csv",
        ] {
            assert!(has(out, f), "{f}");
        }
        let d = dir.path().join("fig-5-1");
        let (h, rows) = csv(&d.join("data.csv"));
        assert_eq!(h.len(), 1 + 3 + 4 * 3, "{h:?}");
        assert_eq!(h[0], "t");
        assert!(h.contains(&"x1_sigma0".to_string()) && h.contains(&"x3_no_adaptation".into()));
        // Quick mode: 5 s at 0.01 s.
        assert_eq!(rows.len(), 501);
        for r in rows.iter().step_by(50) {
            assert!(numbers(r).iter().all(|v| v.is_finite()), "{r:?}");
        }
        let cert = json(&d.join("certificate.json"));
        let checks = cert["checks"].as_array().expect("checks");
        assert!(checks.len() >= 10, "{}", checks.len());
        for c in checks {
            assert!(c["name"].is_string() && c["margin"].is_number());
            assert_eq!(c["location_x1_x2_x3_t"].as_array().map(Vec::len), Some(4));
            assert_eq!(c["holds"], serde_json::Value::Bool(true), "{c}");
        }
        assert_eq!(cert["all_hold"], serde_json::Value::Bool(true));
        assert_eq!(check(out, "analytic metric certificate").agrees, Some(true));
        assert_eq!(check(out, "the controlled trajectory").agrees, Some(true));
    }

    #[test]
    fn fig_5_1_nn_learned_certificate_stands_next_to_the_analytic_one() {
        let (dir, rec) = run("fig-5-1-nn");
        let out = check_files(&rec);
        for f in [
            "data.csv",
            "plot.png",
            "certificate.json",
            "certificate.csv",
            "certificate_vs_analytic.csv",
            "training.csv",
            "training.svg",
            "networks.json",
        ] {
            assert!(has(out, f), "{f}");
        }
        let d = dir.path().join("fig-5-1-nn");
        // Side by side: every learned condition has the analytic metric's margin next to it,
        // and the analytic metric holds each of them (its own report, its own constants).
        let (h, rows) = csv(&d.join("certificate_vs_analytic.csv"));
        assert_eq!(h, ["condition", "analytic_margin", "learned_margin"]);
        assert!(rows.len() >= 9, "{rows:?}");
        for r in &rows {
            let analytic: f64 = r[1].parse().expect("analytic margin");
            let learned: f64 = r[2].parse().expect("learned margin");
            assert!(analytic > 0.0, "analytic {r:?}");
            assert!(learned.is_finite(), "learned {r:?}");
        }
        // A learned potential is never exactly integrable: δ > 0 is reported, not hidden.
        let cert = json(&d.join("certificate.json"));
        let integ = cert["checks"]
            .as_array()
            .expect("checks")
            .iter()
            .find(|c| {
                c["name"]
                    .as_str()
                    .is_some_and(|n| n.starts_with("integrability"))
            })
            .expect("integrability check");
        assert!(integ["margin"].as_f64().expect("margin") < 0.0, "{integ}");
        assert_eq!(integ["holds"], serde_json::Value::Bool(false));
        let facts = &out.facts;
        let (l, a) = (
            facts["certificate_learned"].as_object().expect("learned"),
            facts["certificate_analytic"].as_object().expect("analytic"),
        );
        assert!(l.keys().all(|k| a.contains_key(k)), "{l:?} vs {a:?}");
        // The weights load back into the same networks.
        let text = std::fs::read_to_string(d.join("networks.json")).expect("networks");
        let back =
            tiltlab_contraction::lorenz::learned::LearnedLorenz::from_json(&text).expect("load");
        assert_eq!(
            back.kappa,
            cert["constants"]["kappa"].as_f64().expect("kappa")
        );
        let (_, hist) = csv(&d.join("training.csv"));
        assert!(
            hist.iter().any(|r| r[0] == "metric")
                && hist.iter().any(|r| r[0] == "output potential")
        );
    }

    #[test]
    fn fig_5_8_nn_learned_output_feedback_converges() {
        let (dir, rec) = run("fig-5-8-nn");
        let out = check_files(&rec);
        let d = dir.path().join("fig-5-8-nn");
        let summary = json(&d.join("data.json"));
        let runs = summary["runs"].as_array().expect("runs");
        assert_eq!(runs.len(), 3);
        for r in runs {
            let e = r["final_error"].as_f64().expect("final error");
            assert!(e <= 1e-7, "learned output feedback final error {e}");
        }
        assert!(
            out.notes
                .iter()
                .any(|n| n.contains("learned networks of §5.4.4"))
        );
    }

    #[test]
    fn fig_5_2_error_converges_with_sigma_zero_only() {
        let (dir, rec) = run("fig-5-2");
        let out = check_files(&rec);
        assert!(has(out, "plot.png") && has(out, "data.json"));
        let d = dir.path().join("fig-5-2");
        let (h, rows) = csv(&d.join("data.csv"));
        assert_eq!(
            h,
            [
                "t",
                "e_sigma0",
                "e_sigma_p0.01",
                "e_sigma_m0.01",
                "e_no_adaptation",
                "bound_certified"
            ]
        );
        let last = numbers(rows.last().expect("rows"));
        assert!(last[1] <= 1e-7, "{last:?}");
        assert!(last[2] > 1e-6 && last[4] > last[1], "{last:?}");
        assert_eq!(check(out, "final ‖x − z‖ with σ = 0").agrees, Some(true));
        assert_eq!(check(out, "fitted decay rate").agrees, Some(true));
        assert_eq!(check(out, "‖e(t)‖ ≤").agrees, Some(true));
        assert_eq!(
            check(out, "adaptive (σ = 0) vs no adaptation").agrees,
            Some(true)
        );
        let j = json(&d.join("data.json"));
        assert!(
            j["variants"]["sigma0"]["decay_rate_fit"]
                .as_f64()
                .is_some_and(|r| r >= 2.0)
        );
    }

    #[test]
    fn fig_5_3_identifies_the_parameter() {
        let (dir, rec) = run("fig-5-3");
        let out = check_files(&rec);
        assert!(has(out, "plot.png"));
        let (h, rows) = csv(&dir.path().join("fig-5-3/data.csv"));
        assert_eq!(
            h,
            [
                "t",
                "theta1_sigma0",
                "theta1_sigma_p0.01",
                "theta1_sigma_m0.01",
                "theta1_true"
            ]
        );
        let last = numbers(rows.last().expect("rows"));
        assert!((last[1] - 1.0).abs() < 1e-6, "{last:?}");
        assert_eq!(check(out, "θ̂(T) = ϑ with σ = 0").agrees, Some(true));
        assert!(out.notes.iter().any(|n| n.contains("Caption discrepancy")));
    }

    #[test]
    fn fig_5_4_to_5_6_two_parameters() {
        let (dir, rec) = run("fig-5-4");
        let out = check_files(&rec);
        assert!(has(out, "plot.png") && has(out, "phase.svg") && !has(out, "certificate.json"));
        let (dir5, rec5) = run("fig-5-5");
        let out5 = check_files(&rec5);
        assert_eq!(check(out5, "final ‖x − z‖ with σ = 0").agrees, Some(true));
        let (dir6, rec6) = run("fig-5-6");
        let out6 = check_files(&rec6);
        let (h, rows) = csv(&dir6.path().join("fig-5-6/data.csv"));
        assert_eq!(h.len(), 1 + 2 * 4, "{h:?}");
        let last = numbers(rows.last().expect("rows"));
        assert!(
            (last[1] - 1.0).abs() < 1e-6 && (last[5] - 0.5).abs() < 1e-6,
            "{last:?}"
        );
        assert_eq!(check(out6, "θ̂(T) = ϑ with σ = 0").agrees, Some(true));
        drop((dir, dir5));
    }

    #[test]
    fn fig_5_7_and_5_8_noise_free_output_feedback() {
        let (dir, rec) = run("fig-5-7");
        let out = check_files(&rec);
        assert!(has(out, "plot.png") && has(out, "phase.png"));
        let (h, rows) = csv(&dir.path().join("fig-5-7/data.csv"));
        assert_eq!(h.len(), 4 + 3 * 3, "{h:?}");
        assert_eq!(rows.len(), 501);
        assert!(
            out.checks.iter().all(|c| c.agrees == Some(true)),
            "{:?}",
            out.checks
        );
        let (dir, rec) = run("fig-5-8");
        let out = check_files(&rec);
        let (h, rows) = csv(&dir.path().join("fig-5-8/data.csv"));
        assert_eq!(h.len(), 1 + 2 * 3 + 1, "{h:?}");
        let last = numbers(rows.last().expect("rows"));
        assert!(last[1..4].iter().all(|e| *e <= 1e-7), "{last:?}");
        assert!(last[4..7].iter().all(|u| u.abs() <= 1e-6), "{last:?}");
        assert!(
            out.checks.iter().all(|c| c.agrees == Some(true)),
            "{:?}",
            out.checks
        );
        let j = json(&dir.path().join("fig-5-8/data.json"));
        assert_eq!(j["runs"].as_array().map(Vec::len), Some(3));
    }

    #[test]
    fn fig_5_9_and_5_10_noisy_output_feedback_is_seeded() {
        let (dir, rec) = run("fig-5-10");
        let out = check_files(&rec);
        assert!(has(out, "plot.png"));
        let (h, rows) = csv(&dir.path().join("fig-5-10/data.csv"));
        assert_eq!(h.len(), 1 + 2 * 3, "{h:?}");
        // Quick mode: 3 s recorded every 0.01 s.
        assert_eq!(rows.len(), 301);
        assert!(
            out.checks.iter().all(|c| c.agrees == Some(true)),
            "{:?}",
            out.checks
        );
        let (dir2, _) = run("fig-5-10");
        let a = std::fs::read_to_string(dir.path().join("fig-5-10/data.csv")).expect("a");
        let b = std::fs::read_to_string(dir2.path().join("fig-5-10/data.csv")).expect("b");
        assert_eq!(a, b, "noisy runs must be deterministic");
        let (dir, rec) = run("fig-5-9");
        let out = check_files(&rec);
        assert!(has(out, "phase.svg"));
        let (h, _) = csv(&dir.path().join("fig-5-9/data.csv"));
        assert_eq!(h.len(), 4 + 3 * 3, "{h:?}");
    }

    #[test]
    fn fig_b_1_margins_and_frames() {
        let (dir, rec) = run("fig-b-1");
        let out = check_files(&rec);
        for f in [
            "plot.png",
            "plot.svg",
            "margins.csv",
            "margins.json",
            "margins.png",
            "frames.csv",
            "nodes.csv",
        ] {
            assert!(has(out, f), "{f}");
        }
        let d = dir.path().join("fig-b-1");
        let (h, rows) = csv(&d.join("margins.csv"));
        assert_eq!(
            &h[..5],
            [
                "step",
                "N",
                "pd_margin",
                "contraction_margin",
                "max_residual"
            ]
        );
        // Quick mode: the initial system and two growth steps of 4 nodes.
        assert_eq!(rows.len(), 3);
        assert_eq!(numbers(&rows[2])[1], 33.0);
        let first = numbers(&rows[0]);
        assert!(first[2] < 0.0, "the sparse start fails: {first:?}");
        let (_, frames) = csv(&d.join("frames.csv"));
        assert_eq!(frames.len(), 3 * 121);
        let (_, nodes) = csv(&d.join("nodes.csv"));
        assert_eq!(
            nodes
                .iter()
                .filter(|r| r[0] == "2" && r[3] != "next")
                .count(),
            33
        );
        assert_eq!(
            nodes
                .iter()
                .filter(|r| r[0] == "1" && r[3] == "new")
                .count(),
            4
        );
        let j = json(&d.join("margins.json"));
        assert_eq!(j["steps"].as_array().map(Vec::len), Some(3));
        assert!(
            check(out, "final refinement step certified")
                .agrees
                .is_some()
        );
    }
}
