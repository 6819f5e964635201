//! Property tests of the metrics' invariances on bounded random platforms: spin convention
//! (property 7), rigid rotation by k·2π/n (8) and relabelling the rotors (8b) change no metric.
//!
//! Each property runs twice: the default test *rejects* (skips) cases that hit the known-bug
//! error variants and degenerate inputs (`common::Mode::SkipKnownBugs`), and its `*_strict`
//! twin counts them as failures. A strict twin that still fails stays `#[ignore]`d with the
//! reason, and beside it a `*_pinned` test asserts today's behaviour at the documented
//! degenerate input, so a change of that behaviour (a fix included) turns it red.
//!
//! Failure seeds: `tests/proptest-regressions/properties_metrics.txt` (committed, a copy of the seeds that the
//! single `properties.rs` replayed for every property before the split, so each property still
//! replays them all; see the README there).

#![allow(clippy::unwrap_used)]

mod common;

use std::f64::consts::TAU;

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use tiltlab_model::{RotorOverride, SpinConvention};
use tiltlab_polytope::hull::MERGE_STEPS;
use tiltlab_polytope::{Method, Metric, evaluate, zero_moment_polytope};

use common::*;
use tiltlab_testkit::G;

/// Where proptest stores this file's failure seeds (committed, see the directory's README).
const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/proptest-regressions/properties_metrics.txt"
);

/// [`tiltlab_testkit::config`] with this file's failure seeds.
fn config(cases: u32) -> ProptestConfig {
    tiltlab_testkit::config(REGRESSIONS, cases)
}

// ------------------------------------------------------------------------------------------
// Property bodies (each run by a default test and a strict twin)
// ------------------------------------------------------------------------------------------

/// Per-metric absolute tolerances for metric comparisons (rotation, relabelling, convention):
/// a displacement δ = √3 · max(FLAT_RTOL, largest hull merge distance) · force scale, to the
/// metric's power. Two equivalent platforms may differ by that much: a polytope within
/// `FLAT_RTOL · scale` of flat may be stored flat for one and solid for the other, and the hull
/// route merges points up to `hull::MERGE_STEPS` · scale apart, keeping an arbitrary point of each
/// cluster (found: max f_z differing by 5.5e-6 N at scale 22 N on a hull-built n = 8 F_B). For tilt
/// angles, the angle δ subtends at the hover sphere, δ/mg rad (at least 1e-6°).
fn metric_atol(m: Metric, force_scale: f64, weight: f64) -> f64 {
    let merge = MERGE_STEPS.iter().copied().fold(FLAT_RTOL, f64::max);
    let f = 3f64.sqrt() * merge * force_scale;
    match m {
        Metric::VF | Metric::VFB | Metric::VFBh | Metric::VDome => f * force_scale * force_scale,
        Metric::AFBh => f * force_scale,
        Metric::TiltBestDeg | Metric::TiltAllDeg => (f / weight).to_degrees().max(1e-6),
        _ => f,
    }
}

/// Compares two `evaluate(.., &Metric::ALL)` rows. Tilt angles: NaN ("upright hover infeasible")
/// equals an angle within 1e-6° of 0 — the platform then sits exactly on the feasibility boundary
/// (e.g. α = 0 puts the z-axis in a facet of F_B) and rounding decides the side.
/// In [`Mode::SkipKnownBugs`], when F_B is flat for either platform the metrics read off the flat
/// polygon's vertices (r_o, f_z max, hover margin, tilts) are skipped: known bug B4, the 2-D hull
/// `hull_2d` can drop an extreme vertex (report).
fn metrics_equal(
    what: &str,
    a: &[f64],
    b: &[f64],
    force_scale: f64,
    weight: f64,
    mode: Mode,
) -> Result<(), TestCaseError> {
    let vfb = Metric::ALL
        .iter()
        .position(|m| *m == Metric::VFB)
        .expect("V_FB is a metric");
    let flat_floor = FLAT_RTOL * force_scale.powi(3);
    let flat = a[vfb] <= flat_floor || b[vfb] <= flat_floor;
    for ((m, x), y) in Metric::ALL.iter().zip(a).zip(b) {
        let vertex_metric = matches!(
            m,
            Metric::RO
                | Metric::FzMax
                | Metric::HoverMargin
                | Metric::TiltBestDeg
                | Metric::TiltAllDeg
        );
        if mode == Mode::SkipKnownBugs && flat && vertex_metric {
            continue;
        }
        if matches!(m, Metric::TiltBestDeg | Metric::TiltAllDeg)
            && ((x.is_nan() && y.abs() <= 1e-6) || (y.is_nan() && x.abs() <= 1e-6))
        {
            continue;
        }
        close(
            &format!("{what}: {m}"),
            *x,
            *y,
            1e-9,
            metric_atol(*m, force_scale, weight),
        )?;
    }
    Ok(())
}

