//! Running one [`FigureSpec`] into its directory: [`run_one_with`] (the run's [`Store`] shared)
//! and [`run_one`] (alone, a fresh store), each giving a [`FigureRun`] for the manifest.

use std::path::Path;
use std::time::Instant;

use super::output::Output;
use super::spec::{Context, FigureSpec};
use super::store::Store;
use crate::FigureError;

/// Result of running one entry.
#[derive(Debug)]
pub struct FigureRun {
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

/// Runs `spec` into `<out_root>/<id>/` (small learned networks) with a fresh [`Store`]: the
/// figure computes every shared artefact it needs itself.
pub fn run_one(
    spec: &FigureSpec,
    out_root: &Path,
    quick: bool,
    progress: &(dyn Fn(&str) + Sync),
) -> FigureRun {
    run_one_with(spec, out_root, quick, false, &Store::new(), progress)
}

/// Runs `spec` into `<out_root>/<id>/`; `thesis_networks` selects the thesis-size learned
/// networks of the `-nn` Chapter 5 figures; `store` holds the artefacts shared with the other
/// figures of the same run (one store per run).
pub fn run_one_with(
    spec: &FigureSpec,
    out_root: &Path,
    quick: bool,
    thesis_networks: bool,
    store: &Store,
    progress: &(dyn Fn(&str) + Sync),
) -> FigureRun {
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
                store,
            };
            let mut out = Output::default();
            (spec.generate)(&ctx, &mut out).map(|()| out)
        })
        .map_err(|e| e.to_string());
    FigureRun {
        id: spec.id,
        reproduces: spec.reproduces,
        title: spec.title,
        tolerance: spec.tolerance,
        seconds: t0.elapsed().as_secs_f64(),
        result,
    }
}
