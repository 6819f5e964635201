//! The controller choice of a closed loop: which controller runs ([`ControllerKind`]), the
//! settings of each controller as a scenario file states them ([`ControllerChoice`], the
//! `[controller]` table: `kind` plus an optional `[controller.<kind>]` table per controller),
//! and the one value the loop runs ([`AnyController`], enum dispatch: monomorphic and
//! allocation-free).
//!
//! This module is the only place that lists every controller. Adding one: its own module with
//! the controller (implementing [`tiltlab_sim::Controller`]) and its settings (serde, every
//! field optional), then here a [`ControllerKind`] variant, a [`ControllerChoice`] field, an
//! [`AnyController`] variant and their arms.
//!
//! Every controller's settings are kept, not only the selected one's, so that switching
//! `kind` after loading (the CLI's `--controller`) uses the file's settings of that controller.

use std::fmt;
use std::str::FromStr;

use nalgebra::Matrix3;
use serde::Deserialize;
use tiltlab_model::{Platform, presets};
use tiltlab_sim::{Controller, ControllerError, Measurement};

use crate::fc::{
    FC_ATTITUDE_OMEGA_N, FC_DAMPING, FC_POSITION_OMEGA_N, FcConfig, FlatnessController,
};
use crate::flatness::AngularRateMap;
use crate::hc::{HcGains, HcOptions, HierarchicalController};
use crate::{ControlError, Reference};

/// Which controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum ControllerKind {
    /// Flatness-based controller (§4.3).
    Fc,
    /// Hierarchical controller (§4.4).
    Hc,
}

impl ControllerKind {
    /// Every controller, in the order help texts list them.
    pub const fn all() -> &'static [ControllerKind] {
        &[ControllerKind::Fc, ControllerKind::Hc]
    }

    /// The name used on the command line, in scenario files and in JSON (`"fc"`, `"hc"`).
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Fc => "fc",
            ControllerKind::Hc => "hc",
        }
    }

    /// The short label of tables and plots (`"FC"`, `"HC"`).
    pub fn label(self) -> &'static str {
        match self {
            ControllerKind::Fc => "FC",
            ControllerKind::Hc => "HC",
        }
    }

    /// One line for help texts.
    pub fn description(self) -> &'static str {
        match self {
            ControllerKind::Fc => "Flatness-based controller (§4.3)",
            ControllerKind::Hc => "Hierarchical controller (§4.4)",
        }
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ControllerKind {
    type Err = ControlError;

    /// Parses a [`ControllerKind::name`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ControllerKind::all()
            .iter()
            .copied()
            .find(|k| k.name() == s)
            .ok_or_else(|| ControlError::UnknownController {
                name: s.to_string(),
            })
    }
}

/// `[controller.fc]`: LQR weights on (4.2) linearised at hover; every field defaults to the
/// library's ([`FcSettings::resolve`]).
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FcSettings {
    /// Diagonal of Q (state order p, v, δ, ω).
    pub q_diag: Option<[f64; 12]>,
    /// Diagonal of R (flat input order force, moment).
    pub r_diag: Option<[f64; 6]>,
    /// The ω_r map of the DF transformation: `"correct"` (ω = W(δ) δ̇, default) or
    /// `"thesis-literal"` (the printed (4.6), ω = W(δ)⁻¹ δ̇; for reproduction studies).
    pub rate_map: Option<AngularRateMap>,
}

impl FcSettings {
    /// The weights for `platform`: the library's pole-placement defaults for its mass and
    /// inertia ([`FcConfig::from_poles`] with [`FC_POSITION_OMEGA_N`], [`FC_ATTITUDE_OMEGA_N`],
    /// [`FC_DAMPING`]; J = [`presets::default_inertia`] if the platform has none), overridden
    /// entry-wise by the settings.
    ///
    /// # Errors
    /// [`ControlError::BadParameter`] from [`FcConfig::from_poles`].
    pub fn resolve(&self, platform: &Platform) -> Result<FcConfig, ControlError> {
        let j: Matrix3<f64> = platform
            .inertia()
            .copied()
            .unwrap_or_else(presets::default_inertia);
        let d = FcConfig::from_poles(
            platform.mass(),
            &j,
            (FC_POSITION_OMEGA_N, FC_DAMPING),
            (FC_ATTITUDE_OMEGA_N, FC_DAMPING),
        )?;
        Ok(FcConfig {
            q_diag: self.q_diag.unwrap_or(d.q_diag),
            r_diag: self.r_diag.unwrap_or(d.r_diag),
            rate_map: self.rate_map.unwrap_or(d.rate_map),
        })
    }
}

