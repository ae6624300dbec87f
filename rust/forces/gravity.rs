//! Gravity with buoyancy (model.md section 3): the submerged weight of the equivalent sphere.

use crate::material::Material;

/// Buoyant weight (rho_s - rho_w) (4/3) pi R^3 g of a particle of radius `radius` (m), N,
/// acting in -y.
#[inline]
pub fn buoyant_weight(material: &Material, radius: f64) -> f64 {
    material.buoyant_weight_density() * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)
}

/// Potential energy of the buoyant weight at height `y` (m), J.
#[inline]
pub fn gravity_potential(weight: f64, y: f64) -> f64 {
    weight * y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buoyant_weight_is_mass_times_reduced_gravity() {
        let m = Material::fly_ash();
        let r = 8e-6;
        let expected = m.particle_mass(r) * m.gravity * (1.0 - m.density_water / m.density_solid);
        assert!((buoyant_weight(&m, r) - expected).abs() < 1e-13 * expected);
    }
}
