//! Pair-force evaluations per second of the 2D force law (issue 3 target: >= 1e8 per second on
//! one core). Run: `cargo bench --bench forces`; criterion prints the rate as `thrpt` (elem/s).
//!
//! The scene: 4096 pairs with radii log-uniform in 1-16 um (the paper's 2-32 um diameters) and
//! gaps uniform from -0.1 a0_2D (overlap) to 1.1 x the cutoff, so all branches are hit in a
//! realistic mix: parabola (gap below a0_2D), mapped Eq. 4, and zero beyond the cutoff.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use drysusp::forces::interparticle::effective_radius;
use drysusp::forces::{InterparticleLaw, FORCE_BATCH};
use drysusp::material::ForceEvaluation;
use drysusp::Material;
use std::hint::black_box;

const PAIRS: usize = 4096;

struct Scene {
    gaps: Vec<f64>,
    r1: Vec<f64>,
    r2: Vec<f64>,
}

/// A fixed pseudo-random scene (splitmix64), the same on every run.
fn scene(law: &InterparticleLaw, material: &Material) -> Scene {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut uniform = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let radius = |u: f64| 1e-6 * 16f64.powf(u);
    let lo = -0.1 * material.equilibrium_distance;
    let hi = 1.1 * law.cutoff();
    let mut s = Scene { gaps: vec![], r1: vec![], r2: vec![] };
    for _ in 0..PAIRS {
        s.gaps.push(lo + (hi - lo) * uniform());
        s.r1.push(radius(uniform()));
        s.r2.push(radius(uniform()));
    }
    s
}

fn bench_law(c: &mut Criterion, name: &str, material: Material) {
    let law = InterparticleLaw::new(&material).expect("preset is valid");
    let s = scene(&law, &material);
    let r_eff: Vec<f64> = s.r1.iter().zip(&s.r2).map(|(&a, &b)| effective_radius(a, b)).collect();
    let mut group = c.benchmark_group(format!("interparticle/{name}"));
    group.throughput(Throughput::Elements(PAIRS as u64));
    group.bench_function("pair(a, r1, r2)", |b| {
        b.iter(|| {
            let mut sum = (0.0, 0.0);
            for i in 0..PAIRS {
                let (f, df) = law.pair(black_box(s.gaps[i]), s.r1[i], s.r2[i]);
                sum.0 += f;
                sum.1 += df;
            }
            black_box(sum)
        })
    });
    group.bench_function("force(a, R) into slots", |b| {
        b.iter_batched_ref(
            || (vec![0.0; PAIRS], vec![0.0; PAIRS]),
            |(force, slope)| {
                for i in 0..PAIRS {
                    let (f, df) = law.force(black_box(s.gaps[i]), r_eff[i]);
                    force[i] = f;
                    slope[i] = df;
                }
            },
            BatchSize::SmallInput,
        )
    });
    group.bench_function("force_batch(a, R) in batches of 32", |b| {
        b.iter_batched_ref(
            || (vec![0.0; PAIRS], vec![0.0; PAIRS]),
            |(force, slope)| {
                for ((a, r), (f, k)) in s
                    .gaps
                    .chunks(FORCE_BATCH)
                    .zip(r_eff.chunks(FORCE_BATCH))
                    .zip(force.chunks_mut(FORCE_BATCH).zip(slope.chunks_mut(FORCE_BATCH)))
                {
                    law.force_batch(black_box(a), r, f, k);
                }
            },
            BatchSize::SmallInput,
        )
    });
    group.finish();
}

fn forces(c: &mut Criterion) {
    bench_law(c, "fly_ash", Material::fly_ash());
    let table = Material { force_evaluation: ForceEvaluation::Table, ..Material::fly_ash() };
    bench_law(c, "fly_ash_table", table);
    bench_law(c, "cement_paste", Material::cement_paste());
    bench_law(c, "fly_ash_taper", Material { cutoff_taper: 2e-6, ..Material::fly_ash() });
}

criterion_group!(benches, forces);
criterion_main!(benches);
