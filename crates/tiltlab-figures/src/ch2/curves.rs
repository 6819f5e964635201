//! The curve figures of Chapter 2: V_FB(α) (Fig 2.2a), A_FBh(α) (Fig 2.3), r_i, r_o (Fig 2.5)
//! and V_FBh(α) (Fig 2.8), each by the closed form and by the general polytope route.

use serde_json::json;
use tiltlab_polytope::closed_form::{self, HoverCase};

use super::family::{
    G, Metrics, SweepRow, boundaries_deg, boundaries_json, case_bands, case_letter, closed_at,
    general, grid_argmax_half_degree, hex, located_max, sweep, worst_rel,
};
use crate::FigureError;
use crate::figure::rounds_to;
use crate::figure::{Check, Context, Output, fmt_f64};
use tiltlab_plot::{LegendPosition, LinePlot, Marker, Series, SeriesStyle, VLine, line_plot};
use tiltlab_polytope::search::{golden_max, roots};

/// Axis label of the cant angle.
const ALPHA_LABEL: &str = "cant angle α [deg]";

/// The V_FB value of Fig 2.2 (b)(c) (N³).
const EQUAL_VOLUME: f64 = 32_000.0;

/// Golden-section tolerance (deg).
const GOLDEN_TOL: f64 = 1e-9;
/// A grid maximum's α equals the printed table column (grid values are 0.5° apart).
const GRID_TOL: f64 = 1e-9;
/// Agreement (deg) of a located maximum with the closed-form angle it should sit at (and of a
/// regular hexagon's edge lengths, N).
const LOCATED_TOL_DEG: f64 = 1e-6;
/// Floor of the relative gap between the closed-form and the general routes.
const ROUTE_FLOOR: f64 = 1e-6;

/// Largest α probed (deg): just inside Γ_α = [0°, 90°).
const ALPHA_END: f64 = 89.999;

/// Points `(α, f(metrics))` of one route.
fn points(rows: &[SweepRow], general: bool, f: impl Fn(&Metrics) -> f64) -> Vec<(f64, f64)> {
    rows.iter()
        .map(|r| (r.alpha_deg, f(if general { &r.general } else { &r.closed })))
        .collect()
}

/// The general route's samples every 2° (drawn as dots over the closed-form line).
fn general_dots(rows: &[SweepRow], f: impl Fn(&Metrics) -> f64) -> Vec<(f64, f64)> {
    rows.iter()
        .filter(|r| (r.alpha_deg / 2.0 - (r.alpha_deg / 2.0).round()).abs() < 1e-9)
        .map(|r| (r.alpha_deg, f(&r.general)))
        .collect()
}

/// CSV cells `alpha_deg, case, closed, general` for each metric in `fs`.
fn csv_rows(rows: &[SweepRow], fs: &[&dyn Fn(&Metrics) -> f64]) -> Vec<Vec<String>> {
    rows.iter()
        .map(|r| {
            let mut cells = vec![fmt_f64(r.alpha_deg), case_letter(r.case).to_string()];
            for f in fs {
                cells.push(fmt_f64(f(&r.closed)));
                cells.push(fmt_f64(f(&r.general)));
            }
            cells
        })
        .collect()
}

/// Worst closed-form vs general-route relative difference of a metric over the sweep.
fn route_gap(rows: &[SweepRow], f: impl Fn(&Metrics) -> f64, floor: f64) -> f64 {
    worst_rel(rows.iter().map(|r| (f(&r.closed), f(&r.general))), floor)
}

/// Note and fact for the route comparison of one metric.
fn note_routes(out: &mut Output, name: &str, gap: f64, n: usize) {
    out.note(format!(
        "{name}: closed form and general polytope route (vertex enumeration of 𝒰 ∩ ker M, \
         section/clip) agree at all {n} samples to a worst relative difference of {gap:.1e}."
    ));
    out.facts
        .insert(format!("{name}_closed_vs_general_worst_rel"), json!(gap));
}

/// A vertical line at the hover limit α_CD.
/// Points `(α_deg, value)` of one curve.
type Curve = Vec<(f64, f64)>;