/// Property 7: every metric is the same under `SpinConvention::PrintedMatrix` and `::Text`.
/// With `same_rank_only`, cases where rk M differs between the conventions are rejected (the
/// isolated rank-drop angles, where the invariance provably fails, see the report).
fn prop_spin_convention(s: &Spec, same_rank_only: bool, mode: Mode) -> Result<(), TestCaseError> {
    let printed = Spec {
        spin: SpinConvention::PrintedMatrix,
        ..s.clone()
    }
    .platform();
    let text = Spec {
        spin: SpinConvention::Text,
        ..s.clone()
    }
    .platform();
    if same_rank_only {
        prop_assume!(
            printed.moment_rank() == text.moment_rank(),
            "rank-drop angle: rk M differs between conventions"
        );
    }
    skip_ill_conditioned(&printed, mode)?;
    skip_ill_conditioned(&text, mode)?;
    skip_degenerate_fb(&[&printed, &text], mode)?;
    let a = built(
        evaluate(&printed, Method::Exact, &Metric::ALL),
        mode,
        "printed",
    )?;
    let b = built(evaluate(&text, Method::Exact, &Metric::ALL), mode, "text")?;
    metrics_equal("κ convention", &a, &b, s.force_scale(), s.mass * G, mode)
}

/// 8. Rotating the platform: every rotor's azimuth + k·2π/n. An azimuth override moves the rotor
///    *with* its index-bound cant sign (−1)^i and κ, so this is a rigid rotation about e₃ of the
///    whole platform (F → R F, M → R M, ker M unchanged, F_B → R F_B), for odd n as well: there
///    the (−1)^i pattern has a "seam" (rotors n and 1 share a sign) and the seam rotates with the
///    platform. Every metric is invariant under rotations about e₃. For even n and even k the
///    rotated platform is also the original with relabelled rotors (F's columns permuted),
///    checked too.
fn prop_rotation(s: &Spec, k: usize, mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let n = s.n;
    let k = k % n;
    let shift = k as f64 * TAU / n as f64;
    let mut b = s.builder();
    for (i, r) in p.rotors().iter().enumerate() {
        b = b.rotor_override(
            i,
            RotorOverride {
                azimuth: Some(r.azimuth + shift),
                ..RotorOverride::default()
            },
        );
    }
    let q = b.build().expect("valid");
    skip_ill_conditioned(&p, mode)?;
    skip_degenerate_fb(&[&p, &q], mode)?;
    if n.is_multiple_of(2) && k.is_multiple_of(2) && s.overrides.is_empty() {
        let (fp, fq) = (p.force_matrix(), q.force_matrix());
        for i in 0..n {
            let j = (i + k) % n;
            let d = (fq.column(i) - fp.column(j)).amax();
            prop_assert!(
                d <= 1e-12 * s.c_f,
                "column {} ≠ original column {}: {:e}",
                i,
                j,
                d
            );
        }
    }
    let a = built(evaluate(&p, Method::Exact, &Metric::ALL), mode, "original")?;
    let c = built(evaluate(&q, Method::Exact, &Metric::ALL), mode, "rotated")?;
    metrics_equal("rotation", &a, &c, s.force_scale(), s.mass * G, mode)
}

