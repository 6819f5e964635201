//! The tables of Chapter 2: the platform parameters (Table 2.1), the hover-section vertices
//! (Table 2.2) and the metrics at five angles (Table 2.3).

use serde_json::json;
use tiltlab_model::presets;
use tiltlab_polytope::closed_form::{self, HoverCase};
use tiltlab_polytope::{Method, analyze};

use super::family::{
    G, Metrics, REPRESENTATIVE, boundaries_deg, case_letter, grid_argmax_half_degree, hex,
    platform, worst_rel,
};
use super::sections::{evaluate, table_2_2 as formulas};
use crate::FigureError;
use crate::figure::rounds_to;
use crate::figure::{Check, Context, Output, fmt_f64};
use tiltlab_plot::{TablePicture, table_picture};

/// Table 2.1: the platform parameters, and derived quantities in `data.json`.
pub(super) fn table_2_1(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let params: [(&str, &str, &str, f64, &str, f64); 5] = [
        ("m", "mass", "kg", presets::TABLE_2_1_MASS, "3.500", 3.5),
        (
            "ℓ",
            "arm length",
            "m",
            presets::TABLE_2_1_ARM,
            "0.385",
            0.385,
        ),
        (
            "c_f",
            "thrust coefficient",
            "N/Hz²",
            presets::TABLE_2_1_CF,
            "1.500e-03",
            1.5e-3,
        ),
        (
            "c_τ",
            "drag-torque coefficient",
            "N·m/Hz²",
            presets::TABLE_2_1_CTAU,
            "4.590e-05",
            4.59e-5,
        ),
        (
            "ū",
            "input bound (ω_max²)",
            "Hz²",
            presets::TABLE_2_1_UMAX,
            "108^2",
            108.0 * 108.0,
        ),
    ];
    let rows: Vec<Vec<String>> = params
        .iter()
        .map(|(sym, q, unit, v, printed, _)| {
            vec![
                (*sym).to_string(),
                (*q).to_string(),
                (*unit).to_string(),
                fmt_f64(*v),
                (*printed).to_string(),
            ]
        })
        .collect();
    out.csv_cells(
        &ctx.dir,
        "data.csv",
        &["symbol", "quantity", "unit", "value", "printed"],
        &rows,
    )?;
    for (sym, _, unit, v, printed, exact) in &params {
        out.check(Check::rule(
            format!("{sym} [{unit}] (preset vs Table 2.1)"),
            *printed,
            fmt_f64(*v),
            worst_rel(std::iter::once((*v, *exact)), 1e-300) < 1e-15,
        ));
    }
    // The closed-form module carries its own copy of the constants: they must agree.
    let hp = hex(0.0, G)?;
    let same = worst_rel(
        [
            (hp.c_f, presets::TABLE_2_1_CF),
            (hp.u_max, presets::TABLE_2_1_UMAX),
            (hp.weight, presets::TABLE_2_1_MASS * G),
        ]
        .into_iter(),
        1e-300,
    ) < 1e-15;
    out.check(Check::rule(
        "closed_form::HexParams::table_2_1 uses the same c_f, ū, m as the model preset",
        "Table 2.1",
        if same { "identical" } else { "different" },
        same,
    ));

    let k = presets::TABLE_2_1_CF * presets::TABLE_2_1_UMAX;
    let w = presets::TABLE_2_1_MASS * G;
    let w0 = presets::TABLE_2_1_MASS * presets::G_STANDARD;
    let b = boundaries_deg(G);
    let b0 = boundaries_deg(presets::G_STANDARD);
    let derived = json!({
        "c_f_u_max_N": k,
        "max_total_thrust_6_c_f_u_max_N": 6.0 * k,
        "mg_N": w,
        "g": G,
        "mg_g0_N": w0,
        "g0": presets::G_STANDARD,
        "thrust_to_weight_at_alpha_0": 6.0 * k / w,
        "r_equals_c_f_over_c_tau_times_l_m": presets::TABLE_2_1_CF / presets::TABLE_2_1_CTAU
            * presets::TABLE_2_1_ARM,
        "case_boundaries_deg": {
            "A_B": b[0], "B_C": b[1], "C_D": b[2],
            "formula": "α = acos(mg / (n c_f ū)), n = 2, 4, 6",
        },
        "case_boundaries_g0_deg": { "A_B": b0[0], "B_C": b0[1], "C_D": b0[2] },
    });
    out.json(&ctx.dir, "data.json", &derived)?;
    out.facts.insert("c_f_u_max_N".into(), json!(k));
    out.facts.insert("mg_N".into(), json!(w));
    out.facts.insert("case_boundaries_deg".into(), json!(b));

    let table = TablePicture {
        title: "Table 2.1: parameters of the STH platform case study".into(),
        header: vec![
            "m [kg]".into(),
            "ℓ [m]".into(),
            "c_f [N/Hz²]".into(),
            "c_τ [Nm/Hz²]".into(),
            "ū [Hz²]".into(),
        ],
        rows: vec![vec![
            "3.500".into(),
            "0.385".into(),
            "1.500e-03".into(),
            "4.590e-05".into(),
            "108² = 11664".into(),
        ]],
        notes: vec![
            format!(
                "Derived: c_f ū = {k:.3} N; mg = {w:.3} N (g = 9.81), {w0:.5} N (g₀ = 9.80665)."
            ),
            format!(
                "Case boundaries α = acos(mg/(n c_f ū)), n = 2, 4, 6: A→B {:.2}°, B→C {:.2}°, \
                 C→D {:.2}° (g = 9.81).",
                b[0], b[1], b[2]
            ),
        ],
    };
    out.picture(table_picture(&ctx.dir.join("table"), &table))?;
    out.note(
        "Values from tiltlab_model::presets (TABLE_2_1_*), identical to the printed table; \
         ū = 108² Hz² = 11664 Hz². data.json holds the derived quantities: c_f ū, mg with g = \
         9.81 and g₀ = 9.80665, thrust-to-weight ratio at α = 0, r = (c_f/c_τ) ℓ of (2.2b) and \
         the case boundary angles of §2.5.",
    );
    Ok(())
}

