//! Neighbour search: a cell grid builds a Verlet pair list with a skin; the list is rebuilt when
//! the two largest displacements since the last build add up to more than the skin, so no pair
//! that comes within the force cutoff can be missing from it. Pairs are kept in a fixed sorted order (i < j, by i
//! then j), so every pass over them is deterministic.

use nalgebra::Vector2;
use rayon::prelude::*;

/// Particles per task of the build (the output does not depend on it).
const BUILD_CHUNK: usize = 256;

/// One listed pair with the geometry the force law needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    pub i: u32,
    pub j: u32,
    /// R_i + R_j, m.
    pub radius_sum: f64,
    /// Effective radius 2 R_i R_j / (R_i + R_j) of Eq. 2, m.
    pub effective_radius: f64,
}

#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    pub pairs: Vec<Pair>,
    /// Per-particle pair entries (CSR): entries[offsets[i]..offsets[i + 1]] are `pair << 1 | role`,
    /// role 0 when the particle is the pair's `i`, 1 when it is its `j`; sorted by pair index.
    pub offsets: Vec<u32>,
    pub entries: Vec<u32>,
    /// pairs[pair_starts[i]..pair_starts[i + 1]] are the pairs listed from particle i (as `i`):
    /// the pairs are sorted by `i`, then `j`.
    pub pair_starts: Vec<u32>,
    /// Centres at the last build, m.
    pub reference: Vec<Vector2<f64>>,
    /// Extra distance beyond the cutoff kept in the list, m.
    pub skin: f64,
    /// Interaction cutoff of the force law (surface gap), m.
    pub cutoff: f64,
    /// Cells of the centres at the last build for the local rebuild check, made on first use.
    drift_grid: Option<DriftGrid>,
    /// The last local bound ([`NeighborList::local_drift_bound`]), grown by twice each later
    /// step's largest displacement: still a bound until the skin, with no pass over the
    /// particles. `None` until the first local check after a build.
    carried_bound: Option<f64>,
}

/// A coarse grid of the centres at the last build, for [`NeighborList::local_drift_bound`]:
/// cells of side `2 r_max + cutoff + 2 skin`, so two particles whose drifts add up to at most
/// two skins and that can have come within the cutoff of each other sit in the same or in
/// neighbouring cells.
#[derive(Debug, Clone, Default)]
struct DriftGrid {
    /// The cell of each particle (row-major, `nx` cells per row).
    cell: Vec<u32>,
    nx: usize,
    ny: usize,
    /// Scratch: the two largest squared drifts in each cell.
    top: Vec<[f64; 2]>,
}

impl NeighborList {
    pub fn new(cutoff: f64, skin: f64) -> Self {
        NeighborList { cutoff, skin, ..Default::default() }
    }

    /// Whether the list must be rebuilt, given the two largest displacements (m) of distinct
    /// particles since the last build: a pair's gap can have shrunk by at most the sum of its two
    /// displacements, so while that sum stays within the skin no pair that now lies within the
    /// cutoff can be missing. (The usual rule, largest displacement > skin / 2, is the special
    /// case of two equal displacements; one fast particle then rebuilds twice as often.)
    pub fn needs_rebuild(&self, largest: f64, second: f64) -> bool {
        largest + second > self.skin
    }

    /// A bound on d_i + d_j (m) over every pair of distinct particles that can have come within
    /// the cutoff since the last build, after a step whose largest displacement was `step` (m):
    /// the two largest drifts anywhere (`largest`, `second`, m) while they stay within the skin;
    /// beyond it, the local bound, carried forward from the last local check by twice the
    /// steps' largest displacements since, and checked again where that reaches the skin.
    /// The list must be rebuilt where the result exceeds the skin.
    pub fn drift_bound(
        &mut self,
        positions: &[Vector2<f64>],
        radii: &[f64],
        (largest, second): (f64, f64),
        step: f64,
    ) -> f64 {
        let global = largest + second;
        if let Some(b) = &mut self.carried_bound {
            // Each drift grew by at most the step (the margin covers the rounding of drifts).
            *b += 2.0 * step * (1.0 + 1e-9);
        }
        if !(global > self.skin && global <= 2.0 * self.skin) {
            return global;
        }
        match self.carried_bound {
            Some(b) if b <= self.skin => b.min(global),
            _ => {
                let b = self.local_drift_bound(positions, radii, global);
                self.carried_bound = Some(b);
                b
            }
        }
    }

