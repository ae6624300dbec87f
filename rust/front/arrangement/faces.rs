//! The free face of every loop: a positive loop (the outer boundary of an obstacle cluster) lies
//! in the face its upward ray meets first.

use super::Loops;
use crate::front::geometry::{angle_in, Prim, V2};
use crate::front::pieces::Piece;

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

pub(super) fn x_extent(prim: &Prim, piece: &Piece, (a, b): (V2, V2)) -> (f64, f64) {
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
pub(super) fn ray_hit(prim: &Prim, s0: f64, s1: f64, origin: V2) -> Option<f64> {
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
