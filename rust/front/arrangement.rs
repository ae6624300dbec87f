//! The boundary of the free space for probe centres: exposed pieces of the obstacle boundaries,
//! chained into loops by their vertex keys, and the free faces the loops bound.

use std::f64::consts::{FRAC_PI_2, TAU};

use rayon::prelude::*;

use super::geometry::{wrap, Cover, Key, Prim, V2};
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
pub fn exposed_circle(id: u32, covers: &mut [Cover], blocks: &mut Vec<Cover>, out: &mut Vec<Piece>) {
    if covers.is_empty() {
        out.push(Piece { obstacle: id, s0: 0.0, s1: TAU, start: (id, id), end: (id, id), whole: true });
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
            out.push(Piece { obstacle: id, s0: a.end, s1: next_start, start: a.exit, end: next_entry, whole: false });
        }
    }
}

/// Exposed pieces of line `id` (parameter range [t0, t1]) given its covered intervals.
pub fn exposed_line(id: u32, t0: f64, t1: f64, end_keys: (Key, Key), covers: &mut Vec<Cover>, out: &mut Vec<Piece>) -> Result<()> {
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
                Some(k) => out.push(Piece { obstacle: id, s0: reach, s1: c.start, start: k, end: c.entry, whole: false }),
                None => {
                    return Err(Error::simulation("front", None, None, "an unbounded free boundary line (internal)"));
                }
            }
        }
        if c.end > reach || reach_exit.is_none() {
            reach = c.end;
            reach_exit = Some(c.exit);
        }
    }
    if reach < inf {
        return Err(Error::simulation("front", None, None, "an unbounded free boundary line (internal)"));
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
    let found: Vec<Option<usize>> =
        pieces.par_iter().with_min_len(CHAIN_MIN_PIECES).map(|p| if p.whole { None } else { find_start(p.end) }).collect();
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
            a += turning(&prim, &pieces[k], ends[k].1, &prims(pieces[q].obstacle), ends[q].0, fast_atan2);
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
                    turning(&prims(pieces[k].obstacle), &pieces[k], ends[k].1, &prims(pieces[q].obstacle), ends[q].0, f64::atan2)
                })
                .sum();
        }
        start.push(order.len());
        turning_total.push(a);
        top.push(best);
    }
    Loops { loop_of, order, start, turning: turning_total, top, ends }
}

/// The loops that can bound air, and the face of each (indices into the returned `Loops`).
pub struct AirLoops {
    pub loops: Loops,
    pub face: Vec<usize>,
    pub sky: usize,
}

