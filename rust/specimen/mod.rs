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
