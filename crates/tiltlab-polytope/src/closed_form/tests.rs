//! Tests of the Chapter 2 closed forms against the printed tables and the general route.

use super::*;
use std::f64::consts::PI;

type TestResult = Result<(), PolytopeError>;

/// Closed form vs independent numerical route (the brief's 1e-9 relative).
const RTOL: f64 = 1e-9;

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// Hybrid comparison with a failure message naming both values and the difference.
fn assert_close(what: &str, got: f64, want: f64, rtol: f64, atol: f64) {
    let diff = (got - want).abs();
    let tol = atol + rtol * got.abs().max(want.abs());
    assert!(
        got.is_finite() && want.is_finite() && diff <= tol,
        "{what}: got {got:e}, want {want:e}, |diff| = {diff:e} > tol {tol:e}"
    );
}

/// Relative error with a zero-safe denominator (for reporting the worst case of a sweep).
fn rel_err(got: f64, want: f64) -> f64 {
    let den = got.abs().max(want.abs());
    if den > 0.0 {
        (got - want).abs() / den
    } else {
        0.0
    }
}

// ---------------------------------------------------------------------------------------
// Independent route: H from the spinning axes (2.1), F_B as a parallelepiped, its section.
// ---------------------------------------------------------------------------------------

fn rot_z(angle: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]
}

fn rot_x(angle: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    [v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]]
}

/// (2.1): `z_Pi = R_z((i−1) 60°) R_x((−1)^i α) e₃`, rotor index `i` 1-based.
fn spin_axis(rotor_idx: usize, alpha: f64) -> [f64; 3] {
    let sign = if rotor_idx.is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    let yaw = (rotor_idx as f64 - 1.0) * PI / 3.0;
    rot_z(yaw, rot_x(sign * alpha, [0.0, 0.0, 1.0]))
}

/// Generators `ū H_α e_k = ū c_f (z_Pk + z_P(k+3))` (F_α B_α with B_α = [I₃ I₃]ᵀ).
fn generators(p: &HexParams) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for (k, col) in out.iter_mut().enumerate() {
        let a = spin_axis(k + 1, p.alpha);
        let b = spin_axis(k + 4, p.alpha);
        for r in 0..3 {
            col[r] = p.u_max * p.c_f * (a[r] + b[r]);
        }
    }
    out
}

fn det3(cols: &[[f64; 3]; 3]) -> f64 {
    let [a, b, c] = cols;
    a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1])
        + c[0] * (a[1] * b[2] - a[2] * b[1])
}

fn cross2(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// One chain of Andrew's monotone-chain hull (right turns and collinear points dropped).
fn half_hull<'a>(pts: impl Iterator<Item = &'a [f64; 2]>) -> Vec<[f64; 2]> {
    let mut chain: Vec<[f64; 2]> = Vec::new();
    for &q in pts {
        while chain.len() >= 2 && cross2(chain[chain.len() - 2], chain[chain.len() - 1], q) <= 0.0 {
            chain.pop();
        }
        chain.push(q);
    }
    chain.pop();
    chain
}

/// Andrew's monotone chain; counter-clockwise, collinear and duplicate points dropped.
fn convex_hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    if pts.len() < 3 {
        return pts;
    }
    let mut hull = half_hull(pts.iter());
    hull.extend(half_hull(pts.iter().rev()));
    hull
}

/// Section of the parallelepiped `Σ ε_k g_k`, `ε ∈ [0,1]³`, with the plane `f_z = z`:
/// intersect its 12 edges with the plane and take the 2-D hull.
fn section_polygon(p: &HexParams, z: f64) -> Vec<[f64; 2]> {
    let g = generators(p);
    let corner = |bits: usize| -> [f64; 3] {
        let mut v = [0.0; 3];
        for (k, gk) in g.iter().enumerate() {
            if bits & (1 << k) != 0 {
                for r in 0..3 {
                    v[r] += gk[r];
                }
            }
        }
        v
    };
    let mut pts = Vec::new();
    for bits in 0..8 {
        for j in 0..3 {
            if bits & (1 << j) != 0 {
                continue;
            }
            let (pa, pb) = (corner(bits), corner(bits | (1 << j)));
            let (da, db) = (pa[2] - z, pb[2] - z);
            if da * db <= 0.0 && (da - db).abs() > f64::MIN_POSITIVE {
                let lambda = da / (da - db);
                pts.push([
                    pa[0] + lambda * (pb[0] - pa[0]),
                    pa[1] + lambda * (pb[1] - pa[1]),
                ]);
            }
        }
    }
    convex_hull(pts)
}

