//! # tiltlab-scenario
//!
//! Closed-loop campaigns of thesis Ch. 4 as data: a TOML scenario file (schema in [`schema`])
//! names the platform (preset + overrides), the controller and its gains, the reference
//! trajectory, the sensors (rate, delay, noise), the saturation, the wind, the number of runs,
//! the seed and the duration. [`Scenario::from_toml`] parses and validates it (a malformed file
//! is a [`ScenarioError::Parse`] with file, line and column); [`Scenario::run_one`] runs one
//! seeded closed loop of [`tiltlab_sim::closed_loop`]; [`Scenario::campaign`] runs a shard of the
//! Monte-Carlo campaign in parallel, deterministically ([`tiltlab_sim::montecarlo`]).
//!
//! This crate does no IO: the caller reads the file and writes the outputs ([`records`] gives
//! their text forms).
//!
//! ```
//! # fn main() -> Result<(), tiltlab_scenario::ScenarioError> {
//! use tiltlab_scenario::Scenario;
//!
//! let text = r#"
//!     name = "hover-test"
//!     duration_s = 2.0
//!     [controller]
//!     kind = "hc"
//!     [trajectory]
//!     kind = "hover"
//!     position_m = [0.0, 0.0, 1.0]
//!     [plant]
//!     ground_contact = false
//! "#;
//! let mut sc = Scenario::from_toml(text, "hover.toml")?;
//! sc.loop_config.initial.p.z = 1.0;
//! let out = sc.run_one(0, false)?;
//! assert!(out.divergence.is_none());
//! assert!(out.indexes.e_p_mean_m < 0.01);
//!
//! let bad = Scenario::from_toml("name = \"x\"\nduration_s = \"long\"\n", "bad.toml");
//! let msg = bad.expect_err("a string is not a duration").to_string();
//! assert!(msg.starts_with("bad.toml:2:"), "{msg}");
//! # Ok(()) }
//! ```

pub mod error;
pub mod records;
pub mod schema;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use tiltlab_control::trajectory::{PoseReference, PositionSignal, ScalarSignal};
use tiltlab_control::{ControlError, ControllerChoice, Reference};
use tiltlab_model::Platform;
use tiltlab_sim::Controller;
use tiltlab_sim::closed_loop::{
    self, Envelope, LoopConfig, NoiseVariances, RunOutcome, SensorConfig,
};
use tiltlab_sim::montecarlo::{self, RunRecord, Shard};
use tiltlab_sim::wind::{DragLaw, GustConfig, WindConfig};

pub use error::ScenarioError;
pub use schema::ScenarioFile;
pub use tiltlab_control::ControllerKind;

/// The controller of one run of a scenario: any of [`ControllerKind`]'s, on the scenario's
/// reference.
pub type AnyController = tiltlab_control::AnyController<PoseReference>;

/// A parsed and validated scenario. Fields are public so a program can adjust a scenario
/// after loading it (the CLI's `--runs`, `--seed`, `--controller` do exactly that).
#[derive(Debug, Clone)]
pub struct Scenario {
    /// File name given to [`Scenario::from_toml`] (for messages).
    pub file: String,
    /// The file's contents as parsed.
    pub spec: ScenarioFile,
    /// The platform.
    pub platform: Platform,
    /// The reference trajectory.
    pub reference: PoseReference,
    /// Which controller runs (`controller.kind`) and every controller's settings.
    pub controller: ControllerChoice,
    /// The loop.
    pub loop_config: LoopConfig,
    /// Number of runs.
    pub runs: u64,
    /// Campaign seed.
    pub seed: u64,
}

fn parse_error(file: &str, text: &str, e: &toml::de::Error) -> ScenarioError {
    let (line, column) = e
        .span()
        .map_or((1, 1), |span| error::line_column(text, span.start));
    ScenarioError::Parse {
        file: file.to_string(),
        line,
        column,
        message: e.message().trim().to_string(),
    }
}

