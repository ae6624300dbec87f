//! The water front: exact meniscus geometry, water loss, air entry and capillary forces
//! (paper 2.1; model.md sections 4 and 5).
//!
//! Construction (probe-centre space, see `docs/front.md`): every obstacle is grown by the meniscus
//! radius r = 2 gamma / p (Eq. 1); the exposed pieces of the grown boundaries are chained into
//! loops by combinatorial vertex keys; the free face that contains the sky (above the rim) is air,
//! and so is every face that held air before (drainage only). Exposed grown arcs become dry arcs,
//! vertices become menisci (probe arcs between the two tangent points). Areas follow in closed
//! form by Green's theorem with the form -(y - H) dx, which vanishes on the rim line and so clips
//! the air region to the mold below the rim for free.

mod arrangement;
mod bodies;
mod cull;
mod fasthash;
mod geometry;
pub(crate) mod restart;

use fasthash::{FastMap, FastSet};
use std::f64::consts::{PI, TAU};

use nalgebra::Vector2;
use rayon::prelude::*;

use crate::error::{require_positive, Error, Result};
use crate::forces::capillary::CapillaryModel;
use arrangement::{angle_in, Piece};
pub use bodies::WaterBody;
use geometry::{Cover, Key, PairRelation, Prim, Region, V2};

/// Particles and mold for one front evaluation (SI: m).
#[derive(Debug, Clone, Copy)]
pub struct FrontInput<'a> {
    /// Particle centres, m; each inside the mold (0 <= x <= width, y >= 0).
    pub positions: &'a [Vector2<f64>],
    /// Particle radii, m (> 0).
    pub radii: &'a [f64],
    /// Mold width W, m.
    pub width: f64,
    /// Rim height H (initial water level), m.
    pub height: f64,
}

/// A solid a meniscus or throat touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Solid {
    Particle(usize),
    LeftFace,
    RightFace,
    Bottom,
    LeftRim,
    RightRim,
}

impl Solid {
    /// Integer code used by the bindings: particle index >= 0; faces and rims negative
    /// (-1 left face, -2 right face, -3 bottom, -4 left rim corner, -5 right rim corner).
    pub fn code(self) -> i64 {
        match self {
            Solid::Particle(i) => i as i64,
            Solid::LeftFace => -1,
            Solid::RightFace => -2,
            Solid::Bottom => -3,
            Solid::LeftRim => -4,
            Solid::RightRim => -5,
        }
    }
}

/// A meniscus: the arc of radius r about `centre` from `start_angle` counter-clockwise to
/// `end_angle` (rad, end > start), air inside the circle; it touches `solids`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Meniscus {
    pub centre: Vector2<f64>,
    pub radius: f64,
    pub start_angle: f64,
    pub end_angle: f64,
    pub solids: [Solid; 2],
}

/// A dry arc of a particle: angles (rad, counter-clockwise, 0 <= start < 2 pi, start < end <
/// start + 2 pi) of its surface in air.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DryArc {
    pub particle: usize,
    pub start_angle: f64,
    pub end_angle: f64,
}

/// A dry piece of a mold face (x = 0, x = W or y = 0) from `start` to `end`, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrySegment {
    pub face: Solid,
    pub start: Vector2<f64>,
    pub end: Vector2<f64>,
}

/// Air passed a throat: the pair of solids, the middle of their gap (m) and the entry pressure
/// p = 4 gamma / gap (Pa), clamped to the pressure interval of this evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EntryEvent {
    pub throat: [Solid; 2],
    pub position: Vector2<f64>,
    pub pressure: f64,
}

/// Water held by an island, cut off from the bulk: its particles and water area (m^2 per m).
#[derive(Debug, Clone, PartialEq)]
pub struct Pocket {
    pub particles: Vec<usize>,
    pub water_area: f64,
}

/// The water front at one pressure.
#[derive(Debug, Clone)]
pub struct Front {
    pub pressure: f64,
    pub gamma: f64,
    /// r = 2 gamma / p, m (Eq. 1).
    pub meniscus_radius: f64,
    pub width: f64,
    pub height: f64,
    /// Air inside the mold below the rim, m^2 per m depth.
    pub air_area: f64,
    /// W H - air_area - solid_area, m^2 per m depth.
    pub water_area: f64,
    /// Particle area below the rim (each disk clipped at y = H), m^2 per m depth.
    pub solid_area: f64,
    pub menisci: Vec<Meniscus>,
    pub dry_arcs: Vec<DryArc>,
    pub dry_segments: Vec<DrySegment>,
    /// Air touches the mold bottom (end of a drying run).
    pub reached_bottom: bool,
    pub pockets: Vec<Pocket>,
    /// Particle clusters surrounded by air (no contact with the mold through water).
    pub islands: Vec<Vec<usize>>,
    /// The water bodies that carry capillary loads: first the one in contact with the mold
    /// (every particle not on an island), then one per island in the order of `islands`.
    pub bodies: Vec<WaterBody>,
    /// Capillary force on each particle, N per particle (the model chosen, `bodies.rs`).
    pub forces: Vec<Vector2<f64>>,
    pub entry_events: Vec<EntryEvent>,
    next_entry: Option<f64>,
    air_paths: Vec<Vec<PathPiece>>,
    /// Drainage markers: (particle, angle) samples along each dry arc.
    dry_marks: Vec<(usize, f64)>,
    /// Ordered vertex keys (solid pairs) of the air menisci.
    air_keys: FastSet<(Solid, Solid)>,
    /// The particles the air walk passed (computed up front by the next evaluation).
    walked: WalkHint,
}

/// A speed hint carried from one evaluation to the next; it changes no result, so it is left
/// out of the `Debug` text the tests compare.
#[derive(Clone, Default)]
struct WalkHint(Vec<u32>);

impl std::fmt::Debug for WalkHint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("WalkHint")
    }
}

/// Everything a particle's pieces are computed from (shared by the walk and the parallel
/// precomputation of the pieces the previous walk needed).
struct PieceBuilder<'a, 'b> {
    input: &'a FrontInput<'b>,
    r: f64,
    grid: &'a Grid,
    neighbours: &'a Neighbours,
    covered: &'a [bool],
    mold_covers: &'a [(u32, Cover)],
    mold_start: &'a [usize],
    container_pieces: &'a [Vec<Piece>],
}

impl PieceBuilder<'_, '_> {
    /// Appends the exposed pieces of obstacle o to `out` (`own`, `blocks`: scratch).
    fn pieces(&self, o: u32, own: &mut Vec<Cover>, blocks: &mut Vec<Cover>, out: &mut Vec<Piece>) {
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
        match self.neighbours {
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
        arrangement::exposed_circle(o, own, blocks, out);
    }
}

impl Front {
    /// Water loss per unit top area, kg/m^2: rho_w x air_area / W (the initial state is water up
    /// to the rim; the solids below the rim are unchanged). `density_water` kg/m^3.
    pub fn water_loss(&self, density_water: f64) -> f64 {
        density_water * self.air_area / self.width
    }

    /// Water loss without the bleeding film: water_loss - rho_w x film (kg/m^2, `film` m).
    pub fn water_loss_without_film(&self, density_water: f64, film: f64) -> f64 {
        self.water_loss(density_water) - density_water * film
    }

    /// For this frozen configuration, the smallest pressure above `pressure` at which air passes
    /// a closed throat on the front into water (p = 4 gamma / gap of the widest such throat),
    /// or None if no throat on the front can open.
    pub fn next_entry_pressure(&self) -> Option<f64> {
        self.next_entry
    }

