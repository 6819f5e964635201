//! Figs 4.3–4.5: representative closed-loop runs of scenarios A, B and C.

use serde_json::{Value, json};
use tiltlab_control::trajectory::{CH4_C_CORNER_S, CH4_C_FIRST_RAMP_S, CH4_C_SEGMENT_S};
use tiltlab_scenario::ControllerKind;
use tiltlab_scenario::schema::TrajectorySpec;
use tiltlab_sim::closed_loop::SensorConfig;

use super::runs::{Curve, Job, run_curves};
use super::scenarios::{
    FC, FC_IDEAL, HC, SCENARIO_A, SCENARIO_B, SCENARIO_C, SCENARIO_FC_IDEAL, drag_description,
    drag_key, load,
};
use super::traces::{
    ERRORS, PLOT_POINTS, POSE, Quantity, WIND, panel, thinned, trace_table, yaw_error_deg,
};
use crate::FigureError;
use crate::figure::sig3;
use crate::figure::{Check, Context, Output};
use tiltlab_plot::{Band, LegendPosition, LinePlot, Series, VLine};

/// Size of the 2 × 3 pose pictures.
const POSE_SIZE: (u32, u32) = (1800, 1000);
/// Size of the two-panel pictures (stacked).
const STACK_SIZE: (u32, u32) = (1200, 1000);

/// Writes `data.csv` (pose, errors and optionally wind of every curve).
fn write_data(
    ctx: &Context<'_>,
    out: &mut Output,
    curves: &[Curve],
    with_wind: bool,
) -> Result<(), FigureError> {
    let mut qs: Vec<Quantity> = POSE.to_vec();
    qs.extend(ERRORS);
    if with_wind {
        qs.extend(WIND);
    }
    let (header, rows) = trace_table(curves, &qs);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    out.csv(&ctx.dir, "data.csv", &header, &rows)?;
    Ok(())
}

/// How a picture of one panel per quantity is laid out.
struct PanelLayout {
    /// One panel each, in order.
    quantities: &'static [Quantity],
    /// The panel that shows the legend (the others hide it) and where.
    legend: (usize, LegendPosition),
    /// File stem of the picture.
    stem: &'static str,
    /// Panels per row.
    columns: usize,
    /// Picture size in pixels.
    size: (u32, u32),
}

/// The 2 × 3 pose picture: x, y, z on top, φ, θ, ψ below; the legend in the z panel (z sits
/// at 1 m after take-off: its lower right is free for the legend).
const POSE_PICTURE: PanelLayout = PanelLayout {
    quantities: &POSE,
    legend: (2, LegendPosition::LowerRight),
    stem: "plot",
    columns: 3,
    size: POSE_SIZE,
};

/// The 2 × 1 error picture: e_p and e_a against t.
const ERROR_PICTURE: PanelLayout = PanelLayout {
    quantities: &ERRORS,
    legend: (0, LegendPosition::UpperRight),
    stem: "errors",
    columns: 1,
    size: STACK_SIZE,
};

/// Draws the picture `layout` of `curves`.
fn panels_picture(
    ctx: &Context<'_>,
    out: &mut Output,
    curves: &[Curve],
    layout: &PanelLayout,
    title: &str,
) -> Result<(), FigureError> {
    let (legend_panel, legend_at) = layout.legend;
    let panels: Vec<LinePlot> = layout
        .quantities
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let legend = if i == legend_panel {
                legend_at
            } else {
                LegendPosition::Hidden
            };
            panel(q, curves, legend, "")
        })
        .collect();
    out.picture(LinePlot::draw_panels(
        &ctx.dir.join(layout.stem),
        title,
        &panels,
        layout.columns,
        layout.size,
    ))
}

/// Index means of a curve's run as JSON.
fn curve_facts(c: &Curve) -> Value {
    let i = &c.indexes;
    json!({
        "run": c.run,
        "diverged": c.divergence.is_some(),
        "divergence_s": c.diverged_at(),
        "divergence_reason": c.divergence.as_ref().map(|d| d.1.clone()),
        "samples": i.samples,
        "e_p_mean_m": i.e_p_mean_m,
        "e_a_mean_deg": i.e_a_mean_deg,
        "u_n_mean": i.u_n_mean,
        "u_e_mean": i.u_e_mean,
        "e_p_max_m": i.e_p_max_m,
        "e_a_max_deg": i.e_a_max_deg,
    })
}

