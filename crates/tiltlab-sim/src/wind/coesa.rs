//! The U.S. Standard Atmosphere 1976 (COESA) from −5 km to 20 km geopotential altitude: the
//! air density, temperature and pressure of the wind force (thesis §4.5).

// ---------------------------------------------------------------------------------------------
// Atmosphere: U.S. Standard Atmosphere 1976 (NOAA/NASA/USAF, NOAA-S/T 76-1562), Part 1.
// ---------------------------------------------------------------------------------------------

/// Effective Earth radius r₀ (m) of the geometric ↔ geopotential conversion, US Standard
/// Atmosphere 1976 eq. (18).
pub const EARTH_RADIUS_M: f64 = 6_356_766.0;
/// Standard gravity g₀ (m/s²), US Standard Atmosphere 1976.
pub const STANDARD_GRAVITY: f64 = 9.806_65;
/// Specific gas constant of dry air R = R*/M₀ (J/(kg·K)), with R* = 8314.32 J/(kmol·K) and
/// M₀ = 28.9644 kg/kmol of the 1976 standard.
pub const GAS_CONSTANT_AIR: f64 = 287.052_87;
/// Ratio of specific heats of air γ used for the speed of sound, US Standard Atmosphere 1976.
pub const HEAT_CAPACITY_RATIO_AIR: f64 = 1.4;
/// Sea-level temperature T₀ (K).
pub const SEA_LEVEL_TEMPERATURE: f64 = 288.15;
/// Sea-level pressure p₀ (Pa).
pub const SEA_LEVEL_PRESSURE: f64 = 101_325.0;
/// Troposphere temperature lapse rate L (K/m of geopotential altitude): T = T₀ − L·H.
pub const TROPOSPHERE_LAPSE_RATE: f64 = 0.0065;
/// Geopotential altitude of the tropopause (m′), base of the isothermal layer.
pub const TROPOPAUSE_GEOPOTENTIAL_M: f64 = 11_000.0;
/// Top of the modelled range in geopotential altitude (m′): the top of the isothermal layer.
pub const ATMOSPHERE_TOP_GEOPOTENTIAL_M: f64 = 20_000.0;
/// Lowest geometric altitude (m) of the model: the 1976 tables start at −5 km.
pub const ATMOSPHERE_MIN_ALTITUDE_M: f64 = -5_000.0;
/// Highest geometric altitude (m) of the model, Z = r₀H/(r₀ − H) for H = 20 km′ (≈ 20 063 m).
pub const ATMOSPHERE_MAX_ALTITUDE_M: f64 = EARTH_RADIUS_M * ATMOSPHERE_TOP_GEOPOTENTIAL_M
    / (EARTH_RADIUS_M - ATMOSPHERE_TOP_GEOPOTENTIAL_M);

/// Pressure exponent g₀/(R L) = g₀M₀/(R* L) ≈ 5.25588 of the troposphere.
pub(super) const PRESSURE_EXPONENT: f64 =
    STANDARD_GRAVITY / (GAS_CONSTANT_AIR * TROPOSPHERE_LAPSE_RATE);
/// Temperature of the isothermal layer 11–20 km′ (K), 216.65 K.
pub(super) const TROPOPAUSE_TEMPERATURE: f64 =
    SEA_LEVEL_TEMPERATURE - TROPOSPHERE_LAPSE_RATE * TROPOPAUSE_GEOPOTENTIAL_M;

/// State of the standard atmosphere at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atmosphere {
    /// Kinetic temperature T (K).
    pub temperature: f64,
    /// Pressure p (Pa).
    pub pressure: f64,
    /// Density ρ = p/(R T) (kg/m³).
    pub density: f64,
    /// Speed of sound a = √(γ R T) (m/s).
    pub speed_of_sound: f64,
}

