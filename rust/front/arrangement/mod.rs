//! Stage 2, the arrangement: the boundary of the free space for probe centres. The exposed
//! pieces of the obstacle boundaries (`front::pieces`) are chained into loops by their vertex keys
//! (`link`), and each loop gets the free face it bounds or lies in (`faces`). The drying
//! loop needs only the loops that can bound air (`air`): they are walked from the sky and
//! the seeds, and only the obstacles they pass get their pieces computed.

mod air;
mod faces;
mod link;

pub use air::{link_air, AirLoops, OnDemand};
pub use faces::faces;
pub use link::link;
#[cfg(test)]
pub use link::{fast_atan2, FAST_ATAN2_ERROR};

use super::covers::Obstacles;
use super::drainage::Drainage;
use super::geometry::{self, Prim, V2};
use super::pieces::Piece;
use super::{Front, Walk};
use crate::error::{Error, Result};
use crate::spatial::ordered_parts;

/// Loops of pieces: each loop with its total turning angle (rad: +2 pi counter-clockwise
/// around obstacles, -2 pi around a free face; robust for tiny loops where a signed area would
/// drown in rounding) and topmost point. Members are stored flat in traversal order.
pub struct Loops {
    pub loop_of: Vec<usize>,
    pub(super) order: Vec<usize>,
    pub(super) start: Vec<usize>,
    /// Total turning (rad), within 0.5 rad of the exact value: only its sign is used.
    pub turning: Vec<f64>,
    pub top: Vec<V2>,
    /// Start and end point of every piece (centre space); a piece chained by its start key
    /// starts exactly where its predecessor ends.
    pub ends: Vec<(V2, V2)>,
}

impl Loops {
    pub fn count(&self) -> usize {
        self.turning.len()
    }
    /// The pieces of loop `l` in traversal order.
    pub fn members(&self, l: usize) -> &[usize] {
        &self.order[self.start[l]..self.start[l + 1]]
    }
}

/// Point of a piece at parameter `s` (a whole circle: its point at angle 0).
pub(super) fn piece_point(prims: &dyn Fn(u32) -> Prim, p: &Piece, s: f64) -> V2 {
    let prim = prims(p.obstacle);
    match (p.whole, prim) {
        (true, Prim::Circle { c, rho }) => c + V2::new(rho, 0.0),
        _ => prim.point(s),
    }
}

/// Fewest circles per task of the parallel precomputation of the pieces.
const PRELOAD_CHUNK: usize = 64;

/// The arrangement's loops and faces (those that can bound air, or every one).
pub(super) struct Arrangement {
    pub pieces: Vec<Piece>,
    pub loops: Loops,
    /// The face of every loop.
    pub face: Vec<usize>,
    /// The sky loop.
    pub sky: usize,
    /// The pieces holding a drainage mark of the previous evaluation.
    pub marked: Vec<usize>,
    /// The particles on the walked loops, for the next evaluation's walk (none where every
    /// loop was built).
    pub walked: Vec<u32>,
}

