//! The 3-D pictures of Chapter 2: F_B with the hover plane (Fig 2.2b–c), the extra-hovering
//! polytopes and the UAV frame (Fig 2.6), and the pyramid decomposition of §2.6 (Fig 2.7).

use nalgebra::Vector3;
use serde_json::{Value, json};
use tiltlab_polytope::Halfspace;
use tiltlab_polytope::closed_form::{self, HoverCase};

use super::family::{G, General, REPRESENTATIVE, case_letter, general, hex, platform, worst_rel};
use crate::FigureError;
use crate::figure::{Check, Context, Output};
use crate::meshes::{BLUE, GREEN, ORANGE, RED, plane_mesh, polytope_mesh};
use tiltlab_plot::{Mesh, Scene3d, scene3d};

/// Identities checked to round-off: relative gap (ψ: degrees) below which two routes agree.
const ROUND_OFF_RTOL: f64 = 1e-9;

type V3 = [f64; 3];

/// Axis descriptions of force-space scenes.
fn force_axes() -> [String; 3] {
    ["f_x [N]".into(), "f_y [N]".into(), "f_z [N]".into()]
}

/// Half-width of a hover plane covering the horizontal extent of `g`'s F_B (N).
fn plane_half_width(g: &General) -> f64 {
    let ext =
        g.fb.vertices()
            .iter()
            .map(|v| v.x.abs().max(v.y.abs()))
            .fold(0.0, f64::max);
    (ext * 1.1).max(1.0)
}

/// The hover plane mesh of `g`.
fn hover_plane(g: &General) -> Mesh {
    plane_mesh(
        g.weight,
        plane_half_width(g),
        BLUE,
        0.22,
        "hover plane f_z = mg",
    )
}

/// Draws F_B (green) with the hover plane at `alpha_deg` to `<stem>.svg/png` and writes
/// `<stem>.obj` (Fig 2.2 b–c).
pub(super) fn fb_with_plane(
    ctx: &Context<'_>,
    out: &mut Output,
    stem: &str,
    alpha_deg: f64,
    title: &str,
) -> Result<General, FigureError> {
    let g = general(alpha_deg, G)?;
    let scene = Scene3d {
        title: title.to_string(),
        axis_labels: force_axes(),
        meshes: vec![
            polytope_mesh(&g.fb, GREEN, 0.35, "F_B (zero-moment control forces)"),
            hover_plane(&g),
        ],
        ..Default::default()
    };
    out.picture(scene3d(&ctx.dir.join(stem), &scene))?;
    out.text(&ctx.dir, &format!("{stem}.obj"), &g.fb.to_obj())?;
    Ok(g)
}

/// F_B split at the hover plane: the part below (pale) and the extra-hovering part (green).
fn split_meshes(g: &General) -> Result<Vec<Mesh>, FigureError> {
    let below = g.fb.clip(&Halfspace::new(Vector3::z(), g.weight)?)?;
    let mut meshes = vec![polytope_mesh(
        &below,
        (150, 200, 160),
        0.12,
        "F_B below the hover plane",
    )];
    if !g.above.is_empty() {
        meshes.push(polytope_mesh(
            &g.above,
            GREEN,
            0.5,
            "extra-hovering part f_z ≥ mg",
        ));
    }
    meshes.push(hover_plane(g));
    Ok(meshes)
}

// ---------------------------------------------------------------------------------------------
// Small mesh builders (prisms, cones, arrows, discs) for the frame picture.
// ---------------------------------------------------------------------------------------------

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn sub(a: V3, b: V3) -> V3 {
    add(a, scale(b, -1.0))
}

/// Unit vectors `(u, w)` perpendicular to the unit `d` and to each other.
fn perp_basis(d: V3) -> (V3, V3) {
    let d = Vector3::from(d);
    let a = if d.x.abs() < 0.6 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = (a - d * d.dot(&a)).normalize();
    let w = d.cross(&u);
    ([u.x, u.y, u.z], [w.x, w.y, w.z])
}

