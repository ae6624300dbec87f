//! The air-only walk: the loops that can bound air, walked through pieces computed on demand,
//! with the same numbers, members, turning and faces as the full construction gives them.

use std::f64::consts::TAU;

use super::faces::{ray_hit, x_extent};
use super::link::loop_turning;
use super::{piece_point, Loops};
use crate::front::fasthash::FastMap;
use crate::front::geometry::{self, Key, Prim, V2};
use crate::front::pieces::Piece;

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

/// Per piece of `src` (grown as pieces are computed): successor, predecessor by key (NONE:
/// none, the start is computed from its parameter), the loop's smallest piece, end points.
struct State {
    next: Vec<usize>,
    pred: Vec<usize>,
    loop_min: Vec<usize>,
    ends: Vec<(V2, V2)>,
}

const UNKNOWN: usize = usize::MAX;
const NONE: usize = usize::MAX - 1;

/// A walked loop: its smallest piece, its members `order[from..to]`, turning and top.
struct Walked {
    min: usize,
    from: usize,
    to: usize,
    turning: f64,
    top: V2,
}

/// The walk's workspace over `src`.
struct AirWalk<'s, 'p, F> {
    src: &'s mut OnDemand<F>,
    prims: &'p dyn Fn(u32) -> Prim,
    n_particles: u32,
    st: State,
    walked: Vec<Walked>,
    order: Vec<usize>,
    members: Vec<usize>,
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
    let mut w = AirWalk {
        src,
        prims,
        n_particles,
        st: State { next: Vec::new(), pred: Vec::new(), loop_min: Vec::new(), ends: Vec::new() },
        walked: Vec::new(),
        order: Vec::new(),
        members: Vec::new(),
    };
    let sky = w.walk(sky_piece)?;
    for &k in seeds {
        w.walk(k)?;
    }
    let faces = w.faces(sky, near_column)?;
    if w.src.degenerate {
        return None;
    }
    Some(w.finish(sky, faces))
}

/// Faces and turning of the walked loops, keyed by smallest piece.
struct FaceMap {
    face_of: FastMap<usize, usize>,
    turning_of: FastMap<usize, f64>,
}

impl<F: FnMut(u32, &mut Vec<Piece>)> AirWalk<'_, '_, F> {
    fn grow(&mut self, n: usize) {
        let st = &mut self.st;
        if st.next.len() < n {
            st.next.resize(n, UNKNOWN);
            st.pred.resize(n, UNKNOWN);
            st.loop_min.resize(n, UNKNOWN);
            st.ends.resize(n, (V2::zeros(), V2::zeros()));
        }
    }

    fn grow_to_pieces(&mut self) {
        self.grow(self.src.pieces().len());
    }

    fn point(&self, p: &Piece, s: f64) -> V2 {
        piece_point(self.prims, p, s)
    }

    /// The piece whose end key is `key` (on obstacle key.0), if any.
    fn ending_with(&mut self, key: Key) -> Option<usize> {
        let range = self.src.of(key.0);
        let pieces = self.src.pieces();
        range.into_iter().find(|&q| !pieces[q].whole && pieces[q].end == key)
    }

    /// Successor of piece k by its end key (or the rim join); None where the full construction
    /// would need its coordinate fallback.
    fn successor(&mut self, k: usize) -> Option<usize> {
        if self.st.next[k] != UNKNOWN {
            return Some(self.st.next[k]);
        }
        let p = self.src.pieces()[k];
        if p.whole {
            self.st.next[k] = k;
            return Some(k);
        }
        let (key, by_key) = match rim_join(p.end, self.n_particles) {
            Some(key) => (key, false),
            None => (p.end, true),
        };
        let range = self.src.of(key.1);
        self.grow_to_pieces();
        let pieces = self.src.pieces();
        let q = range.into_iter().find(|&q| !pieces[q].whole && pieces[q].start == key)?;
        if !by_key && self.ending_with(key).is_some() {
            return None;
        }
        self.grow_to_pieces();
        self.st.next[k] = q;
        self.st.pred[q] = if by_key { k } else { NONE };
        Some(q)
    }

    /// Start point of piece k: where its predecessor by key ends, else from its parameter.
    fn start_point(&mut self, k: usize) -> V2 {
        let p = self.src.pieces()[k];
        if p.whole {
            return self.point(&p, p.s0);
        }
        if self.st.pred[k] == UNKNOWN {
            self.st.pred[k] = self.ending_with(p.start).unwrap_or(NONE);
            self.grow_to_pieces();
        }
        match self.st.pred[k] {
            NONE => self.point(&p, p.s0),
            q => {
                let pq = self.src.pieces()[q];
                self.point(&pq, pq.s1)
            }
        }
    }

