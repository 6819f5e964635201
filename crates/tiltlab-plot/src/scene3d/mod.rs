//! Orthographic 3-D scenes of translucent, flat-shaded polygon meshes.
//!
//! The renderer is self-contained: vertices are projected with an
//! orthographic camera, faces are ordered back to front (painter's
//! algorithm) and filled with a Lambert-shaded, translucent colour.
//!
//! Ordering: faces are sorted by the depth of their centroid, planar meshes
//! first acting as splitting planes (a small BSP tree); see [`depth_order`].

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

mod depth_order;

use depth_order::{Frag, V3, cross, dot, lerp, newell, norm, order, sub};

use crate::{
    DEFAULT_SIZE, DrawResult, Msg, PlotError, Render, anchored, fmt_tick, nice_ticks, text_style,
    write_both,
};

/// A polygon mesh drawn in a [`Scene3d`].
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Faces, each a planar polygon given by its vertices in order (at
    /// least three). Faces with non-finite vertices are skipped.
    pub faces: Vec<Vec<[f64; 3]>>,
    /// Base colour (shaded per face).
    pub rgb: (u8, u8, u8),
    /// Fill opacity in `[0, 1]` (0 gives a wire frame when `draw_edges`).
    pub alpha: f64,
    /// Whether to outline the faces in a darker colour.
    pub draw_edges: bool,
    /// Legend label (empty: no legend entry).
    pub label: String,
}

impl Default for Mesh {
    fn default() -> Self {
        Self {
            faces: Vec::new(),
            rgb: (31, 119, 180),
            alpha: 0.6,
            draw_edges: true,
            label: String::new(),
        }
    }
}

impl Mesh {
    /// Builds a mesh from a vertex list and faces given as vertex indices
    /// (out-of-range indices drop the face).
    pub fn from_indexed(
        vertices: &[[f64; 3]],
        faces: &[Vec<usize>],
        rgb: (u8, u8, u8),
        alpha: f64,
        label: impl Into<String>,
    ) -> Self {
        let faces = faces
            .iter()
            .filter_map(|f| f.iter().map(|&i| vertices.get(i).copied()).collect())
            .collect();
        Self {
            faces,
            rgb,
            alpha,
            draw_edges: true,
            label: label.into(),
        }
    }
}

/// A 3-D scene: meshes in a bounding box seen by an orthographic camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene3d {
    /// Title above the picture.
    pub title: String,
    /// Descriptions of the x, y and z axes.
    pub axis_labels: [String; 3],
    /// Meshes to draw.
    pub meshes: Vec<Mesh>,
    /// Viewer direction around the z axis, in degrees from +x towards +y
    /// (−60 looks at the scene from the front right, like matplotlib).
    pub azimuth_deg: f64,
    /// Viewer elevation above the x–y plane, in degrees.
    pub elevation_deg: f64,
    /// Picture size in pixels.
    pub size: (u32, u32),
    /// Draw the bounding box back panes with grid lines, tick labels and
    /// axis descriptions.
    pub show_axes: bool,
}

impl Default for Scene3d {
    fn default() -> Self {
        Self {
            title: String::new(),
            axis_labels: [String::from("x"), String::from("y"), String::from("z")],
            meshes: Vec::new(),
            azimuth_deg: -60.0,
            elevation_deg: 25.0,
            size: DEFAULT_SIZE,
            show_axes: true,
        }
    }
}

/// Draws a [`Scene3d`] to `<stem>.svg` and `<stem>.png`.
///
/// All three axes share one scale (a cube looks like a cube). Returns
/// [`PlotError::EmptyData`] when no mesh has a usable face and
/// [`PlotError::InvalidAxis`] for non-finite view angles.
pub fn scene3d(stem: &Path, scene: &Scene3d) -> Result<Vec<PathBuf>, PlotError> {
    let prepared = prepare(scene)?;
    write_both(stem, scene.size, &prepared)
}

struct Prepared<'a> {
    scene: &'a Scene3d,
    frags: Vec<Frag>,
    lo: V3,
    hi: V3,
    view: V3,
    right: V3,
    up: V3,
}