    /// The boundary of the air region as closed polylines (m), one per loop, with arcs sampled
    /// at about `points_per_radian` points per radian (for drawing; crossing menisci are drawn
    /// whole and fill correctly with the non-zero rule).
    pub fn air_boundary(&self, points_per_radian: f64) -> Vec<Vec<Vector2<f64>>> {
        let density = points_per_radian.clamp(1.0, 1.0e3);
        self.air_paths
            .iter()
            .map(|path| {
                let mut out = Vec::new();
                for piece in path {
                    match *piece {
                        PathPiece::Line { from, to } => {
                            out.push(from);
                            out.push(to);
                        }
                        PathPiece::Arc { centre, radius, from, to } => {
                            let steps =
                                (((to - from).abs() * density).ceil() as usize).clamp(1, 100_000);
                            for s in 0..=steps {
                                let t = from + (to - from) * s as f64 / steps as f64;
                                out.push(centre + radius * V2::new(t.cos(), t.sin()));
                            }
                        }
                    }
                }
                out
            })
            .collect()
    }
}

/// Computes the front at capillary pressure `pressure` (Pa, > 0) with surface tension `gamma`
/// (N/m, > 0). `previous` carries the drainage markers (air stays where it was) and is the
/// reference for the entry events.
pub fn compute(
    input: &FrontInput,
    pressure: f64,
    gamma: f64,
    model: CapillaryModel,
    previous: Option<&Front>,
) -> Result<Front> {
    compute_with(input, pressure, gamma, model, previous, Cull::Auto, Walk::Air)
}

/// When to try the exact cull of covered particles (`cull.rs`); the output is the same in
/// every mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cull {
    /// Never (the reference the tests compare against).
    #[cfg_attr(not(test), allow(dead_code))]
    Off,
    /// Where every circle is built (`Walk::All`) and the grown disks overlap many neighbours
    /// (low pressure); the air walk never reaches a covered circle.
    Auto,
    /// Always (tests).
    #[cfg_attr(not(test), allow(dead_code))]
    Always,
}

/// Which loops of the arrangement to build; the output is the same in every mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Walk {
    /// Every loop and face (the reference the tests compare against).
    #[cfg_attr(not(test), allow(dead_code))]
    All,
    /// Only the loops that can bound air (`arrangement::link_air`), falling back to `All`
    /// where that needs the exact chain's coordinate fallback.
    Air,
}