/// The curve of one Chapter 2 metric over α with the case bands, the hover limit and its located
/// maximum (Figs 2.3, 2.8): `(name, equation, unit)`, `(closed-form curve, general-route dots)`,
/// `(α_max, value_max)`.
fn single_metric_plot(
    title: &str,
    (name, eq, unit): (&str, &str, &str),
    (curve, dots): (Curve, Curve),
    (a_max, v_max): (f64, f64),
) -> LinePlot {
    LinePlot {
        title: title.into(),
        x_label: ALPHA_LABEL.into(),
        y_label: format!("{name} [{unit}]"),
        series: vec![
            Series::line(format!("{name}, closed form ({eq})"), curve).with_color(0),
            Series::markers(format!("{name}, general route (every 2°)"), dots).with_color(3),
        ],
        markers: vec![Marker::new(
            a_max,
            v_max,
            format!("max {v_max:.0} {unit} at {a_max:.2}°"),
        )],
        bands: case_bands(),
        vlines: vec![hover_limit_line()],
        x_range: Some((0.0, 90.0)),
        y_range: Some((0.0, v_max * 1.12)),
        legend: LegendPosition::UpperLeft,
        ..Default::default()
    }
}

fn hover_limit_line() -> VLine {
    let b = boundaries_deg(G);
    VLine {
        x: b[2],
        label: format!("hover limit {:.2}°", b[2]),
    }
}

