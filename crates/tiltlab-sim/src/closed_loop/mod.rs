//! The sampled-data closed loop of thesis §4.5: a plant integrated finely, a controller at its
//! own rate with zero-order hold, delayed and noisy measurements, saturated inputs, wind and
//! ground contact — and the performance indexes of Table 4.2.
//!
//! # Timeline
//!
//! The plant (the quaternion model (1.17) with the aerodynamic force of [`crate::wind`]) is
//! integrated by [`Rk4`] with the step `plant_dt`. At every sampling instant t_k = k T_s
//! (T_s = 1/`rate_hz`, a multiple of `plant_dt`) the loop
//!
//! 1. takes the true plant state of time t_k − t_f (t_f = `delay_s`, a multiple of `plant_dt`;
//!    before the start the initial state), adds Gaussian noise of the configured variances
//!    (Table 4.1: on p, v, δ and ω; the quaternion is rebuilt from the noisy δ) → [`Measurement`];
//! 2. calls [`Controller::update`], which returns the *unsaturated* command u_cmd;
//! 3. holds u = clamp(u_cmd, 0, ū) until t_{k+1} (zero-order hold);
//! 4. evaluates the indexes of docs/decisions.md at t_k on the **true** state:
//!    e_p = ‖p − p_r‖ (m), e_a = 2 arccos |q · q_r| (rad), u_n = ‖u‖ (Hz², applied input) and
//!    u_e = max(0, maxᵢ (u_cmd,i − ūᵢ)) (Hz², from the unsaturated command);
//! 5. checks the divergence envelope ([`Envelope`]); a run that leaves it stops and reports the
//!    time and the violated bound ([`Divergence`]).
//!
//! # Ground contact
//!
//! The ground is the plane z = 0 of 𝓕_W (z up). A body at or below it whose vertical
//! acceleration would point down is *parked*: the ground reaction cancels gravity and the
//! landing gear holds it (all state derivatives zero — no penetration, perfectly inelastic, no
//! sliding). It lifts off as soon as the net vertical force is upward (the ground never pulls
//! down). After each step a body below the plane is put back on it with its downward velocity
//! removed.
//!
//! Everything a run needs is in [`LoopConfig`]; the random streams come from

mod config;
mod outcome;
mod plant;
#[cfg(test)]
mod tests;

pub use config::{Envelope, LoopConfig, NoiseVariances, SensorConfig};
pub use outcome::{Divergence, DivergenceReason, RunIndexes, RunOutcome, TraceSample};
pub use plant::PLANT_STATE;

use nalgebra::{UnitQuaternion, Vector3};
use tiltlab_model::Platform;
use tiltlab_model::dynamics::{QuatState, RigidBody};

use crate::Rk4;
use crate::controller::{Controller, Measurement};
use crate::error::SimError;
use crate::rng::{Purpose, Stream};
use crate::wind::Wind;
use config::multiple_of;
use outcome::Accumulator;
use plant::{Plant, normalise_and_ground, pack, unpack};

/// ZYX Euler angles of a unit quaternion, with ψ unwrapped to the branch nearest `psi_prev`.
pub fn euler_from_quaternion(q: &UnitQuaternion<f64>, psi_prev: f64) -> Vector3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let phi = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
    let theta = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
    let psi = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
    let tau = std::f64::consts::TAU;
    let psi = psi + tau * ((psi_prev - psi) / tau).round();
    Vector3::new(phi, theta, psi)
}

/// Unit quaternion of ZYX Euler angles: q = q_z(ψ) ∘ q_y(θ) ∘ q_x(φ).
pub fn quaternion_from_euler(delta: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(delta.x, delta.y, delta.z)
}

/// Attitude error e_a = 2 arccos |q · q_r| (rad), the geodesic distance on SO(3).
pub fn attitude_error(q: &UnitQuaternion<f64>, q_r: &UnitQuaternion<f64>) -> f64 {
    let d = q.coords.dot(&q_r.coords).abs().min(1.0);
    2.0 * d.acos()
}

