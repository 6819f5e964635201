//! Validated star-shaped platform parameters and the allocation matrices F and M (1.7, 2.2, 3.5).
//!
//! A [`Platform`] is built with [`Platform::builder`] from uniform parameters (cant α, dihedral
//! β, arm length ℓ, thrust and drag coefficients c_f and c_τ, input bound ū) with optional
//! per-rotor [`RotorOverride`]s. Every value is checked once, in [`PlatformBuilder::build`];
//! afterwards every platform is valid and its matrices are precomputed.

use nalgebra::{DVector, Matrix3, Matrix3xX, Matrix6xX, Vector3};

use crate::{ModelError, finite, non_negative, positive};

/// Relative tolerance on singular values used for numerical rank: a singular value counts when
/// it exceeds `RANK_RTOL · σ_max`. The allocation matrices are built from unit vectors and
/// products of O(1) trigonometric terms, so 1e-9 leaves ~7 orders of magnitude of margin over
/// the rounding error (~n ε) while treating configurations within ~1e-9 rad of a singular
/// geometry (α = 0, β = ±90°) as singular.
pub const RANK_RTOL: f64 = 1e-9;

/// Smallest and largest supported rotor count.
pub const MIN_ROTORS: usize = 3;
/// Largest supported rotor count (the zero-moment vertex enumeration grows as C(n,3)·2^(n−3)).
pub const MAX_ROTORS: usize = 16;

/// Which sign pattern κ_i (spin direction, +1 = CCW) the rotors follow by default.
///
/// The thesis text says κ_i = (−1)^i (§1.2.2) but its printed matrix (2.2b) has κ₁ = +1,
/// κ₂ = −1, i.e. κ_i = (−1)^(i+1) (1-based i); the default is (2.2b)'s convention
/// (docs/decisions.md, "Spin directions κ"). The polytope metrics are invariant under the
/// choice only at β = 0: flipping every κ mirrors the platform, so metrics(Text; α, β) =
/// metrics(PrintedMatrix; −α, β) (tested in `tiltlab-polytope`'s `metrics` module).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SpinConvention {
    /// κ_i = (−1)^(i+1): rotor 1 CCW, as printed in (2.2b). The default.
    #[default]
    PrintedMatrix,
    /// κ_i = (−1)^i: rotor 1 CW, as written in the text of §1.2.2.
    Text,
}

impl SpinConvention {
    /// κ of the rotor with 0-based index `rotor_idx`.
    pub fn kappa(self, rotor_idx: usize) -> f64 {
        let odd_one_based = rotor_idx.is_multiple_of(2); // i = rotor_idx + 1 is odd
        match (self, odd_one_based) {
            (SpinConvention::PrintedMatrix, true) | (SpinConvention::Text, false) => 1.0,
            _ => -1.0,
        }
    }
}

/// Sign (−1)^i of the cant rotation of rotor `i = rotor_idx + 1` in (2.1)/(3.1).
pub fn cant_sign(rotor_idx: usize) -> f64 {
    if rotor_idx.is_multiple_of(2) {
        -1.0
    } else {
        1.0
    }
}

/// Unit spinning axis `z_P = R_z(azimuth) R_y(dihedral) R_x(signed_cant) e₃` (3.1), body frame.
///
/// `signed_cant` is the already-signed angle `(−1)^i α_i` (rad).
pub fn rotor_axis(azimuth: f64, dihedral: f64, signed_cant: f64) -> Vector3<f64> {
    let (sa, ca) = signed_cant.sin_cos();
    let (sb, cb) = dihedral.sin_cos();
    let (sz, cz) = azimuth.sin_cos();
    // R_x(a) e3 = (0, −sin a, cos a); then R_y(β); then R_z(azimuth).
    let x = sb * ca;
    let y = -sa;
    let z = cb * ca;
    Vector3::new(cz * x - sz * y, sz * x + cz * y, z)
}

