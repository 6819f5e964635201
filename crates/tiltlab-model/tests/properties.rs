//! Property tests of the model crate on bounded random platforms and states: allocation-matrix
//! columns rebuilt independently (explicit rotation matrices) and their norms, the ker M basis of
//! [`Decomposition`], and the rigid-body kinematics against finite differences of the exact
//! flow.
//!
//! Inputs: n ∈ 3..=8, α ∈ [0, π], β ∈ [−π/2, π/2] (edge-biased: 60 % uniform, 10 % exactly at a
//! special value, 30 % within 10^(−12…−1) of one; special α include the cant angles where M loses
//! rank at β = 0), ≤ 2 random per-rotor overrides. Failure seeds are persisted to
//! `tests/proptest-regressions/properties.txt` (see the README there; proptest's default
//! `SourceParallel` finds no `lib.rs` above `tests/` and would fall back to
//! `tests/properties.proptest-regressions`).

#![allow(clippy::unwrap_used)]

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use tiltlab_model::dynamics::{
    self, ExternalWrench, QuatState, RigidBody, euler_derivative, quat_derivative,
    rotation_from_euler, rotation_from_quaternion,
};
use tiltlab_model::{Decomposition, EulerState, Platform, RotorOverride};
use tiltlab_testkit::{Spec, SpecSpace};

const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/properties.txt"
);

/// [`tiltlab_testkit::config`] with this file's failure seeds.
fn config(cases: u32) -> ProptestConfig {
    tiltlab_testkit::config(REGRESSIONS, cases)
}

/// Hybrid comparison of matrices/vectors given as slices: `|got − want| ≤ atol + rtol·|want|`
/// entrywise; NaN equals NaN. The message names the index, both values and the difference.
fn close_all(
    what: &str,
    got: &[f64],
    want: &[f64],
    rtol: f64,
    atol: f64,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(got.len(), want.len(), "{}: lengths differ", what);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        if g.is_nan() && w.is_nan() {
            continue;
        }
        let diff = (g - w).abs();
        let tol = atol + rtol * w.abs().max(g.abs());
        prop_assert!(
            diff <= tol,
            "{}[{}]: got {:e}, want {:e}, |diff| = {:e} > tol {:e}",
            what,
            i,
            g,
            w,
            diff,
            tol
        );
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------
// Strategies (`tiltlab-testkit`: the model's platform space, with a drawn rotor height, a mass
// of 3.5 kg and overrides of every field, the azimuth included)
// ------------------------------------------------------------------------------------------

fn spec() -> impl Strategy<Value = Spec> {
    tiltlab_testkit::spec(SpecSpace::model())
}

// ------------------------------------------------------------------------------------------
// Properties
// ------------------------------------------------------------------------------------------

/// Column i of F and M rebuilt from explicit rotation matrices (nalgebra `Rotation3`, not
/// `rotor_axis`): `z_i = R_z(az) R_y(β_i) R_x((−1)^i α_i) e₃`, `p_i = ℓ_i R_z(az) e₁ + h_i e₃`,
/// `F e_i = c_f z_i`, `M e_i = c_f p_i × z_i + κ_i c_τ z_i` (1.7, 3.1); with the norms
/// `|F e_i| = c_f` and `|M e_i| = sqrt(c_f²|p×z|² + c_τ² + 2κ c_f c_τ (p×z)·z)` (the cross term
/// vanishes identically, p×z ⊥ z, and is kept to check exactly the stated formula).
fn prop_columns(s: &Spec) -> Result<(), TestCaseError> {
    let p = s.platform();
    let (f, m) = (p.force_matrix(), p.moment_matrix());
    let axes = p.rotor_axes();
    let pos = p.rotor_positions();
    for (i, r) in p.rotors().iter().enumerate() {
        let sign = if i % 2 == 0 { -1.0 } else { 1.0 }; // (−1)^(i+1-based)
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), r.azimuth)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), r.dihedral)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), sign * r.cant);
        let z = rot * Vector3::z();
        let pi = Rotation3::from_axis_angle(&Vector3::z_axis(), r.azimuth)
            * (Vector3::x() * r.arm_length)
            + Vector3::z() * r.height;
        close_all(
            &format!("z_{i}"),
            axes.column(i).as_slice(),
            z.as_slice(),
            0.0,
            1e-15,
        )?;
        close_all(
            &format!("p_{i}"),
            pos.column(i).as_slice(),
            pi.as_slice(),
            0.0,
            1e-15,
        )?;
        let fi = z * r.c_f;
        let pz = pi.cross(&z);
        let mi = pz * r.c_f + z * (r.kappa * r.c_tau);
        close_all(
            &format!("F e_{i}"),
            f.column(i).as_slice(),
            fi.as_slice(),
            0.0,
            1e-15 * r.c_f,
        )?;
        let mscale = r.c_f * (r.arm_length + r.height.abs()) + r.c_tau;
        close_all(
            &format!("M e_{i}"),
            m.column(i).as_slice(),
            mi.as_slice(),
            0.0,
            1e-15 * mscale,
        )?;
        close_all(
            &format!("|F e_{i}|"),
            &[f.column(i).norm()],
            &[r.c_f],
            1e-14,
            0.0,
        )?;
        let norm2 = r.c_f * r.c_f * pz.norm_squared()
            + r.c_tau * r.c_tau
            + 2.0 * r.kappa * r.c_f * r.c_tau * pz.dot(&z);
        close_all(
            &format!("|M e_{i}|"),
            &[m.column(i).norm()],
            &[norm2.sqrt()],
            1e-13,
            1e-15 * mscale,
        )?;
        prop_assert!(r.kappa == 1.0 || r.kappa == -1.0, "κ_{} = {}", i, r.kappa);
    }
    Ok(())
}

