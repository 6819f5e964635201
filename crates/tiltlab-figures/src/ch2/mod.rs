//! Generators of thesis Chapter 2 (the α-tilted star hexarotor, Table 2.1 platform, β = 0).
//!
//! | id | thesis | writes |
//! |---|---|---|
//! | `table-2-1` | Table 2.1 | `data.csv` (parameters), `data.json` (derived: c_f ū, mg, case boundaries), `table.svg/png` |
//! | `fig-2-2` | Fig 2.2 | `data.csv` (V_FB(α), both routes), `features.json`, `plot` (a), `polytope_b`/`polytope_c` (b, c) + `.obj` |
//! | `fig-2-3` | Fig 2.3 | `data.csv` (A_FBh(α)), `features.json`, `plot` |
//! | `fig-2-4` | Fig 2.4 | `data.csv` (section vertices), `radii.json`, `case_a`/`case_b`/`case_c` |
//! | `fig-2-5` | Fig 2.5 | `data.csv` (r_i, r_o), `features.json`, `plot` |
//! | `fig-2-6` | Fig 2.6 | `data.json` (V_FB, V_FBh per case), `polytope_{a,b,c}` + `extra_hovering_{a,b,c}.obj`, `frame_{a,b,c}` |
//! | `fig-2-7` | Fig 2.7 | `data.json` (pyramid terms of §2.6), `polytope`, `pyramids`, `extra_hovering.obj` |
//! | `fig-2-8` | Fig 2.8 | `data.csv` (V_FBh(α)), `features.json`, `plot` |
//! | `table-2-2` | Table 2.2 | `data.csv` (formulas, values, general route), `table.svg/png` |
//! | `table-2-3` | Table 2.3 | `data.csv`, `thesis.csv`, `table.svg/png` |
//!
//! Every curve is computed twice: by the closed forms of [`tiltlab_polytope::closed_form`]
//! ((2.7), (2.11), Table 2.2's radii rules, (2.12)) and by the general polytope route (the
//! zero-moment polytope of [`zero_moment_polytope`](tiltlab_polytope::zero_moment_polytope), its hover-plane section and its half-space
//! clip — the same functions [`tiltlab_polytope::analyze`] uses; `analyze` itself also evaluates
//! the Chapter 3 dome and tilt metrics, so the α sweeps call its parts and Table 2.3 calls it
//! whole). α is sampled every 0.1° on Γ_α = [0°, 90°) (quick mode: every 1°).
//!
//! # Choices
//!
//! * Representative angles (Fig 2.4, Fig 2.6, Table 2.2): α = 10° (case A), 35° (case B),
//!   65° (case C), each checked with `hover_case`; case A is narrow (α ≤ 11.12°) and F_B is a
//!   needle there at equal axis scales, so its angle is taken near the end of the case; the case boundaries of the Table 2.1 platform with g = 9.81 m/s² are
//!   11.12°, 60.62° and 70.91°. Fig 2.7 uses the thesis's α = 25° (case B).
//! * Gravity: g = 9.81 m/s² everywhere (the thesis's), except Table 2.3's extra `V_FBh_g0`
//!   column (g₀ = 9.80665 m/s², docs/decisions.md).
//! * Located features: maxima by golden-section search on the closed form (tolerance 1e-9°),
//!   equal-volume angles by sign-change scanning plus bisection; the general route is evaluated
//!   at the located angle for comparison.
//! * In case D the hover section is empty: the data files carry `r_i = r_o = 0` there (the
//!   general route's convention; the closed form's radii are undefined).
//!
//! # Thesis discrepancies found
//!
//! See the module docs of [`tiltlab_polytope::closed_form`] (Table 2.2's printed vertex order of
//! case B is not cyclic; Table 2.3's V_FBh row matches g₀, its A_FBh cell at 60.5° is one unit
//! off) and the notes each generator writes into the manifest.

mod curves;
mod family;
mod scenes;
mod sections;
mod tables;

use crate::figure::FigureSpec;

