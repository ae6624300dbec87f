//! What a drying run is asked to do: the front-update policy, the pressure ramp or evaporation
//! control, time scales, curing, what to record (docs/drying.md).

use super::{Control, Curing};
use crate::error::{require_non_negative, require_positive, Error, Result};
use crate::forces::capillary::CapillaryModel;

/// When the water front (and with it the capillary forces) is rebuilt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrontUpdate {
    /// Every step: the reference.
    EveryStep,
    /// Every k steps; the forces of the last front are held in between.
    EveryKSteps(u64),
    /// When a particle has moved more than this distance (m) since the last front, or the
    /// pressure has risen by more than `FRONT_PRESSURE_TOLERANCE` (relative) since then.
    Displacement(f64),
}

/// Relative pressure rise that triggers a front rebuild under [`FrontUpdate::Displacement`].
pub const FRONT_PRESSURE_TOLERANCE: f64 = 0.01;

#[derive(Debug, Clone, PartialEq)]
pub struct DryingOptions {
    /// Pressure rate on the pseudo-time scale, Pa/s (paper: 1e8 = 1e5 kPa/s).
    pub rate: f64,
    /// Pressure at which the run stops if air has not reached the bottom, Pa.
    pub p_max: f64,
    pub front_update: FrontUpdate,
    pub capillary: CapillaryModel,
    /// Pressure between two curve rows, Pa.
    pub curve_every: f64,
    /// Pressures at which snapshots are taken, Pa.
    pub record_at: Vec<f64>,
    /// Rim height H (initial water level), m.
    pub height: f64,
    /// Bleeding-film thickness, m (only for the water loss without film).
    pub film: f64,
    /// What drives the drying, the time scales, curing.
    pub programme: Programme,
}

/// The loading programme beyond the pressure ramp: evaporation control, the real time scale and
/// controlled curing (docs/drying.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Programme {
    pub control: Control,
    /// Real seconds per second of pseudo time (> 0): real time = pseudo time x this. Under
    /// evaporation control the water leaves at rate x this per pseudo second.
    pub time_acceleration: f64,
    /// Rewet the surface at a threshold pressure (evaporation control only).
    pub curing: Option<Curing>,
    /// End the run at this real time, s (`None`: no limit; needed with curing).
    pub time_max: Option<f64>,
}

impl Default for Programme {
    fn default() -> Self {
        Programme {
            control: Control::Pressure,
            time_acceleration: 1.0,
            curing: None,
            time_max: None,
        }
    }
}

/// Pressure by which the automatic time scale makes evaporation control take the ramp's pseudo
/// time, Pa (the observables' water-loss pressure).
pub const AUTO_TIME_REFERENCE_PRESSURE: f64 = 40e3;
/// Depth of the surface layer that drains by that pressure, in units of the specimen height.
pub const AUTO_TIME_SURFACE_FRACTION: f64 = 0.05;
/// A run whose pseudo time to [`AUTO_TIME_REFERENCE_PRESSURE`] exceeds the ramp's by more than
/// this factor is flagged as far costlier than the pressure ramp.
pub const COSTLY_TIME_SCALE_FACTOR: f64 = 100.0;

/// The real seconds per pseudo second that make evaporation control cost about what the
/// pressure ramp costs. The ramp reaches 40 kPa after p / `ramp_rate` pseudo seconds, having
/// lost about rho_w (film + 0.05 H) of water (kg/m^2: the film and a surface layer; Table 1's
/// 0.0293 / 0.0578 / 0.0870 / 0.1158 kg/m^2 at H = 0.1-0.4 mm lie within 3 % of it). The
/// evaporation at `evaporation_rate` (kg/m^2 per real s) then takes the same pseudo time.
pub fn auto_time_acceleration(
    height: f64,
    film: f64,
    density_water: f64,
    evaporation_rate: f64,
    ramp_rate: f64,
) -> f64 {
    let water = density_water * (film + AUTO_TIME_SURFACE_FRACTION * height);
    let pseudo_time = AUTO_TIME_REFERENCE_PRESSURE / ramp_rate;
    water / (evaporation_rate * pseudo_time)
}