impl Scenario {
    /// Parses and validates a scenario file's text. `file` is only used in messages.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] (file:line:column) for malformed TOML, unknown keys and values of
    /// the wrong type; [`ScenarioError::Invalid`] (naming the field) for values the model, the
    /// controller or the loop refuse.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let spec: ScenarioFile = toml::from_str(text).map_err(|e| parse_error(file, text, &e))?;
        Self::from_spec(spec, file)
    }

    /// Builds a scenario from an already parsed file.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn from_spec(spec: ScenarioFile, file: &str) -> Result<Self, ScenarioError> {
        let invalid = |field: &str, message: String| ScenarioError::Invalid {
            file: file.to_string(),
            field: field.to_string(),
            message,
        };
        if !(spec.duration_s.is_finite() && spec.duration_s > 0.0) {
            return Err(invalid("duration_s", "must be finite and > 0".into()));
        }
        if spec.runs == 0 {
            return Err(invalid("runs", "must be >= 1".into()));
        }
        let platform = build_platform(&spec.platform).map_err(|m| invalid("platform", m))?;
        let reference =
            build_reference(&spec.trajectory).map_err(|e| invalid("trajectory", e.to_string()))?;
        let loop_config = build_loop(&spec).map_err(|(f, m)| invalid(&f, m))?;
        let sc = Scenario {
            file: file.to_string(),
            platform,
            reference,
            controller: spec.controller.clone(),
            loop_config,
            runs: spec.runs,
            seed: spec.seed,
            spec,
        };
        // Build every controller once so that bad gains fail here, not in run 0.
        sc.controller
            .validate(&sc.platform, &sc.reference)
            .map_err(|(field, e)| invalid(&field, e.to_string()))?;
        Ok(sc)
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// A fresh controller of the selected kind (its internal state at the start of a run).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] if the controller refuses the platform or gains.
    pub fn new_controller(&self) -> Result<AnyController, ScenarioError> {
        let invalid = |e: ControlError| ScenarioError::Invalid {
            file: self.file.clone(),
            field: "controller".into(),
            message: e.to_string(),
        };
        self.controller
            .build(&self.platform, self.reference.clone())
            .map_err(invalid)
    }

    /// Runs run `k` of the campaign (streams of `(seed, k)`); `record` keeps a time series at
    /// every controller sample.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] if the loop refuses its configuration.
    pub fn run_one(&self, k: u64, record: bool) -> Result<RunOutcome, ScenarioError> {
        let mut controller = self.new_controller()?;
        self.run_one_with(&mut controller, k, record)
    }

    /// Runs run `k` of the campaign with `controller` instead of the scenario's (any
    /// [`Controller`], e.g. one that is not a [`ControllerKind`]); otherwise as
    /// [`Scenario::run_one`].
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] if the loop refuses its configuration or the controller.
    pub fn run_one_with<C: Controller + ?Sized>(
        &self,
        controller: &mut C,
        k: u64,
        record: bool,
    ) -> Result<RunOutcome, ScenarioError> {
        let mut cfg = self.loop_config.clone();
        cfg.record_every = usize::from(record);
        let reference = &self.reference;
        closed_loop::run(
            &self.platform,
            controller,
            |t| {
                let s = reference.sample(t);
                (s.p, s.q)
            },
            &cfg,
            self.seed,
            k,
        )
        .map_err(|e| ScenarioError::Invalid {
            file: self.file.clone(),
            field: "loop".into(),
            message: e.to_string(),
        })
    }

    /// Runs the runs of `shard` in parallel on the current rayon pool and returns their records
    /// in run order; `on_done` is called after each run.
    ///
    /// # Errors
    /// The first error of [`Scenario::run_one`].
    pub fn campaign<P: Fn() + Sync>(
        &self,
        shard: Shard,
        on_done: P,
    ) -> Result<Vec<RunRecord>, ScenarioError> {
        let runs = shard.runs(self.runs);
        let out = montecarlo::run_parallel(
            &runs,
            |k| {
                self.run_one(k, false).map(|o| RunRecord {
                    run: k,
                    indexes: o.indexes,
                    divergence: o.divergence.map(|d| (d.t, d.reason)),
                })
            },
            on_done,
        );
        out.into_iter().collect()
    }
}

fn positive_opt(name: &str, v: Option<f64>, default: f64) -> Result<f64, String> {
    let v = v.unwrap_or(default);
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("`{name}` = {v} must be finite and > 0"))
    }
}

/// The preset's constants with the file's overrides applied (nothing else).
fn build_platform(p: &schema::PlatformSpec) -> Result<Platform, String> {
    let c = p.preset.constants();
    let (alpha, beta) = match c.angles {
        Some(angles) => angles,
        None => (
            schema::DEFAULT_ANGLES_DEG.0.to_radians(),
            schema::DEFAULT_ANGLES_DEG.1.to_radians(),
        ),
    };
    let inertia = p.inertia_diag_kg_m2.map_or(c.inertia, |d| {
        Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2]))
    });
    c.builder_with_rotors(
        p.rotors.unwrap_or(c.n_rotors),
        p.alpha_deg.map_or(alpha, f64::to_radians),
        p.beta_deg.map_or(beta, f64::to_radians),
    )
    .arm_length(positive_opt("arm_length_m", p.arm_length_m, c.arm_length)?)
    .c_f(positive_opt("c_f", p.c_f, c.c_f)?)
    .c_tau(positive_opt("c_tau", p.c_tau, c.c_tau)?)
    .u_max(positive_opt("u_max_hz2", p.u_max_hz2, c.u_max)?)
    .mass(positive_opt("mass_kg", p.mass_kg, c.mass)?)
    .gravity(positive_opt("gravity_m_s2", p.gravity_m_s2, c.gravity)?)
    .inertia(inertia)
    .build()
    .map_err(|e| e.to_string())
}

