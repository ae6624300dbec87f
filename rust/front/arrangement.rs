//! The boundary of the free space for probe centres: exposed pieces of the obstacle boundaries,
//! chained into loops by their vertex keys, and the free faces the loops bound.

use std::f64::consts::{FRAC_PI_2, TAU};

use rayon::prelude::*;

use super::fasthash::FastMap;
use super::geometry::{self, wrap, Cover, Key, Prim, V2};
use crate::error::{Error, Result};

/// One exposed piece of an obstacle boundary, from parameter `s0` to `s1` (s1 >= s0).
#[derive(Debug, Clone, Copy)]
pub struct Piece {
    pub obstacle: u32,
    pub s0: f64,
    pub s1: f64,
    pub start: Key,
    pub end: Key,
    /// A whole circle with nothing touching it (no vertices).
    pub whole: bool,
}

/// Exposed pieces of circle `id` given its covered intervals (sorted and merged here);
/// `blocks` is scratch space, reused between calls.
pub fn exposed_circle(
    id: u32,
    covers: &mut [Cover],
    blocks: &mut Vec<Cover>,
    out: &mut Vec<Piece>,
) {
    if covers.is_empty() {
        out.push(Piece {
            obstacle: id,
            s0: 0.0,
            s1: TAU,
            start: (id, id),
            end: (id, id),
            whole: true,
        });
        return;
    }
    if covers.iter().any(|c| c.end - c.start >= TAU) {
        return;
    }
    for c in covers.iter_mut() {
        let len = c.end - c.start;
        c.start = wrap(c.start);
        c.end = c.start + len;
    }
    covers.sort_by(|a, b| a.start.total_cmp(&b.start).then(a.entry.cmp(&b.entry)));
    // Merge linearly, then fold the last block's wrap-around into the first blocks.
    blocks.clear();
    for c in covers.iter() {
        match blocks.last_mut() {
            Some(b) if c.start <= b.end => {
                if c.end > b.end {
                    b.end = c.end;
                    b.exit = c.exit;
                }
            }
            _ => blocks.push(*c),
        }
    }
    let mut first = 0;
    loop {
        let last = blocks.len() - 1;
        if first >= last {
            break;
        }
        if blocks[last].end - TAU >= blocks[first].start {
            if blocks[first].end + TAU > blocks[last].end {
                blocks[last].end = blocks[first].end + TAU;
                blocks[last].exit = blocks[first].exit;
            }
            first += 1;
        } else {
            break;
        }
    }
    let blocks = &blocks[first..];
    let last = blocks[blocks.len() - 1];
    if last.end - blocks[0].start >= TAU && blocks.len() == 1 {
        return;
    }
    if blocks.len() == 1 && last.end - last.start >= TAU {
        return;
    }
    for k in 0..blocks.len() {
        let a = blocks[k];
        let (next_start, next_entry) = if k + 1 < blocks.len() {
            (blocks[k + 1].start, blocks[k + 1].entry)
        } else {
            (blocks[0].start + TAU, blocks[0].entry)
        };
        if next_start > a.end || (next_start == a.end && a.exit != next_entry) {
            out.push(Piece {
                obstacle: id,
                s0: a.end,
                s1: next_start,
                start: a.exit,
                end: next_entry,
                whole: false,
            });
        }
    }
}

/// Exposed pieces of line `id` (parameter range [t0, t1]) given its covered intervals.
pub fn exposed_line(
    id: u32,
    t0: f64,
    t1: f64,
    end_keys: (Key, Key),
    covers: &mut Vec<Cover>,
    out: &mut Vec<Piece>,
) -> Result<()> {
    let inf = f64::INFINITY;
    if t0 > -inf {
        covers.push(Cover { start: -inf, end: t0, entry: (id, id), exit: end_keys.0 });
    }
    if t1 < inf {
        covers.push(Cover { start: t1, end: inf, entry: end_keys.1, exit: (id, id) });
    }
    covers.sort_by(|a, b| a.start.total_cmp(&b.start).then(a.entry.cmp(&b.entry)));
    let mut reach = -inf;
    let mut reach_exit: Option<Key> = None;
    for c in covers.iter() {
        if c.start > reach {
            match reach_exit {
                Some(k) => out.push(Piece {
                    obstacle: id,
                    s0: reach,
                    s1: c.start,
                    start: k,
                    end: c.entry,
                    whole: false,
                }),
                None => {
                    return Err(Error::simulation(
                        "front",
                        None,
                        None,
                        "an unbounded free boundary line (internal)",
                    ));
                }
            }
        }
        if c.end > reach || reach_exit.is_none() {
            reach = c.end;
            reach_exit = Some(c.exit);
        }
    }
    if reach < inf {
        return Err(Error::simulation(
            "front",
            None,
            None,
            "an unbounded free boundary line (internal)",
        ));
    }
    Ok(())
}

