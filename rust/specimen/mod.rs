//! Mold geometry, particle size distributions and the stochastic-heuristic generator
//! (paper 2.1, 3.2, Table 2).

use nalgebra::Vector2;

/// A particle arrangement in the mold. The mold interior is 0 <= x <= width, y >= 0; the initial
/// water surface (and the rim of the mold) is at y = height, which includes the bleeding film.
#[derive(Debug, Clone, PartialEq)]
pub struct Specimen {
    /// Mold width W, m.
    pub width: f64,
    /// Initial water level H (the rim), m.
    pub height: f64,
    /// Bleeding-film thickness, m: no generated particle reaches above height - film.
    pub film: f64,
    /// Particle centres, m.
    pub positions: Vec<Vector2<f64>>,
    /// Particle radii, m.
    pub radii: Vec<f64>,
    /// Seed of the generator, if generated.
    pub seed: Option<u64>,
}

pub mod generator;
pub mod psd;

pub use generator::{generate, surface_gap, GeneratorOptions};
pub use psd::{Psd, SizeClass, PRESET_NAMES};

use crate::error::{require_non_negative, require_positive, Error, Result};
use crate::spatial::DiskGrid;
use psd::disk_area;

impl Specimen {
    /// Generates a specimen with the stochastic-heuristic algorithm; see [`generator::generate`].
    pub fn generate(
        width: f64,
        height: f64,
        psd: &Psd,
        content: f64,
        film: f64,
        seed: u64,
        options: &GeneratorOptions,
    ) -> Result<Specimen> {
        generate(width, height, psd, content, film, seed, options)
    }

    /// An exact configuration from arrays (m), validated: finite values, radii > 0, no particle
    /// crossing a mold face (x - r >= 0, x + r <= width, y - r >= 0) or reaching above the rim
    /// (y + r <= height). Overlaps between particles are allowed (a test may want them).
    pub fn from_arrays(
        positions: Vec<Vector2<f64>>,
        radii: Vec<f64>,
        width: f64,
        height: f64,
        film: f64,
        seed: Option<u64>,
    ) -> Result<Specimen> {
        require_positive("width", width, "m")?;
        require_positive("height", height, "m")?;
        require_non_negative("film", film, "m")?;
        if film >= height {
            return Err(Error::invalid(
                "film",
                format!("must be smaller than height = {height} m, got {film} m"),
            ));
        }
        if positions.len() != radii.len() {
            return Err(Error::invalid(
                "radii",
                format!(
                    "needs one radius per position: {} positions, {} radii",
                    positions.len(),
                    radii.len()
                ),
            ));
        }
        for (i, (c, &r)) in positions.iter().zip(&radii).enumerate() {
            if !c.x.is_finite() || !c.y.is_finite() {
                return Err(Error::invalid(
                    "positions",
                    format!("particle {i}: position ({}, {}) m is not finite", c.x, c.y),
                ));
            }
            if !r.is_finite() || r <= 0.0 {
                return Err(Error::invalid(
                    "radii",
                    format!("particle {i}: radius must be a finite value > 0 m, got {r}"),
                ));
            }
            let crossing = if c.x - r < 0.0 {
                Some("the left face x = 0")
            } else if c.x + r > width {
                Some("the right face x = width")
            } else if c.y - r < 0.0 {
                Some("the bottom y = 0")
            } else if c.y + r > height {
                Some("the rim y = height")
            } else {
                None
            };
            if let Some(face) = crossing {
                return Err(Error::invalid(
                    "positions",
                    format!(
                        "particle {i} (centre ({:e}, {:e}) m, radius {r:e} m) crosses {face}; it must lie in 0 <= x <= {width} m, 0 <= y <= {height} m",
                        c.x, c.y
                    ),
                ));
            }
        }
        Ok(Specimen { width, height, film, positions, radii, seed })
    }

    pub fn len(&self) -> usize {
        self.radii.len()
    }

    pub fn is_empty(&self) -> bool {
        self.radii.is_empty()
    }

    /// Particle area over the whole specimen area width x height (film included), the paper's
    /// "particle area content".
    pub fn area_content(&self) -> f64 {
        self.radii.iter().map(|&r| disk_area(2.0 * r)).fold(0.0, |acc, a| acc + a)
            / (self.width * self.height)
    }

    /// Every pair (i < j) whose surface gap is below `threshold` (m), with that gap, in order of i
    /// then j. Uses a cell grid, so the cost grows about linearly with the particle count.
    pub fn pairs_closer_than(&self, threshold: f64) -> Vec<(usize, usize, f64)> {
        let Some(r_min) = self.radii.iter().copied().reduce(f64::min) else { return Vec::new() };
        let top = self
            .positions
            .iter()
            .zip(&self.radii)
            .map(|(c, r)| c.y + r)
            .fold(self.height, f64::max);
        let slack = threshold.max(0.0);
        let mut grid = DiskGrid::new(self.width, top, 2.0 * r_min + slack);
        for (i, (&c, &r)) in self.positions.iter().zip(&self.radii).enumerate() {
            grid.insert(i as u32, c, r);
        }
        let mut pairs = Vec::new();
        for (i, (&c, &r)) in self.positions.iter().zip(&self.radii).enumerate() {
            let mut near = Vec::new();
            grid.for_each_near(c, r + slack, |j| {
                let j = j as usize;
                if j > i {
                    let g = surface_gap(c, r, self.positions[j], self.radii[j]);
                    if g < threshold {
                        near.push((i, j, g));
                    }
                }
            });
            near.sort_by_key(|&(_, j, _)| j);
            pairs.extend(near);
        }
        pairs
    }
}
