//! Capillary force on a partly dry particle (model.md section 5).
//!
//! Each dry arc [phi1, phi2] of a particle of radius R has half-angle psi = (phi2 - phi1) / 2
//! about the bisector n, which points from the centre into the air. With a zero wetting angle
//! the water pulls the particle into the water (along -n).
//!
//! Two families of loads:
//! - the per-arc spherical caps (`Full`, `PressureOnly`), the paper's spherical assumption;
//!   applied per particle they do not sum to zero over a closed water body;
//! - the balanced load (`Balanced`, the default): the 2D line-tension load of each arc
//!   ([`dry_arc_line_load`]) times one depth per water body ([`body_depth`]). Every meniscus of
//!   radius r = 2 gamma / p balances the pressure on its chord with a tension 2 gamma at its
//!   ends, so these loads sum to zero over every closed water body (docs/model.md).

use nalgebra::Vector2;

/// Which terms of the capillary action are applied to the particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CapillaryModel {
    /// Pressure over the contact circle plus surface tension along the contact line (default).
    Full,
    /// Pressure over the contact circle only (what the paper may have used).
    PressureOnly,
    /// The 2D line-tension load per arc, scaled by one depth per water body: Newton's third
    /// law holds for every closed water body (the default).
    Balanced,
}

impl CapillaryModel {
    /// Parses "balanced", "full" or "pressure_only".
    pub fn parse(name: &str) -> crate::Result<Self> {
        match name {
            "balanced" => Ok(CapillaryModel::Balanced),
            "full" => Ok(CapillaryModel::Full),
            "pressure_only" => Ok(CapillaryModel::PressureOnly),
            other => Err(crate::Error::invalid(
                "forces",
                format!("must be \"balanced\", \"full\" or \"pressure_only\", got {other:?}"),
            )),
        }
    }

    /// The name `parse` reads.
    pub fn name(self) -> &'static str {
        match self {
            CapillaryModel::Balanced => "balanced",
            CapillaryModel::Full => "full",
            CapillaryModel::PressureOnly => "pressure_only",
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
/// end >= start) under a per-arc cap model (`Full` or `PressureOnly`): the cap magnitude along
/// -n, n the arc's bisector. `Balanced` needs the arc's water body: see [`dry_arc_line_load`]
/// and [`body_depth`]; here it is the cap magnitude of `Full`.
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
        CapillaryModel::Full | CapillaryModel::Balanced => {
            cap_force_full(pressure, gamma, radius, psi)
        }
        CapillaryModel::PressureOnly => cap_force_pressure_only(pressure, radius, psi),
    };
    -magnitude * Vector2::new(mid.cos(), mid.sin())
}

/// The 2D load per unit depth (N/m) of one dry arc, docs/model.md "balanced capillary load":
/// the water pressure on the wetted rest of the circle, p R (integral of n over the wetted
/// arc) = -2 p R sin(psi) n, plus the meniscus tension 2 gamma (= p r, Eq. 1) pulling along the
/// surface at both contact points, -4 gamma sin(psi) n:  f = -2 sin(psi) (p R + 2 gamma) n.
pub fn dry_arc_line_load(
    pressure: f64,
    gamma: f64,
    radius: f64,
    start: f64,
    end: f64,
) -> Vector2<f64> {
    if end - start >= std::f64::consts::TAU {
        return Vector2::zeros();
    }
    let psi = 0.5 * (end - start);
    let mid = 0.5 * (start + end);
    -2.0 * psi.sin() * (pressure * radius + 2.0 * gamma) * Vector2::new(mid.cos(), mid.sin())
}

/// The depth (m) that turns an arc's line load into its spherical cap force:
/// cap_force_full = arc_depth x |dry_arc_line_load|, arc_depth = (pi / 2) R sin(psi).
pub fn arc_depth(radius: f64, start: f64, end: f64) -> f64 {
    if end - start >= std::f64::consts::TAU {
        return 0.0;
    }
    std::f64::consts::FRAC_PI_2 * radius * (0.5 * (end - start)).sin()
}

/// Accumulates the depth of one water body: with line loads f_a and arc depths d_a (the caps are
/// d_a |f_a|), the single depth L that gives the body the caps' total magnitude,
/// L sum |f_a| = sum d_a |f_a|, so L = sum d_a |f_a| / sum |f_a| (a load-weighted mean depth).
/// The total pull on a body (what consolidates it) is the paper's; its distribution obeys the
/// balance (the least-squares depth, weights |f_a|^2, is the alternative measured in docs/model.md).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodyDepth {
    weighted: f64,
    weight: f64,
}

impl BodyDepth {
    /// Adds one arc: its line load (N/m) and its arc depth (m).
    pub fn add(&mut self, line_load: Vector2<f64>, depth: f64) {
        let w = line_load.norm();
        self.weighted += depth * w;
        self.weight += w;
    }

    /// The body's depth, m (0 for a body without loaded arcs).
    pub fn depth(&self) -> f64 {
        body_depth(self.weighted, self.weight)
    }
}

/// L = sum d_a |f_a| / sum |f_a| (see [`BodyDepth`]); 0 where no arc carries a load.
pub fn body_depth(weighted: f64, weight: f64) -> f64 {
    if weight > 0.0 {
        weighted / weight
    } else {
        0.0
    }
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
        let f = dry_arc_force(
            CapillaryModel::Full,
            1e4,
            0.07,
            1e-5,
            0.3,
            0.3 + 2.0 * std::f64::consts::PI,
        );
        assert_eq!(f.norm(), 0.0);
    }

    #[test]
    fn line_load_times_arc_depth_is_the_cap_force() {
        let (p, g, r) = (3.0e4, 0.07275, 7.0e-6);
        for (s0, s1) in [(0.2, 1.1), (1.0, 1.0 + std::f64::consts::PI), (-0.5, 4.0)] {
            let f = dry_arc_line_load(p, g, r, s0, s1) * arc_depth(r, s0, s1);
            let cap = dry_arc_force(CapillaryModel::Full, p, g, r, s0, s1);
            assert!((f - cap).norm() <= 1e-12 * cap.norm(), "{f} vs {cap}");
        }
    }

    #[test]
    fn body_depth_gives_the_caps_total_magnitude() {
        // Two arcs of depths 1 and 3 with loads of norms 1 and 2: L = (1 + 6) / 3, and
        // L (1 + 2) = 1 x 1 + 3 x 2, the caps' total.
        let mut d = BodyDepth::default();
        d.add(Vector2::new(1.0, 0.0), 1.0);
        d.add(Vector2::new(0.0, -2.0), 3.0);
        assert!((d.depth() - 7.0 / 3.0).abs() < 1e-15);
        assert_eq!(BodyDepth::default().depth(), 0.0);
    }

    #[test]
    fn parse_rejects_unknown_models_naming_the_parameter() {
        assert_eq!(CapillaryModel::parse("full").ok(), Some(CapillaryModel::Full));
        assert_eq!(CapillaryModel::parse("balanced").ok(), Some(CapillaryModel::Balanced));
        for m in [CapillaryModel::Full, CapillaryModel::PressureOnly, CapillaryModel::Balanced] {
            assert_eq!(CapillaryModel::parse(m.name()).ok(), Some(m));
        }
        let err = CapillaryModel::parse("both").unwrap_err().to_string();
        assert!(err.starts_with("forces:"), "{err}");
    }
}
