//! Clusters and the exact cull without the pair list: at low pressure every grown disk meets
//! many neighbours, so the clusters come from cells that are cliques and a circle's cover test
//! from a scan of the cells around it. Where the pairs are listed, the cull reads them.

use std::f64::consts::PI;

use rayon::prelude::*;

use super::adjacency::Adjacency;
use super::cull;
use super::geometry::{self, Prim, Region, V2};
use super::FrontInput;
use crate::spatial::{CellGrid, UnionFind};

/// Mean number of overlapping grown neighbours per particle from which the pairs are not
/// listed (clusters from clique cells, a reached circle's neighbours from a scan of its cells).
pub(super) const CELLS_MIN_MEAN_NEIGHBOURS: usize = 6;
/// Touching pairs per particle (half the mean number of overlapping neighbours) from which the
/// cull is tried where the pairs are listed. Measured on the paper specimen of the scenes (then
/// 3838 particles, one core): at 3.1 pairs per particle (40 kPa) the cull costs 0.45 ms more
/// than it saves (2.67 against 2.24 ms), at 4.1 (30 kPa) it saves 6 %, at 6.7 (20 kPa) 43 %.
pub(super) const CULL_MIN_TOUCHING_PER_PARTICLE: usize = 4;

/// Fewest particles per task of the parallel cull (a task must outweigh its scheduling).
const PARTICLE_CHUNK: usize = 256;

/// Rough mean number of grown neighbours per particle (uniform density over the mold), to
/// choose how the pairs are visited (speed only).
pub(super) fn expected_neighbours(input: &FrontInput, r: f64) -> f64 {
    let n = input.positions.len();
    if n == 0 {
        return 0.0;
    }
    let mean_radius = input.radii.iter().sum::<f64>() / n as f64;
    let reach = 2.0 * (r + mean_radius);
    n as f64 / (input.width * input.height) * PI * reach * reach
}

/// Whether the disks (x_a, y_a, rho_a) and (x_b, y_b, rho_b) meet: d^2 <= (rho_a + rho_b)^2,
/// the same bits in either order and as `pair_relation`'s test.
#[inline]
pub(super) fn meets(xa: f64, ya: f64, rho_a: f64, xb: f64, yb: f64, rho_b: f64) -> bool {
    let (dx, dy) = (xb - xa, yb - ya);
    let reach = rho_a + rho_b;
    dx * dx + dy * dy <= reach * reach
}

/// Particles whose grown circle lies inside the union of the neighbours' grown disks (exact
/// certificate, `cull.rs`): they have no exposed piece.
pub(super) fn covered_particles(input: &FrontInput, r: f64, neighbours: &Adjacency) -> Vec<bool> {
    let n = input.positions.len();
    let certifier = cull::Certifier::new();
    (0..n)
        .into_par_iter()
        .with_min_len(PARTICLE_CHUNK)
        .map(|i| {
            let list = neighbours.of(i);
            list.len() >= 2
                && certifier.covered(
                    input.positions[i],
                    input.radii[i] + r,
                    list.iter()
                        .map(|&j| (input.positions[j as usize], input.radii[j as usize] + r)),
                )
        })
        .collect()
}

/// Side of the clique cells as a fraction of r: two centres in one cell are at most
/// 1.4 sqrt(2) r < 2 r apart, so their grown disks meet.
const CLIQUE_CELL: f64 = 1.4;
/// Largest reach of the clique-cell stencil (cells), beyond which listing pairs is cheaper.
const CLIQUE_STENCIL_MAX: i64 = 3;

