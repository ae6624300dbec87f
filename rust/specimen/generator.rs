//! The stochastic-heuristic particle generator (paper 2.1; film as in 3.2).
//!
//! Particles are placed one after the other, largest first. Each starts at a random position in
//! the zone its centre may occupy (inside the faces, its top at most `film` below the rim). If it
//! conflicts with placed particles it is shifted linearly, along the centre lines, by the depth of
//! each conflict; a shift that pushes it across a face is cut back to the face. After
//! `max_shifts` shifts without a free position a new random position is drawn; after
//! `max_attempts` random positions the generation fails, naming the particle.

use nalgebra::Vector2;

use super::psd::{disk_area, Psd};
use super::Specimen;
use crate::error::{require_non_negative, require_positive, Error, Result};
use crate::rng::Rng;
use crate::spatial::DiskGrid;

/// Knobs of the generator. `Default` gives the documented defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneratorOptions {
    /// Smallest surface gap between two particles and between a particle and a mold face, m.
    /// Default 0: the paper only avoids overlap and lets the DEM relaxation settle the spacing.
    pub min_gap: f64,
    /// Linear shifts tried from one random position before a new one is drawn.
    pub max_shifts: u32,
    /// Random positions tried for one particle before the generation fails.
    pub max_attempts: u32,
}

impl Default for GeneratorOptions {
    fn default() -> Self {
        GeneratorOptions { min_gap: 0.0, max_shifts: 16, max_attempts: 20_000 }
    }
}

/// Largest relative shortfall of the particle area against content x width x height.
pub const CONTENT_TOLERANCE: f64 = 0.005;

/// No specimen is generated that would need more particles than this (memory guard).
const MAX_PARTICLES: f64 = 5.0e7;

/// Surface gap between two disks, m (negative = overlap).
pub fn surface_gap(c1: Vector2<f64>, r1: f64, c2: Vector2<f64>, r2: f64) -> f64 {
    (c1 - c2).norm() - r1 - r2
}

fn validate(
    width: f64,
    height: f64,
    content: f64,
    film: f64,
    options: &GeneratorOptions,
) -> Result<()> {
    require_positive("width", width, "m")?;
    require_positive("height", height, "m")?;
    require_non_negative("film", film, "m")?;
    if film >= height {
        return Err(Error::invalid(
            "film",
            format!("must be smaller than height = {height} m, got {film} m"),
        ));
    }
    if !content.is_finite() || content <= 0.0 || content >= 1.0 {
        return Err(Error::invalid(
            "content",
            format!("must be an area fraction in (0, 1), got {content}"),
        ));
    }
    require_non_negative("min_gap", options.min_gap, "m")?;
    if options.max_shifts == 0 {
        return Err(Error::invalid("max_shifts", "must be at least 1"));
    }
    if options.max_attempts == 0 {
        return Err(Error::invalid("max_attempts", "must be at least 1"));
    }
    Ok(())
}