fn prepare(scene: &Scene3d) -> Result<Prepared<'_>, PlotError> {
    if !(scene.azimuth_deg.is_finite() && scene.elevation_deg.is_finite()) {
        return Err(PlotError::InvalidAxis {
            what: "view angles",
            reason: "azimuth and elevation must be finite",
        });
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut faces: Vec<(usize, Vec<V3>, V3)> = Vec::new();
    for (mi, m) in scene.meshes.iter().enumerate() {
        for f in &m.faces {
            if f.len() < 3 || f.iter().flatten().any(|c| !c.is_finite()) {
                continue;
            }
            let Some(n) = newell(f) else { continue };
            for p in f {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            faces.push((mi, f.clone(), n));
        }
    }
    if faces.is_empty() {
        return Err(PlotError::EmptyData { what: "3-D scene" });
    }
    let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    if !ext.is_finite() {
        return Err(PlotError::InvalidAxis {
            what: "3-D scene",
            reason: "coordinates are too large",
        });
    }
    // Give degenerate (flat) directions some thickness.
    for k in 0..3 {
        if hi[k] - lo[k] <= ext * 1e-9 {
            let pad = if ext > 0.0 { ext * 0.05 } else { 0.5 };
            lo[k] -= pad;
            hi[k] += pad;
        }
    }
    let diam = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max) * 3f64.sqrt();
    let eps = diam * 1e-9;

    // Planar meshes become splitting sheets.
    let mut sheet = vec![false; scene.meshes.len()];
    for (mi, s) in sheet.iter_mut().enumerate() {
        let mut mf = faces.iter().filter(|f| f.0 == mi);
        if let Some((_, f0, n0)) = mf.next() {
            let d0 = dot(*n0, f0[0]);
            *s = faces
                .iter()
                .filter(|f| f.0 == mi)
                .all(|(_, f, _)| f.iter().all(|&p| (dot(*n0, p) - d0).abs() <= diam * 1e-7));
        }
    }
    let frags: Vec<Frag> = faces
        .into_iter()
        .map(|(mesh, pts, normal)| Frag {
            orig: vec![true; pts.len()],
            pts,
            mesh,
            normal,
            sheet: sheet[mesh],
        })
        .collect();

    let (az, el) = (
        scene.azimuth_deg.to_radians(),
        scene.elevation_deg.to_radians(),
    );
    let view = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
    let right = [-az.sin(), az.cos(), 0.0];
    let up = cross(view, right);
    let frags = order(frags, view, eps, 16);
    Ok(Prepared {
        scene,
        frags,
        lo,
        hi,
        view,
        right,
        up,
    })
}

/// Screen mapping: world → pixel.
struct Camera {
    c: V3,
    right: V3,
    up: V3,
    scale: f64,
    px0: f64,
    py0: f64,
}

impl Camera {
    fn px(&self, p: V3) -> (f64, f64) {
        let d = sub(p, self.c);
        (
            self.px0 + self.scale * dot(d, self.right),
            self.py0 - self.scale * dot(d, self.up),
        )
    }
    fn pxi(&self, p: V3) -> (i32, i32) {
        let (x, y) = self.px(p);
        (x.round() as i32, y.round() as i32)
    }
}

fn shade(rgb: (u8, u8, u8), k: f64) -> RGBColor {
    let f = |c: u8| (f64::from(c) * k).round().clamp(0.0, 255.0) as u8;
    RGBColor(f(rgb.0), f(rgb.1), f(rgb.2))
}

/// Text anchor for a label placed in screen direction `o` from its point.
fn anchor_for(o: (f64, f64)) -> (HPos, VPos) {
    if o.0.abs() > 2.0 * o.1.abs() {
        (
            if o.0 < 0.0 { HPos::Right } else { HPos::Left },
            VPos::Center,
        )
    } else {
        let h = if o.0 < -0.35 {
            HPos::Right
        } else if o.0 > 0.35 {
            HPos::Left
        } else {
            HPos::Center
        };
        (h, if o.1 > 0.0 { VPos::Top } else { VPos::Bottom })
    }
}