/// Fig 2.2: V_FB(α) by (2.7) and by the general route, its maximum and the two angles of equal
/// volume 32 000 N³, with the two polytopes (b), (c).
pub(super) fn fig_2_2(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let rows = sweep(ctx)?;
    let v = |m: &Metrics| m.v_fb;
    let data: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| vec![r.alpha_deg, r.closed.v_fb, r.general.v_fb])
        .collect();
    out.csv(
        &ctx.dir,
        "data.csv",
        &["alpha_deg", "V_FB_closed_form", "V_FB_general"],
        &data,
    )?;
    let gap = route_gap(&rows, v, ROUTE_FLOOR);
    note_routes(out, "V_FB", gap, rows.len());

    // Maximum: golden section on (2.7); exact at tan α = √2 with V = 8 (c_f ū)³.
    let (a_max, v_max) = golden_max(|a| closed_at(a, v), 0.0, ALPHA_END, GOLDEN_TOL);
    let a_exact = 2f64.sqrt().atan().to_degrees();
    let k = tiltlab_model::presets::TABLE_2_1_CF * tiltlab_model::presets::TABLE_2_1_UMAX;
    let v_exact = 8.0 * k * k * k;
    let g_max = general(a_max, G)?.metrics.v_fb;
    let mut extra = serde_json::Map::new();
    extra.insert("exact_alpha_deg".into(), json!(a_exact));
    extra.insert("exact_value".into(), json!(v_exact));
    extra.insert(
        "exact".into(),
        json!("dV/dα = 0 ⇔ tan α = √2; V_max = 12√3 k³ (1/√3)(2/3) = 8 (c_f ū)³"),
    );
    extra.insert(
        "grid_argmax_0_5deg".into(),
        json!(grid_argmax_half_degree(v)),
    );
    let maximum = located_max(a_max, v_max, g_max, extra);

    // Equal-volume angles: roots of V_FB(α) − 32 000.
    let eq = roots(|a| closed_at(a, v) - EQUAL_VOLUME, 0.0, ALPHA_END, 9000);
    let mut eq_json = Vec::new();
    for &a in &eq {
        let g = general(a, G)?;
        eq_json.push(json!({
            "alpha_deg": a,
            "V_FB_closed_form": closed_at(a, v),
            "V_FB_general": g.metrics.v_fb,
            "case": hex(a, G).map_or("?", |p| case_letter(closed_form::hover_case(&p))),
            "height_max_N": closed_form::pyramid_terms(&hex(a, G)?).h_max,
        }));
    }
    out.json(
        &ctx.dir,
        "features.json",
        &json!({
            "maximum": maximum,
            "equal_volume": {
                "V_FB_N3": EQUAL_VOLUME,
                "method": "sign changes of V_FB(α) − 32000 on a 0.01° scan, then bisection to 1e-12",
                "angles": eq_json,
                "thesis_deg": [36.8, 71.3],
            },
            "case_boundaries": boundaries_json(),
        }),
    )?;
    out.facts.insert("V_FB_max_alpha_deg".into(), json!(a_max));
    out.facts.insert("V_FB_max_N3".into(), json!(v_max));
    out.facts.insert("equal_volume_alpha_deg".into(), json!(eq));

    // Checks against the thesis.
    out.check(
        Check::absolute(
            "α of the V_FB maximum (§2.4: 'a maximum occurring near α ∼ 55°'; ±0.5°)",
            55.0,
            a_max,
            0.5,
        )
        .shown(
            "~55°",
            format!("{a_max:.3}° (exact atan √2 = {a_exact:.4}°)"),
        ),
    );
    out.check(Check::rule(
        "α of the V_FB maximum on Table 2.3's 0.5° grid (§2.7: 'V_FB reaches its maximum at \
         α = 54.5°')",
        "54.5°",
        format!("{}°", grid_argmax_half_degree(v)),
        (grid_argmax_half_degree(v) - 54.5).abs() < GRID_TOL,
    ));
    let printed = [36.8, 71.3];
    for (j, p) in printed.iter().enumerate() {
        let ours = eq.get(j).copied().unwrap_or(f64::NAN);
        out.check(Check::rule(
            format!(
                "equal-volume angle {} (V_FB = 32 000 N³, Fig 2.2{})",
                j + 1,
                ["b", "c"][j]
            ),
            format!("{p}°"),
            format!("{ours:.3}°"),
            eq.len() == 2 && rounds_to(ours, *p, 1),
        ));
    }
    out.note(format!(
        "Maximum located by golden-section search on (2.7): α = {a_max:.4}° (exactly atan √2 = \
         {a_exact:.4}°), V_FB = {v_max:.1} N³ = 8 (c_f ū)³; the thesis says 'near 55°' (§2.4) \
         and 54.5° (§2.7, Table 2.3's 0.5° grid: V_FB(54.5°) and V_FB(55°) both print as 42843)."
    ));
    out.note(format!(
        "The two angles with V_FB = 32 000 N³ (marked in orange) are {} (thesis: 36.8° and \
         71.3°). At the larger one the platform cannot hover (case D: max f_z = {:.2} N < mg = \
         {:.3} N), so the hover plane in (c) lies above the polytope — which is the thesis's \
         point that V_FB alone does not characterise manoeuvrability.",
        eq.iter()
            .map(|a| format!("{a:.3}°"))
            .collect::<Vec<_>>()
            .join(" and "),
        eq.get(1)
            .and_then(|&a| hex(a, G).ok())
            .map_or(f64::NAN, |p| closed_form::pyramid_terms(&p).h_max),
        tiltlab_model::presets::TABLE_2_1_MASS * G,
    ));

    // (a) the curve.
    let mut series = vec![
        Series::line("V_FB, closed form (2.7)", points(&rows, false, v)).with_color(0),
        Series::markers("V_FB, general route (every 2°)", general_dots(&rows, v)).with_color(3),
        Series::line(
            "V_FB = 32 000 N³",
            vec![(0.0, EQUAL_VOLUME), (90.0, EQUAL_VOLUME)],
        )
        .with_color(1),
    ];
    // The equal-volume angles, marked in orange as in the thesis.
    for (j, &a) in eq.iter().enumerate() {
        series.push(Series {
            label: if j == 0 {
                "equal-volume angles".into()
            } else {
                String::new()
            },
            points: vec![(a, 0.0), (a, EQUAL_VOLUME)],
            style: SeriesStyle::LineAndMarkers,
            color: Some(1),
        });
    }
    let plot = LinePlot {
        title: "Fig 2.2(a): zero-moment control force volume V_FB(α)".into(),
        x_label: ALPHA_LABEL.into(),
        y_label: "V_FB [N³]".into(),
        series,
        markers: std::iter::once(Marker::new(
            a_max,
            v_max,
            format!("max {v_max:.0} N³ at {a_max:.2}°"),
        ))
        .chain(
            eq.iter()
                .map(|&a| Marker::new(a, EQUAL_VOLUME, format!("α = {a:.2}°"))),
        )
        .collect(),
        x_range: Some((0.0, 90.0)),
        y_range: Some((0.0, v_max * 1.12)),
        legend: LegendPosition::UpperLeft,
        ..Default::default()
    };
    out.picture(line_plot(&ctx.dir.join("plot"), &plot))?;

    // (b), (c): the two polytopes with the hover plane.
    for (j, &a) in eq.iter().enumerate().take(2) {
        let letter = ["b", "c"][j];
        (ctx.progress)(&format!("polytope ({letter})"));
        super::scenes::fb_with_plane(
            ctx,
            out,
            &format!("polytope_{letter}"),
            a,
            &format!(
                "Fig 2.2({letter}): F_B at α = {a:.1}°, V_FB = {:.0} N³{}",
                closed_at(a, v),
                if closed_at(a, |m| m.a_fbh) > 0.0 {
                    ""
                } else {
                    " (cannot hover)"
                }
            ),
        )?;
    }
    out.note(
        "Pictures: plot = (a); polytope_b / polytope_c = (b) / (c), F_B in green with the hover \
         plane f_z = mg (blue); the OBJ files hold the same polytopes (N).",
    );
    Ok(())
}

