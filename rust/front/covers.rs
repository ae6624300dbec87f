//! Stage 1, obstacles and covers: every obstacle (particle or mold boundary) grown by the
//! meniscus radius r, which grown disks meet (listed pairs, or a scan of the cells at low
//! pressure), the clusters they form, the exact cull of covered circles, and the intervals of
//! each boundary covered by the others. A particle's pieces are computed on demand
//! (`Obstacles::pieces`); the container's up front (the sky loop runs along them).

use std::f64::consts::{PI, TAU};

use super::adjacency::{owner_starts, Adjacency};
use super::clusters::{self, meets, CELLS_MIN_MEAN_NEIGHBOURS, CULL_MIN_TOUCHING_PER_PARTICLE};
use super::geometry::{self, Cover, PairRelation, Prim, Region};
use super::pieces::{self, Piece};
use super::{Cull, FrontInput, Walk};
use crate::error::Result;
use crate::spatial::{CellGrid, UnionFind};

/// The grown obstacles of one evaluation and what their pieces are computed from.
pub(super) struct Obstacles<'a, 'b> {
    pub input: &'a FrontInput<'b>,
    /// Meniscus radius, m.
    pub r: f64,
    /// Largest particle radius, m.
    pub r_max: f64,
    /// Particle count (the first container obstacle id).
    pub n32: u32,
    /// The container's boundaries (rims, faces, bottom, sky) and their regions.
    pub container: Vec<(Prim, Region)>,
    /// Cells of at least the largest grown diameter over the particle centres.
    pub grid: CellGrid,
    /// Particles whose grown disk meets a mold boundary.
    pub touches_mold: Vec<bool>,
    neighbours: Neighbours,
    covered: Vec<bool>,
    mold_covers: Vec<(u32, Cover)>,
    mold_start: Vec<usize>,
    container_pieces: Vec<Vec<Piece>>,
}

impl<'a, 'b> Obstacles<'a, 'b> {
    /// The obstacles at meniscus radius `r` (finite), and the clusters of the grown disks.
    pub fn build(
        input: &'a FrontInput<'b>,
        r: f64,
        cull: Cull,
        walk: Walk,
    ) -> Result<(Self, UnionFind)> {
        let (w, h) = (input.width, input.height);
        let r_max = input.radii.iter().cloned().fold(0.0, f64::max);
        let y_high =
            input.positions.iter().zip(input.radii).map(|(c, &rad)| c.y + rad).fold(h, f64::max);
        let y_top = y_high + 2.0 * r + w + h;
        let n32 = input.positions.len() as u32;
        let container = geometry::container(n32, w, h, r, y_top);
        let grid = CellGrid::new(input.positions, 2.0 * (r_max + r));
        let (uf, covered, neighbours) = touching(input, r, &grid, &container, y_top, cull, walk);
        let (touches_mold, mold_covers, mut ccov) =
            mold_covers(input, r, &container, y_top, &covered);
        let container_pieces = container_pieces(n32, &container, &mut ccov)?;
        let mold_start = owner_starts(input.positions.len(), mold_covers.iter().map(|&(o, _)| o));
        let obstacles = Obstacles {
            input,
            r,
            r_max,
            n32,
            container,
            grid,
            touches_mold,
            neighbours,
            covered,
            mold_covers,
            mold_start,
            container_pieces,
        };
        Ok((obstacles, uf))
    }

    /// Particles and container boundaries.
    pub fn count(&self) -> usize {
        self.covered.len() + self.container.len()
    }

    /// The grown boundary of obstacle `id`.
    pub fn prim(&self, id: u32) -> Prim {
        if id < self.n32 {
            let i = id as usize;
            Prim::Circle { c: self.input.positions[i], rho: self.input.radii[i] + self.r }
        } else {
            self.container[(id - self.n32) as usize].0
        }
    }

    /// Appends the exposed pieces of obstacle o to `out` (`own`, `blocks`: scratch): a
    /// particle's covers are those by its touching neighbours, then by the mold.
    pub fn pieces(
        &self,
        o: u32,
        own: &mut Vec<Cover>,
        blocks: &mut Vec<Cover>,
        out: &mut Vec<Piece>,
    ) {
        let (input, r, n) = (self.input, self.r, self.covered.len());
        let oi = o as usize;
        if oi >= n {
            out.extend_from_slice(&self.container_pieces[oi - n]);
            return;
        }
        if self.covered[oi] {
            return;
        }
        own.clear();
        match &self.neighbours {
            Neighbours::Listed(adjacency) => {
                for &j in adjacency.of(oi) {
                    push_own_pair_cover(input, r, o, j, own);
                }
            }
            Neighbours::Cells(slots) => {
                let (x, y, rho) =
                    (input.positions[oi].x, input.positions[oi].y, input.radii[oi] + r);
                for row in self.grid.rows_around(input.positions[oi]) {
                    for &(xj, yj, rho_j, j) in &slots[row] {
                        if j != o && meets(x, y, rho, xj, yj, rho_j) {
                            push_own_pair_cover(input, r, o, j, own);
                        }
                    }
                }
            }
        }
        own.extend(
            self.mold_covers[self.mold_start[oi]..self.mold_start[oi + 1]]
                .iter()
                .map(|&(_, cv)| cv),
        );
        pieces::exposed_circle(o, own, blocks, out);
    }
}