/// Generates a specimen of `width` x `height` (m, height = initial water level, film included)
/// whose particle area is `content` x width x height, with sizes from `psd`, no particle top above
/// `height - film`, reproducibly from `seed`.
pub fn generate(
    width: f64,
    height: f64,
    psd: &Psd,
    content: f64,
    film: f64,
    seed: u64,
    options: &GeneratorOptions,
) -> Result<Specimen> {
    validate(width, height, content, film, options)?;
    let gap = options.min_gap;
    let zone_top = height - film;
    let total_area = content * width * height;
    if total_area >= width * zone_top {
        return Err(Error::invalid(
            "content",
            format!(
                "content asked {content} needs a particle area of {total_area:e} m^2, more than the zone below the \
                 film holds ({width} m x {zone_top} m = {:e} m^2); lower the content or the film",
                width * zone_top
            ),
        ));
    }
    let expected = psd.expected_count(total_area);
    if expected > MAX_PARTICLES {
        return Err(Error::invalid(
            "psd",
            format!("about {expected:.3e} particles would be needed, more than the limit {MAX_PARTICLES:e}; use larger sizes or a smaller mold"),
        ));
    }
    let mut rng = Rng::new(seed);
    let diameters = psd.draw_diameters(total_area, &mut rng);
    let drawn: f64 = diameters.iter().map(|&d| disk_area(d)).fold(0.0, |acc, a| acc + a);
    if total_area - drawn > CONTENT_TOLERANCE * total_area {
        return Err(Error::invalid(
            "content",
            format!(
                "content asked {content} cannot be made of these size classes: whole particles reach only {:.4} \
                 (more than {:.1} % short) because the particles are large for so small a specimen; use a larger mold \
                 or smaller sizes",
                drawn / (width * height),
                CONTENT_TOLERANCE * 100.0
            ),
        ));
    }
    if let Some(&d) = diameters.first() {
        if d + 2.0 * gap > width || d + gap > zone_top {
            return Err(Error::invalid(
                "psd",
                format!(
                    "particle 0 (diameter {d:e} m) does not fit the mold: width {width} m, height below the film {zone_top} m, min_gap {gap} m"
                ),
            ));
        }
    }

    let smallest = diameters.last().copied().unwrap_or(psd.d_min());
    let mut grid = DiskGrid::new(width, zone_top, 2.0 * smallest + gap);
    let mut positions: Vec<Vector2<f64>> = Vec::with_capacity(diameters.len());
    let mut radii: Vec<f64> = Vec::with_capacity(diameters.len());
    let mut placed_area = 0.0;
    for (i, &d) in diameters.iter().enumerate() {
        let r = 0.5 * d;
        let zone = Zone { x_lo: r + gap, x_hi: width - r - gap, y_lo: r + gap, y_hi: zone_top - r };
        match place(&mut grid, &positions, &radii, r, gap, &zone, &mut rng, options) {
            Some(c) => {
                grid.insert(i as u32, c, r);
                positions.push(c);
                radii.push(r);
                placed_area += disk_area(d);
            }
            None => {
                return Err(Error::invalid(
                    "content",
                    format!(
                        "particle {i} (radius {r:e} m) could not be placed after {} random positions with {} shifts each: \
                         content reached {:.4}, content asked {content:.4}; lower the content, the film or min_gap, \
                         or raise max_attempts",
                        options.max_attempts,
                        options.max_shifts,
                        placed_area / (width * height)
                    ),
                ))
            }
        }
    }
    Ok(Specimen { width, height, film, positions, radii, seed: Some(seed) })
}

/// The box the centre of a particle may occupy.
struct Zone {
    x_lo: f64,
    x_hi: f64,
    y_lo: f64,
    y_hi: f64,
}

impl Zone {
    fn clamp(&self, p: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(p.x.clamp(self.x_lo, self.x_hi), p.y.clamp(self.y_lo, self.y_hi))
    }
}

