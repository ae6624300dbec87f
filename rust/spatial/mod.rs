//! Spatial indexing shared by the front and the specimen generator: a static cell grid over
//! points ([`CellGrid`]: pairs within a distance, points near a point), an incremental grid of
//! disks ([`DiskGrid`]: overlap queries while disks are being placed), a union-find, and the
//! deterministic parallel split their scans use.
//!
//! The neighbour list of the explicit engine (`crate::neighbors`) keeps its own grid: its hot
//! loop is tuned on its own (docs/engine.md).

mod cells;
mod disks;
mod union_find;

pub use cells::CellGrid;
pub use disks::DiskGrid;
pub use union_find::UnionFind;

use rayon::prelude::*;

/// Tasks per thread of [`ordered_parts`] (for balance); results do not depend on it.
const TASKS_PER_THREAD: usize = 4;

/// `part(range)` for consecutive ranges that split `0..len` (at least `min_chunk` long, a few
/// per thread of the current rayon pool; the whole range on one thread), computed in parallel
/// and returned in range order. Read one after the other, the parts are the list of one serial
/// pass over `0..len` whenever `part` lists its items in index order: the same on any number
/// of threads.
pub fn ordered_parts<T: Send>(
    len: usize,
    min_chunk: usize,
    part: impl Fn(std::ops::Range<usize>) -> Vec<T> + Sync,
) -> Vec<Vec<T>> {
    let tasks = (TASKS_PER_THREAD * rayon::current_num_threads()).min(len / min_chunk.max(1));
    if tasks <= 1 {
        return vec![part(0..len)];
    }
    let chunk = len.div_ceil(tasks);
    (0..len.div_ceil(chunk))
        .into_par_iter()
        .map(|c| part(c * chunk..len.min((c + 1) * chunk)))
        .collect()
}
