//! Generators of Chapter 4 §4.5 (closed-loop validation of FC and HC on the star-shaped tilted
//! hexarotor, Figs 4.3–4.5 and Tables 4.1–4.2), driving the scenario files in `scenarios/`
//! through `tiltlab-scenario`.
//!
//! | id | thesis | writes |
//! |---|---|---|
//! | `table-4-1` | Table 4.1 | `data.csv` (variances, thesis units), `data.json` (standard deviations, SI), `table.svg/png` |
//! | `fig-4-3` | Fig 4.3 | `data.csv` (pose, errors, reference of run 0 of FC-ideal, FC, HC in A), `plot.svg/png` (2 × 3), `errors.svg/png` |
//! | `fig-4-4` | Fig 4.4 | `data.csv` (+ wind), `plot.svg/png` (2 × 3, divergences marked), `errors.svg/png`, `wind.svg/png` |
//! | `fig-4-5` | Fig 4.5 | `data.csv` (ψ, ψ − ψ_r), `plot.svg/png` (2 × 1), `steady_error.csv/json` (per-slope error, fit e = c·slope) |
//! | `table-4-2` | Table 4.2 | `data.csv`, `thesis.csv`, `runs_<column>.csv`, `summary.json`, `table.svg/png` |
//!
//! # Choices
//!
//! - **Scenarios** are the shipped files, compiled in with `include_str!`: `ch4-fc-ideal.toml`
//!   (FC-ideal), `ch4-a.toml` (A; FC by overriding the controller), `ch4-b.toml` (B; its drag
//!   law is read from the file and reported in the notes), `ch4-b-quadratic.toml`
//!   (supplementary columns FC-Bq, HC-Bq of Table 4.2) and `ch4-c.toml` (C). For Fig 4.5,
//!   FC-ideal is FC on C with [`SensorConfig::IDEAL`](tiltlab_sim::closed_loop::SensorConfig::IDEAL)
//!   (100 Hz, no delay, no noise).
//! - **Representative runs** are run 0 of each campaign (seeded by the file's seed), the true
//!   state at every controller sample (100 Hz). For Fig 4.4, if FC's run 0 does not diverge,
//!   runs 1, 2, … (up to 50; 8 in quick mode) are scanned in order and the first diverging one
//!   is shown too.
//! - **Divergence** is the loop's envelope test (‖e_p‖ > 5 m, ‖v‖ > 20 m/s, ‖ω‖ > 20 rad/s,
//!   e_a > 90°): the curve stops at the last sample inside and a dashed vertical line marks the
//!   time. Panel y ranges fit the data up to 1 s before a divergence.
//! - **Steady yaw error** (Fig 4.5): mean of ψ − ψ_r over the last 5 s of each constant-rate
//!   segment (segment k spans `CH4_C_FIRST_RAMP_S + k·CH4_C_SEGMENT_S` plus one segment, its
//!   2 s rate corner at the start); fit e = c·slope through the origin, centred R².
//! - **Table 4.2**: 500 runs per column (100 for the supplementary pair), means over the
//!   non-diverged runs ("–" when all diverged), with the diverged count and divergence times.
//!   `u_n = ‖u‖` in Hz², and `u_rms = u_n/√n` (the per-rotor scale the thesis's ≈ 4011
//!   matches). Quick mode: 6 runs per column (4 for the pair) and 20 s runs.
//! - Pictures show at most about 1500 points per curve; the CSVs keep every sample. Angles are degrees (ZYX Euler, ψ unwrapped) in every data file.

use crate::figure::FigureSpec;

mod figures;
mod runs;
mod scenarios;
mod tables;
mod traces;

