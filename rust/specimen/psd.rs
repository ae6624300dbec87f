//! Particle size distributions by area content per size class (paper Table 2).
//!
//! A class holds the particles with diameters in [d_min, d_max] and a fraction of the total
//! particle area. Within a class the area is spread uniformly in log(d) (model.md section 2): the
//! number density is then proportional to d^-3, so that each octave of a class carries the same
//! area, like a straight line of the class on a log-scale sieve curve.

use std::f64::consts::PI;

use crate::error::{Error, Result};
use crate::rng::Rng;

/// Particle diameters d_min..d_max (m) carrying `area_fraction` of the particle area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeClass {
    pub d_min: f64,
    pub d_max: f64,
    pub area_fraction: f64,
}

/// A particle size distribution: non-overlapping classes whose area fractions add up to 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    classes: Vec<SizeClass>,
    name: Option<String>,
}

/// Names of the Table 2 presets (particle diameters in µm).
pub const PRESET_NAMES: [&str; 3] = ["2-64", "2-32", "4-32"];

/// How far the area fractions may miss 1 in sum (round-off of percentages typed by hand).
const FRACTION_SUM_TOLERANCE: f64 = 1e-6;

/// Area of a disk of diameter `d`, m^2 (unit depth: the 2D area of a particle).
pub fn disk_area(d: f64) -> f64 {
    0.25 * PI * d * d
}

/// Diameter of the disk of area `area`.
fn disk_diameter(area: f64) -> f64 {
    (4.0 * area / PI).sqrt()
}

impl Psd {
    /// Validated user classes (diameters in m). Classes may come in any order; they must not
    /// overlap, each needs 0 < d_min <= d_max and an area fraction in (0, 1], and the fractions
    /// must add up to 1.
    pub fn new(classes: Vec<SizeClass>) -> Result<Psd> {
        if classes.is_empty() {
            return Err(Error::invalid(
                "classes",
                "at least one size class (d_min, d_max, area_fraction) is needed",
            ));
        }
        for (i, c) in classes.iter().enumerate() {
            if !c.d_min.is_finite() || c.d_min <= 0.0 {
                return Err(Error::invalid(
                    "classes",
                    format!("class {i}: d_min must be a finite diameter > 0 m, got {}", c.d_min),
                ));
            }
            if !c.d_max.is_finite() || c.d_max < c.d_min {
                return Err(Error::invalid(
                    "classes",
                    format!(
                        "class {i}: d_max must be a finite diameter >= d_min = {} m, got {}",
                        c.d_min, c.d_max
                    ),
                ));
            }
            if !c.area_fraction.is_finite() || c.area_fraction <= 0.0 || c.area_fraction > 1.0 {
                return Err(Error::invalid(
                    "classes",
                    format!("class {i}: area_fraction must lie in (0, 1], got {} (give fractions, not percent)", c.area_fraction),
                ));
            }
        }
        let sum: f64 = classes.iter().map(|c| c.area_fraction).sum();
        if (sum - 1.0).abs() > FRACTION_SUM_TOLERANCE {
            return Err(Error::invalid(
                "classes",
                format!("the area fractions must add up to 1 (within {FRACTION_SUM_TOLERANCE:e}), they add up to {sum}"),
            ));
        }
        let mut sorted = classes;
        sorted.sort_by(|a, b| a.d_min.total_cmp(&b.d_min).then(a.d_max.total_cmp(&b.d_max)));
        for pair in sorted.windows(2) {
            if pair[1].d_min < pair[0].d_max {
                return Err(Error::invalid(
                    "classes",
                    format!(
                        "size classes must not overlap: [{}, {}] m and [{}, {}] m do",
                        pair[0].d_min, pair[0].d_max, pair[1].d_min, pair[1].d_max
                    ),
                ));
            }
        }
        Ok(Psd { classes: sorted, name: None })
    }

