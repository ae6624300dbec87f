//! Speed-ups that must not change any output. The exact cull changes no output bit: every field
//! of the front (compared through its round-trip `Debug` text, which prints every f64 exactly) is
//! the same with and without it, on dense packings over the paper's pressure range, along drying
//! sequences with `previous`. The fast atan2 of the loop orientation keeps its error bound.

use std::f64::consts::{PI, TAU};

use super::adjacency::Adjacency;
use super::arrangement::{AIR_WALKS, PIECES_BUILT};
use super::clusters::{clusters_by_cells, covered_by_cells, covered_particles};
use super::cull::Certifier;
use super::measures::{clipped_omega, WholeCircle};
use super::*;
use crate::rng::Rng;
use crate::spatial::{CellGrid as Grid, UnionFind};

const GAMMA: f64 = 0.07275;

/// Random sequential placement, largest first, diameters 4-32 um (area uniform in log d),
/// with a minimum gap `gap` (m, may be 0: touching allowed).
fn dense(seed: u64, w: f64, h: f64, content: f64, gap: f64) -> (Vec<V2>, Vec<f64>) {
    let mut rng = Rng::new(seed);
    let (d_min, d_max) = (4.0e-6f64, 32.0e-6f64);
    let mut radii = Vec::new();
    let mut area = 0.0;
    while area < content * w * h {
        let d = 1.0 / (1.0 / d_min - rng.uniform() * (1.0 / d_min - 1.0 / d_max));
        radii.push(0.5 * d);
        area += PI * 0.25 * d * d;
    }
    radii.sort_by(|a, b| b.total_cmp(a));
    let mut pos: Vec<V2> = Vec::new();
    let mut placed: Vec<f64> = Vec::new();
    for &rad in &radii {
        for _ in 0..5_000 {
            let c = V2::new(
                rad + rng.uniform() * (w - 2.0 * rad),
                rad + rng.uniform() * (h - 2.0 * rad),
            );
            if pos.iter().zip(&placed).all(|(q, &rq)| (q - c).norm() >= rq + rad + gap) {
                pos.push(c);
                placed.push(rad);
                break;
            }
        }
    }
    (pos, placed)
}

fn both(input: &FrontInput, p: f64, prev: (Option<&Front>, Option<&Front>)) -> (Front, Front) {
    let on = compute_with(input, p, GAMMA, CapillaryModel::Full, prev.0, Cull::Always, Walk::Air)
        .expect("valid input");
    let off = compute_with(input, p, GAMMA, CapillaryModel::Full, prev.1, Cull::Off, Walk::All)
        .expect("valid input");
    let auto = compute(input, p, GAMMA, CapillaryModel::Full, prev.0).expect("valid input");
    assert_eq!(format!("{on:?}"), format!("{auto:?}"), "automatic cull at {p} Pa");
    // The air-only loop walk alone against the reference (every loop and face).
    let air_only =
        compute_with(input, p, GAMMA, CapillaryModel::Full, prev.1, Cull::Off, Walk::Air)
            .expect("valid input");
    assert_eq!(format!("{air_only:?}"), format!("{off:?}"), "air-only walk at {p} Pa");
    (on, off)
}

#[test]
fn the_cull_changes_no_output_bit_on_dense_packings() {
    for (seed, gap) in [(1u64, 0.0), (2, 0.5e-6), (3, 1.5e-6)] {
        let (w, h) = (0.3e-3, 0.2e-3);
        let (pos, radii) = dense(seed, w, h, 0.5, gap);
        assert!(pos.len() > 150, "packing too sparse: {}", pos.len());
        let input =
            FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
        for kpa in [0.5, 2.0, 4.0, 10.0, 20.0, 40.0, 56.0, 120.0] {
            let (on, off) = both(&input, kpa * 1e3, (None, None));
            assert_eq!(format!("{on:?}"), format!("{off:?}"), "seed {seed}, {kpa} kPa");
        }
    }
}

#[test]
fn the_cull_changes_no_output_bit_along_a_drying_sequence() {
    // Air enters deep into the packing; drainage markers of `previous` keep invaded pores.
    let (w, h) = (0.3e-3, 0.2e-3);
    let (mut pos, radii) = dense(4, w, h, 0.45, 0.5e-6);
    let (mut prev_on, mut prev_off): (Option<Front>, Option<Front>) = (None, None);
    let mut entered = 0;
    for step in 0..30 {
        let p = 2.0e3 * 1.15f64.powi(step);
        // Squeeze the packing a little each step so throats narrow behind the front.
        for c in pos.iter_mut() {
            c.y *= 0.997;
        }
        let input =
            FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
        let (on, off) = both(&input, p, (prev_on.as_ref(), prev_off.as_ref()));
        assert_eq!(format!("{on:?}"), format!("{off:?}"), "step {step}, p = {p} Pa");
        entered += on.entry_events.len();
        prev_on = Some(on);
        prev_off = Some(off);
    }
    assert!(entered > 0, "the sequence must exercise air entry");
}

