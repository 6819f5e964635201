//! The figure registry: id → generator → outputs → the thesis figure/table it reproduces.
//!
//! Ids follow the thesis numbering (`fig-2-2`, `table-2-3`, `fig-a-1`, …). Every generator
//! writes its data (CSV; JSON for scalars and located features) and a picture (SVG + PNG) into
//! its own directory `<out>/<id>/`, and records notes and comparisons against the thesis's
//! printed numbers in its [`Output`].

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::{Value, json};

use crate::FigureError;

/// Everything a generator needs.
pub struct Context<'a> {
    /// The figure's own output directory (`<out>/<id>/`), created before the call.
    pub dir: PathBuf,
    /// Reduced sizes (coarser grids) for fast runs such as tests.
    pub quick: bool,
    /// Train the learned Chapter 5 networks at the thesis's size (4×1024, 500 epochs; hours)
    /// instead of the small default.
    pub thesis_networks: bool,
    /// Progress sink: a short status line (e.g. "sweep 40 %").
    pub progress: &'a (dyn Fn(&str) + Sync),
}

/// One comparison against a number printed in the thesis.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What is compared (e.g. "V_FB at α = 42°").
    pub what: String,
    /// The thesis's value as printed.
    pub thesis: String,
    /// Our value.
    pub ours: String,
    /// Whether it agrees at the stated tolerance (`None`: qualitative, see notes).
    pub agrees: Option<bool>,
}

/// What a generator produced.
#[derive(Debug, Default)]
pub struct Output {
    /// Files written (absolute or relative to the working directory).
    pub files: Vec<PathBuf>,
    /// Free-text notes for the manifest (choices, discrepancies).
    pub notes: Vec<String>,
    /// Comparisons with the thesis.
    pub checks: Vec<Check>,
    /// Extra structured facts for the manifest.
    pub facts: serde_json::Map<String, Value>,
}

