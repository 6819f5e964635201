//! End-to-end tests of `tiltlab lorenz` and `tiltlab collocate`.

use std::process::{Command, Output};

use serde_json::Value;

fn tiltlab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tiltlab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = tiltlab(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

fn margin(v: &Value, key: &str) -> f64 {
    v[key]["margin"]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}.margin` is not a number in {v}"))
}

#[test]
fn lorenz_adaptive_two_parameters_identifies_theta_and_certifies() {
    let v = json(&["lorenz", "adaptive", "--params", "2", "--json"]);
    assert!(num(&v, "final_error") <= 1e-7, "{v}");
    assert!(num(&v, "error_decay_rate") > 0.0, "{v}");
    let hat = v["theta_hat"].as_array().expect("theta_hat array");
    let truth = v["theta_true"].as_array().expect("theta_true array");
    assert_eq!(hat.len(), 2);
    assert_eq!(truth.len(), 2);
    for (h, t) in hat.iter().zip(truth) {
        let (h, t) = (h.as_f64().expect("number"), t.as_f64().expect("number"));
        assert!((h - t).abs() < 1e-6, "θ̂ = {h}, ϑ = {t}");
    }
    for key in [
        "pd_margin",
        "contraction_margin",
        "killing_margin",
        "integrability_margin",
        "adaptive_contraction_margin",
    ] {
        assert!(margin(&v, key) > 0.0, "`{key}` not positive in {v}");
        assert_eq!(v[key]["holds"], true, "{key}");
    }
    let checks = v["certificate"].as_array().expect("certificate array");
    assert!(checks.len() >= 6);
    for c in checks {
        assert!(c["name"].is_string() && c["at"].is_array(), "{c}");
        assert_eq!(c["holds"], true, "{c}");
    }
    assert_eq!(v["certificate_holds"], true);
    assert_eq!(v["settings"]["params"], 2);
    assert_eq!(v["settings"]["sigma_mod"], 0.0);
}

#[test]
fn lorenz_output_feedback_converges() {
    let v = json(&["lorenz", "output-feedback", "--json"]);
    assert!(num(&v, "final_error") <= 1e-7, "{v}");
    assert!(v["theta_hat"].is_null() && v["theta_true"].is_null(), "{v}");
    assert!(margin(&v, "output_integrability_margin") > 0.0, "{v}");
    assert!(margin(&v, "contraction_margin") > 0.0, "{v}");
}

#[test]
fn lorenz_sigma_modification_biases_theta() {
    let v = json(&["lorenz", "adaptive", "--sigma-mod", "0.01", "--json"]);
    let hat = v["theta_hat"][0].as_f64().expect("θ̂");
    let truth = v["theta_true"][0].as_f64().expect("ϑ");
    assert!(
        (hat - truth).abs() > 1e-3,
        "σ > 0 should bias θ̂: {hat} vs {truth}"
    );
    assert!(!v["notes"].as_array().expect("notes").is_empty());
}

#[test]
fn lorenz_text_output_is_a_table() {
    let out = tiltlab(&["lorenz", "output-feedback"]);
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).expect("UTF-8");
    assert!(s.contains("final_error") && s.contains("Killing"), "{s}");
}

#[test]
fn collocate_linear_matches_the_exact_metric() {
    let v = json(&["collocate", "linear", "--json"]);
    assert!(num(&v, "max_relative_error") < 1e-2, "{v}");
    assert!(margin(&v, "pd_margin") > 0.0, "{v}");
    assert!(margin(&v, "contraction_margin") > 0.0, "{v}");
    let used = v["points_used"].as_u64().expect("points_used");
    let steps = v["steps"].as_array().expect("steps");
    assert!(!steps.is_empty());
    for key in [
        "step",
        "points",
        "pd_margin",
        "contraction_margin",
        "max_residual",
        "solve_seconds",
    ] {
        assert!(steps[0][key].is_number(), "`{key}` in {}", steps[0]);
    }
    assert_eq!(steps.last().expect("a step")["points"].as_u64(), Some(used));
}

#[test]
fn collocate_nonlinear_respects_the_point_cap() {
    let v = json(&["collocate", "nonlinear", "--max-points", "33", "--json"]);
    let used = v["points_used"].as_u64().expect("points_used");
    assert!(used <= 33, "{v}");
    assert_eq!(v["status"], "MaxPoints");
    assert!(v["steps"].as_array().expect("steps").len() >= 2);
}

#[test]
fn bad_arguments_exit_2_with_one_error_line() {
    for args in [
        &["lorenz", "adaptive", "--params", "3"][..],
        &["lorenz", "adaptive", "--metric", "bogus"],
        &["lorenz", "output-feedback", "--params", "2"],
        &["lorenz", "adaptive", "--noise", "0.1"],
        &["lorenz", "output-feedback", "--noise", "-1"],
        &["lorenz", "adaptive", "--sigma-mod", "nan"],
        &["lorenz", "adaptive", "--run", "10"],
        &["lorenz"],
        &["collocate", "cubic"],
        &["collocate", "nonlinear", "--max-points", "0"],
        &["collocate", "nonlinear", "--max-points", "10"],
    ] {
        let out = tiltlab(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[cfg(not(feature = "sdp"))]
#[test]
fn sdp_metric_needs_the_feature() {
    let out = tiltlab(&["lorenz", "adaptive", "--metric", "sdp", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("error:") && err.contains("without the sdp feature"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[cfg(feature = "sdp")]
#[test]
fn sdp_metric_runs_the_adaptive_loop_and_certifies() {
    let v = json(&["lorenz", "adaptive", "--metric", "sdp", "--json"]);
    assert!(v["sdp"]["status"].is_string(), "{v}");
    assert!(num(&v, "final_error") <= 1e-7, "{v}");
    for key in ["pd_margin", "contraction_margin", "killing_margin"] {
        assert!(margin(&v, key) > 0.0, "`{key}` not positive in {v}");
    }
    // Output feedback: the decoupled SDP form (P̃ e₁ ∥ e₁), so u_f(y) = p̃₁₁ y is exact.
    let v = json(&["lorenz", "output-feedback", "--metric", "sdp", "--json"]);
    assert_eq!(v["sdp"]["decoupled_output_form"], true, "{v}");
    assert!(num(&v, "final_error") <= 1e-7, "{v}");
    assert!(margin(&v, "output_integrability_margin") > 0.0, "{v}");
}

/// The small default networks (2×64, 50 epochs) train in seconds (the contraction crate is
/// optimised in every profile); the loop runs with them and their certificate is reported as
/// it is (a learned potential is never exactly integrable: negative integrability margin).
#[test]
fn nn_networks_run_the_loop_and_report_their_own_certificate() {
    let v = json(&[
        "lorenz", "adaptive", "--metric", "nn", "--seed", "3", "--json",
    ]);
    assert_eq!(v["metric"], "nn");
    assert!(num(&v, "final_error") <= 1e-7, "{v}");
    let theta = v["theta_hat"][0].as_f64().expect("theta_hat");
    assert!((theta - 1.0).abs() <= 1e-6, "{v}");
    for key in [
        "pd_margin",
        "contraction_margin",
        "killing_margin",
        "closed_loop_margin",
        "output_integrability_margin",
        "thm_5_4_2_corrected_margin",
    ] {
        assert!(margin(&v, key).is_finite(), "`{key}` in {v}");
    }
    assert!(margin(&v, "integrability_margin") < 0.0, "{v}");
    assert_eq!(v["certificate"].as_array().expect("checks").len(), 9);
    assert!(v["training"]["rho"].is_number(), "{v}");
    let kappa = v["settings"]["kappa"].as_f64().expect("kappa");
    let rho = v["training"]["rho"].as_f64().expect("rho");
    assert!((kappa - 0.5 * rho).abs() <= 1e-12 * rho, "{v}");
    let notes = v["notes"].as_array().expect("notes");
    assert!(
        notes
            .iter()
            .any(|n| n.as_str().is_some_and(|s| s.contains("learned networks"))),
        "{v}"
    );
}

/// `--save-nn` then `--load-nn` reproduces the run bit for bit without training again; the
/// nn-only options are refused with other metrics.
#[test]
fn nn_networks_save_and_load() {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("nets.json");
    let file_s = file.to_str().expect("utf-8 path");
    let a = json(&[
        "lorenz",
        "output-feedback",
        "--metric",
        "nn",
        "--nn-epochs",
        "5",
        "--save-nn",
        file_s,
        "--json",
    ]);
    let b = json(&[
        "lorenz",
        "output-feedback",
        "--metric",
        "nn",
        "--load-nn",
        file_s,
        "--json",
    ]);
    assert_eq!(a["final_error"], b["final_error"], "{a} vs {b}");
    assert_eq!(a["settings"]["kappa"], b["settings"]["kappa"]);
    assert!(b["training"]["loaded_from"].is_string(), "{b}");
    for bad in [
        vec!["lorenz", "adaptive", "--nn-epochs", "5"],
        vec!["lorenz", "adaptive", "--metric", "nn", "--nn-epochs", "0"],
        vec![
            "lorenz",
            "adaptive",
            "--metric",
            "nn",
            "--load-nn",
            "/nonexistent/x.json",
        ],
    ] {
        let out = tiltlab(&bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
    }
}