/// Fig 4.3: scenario A (no wind), run 0 of FC-ideal, FC and HC.
pub(crate) fn fig_4_3(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let ideal = load(SCENARIO_FC_IDEAL, None)?;
    let fc = load(SCENARIO_A, Some(ControllerKind::Fc))?;
    let hc = load(SCENARIO_A, Some(ControllerKind::Hc))?;
    (ctx.progress)("fig-4-3 running FC-ideal, FC, HC (run 0)");
    let curves = run_curves(&[
        Job::new(&ideal, 0, FC_IDEAL),
        Job::new(&fc, 0, FC),
        Job::new(&hc, 0, HC),
    ])?;
    write_data(ctx, out, &curves, false)?;
    panels_picture(
        ctx,
        out,
        &curves,
        &POSE_PICTURE,
        "Fig 4.3 – scenario A (no wind), run 0: position (top) and attitude (bottom)",
    )?;
    panels_picture(
        ctx,
        out,
        &curves,
        &ERROR_PICTURE,
        "Fig 4.3 (supplement) – scenario A, run 0: tracking errors",
    )?;

    let e = |k: usize| curves[k].indexes.e_p_mean_m;
    let (e_ideal, e_fc, e_hc) = (e(0), e(1), e(2));
    let ratio = e_fc / e_hc;
    out.check(Check::rule(
        "FC-ideal has the smallest mean e_p (run 0)",
        "FC-ideal ≈ best possible (Table 4.2: 0.010 m vs 0.042 / 0.041)",
        format!(
            "FC-ideal {} m, FC {} m, HC {} m",
            sig3(e_ideal),
            sig3(e_fc),
            sig3(e_hc)
        ),
        e_ideal < e_fc && e_ideal < e_hc,
    ));
    out.check(Check::rule(
        "FC and HC comparable in scenario A (mean e_p ratio FC/HC within 0.5–2)",
        "similar tracking (0.042 / 0.041 = 1.02)",
        format!("{ratio:.3}"),
        (0.5..=2.0).contains(&ratio),
    ));
    let any_div = curves.iter().any(|c| c.divergence.is_some());
    out.check(Check::rule(
        "no run diverges in scenario A",
        "references followed with very small steady-state errors",
        if any_div {
            "some run diverged".to_string()
        } else {
            "none diverged".to_string()
        },
        !any_div,
    ));
    out.note(format!(
        "Run 0 (seed {}) of {} (FC-ideal: 100 Hz, no delay, no noise), and of {} with FC and \
         with HC (100 Hz, 12 ms delay, Table 4.1 noise); {} s at a 1 ms plant step. Curves are \
         the true state at every controller sample (data.csv has all samples; the pictures show \
         at most {PLOT_POINTS} per curve). Angles are ZYX Euler angles, ψ unwrapped.",
        ideal.seed, SCENARIO_FC_IDEAL.file, SCENARIO_A.file, fc.loop_config.t_end
    ));
    out.note("errors.svg is not in the thesis: e_p and e_a of the same runs.");
    out.facts.insert(
        "runs".into(),
        json!({
            "FC-ideal": curve_facts(&curves[0]),
            "FC": curve_facts(&curves[1]),
            "HC": curve_facts(&curves[2]),
        }),
    );
    Ok(())
}

