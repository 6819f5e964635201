//! Figs 3.7–3.8: the spherical hover constraint ‖f‖ ≥ mg (the dome) and the maximum hover tilt.

use serde_json::json;
use tiltlab_polytope::metrics::Metric;
use tiltlab_polytope::slice::{Method, zero_moment_polytope};
use tiltlab_polytope::sphere::{
    ball_intersection_volume, dome_volume, max_hover_tilt, radial_quadrature_volume,
};

use super::fields::{DegGrid, argmax, metric_fields, metrics_at, ranges, report_failures, star};
use super::pictures::{force_scene, grid_rows, heatmap_of, overlay};
use crate::FigureError;
use crate::figure::rel_diff;
use crate::figure::{Check, Context, Output};
use crate::meshes::{BLUE, GREEN, dome_mesh, polytope_mesh};
use tiltlab_plot::{LegendPosition, LinePlot, Marker, Series, VLine, heatmap, line_plot, scene3d};

/// Fig 3.7: F_B at α = 34.4°, β = 10° with the sphere ‖f‖ = mg inside it.
pub(crate) fn fig_3_7(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let (a, b) = (34.4, 10.0);
    let p = star(6, a, b)?;
    let w = p.weight();
    let fb = zero_moment_polytope(&p, Method::Exact)?.polytope;
    (ctx.progress)("exact dome volume");
    let v = fb.volume();
    let ball = ball_intersection_volume(&fb, w);
    let dome = dome_volume(&fb, w);
    let n_theta = if ctx.quick { 80 } else { 400 };
    (ctx.progress)("radial quadrature cross-check");
    let q_ball = radial_quadrature_volume(&fb, w, n_theta);
    let q_total = radial_quadrature_volume(&fb, f64::INFINITY, n_theta);
    let tilt = max_hover_tilt(&fb, w);
    out.json(
        &ctx.dir,
        "data.json",
        &json!({
            "alpha_deg": a, "beta_deg": b, "weight_N": w,
            "V_FB_N3": v,
            "V_FB_cap_ball_N3": ball,
            "V_dome_N3": dome,
            "radial_quadrature": {
                "n_theta": n_theta, "n_phi": 2 * n_theta,
                "V_FB_cap_ball_N3": q_ball, "V_FB_N3": q_total,
                "rel_diff_ball": rel_diff(q_ball, ball), "rel_diff_total": rel_diff(q_total, v),
            },
            "max_hover_tilt_best_deg": tilt.best_deg,
            "max_hover_tilt_all_deg": tilt.all_deg,
        }),
    )?;
    out.text(&ctx.dir, "F_B.obj", &fb.to_obj())?;
    let mut scene = force_scene(
        &format!(
            "Fig 3.7: F_B and the dome |f| = mg (α = {a}°, β = {b}°): dome volume {dome:.0} N³"
        ),
        vec![
            polytope_mesh(&fb, GREEN, 0.3, "F_B"),
            dome_mesh(
                &fb,
                w,
                if ctx.quick { 40 } else { 160 },
                BLUE,
                0.85,
                "|f| = mg inside F_B",
            ),
        ],
    );
    scene.size = (1000, 800);
    out.picture(scene3d(&ctx.dir.join("dome"), &scene))?;
    out.check(Check::rule("dome volume: exact facet-wise route vs direct radial quadrature", "(not printed)", format!(
            "V(F_B ∩ ball) = {ball:.2} N³ exact vs {q_ball:.2} N³ quadrature ({n_theta}×{}; rel. diff {:.1e})",
            2 * n_theta,
            rel_diff(q_ball, ball)
        ), rel_diff(q_ball, ball) < 1e-2));
    out.note(format!(
        "Dome volume = V(F_B) − V(F_B ∩ B_mg) with V(F_B ∩ B_mg) = ⅓∮ min(ρ(d), mg)³ dΩ evaluated facet by facet \
         (sphere::ball_intersection_volume, ~1e−12); cross-checked by a direct product rule over the sphere \
         (radial_quadrature_volume, limited to ~1e−3 by the kinks of ρ). The blue surface is the part of the sphere \
         ‖f‖ = mg inside F_B (the thesis's dome); F_B also as F_B.obj. mg = {w:.3} N."
    ));
    Ok(())
}

/// β values of the profiles of Fig 3.8 (deg).
fn profile_betas(quick: bool) -> Vec<f64> {
    super::fields::degrees(-90.0, 90.0, if quick { 61 } else { 361 })
}

/// The α values of the β profiles (deg).
const PROFILE_ALPHAS: [f64; 4] = [20.0, 30.0, 35.0, 40.0];

