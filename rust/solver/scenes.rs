//! Small deterministic scenes shared by the engine's tests and benchmarks (a benchmark is a named
//! scene plus a runner). The packing here is a plain random sequential placement, not the
//! specimen generator of paper 2.1 (that lives in `crate::specimen`).

use nalgebra::Vector2;

use crate::error::{Error, Result};
use crate::rng::Rng;
use crate::spatial::DiskGrid;

/// A packing of disks in the mold [0, width] x [0, height - film].
#[derive(Debug, Clone)]
pub struct Packing {
    pub width: f64,
    pub height: f64,
    pub positions: Vec<Vector2<f64>>,
    pub radii: Vec<f64>,
}

/// Random sequential placement, largest first, of diameters in [d_min, d_max] (m) with the area
/// spread uniformly in log(d), up to `content` x width x height of particle area. Each disk keeps
/// at least `gap` (m) from every other disk and from the faces, and stays `film` (m) below the
/// top. Fails with an error naming the particle and the content reached.
#[allow(clippy::too_many_arguments)]
pub fn random_packing(
    width: f64,
    height: f64,
    film: f64,
    d_min: f64,
    d_max: f64,
    content: f64,
    gap: f64,
    seed: u64,
) -> Result<Packing> {
    let mut rng = Rng::new(seed);
    let target = content * width * height;
    let (a, b) = (d_min.powi(-2), d_max.powi(-2));
    let mut diameters = Vec::new();
    let mut area = 0.0;
    while area < target {
        // Number density ~ d^-3 (area uniform in log d): inverse CDF of d^-2.
        let d = (a - rng.uniform() * (a - b)).powf(-0.5);
        area += std::f64::consts::PI * d * d / 4.0;
        diameters.push(d);
    }
    diameters.sort_by(|x, y| y.total_cmp(x));
    let top = height - film;
    let mut grid = DiskGrid::new(width, top, d_min + gap);
    let mut positions: Vec<Vector2<f64>> = Vec::with_capacity(diameters.len());
    let mut radii: Vec<f64> = Vec::with_capacity(diameters.len());
    let mut placed_area = 0.0;
    for (k, d) in diameters.iter().enumerate() {
        let r = d / 2.0;
        let mut done = false;
        for _ in 0..200_000 {
            let x = r + gap + rng.uniform() * (width - 2.0 * (r + gap));
            let y = r + gap + rng.uniform() * (top - 2.0 * r - gap);
            let mut free = true;
            grid.for_each_near(Vector2::new(x, y), r + gap, |j| {
                let j = j as usize;
                let limit = r + radii[j] + gap;
                if (positions[j] - Vector2::new(x, y)).norm_squared() < limit * limit {
                    free = false;
                }
            });
            if free {
                grid.insert(positions.len() as u32, Vector2::new(x, y), r);
                positions.push(Vector2::new(x, y));
                radii.push(r);
                placed_area += std::f64::consts::PI * r * r;
                done = true;
                break;
            }
        }
        if !done {
            return Err(Error::simulation(
                "placement",
                Some(k),
                None,
                format!(
                    "no free place for particle {k} (diameter {d:e} m): content reached {:.3}, asked {content}",
                    placed_area / (width * height)
                ),
            ));
        }
    }
    Ok(Packing { width, height, positions, radii })
}

/// The paper's standard specimen at bench scale: 2 mm x 0.2 mm, diameters 4-32 um, 50 % content,
/// 50 um film scaled to 5 % of the height, gaps of at least 0.5 um.
pub fn paper_specimen(seed: u64) -> Result<Packing> {
    random_packing(2e-3, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, seed)
}

/// A specimen of the paper's kind, widened to about `particles` particles (same height, PSD and
/// content), for the scaling benchmark.
pub fn specimen_with_about(particles: usize, seed: u64) -> Result<Packing> {
    let reference = paper_specimen(seed)?;
    let width = 2e-3 * particles as f64 / reference.positions.len() as f64;
    random_packing(width, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_specimen_is_deterministic_and_keeps_its_gaps() {
        let a = paper_specimen(1).unwrap();
        let b = paper_specimen(1).unwrap();
        assert_eq!(a.positions, b.positions);
        let n = a.positions.len();
        eprintln!("paper specimen: {n} particles");
        assert!(n > 500);
        let area: f64 = a.radii.iter().map(|r| std::f64::consts::PI * r * r).sum();
        assert!(area >= 0.5 * 2e-3 * 0.2e-3);
        for i in 0..n.min(400) {
            for j in i + 1..n {
                let d = (a.positions[i] - a.positions[j]).norm();
                assert!(d - a.radii[i] - a.radii[j] >= 0.5e-6 * (1.0 - 1e-12));
            }
        }
    }
}
