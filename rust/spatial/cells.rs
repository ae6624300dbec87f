//! A static uniform cell grid over points, stored cell by cell (counting sort): pairs of disks
//! that meet, points near a point, points in a band of columns. Every scan visits cells and the
//! points in them in a fixed order, so what is built from it does not depend on thread count.

use std::ops::Range;

use nalgebra::Vector2;

use super::ordered_parts;

type V2 = Vector2<f64>;

/// Fewest points (about) per task of the pair scan (whole rows of cells).
const PAIR_ROW_ITEMS: usize = 512;

/// Uniform cell grid over points (cells at least `min_cell`, doubled until there are at most
/// about 4 per point): cell (ix, iy) holds the points with `floor((p - origin) / cell)` there.
pub struct CellGrid {
    origin: V2,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<usize>,
    items: Vec<usize>,
}

impl CellGrid {
    pub fn new(points: &[V2], min_cell: f64) -> CellGrid {
        let mut lo = V2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = V2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if points.is_empty() {
            lo = V2::zeros();
            hi = V2::zeros();
        }
        let mut cell = min_cell.max(f64::MIN_POSITIVE);
        let limit = 4 * points.len() + 16;
        let dims =
            |cell: f64| (((hi.x - lo.x) / cell) as usize + 1, ((hi.y - lo.y) / cell) as usize + 1);
        while {
            let (a, b) = dims(cell);
            a.saturating_mul(b) > limit
        } {
            cell *= 2.0;
        }
        let (nx, ny) = dims(cell);
        let index = |p: &V2| {
            let ix = (((p.x - lo.x) / cell) as usize).min(nx - 1);
            let iy = (((p.y - lo.y) / cell) as usize).min(ny - 1);
            iy * nx + ix
        };
        let mut count = vec![0usize; nx * ny + 1];
        for p in points {
            count[index(p) + 1] += 1;
        }
        for k in 0..nx * ny {
            count[k + 1] += count[k];
        }
        let start = count.clone();
        let mut fill = count;
        let mut items = vec![0usize; points.len()];
        for (i, p) in points.iter().enumerate() {
            let c = index(p);
            items[fill[c]] = i;
            fill[c] += 1;
        }
        CellGrid { origin: lo, cell, nx, ny, start, items }
    }

    /// The side of the cells (m).
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Columns and rows.
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// The point indices cell by cell (row by row, ascending within a cell).
    pub fn items(&self) -> &[usize] {
        &self.items
    }

    /// The range of `items` (and of any copy in its order) of cell (ix, iy); empty outside.
    pub fn cell_range(&self, ix: i64, iy: i64) -> Range<usize> {
        if ix < 0 || iy < 0 || ix >= self.nx as i64 || iy >= self.ny as i64 {
            return 0..0;
        }
        let c = iy as usize * self.nx + ix as usize;
        self.start[c]..self.start[c + 1]
    }

    fn cell_of(&self, p: V2) -> (i64, i64) {
        (
            ((p.x - self.origin.x) / self.cell).floor() as i64,
            ((p.y - self.origin.y) / self.cell).floor() as i64,
        )
    }

    fn cell_items(&self, ix: i64, iy: i64) -> &[usize] {
        &self.items[self.cell_range(ix, iy)]
    }

    /// The cell (column, row) of a point, as `new` assigns it.
    pub fn cell_index(&self, p: V2) -> (usize, usize) {
        let ix = (((p.x - self.origin.x) / self.cell) as usize).min(self.nx - 1);
        let iy = (((p.y - self.origin.y) / self.cell) as usize).min(self.ny - 1);
        (ix, iy)
    }

    /// The ranges of `items` (and of `slots`) of the cell of `p` and of its (up to) 8
    /// neighbours, the cell of `p` first; empty ranges outside the grid.
    pub fn cells_around(&self, p: V2) -> [Range<usize>; 9] {
        let (ix, iy) = self.cell_index(p);
        let range = |dx: i64, dy: i64| self.cell_range(ix as i64 + dx, iy as i64 + dy);
        [
            range(0, 0),
            range(-1, -1),
            range(0, -1),
            range(1, -1),
            range(-1, 0),
            range(1, 0),
            range(-1, 1),
            range(0, 1),
            range(1, 1),
        ]
    }

    /// (x, y, radius + r, index) of every point, cell by cell (the order of `items`).
    pub fn slots(&self, points: &[V2], radii: &[f64], r: f64) -> Vec<(f64, f64, f64, u32)> {
        self.items.iter().map(|&i| (points[i].x, points[i].y, radii[i] + r, i as u32)).collect()
    }

