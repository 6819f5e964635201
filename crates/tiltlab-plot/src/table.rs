//! Tables rendered as pictures.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::{DrawResult, MAX_SIDE, Msg, PlotError, Render, anchored, font, write_both};

/// A table drawn as an image (booktabs style: rules above and below the
/// header and at the bottom, light zebra stripes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TablePicture {
    /// Caption above the table.
    pub title: String,
    /// Column headers (may be empty for a header-less table).
    pub header: Vec<String>,
    /// Body rows; shorter rows are padded with empty cells.
    pub rows: Vec<Vec<String>>,
    /// Footnotes below the table, one per line.
    pub notes: Vec<String>,
}

const MARGIN: u32 = 20;
const CELL_PAD: u32 = 12;
const ROW_H: u32 = 30;
const TITLE_SIZE: f64 = 20.0;
const BODY_SIZE: f64 = 15.0;
const NOTE_SIZE: f64 = 13.0;
const TITLE_H: u32 = 38;
const NOTE_H: u32 = 20;

fn clean(s: &str) -> String {
    s.replace(['\n', '\r', '\t'], " ")
}

fn text_width(s: &str, size: f64) -> Result<u32, PlotError> {
    if s.is_empty() {
        return Ok(0);
    }
    ("sans-serif", size)
        .into_font()
        .box_size(s)
        .map(|(w, _)| w)
        .map_err(|_| PlotError::Font)
}

fn is_numeric(s: &str) -> bool {
    let t = s.trim().trim_end_matches('%').trim();
    !t.is_empty() && t.replace('\u{2212}', "-").parse::<f64>().is_ok()
}

struct Layout {
    size: (u32, u32),
    col_w: Vec<u32>,
    right_align: Vec<bool>,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn layout(t: &TablePicture) -> Result<Layout, PlotError> {
    font::ensure_font()?;
    let ncols = t
        .rows
        .iter()
        .map(Vec::len)
        .chain(std::iter::once(t.header.len()))
        .max()
        .unwrap_or(0);
    if ncols == 0 {
        return Err(PlotError::EmptyData { what: "table" });
    }
    if !t.header.is_empty()
        && let Some(r) = t.rows.iter().find(|r| r.len() > t.header.len())
    {
        return Err(PlotError::Shape {
            what: "table row",
            expected: t.header.len(),
            got: r.len(),
        });
    }
    let pad = |r: &[String]| -> Vec<String> {
        (0..ncols)
            .map(|i| r.get(i).map(|s| clean(s)).unwrap_or_default())
            .collect()
    };
    let header = if t.header.is_empty() {
        Vec::new()
    } else {
        pad(&t.header)
    };
    let rows: Vec<Vec<String>> = t.rows.iter().map(|r| pad(r)).collect();
    let mut col_w = vec![0u32; ncols];
    for r in std::iter::once(&header).chain(rows.iter()) {
        for (i, c) in r.iter().enumerate() {
            col_w[i] = col_w[i].max(text_width(c, BODY_SIZE)?);
        }
    }
    let col_w: Vec<u32> = col_w.into_iter().map(|w| w + 2 * CELL_PAD).collect();
    let right_align = (0..ncols)
        .map(|i| {
            let mut cells = rows
                .iter()
                .map(|r| r[i].as_str())
                .filter(|s| !s.trim().is_empty());
            let mut any = false;
            let all = cells.all(|s| {
                any = true;
                is_numeric(s)
            });
            any && all
        })
        .collect();
    let mut width = col_w.iter().fold(0u32, |a, &w| a.saturating_add(w));
    width = width.max(text_width(&clean(&t.title), TITLE_SIZE)?);
    for n in &t.notes {
        width = width.max(text_width(&clean(n), NOTE_SIZE)?);
    }
    let width = width.saturating_add(2 * MARGIN);
    let nrows = rows.len() as u32 + u32::from(!header.is_empty());
    let title_h = if t.title.is_empty() { 0 } else { TITLE_H };
    let notes_h = if t.notes.is_empty() {
        0
    } else {
        10 + NOTE_H * t.notes.len().min(u32::MAX as usize / 64) as u32
    };
    let height = (MARGIN)
        .saturating_add(title_h)
        .saturating_add(nrows.saturating_mul(ROW_H))
        .saturating_add(notes_h)
        .saturating_add(MARGIN);
    let size = (width.max(200), height.max(64));
    if size.0 > MAX_SIDE || size.1 > MAX_SIDE {
        return Err(PlotError::InvalidSize {
            width: size.0,
            height: size.1,
        });
    }
    Ok(Layout {
        size,
        col_w,
        right_align,
        header,
        rows,
    })
}

/// The pixel size [`table_picture`] will use for `table` (it is derived
/// from the text extents).
pub fn table_picture_size(table: &TablePicture) -> Result<(u32, u32), PlotError> {
    layout(table).map(|l| l.size)
}

/// Draws a [`TablePicture`] to `<stem>.svg` and `<stem>.png`; the picture
/// size follows from the content (see [`table_picture_size`]).
///
/// Errors: [`PlotError::EmptyData`] when there is neither a header nor a
/// cell, [`PlotError::Shape`] when a row has more cells than the header.
pub fn table_picture(stem: &Path, table: &TablePicture) -> Result<Vec<PathBuf>, PlotError> {
    let l = layout(table)?;
    write_both(stem, l.size, &Prepared { table, l: &l })
}

struct Prepared<'a> {
    table: &'a TablePicture,
    l: &'a Layout,
}

