//! Closed-loop benches (thesis Ch. 4): one 60 s run of each controller on scenario A (12 ms
//! delay, 100 Hz, Table 4.1 noise, saturation, 1 ms RK4 plant) and on scenario B (wind), and a
//! Monte-Carlo campaign on 1 and 2 threads (the speed-up target is ≥ 1.8×).
//!
//! `cargo bench -p tiltlab-scenario --bench campaign`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tiltlab_scenario::{ControllerKind, Scenario};
use tiltlab_sim::montecarlo::Shard;

fn load(text: &str, name: &str, c: ControllerKind) -> Scenario {
    let mut sc = Scenario::from_toml(text, name).expect("shipped scenario parses");
    sc.controller.kind = c;
    sc
}

fn one_run(c: &mut Criterion) {
    let a = include_str!("../../../scenarios/ch4-a.toml");
    let b = include_str!("../../../scenarios/ch4-b.toml");
    let mut g = c.benchmark_group("closed_loop_60s");
    g.sample_size(10);
    for (label, text, kind) in [
        ("fc_a", a, ControllerKind::Fc),
        ("hc_a", a, ControllerKind::Hc),
        ("hc_b", b, ControllerKind::Hc),
    ] {
        let sc = load(text, label, kind);
        g.bench_function(label, |bch| {
            bch.iter(|| black_box(sc.run_one(black_box(0), false).expect("runs")))
        });
    }
    g.finish();
}

fn campaign(c: &mut Criterion) {
    let mut sc = load(
        include_str!("../../../scenarios/ch4-a.toml"),
        "ch4-a",
        ControllerKind::Hc,
    );
    sc.runs = 16;
    let mut g = c.benchmark_group("campaign_16_runs_60s");
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        g.bench_with_input(BenchmarkId::new("threads", threads), &threads, |bch, _| {
            bch.iter(|| pool.install(|| black_box(sc.campaign(Shard::ALL, || {}).expect("runs"))))
        });
    }
    g.finish();
}

criterion_group!(benches, one_run, campaign);
criterion_main!(benches);
