//! Table 2.2's vertex formulas (transcribed from the thesis) and the hover sections of Fig 2.4.
//!
//! The formulas are evaluated here independently of [`closed_form::hover_vertices`]: each row's
//! input assignment ũ_B is multiplied by H_α (2.4) and compared with the printed f_x, f_y
//! expressions, with the closed-form module and with the general route's section polygon.

use serde_json::json;
use tiltlab_polytope::closed_form::{self, HexParams, HoverCase};

use super::family::{G, REPRESENTATIVE, case_letter, general, hex};
use crate::FigureError;
use crate::figure::{Check, Context, Output, fmt_f64};
use tiltlab_plot::{Circle, Marker, Polygon2, PolygonPlot, polygon_plot};

/// Largest vertex distance (relative to r_o) at which two section routes agree.
const GAP_RTOL: f64 = 1e-9;

/// √3.
const SQRT_3: f64 = 1.732_050_807_568_877_2;

/// The symbols of Table 2.2 at one angle.
pub(super) struct Sym {
    /// mg (N).
    w: f64,
    /// c_f (N/Hz²).
    cf: f64,
    /// ū (Hz²).
    ub: f64,
    /// sin α.
    s: f64,
    /// cos α.
    c: f64,
    /// tan α.
    t: f64,
}

impl Sym {
    pub(super) fn new(p: &HexParams) -> Self {
        let (s, c) = p.alpha.sin_cos();
        Sym {
            w: p.weight,
            cf: p.c_f,
            ub: p.u_max,
            s,
            c,
            t: s / c,
        }
    }
    /// mg / (2 c_f c_α) (Hz²): the input sum per rotor pair needed to hover (2.9).
    fn q(&self) -> f64 {
        self.w / (2.0 * self.cf * self.c)
    }
    /// c_f ū s_α (N).
    fn ks(&self) -> f64 {
        self.cf * self.ub * self.s
    }
    /// mg t_α (N).
    fn wt(&self) -> f64 {
        self.w * self.t
    }
}

