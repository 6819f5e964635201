//! Benchmarks: a 10 s torque-free tumble of the Ch. 4 platform (13 states) with DOPRI5 at
//! rtol 1e-8 and RK4 at h = 1 ms (the docs/dependencies.md reference numbers).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tiltlab_sim::{Dopri5, Dopri5Settings, Rk4};

#[path = "../tests/common/mod.rs"]
mod common;

fn rigid_body(c: &mut Criterion) {
    let sys = common::FreeRigidBody::ch4_with_inertia(common::tumbling_inertia());
    let x0 = common::tumbling_state();
    let settings = Dopri5Settings {
        rtol: 1e-8,
        atol: 1e-10,
        ..Default::default()
    };
    c.bench_function("dopri5_rigid_body_10s_rtol1e-8", |b| {
        let mut solver = Dopri5::new(settings).expect("settings");
        b.iter(|| {
            solver
                .integrate(&sys, 0.0, black_box(&x0), 10.0)
                .expect("run")
        })
    });
    c.bench_function("rk4_rigid_body_10s_h1ms", |b| {
        let mut solver = Rk4::new();
        b.iter(|| {
            solver
                .integrate(&sys, 0.0, black_box(&x0), 10.0, 1e-3)
                .expect("run")
        })
    });
}

criterion_group!(benches, rigid_body);
criterion_main!(benches);