/// Loops of pieces: each loop with its total turning angle (rad: +2 pi counter-clockwise
/// around obstacles, -2 pi around a free face; robust for tiny loops where a signed area would
/// drown in rounding) and topmost point. Members are stored flat in traversal order.
pub struct Loops {
    pub loop_of: Vec<usize>,
    order: Vec<usize>,
    start: Vec<usize>,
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

/// The successor of every piece by its end key: `next`, and the pieces whose end key has no
/// unclaimed start (exact degeneracies only).
pub struct Chain {
    pub next: Vec<usize>,
    pub has_pred: Vec<bool>,
    pub unmatched_ends: Vec<usize>,
}

/// Fewest pieces per task of the parallel start-key search.
const CHAIN_MIN_PIECES: usize = 1024;

/// Chains the pieces by their vertex keys (no coordinates involved).
pub fn chain(pieces: &[Piece]) -> Chain {
    let n = pieces.len();
    // Pieces are stored obstacle by obstacle, and a start key (a, b) lies on obstacle b: the
    // successor of a piece is found among the few pieces of one obstacle, without hashing.
    let n_obstacles = pieces.iter().map(|p| p.obstacle as usize + 1).max().unwrap_or(0);
    let mut by_obstacle: Vec<(usize, usize)> = vec![(0, 0); n_obstacles];
    let mut k = 0;
    while k < n {
        let o = pieces[k].obstacle as usize;
        let mut e = k + 1;
        while e < n && pieces[e].obstacle as usize == o {
            e += 1;
        }
        by_obstacle[o] = (k, e);
        k = e;
    }
    let find_start = |key: Key| -> Option<usize> {
        let &(lo, hi) = by_obstacle.get(key.1 as usize)?;
        (lo..hi).find(|&q| !pieces[q].whole && pieces[q].start == key)
    };
    // The search is independent per piece (in parallel); the claims are made in piece order.
    let found: Vec<Option<usize>> = pieces
        .par_iter()
        .with_min_len(CHAIN_MIN_PIECES)
        .map(|p| if p.whole { None } else { find_start(p.end) })
        .collect();
    let mut next = vec![usize::MAX; n];
    let mut unmatched_ends = Vec::new();
    let mut has_pred = vec![false; n];
    for (k, p) in pieces.iter().enumerate() {
        if p.whole {
            next[k] = k;
            has_pred[k] = true;
            continue;
        }
        if let Some(q) = found[k] {
            if !has_pred[q] {
                next[k] = q;
                has_pred[q] = true;
                continue;
            }
        }
        unmatched_ends.push(k);
    }
    Chain { next, has_pred, unmatched_ends }
}

/// Point of a piece at parameter `s` (a whole circle: its point at angle 0).
fn piece_point(prims: &dyn Fn(u32) -> Prim, p: &Piece, s: f64) -> V2 {
    let prim = prims(p.obstacle);
    match (p.whole, prim) {
        (true, Prim::Circle { c, rho }) => c + V2::new(rho, 0.0),
        _ => prim.point(s),
    }
}

/// Every loop of the arrangement (the reference construction).
pub fn link(pieces: &[Piece], prims: &dyn Fn(u32) -> Prim) -> Loops {
    let n = pieces.len();
    let point_at = |p: &Piece, s: f64| -> V2 { piece_point(prims, p, s) };
    // End points now; start points once the chain is known (below).
    let mut ends: Vec<(V2, V2)> = pieces.iter().map(|p| (V2::zeros(), point_at(p, p.s1))).collect();
    let Chain { mut next, has_pred, unmatched_ends } = chain(pieces);
    // A piece entered through a matched key starts at the vertex where its predecessor ends (the
    // same point, seen from the other obstacle): one sine and cosine per vertex, not two.
    let mut start_known = vec![false; n];
    for k in 0..n {
        if !pieces[k].whole && next[k] != usize::MAX {
            let q = next[k];
            ends[q].0 = ends[k].1;
            start_known[q] = true;
        }
    }
    for q in 0..n {
        if !start_known[q] {
            ends[q].0 = point_at(&pieces[q], pieces[q].s0);
        }
    }
    // Exact degeneracies (triple points decided inconsistently by rounding) can leave ends
    // unmatched: join each to the nearest unclaimed start. Float matching only as a fallback.
    if !unmatched_ends.is_empty() {
        let mut free_starts: Vec<usize> = (0..n).filter(|&q| !has_pred[q]).collect();
        for &k in &unmatched_ends {
            let e = ends[k].1;
            let mut best: Option<(f64, usize)> = None;
            for (slot, &q) in free_starts.iter().enumerate() {
                let d = (ends[q].0 - e).norm_squared();
                if best.map_or(true, |(bd, _)| d < bd) {
                    best = Some((d, slot));
                }
            }
            if let Some((_, slot)) = best {
                next[k] = free_starts.swap_remove(slot);
            } else {
                next[k] = k;
            }
        }
    }
    let mut loop_of = vec![usize::MAX; n];
    let mut order = Vec::with_capacity(n);
    let mut start = vec![0usize];
    let mut turning_total = Vec::new();
    let mut top = Vec::new();
    for s in 0..n {
        if loop_of[s] != usize::MAX {
            continue;
        }
        let id = turning_total.len();
        if pieces[s].whole {
            if let Prim::Circle { c, rho } = prims(pieces[s].obstacle) {
                loop_of[s] = id;
                order.push(s);
                start.push(order.len());
                turning_total.push(TAU);
                top.push(c + V2::new(0.0, rho));
                continue;
            }
        }
        let mut a = 0.0;
        let mut best = V2::new(0.0, f64::NEG_INFINITY);
        let mut k = s;
        while loop_of[k] == usize::MAX {
            loop_of[k] = id;
            order.push(k);
            let prim = prims(pieces[k].obstacle);
            let q = next[k];
            a += turning(
                &prim,
                &pieces[k],
                ends[k].1,
                &prims(pieces[q].obstacle),
                ends[q].0,
                fast_atan2,
            );
            let t = topmost(&prim, &pieces[k], ends[k]);
            if t.y > best.y {
                best = t;
            }
            k = q;
        }
        let members = &order[start[id]..];
        // Only the sign of the total is used. The fast atan2 errs by < FAST_ATAN2_ERROR per
        // joint; where the total could be misjudged (not within 0.5 rad of +-2 pi, or a loop so
        // long that the bound reaches 0.5 rad) it is recomputed with libm's atan2.
        if (a.abs() - TAU).abs() > 0.5 || members.len() as f64 * FAST_ATAN2_ERROR > 0.5 {
            a = members
                .iter()
                .map(|&k| {
                    let q = next[k];
                    turning(
                        &prims(pieces[k].obstacle),
                        &pieces[k],
                        ends[k].1,
                        &prims(pieces[q].obstacle),
                        ends[q].0,
                        f64::atan2,
                    )
                })
                .sum();
        }
        start.push(order.len());
        turning_total.push(a);
        top.push(best);
    }
    Loops { loop_of, order, start, turning: turning_total, top, ends }
}

/// Exposed pieces obstacle by obstacle, each obstacle's computed on first use by `make(o, out)`
/// (which appends them, in the order of the full construction). Pieces are indexed in the
/// order they were computed; `canonical(k)` is a piece's place in the full construction's order.
pub struct OnDemand<F> {
    pieces: Vec<Piece>,
    /// Start in `pieces` of every obstacle's pieces (usize::MAX: not computed yet), and end.
    range: Vec<(usize, usize)>,
    make: F,
    /// Two pieces of one obstacle share a start or an end key (an exact degeneracy): the
    /// full construction's coordinate fallback decides there.
    degenerate: bool,
}

impl<F: FnMut(u32, &mut Vec<Piece>)> OnDemand<F> {
    pub fn new(n_obstacles: usize, make: F) -> Self {
        OnDemand {
            pieces: Vec::new(),
            range: vec![(usize::MAX, 0); n_obstacles],
            make,
            degenerate: false,
        }
    }

    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// The pieces of obstacle `o` (none for ids that are no obstacle, like the face quadrants'
    /// top edges), computed on first use.
    pub fn of(&mut self, o: u32) -> std::ops::Range<usize> {
        let Some(&(start, end)) = self.range.get(o as usize) else { return 0..0 };
        if start != usize::MAX {
            return start..end;
        }
        let start = self.pieces.len();
        (self.make)(o, &mut self.pieces);
        self.settle(o, start)
    }