/// Only the loops that can bound air, with the same numbers, members, turning and faces as
/// `link` + `faces` give them (loops numbered in the order of their smallest piece index):
/// the sky loop, the loops through `seeds` (the pieces of free clusters and the pieces holding
/// drainage marks; every positive loop is the outer loop of a free cluster), and the loops the
/// upward rays from the positive loops hit first. Pieces of other loops get `usize::MAX`.
/// `near_column(x, out)` lists (ascending) the particles whose grown circle may meet the
/// vertical line through x. None where the exact chain needs the coordinate fallback, or a ray
/// meets a case the reference resolves differently; the caller then builds every loop.
pub fn link_air(
    pieces: &[Piece],
    prims: &dyn Fn(u32) -> Prim,
    n_particles: u32,
    sky_piece: usize,
    seeds: &[usize],
    near_column: &mut dyn FnMut(f64, &mut Vec<u32>),
) -> Option<AirLoops> {
    let n = pieces.len();
    let Chain { mut next, has_pred, unmatched_ends } = chain(pieces);
    let end_point = |k: usize| piece_point(prims, &pieces[k], pieces[k].s1);
    // The coordinate fallback of `link` for ends without a start key (e.g. a face ending at
    // its rim corner), on the same few pieces in the same order.
    if !unmatched_ends.is_empty() {
        let mut free_starts: Vec<usize> = (0..n).filter(|&q| !has_pred[q]).collect();
        for &k in &unmatched_ends {
            let e = end_point(k);
            let mut best: Option<(f64, usize)> = None;
            for (slot, &q) in free_starts.iter().enumerate() {
                let d = (piece_point(prims, &pieces[q], pieces[q].s0) - e).norm_squared();
                if best.map_or(true, |(bd, _)| d < bd) {
                    best = Some((d, slot));
                }
            }
            match best {
                Some((_, slot)) => next[k] = free_starts.swap_remove(slot),
                None => return None,
            }
        }
    }
    let next = &next;
    let mut pred = vec![usize::MAX; n];
    for (k, &q) in next.iter().enumerate() {
        if pred[q] != usize::MAX {
            return None;
        }
        pred[q] = k;
    }
    // As in `link`: a piece chained by its start key starts where its predecessor ends.
    let start_point = |k: usize| {
        if pieces[k].whole || !has_pred[k] { piece_point(prims, &pieces[k], pieces[k].s0) } else { end_point(pred[k]) }
    };
    let mut by_obstacle: Vec<(usize, usize)> = Vec::new();
    {
        let mut k = 0;
        while k < n {
            let o = pieces[k].obstacle as usize;
            let mut e = k + 1;
            while e < n && pieces[e].obstacle as usize == o {
                e += 1;
            }
            if by_obstacle.len() <= o {
                by_obstacle.resize(o + 1, (0, 0));
            }
            by_obstacle[o] = (k, e);
            k = e;
        }
    }
    // Loops walked so far, keyed by their smallest piece index.
    let mut loop_min = vec![usize::MAX; n];
    let mut ends = vec![(V2::zeros(), V2::zeros()); n];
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
    let mut walk = |k0: usize, loop_min: &mut Vec<usize>, ends: &mut Vec<(V2, V2)>, walked: &mut Vec<Walked>, order: &mut Vec<usize>| -> usize {
        if loop_min[k0] != usize::MAX {
            return loop_min[k0];
        }
        members.clear();
        let mut k = k0;
        loop {
            members.push(k);
            k = next[k];
            if k == k0 {
                break;
            }
        }
        let s = *members.iter().min().unwrap_or(&k0);
        for &m in &members {
            loop_min[m] = s;
        }
        let from = order.len();
        if pieces[s].whole {
            if let Prim::Circle { c, rho } = prims(pieces[s].obstacle) {
                ends[s] = (start_point(s), end_point(s));
                order.push(s);
                walked.push(Walked { min: s, from, to: order.len(), turning: TAU, top: c + V2::new(0.0, rho) });
                return s;
            }
        }
        let mut k = s;
        loop {
            order.push(k);
            ends[k].1 = end_point(k);
            k = next[k];
            if k == s {
                break;
            }
        }
        for &m in &order[from..] {
            ends[m].0 = if has_pred[m] { ends[pred[m]].1 } else { piece_point(prims, &pieces[m], pieces[m].s0) };
        }
        let list = &order[from..];
        let mut a = 0.0;
        let mut best = V2::new(0.0, f64::NEG_INFINITY);
        for &k in list {
            let prim = prims(pieces[k].obstacle);
            let q = next[k];
            a += turning(&prim, &pieces[k], ends[k].1, &prims(pieces[q].obstacle), ends[q].0, fast_atan2);
            let t = topmost(&prim, &pieces[k], ends[k]);
            if t.y > best.y {
                best = t;
            }
        }
        if (a.abs() - TAU).abs() > 0.5 || list.len() as f64 * FAST_ATAN2_ERROR > 0.5 {
            a = list
                .iter()
                .map(|&k| {
                    let q = next[k];
                    turning(&prims(pieces[k].obstacle), &pieces[k], ends[k].1, &prims(pieces[q].obstacle), ends[q].0, f64::atan2)
                })
                .sum();
        }
        walked.push(Walked { min: s, from, to: order.len(), turning: a, top: best });
        s
    };
    let sky = walk(sky_piece, &mut loop_min, &mut ends, &mut walked, &mut order);
    for &k in seeds {
        walk(k, &mut loop_min, &mut ends, &mut walked, &mut order);
    }
    // Faces (keyed by smallest piece index): a negative loop and the sky bound their own face;
    // a positive loop lies in the face its upward ray meets first (from the top down).
    let first_container = pieces.partition_point(|p| p.obstacle < n_particles);
    let mut face_of = vec![usize::MAX; n];
    let mut positive: Vec<(V2, usize)> = Vec::new();
    let mut turning_of = vec![0.0; n];
    for w in walked.iter() {
        turning_of[w.min] = w.turning;
        if w.turning < 0.0 || w.min == sky {
            face_of[w.min] = w.min;
        } else {
            positive.push((w.top, w.min));
        }
    }
    if !positive.is_empty() {
        // The reference casts a ray only within the pieces' x range, which contains the
        // container pieces' x range.
        let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in first_container..n {
            let (a, b) = x_extent(&prims(pieces[k].obstacle), &pieces[k], (start_point(k), end_point(k)));
            x_lo = x_lo.min(a);
            x_hi = x_hi.max(b);
        }
        positive.sort_by(|a, b| b.0.y.total_cmp(&a.0.y).then(a.1.cmp(&b.1)));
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
                if let Some(&(lo, hi)) = by_obstacle.get(i as usize) {
                    candidates.extend(lo..hi);
                }
            }
            candidates.sort_unstable();
            candidates.extend(first_container..n);
            let mut hit: Option<(f64, usize)> = None;
            for &k in &candidates {
                if loop_min[k] == l {
                    continue;
                }
                let (a, b) = x_extent(&prims(pieces[k].obstacle), &pieces[k], (start_point(k), end_point(k)));
                if !a.is_finite() || !b.is_finite() || origin.x < a || origin.x > b {
                    continue;
                }
                if let Some(y) = ray_hit(&prims(pieces[k].obstacle), pieces[k].s0, pieces[k].s1, origin) {
                    if hit.map_or(true, |(hy, _)| y < hy) {
                        hit = Some((y, k));
                    }
                }
            }
            face_of[l] = match hit {
                Some((_, k)) => {
                    let before = walked.len();
                    let other = walk(k, &mut loop_min, &mut ends, &mut walked, &mut order);
                    if walked.len() > before {
                        let w = &walked[walked.len() - 1];
                        turning_of[w.min] = w.turning;
                        if w.turning >= 0.0 && w.min != sky {
                            // A positive loop the reference would have ordered among the others.
                            return None;
                        }
                        face_of[w.min] = w.min;
                    }
                    face_of[other]
                }
                None => sky,
            };
            if face_of[l] == usize::MAX {
                face_of[l] = sky;
            }
        }
    }
    // Number the walked loops as `link` does: by their smallest piece index.
    walked.sort_by_key(|w| w.min);
    let mut id_of = vec![usize::MAX; n];
    for (id, w) in walked.iter().enumerate() {
        id_of[w.min] = id;
    }
    let mut flat = Vec::with_capacity(order.len());
    let mut start = Vec::with_capacity(walked.len() + 1);
    start.push(0);
    for w in &walked {
        flat.extend_from_slice(&order[w.from..w.to]);
        start.push(flat.len());
    }
    let loop_of: Vec<usize> = loop_min.iter().map(|&m| if m == usize::MAX { usize::MAX } else { id_of[m] }).collect();
    let face: Vec<usize> = walked.iter().map(|w| id_of[face_of[w.min]]).collect();
    let loops = Loops {
        loop_of,
        order: flat,
        start,
        turning: walked.iter().map(|w| turning_of[w.min]).collect(),
        top: walked.iter().map(|w| w.top).collect(),
        ends,
    };
    Some(AirLoops { loops, face, sky: id_of[sky] })
}

/// Turning of the tangent along a piece plus the turn at its end onto the next piece
/// (`atan2(y, x)` given as `atan2(y, x)`).
fn turning(prim: &Prim, piece: &Piece, end: V2, next: &Prim, next_start: V2, atan2: fn(f64, f64) -> f64) -> f64 {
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
    if y < 0.0 { -a } else { a }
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
pub fn faces(pieces: &[Piece], loops: &Loops, prims: &dyn Fn(u32) -> Prim, sky: usize) -> Vec<usize> {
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
                if let Some(y) = ray_hit(&prims(pieces[k].obstacle), pieces[k].s0, pieces[k].s1, origin) {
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
                if y > origin.y && angle_in((y - c.y).atan2(dx), s0, s1) && best.map_or(true, |b| y < b) {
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