/// Fig 4.4: scenario B (wind), run 0 of FC and HC, plus the first diverging FC run if run 0
/// does not diverge.
pub(crate) fn fig_4_4(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let fc = load(SCENARIO_B, Some(ControllerKind::Fc))?;
    let hc = load(SCENARIO_B, Some(ControllerKind::Hc))?;
    let drag = drag_description(&fc.loop_config.wind);
    (ctx.progress)("fig-4-4 running FC and HC (run 0)");
    let mut curves = run_curves(&[Job::new(&fc, 0, FC), Job::new(&hc, 0, HC)])?;
    let scan_limit: u64 = if ctx.quick { 8 } else { 50 };
    let mut first_diverging: Option<(u64, f64)> = curves[0].diverged_at().map(|t| (0, t));
    let mut scanned = 1;
    if first_diverging.is_none() {
        for k in 1..scan_limit {
            (ctx.progress)(&format!("fig-4-4 scanning FC run {k}/{scan_limit}"));
            scanned = k + 1;
            let o = fc.run_one(k, false)?;
            if let Some(d) = o.divergence {
                first_diverging = Some((k, d.t));
                break;
            }
        }
        if let Some((k, _)) = first_diverging {
            let mut extra = run_curves(&[Job {
                sc: &fc,
                run: k,
                label: format!("FC run {k}"),
                key: format!("fc_run{k}"),
                color: 3,
            }])?;
            curves.append(&mut extra);
        }
    }
    if let Some(c) = curves.get_mut(0) {
        c.label = "FC run 0".into();
    }
    if let Some(c) = curves.get_mut(1) {
        c.label = "HC run 0".into();
    }
    write_data(ctx, out, &curves, true)?;
    panels_picture(
        ctx,
        out,
        &curves,
        &POSE_PICTURE,
        "Fig 4.4 – scenario B (wind): position (top) and attitude (bottom)",
    )?;
    panels_picture(
        ctx,
        out,
        &curves,
        &ERROR_PICTURE,
        "Fig 4.4 (supplement) – scenario B: tracking errors",
    )?;

    // Wind at the vehicle along HC's run 0 (the turbulence realisation is that of run 0 for
    // both controllers; only the vehicle's position differs).
    let hc_curve = &curves[1];
    let mut wind = LinePlot {
        title: "Scenario B: wind velocity at the vehicle (HC, run 0)".into(),
        x_label: "t [s]".into(),
        y_label: "wind velocity [m/s] (world frame)".into(),
        series: WIND
            .iter()
            .zip(["x", "y", "z"])
            .enumerate()
            .map(|(i, (q, name))| {
                Series::line(name, thinned(&hc_curve.trace, q.of, 3000)).with_color(i)
            })
            .collect(),
        legend: LegendPosition::UpperLeft,
        ..Default::default()
    };
    if let Some(g) = &hc.loop_config.wind.gust {
        wind.vlines.push(VLine {
            x: g.t_start,
            label: format!("gust onset {} s", g.t_start),
        });
    }
    out.picture(tiltlab_plot::line_plot(&ctx.dir.join("wind"), &wind))?;

    let fc0 = &curves[0];
    let hc0 = &curves[1];
    let times: Vec<String> = curves
        .iter()
        .filter_map(|c| c.diverged_at().map(|t| format!("{} at {t:.2} s", c.label)))
        .collect();
    let fc_div = first_diverging.is_some();
    out.check(Check::rule(
        "FC diverges in scenario B (first diverging FC run shown)",
        "FC diverges after just over 42 s",
        match first_diverging {
            Some((k, t)) => format!("FC run {k} diverges at {t:.2} s"),
            None => format!("no FC run diverged among runs 0..{scan_limit}"),
        },
        fc_div,
    ));
    out.check(Check::rule(
        "HC stays bounded in scenario B (run 0)",
        "HC position tracking almost invariant w.r.t. scenario A",
        match hc0.diverged_at() {
            Some(t) => format!("HC run 0 diverges at {t:.2} s"),
            None => format!(
                "bounded, mean e_p {} m, max e_p {} m",
                sig3(hc0.indexes.e_p_mean_m),
                sig3(hc0.indexes.e_p_max_m)
            ),
        },
        hc0.divergence.is_none(),
    ));
    if let Some((_, t)) = first_diverging {
        out.check(Check::rule(
            "FC divergence after the gust onset (25 s)",
            "just over 42 s (17 s after the gust)",
            format!("{t:.2} s"),
            t > 25.0,
        ));
    }
    out.note(format!(
        "{}: wind force law {drag} (read from the file). Run 0 of FC and HC, seed {}.",
        SCENARIO_B.file, fc.seed
    ));
    match first_diverging {
        Some((0, t)) => out.note(format!(
            "FC run 0 diverges (at {t:.2} s), so it is the FC run shown; no scan was needed."
        )),
        Some((k, t)) => out.note(format!(
            "FC run 0 does not diverge; the first diverging FC run of 0..{scan_limit} is run {k} \
             (at {t:.2} s), shown as 'FC run {k}' in red."
        )),
        None => out.note(format!(
            "No FC run among 0..{scan_limit} diverged ({scanned} scanned), unlike the thesis."
        )),
    }
    out.note(format!(
        "Divergence times: {} (thesis: FC diverges 'after just over 42 s'). A divergence is \
         the first controller sample outside the envelope (‖e_p‖ > 5 m, ‖v‖ > 20 m/s, \
         ‖ω‖ > 20 rad/s or e_a > 90°); a curve stops there and a dashed vertical line marks it. \
         The y axes fit the data up to 1 s before a divergence, so the blow-up leaves the panel.",
        if times.is_empty() {
            "none".to_string()
        } else {
            times.join(", ")
        }
    ));
    out.note(
        "wind.svg: the wind velocity (shear + Dryden + gust) at HC's position along run 0; \
         data.csv has it for every run shown (<key>_wind_*). errors.svg is not in the thesis.",
    );
    out.facts
        .insert("drag_law".into(), json!(drag_key(&fc.loop_config.wind)));
    out.facts.insert("fc_run0".into(), curve_facts(fc0));
    out.facts.insert("hc_run0".into(), curve_facts(hc0));
    out.facts.insert(
        "first_diverging_fc_run".into(),
        match first_diverging {
            Some((k, t)) => json!({"run": k, "divergence_s": t, "scanned_up_to": scan_limit}),
            None => json!({"run": null, "scanned": scanned, "scanned_up_to": scan_limit}),
        },
    );
    out.facts
        .insert("thesis_divergence_s".into(), json!("just over 42"));
    if let Some(c) = curves.get(2) {
        out.facts
            .insert("fc_shown_diverging_run".into(), curve_facts(c));
    }
    Ok(())
}