/// Table 2.2: the symbolic vertex formulas, their values at the representative angles, H ũ and
/// the general route's vertex.
pub(super) fn table_2_2(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let mut csv = Vec::new();
    let mut pic_rows = Vec::new();
    for (case, a) in REPRESENTATIVE {
        let ev = evaluate(a)?;
        let letter = case_letter(case);
        let rows = formulas(case);
        // Printed order in the CSV and picture; the cyclic index says where each vertex sits.
        for r in &rows {
            let Some(v) = ev.vertices.iter().find(|v| v.j == r.j) else {
                continue;
            };
            csv.push(vec![
                letter.to_string(),
                fmt_f64(a),
                format!("P{}", r.j),
                v.cyclic_index.to_string(),
                r.u_text.join("; "),
                r.fx_text.to_string(),
                r.fy_text.to_string(),
                fmt_f64(v.u[0]),
                fmt_f64(v.u[1]),
                fmt_f64(v.u[2]),
                fmt_f64(v.f[0]),
                fmt_f64(v.f[1]),
                fmt_f64(v.h_u[0]),
                fmt_f64(v.h_u[1]),
                fmt_f64(v.h_u[2]),
                fmt_f64(v.general[0]),
                fmt_f64(v.general[1]),
            ]);
            pic_rows.push(vec![
                if r.j == 1 {
                    format!("{letter} ({a}°)")
                } else {
                    String::new()
                },
                format!("P{} ({})", r.j, v.cyclic_index),
                r.u_text.join(", "),
                r.fx_text.to_string(),
                r.fy_text.to_string(),
                fmt3(v.f[0]),
                fmt3(v.f[1]),
                format!("({}, {})", fmt3(v.general[0]), fmt3(v.general[1])),
            ]);
        }
        let tol = 1e-9 * ev.general_radii.1.max(1.0);
        out.check(Check::rule(
            format!(
                "case {letter} (α = {a}°): Table 2.2 f_x, f_y = H_α ũ_B (f_z = mg) = closed_form \
                 = general route vertices"
            ),
            "Table 2.2",
            format!("worst distance {:.1e} N", ev.worst_gap),
            ev.worst_gap <= tol,
        ));
        out.check(Check::rule(
            format!("case {letter}: number of vertices n_{letter}"),
            format!("{}", case.vertex_count()),
            format!("{} (general route)", ev.general_polygon.len()),
            ev.general_polygon.len() == case.vertex_count(),
        ));
        if case == HoverCase::B {
            // (2.10) in the printed order vs the cyclic one.
            let printed: Vec<[f64; 2]> = (1..=6)
                .filter_map(|j| ev.vertices.iter().find(|v| v.j == j).map(|v| v.f))
                .collect();
            let cyclic: Vec<[f64; 2]> = ev.vertices.iter().map(|v| v.f).collect();
            let a_printed = closed_form::shoelace_area(&printed);
            let a_cyclic = closed_form::shoelace_area(&cyclic);
            out.note(format!(
                "Discrepancy (presentation): the shoelace formula (2.10) needs the vertices in \
                 cyclic order, but Table 2.2 prints case B as P1…P6, which is not a cycle of \
                 the hexagon (P2 and P3 are not adjacent). At α = {a}° the printed order gives a \
                 self-intersecting polygon of 'area' {a_printed:.2} N² instead of \
                 {a_cyclic:.2} N² = (2.11) = {:.2} N². The counter-clockwise cycle is P1, P5, \
                 P6, P3, P4, P2 (cyclic_index column).",
                closed_form::hover_area(&ev.params)
            ));
            out.facts
                .insert("case_B_shoelace_printed_order_N2".into(), json!(a_printed));
            out.facts
                .insert("case_B_shoelace_cyclic_N2".into(), json!(a_cyclic));
        }
    }
    out.csv_cells(
        &ctx.dir,
        "data.csv",
        &[
            "case",
            "alpha_deg",
            "vertex",
            "cyclic_index",
            "inputs_formula",
            "fx_formula",
            "fy_formula",
            "u_B1",
            "u_B2",
            "u_B3",
            "fx",
            "fy",
            "fx_H_u",
            "fy_H_u",
            "fz_H_u",
            "fx_general",
            "fy_general",
        ],
        &csv,
    )?;
    let table = TablePicture {
        title: "Table 2.2: vertices of conv(F_B^h), cases A–C (values at the representative α)"
            .into(),
        header: vec![
            "case (α)".into(),
            "vertex (cyclic #)".into(),
            "inputs ũ_B".into(),
            "f_x".into(),
            "f_y".into(),
            "f_x [N]".into(),
            "f_y [N]".into(),
            "general route (f_x, f_y) [N]".into(),
        ],
        rows: pic_rows,
        notes: vec![
            "Formulas as printed (t_α = tan α); values with g = 9.81 m/s². 'cyclic #' = position \
             in the counter-clockwise cycle (the printed order of case B is not cyclic)."
                .into(),
            "General route: nearest vertex of the section F_B ∩ {f_z = mg} of the zero-moment \
             polytope built by vertex enumeration."
                .into(),
        ],
    };
    out.picture(table_picture(&ctx.dir.join("table"), &table))?;
    out.note(
        "Each row's input assignment ũ_B (Hz²) is multiplied by H_α (2.4): the result equals \
         the printed f_x, f_y with f_z = mg, and the vertex of the general route's section. \
         The min/max tags are copied from the thesis.",
    );
    out.note(format!(
        "{} (as in Fig 2.4).",
        super::family::representative_text()
    ));
    Ok(())
}

