//! Command-line definitions (clap derive) and value parsers.
//!
//! Every numeric option is checked by its parser (finite numbers, well-formed ranges, positive
//! counts), so malformed input is a clap usage error (exit code 2) before any work starts.

use std::path::PathBuf;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};
use tiltlab_model::Preset;
use tiltlab_polytope::{Method, Metric};
use tiltlab_scenario::ControllerKind;

/// Force-polytope analysis of star-shaped tilted multirotors (cant α, dihedral β).
///
/// Units: angles in degrees on the command line, forces in N, areas in N², volumes in N³,
/// inputs (squared rotor spin rates) in Hz², mass in kg, gravity in m/s², lengths in m.
#[derive(Debug, Parser)]
#[command(name = "tiltlab", version, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Analyze one platform: V_F, V_FB, hover section, extra-hovering volume, dome, max tilt.
    ///
    /// Example: `tiltlab analyze --alpha-deg 42 --json`
    Analyze(AnalyzeArgs),
    /// Sweep an (α, β) grid in parallel and write the chosen metrics to a CSV file.
    ///
    /// One row per cell, in grid order (β slow, α fast), columns `alpha_deg,beta_deg,<metrics>`.
    /// Metrics that are undefined at a cell (an infeasible hover tilt) are written as `NaN`, so
    /// numeric readers parse every field.
    ///
    /// Example: `tiltlab sweep --alpha-deg 0:180:361 --beta-deg=-90:90:361 --metrics v_f --out vf.csv`
    Sweep(SweepArgs),
    /// Export the mesh of the zero-moment polytope F_B or of the unconstrained polytope F𝒰 as
    /// Wavefront OBJ (vertex coordinates in N, one polygon per facet).
    ///
    /// Example: `tiltlab obj --alpha-deg 42 --polytope zero-moment --out fb.obj`
    Obj(ObjArgs),
    /// Run a closed-loop Monte-Carlo campaign from a TOML scenario file (thesis Ch. 4).
    ///
    /// Writes to `--out` (default `sim-out/<scenario name>`): `summary.json` (the aggregate),
    /// `runs.csv` (one row per run, floats in shortest round-trip form so shards can be merged),
    /// `trace.csv` (the time series of the shard's first run) and `campaign.json` (what was run:
    /// scenario, controller, seed, runs, shard). With `--json` the summary is also printed.
    ///
    /// Example: `tiltlab simulate scenarios/ch4-b.toml --controller fc --runs 50 --json`
    Simulate(SimulateArgs),
    /// Merge the `--out` directories of `tiltlab simulate --shard i/N` runs into one campaign
    /// result (the same `runs.csv` and `summary.json` as one unsharded run).
    ///
    /// Example: `tiltlab merge out/s0 out/s1 out/s2 --out out/all --json`
    Merge(MergeArgs),
    /// Run a Lorenz closed loop of thesis Ch. 5 (adaptive (5.20) or output feedback (5.37))
    /// and certify its contraction metric on the certificate box.
    ///
    /// Prints the final error ‖x − z‖, the fitted exponential decay rate, θ̂ and ϑ (adaptive
    /// only) and the certificate margins (signed: positive means the condition holds).
    /// `--sigma-mod` defaults to 0 (exact identification); the thesis's σ-modification 0.01
    /// leaks θ̂ towards 0 and biases it.
    ///
    /// Example: `tiltlab lorenz adaptive --params 2 --json`
    Lorenz(LorenzArgs),
    /// Run the meshless Wendland-RBF collocation of a discrete-time contraction metric
    /// (thesis App. B): the linear example against its exact Stein metric, or the adaptive
    /// refinement of Fig B.1 on the nonlinear map.
    ///
    /// Example: `tiltlab collocate nonlinear --max-points 60 --json`
    Collocate(CollocateArgs),
}

/// Which Lorenz closed loop `tiltlab lorenz` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LorenzLoop {
    /// Adaptive synchronisation (5.20) with a matched parametric uncertainty.
    Adaptive,
    /// Output feedback (5.37), y = x₁.
    OutputFeedback,
}

impl LorenzLoop {
    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            LorenzLoop::Adaptive => "adaptive",
            LorenzLoop::OutputFeedback => "output-feedback",
        }
    }
}