impl Output {
    fn write(&mut self, path: PathBuf, bytes: &[u8]) -> Result<PathBuf, FigureError> {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|source| FigureError::Io {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        std::fs::write(&path, bytes).map_err(|source| FigureError::Io {
            path: path.clone(),
            source,
        })?;
        self.files.push(path.clone());
        Ok(path)
    }

    /// Writes a CSV of numbers (`NaN` for missing values; shortest round-trip formatting).
    ///
    /// # Errors
    /// [`FigureError::Io`].
    pub fn csv(
        &mut self,
        dir: &Path,
        name: &str,
        header: &[&str],
        rows: &[Vec<f64>],
    ) -> Result<PathBuf, FigureError> {
        let mut s = header.join(",");
        s.push('\n');
        for r in rows {
            let cells: Vec<String> = r.iter().map(|v| fmt_f64(*v)).collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        self.write(dir.join(name), s.as_bytes())
    }

    /// Writes a CSV of preformatted cells.
    ///
    /// # Errors
    /// [`FigureError::Io`].
    pub fn csv_cells(
        &mut self,
        dir: &Path,
        name: &str,
        header: &[&str],
        rows: &[Vec<String>],
    ) -> Result<PathBuf, FigureError> {
        let mut s = header.join(",");
        s.push('\n');
        for r in rows {
            let cells: Vec<String> = r
                .iter()
                .map(|c| {
                    if c.contains(',') || c.contains('"') {
                        format!("\"{}\"", c.replace('"', "\"\""))
                    } else {
                        c.clone()
                    }
                })
                .collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        self.write(dir.join(name), s.as_bytes())
    }

    /// Writes pretty JSON.
    ///
    /// # Errors
    /// [`FigureError::Io`].
    pub fn json(&mut self, dir: &Path, name: &str, value: &Value) -> Result<PathBuf, FigureError> {
        let s = serde_json::to_string_pretty(value).unwrap_or_else(|_| "null".into());
        self.write(dir.join(name), s.as_bytes())
    }

    /// Writes a text file (e.g. an OBJ mesh).
    ///
    /// # Errors
    /// [`FigureError::Io`].
    pub fn text(&mut self, dir: &Path, name: &str, content: &str) -> Result<PathBuf, FigureError> {
        self.write(dir.join(name), content.as_bytes())
    }

    /// Records the files of a picture written by a `plot::*` function.
    ///
    /// # Errors
    /// The plot's error.
    pub fn picture(
        &mut self,
        written: Result<Vec<PathBuf>, crate::plot::PlotError>,
    ) -> Result<(), FigureError> {
        self.files.extend(written?);
        Ok(())
    }

    /// Adds a note.
    pub fn note(&mut self, s: impl Into<String>) {
        self.notes.push(s.into());
    }

    /// Adds a comparison with the thesis.
    pub fn check(
        &mut self,
        what: impl Into<String>,
        thesis: impl Into<String>,
        ours: impl Into<String>,
        agrees: Option<bool>,
    ) {
        self.checks.push(Check {
            what: what.into(),
            thesis: thesis.into(),
            ours: ours.into(),
            agrees,
        });
    }
}

/// Formats a float for data files: shortest round-trip repr, `NaN`, `inf`, `-inf`.
pub fn fmt_f64(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v}")
    }
}

/// A generator: fills `out` with the figure's files, notes and checks.
pub type Generator = fn(&Context<'_>, &mut Output) -> Result<(), FigureError>;

/// One registry entry.
#[derive(Clone, Copy)]
pub struct FigureSpec {
    /// Id, e.g. `fig-2-3`.
    pub id: &'static str,
    /// The thesis item reproduced, e.g. "Fig 2.3".
    pub reproduces: &'static str,
    /// Short title.
    pub title: &'static str,
    /// What is compared with the thesis, and at which tolerance.
    pub tolerance: &'static str,
    /// The generator.
    pub generate: Generator,
}

/// Every figure and table, in thesis order.
pub fn registry() -> Vec<FigureSpec> {
    let mut v = Vec::new();
    v.extend(crate::ch2::specs());
    v.extend(crate::ch3::specs());
    v.extend(crate::ch4::specs());
    v.extend(crate::ch5::specs());
    v
}

/// Result of running one entry.
#[derive(Debug)]
pub struct RunRecord {
    /// Entry id.
    pub id: &'static str,
    /// Thesis item.
    pub reproduces: &'static str,
    /// Title.
    pub title: &'static str,
    /// Tolerance statement.
    pub tolerance: &'static str,
    /// Wall time (s).
    pub seconds: f64,
    /// What it produced, or the error message.
    pub result: Result<Output, String>,
}

/// Runs `spec` into `<out_root>/<id>/` (small learned networks).
pub fn run_one(
    spec: &FigureSpec,
    out_root: &Path,
    quick: bool,
    progress: &(dyn Fn(&str) + Sync),
) -> RunRecord {
    run_one_with(spec, out_root, quick, false, progress)
}

/// Runs `spec` into `<out_root>/<id>/`; `thesis_networks` selects the thesis-size learned
/// networks of the `-nn` Chapter 5 figures.
pub fn run_one_with(
    spec: &FigureSpec,
    out_root: &Path,
    quick: bool,
    thesis_networks: bool,
    progress: &(dyn Fn(&str) + Sync),
) -> RunRecord {
    let dir = out_root.join(spec.id);
    let t0 = Instant::now();
    let result = std::fs::create_dir_all(&dir)
        .map_err(|source| FigureError::Io {
            path: dir.clone(),
            source,
        })
        .and_then(|()| {
            let ctx = Context {
                dir: dir.clone(),
                quick,
                thesis_networks,
                progress,
            };
            let mut out = Output::default();
            (spec.generate)(&ctx, &mut out).map(|()| out)
        })
        .map_err(|e| e.to_string());
    RunRecord {
        id: spec.id,
        reproduces: spec.reproduces,
        title: spec.title,
        tolerance: spec.tolerance,
        seconds: t0.elapsed().as_secs_f64(),
        result,
    }
}

/// Manifest JSON for `records` (paths relative to `out_root`), merged with the entries of an
/// existing manifest `previous` whose ids were not rerun.
pub fn manifest(
    records: &[RunRecord],
    out_root: &Path,
    quick: bool,
    previous: Option<&Value>,
) -> Value {
    let rel = |p: &Path| {
        p.strip_prefix(out_root)
            .unwrap_or(p)
            .to_string_lossy()
            .replace('\\', "/")
    };
    let mut entries: Vec<Value> = Vec::new();
    for r in records {
        let mut e = json!({
            "id": r.id,
            "reproduces": r.reproduces,
            "title": r.title,
            "tolerance": r.tolerance,
            "seconds": (r.seconds * 1000.0).round() / 1000.0,
        });
        match &r.result {
            Ok(o) => {
                e["status"] = json!("ok");
                e["outputs"] = json!(o.files.iter().map(|p| rel(p)).collect::<Vec<_>>());
                e["notes"] = json!(o.notes);
                e["checks"] = Value::Array(
                    o.checks
                        .iter()
                        .map(|c| {
                            json!({"what": c.what, "thesis": c.thesis, "ours": c.ours, "agrees": c.agrees})
                        })
                        .collect(),
                );
                if !o.facts.is_empty() {
                    e["facts"] = Value::Object(o.facts.clone());
                }
            }
            Err(msg) => {
                e["status"] = json!("error");
                e["error"] = json!(msg);
            }
        }
        entries.push(e);
    }
    if let Some(prev) = previous
        .and_then(|p| p.get("figures"))
        .and_then(Value::as_array)
    {
        for old in prev {
            let id = old.get("id").and_then(Value::as_str).unwrap_or("");
            if !records.iter().any(|r| r.id == id) {
                entries.push(old.clone());
            }
        }
    }
    let order: Vec<&str> = registry().iter().map(|s| s.id).collect();
    entries.sort_by_key(|e| {
        let id = e.get("id").and_then(Value::as_str).unwrap_or("");
        order.iter().position(|o| *o == id).unwrap_or(usize::MAX)
    });
    json!({
        "generator": "cargo xtask reproduce-figures",
        "tiltlab_version": env!("CARGO_PKG_VERSION"),
        "quick": quick,
        "figures": entries,
    })
}