#[cfg(test)]
thread_local! {
    /// (evaluations that built only the air loops, evaluations that fell back to every loop).
    pub(super) static AIR_WALKS: std::cell::Cell<(usize, usize)> =
        const { std::cell::Cell::new((0, 0)) };
    /// Pieces computed by the last evaluation (the air walk computes only the obstacles it
    /// passes).
    pub(super) static PIECES_BUILT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

fn sky_not_exposed() -> Error {
    Error::simulation("front", None, None, "the sky boundary is not exposed (internal)")
}

/// Loops and faces: only those that can bound air (falling back to every one where the walk
/// needs the full construction's coordinate fallback), or every one (`Walk::All`).
pub(super) fn arrange(
    obstacles: &Obstacles,
    drainage: &Drainage,
    previous: Option<&Front>,
    walk: Walk,
) -> Result<Arrangement> {
    let n32 = obstacles.n32;
    let prim_of = |id: u32| obstacles.prim(id);
    let (mut own, mut blocks) = (Vec::new(), Vec::new());
    let mut make = |o: u32, out: &mut Vec<Piece>| obstacles.pieces(o, &mut own, &mut blocks, out);
    let air = match walk {
        #[cfg(test)]
        Walk::All => None,
        Walk::Air => walk_air(obstacles, drainage, previous, &mut make)?,
    };
    let air_walked = air.is_some();
    let (pieces, loops, face, sky, marked) = match air {
        Some((a, marked)) => (a.pieces, a.loops, a.face, a.sky, marked),
        None => {
            let mut pieces = Vec::new();
            for o in 0..obstacles.count() as u32 {
                make(o, &mut pieces);
            }
            let sky_piece = pieces
                .iter()
                .position(|p| p.obstacle == n32 + geometry::SKY_TOP)
                .ok_or_else(sky_not_exposed)?;
            let marked: Vec<usize> =
                (0..pieces.len()).filter(|&k| drainage.holds_mark(&pieces[k], n32)).collect();
            let loops = link(&pieces, &prim_of);
            let sky = loops.loop_of[sky_piece];
            let face = faces(&pieces, &loops, &prim_of, sky);
            (pieces, loops, face, sky, marked)
        }
    };
    #[cfg(test)]
    PIECES_BUILT.with(|c| c.set(pieces.len()));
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
    Ok(Arrangement { pieces, loops, face, sky, marked, walked })
}

/// The air-only walk, with the marked pieces (in the full construction's order); None where
/// it falls back to every loop.
fn walk_air(
    obstacles: &Obstacles,
    drainage: &Drainage,
    previous: Option<&Front>,
    make: &mut dyn FnMut(u32, &mut Vec<Piece>),
) -> Result<Option<(AirLoops, Vec<usize>)>> {
    let (input, r, n32) = (obstacles.input, obstacles.r, obstacles.n32);
    let n = input.positions.len();
    let prim_of = |id: u32| obstacles.prim(id);
    let mut src = OnDemand::new(obstacles.count(), make);
    // The circles the previous walk passed (a drying run's next front passes nearly the same
    // ones): their pieces computed up front, in parallel. Only where and when pieces are
    // computed changes, not what they are.
    if let Some(prev) = previous {
        let hint: Vec<u32> = prev.walked.0.iter().copied().filter(|&o| (o as usize) < n).collect();
        for (list, pieces) in ordered_parts(hint.len(), PRELOAD_CHUNK, |range| {
            let (mut own, mut blocks) = (Vec::new(), Vec::new());
            let mut pieces = Vec::with_capacity(4 * range.len());
            let mut list = Vec::with_capacity(range.len());
            for &o in &hint[range] {
                let from = pieces.len();
                obstacles.pieces(o, &mut own, &mut blocks, &mut pieces);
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
        return Err(sky_not_exposed());
    }
    // Seeds: the pieces holding a mark (in the full construction's order), then the pieces
    // of the free clusters.
    let mut seeds = Vec::new();
    for i in drainage.marked_particles() {
        for k in src.of(i as u32) {
            if drainage.holds_mark(&src.pieces()[k], n32) {
                seeds.push(k);
            }
        }
    }
    let n_marked = seeds.len();
    for i in (0..n).filter(|&i| drainage.free[i]) {
        seeds.extend(src.of(i as u32));
    }
    let reach = obstacles.r_max + r;
    let mut near_column = |x: f64, out: &mut Vec<u32>| {
        obstacles.grid.for_each_in_columns(x - reach, x + reach, |j| {
            if (x - input.positions[j].x).abs() <= input.radii[j] + r {
                out.push(j as u32);
            }
        });
    };
    let res = link_air(&mut src, &prim_of, n32, sky_piece, &seeds, &mut near_column);
    #[cfg(test)]
    AIR_WALKS.with(|c| {
        let (air, all) = c.get();
        c.set(if res.is_some() { (air + 1, all) } else { (air, all + 1) })
    });
    Ok(res.map(|a| {
        let marked: Vec<usize> = seeds[..n_marked].iter().map(|&k| a.remap[k]).collect();
        (a, marked)
    }))
}