    /// Walks the loop through piece k0 (once): its smallest piece, or None where the full
    /// construction would decide differently.
    fn walk(&mut self, k0: usize) -> Option<usize> {
        self.grow_to_pieces();
        if self.st.loop_min[k0] != UNKNOWN {
            return Some(self.st.loop_min[k0]);
        }
        self.members.clear();
        let mut k = k0;
        loop {
            if self.members.len() > self.src.pieces().len() {
                return None;
            }
            self.members.push(k);
            k = self.successor(k)?;
            if k == k0 {
                break;
            }
        }
        let src = &*self.src;
        let s = self.members.iter().copied().min_by_key(|&m| src.canonical(m)).unwrap_or(k0);
        for &m in self.members.iter() {
            if self.st.loop_min[m] != UNKNOWN {
                return None;
            }
            self.st.loop_min[m] = s;
        }
        let from = self.order.len();
        let ps = self.src.pieces()[s];
        if ps.whole {
            if let Prim::Circle { c, rho } = (self.prims)(ps.obstacle) {
                self.st.ends[s] = (self.point(&ps, ps.s0), self.point(&ps, ps.s1));
                self.order.push(s);
                let top = c + V2::new(0.0, rho);
                self.walked.push(Walked { min: s, from, to: self.order.len(), turning: TAU, top });
                return Some(s);
            }
        }
        let mut k = s;
        loop {
            self.order.push(k);
            let p = self.src.pieces()[k];
            self.st.ends[k].1 = self.point(&p, p.s1);
            k = self.st.next[k];
            if k == s {
                break;
            }
        }
        for i in from..self.order.len() {
            let m = self.order[i];
            let p = self.src.pieces()[m];
            self.st.ends[m].0 = if self.st.pred[m] == NONE {
                self.point(&p, p.s0)
            } else {
                self.st.ends[self.st.pred[m]].1
            };
        }
        let list = &self.order[from..];
        let (a, best) =
            loop_turning(self.src.pieces(), self.prims, &self.st.next, &self.st.ends, list);
        let to = self.order.len();
        self.walked.push(Walked { min: s, from, to, turning: a, top: best });
        Some(s)
    }

    /// The x range of a piece (its start point found as the walk finds it).
    fn x_range(&mut self, k: usize) -> (f64, f64) {
        let s = self.start_point(k);
        let p = self.src.pieces()[k];
        x_extent(&(self.prims)(p.obstacle), &p, (s, self.point(&p, p.s1)))
    }

    /// Faces (keyed by smallest piece index): a negative loop and the sky bound their own
    /// face; a positive loop lies in the face its upward ray meets first (from the top down).
    fn faces(
        &mut self,
        sky: usize,
        near_column: &mut dyn FnMut(f64, &mut Vec<u32>),
    ) -> Option<FaceMap> {
        let n_obstacles = self.src.range.len() as u32;
        let container: Vec<usize> =
            (self.n_particles..n_obstacles).flat_map(|o| self.src.of(o)).collect();
        let mut face_of: FastMap<usize, usize> = FastMap::default();
        let mut turning_of: FastMap<usize, f64> = FastMap::default();
        let mut positive: Vec<(V2, usize)> = Vec::new();
        for w in self.walked.iter() {
            turning_of.insert(w.min, w.turning);
            if w.turning < 0.0 || w.min == sky {
                face_of.insert(w.min, w.min);
            } else {
                positive.push((w.top, w.min));
            }
        }
        if positive.is_empty() {
            return Some(FaceMap { face_of, turning_of });
        }
        // The reference casts a ray only within the pieces' x range, which contains the
        // container pieces' x range.
        let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &k in &container {
            self.grow_to_pieces();
            let (a, b) = self.x_range(k);
            x_lo = x_lo.min(a);
            x_hi = x_hi.max(b);
        }
        let src = &*self.src;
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
                let range = self.src.of(i);
                candidates.extend(range);
            }
            candidates.extend_from_slice(&container);
            self.grow_to_pieces();
            let mut hit: Option<(f64, usize)> = None;
            for &k in &candidates {
                if self.st.loop_min[k] == l {
                    continue;
                }
                let (a, b) = self.x_range(k);
                if !a.is_finite() || !b.is_finite() || origin.x < a || origin.x > b {
                    continue;
                }
                let p = self.src.pieces()[k];
                if let Some(y) = ray_hit(&(self.prims)(p.obstacle), p.s0, p.s1, origin) {
                    if hit.map_or(true, |(hy, _)| y < hy) {
                        hit = Some((y, k));
                    }
                }
            }
            let face = match hit {
                Some((_, k)) => {
                    let before = self.walked.len();
                    let other = self.walk(k)?;
                    if self.walked.len() > before {
                        let w = &self.walked[self.walked.len() - 1];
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
        Some(FaceMap { face_of, turning_of })
    }

    /// The pieces of the obstacles computed, in the full construction's order; the walked loops
    /// numbered as `link` does: by their smallest piece index.
    fn finish(mut self, sky: usize, faces: FaceMap) -> AirLoops {
        let FaceMap { face_of, turning_of } = faces;
        let src = &*self.src;
        let n_obstacles = src.range.len() as u32;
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
        let mut walked = std::mem::take(&mut self.walked);
        walked.sort_by_key(|w| remap[w.min]);
        let mut id_of: FastMap<usize, usize> = FastMap::default();
        for (id, w) in walked.iter().enumerate() {
            id_of.insert(w.min, id);
        }
        let mut flat = Vec::with_capacity(self.order.len());
        let mut start = Vec::with_capacity(walked.len() + 1);
        start.push(0);
        for w in &walked {
            flat.extend(self.order[w.from..w.to].iter().map(|&k| remap[k]));
            start.push(flat.len());
        }
        let mut loop_of = vec![usize::MAX; total];
        let mut ends = vec![(V2::zeros(), V2::zeros()); total];
        self.grow(total);
        for k in 0..total {
            if self.st.loop_min[k] != UNKNOWN {
                loop_of[remap[k]] = id_of[&self.st.loop_min[k]];
                ends[remap[k]] = self.st.ends[k];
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
        AirLoops { pieces, remap, loops, face, sky: id_of[&sky] }
    }
}
