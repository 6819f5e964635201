//! End-to-end tests of the `tiltlab` binary.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;
use tiltlab_model::presets;
use tiltlab_polytope::{Method, Metric, analyze, evaluate};

fn tiltlab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tiltlab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = tiltlab(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 stdout")
}

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&ok(args)).expect("one JSON object")
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number: {v}"))
}

fn rel(x: f64, y: f64) -> f64 {
    (x - y).abs() / y.abs().max(1e-300)
}

/// A unique scratch path under the target directory's temp dir.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("tiltlab-cli-tests");
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir.join(format!("{}-{name}", std::process::id()))
}

#[test]
fn analyze_json_matches_closed_form_at_42_deg() {
    let v = json(&["analyze", "--alpha-deg", "42", "--json"]);
    let alpha = 42f64.to_radians();
    let k: f64 = 1.5e-3 * 108.0 * 108.0; // c_f ū (N)
    let v_fb = 12.0 * 3f64.sqrt() * k.powi(3) * alpha.cos() * alpha.sin().powi(2);
    assert!(rel(num(&v, "v_fb"), v_fb) < 1e-9, "{} vs {v_fb}", v["v_fb"]);
    assert_eq!(v["hover_case"], "B");
    assert_eq!(v["full_actuation"], true);
    assert_eq!(v["route"], "exact");
    assert_eq!(v["kernel_dim"], 3);
    for key in [
        "v_f",
        "v_fb",
        "a_fbh",
        "r_i",
        "r_o",
        "v_fbh",
        "v_dome",
        "tilt_best_deg",
        "tilt_all_deg",
        "fz_max",
        "weight",
    ] {
        assert!(v[key].is_number(), "{key}");
    }
    let i = &v["inputs"];
    assert_eq!(i["n_rotors"], 6);
    assert_eq!(num(i, "alpha_deg"), 42.0);
    assert_eq!(num(i, "beta_deg"), 0.0);
    assert_eq!(num(i, "mass_kg"), 3.5);
    assert_eq!(num(i, "gravity"), 9.81);
    assert_eq!(num(i, "u_max"), 108.0 * 108.0);
    assert_eq!(num(i, "c_f"), 1.5e-3);
    assert_eq!(num(i, "c_tau"), 4.59e-5);
    assert_eq!(num(i, "arm_length_m"), 0.385);
    assert!(i["failed_rotor"].is_null());
    assert!(rel(num(&v, "weight"), 3.5 * 9.81) < 1e-15);
}

#[test]
fn analyze_json_equals_the_library() {
    let v = json(&[
        "analyze",
        "--alpha-deg",
        "34.4",
        "--beta-deg",
        "10",
        "--json",
    ]);
    assert!(v["hover_case"].is_null(), "β ≠ 0 has no Chapter 2 case");
    let p = presets::hexarotor_table_2_1_params(34.4f64.to_radians(), 10f64.to_radians())
        .expect("valid");
    let a = analyze(&p, Method::Exact).expect("ok");
    for (key, x) in [
        ("v_f", a.v_f),
        ("v_fb", a.v_fb),
        ("a_fbh", a.a_fbh),
        ("r_i", a.r_i),
        ("r_o", a.r_o),
        ("v_fbh", a.v_fbh),
        ("v_dome", a.v_dome),
        ("fz_max", a.fz_max),
    ] {
        assert_eq!(num(&v, key), x, "{key}");
    }
    assert_eq!(v["tilt_best_deg"].as_f64(), a.tilt_best_deg);
    assert_eq!(v["tilt_all_deg"].as_f64(), a.tilt_all_deg);
    assert_eq!(v["full_actuation"], a.full_actuation);
}

#[test]
fn failed_rotor_is_one_based_and_consistent_with_the_library() {
    let v = json(&[
        "analyze",
        "--alpha-deg",
        "42",
        "--failed-rotor",
        "3",
        "--json",
    ]);
    assert_eq!(num(&v, "v_fb"), 0.0);
    let p = presets::table_2_1(42f64.to_radians())
        .expect("valid")
        .with_stopped_rotor(2)
        .expect("rotor 3 exists");
    let a = analyze(&p, Method::Exact).expect("ok");
    assert_eq!(v["full_actuation"], a.full_actuation);
    assert_eq!(num(&v, "v_f"), a.v_f);
    assert_eq!(v["kernel_dim"], a.kernel_dim);
    assert_eq!(v["route"], "flat");
    assert!(v["hover_case"].is_null());
    assert_eq!(v["inputs"]["failed_rotor"], 3);
    // Tilts the library reports as infeasible are JSON null.
    assert_eq!(v["tilt_best_deg"].as_f64(), a.tilt_best_deg);
}