impl Prepared<'_> {
    fn corner(&self, sel: [bool; 3]) -> V3 {
        [
            if sel[0] { self.hi[0] } else { self.lo[0] },
            if sel[1] { self.hi[1] } else { self.lo[1] },
            if sel[2] { self.hi[2] } else { self.lo[2] },
        ]
    }

    fn draw_panes<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        cam: &Camera,
        ticks: &[Vec<f64>; 3],
    ) -> DrawResult {
        for a in 0..3 {
            // The pane at the far side of axis `a`.
            let back = if self.view[a] > 0.0 {
                self.lo[a]
            } else {
                self.hi[a]
            };
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let pt = |vb: f64, vc: f64| {
                let mut p = [0.0; 3];
                p[a] = back;
                p[b] = vb;
                p[c] = vc;
                p
            };
            let quad: Vec<(i32, i32)> = [
                pt(self.lo[b], self.lo[c]),
                pt(self.hi[b], self.lo[c]),
                pt(self.hi[b], self.hi[c]),
                pt(self.lo[b], self.hi[c]),
            ]
            .iter()
            .map(|&p| cam.pxi(p))
            .collect();
            root.draw(&Polygon::new(
                quad.clone(),
                RGBColor(243, 243, 243).filled(),
            ))
            .msg()?;
            let grid = RGBColor(212, 212, 212).stroke_width(1);
            for &t in &ticks[b] {
                let l = vec![cam.pxi(pt(t, self.lo[c])), cam.pxi(pt(t, self.hi[c]))];
                root.draw(&PathElement::new(l, grid)).msg()?;
            }
            for &t in &ticks[c] {
                let l = vec![cam.pxi(pt(self.lo[b], t)), cam.pxi(pt(self.hi[b], t))];
                root.draw(&PathElement::new(l, grid)).msg()?;
            }
            let mut outline = quad.clone();
            outline.push(quad[0]);
            root.draw(&PathElement::new(
                outline,
                RGBColor(170, 170, 170).stroke_width(1),
            ))
            .msg()?;
        }
        Ok(())
    }

    /// The box edge along axis `a` carrying its tick labels: (start, end).
    fn axis_edge(&self, a: usize, cam: &Camera) -> (V3, V3) {
        let front = |k: usize| self.view[k] >= 0.0;
        let mut s = [false; 3];
        if a == 2 {
            // Left-most vertical edge (ties: the nearer one).
            let mut best: Option<((f64, f64), [bool; 3])> = None;
            for sx in [false, true] {
                for sy in [false, true] {
                    let sel = [sx, sy, false];
                    let p = self.corner(sel);
                    let key = (cam.px(p).0, -dot(p, self.view));
                    if best.is_none_or(|(k, _)| {
                        key.0 < k.0 - 1e-6 || (key.0 < k.0 + 1e-6 && key.1 < k.1)
                    }) {
                        best = Some((key, sel));
                    }
                }
            }
            s = best.map_or([false; 3], |b| b.1);
        } else {
            let other = 1 - a; // the other horizontal axis
            s[other] = front(other);
            s[2] = !front(2);
        }
        let mut e = s;
        s[a] = false;
        e[a] = true;
        (self.corner(s), self.corner(e))
    }

    fn draw_axes<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        cam: &Camera,
        ticks: &[Vec<f64>; 3],
        steps: [f64; 3],
    ) -> DrawResult {
        let centre = [
            (self.lo[0] + self.hi[0]) / 2.0,
            (self.lo[1] + self.hi[1]) / 2.0,
            (self.lo[2] + self.hi[2]) / 2.0,
        ];
        let label_style = text_style(13.0);
        for a in 0..3 {
            let (s, e) = self.axis_edge(a, cam);
            root.draw(&PathElement::new(
                vec![cam.pxi(s), cam.pxi(e)],
                RGBColor(90, 90, 90).stroke_width(1),
            ))
            .msg()?;
            // Outward screen direction: from the box centre line to the edge.
            let mut off = sub(s, centre);
            off[a] = 0.0;
            let (c0, o0) = (
                cam.px(centre),
                cam.px([centre[0] + off[0], centre[1] + off[1], centre[2] + off[2]]),
            );
            let (mut ox, mut oy) = (o0.0 - c0.0, o0.1 - c0.1);
            let l = (ox * ox + oy * oy).sqrt();
            if l > 1e-6 {
                ox /= l;
                oy /= l;
            } else {
                ox = 0.0;
                oy = 1.0;
            }
            let (h, v) = anchor_for((ox, oy));
            let style = label_style.pos(plotters::style::text_anchor::Pos::new(h, v));
            let mut max_w = 0u32;
            for &t in &ticks[a] {
                let mut p = s;
                p[a] = t;
                let (x, y) = cam.px(p);
                let tick = vec![
                    (x.round() as i32, y.round() as i32),
                    ((x + 6.0 * ox).round() as i32, (y + 6.0 * oy).round() as i32),
                ];
                root.draw(&PathElement::new(
                    tick,
                    RGBColor(90, 90, 90).stroke_width(1),
                ))
                .msg()?;
                let txt = fmt_tick(t, steps[a]);
                let (tw, _) = root.estimate_text_size(&txt, &style).unwrap_or((0, 0));
                max_w = max_w.max(tw);
                root.draw_text(
                    &txt,
                    &style,
                    (
                        (x + 10.0 * ox).round() as i32,
                        (y + 10.0 * oy).round() as i32,
                    ),
                )
                .msg()?;
            }
            let label = &self.scene.axis_labels[a];
            if !label.is_empty() {
                let dist = 16.0 + f64::from(max_w) * ox.abs() + 18.0 * oy.abs() + 8.0;
                let mid = lerp(s, e, 0.5);
                let (x, y) = cam.px(mid);
                let (h, v) = anchor_for((ox, oy));
                root.draw_text(
                    label,
                    &anchored(16.0, h, v),
                    (
                        (x + dist * ox).round() as i32,
                        (y + dist * oy).round() as i32,
                    ),
                )
                .msg()?;
            }
        }
        Ok(())
    }

    fn legend_width<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> u32 {
        let style = anchored(14.0, HPos::Left, VPos::Center);
        self.scene
            .meshes
            .iter()
            .filter(|m| !m.label.is_empty())
            .map(|m| root.estimate_text_size(&m.label, &style).map_or(0, |s| s.0) + 50)
            .max()
            .unwrap_or(0)
    }

    fn draw_legend<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        top: i32,
        width: i32,
    ) -> DrawResult {
        let entries: Vec<&Mesh> = self
            .scene
            .meshes
            .iter()
            .filter(|m| !m.label.is_empty())
            .collect();
        if entries.is_empty() {
            return Ok(());
        }
        let style = anchored(14.0, HPos::Left, VPos::Center);
        let row = 24;
        let w = self.legend_width(root) as i32;
        let h = row * entries.len() as i32 + 10;
        let x0 = width - w - 12;
        let y0 = top + 8;
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + w, y0 + h)],
            WHITE.mix(0.85).filled(),
        ))
        .msg()?;
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + w, y0 + h)],
            RGBColor(150, 150, 150).stroke_width(1),
        ))
        .msg()?;
        for (i, m) in entries.iter().enumerate() {
            let cy = y0 + 5 + row * i as i32 + row / 2;
            let sw = [(x0 + 10, cy - 7), (x0 + 32, cy + 7)];
            let a = if m.alpha.is_finite() {
                m.alpha.clamp(0.0, 1.0)
            } else {
                1.0
            };
            let c = shade(m.rgb, 1.0);
            root.draw(&Rectangle::new(sw, c.mix(a.max(0.35)).filled()))
                .msg()?;
            root.draw(&Rectangle::new(sw, shade(m.rgb, 0.5).stroke_width(1)))
                .msg()?;
            root.draw_text(&m.label, &style, (x0 + 40, cy)).msg()?;
        }
        Ok(())
    }
}

