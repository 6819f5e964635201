//! The Table 2.1 hexarotor family over the cant α that every Chapter 2 generator shares: its
//! closed-form parameters and the general route's metrics at a cant, the α sweep, the hover-case
//! boundaries and bands, and the located maxima of a swept metric.

use rayon::prelude::*;
use serde_json::{Value, json};
use tiltlab_model::{Platform, presets};
use tiltlab_polytope::closed_form::{self, HexParams, HoverCase};
use tiltlab_polytope::hover::{HoverSection, extra_hovering_polytope, hover_section};
use tiltlab_polytope::{Method, Polytope, zero_moment_polytope};

use crate::FigureError;
use crate::figure::Context;
use tiltlab_plot::Band;

/// Gravity used throughout the chapter (m/s²).
pub(super) const G: f64 = presets::G_THESIS;

/// Representative cant angles (deg) of cases A, B, C (Fig 2.4, Fig 2.6, Table 2.2).
pub(super) const REPRESENTATIVE: [(HoverCase, f64); 3] = [
    (HoverCase::A, 10.0),
    (HoverCase::B, 35.0),
    (HoverCase::C, 65.0),
];

// ---------------------------------------------------------------------------------------------
// Shared helpers.
// ---------------------------------------------------------------------------------------------

/// The closed-form parameters of the Table 2.1 platform at `alpha_deg` with gravity `g`.
pub(super) fn hex(alpha_deg: f64, g: f64) -> Result<HexParams, FigureError> {
    Ok(HexParams::table_2_1(alpha_deg.to_radians(), g)?)
}

/// The Table 2.1 platform (model crate) at `alpha_deg` with gravity `g`.
pub(super) fn platform(alpha_deg: f64, g: f64) -> Result<Platform, FigureError> {
    Ok(presets::table_2_1(alpha_deg.to_radians())?.with_gravity(g)?)
}

/// The five scalar metrics of Chapter 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Metrics {
    /// V_FB (N³).
    pub(super) v_fb: f64,
    /// A_FBh (N²).
    pub(super) a_fbh: f64,
    /// r_i (N).
    pub(super) r_i: f64,
    /// r_o (N).
    pub(super) r_o: f64,
    /// V_FBh (N³).
    pub(super) v_fbh: f64,
}

impl Metrics {
    /// By the closed forms; radii 0 in case D (empty section).
    pub(super) fn closed(p: &HexParams) -> Self {
        let (r_i, r_o) = closed_form::hover_radii(p).unwrap_or((0.0, 0.0));
        Metrics {
            v_fb: closed_form::v_fb(p),
            a_fbh: closed_form::hover_area(p),
            r_i,
            r_o,
            v_fbh: closed_form::v_fbh(p),
        }
    }
}

/// The general polytope route at one angle: F_B, its hover section and its extra-hovering part.
pub(super) struct General {
    /// F_B (N).
    pub(super) fb: Polytope,
    /// F_B ∩ {f_z = mg}.
    pub(super) section: HoverSection,
    /// {f ∈ F_B : f_z ≥ mg}.
    pub(super) above: Polytope,
    /// mg (N).
    pub(super) weight: f64,
    /// The metrics.
    pub(super) metrics: Metrics,
}

/// The general route (vertex enumeration of the input-box slice, section, clip) at `alpha_deg`.
pub(super) fn general(alpha_deg: f64, g: f64) -> Result<General, FigureError> {
    let plat = platform(alpha_deg, g)?;
    let weight = plat.weight();
    let fb = zero_moment_polytope(&plat, Method::Exact)?.polytope;
    let section = hover_section(&fb, weight)?;
    let above = extra_hovering_polytope(&fb, weight)?;
    let metrics = Metrics {
        v_fb: fb.volume(),
        a_fbh: section.area,
        r_i: section.r_i,
        r_o: section.r_o,
        v_fbh: above.volume(),
    };
    Ok(General {
        fb,
        section,
        above,
        weight,
        metrics,
    })
}

/// One α sample of a sweep.
pub(super) struct SweepRow {
    pub(super) alpha_deg: f64,
    pub(super) case: HoverCase,
    pub(super) closed: Metrics,
    pub(super) general: Metrics,
}

/// The α grid: every 0.1° on [0°, 90°) (quick: every 1°), as exact multiples of the step.
pub(super) fn alpha_grid(quick: bool) -> Vec<f64> {
    if quick {
        (0..90).map(f64::from).collect()
    } else {
        (0..900).map(|i| f64::from(i) / 10.0).collect()
    }
}

