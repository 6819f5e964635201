//! The plant of the loop: the quaternion rigid body (1.17) with the held input, the wind force
//! and the ground contact, as an [`OdeSystem`] on the packed state.

use nalgebra::{Quaternion, Vector3};
use tiltlab_model::Platform;
use tiltlab_model::dynamics::{ExternalWrench, QuatState, RigidBody, quat_derivative};

use crate::system::{OdeSystem, RhsError};
use crate::wind::Wind;

/// Size of the plant state: p (3), v (3), q = (η, ε) (4), ω (3).
pub const PLANT_STATE: usize = 13;

pub(super) fn pack(s: &QuatState) -> [f64; PLANT_STATE] {
    [
        s.p.x, s.p.y, s.p.z, s.v.x, s.v.y, s.v.z, s.q.w, s.q.i, s.q.j, s.q.k, s.omega.x, s.omega.y,
        s.omega.z,
    ]
}

pub(super) fn unpack(x: &[f64; PLANT_STATE]) -> QuatState {
    QuatState {
        p: Vector3::new(x[0], x[1], x[2]),
        v: Vector3::new(x[3], x[4], x[5]),
        q: Quaternion::new(x[6], x[7], x[8], x[9]),
        omega: Vector3::new(x[10], x[11], x[12]),
    }
}

/// The plant of one step: model, held input, wind, ground.
pub(super) struct Plant<'a> {
    pub(super) platform: &'a Platform,
    pub(super) body: &'a RigidBody,
    pub(super) u: &'a [f64],
    pub(super) wind: &'a Wind,
    pub(super) ground: bool,
}

impl OdeSystem<PLANT_STATE> for Plant<'_> {
    fn rhs(
        &self,
        t: f64,
        x: &[f64; PLANT_STATE],
        dx: &mut [f64; PLANT_STATE],
    ) -> Result<(), RhsError> {
        let s = unpack(x);
        let r = tiltlab_model::dynamics::rotation_from_quaternion(&s.q);
        let ext = ExternalWrench {
            force_world: self.wind.force(t, &s.p, &s.v, &r),
            moment_body: Vector3::zeros(),
        };
        let d = quat_derivative(self.platform, self.body, &s, self.u, &ext)
            .map_err(|_| RhsError::Domain { what: "input size" })?;
        if self.ground && s.p.z <= 0.0 && s.v.z <= 0.0 && d.v.z <= 0.0 {
            *dx = [0.0; PLANT_STATE];
            return Ok(());
        }
        *dx = pack(&d);
        Ok(())
    }
}

pub(super) fn normalise_and_ground(x: &mut [f64; PLANT_STATE], ground: bool) {
    let qn = (x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9]).sqrt();
    if qn > 0.0 {
        for xi in &mut x[6..10] {
            *xi /= qn;
        }
    }
    if ground && x[2] < 0.0 {
        x[2] = 0.0;
        if x[5] < 0.0 {
            x[5] = 0.0;
        }
    }
}