    /// A bound on d_i + d_j (m) over every pair of distinct particles that can have come within
    /// the cutoff since the last build, where d is a particle's drift from its centre then
    /// (`positions` are the current centres): the largest sum of two drifts in a block of 3 x 3
    /// cells of the build's centres. Valid while `global` (the sum of the two largest drifts
    /// anywhere, m) is at most two skins; above that it returns `global`. So the list needs a
    /// rebuild only where one neighbourhood's particles moved by more than the skin, not
    /// wherever the fastest particle of the specimen and the second fastest, far from it, add
    /// up to it. The bound never exceeds `global`.
    pub fn local_drift_bound(
        &mut self,
        positions: &[Vector2<f64>],
        radii: &[f64],
        global: f64,
    ) -> f64 {
        if !(global <= 2.0 * self.skin) || positions.len() != self.reference.len() {
            return global;
        }
        let reach = self.cutoff + 2.0 * self.skin;
        let reference = &self.reference;
        let grid = self.drift_grid.get_or_insert_with(|| DriftGrid::new(reference, radii, reach));
        grid.top.fill([0.0; 2]);
        for (i, (x, x0)) in positions.iter().zip(reference).enumerate() {
            let c = grid.cell[i] as usize;
            grid.top[c] = keep_top_two(grid.top[c], (x - x0).norm_squared());
        }
        let mut worst = 0.0_f64;
        for cy in 0..grid.ny {
            for cx in 0..grid.nx {
                let mut t = [0.0; 2];
                for gy in cy.saturating_sub(1)..=(cy + 1).min(grid.ny - 1) {
                    for gx in cx.saturating_sub(1)..=(cx + 1).min(grid.nx - 1) {
                        let [a, b] = grid.top[gy * grid.nx + gx];
                        t = keep_top_two(keep_top_two(t, a), b);
                    }
                }
                worst = worst.max(t[0].sqrt() + t[1].sqrt());
            }
        }
        worst.min(global)
    }

    /// Rebuilds the list from scratch: every pair whose surface gap is below cutoff + skin.
    pub fn build(&mut self, positions: &[Vector2<f64>], radii: &[f64], parallel: bool) {
        let n = positions.len();
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        self.drift_grid = None;
        self.carried_bound = None;
        self.pairs.clear();
        if n == 0 {
            self.offsets = vec![0];
            self.pair_starts = vec![0];
            self.entries.clear();
            return;
        }
        let reach = self.cutoff + self.skin;
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        // Cells of the largest pair's reach, 3 x 3 stencil. (Finer cells with a per-particle
        // window visit fewer candidates but more cells, and timed slower: docs/engine.md.)
        let grid = CellGrid::new(positions, 2.0 * r_max + reach);
        let scan = |range: std::ops::Range<usize>| -> Vec<Pair> {
            let mut found = Vec::new();
            for i in range {
                let first = found.len();
                let (cx, cy) = grid.cell_of(positions[i]);
                for gy in cy.saturating_sub(1)..=(cy + 1).min(grid.ny - 1) {
                    for gx in cx.saturating_sub(1)..=(cx + 1).min(grid.nx - 1) {
                        for &j in grid.members(gx, gy) {
                            let j = j as usize;
                            if j <= i {
                                continue;
                            }
                            let limit = radii[i] + radii[j] + reach;
                            if (positions[j] - positions[i]).norm_squared() < limit * limit {
                                found.push(Pair {
                                    i: i as u32,
                                    j: j as u32,
                                    radius_sum: radii[i] + radii[j],
                                    effective_radius:
                                        crate::forces::interparticle::effective_radius(
                                            radii[i], radii[j],
                                        ),
                                });
                            }
                        }
                    }
                }
                found[first..].sort_unstable_by_key(|p| p.j);
            }
            found
        };
        let ranges: Vec<std::ops::Range<usize>> =
            (0..n).step_by(BUILD_CHUNK).map(|s| s..(s + BUILD_CHUNK).min(n)).collect();
        let lists: Vec<Vec<Pair>> = if parallel {
            ranges.into_par_iter().map(scan).collect()
        } else {
            ranges.into_iter().map(scan).collect()
        };
        for list in lists {
            self.pairs.extend(list);
        }
        self.build_entries(n);
    }