    /// Takes obstacle `o`'s pieces computed elsewhere (what `make` would give), unless known.
    pub fn preload(&mut self, o: u32, pieces: &[Piece]) {
        if self.range.get(o as usize).is_some_and(|&(start, _)| start == usize::MAX) {
            let start = self.pieces.len();
            self.pieces.extend_from_slice(pieces);
            self.settle(o, start);
        }
    }

    /// Records obstacle `o`'s pieces, appended from `start` on, and checks them.
    fn settle(&mut self, o: u32, start: usize) -> std::ops::Range<usize> {
        let end = self.pieces.len();
        let own = &self.pieces[start..end];
        for (a, p) in own.iter().enumerate() {
            if !p.whole
                && own[a + 1..].iter().any(|q| !q.whole && (q.start == p.start || q.end == p.end))
            {
                self.degenerate = true;
            }
        }
        self.range[o as usize] = (start, end);
        start..end
    }

    /// (obstacle, place among its pieces): the order of the full construction.
    fn canonical(&self, k: usize) -> (u32, usize) {
        let o = self.pieces[k].obstacle;
        (o, k - self.range[o as usize].0)
    }
}

/// The end keys that never have a start key of their own, and the start they join: a face
/// ends at its rim corner, whose boundary starts at the face quadrant's top edge (left), and a
/// rim corner ends at the top edge where its face starts (right). The full construction joins
/// them by its coordinate fallback (the same point, at distance ~1e-21 m).
fn rim_join(end: Key, n_particles: u32) -> Option<Key> {
    let id = |k: u32| n_particles + k;
    if end == (id(geometry::LEFT_FACE), id(geometry::LEFT_RIM)) {
        Some((id(geometry::LEFT_FACE_TOP_EDGE), id(geometry::LEFT_RIM)))
    } else if end == (id(geometry::RIGHT_RIM), id(geometry::RIGHT_FACE_TOP_EDGE)) {
        Some((id(geometry::RIGHT_RIM), id(geometry::RIGHT_FACE)))
    } else {
        None
    }
}

/// The loops that can bound air, with the face of each, over the pieces of the obstacles they
/// pass (`pieces`, in the full construction's order; `remap` takes an index of `src` there).
pub struct AirLoops {
    pub pieces: Vec<Piece>,
    pub remap: Vec<usize>,
    pub loops: Loops,
    pub face: Vec<usize>,
    pub sky: usize,
}

/// Only the loops that can bound air, with the same numbers, members, turning and faces as
/// `link` + `faces` give them (loops numbered in the order of their smallest piece index): the
/// sky loop, the loops through `seeds` (the pieces of free clusters and the pieces holding
/// drainage marks; every positive loop is the outer loop of a free cluster), and the loops the
/// upward rays from the positive loops hit first. The loops are walked through `src`, so only
/// the obstacles they pass (and those near the rays) get their pieces computed.
/// `near_column(x, out)` lists (ascending) the particles whose grown circle may meet the
/// vertical line through x. None where the full construction needs its coordinate fallback (an
/// end without a start key other than the rim joins, or a degenerate obstacle), or a ray meets
/// a case it resolves differently; the caller then builds every loop.
pub fn link_air<F: FnMut(u32, &mut Vec<Piece>)>(
    src: &mut OnDemand<F>,
    prims: &dyn Fn(u32) -> Prim,
    n_particles: u32,
    sky_piece: usize,
    seeds: &[usize],
    near_column: &mut dyn FnMut(f64, &mut Vec<u32>),
) -> Option<AirLoops> {
    const UNKNOWN: usize = usize::MAX;
    const NONE: usize = usize::MAX - 1;
    let n_obstacles = src.range.len() as u32;
    /// Per piece of `src` (grown as pieces are computed).
    struct State {
        next: Vec<usize>,
        /// The predecessor by key (NONE: none, the start is computed from its parameter).
        pred: Vec<usize>,
        loop_min: Vec<usize>,
        ends: Vec<(V2, V2)>,
    }
    let mut st =
        State { next: Vec::new(), pred: Vec::new(), loop_min: Vec::new(), ends: Vec::new() };
    fn grow(st: &mut State, n: usize) {
        if st.next.len() < n {
            st.next.resize(n, UNKNOWN);
            st.pred.resize(n, UNKNOWN);
            st.loop_min.resize(n, UNKNOWN);
            st.ends.resize(n, (V2::zeros(), V2::zeros()));
        }
    }
    let point = |p: &Piece, s: f64| piece_point(prims, p, s);
    // The piece whose end key is `key` (on obstacle key.0), if any.
    fn ending_with<F: FnMut(u32, &mut Vec<Piece>)>(
        src: &mut OnDemand<F>,
        key: Key,
    ) -> Option<usize> {
        let range = src.of(key.0);
        let pieces = src.pieces();
        range.into_iter().find(|&q| !pieces[q].whole && pieces[q].end == key)
    }
    // Successor of piece k by its end key (or the rim join); None where the full construction
    // would need its coordinate fallback.
    let successor = |src: &mut OnDemand<F>, st: &mut State, k: usize| -> Option<usize> {
        if st.next[k] != UNKNOWN {
            return Some(st.next[k]);
        }
        let p = src.pieces()[k];
        if p.whole {
            st.next[k] = k;
            return Some(k);
        }
        let (key, by_key) = match rim_join(p.end, n_particles) {
            Some(key) => (key, false),
            None => (p.end, true),
        };
        let range = src.of(key.1);
        grow(st, src.pieces().len());
        let pieces = src.pieces();
        let q = range.into_iter().find(|&q| !pieces[q].whole && pieces[q].start == key)?;
        if !by_key && ending_with(src, key).is_some() {
            return None;
        }
        grow(st, src.pieces().len());
        st.next[k] = q;
        st.pred[q] = if by_key { k } else { NONE };
        Some(q)
    };
    // Start point of piece k: where its predecessor by key ends, else from its parameter.
    let start_point = |src: &mut OnDemand<F>, st: &mut State, k: usize| -> V2 {
        let p = src.pieces()[k];
        if p.whole {
            return point(&p, p.s0);
        }
        if st.pred[k] == UNKNOWN {
            st.pred[k] = ending_with(src, p.start).unwrap_or(NONE);
            grow(st, src.pieces().len());
        }
        match st.pred[k] {
            NONE => point(&p, p.s0),
            q => {
                let pq = src.pieces()[q];
                point(&pq, pq.s1)
            }
        }
    };
    struct Walked {
        min: usize,
        from: usize,
        to: usize,
        turning: f64,
        top: V2,
    }
    let mut walked: Vec<Walked> = Vec::new();
    let mut order: Vec<usize> = Vec::new();
    let mut members: Vec<usize> = Vec::new();
    let mut walk = |src: &mut OnDemand<F>,
                    st: &mut State,
                    walked: &mut Vec<Walked>,
                    order: &mut Vec<usize>,
                    k0: usize|
     -> Option<usize> {
        grow(st, src.pieces().len());
        if st.loop_min[k0] != UNKNOWN {
            return Some(st.loop_min[k0]);
        }
        members.clear();
        let mut k = k0;
        loop {
            if members.len() > src.pieces().len() {
                return None;
            }
            members.push(k);
            k = successor(src, st, k)?;
            if k == k0 {
                break;
            }
        }
        let s = members.iter().copied().min_by_key(|&m| src.canonical(m)).unwrap_or(k0);
        for &m in members.iter() {
            if st.loop_min[m] != UNKNOWN {
                return None;
            }
            st.loop_min[m] = s;
        }
        let from = order.len();
        let ps = src.pieces()[s];
        if ps.whole {
            if let Prim::Circle { c, rho } = prims(ps.obstacle) {
                st.ends[s] = (point(&ps, ps.s0), point(&ps, ps.s1));
                order.push(s);
                walked.push(Walked {
                    min: s,
                    from,
                    to: order.len(),
                    turning: TAU,
                    top: c + V2::new(0.0, rho),
                });
                return Some(s);
            }
        }
        let mut k = s;
        loop {
            order.push(k);
            let p = src.pieces()[k];
            st.ends[k].1 = point(&p, p.s1);
            k = st.next[k];
            if k == s {
                break;
            }
        }
        for &m in &order[from..] {
            let p = src.pieces()[m];
            st.ends[m].0 = if st.pred[m] == NONE { point(&p, p.s0) } else { st.ends[st.pred[m]].1 };
        }
        let list = &order[from..];
        let pieces = src.pieces();
        let mut a = 0.0;
        let mut best = V2::new(0.0, f64::NEG_INFINITY);
        for &k in list {
            let prim = prims(pieces[k].obstacle);
            let q = st.next[k];
            a += turning(
                &prim,
                &pieces[k],
                st.ends[k].1,
                &prims(pieces[q].obstacle),
                st.ends[q].0,
                fast_atan2,
            );
            let t = topmost(&prim, &pieces[k], st.ends[k]);
            if t.y > best.y {
                best = t;
            }
        }
        if (a.abs() - TAU).abs() > 0.5 || list.len() as f64 * FAST_ATAN2_ERROR > 0.5 {
            a = list
                .iter()
                .map(|&k| {
                    let q = st.next[k];
                    turning(
                        &prims(pieces[k].obstacle),
                        &pieces[k],
                        st.ends[k].1,
                        &prims(pieces[q].obstacle),
                        st.ends[q].0,
                        f64::atan2,
                    )
                })
                .sum();
        }
        walked.push(Walked { min: s, from, to: order.len(), turning: a, top: best });
        Some(s)
    };
    let sky = walk(src, &mut st, &mut walked, &mut order, sky_piece)?;
    for &k in seeds {
        walk(src, &mut st, &mut walked, &mut order, k)?;
    }
    // Faces (keyed by smallest piece index): a negative loop and the sky bound their own face;
    // a positive loop lies in the face its upward ray meets first (from the top down).
    let container: Vec<usize> = (n_particles..n_obstacles).flat_map(|o| src.of(o)).collect();
    let mut face_of: FastMap<usize, usize> = FastMap::default();
    let mut turning_of: FastMap<usize, f64> = FastMap::default();
    let mut positive: Vec<(V2, usize)> = Vec::new();
    for w in walked.iter() {
        turning_of.insert(w.min, w.turning);
        if w.turning < 0.0 || w.min == sky {
            face_of.insert(w.min, w.min);
        } else {
            positive.push((w.top, w.min));
        }
    }
    if !positive.is_empty() {
        // The reference casts a ray only within the pieces' x range, which contains the
        // container pieces' x range.
        let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &k in &container {
            grow(&mut st, src.pieces().len());
            let s = start_point(src, &mut st, k);
            let p = src.pieces()[k];
            let (a, b) = x_extent(&prims(p.obstacle), &p, (s, point(&p, p.s1)));
            x_lo = x_lo.min(a);
            x_hi = x_hi.max(b);
        }
        positive.sort_by(|a, b| {
            b.0.y.total_cmp(&a.0.y).then(src.canonical(a.1).cmp(&src.canonical(b.1)))
        });
        let mut near: Vec<u32> = Vec::new();
        let mut candidates: Vec<usize> = Vec::new();
        for &(origin, l) in &positive {
            if !(origin.x.is_finite() && origin.x >= x_lo && origin.x <= x_hi) {
                return None;
            }
            near.clear();
            near_column(origin.x, &mut near);
            candidates.clear();
            for &i in &near {
                let range = src.of(i);
                candidates.extend(range);
            }
            candidates.extend_from_slice(&container);
            grow(&mut st, src.pieces().len());
            let mut hit: Option<(f64, usize)> = None;
            for &k in &candidates {
                if st.loop_min[k] == l {
                    continue;
                }
                let s = start_point(src, &mut st, k);
                let p = src.pieces()[k];
                let (a, b) = x_extent(&prims(p.obstacle), &p, (s, point(&p, p.s1)));
                if !a.is_finite() || !b.is_finite() || origin.x < a || origin.x > b {
                    continue;
                }
                if let Some(y) = ray_hit(&prims(p.obstacle), p.s0, p.s1, origin) {
                    if hit.map_or(true, |(hy, _)| y < hy) {
                        hit = Some((y, k));
                    }
                }
            }
            let face = match hit {
                Some((_, k)) => {
                    let before = walked.len();
                    let other = walk(src, &mut st, &mut walked, &mut order, k)?;
                    if walked.len() > before {
                        let w = &walked[walked.len() - 1];
                        turning_of.insert(w.min, w.turning);
                        if w.turning >= 0.0 && w.min != sky {
                            // A positive loop the reference would have ordered among the others.
                            return None;
                        }
                        face_of.insert(w.min, w.min);
                    }
                    face_of.get(&other).copied().unwrap_or(sky)
                }
                None => sky,
            };
            face_of.insert(l, face);
        }
    }
    if src.degenerate {
        return None;
    }
    // The pieces of the obstacles computed, in the full construction's order; the walked loops
    // numbered as `link` does: by their smallest piece index.
    let mut obstacles: Vec<u32> =
        (0..n_obstacles).filter(|&o| src.range[o as usize].0 != usize::MAX).collect();
    obstacles.sort_unstable();
    let total = src.pieces().len();
    let mut remap = vec![usize::MAX; total];
    let mut pieces = Vec::with_capacity(total);
    for &o in &obstacles {
        let (a, b) = src.range[o as usize];
        for k in a..b {
            remap[k] = pieces.len();
            pieces.push(src.pieces[k]);
        }
    }
    walked.sort_by_key(|w| remap[w.min]);
    let mut id_of: FastMap<usize, usize> = FastMap::default();
    for (id, w) in walked.iter().enumerate() {
        id_of.insert(w.min, id);
    }
    let mut flat = Vec::with_capacity(order.len());
    let mut start = Vec::with_capacity(walked.len() + 1);
    start.push(0);
    for w in &walked {
        flat.extend(order[w.from..w.to].iter().map(|&k| remap[k]));
        start.push(flat.len());
    }
    let mut loop_of = vec![usize::MAX; total];
    let mut ends = vec![(V2::zeros(), V2::zeros()); total];
    grow(&mut st, total);
    for k in 0..total {
        if st.loop_min[k] != UNKNOWN {
            loop_of[remap[k]] = id_of[&st.loop_min[k]];
            ends[remap[k]] = st.ends[k];
        }
    }
    let face: Vec<usize> =
        walked.iter().map(|w| id_of[&face_of.get(&w.min).copied().unwrap_or(sky)]).collect();
    let loops = Loops {
        loop_of,
        order: flat,
        start,
        turning: walked.iter().map(|w| turning_of[&w.min]).collect(),
        top: walked.iter().map(|w| w.top).collect(),
        ends,
    };
    Some(AirLoops { pieces, remap, loops, face, sky: id_of[&sky] })
}

/// Turning of the tangent along a piece plus the turn at its end onto the next piece
/// (`atan2(y, x)` given as `atan2(y, x)`).
fn turning(
    prim: &Prim,
    piece: &Piece,
    end: V2,
    next: &Prim,
    next_start: V2,
    atan2: fn(f64, f64) -> f64,
) -> f64 {
    let along = match prim {
        Prim::Circle { .. } => piece.s1 - piece.s0,
        Prim::Line { .. } => 0.0,
    };
    let t_end = tangent(prim, end);
    let t_next = tangent(next, next_start);
    let cross = t_end.x * t_next.y - t_end.y * t_next.x;
    along + atan2(cross, t_end.dot(&t_next))
}

/// Bound on |fast_atan2(y, x) - atan2(y, x)| (rad), checked by a test.
pub const FAST_ATAN2_ERROR: f64 = 2.0e-6;

/// atan2 from an odd degree-11 polynomial for atan on [0, 1] (fitted minimax-like, max error
/// 1.7e-6 rad) and the octant symmetries; for loop orientation only.
pub fn fast_atan2(y: f64, x: f64) -> f64 {
    const C: [f64; 6] = [
        0.99997722009343,
        -0.33262282909542157,
        0.1935403263152371,
        -0.11642628214495426,
        0.052647087170957674,
        -0.011719020755094997,
    ];
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax >= ay { (ay, ax) } else { (ax, ay) };
    if hi == 0.0 {
        return 0.0;
    }
    let t = lo / hi;
    let t2 = t * t;
    let p = t * (C[0] + t2 * (C[1] + t2 * (C[2] + t2 * (C[3] + t2 * (C[4] + t2 * C[5])))));
    let mut a = if ay > ax { FRAC_PI_2 - p } else { p };
    if x < 0.0 {
        a = std::f64::consts::PI - a;
    }
    if y < 0.0 {
        -a
    } else {
        a
    }
}

/// Unit tangent (direction of travel) at point `at` of a primitive.
fn tangent(prim: &Prim, at: V2) -> V2 {
    match *prim {
        Prim::Circle { c, rho } => V2::new(c.y - at.y, at.x - c.x) / rho,
        Prim::Line { d, .. } => d,
    }
}

fn topmost(prim: &Prim, piece: &Piece, (a, b): (V2, V2)) -> V2 {
    let mut best = if a.y >= b.y { a } else { b };
    if let Prim::Circle { c, rho } = *prim {
        if angle_in(FRAC_PI_2, piece.s0, piece.s1) {
            best = c + V2::new(0.0, rho);
        }
    }
    best
}

/// Whether angle `a` lies in the counter-clockwise span [s0, s1] (s1 - s0 <= 2 pi).
pub fn angle_in(a: f64, s0: f64, s1: f64) -> bool {
    wrap(a - s0) <= s1 - s0
}

/// The face (index of its enclosing loop, turning -2 pi) of every loop: a positive loop (outer
/// boundary of an obstacle cluster) lies in the face met first by a ray cast upward from its top.
pub fn faces(
    pieces: &[Piece],
    loops: &Loops,
    prims: &dyn Fn(u32) -> Prim,
    sky: usize,
) -> Vec<usize> {
    let n_loops = loops.count();
    let mut face = vec![usize::MAX; n_loops];
    let mut positive = Vec::new();
    for l in 0..n_loops {
        if loops.turning[l] < 0.0 || l == sky {
            face[l] = l;
        } else {
            positive.push(l);
        }
    }
    if positive.is_empty() {
        return face;
    }
    // Column bins over the pieces' x extents for the vertical ray casts.
    let mut x_min = f64::INFINITY;
    let mut x_max = f64::NEG_INFINITY;
    let extents: Vec<(f64, f64)> = pieces
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (a, b) = x_extent(&prims(p.obstacle), p, loops.ends[k]);
            x_min = x_min.min(a);
            x_max = x_max.max(b);
            (a, b)
        })
        .collect();
    let n_cols = ((pieces.len() as f64).sqrt().ceil() as usize).clamp(1, 4096);
    let span = (x_max - x_min).max(f64::MIN_POSITIVE);
    let col = |x: f64| ((((x - x_min) / span) * n_cols as f64) as usize).min(n_cols - 1);
    let mut bins: Vec<Vec<usize>> = vec![Vec::new(); n_cols];
    for (k, &(a, b)) in extents.iter().enumerate() {
        if !a.is_finite() || !b.is_finite() {
            continue;
        }
        for bin in bins.iter_mut().take(col(b) + 1).skip(col(a)) {
            bin.push(k);
        }
    }
    positive.sort_by(|&a, &b| loops.top[b].y.total_cmp(&loops.top[a].y).then(a.cmp(&b)));
    for &l in &positive {
        let origin = loops.top[l];
        let mut hit: Option<(f64, usize)> = None;
        if origin.x.is_finite() && origin.x >= x_min && origin.x <= x_max {
            for &k in &bins[col(origin.x)] {
                if loops.loop_of[k] == l {
                    continue;
                }
                let (a, b) = extents[k];
                if origin.x < a || origin.x > b {
                    continue;
                }
                if let Some(y) =
                    ray_hit(&prims(pieces[k].obstacle), pieces[k].s0, pieces[k].s1, origin)
                {
                    if hit.map_or(true, |(hy, _)| y < hy) {
                        hit = Some((y, k));
                    }
                }
            }
        }
        face[l] = match hit {
            Some((_, k)) => {
                let other = loops.loop_of[k];
                face[other]
            }
            None => sky,
        };
        if face[l] == usize::MAX {
            face[l] = sky;
        }
    }
    face
}

