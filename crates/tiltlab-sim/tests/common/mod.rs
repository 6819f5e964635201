//! Reference systems shared by the integration tests, the benchmark and the timing test.

#![allow(dead_code)]

use nalgebra::{Matrix3, Quaternion, Vector3};
use tiltlab_model::{
    ExternalWrench, Platform, QuatState, RigidBody, dynamics::quat_derivative, presets,
};
use tiltlab_sim::{OdeSystem, RhsError};

/// Torque-free rigid body on the tiltlab-model quaternion dynamics (1.17): rotors off, gravity
/// cancelled by the external force m g e₃, state packed as `[p (3), v (3), q = (η, ε) (4), ω (3)]`.
pub struct FreeRigidBody {
    pub platform: Platform,
    pub body: RigidBody,
    pub ext: ExternalWrench,
}

impl FreeRigidBody {
    /// The Ch. 4 platform with a tri-axial inertia `j` (kg·m²) so that the body tumbles.
    pub fn ch4_with_inertia(j: Matrix3<f64>) -> Self {
        let platform = presets::ch4_platform().expect("preset");
        let body = RigidBody::new(platform.mass(), j, platform.gravity()).expect("body");
        let ext = ExternalWrench {
            force_world: Vector3::new(0.0, 0.0, body.mass() * body.gravity()),
            moment_body: Vector3::zeros(),
        };
        FreeRigidBody {
            platform,
            body,
            ext,
        }
    }

    /// Rotational kinetic energy ½ ωᵀ J ω (J).
    pub fn energy(&self, x: &[f64; 13]) -> f64 {
        let w = omega(x);
        0.5 * w.dot(&(self.body.inertia() * w))
    }

    /// |J ω| (N·m·s); the angular momentum is constant in 𝓕_W, so its body-frame norm is too.
    pub fn momentum_norm(&self, x: &[f64; 13]) -> f64 {
        (self.body.inertia() * omega(x)).norm()
    }

    /// Angular momentum in the world frame R(q) J ω.
    pub fn momentum_world(&self, x: &[f64; 13]) -> Vector3<f64> {
        let q = Quaternion::new(x[6], x[7], x[8], x[9]);
        tiltlab_model::dynamics::rotation_from_quaternion(&q) * (self.body.inertia() * omega(x))
    }
}

fn omega(x: &[f64; 13]) -> Vector3<f64> {
    Vector3::new(x[10], x[11], x[12])
}

/// The tumbling initial state: at the origin, identity attitude, ω = (0.3, 4.0, 0.5) rad/s (near
/// the intermediate axis of diag(0.11, 0.14, 0.20), so the motion is a strong tumble).
pub fn tumbling_state() -> [f64; 13] {
    let mut x = [0.0; 13];
    x[6] = 1.0;
    x[10] = 0.3;
    x[11] = 4.0;
    x[12] = 0.5;
    x
}

/// Tri-axial inertia used by the tumbling tests (kg·m²).
pub fn tumbling_inertia() -> Matrix3<f64> {
    Matrix3::new(0.11, 0.0, 0.0, 0.0, 0.14, 0.0, 0.0, 0.0, 0.20)
}

impl OdeSystem<13> for FreeRigidBody {
    fn rhs(&self, _t: f64, x: &[f64; 13], dx: &mut [f64; 13]) -> Result<(), RhsError> {
        let state = QuatState {
            p: Vector3::new(x[0], x[1], x[2]),
            v: Vector3::new(x[3], x[4], x[5]),
            q: Quaternion::new(x[6], x[7], x[8], x[9]),
            omega: omega(x),
        };
        let u = [0.0; 6];
        let d =
            quat_derivative(&self.platform, &self.body, &state, &u, &self.ext).map_err(|_| {
                RhsError::Domain {
                    what: "quat_derivative rejected its inputs",
                }
            })?;
        dx[0..3].copy_from_slice(d.p.as_slice());
        dx[3..6].copy_from_slice(d.v.as_slice());
        dx[6] = d.q.w;
        dx[7] = d.q.i;
        dx[8] = d.q.j;
        dx[9] = d.q.k;
        dx[10..13].copy_from_slice(d.omega.as_slice());
        Ok(())
    }
}

/// |q| of a packed state.
pub fn quat_norm(x: &[f64; 13]) -> f64 {
    (x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9]).sqrt()
}

/// Least-squares slope of log(err) against log(h): the observed order of convergence.
pub fn fitted_order(hs: &[f64], errs: &[f64]) -> f64 {
    let n = hs.len() as f64;
    let lx: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let ly: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}