impl Render for Prepared<'_> {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let scene = self.scene;
        let (w, h) = root.dim_in_pixel();
        let (w, h) = (f64::from(w), f64::from(h));
        let mut top = 0.0;
        if !scene.title.is_empty() {
            let style = anchored(22.0, HPos::Center, VPos::Top);
            root.draw_text(&scene.title, &style, ((w / 2.0) as i32, 8))
                .msg()?;
            let (_, th) = root
                .estimate_text_size(&scene.title, &style)
                .unwrap_or((0, 22));
            top = f64::from(th) + 16.0;
        }
        let (ml, mut mr, mut mt, mut mb) = if scene.show_axes {
            (105.0, 45.0, 25.0, 80.0)
        } else {
            (20.0, 20.0, 15.0, 20.0)
        };
        if self.view[2] < 0.0 {
            // Seen from below: the x/y tick labels sit at the top.
            std::mem::swap(&mut mt, &mut mb);
        }
        let legend_w = self.legend_width(root);
        if legend_w > 0 {
            mr = f64::max(mr, f64::from(legend_w) + 24.0);
        }
        let c = [
            (self.lo[0] + self.hi[0]) / 2.0,
            (self.lo[1] + self.hi[1]) / 2.0,
            (self.lo[2] + self.hi[2]) / 2.0,
        ];
        // Fit the projected bounding box.
        let (mut sx0, mut sx1, mut sy0, mut sy1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for i in 0..8 {
            let p = self.corner([i & 1 != 0, i & 2 != 0, i & 4 != 0]);
            let d = sub(p, c);
            let (x, y) = (dot(d, self.right), dot(d, self.up));
            sx0 = sx0.min(x);
            sx1 = sx1.max(x);
            sy0 = sy0.min(y);
            sy1 = sy1.max(y);
        }
        let aw = (w - ml - mr).max(10.0);
        let ah = (h - top - mt - mb).max(10.0);
        let scale = (aw / (sx1 - sx0).max(1e-300)).min(ah / (sy1 - sy0).max(1e-300));
        let cam = Camera {
            c,
            right: self.right,
            up: self.up,
            scale,
            px0: ml + aw / 2.0 - scale * (sx0 + sx1) / 2.0,
            py0: top + mt + ah / 2.0 + scale * (sy0 + sy1) / 2.0,
        };

        let mut ticks: [Vec<f64>; 3] = Default::default();
        let mut steps = [0.0; 3];
        for a in 0..3 {
            let mut s = self.lo;
            s[a] = self.lo[a];
            let mut e = self.lo;
            e[a] = self.hi[a];
            let (p, q) = (cam.px(s), cam.px(e));
            let len = ((q.0 - p.0).powi(2) + (q.1 - p.1).powi(2)).sqrt();
            let n = ((len / 60.0).floor() as usize).clamp(3, 8);
            let (t, st) = nice_ticks(self.lo[a], self.hi[a], n);
            ticks[a] = t;
            steps[a] = st;
        }
        if scene.show_axes {
            self.draw_panes(root, &cam, &ticks)?;
        }

        let light = {
            let l = [
                -0.35 * self.right[0] + 0.55 * self.up[0] + 0.75 * self.view[0],
                -0.35 * self.right[1] + 0.55 * self.up[1] + 0.75 * self.view[1],
                -0.35 * self.right[2] + 0.55 * self.up[2] + 0.75 * self.view[2],
            ];
            let n = norm(l);
            [l[0] / n, l[1] / n, l[2] / n]
        };
        for f in &self.frags {
            let m = &scene.meshes[f.mesh];
            let alpha = if m.alpha.is_finite() {
                m.alpha.clamp(0.0, 1.0)
            } else {
                1.0
            };
            let pix: Vec<(i32, i32)> = f.pts.iter().map(|&p| cam.pxi(p)).collect();
            if alpha > 0.0 {
                let k = 0.35 + 0.65 * dot(f.normal, light).abs();
                root.draw(&Polygon::new(
                    pix.clone(),
                    shade(m.rgb, k).mix(alpha).filled(),
                ))
                .msg()?;
            }
            if m.draw_edges {
                let ec = shade(m.rgb, 0.45).mix((0.5 + 0.5 * alpha).min(1.0));
                for (i, &o) in f.orig.iter().enumerate() {
                    if o {
                        let seg = vec![pix[i], pix[(i + 1) % pix.len()]];
                        root.draw(&PathElement::new(seg, ec.stroke_width(1)))
                            .msg()?;
                    }
                }
            }
        }

        if scene.show_axes {
            self.draw_axes(root, &cam, &ticks, steps)?;
        }
        self.draw_legend(root, top as i32, w as i32)?;
        Ok(())
    }
}

