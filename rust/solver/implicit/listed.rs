//! The truss's neighbour list lent to the water front as its near pairs (`front::NearPairs`):
//! where the front's grown disks reach less far than the list's guaranteed gap, the front takes
//! its touching pairs from the list instead of its own cell scan; the same pairs, so the same
//! front, bit for bit.

use nalgebra::Vector2;

use crate::front::NearPairs;
use crate::neighbors::NeighborList;
use crate::particles::max_displacement;

type V2 = Vector2<f64>;

/// A neighbour list of the truss with its pairs as the front reads them.
#[derive(Debug, Clone)]
pub(super) struct Listed {
    pub(super) list: NeighborList,
    /// The listed pairs as (i, j), particle indices in input order, i < j.
    pairs: Vec<(u32, u32)>,
}

impl Listed {
    pub(super) fn new(list: NeighborList) -> Self {
        let pairs = list.pairs.iter().map(|p| (p.i, p.j)).collect();
        Listed { list, pairs }
    }

    /// The largest displacement of a particle at `x` (input order, m) since the build, m.
    pub(super) fn drift(&self, x: &[V2]) -> f64 {
        max_displacement(x, &self.list.reference)
    }

    /// The listed pairs as the front's near pairs at `x` (input order, m). `build` lists a pair
    /// where |c_j - c_i| < R_i + R_j + cutoff + skin (`neighbors.rs`), and each member's drift
    /// since is at most the largest.
    pub(super) fn near_pairs(&self, x: &[V2]) -> NearPairs<'_> {
        // Listed at build: surface gap < cutoff + skin; since, a gap shrinks by <= 2 x max drift.
        let gap = self.list.cutoff + self.list.skin - 2.0 * self.drift(x);
        NearPairs { pairs: &self.pairs, gap }
    }
}
