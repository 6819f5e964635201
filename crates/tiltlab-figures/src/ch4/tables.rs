//! Tables 4.1 (noise variances) and 4.2 (Monte-Carlo performance indexes).

use std::sync::atomic::{AtomicU64, Ordering};

use serde_json::{Value, json};
use tiltlab_scenario::ControllerKind;
use tiltlab_scenario::records::runs_csv;
use tiltlab_sim::closed_loop::NoiseVariances;
use tiltlab_sim::montecarlo::{CampaignSummary, Shard, summarize};

use super::scenarios::{
    SCENARIO_A, SCENARIO_B, SCENARIO_B_QUADRATIC, SCENARIO_FC_IDEAL, Source, controller_name,
    drag_description, drag_key, load,
};
use crate::FigureError;
use crate::figure::sig3;
use crate::figure::{Check, Context, Output, fmt_f64};
use tiltlab_plot::{TablePicture, table_picture};

/// Table 4.1 as printed: (quantity, unit, printed x, y, z).
const TABLE_4_1_PRINTED: [(&str, &str, [&str; 3]); 4] = [
    ("p", "m^2", ["4.099e-7", "2.838e-7", "2.105e-8"]),
    ("δ", "deg^2", ["0.0012", "0.0011", "0.0011"]),
    ("v", "(m/s)^2", ["2.050e-6", "1.419e-6", "1.050e-7"]),
    ("ω", "(deg/s)^2", ["0.0024", "0.0022", "0.0022"]),
];

/// The variances the simulator uses, in the order of [`TABLE_4_1_PRINTED`].
fn table_4_1_ours() -> [[f64; 3]; 4] {
    let n = NoiseVariances::TABLE_4_1;
    [n.p_m2, n.delta_deg2, n.v_m2_s2, n.omega_deg2_s2]
}