/// One row of Table 2.2.
pub(super) struct VertexFormula {
    /// Row number within its case (the thesis's `j` of `f_{c,j}`).
    pub(super) j: usize,
    /// The input assignment as printed (in the printed order).
    pub(super) u_text: [&'static str; 3],
    /// f_x as printed, with its min/max tag.
    pub(super) fx_text: &'static str,
    /// f_y as printed, with its min/max tag.
    pub(super) fy_text: &'static str,
    /// (ũ_B1, ũ_B2, ũ_B3) (Hz²).
    pub(super) u: fn(&Sym) -> [f64; 3],
    /// f_x (N).
    pub(super) fx: fn(&Sym) -> f64,
    /// f_y (N).
    pub(super) fy: fn(&Sym) -> f64,
}

/// Table 2.2's rows for `case` (empty for D), in the printed order.
pub(super) fn table_2_2(case: HoverCase) -> Vec<VertexFormula> {
    match case {
        HoverCase::A => vec![
            VertexFormula {
                j: 1,
                u_text: ["ũ_B1 = 0", "ũ_B3 = 0", "ũ_B2 = mg/(2c_f c_α)"],
                fx_text: "(√3/2) mg t_α  (f_x,max)",
                fy_text: "−(mg/2) t_α  (f_y,min)",
                u: |s| [0.0, s.q(), 0.0],
                fx: |s| 0.5 * SQRT_3 * s.wt(),
                fy: |s| -0.5 * s.wt(),
            },
            VertexFormula {
                j: 2,
                u_text: ["ũ_B1 = 0", "ũ_B2 = 0", "ũ_B3 = mg/(2c_f c_α)"],
                fx_text: "−(√3/2) mg t_α  (f_x,min)",
                fy_text: "−(mg/2) t_α  (f_y,min)",
                u: |s| [0.0, 0.0, s.q()],
                fx: |s| -0.5 * SQRT_3 * s.wt(),
                fy: |s| -0.5 * s.wt(),
            },
            VertexFormula {
                j: 3,
                u_text: ["ũ_B2 = 0", "ũ_B3 = 0", "ũ_B1 = mg/(2c_f c_α)"],
                fx_text: "0",
                fy_text: "mg t_α  (f_y,max)",
                u: |s| [s.q(), 0.0, 0.0],
                fx: |_| 0.0,
                fy: |s| s.wt(),
            },
        ],
        HoverCase::B => {
            vec![
                VertexFormula {
                    j: 1,
                    u_text: ["ũ_B2 = ū", "ũ_B3 = 0", "ũ_B1 = mg/(2c_f c_α) − ū"],
                    fx_text: "√3 c_f ū s_α  (f_x,max)",
                    fy_text: "mg t_α − 3 c_f ū s_α",
                    u: |s| [s.q() - s.ub, s.ub, 0.0],
                    fx: |s| SQRT_3 * s.ks(),
                    fy: |s| s.wt() - 3.0 * s.ks(),
                },
                VertexFormula {
                    j: 2,
                    u_text: ["ũ_B2 = ū", "ũ_B1 = 0", "ũ_B3 = mg/(2c_f c_α) − ū"],
                    fx_text: "√3 (2 c_f ū s_α − (mg/2) t_α)",
                    fy_text: "−(mg/2) t_α  (f_y,min)",
                    u: |s| [0.0, s.ub, s.q() - s.ub],
                    fx: |s| SQRT_3 * (2.0 * s.ks() - 0.5 * s.wt()),
                    fy: |s| -0.5 * s.wt(),
                },
                VertexFormula {
                    j: 3,
                    u_text: ["ũ_B3 = ū", "ũ_B2 = 0", "ũ_B1 = mg/(2c_f c_α) − ū"],
                    fx_text: "−√3 c_f ū s_α  (f_x,min)",
                    fy_text: "mg t_α − 3 c_f ū s_α",
                    u: |s| [s.q() - s.ub, 0.0, s.ub],
                    fx: |s| -SQRT_3 * s.ks(),
                    fy: |s| s.wt() - 3.0 * s.ks(),
                },
                VertexFormula {
                    j: 4,
                    u_text: ["ũ_B3 = ū", "ũ_B1 = 0", "ũ_B2 = mg/(2c_f c_α) − ū"],
                    fx_text: "−√3 (2 c_f ū s_α − (mg/2) t_α)",
                    fy_text: "−(mg/2) t_α  (f_y,min)",
                    u: |s| [0.0, s.q() - s.ub, s.ub],
                    fx: |s| -SQRT_3 * (2.0 * s.ks() - 0.5 * s.wt()),
                    fy: |s| -0.5 * s.wt(),
                },
                VertexFormula {
                    j: 5,
                    u_text: ["ũ_B1 = ū", "ũ_B3 = 0", "ũ_B2 = mg/(2c_f c_α) − ū"],
                    fx_text: "√3 ((mg/2) t_α − c_f ū s_α)",
                    fy_text: "3 c_f ū s_α − (mg/2) t_α  (f_y,max)",
                    u: |s| [s.ub, s.q() - s.ub, 0.0],
                    fx: |s| SQRT_3 * (0.5 * s.wt() - s.ks()),
                    fy: |s| 3.0 * s.ks() - 0.5 * s.wt(),
                },
                VertexFormula {
                    j: 6,
                    u_text: ["ũ_B1 = ū", "ũ_B2 = 0", "ũ_B3 = mg/(2c_f c_α) − ū"],
                    fx_text: "−√3 ((mg/2) t_α − c_f ū s_α)",
                    fy_text: "3 c_f ū s_α − (mg/2) t_α  (f_y,max)",
                    u: |s| [s.ub, 0.0, s.q() - s.ub],
                    fx: |s| -SQRT_3 * (0.5 * s.wt() - s.ks()),
                    fy: |s| 3.0 * s.ks() - 0.5 * s.wt(),
                },
            ]
        }
        HoverCase::C => vec![
            VertexFormula {
                j: 1,
                u_text: ["ũ_B1 = ū", "ũ_B2 = ū", "ũ_B3 = mg/(2c_f c_α) − 2ū"],
                fx_text: "√3 (3 c_f ū s_α − (mg/2) t_α)  (f_x,max)",
                fy_text: "3 c_f ū s_α − (mg/2) t_α  (f_y,max)",
                u: |s| [s.ub, s.ub, s.q() - 2.0 * s.ub],
                fx: |s| SQRT_3 * (3.0 * s.ks() - 0.5 * s.wt()),
                fy: |s| 3.0 * s.ks() - 0.5 * s.wt(),
            },
            VertexFormula {
                j: 2,
                u_text: ["ũ_B2 = ū", "ũ_B3 = ū", "ũ_B1 = mg/(2c_f c_α) − 2ū"],
                fx_text: "0",
                fy_text: "mg t_α − 6 c_f ū s_α  (f_y,min)",
                u: |s| [s.q() - 2.0 * s.ub, s.ub, s.ub],
                fx: |_| 0.0,
                fy: |s| s.wt() - 6.0 * s.ks(),
            },
            VertexFormula {
                j: 3,
                u_text: ["ũ_B1 = ū", "ũ_B3 = ū", "ũ_B2 = mg/(2c_f c_α) − 2ū"],
                fx_text: "−√3 (3 c_f ū s_α − (mg/2) t_α)  (f_x,min)",
                fy_text: "3 c_f ū s_α − (mg/2) t_α  (f_y,max)",
                u: |s| [s.ub, s.q() - 2.0 * s.ub, s.ub],
                fx: |s| -SQRT_3 * (3.0 * s.ks() - 0.5 * s.wt()),
                fy: |s| 3.0 * s.ks() - 0.5 * s.wt(),
            },
        ],
        HoverCase::D => Vec::new(),
    }
}

/// Counter-clockwise cyclic order of Table 2.2's rows (1-based `j`): the printed order of case B
/// is not a cycle of the hexagon (see the module docs of [`closed_form`]).
pub(super) fn cyclic_order(case: HoverCase) -> &'static [usize] {
    match case {
        HoverCase::A | HoverCase::C => &[1, 3, 2],
        HoverCase::B => &[1, 5, 6, 3, 4, 2],
        HoverCase::D => &[],
    }
}