/// Registry entries of this module, in thesis order.
pub fn specs() -> Vec<FigureSpec> {
    vec![
        FigureSpec {
            id: "table-4-1",
            reproduces: "Table 4.1",
            title: "Simulation parameters: measurement-noise variances",
            tolerance: "exact (data): each variance equals the printed value",
            generate: tables::table_4_1,
        },
        FigureSpec {
            id: "fig-4-3",
            reproduces: "Fig 4.3",
            title: "Scenario A (no wind): pose of FC-ideal, FC and HC (representative run)",
            tolerance: "qualitative: FC-ideal has the smallest e_p; FC/HC mean e_p ratio in 0.5–2",
            generate: figures::fig_4_3,
        },
        FigureSpec {
            id: "fig-4-4",
            reproduces: "Fig 4.4",
            title: "Scenario B (wind): pose of FC and HC, FC's divergence",
            tolerance: "qualitative: FC diverges after the gust, HC stays bounded; divergence time reported next to the thesis's ≈ 42 s",
            generate: figures::fig_4_4,
        },
        FigureSpec {
            id: "fig-4-5",
            reproduces: "Fig 4.5",
            title: "Scenario C (yaw ramps): ψ and ψ − ψ_r of FC-ideal, FC and HC",
            tolerance: "qualitative: HC's steady yaw error ∝ slope (fit through 0, R² ≥ 0.95, monotone)",
            generate: figures::fig_4_5,
        },
        FigureSpec {
            id: "table-4-2",
            reproduces: "Table 4.2",
            title: "Controllers' performance indexes over 500 Monte-Carlo runs",
            tolerance: "qualitative shape: orderings, factor-2 and order-of-magnitude comparisons, divergence of FC-B",
            generate: tables::table_4_2,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ch5::test_support::*;

    fn run(id: &str) -> (tempfile::TempDir, crate::figure::FigureRun) {
        run_spec(specs(), id)
    }

    #[test]
    fn ids_are_unique_and_in_thesis_order() {
        let ids: Vec<&str> = specs().iter().map(|s| s.id).collect();
        assert_eq!(
            ids,
            ["table-4-1", "fig-4-3", "fig-4-4", "fig-4-5", "table-4-2"]
        );
    }

    #[test]
    fn table_4_1_equals_the_printed_values() {
        let (dir, rec) = run("table-4-1");
        let out = check_files(&rec);
        assert!(has(out, "table.png") && has(out, "table.svg"));
        assert!(out.checks.iter().all(|c| c.agrees == Some(true)));
        let (h, rows) = csv(&dir.path().join("table-4-1/data.csv"));
        assert_eq!(h, ["quantity", "unit", "x", "y", "z"]);
        assert_eq!(rows.len(), 4);
        for r in &rows {
            assert!(numbers(&r[2..]).iter().all(|v| v.is_finite() && *v > 0.0));
        }
        let j = json(&dir.path().join("table-4-1/data.json"));
        let sd = j["standard_deviations_si"]["p"]["sd"][0]
            .as_f64()
            .expect("number");
        assert!((sd - 4.099e-7f64.sqrt()).abs() < 1e-15, "{sd}");
    }

    #[test]
    fn fig_4_3_has_three_architectures() {
        let (dir, rec) = run("fig-4-3");
        let out = check_files(&rec);
        for f in ["data.csv", "plot.png", "plot.svg", "errors.png"] {
            assert!(has(out, f), "{f}");
        }
        let (h, rows) = csv(&dir.path().join("fig-4-3/data.csv"));
        assert_eq!(h.len(), 1 + 6 + 3 * 8, "{h:?}");
        assert_eq!(h[0], "t_s");
        assert!(h.contains(&"fc_ideal_x_m".to_string()) && h.contains(&"hc_e_a_deg".to_string()));
        assert_eq!(rows.len(), 6001);
        for r in rows.iter().step_by(97) {
            assert!(numbers(r).iter().all(|v| v.is_finite()), "{r:?}");
        }
        assert!(
            out.checks.iter().all(|c| c.agrees.is_some()),
            "{:?}",
            out.checks
        );
    }

    #[test]
    fn fig_4_4_marks_divergences() {
        let (dir, rec) = run("fig-4-4");
        let out = check_files(&rec);
        for f in ["data.csv", "plot.png", "errors.png", "wind.png", "wind.svg"] {
            assert!(has(out, f), "{f}");
        }
        let (h, rows) = csv(&dir.path().join("fig-4-4/data.csv"));
        let curves = (h.len() - 7) / 11;
        assert_eq!(h.len(), 7 + 11 * curves, "{h:?}");
        assert!(curves == 2 || curves == 3, "{curves}");
        assert_eq!(rows.len(), 6001);
        let hc_x = h.iter().position(|c| c == "hc_x_m").expect("hc column");
        for r in rows.iter().step_by(101) {
            let v = numbers(r);
            assert!(v[0].is_finite() && v[hc_x].is_finite(), "{r:?}");
        }
        assert!(out.facts.contains_key("first_diverging_fc_run"));
        assert!(out.facts.contains_key("drag_law"));
    }

    #[test]
    fn fig_4_5_fits_the_steady_error() {
        let (dir, rec) = run("fig-4-5");
        let out = check_files(&rec);
        for f in [
            "data.csv",
            "plot.png",
            "steady_error.csv",
            "steady_error.json",
        ] {
            assert!(has(out, f), "{f}");
        }
        let (h, rows) = csv(&dir.path().join("fig-4-5/data.csv"));
        assert_eq!(h.len(), 2 + 3 * 2, "{h:?}");
        assert_eq!(rows.len(), 6001);
        let (h, rows) = csv(&dir.path().join("fig-4-5/steady_error.csv"));
        assert_eq!(h.len(), 3 + 3, "{h:?}");
        assert_eq!(rows.len(), 3);
        for r in &rows {
            assert!(numbers(r).iter().all(|v| v.is_finite()), "{r:?}");
        }
        let j = json(&dir.path().join("fig-4-5/steady_error.json"));
        let fits = j["fits"].as_object().expect("fits");
        assert_eq!(fits.len(), 3);
        assert!(fits["HC"]["c_s"].as_f64().is_some_and(f64::is_finite));
    }

    #[test]
    fn table_4_2_has_every_cell() {
        let (dir, rec) = run("table-4-2");
        let out = check_files(&rec);
        for f in [
            "data.csv",
            "thesis.csv",
            "summary.json",
            "table.png",
            "runs_hc-b.csv",
        ] {
            assert!(has(out, f), "{f}");
        }
        let d = dir.path().join("table-4-2");
        let (h, rows) = csv(&d.join("data.csv"));
        assert_eq!(
            h,
            [
                "index", "FC-ideal", "FC-A", "HC-A", "FC-B", "HC-B", "FC-Bq", "HC-Bq"
            ]
        );
        assert_eq!(rows.len(), 10);
        for r in &rows {
            assert_eq!(r.len(), 8, "{r:?}");
        }
        // A-scenario means are numbers (no run diverges in 20 s without wind).
        for r in &rows[..5] {
            assert!(numbers(&r[1..4]).iter().all(|v| v.is_finite()), "{r:?}");
        }
        assert_eq!(rows[5][1], "6");
        let (th, trows) = csv(&d.join("thesis.csv"));
        assert_eq!(th.len(), 6);
        assert_eq!(trows.len(), 4);
        assert_eq!(trows[0][1], "0.010");
        assert_eq!(trows[3][4], "–");
        for (name, n) in [("fc-ideal", 6), ("hc-b", 6), ("fc-bq", 4)] {
            let text = std::fs::read_to_string(d.join(format!("runs_{name}.csv"))).expect("runs");
            assert_eq!(text.lines().count(), n + 1, "{name}");
        }
        let s = json(&d.join("summary.json"));
        assert_eq!(s["columns"].as_array().map(Vec::len), Some(7));
        assert!(out.checks.len() >= 7, "{:?}", out.checks);
    }
}