/// Both routes on the α grid (in parallel, in grid order).
pub(super) fn sweep(ctx: &Context<'_>) -> Result<Vec<SweepRow>, FigureError> {
    let grid = alpha_grid(ctx.quick);
    (ctx.progress)(&format!(
        "closed form + general route at {} angles",
        grid.len()
    ));
    grid.par_iter()
        .map(|&a| {
            let p = hex(a, G)?;
            Ok(SweepRow {
                alpha_deg: a,
                case: closed_form::hover_case(&p),
                closed: Metrics::closed(&p),
                general: general(a, G)?.metrics,
            })
        })
        .collect()
}

/// Worst relative difference `|a − b| / max(|a|, |b|, floor)` over pairs.
pub(super) fn worst_rel(pairs: impl Iterator<Item = (f64, f64)>, floor: f64) -> f64 {
    pairs
        .map(|(a, b)| (a - b).abs() / a.abs().max(b.abs()).max(floor))
        .fold(0.0, f64::max)
}

/// Case boundaries (deg) `[α_AB, α_BC, α_CD]` for gravity `g`.
pub(super) fn boundaries_deg(g: f64) -> [f64; 3] {
    closed_form::case_boundaries(
        presets::TABLE_2_1_CF,
        presets::TABLE_2_1_UMAX,
        presets::TABLE_2_1_MASS * g,
    )
    .map(f64::to_degrees)
}

/// Shaded bands of the cases A–D on [0°, 90°).
pub(super) fn case_bands() -> Vec<Band> {
    let b = boundaries_deg(G);
    let edges = [0.0, b[0], b[1], b[2], 90.0];
    ["A", "B", "C", "D"]
        .iter()
        .enumerate()
        .map(|(i, l)| Band {
            x0: edges[i],
            x1: edges[i + 1],
            label: format!("case {l}"),
        })
        .collect()
}

/// "Representative angles 10° (A), 35° (B), 65° (C) (case boundaries …)" for the notes.
pub(super) fn representative_text() -> String {
    let b = boundaries_deg(G);
    format!(
        "Representative angles {} (checked with hover_case; case boundaries A→B {:.2}°, B→C \
         {:.2}°, C→D {:.2}°)",
        REPRESENTATIVE
            .iter()
            .map(|(c, a)| format!("{a}° (case {})", case_letter(*c)))
            .collect::<Vec<_>>()
            .join(", "),
        b[0],
        b[1],
        b[2]
    )
}

/// The letter of a case.
pub(super) fn case_letter(c: HoverCase) -> &'static str {
    match c {
        HoverCase::A => "A",
        HoverCase::B => "B",
        HoverCase::C => "C",
        HoverCase::D => "D",
    }
}

/// The case boundaries as JSON (deg).
pub(super) fn boundaries_json() -> Value {
    let b = boundaries_deg(G);
    json!({
        "A_B_deg": b[0],
        "B_C_deg": b[1],
        "C_D_deg": b[2],
        "formula": "α = acos(mg / (n c_f ū)), n = 2, 4, 6 (§2.5 thresholds)",
        "g": G,
    })
}

/// `f` of the closed form at `alpha_deg` (NaN outside Γ_α: never panics).
pub(super) fn closed_at(alpha_deg: f64, f: impl Fn(&Metrics) -> f64) -> f64 {
    hex(alpha_deg, G).map_or(f64::NAN, |p| f(&Metrics::closed(&p)))
}

/// A located maximum as JSON, with the general route's value at the same angle.
pub(super) fn located_max(
    alpha_deg: f64,
    value: f64,
    general_value: f64,
    extra: serde_json::Map<String, Value>,
) -> Value {
    let case = hex(alpha_deg, G).map_or("?", |p| case_letter(closed_form::hover_case(&p)));
    let mut m = serde_json::Map::new();
    m.insert("alpha_deg".into(), json!(alpha_deg));
    m.insert("value".into(), json!(value));
    m.insert("general_route_value".into(), json!(general_value));
    m.insert("case".into(), json!(case));
    m.insert(
        "method".into(),
        json!("golden-section search on the closed form, tolerance 1e-9°"),
    );
    m.extend(extra);
    Value::Object(m)
}

/// Argmax of the closed-form metric on the 0.5° grid {0, 0.5, …, 89.5} (the spacing of Table
/// 2.3's columns).
pub(super) fn grid_argmax_half_degree(f: impl Fn(&Metrics) -> f64) -> f64 {
    let mut best = (0.0, f64::NEG_INFINITY);
    for i in 0..180 {
        let a = f64::from(i) / 2.0;
        let v = closed_at(a, &f);
        if v > best.1 {
            best = (a, v);
        }
    }
    best.0
}
