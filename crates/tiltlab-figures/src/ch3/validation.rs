//! Fig 3.3: validation of the polytopes by "simulation" — the rigid-body model with the body
//! clamped (our analogue of the thesis's Gazebo experiment, docs/decisions.md, "Validation by simulation").

use nalgebra::Vector3;
use serde_json::json;
use tiltlab_model::dynamics::{RigidBody, clamped_wrench, control_wrench};
use tiltlab_polytope::hull::hull;
use tiltlab_polytope::slice::{Method, zero_moment_polytope};
use tiltlab_polytope::zonotope::{unconstrained_polytope, unconstrained_volume};

use super::fields::star;
use super::pictures::force_scene;
use crate::FigureError;
use crate::figure::rel_diff;
use crate::figure::{Check, Context, Output};
use crate::meshes::{GREEN, polytope_mesh};
use tiltlab_plot::scene3d;

/// Validation configuration (deg), Fig 3.3's caption.
const ALPHA_DEG: f64 = 20.0;
/// Validation configuration (deg), Fig 3.3's caption.
const BETA_DEG: f64 = 10.0;

/// A body-frame wrench (force N, moment N·m).
type Wrench = (Vector3<f64>, Vector3<f64>);

/// The "measured" wrenches for the inputs `inputs`.
fn measure(
    p: &tiltlab_model::Platform,
    body: &RigidBody,
    inputs: &[Vec<f64>],
) -> Result<Vec<Wrench>, FigureError> {
    inputs
        .iter()
        .map(|u| Ok(clamped_wrench(p, body, u)?))
        .collect()
}

/// Mesh colour of the "measured" polytopes (edges drawn at 45 % of it).
const BRIGHT_RED: (u8, u8, u8) = (255, 0, 0);

/// A relative difference for a title: "0" when exactly zero.
fn fmt_rel(r: f64) -> String {
    if r == 0.0 {
        "0".into()
    } else {
        format!("{r:.1e}")
    }
}