/// Water between two curve rows under evaporation control, kg/m^2 (rows also come every
/// `curve_every` Pa of pressure rise).
pub const CURVE_EVERY_WATER: f64 = 1e-4;
/// Lowest pressure the evaporation control searches, Pa.
pub const EVAPORATION_P_MIN: f64 = 1e-3;

impl DryingOptions {
    pub fn validate(&self) -> Result<()> {
        require_positive("drying.rate", self.rate, "Pa/s")?;
        require_positive("drying.p_max", self.p_max, "Pa")?;
        require_positive("drying.curve_every", self.curve_every, "Pa")?;
        require_positive("height", self.height, "m")?;
        require_non_negative("film", self.film, "m")?;
        if self.film >= self.height {
            return Err(Error::invalid(
                "film",
                format!("must be below the height {} m, got {} m", self.height, self.film),
            ));
        }
        match self.front_update {
            FrontUpdate::EveryKSteps(0) => {
                return Err(Error::invalid("front.every_k_steps", "must be at least 1"));
            }
            FrontUpdate::Displacement(d) => require_positive("front.displacement", d, "m")?,
            _ => {}
        }
        for &p in &self.record_at {
            require_non_negative("drying.record_at", p, "Pa")?;
        }
        let g = &self.programme;
        require_positive(
            "evaporation.time_acceleration",
            g.time_acceleration,
            "real s per pseudo s",
        )?;
        if let Control::Evaporation { rate } = g.control {
            require_positive("evaporation.rate", rate, "kg/m^2/s")?;
        }
        if let Some(t) = g.time_max {
            require_positive("drying.time_max", t, "s")?;
        }
        if let Some(c) = g.curing {
            if g.control == Control::Pressure {
                return Err(Error::invalid("curing", "needs drying.control = \"evaporation\" (under pressure control the pressure cannot fall)"));
            }
            let unit = if c.relative_to_entry { "(fraction of the entry pressure)" } else { "Pa" };
            require_positive("curing.threshold", c.threshold, unit)?;
            require_positive("curing.rewet_to", c.rewet_to, unit)?;
            require_positive("curing.rewet_rate", c.rewet_rate, "kg/m^2/s")?;
            if c.relative_to_entry && c.threshold > 1.0 {
                return Err(Error::invalid(
                    "curing.threshold",
                    format!(
                        "relative to the entry pressure it must be at most 1 (air enters at 1), got {}",
                        c.threshold
                    ),
                ));
            }
            if c.rewet_to >= c.threshold {
                return Err(Error::invalid(
                    "curing.rewet_to",
                    format!(
                        "must lie below the threshold {} {unit}, got {} {unit}",
                        c.threshold, c.rewet_to
                    ),
                ));
            }
            if g.time_max.is_none() {
                return Err(Error::invalid(
                    "drying.time_max",
                    "is needed with curing (a cured specimen dries for ever)",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_automatic_time_scale_gives_the_ramps_pseudo_time_for_table_1s_water() {
        // Fig. 4's specimen at 0.5 kg/m^2/h: ~1e6, the value the evaporation example was tuned to.
        let a = auto_time_acceleration(0.2e-3, 50e-6, 1000.0, 0.5 / 3600.0, 1e8);
        assert!((a / 1.08e6 - 1.0).abs() < 1e-3, "{a:e}");
        // The water of Table 1's heights (film H / 4) within 4 % of the estimate.
        for (h, loss) in [(0.1e-3, 0.0293), (0.2e-3, 0.0578), (0.3e-3, 0.0870), (0.4e-3, 0.1158)] {
            let water = 1000.0 * (0.25 * h + AUTO_TIME_SURFACE_FRACTION * h);
            assert!((water / loss - 1.0).abs() < 0.04, "H = {h}: {water} vs {loss}");
        }
        // Twice the rate, half the scale; a faster ramp, a larger scale.
        let b = auto_time_acceleration(0.2e-3, 50e-6, 1000.0, 1.0 / 3600.0, 1e8);
        assert!((a / b - 2.0).abs() < 1e-12);
        assert!(auto_time_acceleration(0.2e-3, 50e-6, 1000.0, 0.5 / 3600.0, 1e9) > a);
    }
}
