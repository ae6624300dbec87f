//! The crack observables of one curve row on the paper's specimen (2 mm x 0.2 mm, 4-32 um,
//! 50 %): the opening profile (`OpeningReference::measure`) and the skeleton stress in layers
//! (`Skeleton::layers`), against the particles shifted a little (a displaced state), and their
//! growth with the particle count. Their cost per row times the rows of a run (401 in the
//! standard run) is what they add to a run.
//!
//! Run: `cargo bench --bench cracks` (one-thread rayon pool: the figure for one core).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::Vector2;
use std::hint::black_box;

use drysusp::cracks::{profile_edges, surface_level, OpeningReference, Skeleton};
use drysusp::forces::InterparticleLaw;
use drysusp::material::Material;
use drysusp::solver::scenes::specimen_with_about;

fn one_thread<R>(f: impl FnOnce() -> R + Send) -> R
where
    R: Send,
{
    rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(f)
}

fn bench(c: &mut Criterion) {
    let law = InterparticleLaw::new(&Material::fly_ash()).unwrap();
    let mut group = c.benchmark_group("crack_row");
    for particles in [3_000usize, 30_000] {
        let pack = specimen_with_about(particles, 1).unwrap();
        let n = pack.positions.len();
        let moved: Vec<Vector2<f64>> = pack
            .positions
            .iter()
            .enumerate()
            .map(|(k, p)| p + Vector2::new(1e-7 * ((k % 7) as f64 - 3.0), -1e-7))
            .collect();
        let reference =
            OpeningReference::new(&pack.positions, &pack.radii, pack.width, law.cutoff()).unwrap();
        group.bench_with_input(BenchmarkId::new("opening", n), &moved, |b, moved| {
            b.iter(|| one_thread(|| black_box(reference.measure(black_box(moved)))))
        });
        let skeleton = Skeleton {
            positions: &moved,
            radii: &pack.radii,
            width: pack.width,
            law: &law,
            interparticle: true,
            faces: true,
        };
        group.bench_with_input(BenchmarkId::new("stress", n), &skeleton, |b, s| {
            b.iter(|| {
                one_thread(|| {
                    let surface = surface_level(s.positions, s.radii, s.width, 32e-6);
                    black_box(s.layers(&profile_edges(surface, 0.2e-3, 64e-6, 32e-6)))
                })
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
