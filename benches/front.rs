//! Front construction on the paper's specimen: 2 mm x 0.2 mm, particles 4-32 um, 50 % content
//! (built here by a simple deterministic random sequential placement, largest first), at the
//! paper's pressures, and its growth with the particle count (wider molds, same packing density).
//!
//! Run: `cargo bench --bench front`. Every group runs in a one-thread rayon pool (the figure for
//! one core), except `front_drying_run_2_threads` (the parallel phases on two threads, as in
//! the drying loop on this 2-core machine).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::Vector2;
use std::hint::black_box;

use drysusp::forces::capillary::CapillaryModel;
use drysusp::front::{compute, Front, FrontInput};
use drysusp::rng::Rng;
use drysusp::solver::scenes::paper_specimen;
use drysusp::spatial::DiskGrid;

const GAMMA: f64 = 0.07275;

/// Radii with the particle area spread uniformly in log(d) over [4, 32] um, then placed largest
/// first at random non-overlapping positions (`spatial::DiskGrid` for the overlap test).
fn packing(width: f64, height: f64, content: f64, seed: u64) -> (Vec<Vector2<f64>>, Vec<f64>) {
    let mut rng = Rng::new(seed);
    let target = content * width * height;
    let (d_min, d_max) = (4.0e-6f64, 32.0e-6f64);
    let mut radii = Vec::new();
    let mut area = 0.0;
    while area < target {
        // Area-weighted log-uniform d: number density ~ 1/d^2 per log d (inverse CDF).
        let u = rng.uniform();
        let inv = 1.0 / d_min - u * (1.0 / d_min - 1.0 / d_max);
        let d = 1.0 / inv;
        radii.push(0.5 * d);
        area += std::f64::consts::PI * 0.25 * d * d;
    }
    radii.sort_by(|a, b| b.total_cmp(a));
    let mut grid = DiskGrid::new(width, height, 2.0 * radii[radii.len() - 1]);
    let mut pos: Vec<Vector2<f64>> = Vec::new();
    let mut placed_r: Vec<f64> = Vec::new();
    for &r in &radii {
        for _ in 0..20_000 {
            let c = Vector2::new(
                r + rng.uniform() * (width - 2.0 * r),
                r + rng.uniform() * (height - 2.0 * r),
            );
            let mut ok = true;
            grid.for_each_near(c, r, |k| {
                let k = k as usize;
                if (pos[k] - c).norm() < placed_r[k] + r {
                    ok = false;
                }
            });
            if ok {
                grid.insert(pos.len() as u32, c, r);
                pos.push(c);
                placed_r.push(r);
                break;
            }
        }
    }
    (pos, placed_r)
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("rayon pool")
}

fn bench_front(c: &mut Criterion) {
    let one = pool(1);
    let (w, h) = (2.0e-3, 0.2e-3);
    let (pos, radii) = packing(w, h, 0.5, 1);
    let solid: f64 = radii.iter().map(|r| std::f64::consts::PI * r * r).sum();
    eprintln!("specimen: {} particles, content {:.3}", radii.len(), solid / (w * h));
    let input =
        FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
    let mut group = c.benchmark_group("front_2mm");
    for kpa in [4.0, 10.0, 40.0, 56.0] {
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("{kpa}kPa")),
            &kpa,
            |b, &kpa| {
                one.install(|| {
                    b.iter(|| {
                        compute(black_box(&input), kpa * 1e3, GAMMA, CapillaryModel::Full, None)
                            .map(|f| f.air_area)
                    })
                })
            },
        );
    }
    group.finish();

    let mut group = c.benchmark_group("front_growth_40kPa");
    for width_mm in [0.5, 1.0, 2.0, 4.0] {
        let w = width_mm * 1e-3;
        let (pos, radii) = packing(w, h, 0.5, 2);
        let input =
            FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
        group.bench_with_input(BenchmarkId::from_parameter(radii.len()), &radii.len(), |b, _| {
            one.install(|| {
                b.iter(|| {
                    compute(black_box(&input), 40.0e3, GAMMA, CapillaryModel::Full, None)
                        .map(|f| f.air_area)
                })
            })
        });
    }
    group.finish();

    // The fronts of the standard drying run: the paper specimen of `drysusp run` (seed 1), one
    // front every 10 steps from 0 to 100 kPa (7390 fronts, 13.5 Pa apart), each with the
    // previous front as `previous`. Positions are the initial ones (the run's particles move by
    // less than a radius). Single pressures, and a sweep of 50 pressures evenly over the run
    // (the time per front in the run is the sweep's time / 50).
    let spec = paper_specimen(1).expect("paper specimen");
    eprintln!("paper specimen: {} particles", spec.radii.len());
    let input = FrontInput {
        positions: &spec.positions,
        radii: &spec.radii,
        width: spec.width,
        height: spec.height,
        near_pairs: None,
    };
    let step = 100.0e3 / 7390.0;
    let with_previous = |p: f64| -> (f64, Front) {
        let prev =
            compute(&input, p - step, GAMMA, CapillaryModel::Full, None).expect("previous front");
        (p, prev)
    };
    let two = pool(2);
    for (name, threads, pressures) in [
        ("front_drying_run", &one, &[0.05, 0.2, 1.0, 4.0, 10.0, 20.0, 40.0, 90.0][..]),
        ("front_drying_run_2_threads", &two, &[10.0, 20.0, 40.0, 90.0][..]),
    ] {
        let mut group = c.benchmark_group(name);
        // The previous fronts are computed only for the cases that run (filters skip them).
        for &kpa in pressures {
            group.bench_function(BenchmarkId::from_parameter(format!("{kpa}kPa")), |b| {
                let (p, prev) = with_previous(kpa * 1e3);
                threads.install(|| {
                    b.iter(|| {
                        compute(black_box(&input), p, GAMMA, CapillaryModel::Full, Some(&prev))
                            .map(|f| f.air_area)
                    })
                })
            });
        }
        group.bench_function("sweep_50_fronts", |b| {
            let sweep: Vec<(f64, Front)> =
                (0..50).map(|k| with_previous(100.0e3 * (k as f64 + 0.5) / 50.0)).collect();
            threads.install(|| {
                b.iter(|| {
                    sweep
                        .iter()
                        .map(|(p, prev)| {
                            compute(black_box(&input), *p, GAMMA, CapillaryModel::Full, Some(prev))
                                .map_or(0.0, |f| f.air_area)
                        })
                        .sum::<f64>()
                })
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench_front);
criterion_main!(benches);