/// `Decomposition::new`: [A B] orthonormal, B of width n − rk M, ‖M B‖ ≤ RANK_RTOL‑level
/// residual, H = F B, and `split` gives u = u_A + u_B with M u_B ≈ 0 and u_A ⊥ u_B.
///
/// Tolerance of ‖M B‖: B holds the eigenvectors of MᵀM whose singular values fall below the
/// rank threshold `RANK_RTOL · σ₁`, so ‖M b‖ ≤ RANK_RTOL · σ₁ for an exact eigenvector, plus
/// the eigenvector error (~ε σ₁²/gap, with gap ≥ σ_r² − σ_{r+1}², times σ₁) — bounded here by
/// `1e3 ε σ₁ (σ₁/σ_r)²`, σ_r the smallest singular value kept in the rank.
fn prop_decomposition(s: &Spec, u_frac: [f64; 8]) -> Result<(), TestCaseError> {
    let p = s.platform();
    let n = p.n_rotors();
    let d = Decomposition::new(&p);
    let m = DMatrix::from_fn(3, n, |i, j| p.moment_matrix()[(i, j)]);
    let mut sv: Vec<f64> = m
        .clone()
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    let rank = d.moment_rank;
    prop_assert_eq!(rank, p.moment_rank());
    prop_assert_eq!(d.B.ncols(), n - rank, "width of B");
    prop_assert_eq!(d.A.ncols(), rank, "width of A");
    let full = DMatrix::from_fn(n, n, |i, j| {
        if j < rank {
            d.A[(i, j)]
        } else {
            d.B[(i, j - rank)]
        }
    });
    let gram = full.transpose() * &full;
    close_all(
        "[A B]ᵀ[A B]",
        gram.as_slice(),
        DMatrix::<f64>::identity(n, n).as_slice(),
        0.0,
        1e-12,
    )?;
    let s1 = sv[0];
    let sr = if rank > 0 { sv[rank - 1] } else { s1 };
    let eps = f64::EPSILON;
    let tol = tiltlab_model::platform::RANK_RTOL * s1 + 1e3 * eps * s1 * (s1 / sr).powi(2);
    let mb = &m * &d.B;
    prop_assert!(
        mb.amax() <= tol,
        "‖M B‖ = {:e} > {:e} (σ = {:?}, rank {})",
        mb.amax(),
        tol,
        sv,
        rank
    );
    let f = DMatrix::from_fn(3, n, |i, j| p.force_matrix()[(i, j)]);
    let h = &f * &d.B;
    close_all(
        "H = F B",
        d.H.as_slice(),
        h.as_slice(),
        0.0,
        1e-15 * f.amax().max(1e-300),
    )?;
    let u: Vec<f64> = (0..n).map(|k| u_frac[k] * p.u_max()[k]).collect();
    let (ua, ub) = d.split(&u).expect("length n");
    let sum: Vec<f64> = ua.iter().zip(&ub).map(|(a, b)| a + b).collect();
    let umax = p.u_max().amax().max(1.0);
    close_all("u_A + u_B", &sum, &u, 0.0, 1e-12 * umax)?;
    let tau_b = &m * DVector::from_column_slice(&ub);
    prop_assert!(
        tau_b.amax() <= tol * umax * (n as f64),
        "M u_B = {:e}",
        tau_b.amax()
    );
    let dot: f64 = ua.iter().zip(&ub).map(|(a, b)| a * b).sum();
    prop_assert!(
        dot.abs() <= 1e-12 * umax * umax * n as f64,
        "u_A·u_B = {:e}",
        dot
    );
    prop_assert!(d.split(&u[..n - 1]).is_none());
    Ok(())
}