#[test]
fn overrides_reach_the_platform() {
    let v = json(&[
        "analyze",
        "--alpha-deg",
        "30",
        "--mass",
        "4",
        "--gravity",
        "9.80665",
        "--umax",
        "10000",
        "--json",
    ]);
    let p = tiltlab_model::Platform::builder(6)
        .cant(30f64.to_radians())
        .arm_length(0.385)
        .c_f(1.5e-3)
        .c_tau(4.59e-5)
        .u_max(10000.0)
        .mass(4.0)
        .gravity(9.80665)
        .build()
        .expect("valid");
    let a = analyze(&p, Method::Exact).expect("ok");
    assert_eq!(num(&v, "weight"), 4.0 * 9.80665);
    assert_eq!(num(&v, "v_fbh"), a.v_fbh);
    assert_eq!(num(&v["inputs"], "u_max"), 10000.0);
}

#[test]
fn analyze_table_has_units() {
    let text = ok(&["analyze", "--alpha-deg", "42"]);
    for needle in ["V_FB", "N³", "N²", "deg", "hover case", "B"] {
        assert!(text.contains(needle), "{needle} missing in\n{text}");
    }
}

fn read_csv(path: &PathBuf) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("CSV written");
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|f| f.parse::<f64>().expect("numeric field"))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn sweep_writes_grid_equal_to_evaluate() {
    let out = scratch("sweep.csv");
    let path = out.to_str().expect("UTF-8 path");
    let run = tiltlab(&[
        "sweep",
        "--alpha-deg",
        "10:70:4",
        "--beta-deg",
        "-20:20:3",
        "--metrics",
        "v_f,v_fb,tilt_all_deg",
        "--out",
        path,
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("12 cells"), "summary: {stderr}");
    let (header, rows) = read_csv(&out);
    assert_eq!(
        header,
        ["alpha_deg", "beta_deg", "v_f", "v_fb", "tilt_all_deg"]
    );
    assert_eq!(rows.len(), 12);
    // β slow, α fast.
    assert_eq!((rows[0][0], rows[0][1]), (10.0, -20.0));
    assert_eq!((rows[1][0], rows[1][1]), (30.0, -20.0));
    assert_eq!((rows[4][0], rows[4][1]), (10.0, 0.0));
    assert_eq!((rows[11][0], rows[11][1]), (70.0, 20.0));
    let metrics = [Metric::VF, Metric::VFB, Metric::TiltAllDeg];
    for k in [1, 10] {
        let (a, b) = (rows[k][0], rows[k][1]);
        let p = presets::hexarotor_table_2_1_params(a.to_radians(), b.to_radians()).expect("valid");
        let expect = evaluate(&p, Method::Exact, &metrics).expect("ok");
        for (x, y) in rows[k][2..].iter().zip(&expect) {
            assert!(x == y || (x.is_nan() && y.is_nan()), "cell {k}: {x} vs {y}");
        }
    }
    let _ = std::fs::remove_file(out);
}

#[test]
fn sweep_fast_path_matches_evaluate_and_count_one_is_start() {
    let out = scratch("fast.csv");
    let path = out.to_str().expect("UTF-8 path");
    ok(&[
        "sweep",
        "--alpha-deg",
        "0:180:7",
        "--beta-deg",
        "15:90:1",
        "--metrics",
        "v_f",
        "--out",
        path,
    ]);
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["alpha_deg", "beta_deg", "v_f"]);
    assert_eq!(rows.len(), 7);
    for row in &rows {
        assert_eq!(row[1], 15.0);
        let p = presets::hexarotor_table_2_1_params(row[0].to_radians(), 15f64.to_radians())
            .expect("valid");
        let v = evaluate(&p, Method::Exact, &[Metric::VF]).expect("ok")[0];
        assert!(rel(row[2], v) < 1e-12, "{} vs {v}", row[2]);
    }
    let _ = std::fs::remove_file(out);
}

