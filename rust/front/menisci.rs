//! Stage 4, menisci: a probe arc of radius r at every air vertex, between the tangent points
//! on its two solids, trimmed where other probe disks overlap it (the crossing menisci of a
//! ruptured bridge count once); and the air boundary in order, for drawing.

use std::f64::consts::TAU;

use super::arrangement::Arrangement;
use super::classify::Vertex;
use super::covers::Obstacles;
use super::fasthash::{FastMap, FastSet};
use super::geometry::{self, Key, V2};
use super::measures::{clipped_omega, Tally};
use super::{Meniscus, Solid};
use crate::spatial::CellGrid;

/// Unit direction from `v` towards obstacle `id` (a particle's centre, a rim corner, or the
/// outward normal of a face).
fn dir_to(obstacles: &Obstacles, id: u32, v: V2) -> V2 {
    let (input, n32) = (obstacles.input, obstacles.n32);
    let (w, h) = (input.width, input.height);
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
}

/// The menisci at `vertices` (their area terms to `tally`, in vertex order) and the ordered
/// solid pairs of the air vertices.
pub(super) fn menisci(
    obstacles: &Obstacles,
    vertices: &[Vertex],
    tally: &mut Tally,
) -> (Vec<Meniscus>, FastSet<(Solid, Solid)>) {
    let (r, h) = (obstacles.r, obstacles.input.height);
    let mut menisci = Vec::new();
    let positions: Vec<V2> = vertices.iter().map(|v| v.pos).collect();
    // Cells of at least 2 r: every probe disk that meets another is in the 3 x 3 cells
    // around it (the trimmed arcs do not depend on the order the overlaps are found in).
    let vgrid = CellGrid::new(&positions, 2.0 * r);
    let key_index: FastMap<Key, usize> =
        vertices.iter().enumerate().map(|(k, v)| ((v.from, v.to), k)).collect();
    let mut air_keys = FastSet::default();
    let mut cut: Vec<(f64, f64)> = Vec::new();
    for (k, v) in vertices.iter().enumerate() {
        air_keys.insert(v.solids);
        let dt = dir_to(obstacles, v.to, v.pos);
        let df = dir_to(obstacles, v.from, v.pos);
        let a0 = dt.y.atan2(dt.x);
        let sweep = (df.y.atan2(df.x) - a0).rem_euclid(TAU);
        let twin = key_index.get(&(v.to, v.from)).copied();
        cut.clear();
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
            tally.add(v.loop_id, clipped_omega(v.pos, r, s, e, h));
            menisci.push(Meniscus {
                centre: v.pos,
                radius: r,
                start_angle: s,
                end_angle: e,
                solids: [v.solids.0, v.solids.1],
            });
        }
    }
    (menisci, air_keys)
}

/// The air boundary in order, loop by loop of the air faces (for drawing): dry arcs, face
/// pieces and the (untrimmed) menisci between them.
pub(super) fn air_paths(
    obstacles: &Obstacles,
    arr: &Arrangement,
    air_face: &[bool],
) -> Vec<Vec<PathPiece>> {
    let (input, r, n32) = (obstacles.input, obstacles.r, obstacles.n32);
    let (w, h) = (input.width, input.height);
    let mut air_paths = Vec::new();
    for l in 0..arr.loops.count() {
        if !air_face[arr.face[l]] {
            continue;
        }
        let list = arr.loops.members(l);
        let mut path = Vec::with_capacity(2 * list.len());
        for &k in list {
            let p = &arr.pieces[k];
            let prim = obstacles.prim(p.obstacle);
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
                let (from, to) = match p.obstacle - n32 {
                    geometry::LEFT_RIM => (V2::new(0.0, h), V2::new(0.0, h)),
                    geometry::RIGHT_RIM => (V2::new(w, h), V2::new(w, h)),
                    geometry::LEFT_FACE => (V2::new(0.0, a.y), V2::new(0.0, b.y)),
                    geometry::RIGHT_FACE => (V2::new(w, a.y), V2::new(w, b.y)),
                    geometry::BOTTOM => (V2::new(a.x, 0.0), V2::new(b.x, 0.0)),
                    _ => (a, b),
                };
                path.push(PathPiece::Line { from, to });
            }
            if !p.whole {
                let vpos = prim.point(p.s1);
                let (a, b) = p.end;
                let df = dir_to(obstacles, a, vpos);
                let dt = dir_to(obstacles, b, vpos);
                let from = df.y.atan2(df.x);
                let sweep = (from - dt.y.atan2(dt.x)).rem_euclid(TAU);
                path.push(PathPiece::Arc { centre: vpos, radius: r, from, to: from - sweep });
            }
        }
        air_paths.push(path);
    }
    air_paths
}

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
pub(super) enum PathPiece {
    Line { from: V2, to: V2 },
    Arc { centre: V2, radius: f64, from: f64, to: f64 },
}

/// The parts of [a, b] outside the (open) angular intervals `cut`.
pub(super) fn subtract_arcs(a: f64, b: f64, cut: &mut [(f64, f64)]) -> Vec<(f64, f64)> {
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
