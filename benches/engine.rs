//! Particle-steps per second of the explicit engine during relaxation (interparticle + faces +
//! damping) on the paper's 2 mm x 0.2 mm, 4-32 um, 50 % specimen, on 1 and 2 threads, and the
//! cost per step from 1e3 to 1e5 particles.
//!
//! Run: `cargo bench --bench engine` (criterion reports the time of one iteration and
//! elements/s = particle-steps/s). `relaxation_step_paper_specimen` runs 10 steps per iteration
//! on the simple random placement of `solver::scenes` (3765 particles, 0.5 um gaps);
//! `relaxation_step_standard_specimen` runs 100 steps per iteration on the specimen of the
//! default scene as the generator builds it (3196 particles, touching), the way the relaxation
//! and the drying loop run: long chunks of steps inside the engine's pool.
//! `friction_step_standard_specimen` is the same on one thread at mu = 0 and mu = 0.3: what the
//! frictional pair pass (spin, tangential history) costs when a scene asks for it.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use drysusp::material::Material;
use drysusp::solver::scenes::{paper_specimen, specimen_with_about, Packing};
use drysusp::solver::{Effects, Engine, EngineOptions};
use drysusp::specimen::generator::GeneratorOptions;
use drysusp::specimen::{Psd, Specimen};

/// Steps per measured iteration.
const STEPS: u64 = 10;

fn engine_for(p: &Packing, threads: usize) -> Engine {
    engine_with(
        p,
        EngineOptions {
            effects: Effects::relaxation(),
            threads: Some(threads),
            ..Default::default()
        },
    )
}

fn engine_with(p: &Packing, options: EngineOptions) -> Engine {
    engine_of(p, &Material::fly_ash(), options)
}

fn engine_of(p: &Packing, material: &Material, options: EngineOptions) -> Engine {
    let mut e =
        Engine::new(&p.positions, &p.radii, p.width, material, options).expect("valid scene");
    // Past the first transient, as in a running relaxation.
    e.step_n(200).expect("stable");
    e
}

fn relaxation_step(c: &mut Criterion) {
    let packing = paper_specimen(1).expect("packing");
    let n = packing.positions.len() as u64;
    let mut group = c.benchmark_group("relaxation_step_paper_specimen");
    group.throughput(Throughput::Elements(STEPS * n));
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .sample_size(30);
    for threads in [1usize, 2] {
        let mut e = engine_for(&packing, threads);
        group.bench_with_input(BenchmarkId::new("threads", threads), &threads, |b, _| {
            b.iter(|| e.step_n(STEPS).expect("stable"))
        });
    }
    group.finish();
}

/// The default scene's specimen: 2 mm x 0.2 mm, 4-32 um (Table 2), 50 %, 50 um film, seed 1.
fn standard_specimen() -> Packing {
    let psd = Psd::preset("4-32").expect("preset");
    let s = Specimen::generate(2e-3, 0.2e-3, &psd, 0.5, 50e-6, 1, &GeneratorOptions::default())
        .expect("specimen");
    Packing { width: s.width, height: s.height, positions: s.positions, radii: s.radii }
}

fn relaxation_step_standard(c: &mut Criterion) {
    const LONG: u64 = 100;
    let packing = standard_specimen();
    let n = packing.positions.len() as u64;
    let mut group = c.benchmark_group("relaxation_step_standard_specimen");
    group.throughput(Throughput::Elements(LONG * n));
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sample_size(20);
    for threads in [1usize, 2] {
        // The relaxation's own damping and beta, as `drysusp run` relaxes this specimen.
        let mut e = engine_with(
            &packing,
            EngineOptions {
                effects: Effects::relaxation(),
                threads: Some(threads),
                damping: drysusp::drying::DEFAULT_RELAX_DAMPING,
                beta: drysusp::drying::DEFAULT_RELAX_BETA,
                ..Default::default()
            },
        );
        group.bench_with_input(BenchmarkId::new("threads", threads), &threads, |b, _| {
            b.iter(|| e.step_n(LONG).expect("stable"))
        });
    }
    group.finish();
}

fn friction_step_standard(c: &mut Criterion) {
    const LONG: u64 = 100;
    let packing = standard_specimen();
    let n = packing.positions.len() as u64;
    let mut group = c.benchmark_group("friction_step_standard_specimen");
    group.throughput(Throughput::Elements(LONG * n));
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sample_size(20);
    for mu in [0.0, 0.3] {
        let material = Material { friction: mu, ..Material::fly_ash() };
        let mut e = engine_of(
            &packing,
            &material,
            EngineOptions {
                effects: Effects::relaxation(),
                threads: Some(1),
                damping: drysusp::drying::DEFAULT_RELAX_DAMPING,
                beta: drysusp::drying::DEFAULT_RELAX_BETA,
                ..Default::default()
            },
        );
        group.bench_with_input(BenchmarkId::new("mu", mu), &mu, |b, _| {
            b.iter(|| e.step_n(LONG).expect("stable"))
        });
    }
    group.finish();
}

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("relaxation_step_scaling_1_thread");
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .sample_size(10);
    for target in [1_000usize, 10_000, 100_000] {
        let packing = specimen_with_about(target, 1).expect("packing");
        let n = packing.positions.len() as u64;
        group.throughput(Throughput::Elements(STEPS * n));
        let mut e = engine_for(&packing, 1);
        group.bench_with_input(BenchmarkId::new("particles", n), &n, |b, _| {
            b.iter(|| e.step_n(STEPS).expect("stable"))
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    relaxation_step,
    relaxation_step_standard,
    friction_step_standard,
    scaling
);
criterion_main!(benches);
