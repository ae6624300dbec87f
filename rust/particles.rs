//! Particle storage as a structure of arrays. Index i is the particle's place in the arrays;
//! `id[i]` is its stable identity (the engine never reorders, so id = input order).

use nalgebra::Vector2;

use crate::error::{Error, Result};
use crate::material::Material;

#[derive(Debug, Clone, PartialEq)]
pub struct Particles {
    /// Centres, m.
    pub position: Vec<Vector2<f64>>,
    /// Central-difference velocities v(t - dt/2), m/s.
    pub velocity: Vec<Vector2<f64>>,
    /// Resultant of every non-damping force at the current positions, N.
    pub force: Vec<Vector2<f64>>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Masses of the equivalent spheres (paper 2.2), kg.
    pub mass: Vec<f64>,
    /// 1 / mass, 1/kg.
    pub inverse_mass: Vec<f64>,
    /// Stable particle ids.
    pub id: Vec<u64>,
}

impl Particles {
    /// Particles at rest from centres (m) and radii (m); masses from the solid density.
    pub fn new(positions: &[Vector2<f64>], radii: &[f64], material: &Material) -> Result<Self> {
        if positions.len() != radii.len() {
            return Err(Error::invalid(
                "radii",
                format!(
                    "must have one radius per position: {} positions, {} radii",
                    positions.len(),
                    radii.len()
                ),
            ));
        }
        for (i, p) in positions.iter().enumerate() {
            if !p.x.is_finite() || !p.y.is_finite() {
                return Err(Error::invalid(
                    "positions",
                    format!("particle {i} has a non-finite centre ({}, {}) m", p.x, p.y),
                ));
            }
        }
        for (i, &r) in radii.iter().enumerate() {
            if !r.is_finite() || r <= 0.0 {
                return Err(Error::invalid(
                    "radii",
                    format!("particle {i}: radius must be a finite value > 0 m, got {r}"),
                ));
            }
        }
        let mass: Vec<f64> = radii.iter().map(|&r| material.particle_mass(r)).collect();
        let n = positions.len();
        Ok(Particles {
            position: positions.to_vec(),
            velocity: vec![Vector2::zeros(); n],
            force: vec![Vector2::zeros(); n],
            radius: radii.to_vec(),
            inverse_mass: mass.iter().map(|m| 1.0 / m).collect(),
            mass,
            id: (0..n as u64).collect(),
        })
    }

    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// The smallest mass, kg (m_min of Eq. 8); infinite for no particles.
    pub fn min_mass(&self) -> f64 {
        self.mass.iter().copied().fold(f64::INFINITY, f64::min)
    }

    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// Largest distance between corresponding points of two equally long arrays, m.
pub fn max_displacement(a: &[Vector2<f64>], b: &[Vector2<f64>]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p - q).norm_squared()).fold(0.0, f64::max).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masses_are_spheres_and_ids_follow_input_order() {
        let m = Material::fly_ash();
        let p =
            Particles::new(&[Vector2::new(0.0, 0.0), Vector2::new(1e-5, 0.0)], &[1e-6, 2e-6], &m)
                .unwrap();
        assert_eq!(p.id, vec![0, 1]);
        let expected = 2300.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-18;
        assert!((p.mass[0] - expected).abs() < 1e-12 * expected);
        assert_eq!(p.min_mass(), p.mass[0]);
        assert!((p.inverse_mass[1] * p.mass[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_radii_and_mismatched_lengths() {
        let m = Material::fly_ash();
        assert!(matches!(
            Particles::new(&[Vector2::zeros()], &[0.0], &m),
            Err(Error::InvalidInput { .. })
        ));
        assert!(matches!(
            Particles::new(&[Vector2::zeros()], &[], &m),
            Err(Error::InvalidInput { .. })
        ));
        assert!(matches!(
            Particles::new(&[Vector2::new(f64::NAN, 0.0)], &[1e-6], &m),
            Err(Error::InvalidInput { .. })
        ));
    }
}
