//! Fig 3.2 (V_F of the α–β hexarotor) and Fig A.1 (the octarotor): maps, located peaks, the
//! β = 0 comparison with Fig 2.2a.

use serde_json::json;
use tiltlab_model::presets::TABLE_2_1_UMAX;
use tiltlab_polytope::metrics::Metric;
use tiltlab_polytope::zonotope::unconstrained_polytope;

use super::fields::{DegGrid, argmax, metrics_at, star, thrust_max, vf_at, vf_field};
use super::peaks::{peak_markers, peaks_json, refined_peaks};
use super::pictures::{grid_rows, heatmap_of, surface_meshes, surface_unit};
use crate::FigureError;
use crate::figure::{Check, Context, Output};
use crate::meshes::{GREEN, polytope_mesh};
use tiltlab_plot::{LegendPosition, LinePlot, Scene3d, Series, heatmap, line_plot, scene3d};
use tiltlab_polytope::search::RefinedPeak;
use tiltlab_polytope::search::golden_max;

/// Relative deviation below which two routes to the same V_F agree (round-off).
const IDENTITY_TOL: f64 = 1e-9;

/// Grid of Figs 3.2 / A.1: α ∈ [0°, 180°] × β ∈ [−90°, 90°].
fn vf_grid(quick: bool) -> DegGrid {
    let n = if quick { 61 } else { 361 };
    DegGrid::new((0.0, 180.0), n, (-90.0, 90.0), n)
}

/// What [`vf_map`] located.
struct VfMap {
    grid: DegGrid,
    field: Vec<f64>,
    peaks: Vec<RefinedPeak>,
}

/// Sweeps V_F of the `n_rotors` star platform, writes `data.csv`, `peaks.json`, the heatmap
/// with the peaks and the 3-D surface, and records the peak-count check.
fn vf_map(
    ctx: &Context<'_>,
    out: &mut Output,
    n_rotors: usize,
    fig: &str,
    platform_name: &str,
) -> Result<VfMap, FigureError> {
    let grid = vf_grid(ctx.quick);
    let field = vf_field(ctx, &grid, n_rotors, "V_F sweep");
    (ctx.progress)("refining peaks");
    let peaks = refined_peaks(&grid, &field, |a, b| vf_at(n_rotors, a, b));
    out.csv(
        &ctx.dir,
        "data.csv",
        &["alpha_deg", "beta_deg", "V_F"],
        &grid_rows(&grid, &[&field]),
    )?;
    let mut pj = peaks_json(&peaks, "V_F (N^3)");
    pj["n_rotors"] = json!(n_rotors);
    pj["grid"] = json!({"n_alpha": grid.na(), "n_beta": grid.betas_deg.len(),
        "alpha_deg": [0.0, 180.0], "beta_deg": [-90.0, 90.0]});
    out.json(&ctx.dir, "peaks.json", &pj)?;
    let vmax = argmax(&field).map_or(f64::NAN, |m| m.1);
    let (scale, unit) = surface_unit(vmax);
    let (pmin, pmax) = peaks
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.value), hi.max(p.value))
        });
    let values = if pmax - pmin <= 1e-9 * pmax {
        format!("V_F = {pmax:.0} N³")
    } else {
        format!("V_F = {pmin:.0}–{pmax:.0} N³")
    };
    let mut map = heatmap_of(
        &grid,
        &field,
        &format!(
            "{fig}: V_F(α, β), {platform_name}: {} peaks, {values}",
            peaks.len()
        ),
        "V_F (N³)",
    );
    map.points = peak_markers(&peaks);
    map.size = (1000, 720);
    out.picture(heatmap(&ctx.dir.join("heatmap"), &map))?;
    let surface = Scene3d {
        title: format!("{fig}: V_F(α, β) surface, {platform_name}"),
        axis_labels: [
            "α (deg)".into(),
            "β (deg)".into(),
            format!("V_F / {unit} N³"),
        ],
        meshes: surface_meshes(&grid, &field, scale, 91),
        azimuth_deg: -60.0,
        elevation_deg: 35.0,
        size: (1000, 760),
        show_axes: true,
    };
    out.picture(scene3d(&ctx.dir.join("surface"), &surface))?;
    out.check(Check::rule(
        format!("number of V_F peaks over α ∈ [0°, 180°) × β ∈ [−90°, 90°] ({platform_name})"),
        format!("{n_rotors} (= number of rotors)"),
        format!("{}", peaks.len()),
        peaks.len() == n_rotors,
    ));
    out.facts.insert("n_peaks".into(), json!(peaks.len()));
    out.facts.insert(
        "peak_values_N3".into(),
        json!(peaks.iter().map(|p| p.value).collect::<Vec<_>>()),
    );
    out.note(format!(
        "Grid {}×{} ({}° steps). V_F by the exact zonotope formula Σ|det(g_i, g_j, g_k)| \
         (star_unconstrained_volume). V_F is π-periodic in α (z_P(α+π) = −z_P(α)), so the α = 0° and \
         α = 180° columns are the same configurations; peaks are counted with them identified and a peak \
         on that edge is drawn on both edges. Refined peak positions by Nelder–Mead on the exact formula.",
        grid.na(),
        grid.betas_deg.len(),
        180.0 / (grid.na() - 1) as f64
    ));
    Ok(VfMap { grid, field, peaks })
}