/// Which contraction metric `tiltlab lorenz` certifies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LorenzMetricArg {
    /// The analytic Killing metric P = DΦᵀ P̃ DΦ (thesis choice P̃ = diag(1, 0.02, 0.02)).
    Analytic,
    /// A small neural metric (2×64 tanh, 50 epochs) trained here, seeded by `--seed`.
    Nn,
    /// The convex route: a metric P = DΦᵀ P̃ DΦ with P̃ from an SDP (min cond(P̃) at the
    /// experiment's ρ, λ); needs tiltlab-cli's cargo feature `sdp` (system OpenBLAS).
    Sdp,
}

impl LorenzMetricArg {
    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            LorenzMetricArg::Analytic => "analytic",
            LorenzMetricArg::Nn => "nn",
            LorenzMetricArg::Sdp => "sdp",
        }
    }
}

/// Arguments of `tiltlab lorenz`.
#[derive(Debug, Args)]
pub struct LorenzArgs {
    /// The closed loop.
    #[arg(value_enum)]
    pub r#loop: LorenzLoop,
    /// The contraction metric and controller: the analytic metric, the SDP metric (feature
    /// `sdp`), or `nn` — the learned networks of §5.4.4 (metric 𝒫 on (5.52)–(5.53), then
    /// u_f(x) and u_f(y) on (5.54)), trained here (or loaded with `--load-nn`); the loop runs
    /// with them at κ = ρ/2 of the learned ρ.
    #[arg(long, value_enum, default_value_t = LorenzMetricArg::Analytic)]
    pub metric: LorenzMetricArg,
    /// With `--metric nn`: train the thesis's 4×1024 networks for 500 epochs (hours) instead
    /// of the default 2×64, 50 epochs.
    #[arg(long)]
    pub nn_thesis_size: bool,
    /// With `--metric nn`: epochs of each network (overrides the size's default).
    #[arg(long, value_name = "N")]
    pub nn_epochs: Option<usize>,
    /// With `--metric nn`: write the trained networks to this JSON file
    /// (`LearnedLorenz::to_json`).
    #[arg(long, value_name = "FILE")]
    pub save_nn: Option<std::path::PathBuf>,
    /// With `--metric nn`: load the networks from this JSON file instead of training.
    #[arg(long, value_name = "FILE")]
    pub load_nn: Option<std::path::PathBuf>,
    /// Number of estimated parameters of the adaptive loop: 1 (φᵀ = [−x₂], ϑ = 1) or 2
    /// (φᵀ = [−x₂, x₂ − x₁], ϑ = (1, 0.5)); adaptive only (default 1).
    #[arg(long, value_name = "D", value_parser = clap::value_parser!(u8).range(1..=2))]
    pub params: Option<u8>,
    /// Output and input noise standard deviation σ_y = σ_u; > 0 runs the noisy fixed-step
    /// output-feedback experiment (§5.4.5.2, seeded by `--seed`); output feedback only.
    #[arg(long, value_name = "S", default_value_t = 0.0, value_parser = finite_f64)]
    pub noise: f64,
    /// σ-modification of the adaptation law (5.20b), ≥ 0; adaptive only. The default 0 gives
    /// exact convergence θ̂ → ϑ; the thesis's 0.01 biases θ̂ towards 0.
    #[arg(long, value_name = "SIGMA", default_value_t = 0.0, value_parser = finite_f64)]
    pub sigma_mod: f64,
    /// Seed of the noise (default: the experiment's, 5) and of the networks' training
    /// (default 3).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Index of the plant initial state x₀ (0..=9, the ten runs of Fig. 5.7).
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub run: usize,
    /// Certificate grid points per axis of the box [−25, 25] × [−35, 35] × [−5, 55] (≥ 2).
    #[arg(long, value_name = "N", default_value_t = 21)]
    pub grid: usize,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Which discrete-time map `tiltlab collocate` runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CollocateMap {
    /// The linear 2-D example x ↦ A x, A = [[0.6, 0.4], [−0.1, 0.5]]; compared with the exact
    /// (Stein) metric.
    Linear,
    /// The nonlinear map of Fig B.1, f(x) = (0.5 x₁ + 0.2 sin x₂, 0.4 x₂ + 0.1 x₁²), with the
    /// Fig B.1 refinement.
    Nonlinear,
}

impl CollocateMap {
    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            CollocateMap::Linear => "linear",
            CollocateMap::Nonlinear => "nonlinear",
        }
    }
}

