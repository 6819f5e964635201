//! Figs 3.4–3.6: V_F restricted to the first quadrant with equal-V_F configurations and their
//! zero-moment polytopes; V_FB(α, β) with the hover boundary; V_FBh(α, β).

use serde_json::{Value, json};
use tiltlab_polytope::metrics::Metric;
use tiltlab_polytope::slice::{Method, zero_moment_polytope};

use super::fields::{
    DegGrid, argmax, clean, metric_fields, metrics_at, ranges, report_failures, star, vf_at,
    vf_field,
};
use super::pictures::{force_scene, grid_rows, heatmap_of, overlay, ring_overlay};
use crate::FigureError;
use crate::figure::{Check, Context, Output};
use crate::meshes::{BLUE, GREEN, plane_mesh, polytope_mesh};
use tiltlab_plot::{Marker, heatmap, scene3d};
use tiltlab_polytope::search::nelder_mead_max;
use tiltlab_polytope::search::roots;

/// Reference configuration of Fig 3.4: the Ch. 2 hexarotor at α = 30°, β = 0 (its V_F is the
/// highlighted level).
const REF_ALPHA_DEG: f64 = 30.0;

/// Fig 3.4: (a) V_F on the first quadrant with three equal-V_F configurations; (b–d) their F_B
/// with the hover plane.
pub(crate) fn fig_3_4(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let n = if ctx.quick { 31 } else { 181 };
    let g = DegGrid::new((0.0, 90.0), n, (0.0, 90.0), n);
    let field = vf_field(ctx, &g, 6, "V_F sweep");
    let level = vf_at(6, REF_ALPHA_DEG, 0.0);
    let f = |a: f64, b: f64| vf_at(6, a, b) - level;

    // The iso-contour V_F = level, located by root finding along every grid column and row.
    (ctx.progress)("iso-contour");
    let mut contour: Vec<Vec<f64>> = Vec::new();
    for &a in &g.alphas_deg {
        for b in roots(|b| f(a, b), 0.0, 90.0, 360) {
            contour.push(vec![a, b, f(a, b)]);
        }
    }
    for &b in &g.betas_deg {
        for a in roots(|a| f(a, b), 0.0, 90.0, 360) {
            contour.push(vec![a, b, f(a, b)]);
        }
    }
    contour.sort_by(|x, y| x[0].total_cmp(&y[0]).then(x[1].total_cmp(&y[1])));
    out.csv(
        &ctx.dir,
        "contour.csv",
        &["alpha_deg", "beta_deg", "V_F_minus_level"],
        &contour,
    )?;
    out.csv(
        &ctx.dir,
        "data.csv",
        &["alpha_deg", "beta_deg", "V_F"],
        &grid_rows(&g, &[&field]),
    )?;

    // Three configurations on the contour: the reference (30°, 0°), the branch through small α
    // at α = 20°, and the far branch at β = 45°.
    let mut pts: Vec<(String, f64, f64)> = vec![("b".into(), REF_ALPHA_DEG, 0.0)];
    if let Some(b) = roots(|b| f(20.0, b), 0.0, 45.0, 180).first() {
        pts.push(("c".into(), 20.0, *b));
    }
    if let Some(a) = roots(|a| f(a, 45.0), 60.0, 90.0, 120).first() {
        pts.push(("d".into(), *a, 45.0));
    }
    let mut configs: Vec<Value> = Vec::new();
    for (tag, a, b) in &pts {
        (ctx.progress)(&format!("polytope ({tag})"));
        let p = star(6, *a, *b)?;
        let w = p.weight();
        let zm = zero_moment_polytope(&p, Method::Exact)?;
        let fb = &zm.polytope;
        let ext = fb
            .vertices()
            .iter()
            .map(|v| v.x.abs().max(v.y.abs()))
            .fold(0.0, f64::max);
        let fz_max = fb.vertices().iter().map(|v| v.z).fold(0.0, f64::max);
        let m = metrics_at(*a, *b, &[Metric::VFB, Metric::VFBh]);
        configs.push(json!({
            "panel": tag, "alpha_deg": a, "beta_deg": b,
            "V_F_N3": vf_at(6, *a, *b), "V_FB_N3": fb.volume(), "V_FBh_N3": m[1],
            "fz_max_N": fz_max, "weight_N": w, "hover_feasible": fz_max >= w,
        }));
        out.text(&ctx.dir, &format!("{tag}.obj"), &fb.to_obj())?;
        out.picture(scene3d(
            &ctx.dir.join(tag),
            &force_scene(
                &format!(
                    "Fig 3.4{tag}: F_B at α = {a:.2}°, β = {b:.2}° (V_F = {:.0} N³, V_FB = {:.0} N³)",
                    vf_at(6, *a, *b),
                    fb.volume()
                ),
                vec![
                    polytope_mesh(fb, GREEN, 0.45, "F_B"),
                    plane_mesh(w, 1.15 * ext.max(w), BLUE, 0.35, "hover plane f_z = mg"),
                ],
            ),
        ))?;
    }
    out.json(
        &ctx.dir,
        "data.json",
        &json!({
            "level_V_F_N3": level,
            "level_definition": "V_F of the Table 2.1 hexarotor at α = 30°, β = 0°",
            "configurations": configs,
            "contour_points": contour.len(),
        }),
    )?;
    let mut map = heatmap_of(
        &g,
        &field,
        &format!("Fig 3.4a: V_F(α, β) on the first quadrant; V_F = {level:.0} N³ highlighted"),
        "V_F (N³)",
    );
    map.overlays.push(overlay(
        field.iter().map(|v| v - level).collect(),
        0.0,
        "V_F = V_F(30°, 0°)",
        9,
    ));
    let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.1, p.2)).collect();
    map.overlays
        .push(ring_overlay(&g, &xy, 2.0, "panels b–d", 1));
    map.points = pts
        .iter()
        .map(|(t, a, b)| Marker::new(*a, *b, format!("({t}) {a:.1}°, {b:.1}°")))
        .collect();
    map.size = (1000, 760);
    out.picture(heatmap(&ctx.dir.join("a"), &map))?;
    out.note(format!(
        "Level: V_F = {level:.1} N³, the Table 2.1 hexarotor at α = 30°, β = 0° (our choice; the thesis does not say which \
         points it highlighted). In the first quadrant the level set has two branches: one from (30°, 0°) to α = 0° \
         and one from α ≈ 76° at β = 0° round to α = 0° at large β. Panels: (b) the reference, (c) the first branch at \
         α = 20°, (d) the second branch at β = 45°; positions by root finding on the exact formula. contour.csv lists \
         the contour by roots along every grid column and row. Equal V_F does not mean equal F_B: see data.json."
    ));
    out.note("The heatmap markers have one fixed colour in the plot layer, so the orange highlight is drawn as small \
              orange circles (iso-lines of the distance to each point).");
    Ok(())
}

