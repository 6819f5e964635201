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
use tiltlab_control::fc::{
    FC_ATTITUDE_OMEGA_N, FC_DAMPING, FC_POSITION_OMEGA_N, FcConfig, FlatnessController,
};
use tiltlab_control::flatness::AngularRateMap;
use tiltlab_control::hc::{HcGains, HcOptions, HierarchicalController};
use tiltlab_control::trajectory::{PoseReference, PositionSignal, ScalarSignal};
use tiltlab_control::{ControlError, Reference};
use tiltlab_model::{Platform, presets};
use tiltlab_sim::closed_loop::{
    self, Envelope, LoopConfig, NoiseVariances, RunOutcome, SensorConfig,
};
use tiltlab_sim::montecarlo::{self, RunRecord, Shard};
use tiltlab_sim::wind::{DragLaw, GustConfig, WindConfig};
use tiltlab_sim::{Controller, ControllerError, Measurement};

pub use error::ScenarioError;
pub use schema::{ControllerKind, ScenarioFile};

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
    /// Which controller runs.
    pub controller: ControllerKind,
    /// FC weights (used when `controller` is FC).
    pub fc: FcConfig,
    /// HC gains (used when `controller` is HC).
    pub hc_gains: HcGains,
    /// HC options.
    pub hc_options: HcOptions,
    /// The loop.
    pub loop_config: LoopConfig,
    /// Number of runs.
    pub runs: u64,
    /// Campaign seed.
    pub seed: u64,
}

/// The controller of one run (enum dispatch keeps the loop monomorphic and allocation-free).
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum AnyController {
    /// FC.
    Fc(FlatnessController<PoseReference>),
    /// HC.
    Hc(HierarchicalController<PoseReference>),
}

impl Controller for AnyController {
    fn n_inputs(&self) -> usize {
        match self {
            AnyController::Fc(c) => c.n_inputs(),
            AnyController::Hc(c) => c.n_inputs(),
        }
    }

    fn update(
        &mut self,
        meas: &Measurement,
        dt: f64,
        u_cmd: &mut [f64],
    ) -> Result<(), ControllerError> {
        match self {
            AnyController::Fc(c) => c.update(meas, dt, u_cmd),
            AnyController::Hc(c) => c.update(meas, dt, u_cmd),
        }
    }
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
        let fc =
            build_fc(&spec.controller.fc, &platform).map_err(|m| invalid("controller.fc", m))?;
        let (hc_gains, hc_options) = build_hc(&spec.controller.hc);
        let loop_config = build_loop(&spec).map_err(|(f, m)| invalid(&f, m))?;
        let sc = Scenario {
            file: file.to_string(),
            platform,
            reference,
            controller: spec.controller.kind,
            fc,
            hc_gains,
            hc_options,
            loop_config,
            runs: spec.runs,
            seed: spec.seed,
            spec,
        };
        // Build both controllers once so that bad gains fail here, not in run 0.
        sc.fc_controller()
            .map_err(|e| invalid("controller.fc", e.to_string()))?;
        sc.hc_controller()
            .map_err(|e| invalid("controller.hc", e.to_string()))?;
        Ok(sc)
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    fn fc_controller(&self) -> Result<FlatnessController<PoseReference>, ControlError> {
        FlatnessController::new(&self.platform, self.reference.clone(), self.fc)
    }

    fn hc_controller(&self) -> Result<HierarchicalController<PoseReference>, ControlError> {
        HierarchicalController::new(
            &self.platform,
            self.reference.clone(),
            self.hc_gains,
            self.hc_options,
        )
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
        Ok(match self.controller {
            ControllerKind::Fc => AnyController::Fc(self.fc_controller().map_err(invalid)?),
            ControllerKind::Hc => AnyController::Hc(self.hc_controller().map_err(invalid)?),
        })
    }