#[cfg(test)]
thread_local! {
    /// (evaluations that built only the air loops, evaluations that fell back to every loop).
    static AIR_WALKS: std::cell::Cell<(usize, usize)> = const { std::cell::Cell::new((0, 0)) };
    /// Pieces computed by the last evaluation (the air walk computes only the obstacles it
    /// passes).
    static PIECES_BUILT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// `compute` with a chosen cull mode and loop walk.
fn compute_with(
    input: &FrontInput,
    pressure: f64,
    gamma: f64,
    model: CapillaryModel,
    previous: Option<&Front>,
    cull: Cull,
    walk: Walk,
) -> Result<Front> {
    validate(input, pressure, gamma)?;
    let n = input.positions.len();
    let (w, h) = (input.width, input.height);
    let r = 2.0 * gamma / pressure;
    if !r.is_finite() {
        return Err(Error::invalid(
            "pressure",
            format!("gives an infinite meniscus radius 2 gamma / p (p = {pressure} Pa)"),
        ));
    }
    let r_max = input.radii.iter().cloned().fold(0.0, f64::max);
    let y_high =
        input.positions.iter().zip(input.radii).map(|(c, &rad)| c.y + rad).fold(h, f64::max);
    let y_top = y_high + 2.0 * r + w + h;
    let n32 = n as u32;
    let container = geometry::container(n32, w, h, r, y_top);
    let prim_of = |id: u32| -> Prim {
        if id < n32 {
            Prim::Circle { c: input.positions[id as usize], rho: input.radii[id as usize] + r }
        } else {
            container[(id - n32) as usize].0
        }
    };

    // Covered intervals of every boundary, and from them the exposed pieces. A circle's covers
    // and pieces are computed when the loop walk first reaches it (`OnDemand`): the loops that
    // can bound air pass a small part of the particles. The eight container boundaries are
    // computed up front (the sky loop runs along them).
    let grid = Grid::new(input.positions, 2.0 * (r_max + r));
    // At low pressure (every grown disk overlaps many neighbours) the clusters come from cells
    // that are cliques and a circle's neighbours from a scan of the cells around it, so the
    // (millions of) touching pairs are never listed; elsewhere every touching pair is listed.
    // The output is the same either way (the order of a circle's covers does not matter: it
    // sorts its own, and their entry keys differ).
    let use_cells = match cull {
        Cull::Off => false,
        Cull::Auto => expected_neighbours(input, r) >= CELLS_MIN_MEAN_NEIGHBOURS as f64,
        Cull::Always => true,
    };
    // The exact cull skips the covers of circles that have no exposed piece. It pays off only
    // where every circle is built (`Walk::All`, at low pressure): the air walk never reaches a
    // covered circle. Either way the output is the same.
    let want_cull = |dense: bool| match cull {
        Cull::Off => false,
        Cull::Auto => walk == Walk::All && dense,
        Cull::Always => true,
    };
    let clusters = if use_cells { clusters_by_cells(input, r, &grid) } else { None };
    let (mut uf, covered, neighbours) = match clusters {
        Some(uf) => {
            let slots = grid.slots(input.positions, input.radii, r);
            let covered = if want_cull(true) {
                covered_by_cells(input, r, &grid, &slots, &container, y_top)
            } else {
                vec![false; n]
            };
            (uf, covered, Neighbours::Cells(slots))
        }
        None => {
            let mut uf = UnionFind::new(n);
            // Pairs whose grown disks meet, in the grid's fixed order (the same test as
            // pair_relation's).
            let touching = grid.touching_pair_parts(input.positions, input.radii, r);
            let n_touching: usize = touching.iter().map(Vec::len).sum();
            let adjacency = Adjacency::new(n, &touching);
            let covered = if want_cull(n_touching >= CULL_MIN_TOUCHING_PER_PARTICLE * n) {
                covered_particles(input, r, &adjacency)
            } else {
                vec![false; n]
            };
            for &(ii, jj) in touching.iter().flatten() {
                uf.union(ii as usize, jj as usize);
            }
            (uf, covered, Neighbours::Listed(adjacency))
        }
    };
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
            match *prim_k {
                Prim::Circle { c: ck, rho: rk } => {
                    geometry::cover_circle(ck, rk, id_k, &region_i, i as u32, &mut ccov[k])
                }
                Prim::Line { p, d, .. } => {
                    geometry::cover_line(p, d, id_k, &region_i, i as u32, &mut ccov[k])
                }
            }
        }
    }
    for (k, (prim_k, _)) in container.iter().enumerate() {
        let id_k = n32 + k as u32;
        for (m, (_, region_m)) in container.iter().enumerate() {
            if m == k {
                continue;
            }
            let id_m = n32 + m as u32;
            match *prim_k {
                Prim::Circle { c, rho } => {
                    geometry::cover_circle(c, rho, id_k, region_m, id_m, &mut ccov[k])
                }
                Prim::Line { p, d, .. } => {
                    geometry::cover_line(p, d, id_k, region_m, id_m, &mut ccov[k])
                }
            }
        }
    }
    // The container's pieces (always needed: the sky loop runs along them).
    let mut container_pieces: Vec<Vec<Piece>> = Vec::with_capacity(container.len());
    {
        let mut blocks: Vec<Cover> = Vec::new();
        for (k, cov) in ccov.iter_mut().enumerate() {
            let id32 = n32 + k as u32;
            let mut out = Vec::new();
            match container[k].0 {
                Prim::Circle { .. } => {
                    arrangement::exposed_circle(id32, cov, &mut blocks, &mut out)
                }
                Prim::Line { t0, t1, .. } => {
                    let end_keys =
                        ((n32 + geometry::RIGHT_RIM, id32), (id32, n32 + geometry::LEFT_RIM));
                    arrangement::exposed_line(id32, t0, t1, end_keys, cov, &mut out)?
                }
            }
            container_pieces.push(out);
        }
    }
    // The pieces of obstacle o, appended to `out`: a particle's covers are those by its
    // touching neighbours, then by the mold.
    let mold_start = owner_starts(n, mold_covers.iter().map(|&(o, _)| o));
    let builder = PieceBuilder {
        input,
        r,
        grid: &grid,
        neighbours: &neighbours,
        covered: &covered,
        mold_covers: &mold_covers,
        mold_start: &mold_start,
        container_pieces: &container_pieces,
    };
    let (mut own, mut blocks) = (Vec::new(), Vec::new());
    let mut make = |o: u32, out: &mut Vec<Piece>| builder.pieces(o, &mut own, &mut blocks, out);
    let n_obstacles = n + container.len();

    // Drainage marks of `previous` by particle (their faces stay air), and the clusters in
    // contact with the mold; the others are free (their outer loops are the only positive
    // loops).
    let mut marks: FastMap<usize, Vec<f64>> = FastMap::default();
    if let Some(prev) = previous {
        for &(i, a) in &prev.dry_marks {
            if i < n {
                marks.entry(i).or_default().push(a);
            }
        }
    }
    let holds_mark = |p: &Piece| {
        p.obstacle < n32
            && marks
                .get(&(p.obstacle as usize))
                .is_some_and(|list| list.iter().any(|&a| angle_in(a, p.s0, p.s1)))
    };
    let mut cluster_touches = vec![false; n];
    for i in 0..n {
        if touches_mold[i] {
            let root = uf.find(i);
            cluster_touches[root] = true;
        }
    }
    let free: Vec<bool> = (0..n).map(|i| !cluster_touches[uf.find(i)]).collect();

    // Loops and faces: only those that can bound air (or every one, the reference).
    let air = match walk {
        Walk::All => None,
        Walk::Air => {
            let mut src = arrangement::OnDemand::new(n_obstacles, &mut make);
            // The circles the previous walk passed (a drying run's next front passes nearly
            // the same ones): their pieces computed up front, in parallel. Only where and when
            // pieces are computed changes, not what they are.
            if let Some(prev) = previous {
                let hint: Vec<u32> =
                    prev.walked.0.iter().copied().filter(|&o| (o as usize) < n).collect();
                for (list, pieces) in ordered_parts(hint.len(), PRELOAD_CHUNK, |range| {
                    let (mut own, mut blocks) = (Vec::new(), Vec::new());
                    let mut pieces = Vec::with_capacity(4 * range.len());
                    let mut list = Vec::with_capacity(range.len());
                    for &o in &hint[range] {
                        let from = pieces.len();
                        builder.pieces(o, &mut own, &mut blocks, &mut pieces);
                        list.push((o, from, pieces.len()));
                    }
                    vec![(list, pieces)]
                })
                .into_iter()
                .flatten()
                {
                    for (o, from, to) in list {
                        src.preload(o, &pieces[from..to]);
                    }
                }
            }
            let sky_range = src.of(n32 + geometry::SKY_TOP);
            let sky_piece = sky_range.start;
            if sky_range.is_empty() {
                return Err(Error::simulation(
                    "front",
                    None,
                    None,
                    "the sky boundary is not exposed (internal)",
                ));
            }
            // Seeds: the pieces holding a mark (in the full construction's order), then the
            // pieces of the free clusters.
            let mut marked_particles: Vec<usize> = marks.keys().copied().collect();
            marked_particles.sort_unstable();
            let mut seeds = Vec::new();
            for &i in &marked_particles {
                for k in src.of(i as u32) {
                    if holds_mark(&src.pieces()[k]) {
                        seeds.push(k);
                    }
                }
            }
            let n_marked = seeds.len();
            for i in (0..n).filter(|&i| free[i]) {
                seeds.extend(src.of(i as u32));
            }
            let reach = r_max + r;
            let mut near_column = |x: f64, out: &mut Vec<u32>| {
                grid.for_each_in_columns(x - reach, x + reach, |j| {
                    if (x - input.positions[j].x).abs() <= input.radii[j] + r {
                        out.push(j as u32);
                    }
                });
            };
            let res =
                arrangement::link_air(&mut src, &prim_of, n32, sky_piece, &seeds, &mut near_column);
            #[cfg(test)]
            AIR_WALKS.with(|c| {
                let (air, all) = c.get();
                c.set(if res.is_some() { (air + 1, all) } else { (air, all + 1) })
            });
            res.map(|a| {
                let marked: Vec<usize> = seeds[..n_marked].iter().map(|&k| a.remap[k]).collect();
                (a, marked)
            })
        }
    };
    let air_walked = air.is_some();
    let (pieces, loops, face, sky, marked) = match air {
        Some((a, marked)) => (a.pieces, a.loops, a.face, a.sky, marked),
        None => {
            let mut pieces = Vec::new();
            for o in 0..n_obstacles as u32 {
                make(o, &mut pieces);
            }
            let sky_piece = pieces
                .iter()
                .position(|p| p.obstacle == n32 + geometry::SKY_TOP)
                .ok_or_else(|| {
                    Error::simulation(
                        "front",
                        None,
                        None,
                        "the sky boundary is not exposed (internal)",
                    )
                })?;
            let marked: Vec<usize> =
                (0..pieces.len()).filter(|&k| holds_mark(&pieces[k])).collect();
            let loops = arrangement::link(&pieces, &prim_of);
            let sky = loops.loop_of[sky_piece];
            let face = arrangement::faces(&pieces, &loops, &prim_of, sky);
            (pieces, loops, face, sky, marked)
        }
    };
    #[cfg(test)]
    PIECES_BUILT.with(|c| c.set(pieces.len()));
    // The particles on the walked loops, for the next evaluation's walk (none where every
    // loop was built).
    let mut walked: Vec<u32> = Vec::new();
    if air_walked {
        for (k, p) in pieces.iter().enumerate() {
            if p.obstacle < n32
                && loops.loop_of[k] != usize::MAX
                && walked.last() != Some(&p.obstacle)
            {
                walked.push(p.obstacle);
            }
        }
    }
    // Air faces: the sky face and every face that held air before (drainage only).
    let n_loops = loops.count();
    let mut air_face = vec![false; n_loops];
    air_face[sky] = true;
    for &k in &marked {
        air_face[face[loops.loop_of[k]]] = true;
    }
    let in_air = |k: usize| loops.loop_of[k] != usize::MAX && air_face[face[loops.loop_of[k]]];

    let solid_of = |id: u32| -> Option<Solid> {
        if id < n32 {
            return Some(Solid::Particle(id as usize));
        }
        match id - n32 {
            geometry::LEFT_RIM => Some(Solid::LeftRim),
            geometry::RIGHT_RIM => Some(Solid::RightRim),
            geometry::LEFT_FACE => Some(Solid::LeftFace),
            geometry::RIGHT_FACE => Some(Solid::RightFace),
            geometry::BOTTOM => Some(Solid::Bottom),
            _ => None,
        }
    };

    // Dry arcs, dry face segments, air vertices.
    let mut dry_arcs = Vec::new();
    let mut dry_segments = Vec::new();
    let mut vertices: Vec<Vertex> = Vec::new();
    let mut air_area = 0.0;
    let mut reached_bottom = false;
    let mut loop_area_part = vec![0.0; n_loops];
    for (k, p) in pieces.iter().enumerate() {
        if !in_air(k) {
            continue;
        }
        let l = loops.loop_of[k];
        if p.obstacle < n32 {
            let i = p.obstacle as usize;
            let turns = (p.s0 / TAU).floor() * TAU;
            dry_arcs.push(DryArc {
                particle: i,
                start_angle: p.s0 - turns,
                end_angle: p.s1 - turns,
            });
            let part = -clipped_omega(input.positions[i], input.radii[i], p.s0, p.s1, h);
            air_area += part;
            loop_area_part[l] += part;
        } else {
            match p.obstacle - n32 {
                geometry::LEFT_FACE => dry_segments.push(DrySegment {
                    face: Solid::LeftFace,
                    start: V2::new(0.0, p.s0),
                    end: V2::new(0.0, p.s1),
                }),
                geometry::RIGHT_FACE => dry_segments.push(DrySegment {
                    face: Solid::RightFace,
                    start: V2::new(w, -p.s0),
                    end: V2::new(w, -p.s1),
                }),
                geometry::BOTTOM => {
                    reached_bottom = true;
                    let (x0, x1) = (-p.s1, -p.s0);
                    dry_segments.push(DrySegment {
                        face: Solid::Bottom,
                        start: V2::new(x0, 0.0),
                        end: V2::new(x1, 0.0),
                    });
                    air_area += h * (x1 - x0);
                    loop_area_part[l] += h * (x1 - x0);
                }
                _ => {}
            }
        }
        let (a, b) = p.end;
        if p.whole {
            continue;
        }
        if let (Some(sa), Some(sb)) = (solid_of(a), solid_of(b)) {
            let join = (sa == Solid::LeftFace && sb == Solid::LeftRim)
                || (sa == Solid::RightRim && sb == Solid::RightFace);
            if !join {
                let pos = loops.ends[k].1;
                vertices.push(Vertex { pos, from: a, to: b, solids: (sa, sb), loop_id: l });
            }
        }
    }

    // Menisci: probe arcs at the air vertices, trimmed where other probe disks overlap them
    // (crossing menisci of a ruptured bridge count once).
    let dir_to = |id: u32, v: V2| -> V2 {
        if id < n32 {
            let d = input.positions[id as usize] - v;
            let len = d.norm();
            if len > 0.0 {
                d / len
            } else {
                V2::new(0.0, -1.0)
            }
        } else {
            match id - n32 {
                geometry::LEFT_RIM => corner_dir(V2::new(0.0, h) - v),
                geometry::RIGHT_RIM => corner_dir(V2::new(w, h) - v),
                geometry::LEFT_FACE => V2::new(-1.0, 0.0),
                geometry::RIGHT_FACE => V2::new(1.0, 0.0),
                _ => V2::new(0.0, -1.0),
            }
        }
    };
    let mut menisci = Vec::new();
    let vgrid = PointGrid::new(vertices.iter().map(|v| v.pos), 2.0 * r);
    let key_index: FastMap<Key, usize> =
        vertices.iter().enumerate().map(|(k, v)| ((v.from, v.to), k)).collect();
    let mut air_keys = FastSet::default();
    for (k, v) in vertices.iter().enumerate() {
        air_keys.insert(v.solids);
        let dt = dir_to(v.to, v.pos);
        let df = dir_to(v.from, v.pos);
        let a0 = dt.y.atan2(dt.x);
        let sweep = (df.y.atan2(df.x) - a0).rem_euclid(TAU);
        let twin = key_index.get(&(v.to, v.from)).copied();
        let mut cut: Vec<(f64, f64)> = Vec::new();
        let mut gone = false;
        vgrid.for_each_near(v.pos, |m| {
            if m == k || gone {
                return;
            }
            let dv = vertices[m].pos - v.pos;
            let d = dv.norm();
            if d >= 2.0 * r {
                return;
            }
            if d == 0.0 {
                if Some(m) == twin {
                    gone = true;
                }
                return;
            }
            let half = (d / (2.0 * r)).acos();
            let c = dv.y.atan2(dv.x);
            cut.push((c - half, c + half));
        });
        if gone || sweep == 0.0 {
            continue;
        }
        for (s, e) in subtract_arcs(a0, a0 + sweep, &mut cut) {
            let part = clipped_omega(v.pos, r, s, e, h);
            air_area += part;
            loop_area_part[v.loop_id] += part;
            menisci.push(Meniscus {
                centre: v.pos,
                radius: r,
                start_angle: s,
                end_angle: e,
                solids: [v.solids.0, v.solids.1],
            });
        }
    }

    // The air boundary in order, loop by loop (for drawing): dry arcs, face pieces and the
    // (untrimmed) menisci between them.
    let mut air_paths = Vec::new();
    for l in 0..n_loops {
        if !air_face[face[l]] {
            continue;
        }
        let list = loops.members(l);
        let mut path = Vec::with_capacity(2 * list.len());
        for &k in list {
            let p = &pieces[k];
            let prim = prim_of(p.obstacle);
            if p.obstacle < n32 {
                let i = p.obstacle as usize;
                path.push(PathPiece::Arc {
                    centre: input.positions[i],
                    radius: input.radii[i],
                    from: p.s0,
                    to: p.s1,
                });
            } else {
                let (a, b) = (prim.point(p.s0), prim.point(p.s1));
                match p.obstacle - n32 {
                    geometry::LEFT_RIM => {
                        path.push(PathPiece::Line { from: V2::new(0.0, h), to: V2::new(0.0, h) })
                    }
                    geometry::RIGHT_RIM => {
                        path.push(PathPiece::Line { from: V2::new(w, h), to: V2::new(w, h) })
                    }
                    geometry::LEFT_FACE => path
                        .push(PathPiece::Line { from: V2::new(0.0, a.y), to: V2::new(0.0, b.y) }),
                    geometry::RIGHT_FACE => {
                        path.push(PathPiece::Line { from: V2::new(w, a.y), to: V2::new(w, b.y) })
                    }
                    geometry::BOTTOM => path
                        .push(PathPiece::Line { from: V2::new(a.x, 0.0), to: V2::new(b.x, 0.0) }),
                    _ => path.push(PathPiece::Line { from: a, to: b }),
                }
            }
            if !p.whole {
                let vpos = prim.point(p.s1);
                let (a, b) = p.end;
                let df = dir_to(a, vpos);
                let dt = dir_to(b, vpos);
                let from = df.y.atan2(df.x);
                let sweep = (from - dt.y.atan2(dt.x)).rem_euclid(TAU);
                path.push(PathPiece::Arc { centre: vpos, radius: r, from, to: from - sweep });
            }
        }
        air_paths.push(path);
    }

    // Solids below the rim, water.
    let whole = WholeCircle::new();
    let solid_parts: Vec<f64> =
        (0..n).map(|i| whole.clipped_area_form(input.positions[i], input.radii[i], h)).collect();
    let solid_area: f64 = solid_parts.iter().sum();
    let air_area = air_area.max(0.0);
    let water_area = (w * h - air_area - solid_area).max(0.0);

    let mut dry_marks = Vec::with_capacity(dry_arcs.len());
    for a in &dry_arcs {
        // Several samples per arc: a throat that closes later covers the arc's middle.
        for k in [1.0, 3.0, 5.0, 7.0] {
            dry_marks.push((a.particle, a.start_angle + k / 8.0 * (a.end_angle - a.start_angle)));
        }
    }

    // Islands (clusters in air with no contact to the mold) and the water they hold (pockets).
    // Cluster members (ascending index) by root, built on the first island only.
    let mut members: Option<(Vec<usize>, Vec<usize>)> = None;
    let mut islands = Vec::new();
    let mut pockets = Vec::new();
    let mut seen = FastSet::default();
    for l in 0..n_loops {
        if l == sky || loops.turning[l] < 0.0 || !air_face[face[l]] {
            continue;
        }
        let Some(first) = loops.members(l).iter().map(|&k| pieces[k].obstacle).find(|&o| o < n32)
        else {
            continue;
        };
        let root = uf.find(first as usize);
        if cluster_touches[root] || !seen.insert(root) {
            continue;
        }
        let (start, list_all) = members.get_or_insert_with(|| {
            let roots: Vec<usize> = (0..n).map(|i| uf.find(i)).collect();
            let mut start = vec![0usize; n + 1];
            for &rt in &roots {
                start[rt + 1] += 1;
            }
            for i in 0..n {
                start[i + 1] += start[i];
            }
            let mut fill = start.clone();
            let mut all = vec![0usize; n];
            for (i, &rt) in roots.iter().enumerate() {
                all[fill[rt]] = i;
                fill[rt] += 1;
            }
            (start, all)
        });
        let list = list_all[start[root]..start[root + 1]].to_vec();
        let water = -loop_area_part[l] - list.iter().map(|&i| solid_parts[i]).sum::<f64>();
        if list.len() > 1 && water > 1e-9 * r_max * r_max {
            pockets.push(Pocket { particles: list.clone(), water_area: water });
        }
        islands.push(list);
    }
    islands.sort();
    pockets.sort_by(|a, b| a.particles.cmp(&b.particles));

    // Capillary forces from the dry arcs (model.md section 5), and the water bodies they load.
    let island_water: Vec<f64> = islands
        .iter()
        .map(|list| {
            pockets
                .binary_search_by(|pk| pk.particles.cmp(list))
                .map_or(0.0, |k| pockets[k].water_area)
        })
        .collect();
    let (forces, bodies) = bodies::capillary_loads(bodies::BodyInput {
        model,
        pressure,
        gamma,
        positions: input.positions,
        radii: input.radii,
        dry_arcs: &dry_arcs,
        islands: &islands,
        island_water: &island_water,
        water_area,
    });

    let geom = Geom { input, r };
    let entry_events = match previous {
        Some(prev) => entry_events(&geom, prev, pressure, gamma, &air_keys),
        None => Vec::new(),
    };
    let next_entry = next_entry(&geom, &grid, &air_keys, pressure, gamma);

    Ok(Front {
        pressure,
        gamma,
        meniscus_radius: r,
        width: w,
        height: h,
        air_area,
        water_area,
        solid_area,
        menisci,
        dry_arcs,
        dry_segments,
        reached_bottom,
        pockets,
        islands,
        bodies,
        forces,
        entry_events,
        next_entry,
        air_paths,
        dry_marks,
        air_keys,
        walked: WalkHint(walked),
    })
}

