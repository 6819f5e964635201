//! Pictures of the Chapter 3 / Appendix A fields: grid rows for CSVs, heatmaps with iso-line
//! overlays, and banded 3-D height surfaces in force scenes.

use super::fields::DegGrid;
use tiltlab_plot::{ContourOverlay, Heatmap, Mesh, Scene3d};

/// Rows `alpha_deg, beta_deg, field…` of a swept grid.
pub(crate) fn grid_rows(g: &DegGrid, fields: &[&[f64]]) -> Vec<Vec<f64>> {
    (0..g.len())
        .map(|k| {
            let (a, b) = g.cell_deg(k);
            let mut r = vec![a, b];
            r.extend(fields.iter().map(|f| f.get(k).copied().unwrap_or(f64::NAN)));
            r
        })
        .collect()
}

/// A heatmap over `g` (α on x, β on y, degrees).
pub(crate) fn heatmap_of(g: &DegGrid, values: &[f64], title: &str, colorbar: &str) -> Heatmap {
    Heatmap {
        title: title.to_string(),
        x_label: "cant angle α (deg)".into(),
        y_label: "dihedral angle β (deg)".into(),
        xs: g.alphas_deg.clone(),
        ys: g.betas_deg.clone(),
        values: values.to_vec(),
        colorbar_label: colorbar.to_string(),
        ..Default::default()
    }
}

/// An iso-line overlay.
pub(crate) fn overlay(field: Vec<f64>, level: f64, label: &str, color: usize) -> ContourOverlay {
    ContourOverlay {
        field,
        level,
        label: label.to_string(),
        color: Some(color),
    }
}

/// Small circles (radius `r_deg` in grid units) around points, drawn as iso-lines of the
/// distance field; a workaround for heatmap markers having one fixed colour.
pub(crate) fn ring_overlay(
    g: &DegGrid,
    pts: &[(f64, f64)],
    r_deg: f64,
    label: &str,
    color: usize,
) -> ContourOverlay {
    let field = (0..g.len())
        .map(|k| {
            let (a, b) = g.cell_deg(k);
            pts.iter()
                .map(|(pa, pb)| (a - pa).hypot(b - pb))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    overlay(field, r_deg, label, color)
}

/// Viridis-like colour bands for a 3-D height-field picture.
const BANDS: [(u8, u8, u8); 16] = [
    (68, 1, 84),
    (72, 26, 108),
    (71, 47, 125),
    (65, 68, 135),
    (57, 86, 140),
    (49, 104, 142),
    (42, 120, 142),
    (35, 137, 142),
    (31, 153, 138),
    (34, 168, 132),
    (53, 183, 121),
    (84, 197, 104),
    (122, 209, 81),
    (165, 219, 54),
    (210, 226, 27),
    (253, 231, 37),
];

/// A height-field surface `z = field / z_scale` over `g`, subsampled to at most `max_nodes`
/// per axis, as quads split into colour bands by height (one mesh per band).
pub(crate) fn surface_meshes(
    g: &DegGrid,
    field: &[f64],
    z_scale: f64,
    max_nodes: usize,
) -> Vec<Mesh> {
    let (na, nb) = (g.na(), g.betas_deg.len());
    let stride = |n: usize| (n.saturating_sub(1)).div_ceil(max_nodes.max(2) - 1).max(1);
    let (sa, sb) = (stride(na), stride(nb));
    let ia: Vec<usize> = (0..na).step_by(sa).chain(std::iter::once(na - 1)).collect();
    let ib: Vec<usize> = (0..nb).step_by(sb).chain(std::iter::once(nb - 1)).collect();
    let dedup = |mut v: Vec<usize>| {
        v.dedup();
        v
    };
    let (ia, ib) = (dedup(ia), dedup(ib));
    let zmax = field
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let zmin = field
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    let mut bands: Vec<Vec<Vec<[f64; 3]>>> = vec![Vec::new(); BANDS.len()];
    let at = |i: usize, j: usize| [g.alphas_deg[i], g.betas_deg[j], field[j * na + i] / z_scale];
    for wj in ib.windows(2) {
        for wi in ia.windows(2) {
            let q = [
                at(wi[0], wj[0]),
                at(wi[1], wj[0]),
                at(wi[1], wj[1]),
                at(wi[0], wj[1]),
            ];
            if q.iter().any(|p| !p[2].is_finite()) {
                continue;
            }
            let zc = q.iter().map(|p| p[2]).sum::<f64>() / 4.0 * z_scale;
            let t = if zmax > zmin {
                (zc - zmin) / (zmax - zmin)
            } else {
                0.0
            };
            let k = ((t * BANDS.len() as f64) as usize).min(BANDS.len() - 1);
            bands[k].push(q.to_vec());
        }
    }
    bands
        .into_iter()
        .zip(BANDS)
        .filter(|(f, _)| !f.is_empty())
        .map(|(faces, rgb)| Mesh {
            faces,
            rgb,
            alpha: 1.0,
            draw_edges: false,
            label: String::new(),
        })
        .collect()
}

/// A 3-D scene with force axes in newtons.
pub(crate) fn force_scene(title: &str, meshes: Vec<Mesh>) -> Scene3d {
    Scene3d {
        title: title.to_string(),
        axis_labels: ["f_x (N)".into(), "f_y (N)".into(), "f_z (N)".into()],
        meshes,
        ..Default::default()
    }
}

/// Height unit of a 3-D surface over degree axes (all axes share one scale): the smallest
/// `m · 10^k`, m ∈ {1, 2, 5}, with `max / unit ≤ 100`, as (unit, label such as "2e3").
pub(crate) fn surface_unit(max: f64) -> (f64, String) {
    if !(max > 0.0 && max.is_finite()) {
        return (1.0, "1".into());
    }
    let k = (max.log10() - 2.0).floor() as i32;
    for kk in [k, k + 1] {
        for m in [1.0, 2.0, 5.0] {
            let unit = m * 10f64.powi(kk);
            if max / unit <= 100.0 {
                return (unit, format!("{m}e{kk}"));
            }
        }
    }
    (10f64.powi(k + 2), format!("1e{}", k + 2))
}