    /// A Table 2 preset: "2-64", "2-32" or "4-32" (diameter range in µm).
    pub fn preset(name: &str) -> Result<Psd> {
        const UM: f64 = 1e-6;
        let percent: &[(f64, f64, f64)] = match name {
            "2-64" => &[(2.0, 4.0, 11.84), (4.0, 8.0, 14.29), (8.0, 16.0, 16.05), (16.0, 32.0, 22.73), (32.0, 64.0, 35.09)],
            "2-32" => &[(2.0, 4.0, 18.24), (4.0, 8.0, 22.01), (8.0, 16.0, 24.73), (16.0, 32.0, 35.02)],
            "4-32" => &[(4.0, 8.0, 26.93), (8.0, 16.0, 30.24), (16.0, 32.0, 42.83)],
            other => {
                return Err(Error::invalid(
                    "psd",
                    format!("unknown size distribution preset {other:?}; known: \"2-64\", \"2-32\", \"4-32\" (Table 2)"),
                ))
            }
        };
        let classes = percent
            .iter()
            .map(|&(lo, hi, p)| SizeClass {
                d_min: lo * UM,
                d_max: hi * UM,
                area_fraction: p / 100.0,
            })
            .collect();
        let mut psd = Psd::new(classes)?;
        psd.name = Some(name.to_string());
        Ok(psd)
    }

    /// The classes, smallest diameters first.
    pub fn classes(&self) -> &[SizeClass] {
        &self.classes
    }

    /// The preset name, if this is a preset.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// Smallest diameter any particle can have, m.
    pub fn d_min(&self) -> f64 {
        self.classes[0].d_min
    }

    /// Largest diameter any particle can have, m.
    pub fn d_max(&self) -> f64 {
        self.classes[self.classes.len() - 1].d_max
    }

    /// Mean particle area of a class under the area-uniform-in-log(d) rule, m^2; bounds the
    /// particle count before any memory is spent.
    fn mean_particle_area(c: &SizeClass) -> f64 {
        if c.d_max <= c.d_min * (1.0 + 1e-12) {
            return disk_area(c.d_min);
        }
        // E[d^2] for the density ~ d^-3 on [d_min, d_max]: ln(d_max/d_min) / ((d_min^-2 - d_max^-2) / 2).
        let e_d2 = (c.d_max / c.d_min).ln() / (0.5 * (c.d_min.powi(-2) - c.d_max.powi(-2)));
        0.25 * PI * e_d2
    }

    /// Expected number of particles for a total particle area (m^2).
    pub fn expected_count(&self, total_area: f64) -> f64 {
        self.classes
            .iter()
            .map(|c| c.area_fraction * total_area / Self::mean_particle_area(c))
            .sum()
    }

    /// Draws particle diameters (m) whose areas add up to `total_area` (m^2), largest first.
    ///
    /// Classes are filled from the largest down. Within a class, diameters are drawn with density
    /// ~ d^-3 (area uniform in log d) while they fit the class's target area; the particle that
    /// would overshoot is replaced by the one whose area fills the target exactly, if that diameter
    /// is still inside the class, else the remainder (less than one particle of d_min) is carried to
    /// the next smaller class. So each class's area misses its share by less than one particle of
    /// its own or the next larger class's d_min, and the total by less than one particle of the
    /// smallest d_min.
    pub fn draw_diameters(&self, total_area: f64, rng: &mut Rng) -> Vec<f64> {
        let mut diameters = Vec::new();
        let mut carry = 0.0;
        for c in self.classes.iter().rev() {
            let target = c.area_fraction * total_area + carry;
            let mut filled = 0.0;
            loop {
                let d = sample_diameter(c, rng.uniform());
                let a = disk_area(d);
                if filled + a <= target {
                    diameters.push(d);
                    filled += a;
                    continue;
                }
                let d_last = disk_diameter(target - filled);
                if d_last >= c.d_min {
                    diameters.push(d_last);
                    filled += disk_area(d_last);
                }
                break;
            }
            carry = (target - filled).max(0.0);
        }
        diameters.sort_by(|a, b| b.total_cmp(a));
        diameters
    }
}