/// Mean number of overlapping grown neighbours per particle from which the pairs are not
/// listed (clusters from clique cells, a reached circle's neighbours from a scan of its cells).
const CELLS_MIN_MEAN_NEIGHBOURS: usize = 6;
/// Touching pairs per particle (half the mean number of overlapping neighbours) from which the
/// cull is tried where the pairs are listed. Measured on the drying run's specimen (3838
/// particles, one core): at 3.1 pairs per particle (40 kPa) the cull costs 0.45 ms more than
/// it saves (2.67 against 2.24 ms), at 4.1 (30 kPa) it saves 6 %, at 6.7 (20 kPa) 43 %.
const CULL_MIN_TOUCHING_PER_PARTICLE: usize = 4;

/// Fewest particles per task of the parallel phases (a task must outweigh its scheduling),
/// and tasks per thread (for balance). The results do not depend on either.
const PARTICLE_CHUNK: usize = 256;
/// Fewest circles per task of the parallel precomputation of the pieces.
const PRELOAD_CHUNK: usize = 64;
const TASKS_PER_THREAD: usize = 4;
/// Fewest particles (about) per task of the touching-pair scan (whole rows of cells).
const PAIR_ROW_ITEMS: usize = 512;

/// `part(range)` for consecutive ranges that split `0..len` (at least `min_chunk` long, a few
/// per thread of the current rayon pool; the whole range on one thread), computed in parallel
/// and returned in range order. Read one after the other, the parts are the list of one serial
/// pass over `0..len` whenever `part` lists its items in index order: the same on any number
/// of threads.
fn ordered_parts<T: Send>(
    len: usize,
    min_chunk: usize,
    part: impl Fn(std::ops::Range<usize>) -> Vec<T> + Sync,
) -> Vec<Vec<T>> {
    let tasks = (TASKS_PER_THREAD * rayon::current_num_threads()).min(len / min_chunk.max(1));
    if tasks <= 1 {
        return vec![part(0..len)];
    }
    let chunk = len.div_ceil(tasks);
    (0..len.div_ceil(chunk))
        .into_par_iter()
        .map(|c| part(c * chunk..len.min((c + 1) * chunk)))
        .collect()
}