#[test]
fn sweep_writes_nan_for_infeasible_tilts() {
    let out = scratch("nan.csv");
    let path = out.to_str().expect("UTF-8 path");
    // α = 89° cannot hover (case D): the tilt is NaN; the header names the metric.
    ok(&[
        "sweep",
        "--alpha-deg",
        "89",
        "--metrics",
        "tilt_all_deg",
        "--out",
        path,
    ]);
    let text = std::fs::read_to_string(&out).expect("CSV");
    assert_eq!(text, "alpha_deg,beta_deg,tilt_all_deg\n89,0,NaN\n");
    let _ = std::fs::remove_file(out);
}

#[test]
fn sweep_is_identical_for_one_and_two_threads() {
    let one = scratch("t1.csv");
    let two = scratch("t2.csv");
    for (t, path) in [("1", &one), ("2", &two)] {
        ok(&[
            "sweep",
            "--alpha-deg",
            "0:180:9",
            "--beta-deg",
            "-90:90:5",
            "--metrics",
            "v_f,v_fb,v_fbh,tilt_best_deg",
            "--threads",
            t,
            "--out",
            path.to_str().expect("UTF-8 path"),
        ]);
    }
    let a = std::fs::read(&one).expect("CSV 1");
    let b = std::fs::read(&two).expect("CSV 2");
    assert_eq!(a, b);
    assert_eq!(String::from_utf8_lossy(&a).lines().count(), 1 + 45);
    let _ = std::fs::remove_file(one);
    let _ = std::fs::remove_file(two);
}

/// `--method hull` V_F (certified hull volumes, triangulations reused within fixed blocks of
/// cells): the same bytes at 1 and 2 threads over several blocks, and the exact formula's values
/// to 1e−9.
#[test]
fn hull_sweep_is_identical_for_one_and_two_threads_and_matches_exact() {
    let paths = [scratch("h1.csv"), scratch("h2.csv"), scratch("hx.csv")];
    for (t, method, path) in [
        ("1", "hull", &paths[0]),
        ("2", "hull", &paths[1]),
        ("2", "exact", &paths[2]),
    ] {
        ok(&[
            "sweep",
            "--alpha-deg",
            "0:180:37",
            "--beta-deg",
            "-90:90:19",
            "--metrics",
            "v_f",
            "--method",
            method,
            "--threads",
            t,
            "--out",
            path.to_str().expect("UTF-8 path"),
        ]);
    }
    let read = |p: &std::path::PathBuf| std::fs::read_to_string(p).expect("CSV");
    let (one, two, exact) = (read(&paths[0]), read(&paths[1]), read(&paths[2]));
    assert_eq!(one, two);
    assert_eq!(one.lines().count(), 1 + 37 * 19);
    for (h, e) in one.lines().zip(exact.lines()).skip(1) {
        let v = |line: &str| line.rsplit(',').next().and_then(|x| x.parse::<f64>().ok());
        let (vh, ve) = (v(h).expect("hull value"), v(e).expect("exact value"));
        assert!((vh - ve).abs() <= 1e-9 * ve.max(64_267.0), "{h} vs {e}");
    }
    for p in paths {
        let _ = std::fs::remove_file(p);
    }
}

#[test]
fn obj_exports_a_closed_mesh() {
    let out = scratch("fb.obj");
    let path = out.to_str().expect("UTF-8 path");
    ok(&["obj", "--alpha-deg", "42", "--out", path]);
    let text = std::fs::read_to_string(&out).expect("OBJ");
    // F_B at β = 0 is a parallelepiped: 8 vertices, 6 faces.
    assert_eq!(text.lines().filter(|l| l.starts_with("v ")).count(), 8);
    assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 6);
    ok(&[
        "obj",
        "--alpha-deg",
        "42",
        "--beta-deg",
        "10",
        "--polytope",
        "unconstrained",
        "--out",
        path,
    ]);
    // At β = 0 opposite rotors are parallel (F𝒰 is a parallelepiped too); at β ≠ 0 the six
    // generators are distinct and F𝒰 has 2·C(6, 2) = 30 faces.
    let text = std::fs::read_to_string(&out).expect("OBJ");
    assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 30);
    let _ = std::fs::remove_file(out);
}

