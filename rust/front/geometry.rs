//! Probe-centre space: the grown obstacles and the parts of their boundaries each other obstacle
//! covers (closed-form circle/line formulas).
//!
//! A probe disk of radius r may sit at a centre c iff c lies outside every grown obstacle:
//! particles grown to R_i + r, the side faces moved inward by r (quadrants below the rim), the
//! bottom moved up by r, the rim corners grown to disks of radius r. Three artificial half-planes
//! (x <= 0, x >= W above the rim, y >= y_top) close the domain so that every boundary is a loop.

use nalgebra::Vector2;
use std::f64::consts::TAU;

pub type V2 = Vector2<f64>;

/// Vertex key (a, b): walking obstacle a's boundary (obstacle on the left) we enter b here;
/// equally, walking b's boundary we leave a here. Unique per ordered pair because every
/// obstacle region is convex and every pair relation is decided once.
pub type Key = (u32, u32);

/// Container obstacles, numbered after the particles (id = n_particles + offset).
pub const LEFT_RIM: u32 = 0;
pub const RIGHT_RIM: u32 = 1;
pub const LEFT_FACE: u32 = 2;
pub const RIGHT_FACE: u32 = 3;
pub const BOTTOM: u32 = 4;
pub const SKY_LEFT: u32 = 5;
pub const SKY_RIGHT: u32 = 6;
pub const SKY_TOP: u32 = 7;
/// Edges of the face quadrants along y = H: always inside a rim disk, never linked.
pub const LEFT_FACE_TOP_EDGE: u32 = 8;
pub const RIGHT_FACE_TOP_EDGE: u32 = 9;

/// The boundary curve of an obstacle, traversed with the obstacle on the left.
#[derive(Debug, Clone, Copy)]
pub enum Prim {
    /// Counter-clockwise circle, parameter = angle.
    Circle { c: V2, rho: f64 },
    /// Line p + t d (d unit), parameter t in [t0, t1].
    Line { p: V2, d: V2, t0: f64, t1: f64 },
}

impl Prim {
    pub fn point(&self, s: f64) -> V2 {
        match *self {
            Prim::Circle { c, rho } => c + rho * V2::new(s.cos(), s.sin()),
            Prim::Line { p, d, .. } => p + s * d,
        }
    }
}

/// A half-plane n . x <= b; `edge` is the obstacle id used in vertex keys on its boundary line.
#[derive(Debug, Clone, Copy)]
pub struct Half {
    pub n: V2,
    pub b: f64,
    pub edge: u32,
}

/// The (closed, convex) region of an obstacle.
#[derive(Debug, Clone, Copy)]
pub enum Region {
    Disk { c: V2, rho: f64 },
    Halves { h: [Half; 2], count: usize },
}

/// One covered parameter interval on a primitive, with the keys of its two ends.
#[derive(Debug, Clone, Copy)]
pub struct Cover {
    pub start: f64,
    pub end: f64,
    pub entry: Key,
    pub exit: Key,
}

/// The container: rim disks, faces, bottom and the artificial sky walls, for probe radius r.
pub fn container(n: u32, width: f64, height: f64, r: f64, y_top: f64) -> Vec<(Prim, Region)> {
    let inf = f64::INFINITY;
    let id = |k: u32| n + k;
    let rim_l = V2::new(0.0, height);
    let rim_r = V2::new(width, height);
    vec![
        (Prim::Circle { c: rim_l, rho: r }, Region::Disk { c: rim_l, rho: r }),
        (Prim::Circle { c: rim_r, rho: r }, Region::Disk { c: rim_r, rho: r }),
        // Left face x <= r below the rim: boundary walked upward, t = y, ends at the rim.
        (
            Prim::Line { p: V2::new(r, 0.0), d: V2::new(0.0, 1.0), t0: -inf, t1: height },
            Region::Halves {
                h: [
                    Half { n: V2::new(1.0, 0.0), b: r, edge: id(LEFT_FACE) },
                    Half { n: V2::new(0.0, 1.0), b: height, edge: id(LEFT_FACE_TOP_EDGE) },
                ],
                count: 2,
            },
        ),
        // Right face x >= W - r below the rim: walked downward, t = -y, starts at the rim.
        (
            Prim::Line { p: V2::new(width - r, 0.0), d: V2::new(0.0, -1.0), t0: -height, t1: inf },
            Region::Halves {
                h: [
                    Half { n: V2::new(-1.0, 0.0), b: -(width - r), edge: id(RIGHT_FACE) },
                    Half { n: V2::new(0.0, 1.0), b: height, edge: id(RIGHT_FACE_TOP_EDGE) },
                ],
                count: 2,
            },
        ),
        // Bottom y <= r: walked toward -x, t = -x.
        (
            Prim::Line { p: V2::new(0.0, r), d: V2::new(-1.0, 0.0), t0: -inf, t1: inf },
            half(V2::new(0.0, 1.0), r, id(BOTTOM)),
        ),
        (
            Prim::Line { p: V2::new(0.0, 0.0), d: V2::new(0.0, 1.0), t0: -inf, t1: inf },
            half(V2::new(1.0, 0.0), 0.0, id(SKY_LEFT)),
        ),
        (
            Prim::Line { p: V2::new(width, 0.0), d: V2::new(0.0, -1.0), t0: -inf, t1: inf },
            half(V2::new(-1.0, 0.0), -width, id(SKY_RIGHT)),
        ),
        (
            Prim::Line { p: V2::new(0.0, y_top), d: V2::new(1.0, 0.0), t0: -inf, t1: inf },
            half(V2::new(0.0, -1.0), -y_top, id(SKY_TOP)),
        ),
    ]
}

