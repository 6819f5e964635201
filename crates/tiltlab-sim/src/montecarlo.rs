//! Seeded Monte-Carlo campaigns: parallel, deterministic, shardable.
//!
//! Run k of a campaign draws its random streams from `(seed, k)` only
//! ([`Stream::new`](crate::rng::Stream::new)), so its result does not depend on which thread,
//! process or machine ran it. [`run_parallel`] runs a list of run indices on the current rayon
//! pool and returns the results **in index order**; [`Shard`] selects the slice `k ≡ i (mod N)`
//! of a campaign for one of N batch jobs; [`merge`] combines the shards' records; and
//! [`summarize`] sorts by run index before it sums, so one run of the whole campaign and any
//! sharded-then-merged run give the same summary bit for bit.

use std::str::FromStr;

use rayon::prelude::*;

use crate::closed_loop::{DivergenceReason, RunIndexes};
use crate::error::SimError;

/// The slice `{k : k mod count = index}` of a campaign (`index` is 0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard's number, `0 ≤ index < count`.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole campaign as one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// A shard, checked.
    ///
    /// # Errors
    /// [`SimError::BadShard`] unless `index < count`.
    pub fn new(index: u64, count: u64) -> Result<Self, SimError> {
        if count == 0 || index >= count {
            return Err(SimError::BadShard {
                spec: format!("{index}/{count}"),
            });
        }
        Ok(Shard { index, count })
    }

    /// The run indices of this shard in a campaign of `total` runs, ascending.
    pub fn runs(&self, total: u64) -> Vec<u64> {
        (self.index..total).step_by(self.count as usize).collect()
    }
}

impl FromStr for Shard {
    type Err = SimError;

    /// Parses `i/N`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || SimError::BadShard {
            spec: s.to_string(),
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse::<u64>().map_err(|_| bad())?;
        let n = n.trim().parse::<u64>().map_err(|_| bad())?;
        Shard::new(i, n).map_err(|_| bad())
    }
}

/// Runs `f(k)` for every `k` in `runs` on the current rayon pool (use
/// `rayon::ThreadPool::install` to choose the thread count) and returns the results in the order
/// of `runs`. `on_done` is called once after each run (e.g. to tick a progress bar).
pub fn run_parallel<T, F, P>(runs: &[u64], f: F, on_done: P) -> Vec<T>
where
    T: Send,
    F: Fn(u64) -> T + Sync,
    P: Fn() + Sync,
{
    runs.par_iter()
        .map(|&k| {
            let r = f(k);
            on_done();
            r
        })
        .collect()
}

/// What a campaign keeps of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Run index k.
    pub run: u64,
    /// Index means/maxima over the run (up to its divergence, if any).
    pub indexes: RunIndexes,
    /// Time (s) and reason of the divergence, if the run diverged.
    pub divergence: Option<(f64, DivergenceReason)>,
}

/// Aggregate of a campaign. Index means are over the runs that did **not** diverge (a diverged
/// run's indexes are not averaged in, like the thesis's "–" cells); `None` when every run
/// diverged.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignSummary {
    /// Number of runs.
    pub runs: u64,
    /// Number of diverged runs.
    pub diverged: u64,
    /// Earliest divergence time over the runs (s).
    pub first_divergence_s: Option<f64>,
    /// Median divergence time over the diverged runs (s).
    pub median_divergence_s: Option<f64>,
    /// Mean over runs of the run-mean e_p (m).
    pub e_p_mean_m: Option<f64>,
    /// Mean over runs of the run-mean e_a (deg).
    pub e_a_mean_deg: Option<f64>,
    /// Mean over runs of the run-mean u_n (Hz²).
    pub u_n_mean: Option<f64>,
    /// Mean over runs of the run-mean u_e (Hz²).
    pub u_e_mean: Option<f64>,
    /// Sample standard deviation over runs of the run-mean e_p (m).
    pub e_p_std_m: Option<f64>,
    /// Largest e_p of any non-diverged run (m).
    pub e_p_max_m: Option<f64>,
}

/// Combines shard outputs into one record list, sorted by run index.
///
/// # Errors
/// [`SimError::DuplicateRun`] if two shards hold the same run.
pub fn merge(shards: Vec<Vec<RunRecord>>) -> Result<Vec<RunRecord>, SimError> {
    let mut all: Vec<RunRecord> = shards.into_iter().flatten().collect();
    all.sort_by_key(|r| r.run);
    if let Some(w) = all.windows(2).find(|w| w[0].run == w[1].run) {
        return Err(SimError::DuplicateRun { run: w[0].run });
    }
    Ok(all)
}