/// A ring of `n` points of radius `r` around `c` in the plane ⟂ `d` (unit).
fn ring(c: V3, d: V3, r: f64, n: usize) -> Vec<V3> {
    let (u, w) = perp_basis(d);
    (0..n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            add(c, add(scale(u, r * t.cos()), scale(w, r * t.sin())))
        })
        .collect()
}

/// Unit vector of `v` (zero stays zero).
fn unit(v: V3) -> V3 {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 { scale(v, 1.0 / n) } else { v }
}

/// Faces of an `n`-gonal prism of radius `r` from `a` to `b`.
fn prism(a: V3, b: V3, r: f64, n: usize) -> Vec<Vec<V3>> {
    let d = unit(sub(b, a));
    let ra = ring(a, d, r, n);
    let rb = ring(b, d, r, n);
    let mut faces: Vec<Vec<V3>> = (0..n)
        .map(|k| {
            let k1 = (k + 1) % n;
            vec![ra[k], ra[k1], rb[k1], rb[k]]
        })
        .collect();
    faces.push(ra.iter().rev().copied().collect());
    faces.push(rb);
    faces
}

/// Faces of an `n`-gonal cone with base centre `base`, radius `r` and apex `tip`.
fn cone(base: V3, tip: V3, r: f64, n: usize) -> Vec<Vec<V3>> {
    let d = unit(sub(tip, base));
    let rb = ring(base, d, r, n);
    let mut faces: Vec<Vec<V3>> = (0..n).map(|k| vec![rb[k], rb[(k + 1) % n], tip]).collect();
    faces.push(rb.iter().rev().copied().collect());
    faces
}

/// An arrow from `from` along `dir` (unit) of length `len` (shaft radius `r`).
fn arrow(from: V3, dir: V3, len: f64, r: f64) -> Vec<Vec<V3>> {
    let head = (len * 0.3).min(len);
    let neck = add(from, scale(dir, len - head));
    let tip = add(from, scale(dir, len));
    let mut faces = prism(from, neck, r, 8);
    faces.extend(cone(neck, tip, 2.6 * r, 12));
    faces
}

/// The frame picture of Fig 2.6 (bottom): hub, arms to the rotor positions, propeller discs and
/// green thrust-direction arrows along the spinning axes z_Pi (2.1).
fn frame_scene(alpha_deg: f64, letter: &str) -> Result<Scene3d, FigureError> {
    let plat = platform(alpha_deg, G)?;
    let pos = plat.rotor_positions();
    let axes = plat.rotor_axes();
    let arm_r = 0.012;
    let mut arms = prism([0.0, 0.0, -0.015], [0.0, 0.0, 0.015], 0.07, 6);
    let mut discs = Vec::new();
    let mut arrows = Vec::new();
    for i in 0..plat.n_rotors() {
        let p = [pos[(0, i)], pos[(1, i)], pos[(2, i)]];
        let z = [axes[(0, i)], axes[(1, i)], axes[(2, i)]];
        arms.extend(prism([0.0, 0.0, 0.0], p, arm_r, 6));
        discs.push(ring(add(p, scale(z, 0.03)), z, 0.12, 24));
        arrows.extend(arrow(add(p, scale(z, 0.03)), z, 0.24, 0.007));
    }
    let body_z = arrow([0.0, 0.0, 0.015], [0.0, 0.0, 1.0], 0.2, 0.005);
    Ok(Scene3d {
        title: format!(
            "Fig 2.6 (bottom, {letter}): frame at α = {alpha_deg}° — thrust directions z_Pi"
        ),
        axis_labels: ["x_B [m]".into(), "y_B [m]".into(), "z_B [m]".into()],
        meshes: vec![
            Mesh {
                faces: arms,
                rgb: (90, 90, 95),
                alpha: 0.95,
                draw_edges: false,
                label: "hub and arms (ℓ = 0.385 m)".into(),
            },
            Mesh {
                faces: discs,
                rgb: (170, 170, 180),
                alpha: 0.3,
                draw_edges: true,
                label: "propeller discs".into(),
            },
            Mesh {
                faces: arrows,
                rgb: GREEN,
                alpha: 0.95,
                draw_edges: false,
                label: "propeller forces along z_Pi".into(),
            },
            Mesh {
                faces: body_z,
                rgb: (40, 90, 200),
                alpha: 0.9,
                draw_edges: false,
                label: "body axis z_B".into(),
            },
        ],
        elevation_deg: 35.0,
        ..Default::default()
    })
}

