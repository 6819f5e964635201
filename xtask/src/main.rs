//! `cargo xtask` — project automation (alias in `.cargo/config.toml`, built in release).
//!
//! ```text
//! cargo xtask reproduce-figures [--out DIR] [--only ID ...] [--quick] [--nn-thesis-size] [--list]
//! ```
//!
//! Regenerates every thesis figure and table registered in `tiltlab_figures::registry()` into
//! `DIR/<id>/` (default `figures/` at the project root, whatever the current directory), then
//! writes `DIR/manifest.json` listing every output, the notes and the comparisons with the
//! thesis. `--only` runs a subset (the manifest keeps the other entries of a previous run);
//! `--quick` uses coarse grids (seconds instead of minutes); `--nn-thesis-size` trains the
//! learned Chapter 5 networks of the `-nn` figures at the thesis's size (4×1024, 500 epochs:
//! hours on 2 cores) instead of the small default (2×64, 50 epochs); `--list` prints the
//! registry.
//! Progress goes to stderr. Exit status 1 if any generator failed, 2 on bad arguments.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{Context as _, bail};

fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

struct Args {
    out: PathBuf,
    only: Vec<String>,
    quick: bool,
    nn_thesis_size: bool,
    list: bool,
}

fn parse(mut it: impl Iterator<Item = String>) -> anyhow::Result<Args> {
    let mut a = Args {
        out: project_root().join("figures"),
        only: Vec::new(),
        quick: false,
        nn_thesis_size: false,
        list: false,
    };
    let mut in_only = false;
    while let Some(s) = it.next() {
        match s.as_str() {
            "--out" => {
                in_only = false;
                let d = it.next().context("--out needs a directory")?;
                let p = PathBuf::from(d);
                a.out = if p.is_absolute() {
                    p
                } else {
                    std::env::current_dir()?.join(p)
                };
            }
            "--only" => in_only = true,
            "--quick" => {
                in_only = false;
                a.quick = true
            }
            "--nn-thesis-size" => {
                in_only = false;
                a.nn_thesis_size = true
            }
            "--list" => a.list = true,
            "-h" | "--help" => {
                println!(
                    "cargo xtask reproduce-figures [--out DIR] [--only ID ...] [--quick] [--nn-thesis-size] [--list]"
                );
                std::process::exit(0);
            }
            other if in_only && !other.starts_with("--") => a.only.push(other.to_string()),
            other => bail!("unknown argument `{other}` (see --help)"),
        }
    }
    Ok(a)
}

fn reproduce(args: Args) -> anyhow::Result<bool> {
    let reg = tiltlab_figures::registry();
    if args.list {
        for s in &reg {
            println!("{:<12} {:<14} {}", s.id, s.reproduces, s.title);
        }
        return Ok(true);
    }
    for id in &args.only {
        if !reg.iter().any(|s| s.id == id) {
            bail!("unknown figure id `{id}` (try --list)");
        }
    }
    let selected: Vec<_> = reg
        .iter()
        .filter(|s| args.only.is_empty() || args.only.iter().any(|o| o == s.id))
        .collect();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let t0 = Instant::now();
    let total = selected.len();
    let mut records = Vec::new();
    let last = Mutex::new(Instant::now());
    // One store per run: the artefacts several figures share (trained networks, simulation
    // sets) are computed by the first figure that asks and reused by the others.
    let store = tiltlab_figures::Store::new();
    for (k, spec) in selected.iter().enumerate() {
        eprintln!(
            "[{}/{}] {} ({}) ...",
            k + 1,
            total,
            spec.id,
            spec.reproduces
        );
        let progress = |msg: &str| {
            if let Ok(mut l) = last.lock()
                && l.elapsed().as_millis() >= 500
            {
                *l = Instant::now();
                eprintln!("      {}: {msg}", spec.id);
            }
        };
        let rec = tiltlab_figures::figure::run_one_with(
            spec,
            &args.out,
            args.quick,
            args.nn_thesis_size,
            &store,
            &progress,
        );
        match &rec.result {
            Ok(o) => eprintln!(
                "      done in {:.2} s, {} files{}",
                rec.seconds,
                o.files.len(),
                if o.checks.iter().any(|c| c.agrees == Some(false)) {
                    " (some thesis comparisons disagree: see manifest)"
                } else {
                    ""
                }
            ),
            Err(e) => eprintln!("      FAILED after {:.2} s: {e}", rec.seconds),
        }
        records.push(rec);
    }
    let manifest_path = args.out.join("manifest.json");
    let previous = std::fs::read_to_string(&manifest_path)
        .ok()
        .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok());
    let m = tiltlab_figures::registry::manifest(&records, &args.out, args.quick, previous.as_ref());
    std::fs::write(&manifest_path, serde_json::to_string_pretty(&m)?)
        .with_context(|| format!("cannot write {}", manifest_path.display()))?;
    let failed = records.iter().filter(|r| r.result.is_err()).count();
    eprintln!(
        "{} figures in {:.1} s → {} ({} failed)",
        records.len(),
        t0.elapsed().as_secs_f64(),
        manifest_path.display(),
        failed
    );
    Ok(failed == 0)
}

fn main() {
    let mut it = std::env::args().skip(1);
    let cmd = it.next();
    let outcome = match cmd.as_deref() {
        Some("reproduce-figures") => parse(it).and_then(reproduce),
        _ => {
            eprintln!(
                "usage: cargo xtask reproduce-figures [--out DIR] [--only ID ...] [--quick] [--nn-thesis-size] [--list]"
            );
            std::process::exit(2);
        }
    };
    match outcome {
        Ok(true) => {}
        Ok(false) => std::process::exit(1),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::exit(2);
        }
    }
}