/// Which grown disks meet: the clusters, the culled circles and where a circle's neighbours
/// come from. At low pressure (every grown disk overlaps many neighbours) the clusters come
/// from cells that are cliques and a circle's neighbours from a scan of the cells around it,
/// so the (millions of) touching pairs are never listed; elsewhere every touching pair is
/// listed. The output is the same either way (the order of a circle's covers does not matter:
/// it sorts its own, and their entry keys differ).
fn touching(
    input: &FrontInput,
    r: f64,
    grid: &CellGrid,
    container: &[(Prim, Region)],
    y_top: f64,
    cull: Cull,
    walk: Walk,
) -> (UnionFind, Vec<bool>, Neighbours) {
    let n = input.positions.len();
    let use_cells = match cull {
        #[cfg(test)]
        Cull::Off => false,
        Cull::Auto => clusters::expected_neighbours(input, r) >= CELLS_MIN_MEAN_NEIGHBOURS as f64,
        #[cfg(test)]
        Cull::Always => true,
    };
    // The exact cull skips the covers of circles that have no exposed piece. It pays off only
    // where every circle is built (`Walk::All`, at low pressure): the air walk never reaches a
    // covered circle. Either way the output is the same.
    let want_cull = |dense: bool| match cull {
        #[cfg(test)]
        Cull::Off => false,
        Cull::Auto => walk.builds_all() && dense,
        #[cfg(test)]
        Cull::Always => true,
    };
    let clusters = if use_cells { clusters::clusters_by_cells(input, r, grid) } else { None };
    match clusters {
        Some(uf) => {
            let slots = grid.slots(input.positions, input.radii, r);
            let covered = if want_cull(true) {
                clusters::covered_by_cells(input, r, grid, &slots, container, y_top)
            } else {
                vec![false; n]
            };
            (uf, covered, Neighbours::Cells(slots))
        }
        None => {
            let mut uf = UnionFind::new(n);
            // Pairs whose grown disks meet (the same test as pair_relation's): from the
            // pairs known to hold every close pair where the disks reach less far, else from
            // the grid. The front does not depend on the order of the pairs.
            let touching = match input.near_pairs.filter(|near| reaches_less_far(r, near.gap)) {
                Some(near) => vec![meeting_pairs(input, r, near.pairs)],
                None => grid.touching_pair_parts(input.positions, input.radii, r),
            };
            let n_touching: usize = touching.iter().map(Vec::len).sum();
            let adjacency = Adjacency::new(n, &touching);
            let covered = if want_cull(n_touching >= CULL_MIN_TOUCHING_PER_PARTICLE * n) {
                clusters::covered_particles(input, r, &adjacency)
            } else {
                vec![false; n]
            };
            for &(ii, jj) in touching.iter().flatten() {
                uf.union(ii as usize, jj as usize);
            }
            (uf, covered, Neighbours::Listed(adjacency))
        }
    }
}

/// Whether grown disks of meniscus radius `r` meet only across gaps below `gap`, with a
/// margin that no rounding of the two tests can cross.
pub(crate) fn reaches_less_far(r: f64, gap: f64) -> bool {
    2.0 * r * (1.0 + 1e-9) + 1e-15 < gap
}

/// The pairs of `pairs` whose grown disks (radius + r) meet, by the grid's test and bits.
fn meeting_pairs(input: &FrontInput, r: f64, pairs: &[(u32, u32)]) -> Vec<(u32, u32)> {
    let (c, radii) = (input.positions, input.radii);
    pairs
        .iter()
        .copied()
        .filter(|&(i, j)| {
            let (a, b) = (i as usize, j as usize);
            let (dx, dy) = (c[b].x - c[a].x, c[b].y - c[a].y);
            let reach = (radii[a] + r) + (radii[b] + r);
            dx * dx + dy * dy <= reach * reach
        })
        .collect()
}