/// Registry entries of this module, in thesis order.
pub fn specs() -> Vec<FigureSpec> {
    vec![
        FigureSpec {
            id: "table-2-1",
            reproduces: "Table 2.1",
            title: "Parameters of the STH platform case study",
            tolerance: "exact (parameters as printed)",
            generate: tables::table_2_1,
        },
        FigureSpec {
            id: "fig-2-2",
            reproduces: "Fig 2.2",
            title: "Zero-moment control force volume V_FB(α) and two polytopes of equal volume",
            tolerance: "equal-volume angles to the printed 0.1°; maximum 'near 55°' (±0.5°)",
            generate: curves::fig_2_2,
        },
        FigureSpec {
            id: "fig-2-3",
            reproduces: "Fig 2.3",
            title: "Hover-section area A_FBh(α) with cases A–D",
            tolerance: "qualitative (no printed numbers); closed form = general route to 1e-9",
            generate: curves::fig_2_3,
        },
        FigureSpec {
            id: "fig-2-4",
            reproduces: "Fig 2.4",
            title: "Hover sections conv(F_B^h) with inner and outer circles, cases A–C",
            tolerance: "qualitative (shapes); Table 2.2 vertices = general route to 1e-9",
            generate: sections::fig_2_4,
        },
        FigureSpec {
            id: "fig-2-5",
            reproduces: "Fig 2.5",
            title: "Inner and outer radii r_i(α), r_o(α) with cases A–D",
            tolerance: "qualitative (location of the maxima); closed form = general route",
            generate: curves::fig_2_5,
        },
        FigureSpec {
            id: "fig-2-6",
            reproduces: "Fig 2.6",
            title: "Extra-hovering control force space for cases A, B, C and the UAV frame",
            tolerance: "qualitative (pictures); (2.12) = clip volume to 1e-9",
            generate: scenes::fig_2_6,
        },
        FigureSpec {
            id: "fig-2-7",
            reproduces: "Fig 2.7",
            title: "Case B extra-hovering polytope at α = 25° and its pyramid decomposition",
            tolerance: "(2.12) = clip volume = explicit pyramids to 1e-9",
            generate: scenes::fig_2_7,
        },
        FigureSpec {
            id: "fig-2-8",
            reproduces: "Fig 2.8",
            title: "Extra-hovering control force volume V_FBh(α) with cases A–D",
            tolerance: "maximum at the printed 42° (±0.5°)",
            generate: curves::fig_2_8,
        },
        FigureSpec {
            id: "table-2-2",
            reproduces: "Table 2.2",
            title: "Vertices of conv(F_B^h) in cases A–C",
            tolerance: "formulas = H ũ = general route to 1e-9 relative",
            generate: tables::table_2_2,
        },
        FigureSpec {
            id: "table-2-3",
            reproduces: "Table 2.3",
            title: "Proposed metrics for different values of α (case B)",
            tolerance: "half a unit of the printed last digit",
            generate: tables::table_2_3,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::family::*;
    use super::*;
    use crate::figure::run_one;
    use serde_json::Value;
    use tiltlab_polytope::Method;
    use tiltlab_polytope::closed_form;

    #[test]
    fn every_spec_runs_in_quick_mode() {
        let dir = tempfile::tempdir().expect("tempdir");
        let t0 = std::time::Instant::now();
        for spec in specs() {
            let rec = run_one(&spec, dir.path(), true, &|_| {});
            let out = match rec.result {
                Ok(o) => o,
                Err(e) => panic!("{}: {e}", spec.id),
            };
            assert!(!out.files.is_empty(), "{} wrote nothing", spec.id);
            for f in &out.files {
                let meta = std::fs::metadata(f).unwrap_or_else(|e| panic!("{f:?}: {e}"));
                assert!(meta.len() > 0, "{f:?} is empty");
            }
            assert!(!out.notes.is_empty(), "{} has no notes", spec.id);
            eprintln!("{}: {:.2} s", spec.id, rec.seconds);
        }
        eprintln!("all ch2 specs (quick): {:.2} s", t0.elapsed().as_secs_f64());

        let csv = std::fs::read_to_string(dir.path().join("table-2-3/data.csv")).expect("csv");
        let mut lines = csv.lines();
        assert_eq!(
            lines.next(),
            Some("alpha_deg,V_FB,A_FBh,r_i,r_o,V_FBh,V_FBh_g0")
        );
        assert_eq!(lines.filter(|l| !l.is_empty()).count(), 5);

        let features: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("fig-2-2/features.json")).expect("json"),
        )
        .expect("valid json");
        let max = features["maximum"]["alpha_deg"].as_f64().expect("number");
        let exact = 2f64.sqrt().atan().to_degrees();
        assert!((max - exact).abs() < 0.1, "{max} vs {exact}");
    }

    #[test]
    fn ids_are_unique_and_in_thesis_order() {
        let ids: Vec<&str> = specs().iter().map(|s| s.id).collect();
        assert_eq!(
            ids,
            [
                "table-2-1",
                "fig-2-2",
                "fig-2-3",
                "fig-2-4",
                "fig-2-5",
                "fig-2-6",
                "fig-2-7",
                "fig-2-8",
                "table-2-2",
                "table-2-3"
            ]
        );
    }

    #[test]
    fn representative_angles_are_in_their_cases() {
        for (case, a) in REPRESENTATIVE {
            let p = hex(a, G).expect("valid");
            assert_eq!(closed_form::hover_case(&p), case, "{a}°");
        }
    }

    #[test]
    fn general_route_matches_analyze() {
        for (_, a) in REPRESENTATIVE {
            let g = general(a, G).expect("general").metrics;
            let an = tiltlab_polytope::analyze(&platform(a, G).expect("platform"), Method::Exact)
                .expect("analyze");
            let pairs = [
                (g.v_fb, an.v_fb),
                (g.a_fbh, an.a_fbh),
                (g.r_i, an.r_i),
                (g.r_o, an.r_o),
                (g.v_fbh, an.v_fbh),
            ];
            assert!(worst_rel(pairs.into_iter(), 1e-300) < 1e-12, "{a}");
        }
    }

    #[test]
    fn closed_form_and_general_route_agree_on_a_coarse_grid() {
        for a in [0.0, 5.0, 11.0, 25.0, 42.0, 60.5, 61.0, 70.0, 75.0] {
            let c = Metrics::closed(&hex(a, G).expect("valid"));
            let g = general(a, G).expect("general").metrics;
            let pairs = [
                (c.v_fb, g.v_fb),
                (c.a_fbh, g.a_fbh),
                (c.r_i, g.r_i),
                (c.r_o, g.r_o),
                (c.v_fbh, g.v_fbh),
            ];
            assert!(
                worst_rel(pairs.into_iter(), 1e-6) < 1e-9,
                "{a}: {c:?} {g:?}"
            );
        }
    }
}