/// `[controller.hc]`: gains of (4.10)–(4.12) and the attitude loop; every field defaults to
/// [`HcGains::default`] / [`HcOptions::default`].
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct HcSettings {
    /// k_pp (N/m).
    pub k_pp: Option<f64>,
    /// k_pd (N·s/m).
    pub k_pd: Option<f64>,
    /// k_Δ (1/s).
    pub k_delta: Option<f64>,
    /// k_q (1/s).
    pub k_q: Option<f64>,
    /// k_R (N·m).
    pub k_r: Option<f64>,
    /// k_ω (N·m·s).
    pub k_omega: Option<f64>,
    /// Compensate ḋ* in ν (default true; false is the thesis's printed law).
    pub compensate_d_star_rate: Option<bool>,
}

impl HcSettings {
    /// The gains and options, defaults overridden field-wise.
    pub fn resolve(&self) -> (HcGains, HcOptions) {
        let d = HcGains::default();
        let g = HcGains {
            k_pp: self.k_pp.unwrap_or(d.k_pp),
            k_pd: self.k_pd.unwrap_or(d.k_pd),
            k_delta: self.k_delta.unwrap_or(d.k_delta),
            k_q: self.k_q.unwrap_or(d.k_q),
            k_r: self.k_r.unwrap_or(d.k_r),
            k_omega: self.k_omega.unwrap_or(d.k_omega),
        };
        let o = HcOptions {
            compensate_d_star_rate: self
                .compensate_d_star_rate
                .unwrap_or(HcOptions::default().compensate_d_star_rate),
            ..HcOptions::default()
        };
        (g, o)
    }
}

/// `[controller]`: the controller that runs and the settings of every controller.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerChoice {
    /// Which controller runs.
    pub kind: ControllerKind,
    /// FC weights (`[controller.fc]`).
    #[serde(default)]
    pub fc: FcSettings,
    /// HC gains (`[controller.hc]`).
    #[serde(default)]
    pub hc: HcSettings,
}

impl ControllerChoice {
    /// `kind` with every controller's default settings.
    pub fn new(kind: ControllerKind) -> Self {
        ControllerChoice {
            kind,
            fc: FcSettings::default(),
            hc: HcSettings::default(),
        }
    }

    /// A fresh controller of `kind` (its state at the start of a run) for `platform` tracking
    /// `reference`.
    ///
    /// # Errors
    /// The controller's refusal of the platform, reference or settings.
    pub fn build_kind<R: Reference>(
        &self,
        kind: ControllerKind,
        platform: &Platform,
        reference: R,
    ) -> Result<AnyController<R>, ControlError> {
        Ok(match kind {
            ControllerKind::Fc => AnyController::Fc(FlatnessController::new(
                platform,
                reference,
                self.fc.resolve(platform)?,
            )?),
            ControllerKind::Hc => {
                let (gains, options) = self.hc.resolve();
                AnyController::Hc(HierarchicalController::new(
                    platform, reference, gains, options,
                )?)
            }
        })
    }

    /// A fresh controller of the selected [`ControllerChoice::kind`].
    ///
    /// # Errors
    /// As [`ControllerChoice::build_kind`].
    pub fn build<R: Reference>(
        &self,
        platform: &Platform,
        reference: R,
    ) -> Result<AnyController<R>, ControlError> {
        self.build_kind(self.kind, platform, reference)
    }

    /// Builds every controller once, so that bad settings of any of them (also of one not
    /// selected now, which a later `kind` switch would run) fail at load time.
    ///
    /// # Errors
    /// The first refusal, with the dotted name of its table (`controller.fc`, …).
    pub fn validate<R: Reference + Clone>(
        &self,
        platform: &Platform,
        reference: &R,
    ) -> Result<(), (String, ControlError)> {
        for &kind in ControllerKind::all() {
            self.build_kind(kind, platform, reference.clone())
                .map_err(|e| (format!("controller.{kind}"), e))?;
        }
        Ok(())
    }
}

/// The controller of one run, any of [`ControllerKind`]'s.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
#[non_exhaustive]
pub enum AnyController<R: Reference> {
    /// FC.
    Fc(FlatnessController<R>),
    /// HC.
    Hc(HierarchicalController<R>),
}

impl<R: Reference> Controller for AnyController<R> {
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