/// Draws the noisy, delayed measurement.
fn measure(
    t: f64,
    stamp: f64,
    s: &QuatState,
    noise: &NoiseVariances,
    sd: &NoiseSd,
    stream: &mut Stream,
    psi_prev: f64,
) -> Measurement {
    let q = UnitQuaternion::from_quaternion(s.q);
    let mut p = s.p;
    let mut v = s.v;
    let mut delta = euler_from_quaternion(&q, psi_prev);
    let mut omega = s.omega;
    let mut q_meas = q;
    if !noise.is_zero() {
        for i in 0..3 {
            p[i] += sd.p[i] * stream.normal();
        }
        for i in 0..3 {
            delta[i] += sd.delta[i] * stream.normal();
        }
        for i in 0..3 {
            v[i] += sd.v[i] * stream.normal();
        }
        for i in 0..3 {
            omega[i] += sd.omega[i] * stream.normal();
        }
        q_meas = quaternion_from_euler(&delta);
    }
    Measurement {
        t,
        stamp,
        p,
        v,
        delta,
        q: q_meas,
        omega,
    }
}

/// Standard deviations in SI units (rad for angles).
struct NoiseSd {
    p: [f64; 3],
    delta: [f64; 3],
    v: [f64; 3],
    omega: [f64; 3],
}

impl NoiseSd {
    fn new(n: &NoiseVariances) -> Self {
        let d = std::f64::consts::PI / 180.0;
        NoiseSd {
            p: n.p_m2.map(f64::sqrt),
            delta: n.delta_deg2.map(|x| x.sqrt() * d),
            v: n.v_m2_s2.map(f64::sqrt),
            omega: n.omega_deg2_s2.map(|x| x.sqrt() * d),
        }
    }
}