/// One evaluated vertex.
pub(super) struct EvalVertex {
    /// Table 2.2 row number.
    pub(super) j: usize,
    /// Position in the counter-clockwise cycle (1-based).
    pub(super) cyclic_index: usize,
    /// ũ_B (Hz²).
    pub(super) u: [f64; 3],
    /// Printed formula value (N).
    pub(super) f: [f64; 2],
    /// H_α ũ_B (N): (f_x, f_y, f_z).
    pub(super) h_u: [f64; 3],
    /// Nearest vertex of the general route's section polygon (N).
    pub(super) general: [f64; 2],
}

/// Table 2.2 at `alpha_deg`: every row evaluated three ways, with the general route's section.
pub(super) struct Evaluated {
    pub(super) case: HoverCase,
    pub(super) params: HexParams,
    pub(super) vertices: Vec<EvalVertex>,
    /// The general route's section polygon (counter-clockwise).
    pub(super) general_polygon: Vec<[f64; 2]>,
    /// General route r_i, r_o (N).
    pub(super) general_radii: (f64, f64),
    /// General route area (N²).
    pub(super) general_area: f64,
    /// Largest distance between a formula vertex and H ũ, the closed-form module's vertex and the
    /// nearest general vertex (N).
    pub(super) worst_gap: f64,
}

