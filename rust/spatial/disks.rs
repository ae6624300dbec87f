//! An incremental cell grid of disks over a rectangle, for overlap queries while disks are
//! being placed (the specimen generator, the test scenes).
//!
//! Each disk is listed in every cell its bounding box touches, so a query only looks at the
//! cells under the candidate's box: the cost per query does not grow with the particle count.
//! Cells are sized to the small particles; the few large ones are listed in many cells. Visits
//! go cell by cell, each disk once, in a fixed order (the generator sums pushes in that order).

use nalgebra::Vector2;

pub struct DiskGrid {
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
    /// Query stamp per disk, so a disk listed in several cells is looked at once per query.
    stamp: Vec<u32>,
    query: u32,
}

/// Upper bound on the number of cells; the cell grows when a fine grid would exceed it.
const MAX_CELLS: f64 = 4.0e6;

impl DiskGrid {
    /// A grid over [0, width] x [0, height] with cells of about `cell` (m).
    pub fn new(width: f64, height: f64, cell: f64) -> Self {
        let mut cell = cell;
        if (width / cell).ceil() * (height / cell).ceil() > MAX_CELLS {
            // Square cells for the area, and no more than MAX_CELLS along the longer side (a
            // mold of extreme aspect ratio would otherwise ask for more cells than memory holds).
            cell = (width * height / MAX_CELLS).sqrt().max(width.max(height) / MAX_CELLS) * 1.01;
        }
        let nx = ((width / cell).ceil() as usize).max(1);
        let ny = ((height / cell).ceil() as usize).max(1);
        DiskGrid { cell, nx, ny, cells: vec![Vec::new(); nx * ny], stamp: Vec::new(), query: 0 }
    }

    fn range(&self, lo: f64, hi: f64, n: usize) -> (usize, usize) {
        let a = (lo / self.cell).floor().max(0.0) as usize;
        let b = (hi / self.cell).floor().max(0.0) as usize;
        (a.min(n - 1), b.min(n - 1))
    }

    /// Lists disk `id` (centre `c`, radius `r`) in the cells its bounding box touches.
    pub fn insert(&mut self, id: u32, c: Vector2<f64>, r: f64) {
        let (x0, x1) = self.range(c.x - r, c.x + r, self.nx);
        let (y0, y1) = self.range(c.y - r, c.y + r, self.ny);
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                self.cells[iy * self.nx + ix].push(id);
            }
        }
        if self.stamp.len() <= id as usize {
            self.stamp.resize(id as usize + 1, 0);
        }
    }

    /// Calls `visit(id)` once for every disk listed in a cell that the box of half-size `reach`
    /// around `c` touches.
    pub fn for_each_near(&mut self, c: Vector2<f64>, reach: f64, mut visit: impl FnMut(u32)) {
        self.query = self.query.wrapping_add(1);
        if self.query == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.query = 1;
        }
        let (x0, x1) = self.range(c.x - reach, c.x + reach, self.nx);
        let (y0, y1) = self.range(c.y - reach, c.y + reach, self.ny);
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                for &id in &self.cells[iy * self.nx + ix] {
                    let s = &mut self.stamp[id as usize];
                    if *s != self.query {
                        *s = self.query;
                        visit(id);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_extreme_aspect_ratio_keeps_the_grid_within_its_cell_budget() {
        // Found by the property test: width 2.9e-274 m, height 6.9e16 m.
        for (w, h) in [(2.89e-274, 6.94e16), (6.94e16, 2.89e-274), (1e-3, 2e-4), (1e6, 1e6)] {
            let g = DiskGrid::new(w, h, 8e-6);
            assert!(
                g.nx >= 1 && g.ny >= 1 && (g.nx * g.ny) as f64 <= MAX_CELLS * 1.01,
                "{w} x {h}: {} x {}",
                g.nx,
                g.ny
            );
        }
    }
}