/// Arguments of `tiltlab collocate`.
#[derive(Debug, Args)]
pub struct CollocateArgs {
    /// The map.
    #[arg(value_enum)]
    pub map: CollocateMap,
    /// Cap on the collocation points of the refinement (at least the initial grid's: 49 for
    /// `linear`, 25 for `nonlinear`; default: no cap beyond the refinement's own).
    #[arg(long, value_name = "N", value_parser = positive_usize)]
    pub max_points: Option<usize>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `tiltlab simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The scenario file (TOML; see `scenarios/`).
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// Controller (default: the scenario's).
    #[arg(long, value_name = "CONTROLLER", value_parser = controller_parser())]
    pub controller: Option<ControllerKind>,
    /// Number of runs (default: the scenario's).
    #[arg(long, value_name = "N", value_parser = positive_u64)]
    pub runs: Option<u64>,
    /// Campaign seed (default: the scenario's).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "T", value_parser = positive_usize)]
    pub threads: Option<usize>,
    /// Run only the runs k with k mod N = i (0-based `i/N`); merge with `tiltlab merge`.
    #[arg(long, value_name = "i/N", value_parser = parse_shard)]
    pub shard: Option<tiltlab_sim::montecarlo::Shard>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `tiltlab merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard output directories (each with `runs.csv` and `campaign.json`).
    #[arg(value_name = "DIR", required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory of the merged campaign.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Parses a positive integer.
///
/// # Errors
/// Not a number, or zero.
pub fn positive_u64(s: &str) -> Result<u64, String> {
    let v: u64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a positive integer"))?;
    if v == 0 {
        Err("must be at least 1".to_string())
    } else {
        Ok(v)
    }
}

/// Parses `i/N`.
///
/// # Errors
/// Not of the form `i/N` with `0 <= i < N`.
pub fn parse_shard(s: &str) -> Result<tiltlab_sim::montecarlo::Shard, String> {
    s.parse().map_err(|e: tiltlab_sim::SimError| e.to_string())
}

/// The parser of `--controller`: one of [`ControllerKind::all`], with its description as help.
fn controller_parser() -> impl TypedValueParser<Value = ControllerKind> {
    PossibleValuesParser::new(
        ControllerKind::all()
            .iter()
            .map(|k| PossibleValue::new(k.name()).help(k.description())),
    )
    .try_map(|s| s.parse::<ControllerKind>())
}

/// The parser of `--preset`: one of [`Preset::all`], with its description as help.
fn preset_parser() -> impl TypedValueParser<Value = Preset> {
    PossibleValuesParser::new(
        Preset::all()
            .iter()
            .map(|p| PossibleValue::new(p.name()).help(p.description())),
    )
    .try_map(|s| s.parse::<Preset>())
}

/// How F_B (and F𝒰 where needed) is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Exact H-representation where it exists (hull otherwise); V_F by the zonotope formula.
    Exact,
    /// Always the validated convex hull of the vertex images.
    Hull,
}

impl MethodArg {
    /// The library method.
    pub fn method(self) -> Method {
        match self {
            MethodArg::Exact => Method::Exact,
            MethodArg::Hull => Method::Hull,
        }
    }
    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            MethodArg::Exact => "exact",
            MethodArg::Hull => "hull",
        }
    }
}