/// Summarises records (in run-index order, whatever order they come in).
pub fn summarize(records: &[RunRecord]) -> CampaignSummary {
    let mut sorted: Vec<&RunRecord> = records.iter().collect();
    sorted.sort_by_key(|r| r.run);
    let ok: Vec<&RunIndexes> = sorted
        .iter()
        .filter(|r| r.divergence.is_none())
        .map(|r| &r.indexes)
        .collect();
    let mut div_times: Vec<f64> = sorted
        .iter()
        .filter_map(|r| r.divergence.map(|d| d.0))
        .collect();
    div_times.sort_by(f64::total_cmp);
    let mean = |f: &dyn Fn(&RunIndexes) -> f64| -> Option<f64> {
        if ok.is_empty() {
            None
        } else {
            Some(ok.iter().map(|r| f(r)).sum::<f64>() / ok.len() as f64)
        }
    };
    let e_p_mean = mean(&|r| r.e_p_mean_m);
    let e_p_std = e_p_mean.and_then(|m| {
        (ok.len() > 1).then(|| {
            (ok.iter().map(|r| (r.e_p_mean_m - m).powi(2)).sum::<f64>() / (ok.len() - 1) as f64)
                .sqrt()
        })
    });
    CampaignSummary {
        runs: sorted.len() as u64,
        diverged: div_times.len() as u64,
        first_divergence_s: div_times.first().copied(),
        median_divergence_s: (!div_times.is_empty()).then(|| {
            let k = div_times.len();
            if k % 2 == 1 {
                div_times[k / 2]
            } else {
                0.5 * (div_times[k / 2 - 1] + div_times[k / 2])
            }
        }),
        e_p_mean_m: e_p_mean,
        e_a_mean_deg: mean(&|r| r.e_a_mean_deg),
        u_n_mean: mean(&|r| r.u_n_mean),
        u_e_mean: mean(&|r| r.u_e_mean),
        e_p_std_m: e_p_std,
        e_p_max_m: ok.iter().map(|r| r.e_p_max_m).reduce(f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(run: u64, e_p: f64, div: Option<f64>) -> RunRecord {
        RunRecord {
            run,
            indexes: RunIndexes {
                samples: 10,
                e_p_mean_m: e_p,
                e_p_max_m: 2.0 * e_p,
                ..Default::default()
            },
            divergence: div.map(|t| (t, DivergenceReason::PositionError)),
        }
    }

    #[test]
    fn shards_partition_the_campaign() {
        let total = 23;
        let mut all: Vec<u64> = (0..4)
            .flat_map(|i| Shard::new(i, 4).expect("valid").runs(total))
            .collect();
        all.sort_unstable();
        assert_eq!(all, (0..total).collect::<Vec<_>>());
        assert_eq!(Shard::ALL.runs(3), vec![0, 1, 2]);
    }

    #[test]
    fn shard_parsing() {
        assert_eq!("1/4".parse::<Shard>(), Ok(Shard { index: 1, count: 4 }));
        assert_eq!(" 0 / 1 ".parse::<Shard>(), Ok(Shard::ALL));
        for bad in ["4/4", "1/0", "a/2", "3", "-1/2", ""] {
            assert!(
                matches!(bad.parse::<Shard>(), Err(SimError::BadShard { .. })),
                "{bad}"
            );
        }
    }

    #[test]
    fn merge_of_shards_summarises_like_the_whole() {
        // Values chosen so that summation order matters in floating point.
        let whole: Vec<RunRecord> = (0..40)
            .map(|k| {
                let e = 1.0 / (k as f64 + 3.0) + 1e-17 * k as f64;
                rec(k, e, (k % 7 == 3).then_some(10.0 + k as f64))
            })
            .collect();
        let shards: Vec<Vec<RunRecord>> = (0..3)
            .map(|i| {
                let runs = Shard::new(i, 3).expect("valid").runs(40);
                runs.iter().map(|&k| whole[k as usize].clone()).collect()
            })
            .collect();
        // Merge in a scrambled shard order.
        let merged = merge(vec![
            shards[2].clone(),
            shards[0].clone(),
            shards[1].clone(),
        ])
        .expect("no duplicates");
        assert_eq!(merged, whole);
        let a = summarize(&whole);
        let mut rev = whole.clone();
        rev.reverse();
        assert_eq!(a, summarize(&rev));
        assert_eq!(a, summarize(&merged));
        assert_eq!(a.diverged, 6);
        assert_eq!(a.first_divergence_s, Some(13.0));
        let dup = merge(vec![shards[0].clone(), shards[0].clone()]);
        assert!(matches!(dup, Err(SimError::DuplicateRun { run: 0 })));
    }

    #[test]
    fn all_diverged_gives_no_means() {
        let s = summarize(&[rec(0, 1.0, Some(5.0)), rec(1, 1.0, Some(7.0))]);
        assert_eq!(s.e_p_mean_m, None);
        assert_eq!(s.diverged, 2);
        assert_eq!(s.median_divergence_s, Some(6.0));
    }

    #[test]
    fn parallel_results_keep_index_order_at_any_thread_count() {
        let runs: Vec<u64> = (0..64).collect();
        let f = |k: u64| {
            let mut s = crate::rng::Stream::new(9, k, crate::rng::Purpose::Other(0));
            (0..100).map(|_| s.normal()).sum::<f64>()
        };
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("pool")
            .install(|| run_parallel(&runs, f, || {}));
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("pool")
            .install(|| run_parallel(&runs, f, || {}));
        assert_eq!(one, two);
        assert_eq!(one.len(), 64);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

        /// Any split into N shards, serialised in any shard order, merges back to the whole
        /// campaign, and the summary does not depend on the order of the records.
        #[test]
        fn shard_merge_and_summary_are_order_independent(
            values in proptest::collection::vec((0.0f64..1.0, proptest::option::of(0.0f64..60.0)), 1..60),
            count in 1u64..7,
            rotate in 0usize..7,
        ) {
            let total = values.len() as u64;
            let whole: Vec<RunRecord> = values
                .iter()
                .enumerate()
                .map(|(k, (e, d))| rec(k as u64, *e, *d))
                .collect();
            let mut shards: Vec<Vec<RunRecord>> = (0..count)
                .map(|i| {
                    Shard::new(i, count)
                        .expect("valid")
                        .runs(total)
                        .iter()
                        .map(|&k| whole[k as usize].clone())
                        .collect()
                })
                .collect();
            let r = rotate % shards.len();
            shards.rotate_left(r);
            let merged = merge(shards).expect("disjoint");
            proptest::prop_assert_eq!(&merged, &whole);
            let mut reversed = whole.clone();
            reversed.reverse();
            proptest::prop_assert_eq!(summarize(&reversed), summarize(&whole));
        }
    }
}