    fn build_entries(&mut self, n: usize) {
        let mut starts = vec![0u32; n + 1];
        let mut counts = vec![0u32; n + 1];
        for p in &self.pairs {
            starts[p.i as usize + 1] += 1;
            counts[p.i as usize + 1] += 1;
            counts[p.j as usize + 1] += 1;
        }
        for i in 0..n {
            starts[i + 1] += starts[i];
            counts[i + 1] += counts[i];
        }
        self.pair_starts = starts;
        let mut cursor = counts.clone();
        self.entries = vec![0; 2 * self.pairs.len()];
        // Pairs are visited in ascending index, so each particle's entries come out sorted.
        for (k, p) in self.pairs.iter().enumerate() {
            let k = k as u32;
            self.entries[cursor[p.i as usize] as usize] = k << 1;
            cursor[p.i as usize] += 1;
            self.entries[cursor[p.j as usize] as usize] = (k << 1) | 1;
            cursor[p.j as usize] += 1;
        }
        self.offsets = counts;
    }

    /// The pairs listed from particles `range` (as their `i`), a contiguous run of `pairs`.
    #[inline]
    pub fn pairs_from(&self, range: std::ops::Range<usize>) -> &[Pair] {
        &self.pairs[self.pair_starts[range.start] as usize..self.pair_starts[range.end] as usize]
    }

    /// The entries of particle i.
    #[inline]
    pub fn entries_of(&self, i: usize) -> &[u32] {
        &self.entries[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }
}

/// The two largest of `top` (sorted, largest first) and `x` (the rebuild rule's drifts; the
/// engine's update pass keeps its own two the same way).
#[inline]
pub(crate) fn keep_top_two(top: [f64; 2], x: f64) -> [f64; 2] {
    if x > top[0] {
        [x, top[0]]
    } else if x > top[1] {
        [top[0], x]
    } else {
        top
    }
}

impl DriftGrid {
    fn new(reference: &[Vector2<f64>], radii: &[f64], reach: f64) -> Self {
        if reference.is_empty() {
            return DriftGrid::default();
        }
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let grid = CellGrid::new(reference, 2.0 * r_max + reach);
        let mut cell = vec![0u32; reference.len()];
        for (c, w) in grid.start.windows(2).enumerate() {
            for &i in &grid.members[w[0] as usize..w[1] as usize] {
                cell[i as usize] = c as u32;
            }
        }
        DriftGrid { cell, nx: grid.nx, ny: grid.ny, top: vec![[0.0; 2]; grid.nx * grid.ny] }
    }
}

/// A uniform grid of square cells holding particle indices (counting sort, CSR layout).
struct CellGrid {
    origin: Vector2<f64>,
    size: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    members: Vec<u32>,
}

impl CellGrid {
    fn new(positions: &[Vector2<f64>], min_size: f64) -> Self {
        let mut lo = positions[0];
        let mut hi = positions[0];
        for p in positions {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let extent = hi - lo;
        // A particle far away must not blow up the cell count: keep at most about 4 cells per particle.
        let mut size = min_size.max(f64::MIN_POSITIVE);
        let max_cells = 4.0 * positions.len() as f64 + 16.0;
        while ((extent.x / size).floor() + 1.0) * ((extent.y / size).floor() + 1.0) > max_cells {
            size *= 2.0;
        }
        let nx = (extent.x / size).floor() as usize + 1;
        let ny = (extent.y / size).floor() as usize + 1;
        let mut grid = CellGrid {
            origin: lo,
            size,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            members: vec![0; positions.len()],
        };
        let cells: Vec<usize> = positions
            .iter()
            .map(|&p| {
                let (cx, cy) = grid.cell_of(p);
                cy * nx + cx
            })
            .collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 0..nx * ny {
            grid.start[c + 1] += grid.start[c];
        }
        let mut cursor = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.members[cursor[c] as usize] = i as u32;
            cursor[c] += 1;
        }
        grid
    }