/// Runs one closed loop from t = 0 to `config.t_end`.
///
/// `reference(t)` returns the reference position p_r (m) and attitude q_r used for the indexes
/// (and the trace); the controller holds its own copy of the reference. `seed` and `run` select
/// the random streams ([`Purpose::MeasurementNoise`], [`Purpose::Turbulence`]).
///
/// A divergence is a value in the outcome, not an error.
///
/// # Errors
/// [`SimError::BadConfig`] for an invalid configuration, a platform without inertia or a
/// controller whose input count differs from the platform's rotor count.
pub fn run<C, R>(
    platform: &Platform,
    controller: &mut C,
    reference: R,
    config: &LoopConfig,
    seed: u64,
    run: u64,
) -> Result<RunOutcome, SimError>
where
    C: Controller + ?Sized,
    R: Fn(f64) -> (Vector3<f64>, UnitQuaternion<f64>),
{
    config.validate()?;
    let n = platform.n_rotors();
    if controller.n_inputs() != n {
        return Err(SimError::BadConfig {
            field: "controller.n_inputs (must equal the platform's rotor count)",
            value: controller.n_inputs() as f64,
        });
    }
    let body = RigidBody::of_platform(platform).map_err(|_| SimError::BadConfig {
        field: "platform.inertia (the platform needs mass and inertia)",
        value: f64::NAN,
    })?;
    let dt = config.plant_dt;
    let steps_per_sample = multiple_of("rate", 1.0 / config.sensors.rate_hz, dt)?;
    let delay_steps = multiple_of("delay", config.sensors.delay_s, dt)?;
    let ts = steps_per_sample as f64 * dt;
    let total_steps = (config.t_end / dt).round() as u64;

    let mut noise_stream = Stream::new(seed, run, Purpose::MeasurementNoise);
    let mut wind = Wind::new(&config.wind, Stream::new(seed, run, Purpose::Turbulence))?;
    let sd = NoiseSd::new(&config.sensors.noise);
    let u_max: Vec<f64> = platform.u_max().iter().copied().collect();

    let mut x = pack(&config.initial);
    // Ring buffer of past true states for the delay: history[k % len] = state at step k.
    let hist_len = delay_steps + 1;
    let mut history = vec![x; hist_len];
    let mut u_cmd = vec![0.0; n];
    let mut u = vec![0.0; n];
    let mut rk4 = Rk4::<PLANT_STATE>::new();
    let mut psi_meas = 0.0;
    let mut psi_true = 0.0;
    let mut psi_ref = 0.0;

    let mut acc = Accumulator::default();
    let mut trace = Vec::new();
    let mut divergence = None;
    let mut sample_idx: u64 = 0;

    let mut step: u64 = 0;
    'outer: while step <= total_steps {
        let t = step as f64 * dt;
        if step.is_multiple_of(steps_per_sample as u64) {
            // 1. measurement of the delayed true state.
            let delayed_step = step.saturating_sub(delay_steps as u64);
            let xs = unpack(&history[(delayed_step % hist_len as u64) as usize]);
            let stamp = delayed_step as f64 * dt;
            let meas = measure(
                t,
                stamp,
                &xs,
                &config.sensors.noise,
                &sd,
                &mut noise_stream,
                psi_meas,
            );
            psi_meas = meas.delta.z;
            // 2. controller.
            if let Err(e) = controller.update(&meas, ts, &mut u_cmd) {
                divergence = Some(Divergence {
                    t,
                    reason: DivergenceReason::Controller,
                    detail: e.to_string(),
                });
                break 'outer;
            }
            if let Some(bad) = u_cmd.iter().find(|v| !v.is_finite()) {
                divergence = Some(Divergence {
                    t,
                    reason: DivergenceReason::Controller,
                    detail: format!("non-finite command {bad}"),
                });
                break 'outer;
            }
            // 3. saturation and zero-order hold.
            let mut u_e: f64 = 0.0;
            let mut saturated = false;
            for i in 0..n {
                u_e = u_e.max(u_cmd[i] - u_max[i]);
                u[i] = if config.saturate {
                    let c = u_cmd[i].clamp(0.0, u_max[i]);
                    saturated |= c != u_cmd[i];
                    c
                } else {
                    u_cmd[i]
                };
            }
            // 4. indexes on the true state.
            let s = unpack(&x);
            let q = UnitQuaternion::from_quaternion(s.q);
            let (p_r, q_r) = reference(t);
            let e_p = (s.p - p_r).norm();
            let e_a = attitude_error(&q, &q_r);
            let u_n = u.iter().map(|v| v * v).sum::<f64>().sqrt();
            // 5. envelope.
            let env = &config.envelope;
            let bad = [
                (
                    e_p > env.max_position_error_m,
                    DivergenceReason::PositionError,
                    e_p,
                ),
                (
                    s.v.norm() > env.max_speed_m_s,
                    DivergenceReason::Speed,
                    s.v.norm(),
                ),
                (
                    s.omega.norm() > env.max_rate_rad_s,
                    DivergenceReason::Rate,
                    s.omega.norm(),
                ),
                (
                    e_a > env.max_attitude_error_rad,
                    DivergenceReason::AttitudeError,
                    e_a,
                ),
            ]
            .into_iter()
            .find(|(b, _, _)| *b);
            if let Some((_, reason, value)) = bad {
                divergence = Some(Divergence {
                    t,
                    reason,
                    detail: format!("{value}"),
                });
                break 'outer;
            }
            acc.add(e_p, e_a, u_n, u_e.max(0.0), saturated);
            if config.record_every > 0 && sample_idx.is_multiple_of(config.record_every as u64) {
                let delta = euler_from_quaternion(&q, psi_true);
                psi_true = delta.z;
                let delta_r = euler_from_quaternion(&q_r, psi_ref);
                psi_ref = delta_r.z;
                trace.push(TraceSample {
                    t,
                    p: s.p,
                    p_r,
                    delta,
                    delta_r,
                    e_p,
                    e_a,
                    u_n,
                    u_e: u_e.max(0.0),
                    wind: wind.velocity(t, &s.p),
                });
            }
            sample_idx += 1;
        }
        if step == total_steps {
            break;
        }
        // Plant step.
        let plant = Plant {
            platform,
            body: &body,
            u: &u,
            wind: &wind,
            ground: config.ground_contact,
        };
        if let Err(e) = rk4.step(&plant, t, &mut x, dt) {
            divergence = Some(Divergence {
                t,
                reason: DivergenceReason::Integrator,
                detail: e.to_string(),
            });
            break;
        }
        normalise_and_ground(&mut x, config.ground_contact);
        let s = unpack(&x);
        wind.advance(t, dt, &s.p, &s.v);
        step += 1;
        history[(step % hist_len as u64) as usize] = x;
    }
    Ok(RunOutcome {
        indexes: acc.finish(),
        divergence,
        trace,
        final_state: unpack(&x),
    })
}