fn unit_quaternion(q: [f64; 4]) -> Option<UnitQuaternion<f64>> {
    let q = Quaternion::new(q[0], q[1], q[2], q[3]);
    (q.norm() > 0.1).then(|| UnitQuaternion::from_quaternion(q))
}

fn body() -> RigidBody {
    RigidBody::new(
        3.5,
        Matrix3::new(0.11, 0.01, 0.0, 0.01, 0.12, 0.005, 0.0, 0.005, 0.2),
        9.81,
    )
    .expect("valid body")
}

/// `quat_derivative`'s q̇ = ½ q∘[0; ω] against finite differences of the *exact* flow of the
/// body-rate kinematics, q(t) = q(0) ∘ exp(½ ω t) (nalgebra `from_scaled_axis`), central, step h:
/// error O(h²|ω|³) + rounding ε/h. Then one tiny explicit step with the analytic q̇ forward and
/// backward: (R(q + h q̇) − R(q − h q̇))/2h = Ṙ = R [ω]×. And v̇, ω̇ against (1.17c–d) evaluated
/// with nalgebra's quaternion rotation and an LU solve with J.
fn prop_quaternion_kinematics(
    q: [f64; 4],
    omega: [f64; 3],
    u_frac: [f64; 6],
    f_ext: [f64; 3],
    tau_ext: [f64; 3],
) -> Result<(), TestCaseError> {
    let Some(uq) = unit_quaternion(q) else {
        return Err(TestCaseError::reject("quaternion too short"));
    };
    let p = tiltlab_model::presets::hexarotor_table_2_1_params(0.6, 0.2).expect("valid");
    let b = body();
    let w = Vector3::from(omega);
    let u: Vec<f64> = u_frac.iter().map(|x| x * p.u_max()[0]).collect();
    let ext = ExternalWrench {
        force_world: Vector3::from(f_ext),
        moment_body: Vector3::from(tau_ext),
    };
    let x = QuatState {
        p: Vector3::new(1.0, -2.0, 3.0),
        v: Vector3::new(0.3, 0.1, -0.2),
        q: *uq.quaternion(),
        omega: w,
    };
    let d = quat_derivative(&p, &b, &x, &u, &ext).expect("length 6");
    // Exact flow, central difference.
    let h = 1e-5;
    let fwd = uq * UnitQuaternion::from_scaled_axis(w * h);
    let bwd = uq * UnitQuaternion::from_scaled_axis(-w * h);
    let fd = (fwd.quaternion() - bwd.quaternion()) / (2.0 * h);
    let scale = 1.0 + w.norm().powi(3);
    close_all(
        "q̇ vs exact flow",
        d.q.coords.as_slice(),
        fd.coords.as_slice(),
        0.0,
        1e-8 * scale,
    )?;
    // One tiny step with the analytic q̇, both directions: Ṙ = R [ω]×.
    let r = rotation_from_quaternion(&x.q);
    close_all(
        "R(q) vs nalgebra",
        r.as_slice(),
        uq.to_rotation_matrix().matrix().as_slice(),
        0.0,
        1e-14,
    )?;
    let rp = rotation_from_quaternion(&(x.q + d.q * h));
    let rm = rotation_from_quaternion(&(x.q - d.q * h));
    let rdot = (rp - rm) / (2.0 * h);
    close_all(
        "Ṙ vs R[ω]×",
        rdot.as_slice(),
        (r * w.cross_matrix()).as_slice(),
        0.0,
        1e-8 * scale,
    )?;
    // Translational and rotational parts.
    let (fc, tc) = dynamics::control_wrench(&p, &u).expect("length 6");
    let vdot = (uq * fc + ext.force_world) / b.mass() - Vector3::z() * b.gravity();
    let rhs = tc + ext.moment_body - w.cross(&(b.inertia() * w));
    let wdot = b.inertia().lu().solve(&rhs).expect("J invertible");
    close_all("ṗ = v", d.p.as_slice(), x.v.as_slice(), 0.0, 0.0)?;
    close_all("v̇", d.v.as_slice(), vdot.as_slice(), 1e-12, 1e-12)?;
    close_all(
        "ω̇",
        d.omega.as_slice(),
        wdot.as_slice(),
        1e-10,
        1e-10 * (1.0 + rhs.norm()),
    )?;
    Ok(())
}

