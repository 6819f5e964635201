//! Rigid-body dynamics of the platform as pure functions: Euler-angle form (1.12) and quaternion
//! form (1.17), with an optional external wrench (wind, contact; used by the simulation harness).
//!
//! ```text
//! ṗ = v                                   (1.12a)/(1.17a)    p, v in 𝓕_W (m, m/s)
//! δ̇ = W(δ)⁻¹ ω                            (1.12b)            δ = (φ, θ, ψ), R = R_z(ψ) R_y(θ) R_x(φ)
//! q̇ = ½ q ∘ [0; ω]                        (1.15)             q = [η; ε], body → world
//! m v̇ = −m g e₃ + R F u + f_ext           (1.12c)/(1.17c)    f_ext in 𝓕_W (N)
//! J ω̇ = −ω × J ω + M u + τ_ext            (1.12d)/(1.17d)    ω, τ_ext in 𝓕_B (rad/s, N·m)
//! ```
//!
//! Thesis typos handled here: (1.12c) writes `m ṗ` for `m v̇`; (1.17b) expands ½ q∘[0; ω] with
//! `η I₃ − [ε]×`, while the product (1.14) gives `η I₃ + [ε]×` as in (1.16). The code follows
//! (1.14)–(1.16).

use nalgebra::{Matrix3, Quaternion, Vector3};

use crate::{ModelError, platform::Platform, positive};

/// |cos θ| below which the Euler-angle kinematics (1.12b) is reported as singular.
pub const GIMBAL_LOCK_TOL: f64 = 1e-9;

/// Mass properties and gravity of the rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    mass: f64,
    inertia: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
    gravity: f64,
}

impl RigidBody {
    /// Validated rigid body: mass (kg) > 0, inertia (kg·m², body frame) symmetric positive
    /// definite, gravity (m/s²) > 0.
    ///
    /// # Errors
    /// [`ModelError::NonFinite`] or [`ModelError::OutOfRange`].
    pub fn new(mass: f64, inertia: Matrix3<f64>, gravity: f64) -> Result<Self, ModelError> {
        let mass = positive("mass", mass)?;
        let gravity = positive("gravity", gravity)?;
        let probe = Platform::builder(3)
            .cant(0.0)
            .arm_length(1.0)
            .c_f(1.0)
            .c_tau(0.0)
            .u_max(0.0)
            .mass(mass)
            .inertia(inertia)
            .build()?;
        let inertia = *probe.inertia().ok_or(ModelError::OutOfRange {
            field: "inertia",
            value: f64::NAN,
            expected: "a symmetric positive definite matrix",
        })?;
        let inertia_inv = inertia.try_inverse().ok_or(ModelError::OutOfRange {
            field: "inertia",
            value: inertia.determinant(),
            expected: "an invertible matrix",
        })?;
        Ok(RigidBody {
            mass,
            inertia,
            inertia_inv,
            gravity,
        })
    }

    /// The rigid body of a platform built with an inertia.
    ///
    /// # Errors
    /// [`ModelError::OutOfRange`] with field `inertia` if the platform has none.
    pub fn of_platform(platform: &Platform) -> Result<Self, ModelError> {
        let j = platform.inertia().ok_or(ModelError::OutOfRange {
            field: "inertia",
            value: f64::NAN,
            expected: "an inertia given to the platform builder",
        })?;
        RigidBody::new(platform.mass(), *j, platform.gravity())
    }

    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Inertia J (kg·m², body frame).
    pub fn inertia(&self) -> &Matrix3<f64> {
        &self.inertia
    }
    /// Gravity (m/s²).
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
}

/// External wrench acting on the body: force in 𝓕_W (N), moment in 𝓕_B (N·m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExternalWrench {
    /// Force in the world frame (N).
    pub force_world: Vector3<f64>,
    /// Moment about the CoM in the body frame (N·m).
    pub moment_body: Vector3<f64>,
}

