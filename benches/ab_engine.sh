#!/usr/bin/env bash
# In-process A/B of the explicit engine: this checkout against an older commit, both linked into
# one driver, stepping alternately in short bursts, so the drift of a shared VM's speed hits both
# alike (docs/engine.md, "Latest"). Prints best and median us/step of each and the median ratio
# of the bursts (old/new > 1: this checkout is faster).
#
#   bash benches/ab_engine.sh OLD_COMMIT                 # relaxation of the default specimen
#   THREADS=2 BURSTS=150 bash benches/ab_engine.sh OLD   # two threads, more bursts
#   MODE=dry bash benches/ab_engine.sh OLD               # the whole standard drying run, chunked
#   MODE=dry WIDTH=8e-3 CHUNKS=20 bash benches/ab_engine.sh OLD  # an 8 mm specimen, 20 chunks
set -euo pipefail
old=${1:?usage: ab_engine.sh OLD_COMMIT}
repo=$(git rev-parse --show-toplevel)
work=$(mktemp -d)
git -C "$repo" archive --format=tar "$old" | (mkdir -p "$work/old" && tar -x -C "$work/old")
sed -i 's/^name = "drysusp"$/name = "drysusp_old"/; s/^version = "\(.*\)"$/version = "0.0.0-old"/' "$work/old/Cargo.toml"
mkdir -p "$work/ab/src"
cat > "$work/ab/Cargo.toml" <<TOML
[package]
name = "ab_engine"
version = "0.1.0"
edition = "2021"
[dependencies]
new = { path = "$repo", package = "drysusp" }
old = { path = "$work/old", package = "drysusp_old" }
[profile.release]
opt-level = 3
codegen-units = 4
TOML
cat > "$work/ab/src/main.rs" <<'RUST'
use std::time::Instant;
macro_rules! engine {
    ($c:ident, $threads:expr) => {{
        use $c::material::Material;
        use $c::solver::{Effects, Engine, EngineOptions};
        use $c::specimen::generator::GeneratorOptions;
        use $c::specimen::{Psd, Specimen};
        let psd = Psd::preset("4-32").unwrap();
        let s = Specimen::generate(2e-3, 2e-4, &psd, 0.5, 5e-5, 1, &GeneratorOptions::default()).unwrap();
        let options = EngineOptions { effects: Effects::relaxation(), threads: Some($threads), damping: 2e6, beta: 0.2, ..Default::default() };
        let mut e = Engine::new(&s.positions, &s.radii, s.width, &Material::fly_ash(), options).unwrap();
        e.step_n(200).unwrap();
        e
    }};
}
macro_rules! dry {
    ($c:ident, $threads:expr) => {{
        use $c::material::Material;
        use $c::solver::{Effects, Engine, EngineOptions, RelaxOptions, Relaxation, ForceReference};
        use $c::specimen::generator::GeneratorOptions;
        use $c::specimen::{Psd, Specimen};
        use $c::drying::{drying_engine, DryingOptions, DryingRun, FrontUpdate, DEFAULT_RELAX_DAMPING};
        use $c::forces::capillary::CapillaryModel;
        let m = Material::fly_ash();
        let psd = Psd::preset("4-32").unwrap();
        let width: f64 = std::env::var("WIDTH").ok().map(|s| s.parse().unwrap()).unwrap_or(2e-3);
        let s = Specimen::generate(width, 2e-4, &psd, 0.5, 5e-5, 1, &GeneratorOptions::default()).unwrap();
        let base = EngineOptions { effects: Effects::relaxation(), beta: 0.1, damping: 1e5, threads: Some($threads), ..Default::default() };
        let ropts = EngineOptions { damping: DEFAULT_RELAX_DAMPING, beta: 0.2, ..base.clone() };
        let mut e = Engine::new(&s.positions, &s.radii, s.width, &m, ropts).unwrap();
        let mut r = Relaxation::new(RelaxOptions { displacement_tolerance: 1e-9, force_tolerance: 1e-3, max_steps: 200_000, force_reference: ForceReference::Initial, ..Default::default() }).unwrap();
        while r.advance(&mut e, 2000).unwrap().is_none() {}
        let mut opts = base.clone();
        opts.effects = Effects { capillary: true, ..Effects::relaxation() };
        let de = drying_engine(&e, &m, opts).unwrap();
        let dopts = DryingOptions { rate: 1e8, p_max: 1e5, front_update: FrontUpdate::EveryKSteps(10), capillary: CapillaryModel::Full,
            curve_every: 250.0, record_at: vec![0.0, 4e3, 1e4, 4e4], height: s.height, film: s.film, programme: Default::default() };
        DryingRun::new(de, &m, dopts).unwrap()
    }};
}
// This checkout runs its scenes through the core's scene runner (relaxation, then drying);
// the older commit may predate it, so it keeps the sequence spelled out above. Same numbers.
macro_rules! dry_scene {
    ($threads:expr) => {{
        use new::material::Material;
        use new::scene::{RelaxationOptions, SceneOptions, SceneRun};
        use new::solver::{Effects, EngineOptions, RelaxOptions, ForceReference};
        use new::specimen::generator::GeneratorOptions;
        use new::specimen::{Psd, Specimen};
        use new::drying::{DryingOptions, FrontUpdate, DEFAULT_RELAX_DAMPING};
        use new::forces::capillary::CapillaryModel;
        let m = Material::fly_ash();
        let psd = Psd::preset("4-32").unwrap();
        let width: f64 = std::env::var("WIDTH").ok().map(|s| s.parse().unwrap()).unwrap_or(2e-3);
        let s = Specimen::generate(width, 2e-4, &psd, 0.5, 5e-5, 1, &GeneratorOptions::default()).unwrap();
        let engine = EngineOptions { effects: Effects { capillary: true, ..Effects::relaxation() }, beta: 0.1, damping: 1e5, threads: Some($threads), ..Default::default() };
        let stop = RelaxOptions { displacement_tolerance: 1e-9, force_tolerance: 1e-3, max_steps: 200_000, force_reference: ForceReference::Initial, ..Default::default() };
        let relaxation = RelaxationOptions { damping: DEFAULT_RELAX_DAMPING, beta: 0.2, stop };
        let drying = DryingOptions { rate: 1e8, p_max: 1e5, front_update: FrontUpdate::EveryKSteps(10), capillary: CapillaryModel::Full,
            curve_every: 250.0, record_at: vec![0.0, 4e3, 1e4, 4e4], height: s.height, film: s.film, programme: Default::default() };
        let options = SceneOptions { engine, relaxation, drying, ..Default::default() };
        let mut run = SceneRun::new(&s.positions, &s.radii, s.width, &m, options).unwrap();
        run.relax(u64::MAX, |_| Ok::<(), new::Error>(())).unwrap();
        run.start_drying().unwrap();
        run
    }};
}

