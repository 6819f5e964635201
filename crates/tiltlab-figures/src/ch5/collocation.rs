//! Fig B.1: the collocated contraction metric S(x) of App. B at successive refinement steps,
//! drawn as ellipse fields.

use nalgebra::{DMatrix, DVector};
use serde_json::json;
use tiltlab_collocation::fig_b1::{FIG_B1_RHO, FIG_B1_SUPPORT_RADIUS, margin_table};
use tiltlab_collocation::{CollocatedMetric, RefinementStep, fig_b1_setup, metric_ellipse, refine};

use crate::FigureError;
use crate::figure::sig3;
use crate::figure::{Check, Context, Output, fmt_f64};
use tiltlab_plot::ellipses::{
    DotLayer, DotStyle, EllipseGlyph, EllipsePanel, LegendItem, ellipse_panels,
};
use tiltlab_plot::{LegendPosition, LinePlot, Series};

/// Growth steps in quick mode (the full run uses the setup's 8).
const QUICK_STEPS: usize = 2;
/// Largest semi-axis in the final frame, as a fraction of the frame spacing.
const FINAL_SEMI_AXIS: f64 = 0.45;

/// Palette indices of the picture.
const C_ELLIPSE: usize = 0;
const C_NODE: usize = 7;
const C_NEW: usize = 1;
const C_NEXT: usize = 3;

fn xy(v: &DVector<f64>) -> (f64, f64) {
    (
        v.get(0).copied().unwrap_or(f64::NAN),
        v.get(1).copied().unwrap_or(f64::NAN),
    )
}

/// Extreme eigenvalues of a symmetric 2 × 2 matrix.
fn eig2(s: &DMatrix<f64>) -> (f64, f64) {
    let (a, b, d) = (s[(0, 0)], 0.5 * (s[(0, 1)] + s[(1, 0)]), s[(1, 1)]);
    let mean = 0.5 * (a + d);
    let rad = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    (mean - rad, mean + rad)
}

/// Nodes of `step` that were not nodes of the step before.
fn new_nodes(steps: &[RefinementStep], k: usize) -> Vec<DVector<f64>> {
    if k == 0 {
        return Vec::new();
    }
    steps[k - 1].added_next.clone()
}