/// Fig 3.2: V_F(α, β) of the Table 2.1 hexarotor.
pub(crate) fn fig_3_2(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let m = vf_map(ctx, out, 6, "Fig 3.2", "hexarotor (Table 2.1)")?;
    let peak_max = m.peaks.iter().map(|p| p.value).fold(f64::NAN, f64::max);

    // β = 0 row against Fig 2.2a (V_FB of Chapter 2).
    (ctx.progress)("beta = 0 comparison");
    let t = thrust_max();
    let mut rows = Vec::new();
    let mut ratio_min = f64::INFINITY;
    let mut ratio_max = f64::NEG_INFINITY;
    for &a in &m.grid.alphas_deg {
        let vf = vf_at(6, a, 0.0);
        let vfb = metrics_at(a, 0.0, &[Metric::VFB])[0];
        let ar = a.to_radians();
        let closed = 12.0 * 3f64.sqrt() * t.powi(3) * ar.cos().abs() * ar.sin().powi(2);
        let ratio = if vfb > 0.0 { vf / vfb } else { f64::NAN };
        if ratio.is_finite() {
            ratio_min = ratio_min.min(ratio);
            ratio_max = ratio_max.max(ratio);
        }
        rows.push(vec![a, vf, vfb, closed, ratio]);
    }
    out.csv(
        &ctx.dir,
        "beta0.csv",
        &[
            "alpha_deg",
            "V_F",
            "V_FB",
            "V_FB_closed_form_2_7",
            "V_F_over_V_FB",
        ],
        &rows,
    )?;
    let (a_vf, vf0_max) = golden_max(|a| vf_at(6, a, 0.0), 0.0, 90.0, 1e-9);
    let (a_vfb, vfb0_max) = golden_max(
        |a| {
            let ar = a.to_radians();
            12.0 * 3f64.sqrt() * t.powi(3) * ar.cos() * ar.sin().powi(2)
        },
        0.0,
        90.0,
        1e-9,
    );
    // V_F(α, 0) against V_FB(α, 0), where V_FB > 0 (α ∉ {0°, 90°, 180°})
    let row_dev = rows
        .iter()
        .filter(|r| r[2] > 1e-9 * vfb0_max)
        .map(|r| crate::figure::rel_diff(r[1], r[2]))
        .fold(0.0, f64::max);
    let closed_dev = rows
        .iter()
        .filter(|r| r[3] > 1e-9 * vfb0_max)
        .map(|r| crate::figure::rel_diff(r[2], r[3]))
        .fold(0.0, f64::max);
    let series = vec![
        Series::line(
            "V_F(α, 0) (β = 0 row of Fig 3.2)",
            rows.iter().map(|r| (r[0], r[1])).collect(),
        ),
        Series::line(
            "V_FB(α, 0) (Fig 2.2a)",
            rows.iter().map(|r| (r[0], r[2])).collect(),
        ),
    ];
    out.picture(line_plot(
        &ctx.dir.join("beta0"),
        &LinePlot {
            title: "Fig 3.2 at β = 0 vs Fig 2.2a: V_F(α, 0) and V_FB(α, 0)".into(),
            x_label: "cant angle α (deg)".into(),
            y_label: "volume (N³)".into(),
            series,
            legend: LegendPosition::UpperRight,
            ..Default::default()
        },
    ))?;
    let scalars = json!({
        "peak_count": m.peaks.len(),
        "peak_max_N3": peak_max,
        "beta0": {
            "V_F_max_N3": vf0_max,
            "V_F_argmax_alpha_deg": a_vf,
            "V_FB_max_N3": vfb0_max,
            "V_FB_argmax_alpha_deg": a_vfb,
            "ratio_V_F_over_V_FB_min": ratio_min,
            "ratio_V_F_over_V_FB_max": ratio_max,
            "max_rel_difference_V_F_vs_V_FB": row_dev,
            "max_rel_difference_V_FB_vs_closed_form_2_7": closed_dev,
        },
        "peak_over_beta0_max": peak_max / vf0_max,
        "thrust_max_N": t,
        "u_max_Hz2": TABLE_2_1_UMAX,
    });
    out.json(&ctx.dir, "data.json", &scalars)?;
    out.check(Check::rule(
        "peak V_F vs the maximum of V_F restricted to β = 0",
        "\"quite higher\"",
        format!(
            "peak {peak_max:.1} N³ vs β = 0 max {vf0_max:.1} N³ (at α = {a_vf:.2}°): ratio {:.3}",
            peak_max / vf0_max
        ),
        peak_max / vf0_max > 1.05,
    ));
    out.check(Check::rule("β = 0 row of Fig 3.2 \"demonstrates data agreement\" with Fig 2.2a", "agreement (Fig 2.2a plots V_FB(α), (2.7))", format!(
            "V_F(α, 0) = V_FB(α, 0) to {row_dev:.1e} relative on every α with V_FB > 0; V_FB = (2.7) to {closed_dev:.1e}; \
             both peak at α = {a_vf:.3}° ({vf0_max:.1} N³)"
        ), row_dev < IDENTITY_TOL && closed_dev < IDENTITY_TOL));
    out.note(format!(
        "β = 0 comparison with Fig 2.2a (beta0.csv, beta0.png): Fig 3.2 shows the UNCONSTRAINED volume V_F and \
         Fig 2.2a the zero-moment volume V_FB = 12√3 (c_f ū)³ c_α s_α² (2.7). V_F ≠ V_FB in general (e.g. for β ≠ 0), \
         but at β = 0 they coincide exactly: rotors i and i + 3 then have the same axis z_P, so F𝒰 is the sum of \
         three segments [0, 2ū c_f z_Pi], which is the parallelepiped H[0, ū]³ = F_B (H = F B, B = [I₃; I₃]). \
         Numerically V_F(α, 0)/V_FB(α, 0) ∈ [{ratio_min:.15}, {ratio_max:.15}] (max rel. difference {row_dev:.1e}), so the \
         thesis's \"data agreement\" holds, and it holds exactly, not just partially. In general V_FB ≤ V_F since F_B ⊂ F𝒰."
    ));
    Ok(())
}

