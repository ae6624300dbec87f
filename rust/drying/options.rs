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

/// Water between two curve rows under evaporation control, kg/m^2 (rows also come every
/// `curve_every` Pa of pressure rise).
pub const CURVE_EVERY_WATER: f64 = 1e-4;
/// Lowest pressure the evaporation control searches, Pa.
pub const EVAPORATION_P_MIN: f64 = 1e-3;

impl DryingOptions {
    pub fn validate(&self) -> Result<()> {
        require_positive("rate", self.rate, "Pa/s")?;
        require_positive("p_max", self.p_max, "Pa")?;
        require_positive("curve_every", self.curve_every, "Pa")?;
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
                return Err(Error::invalid("front_update", "every k steps needs k >= 1"));
            }
            FrontUpdate::Displacement(d) => require_positive("front_update", d, "m")?,
            _ => {}
        }
        for &p in &self.record_at {
            require_non_negative("record_at", p, "Pa")?;
        }
        let g = &self.programme;
        require_positive("time_acceleration", g.time_acceleration, "real s per pseudo s")?;
        if let Control::Evaporation { rate } = g.control {
            require_positive("evaporation_rate", rate, "kg/m^2/s")?;
        }
        if let Some(t) = g.time_max {
            require_positive("time_max", t, "s")?;
        }
        if let Some(c) = g.curing {
            if g.control == Control::Pressure {
                return Err(Error::invalid("curing", "needs control = \"evaporation\" (under pressure control the pressure cannot fall)"));
            }
            require_positive("curing.threshold", c.threshold, "Pa")?;
            require_positive("curing.rewet_to", c.rewet_to, "Pa")?;
            require_positive("curing.rewet_rate", c.rewet_rate, "kg/m^2/s")?;
            if c.rewet_to >= c.threshold {
                return Err(Error::invalid(
                    "curing.rewet_to",
                    format!(
                        "must lie below the threshold {} Pa, got {} Pa",
                        c.threshold, c.rewet_to
                    ),
                ));
            }
            if g.time_max.is_none() {
                return Err(Error::invalid(
                    "time_max",
                    "is needed with curing (a cured specimen dries for ever)",
                ));
            }
        }
        Ok(())
    }
}
