//! Every Part I quantity of one platform in one call ([`analyze`]), as used by the `tiltlab
//! analyze` command and the figure generators.

use tiltlab_model::Platform;

use crate::PolytopeError;
use crate::closed_form::{self, HexParams, HoverCase};
use crate::hover::{extra_hovering_volume, hover_section, max_vertical_force};
use crate::slice::{BuildRoute, Method, zero_moment_polytope};
use crate::sphere::{dome_volume, max_hover_tilt};
use crate::zonotope::{unconstrained_volume, unconstrained_volume_hull};

/// Part I metrics of a platform (SI units: N, N², N³; angles in degrees where named `_deg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// V_F: volume of the unconstrained force polytope F𝒰 (N³, §3.3).
    pub v_f: f64,
    /// V_FB: volume of the zero-moment polytope F_B (N³, (2.6)/(3.8)).
    pub v_fb: f64,
    /// A_FBh: area of F_B ∩ {f_z = mg} (N², (2.11)).
    pub a_fbh: f64,
    /// r_i: inner radius of the hover section (N, §2.5).
    pub r_i: f64,
    /// r_o: outer radius of the hover section (N, §2.5).
    pub r_o: f64,
    /// V_FBh: extra-hovering volume {f ∈ F_B : f_z ≥ mg} (N³, (2.12)).
    pub v_fbh: f64,
    /// Volume of F_B outside the ball ‖f‖ < mg (N³, §3.6 "dome").
    pub v_dome: f64,
    /// Maximum hover tilt, best azimuth (deg); `None` if no tilted hover is feasible.
    pub tilt_best_deg: Option<f64>,
    /// Maximum hover tilt feasible in every azimuth (deg); `None` if upright hover is infeasible.
    pub tilt_all_deg: Option<f64>,
    /// Chapter 2 hover case (A–D) for uniform β = 0 hexarotors, else `None`.
    pub hover_case: Option<HoverCase>,
    /// rk [F; M] = 6.
    pub full_actuation: bool,
    /// max f_z over F_B (N): hover is possible iff ≥ mg.
    pub fz_max: f64,
    /// Weight mg used (N).
    pub weight: f64,
    /// Dimension of ker M (running rotors).
    pub kernel_dim: usize,
    /// How F_B was built.
    pub route: BuildRoute,
}

/// The platform's Chapter 2 parameters if it is a uniform, β = 0, 6-rotor star platform with
/// α ∈ [0, 90°) (the closed forms' domain), else `None`.
pub fn chapter2_params(platform: &Platform) -> Option<HexParams> {
    let r = platform.rotors();
    if r.len() != 6 {
        return None;
    }
    let r0 = r[0];
    let uniform = r.iter().enumerate().all(|(k, x)| {
        x.dihedral == 0.0
            && x.cant == r0.cant
            && x.c_f == r0.c_f
            && x.c_tau == r0.c_tau
            && x.u_max == r0.u_max
            && x.arm_length == r0.arm_length
            && x.height == 0.0
            && (x.azimuth - k as f64 * std::f64::consts::TAU / 6.0).abs() < 1e-15
    });
    if !uniform || r0.u_max <= 0.0 {
        return None;
    }
    HexParams::new(r0.c_f, r0.u_max, platform.weight(), r0.cant).ok()
}

/// All Part I metrics of `platform` (F_B by `method`; V_F by the exact formula for
/// [`Method::Exact`], by the validated hull for [`Method::Hull`]).
///
/// # Errors
/// [`PolytopeError`] from the polytope construction (oversized enumeration, failed hull).
pub fn analyze(platform: &Platform, method: Method) -> Result<Analysis, PolytopeError> {
    let weight = platform.weight();
    let v_f = match method {
        Method::Exact => unconstrained_volume(platform),
        Method::Hull => unconstrained_volume_hull(platform)?.0,
    };
    let zm = zero_moment_polytope(platform, method)?;
    let fb = &zm.polytope;
    let sec = hover_section(fb, weight)?;
    let tilt = max_hover_tilt(fb, weight);
    Ok(Analysis {
        v_f,
        v_fb: fb.volume(),
        a_fbh: sec.area,
        r_i: sec.r_i,
        r_o: sec.r_o,
        v_fbh: extra_hovering_volume(fb, weight)?,
        v_dome: dome_volume(fb, weight),
        tilt_best_deg: tilt.best_deg,
        tilt_all_deg: tilt.all_deg,
        hover_case: chapter2_params(platform).map(|p| closed_form::hover_case(&p)),
        full_actuation: platform.is_fully_actuated(),
        fz_max: max_vertical_force(fb),
        weight,
        kernel_dim: zm.kernel_dim,
        route: zm.route,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tiltlab_model::presets;

    #[test]
    fn general_route_equals_closed_forms_at_beta_zero() {
        for deg in [5.0, 11.0, 25.0, 42.0, 55.0, 60.5, 65.0, 70.0, 75.0] {
            let p = presets::table_2_1(f64::to_radians(deg)).expect("valid");
            let a = analyze(&p, Method::Exact).expect("ok");
            let hp = chapter2_params(&p).expect("β = 0 hexarotor");
            let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-300);
            assert!(rel(a.v_fb, closed_form::v_fb(&hp)) < 1e-9, "{deg}");
            let area = closed_form::hover_area(&hp);
            if area > 0.0 {
                assert!(rel(a.a_fbh, area) < 1e-9, "{deg}: {} vs {area}", a.a_fbh);
                let (ri, ro) = closed_form::hover_radii(&hp).expect("A–C");
                assert!(rel(a.r_i, ri) < 1e-9 && rel(a.r_o, ro) < 1e-9, "{deg}");
                assert!(rel(a.v_fbh, closed_form::v_fbh(&hp)) < 1e-9, "{deg}");
            } else {
                assert_eq!(a.a_fbh, 0.0);
                assert_eq!(a.v_fbh, 0.0);
            }
        }
    }

    /// Regression: needle- and pancake-shaped polytopes of near-singular platforms (α → 0,
    /// β → 90°) used to fail with `Inconsistent`/`HullFailed` instead of giving values.
    #[test]
    fn near_singular_platforms_give_values() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        for a in [1e-3, 1e-5, 1e-6, 1e-7, 1e-9, 1e-12, 0.0] {
            for b in [0.0, 0.1, half_pi - 1e-9, half_pi] {
                let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
                for m in [Method::Exact, Method::Hull] {
                    let r = analyze(&p, m).expect("near-singular platforms are values");
                    assert!(r.v_fb.is_finite() && r.v_fb >= 0.0);
                }
            }
        }
        // where it is still solid, the closed form holds
        let p = presets::table_2_1(1e-6).expect("valid");
        let a = analyze(&p, Method::Exact).expect("ok");
        let hp = chapter2_params(&p).expect("β = 0");
        assert!((a.v_fb - closed_form::v_fb(&hp)).abs() < 1e-6 * closed_form::v_fb(&hp));
    }

    #[test]
    fn dihedral_platform_has_no_chapter2_case() {
        let p = presets::hexarotor_table_2_1_params(0.5, 0.1).expect("valid");
        let a = analyze(&p, Method::Exact).expect("ok");
        assert_eq!(a.hover_case, None);
        assert!(a.full_actuation);
        let h = analyze(&p, Method::Hull).expect("ok");
        assert!((a.v_f - h.v_f).abs() < 1e-9 * a.v_f);
        assert!((a.v_fb - h.v_fb).abs() < 1e-9 * a.v_fb);
        assert!((a.v_dome - h.v_dome).abs() < 1e-8 * a.v_fb);
    }
}
