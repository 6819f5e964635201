//! `tiltlab analyze`: every Part I metric of one platform, as JSON or as a table.

use std::io::Write;

use anyhow::{Context, Result};
use serde::Serialize;
use tiltlab_polytope::closed_form::HoverCase;
use tiltlab_polytope::{Analysis, BuildRoute, analyze};

use crate::cli::AnalyzeArgs;
use crate::params::{Inputs, Resolved};

/// The `analyze --json` object (SI units: N, N², N³; angles in degrees where named `_deg`).
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Volume of the unconstrained force polytope F𝒰 (N³).
    pub v_f: f64,
    /// Volume of the zero-moment polytope F_B (N³).
    pub v_fb: f64,
    /// Area of the hover section F_B ∩ {f_z = mg} (N²).
    pub a_fbh: f64,
    /// Inner radius of the hover section (N).
    pub r_i: f64,
    /// Outer radius of the hover section (N).
    pub r_o: f64,
    /// Extra-hovering volume {f ∈ F_B : f_z ≥ mg} (N³).
    pub v_fbh: f64,
    /// Volume of F_B outside the ball ‖f‖ < mg (N³).
    pub v_dome: f64,
    /// Maximum hover tilt, best azimuth (deg), null if infeasible.
    pub tilt_best_deg: Option<f64>,
    /// Maximum hover tilt in every azimuth (deg), null if upright hover is infeasible.
    pub tilt_all_deg: Option<f64>,
    /// Chapter 2 case A–D, null unless a uniform β = 0 hexarotor with 0 ≤ α < 90°.
    pub hover_case: Option<&'static str>,
    /// rk [F; M] = 6.
    pub full_actuation: bool,
    /// max f_z over F_B (N).
    pub fz_max: f64,
    /// Weight mg (N).
    pub weight: f64,
    /// fz_max − mg (N): ≥ 0 iff upright hover is feasible.
    pub hover_margin: f64,
    /// Dimension of ker M over the running rotors.
    pub kernel_dim: usize,
    /// How F_B was built: "exact", "hull" or "flat".
    pub route: &'static str,
    /// rk F.
    pub force_rank: usize,
    /// rk M.
    pub moment_rank: usize,
    /// The resolved parameters.
    pub inputs: Inputs,
}

/// Name of a hover case.
pub fn case_name(c: HoverCase) -> &'static str {
    match c {
        HoverCase::A => "A",
        HoverCase::B => "B",
        HoverCase::C => "C",
        HoverCase::D => "D",
    }
}

/// Name of a build route.
pub fn route_name(r: &BuildRoute) -> &'static str {
    match r {
        BuildRoute::Exact => "exact",
        BuildRoute::Hull(_) => "hull",
        BuildRoute::Flat => "flat",
    }
}

/// Finite values as-is, NaN/∞ as `None` (JSON null).
fn finite(x: Option<f64>) -> Option<f64> {
    x.filter(|v| v.is_finite())
}

/// Runs the subcommand, writing to `out`.
///
/// # Errors
/// Invalid parameters, a polytope construction failure, or an IO error.
pub fn run(args: &AnalyzeArgs, out: &mut dyn Write) -> Result<()> {
    let params = Resolved::from_args(&args.platform);
    let (a_deg, b_deg) = (args.angles.alpha_deg, args.angles.beta_deg);
    let platform = params.platform(a_deg.to_radians(), b_deg.to_radians())?;
    let a: Analysis = analyze(&platform, args.method.method())
        .with_context(|| format!("analysis failed at α = {a_deg}°, β = {b_deg}°"))?;
    let report = Report {
        v_f: a.v_f,
        v_fb: a.v_fb,
        a_fbh: a.a_fbh,
        r_i: a.r_i,
        r_o: a.r_o,
        v_fbh: a.v_fbh,
        v_dome: a.v_dome,
        tilt_best_deg: finite(a.tilt_best_deg),
        tilt_all_deg: finite(a.tilt_all_deg),
        hover_case: a.hover_case.map(case_name),
        full_actuation: a.full_actuation,
        fz_max: a.fz_max,
        weight: a.weight,
        hover_margin: a.fz_max - a.weight,
        kernel_dim: a.kernel_dim,
        route: route_name(&a.route),
        force_rank: platform.force_rank(),
        moment_rank: platform.moment_rank(),
        inputs: params.echo(a_deg, b_deg, args.method.name()),
    };
    if args.json {
        let s = serde_json::to_string_pretty(&report).context("cannot serialize the report")?;
        writeln!(out, "{s}")?;
    } else {
        write_table(&report, out)?;
    }
    Ok(())
}

