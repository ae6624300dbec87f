//! The skeleton stress: the Love-Weber average sigma = (1/A) sum f (x) l over the interactions
//! of the particles with each other and with the mold faces, in horizontal layers (docs/drying.md,
//! "Skeleton stress"). Compression is positive (f is the force on the segment's far end, l the
//! segment from the near end to the far end; a repulsion gives f . l > 0).
//!
//! Each interaction is a segment carrying a force: a pair from one centre to the other, a face
//! from the face point nearest the centre to the centre. A segment counts in a layer with the
//! fraction of its height inside it (a horizontal one wholly in the layer that holds it), so
//! sigma_yy of a layer is exactly the mean over the layer of the vertical force carried across
//! each height, per unit width. The capillary loads and the weights act on the centres: they are
//! the loads the skeleton carries, not part of it.

use nalgebra::{Matrix2, Vector2};

use crate::forces::faces::face_gaps;
use crate::forces::InterparticleLaw;
use crate::spatial::CellGrid;

type V2 = Vector2<f64>;

/// What the skeleton is made of: particles (m), the mold width (m), the force law and which
/// interactions act.
#[derive(Debug, Clone, Copy)]
pub struct Skeleton<'a> {
    pub positions: &'a [V2],
    pub radii: &'a [f64],
    pub width: f64,
    pub law: &'a InterparticleLaw,
    /// Particle-particle forces act.
    pub interparticle: bool,
    /// The mold faces act.
    pub faces: bool,
}

/// The mean stress of one layer [bottom, top), compression positive, in N/m: the model's
/// forces are N per particle (no depth), so sum f l / A is a force per unit length; divide by a
/// depth for Pa. K0 is a ratio and needs no depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerStress {
    pub bottom: f64,
    pub top: f64,
    pub xx: f64,
    pub yy: f64,
    pub xy: f64,
}

impl LayerStress {
    /// K0 = sigma_xx / sigma_yy (NaN where sigma_yy is zero).
    pub fn ratio(&self) -> f64 {
        if self.yy != 0.0 {
            self.xx / self.yy
        } else {
            f64::NAN
        }
    }
}

impl Skeleton<'_> {
    /// Every interaction as (near end, far end, force on the far end N), pairs in cell-grid order.
    fn for_each_segment(&self, mut f: impl FnMut(V2, V2, V2)) {
        let cutoff = self.law.cutoff();
        if self.interparticle && !self.positions.is_empty() {
            let r_max = self.radii.iter().copied().fold(0.0, f64::max);
            let half = 0.5 * cutoff.max(0.0);
            let grid = CellGrid::new(self.positions, 2.0 * (r_max + half));
            for part in grid.touching_pair_parts(self.positions, self.radii, half) {
                for (i, j) in part {
                    let (i, j) = (i as usize, j as usize);
                    let l = self.positions[j] - self.positions[i];
                    let d = l.norm();
                    let gap = d - self.radii[i] - self.radii[j];
                    if gap >= cutoff || d == 0.0 {
                        continue;
                    }
                    // Positive law force = attraction: it pulls j back towards i.
                    let (force, _) = self.law.pair(gap, self.radii[i], self.radii[j]);
                    f(self.positions[i], self.positions[j], -l * (force / d));
                }
            }
        }
        if self.faces {
            for (p, &r) in self.positions.iter().zip(self.radii) {
                for (gap, towards) in face_gaps(*p, r, self.width) {
                    if gap < cutoff {
                        let (force, _) = self.law.face(gap, r);
                        let face_point = match towards.x {
                            x if x < 0.0 => V2::new(0.0, p.y),
                            x if x > 0.0 => V2::new(self.width, p.y),
                            _ => V2::new(p.x, 0.0),
                        };
                        f(face_point, *p, towards * force);
                    }
                }
            }
        }
    }

    /// The stress of each layer [edges[k], edges[k + 1]) (edges ascending, m).
    pub fn layers(&self, edges: &[f64]) -> Vec<LayerStress> {
        let count = edges.len().saturating_sub(1);
        let mut sums = vec![Matrix2::<f64>::zeros(); count];
        if count > 0 {
            self.for_each_segment(|a, b, force| {
                let (lo, hi) = (a.y.min(b.y), a.y.max(b.y));
                let dyadic = force * (b - a).transpose();
                if hi == lo {
                    let k = edges.partition_point(|&e| e <= lo);
                    if k >= 1 && k <= count {
                        sums[k - 1] += dyadic;
                    }
                    return;
                }
                // Layers the segment's height passes through.
                let first = edges.partition_point(|&e| e <= lo).max(1) - 1;
                for k in first..count {
                    if edges[k] >= hi {
                        break;
                    }
                    let inside = hi.min(edges[k + 1]) - lo.max(edges[k]);
                    if inside > 0.0 {
                        sums[k] += dyadic * (inside / (hi - lo));
                    }
                }
            });
        }
        sums.iter()
            .enumerate()
            .map(|(k, s)| {
                let area = self.width * (edges[k + 1] - edges[k]);
                let s = if area > 0.0 { s / area } else { Matrix2::zeros() };
                LayerStress {
                    bottom: edges[k],
                    top: edges[k + 1],
                    xx: s[(0, 0)],
                    yy: s[(1, 1)],
                    xy: 0.5 * (s[(0, 1)] + s[(1, 0)]),
                }
            })
            .collect()
    }
}

/// Layer edges for a stress profile below the surface level `surface` (m): the top band
/// [surface - band, highest top), then layers of `thickness` down to the bottom (the lowest
/// one between 0.5 and 1.5 thicknesses). Ascending.
pub fn profile_edges(surface: f64, highest_top: f64, band: f64, thickness: f64) -> Vec<f64> {
    let mut edges = vec![highest_top.max(surface)];
    let mut y = surface - band;
    if !(thickness > 0.0) || !y.is_finite() {
        return vec![0.0, edges[0]];
    }
    while y > 0.5 * thickness {
        edges.push(y);
        y -= thickness;
    }
    edges.push(0.0);
    edges.reverse();
    edges
}

#[cfg(test)]
#[path = "stress_tests.rs"]
mod tests;