/// Euler-angle form: `rotation_from_euler` equals nalgebra's `from_euler_angles(φ, θ, ψ)` (ZYX),
/// and `euler_derivative`'s δ̇ = W(δ)⁻¹ω equals the central finite difference of the Euler angles
/// of the exact flow R(t) = R(δ) exp(t[ω]×); v̇ and ω̇ agree with the quaternion form.
fn prop_euler_kinematics(delta: [f64; 3], omega: [f64; 3]) -> Result<(), TestCaseError> {
    let p = tiltlab_model::presets::hexarotor_table_2_1_params(0.6, 0.2).expect("valid");
    let b = body();
    let dl = Vector3::from(delta);
    let w = Vector3::from(omega);
    let r = rotation_from_euler(&dl);
    let rn = Rotation3::from_euler_angles(dl.x, dl.y, dl.z);
    close_all(
        "R(δ) vs nalgebra",
        r.as_slice(),
        rn.matrix().as_slice(),
        0.0,
        1e-14,
    )?;
    let x = EulerState {
        p: Vector3::zeros(),
        v: Vector3::zeros(),
        delta: dl,
        omega: w,
    };
    let u = [3000.0, 5000.0, 4000.0, 6000.0, 2000.0, 7000.0];
    let d = euler_derivative(&p, &b, &x, &u, &ExternalWrench::default()).expect("no gimbal lock");
    let h = 1e-6;
    let angles = |t: f64| {
        let rt = rn * Rotation3::from_scaled_axis(w * t);
        let (roll, pitch, yaw) = rt.euler_angles();
        Vector3::new(roll, pitch, yaw)
    };
    let (ap, am) = (angles(h), angles(-h));
    // Unwrap ±2π jumps of roll/yaw across the branch cut.
    let mut diff = ap - am;
    for k in [0, 2] {
        if diff[k] > PI {
            diff[k] -= 2.0 * PI;
        } else if diff[k] < -PI {
            diff[k] += 2.0 * PI;
        }
    }
    let fd = diff / (2.0 * h);
    let cth = dl.y.cos();
    let scale = (1.0 + w.norm()).powi(3) / (cth * cth * cth);
    close_all(
        "δ̇ vs finite differences",
        d.delta.as_slice(),
        fd.as_slice(),
        0.0,
        1e-7 * scale,
    )?;
    let uq = UnitQuaternion::from_rotation_matrix(&rn);
    let xq = QuatState {
        p: x.p,
        v: x.v,
        q: *uq.quaternion(),
        omega: w,
    };
    let dq = quat_derivative(&p, &b, &xq, &u, &ExternalWrench::default()).expect("length 6");
    close_all(
        "v̇ Euler vs quaternion",
        d.v.as_slice(),
        dq.v.as_slice(),
        0.0,
        1e-12,
    )?;
    close_all(
        "ω̇ Euler vs quaternion",
        d.omega.as_slice(),
        dq.omega.as_slice(),
        0.0,
        1e-12,
    )?;
    Ok(())
}