/// State (1.10): position p (m, 𝓕_W), velocity v (m/s, 𝓕_W), Euler angles δ = (φ, θ, ψ) (rad,
/// ZYX: R = R_z(ψ) R_y(θ) R_x(φ)), angular velocity ω (rad/s, 𝓕_B). Also used for derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EulerState {
    /// Position (m), world frame.
    pub p: Vector3<f64>,
    /// Velocity (m/s), world frame.
    pub v: Vector3<f64>,
    /// Roll, pitch, yaw (rad).
    pub delta: Vector3<f64>,
    /// Angular velocity (rad/s), body frame.
    pub omega: Vector3<f64>,
}

/// State (1.13): position, velocity (𝓕_W), unit quaternion q = [η; ε] (body → world, stored as
/// nalgebra `Quaternion { w: η, i, j, k: ε }`), angular velocity ω (𝓕_B). Also used for
/// derivatives (then q holds q̇, not a unit quaternion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuatState {
    /// Position (m), world frame.
    pub p: Vector3<f64>,
    /// Velocity (m/s), world frame.
    pub v: Vector3<f64>,
    /// Attitude quaternion (or its derivative).
    pub q: Quaternion<f64>,
    /// Angular velocity (rad/s), body frame.
    pub omega: Vector3<f64>,
}

impl QuatState {
    /// At rest at `p` with identity attitude.
    pub fn at_rest(p: Vector3<f64>) -> Self {
        QuatState {
            p,
            v: Vector3::zeros(),
            q: Quaternion::identity(),
            omega: Vector3::zeros(),
        }
    }
}

/// Rotation matrix R(δ) = R_z(ψ) R_y(θ) R_x(φ) (body → world).
pub fn rotation_from_euler(delta: &Vector3<f64>) -> Matrix3<f64> {
    let (sphi, cphi) = delta.x.sin_cos();
    let (sth, cth) = delta.y.sin_cos();
    let (spsi, cpsi) = delta.z.sin_cos();
    Matrix3::new(
        cpsi * cth,
        cpsi * sth * sphi - spsi * cphi,
        cpsi * sth * cphi + spsi * sphi,
        spsi * cth,
        spsi * sth * sphi + cpsi * cphi,
        spsi * sth * cphi - cpsi * sphi,
        -sth,
        cth * sphi,
        cth * cphi,
    )
}

/// W(δ) of (1.11): ω = W(δ) δ̇.
pub fn euler_rate_matrix(delta: &Vector3<f64>) -> Matrix3<f64> {
    let (sphi, cphi) = delta.x.sin_cos();
    let (sth, cth) = delta.y.sin_cos();
    Matrix3::new(
        1.0,
        0.0,
        -sth,
        0.0,
        cphi,
        cth * sphi,
        0.0,
        -sphi,
        cth * cphi,
    )
}