/// Rotor position `p = ℓ R_z(azimuth) e₁ + h e₃` (1.3 with an optional height `h`), body frame, m.
pub fn rotor_position(azimuth: f64, arm_length: f64, height: f64) -> Vector3<f64> {
    let (sz, cz) = azimuth.sin_cos();
    Vector3::new(arm_length * cz, arm_length * sz, height)
}

/// One rotor's validated parameters. Obtained from a [`Platform`]; read-only there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotor {
    /// Arm azimuth (rad); default `(i−1) 2π/n`.
    pub azimuth: f64,
    /// Cant angle α_i (rad), before the alternating sign (−1)^i of (3.1) is applied.
    pub cant: f64,
    /// Dihedral angle β_i (rad).
    pub dihedral: f64,
    /// Arm length ℓ_i (m), > 0.
    pub arm_length: f64,
    /// Rotor height above the CoM plane (m).
    pub height: f64,
    /// Thrust coefficient c_f,i (N/Hz²), > 0.
    pub c_f: f64,
    /// Drag-moment coefficient c_τ,i (N·m/Hz²), ≥ 0.
    pub c_tau: f64,
    /// Spin direction κ_i ∈ {−1, +1} (+1 = CCW).
    pub kappa: f64,
    /// Input bound ū_i (Hz²), ≥ 0; 0 means the rotor is stopped.
    pub u_max: f64,
}

impl Rotor {
    /// Signed cant `(−1)^i α_i` for the rotor with 0-based index `rotor_idx`.
    pub fn signed_cant(&self, rotor_idx: usize) -> f64 {
        cant_sign(rotor_idx) * self.cant
    }
}

/// Per-rotor overrides of the uniform parameters (thesis §6.1.1). `None` keeps the uniform value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RotorOverride {
    /// Arm azimuth (rad).
    pub azimuth: Option<f64>,
    /// Cant α_i (rad), before the alternating sign.
    pub cant: Option<f64>,
    /// Dihedral β_i (rad).
    pub dihedral: Option<f64>,
    /// Arm length ℓ_i (m).
    pub arm_length: Option<f64>,
    /// Height above the CoM plane (m).
    pub height: Option<f64>,
    /// Thrust coefficient (N/Hz²).
    pub c_f: Option<f64>,
    /// Drag coefficient (N·m/Hz²).
    pub c_tau: Option<f64>,
    /// Spin direction, must be ±1.
    pub kappa: Option<f64>,
    /// Input bound (Hz²).
    pub u_max: Option<f64>,
}

/// Builder for [`Platform`]; see [`Platform::builder`].
#[derive(Debug, Clone)]
pub struct PlatformBuilder {
    n_rotors: usize,
    cant: f64,
    dihedral: f64,
    arm_length: f64,
    height: f64,
    c_f: f64,
    c_tau: f64,
    u_max: f64,
    spin: SpinConvention,
    overrides: Vec<(usize, RotorOverride)>,
    mass: f64,
    gravity: f64,
    inertia: Option<Matrix3<f64>>,
}