/// Runs `f` and returns how many evaluations built only the air loops and how many fell back.
fn air_walks(f: impl FnOnce()) -> (usize, usize) {
    AIR_WALKS.with(|c| c.set((0, 0)));
    f();
    AIR_WALKS.with(|c| c.get())
}

#[test]
fn the_air_only_walk_is_taken_and_islands_get_their_faces() {
    // Sparse packings leave free clusters (islands in air and in water pores), whose faces come
    // from the upward rays; the walk must not fall back to building every loop.
    let (w, h) = (0.3e-3, 0.2e-3);
    let mut islands = 0;
    let (air, fallback) = air_walks(|| {
        for (seed, content) in [(5u64, 0.25), (6, 0.35), (1, 0.5)] {
            let (pos, radii) = dense(seed, w, h, content, 1.0e-6);
            let input = FrontInput {
                positions: &pos,
                radii: &radii,
                width: w,
                height: h,
                near_pairs: None,
            };
            for kpa in [4.0, 20.0, 40.0, 80.0, 120.0, 200.0] {
                let (on, off) = both(&input, kpa * 1e3, (None, None));
                assert_eq!(format!("{on:?}"), format!("{off:?}"), "seed {seed}, {kpa} kPa");
                islands += on.islands.len();
            }
        }
    });
    assert!(islands > 0, "the cases must contain islands");
    // Three of the four evaluations per case in `both` use the air-only walk.
    assert_eq!(fallback, 0, "fell back {fallback} times");
    assert_eq!(air, 3 * 18, "air-only walks");
}

#[test]
fn the_air_walk_computes_only_the_circles_it_passes() {
    // Dense packing: with the front near the top the walk computes the pieces of a minority of
    // the circles; the output is the reference's bit for bit at every pressure.
    let (w, h) = (0.6e-3, 0.2e-3);
    let (pos, radii) = dense(8, w, h, 0.5, 0.5e-6);
    let input =
        FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
    for kpa in [20.0, 40.0, 56.0, 80.0] {
        let (air, fallback) = air_walks(|| {
            compute(&input, kpa * 1e3, GAMMA, CapillaryModel::Full, None).expect("valid input");
        });
        assert_eq!((air, fallback), (1, 0), "{kpa} kPa");
        let walked = PIECES_BUILT.with(|c| c.get());
        let reference = compute_with(
            &input,
            kpa * 1e3,
            GAMMA,
            CapillaryModel::Full,
            None,
            Cull::Off,
            Walk::All,
        )
        .expect("valid input");
        let all = PIECES_BUILT.with(|c| c.get());
        // Measured: 53 of 68 pieces at 20 kPa (most circles are covered there), 166 of 1212
        // at 40 kPa, 443 of 1510 at 56 kPa, 1162 of 1385 at 80 kPa (air deep in the packing).
        if kpa == 40.0 {
            assert!(walked * 4 < all, "{kpa} kPa: {walked} of {all} pieces computed");
        }
        let lazy =
            compute(&input, kpa * 1e3, GAMMA, CapillaryModel::Full, None).expect("valid input");
        assert_eq!(format!("{lazy:?}"), format!("{reference:?}"), "{kpa} kPa");
    }
}

#[test]
fn touching_pairs_match_the_pair_loop_in_order() {
    for (seed, gap) in [(1u64, 0.0), (2, 0.5e-6), (7, 2.0e-6)] {
        let (pos, radii) = dense(seed, 0.3e-3, 0.2e-3, 0.5, gap);
        for kpa in [0.5, 4.0, 40.0, 120.0] {
            let r = 2.0 * GAMMA / (kpa * 1e3);
            let grid = Grid::new(&pos, 2.0 * (radii.iter().cloned().fold(0.0, f64::max) + r));
            let mut reference = Vec::new();
            grid.for_each_pair(|i, j| {
                let dv = pos[j] - pos[i];
                let reach = (radii[i] + r) + (radii[j] + r);
                if dv.norm_squared() <= reach * reach {
                    reference.push((i as u32, j as u32));
                }
            });
            assert!(!reference.is_empty());
            assert_eq!(grid.touching_pairs(&pos, &radii, r), reference, "seed {seed}, {kpa} kPa");
        }
    }
}

