//! Named scalar metrics, evaluated selectively (sweeps compute only what they need).

use std::fmt;
use std::str::FromStr;

use tiltlab_model::Platform;

use crate::PolytopeError;
use crate::hover::{extra_hovering_volume, hover_section, max_vertical_force};
use crate::hull::VolumeCache;
use crate::slice::{Method, zero_moment_polytope};
use crate::sphere::{dome_volume, max_hover_tilt};
use crate::zonotope::{
    unconstrained_volume, unconstrained_volume_hull, unconstrained_volume_hull_cached,
};

/// A scalar Part I metric (SI units; see [`crate::Analysis`] for definitions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Metric {
    /// V_F (N³).
    VF,
    /// V_FB (N³).
    VFB,
    /// A_FBh (N²).
    AFBh,
    /// r_i (N).
    RI,
    /// r_o (N).
    RO,
    /// V_FBh (N³).
    VFBh,
    /// Dome volume (N³).
    VDome,
    /// Max hover tilt, best azimuth (deg; NaN if infeasible).
    TiltBestDeg,
    /// Max hover tilt, every azimuth (deg; NaN if upright hover infeasible).
    TiltAllDeg,
    /// max f_z over F_B (N).
    FzMax,
    /// max f_z over F_B minus mg (N): ≥ 0 iff hover is feasible (Fig 3.5's boundary is its zero
    /// level).
    HoverMargin,
}

impl Metric {
    /// Every metric, in column order.
    pub const ALL: [Metric; 11] = [
        Metric::VF,
        Metric::VFB,
        Metric::AFBh,
        Metric::RI,
        Metric::RO,
        Metric::VFBh,
        Metric::VDome,
        Metric::TiltBestDeg,
        Metric::TiltAllDeg,
        Metric::FzMax,
        Metric::HoverMargin,
    ];
    /// Column / JSON key name.
    pub fn name(self) -> &'static str {
        match self {
            Metric::VF => "v_f",
            Metric::VFB => "v_fb",
            Metric::AFBh => "a_fbh",
            Metric::RI => "r_i",
            Metric::RO => "r_o",
            Metric::VFBh => "v_fbh",
            Metric::VDome => "v_dome",
            Metric::TiltBestDeg => "tilt_best_deg",
            Metric::TiltAllDeg => "tilt_all_deg",
            Metric::FzMax => "fz_max",
            Metric::HoverMargin => "hover_margin",
        }
    }
    fn needs_fb(self) -> bool {
        !matches!(self, Metric::VF)
    }
}

impl fmt::Display for Metric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error of [`Metric::from_str`]: the unknown name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown metric `{0}` (known: v_f, v_fb, a_fbh, r_i, r_o, v_fbh, v_dome, tilt_best_deg, tilt_all_deg, fz_max, hover_margin)"
)]
pub struct UnknownMetric(pub String);

impl FromStr for Metric {
    type Err = UnknownMetric;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Metric::ALL
            .iter()
            .copied()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownMetric(s.to_string()))
    }
}

/// Evaluates `metrics` for `platform` (F_B and V_F by `method`), in the given order. Only what
/// the metrics need is built: V_F alone never builds F_B.
///
/// # Errors
/// As [`zero_moment_polytope`] / [`unconstrained_volume_hull`].
pub fn evaluate(
    platform: &Platform,
    method: Method,
    metrics: &[Metric],
) -> Result<Vec<f64>, PolytopeError> {
    evaluate_with(platform, method, metrics, None)
}

