//! Generators of Chapter 3 (the α–β star-shaped tilted hexarotor, Figs 3.2–3.8) and Appendix A
//! (the octarotor, Fig A.1).
//!
//! | id | thesis | data | picture |
//! |---|---|---|---|
//! | `fig-3-2` | Fig 3.2 | V_F(α, β), peaks, β = 0 row vs Fig 2.2a | heatmap, surface, β = 0 curves |
//! | `fig-3-3` | Fig 3.3 | theory vs clamped-body volumes | two overlaid polytopes |
//! | `fig-3-4` | Fig 3.4 | V_F on the first quadrant, an iso-contour, three F_B | heatmap, three polytopes |
//! | `fig-3-5` | Fig 3.5 | V_FB(α, β), hover margin | heatmap with the hover boundary |
//! | `fig-3-6` | Fig 3.6 | V_FBh(α, β), hover margin | heatmap with the hover boundary |
//! | `fig-3-7` | Fig 3.7 | dome volumes (exact and quadrature), OBJ | F_B with the dome |
//! | `fig-3-8` | Fig 3.8 | max hover tilt, both definitions, β profiles | two heatmaps, two profiles |
//! | `fig-a-1` | Fig A.1 | octarotor V_F(α, β), peaks, one F𝒰 | heatmap, surface, polytope |
//!
//! Angles are degrees in every data file (`_deg` columns) and radians in the library calls.
//! Platform: Table 2.1 (m = 3.5 kg, ℓ = 0.385 m, c_f = 1.5e−3, c_τ = 4.59e−5, ū = 108², g = 9.81).

use crate::figure::FigureSpec;

mod fields;
mod peaks;
mod pictures;
mod tilt;
mod unconstrained;
mod validation;
mod zero_moment;