fn x_extent(prim: &Prim, piece: &Piece, (a, b): (V2, V2)) -> (f64, f64) {
    let (mut lo, mut hi) = (a.x.min(b.x), a.x.max(b.x));
    if let Prim::Circle { c, rho } = *prim {
        if piece.whole || angle_in(0.0, piece.s0, piece.s1) {
            hi = c.x + rho;
        }
        if piece.whole || angle_in(std::f64::consts::PI, piece.s0, piece.s1) {
            lo = c.x - rho;
        }
    }
    (lo, hi)
}

/// Lowest intersection above `origin` of the vertical ray x = origin.x with a piece.
fn ray_hit(prim: &Prim, s0: f64, s1: f64, origin: V2) -> Option<f64> {
    match *prim {
        Prim::Circle { c, rho } => {
            let dx = origin.x - c.x;
            if dx.abs() > rho {
                return None;
            }
            let h = (rho * rho - dx * dx).sqrt();
            let mut best: Option<f64> = None;
            for y in [c.y - h, c.y + h] {
                if y > origin.y
                    && angle_in((y - c.y).atan2(dx), s0, s1)
                    && best.map_or(true, |b| y < b)
                {
                    best = Some(y);
                }
            }
            best
        }
        Prim::Line { p, d, .. } => {
            if d.x == 0.0 {
                return None;
            }
            let y = p.y;
            (y > origin.y).then_some(y)
        }
    }
}
