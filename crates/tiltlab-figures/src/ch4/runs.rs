//! Recorded closed-loop runs of the Chapter 4 figures as curves: a [`Job`] per scenario run, run in
//! parallel into [`Curve`]s.

use rayon::prelude::*;

use super::scenarios::Arch;
use crate::FigureError;
use tiltlab_scenario::Scenario;
use tiltlab_sim::closed_loop::{RunIndexes, TraceSample};

/// One recorded run.
#[derive(Debug, Clone)]
pub(crate) struct Curve {
    /// Legend label.
    pub label: String,
    /// Column prefix.
    pub key: String,
    /// Palette index.
    pub color: usize,
    /// Run index within the campaign.
    pub run: u64,
    /// Samples at every controller sample (100 Hz), up to the divergence.
    pub trace: Vec<TraceSample>,
    /// Divergence time (s) and reason.
    pub divergence: Option<(f64, String)>,
    /// Index means of the run (up to its divergence).
    pub indexes: RunIndexes,
}

impl Curve {
    /// Divergence time, if any.
    pub fn diverged_at(&self) -> Option<f64> {
        self.divergence.as_ref().map(|d| d.0)
    }
}

/// One job of [`run_curves`].
pub(crate) struct Job<'a> {
    /// The scenario.
    pub sc: &'a Scenario,
    /// Run index.
    pub run: u64,
    /// Label.
    pub label: String,
    /// Column prefix.
    pub key: String,
    /// Palette index.
    pub color: usize,
}

impl<'a> Job<'a> {
    /// Run `run` of `sc`, labelled as `arch`.
    pub fn new(sc: &'a Scenario, run: u64, arch: Arch) -> Self {
        Job {
            sc,
            run,
            label: arch.name.to_string(),
            key: arch.key.to_string(),
            color: arch.color,
        }
    }
}

/// Runs the jobs in parallel (each deterministic) and returns their curves in job order.
pub(crate) fn run_curves(jobs: &[Job<'_>]) -> Result<Vec<Curve>, FigureError> {
    jobs.par_iter()
        .map(|j| {
            let o = j.sc.run_one(j.run, true)?;
            Ok(Curve {
                label: j.label.clone(),
                key: j.key.clone(),
                color: j.color,
                run: j.run,
                trace: o.trace,
                divergence: o.divergence.map(|d| {
                    (
                        d.t,
                        format!(
                            "{} ({})",
                            tiltlab_scenario::records::reason_name(d.reason),
                            d.detail
                        ),
                    )
                }),
                indexes: o.indexes,
            })
        })
        .collect()
}
