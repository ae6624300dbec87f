//! Specimen generation (paper 2.1): the 2 mm x 0.2 mm "2-64" specimen at 50 % content with a
//! 50 µm film (target < 1 s on one core), the standard "4-32" case, and the growth of the time
//! with the mold width from 0.5 mm to 8 mm. The generator is serial, so one core is what it uses.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use drysusp::specimen::{GeneratorOptions, Psd, Specimen};
use std::hint::black_box;
use std::time::Duration;

const UM: f64 = 1e-6;
const MM: f64 = 1e-3;

fn standard(width: f64, psd: &Psd, seed: u64) -> Specimen {
    Specimen::generate(width, 0.2 * MM, psd, 0.5, 50.0 * UM, seed, &GeneratorOptions::default())
        .expect("the standard specimen is generated")
}

fn generation(c: &mut Criterion) {
    let mut group = c.benchmark_group("generate_2mm_x_0.2mm");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    for name in ["2-64", "4-32"] {
        let psd = Psd::preset(name).unwrap();
        group.bench_function(name, |b| b.iter(|| black_box(standard(2.0 * MM, &psd, 1))));
    }
    group.finish();

    let psd = Psd::preset("2-64").unwrap();
    let mut group = c.benchmark_group("generate_2-64_by_width");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    for width_mm in [0.5, 1.0, 2.0, 4.0, 8.0] {
        group.bench_with_input(BenchmarkId::from_parameter(width_mm), &width_mm, |b, &w| {
            b.iter(|| black_box(standard(w * MM, &psd, 1)))
        });
    }
    group.finish();
}

criterion_group!(benches, generation);
criterion_main!(benches);