/// Table 4.1: the measurement-noise variances.
pub(crate) fn table_4_1(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let ours = table_4_1_ours();
    let mut rows = Vec::new();
    let mut pic_rows = Vec::new();
    let mut sd = serde_json::Map::new();
    let mut all_equal = true;
    for ((name, unit, printed), vals) in TABLE_4_1_PRINTED.iter().zip(ours) {
        let mut r = vec![name.to_string(), unit.to_string()];
        r.extend(vals.iter().map(|v| fmt_f64(*v)));
        rows.push(r);
        let mut pr = vec![format!("{name} [{}]", unit.replace("^2", "²"))];
        pr.extend(vals.iter().map(|&v| {
            if v >= 1e-3 {
                format!("{v}")
            } else {
                format!("{v:.3e}")
            }
        }));
        pic_rows.push(pr);
        let printed_vals: Vec<f64> = printed
            .iter()
            .map(|s| s.parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        let equal = printed_vals.iter().zip(vals).all(|(a, b)| a == &b);
        all_equal &= equal;
        out.check(Check::rule(
            format!("Table 4.1 variances of {name} [{unit}] (x, y, z)"),
            printed.join(", "),
            vals.map(|v| format!("{v:e}")).join(", "),
            equal,
        ));
        // Standard deviations in SI: deg → rad.
        let to_si = if unit.contains("deg") {
            std::f64::consts::PI / 180.0
        } else {
            1.0
        };
        let si_unit = match *name {
            "p" => "m",
            "δ" => "rad",
            "v" => "m/s",
            _ => "rad/s",
        };
        sd.insert(
            name.to_string(),
            json!({
                "unit": si_unit,
                "sd": vals.map(|v| v.sqrt() * to_si),
                "variance_thesis_units": vals,
                "thesis_unit": unit,
            }),
        );
    }
    out.csv_cells(
        &ctx.dir,
        "data.csv",
        &["quantity", "unit", "x", "y", "z"],
        &rows,
    )?;
    out.json(
        &ctx.dir,
        "data.json",
        &json!({
            "description": "Table 4.1: variances of the additive zero-mean Gaussian measurement noise (thesis units) and the standard deviations in SI units",
            "standard_deviations_si": Value::Object(sd),
        }),
    )?;
    out.picture(table_picture(
        &ctx.dir.join("table"),
        &TablePicture {
            title: "Table 4.1 – simulation parameters: noise variance".into(),
            header: vec![
                "".into(),
                "x component".into(),
                "y component".into(),
                "z component".into(),
            ],
            rows: pic_rows,
            notes: vec![
                "Values used by the simulator (NoiseVariances::TABLE_4_1), identical to the printed table.".into(),
                "The noise is added to the delayed state fed back at 100 Hz (12 ms delay).".into(),
            ],
        },
    ))?;
    out.note(
        "Data, not a computation: the variances the closed loop draws its measurement noise \
         with (tiltlab_sim::closed_loop::NoiseVariances::TABLE_4_1), compared entry by entry \
         with the printed table. data.json has the standard deviations in SI units \
         (m, rad, m/s, rad/s).",
    );
    out.facts.insert("all_equal".into(), json!(all_equal));
    Ok(())
}

/// One column of Table 4.2.
struct Column {
    /// Header ("FC-A").
    name: &'static str,
    /// Scenario file.
    src: Source,
    /// Controller override.
    controller: Option<ControllerKind>,
    /// Runs (full, quick).
    runs: (u64, u64),
    /// The printed column (e_p, e_a, u_n, u_e), `None` for a supplementary column.
    thesis: Option<[&'static str; 4]>,
}

/// The columns: the thesis's five, then the supplementary quadratic-drag pair.
const COLUMNS: [Column; 7] = [
    Column {
        name: "FC-ideal",
        src: SCENARIO_FC_IDEAL,
        controller: None,
        runs: (500, 6),
        thesis: Some(["0.010", "0.466", "4011", "0.722"]),
    },
    Column {
        name: "FC-A",
        src: SCENARIO_A,
        controller: Some(ControllerKind::Fc),
        runs: (500, 6),
        thesis: Some(["0.042", "0.556", "4007", "2.052"]),
    },
    Column {
        name: "HC-A",
        src: SCENARIO_A,
        controller: Some(ControllerKind::Hc),
        runs: (500, 6),
        thesis: Some(["0.041", "0.439", "4012", "0.118"]),
    },
    Column {
        name: "FC-B",
        src: SCENARIO_B,
        controller: Some(ControllerKind::Fc),
        runs: (500, 6),
        thesis: Some(["–", "–", "–", "–"]),
    },
    Column {
        name: "HC-B",
        src: SCENARIO_B,
        controller: Some(ControllerKind::Hc),
        runs: (500, 6),
        thesis: Some(["0.064", "1.352", "4012", "0.120"]),
    },
    Column {
        name: "FC-Bq",
        src: SCENARIO_B_QUADRATIC,
        controller: Some(ControllerKind::Fc),
        runs: (100, 4),
        thesis: None,
    },
    Column {
        name: "HC-Bq",
        src: SCENARIO_B_QUADRATIC,
        controller: Some(ControllerKind::Hc),
        runs: (100, 4),
        thesis: None,
    },
];

/// The dash of the thesis's empty cells.
const DASH: &str = "–";

/// Simulated duration of every run in quick mode (s).
const QUICK_T_END_S: f64 = 20.0;

/// What one column produced.
struct ColumnResult {
    name: &'static str,
    file: &'static str,
    controller: &'static str,
    drag: String,
    drag_key: String,
    seed: u64,
    t_end: f64,
    n_rotors: usize,
    summary: CampaignSummary,
    seconds: f64,
}

impl ColumnResult {
    fn u_rms(&self) -> Option<f64> {
        self.summary
            .u_n_mean
            .map(|u| u / (self.n_rotors as f64).sqrt())
    }
}

fn opt_cell(v: Option<f64>) -> String {
    v.map_or_else(|| DASH.to_string(), fmt_f64)
}

fn opt_sig(v: Option<f64>) -> String {
    v.map_or_else(|| DASH.to_string(), sig3)
}

/// Table 4.2: Monte-Carlo means of e_p, e_a, u_n, u_e for FC-ideal, FC and HC in A and B.
pub(crate) fn table_4_2(ctx: &Context<'_>, out: &mut Output) -> Result<(), FigureError> {
    let mut results: Vec<ColumnResult> = Vec::new();
    for col in &COLUMNS {
        let mut sc = load(col.src, col.controller)?;
        sc.runs = if ctx.quick { col.runs.1 } else { col.runs.0 };
        if ctx.quick {
            sc.loop_config.t_end = sc.loop_config.t_end.min(QUICK_T_END_S);
        }
        let total = sc.runs;
        let done = AtomicU64::new(0);
        let t0 = std::time::Instant::now();
        (ctx.progress)(&format!("table-4-2 {} 0/{total}", col.name));
        let records = sc.campaign(Shard::ALL, || {
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            (ctx.progress)(&format!("table-4-2 {} {n}/{total}", col.name));
        })?;
        let seconds = t0.elapsed().as_secs_f64();
        out.text(
            &ctx.dir,
            &format!("runs_{}.csv", col.name.to_lowercase()),
            &runs_csv(&records),
        )?;
        results.push(ColumnResult {
            name: col.name,
            file: col.src.file,
            controller: controller_name(sc.controller.kind),
            drag: drag_description(&sc.loop_config.wind),
            drag_key: drag_key(&sc.loop_config.wind),
            seed: sc.seed,
            t_end: sc.loop_config.t_end,
            n_rotors: sc.platform.n_rotors(),
            summary: summarize(&records),
            seconds,
        });
    }

    // data.csv: full precision; "–" where there is no value.
    type DataRow = (&'static str, fn(&ColumnResult) -> String);
    let row_defs: [DataRow; 10] = [
        ("e_p [m]", |r| opt_cell(r.summary.e_p_mean_m)),
        ("e_a [deg]", |r| opt_cell(r.summary.e_a_mean_deg)),
        ("u_n [Hz^2]", |r| opt_cell(r.summary.u_n_mean)),
        ("u_e [Hz^2]", |r| opt_cell(r.summary.u_e_mean)),
        ("u_rms = u_n/sqrt(n) [Hz^2]", |r| opt_cell(r.u_rms())),
        ("runs", |r| r.summary.runs.to_string()),
        ("diverged", |r| r.summary.diverged.to_string()),
        ("first_divergence_s", |r| {
            opt_cell(r.summary.first_divergence_s)
        }),
        ("median_divergence_s", |r| {
            opt_cell(r.summary.median_divergence_s)
        }),
        ("e_p_std [m]", |r| opt_cell(r.summary.e_p_std_m)),
    ];
    let mut header = vec!["index"];
    header.extend(results.iter().map(|r| r.name));
    let rows: Vec<Vec<String>> = row_defs
        .iter()
        .map(|(label, f)| {
            let mut row = vec![label.to_string()];
            row.extend(results.iter().map(f));
            row
        })
        .collect();
    out.csv_cells(&ctx.dir, "data.csv", &header, &rows)?;

    // thesis.csv: the printed table.
    let printed: Vec<&Column> = COLUMNS.iter().filter(|c| c.thesis.is_some()).collect();
    let mut th_header = vec!["index"];
    th_header.extend(printed.iter().map(|c| c.name));
    let th_rows: Vec<Vec<String>> = ["e_p [m]", "e_a [deg]", "u_n [Hz]", "u_e [Hz]"]
        .iter()
        .enumerate()
        .map(|(i, label)| {
            let mut row = vec![label.to_string()];
            row.extend(
                printed
                    .iter()
                    .map(|c| c.thesis.map_or(DASH, |t| t[i]).to_string()),
            );
            row
        })
        .collect();
    out.csv_cells(&ctx.dir, "thesis.csv", &th_header, &th_rows)?;

    // summary.json.
    let cols_json: Vec<Value> = results
        .iter()
        .map(|r| {
            let s = &r.summary;
            json!({
                "column": r.name,
                "scenario": r.file,
                "controller": r.controller,
                "wind_force": r.drag,
                "drag_law": r.drag_key,
                "seed": r.seed,
                "t_end_s": r.t_end,
                "supplementary": COLUMNS.iter().any(|c| c.name == r.name && c.thesis.is_none()),
                "runs": s.runs,
                "diverged": s.diverged,
                "first_divergence_s": s.first_divergence_s,
                "median_divergence_s": s.median_divergence_s,
                "e_p_mean_m": s.e_p_mean_m,
                "e_a_mean_deg": s.e_a_mean_deg,
                "u_n_mean_hz2": s.u_n_mean,
                "u_rms_hz2": r.u_rms(),
                "u_e_mean_hz2": s.u_e_mean,
                "e_p_std_m": s.e_p_std_m,
                "e_p_max_m": s.e_p_max_m,
                "wall_s": r.seconds,
            })
        })
        .collect();
    let thesis_json: serde_json::Map<String, Value> = printed
        .iter()
        .map(|c| {
            let t = c.thesis.unwrap_or([DASH; 4]);
            (
                c.name.to_string(),
                json!({"e_p_m": t[0], "e_a_deg": t[1], "u_n": t[2], "u_e": t[3]}),
            )
        })
        .collect();
    out.json(
        &ctx.dir,
        "summary.json",
        &json!({
            "quick": ctx.quick,
            "definition": "means over the non-diverged runs of each run's time-mean index; u_rms = u_n/sqrt(n_rotors)",
            "columns": cols_json,
            "thesis": Value::Object(thesis_json),
        }),
    )?;

    // Picture: ours with the thesis's value in parentheses.
    let thesis_of = |name: &str, i: usize| -> Option<&'static str> {
        COLUMNS
            .iter()
            .find(|c| c.name == name)
            .and_then(|c| c.thesis)
            .map(|t| t[i])
    };
    let cell = |r: &ColumnResult, v: Option<f64>, thesis_row: Option<usize>| -> String {
        let ours = opt_sig(v);
        match thesis_row.and_then(|i| thesis_of(r.name, i)) {
            Some(t) => format!("{ours} ({t})"),
            None => ours,
        }
    };
    type PicRow = (
        &'static str,
        fn(&ColumnResult) -> Option<f64>,
        Option<usize>,
    );
    let pic_defs: [PicRow; 7] = [
        ("e_p [m]", |r| r.summary.e_p_mean_m, Some(0)),
        ("e_a [deg]", |r| r.summary.e_a_mean_deg, Some(1)),
        ("u_n = ‖u‖ [Hz²]", |r| r.summary.u_n_mean, None),
        ("u_rms = u_n/√n [Hz²]", |r| r.u_rms(), Some(2)),
        ("u_e [Hz²]", |r| r.summary.u_e_mean, Some(3)),
        (
            "first divergence [s]",
            |r| r.summary.first_divergence_s,
            None,
        ),
        (
            "median divergence [s]",
            |r| r.summary.median_divergence_s,
            None,
        ),
    ];
    let mut pic_rows: Vec<Vec<String>> = pic_defs
        .iter()
        .map(|(label, f, t)| {
            let mut row = vec![label.to_string()];
            row.extend(results.iter().map(|r| cell(r, f(r), *t)));
            row
        })
        .collect();
    let mut div_row = vec!["diverged / runs".to_string()];
    div_row.extend(
        results
            .iter()
            .map(|r| format!("{} / {}", r.summary.diverged, r.summary.runs)),
    );
    pic_rows.insert(5, div_row);
    let mut pic_header = vec!["index".to_string()];
    pic_header.extend(results.iter().map(|r| r.name.to_string()));
    let b_drag = results
        .iter()
        .find(|r| r.name == "HC-B")
        .map_or_else(String::new, |r| r.drag.clone());
    let bq_drag = results
        .iter()
        .find(|r| r.name == "HC-Bq")
        .map_or_else(String::new, |r| r.drag.clone());
    let mut notes = vec![
        "Ours (thesis's printed value in parentheses). –: no value (all runs diverged, or no run diverged for the times).".to_string(),
        "Means over the non-diverged runs of each run's time mean; the diverged row says how many runs are left out.".to_string(),
        "The thesis's u_n ≈ 4011 matches the per-rotor scale u_rms = ‖u‖/√6, not ‖u‖ (hover alone: ‖u‖ ≈ 10 470 Hz²).".to_string(),
        format!("B: {b_drag}. FC-Bq, HC-Bq (supplementary, not in the thesis): {bq_drag}."),
    ];
    if ctx.quick {
        notes.push(format!(
            "QUICK MODE: {} runs per column ({} for Bq), t_end = {QUICK_T_END_S} s (no gust): not comparable with the thesis.",
            COLUMNS[0].runs.1, COLUMNS[5].runs.1
        ));
    }
    out.picture(table_picture(
        &ctx.dir.join("table"),
        &TablePicture {
            title: "Table 4.2 – controllers' performance indexes (Monte-Carlo means)".into(),
            header: pic_header,
            rows: pic_rows,
            notes,
        },
    ))?;

    // Checks.
    let get = |name: &str| results.iter().find(|r| r.name == name);
    let (Some(ideal), Some(fc_a), Some(hc_a), Some(fc_b), Some(hc_b)) = (
        get("FC-ideal"),
        get("FC-A"),
        get("HC-A"),
        get("FC-B"),
        get("HC-B"),
    ) else {
        return Ok(());
    };
    let e_p = |r: &ColumnResult| r.summary.e_p_mean_m;
    let five = [ideal, fc_a, hc_a, fc_b, hc_b];
    let smallest =
        e_p(ideal).is_some_and(|v| five[1..].iter().all(|r| e_p(r).is_none_or(|w| v < w)));
    out.check(Check::rule(
        "FC-ideal has the smallest e_p",
        "0.010 m vs 0.042, 0.041, –, 0.064",
        five.iter()
            .map(|r| format!("{} {}", r.name, opt_sig(e_p(r))))
            .collect::<Vec<_>>()
            .join(", "),
        smallest,
    ));
    let ratio = match (e_p(fc_a), e_p(hc_a)) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    };
    out.check(Check::rule(
        "FC-A and HC-A e_p within a factor 2",
        "0.042 / 0.041 = 1.02",
        format!(
            "{} / {} = {}",
            opt_sig(e_p(fc_a)),
            opt_sig(e_p(hc_a)),
            opt_sig(ratio)
        ),
        ratio.is_some_and(|q| (0.5..=2.0).contains(&q)),
    ));
    for (scn, fc, hc, thesis) in [
        ("A", fc_a, hc_a, "HC 0.118 vs FC 2.052 (17× below)"),
        ("B", fc_b, hc_b, "FC about an order above HC (HC-B 0.120)"),
    ] {
        let (f, h) = (fc.summary.u_e_mean, hc.summary.u_e_mean);
        let (ours, ok) = match (f, h) {
            (Some(0.0), Some(h)) => (
                format!(
                    "FC's u_e is 0 (FC never exceeds ū), HC {}: not an order below",
                    sig3(h)
                ),
                false,
            ),
            (Some(f), Some(h)) => (
                format!(
                    "FC {} vs HC {} Hz² (ratio {})",
                    sig3(f),
                    sig3(h),
                    if h > 0.0 { sig3(f / h) } else { "∞".into() }
                ),
                h * 10.0 <= f,
            ),
            _ => ("a column has no non-diverged run".into(), false),
        };
        out.check(Check::rule(
            format!("HC's u_e at least 10× below FC's in scenario {scn}"),
            thesis,
            ours,
            ok,
        ));
    }
    let fb = &fc_b.summary;
    out.check(Check::rule(
        "FC-B diverges in at least one run",
        "FC unstable in B ('–'; diverges after just over 42 s)",
        format!(
            "{} of {} runs diverged; first {} s, median {} s",
            fb.diverged,
            fb.runs,
            opt_sig(fb.first_divergence_s),
            opt_sig(fb.median_divergence_s)
        ),
        fb.diverged > 0,
    ));
    let hb = &hc_b.summary;
    let hb_ok = hb.diverged == 0 && hb.e_p_mean_m.is_some_and(|v| (0.032..=0.128).contains(&v));
    out.check(Check::rule(
        "HC-B never diverges and its e_p is within a factor 2 of 0.064 m",
        "0 diverged (implied), e_p 0.064 m",
        format!(
            "{} of {} diverged, e_p {} m",
            hb.diverged,
            hb.runs,
            opt_sig(hb.e_p_mean_m)
        ),
        hb_ok,
    ));
    out.check(Check::qualitative(
        "u_n scale: our u_rms = u_n/√6 vs the thesis's u_n (HC-A)",
        "4012",
        format!(
            "u_rms {} Hz² (u_n = ‖u‖ = {} Hz²)",
            opt_sig(hc_a.u_rms()),
            opt_sig(hc_a.summary.u_n_mean)
        ),
    ));

    // Notes and facts.
    let runs_note: Vec<String> = results
        .iter()
        .map(|r| {
            format!(
                "{} = {} {} ({} runs, {:.1} s wall)",
                r.name, r.file, r.controller, r.summary.runs, r.seconds
            )
        })
        .collect();
    out.note(format!(
        "Columns: {}. Seeded (seed {}), run k draws its noise and turbulence from (seed, k); \
         sc.campaign is deterministic at any thread count. Per-run indexes in runs_<column>.csv.",
        runs_note.join("; "),
        results.first().map_or(0, |r| r.seed)
    ));
    out.note(format!(
        "Scenario B wind force: {b_drag} (read from {}); supplementary FC-Bq/HC-Bq use {} \
         ({bq_drag}).",
        SCENARIO_B.file, SCENARIO_B_QUADRATIC.file
    ));
    out.note(
        "Each cell is the mean over the non-diverged runs of the run's time mean; a column \
         whose runs all diverged has '–' like the thesis; where only some diverged, the means \
         are over the others and the 'diverged' row says how many. The thesis reports FC-B as \
         '–' (unstable); ours diverges in part of the runs.",
    );
    out.note(
        "u_n: the thesis's ≈ 4011 'Hz' cannot be ‖u‖ in Hz² for this platform (hover alone \
         gives ‖u‖ ≈ 10 470 Hz², each rotor ≈ 4274 Hz²); it matches the per-rotor scale, so \
         the row u_rms = u_n/√n (n = 6) is the one set next to the thesis's u_n. u_e is in Hz² \
         (the thesis prints Hz).",
    );
    out.note(
        "FC-ideal has no noise and no wind: its 500 runs are identical (e_p_std ≈ 0); it is \
         run 500 times anyway, as the thesis's column.",
    );
    if ctx.quick {
        out.note(format!(
            "QUICK MODE: {} runs per column ({} for the Bq columns) and t_end shortened to \
             {QUICK_T_END_S} s (before the 25 s gust): the numbers only test the pipeline.",
            COLUMNS[0].runs.1, COLUMNS[5].runs.1
        ));
    }
    out.facts.insert(
        "drag_law_b".into(),
        json!(
            results
                .iter()
                .find(|r| r.name == "HC-B")
                .map(|r| r.drag_key.clone())
        ),
    );
    out.facts.insert(
        "fc_b_divergence".into(),
        json!({
            "diverged": fb.diverged,
            "runs": fb.runs,
            "first_s": fb.first_divergence_s,
            "median_s": fb.median_divergence_s,
            "thesis": "just over 42 s",
        }),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_table_4_1_parses_to_the_simulator_values() {
        for ((_, _, printed), ours) in TABLE_4_1_PRINTED.iter().zip(table_4_1_ours()) {
            for (p, o) in printed.iter().zip(ours) {
                assert_eq!(p.parse::<f64>().ok(), Some(o));
            }
        }
    }
}