/// Three decimals, without a negative zero.
fn fmt3(v: f64) -> String {
    let v = if v.abs() < 5e-4 { 0.0 } else { v };
    format!("{v:.3}")
}

/// One column of Table 2.3 (general route).
struct Row23 {
    alpha_deg: f64,
    /// Metrics with g = 9.81.
    m: Metrics,
    /// V_FBh with g₀ (N³).
    v_fbh_g0: f64,
    /// Hover case letter.
    case: &'static str,
}

/// Table 2.3's columns (deg).
const ALPHAS: [f64; 5] = [42.0, 49.5, 54.5, 55.0, 60.5];

/// Table 2.3 as printed: V_FB, A_FBh, r_o, r_i, V_FBh rows.
const PRINTED_V_FB: [f64; 5] = [37039.0, 41802.0, 42843.0, 42843.0, 41523.0];
const PRINTED_A_FBH: [f64; 5] = [1022.0, 1379.0, 1505.0, 1506.0, 1222.0];
const PRINTED_R_O: [f64; 5] = [20.71, 23.05, 25.26, 25.55, 30.34];
const PRINTED_R_I: [f64; 5] = [15.46, 19.81, 18.66, 18.48, 15.34];
const PRINTED_V_FBH: [f64; 5] = [23450.0, 20577.0, 15441.0, 14802.0, 7089.0];

