//! Capillary force on a partly dry particle (model.md section 5, spherical assumption).
//!
//! Each dry arc [phi1, phi2] of a particle of radius R becomes a spherical cap of half-angle
//! psi = (phi2 - phi1) / 2 about the bisector n, which points from the centre into the air.
//! With a zero wetting angle the water pulls the particle into the water (along -n).

use nalgebra::Vector2;

/// Which terms of the capillary action are applied to the particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CapillaryModel {
    /// Pressure over the contact circle plus surface tension along the contact line (default).
    Full,
    /// Pressure over the contact circle only (what the paper may have used).
    PressureOnly,
}

impl CapillaryModel {
    /// Parses "full" or "pressure_only".
    pub fn parse(name: &str) -> crate::Result<Self> {
        match name {
            "full" => Ok(CapillaryModel::Full),
            "pressure_only" => Ok(CapillaryModel::PressureOnly),
            other => Err(crate::Error::invalid(
                "forces",
                format!("must be \"full\" or \"pressure_only\", got {other:?}"),
            )),
        }
    }
}

/// Magnitude (N) of the full capillary force on one dry cap, model.md section 5:
/// F = pi R sin^2(psi) (p R + 2 gamma). `pressure` Pa, `gamma` N/m, `radius` m, `psi` rad.
pub fn cap_force_full(pressure: f64, gamma: f64, radius: f64, psi: f64) -> f64 {
    let s = psi.sin();
    std::f64::consts::PI * radius * s * s * (pressure * radius + 2.0 * gamma)
}

/// Magnitude (N) of the pressure-only capillary force on one dry cap, model.md section 5:
/// F = p pi R^2 sin^2(psi).
pub fn cap_force_pressure_only(pressure: f64, radius: f64, psi: f64) -> f64 {
    let s = psi.sin();
    pressure * std::f64::consts::PI * radius * radius * s * s
}

/// Force vector (N) of one dry arc from angle `start` to `end` (rad, counter-clockwise,
/// end >= start): the magnitude of the chosen model along -n, n the arc's bisector.
pub fn dry_arc_force(
    model: CapillaryModel,
    pressure: f64,
    gamma: f64,
    radius: f64,
    start: f64,
    end: f64,
) -> Vector2<f64> {
    if end - start >= std::f64::consts::TAU {
        // A particle dry all round: the caps cancel exactly (sin(pi) is not 0 in floats).
        return Vector2::zeros();
    }
    let psi = 0.5 * (end - start);
    let mid = 0.5 * (start + end);
    let magnitude = match model {
        CapillaryModel::Full => cap_force_full(pressure, gamma, radius, psi),
        CapillaryModel::PressureOnly => cap_force_pressure_only(pressure, radius, psi),
    };
    -magnitude * Vector2::new(mid.cos(), mid.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_dry_particle_carries_pressure_over_its_great_circle_plus_tension() {
        // psi = pi/2: the cap is a hemisphere; F = p pi R^2 + 2 pi R gamma, pointing down.
        let (p, g, r) = (4.0e4, 0.07275, 1.0e-5);
        let f = dry_arc_force(CapillaryModel::Full, p, g, r, 0.0, std::f64::consts::PI);
        let expected = p * std::f64::consts::PI * r * r + 2.0 * std::f64::consts::PI * r * g;
        assert!((f.y + expected).abs() < 1e-12 * expected);
        assert!(f.x.abs() < 1e-9 * expected);
        let f = dry_arc_force(CapillaryModel::PressureOnly, p, g, r, 0.0, std::f64::consts::PI);
        assert!((f.y + p * std::f64::consts::PI * r * r).abs() < 1e-12 * expected);
    }

    #[test]
    fn fully_dry_particle_feels_no_net_force() {
        let f = dry_arc_force(CapillaryModel::Full, 1e4, 0.07, 1e-5, 0.3, 0.3 + 2.0 * std::f64::consts::PI);
        assert_eq!(f.norm(), 0.0);
    }

    #[test]
    fn parse_rejects_unknown_models_naming_the_parameter() {
        assert_eq!(CapillaryModel::parse("full").ok(), Some(CapillaryModel::Full));
        let err = CapillaryModel::parse("both").unwrap_err().to_string();
        assert!(err.starts_with("forces:"), "{err}");
    }
}