/// Whether a circle (c, rho) can touch container obstacle `k` at all (cheap bounding test;
/// false means the exact tests would find nothing in either direction).
pub fn may_touch_container(
    k: u32,
    c: V2,
    rho: f64,
    width: f64,
    height: f64,
    r: f64,
    y_top: f64,
) -> bool {
    match k {
        LEFT_RIM => (c - V2::new(0.0, height)).norm_squared() <= (rho + r) * (rho + r),
        RIGHT_RIM => (c - V2::new(width, height)).norm_squared() <= (rho + r) * (rho + r),
        LEFT_FACE => c.x - rho <= r,
        RIGHT_FACE => c.x + rho >= width - r,
        BOTTOM => c.y - rho <= r,
        SKY_LEFT => c.x - rho <= 0.0,
        SKY_RIGHT => c.x + rho >= width,
        _ => c.y + rho >= y_top,
    }
}

fn half(n: V2, b: f64, edge: u32) -> Region {
    let h = Half { n, b, edge };
    Region::Halves { h: [h, h], count: 1 }
}

/// Relation of two grown circles, decided once per pair and used for both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PairRelation {
    /// Apart (d^2 > (rho_i + rho_j)^2): the throat is open.
    Disjoint,
    /// Crossing or tangent (tangency counts as closed: air needs gap > 2r).
    Crossing {
        theta_ij: f64,
        alpha_i: f64,
        alpha_j: f64,
    },
    /// Circle i lies inside disk j (coincident equal circles: the higher index is inside).
    IInsideJ,
    JInsideI,
}

pub fn pair_relation(
    ci: V2,
    rho_i: f64,
    ci_id: u32,
    cj: V2,
    rho_j: f64,
    cj_id: u32,
) -> PairRelation {
    pair_relation_for(ci, rho_i, ci_id, cj, rho_j, cj_id, [true, true])
}

/// `pair_relation` where only the half-angles flagged in `need` (alpha_i, alpha_j) are wanted:
/// those are the same bits, the others are left at 0 (a culled circle needs no cover).
#[inline(always)]
pub fn pair_relation_for(
    ci: V2,
    rho_i: f64,
    ci_id: u32,
    cj: V2,
    rho_j: f64,
    cj_id: u32,
    need: [bool; 2],
) -> PairRelation {
    let dv = cj - ci;
    let reach = rho_i + rho_j;
    let d2 = dv.norm_squared();
    if d2 > reach * reach {
        return PairRelation::Disjoint;
    }
    let d = d2.sqrt();
    if d <= (rho_i - rho_j).abs() {
        return if rho_i < rho_j || (rho_i == rho_j && ci_id > cj_id) {
            PairRelation::IInsideJ
        } else {
            PairRelation::JInsideI
        };
    }
    let cos_i = ((rho_i * rho_i + d * d - rho_j * rho_j) / (2.0 * rho_i * d)).clamp(-1.0, 1.0);
    let cos_j = ((rho_j * rho_j + d * d - rho_i * rho_i) / (2.0 * rho_j * d)).clamp(-1.0, 1.0);
    let theta_ij = dv.y.atan2(dv.x);
    let alpha_i = if need[0] { cos_i.acos() } else { 0.0 };
    let alpha_j = if need[1] { cos_j.acos() } else { 0.0 };
    PairRelation::Crossing { theta_ij, alpha_i, alpha_j }
}

/// Normalises an angle to [0, 2 pi) (one add or subtract for the usual range; fmod otherwise).
#[inline]
pub fn wrap(a: f64) -> f64 {
    let mut w = a;
    if w < 0.0 {
        w += TAU;
        if w < 0.0 {
            w = w.rem_euclid(TAU);
        }
    } else if w >= TAU {
        w -= TAU;
        if w >= TAU {
            w = w.rem_euclid(TAU);
        }
    }
    if w >= TAU {
        0.0
    } else {
        w
    }
}

/// Whether angle `a` lies in the counter-clockwise span [s0, s1] (s1 - s0 <= 2 pi).
pub fn angle_in(a: f64, s0: f64, s1: f64) -> bool {
    wrap(a - s0) <= s1 - s0
}