impl PlatformBuilder {
    /// Uniform cant angle α (rad).
    pub fn cant(mut self, alpha: f64) -> Self {
        self.cant = alpha;
        self
    }
    /// Uniform dihedral angle β (rad).
    pub fn dihedral(mut self, beta: f64) -> Self {
        self.dihedral = beta;
        self
    }
    /// Uniform arm length ℓ (m).
    pub fn arm_length(mut self, ell: f64) -> Self {
        self.arm_length = ell;
        self
    }
    /// Uniform rotor height above the CoM plane (m), default 0.
    pub fn height(mut self, h: f64) -> Self {
        self.height = h;
        self
    }
    /// Uniform thrust coefficient c_f (N/Hz²).
    pub fn c_f(mut self, c_f: f64) -> Self {
        self.c_f = c_f;
        self
    }
    /// Uniform drag-moment coefficient c_τ (N·m/Hz²).
    pub fn c_tau(mut self, c_tau: f64) -> Self {
        self.c_tau = c_tau;
        self
    }
    /// Uniform input bound ū (Hz²).
    pub fn u_max(mut self, u_max: f64) -> Self {
        self.u_max = u_max;
        self
    }
    /// Spin-direction convention for κ (default [`SpinConvention::PrintedMatrix`]).
    pub fn spin_convention(mut self, spin: SpinConvention) -> Self {
        self.spin = spin;
        self
    }
    /// Override parameters of rotor `rotor_idx` (0-based). Later overrides of the same rotor
    /// replace the fields they set.
    pub fn rotor_override(mut self, rotor_idx: usize, ov: RotorOverride) -> Self {
        self.overrides.push((rotor_idx, ov));
        self
    }
    /// Total mass m (kg).
    pub fn mass(mut self, mass: f64) -> Self {
        self.mass = mass;
        self
    }
    /// Gravity g (m/s²); default 9.81, the thesis's value (Table 2.3 is reproduced with it).
    pub fn gravity(mut self, g: f64) -> Self {
        self.gravity = g;
        self
    }
    /// Inertia matrix J (kg·m², body frame); needed only for dynamics.
    pub fn inertia(mut self, j: Matrix3<f64>) -> Self {
        self.inertia = Some(j);
        self
    }

    /// Validates every parameter and precomputes F and M.
    ///
    /// # Errors
    /// [`ModelError::RotorCount`], [`ModelError::RotorIndex`], [`ModelError::NonFinite`] or
    /// [`ModelError::OutOfRange`] for a malformed parameter (ℓ, c_f, m, g must be > 0; c_τ,
    /// ū ≥ 0; κ = ±1; J symmetric positive definite).
    pub fn build(self) -> Result<Platform, ModelError> {
        let n = self.n_rotors;
        if !(MIN_ROTORS..=MAX_ROTORS).contains(&n) {
            return Err(ModelError::RotorCount {
                n_rotors: n,
                min: MIN_ROTORS,
                max: MAX_ROTORS,
            });
        }
        let mass = positive("mass", self.mass)?;
        let gravity = positive("gravity", self.gravity)?;
        let inertia = match self.inertia {
            Some(j) => Some(validate_inertia(j)?),
            None => None,
        };
        let mut rotors = Vec::with_capacity(n);
        for rotor_idx in 0..n {
            rotors.push(Rotor {
                azimuth: rotor_idx as f64 * std::f64::consts::TAU / n as f64,
                cant: self.cant,
                dihedral: self.dihedral,
                arm_length: self.arm_length,
                height: self.height,
                c_f: self.c_f,
                c_tau: self.c_tau,
                kappa: self.spin.kappa(rotor_idx),
                u_max: self.u_max,
            });
        }
        for (rotor_idx, ov) in &self.overrides {
            let r = rotors.get_mut(*rotor_idx).ok_or(ModelError::RotorIndex {
                rotor_idx: *rotor_idx,
                n_rotors: n,
            })?;
            apply_override(r, ov);
        }
        for r in &mut rotors {
            validate_rotor(r)?;
        }
        Ok(Platform::from_rotors(
            rotors, self.spin, mass, gravity, inertia,
        ))
    }
}

fn apply_override(r: &mut Rotor, ov: &RotorOverride) {
    let set = |dst: &mut f64, v: Option<f64>| {
        if let Some(v) = v {
            *dst = v;
        }
    };
    set(&mut r.azimuth, ov.azimuth);
    set(&mut r.cant, ov.cant);
    set(&mut r.dihedral, ov.dihedral);
    set(&mut r.arm_length, ov.arm_length);
    set(&mut r.height, ov.height);
    set(&mut r.c_f, ov.c_f);
    set(&mut r.c_tau, ov.c_tau);
    set(&mut r.kappa, ov.kappa);
    set(&mut r.u_max, ov.u_max);
}

