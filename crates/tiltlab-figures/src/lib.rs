//! # tiltlab-figures
//!
//! The thesis's figures and tables regenerated as data (CSV/JSON) and pictures (SVG/PNG): the
//! [`registry()`](registry::registry) (id → generator → outputs → thesis item) and the generators
//! ([`ch2`]: Chapter 2, [`ch3`]: Chapter 3 and Appendix A, [`ch4`]: Chapter 4's closed-loop
//! simulations, [`ch5`]: Chapter 5's contraction-based controllers and Appendix B's collocated
//! metric), drawn through the `tiltlab-plot` crate.
//!
//! This is the presentation layer: it does file IO and plotting, which the core crates
//! (`tiltlab-model`, `tiltlab-polytope`) never do. Driven by `cargo xtask reproduce-figures`.

pub mod ch2;
pub mod ch3;
pub mod ch4;
pub mod ch5;
pub mod figure;
pub mod meshes;
pub mod registry;

pub use figure::{Check, Context, FigureRun, FigureSpec, Output, Store};
pub use registry::registry;

/// Errors of figure generation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FigureError {
    /// Plotting failed.
    #[error(transparent)]
    Plot(#[from] tiltlab_plot::PlotError),
    /// A polytope computation failed.
    #[error(transparent)]
    Polytope(#[from] tiltlab_polytope::PolytopeError),
    /// A model parameter was rejected.
    #[error(transparent)]
    Model(#[from] tiltlab_model::ModelError),
    /// A closed-loop scenario was rejected or failed to run.
    #[error(transparent)]
    Scenario(#[from] tiltlab_scenario::ScenarioError),
    /// A contraction computation (Ch. 5) was rejected or failed.
    #[error(transparent)]
    Contraction(#[from] tiltlab_contraction::ContractionError),
    /// A collocation computation (App. B) was rejected or failed.
    #[error(transparent)]
    Collocation(#[from] tiltlab_collocation::CollocationError),
    /// Saving learned networks failed.
    #[error("learned networks: {0}")]
    Format(#[from] tiltlab_contraction::nn::FormatError),
    /// A [`Store`] key holds an artefact of another type than the one asked for (two figures
    /// use one key for different things: a bug in the generators).
    #[error("store key {key:?} holds an artefact of another type")]
    Store {
        /// The key.
        key: String,
    },
    /// Writing a file failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// Path.
        path: std::path::PathBuf,
        /// Cause.
        source: std::io::Error,
    },
}