/// Fig B.1: ellipse fields of S(x) at every refinement step, margins per step.
pub(crate) fn fig_b_1(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let mut setup = fig_b1_setup()?;
    if ctx.quick {
        setup.params.max_steps = QUICK_STEPS;
    }
    (ctx.progress)("fig-b-1 collocation and refinement");
    let metric = CollocatedMetric::build(
        setup.map,
        setup.problem.clone(),
        &setup.initial_nodes,
        setup.settings,
    )?;
    let outcome = refine(metric, &setup.samples, &setup.frame_points, &setup.params)?;
    let steps = &outcome.steps;
    let (Some(first), Some(last)) = (steps.first(), steps.last()) else {
        return Err(FigureError::Collocation(
            tiltlab_collocation::CollocationError::Dimension {
                what: "refinement steps (at least one)",
                expected: 1,
                got: 0,
            },
        ));
    };
    let frame_spacing = setup.domain.spacing(11).first().copied().unwrap_or(0.4);
    // The ellipse level r: the final frame's largest semi-axis is FINAL_SEMI_AXIS · spacing.
    let final_lmin = last
        .frame_metrics
        .iter()
        .map(|s| eig2(s).0)
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let level = FINAL_SEMI_AXIS * frame_spacing * final_lmin.sqrt();

    // Per-frame data and glyphs.
    let mut frame_rows: Vec<Vec<f64>> = Vec::new();
    let mut node_rows: Vec<Vec<String>> = Vec::new();
    let mut panels: Vec<EllipsePanel> = Vec::new();
    let mut non_pd: Vec<usize> = Vec::new();
    let mut frame_change: Vec<f64> = Vec::new();
    let table = margin_table(steps);
    for (k, step) in steps.iter().enumerate() {
        let mut ellipses = Vec::new();
        let mut bad = Vec::new();
        for (p, s) in setup.frame_points.iter().zip(&step.frame_metrics) {
            let (lmin, lmax) = eig2(s);
            let c = xy(p);
            let (major, minor, angle) = match metric_ellipse(s, level) {
                Ok(e) => {
                    ellipses.push(EllipseGlyph {
                        center: c,
                        semi_axes: (e.semi_axes[0], e.semi_axes[1]),
                        angle: e.angle,
                    });
                    (e.semi_axes[0], e.semi_axes[1], e.angle)
                }
                Err(_) => {
                    bad.push(c);
                    (f64::NAN, f64::NAN, f64::NAN)
                }
            };
            frame_rows.push(vec![
                k as f64,
                c.0,
                c.1,
                s[(0, 0)],
                0.5 * (s[(0, 1)] + s[(1, 0)]),
                s[(1, 1)],
                lmin,
                lmax,
                major,
                minor,
                angle,
            ]);
        }
        non_pd.push(bad.len());
        frame_change.push(if k == 0 {
            f64::NAN
        } else {
            steps[k - 1]
                .frame_metrics
                .iter()
                .zip(&step.frame_metrics)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
        });
        let fresh = new_nodes(steps, k);
        let is_new = |x: &DVector<f64>| fresh.iter().any(|y| (x - y).norm() == 0.0);
        for n in &step.nodes {
            let (a, b) = xy(n);
            let kind = if is_new(n) { "new" } else { "node" };
            node_rows.push(vec![k.to_string(), fmt_f64(a), fmt_f64(b), kind.into()]);
        }
        for n in &step.added_next {
            let (a, b) = xy(n);
            node_rows.push(vec![k.to_string(), fmt_f64(a), fmt_f64(b), "next".into()]);
        }
        let old: Vec<(f64, f64)> = step.nodes.iter().filter(|n| !is_new(n)).map(xy).collect();
        let r = &step.report;
        panels.push(EllipsePanel {
            title: format!(
                "step {k}: N = {}, min λ(S) = {}, −max λ(L_ρS) = {}",
                step.nodes.len(),
                sig3(r.pd_margin),
                sig3(r.contraction_margin)
            ),
            x_label: "x₁".into(),
            y_label: "x₂".into(),
            x_range: (-2.25, 2.25),
            y_range: (-2.25, 2.25),
            ellipses,
            ellipse_color: C_ELLIPSE,
            dots: vec![
                DotLayer {
                    label: "collocation nodes".into(),
                    points: old,
                    color: C_NODE,
                    radius: 3,
                    style: DotStyle::Filled,
                },
                DotLayer {
                    label: "new at this step".into(),
                    points: fresh.iter().map(xy).collect(),
                    color: C_NEW,
                    radius: 6,
                    style: DotStyle::Filled,
                },
                DotLayer {
                    label: "chosen for the next step".into(),
                    points: step.added_next.iter().map(xy).collect(),
                    color: C_NEXT,
                    radius: 7,
                    style: DotStyle::Ring,
                },
                DotLayer {
                    label: "S not positive definite".into(),
                    points: bad,
                    color: C_NEXT,
                    radius: 7,
                    style: DotStyle::Cross,
                },
            ],
        });
    }
    let legend = vec![
        LegendItem::Ellipse {
            color: C_ELLIPSE,
            label: format!("{{x + ξ : ξᵀS(x)ξ = r²}}, r = {}", sig3(level)),
        },
        LegendItem::Dot {
            color: C_NODE,
            style: DotStyle::Filled,
            label: "collocation nodes".into(),
        },
        LegendItem::Dot {
            color: C_NEW,
            style: DotStyle::Filled,
            label: "added at this step".into(),
        },
        LegendItem::Dot {
            color: C_NEXT,
            style: DotStyle::Ring,
            label: "chosen next (max residual)".into(),
        },
        LegendItem::Dot {
            color: C_NEXT,
            style: DotStyle::Cross,
            label: "S(x) not positive definite".into(),
        },
    ];
    let columns = 3;
    let rows = panels.len().div_ceil(columns);
    out.picture(ellipse_panels(
        &ctx.dir.join("plot"),
        "Fig B.1 – collocated contraction metric S(x) at successive refinement steps",
        &panels,
        &legend,
        columns,
        (1650, 80 + 530 * rows as u32),
    ))?;

    // Data.
    let margin_rows: Vec<Vec<f64>> = table
        .iter()
        .enumerate()
        .map(|(k, (n, pd, cm, res))| {
            vec![
                k as f64,
                *n as f64,
                *pd,
                *cm,
                *res,
                frame_change[k],
                non_pd[k] as f64,
            ]
        })
        .collect();
    out.csv(
        &ctx.dir,
        "margins.csv",
        &[
            "step",
            "N",
            "pd_margin",
            "contraction_margin",
            "max_residual",
            "max_frame_change",
            "non_pd_frame_points",
        ],
        &margin_rows,
    )?;
    out.csv(
        &ctx.dir,
        "frames.csv",
        &[
            "step",
            "x1",
            "x2",
            "s11",
            "s12",
            "s22",
            "lambda_min",
            "lambda_max",
            "semi_major",
            "semi_minor",
            "angle_rad",
        ],
        &frame_rows,
    )?;
    out.csv_cells(
        &ctx.dir,
        "nodes.csv",
        &["step", "x1", "x2", "kind"],
        &node_rows,
    )?;
    let kernel = setup.problem.kernel();
    out.json(
        &ctx.dir,
        "margins.json",
        &json!({
            "map": "f(x) = (0.5 x₁ + 0.2 sin x₂, 0.4 x₂ + 0.1 x₁²) (docs/decisions.md A5)",
            "domain": [setup.domain.lower(), setup.domain.upper()],
            "rho": FIG_B1_RHO,
            "C": "I",
            "kernel": format!("Wendland ψ_{{{},3}}", kernel.l()),
            "support_radius": FIG_B1_SUPPORT_RADIUS,
            "initial_grid": "5 × 5 (h₀ = 1)",
            "sample_grid": "41 × 41",
            "frame_grid": "11 × 11",
            "points_per_step": setup.params.points_per_step,
            "growth_steps": setup.params.max_steps,
            "status": format!("{:?}", outcome.status),
            "ellipse_level_r": level,
            "steps": steps.iter().enumerate().map(|(k, s)| {
                let r = &s.report;
                json!({
                    "step": k,
                    "N": s.nodes.len(),
                    "pd_margin": r.pd_margin,
                    "pd_worst_at": r.pd_worst_at.as_slice(),
                    "contraction_margin": r.contraction_margin,
                    "contraction_worst_at": r.contraction_worst_at.as_slice(),
                    "max_residual": r.max_residual,
                    "max_residual_at": r.max_residual_at.as_slice(),
                    "certified": r.pd_margin > 0.0 && r.contraction_margin > 0.0,
                    "solve_route": format!("{:?}", s.solve.route),
                    "min_pivot_ratio": s.solve.min_pivot_ratio,
                    "max_frame_change": frame_change[k],
                    "non_pd_frame_points": non_pd[k],
                })
            }).collect::<Vec<_>>(),
        }),
    )?;

    // Margins against N.
    let pts = |col: usize| -> Vec<(f64, f64)> {
        table
            .iter()
            .map(|row| {
                let v = match col {
                    1 => row.1,
                    2 => row.2,
                    _ => row.3,
                };
                (row.0 as f64, v)
            })
            .collect()
    };
    out.picture(tiltlab_plot::line_plot(
        &ctx.dir.join("margins"),
        &LinePlot {
            title: "Fig B.1 (supplement) – certificate margins and residual per refinement step"
                .into(),
            x_label: "collocation nodes N".into(),
            y_label: "margin / residual [–]".into(),
            series: vec![
                Series {
                    label: "min over Y of λ_min(S) (> 0: positive definite)".into(),
                    points: pts(1),
                    style: tiltlab_plot::SeriesStyle::LineAndMarkers,
                    color: Some(0),
                },
                Series {
                    label: "−max over Y of λ_max(L_ρ(S)) (> 0: contracting)".into(),
                    points: pts(2),
                    style: tiltlab_plot::SeriesStyle::LineAndMarkers,
                    color: Some(2),
                },
                Series {
                    label: "max over Y of ‖L_ρ(S) + ρ²C‖ (residual)".into(),
                    points: pts(3),
                    style: tiltlab_plot::SeriesStyle::LineAndMarkers,
                    color: Some(3),
                },
                Series::reference(
                    "0",
                    vec![(table[0].0 as f64, 0.0), (last.nodes.len() as f64, 0.0)],
                ),
            ],
            size: (1100, 700),
            legend: LegendPosition::LowerRight,
            ..Default::default()
        },
    ))?;

    // Checks.
    let (r0, rl) = (&first.report, &last.report);
    out.check(Check::rule("final refinement step certified: min λ_min S > 0 and −max λ_max L_ρ(S) > 0 on the 41 × 41 samples", "converges toward an accurate contraction metric (no numbers printed)", format!(
            "step {}: N = {}, pd margin {}, contraction margin {}",
            steps.len() - 1,
            last.nodes.len(),
            sig3(rl.pd_margin),
            sig3(rl.contraction_margin)
        ), rl.pd_margin > 0.0 && rl.contraction_margin > 0.0));
    out.check(Check::qualitative(
        "the sparse start (5 × 5) is not yet a certified metric",
        "begins with a sparse regular grid (certificate status not stated)",
        format!(
            "step 0: pd margin {}, contraction margin {}, {} of {} frame points not PD",
            sig3(r0.pd_margin),
            sig3(r0.contraction_margin),
            non_pd[0],
            setup.frame_points.len()
        ),
    ));
    let monotone = table.windows(2).all(|w| w[1].3 <= w[0].3);
    out.check(Check::rule(
        "max residual ‖L_ρ(S) + ρ²C‖_F decreases from the first to the last step",
        "the quality of the metric approximation improves",
        format!(
            "{} → {} ({})",
            sig3(r0.max_residual),
            sig3(rl.max_residual),
            if monotone {
                "monotone"
            } else {
                "not monotone step by step"
            }
        ),
        rl.max_residual < r0.max_residual,
    ));
    if steps.len() >= 3 {
        let (c1, cl) = (frame_change[1], frame_change[steps.len() - 1]);
        out.check(Check::rule("the ellipse field settles: max_frame ‖S_k − S_(k−1)‖_F at the last step below the first step's", "ellipse fields become increasingly regular and smooth", format!("{} → {}", sig3(c1), sig3(cl)), cl < c1));
    }
    out.note(
        "System, domain, grids, ρ and C of Fig B.1 are not given in the thesis (notes A7); ours \
         (collocation::fig_b1): the map f(x) = (0.5x₁ + 0.2 sin x₂, 0.4x₂ + 0.1x₁²) on \
         Ω = [−2, 2]², ρ = 0.9, C = I, Wendland ψ_{5,3} with support radius R = 2 (= 2h₀, on \
         purpose below the notes' 5–8 h₀ so that the sparse start fails visibly), start 5 × 5 \
         (h₀ = 1), 4 nodes per step at the largest residual ‖L_ρ(S)(y) + ρ²C‖_F over the 41 × 41 \
         samples (δ_min = h₀/4, new-node separation h₀/2), bordered-Cholesky growth, 8 steps.",
    );
    out.note(format!(
        "Solved equation L_ρ(S)(x) = Df(x)ᵀS(f(x))Df(x) − ρ²S(x) = −ρ²C (the printed (B.2) has \
         a sign slip). Ellipses: {{x + ξ : ξᵀS(x)ξ = r²}} at the 11 × 11 frame points, semi-axes \
         r/√λᵢ along S's eigenvectors, one level r = {} for every frame (the final frame's \
         largest semi-axis is {} of the frame spacing {}); red crosses mark frame points where \
         S is not positive definite (no ellipse). Margins are over the 41 × 41 samples, a \
         pointwise check, not a proof between samples.",
        sig3(level),
        FINAL_SEMI_AXIS,
        sig3(frame_spacing)
    ));
    out.note(
        "margins.csv: per step N, pd_margin = min λ_min S, contraction_margin = −max λ_max L_ρ(S), \
         max_residual, the largest frame-to-frame change ‖S_k − S_(k−1)‖_F and the non-PD frame \
         points; margins.json adds the worst locations; frames.csv: S and its ellipse at every \
         frame point; nodes.csv: nodes per step (kind node/new/next). margins.svg plots the \
         margins against N. Solve timings are left out (not deterministic).",
    );
    Ok(())
}
