//! Stage 3, classification: which faces hold air (the sky face, and every face that held air
//! before: drainage only, marked by `drainage`), the air boundary's dry arcs, dry face segments
//! and vertices, and the islands (clusters in air with no contact to the mold) with the water they hold (pockets).

use std::f64::consts::TAU;

use super::arrangement::Arrangement;
use super::covers::Obstacles;
use super::drainage::Drainage;
use super::fasthash::FastSet;
use super::geometry::{self, V2};
use super::measures::{clipped_omega, Tally};
use super::{DryArc, DrySegment, Pocket, Solid};
use crate::spatial::UnionFind;

/// Air faces: the sky face and every face that held air before (drainage only), by face.
pub(super) fn air_faces(arr: &Arrangement) -> Vec<bool> {
    let mut air_face = vec![false; arr.loops.count()];
    air_face[arr.sky] = true;
    for &k in &arr.marked {
        air_face[arr.face[arr.loops.loop_of[k]]] = true;
    }
    air_face
}

/// A vertex of the air boundary: where a meniscus sits, between obstacles `from` and `to`.
pub(super) struct Vertex {
    pub pos: V2,
    pub from: u32,
    pub to: u32,
    pub solids: (Solid, Solid),
    pub loop_id: usize,
}

/// The air boundary's parts on the solids.
pub(super) struct Boundary {
    pub dry_arcs: Vec<DryArc>,
    pub dry_segments: Vec<DrySegment>,
    pub vertices: Vec<Vertex>,
    /// Air touches the mold bottom.
    pub reached_bottom: bool,
}

/// The solid an obstacle id stands for (None for the sky boundaries).
pub(super) fn solid_of(id: u32, n32: u32) -> Option<Solid> {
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
}

/// Dry arcs, dry face segments and the air vertices, piece by piece of the air loops; their
/// area terms go to `tally` (in piece order).
pub(super) fn boundary(
    obstacles: &Obstacles,
    arr: &Arrangement,
    air_face: &[bool],
    tally: &mut Tally,
) -> Boundary {
    let (input, n32) = (obstacles.input, obstacles.n32);
    let (w, h) = (input.width, input.height);
    let loops = &arr.loops;
    let in_air = |k: usize| loops.loop_of[k] != usize::MAX && air_face[arr.face[loops.loop_of[k]]];
    let mut dry_arcs = Vec::new();
    let mut dry_segments = Vec::new();
    let mut vertices: Vec<Vertex> = Vec::new();
    let mut reached_bottom = false;
    for (k, p) in arr.pieces.iter().enumerate() {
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
            tally.add(l, -clipped_omega(input.positions[i], input.radii[i], p.s0, p.s1, h));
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
                    tally.add(l, h * (x1 - x0));
                }
                _ => {}
            }
        }
        let (a, b) = p.end;
        if p.whole {
            continue;
        }
        if let (Some(sa), Some(sb)) = (solid_of(a, n32), solid_of(b, n32)) {
            let join = (sa == Solid::LeftFace && sb == Solid::LeftRim)
                || (sa == Solid::RightRim && sb == Solid::RightFace);
            if !join {
                let pos = loops.ends[k].1;
                vertices.push(Vertex { pos, from: a, to: b, solids: (sa, sb), loop_id: l });
            }
        }
    }
    Boundary { dry_arcs, dry_segments, vertices, reached_bottom }
}

/// Islands (clusters in air with no contact to the mold, sorted) and the water they hold
/// (pockets, sorted by particles): the water of an island is what its outer air loop
/// encloses less its particles' area (`solid_parts`, by particle).
pub(super) fn islands(
    obstacles: &Obstacles,
    arr: &Arrangement,
    air_face: &[bool],
    drainage: &Drainage,
    uf: &mut UnionFind,
    tally: &Tally,
    solid_parts: &[f64],
) -> (Vec<Vec<usize>>, Vec<Pocket>) {
    let (n, n32, r_max) = (obstacles.input.positions.len(), obstacles.n32, obstacles.r_max);
    let loops = &arr.loops;
    // Cluster members (ascending index) by root, built on the first island only.
    let mut members: Option<(Vec<usize>, Vec<usize>)> = None;
    let mut islands = Vec::new();
    let mut pockets = Vec::new();
    let mut seen = FastSet::default();
    for l in 0..loops.count() {
        if l == arr.sky || loops.turning[l] < 0.0 || !air_face[arr.face[l]] {
            continue;
        }
        let Some(first) =
            loops.members(l).iter().map(|&k| arr.pieces[k].obstacle).find(|&o| o < n32)
        else {
            continue;
        };
        let root = uf.find(first as usize);
        if drainage.cluster_touches[root] || !seen.insert(root) {
            continue;
        }
        let (start, list_all) = members.get_or_insert_with(|| cluster_members(uf, n));
        let list = list_all[start[root]..start[root + 1]].to_vec();
        let water = -tally.loop_part(l) - list.iter().map(|&i| solid_parts[i]).sum::<f64>();
        if list.len() > 1 && water > 1e-9 * r_max * r_max {
            pockets.push(Pocket { particles: list.clone(), water_area: water });
        }
        islands.push(list);
    }
    islands.sort();
    pockets.sort_by(|a, b| a.particles.cmp(&b.particles));
    (islands, pockets)
}

/// The members of every cluster, ascending, grouped by root: (offsets by root, members).
fn cluster_members(uf: &mut UnionFind, n: usize) -> (Vec<usize>, Vec<usize>) {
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
}