/// Fig 2.6: for α in cases A, B, C, F_B split at the hover plane and the frame.
pub(super) fn fig_2_6(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let mut cases = Vec::new();
    for (case, a) in REPRESENTATIVE {
        let letter = case_letter(case).to_lowercase();
        (ctx.progress)(&format!("case {} (α = {a}°)", case_letter(case)));
        let p = hex(a, G)?;
        let found = closed_form::hover_case(&p);
        let g = general(a, G)?;
        let v_fbh_cf = closed_form::v_fbh(&p);
        let scene = Scene3d {
            title: format!(
                "Fig 2.6 ({}): case {}, α = {a}°, V_FBh = {:.0} of V_FB = {:.0} N³",
                case_letter(case),
                case_letter(case),
                g.metrics.v_fbh,
                g.metrics.v_fb
            ),
            axis_labels: force_axes(),
            meshes: split_meshes(&g)?,
            ..Default::default()
        };
        out.picture(scene3d(&ctx.dir.join(format!("polytope_{letter}")), &scene))?;
        out.text(
            &ctx.dir,
            &format!("extra_hovering_{letter}.obj"),
            &g.above.to_obj(),
        )?;
        out.picture(scene3d(
            &ctx.dir.join(format!("frame_{letter}")),
            &frame_scene(a, case_letter(case))?,
        ))?;
        let rel = worst_rel(std::iter::once((v_fbh_cf, g.metrics.v_fbh)), 1e-6);
        out.check(Check::rule(
            format!(
                "V_FBh (2.12) vs exact clip of F_B, case {}, α = {a}°",
                case_letter(case)
            ),
            format!("{v_fbh_cf:.3} N³ ((2.12))"),
            format!("{:.3} N³ (clip)", g.metrics.v_fbh),
            rel < ROUND_OFF_RTOL,
        ));
        out.check(Check::rule(
            format!("α = {a}° lies in case {}", case_letter(case)),
            case_letter(case),
            case_letter(found),
            found == case,
        ));
        cases.push(json!({
            "case": case_letter(case),
            "alpha_deg": a,
            "V_FB_closed_form": closed_form::v_fb(&p),
            "V_FB_general": g.metrics.v_fb,
            "V_FBh_closed_form": v_fbh_cf,
            "V_FBh_general": g.metrics.v_fbh,
            "V_FBh_fraction": g.metrics.v_fbh / g.metrics.v_fb,
            "A_FBh": g.metrics.a_fbh,
            "h_max_N": closed_form::pyramid_terms(&p).h_max,
            "weight_N": g.weight,
            "extra_hovering_vertices": g.above.vertices().len(),
            "extra_hovering_facets": g.above.facets().len(),
        }));
    }
    out.json(&ctx.dir, "data.json", &json!({ "g": G, "cases": cases }))?;
    out.note(format!(
        "{}. polytope_{{a,b,c}}: F_B below the hover plane in pale green, the extra-hovering \
         part {{f ∈ F_B : f_z ≥ mg}} (exact half-space clip, also in \
         extra_hovering_{{a,b,c}}.obj) in green, the hover plane in blue; equal axis scales (the \
         case-A polytope is a needle). frame_{{a,b,c}}: the platform (hub, arms to the rotor \
         positions p_i = ℓ R_z((i−1)60°) e₁, propeller discs) with green arrows along the \
         spinning axes z_Pi (2.1), the thesis's 'green arrows representing the forces for each \
         propeller' (drawn with equal length: direction only), and the body axis z_B.",
        super::family::representative_text()
    ));
    out.note(
        "Shapes as in §2.6: case A = F_B minus a tetrahedron at the origin; case B = the big \
         pyramid P̄ minus three small pyramids; case C = P̄ itself (a tetrahedron over the \
         triangular section).",
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Fig 2.7: the pyramid decomposition of §2.6.
// ---------------------------------------------------------------------------------------------

/// The thesis's angle for Fig 2.7 (deg).
const FIG_2_7_ALPHA: f64 = 25.0;

/// Faces of the tetrahedron with `apex` and base triangle `base`.
fn pyramid_faces(apex: V3, base: [V3; 3]) -> Vec<Vec<V3>> {
    vec![
        base.to_vec(),
        vec![apex, base[0], base[1]],
        vec![apex, base[1], base[2]],
        vec![apex, base[2], base[0]],
    ]
}

/// Volume of the tetrahedron with `apex` and `base` (N³).
fn tet_volume(apex: V3, base: [V3; 3]) -> f64 {
    let a = Vector3::from(sub(base[0], apex));
    let b = Vector3::from(sub(base[1], apex));
    let c = Vector3::from(sub(base[2], apex));
    a.dot(&b.cross(&c)).abs() / 6.0
}

/// Area of a triangle's projection on the (f_x, f_y) plane (N²).
fn xy_area(t: [V3; 3]) -> f64 {
    0.5 * ((t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (t[1][1] - t[0][1]))
        .abs()
}

/// Euclidean distance.
fn dist(a: V3, b: V3) -> f64 {
    Vector3::from(sub(a, b)).norm()
}

/// Fig 2.7: the case-B extra-hovering polytope at α = 25° and its decomposition into the big
/// pyramid P̄ (base A_FBh + 3 A_Δ, height h₊) minus three small pyramids P̲ (base side ℓ_Δ,
/// height h_Δ).
pub(super) fn fig_2_7(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let a = FIG_2_7_ALPHA;
    let p = hex(a, G)?;
    let case = closed_form::hover_case(&p);
    let terms = closed_form::pyramid_terms(&p);
    let area = closed_form::hover_area(&p);
    let v_fbh = closed_form::v_fbh(&p);
    let g = general(a, G)?;

    // Generators g_i = ū H_α e_i (2.4)–(2.5); top vertex T = Σ g_i at height h_max.
    let h = closed_form::h_matrix(&p);
    let gens: [V3; 3] = std::array::from_fn(|i| [h[0][i], h[1][i], h[2][i]].map(|x| x * p.u_max));
    let top = add(add(gens[0], gens[1]), gens[2]);
    let edge_dz = gens[0][2]; // 2 c_f c_α ū, the vertical extent of one generator edge
    // Big pyramid: apex T, base on the hover plane along −g_m.
    let t_big = terms.h_plus / edge_dz;
    let big_base: [V3; 3] = std::array::from_fn(|m| sub(top, scale(gens[m], t_big)));
    let v_big = tet_volume(top, big_base);
    // Small pyramids: apex T − g_i (height 4 c_f c_α ū), base along −g_m to the hover plane.
    let s_small = terms.h_delta.max(0.0) / edge_dz;
    let small: Vec<(V3, [V3; 3])> = (0..3)
        .map(|i| {
            let apex = sub(top, gens[i]);
            (
                apex,
                std::array::from_fn(|m| sub(apex, scale(gens[m], s_small))),
            )
        })
        .collect();
    let v_small: Vec<f64> = small.iter().map(|(ap, b)| tet_volume(*ap, *b)).collect();
    let v_geom = v_big - v_small.iter().sum::<f64>();
    let big_area = xy_area(big_base);
    let small_side = small.first().map_or(0.0, |(_, b)| dist(b[0], b[1]));
    let small_height = small.first().map_or(0.0, |(ap, _)| ap[2] - g.weight);
    let psi_geom = (gens[0][2] / Vector3::from(gens[0]).norm()).acos();
    let p_xm =
        big_base.iter().copied().fold(
            [f64::NEG_INFINITY; 3],
            |acc, v| if v[0] > acc[0] { v } else { acc },
        );

    let v_p_bar = (area + 3.0 * terms.area_delta) * terms.h_plus / 3.0;
    let rel = |x: f64, y: f64| worst_rel(std::iter::once((x, y)), 1e-9);
    let data = json!({
        "alpha_deg": a,
        "case": case_letter(case),
        "g": G,
        "weight_N": g.weight,
        "pyramid_terms": {
            "h_max_N": terms.h_max,
            "h_plus_N": terms.h_plus,
            "h_delta_N": terms.h_delta,
            "psi_deg": terms.psi.to_degrees(),
            "a_N": terms.a,
            "l_delta_N": terms.l_delta,
            "A_delta_N2": terms.area_delta,
            "V_delta_N3": terms.v_delta,
        },
        "A_FBh_N2": area,
        "big_pyramid": {
            "base_area_A_FBh_plus_3A_delta_N2": area + 3.0 * terms.area_delta,
            "volume_N3": v_p_bar,
            "apex": top,
            "base_vertices": big_base,
            "P_xM": p_xm,
        },
        "small_pyramids": small.iter().map(|(ap, b)| json!({"apex": ap, "base_vertices": b})).collect::<Vec<Value>>(),
        "three_V_delta_N3": 3.0 * terms.v_delta,
        "V_FBh_2_12_N3": v_fbh,
        "V_FBh_clip_N3": g.metrics.v_fbh,
        "V_FBh_explicit_pyramids_N3": v_geom,
        "geometry_checks": {
            "big_base_area_from_vertices_N2": big_area,
            "small_base_side_from_vertices_N": small_side,
            "small_height_from_vertices_N": small_height,
            "psi_from_generator_deg": psi_geom.to_degrees(),
            "big_volume_from_vertices_N3": v_big,
            "small_volumes_from_vertices_N3": v_small,
        },
    });
    out.json(&ctx.dir, "data.json", &data)?;
    out.text(&ctx.dir, "extra_hovering.obj", &g.above.to_obj())?;

    out.check(Check::rule(
        "α = 25° lies in case B (Fig 2.7 caption)",
        "B",
        case_letter(case),
        case == HoverCase::B,
    ));
    out.check(Check::rule(
        "V_FBh: (2.12) case B vs exact clip of F_B",
        format!("{v_fbh:.4} N³ ((2.12))"),
        format!("{:.4} N³ (clip)", g.metrics.v_fbh),
        rel(v_fbh, g.metrics.v_fbh) < ROUND_OFF_RTOL,
    ));
    out.check(Check::rule(
        "V_FBh: (2.12) vs explicit P̄ − 3 P̲ built from the generators",
        format!("{v_fbh:.4} N³"),
        format!("{v_geom:.4} N³"),
        rel(v_fbh, v_geom) < ROUND_OFF_RTOL,
    ));
    out.check(Check::rule(
        "base of P̄ = A_FBh + 3 A_Δ (§2.6)",
        format!("{:.4} N²", area + 3.0 * terms.area_delta),
        format!("{big_area:.4} N² (from its vertices)"),
        rel(area + 3.0 * terms.area_delta, big_area) < ROUND_OFF_RTOL,
    ));
    out.check(Check::rule(
        "ℓ_Δ = 2 sin 60° h_Δ tan ψ (§2.6) vs the small base's side",
        format!("{:.5} N", terms.l_delta),
        format!("{small_side:.5} N"),
        rel(terms.l_delta, small_side) < ROUND_OFF_RTOL,
    ));
    out.check(Check::rule(
        "h_Δ = h₊ − 2 c_α c_f ū (§2.6) vs the small pyramid's height",
        format!("{:.5} N", terms.h_delta),
        format!("{small_height:.5} N"),
        rel(terms.h_delta, small_height) < ROUND_OFF_RTOL,
    ));
    out.check(Check::rule(
        "ψ (angle between a generator edge and the height) = α (docs/decisions.md)",
        format!("{a}°"),
        format!("{:.6}°", psi_geom.to_degrees()),
        (psi_geom.to_degrees() - a).abs() < ROUND_OFF_RTOL,
    ));
    out.note(format!(
        "α = 25° (thesis), case B. h_max = 6 c_f c_α ū = {:.3} N, h₊ = h_max − mg = {:.3} N, \
         h_Δ = h₊ − 2 c_α c_f ū = {:.3} N, ψ = α, a = h_Δ tan ψ = {:.3} N, ℓ_Δ = √3 a = {:.3} N, \
         A_Δ = {:.3} N², V_Δ = {:.3} N³; A_FBh = {area:.3} N²; V_P̄ = ⅓ (A_FBh + 3 A_Δ) h₊ = \
         {v_p_bar:.3} N³; V_FBh = V_P̄ − 3 V_Δ = {v_fbh:.3} N³ = clip {:.3} N³.",
        terms.h_max,
        terms.h_plus,
        terms.h_delta,
        terms.a,
        terms.l_delta,
        terms.area_delta,
        terms.v_delta,
        g.metrics.v_fbh
    ));
    out.note(
        "The thesis writes both ā and a for the segment a = h_Δ tan ψ (the circumradius of the \
         small base) and leaves ψ implicit; ψ = α exactly (a generator of F_B, length 2 c_f ū, \
         has vertical component 2 c_f c_α ū). P_xM (big_pyramid.P_xM) is the vertex of the \
         dashed triangle (P̄'s base) with the largest f_x.",
    );
    out.note(
        "Pictures: polytope = F_B (pale below the hover plane, green above it) with the hover \
         plane; pyramids = the extra-hovering polytope (green), the big pyramid P̄ (P_big, orange \
         outline) and the three small pyramids P̲ (P_small) cut from it (red), over the hover \
         plane.",
    );

    // Pictures.
    let scene = Scene3d {
        title: "Fig 2.7: case B extra-hovering polytope, α = 25°".into(),
        axis_labels: force_axes(),
        meshes: split_meshes(&g)?,
        ..Default::default()
    };
    out.picture(scene3d(&ctx.dir.join("polytope"), &scene))?;
    let mut small_faces = Vec::new();
    for (ap, b) in &small {
        small_faces.extend(pyramid_faces(*ap, *b));
    }
    let scene = Scene3d {
        title: "Fig 2.7: V_FBh = V(P_big) − 3 V(P_small), case B, α = 25°".into(),
        axis_labels: force_axes(),
        meshes: vec![
            polytope_mesh(&g.above, GREEN, 0.35, "extra-hovering polytope"),
            Mesh {
                faces: pyramid_faces(top, big_base),
                rgb: ORANGE,
                alpha: 0.06,
                draw_edges: true,
                label: "big pyramid P_big (base A_FBh + 3A_Δ, height h₊)".into(),
            },
            Mesh {
                faces: small_faces,
                rgb: RED,
                alpha: 0.3,
                draw_edges: true,
                label: "3 small pyramids P_small (side ℓ_Δ, height h_Δ)".into(),
            },
            plane_mesh(
                g.weight,
                big_base
                    .iter()
                    .map(|v| v[0].abs().max(v[1].abs()))
                    .fold(0.0, f64::max)
                    * 1.1,
                BLUE,
                0.18,
                "hover plane f_z = mg",
            ),
        ],
        azimuth_deg: -75.0,
        elevation_deg: 20.0,
        ..Default::default()
    };
    out.picture(scene3d(&ctx.dir.join("pyramids"), &scene))?;
    Ok(())
}