/// [`evaluate`] with a [`VolumeCache`] for V_F by [`Method::Hull`] (sweeps; see
/// [`crate::sweep::sweep_blocks`]); `None` is [`evaluate`].
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_with(
    platform: &Platform,
    method: Method,
    metrics: &[Metric],
    mut cache: Option<&mut VolumeCache>,
) -> Result<Vec<f64>, PolytopeError> {
    let w = platform.weight();
    let fb = if metrics.iter().any(|m| m.needs_fb()) {
        Some(zero_moment_polytope(platform, method)?.polytope)
    } else {
        None
    };
    let mut section = None;
    let mut tilt = None;
    let mut out = Vec::with_capacity(metrics.len());
    for m in metrics {
        let v = match (m, &fb) {
            (Metric::VF, _) => match method {
                Method::Exact => unconstrained_volume(platform),
                Method::Hull => match cache.as_deref_mut() {
                    Some(c) => unconstrained_volume_hull_cached(platform, c)?.0,
                    None => unconstrained_volume_hull(platform)?.0,
                },
            },
            (_, None) => f64::NAN,
            (Metric::VFB, Some(p)) => p.volume(),
            (Metric::AFBh | Metric::RI | Metric::RO, Some(p)) => {
                if section.is_none() {
                    section = Some(hover_section(p, w)?);
                }
                let s = section
                    .as_ref()
                    .map_or((0.0, 0.0, 0.0), |s| (s.area, s.r_i, s.r_o));
                match m {
                    Metric::AFBh => s.0,
                    Metric::RI => s.1,
                    _ => s.2,
                }
            }
            (Metric::VFBh, Some(p)) => extra_hovering_volume(p, w)?,
            (Metric::VDome, Some(p)) => dome_volume(p, w),
            (Metric::TiltBestDeg | Metric::TiltAllDeg, Some(p)) => {
                let t = *tilt.get_or_insert_with(|| max_hover_tilt(p, w));
                let v = if *m == Metric::TiltBestDeg {
                    t.best_deg
                } else {
                    t.all_deg
                };
                v.unwrap_or(f64::NAN)
            }
            (Metric::FzMax, Some(p)) => max_vertical_force(p),
            (Metric::HoverMargin, Some(p)) => max_vertical_force(p) - w,
        };
        out.push(v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analyze;
    use tiltlab_model::presets;

    fn platform(alpha: f64, beta: f64, spin: tiltlab_model::SpinConvention) -> Platform {
        Platform::builder(6)
            .cant(alpha)
            .dihedral(beta)
            .arm_length(presets::TABLE_2_1_ARM)
            .c_f(presets::TABLE_2_1_CF)
            .c_tau(presets::TABLE_2_1_CTAU)
            .u_max(presets::TABLE_2_1_UMAX)
            .mass(presets::TABLE_2_1_MASS)
            .spin_convention(spin)
            .build()
            .expect("valid")
    }

    fn same(a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).all(|(x, y)| {
            (x.is_nan() && y.is_nan()) || (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0)
        })
    }

    /// The thesis implies that every metric is invariant under the κ convention (docs/decisions.md, "Spin directions κ"). It holds at β = 0 but not
    /// for β ≠ 0 (V_FB 20 250.5 vs 21 414.6 N³ at α = 0.5, β = 0.3, also checked with scipy by a
    /// property-test session). What does hold is the mirror identity: flipping every κ is
    /// mirroring the platform in the x–z plane, which maps (α, β) to (−α, β).
    #[test]
    fn spin_convention_is_a_mirror_not_an_invariance() {
        use tiltlab_model::SpinConvention::{PrintedMatrix, Text};
        for (a, b) in [(0.5, 0.0), (1.1, 0.0), (0.5, 0.3), (0.9, -0.6), (0.3, 1.2)] {
            let printed =
                evaluate(&platform(a, b, PrintedMatrix), Method::Exact, &Metric::ALL).expect("ok");
            let text = evaluate(&platform(a, b, Text), Method::Exact, &Metric::ALL).expect("ok");
            let mirror =
                evaluate(&platform(-a, b, PrintedMatrix), Method::Exact, &Metric::ALL).expect("ok");
            assert!(same(&text, &mirror), "mirror identity at ({a}, {b})");
            assert_eq!(
                same(&text, &printed),
                b == 0.0,
                "invariance iff β = 0 at ({a}, {b})"
            );
        }
    }

    #[test]
    fn evaluate_matches_analyze_and_names_round_trip() {
        let p = presets::hexarotor_table_2_1_params(0.6, 0.2).expect("valid");
        let a = analyze(&p, Method::Exact).expect("ok");
        let v = evaluate(&p, Method::Exact, &Metric::ALL).expect("ok");
        let expect = [
            a.v_f,
            a.v_fb,
            a.a_fbh,
            a.r_i,
            a.r_o,
            a.v_fbh,
            a.v_dome,
            a.tilt_best_deg.unwrap_or(f64::NAN),
            a.tilt_all_deg.unwrap_or(f64::NAN),
            a.fz_max,
            a.fz_max - a.weight,
        ];
        for (x, y) in v.iter().zip(expect) {
            assert!(x == &y || (x.is_nan() && y.is_nan()));
        }
        for m in Metric::ALL {
            assert_eq!(m.name().parse::<Metric>(), Ok(m));
        }
        assert!("nope".parse::<Metric>().is_err());
    }
}