/// Least-squares fit e = c·s through the origin: `(c, R²)` with the centred R² (1 − SS_res /
/// Σ(e − ē)²).
pub(crate) fn fit_through_origin(slopes: &[f64], errors: &[f64]) -> (f64, f64) {
    let sxx: f64 = slopes.iter().map(|s| s * s).sum();
    let sxy: f64 = slopes.iter().zip(errors).map(|(s, e)| s * e).sum();
    let c = if sxx > 0.0 { sxy / sxx } else { f64::NAN };
    let mean = errors.iter().sum::<f64>() / errors.len().max(1) as f64;
    let ss_res: f64 = slopes
        .iter()
        .zip(errors)
        .map(|(s, e)| (e - c * s).powi(2))
        .sum();
    let ss_tot: f64 = errors.iter().map(|e| (e - mean).powi(2)).sum();
    let r2 = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        f64::NAN
    };
    (c, r2)
}

/// Whether `v` (ordered by increasing slope) is strictly monotone.
fn strictly_monotone(v: &[f64]) -> bool {
    let up = v.windows(2).all(|w| w[1] > w[0]);
    let down = v.windows(2).all(|w| w[1] < w[0]);
    v.len() >= 2 && (up || down)
}

/// Fig 4.5: scenario C (yaw ramps), FC-ideal, FC and HC; ψ and ψ − ψ_r, and the steady yaw error
/// per ramp slope.
pub(crate) fn fig_4_5(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let mut ideal = load(SCENARIO_C, Some(ControllerKind::Fc))?;
    ideal.loop_config.sensors = SensorConfig::IDEAL;
    let fc = load(SCENARIO_C, Some(ControllerKind::Fc))?;
    let hc = load(SCENARIO_C, Some(ControllerKind::Hc))?;
    let slopes: Vec<f64> = match &hc.spec.trajectory {
        TrajectorySpec::Ch4C { yaw_slopes_deg_s } => yaw_slopes_deg_s.clone(),
        _ => Vec::new(),
    };
    (ctx.progress)("fig-4-5 running FC-ideal, FC, HC (run 0)");
    let curves = run_curves(&[
        Job::new(&ideal, 0, FC_IDEAL),
        Job::new(&fc, 0, FC),
        Job::new(&hc, 0, HC),
    ])?;

    // data.csv: t, ψ_r, then ψ and ψ − ψ_r per architecture.
    let mut header = vec!["t_s".to_string(), "ref_yaw_deg".to_string()];
    for c in &curves {
        header.push(format!("{}_yaw_deg", c.key));
        header.push(format!("{}_yaw_err_deg", c.key));
    }
    let base = super::traces::longest(&curves).map_or(&[][..], |c| &c.trace[..]);
    let rows: Vec<Vec<f64>> = base
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let mut r = vec![b.t, b.delta_r.z.to_degrees()];
            for c in &curves {
                match c.trace.get(i) {
                    Some(s) => {
                        r.push(s.delta.z.to_degrees());
                        r.push(yaw_error_deg(s));
                    }
                    None => r.extend([f64::NAN, f64::NAN]),
                }
            }
            r
        })
        .collect();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    out.csv(&ctx.dir, "data.csv", &h, &rows)?;

    // Steady error per segment: mean of ψ − ψ_r over the segment's last 5 s.
    let windows: Vec<(f64, f64)> = (0..slopes.len())
        .map(|k| {
            let end = CH4_C_FIRST_RAMP_S + CH4_C_SEGMENT_S * (k as f64 + 1.0);
            (end - 5.0, end)
        })
        .collect();
    let steady: Vec<Vec<f64>> = curves
        .iter()
        .map(|c| {
            windows
                .iter()
                .map(|&(a, b)| {
                    let v: Vec<f64> = c
                        .trace
                        .iter()
                        .filter(|s| s.t >= a - 1e-9 && s.t <= b + 1e-9)
                        .map(yaw_error_deg)
                        .collect();
                    if v.is_empty() {
                        f64::NAN
                    } else {
                        v.iter().sum::<f64>() / v.len() as f64
                    }
                })
                .collect()
        })
        .collect();
    let mut srows = Vec::new();
    for (k, (&s, &(a, b))) in slopes.iter().zip(&windows).enumerate() {
        let mut r = vec![s, a, b];
        r.extend(steady.iter().map(|e| e[k]));
        srows.push(r);
    }
    let mut sh = vec![
        "slope_deg_s".to_string(),
        "window_start_s".to_string(),
        "window_end_s".to_string(),
    ];
    sh.extend(curves.iter().map(|c| format!("{}_steady_err_deg", c.key)));
    let sh: Vec<&str> = sh.iter().map(String::as_str).collect();
    out.csv(&ctx.dir, "steady_error.csv", &sh, &srows)?;

    let mut fits = serde_json::Map::new();
    let mut fit_lines = Vec::new();
    for (c, e) in curves.iter().zip(&steady) {
        // Order by slope for the monotonicity test.
        let mut pairs: Vec<(f64, f64)> = slopes.iter().copied().zip(e.iter().copied()).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (s_sorted, e_sorted): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
        let (coef, r2) = fit_through_origin(&s_sorted, &e_sorted);
        let mono = strictly_monotone(&e_sorted);
        let proportional = r2 >= 0.95 && mono;
        fits.insert(
            c.label.clone(),
            json!({
                "slopes_deg_s": s_sorted,
                "steady_error_deg": e_sorted,
                "c_s": coef,
                "r2": r2,
                "strictly_monotone": mono,
                "proportional": proportional,
                "diverged": c.divergence.is_some(),
            }),
        );
        let errs: Vec<String> = e_sorted.iter().map(|v| format!("{v:.4}")).collect();
        fit_lines.push(format!(
            "{}: errors [{}] deg, c = {:.5} s, R² = {:.4}, monotone {}",
            c.label,
            errs.join(", "),
            coef,
            r2,
            mono
        ));
        let what = format!(
            "{}: steady yaw error ∝ ramp slope (fit through 0: R² ≥ 0.95, strictly monotone)",
            c.label
        );
        let ours = format!(
            "e = {coef:.4} s × slope, R² = {r2:.4}, monotone {mono}; errors [{}] deg",
            errs.join(", ")
        );
        let agrees = if c.label == HC.name {
            Some(proportional)
        } else {
            None
        };
        out.check(Check::rule_or_none(
            what,
            "steady-state attitude error proportional to the ramp slope",
            ours,
            agrees,
        ));
    }
    out.json(
        &ctx.dir,
        "steady_error.json",
        &json!({
            "definition": "mean of ψ − ψ_r (deg) over the last 5 s of each constant-rate yaw segment; fit e = c·slope through the origin, centred R² = 1 − SS_res/Σ(e − ē)²",
            "segments": windows.iter().zip(&slopes).map(|(w, s)| json!({"slope_deg_s": s, "window_s": [w.0, w.1]})).collect::<Vec<_>>(),
            "first_ramp_s": CH4_C_FIRST_RAMP_S,
            "segment_s": CH4_C_SEGMENT_S,
            "corner_s": CH4_C_CORNER_S,
            "fits": Value::Object(fits.clone()),
        }),
    )?;

    // Picture: ψ (top) and ψ − ψ_r (bottom), averaging windows shaded.
    let yaw = Quantity {
        column: "yaw_deg",
        axis: "ψ (yaw) [deg]",
        of: |s| s.delta.z.to_degrees(),
        reference: Some(|s| s.delta_r.z.to_degrees()),
    };
    let err = Quantity {
        column: "yaw_err_deg",
        axis: "ψ − ψ_r [deg]",
        of: yaw_error_deg,
        reference: None,
    };
    let top = panel(&yaw, &curves, LegendPosition::UpperLeft, "");
    let mut bottom = panel(&err, &curves, LegendPosition::Hidden, "");
    bottom.bands = windows
        .iter()
        .zip(&slopes)
        .map(|(&(a, b), s)| Band {
            x0: a,
            x1: b,
            label: format!("{s} °/s"),
        })
        .collect();
    out.picture(LinePlot::draw_panels(
        &ctx.dir.join("plot"),
        "Fig 4.5 – scenario C (yaw ramps): ψ (top) and ψ − ψ_r (bottom); shaded: averaging windows",
        &[top, bottom],
        1,
        STACK_SIZE,
    ))?;

    out.note(format!(
        "{}: yaw ramps of {:?} °/s; ramp k at t ∈ [{} + {}k, {} + {}k] s with {} s smootherstep \
         rate corners at its start; roll and pitch constant at 7° once airborne. FC-ideal = FC \
         with 100 Hz sampling, no delay, no noise (SensorConfig::IDEAL). Run 0 each.",
        SCENARIO_C.file,
        slopes,
        CH4_C_FIRST_RAMP_S,
        CH4_C_SEGMENT_S,
        CH4_C_FIRST_RAMP_S + CH4_C_SEGMENT_S,
        CH4_C_SEGMENT_S,
        CH4_C_CORNER_S
    ));
    out.note(format!(
        "Steady yaw error = mean of ψ − ψ_r over each segment's last 5 s; least-squares fit \
         e = c·slope through the origin (c is an equivalent lag in s), centred R². {}",
        fit_lines.join("; ")
    ));
    out.note(format!(
        "For scale: the feedback delay is t_f = {} s; an otherwise exact tracker fed a \
         yaw measurement delayed by t_f holds ψ ahead of ψ_r by slope·t_f, i.e. c = +{} s \
         (negative c: ψ lags ψ_r).",
        fc.loop_config.sensors.delay_s, fc.loop_config.sensors.delay_s
    ));
    out.note(
        "The thesis states the proportionality for the attitude error in general and explains \
         it by the missing angular-rate reference in the feedback; FC feeds the flat-output \
         rates forward, so only HC's check is scored.",
    );
    out.facts
        .insert("steady_error_fits".into(), Value::Object(fits));
    out.facts.insert(
        "runs".into(),
        json!({
            "FC-ideal": curve_facts(&curves[0]),
            "FC": curve_facts(&curves[1]),
            "HC": curve_facts(&curves[2]),
        }),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_is_exact_on_a_line() {
        let (c, r2) = fit_through_origin(&[5.0, 10.0, 20.0], &[-0.5, -1.0, -2.0]);
        assert!((c + 0.1).abs() < 1e-12, "{c}");
        assert!((r2 - 1.0).abs() < 1e-12, "{r2}");
        assert!(strictly_monotone(&[-0.5, -1.0, -2.0]));
        assert!(!strictly_monotone(&[1.0, 1.0]));
    }
}
