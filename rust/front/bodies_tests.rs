//! Newton's third law for the capillary loads: closed water bodies balance under `Balanced`.

use super::*;
use crate::front::{compute, Front, FrontInput, Solid};
use crate::solver::scenes::random_packing;

const GAMMA: f64 = 0.07275;

fn front(pos: &[V2], radii: &[f64], w: f64, h: f64, p: f64, model: CapillaryModel) -> Front {
    let input = FrontInput { positions: pos, radii, width: w, height: h, near_pairs: None };
    compute(&input, p, GAMMA, model, None).expect("valid input")
}

/// The islands of a front with their imbalance |sum F| / sum |F|.
fn island_imbalances(f: &Front) -> Vec<f64> {
    f.bodies.iter().filter(|b| !b.touches_mold && b.load > 0.0).map(WaterBody::imbalance).collect()
}

/// Particles of radii `radii` round a pore, neighbours `gap` apart (m), centred at `centre`.
fn ring(radii: &[f64], gap: f64, centre: V2) -> Vec<V2> {
    let turn = |rho: f64| -> f64 {
        (0..radii.len())
            .map(|k| {
                let chord = radii[k] + radii[(k + 1) % radii.len()] + gap;
                2.0 * (chord / (2.0 * rho)).min(1.0).asin()
            })
            .sum()
    };
    let (mut lo, mut hi) = (radii.iter().cloned().fold(0.0, f64::max) + gap, 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if turn(mid) > std::f64::consts::TAU {
            lo = mid
        } else {
            hi = mid
        }
    }
    let rho = 0.5 * (lo + hi);
    let mut angle: f64 = 0.3;
    let mut pos = Vec::new();
    for k in 0..radii.len() {
        pos.push(centre + rho * V2::new(angle.cos(), angle.sin()));
        let chord = radii[k] + radii[(k + 1) % radii.len()] + gap;
        angle += 2.0 * (chord / (2.0 * rho)).asin();
    }
    pos
}

#[test]
fn a_two_particle_bridge_in_air_balances_and_the_caps_do_not() {
    // Unequal disks 0.5 um apart in the middle of an empty mold; at 100 kPa (2r = 2.9 um) the
    // bridge holds and air surrounds the pair.
    let pos = vec![V2::new(45e-6, 20e-6), V2::new(53.5e-6, 20e-6)];
    let radii = vec![5e-6, 3e-6];
    let b = front(&pos, &radii, 100e-6, 40e-6, 1e5, CapillaryModel::Balanced);
    assert_eq!(b.islands, vec![vec![0, 1]]);
    let island = &b.bodies[1];
    assert!(island.load > 0.0);
    assert!(island.imbalance() < 1e-12, "{}", island.imbalance());
    // The pair pulls itself together along the line of centres.
    assert!(b.forces[0].x > 0.0 && b.forces[1].x < 0.0);
    let caps = front(&pos, &radii, 100e-6, 40e-6, 1e5, CapillaryModel::Full);
    assert!(caps.bodies[1].imbalance() > 1e-2, "{}", caps.bodies[1].imbalance());
    assert_eq!(caps.bodies[1].depth, None);
    assert!(b.bodies[1].depth.unwrap() > 0.0);
}

#[test]
fn a_ring_round_a_water_pore_balances() {
    let radii = [5e-6, 4e-6, 5.5e-6, 3.5e-6, 4.5e-6, 5e-6, 3e-6];
    let pos = ring(&radii, 0.3e-6, V2::new(50e-6, 25e-6));
    let b = front(&pos, &radii, 100e-6, 50e-6, 1e5, CapillaryModel::Balanced);
    assert_eq!(b.islands, vec![(0..radii.len()).collect::<Vec<_>>()]);
    assert_eq!(b.pockets.len(), 1, "the pore holds water");
    assert!(b.bodies[1].water_area > 0.0);
    assert_eq!(b.bodies[1].water_area, b.pockets[0].water_area);
    assert!(b.bodies[1].imbalance() < 1e-12, "{}", b.bodies[1].imbalance());
    let caps = front(&pos, &radii, 100e-6, 50e-6, 1e5, CapillaryModel::Full);
    assert!(caps.bodies[1].imbalance() > 1e-3, "{}", caps.bodies[1].imbalance());
}

