//! Loops: the pieces chained by their vertex keys (no coordinates involved), with each loop's
//! turning and topmost point.

use std::f64::consts::{FRAC_PI_2, TAU};

use rayon::prelude::*;

use super::{piece_point, Loops};
use crate::front::geometry::{angle_in, Key, Prim, V2};
use crate::front::pieces::Piece;

/// The successor of every piece by its end key: `next`, and the pieces whose end key has no
/// unclaimed start (exact degeneracies only).
pub(super) struct Chain {
    pub next: Vec<usize>,
    pub has_pred: Vec<bool>,
    pub unmatched_ends: Vec<usize>,
}

/// Fewest pieces per task of the parallel start-key search.
const CHAIN_MIN_PIECES: usize = 1024;

/// Chains the pieces by their vertex keys (no coordinates involved).
pub(super) fn chain(pieces: &[Piece]) -> Chain {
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
        let mut k = s;
        while loop_of[k] == usize::MAX {
            loop_of[k] = id;
            order.push(k);
            k = next[k];
        }
        let (a, best) = loop_turning(pieces, prims, &next, &ends, &order[start[id]..]);
        start.push(order.len());
        turning_total.push(a);
        top.push(best);
    }
    Loops { loop_of, order, start, turning: turning_total, top, ends }
}

/// Total turning (rad) and topmost point of the loop `list` (pieces in traversal order; `next`
/// and `ends` by piece). Only the sign of the total is used. The fast atan2 errs by <
/// FAST_ATAN2_ERROR per joint; where the total could be misjudged (not within 0.5 rad of
/// +-2 pi, or a loop so long that the bound reaches 0.5 rad) it is recomputed with libm's atan2.
pub(super) fn loop_turning(
    pieces: &[Piece],
    prims: &dyn Fn(u32) -> Prim,
    next: &[usize],
    ends: &[(V2, V2)],
    list: &[usize],
) -> (f64, V2) {
    let libm = |k: usize| {
        let q = next[k];
        let prim = prims(pieces[k].obstacle);
        turning(&prim, &pieces[k], ends[k].1, &prims(pieces[q].obstacle), ends[q].0, f64::atan2)
    };
    let mut a = 0.0;
    let mut best = V2::new(0.0, f64::NEG_INFINITY);
    for &k in list {
        let (prim, q) = (prims(pieces[k].obstacle), next[k]);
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
    }
    if (a.abs() - TAU).abs() > 0.5 || list.len() as f64 * FAST_ATAN2_ERROR > 0.5 {
        a = list.iter().map(|&k| libm(k)).sum();
    }
    (a, best)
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
