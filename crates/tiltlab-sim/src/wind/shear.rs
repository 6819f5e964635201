//! The MIL-F-8785C logarithmic mean-wind profile (wind shear), and the foot it is stated in.

/// One international foot (m), exact.
pub const FOOT_M: f64 = 0.3048;

// ---------------------------------------------------------------------------------------------
// Wind shear: MIL-F-8785C §3.7.3.3 (MATLAB Aerospace Blockset "Wind Shear Model").
// ---------------------------------------------------------------------------------------------

/// Reference height of W₂₀, 20 ft = 6.096 m (MIL-F-8785C; the thesis's "6 m").
pub const SHEAR_REFERENCE_HEIGHT_M: f64 = 20.0 * FOOT_M;
/// Surface roughness length z₀ of MIL-F-8785C for Category C (terminal: take-off, approach,
/// landing) flight phases, 0.15 ft = 0.04572 m.
pub const Z0_CATEGORY_C_M: f64 = 0.15 * FOOT_M;
/// Surface roughness length z₀ of MIL-F-8785C for the other flight phases, 2 ft = 0.6096 m.
pub const Z0_OTHER_M: f64 = 2.0 * FOOT_M;

/// Mean wind speed (m/s) of the MIL-F-8785C logarithmic shear profile at height `height_m` (m)
/// above the ground:
///
/// u_w(h) = W₂₀ ln(h/z₀) / ln(20 ft/z₀)
///
/// (MIL-F-8785C; MATLAB Aerospace Blockset, Wind Shear Model). The ratios are dimensionless, so
/// h and z₀ are in metres here (the standard states them in feet, 20 ft = 6.096 m). `w20` is the
/// wind speed measured at 20 ft (m/s); `z0_m` the roughness length (m), in (0, 20 ft).
///
/// The standard states the profile for 3 ft < h < 1000 ft. Below, the logarithm is continued down
/// to h = z₀, where it reaches 0, and the speed is **0 at and below z₀** (and for a NaN height):
/// u_w = W₂₀ max(0, ln(h/z₀))/ln(20 ft/z₀), continuous and non-decreasing in h. Above 1000 ft
/// the logarithm is continued as well (no clamp).
pub fn shear_speed(w20: f64, z0_m: f64, height_m: f64) -> f64 {
    if height_m > z0_m {
        w20 * (height_m / z0_m).ln() / (SHEAR_REFERENCE_HEIGHT_M / z0_m).ln()
    } else {
        0.0 // at and below z0, and for a NaN height
    }
}