#[test]
fn bad_inputs_exit_2_with_an_error_line_and_no_panic() {
    let csv = scratch("bad.csv");
    let csv = csv.to_str().expect("UTF-8 path");
    let cases: &[&[&str]] = &[
        &["analyze", "--rotors", "2", "--alpha-deg", "10"],
        &["analyze", "--rotors", "17", "--alpha-deg", "10"],
        &["analyze", "--alpha-deg", "nan"],
        &["analyze", "--alpha-deg", "10", "--beta-deg", "inf"],
        &["analyze", "--alpha-deg", "10", "--bogus"],
        &["analyze", "--alpha-deg", "10", "--mass", "-1"],
        &["analyze", "--alpha-deg", "10", "--umax", "0"],
        &["analyze", "--alpha-deg", "10", "--failed-rotor", "7"],
        &["analyze", "--alpha-deg", "10", "--failed-rotor", "0"],
        &["sweep", "--alpha-deg", "0:10", "--out", csv],
        &["sweep", "--alpha-deg", "0:10:0", "--out", csv],
        &["sweep", "--alpha-deg", "0:nan:3", "--out", csv],
        &[
            "sweep",
            "--alpha-deg",
            "0:10:3",
            "--metrics",
            "v_f,nope",
            "--out",
            csv,
        ],
        &[
            "sweep",
            "--alpha-deg",
            "0:10:3",
            "--rotors",
            "2",
            "--out",
            csv,
        ],
        &[
            "sweep",
            "--alpha-deg",
            "0:10:3",
            "--failed-rotor",
            "7",
            "--out",
            csv,
        ],
        &[
            "sweep",
            "--alpha-deg",
            "0:10:3",
            "--threads",
            "0",
            "--out",
            csv,
        ],
        &[
            "sweep",
            "--alpha-deg",
            "0:10:3",
            "--out",
            "/nonexistent-dir/x.csv",
        ],
        &[
            "obj",
            "--alpha-deg",
            "10",
            "--out",
            "/nonexistent-dir/x.obj",
        ],
    ];
    for args in cases {
        let out = tiltlab(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.starts_with("error:"), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn help_documents_units_and_nan() {
    let text = ok(&["sweep", "--help"]);
    for needle in ["NaN", "START:END:COUNT", "(deg)", "Hz²", "kg"] {
        assert!(text.contains(needle), "{needle} missing in sweep --help");
    }
    let text = ok(&["analyze", "--help"]);
    assert!(text.contains("--failed-rotor") && text.contains("1-based"));
}

#[test]
fn per_cell_failures_abort_naming_the_cell_or_become_nan_on_request() {
    // At α = 68.5°, β = −81° the library's F_B construction currently fails hull validation
    // (a numerically degenerate vertex set). Whatever the library does there, the CLI must
    // agree with it: abort naming the cell, or write NaN with --skip-errors.
    let p = presets::hexarotor_table_2_1_params(68.5f64.to_radians(), (-81f64).to_radians())
        .expect("valid");
    let lib = evaluate(&p, Method::Exact, &[Metric::VFB]);
    let out = scratch("cellerr.csv");
    let path = out.to_str().expect("UTF-8 path");
    let args = [
        "sweep",
        "--alpha-deg",
        "68:68.5:2",
        "--beta-deg",
        "-81",
        "--metrics",
        "v_fb",
        "--out",
        path,
    ];
    let run = tiltlab(&args);
    let stderr = String::from_utf8_lossy(&run.stderr);
    match &lib {
        Err(_) => {
            assert_eq!(run.status.code(), Some(2), "{stderr}");
            assert!(stderr.starts_with("error: sweep aborted at cell 1 (α = 68.5°, β = -81°"));
            assert!(!stderr.contains("panicked"));
            assert!(!out.exists(), "no partial CSV is left behind");
        }
        Ok(v) => {
            assert!(run.status.success(), "{stderr}");
            let (_, rows) = read_csv(&out);
            assert_eq!(rows[1][2], v[0]);
        }
    }
    let mut skip = args.to_vec();
    skip.push("--skip-errors");
    ok(&skip);
    let (_, rows) = read_csv(&out);
    assert_eq!(rows.len(), 2);
    match lib {
        Err(_) => assert!(rows[1][2].is_nan()),
        Ok(v) => assert_eq!(rows[1][2], v[0]),
    }
    let _ = std::fs::remove_file(out);
}