/// Finds a free centre for a particle of radius `r`, or None after the bounded tries.
#[allow(clippy::too_many_arguments)]
fn place(
    grid: &mut DiskGrid,
    positions: &[Vector2<f64>],
    radii: &[f64],
    r: f64,
    gap: f64,
    zone: &Zone,
    rng: &mut Rng,
    options: &GeneratorOptions,
) -> Option<Vector2<f64>> {
    // A shift moves a little past the contact, so round-off cannot leave a sliver of overlap.
    let margin = 1e-9 * r;
    let reach = r + gap;
    for _ in 0..options.max_attempts {
        let mut p = Vector2::new(
            rng.uniform_in(zone.x_lo, zone.x_hi),
            rng.uniform_in(zone.y_lo, zone.y_hi),
        );
        for shift in 0..=options.max_shifts {
            let mut push = Vector2::zeros();
            let mut conflict = false;
            grid.for_each_near(p, reach, |j| {
                let (cj, rj) = (positions[j as usize], radii[j as usize]);
                let g = surface_gap(p, r, cj, rj);
                if g < gap {
                    conflict = true;
                    let offset = p - cj;
                    let dist = offset.norm();
                    let n = if dist > 0.0 { offset / dist } else { Vector2::new(1.0, 0.0) };
                    push += n * (gap - g + margin);
                }
            });
            if !conflict {
                return Some(p);
            }
            if shift == options.max_shifts {
                break;
            }
            p = zone.clamp(p + push);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const UM: f64 = 1e-6;
    const MM: f64 = 1e-3;

    fn standard(psd: &str, width: f64, seed: u64) -> Specimen {
        let psd = Psd::preset(psd).unwrap();
        generate(width, 0.2 * MM, &psd, 0.5, 50.0 * UM, seed, &GeneratorOptions::default()).unwrap()
    }

    fn check_invariants(s: &Specimen, gap: f64) {
        let tol = 1e-12;
        for (i, (&c, &r)) in s.positions.iter().zip(&s.radii).enumerate() {
            assert!(
                c.x - r >= gap - tol && c.x + r <= s.width - gap + tol,
                "particle {i} crosses a side face"
            );
            assert!(c.y - r >= gap - tol, "particle {i} crosses the bottom");
            assert!(c.y + r <= s.height - s.film + tol, "particle {i} enters the film");
        }
        let close = s.pairs_closer_than(gap - tol);
        assert!(close.is_empty(), "pairs closer than {gap} m: {:?}", &close[..close.len().min(5)]);
    }

    #[test]
    fn standard_specimen_hits_the_content_and_keeps_every_rule() {
        let s = standard("4-32", 1.0 * MM, 1);
        let content = s.area_content();
        assert!((content / 0.5 - 1.0).abs() < 0.005, "content {content}");
        check_invariants(&s, 0.0);
        assert!(s.radii.windows(2).all(|w| w[0] >= w[1]), "placed largest first");
    }

    #[test]
    fn a_minimum_gap_is_kept_to_particles_and_faces() {
        let psd = Psd::preset("4-32").unwrap();
        let opts = GeneratorOptions { min_gap: 1.5 * UM, ..Default::default() };
        let s = generate(0.5 * MM, 0.2 * MM, &psd, 0.4, 50.0 * UM, 5, &opts).unwrap();
        check_invariants(&s, 1.5 * UM);
    }

    #[test]
    fn same_seed_gives_the_same_specimen_bitwise_other_seeds_differ() {
        let a = standard("2-32", 0.5 * MM, 9);
        let b = standard("2-32", 0.5 * MM, 9);
        let c = standard("2-32", 0.5 * MM, 10);
        assert_eq!(a, b);
        assert_ne!(a.positions, c.positions);
    }

    #[test]
    fn unreachable_content_names_the_particle_and_both_contents() {
        let psd = Psd::preset("4-32").unwrap();
        let opts = GeneratorOptions { max_attempts: 50, ..Default::default() };
        // 90 % of the whole area in a zone of 95 %: far beyond any random packing.
        let err = generate(0.3 * MM, 0.2 * MM, &psd, 0.9, 10.0 * UM, 1, &opts)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("content: particle "), "{err}");
        assert!(
            err.contains("could not be placed")
                && err.contains("content reached 0.")
                && err.contains("content asked 0.9000"),
            "{err}"
        );
        let err =
            generate(1.0 * MM, 0.2 * MM, &psd, 0.8, 50.0 * UM, 1, &opts).unwrap_err().to_string();
        assert!(err.starts_with("content: content asked 0.8"), "{err}");
    }

    #[test]
    fn nonsense_inputs_are_rejected_naming_the_parameter() {
        let psd = Psd::preset("4-32").unwrap();
        let d = GeneratorOptions::default();
        let e = |w: f64, h: f64, c: f64, f: f64, o: GeneratorOptions| {
            generate(w, h, &psd, c, f, 0, &o).map(|_| ()).unwrap_err().to_string()
        };
        assert!(e(0.0, 1e-4, 0.5, 0.0, d).starts_with("width: must be a finite value > 0 m"));
        assert!(e(1e-3, f64::NAN, 0.5, 0.0, d).starts_with("height: must be a finite value > 0 m"));
        assert!(e(1e-3, 1e-4, 0.5, -1e-6, d).starts_with("film: must be a finite value >= 0 m"));
        assert!(e(1e-3, 1e-4, 0.5, 1e-4, d).starts_with("film: must be smaller than height"));
        assert!(
            e(1e-3, 1e-4, 1.0, 0.0, d).starts_with("content: must be an area fraction in (0, 1)")
        );
        assert!(
            e(1e-3, 1e-4, 0.0, 0.0, d).starts_with("content: must be an area fraction in (0, 1)")
        );
        assert!(e(1e-3, 1e-4, 0.5, 0.0, GeneratorOptions { min_gap: -1.0, ..d })
            .starts_with("min_gap:"));
        assert!(e(1e-3, 1e-4, 0.5, 0.0, GeneratorOptions { max_shifts: 0, ..d })
            .starts_with("max_shifts:"));
        assert!(e(1e-3, 1e-4, 0.5, 0.0, GeneratorOptions { max_attempts: 0, ..d })
            .starts_with("max_attempts:"));
        assert!(e(20e-6, 1e-3, 0.3, 0.0, d).starts_with("psd: particle 0 (diameter"));
    }
}
