//! Drainage, before the arrangement: what the previous evaluation left (its marks: air stays
//! where it was) and which clusters are free of the mold. The arrangement seeds its air walk
//! from it; classification reads it for the islands.

use super::fasthash::FastMap;
use super::geometry::angle_in;
use super::pieces::Piece;
use super::{Front, FrontInput};
use crate::spatial::UnionFind;

/// What the previous evaluation left: its drainage marks by particle (their faces stay air),
/// and which clusters are free (no contact with the mold: their outer loops are the only
/// positive loops).
pub(super) struct Drainage {
    marks: FastMap<usize, Vec<f64>>,
    /// By cluster root: the cluster touches the mold.
    pub cluster_touches: Vec<bool>,
    /// By particle: its cluster does not touch the mold.
    pub free: Vec<bool>,
}

impl Drainage {
    pub fn new(
        input: &FrontInput,
        previous: Option<&Front>,
        uf: &mut UnionFind,
        touches_mold: &[bool],
    ) -> Self {
        let n = input.positions.len();
        let mut marks: FastMap<usize, Vec<f64>> = FastMap::default();
        if let Some(prev) = previous {
            for &(i, a) in &prev.dry_marks {
                if i < n {
                    marks.entry(i).or_default().push(a);
                }
            }
        }
        let mut cluster_touches = vec![false; n];
        for i in 0..n {
            if touches_mold[i] {
                let root = uf.find(i);
                cluster_touches[root] = true;
            }
        }
        let free: Vec<bool> = (0..n).map(|i| !cluster_touches[uf.find(i)]).collect();
        Drainage { marks, cluster_touches, free }
    }

    /// Whether piece `p` (of a particle, ids below `n32`) holds a mark.
    pub fn holds_mark(&self, p: &Piece, n32: u32) -> bool {
        p.obstacle < n32
            && self
                .marks
                .get(&(p.obstacle as usize))
                .is_some_and(|list| list.iter().any(|&a| angle_in(a, p.s0, p.s1)))
    }

    /// The particles with marks, ascending.
    pub fn marked_particles(&self) -> Vec<usize> {
        let mut list: Vec<usize> = self.marks.keys().copied().collect();
        list.sort_unstable();
        list
    }
}