fn signed_area(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|j| {
            let (a, b) = (poly[j], poly[(j + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        * 0.5
}

fn dist_origin_to_segment(a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let lambda = if len2 > 0.0 {
        (-(a[0] * d[0] + a[1] * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a[0] + lambda * d[0]).hypot(a[1] + lambda * d[1])
}

/// Radii (docs/decisions.md) of a CCW convex polygon: nearest edge (0 if the origin is outside),
/// farthest vertex.
fn polygon_radii(poly: &[[f64; 2]]) -> (f64, f64) {
    let n = poly.len();
    let r_o = poly.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
    let inside = (0..n).all(|j| cross2(poly[j], poly[(j + 1) % n], [0.0, 0.0]) >= 0.0);
    let r_i = if inside {
        (0..n)
            .map(|j| dist_origin_to_segment(poly[j], poly[(j + 1) % n]))
            .fold(f64::INFINITY, f64::min)
    } else {
        0.0
    };
    (r_i, r_o)
}

/// `1 − F₃(s)`, the Irwin–Hall survival function of the sum of three U(0, 1).
fn irwin_hall_3_survival(s: f64) -> f64 {
    if s <= 0.0 {
        1.0
    } else if s <= 1.0 {
        1.0 - s * s * s / 6.0
    } else if s <= 2.0 {
        1.0 - (-2.0 * s * s * s + 9.0 * s * s - 9.0 * s + 3.0) / 6.0
    } else if s <= 3.0 {
        (3.0 - s).powi(3) / 6.0
    } else {
        0.0
    }
}

/// `∫_w^{h_max} A(z) dz` with Simpson's rule on the pieces between vertex heights (the
/// section area is quadratic on each, so Simpson is exact up to rounding).
fn extra_hover_volume_by_slices(p: &HexParams) -> f64 {
    let step = generators(p)[0][2]; // vertical extent of one generator, 2 c_f c ū
    let top = 3.0 * step;
    let mut knots = vec![p.weight];
    knots.extend(
        [step, 2.0 * step]
            .into_iter()
            .filter(|&z| z > p.weight && z < top),
    );
    knots.push(top);
    let area_at = |z: f64| signed_area(&section_polygon(p, z));
    knots
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| {
            let (z0, z1) = (w[0], w[1]);
            (z1 - z0) / 6.0 * (area_at(z0) + 4.0 * area_at(0.5 * (z0 + z1)) + area_at(z1))
        })
        .sum()
}

/// Platforms spanning all four cases at different angles: (c_f, ū, weight).
const PLATFORMS: [(f64, f64, f64); 5] = [
    (1.5e-3, 11_664.0, 3.5 * 9.81), // Table 2.1: A < 11.1° < B < 60.6° < C < 70.9° < D
    (1.5e-3, 11_664.0, 9.81),       // light: A up to 73.7°
    (1.5e-3, 11_664.0, 5.0 * 9.81), // no case A
    (1.5e-3, 11_664.0, 8.0 * 9.81), // only C and D
    (8.5e-6, 1.2e6, 1.2 * 9.81),    // different actuator scale
];

/// `(platform, α)` for α = 0.5°, 1.0°, …, 89.5°.
fn sweep() -> impl Iterator<Item = Result<HexParams, PolytopeError>> {
    PLATFORMS.into_iter().flat_map(|(c_f, u_max, weight)| {
        (1..180).map(move |j| HexParams::new(c_f, u_max, weight, deg(0.5 * j as f64)))
    })
}

// ---------------------------------------------------------------------------------------
// Tests.
// ---------------------------------------------------------------------------------------

#[test]
fn h_matrix_matches_rotor_axes_and_volume_matches_determinant() -> TestResult {
    for p in sweep() {
        let p = p?;
        let g = generators(&p);
        let h = h_matrix(&p);
        let scale = p.c_f * p.u_max;
        for (k, gk) in g.iter().enumerate() {
            for r in 0..3 {
                // Entries are O(c_f ū); compare with an absolute tolerance at that scale.
                assert_close("ū H_α entry", p.u_max * h[r][k], gk[r], 0.0, 1e-14 * scale);
            }
        }
        assert_close("V_FB vs |det(ū H)|", v_fb(&p), det3(&g).abs(), RTOL, 0.0);
    }
    Ok(())
}

#[test]
fn v_fb_maximum_is_at_atan_sqrt2() -> TestResult {
    // d/dα (c s²) = 0 ⇔ tan² α = 2: the thesis's "maximum near 55°" is 54.7356°.
    let best = 2.0_f64.sqrt().atan();
    let p0 = HexParams::table_2_1(best, THESIS_GRAVITY)?;
    for delta in [-1e-3, 1e-3] {
        let p = HexParams::table_2_1(best + delta, THESIS_GRAVITY)?;
        assert!(v_fb(&p) < v_fb(&p0), "V_FB not maximal at atan √2");
    }
    Ok(())
}

#[test]
fn section_matches_closed_forms_in_every_case() -> TestResult {
    let mut counts = [0_usize; 4];
    let mut worst = [0.0_f64; 4]; // area, r_i, r_o, vertices
    for p in sweep() {
        let p = p?;
        let case = hover_case(&p);
        let poly = section_polygon(&p, p.weight);
        let verts = hover_vertices(&p);
        assert_eq!(verts.len(), case.vertex_count());
        let idx = match case {
            HoverCase::A => 0,
            HoverCase::B => 1,
            HoverCase::C => 2,
            HoverCase::D => 3,
        };
        counts[idx] += 1;
        if case == HoverCase::D {
            assert!(poly.is_empty(), "case D but the section is {poly:?}");
            assert!(hover_radii(&p).is_none());
            assert_close("area in D", hover_area(&p), 0.0, 0.0, 0.0);
            continue;
        }
        let area_ref = signed_area(&poly);
        let area = hover_area(&p);
        assert_close("A_FBh (2.11) vs section", area, area_ref, RTOL, 0.0);
        // (2.10) on the returned vertices: same area, and counter-clockwise (signed > 0).
        assert_close("(2.10) vs (2.11)", shoelace_area(&verts), area, RTOL, 0.0);
        assert_close(
            "signed (2.10) vs (2.11)",
            signed_area(&verts),
            area,
            RTOL,
            0.0,
        );
        worst[0] = worst[0].max(rel_err(area, area_ref));

        let (ri_ref, ro_ref) = polygon_radii(&poly);
        let Some((r_i, r_o)) = hover_radii(&p) else {
            panic!("radii missing in case {case:?}");
        };
        assert_close("r_i vs nearest edge", r_i, ri_ref, RTOL, 0.0);
        assert_close("r_o vs farthest vertex", r_o, ro_ref, RTOL, 0.0);
        worst[1] = worst[1].max(rel_err(r_i, ri_ref));
        worst[2] = worst[2].max(rel_err(r_o, ro_ref));

        // Vertex sets agree both ways, to RTOL of the polygon's size.
        let tol = RTOL * ro_ref;
        let near = |a: [f64; 2], set: &[[f64; 2]]| {
            set.iter()
                .map(|b| (a[0] - b[0]).hypot(a[1] - b[1]))
                .fold(f64::INFINITY, f64::min)
        };
        for &v in &verts {
            let d = near(v, &poly);
            worst[3] = worst[3].max(d / ro_ref);
            assert!(
                d <= tol,
                "{case:?} α = {}: vertex {v:?} not in section",
                p.alpha
            );
        }
        for &v in &poly {
            assert!(near(v, &verts) <= tol, "section vertex {v:?} missing");
        }
    }
    eprintln!("sweep cases A/B/C/D = {counts:?}; worst rel err area/r_i/r_o/vertex = {worst:?}");
    assert!(
        counts.iter().all(|&n| n >= 20),
        "too few samples per case: {counts:?}"
    );
    Ok(())
}

#[test]
fn v_fbh_matches_irwin_hall_and_slice_integration() -> TestResult {
    let mut worst = [0.0_f64; 2];
    for p in sweep() {
        let p = p?;
        let s = hover_load_ratio(&p);
        let expected_case = if s <= 1.0 {
            HoverCase::A
        } else if s <= 2.0 {
            HoverCase::B
        } else if s <= 3.0 {
            HoverCase::C
        } else {
            HoverCase::D
        };
        assert_eq!(hover_case(&p), expected_case, "case vs S = {s}");
        let closed = v_fbh(&p);
        let by_cdf = v_fb(&p) * irwin_hall_3_survival(s);
        let by_slices = extra_hover_volume_by_slices(&p);
        assert_close("(2.12) vs Irwin–Hall", closed, by_cdf, RTOL, 0.0);
        assert_close("(2.12) vs slices", closed, by_slices, RTOL, 0.0);
        worst[0] = worst[0].max(rel_err(closed, by_cdf));
        worst[1] = worst[1].max(rel_err(closed, by_slices));
    }
    eprintln!("worst rel err V_FBh vs Irwin–Hall / slices = {worst:?}");
    Ok(())
}

#[test]
fn psi_is_the_angle_between_a_generator_and_e3() -> TestResult {
    for p in sweep() {
        let p = p?;
        let g = generators(&p)[0];
        let norm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        let psi_ref = (g[2] / norm).clamp(-1.0, 1.0).acos();
        // acos near 1 loses half the digits at small α; compare tangents instead there.
        let terms = pyramid_terms(&p);
        assert_close("tan ψ", terms.psi.tan(), g[0].hypot(g[1]) / g[2], RTOL, 0.0);
        assert_close("ψ", terms.psi, psi_ref, 1e-7, 1e-7);
        assert_close(
            "edge length 2 c_f ū",
            norm,
            2.0 * p.c_f * p.u_max,
            RTOL,
            0.0,
        );
    }
    Ok(())
}

#[test]
fn case_boundaries_bracket_the_cases() -> TestResult {
    for (c_f, u_max, weight) in PLATFORMS {
        let b = case_boundaries(c_f, u_max, weight);
        assert!(b[0] <= b[1] && b[1] <= b[2] && b[2] < FRAC_PI_2, "{b:?}");
        // Just inside each interval (1e-9 rad away from a boundary) the case is as documented.
        let eps = 1e-9;
        let at = |a: f64| HexParams::new(c_f, u_max, weight, a).map(|p| hover_case(&p));
        let cases = [HoverCase::A, HoverCase::B, HoverCase::C, HoverCase::D];
        for (j, &bound) in b.iter().enumerate() {
            if bound > eps {
                assert_eq!(at(bound - eps)?, cases[j], "below boundary {j}");
            }
            // Above a boundary the next case holds, unless it is empty (next boundary equal).
            if b.get(j + 1).is_none_or(|&next| next > bound + eps) {
                assert_eq!(at(bound + eps)?, cases[j + 1], "above boundary {j}");
            }
        }
    }
    // Clamping: w > 2 c_f ū ⇒ no case A; w > 6 c_f ū ⇒ only D.
    let b = case_boundaries(1.0, 1.0, 3.0);
    assert_close("α_AB clamped", b[0], 0.0, 0.0, 0.0);
    assert_close("α_BC", b[1], 0.75_f64.acos(), RTOL, 0.0);
    let b = case_boundaries(1.0, 1.0, 7.0);
    assert!(b.iter().all(|&x| x.abs() <= 0.0), "{b:?}");
    assert_eq!(
        hover_case(&HexParams::new(1.0, 1.0, 7.0, 0.0)?),
        HoverCase::D
    );
    Ok(())
}

#[test]
fn closed_forms_are_continuous_across_case_boundaries() -> TestResult {
    // Across each boundary the formulas switch; the values must not jump.
    let eps = 1e-8;
    for (c_f, u_max, weight) in PLATFORMS {
        for bound in case_boundaries(c_f, u_max, weight) {
            if bound <= eps {
                continue;
            }
            let lo = HexParams::new(c_f, u_max, weight, bound - eps)?;
            let hi = HexParams::new(c_f, u_max, weight, bound + eps)?;
            let k = c_f * u_max;
            // Derivatives are at most O(10 k^n) per radian here, so a 2e-8 rad step moves the
            // values by ≲ 1e-6 k^n; a wrong branch would jump by O(k^n).
            assert_close("area", hover_area(&lo), hover_area(&hi), 0.0, 1e-5 * k * k);
            assert_close("V_FBh", v_fbh(&lo), v_fbh(&hi), 0.0, 1e-5 * k * k * k);
            let r_lo = hover_radii(&lo).unwrap_or((0.0, 0.0));
            let r_hi = hover_radii(&hi).unwrap_or((0.0, 0.0));
            assert_close("r_i", r_lo.0, r_hi.0, 0.0, 1e-5 * k);
            assert_close("r_o", r_lo.1, r_hi.1, 0.0, 1e-5 * k);
        }
    }
    Ok(())
}

#[test]
fn inner_radius_peaks_at_the_regular_hexagon() -> TestResult {
    // §2.5: r_i is largest in case B where the hexagon is regular, i.e. S = 3/2.
    let p = HexParams::table_2_1(0.0, THESIS_GRAVITY)?;
    let alpha_regular = (p.weight / (3.0 * p.c_f * p.u_max)).acos();
    let peak = HexParams {
        alpha: alpha_regular,
        ..p
    };
    let Some((ri_peak, _)) = hover_radii(&peak) else {
        panic!("no radii at the regular hexagon");
    };
    for delta in [-1e-3, 1e-3] {
        let q = HexParams {
            alpha: alpha_regular + delta,
            ..p
        };
        let ri = hover_radii(&q).map_or(0.0, |r| r.0);
        assert!(ri < ri_peak, "r_i not maximal at S = 3/2");
    }
    // Regular: all six edges equal.
    let v = hover_vertices(&peak);
    let lens: Vec<f64> = (0..6)
        .map(|j| (v[j][0] - v[(j + 1) % 6][0]).hypot(v[j][1] - v[(j + 1) % 6][1]))
        .collect();
    for len in &lens {
        assert_close("regular hexagon edge", *len, lens[0], RTOL, 0.0);
    }
    Ok(())
}

// -- Table 2.3 --------------------------------------------------------------------------

const TABLE_2_3_ALPHA_DEG: [f64; 5] = [42.0, 49.5, 54.5, 55.0, 60.5];
const PRINTED_V_FB: [f64; 5] = [37039.0, 41802.0, 42843.0, 42843.0, 41523.0];
const PRINTED_A_FBH: [f64; 5] = [1022.0, 1379.0, 1505.0, 1506.0, 1222.0];
const PRINTED_R_O: [f64; 5] = [20.71, 23.05, 25.26, 25.55, 30.34];
const PRINTED_R_I: [f64; 5] = [15.46, 19.81, 18.66, 18.48, 15.34];
const PRINTED_V_FBH: [f64; 5] = [23450.0, 20577.0, 15441.0, 14802.0, 7089.0];

/// Whether `value` rounded to `decimals` places gives the printed cell.
fn rounds_to(value: f64, printed: f64, decimals: i32) -> bool {
    let scale = 10_f64.powi(decimals);
    ((value * scale).round() - (printed * scale).round()).abs() < 0.5
}

fn table_2_3(g: f64) -> Result<[[f64; 5]; 5], PolytopeError> {
    let mut rows = [[0.0; 5]; 5];
    for (j, a) in TABLE_2_3_ALPHA_DEG.into_iter().enumerate() {
        let p = HexParams::table_2_1(deg(a), g)?;
        assert_eq!(hover_case(&p), HoverCase::B, "Table 2.3 is all case B");
        let (r_i, r_o) = hover_radii(&p).unwrap_or((f64::NAN, f64::NAN));
        rows[0][j] = v_fb(&p);
        rows[1][j] = hover_area(&p);
        rows[2][j] = r_o;
        rows[3][j] = r_i;
        rows[4][j] = v_fbh(&p);
    }
    Ok(rows)
}

#[test]
fn table_2_3_geometry_rows_match_print_with_g_9_81() -> TestResult {
    let rows = table_2_3(THESIS_GRAVITY)?;
    let g0 = table_2_3(STANDARD_GRAVITY)?;
    let names = ["V_FB", "A_FBh", "r_o", "r_i", "V_FBh"];
    for (name, (r81, r0)) in names.iter().zip(rows.iter().zip(g0.iter())) {
        eprintln!("{name:>6} g=9.81: {r81:10.3?}\n{name:>6} g=g0  : {r0:10.3?}");
    }
    for j in 0..5 {
        assert!(
            rounds_to(rows[0][j], PRINTED_V_FB[j], 0),
            "V_FB col {j}: {}",
            rows[0][j]
        );
        assert!(
            rounds_to(rows[2][j], PRINTED_R_O[j], 2),
            "r_o col {j}: {}",
            rows[2][j]
        );
        assert!(
            rounds_to(rows[3][j], PRINTED_R_I[j], 2),
            "r_i col {j}: {}",
            rows[3][j]
        );
        // A_FBh at 60.5° is the one cell that matches no gravity (see the regression test).
        if j != 4 {
            assert!(
                rounds_to(rows[1][j], PRINTED_A_FBH[j], 0),
                "A col {j}: {}",
                rows[1][j]
            );
        }
    }
    Ok(())
}

#[test]
fn table_2_3_v_fbh_row_matches_standard_gravity_not_9_81() -> TestResult {
    let g0 = table_2_3(STANDARD_GRAVITY)?;
    let g81 = table_2_3(THESIS_GRAVITY)?;
    for j in 0..5 {
        assert!(
            rounds_to(g0[4][j], PRINTED_V_FBH[j], 0),
            "g0 col {j}: {}",
            g0[4][j]
        );
        assert!(
            !rounds_to(g81[4][j], PRINTED_V_FBH[j], 0),
            "9.81 col {j}: {}",
            g81[4][j]
        );
    }
    Ok(())
}

#[test]
fn regression_table_2_3_area_at_60_5_deg_is_off_by_one() -> TestResult {
    // Printed 1222; 9.81 gives 1222.504 (→ 1223) and g0 gives 1224.119 (→ 1224).
    let a81 = hover_area(&HexParams::table_2_1(deg(60.5), THESIS_GRAVITY)?);
    let a0 = hover_area(&HexParams::table_2_1(deg(60.5), STANDARD_GRAVITY)?);
    assert_close("A(60.5°, 9.81)", a81, 1222.504, 0.0, 1e-3);
    assert_close("A(60.5°, g0)", a0, 1224.119, 0.0, 1e-3);
    assert!(!rounds_to(a81, PRINTED_A_FBH[4], 0) && !rounds_to(a0, PRINTED_A_FBH[4], 0));
    assert_close("printed vs 9.81", PRINTED_A_FBH[4], a81, 0.0, 0.51);
    Ok(())
}

#[test]
fn regression_printed_vertex_order_breaks_shoelace_in_case_b() -> TestResult {
    let p = HexParams::table_2_1(deg(42.0), THESIS_GRAVITY)?;
    let v = hover_vertices(&p); // [P1, P5, P6, P3, P4, P2]
    let printed_order = [v[0], v[5], v[3], v[4], v[1], v[2]]; // P1 … P6
    assert_close("cyclic order", shoelace_area(&v), 1022.289, 0.0, 1e-3);
    assert_close(
        "printed order",
        shoelace_area(&printed_order),
        328.950,
        0.0,
        1e-3,
    );
    Ok(())
}

// -- Degenerate and malformed inputs ----------------------------------------------------

#[test]
fn new_rejects_malformed_input() {
    let ok = (1.5e-3, 11_664.0, 34.335, 0.5);
    let bad_values = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    for bad in bad_values {
        for field in 0..4 {
            let mut v = [ok.0, ok.1, ok.2, ok.3];
            v[field] = bad;
            let err = HexParams::new(v[0], v[1], v[2], v[3]);
            assert!(
                matches!(err, Err(PolytopeError::NonFinite { .. })),
                "field {field} = {bad}: {err:?}"
            );
        }
    }
    for (c_f, u_max, weight, alpha, field) in [
        (0.0, 1.0, 1.0, 0.5, "c_f"),
        (-1.0, 1.0, 1.0, 0.5, "c_f"),
        (1.0, 0.0, 1.0, 0.5, "u_max"),
        (1.0, 1.0, -0.0, 0.5, "weight"),
        (1.0, 1.0, 1.0, -1e-12, "alpha"),
        (1.0, 1.0, 1.0, FRAC_PI_2, "alpha"),
        (1.0, 1.0, 1.0, 2.0, "alpha"),
        (1e200, 1e200, 1.0, 0.5, "c_f * u_max"),
        (1e60, 1e60, 1.0, 0.5, "c_f * u_max"),
    ] {
        match HexParams::new(c_f, u_max, weight, alpha) {
            Err(PolytopeError::OutOfRange { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected OutOfRange for {field}, got {other:?}"),
        }
    }
    let err = HexParams::from_mass(1.0, 1.0, 1.0, f64::NAN, 0.5);
    assert!(matches!(
        err,
        Err(PolytopeError::NonFinite { field: "g", .. })
    ));
    let msg = HexParams::new(1.0, 1.0, 1.0, 2.0).map_or_else(|e| e.to_string(), |_| String::new());
    assert!(
        msg.contains("alpha") && msg.contains("out of range"),
        "{msg}"
    );
}

fn assert_all_finite(p: &HexParams) {
    let terms = pyramid_terms(p);
    let scalars = [
        v_fb(p),
        hover_area(p),
        v_fbh(p),
        terms.h_max,
        terms.h_plus,
        terms.h_delta,
        terms.psi,
        terms.a,
        terms.l_delta,
        terms.area_delta,
        terms.v_delta,
    ];
    assert!(scalars.iter().all(|x| x.is_finite()), "{p:?}: {scalars:?}");
    assert!(
        v_fb(p) >= 0.0 && hover_area(p) >= 0.0 && v_fbh(p) >= 0.0,
        "{p:?}"
    );
    assert!(
        hover_vertices(p).iter().flatten().all(|x| x.is_finite()),
        "{p:?}"
    );
    if let Some((r_i, r_o)) = hover_radii(p) {
        assert!(r_i.is_finite() && r_o.is_finite() && r_i <= r_o, "{p:?}");
    }
    let s = hover_load_ratio(p);
    assert!(!s.is_nan() && s >= 0.0, "{p:?}: S = {s}");
    let b = case_boundaries(p.c_f, p.u_max, p.weight);
    assert!(b.iter().all(|x| x.is_finite()), "{p:?}: {b:?}");
}

#[test]
fn alpha_zero_gives_exact_zeros() -> TestResult {
    let p = HexParams::table_2_1(0.0, THESIS_GRAVITY)?;
    assert_all_finite(&p);
    assert_eq!(hover_case(&p), HoverCase::A);
    assert_close("V_FB(0)", v_fb(&p), 0.0, 0.0, 0.0);
    assert_close("A(0)", hover_area(&p), 0.0, 0.0, 0.0);
    assert_close("V_FBh(0)", v_fbh(&p), 0.0, 0.0, 0.0);
    assert_eq!(
        hover_radii(&p).map(|(a, b)| a.abs() + b.abs() <= 0.0),
        Some(true)
    );
    assert!(hover_vertices(&p).iter().flatten().all(|x| x.abs() <= 0.0));
    // A heavy collinear platform at α = 0 is case B but still all zeros.
    let heavy = HexParams::new(1.5e-3, 11_664.0, 50.0, 0.0)?;
    assert_eq!(hover_case(&heavy), HoverCase::B);
    assert_all_finite(&heavy);
    assert_close("V_FBh(0) heavy", v_fbh(&heavy), 0.0, 0.0, 0.0);
    Ok(())
}

#[test]
fn extreme_parameters_never_give_non_finite_results() -> TestResult {
    let alphas = [0.0, 1e-300, 1e-8, 0.5, 1.5, FRAC_PI_2.next_down()];
    let magnitudes = [1e-300, 1e-10, 1.0, 1e10, 1e50, 1e100];
    let weights = [1e-300, 1e-10, 1.0, 1e10, 1e300, f64::MAX];
    let mut accepted = 0;
    for &c_f in &magnitudes {
        for &u_max in &magnitudes {
            for &weight in &weights {
                for &alpha in &alphas {
                    if let Ok(p) = HexParams::new(c_f, u_max, weight, alpha) {
                        accepted += 1;
                        assert_all_finite(&p);
                    }
                }
            }
        }
    }
    assert!(accepted > 1000, "only {accepted} accepted");
    // Just below 90° the Table 2.1 platform cannot hover.
    let p = HexParams::table_2_1(FRAC_PI_2.next_down(), THESIS_GRAVITY)?;
    assert_eq!(hover_case(&p), HoverCase::D);
    assert!(hover_vertices(&p).is_empty() && hover_radii(&p).is_none());
    Ok(())
}

#[test]
fn hand_built_nan_params_do_not_panic() {
    let p = HexParams {
        c_f: f64::NAN,
        u_max: 1.0,
        weight: 1.0,
        alpha: f64::NAN,
    };
    assert!(p.validate().is_err());
    assert_eq!(hover_case(&p), HoverCase::D);
    assert!(hover_vertices(&p).is_empty() && hover_radii(&p).is_none());
    let _ = (v_fb(&p), hover_area(&p), v_fbh(&p), pyramid_terms(&p));
    let _ = case_boundaries(f64::NAN, -1.0, 0.0);
}