/// Fig 2.3: A_FBh(α) with the cases A–D.
pub(super) fn fig_2_3(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let rows = sweep(ctx)?;
    let f = |m: &Metrics| m.a_fbh;
    out.csv_cells(
        &ctx.dir,
        "data.csv",
        &["alpha_deg", "case", "A_FBh_closed_form", "A_FBh_general"],
        &csv_rows(&rows, &[&f]),
    )?;
    let gap = route_gap(&rows, f, ROUTE_FLOOR);
    note_routes(out, "A_FBh", gap, rows.len());

    let b = boundaries_deg(G);
    let (a_max, v_max) = golden_max(|a| closed_at(a, f), 0.0, b[2], GOLDEN_TOL);
    let (a_vfb, _) = golden_max(|a| closed_at(a, |m| m.v_fb), 0.0, ALPHA_END, GOLDEN_TOL);
    let g_max = general(a_max, G)?.metrics.a_fbh;
    let mut extra = serde_json::Map::new();
    extra.insert(
        "grid_argmax_0_5deg".into(),
        json!(grid_argmax_half_degree(f)),
    );
    out.json(
        &ctx.dir,
        "features.json",
        &json!({
            "maximum": located_max(a_max, v_max, g_max, extra),
            "hover_limit": {
                "alpha_deg": b[2],
                "meaning": "end of case C: A_FBh = 0 beyond (case D, the STH cannot hover)",
                "margin_to_90_deg": 90.0 - b[2],
            },
            "V_FB_maximum_alpha_deg": a_vfb,
            "case_boundaries": boundaries_json(),
        }),
    )?;
    out.facts.insert("A_FBh_max_alpha_deg".into(), json!(a_max));
    out.facts.insert("A_FBh_max_N2".into(), json!(v_max));
    out.facts
        .insert("hover_limit_alpha_deg".into(), json!(b[2]));

    out.check(
        Check::absolute(
            "α of the A_FBh maximum vs α of the V_FB maximum (§2.5: 'a tilt angle similar'; ±1°)",
            a_vfb,
            a_max,
            1.0,
        )
        .shown(
            format!("similar to V_FB's ({a_vfb:.2}°)"),
            format!("{a_max:.3}°"),
        ),
    );
    out.check(Check::rule(
        "largest admissible α (end of case C) vs the 90° range of V_FB (§2.5: 'smaller by \
         approximately 20°'; ±2.5°)",
        "≈ 20°",
        format!("90° − {:.2}° = {:.2}°", b[2], 90.0 - b[2]),
        (90.0 - b[2] - 20.0).abs() <= 2.5,
    ));
    out.check(Check::rule(
        "α of the A_FBh maximum on Table 2.3's 0.5° grid (§2.7: 54.5° 'nearly maximizes \
         A_FBh'; Table 2.3's column 55° has the largest printed A_FBh, 1506)",
        "55°",
        format!("{}°", grid_argmax_half_degree(f)),
        (grid_argmax_half_degree(f) - 55.0).abs() < GRID_TOL,
    ));
    out.note(format!(
        "Maximum A_FBh = {v_max:.1} N² at α = {a_max:.3}° (case B; golden-section search); the \
         V_FB maximum is at {a_vfb:.3}°. Case boundaries (bands): A→B {:.2}°, B→C {:.2}°, C→D \
         {:.2}°. The thesis remarks that the largest angle that still hovers (the end of case C, \
         where the area vanishes: {:.2}°) is about 20° below the 90° over which V_FB is \
         positive (ours: {:.2}°).",
        b[0],
        b[1],
        b[2],
        b[2],
        90.0 - b[2]
    ));

    let plot = single_metric_plot(
        "Fig 2.3: hover-section area A_FBh(α), cases A–D",
        ("A_FBh", "2.11", "N²"),
        (points(&rows, false, f), general_dots(&rows, f)),
        (a_max, v_max),
    );
    out.picture(line_plot(&ctx.dir.join("plot"), &plot))?;
    Ok(())
}