/// Angular interval on circle (c, rho) covered by the half-plane h; None if untouched,
/// Some(None) if the whole circle is covered.
fn circle_half(c: V2, rho: f64, h: &Half) -> Option<Option<(f64, f64)>> {
    let k = (h.b - h.n.dot(&c)) / rho;
    if k >= 1.0 {
        return Some(None);
    }
    if k < -1.0 {
        return None;
    }
    let a = k.acos();
    let phi = h.n.y.atan2(h.n.x);
    Some(Some((phi + a, TAU - 2.0 * a)))
}

/// Covered intervals of circle primitive `self_id` by region `other` (id `other_id`).
pub fn cover_circle(
    c: V2,
    rho: f64,
    self_id: u32,
    other: &Region,
    other_id: u32,
    out: &mut Vec<Cover>,
) {
    match *other {
        Region::Disk { c: cj, rho: rj } => match pair_relation(c, rho, self_id, cj, rj, other_id) {
            PairRelation::Disjoint | PairRelation::JInsideI => {}
            PairRelation::IInsideJ => out.push(full_cover(other_id, self_id)),
            PairRelation::Crossing { theta_ij, alpha_i, .. } => out.push(Cover {
                start: theta_ij - alpha_i,
                end: theta_ij + alpha_i,
                entry: (self_id, other_id),
                exit: (other_id, self_id),
            }),
        },
        Region::Halves { h, count } => {
            // Intersection of the half-plane arcs (up to two pieces on a circle).
            let mut pieces: Vec<Cover> = vec![full_cover(h[0].edge, self_id)];
            for hk in h.iter().take(count) {
                let arc = match circle_half(c, rho, hk) {
                    None => return,
                    Some(None) => continue,
                    Some(Some((s, len))) => Cover {
                        start: s,
                        end: s + len,
                        entry: (self_id, hk.edge),
                        exit: (hk.edge, self_id),
                    },
                };
                let mut next = Vec::new();
                for p in &pieces {
                    intersect_arcs(p, &arc, &mut next);
                }
                pieces = next;
            }
            for p in pieces {
                out.push(p);
            }
        }
    }
}

fn full_cover(by: u32, on: u32) -> Cover {
    Cover { start: 0.0, end: TAU, entry: (on, by), exit: (by, on) }
}

fn is_full(a: &Cover) -> bool {
    a.end - a.start >= TAU
}

/// Intersection of two angular intervals; the later start and the earlier end give the keys.
fn intersect_arcs(a: &Cover, b: &Cover, out: &mut Vec<Cover>) {
    if is_full(a) {
        out.push(*b);
        return;
    }
    if is_full(b) {
        out.push(*a);
        return;
    }
    let a0 = wrap(a.start);
    let a1 = a0 + (a.end - a.start);
    let b0 = wrap(b.start);
    let lb = b.end - b.start;
    for shift in [-TAU, 0.0, TAU] {
        let (s0, s1) = (b0 + shift, b0 + shift + lb);
        let start = a0.max(s0);
        let end = a1.min(s1);
        if end >= start {
            let entry = if a0 >= s0 { a.entry } else { b.entry };
            let exit = if a1 <= s1 { a.exit } else { b.exit };
            out.push(Cover { start, end, entry, exit });
        }
    }
}

/// Covered parameter interval of line primitive (p, d) by region `other`.
pub fn cover_line(p: V2, d: V2, self_id: u32, other: &Region, other_id: u32, out: &mut Vec<Cover>) {
    let inf = f64::INFINITY;
    match *other {
        Region::Disk { c, rho } => {
            let w = p - c;
            let beta = d.dot(&w);
            let disc = beta * beta - (w.norm_squared() - rho * rho);
            if disc < 0.0 {
                return;
            }
            let s = disc.sqrt();
            out.push(Cover {
                start: -beta - s,
                end: -beta + s,
                entry: (self_id, other_id),
                exit: (other_id, self_id),
            });
        }
        Region::Halves { h, count } => {
            let mut cov = Cover {
                start: -inf,
                end: inf,
                entry: (self_id, other_id),
                exit: (other_id, self_id),
            };
            for hk in h.iter().take(count) {
                let nd = hk.n.dot(&d);
                let np = hk.n.dot(&p);
                if nd == 0.0 {
                    if np > hk.b {
                        return;
                    }
                    continue;
                }
                let t = (hk.b - np) / nd;
                if nd > 0.0 {
                    if t < cov.end {
                        cov.end = t;
                        cov.exit = (hk.edge, self_id);
                    }
                } else if t > cov.start {
                    cov.start = t;
                    cov.entry = (self_id, hk.edge);
                }
            }
            if cov.end >= cov.start {
                out.push(cov);
            }
        }
    }
}