fn build_reference(t: &schema::TrajectorySpec) -> Result<PoseReference, ControlError> {
    match t {
        schema::TrajectorySpec::Ch4Ab { transition_s } => match transition_s {
            None => PoseReference::ch4_scenario_ab(),
            Some(t) => PoseReference::ch4_scenario_ab_with_transition(*t),
        },
        schema::TrajectorySpec::Ch4C { yaw_slopes_deg_s } => {
            PoseReference::ch4_scenario_c(yaw_slopes_deg_s)
        }
        schema::TrajectorySpec::Hover {
            position_m,
            attitude_deg,
        } => {
            if let Some(&v) = position_m
                .iter()
                .chain(attitude_deg)
                .find(|v| !v.is_finite())
            {
                return Err(ControlError::BadParameter {
                    name: "hover pose",
                    value: v,
                    why: "must be finite",
                });
            }
            let a = attitude_deg.map(|d| ScalarSignal::Constant(d.to_radians()));
            let [roll, pitch, yaw] = a;
            Ok(PoseReference {
                position: PositionSignal::constant(*position_m),
                roll,
                pitch,
                yaw,
            })
        }
    }
}

fn build_wind(w: &schema::WindSpec) -> WindConfig {
    if !w.enabled {
        return WindConfig::none();
    }
    let d = WindConfig::thesis_scenario_b();
    let gust = match &w.gust {
        None | Some(schema::GustOrOff::Switch(true)) => Some(GustConfig::thesis()),
        Some(schema::GustOrOff::Switch(false)) => None,
        Some(schema::GustOrOff::Gust(g)) => Some(GustConfig {
            t_start: g.t_start_s,
            t_rise: g.rise_s,
            amplitude: Vector3::from(g.amplitude_m_s),
        }),
    };
    let drag = match w.drag.unwrap_or_default() {
        schema::DragSpec::Quadratic => DragLaw::Quadratic {
            cd: w.cd.unwrap_or(1.0),
        },
        schema::DragSpec::ThesisLinear => DragLaw::ThesisLinear,
    };
    WindConfig {
        w20: w.w20_m_s.unwrap_or(d.w20),
        heading_rad: w.heading_deg.map_or(d.heading_rad, f64::to_radians),
        shear_enabled: w.shear.unwrap_or(true),
        turbulence_enabled: w.turbulence.unwrap_or(true),
        gust,
        area_lateral: w.area_lateral_m2.unwrap_or(d.area_lateral),
        area_upper: w.area_upper_m2.unwrap_or(d.area_upper),
        drag,
        ..d
    }
}

fn build_loop(spec: &ScenarioFile) -> Result<LoopConfig, (String, String)> {
    let noise = match &spec.sensors.noise {
        schema::NoiseSpec::Named(schema::NamedNoise::Table41) => NoiseVariances::TABLE_4_1,
        schema::NoiseSpec::Named(schema::NamedNoise::None) => NoiseVariances::ZERO,
        schema::NoiseSpec::Explicit {
            p_m2,
            delta_deg2,
            v_m2_s2,
            omega_deg2_s2,
        } => NoiseVariances {
            p_m2: *p_m2,
            delta_deg2: *delta_deg2,
            v_m2_s2: *v_m2_s2,
            omega_deg2_s2: *omega_deg2_s2,
        },
    };
    let d = Envelope::default();
    let e = &spec.envelope;
    let cfg = LoopConfig {
        t_end: spec.duration_s,
        plant_dt: spec.plant.dt_s,
        sensors: SensorConfig {
            rate_hz: spec.sensors.rate_hz,
            delay_s: spec.sensors.delay_s,
            noise,
        },
        saturate: spec.actuators.saturate,
        ground_contact: spec.plant.ground_contact,
        initial: tiltlab_model::dynamics::QuatState::at_rest(Vector3::zeros()),
        wind: build_wind(&spec.wind),
        envelope: Envelope {
            max_position_error_m: e.max_position_error_m.unwrap_or(d.max_position_error_m),
            max_speed_m_s: e.max_speed_m_s.unwrap_or(d.max_speed_m_s),
            max_rate_rad_s: e.max_rate_deg_s.map_or(d.max_rate_rad_s, f64::to_radians),
            max_attitude_error_rad: e
                .max_attitude_error_deg
                .map_or(d.max_attitude_error_rad, f64::to_radians),
        },
        record_every: 0,
    };
    cfg.validate().map_err(|e| {
        let field = match &e {
            tiltlab_sim::SimError::BadConfig { field, .. } => (*field).to_string(),
            _ => "loop".to_string(),
        };
        (field, e.to_string())
    })?;
    Ok(cfg)
}

/// The reference pose (p_r, q_r) of a scenario at time `t`, for plots and indexes.
pub fn reference_pose(sc: &Scenario, t: f64) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let s = sc.reference.sample(t);
    (s.p, s.q)
}