/// 8b. Relabelling: rotor i of the new platform gets every parameter of original rotor
///     (i + k) mod n (azimuth, signed cant via the cant override, κ, ...). Same physical
///     platform, so the same metrics: the algorithms do not depend on rotor order.
fn prop_relabel(s: &Spec, k: usize, mode: Mode) -> Result<(), TestCaseError> {
    let p = s.platform();
    let q = relabelled(s.builder(), &p, k);
    skip_ill_conditioned(&p, mode)?;
    skip_degenerate_fb(&[&p, &q], mode)?;
    let a = built(evaluate(&p, Method::Exact, &Metric::ALL), mode, "original")?;
    let c = built(
        evaluate(&q, Method::Exact, &Metric::ALL),
        mode,
        "relabelled",
    )?;
    metrics_equal("relabelling", &a, &c, s.force_scale(), s.mass * G, mode)
}

// ------------------------------------------------------------------------------------------
// The properties
// ------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(64))]

    /// 8. Rigid rotation by k·2π/n changes no metric.
    #[test]
    fn rotation_by_multiples_of_2pi_over_n_changes_no_metric(
        s in spec(3..=8, false, Overrides::NoKappa),
        k in 1usize..8,
    ) {
        prop_rotation(&s, k, Mode::SkipKnownBugs)?;
    }

    /// 8b. Relabelling the rotors changes no metric.
    #[test]
    fn relabelling_rotors_changes_no_metric(s in spec(3..=8, false, Overrides::Any), k in 1usize..8) {
        prop_relabel(&s, k, Mode::SkipKnownBugs)?;
    }

    /// 7, on the domain where it provably holds: β = 0, uniform rotors (ū overrides, stopped
    /// rotors included). There M's column i is `a σ_i e₃ − b e_θ,i` with
    /// `a = −c_f ℓ sin α + ε c_τ cos α`, `b = c_f ℓ cos α + ε c_τ sin α` (ε = ±1 the convention),
    /// so ker M = {Σσ_i u_i = 0, Σ u_i e_θ,i = 0} does not depend on ε unless a or b vanishes —
    /// which happens for one convention only, at `tan α = ±c_τ/(c_f ℓ)` or
    /// `cot α = ±c_τ/(c_f ℓ)`; those cases (rk M differs) are rejected here. Counterexample found
    /// there: n = 3, ℓ = 0.1, c_f = 5e-4, c_τ = 1.577e-4, α = atan(c_τ/(c_f ℓ)) = 1.2638: F_B = {0}
    /// (printed) vs a segment up to f_z = 9.53 N (text).
    #[test]
    fn spin_convention_changes_no_metric_at_beta_zero(s in spec(3..=8, true, Overrides::UMaxOnly)) {
        prop_spin_convention(&s, true, Mode::SkipKnownBugs)?;
    }

    /// 7, as the SPEC states it (every platform). FAILS for β ≠ 0, see the report:
    /// e.g. Table 2.1, α = 0.5, β = 0.3 rad: V_FB = 20250.52 (printed) vs 21414.65 (text) N³
    /// (confirmed with an independent scipy half-space intersection). A mirror in the xz-plane
    /// maps P(α, β, κ) to P(−α, β, −κ), so convention invariance ⇔ evenness in α, which only
    /// holds at β = 0.
    #[test]
    #[ignore = "strict twin, pinned by `spin_convention_changes_no_metric_strict_pinned`; fails for β ≠ 0: the metrics depend on the spin convention (report)"]
    fn spin_convention_changes_no_metric_strict(s in spec(3..=8, false, Overrides::NoKappa)) {
        prop_spin_convention(&s, false, Mode::Strict)?;
    }
}