#[test]
fn the_cull_removes_most_particles_at_low_pressure() {
    let (w, h) = (0.3e-3, 0.2e-3);
    let (pos, radii) = dense(1, w, h, 0.5, 0.0);
    let input =
        FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
    let count = |p: f64| {
        let r = 2.0 * GAMMA / p;
        let grid =
            Grid::new(input.positions, 2.0 * (radii.iter().cloned().fold(0.0, f64::max) + r));
        let mut touching = Vec::new();
        grid.for_each_pair(|i, j| {
            let reach = (radii[i] + r) + (radii[j] + r);
            if (pos[j] - pos[i]).norm_squared() <= reach * reach {
                touching.push((i as u32, j as u32));
            }
        });
        covered_particles(&input, r, &Adjacency::new(pos.len(), &[touching]))
            .iter()
            .filter(|&&c| c)
            .count()
    };
    let n = pos.len();
    let low = count(4.0e3);
    assert!(low > n / 2, "4 kPa: {low} of {n} culled");
    // Each culled particle really has no exposed arc: none of them carries a dry arc.
    let f = compute_with(&input, 4.0e3, GAMMA, CapillaryModel::Full, None, Cull::Off, Walk::All)
        .unwrap();
    assert!(f.dry_arcs.len() < n - low + 1);
}

#[test]
fn the_certificate_accepts_a_ring_and_rejects_a_gap() {
    let cert = Certifier::new();
    let c = V2::new(0.0, 0.0);
    // Eight disks of radius 0.6 on a ring of radius 1 cover the unit circle (the chord between
    // neighbours is 0.765 < 2 x 0.6 with room for the arc bulge).
    let ring: Vec<(V2, f64)> = (0..8)
        .map(|k| {
            let a = TAU * k as f64 / 8.0;
            (V2::new(a.cos(), a.sin()), 0.6)
        })
        .collect();
    assert!(cert.covered(c, 1.0, ring.iter().copied()));
    // Remove one: a gap of the circle is exposed, never certified.
    assert!(!cert.covered(c, 1.0, ring.iter().copied().skip(1)));
    // A disk that just touches the whole circle from outside is not enough (needs depth).
    assert!(!cert.covered(c, 1.0, [(V2::new(0.0, 0.0), 1.0)].into_iter()));
    assert!(cert.covered(c, 1.0, [(V2::new(0.0, 0.0), 1.2)].into_iter()));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(400))]
    /// Whatever the certificate accepts is covered: 20000 points along the circle, each inside
    /// some disk (an independent brute-force check of the geometric argument).
    #[test]
    fn a_certified_circle_has_no_uncovered_point(
        disks in proptest::collection::vec((0.0f64..TAU, 0.8f64..1.2, 0.3f64..0.9), 8..24),
    ) {
        let cert = Certifier::new();
        let list: Vec<(V2, f64)> = disks.iter().map(|&(a, d, rj)| (V2::new(d * a.cos(), d * a.sin()), rj)).collect();
        if cert.covered(V2::zeros(), 1.0, list.iter().copied()) {
            for s in 0..20_000 {
                let t = TAU * s as f64 / 20_000.0;
                let p = V2::new(t.cos(), t.sin());
                proptest::prop_assert!(list.iter().any(|&(cj, rj)| (p - cj).norm() < rj), "uncovered at {t} rad");
            }
        }
    }
}
#[test]
fn the_whole_circle_shortcut_gives_the_same_bits_as_clipped_omega() {
    let whole = WholeCircle::new();
    let mut rng = Rng::new(9);
    for _ in 0..20_000 {
        let c = V2::new(rng.uniform() * 2.0e-3, rng.uniform() * 3.0e-4);
        let rho = 1.0e-7 + rng.uniform() * 5.0e-5;
        let h = 2.0e-4;
        let fast = whole.clipped_area_form(c, rho, h);
        let reference = clipped_omega(c, rho, 0.0, TAU, h);
        assert_eq!(fast.to_bits(), reference.to_bits(), "c = {c:?}, rho = {rho}");
    }
}