/// Per-α-column test of "the maximum over β lies at β = 0" (tolerance `rtol` relative) and of
/// "V decreases monotonically with |β|"; returns (columns tested, max at 0, monotone, failing α,
/// for each non-monotone column the smallest |β| (deg) after which V rises again).
fn beta0_column_test(
    g: &DegGrid,
    v: &[f64],
    rtol: f64,
) -> (usize, usize, usize, Vec<f64>, Vec<[f64; 2]>) {
    let na = g.na();
    let nb = g.betas_deg.len();
    let i0 = g.nearest_beta(0.0);
    let (mut tested, mut at0, mut mono) = (0, 0, 0);
    let mut failing = Vec::new();
    let mut rises = Vec::new();
    for ia in 0..na {
        let col: Vec<f64> = (0..nb).map(|ib| v[ib * na + ia]).collect();
        let Some((_, cmax)) = argmax(&col) else {
            continue;
        };
        if cmax <= 0.0 {
            continue; // a flat column (V = 0 for every β) says nothing
        }
        tested += 1;
        let tol = rtol * cmax;
        if col[i0] >= cmax - tol {
            at0 += 1;
        } else {
            failing.push(g.alphas_deg[ia]);
        }
        let goes_up =
            |a: f64, b: f64| b.partial_cmp(&(a + tol)) == Some(std::cmp::Ordering::Greater);
        let up = col[i0..].windows(2).all(|w| !goes_up(w[0], w[1]));
        let down = col[..=i0].windows(2).all(|w| !goes_up(w[1], w[0]));
        if up && down {
            mono += 1;
        } else {
            let rise_up = (i0..nb - 1).find(|&i| col[i + 1] > col[i] + tol);
            let rise_down = (1..=i0).rev().find(|&i| col[i - 1] > col[i] + tol);
            let first = [rise_up, rise_down]
                .iter()
                .flatten()
                .map(|&i| g.betas_deg[i].abs())
                .fold(f64::INFINITY, f64::min);
            rises.push([g.alphas_deg[ia], first]);
        }
    }
    (tested, at0, mono, failing, rises)
}