fn validate_rotor(r: &Rotor) -> Result<(), ModelError> {
    finite("azimuth", r.azimuth)?;
    finite("cant", r.cant)?;
    finite("dihedral", r.dihedral)?;
    positive("arm_length", r.arm_length)?;
    finite("height", r.height)?;
    positive("c_f", r.c_f)?;
    non_negative("c_tau", r.c_tau)?;
    non_negative("u_max", r.u_max)?;
    finite("kappa", r.kappa)?;
    if r.kappa != 1.0 && r.kappa != -1.0 {
        return Err(ModelError::OutOfRange {
            field: "kappa",
            value: r.kappa,
            expected: "exactly +1 or -1",
        });
    }
    // Guard the products below against overflow: F and M must stay finite.
    let scale = r.c_f.max(r.c_tau) * r.u_max.max(1.0) * (1.0 + r.arm_length + r.height.abs());
    if !scale.is_finite() || scale > 1e150 {
        return Err(ModelError::OutOfRange {
            field: "c_f·ū·ℓ",
            value: scale,
            expected: "<= 1e150 (larger values overflow the polytope volumes)",
        });
    }
    Ok(())
}

fn validate_inertia(j: Matrix3<f64>) -> Result<Matrix3<f64>, ModelError> {
    for v in j.iter() {
        finite("inertia", *v)?;
    }
    let asym = (j - j.transpose()).amax();
    if asym > 1e-12 * j.amax().max(f64::MIN_POSITIVE) {
        return Err(ModelError::OutOfRange {
            field: "inertia",
            value: asym,
            expected: "a symmetric matrix",
        });
    }
    let eig = j.symmetric_eigenvalues();
    let min = eig.min();
    if min.is_nan() || min <= 0.0 {
        return Err(ModelError::OutOfRange {
            field: "inertia",
            value: min,
            expected: "positive definite (smallest eigenvalue > 0)",
        });
    }
    Ok(j)
}

/// A validated star-shaped multirotor: rotors, mass, gravity and (optionally) inertia, with the
/// allocation matrices F (3×n, N/Hz²) and M (3×n, N·m/Hz²) of (1.7) precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct Platform {
    rotors: Vec<Rotor>,
    spin: SpinConvention,
    mass: f64,
    gravity: f64,
    inertia: Option<Matrix3<f64>>,
    force: Matrix3xX<f64>,
    moment: Matrix3xX<f64>,
    u_max: DVector<f64>,
}

impl Platform {
    /// Starts a builder for an `n_rotors`-rotor star-shaped platform. Geometry and coefficients
    /// have no defaults (they must be given); height defaults to 0, gravity to 9.81 m/s², the
    /// spin convention to [`SpinConvention::PrintedMatrix`].
    pub fn builder(n_rotors: usize) -> PlatformBuilder {
        PlatformBuilder {
            n_rotors,
            cant: f64::NAN,
            dihedral: 0.0,
            arm_length: f64::NAN,
            height: 0.0,
            c_f: f64::NAN,
            c_tau: f64::NAN,
            u_max: f64::NAN,
            spin: SpinConvention::default(),
            overrides: Vec::new(),
            mass: f64::NAN,
            gravity: 9.81,
            inertia: None,
        }
    }

    fn from_rotors(
        rotors: Vec<Rotor>,
        spin: SpinConvention,
        mass: f64,
        gravity: f64,
        inertia: Option<Matrix3<f64>>,
    ) -> Self {
        let n = rotors.len();
        let mut force = Matrix3xX::zeros(n);
        let mut moment = Matrix3xX::zeros(n);
        for (rotor_idx, r) in rotors.iter().enumerate() {
            let z = rotor_axis(r.azimuth, r.dihedral, r.signed_cant(rotor_idx));
            let p = rotor_position(r.azimuth, r.arm_length, r.height);
            force.set_column(rotor_idx, &(r.c_f * z));
            moment.set_column(rotor_idx, &(r.c_f * p.cross(&z) + r.kappa * r.c_tau * z));
        }
        let u_max = DVector::from_iterator(n, rotors.iter().map(|r| r.u_max));
        Platform {
            rotors,
            spin,
            mass,
            gravity,
            inertia,
            force,
            moment,
            u_max,
        }
    }

