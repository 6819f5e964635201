//! Criterion benchmarks of the polytope hot paths: the exact zonotope volume (one cell and the
//! full Fig 3.2 361×361 (α, β) sweep), the validated hull of a hexarotor's 2⁶ subset sums (one
//! cell — the full route, the volume-only route `hull_volume` (cached and worst case), the
//! in-house hull alone, parry alone — and a 61×61 sweep by the full and the volume-only route),
//! and the zero-moment metrics of one configuration. Sweeps run in rayon pools of 1 and 2 threads;
//! throughput is reported per cell.
//!
//! `docs/bench/scipy_hull_loop.py` is the reference for `fig_3_2_sweep_hull`: the same 61×61
//! cells, the same 64 subset sums per cell, `scipy.spatial.ConvexHull(points).volume` in a loop.
//!
//! `cargo bench -p tiltlab-polytope -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use rayon::prelude::*;
use tiltlab_model::platform::{cant_sign, rotor_axis};
use tiltlab_model::presets::{self, TABLE_2_1_CF, TABLE_2_1_UMAX};
use tiltlab_polytope::hull::{VolumeCache, hull, hull_volume, in_house_hull};
use tiltlab_polytope::sweep::{Grid, StarVolume, star_unconstrained_volume, sweep, sweep_blocks};
use tiltlab_polytope::zonotope::{
    force_generators, subset_sums, unconstrained_polytope_hull, unconstrained_volume_hull,
    unconstrained_volume_hull_cached, zonotope, zonotope_volume,
};
use tiltlab_polytope::{Method, Metric, evaluate};

/// c_f ū of Table 2.1 (N).
const THRUST_MAX: f64 = TABLE_2_1_CF * TABLE_2_1_UMAX;

/// A representative cell of the Ch. 3 sweeps (rad).
const ALPHA: f64 = 0.6;
const BETA: f64 = 0.2;

/// The six generators `c_f ū z_Pi(α, β)` of the Table 2.1 hexarotor (N).
fn hexarotor_generators(alpha: f64, beta: f64) -> [Vector3<f64>; 6] {
    std::array::from_fn(|k| {
        let az = k as f64 * std::f64::consts::TAU / 6.0;
        rotor_axis(az, beta, cant_sign(k) * alpha) * THRUST_MAX
    })
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("rayon pool")
}

fn exact_zonotope_volume(c: &mut Criterion) {
    let mut g = c.benchmark_group("exact_zonotope_volume");
    g.throughput(Throughput::Elements(1));
    g.bench_function("star_unconstrained_volume_n6", |b| {
        b.iter(|| star_unconstrained_volume(6, black_box(ALPHA), black_box(BETA), THRUST_MAX))
    });
    // per cell of a sweep: the azimuths' sines and cosines computed once
    let star = StarVolume::new(6, THRUST_MAX).expect("valid");
    g.bench_function("star_volume_n6_per_cell", |b| {
        b.iter(|| star.volume(black_box(ALPHA), black_box(BETA)))
    });
    let gens = hexarotor_generators(ALPHA, BETA);
    g.bench_function("zonotope_volume_6_generators", |b| {
        b.iter(|| zonotope_volume(black_box(&gens)))
    });
    g.finish();
}

fn hull_zonotope(c: &mut Criterion) {
    let mut g = c.benchmark_group("hull_zonotope");
    g.throughput(Throughput::Elements(1));
    let points = subset_sums(&hexarotor_generators(ALPHA, BETA));
    g.bench_function("validated_hull_64_points_and_volume", |b| {
        b.iter(|| {
            hull(black_box(&points))
                .map(|(p, _)| p.volume())
                .unwrap_or(f64::NAN)
        })
    });
    // The volume-only route (`hull_volume`): a fresh triangulated hull, certified, no polytope.
    g.bench_function("validated_hull_volume_64_points", |b| {
        b.iter(|| hull_volume(black_box(&points)).map(|(v, _)| v))
    });
    // Through a `VolumeCache`, the same points every iteration: after the first, the cached
    // triangulation is certified for them.
    let mut cache = VolumeCache::new();
    g.bench_function("validated_hull_volume_64_points_cached", |b| {
        b.iter(|| cache.volume(black_box(&points)).map(|(v, _)| v))
    });
    // The cache's worst case: five cells with different hull combinatorics in turn, one more
    // than the cache holds, so every call fails to certify four cached triangulations, then
    // builds and certifies a fresh hull. Time per call.
    let cells: Vec<Vec<Vector3<f64>>> =
        [(0.6, 0.2), (1.2, -0.5), (0.3, 0.9), (2.0, 0.4), (2.6, -1.1)]
            .iter()
            .map(|&(a, be)| subset_sums(&hexarotor_generators(a, be)))
            .collect();
    let mut cache = VolumeCache::new();
    g.bench_function("validated_hull_volume_64_points_cache_thrash", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % cells.len();
            cache.volume(black_box(&cells[k])).map(|(v, _)| v)
        })
    });
    // The in-house hull alone: point merging, Quickhull, polytope, validation; no fallback.
    g.bench_function("in_house_hull_64_points_and_volume", |b| {
        b.iter(|| {
            in_house_hull(black_box(&points))
                .map(|(p, _)| p.volume())
                .unwrap_or(f64::NAN)
        })
    });
    // References: parry alone (unvalidated, no volume) and the exact zonotope route.
    let pv: Vec<parry3d_f64::math::Vector3> = points
        .iter()
        .map(|p| parry3d_f64::math::Vector3::new(p.x, p.y, p.z))
        .collect();
    g.bench_function("reference_parry_try_convex_hull_64_points", |b| {
        b.iter(|| parry3d_f64::transformation::try_convex_hull(black_box(&pv)).map(|h| h.1.len()))
    });
    let gens = hexarotor_generators(ALPHA, BETA);
    g.bench_function("reference_exact_zonotope_route_and_volume", |b| {
        b.iter(|| zonotope(black_box(&gens)).map(|p| p.volume()))
    });
    g.finish();
}