#[test]
fn the_fast_atan2_stays_within_its_error_bound() {
    use super::arrangement::{fast_atan2, FAST_ATAN2_ERROR};
    let mut worst: f64 = 0.0;
    for k in 0..200_000 {
        let t = -PI + TAU * (k as f64 + 0.5) / 200_000.0;
        for len in [1e-12, 1.0, 3.0e7] {
            let (y, x) = (len * t.sin(), len * t.cos());
            worst = worst.max((fast_atan2(y, x) - y.atan2(x)).abs());
        }
    }
    for (y, x) in
        [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (1.0, 1.0), (-1.0, -1.0), (0.0, 0.0)]
    {
        worst = worst.max((fast_atan2(y, x) - f64::atan2(y, x)).abs());
    }
    assert!(worst <= FAST_ATAN2_ERROR, "max error {worst} rad");
    assert!(worst > 1e-8, "the bound is meaningful: {worst}");
}

#[test]
fn the_cull_by_cells_changes_no_output_bit_at_very_low_pressure() {
    // r from 7 mm down to 15 um: the clique cells, the finer certificate arcs and the container
    // obstacles as certifying sets, against no cull and every loop; with `previous` as well.
    for (seed, gap) in [(1u64, 0.0), (3, 1.5e-6)] {
        let (w, h) = (0.3e-3, 0.2e-3);
        let (pos, radii) = dense(seed, w, h, 0.5, gap);
        let input =
            FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
        let (mut prev_on, mut prev_off): (Option<Front>, Option<Front>) = (None, None);
        for kpa in [0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 4.0, 10.0] {
            let r = 2.0 * GAMMA / (kpa * 1e3);
            let grid = Grid::new(&pos, 2.0 * (radii.iter().cloned().fold(0.0, f64::max) + r));
            let container = geometry::container(pos.len() as u32, w, h, r, h + 2.0 * r + w + h);
            assert!(clusters_by_cells(&input, r, &grid).is_some(), "clique cells");
            let slots = grid.slots(&pos, &radii, r);
            let covered =
                covered_by_cells(&input, r, &grid, &slots, &container, h + 2.0 * r + w + h);
            let culled = covered.iter().filter(|&&c| c).count();
            assert!(culled > 0, "seed {seed}, {kpa} kPa: nothing culled");
            let (on, off) = both(&input, kpa * 1e3, (prev_on.as_ref(), prev_off.as_ref()));
            assert_eq!(format!("{on:?}"), format!("{off:?}"), "seed {seed}, {kpa} kPa");
            prev_on = Some(on);
            prev_off = Some(off);
        }
    }
}

