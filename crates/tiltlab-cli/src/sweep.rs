//! `tiltlab sweep`: metrics over an (α, β) grid, written as CSV.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tiltlab_polytope::hull::VolumeCache;
use tiltlab_polytope::sweep::{Grid, StarVolume, sweep_blocks};
use tiltlab_polytope::{Method, Metric, evaluate_with};

use crate::cli::SweepArgs;
use crate::output::Output;
use crate::params::Resolved;

/// Runs the subcommand.
///
/// # Errors
/// Invalid parameters (checked before the sweep), an unwritable output, or a per-cell polytope
/// failure (naming the cell).
pub fn run(args: &SweepArgs) -> Result<()> {
    let params = Resolved::from_args(&args.platform);
    let method = args.method.method();
    let metrics = &args.metrics;
    if metrics.is_empty() {
        return Err(anyhow!("--metrics needs at least one metric"));
    }
    let alphas_deg = args.alpha_deg.values();
    let betas_deg = args.beta_deg.values();
    let grid = Grid {
        alphas: alphas_deg.iter().map(|d| d.to_radians()).collect(),
        betas: betas_deg.iter().map(|d| d.to_radians()).collect(),
    };
    // Validate every non-angle parameter once: only α and β vary across cells, and they are
    // finite, so a platform that builds here builds everywhere.
    params
        .platform(grid.alphas[0], grid.betas[0])
        .context("invalid sweep parameters")?;
    // Fail on an unwritable output before spending time on the sweep.
    let mut out = Output::create(&args.out)?;

    let fast = metrics.as_slice() == [Metric::VF] && method == Method::Exact && params.is_uniform();
    let star = if fast {
        Some(StarVolume::new(params.n_rotors, params.c_f * params.u_max)?)
    } else {
        None
    };
    // V_F by the hull route reuses the previous cells' triangulations (each certified for the
    // new cell) within fixed blocks of cells, so the output is the same at any thread count
    let cell = |cache: &mut VolumeCache, a: f64, b: f64| -> Result<Vec<f64>> {
        if let Some(star) = &star {
            Ok(vec![star.volume(a, b)?])
        } else {
            let p = params.platform(a, b)?;
            Ok(evaluate_with(&p, method, metrics, Some(cache))?)
        }
    };

    let bar = ProgressBar::with_draw_target(Some(grid.len() as u64), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} cells  {per_sec}  eta {eta}")
    {
        bar.set_style(style);
    }
    let high = AtomicU64::new(0);
    let progress = |k: usize| {
        let k = k as u64;
        if high.fetch_max(k, Ordering::Relaxed) < k {
            bar.set_position(k);
        }
    };
    let started = Instant::now();
    let results = match args.threads {
        None => sweep_blocks(&grid, VolumeCache::new, cell, Some(&progress)),
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .context("cannot build the thread pool")?
            .install(|| sweep_blocks(&grid, VolumeCache::new, cell, Some(&progress))),
    };
    let seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let mut text = String::with_capacity(grid.len() * (16 + 24 * metrics.len()));
    text.push_str("alpha_deg,beta_deg");
    for m in metrics {
        text.push(',');
        text.push_str(m.name());
    }
    text.push('\n');
    let mut failed = 0usize;
    let mut first_failure = None;
    for (index, row) in results.into_iter().enumerate() {
        let a = alphas_deg[index % alphas_deg.len()];
        let b = betas_deg[index / alphas_deg.len()];
        let values = match row {
            Ok(v) => v,
            Err(e) => {
                let msg = format!(
                    "cell {index} (α = {a}°, β = {b}°; row {} of {}): {e:#}",
                    index + 1,
                    grid.len()
                );
                if !args.skip_errors {
                    out.abandon();
                    return Err(anyhow!(
                        "sweep aborted at {msg} (--skip-errors writes NaN instead)"
                    ));
                }
                failed += 1;
                first_failure.get_or_insert(msg);
                vec![f64::NAN; metrics.len()]
            }
        };
        use std::fmt::Write as _;
        let _ = write!(text, "{a},{b}");
        for v in values {
            text.push(',');
            push_num(&mut text, v);
        }
        text.push('\n');
    }
    out.write_all(text.as_bytes())?;
    out.finish()?;
    let cells = grid.len();
    eprintln!(
        "swept {cells} cells ({} α × {} β, {}{}) in {seconds:.3} s ({:.0} cells/s), wrote {}",
        alphas_deg.len(),
        betas_deg.len(),
        metrics
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(","),
        if fast { ", fast V_F path" } else { "" },
        cells as f64 / seconds.max(1e-9),
        out.describe()
    );
    if let Some(first) = first_failure {
        eprintln!("warning: {failed} cells failed and were written as NaN; the first: {first}");
    }
    Ok(())
}

/// Appends `v` in the shortest form that parses back to the same `f64`: plain decimal for
/// moderate magnitudes, scientific otherwise (`1e-11`, not 27 characters of zeros); `NaN` as
/// `NaN`.
fn push_num(text: &mut String, v: f64) {
    use std::fmt::Write as _;
    let a = v.abs();
    let _ = if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
        write!(text, "{v}")
    } else {
        write!(text, "{v:e}")
    };
}

#[cfg(test)]
mod tests {
    use super::push_num;

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.0,
            -0.0,
            1.5,
            37038.50356948745,
            1.0224222654337752e-11,
            3e20,
            -2.5e-7,
        ] {
            let mut s = String::new();
            push_num(&mut s, v);
            assert_eq!(s.parse::<f64>().map(f64::to_bits), Ok(v.to_bits()), "{s}");
        }
        let mut s = String::new();
        push_num(&mut s, f64::NAN);
        assert_eq!(s, "NaN");
        let mut s = String::new();
        push_num(&mut s, 1e-11);
        assert_eq!(s, "1e-11");
    }
}