/// Geopotential altitude H = r₀ Z/(r₀ + Z) (m′) of the geometric altitude Z (m), US Standard
/// Atmosphere 1976 eq. (18) with r₀ = [`EARTH_RADIUS_M`].
pub fn geopotential_altitude(geometric_m: f64) -> f64 {
    EARTH_RADIUS_M * geometric_m / (EARTH_RADIUS_M + geometric_m)
}

/// The US Standard Atmosphere 1976 (COESA) at the geometric altitude `altitude_m` above sea
/// level (m).
///
/// With H the geopotential altitude ([`geopotential_altitude`]):
/// - troposphere, H ≤ 11 km′: T = 288.15 − 0.0065 H, p = 101325 (T/288.15)^(g₀/(R L));
/// - isothermal layer, 11 km′ < H ≤ 20 km′: T = 216.65 K, p = p₁₁ exp(−g₀ (H − 11000)/(R T));
/// - ρ = p/(R T), a = √(γ R T), g₀ = 9.80665 m/s², R = 287.05287 J/(kg·K), γ = 1.4.
///
/// These reproduce the 1976 tables (e.g. ρ = 1.2250, 1.1117, 0.73643, 0.36480 kg/m³ at 0, 1, 5,
/// 11 km geometric). Out of range, the altitude is **clamped** to
/// [[`ATMOSPHERE_MIN_ALTITUDE_M`], [`ATMOSPHERE_MAX_ALTITUDE_M`]] (−5 km to ≈ 20.06 km), i.e. the
/// boundary state is held; a NaN altitude gives the sea-level state. The result is always finite
/// and never panics.
pub fn atmosphere(altitude_m: f64) -> Atmosphere {
    let z = if altitude_m.is_nan() {
        0.0
    } else {
        altitude_m.clamp(ATMOSPHERE_MIN_ALTITUDE_M, ATMOSPHERE_MAX_ALTITUDE_M)
    };
    let h = geopotential_altitude(z);
    let (temperature, pressure) = if h <= TROPOPAUSE_GEOPOTENTIAL_M {
        let t = SEA_LEVEL_TEMPERATURE - TROPOSPHERE_LAPSE_RATE * h;
        (
            t,
            SEA_LEVEL_PRESSURE * (t / SEA_LEVEL_TEMPERATURE).powf(PRESSURE_EXPONENT),
        )
    } else {
        let p11 = SEA_LEVEL_PRESSURE
            * (TROPOPAUSE_TEMPERATURE / SEA_LEVEL_TEMPERATURE).powf(PRESSURE_EXPONENT);
        let t = TROPOPAUSE_TEMPERATURE;
        (
            t,
            p11 * (-STANDARD_GRAVITY * (h - TROPOPAUSE_GEOPOTENTIAL_M) / (GAS_CONSTANT_AIR * t))
                .exp(),
        )
    };
    Atmosphere {
        temperature,
        pressure,
        density: pressure / (GAS_CONSTANT_AIR * temperature),
        speed_of_sound: (HEAT_CAPACITY_RATIO_AIR * GAS_CONSTANT_AIR * temperature).sqrt(),
    }
}

/// Air density ρ (kg/m³) at the geometric altitude `altitude_m` above sea level (m), US Standard
/// Atmosphere 1976; see [`atmosphere`] for the formulas and the clamping out of range.
pub fn air_density(altitude_m: f64) -> f64 {
    atmosphere(altitude_m).density
}

/// Air temperature T (K) at the geometric altitude `altitude_m` above sea level (m), US Standard
/// Atmosphere 1976; see [`atmosphere`].
pub fn air_temperature(altitude_m: f64) -> f64 {
    atmosphere(altitude_m).temperature
}

/// Air pressure p (Pa) at the geometric altitude `altitude_m` above sea level (m), US Standard
/// Atmosphere 1976; see [`atmosphere`].
pub fn air_pressure(altitude_m: f64) -> f64 {
    atmosphere(altitude_m).pressure
}
