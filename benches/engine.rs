//! Particle-steps per second of the explicit engine during relaxation (interparticle + faces +
//! damping) on the paper's 2 mm x 0.2 mm, 4-32 um, 50 % specimen, on 1 and 2 threads, and the
//! cost per step from 1e3 to 1e5 particles.
//!
//! Run: `cargo bench --bench engine` (criterion reports the time of 10 steps and elements/s =
//! particle-steps/s). Steps run 10 at a time through `step_n`, as the Python `step(n)` does.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use drysusp::material::Material;
use drysusp::solver::scenes::{paper_specimen, specimen_with_about, Packing};
use drysusp::solver::{Effects, Engine, EngineOptions};

/// Steps per measured iteration.
const STEPS: u64 = 10;

fn engine_for(p: &Packing, threads: usize) -> Engine {
    let options = EngineOptions { effects: Effects::relaxation(), threads: Some(threads), ..Default::default() };
    let mut e = Engine::new(&p.positions, &p.radii, p.width, &Material::fly_ash(), options).expect("valid scene");
    // Past the first transient, as in a running relaxation.
    e.step_n(200).expect("stable");
    e
}

fn relaxation_step(c: &mut Criterion) {
    let packing = paper_specimen(1).expect("packing");
    let n = packing.positions.len() as u64;
    let mut group = c.benchmark_group("relaxation_step_paper_specimen");
    group.throughput(Throughput::Elements(STEPS * n));
    group.warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4)).sample_size(30);
    for threads in [1usize, 2] {
        let mut e = engine_for(&packing, threads);
        group.bench_with_input(BenchmarkId::new("threads", threads), &threads, |b, _| {
            b.iter(|| e.step_n(STEPS).expect("stable"))
        });
    }
    group.finish();
}

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("relaxation_step_scaling_1_thread");
    group.warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4)).sample_size(10);
    for target in [1_000usize, 10_000, 100_000] {
        let packing = specimen_with_about(target, 1).expect("packing");
        let n = packing.positions.len() as u64;
        group.throughput(Throughput::Elements(STEPS * n));
        let mut e = engine_for(&packing, 1);
        group.bench_with_input(BenchmarkId::new("particles", n), &n, |b, _| b.iter(|| e.step_n(STEPS).expect("stable")));
    }
    group.finish();
}

criterion_group!(benches, relaxation_step, scaling);
criterion_main!(benches);