/// Fig 2.5: r_i(α), r_o(α) with the cases A–D.
pub(super) fn fig_2_5(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let rows = sweep(ctx)?;
    let fi = |m: &Metrics| m.r_i;
    let fo = |m: &Metrics| m.r_o;
    out.csv_cells(
        &ctx.dir,
        "data.csv",
        &[
            "alpha_deg",
            "case",
            "r_i_closed_form",
            "r_i_general",
            "r_o_closed_form",
            "r_o_general",
        ],
        &csv_rows(&rows, &[&fi, &fo]),
    )?;
    note_routes(out, "r_i", route_gap(&rows, fi, ROUTE_FLOOR), rows.len());
    note_routes(out, "r_o", route_gap(&rows, fo, ROUTE_FLOOR), rows.len());

    let b = boundaries_deg(G);
    let (ai, vi) = golden_max(|a| closed_at(a, fi), 0.0, b[2], GOLDEN_TOL);
    let (ao, vo) = golden_max(|a| closed_at(a, fo), 0.0, b[2], GOLDEN_TOL);
    let gi = general(ai, G)?.metrics.r_i;
    let go = general(ao, G)?.metrics.r_o;
    // Regular hexagon: S = 3/2, i.e. cos α = mg / (3 c_f ū); all six edges equal.
    let w = tiltlab_model::presets::TABLE_2_1_MASS * G;
    let k = tiltlab_model::presets::TABLE_2_1_CF * tiltlab_model::presets::TABLE_2_1_UMAX;
    let a_regular = (w / (3.0 * k)).acos().to_degrees();
    let verts = closed_form::hover_vertices(&hex(ai, G)?);
    let edges: Vec<f64> = (0..verts.len())
        .map(|j| {
            let (p, q) = (verts[j], verts[(j + 1) % verts.len()]);
            (p[0] - q[0]).hypot(p[1] - q[1])
        })
        .collect();
    let edge_spread = edges.iter().copied().fold(0.0, f64::max)
        / edges.iter().copied().fold(f64::INFINITY, f64::min)
        - 1.0;
    let case_i = closed_form::hover_case(&hex(ai, G)?);

    let mut ex_i = serde_json::Map::new();
    ex_i.insert("regular_hexagon_alpha_deg".into(), json!(a_regular));
    ex_i.insert(
        "regular_hexagon".into(),
        json!("S = mg/(2 c_f c_α ū) = 3/2 ⇔ cos α = mg/(3 c_f ū)"),
    );
    ex_i.insert("edge_length_spread_at_max".into(), json!(edge_spread));
    ex_i.insert(
        "grid_argmax_0_5deg".into(),
        json!(grid_argmax_half_degree(fi)),
    );
    let mut ex_o = serde_json::Map::new();
    ex_o.insert("B_C_boundary_deg".into(), json!(b[1]));
    ex_o.insert(
        "grid_argmax_0_5deg".into(),
        json!(grid_argmax_half_degree(fo)),
    );
    out.json(
        &ctx.dir,
        "features.json",
        &json!({
            "r_i_maximum": located_max(ai, vi, gi, ex_i),
            "r_o_maximum": located_max(ao, vo, go, ex_o),
            "hover_limit_deg": b[2],
            "case_boundaries": boundaries_json(),
        }),
    )?;
    out.facts.insert("r_i_max_alpha_deg".into(), json!(ai));
    out.facts.insert("r_o_max_alpha_deg".into(), json!(ao));

    out.check(Check::rule(
        "α of the r_o maximum = where cases B and C meet (§2.5; ±1e-6°)",
        format!("B/C boundary ({:.4}°)", b[1]),
        format!("{ao:.6}°"),
        (ao - b[1]).abs() <= LOCATED_TOL_DEG,
    ));
    out.check(Check::rule(
        "r_i maximum in case B where the section is a regular hexagon (§2.5; ±1e-6°)",
        format!("case B, regular hexagon ({a_regular:.4}°)"),
        format!(
            "{ai:.6}°, case {}, edge lengths equal to {edge_spread:.1e}",
            case_letter(case_i)
        ),
        case_i == HoverCase::B
            && (ai - a_regular).abs() <= LOCATED_TOL_DEG
            && edge_spread < LOCATED_TOL_DEG,
    ));
    out.check(Check::rule(
        "α of the r_i maximum on Table 2.3's 0.5° grid (Table 2.3's column 49.5°, largest \
         printed r_i 19.81)",
        "49.5°",
        format!("{}°", grid_argmax_half_degree(fi)),
        (grid_argmax_half_degree(fi) - 49.5).abs() < GRID_TOL,
    ));
    out.check(Check::rule(
        "α of the r_o maximum on Table 2.3's 0.5° grid (Table 2.3's column 60.5°, largest \
         printed r_o 30.34)",
        "60.5°",
        format!("{}°", grid_argmax_half_degree(fo)),
        (grid_argmax_half_degree(fo) - 60.5).abs() < GRID_TOL,
    ));
    out.note(format!(
        "r_o is largest ({vo:.3} N) at α = {ao:.4}°, exactly the B/C boundary: the section is \
         then a triangle with its vertices on the case-A triangle's perimeter. r_i is largest \
         ({vi:.3} N) at α = {ai:.4}° in case B, where the hexagon is regular (cos α = mg/(3 c_f \
         ū), {a_regular:.4}°). Table 2.3's columns 49.5° and 60.5° are the best points of a 0.5° \
         grid: r_i falls ~7× more slowly right of its peak than it rises left of it, so 49.5° \
         beats the nearer 49.0°. Both radii drop to 0 at the hover limit {:.2}° (r_o steeply, \
         over case C) as the thesis's caption says. Case D: empty section, radii written as 0.",
        b[2]
    ));

    let plot = LinePlot {
        title: "Fig 2.5: inner and outer radii r_i(α), r_o(α), cases A–D".into(),
        x_label: ALPHA_LABEL.into(),
        y_label: "radius [N]".into(),
        series: vec![
            Series::line("r_o, closed form", points(&rows, false, fo)).with_color(0),
            Series::line("r_i, closed form", points(&rows, false, fi)).with_color(2),
            Series::markers("r_o, general route (every 2°)", general_dots(&rows, fo)).with_color(3),
            Series::markers("r_i, general route (every 2°)", general_dots(&rows, fi)).with_color(4),
        ],
        markers: vec![
            Marker::new(ao, vo, format!("r_o max {vo:.2} N at {ao:.2}°")),
            Marker::new(ai, vi, format!("r_i max {vi:.2} N at {ai:.2}°")),
        ],
        bands: case_bands(),
        vlines: vec![hover_limit_line()],
        x_range: Some((0.0, 90.0)),
        y_range: Some((0.0, vo * 1.15)),
        legend: LegendPosition::UpperLeft,
        ..Default::default()
    };
    out.picture(line_plot(&ctx.dir.join("plot"), &plot))?;
    Ok(())
}