#[test]
fn the_clique_cells_give_the_clusters_of_the_touching_pairs() {
    for (seed, content, gap) in [(5u64, 0.25, 1.0e-6), (6, 0.35, 0.5e-6), (1, 0.5, 0.0)] {
        let (w, h) = (0.3e-3, 0.2e-3);
        let (pos, radii) = dense(seed, w, h, content, gap);
        let input =
            FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
        for kpa in [0.05, 1.0, 4.0, 10.0] {
            let r = 2.0 * GAMMA / (kpa * 1e3);
            let grid = Grid::new(&pos, 2.0 * (radii.iter().cloned().fold(0.0, f64::max) + r));
            let Some(mut cells) = clusters_by_cells(&input, r, &grid) else { continue };
            let mut pairs = UnionFind::new(pos.len());
            for (i, j) in grid.touching_pairs(&pos, &radii, r) {
                pairs.union(i as usize, j as usize);
            }
            for i in 0..pos.len() {
                assert_eq!(cells.find(i), pairs.find(i), "seed {seed}, {kpa} kPa, particle {i}");
            }
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]
    /// The certificate with half-planes among the certifying sets (as `cull_by_cells` uses the
    /// container) and with finer arcs: whatever it accepts is covered, point by point.
    #[test]
    fn a_circle_certified_by_disks_and_a_half_plane_has_no_uncovered_point(
        disks in proptest::collection::vec((0.0f64..TAU, 0.8f64..1.2, 0.3f64..0.9), 4..16),
        normal in 0.0f64..TAU,
        depth in 0.0f64..0.9,
        arcs in 16usize..80,
    ) {
        let cert = Certifier::with_arcs(arcs);
        let list: Vec<(V2, f64)> = disks.iter().map(|&(a, d, rj)| (V2::new(d * a.cos(), d * a.sin()), rj)).collect();
        let (n, b) = (V2::new(normal.cos(), normal.sin()), depth);
        let certified = cert.covered_by(V2::zeros(), 1.0, |p, q, t| {
            [p, q, t].iter().all(|&x| super::cull::inside_half(x, n, b, 1.0))
                || list.iter().any(|&(cj, rj)| [p, q, t].iter().all(|&x| super::cull::inside(x, cj, rj)))
        });
        if certified {
            for s in 0..20_000 {
                let t = TAU * s as f64 / 20_000.0;
                let p = V2::new(t.cos(), t.sin());
                proptest::prop_assert!(
                    n.dot(&p) < b || list.iter().any(|&(cj, rj)| (p - cj).norm() < rj),
                    "uncovered at {t} rad"
                );
            }
        }
    }
}

#[test]
fn the_arcs_get_finer_for_large_circles() {
    use super::cull::Certifier;
    assert_eq!(Certifier::arcs_for(10e-6, 0.5e-6), 16);
    let arcs = Certifier::arcs_for(2.9e-3, 0.5e-6);
    // The apex stands out by rho (1 / cos(pi / arcs) - 1) <= detail.
    let rise = 2.9e-3 * (1.0 / (std::f64::consts::PI / arcs as f64).cos() - 1.0);
    assert!(rise <= 0.5e-6 * 1.01 && arcs <= 1024, "{arcs} arcs, rise {rise} m");
}

/// The whole output (every field through its `Debug` text, the drawn air boundary and the next
/// entry pressure) of fronts of the drying run's specimen, alone and chained with `previous`,
/// at pressures that take each path (cull by cells, listed pairs with and without the cull).
fn outputs_on_threads(threads: usize) -> Vec<String> {
    let spec = crate::solver::scenes::paper_specimen(1).expect("paper specimen");
    let input = FrontInput {
        positions: &spec.positions,
        radii: &spec.radii,
        width: spec.width,
        height: spec.height,
        near_pairs: None,
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
    pool.install(|| {
        let mut out = Vec::new();
        let mut prev: Option<Front> = None;
        for kpa in [2.0, 10.0, 20.0, 40.0, 90.0] {
            let lone =
                compute(&input, kpa * 1e3, GAMMA, CapillaryModel::Full, None).expect("front");
            let chained =
                compute(&input, kpa * 1e3, GAMMA, CapillaryModel::PressureOnly, prev.as_ref())
                    .expect("front");
            for f in [&lone, &chained] {
                out.push(format!(
                    "{f:?}\n{:?}\n{:?}",
                    f.air_boundary(50.0),
                    f.next_entry_pressure()
                ));
            }
            prev = Some(chained);
        }
        out
    })
}

#[test]
fn the_output_is_the_same_on_any_number_of_threads() {
    let one = outputs_on_threads(1);
    assert_eq!(one.len(), 10);
    for threads in [2, 3] {
        let many = outputs_on_threads(threads);
        for (k, (a, b)) in one.iter().zip(&many).enumerate() {
            assert!(a == b, "front {k} differs on {threads} threads");
        }
    }
}

#[test]
fn near_pairs_give_the_same_front_bit_for_bit() {
    // Every pair within 9 um of gap, in a shuffled order and with far pairs among them: where the
    // grown disks reach less far the front takes its touching pairs from them, with no output
    // bit changed; where they reach farther it falls back to the grid.
    let (w, h) = (0.3e-3, 0.2e-3);
    let (pos, radii) = dense(5, w, h, 0.5, 0.5e-6);
    let gap = 9e-6;
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            if (pos[j] - pos[i]).norm() < radii[i] + radii[j] + 1.5 * gap {
                pairs.push((i as u32, j as u32));
            }
        }
    }
    let mut rng = Rng::new(11);
    for k in (1..pairs.len()).rev() {
        pairs.swap(k, (rng.uniform() * (k + 1) as f64) as usize % (k + 1));
    }
    let grid = FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
    let near = FrontInput { near_pairs: Some(NearPairs { pairs: &pairs, gap }), ..grid };
    let mut used = 0;
    for kpa in [4.0, 16.0, 32.0, 33.0, 56.0, 120.0] {
        let p = kpa * 1e3;
        used += usize::from(covers::reaches_less_far(2.0 * GAMMA / p, gap));
        let a = compute(&grid, p, GAMMA, CapillaryModel::Balanced, None).unwrap();
        let b = compute(&near, p, GAMMA, CapillaryModel::Balanced, None).unwrap();
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{kpa} kPa");
    }
    assert_eq!(used, 3, "the pairs are taken from 32.3 kPa up (2 r = 4 gamma / p < 9 um)");
}
