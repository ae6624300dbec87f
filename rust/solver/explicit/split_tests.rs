//! The pair pass's split among threads: even work, and the same pair sums for any split as a
//! gather of one slot per pair.

use super::*;
use crate::solver::scenes::random_packing;

/// The reference order: the particles [start, start + out.len()) each sum their
/// slots in list order (beyond the cutoff a slot holds exact zeros, which change no sum).
fn gather_pair_sums(list: &NeighborList, slots: &[(V2, f64)], start: usize, out: &mut [PairSum]) {
    for (i, sum) in (start..).zip(out.iter_mut()) {
        *sum = PairSum::default();
        for &code in list.entries_of(i) {
            let (f, stiffness) = slots[(code >> 1) as usize];
            // Branch-free sign (the role is unpredictable); x * -1 is exact, so this equals
            // subtracting, and x * 1 is x.
            sum.add(f * (1.0 - 2.0 * (code & 1) as f64), stiffness);
        }
    }
}

fn bits(sums: &[PairSum]) -> Vec<[u64; 4]> {
    sums.iter()
        .map(|s| {
            [
                s.force.x.to_bits(),
                s.force.y.to_bits(),
                s.stiffness_max.to_bits(),
                s.stiffness_sum.to_bits(),
            ]
        })
        .collect()
}

#[test]
fn balanced_parts_cut_the_work_evenly() {
    // Particle i lists i - 1 pairs (i >= 1): work(i) = pair_starts[i] + i.
    let starts: Vec<u32> = (0..=100u32).map(|i| i * i.saturating_sub(1) / 2).collect();
    let parts = balanced_parts(&starts, 4);
    assert_eq!((parts.len(), parts[0], parts[4]), (5, 0, 100));
    let work = |i: usize| starts[i] as usize + i;
    for w in parts.windows(2) {
        let share = (work(w[1]) - work(w[0])) as f64;
        assert!((share / (work(100) as f64 / 4.0) - 1.0).abs() < 0.1, "{parts:?}");
    }
}

#[test]
fn scatter_and_gather_give_the_same_pair_sums_for_any_split() {
    let m = Material::fly_ash();
    let p = random_packing(0.6e-3, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, 3).unwrap();
    let mut e = Engine::new(&p.positions, &p.radii, p.width, &m, EngineOptions::default()).unwrap();
    e.step_n(50).unwrap();
    let (law, list, position) = (&e.law, &e.neighbors, &e.particles.position);
    let n = position.len();
    // One slot per pair, gathered per particle.
    let slots: Vec<(V2, f64)> = list
        .pairs
        .iter()
        .map(|p| pair_force(law, law.cutoff(), p, position).unwrap_or((V2::zeros(), 0.0)))
        .collect();
    let mut gathered = vec![PairSum::default(); n];
    gather_pair_sums(list, &slots, 0, &mut gathered);
    let reference = bits(&gathered);
    assert!(reference.iter().filter(|s| s[3] != 0).count() > n / 2, "most particles interact");
    for starts in [
        vec![0, n],
        balanced_parts(&list.pair_starts, 2),
        balanced_parts(&list.pair_starts, 5),
        vec![0, 1, 2, 77, n / 3, n - 1, n],
    ] {
        let mut sums = vec![PairSum::default(); n];
        for (start, part) in split_at_starts(&starts, &mut sums) {
            pair_sums_of_part(law, list, position, start, part);
        }
        assert_eq!(bits(&sums), reference, "parts {starts:?}");
        // The portable build of the batched pass, which a CPU without AVX2 runs.
        let mut portable = vec![PairSum::default(); n];
        for (start, part) in split_at_starts(&starts, &mut portable) {
            pair_sums(law, list, position, start, part);
        }
        assert_eq!(bits(&portable), reference, "portable, parts {starts:?}");
    }
}

#[test]
fn every_pair_closer_than_the_listed_gap_is_listed() {
    let m = Material::fly_ash();
    let p = random_packing(0.4e-3, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.2e-6, 5).unwrap();
    let options = EngineOptions { damping: 2e6, beta: 0.2, ..EngineOptions::default() };
    let mut e = Engine::new(&p.positions, &p.radii, p.width, &m, options).unwrap();
    let (mut checked, mut between_builds) = (0, 0);
    for _ in 0..40 {
        let builds = e.neighbor_builds();
        e.step_n(25).unwrap();
        between_builds += usize::from(e.neighbor_builds() == builds);
        let gap = e.listed_gap().expect("known after a step");
        let listed: std::collections::HashSet<(u32, u32)> =
            e.listed_pairs_by_id().into_iter().collect();
        let x = e.in_input_order(&e.particles().position);
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                if (x[j] - x[i]).norm() - p.radii[i] - p.radii[j] < gap {
                    assert!(listed.contains(&(i as u32, j as u32)), "pair {i}, {j} missing");
                    checked += 1;
                }
            }
        }
    }
    assert!(
        checked > 1000 && between_builds > 5,
        "{checked} pairs, {between_builds} without a build"
    );
}