    /// The ranges of `items` (and of `slots`) that make up the 3 x 3 cells around the cell of
    /// `p`: one contiguous range per row.
    pub fn rows_around(&self, p: V2) -> impl Iterator<Item = Range<usize>> + Clone + '_ {
        let (ix, iy) = self.cell_index(p);
        let (x0, x1) = (ix.saturating_sub(1), (ix + 1).min(self.nx - 1));
        (iy.saturating_sub(1)..=(iy + 1).min(self.ny - 1)).map(move |row| {
            let base = row * self.nx;
            self.start[base + x0]..self.start[base + x1 + 1]
        })
    }

    /// Every pair in the same or neighbouring cells exactly once (half stencil), in a fixed
    /// order; `f(i, j)` with i < j (the reference for `touching_pairs`).
    #[cfg(test)]
    pub fn for_each_pair(&self, mut f: impl FnMut(usize, usize)) {
        for cy in 0..self.ny as i64 {
            for cx in 0..self.nx as i64 {
                let here = self.cell_items(cx, cy);
                for (a, &i) in here.iter().enumerate() {
                    for &j in &here[a + 1..] {
                        f(i.min(j), i.max(j));
                    }
                }
                for (dx, dy) in [(1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let there = self.cell_items(cx + dx, cy + dy);
                    for &i in here {
                        for &j in there {
                            f(i.min(j), i.max(j));
                        }
                    }
                }
            }
        }
    }

    /// The pairs (i < j) whose disks (c, radius + r) meet (d^2 <= (rho_i + rho_j)^2), in the
    /// order of `for_each_pair`; the points are read cell by cell from contiguous copies.
    #[cfg(test)]
    pub fn touching_pairs(&self, points: &[V2], radii: &[f64], r: f64) -> Vec<(u32, u32)> {
        self.touching_pair_parts(points, radii, r).concat()
    }

    /// `touching_pairs` in parts (rows of cells, scanned in parallel), in row order. The cells
    /// must be at least the largest 2 (radius + r) for every meeting pair to be found.
    pub fn touching_pair_parts(
        &self,
        points: &[V2],
        radii: &[f64],
        r: f64,
    ) -> Vec<Vec<(u32, u32)>> {
        let slots = self.slots(points, radii, r);
        let cell_slots = |ix: i64, iy: i64| &slots[self.cell_range(ix, iy)];
        // Squares and sums do not depend on the order of the two points: same bits as
        // (c_j - c_i).norm_squared() and (R_i + r) + (R_j + r).
        let meets = |a: &(f64, f64, f64, u32), b: &(f64, f64, f64, u32)| {
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let reach = a.2 + b.2;
            dx * dx + dy * dy <= reach * reach
        };
        let pair = |a: u32, b: u32| (a.min(b), a.max(b));
        // Rows of cells in parallel, concatenated in row order: the serial order.
        let min_rows = (PAIR_ROW_ITEMS * self.ny / points.len().max(1)).max(1);
        ordered_parts(self.ny, min_rows, |rows| {
            let items = self.start[rows.end * self.nx] - self.start[rows.start * self.nx];
            let mut out = Vec::with_capacity(4 * items);
            for cy in rows.start as i64..rows.end as i64 {
                for cx in 0..self.nx as i64 {
                    let here = cell_slots(cx, cy);
                    for (k, a) in here.iter().enumerate() {
                        for b in &here[k + 1..] {
                            if meets(a, b) {
                                out.push(pair(a.3, b.3));
                            }
                        }
                    }
                    for (dx, dy) in [(1, 0), (-1, 1), (0, 1), (1, 1)] {
                        let there = cell_slots(cx + dx, cy + dy);
                        for a in here {
                            for b in there {
                                if meets(a, b) {
                                    out.push(pair(a.3, b.3));
                                }
                            }
                        }
                    }
                }
            }
            out
        })
    }

    /// Every point in the cell columns that meet [x_lo, x_hi], in ascending index order.
    pub fn for_each_in_columns(&self, x_lo: f64, x_hi: f64, mut f: impl FnMut(usize)) {
        let last = self.nx as i64 - 1;
        let ix0 = (((x_lo - self.origin.x) / self.cell).floor() as i64).clamp(0, last);
        let ix1 = (((x_hi - self.origin.x) / self.cell).floor() as i64).clamp(0, last);
        for iy in 0..self.ny as i64 {
            for ix in ix0..=ix1 {
                for &j in self.cell_items(ix, iy) {
                    f(j);
                }
            }
        }
    }

    /// Every point in the 3 x 3 cells around `p` (any point, inside the grid or not): all
    /// points within one cell side of `p`, and some farther.
    pub fn for_each_near(&self, p: V2, mut f: impl FnMut(usize)) {
        let (cx, cy) = self.cell_of(p);
        for dy in -1..=1 {
            for dx in -1..=1 {
                for &j in self.cell_items(cx + dx, cy + dy) {
                    f(j);
                }
            }
        }
    }
}