/// Fig 3.5: V_FB(α, β) with the hover-infeasible boundary.
pub(crate) fn fig_3_5(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let n = if ctx.quick { 61 } else { 361 };
    let g = DegGrid::new((0.0, 180.0), n, (-90.0, 90.0), n);
    let mf = metric_fields(ctx, &g, &[Metric::VFB, Metric::HoverMargin], "V_FB sweep");
    let (vfb, margin) = (&mf.fields[0], &mf.fields[1]);
    report_failures(ctx, out, &g, &mf)?;
    let failed = mf.failed.len();
    out.csv(
        &ctx.dir,
        "data.csv",
        &["alpha_deg", "beta_deg", "V_FB", "hover_margin"],
        &grid_rows(&g, &[vfb, margin]),
    )?;
    let vfb_at = |x: [f64; 2]| metrics_at(x[0], x[1], &[Metric::VFB])[0];
    // The global maximum is a tie between α and 180° − α at β = 0 (there V_FB ∝ |c_α| s_α²);
    // off β = 0 the two halves differ. Locate and refine the maximum of each half.
    let step = 180.0 / (n - 1) as f64;
    let half_max = |lo: f64, hi: f64| {
        let h: Vec<f64> = (0..g.len())
            .map(|k| {
                let a = g.cell_deg(k).0;
                if a >= lo && a <= hi { vfb[k] } else { f64::NAN }
            })
            .collect();
        let (k, v) = argmax(&h).unwrap_or((0, f64::NAN));
        let (ga, gb) = g.cell_deg(k);
        let r = nelder_mead_max(vfb_at, [ga, gb], step / 2.0, 1e-9);
        (ga, gb, v, r)
    };
    let (ga, gb, vmax, r) = half_max(0.0, 90.0);
    let (ga2, gb2, vmax2, r2) = half_max(90.0, 180.0);
    let (tested, at0, mono, failing, rises) = beta0_column_test(&g, vfb, 1e-9);
    // hover-feasible maximum
    let feasible: Vec<f64> = vfb
        .iter()
        .zip(margin)
        .map(|(v, m)| if *m >= 0.0 { *v } else { f64::NAN })
        .collect();
    let (kf, vf_max) = argmax(&feasible).unwrap_or((0, f64::NAN));
    let (fa, fbeta) = g.cell_deg(kf);
    let n_feasible = margin.iter().filter(|m| **m >= 0.0).count();
    out.json(
        &ctx.dir,
        "data.json",
        &json!({
            "max": {
                "grid": {"alpha_deg": ga, "beta_deg": gb, "V_FB_N3": vmax},
                "refined": {"alpha_deg": r.x[0], "beta_deg": r.x[1] + 0.0, "V_FB_N3": r.value},
                "searched": "α ∈ [0°, 90°]",
            },
            "max_other_half": {
                "grid": {"alpha_deg": ga2, "beta_deg": gb2, "V_FB_N3": vmax2},
                "refined": {"alpha_deg": r2.x[0], "beta_deg": r2.x[1] + 0.0, "V_FB_N3": r2.value},
                "searched": "α ∈ [90°, 180°]",
            },
            "first_rise_abs_beta_deg_in_non_monotone_columns": rises,
            "max_hover_feasible_grid": {"alpha_deg": fa, "beta_deg": fbeta, "V_FB_N3": vf_max},
            "beta0_is_column_max": {"columns_tested": tested, "holds": at0,
                "fraction": at0 as f64 / tested.max(1) as f64,
                "failing_alpha_deg": failing, "relative_tolerance": 1e-9},
            "monotone_in_abs_beta": {"columns_tested": tested, "holds": mono,
                "fraction": mono as f64 / tested.max(1) as f64},
            "hover_feasible_cells": n_feasible,
            "cells": g.len(),
            "failed_cells": failed,
        }),
    )?;
    let mut map = heatmap_of(
        &g,
        vfb,
        "Fig 3.5: V_FB(α, β) with the hover boundary max f_z = mg",
        "V_FB (N³)",
    );
    map.overlays.push(overlay(
        margin.clone(),
        0.0,
        "hover boundary (max f_z = mg)",
        3,
    ));
    map.points = [&r, &r2]
        .iter()
        .map(|m| {
            let b = if m.x[1].abs() < 5e-3 { 0.0 } else { m.x[1] };
            Marker::new(
                m.x[0],
                m.x[1],
                format!("max {:.0} N³ at ({:.2}°, {b:.2}°)", m.value, m.x[0]),
            )
        })
        .collect();
    map.size = (1000, 720);
    out.picture(heatmap(&ctx.dir.join("heatmap"), &map))?;
    let non_mono: Vec<f64> = rises.iter().map(|r| r[0]).collect();
    let mut rise_b: Vec<f64> = rises
        .iter()
        .filter(|r| r[0] > 12.0 && r[0] < 80.0)
        .map(|r| r[1])
        .collect();
    rise_b.sort_by(f64::total_cmp);
    let (rise_lo, rise_hi) = (
        rise_b.first().copied().unwrap_or(f64::NAN),
        rise_b.last().copied().unwrap_or(f64::NAN),
    );
    out.check(Check::rule("maximum of V_FB over β lies at β = 0, per α column", "\"any deviation from β = 0 consistently results in a reduction\"", format!(
            "{at0}/{tested} columns ({:.1} %) have their max at β = 0 (failing α: {}); {mono}/{tested} decrease \
             monotonically in |β|; non-monotone columns α ∈ {} (for 12° < α < 80° V_FB rises again from \
             |β| ≈ {rise_lo:.0}°–{rise_hi:.0}° on)",
            100.0 * at0 as f64 / tested.max(1) as f64,
            ranges(&failing, step),
            ranges(&non_mono, step)
        ), at0 == tested));
    out.check(Check::rule(
        "location of the V_FB optimum",
        "α between 40° and 70°, β close to 0",
        format!(
            "α = {:.3}°, β = {:.3}° (V_FB = {:.1} N³); tie at α = {:.3}°, β = {:.3}° ({:.1} N³)",
            r.x[0],
            clean(r.x[1]),
            r.value,
            r2.x[0],
            clean(r2.x[1]),
            r2.value
        ),
        (40.0..=70.0).contains(&r.x[0]) && r.x[1].abs() < 1.0,
    ));
    out.note(format!(
        "Grid {n}×{n}; V_FB by the exact zero-moment polytope (box-slice vertex enumeration + exact H-representation); \
         the boundary is the zero level of Metric::HoverMargin = max f_z over F_B − mg (mg = 34.335 N), so hover is \
         feasible on the side where the margin is ≥ 0 ({n_feasible} of {} cells). V_FB is π-periodic in α \
         (F_B(α+π) = −F_B(α)) but the hover margin is not (max f_z becomes −min f_z); V_FB(α, β) = V_FB(α, −β), \
         while V_FB(α, β) ≠ V_FB(180° − α, β) for β ≠ 0, so both halves are computed. {failed} cells failed.",
        g.len()
    ));
    Ok(())
}