/// Faces of an axis-aligned box (for tests and examples).
#[cfg(test)]
pub(crate) fn box_faces(lo: V3, hi: V3) -> Vec<Vec<V3>> {
    let c = |i: usize| {
        [
            if i & 1 != 0 { hi[0] } else { lo[0] },
            if i & 2 != 0 { hi[1] } else { lo[1] },
            if i & 4 != 0 { hi[2] } else { lo[2] },
        ]
    };
    [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ]
    .iter()
    .map(|f| f.iter().map(|&i| c(i)).collect())
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::check_outputs;

    pub(crate) fn dome(r: f64, z0: f64, n_az: usize, n_el: usize) -> Vec<Vec<V3>> {
        let mut faces = Vec::new();
        let p = |i: usize, j: usize| {
            let az = std::f64::consts::TAU * i as f64 / n_az as f64;
            let el = std::f64::consts::FRAC_PI_2 * j as f64 / n_el as f64;
            [
                r * el.cos() * az.cos(),
                r * el.cos() * az.sin(),
                z0 + r * el.sin(),
            ]
        };
        for i in 0..n_az {
            for j in 0..n_el {
                let mut f = vec![p(i, j), p(i + 1, j), p(i + 1, j + 1)];
                if j + 1 < n_el {
                    f.push(p(i, j + 1));
                }
                faces.push(f);
            }
        }
        faces
    }

    pub(crate) fn sample() -> Scene3d {
        Scene3d {
            title: "Force polytope and hover plane".into(),
            axis_labels: ["f_x [N]".into(), "f_y [N]".into(), "f_z [N]".into()],
            meshes: vec![
                Mesh {
                    faces: box_faces([-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]),
                    rgb: (31, 119, 180),
                    alpha: 0.55,
                    draw_edges: true,
                    label: "polytope".into(),
                },
                Mesh {
                    faces: vec![vec![
                        [-1.6, -1.6, 1.2],
                        [1.6, -1.6, 1.2],
                        [1.6, 1.6, 1.2],
                        [-1.6, 1.6, 1.2],
                    ]],
                    rgb: (214, 39, 40),
                    alpha: 0.35,
                    draw_edges: true,
                    label: "hover plane".into(),
                },
                Mesh {
                    faces: dome(0.6, 2.0, 24, 6),
                    rgb: (44, 160, 44),
                    alpha: 0.5,
                    draw_edges: false,
                    label: "dome".into(),
                },
            ],
            ..Default::default()
        }
    }

    #[test]
    fn writes_svg_and_png() {
        let dir = tempfile::tempdir().expect("tempdir");
        let scene = sample();
        let files = scene3d(&dir.path().join("scene"), &scene).expect("scene");
        check_outputs(&files, scene.size, &scene.title);
        if let Some(g) = crate::test_util::gallery("scene3d") {
            scene3d(&g, &scene).expect("gallery");
        }
    }

    #[test]
    fn other_views_and_no_axes() {
        let dir = tempfile::tempdir().expect("tempdir");
        for (i, (az, el)) in [(0.0, 0.0), (90.0, 90.0), (200.0, -30.0), (45.0, 10.0)]
            .into_iter()
            .enumerate()
        {
            let mut scene = sample();
            scene.azimuth_deg = az;
            scene.elevation_deg = el;
            scene.show_axes = i % 2 == 0;
            scene.size = (640, 480);
            let files = scene3d(&dir.path().join(format!("v{i}")), &scene).expect("scene");
            check_outputs(&files, (640, 480), &scene.title);
            if let Some(g) = crate::test_util::gallery(&format!("scene3d-v{i}")) {
                scene3d(&g, &scene).expect("gallery");
            }
        }
    }

    #[test]
    fn painter_order_is_back_to_front() {
        let scene = sample();
        let p = prepare(&scene).expect("prepare");
        // The hover plane (mesh 1) splits the box: every box piece drawn
        // before the plane lies below it (viewer is above), every one after
        // it above.
        let plane_pos = p
            .frags
            .iter()
            .position(|f| f.mesh == 1)
            .expect("plane drawn");
        for (i, f) in p.frags.iter().enumerate() {
            if f.mesh != 0 {
                continue;
            }
            let zc = f.centroid()[2];
            if i < plane_pos {
                assert!(zc <= 1.2 + 1e-9, "piece above plane drawn before it");
            } else {
                assert!(zc >= 1.2 - 1e-9, "piece below plane drawn after it");
            }
        }
        // The box was actually cut: its side faces come in two pieces.
        let box_pieces = p.frags.iter().filter(|f| f.mesh == 0).count();
        assert_eq!(box_pieces, 6 + 4);
        // Cut edges are not original edges.
        assert!(p.frags.iter().any(|f| f.orig.iter().any(|o| !o)));
    }

    /// A convex latitude/longitude polyhedron (quads and end triangles).
    fn uv_polytope(r: [f64; 3], c: V3, n_az: usize, n_el: usize) -> Vec<Vec<V3>> {
        let p = |i: usize, j: usize| {
            let az = std::f64::consts::TAU * i as f64 / n_az as f64;
            let el = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * j as f64 / n_el as f64;
            [
                c[0] + r[0] * el.cos() * az.cos(),
                c[1] + r[1] * el.cos() * az.sin(),
                c[2] + r[2] * el.sin(),
            ]
        };
        let mut faces = Vec::new();
        for i in 0..n_az {
            for j in 0..n_el {
                let f = if j == 0 {
                    vec![p(i, 0), p(i + 1, 1), p(i, 1)]
                } else if j + 1 == n_el {
                    vec![p(i, j), p(i + 1, j), p(i, j + 1)]
                } else {
                    vec![p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]
                };
                faces.push(f);
            }
        }
        faces
    }

    #[test]
    fn large_scene() {
        let dir = tempfile::tempdir().expect("tempdir");
        let scene = Scene3d {
            title: "Large scene".into(),
            meshes: vec![
                Mesh {
                    faces: uv_polytope([6.0, 5.0, 9.0], [0.5, 0.0, 9.0], 12, 8),
                    rgb: (31, 119, 180),
                    alpha: 0.45,
                    draw_edges: true,
                    label: "force polytope".into(),
                },
                Mesh {
                    faces: vec![vec![
                        [-8.0, -8.0, 9.81],
                        [8.0, -8.0, 9.81],
                        [8.0, 8.0, 9.81],
                        [-8.0, 8.0, 9.81],
                    ]],
                    rgb: (214, 39, 40),
                    alpha: 0.3,
                    draw_edges: true,
                    label: "hover plane f_z = mg".into(),
                },
                Mesh {
                    faces: dome(3.0, 9.81, 40, 8),
                    rgb: (255, 127, 14),
                    alpha: 0.35,
                    draw_edges: false,
                    label: "dome".into(),
                },
            ],
            ..Default::default()
        };
        let t = std::time::Instant::now();
        let files = scene3d(&dir.path().join("large"), &scene).expect("large scene");
        check_outputs(&files, DEFAULT_SIZE, "Large scene");
        assert!(t.elapsed().as_secs_f64() < 20.0);
        if let Some(g) = crate::test_util::gallery("scene3d-large") {
            scene3d(&g, &scene).expect("gallery");
        }
    }

    #[test]
    fn centroid_sort_without_sheets() {
        let scene = Scene3d {
            meshes: vec![Mesh {
                faces: box_faces([0.0; 3], [1.0; 3]),
                ..Default::default()
            }],
            ..Default::default()
        };
        let p = prepare(&scene).expect("prepare");
        let depths: Vec<f64> = p.frags.iter().map(|f| dot(f.centroid(), p.view)).collect();
        assert!(depths.windows(2).all(|w| w[0] <= w[1]), "{depths:?}");
    }

    #[test]
    fn nan_faces_skipped_and_empty_error() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut scene = sample();
        scene.meshes[0]
            .faces
            .push(vec![[f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        scene.meshes[0].faces.push(vec![[0.0; 3], [1.0, 0.0, 0.0]]);
        scene.meshes[0].alpha = f64::NAN;
        scene3d(&dir.path().join("nan"), &scene).expect("nan faces skipped");
        let empty = Scene3d {
            meshes: vec![Mesh {
                faces: vec![vec![[f64::NAN; 3]; 3], vec![[0.0; 3]; 3]],
                ..Default::default()
            }],
            ..Default::default()
        };
        let err = scene3d(&dir.path().join("e"), &empty).expect_err("empty");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
        let mut bad = sample();
        bad.azimuth_deg = f64::NAN;
        assert!(matches!(
            scene3d(&dir.path().join("b"), &bad),
            Err(PlotError::InvalidAxis { .. })
        ));
    }

    #[test]
    fn flat_scene_and_indexed_mesh() {
        let dir = tempfile::tempdir().expect("tempdir");
        let verts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let m = Mesh::from_indexed(
            &verts,
            &[vec![0, 1, 2], vec![0, 1, 9]],
            (200, 100, 0),
            0.5,
            "tri",
        );
        assert_eq!(m.faces.len(), 1);
        let scene = Scene3d {
            title: "flat".into(),
            meshes: vec![m],
            ..Default::default()
        };
        let files = scene3d(&dir.path().join("flat"), &scene).expect("flat");
        check_outputs(&files, DEFAULT_SIZE, "flat");
    }
}