/// Fig 3.8: maximum hover tilt over (α, β), both definitions, and β profiles.
pub(crate) fn fig_3_8(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let n = if ctx.quick { 31 } else { 181 };
    let g = DegGrid::new((0.0, 180.0), n, (-90.0, 90.0), n);
    let ms = [Metric::TiltBestDeg, Metric::TiltAllDeg];
    let mf = metric_fields(
        ctx,
        &g,
        &[Metric::TiltBestDeg, Metric::TiltAllDeg, Metric::HoverMargin],
        "tilt sweep",
    );
    let (best, all, margin) = (&mf.fields[0], &mf.fields[1], &mf.fields[2]);
    report_failures(ctx, out, &g, &mf)?;
    let failed = mf.failed.len();
    out.csv(
        &ctx.dir,
        "data.csv",
        &[
            "alpha_deg",
            "beta_deg",
            "tilt_best_deg",
            "tilt_all_deg",
            "hover_margin",
        ],
        &grid_rows(&g, &[best, all, margin]),
    )?;
    for (name, field, def) in [
        ("tilt_best", best, "best azimuth"),
        ("tilt_all", all, "every azimuth"),
    ] {
        let mut map = heatmap_of(
            &g,
            field,
            &format!("Fig 3.8: maximum hover tilt, {def} (grey: no static hover)"),
            "max tilt (deg)",
        );
        map.overlays.push(overlay(
            margin.clone(),
            0.0,
            "upright hover boundary (max f_z = mg)",
            3,
        ));
        if let Some((k, v)) = argmax(field) {
            let (a, b) = g.cell_deg(k);
            map.points = vec![Marker::new(
                a,
                b,
                format!("max {v:.1}° at ({a:.0}°, {b:.0}°)"),
            )];
        }
        map.size = (1000, 720);
        out.picture(heatmap(&ctx.dir.join(name), &map))?;
    }

    // β profiles at α = 20°, 30°, 35°, 40°
    (ctx.progress)("beta profiles");
    let betas = profile_betas(ctx.quick);
    let mut rows: Vec<Vec<f64>> = betas.iter().map(|b| vec![*b]).collect();
    let mut s_best = Vec::new();
    let mut s_all = Vec::new();
    for (i, &a) in PROFILE_ALPHAS.iter().enumerate() {
        let vals: Vec<Vec<f64>> = betas.iter().map(|&b| metrics_at(a, b, &ms)).collect();
        for (r, v) in rows.iter_mut().zip(&vals) {
            r.extend_from_slice(v);
        }
        let pts = |j: usize| betas.iter().zip(&vals).map(|(b, v)| (*b, v[j])).collect();
        s_best.push(Series::line(format!("α = {a}°"), pts(0)).with_color(i));
        s_all.push(Series::line(format!("α = {a}°"), pts(1)).with_color(i));
    }
    let mut header = vec!["beta_deg".to_string()];
    for a in PROFILE_ALPHAS {
        header.push(format!("tilt_best_deg_alpha{a}"));
        header.push(format!("tilt_all_deg_alpha{a}"));
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    out.csv(&ctx.dir, "profiles.csv", &header, &rows)?;
    let top = rows
        .iter()
        .flat_map(|r| r[1..].iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    for (name, series, def) in [
        ("profile_best", s_best, "best azimuth"),
        ("profile_all", s_all, "every azimuth"),
    ] {
        out.picture(line_plot(
            &ctx.dir.join(name),
            &LinePlot {
                title: format!("Fig 3.8 profiles: maximum hover tilt ({def}) vs β"),
                x_label: "dihedral angle β (deg)".into(),
                y_label: "max tilt (deg)".into(),
                series,
                vlines: vec![
                    VLine {
                        x: 0.0,
                        label: "β = 0".into(),
                    },
                    VLine {
                        x: 20.0,
                        label: "β = 20°".into(),
                    },
                ],
                legend: LegendPosition::LowerLeft,
                y_range: Some((0.0, 1.15 * top.max(1.0))),
                ..Default::default()
            },
        ))?;
    }

    // The claims, tested on a fine α line at β = 0 … 20°.
    (ctx.progress)("claims");
    let alphas = super::fields::degrees(0.5, 89.5, if ctx.quick { 90 } else { 357 });
    let test_betas = [2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0];
    let mut summary = serde_json::Map::new();
    let mut verdicts = Vec::new();
    for (j, def) in [(0usize, "best"), (1usize, "all")] {
        let at0: Vec<f64> = alphas.iter().map(|&a| metrics_at(a, 0.0, &ms)[j]).collect();
        // (i) the tilt increases when β increases from 0 (small step)
        let incr: Vec<bool> = alphas
            .iter()
            .zip(&at0)
            .map(|(&a, t0)| metrics_at(a, 1.0, &ms)[j] > *t0)
            .collect();
        // (ii) every β in (0, 20°] is at least as good as β = 0
        let benef: Vec<bool> = alphas
            .iter()
            .zip(&at0)
            .map(|(&a, t0)| test_betas.iter().all(|&b| metrics_at(a, b, &ms)[j] >= *t0))
            .collect();
        let (k_opt, t_opt) = argmax(&at0).unwrap_or((0, f64::NAN));
        let a_opt = alphas[k_opt];
        let step = alphas.get(1).map_or(1.0, |a1| a1 - alphas[0]);
        let where_incr: Vec<f64> = alphas
            .iter()
            .zip(&incr)
            .filter(|(_, b)| **b)
            .map(|(a, _)| *a)
            .collect();
        let where_benef: Vec<f64> = alphas
            .iter()
            .zip(&benef)
            .filter(|(_, b)| **b)
            .map(|(a, _)| *a)
            .collect();
        let (incr_ranges, benef_ranges) = (ranges(&where_incr, step), ranges(&where_benef, step));
        let frac_incr_below35 = {
            let v: Vec<bool> = alphas
                .iter()
                .zip(&incr)
                .filter(|(a, _)| **a < 35.0)
                .map(|(_, b)| *b)
                .collect();
            v.iter().filter(|b| **b).count() as f64 / v.len().max(1) as f64
        };
        let frac_benef_below_opt = {
            let v: Vec<bool> = alphas
                .iter()
                .zip(&benef)
                .filter(|(a, _)| **a < a_opt)
                .map(|(_, b)| *b)
                .collect();
            v.iter().filter(|b| **b).count() as f64 / v.len().max(1) as f64
        };
        summary.insert(
            def.into(),
            json!({
                "optimal_alpha_at_beta0_deg": a_opt, "max_tilt_at_beta0_deg": t_opt,
                "alpha_ranges_where_tilt_increases_from_beta0_to_1deg": incr_ranges,
                "fraction_alpha_below_35_with_increase": frac_incr_below35,
                "alpha_ranges_where_every_beta_up_to_20deg_is_at_least_as_good": benef_ranges,
                "fraction_alpha_below_optimal_with_benefit": frac_benef_below_opt,
            }),
        );
        out.check(Check::rule(
            format!("tilt ({def} azimuth): increasing β increases the maximum tilt when α < 35°"),
            "increase for α < 35°",
            format!(
                "increase (β: 0 → 1°) on {:.0} % of α < 35°; holds for α ∈ {incr_ranges}",
                100.0 * frac_incr_below35
            ),
            frac_incr_below35 == 1.0,
        ));
        out.check(Check::rule(format!("tilt ({def} azimuth): β up to 20° beneficial when α is below the optimal α"), "beneficial for α < α_opt", format!(
                "α_opt(β = 0) = {a_opt:.2}° (max tilt {t_opt:.2}°); every β ∈ (0, 20°] at least as good as β = 0 on \
                 {:.0} % of α < α_opt (holds for α ∈ {benef_ranges})",
                100.0 * frac_benef_below_opt
            ), frac_benef_below_opt == 1.0));
        verdicts.push((def, frac_incr_below35, frac_benef_below_opt));
    }
    out.json(
        &ctx.dir,
        "claims.json",
        &serde_json::Value::Object(summary.clone()),
    )?;
    let resembles = verdicts
        .iter()
        .max_by(|x, y| (x.1 + x.2).total_cmp(&(y.1 + y.2)))
        .map_or("none", |v| v.0);
    out.facts
        .insert("definition_resembling_thesis".into(), json!(resembles));
    let v = |def: &str, key: &str| {
        summary
            .get(def)
            .and_then(|d| d.get(key))
            .map_or_else(|| "?".to_string(), |x| x.to_string().replace('"', ""))
    };
    out.note(format!(
        "Both definitions (docs/decisions.md): best azimuth = the largest angle between e₃ and a feasible gravity direction d \
         (ρ(d) ≥ mg, d = body-frame direction of the required thrust); every azimuth = the largest θ such that every \
         direction within θ of e₃ is feasible. NaN (grey) where no static hover exists (best) or where upright hover \
         is infeasible (every); the red line is the upright hover boundary max f_z = mg. At β = 0 the best-azimuth \
         tilt is exactly α (F_B is the parallelepiped spanned by 2ū c_f z_Pi and a rotor axis is its most tilted \
         feasible direction) and it never increases with β; the every-azimuth tilt rises with β for α ∈ {} (β: 0 → 1°), \
         every β ∈ (0, 20°] beats β = 0 for α ∈ {}, and its β = 0 optimum is at α = {}°. The thesis's description \
         (\"by increasing β the maximum tilt increases when α < 35°; β up to 20° beneficial below the optimal α\") \
         therefore resembles the EVERY-azimuth definition (fact definition_resembling_thesis = {resembles}), over \
         the α ranges above rather than for every α < 35° (at small α the every-azimuth tilt even dips slightly). The \
         β profiles (profile_*.png, profiles.csv) are symmetric in β. For α > 90° the rotors point downwards and the \
         best-azimuth tilt exceeds 90° (hovering upside down). {failed} cells failed.",
        v("all", "alpha_ranges_where_tilt_increases_from_beta0_to_1deg"),
        v("all", "alpha_ranges_where_every_beta_up_to_20deg_is_at_least_as_good"),
        v("all", "optimal_alpha_at_beta0_deg"),
    ));
    Ok(())
}
