//! Who touches whom: the touching neighbours of every particle as flat lists (counting-sorted
//! by owner), read by the covers (stage 1) and by the cull of covered circles (`clusters`).

/// The touching neighbours of every particle, each list in the order of the pair list.
#[derive(Default)]
pub(super) struct Adjacency {
    start: Vec<usize>,
    list: Vec<u32>,
}

impl Adjacency {
    pub(super) fn new(n: usize, touching: &[Vec<(u32, u32)>]) -> Self {
        let touching = || touching.iter().flatten();
        let start = owner_starts(n, touching().flat_map(|&(i, j)| [i, j]));
        let mut fill = start.clone();
        let mut list = vec![0u32; start[n]];
        for &(i, j) in touching() {
            list[fill[i as usize]] = j;
            fill[i as usize] += 1;
            list[fill[j as usize]] = i;
            fill[j as usize] += 1;
        }
        Adjacency { start, list }
    }

    pub(super) fn of(&self, i: usize) -> &[u32] {
        &self.list[self.start[i]..self.start[i + 1]]
    }
}

/// Offsets (n + 1) of the groups of a counting sort by owner (< n).
pub(super) fn owner_starts(n: usize, owners: impl Iterator<Item = u32>) -> Vec<usize> {
    let mut start = vec![0usize; n + 1];
    for o in owners {
        start[o as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    start
}