/// Formats a number with about 6 significant digits (fixed point for moderate magnitudes).
pub fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return "—".to_string();
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let mag = x.abs().log10().floor();
    if (-3.0..6.0).contains(&mag) {
        let decimals = (5.0 - mag).max(0.0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.5e}")
    }
}

fn opt_num(x: Option<f64>) -> String {
    x.map_or_else(|| "infeasible".to_string(), fmt_num)
}

/// Writes the human-readable table.
fn write_table(r: &Report, out: &mut dyn Write) -> std::io::Result<()> {
    let i = &r.inputs;
    let failed = i
        .failed_rotor
        .map_or_else(String::new, |k| format!(", rotor {k} stopped"));
    writeln!(
        out,
        "{}-rotor star platform (preset {}), α = {}°, β = {}°, method {}{failed}",
        i.n_rotors, i.preset, i.alpha_deg, i.beta_deg, i.method
    )?;
    writeln!(
        out,
        "m = {} kg, g = {} m/s², ū = {} Hz², c_f = {} N/Hz², c_τ = {} N·m/Hz², ℓ = {} m",
        i.mass_kg, i.gravity, i.u_max, i.c_f, i.c_tau, i.arm_length_m
    )?;
    writeln!(out)?;
    let yes_no = |b: bool| if b { "yes" } else { "no" }.to_string();
    let rows: Vec<(&str, String, &str, &str)> = vec![
        (
            "V_F",
            fmt_num(r.v_f),
            "N³",
            "volume of the unconstrained polytope F𝒰",
        ),
        (
            "V_FB",
            fmt_num(r.v_fb),
            "N³",
            "volume of the zero-moment polytope F_B",
        ),
        (
            "A_FBh",
            fmt_num(r.a_fbh),
            "N²",
            "area of the hover section f_z = mg",
        ),
        (
            "r_i",
            fmt_num(r.r_i),
            "N",
            "inner radius of the hover section",
        ),
        (
            "r_o",
            fmt_num(r.r_o),
            "N",
            "outer radius of the hover section",
        ),
        (
            "V_FBh",
            fmt_num(r.v_fbh),
            "N³",
            "extra-hovering volume (f_z ≥ mg)",
        ),
        (
            "V_dome",
            fmt_num(r.v_dome),
            "N³",
            "volume of F_B outside ‖f‖ < mg",
        ),
        (
            "tilt_best",
            opt_num(r.tilt_best_deg),
            "deg",
            "max hover tilt, best azimuth",
        ),
        (
            "tilt_all",
            opt_num(r.tilt_all_deg),
            "deg",
            "max hover tilt, every azimuth",
        ),
        (
            "f_z,max",
            fmt_num(r.fz_max),
            "N",
            "max vertical force in F_B",
        ),
        ("mg", fmt_num(r.weight), "N", "weight"),
        (
            "margin",
            fmt_num(r.hover_margin),
            "N",
            "f_z,max − mg (≥ 0: can hover)",
        ),
        (
            "hover case",
            r.hover_case.unwrap_or("—").to_string(),
            "",
            "Chapter 2 case A–D (uniform β = 0 hexarotor only)",
        ),
        ("full act.", yes_no(r.full_actuation), "", "rk [F; M] = 6"),
        (
            "ranks",
            format!("{}, {}", r.force_rank, r.moment_rank),
            "",
            "rk F, rk M",
        ),
        (
            "dim ker M",
            r.kernel_dim.to_string(),
            "",
            "over running rotors",
        ),
        ("route", r.route.to_string(), "", "how F_B was built"),
    ];
    let w0 = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let w1 = rows.iter().map(|r| r.1.chars().count()).max().unwrap_or(0);
    let w2 = rows.iter().map(|r| r.2.chars().count()).max().unwrap_or(0);
    for (name, value, unit, meaning) in &rows {
        writeln!(out, "  {name:<w0$}  {value:>w1$} {unit:<w2$}  {meaning}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::fmt_num;

    #[test]
    fn numbers_format_readably() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(34.335), "34.335");
        assert_eq!(fmt_num(123456.7), "123457");
        assert_eq!(fmt_num(1.0e7), "1.00000e7");
        assert_eq!(fmt_num(f64::NAN), "—");
    }
}
