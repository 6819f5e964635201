//! The Clarabel LMI building block (feature `sdp`): Clarabel's scaled-triangle convention, a
//! 3×3 Lyapunov LMI for a stable system (checked by eigenvalues), and infeasible LMIs reported
//! as a status.
#![cfg(feature = "sdp")]

use nalgebra::{DMatrix, Matrix2, Matrix3};
use tiltlab_contraction::ContractionError;
use tiltlab_contraction::metric::symmetric_eigenvalues;
use tiltlab_contraction::sdp::{LmiProgram, SdpSettings, SdpStatus, lyapunov_sdp};

fn m2(a: f64, b: f64, c: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[a, b, b, c])
}

#[test]
fn sdp_off_diagonal_entries_follow_clarabels_scaled_triangle() {
    // min y  s.t. [[y, 1], [1, y]] ⪰ 0  →  y = 1 (a wrong √2 scaling would give √2 or 1/√2).
    let mut prog = LmiProgram::new(1).expect("program");
    prog.set_cost(&[1.0]).expect("cost");
    prog.add_lmi(m2(0.0, 1.0, 0.0), vec![(0, m2(1.0, 0.0, 1.0))])
        .expect("block");
    let sol = prog.solve(&SdpSettings::default()).expect("solve");
    assert_eq!(sol.status, SdpStatus::Solved);
    assert!((sol.y[0] - 1.0).abs() < 1e-6, "{sol:?}");
    // max y  s.t. [[1, y], [y, 2]] ⪰ 0  →  y = √2 (y enters off the diagonal only).
    let mut prog = LmiProgram::new(1).expect("program");
    prog.set_cost(&[-1.0]).expect("cost");
    prog.add_lmi(m2(1.0, 0.0, 2.0), vec![(0, m2(0.0, 1.0, 0.0))])
        .expect("block");
    let sol = prog.solve(&SdpSettings::default()).expect("solve");
    assert_eq!(sol.status, SdpStatus::Solved);
    assert!((sol.y[0] - 2f64.sqrt()).abs() < 1e-6, "{sol:?}");
    println!(
        "2×2 LMI: {} iterations, {:?} (clarabel), {:?} (wall)",
        sol.iterations, sol.solve_time, sol.wall_time
    );
}

#[test]
fn sdp_bad_programs_are_refused() {
    assert!(matches!(
        LmiProgram::new(0),
        Err(ContractionError::Dimension { .. })
    ));
    let mut prog = LmiProgram::new(2).expect("program");
    assert!(matches!(
        prog.set_cost(&[1.0]),
        Err(ContractionError::Dimension { .. })
    ));
    assert!(matches!(
        prog.add_lmi(m2(1.0, 0.0, 1.0), vec![(2, m2(1.0, 0.0, 1.0))]),
        Err(ContractionError::Dimension { .. })
    ));
    assert!(matches!(
        prog.add_lmi(m2(1.0, 0.0, 1.0), vec![(0, DMatrix::identity(3, 3))]),
        Err(ContractionError::Dimension { .. })
    ));
    let asym = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, 1.0]);
    assert!(matches!(
        prog.add_lmi(asym, vec![]),
        Err(ContractionError::BadParameter { .. })
    ));
    assert!(matches!(
        prog.add_lmi(m2(f64::NAN, 0.0, 1.0), vec![]),
        Err(ContractionError::BadParameter { .. })
    ));
    // No constraints yet.
    assert!(matches!(
        prog.solve(&SdpSettings::default()),
        Err(ContractionError::BadParameter { .. })
    ));
    let bad = SdpSettings {
        tolerance: 0.0,
        ..SdpSettings::default()
    };
    assert!(lyapunov_sdp(&Matrix2::<f64>::identity(), 0.0, 0.0, &bad).is_err());
    assert!(
        lyapunov_sdp(
            &Matrix2::<f64>::identity(),
            0.0,
            -1.0,
            &SdpSettings::default()
        )
        .is_err()
    );
}

#[test]
fn sdp_lyapunov_lmi_of_a_stable_system_is_solved_and_checks_out() {
    let a = stable_a();
    let lambda = 0.3;
    let sol = lyapunov_sdp(&a, lambda, 1e-3, &SdpSettings::default()).expect("solve");
    println!(
        "3×3 Lyapunov LMI: {:?}, t = {:.4}, {} iterations, {:?} (clarabel), {:?} (wall)",
        sol.status, sol.condition_bound, sol.iterations, sol.solve_time, sol.wall_time
    );
    assert_eq!(sol.status, SdpStatus::Solved);
    let p = sol.p.expect("P");
    println!("P = {p:.4}");
    assert!((p - p.transpose()).amax() == 0.0);
    let ev_p = symmetric_eigenvalues(&p);
    assert!(ev_p[0] >= 1.0 - 1e-6, "P ⪰ I: {ev_p:?}");
    assert!(
        ev_p[2] <= sol.condition_bound * (1.0 + 1e-6),
        "P ⪯ tI: {ev_p:?}"
    );
    let lyap = a.transpose() * p + p * a;
    let ev = symmetric_eigenvalues(&lyap);
    println!("eig(AᵀP + PA) = {ev:?}");
    assert!(ev[2] < 0.0, "AᵀP + PA ≺ 0: {ev:?}");
    let ev_rate = symmetric_eigenvalues(&(lyap + p * (2.0 * lambda)));
    assert!(
        ev_rate[2] <= -1e-3 * (1.0 - 1e-4),
        "rate λ with margin: {ev_rate:?}"
    );
}

#[test]
fn sdp_infeasible_lyapunov_lmis_are_a_status() {
    // Unstable A: no constant metric makes it contract.
    let unstable = Matrix3::new(0.2, 1.0, 0.0, 0.0, -1.0, 2.0, 0.0, 0.0, -2.0);
    let sol = lyapunov_sdp(&unstable, 0.0, 1e-3, &SdpSettings::default()).expect("solve");
    println!(
        "unstable A: {:?} after {} iterations, {:?}",
        sol.status, sol.iterations, sol.solve_time
    );
    assert!(sol.status.is_infeasible(), "{:?}", sol.status);
    assert_eq!(sol.status, SdpStatus::PrimalInfeasible);
    assert!(sol.p.is_none() && sol.condition_bound.is_nan());
    // Stable A, but a rate beyond its slowest mode: AᵀP + PA ⪯ −2λP needs Re eig(A) < −λ.
    let a = stable_a();
    let slowest = a
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let lambda_feasible = -slowest - 0.05;
    let lambda_infeasible = -slowest + 0.05;
    let ok = lyapunov_sdp(&a, lambda_feasible, 0.0, &SdpSettings::default()).expect("solve");
    let bad = lyapunov_sdp(&a, lambda_infeasible, 0.0, &SdpSettings::default()).expect("solve");
    println!(
        "max Re eig(A) = {slowest:.4}: λ = {lambda_feasible:.4} → {:?} (t = {:.1}), λ = {lambda_infeasible:.4} → {:?}",
        ok.status, ok.condition_bound, bad.status
    );
    assert!(ok.status.is_solved(), "{:?}", ok.status);
    assert!(bad.status.is_infeasible(), "{:?}", bad.status);
}

/// Stable and non-normal: ẋ = A x with a cyclic coupling; its slowest eigenvalue is ≈ −0.48.
fn stable_a() -> Matrix3<f64> {
    Matrix3::new(-1.0, 4.0, 0.0, 0.0, -2.0, 5.0, 0.1, 0.0, -3.0)
}
