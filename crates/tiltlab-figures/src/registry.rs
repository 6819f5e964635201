//! The figure registry: id → generator → outputs → the thesis figure/table it reproduces, and
//! the manifest written from the [`FigureRun`]s of a run.
//!
//! This is the only module that knows every chapter; the figure types and the runner live in
//! [`figure`](crate::figure). Ids follow the thesis numbering (`fig-2-2`, `table-2-3`, `fig-a-1`, …). Every generator
//! writes its data (CSV; JSON for scalars and located features) and a picture (SVG + PNG) into
//! its own directory `<out>/<id>/`, and records notes and comparisons against the thesis's
//! printed numbers in its [`Output`](crate::figure::Output).

use std::path::Path;

use serde_json::{Value, json};

use crate::figure::{FigureRun, FigureSpec};

/// Every figure and table, in thesis order.
pub fn registry() -> Vec<FigureSpec> {
    let mut v = Vec::new();
    v.extend(crate::ch2::specs());
    v.extend(crate::ch3::specs());
    v.extend(crate::ch4::specs());
    v.extend(crate::ch5::specs());
    v
}

/// Manifest JSON for `records` (paths relative to `out_root`), merged with the entries of an
/// existing manifest `previous` whose ids were not rerun.
pub fn manifest(
    records: &[FigureRun],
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