/// The touching neighbours of every particle, each list in the order of the pair list.
#[derive(Default)]
struct Adjacency {
    start: Vec<usize>,
    list: Vec<u32>,
}

impl Adjacency {
    fn new(n: usize, touching: &[Vec<(u32, u32)>]) -> Self {
        let touching = || touching.iter().flatten();
        let start = owner_starts(n, touching().flat_map(|&(i, j)| [i, j]));
        let mut fill = start.clone();
        let mut list = vec![0u32; start[n]];
        for &(i, j) in touching() {
            list[fill[i as usize]] = j;
            fill[i as usize] += 1;
            list[fill[j as usize]] = i;
            fill[j as usize] += 1;
        }
        Adjacency { start, list }
    }

    fn of(&self, i: usize) -> &[u32] {
        &self.list[self.start[i]..self.start[i + 1]]
    }
}

/// Where a circle's touching neighbours come from.
enum Neighbours {
    /// The listed touching pairs.
    Listed(Adjacency),
    /// A scan of the 3 x 3 cells of the grid around the circle (its slots: centre, grown
    /// radius, index), at low pressure where the pairs are not listed.
    Cells(Vec<(f64, f64, f64, u32)>),
}

/// Offsets (n + 1) of the groups of a counting sort by owner (< n).
fn owner_starts(n: usize, owners: impl Iterator<Item = u32>) -> Vec<usize> {
    let mut start = vec![0usize; n + 1];
    for o in owners {
        start[o as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    start
}

/// Particles whose grown circle lies inside the union of the neighbours' grown disks (exact
/// certificate, `cull.rs`): they have no exposed piece.
fn covered_particles(input: &FrontInput, r: f64, neighbours: &Adjacency) -> Vec<bool> {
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

/// Whether the disks (x_a, y_a, rho_a) and (x_b, y_b, rho_b) meet: d^2 <= (rho_a + rho_b)^2,
/// the same bits in either order and as `pair_relation`'s test.
#[inline]
fn meets(xa: f64, ya: f64, rho_a: f64, xb: f64, yb: f64, rho_b: f64) -> bool {
    let (dx, dy) = (xb - xa, yb - ya);
    let reach = rho_a + rho_b;
    dx * dx + dy * dy <= reach * reach
}

/// Rough mean number of grown neighbours per particle (uniform density over the mold), to
/// choose how the pairs are visited (speed only).
fn expected_neighbours(input: &FrontInput, r: f64) -> f64 {
    let n = input.positions.len();
    if n == 0 {
        return 0.0;
    }
    let mean_radius = input.radii.iter().sum::<f64>() / n as f64;
    let reach = 2.0 * (r + mean_radius);
    n as f64 / (input.width * input.height) * PI * reach * reach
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
fn clusters_by_cells(input: &FrontInput, r: f64, grid: &Grid) -> Option<UnionFind> {
    let n = input.positions.len();
    let rho_max = input.radii.iter().cloned().fold(0.0, f64::max) + r;
    let side = CLIQUE_CELL * r;
    let reach_cells = (2.0 * rho_max / side).ceil();
    if !(reach_cells <= CLIQUE_STENCIL_MAX as f64) {
        return None;
    }
    let q = reach_cells as i64;
    let cells = Grid::new(input.positions, side);
    if cells.cell != side {
        return None;
    }
    // Copies in the order of `cells` (read contiguously): centre, grown radius, the cell in
    // `grid` (for the adjacency test, computed once per particle) and the index.
    let slots: Vec<(f64, f64, f64, usize, usize, usize)> = cells
        .items
        .iter()
        .map(|&i| {
            let (gx, gy) = grid.cell_index(input.positions[i]);
            (input.positions[i].x, input.positions[i].y, input.radii[i] + r, gx, gy, i)
        })
        .collect();
    let cell_slots = |cx: i64, cy: i64| -> &[(f64, f64, f64, usize, usize, usize)] {
        if cx < 0 || cy < 0 || cx >= cells.nx as i64 || cy >= cells.ny as i64 {
            return &[];
        }
        let c = cy as usize * cells.nx + cx as usize;
        &slots[cells.start[c]..cells.start[c + 1]]
    };
    let touch = |a: &(f64, f64, f64, usize, usize, usize),
                 b: &(f64, f64, f64, usize, usize, usize)| {
        meets(a.0, a.1, a.2, b.0, b.1, b.2) && a.3.abs_diff(b.3) <= 1 && a.4.abs_diff(b.4) <= 1
    };
    let mut uf = UnionFind::new(n);
    for cy in 0..cells.ny as i64 {
        for cx in 0..cells.nx as i64 {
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
    for cy in 0..cells.ny as i64 {
        for cx in 0..cells.nx as i64 {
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
fn covered_by_cells(
    input: &FrontInput,
    r: f64,
    grid: &Grid,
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

fn corner_dir(d: V2) -> V2 {
    let len = d.norm();
    if len > 0.0 {
        d / len
    } else {
        V2::new(0.0, -1.0)
    }
}

/// One piece of the ordered air boundary.
#[derive(Debug, Clone, Copy)]
enum PathPiece {
    Line { from: V2, to: V2 },
    Arc { centre: V2, radius: f64, from: f64, to: f64 },
}

struct Vertex {
    pos: V2,
    from: u32,
    to: u32,
    solids: (Solid, Solid),
    loop_id: usize,
}

fn validate(input: &FrontInput, pressure: f64, gamma: f64) -> Result<()> {
    require_positive("pressure", pressure, "Pa")?;
    require_positive("gamma", gamma, "N/m")?;
    require_positive("width", input.width, "m")?;
    require_positive("height", input.height, "m")?;
    if input.positions.len() != input.radii.len() {
        return Err(Error::invalid(
            "radii",
            format!(
                "must have one radius per position ({} positions, {} radii)",
                input.positions.len(),
                input.radii.len()
            ),
        ));
    }
    for (i, (c, &rad)) in input.positions.iter().zip(input.radii).enumerate() {
        if !rad.is_finite() || rad <= 0.0 {
            return Err(Error::invalid(
                "radii",
                format!("must be finite and > 0 m; particle {i} has {rad}"),
            ));
        }
        if !c.x.is_finite() || !c.y.is_finite() || c.x < 0.0 || c.x > input.width || c.y < 0.0 {
            return Err(Error::invalid(
                "positions",
                format!(
                    "particle centres must be finite and inside the mold (0 <= x <= {} m, y >= 0 m); particle {i} is at ({}, {})",
                    input.width, c.x, c.y
                ),
            ));
        }
    }
    Ok(())
}

/// `clipped_omega` over a whole circle, with the trig that is the same for every circle
/// evaluated once: the same operations on the same values, so the same bits.
struct WholeCircle {
    k_cos: f64,
    k_len: f64,
}

impl WholeCircle {
    fn new() -> Self {
        let (a, b) = (0.0f64, TAU);
        WholeCircle {
            k_cos: a.cos() - b.cos(),
            k_len: 0.5 * (b - a) - 0.25 * ((2.0 * b).sin() - (2.0 * a).sin()),
        }
    }

    /// `clipped_omega(c, rho, 0, 2 pi, h)`.
    fn clipped_area_form(&self, c: V2, rho: f64, h: f64) -> f64 {
        if (h - c.y) / rho >= 1.0 {
            rho * (c.y - h) * self.k_cos + rho * rho * self.k_len
        } else {
            clipped_omega(c, rho, 0.0, TAU, h)
        }
    }
}

/// Integral of -(y - H) dx along the circle (c, rho) from angle a to b (counter-clockwise),
/// restricted to the part below the rim y <= H.
fn clipped_omega(c: V2, rho: f64, a: f64, b: f64, h: f64) -> f64 {
    let k = (h - c.y) / rho;
    if k >= 1.0 {
        return omega(c, rho, a, b, h);
    }
    if k <= -1.0 {
        return 0.0;
    }
    // Below the rim: sin(theta) <= k, i.e. theta in [pi - asin k, 2 pi + asin k].
    let s = PI - k.asin();
    let len = PI + 2.0 * k.asin();
    let mut total = 0.0;
    let a0 = a.rem_euclid(TAU);
    let a1 = a0 + (b - a);
    let b0 = s.rem_euclid(TAU);
    for shift in [-TAU, 0.0, TAU] {
        let lo = a0.max(b0 + shift);
        let hi = a1.min(b0 + shift + len);
        if hi > lo {
            total += omega(c, rho, lo, hi, h);
        }
    }
    total
}

/// Integral of -(y - H) dx along the circle (c, rho) from angle a to b (counter-clockwise).
fn omega(c: V2, rho: f64, a: f64, b: f64, h: f64) -> f64 {
    rho * (c.y - h) * (a.cos() - b.cos())
        + rho * rho * (0.5 * (b - a) - 0.25 * ((2.0 * b).sin() - (2.0 * a).sin()))
}

/// The parts of [a, b] outside the (open) angular intervals `cut`.
fn subtract_arcs(a: f64, b: f64, cut: &mut [(f64, f64)]) -> Vec<(f64, f64)> {
    // Express every cut relative to a, in [0, 2 pi), and split wrapping cuts.
    let mut rel: Vec<(f64, f64)> = Vec::with_capacity(cut.len() * 2);
    for &(s, e) in cut.iter() {
        let s0 = (s - a).rem_euclid(TAU);
        let len = e - s;
        rel.push((s0, s0 + len));
        if s0 + len > TAU {
            rel.push((s0 - TAU, s0 + len - TAU));
        }
    }
    rel.sort_by(|x, y| x.0.total_cmp(&y.0));
    let span = b - a;
    let mut out = Vec::new();
    let mut pos = 0.0;
    for (s, e) in rel {
        if s > pos {
            out.push((a + pos, a + s.min(span)));
        }
        pos = pos.max(e);
        if pos >= span {
            break;
        }
    }
    if pos < span {
        out.push((a + pos, b));
    }
    out.retain(|&(s, e)| e > s);
    out
}

struct Geom<'a, 'b> {
    input: &'a FrontInput<'b>,
    r: f64,
}

enum Shape {
    Disk(V2, f64),
    VLine(f64),
    HLine(f64),
}

impl Geom<'_, '_> {
    fn shape(&self, s: Solid) -> Shape {
        match s {
            Solid::Particle(i) => Shape::Disk(self.input.positions[i], self.input.radii[i]),
            Solid::LeftRim => Shape::Disk(V2::new(0.0, self.input.height), 0.0),
            Solid::RightRim => Shape::Disk(V2::new(self.input.width, self.input.height), 0.0),
            Solid::LeftFace => Shape::VLine(0.0),
            Solid::RightFace => Shape::VLine(self.input.width),
            Solid::Bottom => Shape::HLine(0.0),
        }
    }

    /// Surface gap between two solids (m) and the middle of it.
    fn gap(&self, a: Solid, b: Solid) -> (f64, V2) {
        let h = self.input.height;
        match (self.shape(a), self.shape(b)) {
            (Shape::Disk(c1, r1), Shape::Disk(c2, r2)) => {
                let d = c2 - c1;
                let len = d.norm();
                let u = if len > 0.0 { d / len } else { V2::new(1.0, 0.0) };
                let g = len - r1 - r2;
                (g, c1 + u * (r1 + 0.5 * g))
            }
            (Shape::Disk(c, rad), Shape::VLine(x)) | (Shape::VLine(x), Shape::Disk(c, rad)) => {
                let g = (c.x - x).abs() - rad;
                let s = if c.x >= x { 1.0 } else { -1.0 };
                (g, V2::new(x + s * 0.5 * g, c.y))
            }
            (Shape::Disk(c, rad), Shape::HLine(y)) | (Shape::HLine(y), Shape::Disk(c, rad)) => {
                let g = (c.y - y).abs() - rad;
                (g, V2::new(c.x, y + 0.5 * g))
            }
            (Shape::VLine(x1), Shape::VLine(x2)) => ((x2 - x1).abs(), V2::new(0.5 * (x1 + x2), h)),
            _ => (0.0, V2::new(0.0, 0.0)),
        }
    }
}

fn pair_key(a: Solid, b: Solid) -> (Solid, Solid) {
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Throats with a one-sided meniscus in `prev` (air on one side only) that are open now.
fn entry_events(
    geom: &Geom,
    prev: &Front,
    pressure: f64,
    gamma: f64,
    now: &FastSet<(Solid, Solid)>,
) -> Vec<EntryEvent> {
    let mut seen = FastSet::default();
    let mut keys: Vec<&(Solid, Solid)> = prev.air_keys.iter().collect();
    keys.sort();
    let n = geom.input.positions.len();
    let (lo, hi) = (prev.pressure.min(pressure), prev.pressure.max(pressure));
    let mut out = Vec::new();
    for &&(a, b) in &keys {
        if prev.air_keys.contains(&(b, a)) || now.contains(&(a, b)) || now.contains(&(b, a)) {
            continue;
        }
        if matches!(a, Solid::Particle(i) if i >= n) || matches!(b, Solid::Particle(i) if i >= n) {
            continue;
        }
        if !seen.insert(pair_key(a, b)) {
            continue;
        }
        let (g, position) = geom.gap(a, b);
        if g <= 2.0 * geom.r {
            continue;
        }
        let p_entry = (4.0 * gamma / g).clamp(lo, hi);
        let (a, b) = pair_key(a, b);
        out.push(EntryEvent { throat: [a, b], position, pressure: p_entry });
    }
    out
}

/// The smallest p > pressure at which a closed throat on the front (air on one side) opens,
/// p = 4 gamma / gap, provided the middle of the throat is not blocked by a third solid then.
fn next_entry(
    geom: &Geom,
    grid: &Grid,
    now: &FastSet<(Solid, Solid)>,
    pressure: f64,
    gamma: f64,
) -> Option<f64> {
    let (w, h) = (geom.input.width, geom.input.height);
    let mut best: Option<f64> = None;
    for &(a, b) in now {
        if now.contains(&(b, a)) {
            continue;
        }
        let (g, m) = geom.gap(a, b);
        if g <= 0.0 || g >= 2.0 * geom.r {
            continue;
        }
        let p_open = 4.0 * gamma / g;
        if p_open <= pressure || best.is_some_and(|bp| p_open >= bp) {
            continue;
        }
        let half = 0.5 * g;
        let involved = |s: Solid| a == s || b == s;
        let mut blocked = (!involved(Solid::LeftFace) && m.x < half)
            || (!involved(Solid::RightFace) && w - m.x < half)
            || (!involved(Solid::Bottom) && m.y < half)
            || (!involved(Solid::LeftRim) && (m - V2::new(0.0, h)).norm() < half)
            || (!involved(Solid::RightRim) && (m - V2::new(w, h)).norm() < half);
        if !blocked {
            grid.for_each_near(geom.input.positions, m, |k| {
                if !involved(Solid::Particle(k))
                    && (m - geom.input.positions[k]).norm() < geom.input.radii[k] + half
                {
                    blocked = true;
                }
            });
        }
        if !blocked {
            best = Some(p_open);
        }
    }
    best
}

/// Uniform cell grid over the particle centres (cell >= the largest interaction distance).
struct Grid {
    origin: V2,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<usize>,
    items: Vec<usize>,
}

impl Grid {
    fn new(points: &[V2], min_cell: f64) -> Grid {
        let mut lo = V2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = V2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if points.is_empty() {
            lo = V2::zeros();
            hi = V2::zeros();
        }
        let mut cell = min_cell.max(f64::MIN_POSITIVE);
        let limit = 4 * points.len() + 16;
        let dims =
            |cell: f64| (((hi.x - lo.x) / cell) as usize + 1, ((hi.y - lo.y) / cell) as usize + 1);
        while {
            let (a, b) = dims(cell);
            a.saturating_mul(b) > limit
        } {
            cell *= 2.0;
        }
        let (nx, ny) = dims(cell);
        let index = |p: &V2| {
            let ix = (((p.x - lo.x) / cell) as usize).min(nx - 1);
            let iy = (((p.y - lo.y) / cell) as usize).min(ny - 1);
            iy * nx + ix
        };
        let mut count = vec![0usize; nx * ny + 1];
        for p in points {
            count[index(p) + 1] += 1;
        }
        for k in 0..nx * ny {
            count[k + 1] += count[k];
        }
        let start = count.clone();
        let mut fill = count;
        let mut items = vec![0usize; points.len()];
        for (i, p) in points.iter().enumerate() {
            let c = index(p);
            items[fill[c]] = i;
            fill[c] += 1;
        }
        Grid { origin: lo, cell, nx, ny, start, items }
    }

    fn cell_of(&self, p: V2) -> (i64, i64) {
        (
            ((p.x - self.origin.x) / self.cell).floor() as i64,
            ((p.y - self.origin.y) / self.cell).floor() as i64,
        )
    }

    fn cell_items(&self, ix: i64, iy: i64) -> &[usize] {
        if ix < 0 || iy < 0 || ix >= self.nx as i64 || iy >= self.ny as i64 {
            return &[];
        }
        let c = iy as usize * self.nx + ix as usize;
        &self.items[self.start[c]..self.start[c + 1]]
    }

    /// The cell (column, row) of a point, as `new` assigns it.
    fn cell_index(&self, p: V2) -> (usize, usize) {
        let ix = (((p.x - self.origin.x) / self.cell) as usize).min(self.nx - 1);
        let iy = (((p.y - self.origin.y) / self.cell) as usize).min(self.ny - 1);
        (ix, iy)
    }

    /// The ranges of `items` (and of `slots`) of the cell of `p` and of its (up to) 8
    /// neighbours, the cell of `p` first; empty ranges outside the grid.
    fn cells_around(&self, p: V2) -> [std::ops::Range<usize>; 9] {
        let (ix, iy) = self.cell_index(p);
        let range = |dx: i64, dy: i64| {
            let (x, y) = (ix as i64 + dx, iy as i64 + dy);
            if x < 0 || y < 0 || x >= self.nx as i64 || y >= self.ny as i64 {
                return 0..0;
            }
            let c = y as usize * self.nx + x as usize;
            self.start[c]..self.start[c + 1]
        };
        [
            range(0, 0),
            range(-1, -1),
            range(0, -1),
            range(1, -1),
            range(-1, 0),
            range(1, 0),
            range(-1, 1),
            range(0, 1),
            range(1, 1),
        ]
    }

    /// (x, y, radius + r, index) of every point, cell by cell (the order of `items`).
    fn slots(&self, points: &[V2], radii: &[f64], r: f64) -> Vec<(f64, f64, f64, u32)> {
        self.items.iter().map(|&i| (points[i].x, points[i].y, radii[i] + r, i as u32)).collect()
    }

    /// The ranges of `items` (and of `slots`) that make up the 3 x 3 cells around the cell of
    /// `p`: one contiguous range per row.
    fn rows_around(&self, p: V2) -> impl Iterator<Item = std::ops::Range<usize>> + Clone + '_ {
        let (ix, iy) = self.cell_index(p);
        let (x0, x1) = (ix.saturating_sub(1), (ix + 1).min(self.nx - 1));
        (iy.saturating_sub(1)..=(iy + 1).min(self.ny - 1)).map(move |row| {
            let base = row * self.nx;
            self.start[base + x0]..self.start[base + x1 + 1]
        })
    }

    /// Every pair in the same or neighbouring cells exactly once (half stencil), in a fixed
    /// order; `f(i, j)` with i < j (the reference for `touching_pairs`).
    #[cfg(test)]
    fn for_each_pair(&self, _points: &[V2], mut f: impl FnMut(usize, usize)) {
        for cy in 0..self.ny as i64 {
            for cx in 0..self.nx as i64 {
                let here = self.cell_items(cx, cy);
                for (a, &i) in here.iter().enumerate() {
                    for &j in &here[a + 1..] {
                        f(i.min(j), i.max(j));
                    }
                }
                for (dx, dy) in [(1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let there = self.cell_items(cx + dx, cy + dy);
                    for &i in here {
                        for &j in there {
                            f(i.min(j), i.max(j));
                        }
                    }
                }
            }
        }
    }

    /// The pairs (i < j) whose disks (c, radius + r) meet (d^2 <= (rho_i + rho_j)^2), in the
    /// order of `for_each_pair`; the points are read cell by cell from contiguous copies.
    #[cfg(test)]
    fn touching_pairs(&self, points: &[V2], radii: &[f64], r: f64) -> Vec<(u32, u32)> {
        self.touching_pair_parts(points, radii, r).concat()
    }

    /// `touching_pairs` in parts (rows of cells, scanned in parallel), in row order.
    fn touching_pair_parts(&self, points: &[V2], radii: &[f64], r: f64) -> Vec<Vec<(u32, u32)>> {
        let slots: Vec<(f64, f64, f64, u32)> = self
            .items
            .iter()
            .map(|&i| (points[i].x, points[i].y, radii[i] + r, i as u32))
            .collect();
        let cell_slots = |ix: i64, iy: i64| -> &[(f64, f64, f64, u32)] {
            if ix < 0 || iy < 0 || ix >= self.nx as i64 || iy >= self.ny as i64 {
                return &[];
            }
            let c = iy as usize * self.nx + ix as usize;
            &slots[self.start[c]..self.start[c + 1]]
        };
        // Squares and sums do not depend on the order of the two points: same bits as
        // (c_j - c_i).norm_squared() and (R_i + r) + (R_j + r).
        let meets = |a: &(f64, f64, f64, u32), b: &(f64, f64, f64, u32)| {
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let reach = a.2 + b.2;
            dx * dx + dy * dy <= reach * reach
        };
        let pair = |a: u32, b: u32| (a.min(b), a.max(b));
        // Rows of cells in parallel, concatenated in row order: the serial order.
        let min_rows = (PAIR_ROW_ITEMS * self.ny / points.len().max(1)).max(1);
        ordered_parts(self.ny, min_rows, |rows| {
            let items = self.start[rows.end * self.nx] - self.start[rows.start * self.nx];
            let mut out = Vec::with_capacity(4 * items);
            for cy in rows.start as i64..rows.end as i64 {
                for cx in 0..self.nx as i64 {
                    let here = cell_slots(cx, cy);
                    for (k, a) in here.iter().enumerate() {
                        for b in &here[k + 1..] {
                            if meets(a, b) {
                                out.push(pair(a.3, b.3));
                            }
                        }
                    }
                    for (dx, dy) in [(1, 0), (-1, 1), (0, 1), (1, 1)] {
                        let there = cell_slots(cx + dx, cy + dy);
                        for a in here {
                            for b in there {
                                if meets(a, b) {
                                    out.push(pair(a.3, b.3));
                                }
                            }
                        }
                    }
                }
            }
            out
        })
    }

    /// Every point in the cell columns that meet [x_lo, x_hi], in ascending index order.
    fn for_each_in_columns(&self, x_lo: f64, x_hi: f64, mut f: impl FnMut(usize)) {
        let last = self.nx as i64 - 1;
        let ix0 = (((x_lo - self.origin.x) / self.cell).floor() as i64).clamp(0, last);
        let ix1 = (((x_hi - self.origin.x) / self.cell).floor() as i64).clamp(0, last);
        for iy in 0..self.ny as i64 {
            for ix in ix0..=ix1 {
                for &j in self.cell_items(ix, iy) {
                    f(j);
                }
            }
        }
    }

    fn for_each_near(&self, _points: &[V2], p: V2, mut f: impl FnMut(usize)) {
        let (cx, cy) = self.cell_of(p);
        for dy in -1..=1 {
            for dx in -1..=1 {
                for &j in self.cell_items(cx + dx, cy + dy) {
                    f(j);
                }
            }
        }
    }
}

/// Hash grid over arbitrary points with cell size `cell`.
struct PointGrid {
    cell: f64,
    map: FastMap<(i64, i64), Vec<usize>>,
}

impl PointGrid {
    fn new(points: impl Iterator<Item = V2>, cell: f64) -> PointGrid {
        let mut map: FastMap<(i64, i64), Vec<usize>> = FastMap::default();
        for (k, p) in points.enumerate() {
            map.entry(((p.x / cell).floor() as i64, (p.y / cell).floor() as i64))
                .or_default()
                .push(k);
        }
        PointGrid { cell, map }
    }

    fn for_each_near(&self, p: V2, mut f: impl FnMut(usize)) {
        let (cx, cy) = ((p.x / self.cell).floor() as i64, (p.y / self.cell).floor() as i64);
        for dy in -1..=1 {
            for dx in -1..=1 {
                if let Some(list) = self.map.get(&(cx + dx, cy + dy)) {
                    for &k in list {
                        f(k);
                    }
                }
            }
        }
    }
}

struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind { parent: (0..n).collect() }
    }
    fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi] = lo;
        }
    }
}

#[cfg(test)]
mod cull_tests;
#[cfg(test)]
mod parry_check;
#[cfg(test)]
mod tests;