fn zero_moment_metrics(c: &mut Criterion) {
    let mut g = c.benchmark_group("zero_moment_metrics");
    g.throughput(Throughput::Elements(1));
    let p = presets::hexarotor_table_2_1_params(ALPHA, BETA).expect("valid preset");
    let five = [
        Metric::VFB,
        Metric::AFBh,
        Metric::RI,
        Metric::RO,
        Metric::VFBh,
    ];
    g.bench_function("vfb_afbh_ri_ro_vfbh", |b| {
        b.iter(|| evaluate(black_box(&p), Method::Exact, &five))
    });
    g.bench_function("all_metrics", |b| {
        b.iter(|| evaluate(black_box(&p), Method::Exact, &Metric::ALL))
    });
    g.finish();
}

/// Fig 3.2's grid: α ∈ [0°, 180°], β ∈ [−90°, 90°], 0.5° steps.
fn fig_3_2_grid(count: usize) -> Grid {
    Grid::from_degrees((0.0, 180.0, count), (-90.0, 90.0, count))
}

fn fig_3_2_sweep(c: &mut Criterion) {
    let mut g = c.benchmark_group("fig_3_2_sweep");
    g.sample_size(10);
    let grid = fig_3_2_grid(361);
    g.throughput(Throughput::Elements(grid.len() as u64));
    let star = StarVolume::new(6, THRUST_MAX).expect("valid");
    for threads in [1, 2] {
        let pool = pool(threads);
        g.bench_function(format!("361x361_exact_{threads}_threads"), |b| {
            b.iter(|| {
                pool.install(|| sweep(&grid, |a, be| star.volume(a, be).unwrap_or(f64::NAN), None))
            })
        });
    }
    // Reference: the same cells with a plain rayon map (no `sweep` progress counter).
    let cells = grid.len();
    for threads in [1, 2] {
        let pool = pool(threads);
        g.bench_function(
            format!("361x361_exact_{threads}_threads_reference_plain_rayon"),
            |b| {
                b.iter(|| {
                    pool.install(|| {
                        (0..cells)
                            .into_par_iter()
                            .map(|i| {
                                let (a, be) = grid.cell(i);
                                star.volume(a, be).unwrap_or(f64::NAN)
                            })
                            .collect::<Vec<f64>>()
                    })
                })
            },
        );
    }
    g.finish();
}

fn fig_3_2_sweep_hull(c: &mut Criterion) {
    let mut g = c.benchmark_group("fig_3_2_sweep_hull");
    g.sample_size(10);
    let grid = fig_3_2_grid(61);
    g.throughput(Throughput::Elements(grid.len() as u64));
    for threads in [1, 2] {
        let pool = pool(threads);
        g.bench_function(format!("61x61_validated_hull_{threads}_threads"), |b| {
            b.iter(|| {
                pool.install(|| {
                    sweep(
                        &grid,
                        |a, be| {
                            presets::hexarotor_table_2_1_params(a, be)
                                .ok()
                                .and_then(|p| unconstrained_polytope_hull(&p).ok())
                                .map_or(f64::NAN, |(p, _)| p.volume())
                        },
                        None,
                    )
                })
            })
        });
    }
    // The same cells by the volume-only hull route as `tiltlab sweep --method hull` runs it:
    // blocks of 64 cells (`sweep_blocks`), each with a `VolumeCache` (the previous cells'
    // triangulations tried first, each certified for the new points; else a fresh hull).
    for threads in [1, 2] {
        let pool = pool(threads);
        g.bench_function(
            format!("61x61_validated_hull_volume_{threads}_threads"),
            |b| {
                b.iter(|| {
                    pool.install(|| {
                        sweep_blocks(
                            &grid,
                            VolumeCache::new,
                            |cache, a, be| {
                                presets::hexarotor_table_2_1_params(a, be)
                                    .ok()
                                    .and_then(|p| unconstrained_volume_hull_cached(&p, cache).ok())
                                    .map_or(f64::NAN, |(v, _)| v)
                            },
                            None,
                        )
                    })
                })
            },
        );
    }
    // The volume-only route without the cache (`hull_volume`: a fresh certified hull per cell).
    let pool1 = pool(1);
    g.bench_function("61x61_validated_hull_volume_uncached_1_threads", |b| {
        b.iter(|| {
            pool1.install(|| {
                sweep(
                    &grid,
                    |a, be| {
                        presets::hexarotor_table_2_1_params(a, be)
                            .ok()
                            .and_then(|p| unconstrained_volume_hull(&p).ok())
                            .map_or(f64::NAN, |(v, _)| v)
                    },
                    None,
                )
            })
        })
    });
    // Reference: the per-cell work outside the hull (platform, F, the 64 subset sums).
    let pool = pool(1);
    g.bench_function("61x61_reference_points_only_1_threads", |b| {
        b.iter(|| {
            pool.install(|| {
                sweep(
                    &grid,
                    |a, be| {
                        presets::hexarotor_table_2_1_params(a, be)
                            .ok()
                            .map_or(f64::NAN, |p| {
                                subset_sums(&force_generators(&p)).iter().map(|v| v.z).sum()
                            })
                    },
                    None,
                )
            })
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    exact_zonotope_volume,
    hull_zonotope,
    zero_moment_metrics,
    fig_3_2_sweep,
    fig_3_2_sweep_hull
);
criterion_main!(benches);