/// Fig 2.8: V_FBh(α) with the cases A–D.
pub(super) fn fig_2_8(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let rows = sweep(ctx)?;
    let f = |m: &Metrics| m.v_fbh;
    out.csv_cells(
        &ctx.dir,
        "data.csv",
        &["alpha_deg", "case", "V_FBh_closed_form", "V_FBh_general"],
        &csv_rows(&rows, &[&f]),
    )?;
    note_routes(out, "V_FBh", route_gap(&rows, f, ROUTE_FLOOR), rows.len());

    let b = boundaries_deg(G);
    let (a_max, v_max) = golden_max(|a| closed_at(a, f), 0.0, b[2], GOLDEN_TOL);
    let g_max = general(a_max, G)?.metrics.v_fbh;
    let case = closed_form::hover_case(&hex(a_max, G)?);
    let others = [
        (
            "V_FB",
            golden_max(|a| closed_at(a, |m| m.v_fb), 0.0, ALPHA_END, GOLDEN_TOL).0,
        ),
        (
            "A_FBh",
            golden_max(|a| closed_at(a, |m| m.a_fbh), 0.0, b[2], GOLDEN_TOL).0,
        ),
        (
            "r_o",
            golden_max(|a| closed_at(a, |m| m.r_o), 0.0, b[2], GOLDEN_TOL).0,
        ),
    ];
    let mut extra = serde_json::Map::new();
    extra.insert(
        "grid_argmax_0_5deg".into(),
        json!(grid_argmax_half_degree(f)),
    );
    extra.insert(
        "other_maxima_deg".into(),
        json!(
            others
                .iter()
                .map(|(n, a)| (n.to_string(), json!(a)))
                .collect::<serde_json::Map<_, _>>()
        ),
    );
    // Same location with g₀ (Table 2.3's printed V_FBh row uses it).
    let (a_g0, v_g0) = golden_max(
        |a| {
            super::family::hex(a, tiltlab_model::presets::G_STANDARD)
                .map_or(f64::NAN, |p| closed_form::v_fbh(&p))
        },
        0.0,
        b[2],
        GOLDEN_TOL,
    );
    extra.insert(
        "with_g0".into(),
        json!({"g": tiltlab_model::presets::G_STANDARD, "alpha_deg": a_g0, "value": v_g0}),
    );
    out.json(
        &ctx.dir,
        "features.json",
        &json!({
            "maximum": located_max(a_max, v_max, g_max, extra),
            "hover_limit_deg": b[2],
            "case_boundaries": boundaries_json(),
        }),
    )?;
    out.facts.insert("V_FBh_max_alpha_deg".into(), json!(a_max));
    out.facts.insert("V_FBh_max_N3".into(), json!(v_max));

    out.check(
        Check::printed(
            "α of the V_FBh maximum (§2.6: 'approximately α ≈ 42°'; ±0.5°)",
            42.0,
            0,
            a_max,
        )
        .shown("≈ 42°", format!("{a_max:.3}°")),
    );
    out.check(Check::rule(
        "case of the V_FBh maximum (§2.6: 'within the parameter range of case B')",
        "B",
        case_letter(case),
        case == HoverCase::B,
    ));
    out.check(Check::rule(
        "V_FBh peaks at a smaller α than V_FB, A_FBh and r_o (§2.6)",
        "smaller",
        others
            .iter()
            .map(|(n, a)| format!("{n} at {a:.2}°"))
            .collect::<Vec<_>>()
            .join(", "),
        others.iter().all(|(_, a)| *a > a_max),
    ));
    out.note(format!(
        "Maximum V_FBh = {v_max:.1} N³ at α = {a_max:.3}° (case B; golden-section search on \
         (2.12)); thesis ≈ 42°. With g₀ = 9.80665 the maximum is {v_g0:.1} N³ at {a_g0:.3}°. \
         V_FBh vanishes at the hover limit {:.2}°.",
        b[2]
    ));

    let plot = single_metric_plot(
        "Fig 2.8: extra-hovering control force volume V_FBh(α), cases A–D",
        ("V_FBh", "2.12", "N³"),
        (points(&rows, false, f), general_dots(&rows, f)),
        (a_max, v_max),
    );
    out.picture(line_plot(&ctx.dir.join("plot"), &plot))?;
    Ok(())
}
