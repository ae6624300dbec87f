//! How deep air has reached: the air profile of the front and its deepest notch (the paper's
//! "local breach", Fig. 4). A geometric measure of a computed front; it changes no physics.
//!
//! The mold width is cut into columns; a column's air depth is the lowest point of the air
//! boundary inside it (the rim, y = H, where air has not gone below the rim). The mean surface
//! level is the median over the columns, so a single notch does not move it; the notch is the
//! deepest column below that level.

use super::{Front, PathPiece, V2};

/// The deepest notch of the air region below the mean surface level (SI: m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Notch {
    /// Mean surface level minus the lowest air point, m (>= 0).
    pub depth: f64,
    /// The lowest air point, m.
    pub position: V2,
    /// The median over the columns of the column's lowest air point, m.
    pub surface_level: f64,
}

impl Front {
    /// The lowest point of the air boundary in each of `ceil(W / column)` columns of width
    /// `column` (m, > 0), sampled at `column / 8` along the boundary (so each low is within
    /// `column / 8` of the exact one); the rim height H where air has not gone below it.
    pub fn air_profile(&self, column: f64) -> Vec<f64> {
        let count = columns(self.width, column);
        let mut lowest = vec![self.height; count];
        let spacing = column / 8.0;
        let mut visit = |p: V2| {
            if p.x >= 0.0 && p.x <= self.width && p.y < self.height {
                let c = ((p.x / column) as usize).min(count - 1);
                if p.y < lowest[c] {
                    lowest[c] = p.y;
                }
            }
        };
        for piece in self.air_paths.iter().flatten() {
            match *piece {
                PathPiece::Line { from, to } => {
                    let steps = segments((to - from).norm(), spacing);
                    for s in 0..=steps {
                        visit(from + (to - from) * (s as f64 / steps as f64));
                    }
                }
                PathPiece::Arc { centre, radius, from, to } => {
                    let steps = segments((to - from).abs() * radius, spacing);
                    for s in 0..=steps {
                        let t = from + (to - from) * (s as f64 / steps as f64);
                        visit(centre + radius * V2::new(t.cos(), t.sin()));
                    }
                }
            }
        }
        lowest
    }

    /// The deepest notch of the air profile with columns of width `column` (m, > 0).
    pub fn notch(&self, column: f64) -> Notch {
        let profile = self.air_profile(column);
        let (mut deepest, mut at) = (f64::INFINITY, 0);
        for (c, &y) in profile.iter().enumerate() {
            if y < deepest {
                (deepest, at) = (y, c);
            }
        }
        let mut sorted = profile;
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let level =
            if n % 2 == 1 { sorted[n / 2] } else { 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]) };
        let x = ((at as f64 + 0.5) * column).min(self.width);
        Notch {
            depth: (level - deepest).max(0.0),
            position: V2::new(x, deepest),
            surface_level: level,
        }
    }
}

fn columns(width: f64, column: f64) -> usize {
    // The finite guard keeps a degenerate width from asking for an unbounded profile; the
    // shrink keeps a width that is a whole number of columns from gaining one by rounding.
    let n = (width / column * (1.0 - 1e-12)).ceil();
    if n.is_finite() && n >= 1.0 {
        (n as usize).min(1 << 24)
    } else {
        1
    }
}

fn segments(length: f64, spacing: f64) -> usize {
    let n = (length / spacing).ceil();
    if n.is_finite() && n >= 1.0 {
        (n as usize).min(1 << 20)
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::super::{compute, FrontInput};
    use crate::forces::capillary::CapillaryModel;
    use nalgebra::Vector2;

    /// An empty mold (one small particle out of the way at the bottom): the front is one arc of
    /// radius r pinned at the rim corners, so the profile and the notch follow in closed form.
    #[test]
    fn notch_of_the_arc_across_an_empty_mold() {
        let (w, h, r, gamma) = (100e-6, 50e-6, 100e-6, 0.07275);
        let positions = [Vector2::new(2e-6, 2e-6)];
        let input = FrontInput {
            positions: &positions,
            radii: &[1e-6],
            width: w,
            height: h,
            near_pairs: None,
        };
        let front =
            compute(&input, 2.0 * gamma / r, gamma, CapillaryModel::Balanced, None).unwrap();
        // Height of the arc a distance d from the centre.
        let y = |d: f64| h - ((r * r - d * d).sqrt() - (r * r - 0.25 * w * w).sqrt());
        let column = 1e-6;
        let profile = front.air_profile(column);
        assert_eq!(profile.len(), 100);
        // Column c < 50 is lowest at its edge nearest the centre, d = 49 - c column widths away.
        for (c, &low) in profile.iter().enumerate().take(50) {
            let d = (49 - c) as f64 * column;
            assert!((low - y(d)).abs() < 0.1e-6, "column {c}: {low} against {}", y(d));
            assert!((profile[99 - c] - low).abs() < 0.1e-6, "column {c} is not mirrored");
        }
        let notch = front.notch(column);
        let expected = 0.5 * (y(24e-6) + y(25e-6)) - y(0.0);
        assert!((notch.depth - expected).abs() < 0.1e-6, "{} against {expected}", notch.depth);
        assert!((notch.position.y - y(0.0)).abs() < 1e-9);
        assert!((notch.position.x - 0.5 * w).abs() <= column);
    }
}
