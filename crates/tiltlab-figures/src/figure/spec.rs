//! A figure's specification and the context its generator runs in: [`FigureSpec`] (id, the
//! thesis item, the generator), [`Generator`] and [`Context`].

use std::path::PathBuf;

use super::output::Output;
use super::store::Store;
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
    /// Expensive artefacts shared by several figures of one run (trained networks, simulation
    /// sets), computed on first request.
    pub store: &'a Store,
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