/// Fig 3.3: theory vs clamped-body measurement for F𝒰 (a) and F_B (b) at α = 20°, β = 10°.
pub(crate) fn fig_3_3(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let p = star(6, ALPHA_DEG, BETA_DEG)?;
    let body = RigidBody::of_platform(&p)?;
    let n = p.n_rotors();
    let umax = p.u_max().clone();

    // (a) every vertex of the input box [0, ū]^n
    (ctx.progress)("(a) box vertices");
    let box_inputs: Vec<Vec<f64>> = (0u32..(1u32 << n))
        .map(|mask| {
            (0..n)
                .map(|k| if mask & (1 << k) != 0 { umax[k] } else { 0.0 })
                .collect()
        })
        .collect();
    let wa = measure(&p, &body, &box_inputs)?;
    let fa: Vec<Vector3<f64>> = wa.iter().map(|w| w.0).collect();
    let (meas_a, info_a) = hull(&fa)?;
    let theory_a = unconstrained_polytope(&p)?;
    let v_theory_a = unconstrained_volume(&p);
    let v_meas_a = meas_a.volume();
    let rel_a = rel_diff(v_meas_a, v_theory_a);

    // (b) vertices of the zero-moment input slice U ∩ ker M
    (ctx.progress)("(b) zero-moment slice vertices");
    let zm = zero_moment_polytope(&p, Method::Exact)?;
    let wb = measure(&p, &body, &zm.input_vertices)?;
    let fb: Vec<Vector3<f64>> = wb.iter().map(|w| w.0).collect();
    let (meas_b, info_b) = hull(&fb)?;
    let v_theory_b = zm.polytope.volume();
    let v_meas_b = meas_b.volume();
    let rel_b = rel_diff(v_meas_b, v_theory_b);
    let tau_max = wb.iter().map(|w| w.1.norm()).fold(0.0, f64::max);
    // moment scale: the largest moment a single rotor at full input produces
    let tau_scale = (0..n)
        .map(|k| p.moment_matrix().column(k).norm() * umax[k])
        .fold(0.0, f64::max);
    // force agreement vertex by vertex against F u
    let mut force_dev: f64 = 0.0;
    for (u, w) in box_inputs
        .iter()
        .zip(&wa)
        .chain(zm.input_vertices.iter().zip(&wb))
    {
        let (f, _) = control_wrench(&p, u)?;
        force_dev = force_dev.max((f - w.0).norm());
    }
    let f_scale = fa.iter().map(|f| f.norm()).fold(0.0, f64::max);

    out.json(
        &ctx.dir,
        "data.json",
        &json!({
            "alpha_deg": ALPHA_DEG,
            "beta_deg": BETA_DEG,
            "a_unconstrained": {
                "inputs": box_inputs.len(),
                "V_theory_N3": v_theory_a,
                "V_theory_hull_of_exact_zonotope_N3": theory_a.volume(),
                "V_measured_N3": v_meas_a,
                "relative_difference": rel_a,
                "measured_hull_route": format!("{:?}", info_a.route),
                "measured_hull_vertices": meas_a.vertices().len(),
                "thesis_relative_difference": "< 1 ‰ (text), < 1 % (caption)",
            },
            "b_zero_moment": {
                "inputs": zm.input_vertices.len(),
                "V_theory_N3": v_theory_b,
                "V_measured_N3": v_meas_b,
                "relative_difference": rel_b,
                "measured_hull_route": format!("{:?}", info_b.route),
                "measured_hull_vertices": meas_b.vertices().len(),
                "max_measured_moment_norm_Nm": tau_max,
                "moment_scale_Nm": tau_scale,
                "max_measured_moment_relative": tau_max / tau_scale,
                "thesis_relative_difference": "~1 %",
            },
            "max_force_deviation_from_Fu_N": force_dev,
            "force_scale_N": f_scale,
        }),
    )?;

    let theory_b = &zm.polytope;
    // theory: translucent faces without edges; measured: red edges only, so that coinciding
    // boundaries show the red outline on the green faces
    let face = |p: &tiltlab_polytope::Polytope, label: &str| {
        let mut m = polytope_mesh(p, GREEN, 0.35, label);
        m.draw_edges = false;
        m
    };
    // the plot layer darkens edges to 45 % of the mesh colour: a saturated red keeps them red
    let measured_a = polytope_mesh(&meas_a, BRIGHT_RED, 0.12, "measured (clamped body)");
    let measured_b = polytope_mesh(&meas_b, BRIGHT_RED, 0.12, "measured (clamped body)");
    out.picture(scene3d(
        &ctx.dir.join("a"),
        &force_scene(
            &format!(
                "Fig 3.3a: F_U, theory vs clamped body (α = 20°, β = 10°): ΔV/V = {}",
                fmt_rel(rel_a)
            ),
            vec![face(&theory_a, "theory (zonotope)"), measured_a],
        ),
    ))?;
    out.picture(scene3d(
        &ctx.dir.join("b"),
        &force_scene(
            &format!(
                "Fig 3.3b: F_B, theory vs clamped body (α = 20°, β = 10°): ΔV/V = {}",
                fmt_rel(rel_b)
            ),
            vec![face(theory_b, "theory F(U ∩ ker M)"), measured_b],
        ),
    ))?;

    out.check(Check::rule(
        "Fig 3.3a: relative volume difference theory vs measurement (F_U)",
        "< 1 ‰ (text; the caption says < 1 %)",
        fmt_rel(rel_a),
        rel_a < 1e-3,
    ));
    out.check(Check::rule("Fig 3.3b: relative volume difference theory vs measurement (F_B)", "~1 %", format!("{rel_b:.2e} (within the thesis's 1 %; far below it since our plant is the model itself)"), rel_b < 1e-2));
    out.check(Check::rule(
        "Fig 3.3b: the zero-moment inputs produce no moment",
        "zero torque",
        format!(
            "max ‖τ‖ = {tau_max:.2e} N·m ({:.1e} of one rotor's full moment)",
            tau_max / tau_scale
        ),
        tau_max <= 1e-9 * tau_scale,
    ));
    out.note(
        "Our analogue of the Gazebo test (docs/decisions.md): the rigid-body model (1.17) with the body clamped at rest \
         (tiltlab_model::dynamics::clamped_wrench reads f = m(v̇ + g e₃), τ = J ω̇). (a) all 2⁶ = 64 vertices of the \
         input box; (b) the vertices of the zero-moment input slice 𝒰 ∩ ker M. The measured forces are hulled \
         (validated parry hull) and compared with the exact zonotope volume (a) and the exact F_B (b). Our plant \
         is the model itself, so the differences are round-off (~1e−15), not the thesis's 0.1–1 % (Gazebo's \
         physics and solver); the caption of Fig 3.3a says \"< 1 %\" while the text says \"< 1 ‰\".",
    );
    out.facts.insert("rel_volume_diff_a".into(), json!(rel_a));
    out.facts.insert("rel_volume_diff_b".into(), json!(rel_b));
    Ok(())
}