/// Evaluates Table 2.2 at `alpha_deg` (g = 9.81).
pub(super) fn evaluate(alpha_deg: f64) -> Result<Evaluated, FigureError> {
    let p = hex(alpha_deg, G)?;
    let case = closed_form::hover_case(&p);
    let sym = Sym::new(&p);
    let h = closed_form::h_matrix(&p);
    let g = general(alpha_deg, G)?;
    let poly = g.section.polygon.clone();
    let module = closed_form::hover_vertices(&p); // same cyclic order as `cyclic_order`
    let rows = table_2_2(case);
    let order = cyclic_order(case);
    let mut vertices = Vec::new();
    let mut worst: f64 = 0.0;
    for (ci, &j) in order.iter().enumerate() {
        let Some(r) = rows.iter().find(|r| r.j == j) else {
            continue;
        };
        let u = (r.u)(&sym);
        let h_u: [f64; 3] = std::array::from_fn(|i| (0..3).map(|k| h[i][k] * u[k]).sum());
        let f = [(r.fx)(&sym), (r.fy)(&sym)];
        let nearest = poly
            .iter()
            .copied()
            .min_by(|a, b| {
                let da = (a[0] - f[0]).hypot(a[1] - f[1]);
                let db = (b[0] - f[0]).hypot(b[1] - f[1]);
                da.total_cmp(&db)
            })
            .unwrap_or([f64::NAN; 2]);
        let m = module.get(ci).copied().unwrap_or([f64::NAN; 2]);
        for d in [
            (h_u[0] - f[0]).hypot(h_u[1] - f[1]),
            (h_u[2] - p.weight).abs(),
            (m[0] - f[0]).hypot(m[1] - f[1]),
            (nearest[0] - f[0]).hypot(nearest[1] - f[1]),
        ] {
            worst = worst.max(if d.is_nan() { f64::INFINITY } else { d });
        }
        vertices.push(EvalVertex {
            j,
            cyclic_index: ci + 1,
            u,
            f,
            h_u,
            general: nearest,
        });
    }
    Ok(Evaluated {
        case,
        params: p,
        vertices,
        general_polygon: poly,
        general_radii: (g.section.r_i, g.section.r_o),
        general_area: g.section.area,
        worst_gap: worst,
    })
}