impl Render for Prepared<'_> {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let t = self.table;
        let l = self.l;
        let m = MARGIN as i32;
        let mut y = m;
        if !t.title.is_empty() {
            root.draw_text(
                &clean(&t.title),
                &anchored(TITLE_SIZE, HPos::Left, VPos::Center),
                (m, y + TITLE_H as i32 / 2 - 4),
            )
            .msg()?;
            y += TITLE_H as i32;
        }
        let table_w: i32 = l.col_w.iter().map(|&w| w as i32).sum();
        let x_end = m + table_w;
        let row_h = ROW_H as i32;
        let rule = |yy: i32, w: u32| -> DrawResult {
            root.draw(&PathElement::new(
                vec![(m, yy), (x_end, yy)],
                BLACK.stroke_width(w),
            ))
            .msg()
        };
        let draw_row = |cells: &[String], top: i32| -> DrawResult {
            let mut x = m;
            for (i, c) in cells.iter().enumerate() {
                let w = l.col_w[i] as i32;
                if !c.is_empty() {
                    let (style, px) = if l.right_align[i] {
                        (
                            anchored(BODY_SIZE, HPos::Right, VPos::Center),
                            x + w - CELL_PAD as i32,
                        )
                    } else {
                        (
                            anchored(BODY_SIZE, HPos::Left, VPos::Center),
                            x + CELL_PAD as i32,
                        )
                    };
                    root.draw_text(c, &style, (px, top + row_h / 2)).msg()?;
                }
                x += w;
            }
            Ok(())
        };
        rule(y, 2)?;
        if !l.header.is_empty() {
            root.draw(&Rectangle::new(
                [(m, y + 1), (x_end, y + row_h)],
                RGBColor(226, 232, 242).filled(),
            ))
            .msg()?;
            draw_row(&l.header, y)?;
            y += row_h;
            rule(y, 1)?;
        }
        for (k, r) in l.rows.iter().enumerate() {
            if k % 2 == 1 {
                root.draw(&Rectangle::new(
                    [(m, y + 1), (x_end, y + row_h)],
                    RGBColor(245, 245, 245).filled(),
                ))
                .msg()?;
            }
            draw_row(r, y)?;
            y += row_h;
        }
        rule(y, 2)?;
        y += 10;
        for n in &t.notes {
            root.draw_text(
                &clean(n),
                &anchored(NOTE_SIZE, HPos::Left, VPos::Center),
                (m, y + NOTE_H as i32 / 2),
            )
            .msg()?;
            y += NOTE_H as i32;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::check_outputs;

    pub(crate) fn sample() -> TablePicture {
        TablePicture {
            title: "Table 2.1 Vehicle parameters".into(),
            header: vec![
                "Parameter".into(),
                "Symbol".into(),
                "Value".into(),
                "Unit".into(),
            ],
            rows: vec![
                vec!["Mass".into(), "m".into(), "1.52".into(), "kg".into()],
                vec!["Arm length".into(), "l".into(), "0.25".into(), "m".into()],
                vec![
                    "Max rotor thrust".into(),
                    "f_max".into(),
                    "8.9".into(),
                    "N".into(),
                ],
                vec!["Tilt angle".into(), "alpha".into(), "-30".into()],
            ],
            notes: vec!["Values from the prototype in chapter 5.".into()],
        }
    }

    #[test]
    fn writes_svg_and_png() {
        let dir = tempfile::tempdir().expect("tempdir");
        let t = sample();
        let size = table_picture_size(&t).expect("size");
        let files = table_picture(&dir.path().join("table"), &t).expect("table");
        check_outputs(&files, size, "Vehicle parameters");
        assert!(size.0 > 300 && size.1 > 150, "{size:?}");
        if let Some(g) = crate::test_util::gallery("table") {
            table_picture(&g, &t).expect("gallery");
        }
    }

    #[test]
    fn shape_and_empty() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut t = sample();
        t.rows.push(vec!["a".into(); 5]);
        let err = table_picture(&dir.path().join("t"), &t).expect_err("shape");
        assert!(
            matches!(
                err,
                PlotError::Shape {
                    expected: 4,
                    got: 5,
                    ..
                }
            ),
            "{err}"
        );
        let err =
            table_picture(&dir.path().join("t"), &TablePicture::default()).expect_err("empty");
        assert!(matches!(err, PlotError::EmptyData { .. }), "{err}");
    }

    #[test]
    fn headerless() {
        let dir = tempfile::tempdir().expect("tempdir");
        let t = TablePicture {
            title: "raw".into(),
            rows: vec![vec!["1".into()], vec!["2".into(), "x\ny".into()]],
            ..Default::default()
        };
        let size = table_picture_size(&t).expect("size");
        let files = table_picture(&dir.path().join("t"), &t).expect("headerless");
        check_outputs(&files, size, "raw");
        assert!(is_numeric("12.5%") && is_numeric("\u{2212}3") && !is_numeric("abc"));
    }
}
