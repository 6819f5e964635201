//! The figure types every generator works with: what a generator is given ([`Context`], with
//! the run's [`Store`] of shared artefacts), what it produces ([`Output`], with its [`Check`]s
//! against the thesis) and how it is registered ([`FigureSpec`]).
//!
//! This module knows no chapter: the chapter modules import it, and only
//! [`registry`](mod@crate::registry) knows every chapter.

mod check;
mod number;
mod output;
mod run;
mod spec;
mod store;

pub use check::{Check, Tolerance};
pub use check::{rel_diff, rounds_to, sig3};
pub use number::fmt_f64;
pub use output::Output;
pub use run::{FigureRun, run_one, run_one_with};
pub use spec::{Context, FigureSpec, Generator};
pub use store::{Store, StoreKey};