    /// Number of rotors n.
    pub fn n_rotors(&self) -> usize {
        self.rotors.len()
    }
    /// The rotors' parameters, in index order.
    pub fn rotors(&self) -> &[Rotor] {
        &self.rotors
    }
    /// Spin convention the platform was built with (overrides of κ may differ from it).
    pub fn spin_convention(&self) -> SpinConvention {
        self.spin
    }
    /// Mass m (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Gravity g (m/s²).
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
    /// Weight m g (N): the hover plane is f_z = m g (2.8).
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }
    /// Inertia J (kg·m², body frame), if given.
    pub fn inertia(&self) -> Option<&Matrix3<f64>> {
        self.inertia.as_ref()
    }
    /// Control force input matrix F (3×n, N/Hz²): `f_c = F u` (1.8).
    pub fn force_matrix(&self) -> &Matrix3xX<f64> {
        &self.force
    }
    /// Control moment input matrix M (3×n, N·m/Hz²): `τ_c = M u` (1.8).
    pub fn moment_matrix(&self) -> &Matrix3xX<f64> {
        &self.moment
    }
    /// Full allocation matrix C = [F; M] (6×n).
    pub fn allocation_matrix(&self) -> Matrix6xX<f64> {
        let n = self.n_rotors();
        let mut c = Matrix6xX::zeros(n);
        c.fixed_rows_mut::<3>(0).copy_from(&self.force);
        c.fixed_rows_mut::<3>(3).copy_from(&self.moment);
        c
    }
    /// Input bounds ū_i (Hz²): 𝒰 = Π_i [0, ū_i].
    pub fn u_max(&self) -> &DVector<f64> {
        &self.u_max
    }
    /// Spinning axes z_Pi (unit columns, body frame).
    pub fn rotor_axes(&self) -> Matrix3xX<f64> {
        let mut z = Matrix3xX::zeros(self.n_rotors());
        for (rotor_idx, r) in self.rotors.iter().enumerate() {
            z.set_column(
                rotor_idx,
                &rotor_axis(r.azimuth, r.dihedral, r.signed_cant(rotor_idx)),
            );
        }
        z
    }
    /// Rotor positions p_i (m, body frame).
    pub fn rotor_positions(&self) -> Matrix3xX<f64> {
        let mut p = Matrix3xX::zeros(self.n_rotors());
        for (rotor_idx, r) in self.rotors.iter().enumerate() {
            p.set_column(
                rotor_idx,
                &rotor_position(r.azimuth, r.arm_length, r.height),
            );
        }
        p
    }

    /// Numerical rank of F (tolerance [`RANK_RTOL`]). rk F = 1 for a collinear platform (α = 0).
    pub fn force_rank(&self) -> usize {
        numerical_rank(
            self.force
                .clone()
                .svd(false, false)
                .singular_values
                .as_slice(),
        )
    }
    /// Numerical rank of M (tolerance [`RANK_RTOL`]).
    pub fn moment_rank(&self) -> usize {
        numerical_rank(
            self.moment
                .clone()
                .svd(false, false)
                .singular_values
                .as_slice(),
        )
    }
    /// Numerical rank of C = [F; M] (tolerance [`RANK_RTOL`], relative to C's largest singular
    /// value after scaling F and M rows to unit norm so that N and N·m are comparable).
    pub fn allocation_rank(&self) -> usize {
        let mut c = self.allocation_matrix();
        let fs = self.force.norm().max(f64::MIN_POSITIVE);
        let ms = self.moment.norm().max(f64::MIN_POSITIVE);
        for mut row in c.fixed_rows_mut::<3>(0).row_iter_mut() {
            row /= fs;
        }
        for mut row in c.fixed_rows_mut::<3>(3).row_iter_mut() {
            row /= ms;
        }
        numerical_rank(c.svd(false, false).singular_values.as_slice())
    }
    /// Full actuation: rk [F; M] = 6 (§2.2). Holds for α ∉ {0} at β = 0 (thesis) and generically.
    pub fn is_fully_actuated(&self) -> bool {
        self.allocation_rank() == 6
    }

    /// The same platform with rotor `rotor_idx` stopped (ū = 0, i.e. its column removed from
    /// every polytope), for rotor-failure analyses.
    ///
    /// # Errors
    /// [`ModelError::RotorIndex`] if the index does not exist.
    pub fn with_stopped_rotor(&self, rotor_idx: usize) -> Result<Platform, ModelError> {
        let n = self.n_rotors();
        if rotor_idx >= n {
            return Err(ModelError::RotorIndex {
                rotor_idx,
                n_rotors: n,
            });
        }
        let mut p = self.clone();
        p.rotors[rotor_idx].u_max = 0.0;
        p.u_max[rotor_idx] = 0.0;
        Ok(p)
    }

    /// The same platform with gravity `g` (m/s²).
    ///
    /// # Errors
    /// [`ModelError::NonFinite`]/[`ModelError::OutOfRange`] unless `g` > 0 and finite.
    pub fn with_gravity(&self, g: f64) -> Result<Platform, ModelError> {
        let mut p = self.clone();
        p.gravity = positive("gravity", g)?;
        Ok(p)
    }

    /// The same platform with mass `m` (kg).
    ///
    /// # Errors
    /// [`ModelError::NonFinite`]/[`ModelError::OutOfRange`] unless `m` > 0 and finite.
    pub fn with_mass(&self, m: f64) -> Result<Platform, ModelError> {
        let mut p = self.clone();
        p.mass = positive("mass", m)?;
        Ok(p)
    }
}