proptest! {
    #![proptest_config(config(256))]

    /// F/M columns rebuilt from rotation matrices; |F e_i| = c_f; |M e_i| formula.
    #[test]
    fn allocation_columns_and_norms(s in spec()) {
        prop_columns(&s)?;
    }

    /// ker M basis: orthonormal, complementary to A, M B ≈ 0, H = F B, split consistent.
    #[test]
    fn decomposition_kernel_is_kernel(s in spec(), u in prop::array::uniform8(0.0..1.0f64)) {
        prop_decomposition(&s, u)?;
    }

    /// Quaternion kinematics = finite differences of the exact flow; Ṙ = R[ω]×; v̇, ω̇.
    #[test]
    fn quaternion_derivative_matches_finite_differences(
        q in prop::array::uniform4(-1.0..1.0f64),
        omega in prop::array::uniform3(-10.0..10.0f64),
        u in prop::array::uniform6(0.0..1.0f64),
        f_ext in prop::array::uniform3(-20.0..20.0f64),
        tau_ext in prop::array::uniform3(-2.0..2.0f64),
    ) {
        prop_quaternion_kinematics(q, omega, u, f_ext, tau_ext)?;
    }

    /// Euler kinematics = finite differences of the Euler angles of the exact flow (|θ| ≤ 1.2).
    #[test]
    fn euler_derivative_matches_finite_differences(
        delta in (-3.0..3.0f64, -1.2..1.2f64, -3.0..3.0f64).prop_map(|(a, b, c)| [a, b, c]),
        omega in prop::array::uniform3(-5.0..5.0f64),
    ) {
        prop_euler_kinematics(delta, omega)?;
    }
}

// ------------------------------------------------------------------------------------------
// Arbitrary f64s: an Err or a value, never a panic
// ------------------------------------------------------------------------------------------

fn weird() -> BoxedStrategy<f64> {
    prop_oneof![
        3 => prop::sample::select(vec![
            f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 5e-324, 1e-310,
            f64::MIN_POSITIVE, 1e-300, 1e300, -1e300, f64::MAX, 1e150, 1e-150, 1.0, -1.0,
        ]),
        2 => prop::num::f64::ANY,
        3 => -10.0..10.0f64,
    ]
    .boxed()
}

proptest! {
    #![proptest_config(config(256))]

    /// Builder, decomposition, wrench and dynamics with arbitrary f64s: never a panic.
    #[test]
    fn arbitrary_f64_inputs_never_panic(
        n in 0usize..=10,
        v in prop::array::uniform10(weird()),
        j in prop::array::uniform9(weird()),
        state in prop::array::uniform13(weird()),
        u in prop::collection::vec(weird(), 0..=10),
    ) {
        let p = Platform::builder(n)
            .cant(v[0])
            .dihedral(v[1])
            .arm_length(v[2])
            .height(v[3])
            .c_f(v[4])
            .c_tau(v[5])
            .u_max(v[6])
            .mass(v[7])
            .gravity(v[8])
            .rotor_override(n / 2, RotorOverride { cant: Some(v[9]), ..RotorOverride::default() })
            .build();
        let jm = Matrix3::from_row_slice(&j);
        let body = RigidBody::new(v[7], jm, v[8]);
        let _ = Platform::builder(6)
            .cant(0.3)
            .arm_length(0.4)
            .c_f(1e-3)
            .c_tau(1e-5)
            .u_max(1e4)
            .mass(1.0)
            .inertia(jm)
            .build();
        if let Ok(p) = &p {
            let d = Decomposition::new(p);
            let _ = d.split(&u);
            let _ = p.force_rank() + p.moment_rank() + p.allocation_rank();
            let _ = dynamics::control_wrench(p, &u);
            let _ = p.with_stopped_rotor(n / 3);
            if let Ok(b) = &body {
                let _ = dynamics::clamped_wrench(p, b, &u);
                let xq = QuatState {
                    p: Vector3::new(state[0], state[1], state[2]),
                    v: Vector3::new(state[3], state[4], state[5]),
                    q: Quaternion::new(state[6], state[7], state[8], state[9]),
                    omega: Vector3::new(state[10], state[11], state[12]),
                };
                let _ = quat_derivative(p, b, &xq, &u, &ExternalWrench::default());
                let xe = EulerState {
                    p: xq.p,
                    v: xq.v,
                    delta: Vector3::new(state[6], state[7], state[8]),
                    omega: xq.omega,
                };
                let _ = euler_derivative(p, b, &xe, &u, &ExternalWrench::default());
            }
        }
        let _ = tiltlab_model::presets::star_table_2_1_params(n, v[0], v[1]);
    }
}