/// Rotation matrix R(q) (body → world) of a quaternion, normalised first.
pub fn rotation_from_quaternion(q: &Quaternion<f64>) -> Matrix3<f64> {
    let n = q.norm();
    let (w, x, y, z) = if n > 0.0 {
        (q.w / n, q.i / n, q.j / n, q.k / n)
    } else {
        (1.0, 0.0, 0.0, 0.0)
    };
    Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// Body-frame control wrench `(f_c, τ_c) = (F u, M u)` (1.8), allocation-free.
///
/// # Errors
/// [`ModelError::Dimension`] if `u.len() != n`.
pub fn control_wrench(
    platform: &Platform,
    u: &[f64],
) -> Result<(Vector3<f64>, Vector3<f64>), ModelError> {
    let n = platform.n_rotors();
    if u.len() != n {
        return Err(ModelError::Dimension {
            field: "u",
            got: u.len(),
            expected: n,
        });
    }
    let f = platform.force_matrix();
    let m = platform.moment_matrix();
    let mut fc = Vector3::zeros();
    let mut tc = Vector3::zeros();
    for (k, uk) in u.iter().enumerate() {
        fc += f.column(k) * *uk;
        tc += m.column(k) * *uk;
    }
    Ok((fc, tc))
}

fn translational(
    body: &RigidBody,
    r: &Matrix3<f64>,
    fc: &Vector3<f64>,
    ext: &ExternalWrench,
) -> Vector3<f64> {
    (r * fc + ext.force_world) / body.mass - Vector3::new(0.0, 0.0, body.gravity)
}

fn rotational(
    body: &RigidBody,
    omega: &Vector3<f64>,
    tc: &Vector3<f64>,
    ext: &ExternalWrench,
) -> Vector3<f64> {
    body.inertia_inv * (tc + ext.moment_body - omega.cross(&(body.inertia * omega)))
}

/// Time derivative of the Euler-angle state (1.12) under inputs `u` (Hz²) and `ext`.
///
/// # Errors
/// [`ModelError::Dimension`] for a wrong `u`; [`ModelError::GimbalLock`] when |cos θ| <
/// [`GIMBAL_LOCK_TOL`] (W(δ) is singular there).
pub fn euler_derivative(
    platform: &Platform,
    body: &RigidBody,
    x: &EulerState,
    u: &[f64],
    ext: &ExternalWrench,
) -> Result<EulerState, ModelError> {
    let (fc, tc) = control_wrench(platform, u)?;
    let cth = x.delta.y.cos();
    if cth.abs() < GIMBAL_LOCK_TOL {
        return Err(ModelError::GimbalLock {
            pitch: x.delta.y,
            tolerance: GIMBAL_LOCK_TOL,
        });
    }
    let (sphi, cphi) = x.delta.x.sin_cos();
    let tth = x.delta.y.tan();
    // W(δ)⁻¹ in closed form.
    let winv = Matrix3::new(
        1.0,
        sphi * tth,
        cphi * tth,
        0.0,
        cphi,
        -sphi,
        0.0,
        sphi / cth,
        cphi / cth,
    );
    let r = rotation_from_euler(&x.delta);
    Ok(EulerState {
        p: x.v,
        v: translational(body, &r, &fc, ext),
        delta: winv * x.omega,
        omega: rotational(body, &x.omega, &tc, ext),
    })
}

/// Time derivative of the quaternion state (1.17) under inputs `u` (Hz²) and `ext`. The
/// attitude is normalised before use; q̇ = ½ q ∘ [0; ω] (1.15).
///
/// # Errors
/// [`ModelError::Dimension`] for a wrong `u`.
pub fn quat_derivative(
    platform: &Platform,
    body: &RigidBody,
    x: &QuatState,
    u: &[f64],
    ext: &ExternalWrench,
) -> Result<QuatState, ModelError> {
    let (fc, tc) = control_wrench(platform, u)?;
    let r = rotation_from_quaternion(&x.q);
    let w = Quaternion::new(0.0, x.omega.x, x.omega.y, x.omega.z);
    Ok(QuatState {
        p: x.v,
        v: translational(body, &r, &fc, ext),
        q: (x.q * w) * 0.5,
        omega: rotational(body, &x.omega, &tc, ext),
    })
}

/// The wrench the rotors apply to a body clamped at rest (thesis §3.3.1's Gazebo experiment,
/// docs/decisions.md, "Validation by simulation"): evaluate the free dynamics (1.17) at rest with
/// identity attitude and read back `f = m (v̇ + g e₃)` and `τ = J ω̇` (body frame).
///
/// # Errors
/// [`ModelError::Dimension`] for a wrong `u`.
pub fn clamped_wrench(
    platform: &Platform,
    body: &RigidBody,
    u: &[f64],
) -> Result<(Vector3<f64>, Vector3<f64>), ModelError> {
    let d = quat_derivative(
        platform,
        body,
        &QuatState::at_rest(Vector3::zeros()),
        u,
        &ExternalWrench::default(),
    )?;
    let f = body.mass * (d.v + Vector3::new(0.0, 0.0, body.gravity));
    let tau = body.inertia * d.omega;
    Ok((f, tau))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;

    fn body() -> RigidBody {
        RigidBody::new(
            3.5,
            Matrix3::from_diagonal(&Vector3::new(0.11, 0.12, 0.2)),
            9.81,
        )
        .expect("valid")
    }

    #[test]
    fn euler_and_quaternion_forms_agree() {
        let p = presets::hexarotor_table_2_1_params(0.4, 0.1).expect("valid");
        let b = body();
        let delta = Vector3::new(0.2, -0.3, 1.1);
        let omega = Vector3::new(0.3, -0.2, 0.5);
        let u = [4000.0, 5000.0, 3000.0, 6000.0, 4500.0, 2000.0];
        let xe = EulerState {
            p: Vector3::new(1.0, 2.0, 3.0),
            v: Vector3::new(0.1, 0.2, -0.3),
            delta,
            omega,
        };
        let r = rotation_from_euler(&delta);
        let uq = nalgebra::UnitQuaternion::from_matrix(&r);
        let xq = QuatState {
            p: xe.p,
            v: xe.v,
            q: *uq.quaternion(),
            omega,
        };
        let de = euler_derivative(&p, &b, &xe, &u, &ExternalWrench::default()).expect("ok");
        let dq = quat_derivative(&p, &b, &xq, &u, &ExternalWrench::default()).expect("ok");
        assert!((de.v - dq.v).norm() < 1e-12);
        assert!((de.omega - dq.omega).norm() < 1e-12);
        // Ṙ = R [ω]× from both parametrisations, by finite differences of R.
        let h = 1e-7;
        let r_e = rotation_from_euler(&(delta + de.delta * h));
        let r_q = rotation_from_quaternion(&(xq.q + dq.q * h));
        let rdot_expected = r * omega.cross_matrix();
        assert!(((r_e - r) / h - rdot_expected).amax() < 1e-5);
        assert!(((r_q - r) / h - rdot_expected).amax() < 1e-5);
    }

    #[test]
    fn hover_is_equilibrium_and_wrench_reads_back() {
        let p = presets::table_2_1(0.5).expect("valid");
        let b = body();
        // All rotors equal: zero moment (B = [I I]ᵀ), force along z.
        let u_h = b.mass() * b.gravity() / (6.0 * 1.5e-3 * 0.5f64.cos());
        let u = [u_h; 6];
        let d = quat_derivative(
            &p,
            &b,
            &QuatState::at_rest(Vector3::zeros()),
            &u,
            &ExternalWrench::default(),
        )
        .expect("ok");
        assert!(d.v.norm() < 1e-12 && d.omega.norm() < 1e-9, "{d:?}");
        let (f, tau) = clamped_wrench(&p, &b, &u).expect("ok");
        let (fc, tc) = control_wrench(&p, &u).expect("ok");
        assert!((f - fc).norm() < 1e-12 && (tau - tc).norm() < 1e-12);
    }

    #[test]
    fn gimbal_lock_and_dimension_are_errors() {
        let p = presets::table_2_1(0.5).expect("valid");
        let b = body();
        let x = EulerState {
            delta: Vector3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0),
            ..Default::default()
        };
        assert!(matches!(
            euler_derivative(&p, &b, &x, &[0.0; 6], &ExternalWrench::default()),
            Err(ModelError::GimbalLock { .. })
        ));
        assert!(matches!(
            control_wrench(&p, &[0.0; 5]),
            Err(ModelError::Dimension {
                got: 5,
                expected: 6,
                ..
            })
        ));
    }

    #[test]
    fn external_wrench_enters_linearly() {
        let p = presets::table_2_1(0.5).expect("valid");
        let b = body();
        let x = QuatState::at_rest(Vector3::zeros());
        let ext = ExternalWrench {
            force_world: Vector3::new(3.5, 0.0, 0.0),
            moment_body: Vector3::new(0.0, 0.0, 0.2),
        };
        let d0 = quat_derivative(&p, &b, &x, &[0.0; 6], &ExternalWrench::default()).expect("ok");
        let d1 = quat_derivative(&p, &b, &x, &[0.0; 6], &ext).expect("ok");
        assert!(((d1.v - d0.v) - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-14);
        assert!(((d1.omega - d0.omega) - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-12);
    }
}