    /// Runs run `k` of the campaign (streams of `(seed, k)`); `record` keeps a time series at
    /// every controller sample.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] if the loop refuses its configuration.
    pub fn run_one(&self, k: u64, record: bool) -> Result<RunOutcome, ScenarioError> {
        let mut controller = self.new_controller()?;
        let mut cfg = self.loop_config.clone();
        cfg.record_every = usize::from(record);
        let reference = &self.reference;
        closed_loop::run(
            &self.platform,
            &mut controller,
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

fn build_platform(p: &schema::PlatformSpec) -> Result<Platform, String> {
    let u_max_default = match p.preset {
        schema::PlatformPreset::Ch4 => presets::CH4_UMAX,
        schema::PlatformPreset::Table21 => presets::TABLE_2_1_UMAX,
    };
    let alpha = p.alpha_deg.unwrap_or(25.0);
    let beta = p.beta_deg.unwrap_or(10.0);
    let j = p
        .inertia_diag_kg_m2
        .map_or_else(presets::default_inertia, |d| {
            Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2]))
        });
    Platform::builder(p.rotors.unwrap_or(6))
        .cant(alpha.to_radians())
        .dihedral(beta.to_radians())
        .arm_length(positive_opt(
            "arm_length_m",
            p.arm_length_m,
            presets::TABLE_2_1_ARM,
        )?)
        .c_f(positive_opt("c_f", p.c_f, presets::TABLE_2_1_CF)?)
        .c_tau(positive_opt("c_tau", p.c_tau, presets::TABLE_2_1_CTAU)?)
        .u_max(positive_opt("u_max_hz2", p.u_max_hz2, u_max_default)?)
        .mass(positive_opt("mass_kg", p.mass_kg, presets::TABLE_2_1_MASS)?)
        .gravity(positive_opt(
            "gravity_m_s2",
            p.gravity_m_s2,
            presets::G_THESIS,
        )?)
        .inertia(j)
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

/// FC weights: the library's pole-placement defaults for this platform's mass and inertia
/// ([`FcConfig::from_poles`] with [`FC_POSITION_OMEGA_N`], [`FC_ATTITUDE_OMEGA_N`],
/// [`FC_DAMPING`]), overridden entry-wise by the file.
fn build_fc(s: &schema::FcSpec, platform: &Platform) -> Result<FcConfig, String> {
    let j = platform
        .inertia()
        .copied()
        .unwrap_or_else(presets::default_inertia);
    let d = FcConfig::from_poles(
        platform.mass(),
        &j,
        (FC_POSITION_OMEGA_N, FC_DAMPING),
        (FC_ATTITUDE_OMEGA_N, FC_DAMPING),
    )
    .map_err(|e| e.to_string())?;
    Ok(FcConfig {
        q_diag: s.q_diag.unwrap_or(d.q_diag),
        r_diag: s.r_diag.unwrap_or(d.r_diag),
        rate_map: match s.rate_map {
            None => d.rate_map,
            Some(schema::RateMapSpec::Correct) => AngularRateMap::Correct,
            Some(schema::RateMapSpec::ThesisLiteral) => AngularRateMap::ThesisLiteral,
        },
    })
}

fn build_hc(s: &schema::HcSpec) -> (HcGains, HcOptions) {
    let d = HcGains::default();
    let g = HcGains {
        k_pp: s.k_pp.unwrap_or(d.k_pp),
        k_pd: s.k_pd.unwrap_or(d.k_pd),
        k_delta: s.k_delta.unwrap_or(d.k_delta),
        k_q: s.k_q.unwrap_or(d.k_q),
        k_r: s.k_r.unwrap_or(d.k_r),
        k_omega: s.k_omega.unwrap_or(d.k_omega),
    };
    let o = HcOptions {
        compensate_d_star_rate: s
            .compensate_d_star_rate
            .unwrap_or(HcOptions::default().compensate_d_star_rate),
        ..HcOptions::default()
    };
    (g, o)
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