fn main() {
    if std::env::var("MODE").as_deref() == Ok("dry") {
        let threads: usize = std::env::var("THREADS").ok().map(|s| s.parse().unwrap()).unwrap_or(2);
        let chunk: u64 = std::env::var("CHUNK").ok().map(|s| s.parse().unwrap()).unwrap_or(2000);
        let chunks: usize = std::env::var("CHUNKS").ok().map(|s| s.parse().unwrap()).unwrap_or(usize::MAX);
        let mut a = dry!(old, threads);
        let mut b = dry_scene!(threads);
        let (mut ta, mut tb, mut ratios) = (0.0, 0.0, vec![]);
        loop {
            let t = Instant::now(); let da = a.advance(chunk).unwrap(); let x = t.elapsed().as_secs_f64();
            let t = Instant::now(); let db = b.advance(chunk).unwrap(); let y = t.elapsed().as_secs_f64();
            ta += x; tb += y; ratios.push(x / y);
            assert_eq!(a.steps(), b.drying().unwrap().steps());
            if da || db || ratios.len() >= chunks { break; }
        }
        ratios.sort_by(f64::total_cmp);
        println!("positions bitwise equal at the end: {}", a.engine().particles().position == b.engine().unwrap().particles().position);
        println!("drying on {threads} threads: old {ta:.2} s new {tb:.2} s, old/new {:.3}, median chunk ratio {:.3}, steps {}, particles {}, rebuilds old {} new {}", ta / tb, ratios[ratios.len() / 2], a.steps(), a.engine().particles().len(), a.engine().stats().neighbor_rebuilds, b.engine().unwrap().stats().neighbor_rebuilds);
        return;
    }
    let threads: usize = std::env::var("THREADS").ok().map(|s| s.parse().unwrap()).unwrap_or(1);
    let bursts: usize = std::env::var("BURSTS").ok().map(|s| s.parse().unwrap()).unwrap_or(40);
    let n: u64 = std::env::var("N").ok().map(|s| s.parse().unwrap()).unwrap_or(50);
    let mut a = engine!(old, threads);
    let mut b = engine!(new, threads);
    let np = a.particles().len() as f64;
    let (mut ta, mut tb, mut ratios) = (vec![], vec![], vec![]);
    for _ in 0..bursts {
        let t = Instant::now(); a.step_n(n).unwrap(); let x = t.elapsed().as_secs_f64() / n as f64;
        let t = Instant::now(); b.step_n(n).unwrap(); let y = t.elapsed().as_secs_f64() / n as f64;
        ta.push(x); tb.push(y); ratios.push(x / y);
    }
    for v in [&mut ta, &mut tb, &mut ratios] { v.sort_by(f64::total_cmp); }
    let m = bursts / 2;
    let same = a.particles().position == b.particles().position;
    println!("positions bitwise equal after {bursts} x {n} steps: {same}");
    println!("threads {threads}: old min {:.1} med {:.1} us/step ({:.3e}/s) | new min {:.1} med {:.1} us/step ({:.3e}/s) | old/new median ratio {:.3}",
        ta[0]*1e6, ta[m]*1e6, np/ta[0], tb[0]*1e6, tb[m]*1e6, np/tb[0], ratios[m]);
}
RUST
(cd "$work/ab" && CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$work/target}" cargo build --release -q)
"${CARGO_TARGET_DIR:-$work/target}/release/ab_engine"
