//! The "how to add a figure" recipe of ARCHITECTURE.md, done once: a generator and its
//! [`FigureSpec`] written against the public figure types only, run into a temporary directory
//! the way `cargo xtask reproduce-figures` runs the registered ones, and its manifest entry
//! checked. (The spec is not added to the real registry: that is the recipe's last step, one line
//! in a chapter's `specs()`.)

use serde_json::json;
use tiltlab_figures::figure::{Check, Context, FigureSpec, Output, Store, run_one_with};
use tiltlab_figures::{FigureError, registry};

/// Tolerance of the example's comparison (one named constant per generator).
const PEAK_TOL: f64 = 1e-6;

/// A shared artefact: the example's samples (computed once per run through the store).
fn samples(ctx: &Context<'_>) -> Result<std::sync::Arc<Vec<(f64, f64)>>, FigureError> {
    let n = if ctx.quick { 11 } else { 101 };
    ctx.store
        .get_or_compute(format!("example/samples n={n}"), || {
            Ok((0..n)
                .map(|k| {
                    let x = k as f64 / (n - 1) as f64;
                    (x, x * (1.0 - x))
                })
                .collect())
        })
}

/// Step 1 of the recipe: the generator writes data, a picture, notes and checks.
fn fig_example(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let pts = samples(ctx)?;
    let rows: Vec<Vec<f64>> = pts.iter().map(|&(x, y)| vec![x, y]).collect();
    out.csv(&ctx.dir, "data.csv", &["x", "y"], &rows)?;
    out.picture(tiltlab_plot::line_plot(
        &ctx.dir.join("plot"),
        &tiltlab_plot::LinePlot {
            title: "Example: y = x (1 − x)".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![tiltlab_plot::Series::line("y", pts.to_vec())],
            ..Default::default()
        },
    ))?;
    let peak = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    out.check(Check::absolute(
        "maximum of x (1 − x)",
        0.25,
        peak,
        PEAK_TOL,
    ));
    out.check(Check::qualitative("shape", "one bump", "one bump"));
    out.note("An example figure of the recipe test.");
    out.facts.insert("peak".into(), json!(peak));
    Ok(())
}

/// Step 2 of the recipe: the registry entry (in a real chapter, one element of `specs()`).
const EXAMPLE: FigureSpec = FigureSpec {
    id: "fig-example",
    reproduces: "Example",
    title: "An example figure",
    tolerance: "maximum 0.25 ± 1e-6",
    generate: fig_example,
};

#[test]
fn a_new_figure_runs_through_the_same_types_into_a_temp_dir() {
    let dir = tempfile::tempdir().expect("tempdir");
    let store = Store::new();
    let rec = run_one_with(&EXAMPLE, dir.path(), true, false, &store, &|_| {});
    let out = match &rec.result {
        Ok(o) => o,
        Err(e) => panic!("example failed: {e}"),
    };
    for name in ["data.csv", "plot.svg", "plot.png"] {
        assert!(
            dir.path().join("fig-example").join(name).is_file(),
            "{name}"
        );
    }
    assert_eq!(out.files.len(), 3);
    assert_eq!(out.checks[0].agrees, Some(true));
    assert_eq!(out.checks[1].agrees, None);
    assert_eq!(store.len(), 1, "the artefact is stored once");
    // A second figure of the same run reuses the stored artefact.
    let again = run_one_with(&EXAMPLE, dir.path(), true, false, &store, &|_| {});
    assert!(again.result.is_ok());
    assert_eq!(store.len(), 1);

    let m = registry::manifest(&[rec], dir.path(), true, None);
    let entry = &m["figures"][0];
    assert_eq!(entry["id"], "fig-example");
    assert_eq!(entry["status"], "ok");
    assert_eq!(entry["outputs"][0], "fig-example/data.csv");
    assert_eq!(
        entry["checks"][0],
        json!({"what": "maximum of x (1 − x)", "thesis": "0.25", "ours": "0.250", "agrees": true})
    );
    // Not in the real registry.
    assert!(registry().iter().all(|s| s.id != "fig-example"));
}