#[test]
fn islands_of_random_sparse_packings_balance_to_round_off() {
    // 120 um x 60 um, disks 2-6 um at least 0.3 um apart, 20-150 kPa.
    let mut islands = 0;
    let mut worst_caps: f64 = 0.0;
    for seed in 1..=8 {
        let pk =
            random_packing(120e-6, 60e-6, 0.0, 2e-6, 6e-6, 0.25, 0.3e-6, seed).expect("packing");
        for kpa in [20.0, 40.0, 70.0, 100.0, 150.0] {
            let b = front(
                &pk.positions,
                &pk.radii,
                pk.width,
                pk.height,
                kpa * 1e3,
                CapillaryModel::Balanced,
            );
            for x in island_imbalances(&b) {
                assert!(x < 1e-9, "seed {seed} at {kpa} kPa: island imbalance {x}");
                islands += 1;
            }
            // The mold body: its net force is what the mold takes; every body's particles
            // partition the specimen.
            let total: usize = b.bodies.iter().map(|body| body.particles.len()).sum();
            assert_eq!(total, pk.positions.len());
            let sum: V2 = b.forces.iter().sum();
            let by_bodies: V2 = b.bodies.iter().map(|body| body.net_force).sum();
            assert!(
                (sum - by_bodies).norm() <= 1e-12 * b.forces.iter().map(|f| f.norm()).sum::<f64>()
            );
            let caps = front(
                &pk.positions,
                &pk.radii,
                pk.width,
                pk.height,
                kpa * 1e3,
                CapillaryModel::Full,
            );
            worst_caps = island_imbalances(&caps).into_iter().fold(worst_caps, f64::max);
        }
    }
    assert!(islands >= 10, "only {islands} loaded islands: the test would prove little");
    assert!(worst_caps > 0.05, "the cap formula's worst island imbalance {worst_caps}");
}

#[test]
fn balanced_loads_of_a_connected_body_scale_the_line_loads_by_one_depth() {
    // Every particle of the mold body gets depth x its line loads; the depth gives the body the
    // caps' total magnitude.
    let pk = random_packing(120e-6, 60e-6, 10e-6, 2e-6, 6e-6, 0.35, 0.3e-6, 3).expect("packing");
    let f = front(&pk.positions, &pk.radii, pk.width, pk.height, 3e4, CapillaryModel::Balanced);
    let depth = f.bodies[0].depth.unwrap();
    let mut line = vec![V2::zeros(); pk.positions.len()];
    let mut acc = BodyDepth::default();
    for a in f.dry_arcs.iter().filter(|a| f.bodies[0].particles.binary_search(&a.particle).is_ok())
    {
        let l = dry_arc_line_load(3e4, GAMMA, pk.radii[a.particle], a.start_angle, a.end_angle);
        acc.add(l, arc_depth(pk.radii[a.particle], a.start_angle, a.end_angle));
        line[a.particle] += l;
    }
    assert!(acc.depth() > 0.0 && (acc.depth() - depth).abs() <= 1e-14 * depth);
    for &i in &f.bodies[0].particles {
        assert!((f.forces[i] - depth * line[i]).norm() <= 1e-12 * f.forces[i].norm().max(1e-30));
    }
    // Summed arc by arc, the balanced magnitudes equal the caps' (each arc's load is parallel
    // to its cap).
    let caps: f64 = f
        .dry_arcs
        .iter()
        .map(|a| {
            dry_arc_force(
                CapillaryModel::Full,
                3e4,
                GAMMA,
                pk.radii[a.particle],
                a.start_angle,
                a.end_angle,
            )
            .norm()
        })
        .sum();
    let balanced: f64 = f
        .dry_arcs
        .iter()
        .map(|a| {
            depth
                * dry_arc_line_load(3e4, GAMMA, pk.radii[a.particle], a.start_angle, a.end_angle)
                    .norm()
        })
        .sum();
    assert!(f.islands.is_empty());
    assert!((balanced - caps).abs() <= 1e-12 * caps, "{balanced} vs {caps}");
    // A particle with a dry arc is in a body; the solids the menisci touch include the faces.
    assert!(f
        .menisci
        .iter()
        .any(|m| m.solids.contains(&Solid::LeftFace) || m.solids.contains(&Solid::LeftRim)));
}