/// Covers between the particles and the container: which particles touch the mold, the
/// covers of the (uncovered) particles by the container (by owner, ascending), and the covers
/// of every container boundary by the particles and by the other boundaries.
#[allow(clippy::type_complexity)]
fn mold_covers(
    input: &FrontInput,
    r: f64,
    container: &[(Prim, Region)],
    y_top: f64,
    covered: &[bool],
) -> (Vec<bool>, Vec<(u32, Cover)>, Vec<Vec<Cover>>) {
    let n = input.positions.len();
    let n32 = n as u32;
    let (w, h) = (input.width, input.height);
    let mut touches_mold = vec![false; n];
    let mut scratch: Vec<Cover> = Vec::new();
    let mut mold_covers: Vec<(u32, Cover)> = Vec::new();
    let mut ccov: Vec<Vec<Cover>> = vec![Vec::new(); container.len()];
    for i in 0..n {
        let (c, rho) = (input.positions[i], input.radii[i] + r);
        for (k, (prim_k, region_k)) in container.iter().enumerate() {
            if !geometry::may_touch_container(k as u32, c, rho, w, h, r, y_top) {
                continue;
            }
            let id_k = n32 + k as u32;
            scratch.clear();
            geometry::cover_circle(c, rho, i as u32, region_k, id_k, &mut scratch);
            if !scratch.is_empty() {
                touches_mold[i] = true;
            }
            if !covered[i] {
                mold_covers.extend(scratch.iter().map(|&cv| (i as u32, cv)));
            }
            let region_i = Region::Disk { c, rho };
            cover_by(prim_k, id_k, &region_i, i as u32, &mut ccov[k]);
        }
    }
    for (k, (prim_k, _)) in container.iter().enumerate() {
        let id_k = n32 + k as u32;
        for (m, (_, region_m)) in container.iter().enumerate() {
            if m != k {
                cover_by(prim_k, id_k, region_m, n32 + m as u32, &mut ccov[k]);
            }
        }
    }
    (touches_mold, mold_covers, ccov)
}

/// Appends the cover of boundary `id` (`prim`) by `other`'s region.
fn cover_by(prim: &Prim, id: u32, other: &Region, other_id: u32, out: &mut Vec<Cover>) {
    match *prim {
        Prim::Circle { c, rho } => geometry::cover_circle(c, rho, id, other, other_id, out),
        Prim::Line { p, d, .. } => geometry::cover_line(p, d, id, other, other_id, out),
    }
}

/// The container's pieces from their covers.
fn container_pieces(
    n32: u32,
    container: &[(Prim, Region)],
    ccov: &mut [Vec<Cover>],
) -> Result<Vec<Vec<Piece>>> {
    let mut container_pieces: Vec<Vec<Piece>> = Vec::with_capacity(container.len());
    let mut blocks: Vec<Cover> = Vec::new();
    for (k, cov) in ccov.iter_mut().enumerate() {
        let id32 = n32 + k as u32;
        let mut out = Vec::new();
        match container[k].0 {
            Prim::Circle { .. } => pieces::exposed_circle(id32, cov, &mut blocks, &mut out),
            Prim::Line { t0, t1, .. } => {
                let end_keys =
                    ((n32 + geometry::RIGHT_RIM, id32), (id32, n32 + geometry::LEFT_RIM));
                pieces::exposed_line(id32, t0, t1, end_keys, cov, &mut out)?
            }
        }
        container_pieces.push(out);
    }
    Ok(container_pieces)
}

/// Where a circle's touching neighbours come from.
pub(super) enum Neighbours {
    /// The listed touching pairs.
    Listed(Adjacency),
    /// A scan of the 3 x 3 cells of the grid around the circle (its slots: centre, grown
    /// radius, index), at low pressure where the pairs are not listed.
    Cells(Vec<(f64, f64, f64, u32)>),
}

/// The cover of particle o by its touching neighbour j. The pair is decided in the order
/// (lower, higher) index, so both circles get their covers from the same decision (the same
/// bits for the angle theta_ij, and theta_ji = theta_ij + pi).
#[inline]
fn push_own_pair_cover(input: &FrontInput, r: f64, o: u32, j: u32, out: &mut Vec<Cover>) {
    let (ii, jj) = (o.min(j), o.max(j));
    let (i, k) = (ii as usize, jj as usize);
    let (ci, cj) = (input.positions[i], input.positions[k]);
    let (ri, rj) = (input.radii[i] + r, input.radii[k] + r);
    let own_is_i = o == ii;
    match geometry::pair_relation_for(ci, ri, ii, cj, rj, jj, [own_is_i, !own_is_i]) {
        PairRelation::Disjoint => {}
        PairRelation::IInsideJ => {
            if own_is_i {
                out.push(Cover { start: 0.0, end: TAU, entry: (ii, jj), exit: (jj, ii) })
            }
        }
        PairRelation::JInsideI => {
            if !own_is_i {
                out.push(Cover { start: 0.0, end: TAU, entry: (jj, ii), exit: (ii, jj) })
            }
        }
        PairRelation::Crossing { theta_ij, alpha_i, alpha_j } => {
            if own_is_i {
                out.push(Cover {
                    start: theta_ij - alpha_i,
                    end: theta_ij + alpha_i,
                    entry: (ii, jj),
                    exit: (jj, ii),
                });
            } else {
                let theta_ji = theta_ij + PI;
                out.push(Cover {
                    start: theta_ji - alpha_j,
                    end: theta_ji + alpha_j,
                    entry: (jj, ii),
                    exit: (ii, jj),
                });
            }
        }
    }
}