/// Registry entries of this module, in thesis order.
pub fn specs() -> Vec<FigureSpec> {
    vec![
        FigureSpec {
            id: "fig-3-2",
            reproduces: "Fig 3.2",
            title: "V_F(α, β) of the α–β hexarotor, with its six peaks",
            tolerance: "peak count exactly 6; β = 0 row vs Fig 2.2a's V_FB to 1e−9 relative",
            generate: unconstrained::fig_3_2,
        },
        FigureSpec {
            id: "fig-3-3",
            reproduces: "Fig 3.3",
            title: "Validation: theoretical vs clamped-body polytopes at α = 20°, β = 10°",
            tolerance: "relative volume difference < 1e−3 (a) and ≲ 1e−2 (b) as printed; ours is round-off",
            generate: validation::fig_3_3,
        },
        FigureSpec {
            id: "fig-3-4",
            reproduces: "Fig 3.4",
            title: "V_F on the first quadrant, equal-V_F configurations and their zero-moment polytopes",
            tolerance: "qualitative (the thesis prints no numbers)",
            generate: zero_moment::fig_3_4,
        },
        FigureSpec {
            id: "fig-3-5",
            reproduces: "Fig 3.5",
            title: "V_FB(α, β) with the hover-infeasible boundary",
            tolerance: "max over β at β = 0 in every α column (1e−9 relative); optimum α ∈ [40°, 70°]",
            generate: zero_moment::fig_3_5,
        },
        FigureSpec {
            id: "fig-3-6",
            reproduces: "Fig 3.6",
            title: "V_FBh(α, β): zero-moment volume above the hover plane",
            tolerance: "half-volume β at the optimum α within ±5° of the thesis's ≈ 20°",
            generate: zero_moment::fig_3_6,
        },
        FigureSpec {
            id: "fig-3-7",
            reproduces: "Fig 3.7",
            title: "Zero-moment polytope with the spherical hover constraint (dome), α = 34.4°, β = 10°",
            tolerance: "exact dome volume vs direct radial quadrature to 1e−2 relative",
            generate: tilt::fig_3_7,
        },
        FigureSpec {
            id: "fig-3-8",
            reproduces: "Fig 3.8",
            title: "Maximum hover tilt over (α, β), best-azimuth and every-azimuth definitions",
            tolerance: "qualitative claims on the β dependence, tested on both definitions",
            generate: tilt::fig_3_8,
        },
        FigureSpec {
            id: "fig-a-1",
            reproduces: "Fig A.1",
            title: "Octarotor: V_F(α, β) with its eight peaks and an unconstrained polytope",
            tolerance: "peak count exactly 8 (= number of rotors)",
            generate: unconstrained::fig_a_1,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figure::run_one;

    fn run(id: &str) -> (tempfile::TempDir, crate::figure::FigureRun) {
        let dir = tempfile::tempdir().expect("tempdir");
        let spec = specs()
            .into_iter()
            .find(|s| s.id == id)
            .expect("spec exists");
        let rec = run_one(&spec, dir.path(), true, &|_| {});
        (dir, rec)
    }

    fn check_files(rec: &crate::figure::FigureRun) -> &crate::figure::Output {
        let out = match &rec.result {
            Ok(o) => o,
            Err(e) => panic!("{} failed: {e}", rec.id),
        };
        assert!(!out.files.is_empty(), "{}: no files", rec.id);
        for f in &out.files {
            let len = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
            assert!(len > 0, "{}: {} missing or empty", rec.id, f.display());
        }
        assert!(
            out.files
                .iter()
                .any(|f| f.extension().is_some_and(|e| e == "png"))
        );
        assert!(!out.notes.is_empty(), "{}: no notes", rec.id);
        out
    }

    fn json_of(dir: &std::path::Path, id: &str, name: &str) -> serde_json::Value {
        let s = std::fs::read_to_string(dir.join(id).join(name)).expect("json file");
        serde_json::from_str(&s).expect("valid json")
    }

    #[test]
    fn ids_are_unique_and_in_thesis_order() {
        let ids: Vec<&str> = specs().iter().map(|s| s.id).collect();
        assert_eq!(
            ids,
            [
                "fig-3-2", "fig-3-3", "fig-3-4", "fig-3-5", "fig-3-6", "fig-3-7", "fig-3-8",
                "fig-a-1"
            ]
        );
    }

    #[test]
    fn fig_3_2_has_six_peaks() {
        let (dir, rec) = run("fig-3-2");
        let out = check_files(&rec);
        let pj = json_of(dir.path(), "fig-3-2", "peaks.json");
        assert_eq!(pj["count"], 6, "{pj}");
        assert!(
            out.checks.iter().all(|c| c.agrees == Some(true)),
            "{:?}",
            out.checks
        );
    }

    #[test]
    fn fig_a_1_has_eight_peaks() {
        let (dir, rec) = run("fig-a-1");
        check_files(&rec);
        let pj = json_of(dir.path(), "fig-a-1", "peaks.json");
        assert_eq!(pj["count"], 8, "{pj}");
    }

    #[test]
    fn fig_3_3_clamped_body_reproduces_the_polytopes() {
        let (dir, rec) = run("fig-3-3");
        check_files(&rec);
        let d = json_of(dir.path(), "fig-3-3", "data.json");
        for k in ["a_unconstrained", "b_zero_moment"] {
            let r = d[k]["relative_difference"].as_f64().expect("number");
            assert!(r < 1e-9, "{k}: {r}");
        }
        let t = d["b_zero_moment"]["max_measured_moment_relative"]
            .as_f64()
            .expect("number");
        assert!(t < 1e-9, "{t}");
    }

    #[test]
    fn fig_3_4_runs() {
        let (dir, rec) = run("fig-3-4");
        check_files(&rec);
        let d = json_of(dir.path(), "fig-3-4", "data.json");
        let cfg = d["configurations"].as_array().expect("array");
        assert_eq!(cfg.len(), 3);
        let level = d["level_V_F_N3"].as_f64().expect("number");
        for c in cfg {
            let v = c["V_F_N3"].as_f64().expect("number");
            assert!((v - level).abs() < 1e-6 * level, "{c}");
        }
    }

    #[test]
    fn fig_3_5_runs() {
        let (_dir, rec) = run("fig-3-5");
        check_files(&rec);
    }

    #[test]
    fn fig_3_6_runs() {
        let (_dir, rec) = run("fig-3-6");
        check_files(&rec);
    }

    #[test]
    fn fig_3_7_runs() {
        let (dir, rec) = run("fig-3-7");
        check_files(&rec);
        let d = json_of(dir.path(), "fig-3-7", "data.json");
        let v = d["V_FB_N3"].as_f64().expect("number");
        let ball = d["V_FB_cap_ball_N3"].as_f64().expect("number");
        let dome = d["V_dome_N3"].as_f64().expect("number");
        assert!((v - ball - dome).abs() < 1e-9 * v);
    }

    #[test]
    fn fig_3_8_runs() {
        let (_dir, rec) = run("fig-3-8");
        check_files(&rec);
    }

    #[test]
    fn library_is_continuous_where_its_hull_once_failed() {
        // Regression: tiltlab_polytope::evaluate returned HullFailed at (175.5°, −5°) (and near
        // α ≈ 85.5°); the value must now exist and sit between its neighbours'.
        use tiltlab_polytope::metrics::{Metric, evaluate};
        for (a, b) in [(175.5, -5.0), (85.5, -1.0)] {
            let at = |a: f64| {
                let p = fields::star(6, a, b).expect("platform");
                evaluate(&p, tiltlab_polytope::Method::Exact, &[Metric::VFB]).expect("value")[0]
            };
            let (lo, mid, hi) = (at(a - 0.5), at(a), at(a + 0.5));
            let (l, h) = (lo.min(hi), lo.max(hi));
            assert!(
                mid >= 0.9 * l && mid <= 1.1 * h,
                "({a}, {b}): {lo} {mid} {hi}"
            );
        }
    }

    #[test]
    fn nelder_mead_finds_a_smooth_maximum() {
        let r = tiltlab_polytope::search::nelder_mead_max(
            |x| -((x[0] - 1.5).powi(2) + 3.0 * (x[1] + 0.25).powi(2)),
            [0.0, 0.0],
            0.5,
            1e-10,
        );
        assert!(
            (r.x[0] - 1.5).abs() < 1e-8 && (r.x[1] + 0.25).abs() < 1e-8,
            "{r:?}"
        );
    }
}