/// Number of singular values above `RANK_RTOL · σ_max`.
pub fn numerical_rank(singular_values: &[f64]) -> usize {
    let smax = singular_values.iter().copied().fold(0.0_f64, f64::max);
    if smax <= 0.0 || !smax.is_finite() {
        return 0;
    }
    singular_values
        .iter()
        .filter(|s| **s > RANK_RTOL * smax)
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;

    #[allow(non_snake_case)]
    #[test]
    fn table_2_1_matrices_match_printed_2_2() {
        // (2.2a)/(2.2b) written out from the thesis, independently of rotor_axis() (one printed
        // typo corrected, see below).
        let a = 0.6_f64;
        let p = presets::table_2_1(a).expect("valid preset");
        let (s, c) = a.sin_cos();
        let h = 3f64.sqrt() / 2.0;
        let cf = 1.5e-3;
        let ct = 4.59e-5;
        let r = cf / ct * 0.385;
        let F = [
            [0.0, h * s, -h * s, 0.0, h * s, -h * s],
            [s, -0.5 * s, -0.5 * s, s, -0.5 * s, -0.5 * s],
            [c, c, c, c, c, c],
        ];
        let M1 = [
            [0.0, h * r * c, h * r * c, 0.0, -h * r * c, -h * r * c],
            [
                -r * c,
                -0.5 * r * c,
                0.5 * r * c,
                r * c,
                0.5 * r * c,
                -0.5 * r * c,
            ],
            [r * s, -r * s, r * s, -r * s, r * s, -r * s],
        ];
        // Thesis typo: (2.2b) prints the last two entries of this row as −√3/2 s_α; (1.7) with
        // κ = (−1)^(i+1) gives +√3/2 s_α, and only then is ker M = Im [I₃ I₃]ᵀ as §2.4 states.
        let M2 = [
            [0.0, -h * s, -h * s, 0.0, h * s, h * s],
            [s, 0.5 * s, -0.5 * s, -s, -0.5 * s, 0.5 * s],
            [c, -c, c, -c, c, -c],
        ];
        for i in 0..3 {
            for j in 0..6 {
                let f = cf * F[i][j];
                let m = ct * (M1[i][j] + M2[i][j]);
                assert!((p.force_matrix()[(i, j)] - f).abs() < 1e-15, "F[{i},{j}]");
                assert!(
                    (p.moment_matrix()[(i, j)] - m).abs() < 1e-15,
                    "M[{i},{j}]: {} vs {m}",
                    p.moment_matrix()[(i, j)]
                );
            }
        }
    }

    #[test]
    fn ranks_follow_section_2_2() {
        let collinear = presets::table_2_1(0.0).expect("valid");
        assert_eq!(collinear.force_rank(), 1);
        assert_eq!(collinear.moment_rank(), 3);
        assert!(!collinear.is_fully_actuated());
        let tilted = presets::table_2_1(0.3).expect("valid");
        assert_eq!(tilted.force_rank(), 3);
        assert!(tilted.is_fully_actuated());
        let sideways = presets::table_2_1(std::f64::consts::FRAC_PI_2).expect("valid");
        assert_eq!(sideways.force_rank(), 2);
    }

    #[test]
    fn spin_conventions_alternate() {
        for i in 0..6 {
            assert_eq!(
                SpinConvention::PrintedMatrix.kappa(i),
                -SpinConvention::Text.kappa(i)
            );
        }
        assert_eq!(SpinConvention::PrintedMatrix.kappa(0), 1.0);
    }

    #[test]
    fn bad_parameters_are_errors() {
        let base = || {
            Platform::builder(6)
                .cant(0.5)
                .arm_length(0.4)
                .c_f(1e-3)
                .c_tau(1e-5)
                .u_max(1e4)
                .mass(2.0)
        };
        assert!(base().build().is_ok());
        assert!(matches!(
            base().cant(f64::NAN).build(),
            Err(ModelError::NonFinite { field: "cant", .. })
        ));
        assert!(matches!(
            base().arm_length(0.0).build(),
            Err(ModelError::OutOfRange {
                field: "arm_length",
                ..
            })
        ));
        assert!(matches!(
            Platform::builder(2).build(),
            Err(ModelError::RotorCount { n_rotors: 2, .. })
        ));
        assert!(matches!(
            base()
                .rotor_override(
                    9,
                    RotorOverride {
                        cant: Some(0.1),
                        ..Default::default()
                    }
                )
                .build(),
            Err(ModelError::RotorIndex { rotor_idx: 9, .. })
        ));
        assert!(matches!(
            base()
                .rotor_override(
                    1,
                    RotorOverride {
                        kappa: Some(0.5),
                        ..Default::default()
                    }
                )
                .build(),
            Err(ModelError::OutOfRange { field: "kappa", .. })
        ));
        assert!(
            base()
                .inertia(Matrix3::from_diagonal_element(-1.0))
                .build()
                .is_err()
        );
        assert!(base().c_f(1e300).u_max(1e300).build().is_err());
    }

    #[test]
    fn override_changes_only_its_rotor() {
        let base = presets::table_2_1(0.5).expect("valid");
        let p = Platform::builder(6)
            .cant(0.5)
            .arm_length(0.385)
            .c_f(1.5e-3)
            .c_tau(4.59e-5)
            .u_max(108.0 * 108.0)
            .mass(3.5)
            .rotor_override(
                2,
                RotorOverride {
                    cant: Some(0.2),
                    ..Default::default()
                },
            )
            .build()
            .expect("valid");
        for j in 0..6 {
            let same = (p.force_matrix().column(j) - base.force_matrix().column(j)).norm() < 1e-15;
            assert_eq!(same, j != 2, "column {j}");
        }
    }
}