/// Table 2.3: the five metrics at the five angles (general route via `analyze`), with g = 9.81
/// and the V_FBh column also with g₀.
pub(super) fn table_2_3(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let g0 = presets::G_STANDARD;
    let mut ours = Vec::new();
    let mut closed_gap: f64 = 0.0;
    for &a in &ALPHAS {
        (ctx.progress)(&format!("analyze at α = {a}°"));
        let an = analyze(&platform(a, G)?, Method::Exact)?;
        let an0 = analyze(&platform(a, g0)?, Method::Exact)?;
        let c = Metrics::closed(&hex(a, G)?);
        let c0 = closed_form::v_fbh(&hex(a, g0)?);
        closed_gap = closed_gap.max(worst_rel(
            [
                (an.v_fb, c.v_fb),
                (an.a_fbh, c.a_fbh),
                (an.r_i, c.r_i),
                (an.r_o, c.r_o),
                (an.v_fbh, c.v_fbh),
                (an0.v_fbh, c0),
            ]
            .into_iter(),
            1e-6,
        ));
        let case = an.hover_case.map_or("?", case_letter);
        ours.push(Row23 {
            alpha_deg: a,
            m: Metrics {
                v_fb: an.v_fb,
                a_fbh: an.a_fbh,
                r_i: an.r_i,
                r_o: an.r_o,
                v_fbh: an.v_fbh,
            },
            v_fbh_g0: an0.v_fbh,
            case,
        });
    }
    let data: Vec<Vec<f64>> = ours
        .iter()
        .map(|r| {
            vec![
                r.alpha_deg,
                r.m.v_fb,
                r.m.a_fbh,
                r.m.r_i,
                r.m.r_o,
                r.m.v_fbh,
                r.v_fbh_g0,
            ]
        })
        .collect();
    out.csv(
        &ctx.dir,
        "data.csv",
        &[
            "alpha_deg",
            "V_FB",
            "A_FBh",
            "r_i",
            "r_o",
            "V_FBh",
            "V_FBh_g0",
        ],
        &data,
    )?;
    let printed: Vec<Vec<f64>> = (0..5)
        .map(|j| {
            vec![
                ALPHAS[j],
                PRINTED_V_FB[j],
                PRINTED_A_FBH[j],
                PRINTED_R_I[j],
                PRINTED_R_O[j],
                PRINTED_V_FBH[j],
            ]
        })
        .collect();
    out.csv(
        &ctx.dir,
        "thesis.csv",
        &["alpha_deg", "V_FB", "A_FBh", "r_i", "r_o", "V_FBh"],
        &printed,
    )?;

    // Per-cell checks, thesis row order.
    struct RowSpec {
        name: &'static str,
        unit: &'static str,
        decimals: i32,
        printed: [f64; 5],
        ours: [f64; 5],
        g_text: &'static str,
    }
    let col = |f: fn(&Row23) -> f64| -> [f64; 5] {
        std::array::from_fn(|j| ours.get(j).map_or(f64::NAN, f))
    };
    let specs = [
        RowSpec {
            name: "V_FB",
            unit: "N³",
            decimals: 0,
            printed: PRINTED_V_FB,
            ours: col(|r| r.m.v_fb),
            g_text: "g = 9.81",
        },
        RowSpec {
            name: "A_FBh",
            unit: "N²",
            decimals: 0,
            printed: PRINTED_A_FBH,
            ours: col(|r| r.m.a_fbh),
            g_text: "g = 9.81",
        },
        RowSpec {
            name: "r_o",
            unit: "N",
            decimals: 2,
            printed: PRINTED_R_O,
            ours: col(|r| r.m.r_o),
            g_text: "g = 9.81",
        },
        RowSpec {
            name: "r_i",
            unit: "N",
            decimals: 2,
            printed: PRINTED_R_I,
            ours: col(|r| r.m.r_i),
            g_text: "g = 9.81",
        },
        RowSpec {
            name: "V_FBh",
            unit: "N³",
            decimals: 0,
            printed: PRINTED_V_FBH,
            ours: col(|r| r.m.v_fbh),
            g_text: "g = 9.81",
        },
        RowSpec {
            name: "V_FBh",
            unit: "N³",
            decimals: 0,
            printed: PRINTED_V_FBH,
            ours: col(|r| r.v_fbh_g0),
            g_text: "g₀ = 9.80665",
        },
    ];
    let mut pic_rows = Vec::new();
    let mut disagreements = Vec::new();
    for s in &specs {
        let mut ours_cells = vec![format!("{} [{}] ours, {}", s.name, s.unit, s.g_text)];
        let mut printed_cells = vec![format!("{} printed", s.name)];
        for (j, alpha) in ALPHAS.iter().enumerate() {
            let d = usize::try_from(s.decimals).unwrap_or(0);
            let v = s.ours[j];
            let ok = rounds_to(v, s.printed[j], s.decimals);
            let mut what = format!("{} at α = {alpha}° ({})", s.name, s.g_text);
            if !ok {
                disagreements.push(what.clone());
                if s.name == "A_FBh" && j == 4 {
                    what.push_str(
                        " — known thesis discrepancy: 1222.504 rounds to 1223, no g gives 1222 \
                         (g₀: 1224.1); 0.004 N² above the rounding threshold, 0.12° from the \
                         B/C boundary",
                    );
                } else if s.name == "V_FBh" && s.g_text.starts_with("g =") {
                    what.push_str(" — the printed V_FBh row matches g₀ = 9.80665 (see notes)");
                }
            }
            out.check(Check::rule(
                what,
                fmt_f64(s.printed[j]),
                format!("{v:.4} (→ {v:.d$})"),
                ok,
            ));
            ours_cells.push(format!("{v:.d$}{}", if ok { "" } else { " *" }));
            printed_cells.push(format!("{:.d$}", s.printed[j]));
        }
        pic_rows.push(ours_cells);
        if s.g_text.starts_with("g =") {
            pic_rows.push(printed_cells);
        }
    }
    let mut header = vec!["metric".to_string()];
    header.extend(ALPHAS.iter().map(|a| format!("α = {a}°")));
    let table = TablePicture {
        title: "Table 2.3: proposed metrics for different values of α — case B (ours vs printed)"
            .into(),
        header,
        rows: pic_rows,
        notes: vec![
            "Ours: general polytope route (tiltlab_polytope::analyze), Table 2.1 platform. \
             * = differs from the printed value after rounding to its digits."
                .into(),
            "The printed V_FBh row is reproduced with g₀ = 9.80665 m/s², every other row with \
             g = 9.81 m/s²."
                .into(),
            "A_FBh at 60.5°: 1222.504 N² (g = 9.81) rounds to 1223; printed 1222 (off by one)."
                .into(),
        ],
    };
    out.picture(table_picture(&ctx.dir.join("table"), &table))?;

    // The columns are the 0.5°-grid maximisers of the metrics (§2.7).
    let grid = [
        ("V_FBh", grid_argmax_half_degree(|m| m.v_fbh)),
        ("r_i", grid_argmax_half_degree(|m| m.r_i)),
        ("V_FB", grid_argmax_half_degree(|m| m.v_fb)),
        ("A_FBh", grid_argmax_half_degree(|m| m.a_fbh)),
        ("r_o", grid_argmax_half_degree(|m| m.r_o)),
    ];
    out.facts.insert(
        "grid_0_5deg_argmax".into(),
        json!(
            grid.iter()
                .map(|(n, a)| (n.to_string(), json!(a)))
                .collect::<serde_json::Map<_, _>>()
        ),
    );
    out.facts
        .insert("disagreeing_cells".into(), json!(disagreements));
    out.note(format!(
        "Columns are the angles that individually maximise the metrics (§2.7). On a 0.5° grid \
         the maximisers are: {} — exactly the printed columns 42, 49.5, 54.5, 55, 60.5 (the \
         continuous maxima are in the features of Figs 2.2, 2.3, 2.5, 2.8). All five angles are \
         case B ({}).",
        grid.iter()
            .map(|(n, a)| format!("{n} {a}°"))
            .collect::<Vec<_>>()
            .join(", "),
        ours.iter()
            .map(|r| format!("{}° {}", r.alpha_deg, r.case))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    out.note(
        "Gravity (docs/decisions.md): with g = 9.81 m/s² the V_FB, A_FBh, r_o and r_i rows reproduce \
         the printed digits (one A_FBh cell excepted, below), but the V_FBh row does not \
         (23438, 20560, 15423, 14784, 7074 vs printed 23450, 20577, 15441, 14802, 7089, \
         0.05–0.2 % lower); with standard gravity g₀ = 9.80665 m/s² all five printed V_FBh \
         digits are reproduced. The thesis evidently computed V_FBh with g₀. data.csv keeps g = \
         9.81 in V_FBh and adds V_FBh_g0.",
    );
    out.note(
        "Known discrepancy: A_FBh at 60.5° is 1222.504 N² with g = 9.81 (→ 1223) and 1224.119 \
         N² with g₀ (→ 1224); the printed 1222 matches neither. The value is only 0.004 N² \
         above the rounding threshold (α = 60.5° is 0.12° from the B/C boundary, where A_FBh \
         falls by ≈ 122 N² per degree), so a shift of α by 4e-5° would explain it; we report the \
         exact value as a one-unit disagreement.",
    );
    out.note(format!(
        "General route (analyze: vertex enumeration + section + clip) vs closed forms \
         (2.7)/(2.11)/radii rules/(2.12): worst relative difference {closed_gap:.1e}."
    ));
    Ok(())
}