    #[inline]
    fn cell_of(&self, p: Vector2<f64>) -> (usize, usize) {
        let cx = (((p.x - self.origin.x) / self.size) as usize).min(self.nx - 1);
        let cy = (((p.y - self.origin.y) / self.size) as usize).min(self.ny - 1);
        (cx, cy)
    }

    #[inline]
    fn members(&self, cx: usize, cy: usize) -> &[u32] {
        let c = cy * self.nx + cx;
        &self.members[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic pseudo-random sequence (xorshift) for test layouts.
    fn layout(n: usize, seed: u64) -> (Vec<Vector2<f64>>, Vec<f64>) {
        let mut s = seed;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut p = Vec::new();
        let mut r = Vec::new();
        for _ in 0..n {
            p.push(Vector2::new(next() * 4e-4, next() * 1e-4));
            r.push(2e-6 + next() * 8e-6);
        }
        (p, r)
    }

    fn brute_force(p: &[Vector2<f64>], r: &[f64], reach: f64) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                let limit = r[i] + r[j] + reach;
                if (p[j] - p[i]).norm_squared() < limit * limit {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    #[test]
    fn cell_grid_finds_exactly_the_brute_force_pairs_in_sorted_order() {
        let (p, r) = layout(600, 12345);
        let mut list = NeighborList::new(6e-6, 3e-6);
        list.build(&p, &r, false);
        let got: Vec<(u32, u32)> = list.pairs.iter().map(|q| (q.i, q.j)).collect();
        assert_eq!(got, brute_force(&p, &r, 9e-6));
        assert!(!got.is_empty());
    }

    #[test]
    fn a_wide_size_spread_finds_exactly_the_brute_force_pairs() {
        // Radii 2-16 um (the 4-32 um distribution): a few large particles among many small ones.
        let (p, mut r) = layout(900, 4242);
        for (k, x) in r.iter_mut().enumerate() {
            *x = if k % 17 == 0 { 16e-6 } else { 2e-6 + (*x - 2e-6) * 0.5 };
        }
        let mut list = NeighborList::new(6e-6, 1.5e-6);
        list.build(&p, &r, false);
        let got: Vec<(u32, u32)> = list.pairs.iter().map(|q| (q.i, q.j)).collect();
        assert_eq!(got, brute_force(&p, &r, 7.5e-6));
        assert!(got.len() > p.len());
    }

    #[test]
    fn parallel_build_equals_sequential_build() {
        let (p, r) = layout(800, 99);
        let mut a = NeighborList::new(6e-6, 3e-6);
        let mut b = NeighborList::new(6e-6, 3e-6);
        a.build(&p, &r, false);
        b.build(&p, &r, true);
        assert_eq!(a.pairs, b.pairs);
        assert_eq!(a.entries, b.entries);
    }

    #[test]
    fn entries_list_each_pair_once_per_member_in_ascending_order() {
        let (p, r) = layout(300, 7);
        let mut list = NeighborList::new(6e-6, 3e-6);
        list.build(&p, &r, false);
        assert_eq!(list.entries.len(), 2 * list.pairs.len());
        for i in 0..p.len() {
            let e = list.entries_of(i);
            assert!(e.windows(2).all(|w| w[0] < w[1]));
            for &code in e {
                let pair = list.pairs[(code >> 1) as usize];
                let member = if code & 1 == 0 { pair.i } else { pair.j };
                assert_eq!(member as usize, i);
            }
        }
    }

    #[test]
    fn the_local_drift_bound_keeps_every_close_pair_listed() {
        // Two fast particles far apart: the global rule would rebuild, the local one need not;
        // every pair whose gap is now below cutoff + skin - bound must be in the list.
        let (p, r) = layout(900, 31);
        let (cutoff, skin) = (6e-6, 3e-6);
        let mut tighter = 0;
        for seed in 1..40u64 {
            let mut list = NeighborList::new(cutoff, skin);
            list.build(&p, &r, false);
            let mut s = seed;
            let mut next = move || {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let mut moved = p.clone();
            for x in moved.iter_mut() {
                *x += Vector2::new(next(), next()) * 0.6e-6;
            }
            // One fast particle in the left quarter, one in the right quarter.
            let left = (0..900).filter(|&i| p[i].x < 1e-4).nth(seed as usize).unwrap();
            let right = (0..900).filter(|&i| p[i].x > 3e-4).nth(seed as usize).unwrap();
            let fast = [left, right];
            for (k, &i) in fast.iter().enumerate() {
                let angle = 6.0 * next();
                moved[i] += Vector2::new(angle.cos(), angle.sin()) * (1.6e-6 + 0.4e-6 * k as f64);
            }
            let drift: Vec<f64> = moved.iter().zip(&p).map(|(a, b)| (a - b).norm()).collect();
            let mut top = [0.0, 0.0];
            for &d in &drift {
                top = keep_top_two(top, d);
            }
            let global = top[0] + top[1];
            let bound = list.local_drift_bound(&moved, &r, global);
            assert!(bound <= global);
            tighter += usize::from(bound < 0.8 * global);
            let listed: std::collections::HashSet<(u32, u32)> =
                list.pairs.iter().map(|q| (q.i, q.j)).collect();
            for (i, j) in brute_force(&moved, &r, cutoff + skin - bound) {
                assert!(listed.contains(&(i, j)), "seed {seed}: pair ({i}, {j}) missing");
            }
            for i in 0..p.len() {
                for j in i + 1..p.len() {
                    let near = (moved[j] - moved[i]).norm() < r[i] + r[j] + cutoff;
                    if near {
                        assert!(drift[i] + drift[j] <= bound + 1e-18, "seed {seed}");
                    }
                }
            }
        }
        assert!(tighter > 20, "the local bound was tighter in only {tighter} of 39 layouts");
    }

    #[test]
    fn the_carried_bound_keeps_every_close_pair_listed_step_after_step() {
        // Two fast particles at the two ends drift a little at every step, the rest barely:
        // until the bound passes the skin, every pair within cutoff + skin - bound is listed.
        let (p, r) = layout(700, 5);
        let (cutoff, skin) = (6e-6, 3e-6);
        let mut list = NeighborList::new(cutoff, skin);
        list.build(&p, &r, false);
        let left = (0..700).find(|&i| p[i].x < 0.5e-4).unwrap();
        let right = (0..700).find(|&i| p[i].x > 3.5e-4).unwrap();
        let mut x = p.clone();
        let (mut steps, mut local_steps) = (0, 0);
        loop {
            let before = x.clone();
            for (k, xi) in x.iter_mut().enumerate() {
                let a = 0.37 * k as f64;
                let speed = if k == left || k == right { 0.12e-6 } else { 0.004e-6 };
                *xi += Vector2::new(a.cos(), a.sin()) * speed;
            }
            let step = x.iter().zip(&before).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
            let mut top = [0.0, 0.0];
            for (a, b) in x.iter().zip(&p) {
                top = keep_top_two(top, (a - b).norm());
            }
            let bound = list.drift_bound(&x, &r, (top[0], top[1]), step);
            steps += 1;
            if bound > skin || steps > 400 {
                break;
            }
            local_steps += usize::from(top[0] + top[1] > skin);
            let listed: std::collections::HashSet<(u32, u32)> =
                list.pairs.iter().map(|q| (q.i, q.j)).collect();
            for pair in brute_force(&x, &r, cutoff + skin - bound) {
                assert!(listed.contains(&pair), "step {steps}: pair {pair:?} missing");
            }
        }
        // The global rule would have rebuilt after about 13 steps, the local one much later.
        assert!(local_steps > 5, "{local_steps} steps past the global rule of {steps}");
        assert!(steps < 400, "the bound never reached the skin");
    }

    #[test]
    fn a_far_away_particle_does_not_explode_the_grid() {
        let p = vec![Vector2::new(0.0, 0.0), Vector2::new(1e-5, 0.0), Vector2::new(1e3, 1e3)];
        let r = vec![4e-6, 4e-6, 4e-6];
        let mut list = NeighborList::new(6e-6, 3e-6);
        list.build(&p, &r, false);
        assert_eq!(list.pairs.len(), 1);
    }
}