/// Platform options shared by every subcommand.
#[derive(Debug, Clone, Args)]
#[command(next_help_heading = "Platform")]
pub struct PlatformArgs {
    /// Number of rotors n (3..=16) (default: the preset's, 6 for `table-2-1`).
    #[arg(long, value_name = "N")]
    pub rotors: Option<usize>,
    /// Reference platform supplying the constants below.
    #[arg(long, value_name = "PRESET", default_value_t = Preset::Table21,
          value_parser = preset_parser())]
    pub preset: Preset,
    /// Total mass m (kg), > 0 (default: the preset's).
    #[arg(long, value_name = "KG", allow_negative_numbers = true,
          value_parser = finite_f64)]
    pub mass: Option<f64>,
    /// Gravity g (m/s²), > 0 (default: the preset's).
    #[arg(long, value_name = "G", allow_negative_numbers = true,
          value_parser = finite_f64)]
    pub gravity: Option<f64>,
    /// Input bound ū = ω_max² (Hz²), > 0 (default: the preset's, 108² = 11664).
    #[arg(long, value_name = "U", allow_negative_numbers = true,
          value_parser = finite_f64)]
    pub umax: Option<f64>,
    /// Arm length ℓ (m), > 0 (default: the preset's).
    #[arg(long, value_name = "M", allow_negative_numbers = true,
          value_parser = finite_f64)]
    pub arm_length: Option<f64>,
    /// Thrust coefficient c_f (N/Hz²), > 0 (default: the preset's).
    #[arg(long, value_name = "CF", allow_negative_numbers = true,
          value_parser = finite_f64)]
    pub cf: Option<f64>,
    /// Drag-moment coefficient c_τ (N·m/Hz²), ≥ 0 (default: the preset's).
    #[arg(long, value_name = "CTAU", allow_negative_numbers = true,
          value_parser = finite_f64)]
    pub ctau: Option<f64>,
    /// Stop rotor I (1-based, 1..=n as in the thesis) to analyze a rotor failure.
    #[arg(long, value_name = "I")]
    pub failed_rotor: Option<usize>,
}

/// A single cant/dihedral pair.
#[derive(Debug, Clone, Args)]
pub struct AngleArgs {
    /// Cant angle α (deg).
    #[arg(long, value_name = "A", allow_hyphen_values = true, value_parser = finite_f64)]
    pub alpha_deg: f64,
    /// Dihedral angle β (deg).
    #[arg(long, value_name = "B", default_value_t = 0.0, allow_hyphen_values = true,
          value_parser = finite_f64)]
    pub beta_deg: f64,
}

/// Options of `tiltlab analyze`.
#[derive(Debug, Clone, Args)]
pub struct AnalyzeArgs {
    /// The angles.
    #[command(flatten)]
    pub angles: AngleArgs,
    /// Construction of F_B and F𝒰.
    #[arg(long, value_enum, default_value_t = MethodArg::Exact)]
    pub method: MethodArg,
    /// Print one JSON object (SI units; infeasible tilts and undefined values as null) instead
    /// of a table.
    #[arg(long)]
    pub json: bool,
    /// The platform.
    #[command(flatten)]
    pub platform: PlatformArgs,
}

/// Options of `tiltlab sweep`.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// Cant angles α (deg) as START:END:COUNT (inclusive, COUNT ≥ 1; COUNT = 1 gives START)
    /// or a single value; the fast grid index.
    #[arg(long, value_name = "START:END:COUNT", allow_hyphen_values = true,
          value_parser = parse_range)]
    pub alpha_deg: DegRange,
    /// Dihedral angles β (deg) as START:END:COUNT or a single value; the slow grid index
    /// (negative starts work: `--beta-deg -90:90:361`).
    #[arg(long, value_name = "START:END:COUNT", default_value = "0", allow_hyphen_values = true,
          value_parser = parse_range)]
    pub beta_deg: DegRange,
    /// Comma-separated metrics, one CSV column each, in the given order: v_f, v_fb, v_fbh,
    /// v_dome (N³); a_fbh (N²); r_i, r_o, fz_max, hover_margin (N); tilt_best_deg, tilt_all_deg
    /// (deg, NaN where the hover tilt is infeasible).
    #[arg(long, value_name = "LIST", value_delimiter = ',',
          default_values_t = [Metric::VF, Metric::VFB])]
    pub metrics: Vec<Metric>,
    /// Construction of F_B and F𝒰.
    #[arg(long, value_enum, default_value_t = MethodArg::Exact)]
    pub method: MethodArg,
    /// Write `NaN` for cells whose polytope construction fails (reported on stderr) instead of
    /// aborting at the first such cell.
    #[arg(long)]
    pub skip_errors: bool,
    /// Worker threads (default: rayon's, one per core).
    #[arg(long, value_name = "T", value_parser = positive_usize)]
    pub threads: Option<usize>,
    /// Output CSV file (`-` for stdout). Infeasible values are written as `NaN`.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// The platform.
    #[command(flatten)]
    pub platform: PlatformArgs,
}

