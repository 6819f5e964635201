//! Collocation growth step (bordered Cholesky update) vs full rebuild (App. B.3).
//!
//! System: the notes' A5 map on [−2, 2]², ρ = 0.9, C = I, ψ_{5,3}; N nodes on a regular
//! grid (40×50 = 2000, or 10×20 = 200 for the cheap CI-sized group), support radius ≈ 6× the
//! grid spacing. A growth step appends k ∈ {1, 8} cell-centre nodes to the solved N-node system
//! ([`CollocatedMetric::grow`]); the rebuild assembles and factors the (N + k)-node system from
//! scratch ([`CollocatedMetric::build`], the same work as `grow_by_rebuild`). Each growth
//! iteration starts from a fresh clone of the solved N-node system (clone not timed).
//!
//! Run: `cargo bench -p tiltlab-contraction --bench collocation -- --warm-up-time 1
//! --measurement-time 5`.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::DVector;
use tiltlab_collocation::CollocationError;
use tiltlab_collocation::{
    CollocatedMetric, CollocationProblem, CollocationSettings, SineQuadraticMap, Wendland,
};

struct Case {
    base: CollocatedMetric<SineQuadraticMap>,
    problem: CollocationProblem,
    nodes: Vec<DVector<f64>>,
    new_nodes: Vec<DVector<f64>>,
}

fn case(nx: usize, ny: usize) -> Result<Case, CollocationError> {
    let (lo, hi) = (-2.0, 2.0);
    let (hx, hy) = ((hi - lo) / (nx - 1) as f64, (hi - lo) / (ny - 1) as f64);
    let mut nodes = Vec::with_capacity(nx * ny);
    for i in 0..nx {
        for j in 0..ny {
            nodes.push(DVector::from_column_slice(&[
                lo + i as f64 * hx,
                lo + j as f64 * hy,
            ]));
        }
    }
    // 8 cell centres spread over the domain.
    let new_nodes = (0..8)
        .map(|q| {
            let (i, j) = ((q * 5 + 2) % (nx - 1), (q * 7 + 3) % (ny - 1));
            DVector::from_column_slice(&[lo + (i as f64 + 0.5) * hx, lo + (j as f64 + 0.5) * hy])
        })
        .collect();
    let support = 6.0 * hx.max(hy);
    let problem = CollocationProblem::with_identity(Wendland::default_k3(2, support)?, 0.9)?;
    let mut base = CollocatedMetric::build(
        SineQuadraticMap,
        problem.clone(),
        &nodes,
        CollocationSettings::default(),
    )?;
    base.reserve(16)?;
    Ok(Case {
        base,
        problem,
        nodes,
        new_nodes,
    })
}

fn bench_case(c: &mut Criterion, label: &str, nx: usize, ny: usize) {
    let case = match case(nx, ny) {
        Ok(case) => case,
        Err(e) => {
            eprintln!("collocation bench {label}: setup failed: {e}");
            return;
        }
    };
    let n = case.nodes.len();
    eprintln!(
        "{label}: N = {n}, unknowns = {}, build {:?}, min pivot ratio {:.2e}",
        case.base.n_unknowns(),
        case.base.last_solve().duration,
        case.base.last_solve().min_pivot_ratio
    );
    // Sanity check (not timed): grown == rebuilt at this size.
    let mut grown = case.base.clone();
    let mut all = case.nodes.clone();
    all.extend(case.new_nodes.iter().cloned());
    let rebuilt = CollocatedMetric::build(
        SineQuadraticMap,
        case.problem.clone(),
        &all,
        CollocationSettings::default(),
    );
    if let (Ok(info), Ok(rebuilt)) = (grown.grow(&case.new_nodes), rebuilt) {
        let scale = rebuilt
            .coefficients()
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        let diff = grown
            .coefficients()
            .iter()
            .zip(rebuilt.coefficients())
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        eprintln!(
            "{label}: grow by 8 took {:?} vs rebuild {:?}; max |beta_grown - beta_rebuilt| / max |beta| = {:.2e}",
            info.duration,
            rebuilt.last_solve().duration,
            diff / scale
        );
    }
    let mut group = c.benchmark_group(label);
    group.sample_size(10);
    for k in [1usize, 8] {
        let new = &case.new_nodes[..k];
        group.bench_function(format!("growth_step/N={n}/k={k}"), |b| {
            b.iter_batched_ref(
                || case.base.clone(),
                |m| {
                    if let Err(e) = m.grow(black_box(new)) {
                        eprintln!("grow failed: {e}");
                    }
                },
                BatchSize::PerIteration,
            )
        });
        let mut all = case.nodes.clone();
        all.extend(new.iter().cloned());
        group.bench_function(format!("full_rebuild/N={}", n + k), |b| {
            b.iter(|| {
                let m = CollocatedMetric::build(
                    SineQuadraticMap,
                    case.problem.clone(),
                    black_box(&all),
                    CollocationSettings::default(),
                );
                if let Err(e) = &m {
                    eprintln!("rebuild failed: {e}");
                }
                m.map(|m| m.n_unknowns())
            })
        });
    }
    group.finish();
}

fn collocation(c: &mut Criterion) {
    bench_case(c, "collocation_small", 10, 20);
    bench_case(c, "collocation_n2000", 40, 50);
}

criterion_group!(benches, collocation);
criterion_main!(benches);