/// Largest distance from the vertices `pts` to the boundary lines of the triangle `tri`.
fn distance_to_triangle_boundary(pts: &[[f64; 2]], tri: &[[f64; 2]; 3]) -> f64 {
    pts.iter()
        .map(|p| {
            (0..3)
                .map(|e| {
                    let (a, b) = (tri[e], tri[(e + 1) % 3]);
                    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                    let len = dx.hypot(dy);
                    ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / len
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// Fig 2.4: the hover section with inner and outer circles for α in cases A, B, C.
pub(super) fn fig_2_4(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let mut rows = Vec::new();
    let mut radii = serde_json::Map::new();
    for (case, a) in REPRESENTATIVE {
        let ev = evaluate(a)?;
        let letter = case_letter(case);
        let (r_i, r_o) = closed_form::hover_radii(&ev.params).unwrap_or((0.0, 0.0));
        let area = closed_form::hover_area(&ev.params);
        for v in &ev.vertices {
            rows.push(vec![
                letter.to_string(),
                fmt_f64(a),
                format!("P{}", v.j),
                v.cyclic_index.to_string(),
                fmt_f64(v.f[0]),
                fmt_f64(v.f[1]),
                fmt_f64(v.general[0]),
                fmt_f64(v.general[1]),
            ]);
        }
        radii.insert(
            letter.to_string(),
            json!({
                "alpha_deg": a,
                "r_i": r_i,
                "r_o": r_o,
                "r_i_general": ev.general_radii.0,
                "r_o_general": ev.general_radii.1,
                "A_FBh": area,
                "A_FBh_general": ev.general_area,
                "n_vertices": ev.vertices.len(),
                "n_vertices_general": ev.general_polygon.len(),
                "rule": match case {
                    HoverCase::A => "r_i = |f_y,1|, r_o = |f_y,3|",
                    HoverCase::B => "r_i = min{|f_y,2|, |f_y,5|}, r_o = |(f_x,1, f_y,1)|",
                    _ => "r_i = |f_y,1|, r_o = |f_y,2|",
                },
            }),
        );
        out.check(Check::rule(
            format!("α = {a}° lies in case {letter} (closed_form::hover_case)"),
            letter,
            case_letter(ev.case),
            ev.case == case,
        ));
        out.check(Check::rule(
            format!("case {letter} (α = {a}°): section shape (§2.5)"),
            if case == HoverCase::B {
                "hexagon (6 vertices)"
            } else {
                "equilateral triangle (3 vertices)"
            },
            format!("{} vertices (general route)", ev.general_polygon.len()),
            ev.general_polygon.len() == case.vertex_count(),
        ));
        out.check(Check::rule(
            format!("case {letter} (α = {a}°): Table 2.2 vertices vs general route section"),
            "Table 2.2",
            format!("worst distance {:.1e} N", ev.worst_gap),
            ev.worst_gap <= GAP_RTOL * r_o.max(1.0),
        ));
        // The case-A triangle evaluated at this α (the hexagon's vertices lie on it in case B).
        let sym = Sym::new(&ev.params);
        let tri_a: [[f64; 2]; 3] = {
            let rows_a = table_2_2(HoverCase::A);
            std::array::from_fn(|i| {
                rows_a
                    .get(i)
                    .map_or([f64::NAN; 2], |r| [(r.fx)(&sym), (r.fy)(&sym)])
            })
        };
        let mut polygons = Vec::new();
        if case == HoverCase::B {
            let d = distance_to_triangle_boundary(
                &ev.vertices.iter().map(|v| v.f).collect::<Vec<_>>(),
                &tri_a,
            );
            out.check(Check::rule(
                format!("case B (α = {a}°): hexagon vertices lie on the case-A triangle (§2.5)"),
                "on its perimeter",
                format!("largest distance {d:.1e} N"),
                d <= GAP_RTOL * r_o,
            ));
            polygons.push(Polygon2 {
                vertices: tri_a.iter().map(|v| (v[0], v[1])).collect(),
                label: "case-A triangle (Table 2.2 A at this α)".into(),
                color: Some(7),
            });
        }
        polygons.push(Polygon2 {
            vertices: ev.vertices.iter().map(|v| (v.f[0], v.f[1])).collect(),
            label: format!("conv(F_B^h), A_FBh = {area:.1} N²"),
            color: Some(0),
        });
        let plot = PolygonPlot {
            title: format!("Fig 2.4 (case {letter}): hover section at α = {a}°"),
            x_label: "f_x [N]".into(),
            y_label: "f_y [N]".into(),
            polygons,
            circles: vec![
                Circle {
                    center: (0.0, 0.0),
                    radius: r_i,
                    label: format!("inner circle c_i, r_i = {r_i:.2} N"),
                    color: Some(3),
                },
                Circle {
                    center: (0.0, 0.0),
                    radius: r_o,
                    label: format!("outer circle c_o, r_o = {r_o:.2} N"),
                    color: Some(4),
                },
            ],
            points: ev
                .vertices
                .iter()
                .map(|v| Marker::new(v.f[0], v.f[1], format!("P{}", v.j)))
                .collect(),
            ..Default::default()
        };
        out.picture(polygon_plot(
            &ctx.dir.join(format!("case_{}", letter.to_lowercase())),
            &plot,
        ))?;
    }
    out.csv_cells(
        &ctx.dir,
        "data.csv",
        &[
            "case",
            "alpha_deg",
            "vertex",
            "cyclic_index",
            "fx",
            "fy",
            "fx_general",
            "fy_general",
        ],
        &rows,
    )?;
    out.json(&ctx.dir, "radii.json", &serde_json::Value::Object(radii))?;
    out.note(format!(
        "{}. Vertices are Table 2.2's formulas, labelled P_j with the thesis's row number j \
         and listed in counter-clockwise cyclic order (cyclic_index); fx_general/fy_general is \
         the nearest vertex of the general route's section F_B ∩ {{f_z = mg}}. Circles centred \
         at the origin: inner radius = distance to the nearest edge, outer = distance to the \
         farthest vertex (the thesis's rules give the same).",
        super::family::representative_text()
    ));
    out.note(
        "The thesis numbers the vertices P_i, i ∈ {1, …, 6}, in its figure without giving the \
         positions; we use Table 2.2's numbering. In case B the printed order P1…P6 is not a \
         cycle of the hexagon (P2, P3 are not adjacent): the cyclic order is P1, P5, P6, P3, P4, \
         P2. In case B the grey triangle is Table 2.2's case-A triangle at the same α: the \
         hexagon's vertices lie on its perimeter, as §2.5 says.",
    );
    Ok(())
}