/// Which polytope `tiltlab obj` exports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PolytopeKind {
    /// The zero-moment polytope F_B = F(𝒰 ∩ ker M) (N).
    ZeroMoment,
    /// The unconstrained force polytope F𝒰 (N).
    Unconstrained,
}

/// Options of `tiltlab obj`.
#[derive(Debug, Clone, Args)]
pub struct ObjArgs {
    /// The angles.
    #[command(flatten)]
    pub angles: AngleArgs,
    /// Which polytope to export.
    #[arg(long, value_enum, default_value_t = PolytopeKind::ZeroMoment)]
    pub polytope: PolytopeKind,
    /// Construction of the polytope.
    #[arg(long, value_enum, default_value_t = MethodArg::Exact)]
    pub method: MethodArg,
    /// Output OBJ file (`-` for stdout).
    #[arg(long, value_name = "FILE.obj")]
    pub out: PathBuf,
    /// The platform.
    #[command(flatten)]
    pub platform: PlatformArgs,
}

/// An inclusive, evenly spaced range of angles in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DegRange {
    /// First value (deg).
    pub start: f64,
    /// Last value (deg), reached when `count ≥ 2`.
    pub end: f64,
    /// Number of values, ≥ 1.
    pub count: usize,
}

impl DegRange {
    /// The values, in degrees (as `tiltlab_polytope::sweep::Grid::linspace`).
    pub fn values(&self) -> Vec<f64> {
        tiltlab_polytope::sweep::Grid::linspace(self.start, self.end, self.count)
    }
}

/// Parses a finite `f64` (rejects `nan`, `inf`).
pub fn finite_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{s}` is not a finite number"))
    }
}

/// Parses an integer ≥ 1.
pub fn positive_usize(s: &str) -> Result<usize, String> {
    let v: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a positive integer"))?;
    if v == 0 {
        Err("must be at least 1".to_string())
    } else {
        Ok(v)
    }
}

/// Parses `START:END:COUNT` (inclusive, COUNT ≥ 1) or a single value `X` (= `X:X:1`).
pub fn parse_range(s: &str) -> Result<DegRange, String> {
    let parts: Vec<&str> = s.split(':').collect();
    match parts.as_slice() {
        [x] => {
            let v = finite_f64(x)?;
            Ok(DegRange {
                start: v,
                end: v,
                count: 1,
            })
        }
        [a, b, c] => {
            let start = finite_f64(a)?;
            let end = finite_f64(b)?;
            let count: usize = c.trim().parse().map_err(|_| {
                format!(
                    "COUNT `{c}` in `{s}` is not a non-negative integer (expected START:END:COUNT)"
                )
            })?;
            if count == 0 {
                return Err(format!("COUNT in `{s}` must be at least 1"));
            }
            Ok(DegRange { start, end, count })
        }
        _ => Err(format!(
            "`{s}` is not a range: expected START:END:COUNT (e.g. 0:90:91) or a single value"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_and_reject() {
        assert_eq!(
            parse_range("0:90:91"),
            Ok(DegRange {
                start: 0.0,
                end: 90.0,
                count: 91
            })
        );
        assert_eq!(
            parse_range("-5").map(|r| r.values()),
            Ok(vec![-5.0]),
            "single value"
        );
        assert_eq!(parse_range("3:9:1").map(|r| r.values()), Ok(vec![3.0]));
        for bad in [
            "1:2", "0:10:0", "nan:1:2", "0:inf:3", "a:b:c", "0:1:2:3", "", "0:1:-1",
        ] {
            assert!(parse_range(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn numbers_must_be_finite() {
        assert_eq!(finite_f64("42"), Ok(42.0));
        assert!(finite_f64("nan").is_err());
        assert!(finite_f64("-inf").is_err());
        assert!(positive_usize("0").is_err());
        assert_eq!(positive_usize("2"), Ok(2));
    }

    #[test]
    fn cli_is_well_formed() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