/// Fig 3.6: V_FBh(α, β) on α ∈ [0°, 60°] × β ∈ [−60°, 60°] with the hover boundary.
pub(crate) fn fig_3_6(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let n = if ctx.quick { 41 } else { 241 };
    let g = DegGrid::new((0.0, 60.0), n, (-60.0, 60.0), n);
    let mf = metric_fields(ctx, &g, &[Metric::VFBh, Metric::HoverMargin], "V_FBh sweep");
    let (vh, margin) = (&mf.fields[0], &mf.fields[1]);
    report_failures(ctx, out, &g, &mf)?;
    let failed = mf.failed.len();
    out.csv(
        &ctx.dir,
        "data.csv",
        &["alpha_deg", "beta_deg", "V_FBh", "hover_margin"],
        &grid_rows(&g, &[vh, margin]),
    )?;
    let vh_at = |a: f64, b: f64| metrics_at(a, b, &[Metric::VFBh])[0];
    let (kmax, vmax) = argmax(vh).unwrap_or((0, f64::NAN));
    let (ga, gb) = g.cell_deg(kmax);
    let r = nelder_mead_max(|x| vh_at(x[0], x[1]), [ga, gb], 60.0 / (n - 1) as f64, 1e-9);
    let (a_star, b_star, v_star) = (r.x[0], r.x[1], r.value);
    let half = |b: f64| vh_at(a_star, b) - 0.5 * v_star;
    let up = roots(half, b_star, 60.0, 240);
    let down = roots(half, -60.0, b_star, 240);
    let b_up = up.first().copied().unwrap_or(f64::NAN);
    let b_down = down.last().copied().unwrap_or(f64::NAN);
    // the volume at β = ±20° relative to the maximum, at α*
    let ratio20 = [vh_at(a_star, 20.0) / v_star, vh_at(a_star, -20.0) / v_star];
    out.json(
        &ctx.dir,
        "data.json",
        &json!({
            "max": {
                "grid": {"alpha_deg": ga, "beta_deg": gb, "V_FBh_N3": vmax},
                "refined": {"alpha_deg": a_star, "beta_deg": b_star, "V_FBh_N3": v_star},
            },
            "half_volume_beta_deg_at_alpha_star": {"positive": b_up, "negative": b_down},
            "V_FBh_ratio_at_beta_pm20_deg": ratio20,
            "failed_cells": failed,
        }),
    )?;
    let mut map = heatmap_of(
        &g,
        vh,
        "Fig 3.6: V_FBh(α, β), zero-moment volume above the hover plane",
        "V_FBh (N³)",
    );
    map.overlays.push(overlay(
        margin.clone(),
        0.0,
        "hover boundary (max f_z = mg)",
        0,
    ));
    map.points = vec![
        Marker::new(
            a_star,
            b_star,
            format!("max {v_star:.0} N³ at α = {a_star:.2}°"),
        ),
        Marker::new(a_star, b_up, format!("half at β = {b_up:.1}°")),
        Marker::new(a_star, b_down, format!("half at β = {b_down:.1}°")),
        Marker::new(a_star, 20.0, format!("β = 20°: {:.2} of max", ratio20[0])),
        Marker::new(a_star, -20.0, format!("β = −20°: {:.2} of max", ratio20[1])),
    ];
    map.size = (1000, 760);
    out.picture(heatmap(&ctx.dir.join("heatmap"), &map))?;
    out.check(Check::rule("β that halves V_FBh at the α of the maximum", "≈ 20°", format!(
            "α* = {a_star:.2}°: V_FBh halves at β = {b_up:.2}° / {b_down:.2}°; V_FBh(α*, ±20°)/max = {:.3} / {:.3}",
            ratio20[0], ratio20[1]
        ), (b_up - 20.0).abs() <= 5.0 && (b_down + 20.0).abs() <= 5.0));
    out.check(Check::rule(
        "V_FBh is positive only inside the hover boundary",
        "\"positive values only within the hovering boundary region\"",
        {
            let bad = vh
                .iter()
                .zip(margin)
                .filter(|(v, m)| **v > 0.0 && **m < 0.0)
                .count();
            format!("{bad} cells with V_FBh > 0 outside the boundary")
        },
        vh.iter().zip(margin).all(|(v, m)| !(*v > 0.0 && *m < 0.0)),
    ));
    out.note(format!(
        "Grid {n}×{n}; V_FBh by exact half-space clipping of F_B at f_z = mg (mg = 34.335 N, g = 9.81). Tolerance of \
         the \"β ≈ 20° halves\" check: ±5°. The maximum is refined by Nelder–Mead, the half-volume β by root finding \
         along β at the refined α*. {failed} cells failed."
    ));
    Ok(())
}
