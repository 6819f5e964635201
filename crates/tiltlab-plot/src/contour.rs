//! Marching-squares iso-lines on a rectilinear grid.

/// Iso-line segments of `field` at `level` (marching squares).
///
/// The grid is rectilinear: `xs` (length `nx`) and `ys` (length `ny`) are
/// the node coordinates and `field` is row-major,
/// `field[iy * nx + ix]` being the value at `(xs[ix], ys[iy])`. Crossing
/// points are linearly interpolated along cell edges; a node exactly at
/// `level` counts as "above". Saddle cells are resolved with the cell-centre
/// average. Cells with a non-finite corner value (or coordinate) are
/// skipped, so NaN holes simply leave gaps.
///
/// Returns an empty vector when the shape is inconsistent
/// (`field.len() != nx * ny`), the grid has fewer than 2×2 nodes, or `level`
/// is not finite. Segments are not joined or ordered; each is returned once.
pub fn contour_segments(xs: &[f64], ys: &[f64], field: &[f64], level: f64) -> Vec<[(f64, f64); 2]> {
    let (nx, ny) = (xs.len(), ys.len());
    let mut out = Vec::new();
    if nx < 2 || ny < 2 || nx.checked_mul(ny) != Some(field.len()) || !level.is_finite() {
        return out;
    }
    for iy in 0..ny - 1 {
        for ix in 0..nx - 1 {
            let (x0, x1, y0, y1) = (xs[ix], xs[ix + 1], ys[iy], ys[iy + 1]);
            if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
                continue;
            }
            // Corners counter-clockwise: 0 (x0,y0), 1 (x1,y0), 2 (x1,y1), 3 (x0,y1).
            let v = [
                field[iy * nx + ix],
                field[iy * nx + ix + 1],
                field[(iy + 1) * nx + ix + 1],
                field[(iy + 1) * nx + ix],
            ];
            if v.iter().any(|z| !z.is_finite()) {
                continue;
            }
            let p = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
            let above = v.map(|z| z >= level);
            let case = above
                .iter()
                .enumerate()
                .fold(0u8, |acc, (i, &a)| acc | (u8::from(a) << i));
            if case == 0 || case == 15 {
                continue;
            }
            // Edges, each oriented from lower to higher coordinate so that
            // neighbouring cells compute bit-identical crossing points:
            // e0 bottom 0→1, e1 right 1→2, e2 top 3→2, e3 left 0→3.
            const EDGES: [(usize, usize); 4] = [(0, 1), (1, 2), (3, 2), (0, 3)];
            let cross = |e: usize| -> (f64, f64) {
                let (a, b) = EDGES[e];
                let (va, vb) = (v[a], v[b]);
                let t = if vb == va {
                    0.5
                } else {
                    ((level - va) / (vb - va)).clamp(0.0, 1.0)
                };
                (
                    p[a].0 + t * (p[b].0 - p[a].0),
                    p[a].1 + t * (p[b].1 - p[a].1),
                )
            };
            let crossed: Vec<usize> = (0..4)
                .filter(|&e| {
                    let (a, b) = EDGES[e];
                    above[a] != above[b]
                })
                .collect();
            match case {
                5 | 10 => {
                    let centre_above = (v[0] + v[1] + v[2] + v[3]) / 4.0 >= level;
                    // Case 5: corners 0 and 2 above; case 10: 1 and 3 above.
                    // Isolate the two corners that are *not* connected
                    // through the centre.
                    let isolate_odd = (case == 5) == centre_above;
                    let pairs = if isolate_odd {
                        [(0, 1), (2, 3)] // around corners 1 and 3
                    } else {
                        [(3, 0), (1, 2)] // around corners 0 and 2
                    };
                    for (ea, eb) in pairs {
                        out.push([cross(ea), cross(eb)]);
                    }
                }
                _ => {
                    if let [ea, eb] = crossed[..] {
                        out.push([cross(ea), cross(eb)]);
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    }

    #[test]
    fn unit_circle() {
        let xs = grid(41, -2.0, 2.0);
        let ys = grid(41, -2.0, 2.0);
        let field: Vec<f64> = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| x * x + y * y))
            .collect();
        let segs = contour_segments(&xs, &ys, &field, 1.0);
        assert!(segs.len() > 40, "{}", segs.len());
        let mut total = 0.0;
        for [a, b] in &segs {
            for p in [a, b] {
                let r = (p.0 * p.0 + p.1 * p.1).sqrt();
                assert!((r - 1.0).abs() < 0.01, "endpoint at radius {r}");
            }
            total += ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        }
        let tau = std::f64::consts::TAU;
        assert!((total - tau).abs() / tau < 0.01, "length {total} vs {tau}");
    }

    #[test]
    fn closed_curve_endpoints_pair_up() {
        // Every endpoint of a closed iso-line is shared by exactly two segments.
        let xs = grid(21, -2.0, 2.0);
        let ys = grid(17, -2.0, 2.0);
        let field: Vec<f64> = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| x * x + 2.0 * y * y))
            .collect();
        let segs = contour_segments(&xs, &ys, &field, 1.3);
        let mut counts = std::collections::HashMap::new();
        for s in &segs {
            for p in s {
                *counts.entry((p.0.to_bits(), p.1.to_bits())).or_insert(0) += 1;
            }
        }
        assert!(counts.values().all(|&c| c == 2), "{counts:?}");
    }

    #[test]
    fn saddle_and_nan_and_bad_shape() {
        let xs = [0.0, 1.0];
        let ys = [0.0, 1.0];
        // Saddle: two segments.
        assert_eq!(
            contour_segments(&xs, &ys, &[1.0, 0.0, 0.0, 1.0], 0.5).len(),
            2
        );
        assert_eq!(
            contour_segments(&xs, &ys, &[0.0, 1.0, 1.0, 0.0], 0.6).len(),
            2
        );
        assert_eq!(
            contour_segments(&xs, &ys, &[0.0, 1.0, 1.0, 0.0], 0.4).len(),
            2
        );
        // NaN corner: skipped.
        assert!(contour_segments(&xs, &ys, &[f64::NAN, 0.0, 1.0, 0.0], 0.5).is_empty());
        // Wrong shape / degenerate input: empty.
        assert!(contour_segments(&xs, &ys, &[1.0, 0.0, 0.0], 0.5).is_empty());
        assert!(contour_segments(&[0.0], &ys, &[1.0, 0.0], 0.5).is_empty());
        assert!(contour_segments(&xs, &ys, &[1.0, 0.0, 1.0, 0.0], f64::NAN).is_empty());
        // Single straight crossing.
        let segs = contour_segments(&xs, &ys, &[0.0, 1.0, 0.0, 1.0], 0.25);
        assert_eq!(segs.len(), 1);
        for p in segs[0] {
            assert!((p.0 - 0.25).abs() < 1e-12);
        }
    }
}