proptest! {
    #![proptest_config(config(32))]

    /// 8b, strict twin (relabelling). FAILS, e.g. n = 7, α = 0.390, β = −3.08e-6, rotor 4 with
    /// cant 0 and dihedral π/2 − 1.3e-4 (σ₃/σ₁ of M = 2.5e-5): V_FB = 509.78 vs 497.45 N³.
    #[test]
    fn relabelling_rotors_changes_no_metric_strict(s in spec(3..=8, false, Overrides::Any), k in 1usize..8) {
        prop_relabel(&s, k, Mode::Strict)?;
    }

    /// 8, strict twin (rotation).
    /// FAILS (every seed, persisted case): n = 4, α = π, β = π/2 exactly, rotor 1 with ℓ = 0.1,
    /// c_f = 5e−4: F_B (kernel dimension 2 for both) is the segment 0 → (0, 68.1, 0) N for the
    /// original and a 68 × 5 N quadrilateral for the platform rotated by π/2, i.e. the slice or
    /// its kernel basis is decided by rounding at this exactly degenerate geometry (`slice.rs`);
    /// `max_hover_tilt` also gives no direction on a segment (tilt_best_deg NaN vs 90°).
    #[test]
    #[ignore = "strict twin, pinned by `rotation_changes_no_metric_strict_pinned`; fails: F_B a segment vs a 68 x 5 N polygon for a rigid rotation at exactly α = π, β = π/2 (n = 4; slice rounding)"]
    fn rotation_changes_no_metric_strict(s in spec(3..=8, false, Overrides::NoKappa), k in 1usize..8) {
        prop_rotation(&s, k, Mode::Strict)?;
    }
}

/// Diagnostic (not a check, so ignored): how many generated cases each default property of this
/// file rejects as a known bug. `cargo test -p tiltlab-polytope --test properties_metrics rejection_rates --
/// --ignored --nocapture`
#[test]
#[ignore = "diagnostic, not a check: prints rejection rates"]
fn diagnostic_rejection_rates() {
    print_rejection_rates(&[
        ("rotation k=1", |s, m| prop_rotation(s, 1, m), 3),
        ("relabel k=1", |s, m| prop_relabel(s, 1, m), 3),
    ]);
}

/// Pin of `spin_convention_changes_no_metric_strict` (ignored: the metrics depend on the spin
/// convention for β ≠ 0 — a mirror in the xz-plane maps P(α, β, κ) to P(−α, β, −κ), so the
/// invariance ⇔ evenness in α, which holds only at β = 0): the Table 2.1 hexarotor at α = 0.5,
/// β = 0.3 rad has V_FB = 20250.52 N³ (printed) vs 21414.65 N³ (text), confirmed with an
/// independent scipy half-space intersection.
#[test]
fn spin_convention_changes_no_metric_strict_pinned() {
    use tiltlab_model::SpinConvention::{PrintedMatrix, Text};
    let v_fb = |spin| {
        let p = table_2_1_spec(0.5, 0.3, spin).platform();
        zero_moment_polytope(&p, Method::Exact)
            .expect("F_B")
            .polytope
            .volume()
    };
    let (printed, text) = (v_fb(PrintedMatrix), v_fb(Text));
    assert!((printed - 20250.52).abs() < 0.01, "printed {printed}");
    assert!((text - 21414.65).abs() < 0.01, "text {text}");
    let s = table_2_1_spec(0.5, 0.3, PrintedMatrix);
    documented_failure(
        "spin convention, strict",
        prop_spin_convention(&s, false, Mode::Strict),
    );
}

/// Pin of `rotation_changes_no_metric_strict` (ignored: the reason there) at its persisted case:
/// n = 4, α = π, β = π/2 exactly, rotor 1 with ℓ = 0.1, c_f = 5e−4, k = 1. F_B is a segment for
/// the original platform and a 68 × 5 N quadrilateral for the one rotated by π/2 (the slice is
/// decided by rounding at this exactly degenerate geometry), so the metrics differ.
#[test]
fn rotation_changes_no_metric_strict_pinned() {
    let s = Spec {
        n: 4,
        alpha: std::f64::consts::PI,
        beta: std::f64::consts::FRAC_PI_2,
        arm: 0.506758351021246,
        height: 0.0,
        c_f: 0.0036755700409704943,
        c_tau: 0.00012374009600747964,
        u_max: 21457.644214138636,
        mass: 0.5738528748581927,
        spin: SpinConvention::Text,
        overrides: vec![(
            1,
            RotorOverride {
                arm_length: Some(0.1),
                c_f: Some(0.0005),
                ..RotorOverride::default()
            },
        )],
    };
    let fb = zero_moment_polytope(&s.platform(), Method::Exact).expect("F_B");
    assert_eq!(fb.polytope.dim(), Some(1), "the original F_B is a segment");
    documented_failure("rotation, strict", prop_rotation(&s, 1, Mode::Strict));
}