/// Fig A.1: V_F(α, β) of the octarotor, its peaks, and one unconstrained polytope.
pub(crate) fn fig_a_1(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let m = vf_map(ctx, out, 8, "Fig A.1b", "octarotor")?;
    out.note(
        "App. A does not list the octarotor's parameters: presets::octarotor uses Table 2.1's rotor (c_f, c_τ, ū), \
         arm ℓ and mass m (an assumption). It scales V_F by a constant (c_f ū)³ and does not move the peaks.",
    );
    // (a): the unconstrained polytope at the highest peak (β > 0 one, the first in grid order).
    let best = m
        .peaks
        .iter()
        .filter(|p| p.beta_deg > 0.0)
        .max_by(|a, b| a.value.total_cmp(&b.value))
        .copied();
    let (a, b) = best.map_or((30.0, 20.0), |p| {
        (p.alpha_deg.rem_euclid(180.0), p.beta_deg)
    });
    let p = star(8, a, b)?;
    let poly = unconstrained_polytope(&p)?;
    out.text(&ctx.dir, "polytope.obj", &poly.to_obj())?;
    out.picture(scene3d(
        &ctx.dir.join("polytope"),
        &super::pictures::force_scene(
            &format!("Fig A.1a: octarotor unconstrained force polytope F_U at α = {a:.2}°, β = {b:.2}° (a V_F peak)"),
            vec![polytope_mesh(&poly, GREEN, 0.45, "F_U")],
        ),
    ))?;
    out.json(
        &ctx.dir,
        "polytope.json",
        &json!({
            "alpha_deg": a,
            "beta_deg": b,
            "V_F_N3": poly.volume(),
            "V_F_formula_N3": vf_at(8, a, b),
            "n_vertices": poly.vertices().len(),
            "n_facets": poly.facets().len(),
        }),
    )?;
    out.note(format!(
        "Fig A.1a is not described in the text; we draw the octarotor's unconstrained polytope F𝒰 at a V_F peak \
         (α = {a:.2}°, β = {b:.2}°), exact zonotope route, also as polytope.obj."
    ));
    let _ = &m.field;
    Ok(())
}
