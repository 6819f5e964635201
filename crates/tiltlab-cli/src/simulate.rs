//! `tiltlab simulate` and `tiltlab merge`: closed-loop campaigns from scenario files.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{Value, json};
use tiltlab_scenario::Scenario;
use tiltlab_scenario::records::{parse_runs_csv, runs_csv, trace_csv};
use tiltlab_sim::montecarlo::{
    CampaignSummary, RunRecord, Shard, merge as merge_records, summarize,
};

use crate::cli::{MergeArgs, SimulateArgs};

/// The summary object (the keys the issue names first, then extras).
fn summary_json(s: &CampaignSummary, meta: &Value) -> Value {
    json!({
        "runs": s.runs,
        "diverged": s.diverged,
        "first_divergence_s": s.first_divergence_s,
        "median_divergence_s": s.median_divergence_s,
        "e_p_mean_m": s.e_p_mean_m,
        "e_a_mean_deg": s.e_a_mean_deg,
        "u_n_mean": s.u_n_mean,
        "u_e_mean": s.u_e_mean,
        "e_p_std_m": s.e_p_std_m,
        "e_p_max_m": s.e_p_max_m,
        "campaign": meta,
    })
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("cannot write `{}`", path.display()))
}

fn progress_bar(len: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {per_sec}  eta {eta}")
    {
        bar.set_style(style);
    }
    bar
}

/// Runs `tiltlab simulate`.
///
/// # Errors
/// An unreadable or invalid scenario (file:line:column), an unwritable output directory.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let file = args.scenario.display().to_string();
    let text = std::fs::read_to_string(&args.scenario)
        .with_context(|| format!("cannot read scenario `{file}`"))?;
    let mut sc = Scenario::from_toml(&text, &file)?;
    if let Some(kind) = args.controller {
        sc.controller.kind = kind;
    }
    if let Some(r) = args.runs {
        sc.runs = r;
    }
    if let Some(s) = args.seed {
        sc.seed = s;
    }
    let shard = args.shard.unwrap_or(Shard::ALL);
    let runs = shard.runs(sc.runs);
    if runs.is_empty() {
        return Err(anyhow!(
            "shard {}/{} of {} runs is empty",
            shard.index,
            shard.count,
            sc.runs
        ));
    }
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("sim-out").join(sc.name()));
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("cannot create output directory `{}`", out_dir.display()))?;

    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = args.threads {
            b = b.num_threads(t);
        }
        b.build().context("cannot start the thread pool")?
    };
    let threads = pool.current_num_threads();
    let start = Instant::now();
    let bar = progress_bar(runs.len() as u64);
    let done = AtomicU64::new(0);
    let records = pool.install(|| {
        sc.campaign(shard, || {
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            bar.set_position(k);
        })
    })?;
    bar.finish_and_clear();
    // The representative time series: the shard's first run, recorded at every sample.
    let trace = sc.run_one(runs[0], true)?;
    let wall = start.elapsed().as_secs_f64();

    let meta = json!({
        "scenario": sc.name(),
        "file": file,
        "controller": sc.controller.kind.name(),
        "seed": sc.seed,
        "total_runs": sc.runs,
        "shard": format!("{}/{}", shard.index, shard.count),
        "duration_s": sc.loop_config.t_end,
        "trace_run": runs[0],
    });
    let summary = summarize(&records);
    let sj = summary_json(&summary, &meta);
    write(&out_dir.join("runs.csv"), &runs_csv(&records))?;
    write(&out_dir.join("trace.csv"), &trace_csv(&trace.trace))?;
    write(
        &out_dir.join("campaign.json"),
        &serde_json::to_string_pretty(&meta)?,
    )?;
    write(
        &out_dir.join("summary.json"),
        &serde_json::to_string_pretty(&sj)?,
    )?;
    eprintln!(
        "{} runs ({} diverged) of `{}` with {} in {:.2} s on {} threads ({:.1} ms/run); wrote {}",
        records.len(),
        summary.diverged,
        sc.name(),
        sc.controller.kind.name(),
        wall,
        threads,
        1e3 * wall * threads as f64 / (records.len() + 1) as f64,
        out_dir.display()
    );
    if args.json {
        println!("{}", serde_json::to_string_pretty(&sj)?);
    }
    Ok(())
}

fn read_shard(dir: &Path) -> Result<(Value, Vec<RunRecord>)> {
    let meta_path = dir.join("campaign.json");
    let meta: Value = serde_json::from_str(
        &std::fs::read_to_string(&meta_path)
            .with_context(|| format!("cannot read `{}`", meta_path.display()))?,
    )
    .with_context(|| format!("`{}` is not valid JSON", meta_path.display()))?;
    let runs_path = dir.join("runs.csv");
    let text = std::fs::read_to_string(&runs_path)
        .with_context(|| format!("cannot read `{}`", runs_path.display()))?;
    let recs = parse_runs_csv(&text, &runs_path.display().to_string())?;
    Ok((meta, recs))
}

/// Runs `tiltlab merge`.
///
/// # Errors
/// Unreadable shard outputs, shards of different campaigns, duplicate or missing runs.
pub fn merge(args: &MergeArgs) -> Result<()> {
    let mut metas = Vec::new();
    let mut shards = Vec::new();
    for d in &args.dirs {
        let (m, r) = read_shard(d)?;
        metas.push(m);
        shards.push(r);
    }
    let key = |m: &Value| {
        (
            m["scenario"].clone(),
            m["controller"].clone(),
            m["seed"].clone(),
            m["total_runs"].clone(),
            m["duration_s"].clone(),
        )
    };
    let first = key(&metas[0]);
    if let Some((i, _)) = metas.iter().enumerate().find(|(_, m)| key(m) != first) {
        return Err(anyhow!(
            "`{}` is a shard of a different campaign than `{}` (scenario, controller, seed, runs and duration must agree)",
            args.dirs[i].display(),
            args.dirs[0].display()
        ));
    }
    let records = merge_records(shards)?;
    let total = metas[0]["total_runs"].as_u64().unwrap_or(0);
    if records.len() as u64 != total {
        return Err(anyhow!(
            "the shards hold {} of the campaign's {total} runs",
            records.len()
        ));
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create `{}`", args.out.display()))?;
    let mut meta = metas[0].clone();
    meta["shard"] = json!("merged");
    meta["merged_from"] = json!(
        args.dirs
            .iter()
            .map(|d| d.display().to_string())
            .collect::<Vec<_>>()
    );
    let summary = summarize(&records);
    let sj = summary_json(&summary, &meta);
    write(&args.out.join("runs.csv"), &runs_csv(&records))?;
    write(
        &args.out.join("campaign.json"),
        &serde_json::to_string_pretty(&meta)?,
    )?;
    write(
        &args.out.join("summary.json"),
        &serde_json::to_string_pretty(&sj)?,
    )?;
    eprintln!(
        "merged {} shards, {} runs, into {}",
        args.dirs.len(),
        records.len(),
        args.out.display()
    );
    if args.json {
        println!("{}", serde_json::to_string_pretty(&sj)?);
    }
    Ok(())
}
