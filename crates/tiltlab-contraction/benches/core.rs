//! Benchmarks: one closed-loop run of the Lorenz experiment (thesis §5.3.2, §5.4.5) — the
//! one-parameter adaptive loop (5.20) over 20 time units with DOPRI5 at rtol 1e-10 /
//! atol 1e-14, and the noisy output-feedback loop (5.37) over 10 time units with RK4 at
//! h = 1e-3 — plus a 21³-point certificate report of the analytic metric.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tiltlab_contraction::certificate::{CertificateOptions, certify};
use tiltlab_contraction::lorenz::{LorenzExperiment, psi_sin};

fn closed_loop(c: &mut Criterion) {
    let ex = LorenzExperiment::thesis_choice();
    c.bench_function("lorenz_adaptive_one_param_20s_dopri5", |b| {
        b.iter(|| ex.run_adaptive_one(black_box(0), 0.0).expect("run"))
    });
    c.bench_function("lorenz_output_feedback_noisy_10s_rk4", |b| {
        b.iter(|| ex.run_output_feedback_noisy(black_box(0)).expect("run"))
    });
    let samples = ex.certificate_box(21).expect("grid");
    let (p_lower, p_upper) = ex.metric.bounds();
    let options = CertificateOptions {
        rho: ex.rho,
        lambda: ex.lambda,
        p_lower: 0.99 * p_lower,
        p_upper: 1.01 * p_upper,
        killing_tolerance: 1e-9,
        integrability_tolerance: 1e-9,
    };
    c.bench_function("lorenz_certificate_21cubed", |b| {
        b.iter(|| {
            certify(
                &ex.system,
                &ex.metric,
                &ex.metric,
                &psi_sin,
                black_box(&samples),
                &options,
            )
        })
    });
}

criterion_group!(benches, closed_loop);
criterion_main!(benches);