/// Inverse of the cumulative number distribution ~ d^-3 on [d_min, d_max] at `u` in [0, 1):
/// d = (d_min^-2 - u (d_min^-2 - d_max^-2))^-1/2. Only arithmetic and sqrt, so bitwise the same on
/// every IEEE-754 machine.
pub fn sample_diameter(c: &SizeClass, u: f64) -> f64 {
    let inv_lo = 1.0 / (c.d_min * c.d_min);
    let inv_hi = 1.0 / (c.d_max * c.d_max);
    let d = 1.0 / (inv_lo - u * (inv_lo - inv_hi)).sqrt();
    d.clamp(c.d_min, c.d_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    const UM: f64 = 1e-6;

    #[test]
    fn presets_match_table_2() {
        let p = Psd::preset("2-64").unwrap();
        assert_eq!(p.classes().len(), 5);
        assert_eq!(p.d_min(), 2.0 * UM);
        assert_eq!(p.d_max(), 64.0 * UM);
        assert!((p.classes()[4].area_fraction - 0.3509).abs() < 1e-12);
        let p = Psd::preset("4-32").unwrap();
        for (c, share) in p.classes().iter().zip([0.2693, 0.3024, 0.4283]) {
            assert!((c.area_fraction - share).abs() < 1e-12);
        }
        assert!((Psd::preset("2-32").unwrap().classes()[0].area_fraction - 0.1824).abs() < 1e-12);
        assert_eq!(p.name(), Some("4-32"));
    }

    #[test]
    fn bad_classes_are_rejected_naming_the_problem() {
        let c = |lo: f64, hi: f64, f: f64| SizeClass { d_min: lo, d_max: hi, area_fraction: f };
        let msg = |r: Result<Psd>| r.unwrap_err().to_string();
        assert!(msg(Psd::new(vec![])).contains("at least one size class"));
        assert!(msg(Psd::new(vec![c(0.0, 1e-6, 1.0)]))
            .contains("d_min must be a finite diameter > 0 m"));
        assert!(msg(Psd::new(vec![c(2e-6, 1e-6, 1.0)]))
            .contains("d_max must be a finite diameter >= d_min"));
        assert!(msg(Psd::new(vec![c(1e-6, 2e-6, f64::NAN)]))
            .contains("area_fraction must lie in (0, 1]"));
        assert!(msg(Psd::new(vec![c(1e-6, 2e-6, 0.5), c(2e-6, 4e-6, 0.4)]))
            .contains("must add up to 1"));
        assert!(msg(Psd::new(vec![c(1e-6, 3e-6, 0.5), c(2e-6, 4e-6, 0.5)]))
            .contains("must not overlap"));
        assert!(msg(Psd::preset("1-2")).starts_with("psd: unknown size distribution preset"));
    }

    #[test]
    fn sampling_spreads_the_area_uniformly_in_log_d() {
        // Independent check: with the area uniform in log d, the lower and upper half of the class
        // in log d (here [4, 5.657] and [5.657, 8] µm) carry the same area.
        let class = SizeClass { d_min: 4.0 * UM, d_max: 8.0 * UM, area_fraction: 1.0 };
        let split = (32.0f64).sqrt() * UM;
        let mut rng = Rng::new(3);
        let (mut low, mut high) = (0.0, 0.0);
        for _ in 0..400_000 {
            let d = sample_diameter(&class, rng.uniform());
            assert!((class.d_min..=class.d_max).contains(&d));
            if d < split {
                low += disk_area(d)
            } else {
                high += disk_area(d)
            }
        }
        let ratio = low / high;
        assert!((ratio - 1.0).abs() < 0.01, "area ratio low/high half = {ratio}");
        assert_eq!(sample_diameter(&class, 0.0), class.d_min);
    }

    #[test]
    fn drawn_areas_hit_each_class_and_the_total() {
        let psd = Psd::preset("2-64").unwrap();
        let total = 0.5 * 2e-3 * 0.2e-3;
        let d = psd.draw_diameters(total, &mut Rng::new(11));
        assert!(d.windows(2).all(|w| w[0] >= w[1]), "largest first");
        let sum: f64 = d.iter().map(|&x| disk_area(x)).sum();
        assert!(
            total - sum >= 0.0 && total - sum < disk_area(psd.d_min()),
            "total {sum} of {total}"
        );
        let classes = psd.classes();
        for (k, c) in classes.iter().enumerate() {
            let got: f64 = d
                .iter()
                .filter(|&&x| x >= c.d_min && (x < c.d_max || k + 1 == classes.len()))
                .map(|&x| disk_area(x))
                .sum();
            let bound = disk_area(classes.get(k + 1).map_or(c.d_min, |n| n.d_min).max(c.d_min));
            assert!(
                (got - c.area_fraction * total).abs() <= bound,
                "class {k}: {got} vs {}",
                c.area_fraction * total
            );
        }
        let expected = psd.expected_count(total);
        assert!(
            (d.len() as f64 / expected - 1.0).abs() < 0.05,
            "{} particles, expected about {expected}",
            d.len()
        );
    }
}