/// The clusters without listing every touching pair (low pressure): None where the cells
/// would be too small (then every pair is listed).
///
/// In cells of side 1.4 r every two particles touch, so each cell is connected; two cells are
/// joined by their first touching pair, looked for only while they are apart. The components
/// are those of the touching pairs of `grid` (pairs in adjacent cells of it).
pub(super) fn clusters_by_cells(input: &FrontInput, r: f64, grid: &CellGrid) -> Option<UnionFind> {
    let n = input.positions.len();
    let rho_max = input.radii.iter().cloned().fold(0.0, f64::max) + r;
    let side = CLIQUE_CELL * r;
    let reach_cells = (2.0 * rho_max / side).ceil();
    if !(reach_cells <= CLIQUE_STENCIL_MAX as f64) {
        return None;
    }
    let q = reach_cells as i64;
    let cells = CellGrid::new(input.positions, side);
    if cells.cell_size() != side {
        return None;
    }
    // Copies in the order of `cells` (read contiguously): centre, grown radius, the cell in
    // `grid` (for the adjacency test, computed once per particle) and the index.
    let slots: Vec<(f64, f64, f64, usize, usize, usize)> = cells
        .items()
        .iter()
        .map(|&i| {
            let (gx, gy) = grid.cell_index(input.positions[i]);
            (input.positions[i].x, input.positions[i].y, input.radii[i] + r, gx, gy, i)
        })
        .collect();
    let cell_slots = |cx: i64, cy: i64| -> &[(f64, f64, f64, usize, usize, usize)] {
        &slots[cells.cell_range(cx, cy)]
    };
    let (nx, ny) = cells.dims();
    let touch = |a: &(f64, f64, f64, usize, usize, usize),
                 b: &(f64, f64, f64, usize, usize, usize)| {
        meets(a.0, a.1, a.2, b.0, b.1, b.2) && a.3.abs_diff(b.3) <= 1 && a.4.abs_diff(b.4) <= 1
    };
    let mut uf = UnionFind::new(n);
    for cy in 0..ny as i64 {
        for cx in 0..nx as i64 {
            let here = cell_slots(cx, cy);
            let Some(first) = here.first() else { continue };
            for b in &here[1..] {
                if !touch(first, b) {
                    return None;
                }
                uf.union(first.5, b.5);
            }
        }
    }
    for cy in 0..ny as i64 {
        for cx in 0..nx as i64 {
            let here = cell_slots(cx, cy);
            let Some(a0) = here.first() else { continue };
            for dy in 0..=q {
                for dx in -q..=q {
                    if dy == 0 && dx <= 0 {
                        continue;
                    }
                    let there = cell_slots(cx + dx, cy + dy);
                    let Some(b0) = there.first() else { continue };
                    if uf.find(a0.5) == uf.find(b0.5) {
                        continue;
                    }
                    if here.iter().any(|a| there.iter().any(|b| touch(a, b))) {
                        uf.union(a0.5, b0.5);
                    }
                }
            }
        }
    }
    Some(uf)
}

/// The cull without the pair list (low pressure): the certificate of `cull.rs`, with arcs fine
/// enough for the grown circle's size, and as certifying sets the grown disks of the particles
/// in the 3 x 3 cells of `grid` around (every disk that meets the circle is there; `slots` are
/// the grid's) and the container's obstacles.
pub(super) fn covered_by_cells(
    input: &FrontInput,
    r: f64,
    grid: &CellGrid,
    slots: &[(f64, f64, f64, u32)],
    container: &[(Prim, Region)],
    y_top: f64,
) -> Vec<bool> {
    let n = input.positions.len();
    let (w, h) = (input.width, input.height);
    let rho_max = input.radii.iter().cloned().fold(0.0, f64::max) + r;
    let r_min = input.radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let certifier =
        cull::Certifier::with_arcs(cull::Certifier::arcs_for(rho_max, CULL_DETAIL * r_min));
    let mut regions: Vec<&Region> = Vec::with_capacity(container.len());
    (0..n)
        .map(|i| {
            let (c, rho) = (input.positions[i], input.radii[i] + r);
            regions.clear();
            for (k, (_, region)) in container.iter().enumerate() {
                if geometry::may_touch_container(k as u32, c, rho, w, h, r, y_top) {
                    regions.push(region);
                }
            }
            // The particle's own cell first: certifying disks are mostly close by.
            let cells = grid.cells_around(c);
            let mut last: Option<(V2, f64)> = None;
            certifier.covered_by(c, rho, |a, b, t| {
                let in_disk = |cj: V2, rj: f64| {
                    cull::inside(a, cj, rj) && cull::inside(b, cj, rj) && cull::inside(t, cj, rj)
                };
                if let Some((cj, rj)) = last {
                    if in_disk(cj, rj) {
                        return true;
                    }
                }
                for region in &regions {
                    let certified = match **region {
                        Region::Disk { c: cj, rho: rj } => in_disk(cj, rj),
                        Region::Halves { h: halves, count } => {
                            halves.iter().take(count).all(|hk| {
                                [a, b, t].iter().all(|&p| cull::inside_half(p, hk.n, hk.b, rho))
                            })
                        }
                    };
                    if certified {
                        return true;
                    }
                }
                let scan = |list: &[(f64, f64, f64, u32)]| {
                    for &(xj, yj, rj, jj) in list {
                        let cj = V2::new(xj, yj);
                        if jj as usize != i && in_disk(cj, rj) {
                            return Some((cj, rj));
                        }
                    }
                    None
                };
                let found = cells.iter().find_map(|cell| scan(&slots[cell.clone()]));
                if found.is_some() {
                    last = found;
                }
                found.is_some()
            })
        })
        .collect()
}

/// Largest height (as a fraction of the smallest radius) by which the certificate's arc apexes
/// stand out beyond the grown circle.
const CULL_DETAIL: f64 = 0.25;
