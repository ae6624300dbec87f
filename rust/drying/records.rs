//! What a drying run records: curve rows, air entries, refills, departures, rewettings, the end
//! and snapshots (SI units; docs/drying.md).

use nalgebra::Vector2;

use crate::cracks::{LayerStress, Opening};
use crate::front::{EntryEvent, Front};

type V2 = Vector2<f64>;

/// A rewetting of the surface (controlled curing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rewet {
    /// Step at which the rewetting ended.
    pub step: u64,
    /// Real time at which it began, s.
    pub time: f64,
    /// How long it took, real s.
    pub duration: f64,
    /// Pressure before and after, Pa.
    pub pressure_before: f64,
    pub pressure_after: f64,
    /// Water added, kg/m^2.
    pub water_added: f64,
}

/// One row of the curve (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveRow {
    pub pressure: f64,
    /// Water evaporated so far per unit top area, kg/m^2: never decreases.
    pub water_loss: f64,
    /// `water_loss` less the bleeding film, kg/m^2.
    pub water_loss_without_film: f64,
    pub pseudo_time: f64,
    pub steps: u64,
    pub max_unbalanced_force: f64,
    pub front_evaluations: u64,
    /// The geometric water deficit of the current front (initial water less the water it
    /// holds), kg/m^2; it falls where a rearrangement shrinks the air region (a refill).
    pub water_deficit: f64,
    /// Largest particle speed at this step, m/s.
    pub max_speed: f64,
    /// Particles whose centre is above the rim.
    pub above_rim: u64,
    /// Real time, s (pseudo time x the time acceleration).
    pub real_time: f64,
    /// Depth of the deepest notch of the air front below its mean surface level, m
    /// (`front::Notch`; 0 before the first front).
    pub notch_depth: f64,
    /// Largest opening of the surface band along the mold, m (`cracks::Opening::largest`; NaN
    /// in a mold too narrow for a cut).
    pub crack_opening: f64,
    /// Gaps of the opening profile, and how many of them are deep.
    pub gaps: u64,
    pub deep_gaps: u64,
    /// K0 = sigma_xx / sigma_yy of the skeleton's top band (`cracks::stress`; NaN unloaded).
    pub stress_ratio: f64,
    /// Widest closed throat on the front, m (`Front::widest_throat`; NaN where none can open).
    pub widest_throat: f64,
    /// Separation of the surface band from the left and the right face, m.
    pub face_opening_left: f64,
    pub face_opening_right: f64,
}

/// The first curve row with a gap of the opening profile (or a deep one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapEvent {
    /// Pressure of the row, Pa.
    pub pressure: f64,
    pub step: u64,
    /// The gap's cut, its opening and the deep band's opening there, m.
    pub x: f64,
    pub opening: f64,
    pub deep_opening: f64,
}

/// The local breach (the paper's Fig. 4): a notch of the air front reaching deeper than
/// `BREACH_DEPTH` largest particle diameters below the mean surface level.
pub const BREACH_DEPTH: f64 = 1.0;

/// The first curve row at which the front's notch was at least `BREACH_DEPTH` d_max deep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breach {
    /// Pressure of the row, Pa.
    pub pressure: f64,
    pub step: u64,
    /// Notch depth, m, and its lowest air point, m.
    pub depth: f64,
    pub position: V2,
}

/// Relative fall of the geometric water deficit below the evaporated water that is reported as
/// a refill event.
pub const REFILL_TOLERANCE: f64 = 0.005;

/// The geometric deficit fell below the evaporated water (the pressure programme refilled pores).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refill {
    /// Pressure of the step, Pa.
    pub pressure: f64,
    pub step: u64,
    /// Water evaporated and the geometric deficit, kg/m^2.
    pub evaporated: f64,
    pub deficit: f64,
    /// Where: the centre (m) of the particle that moved most since the previous front.
    pub position: V2,
}

/// A particle's centre rose above the rim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Departure {
    pub particle: usize,
    /// Pressure of the step, Pa.
    pub pressure: f64,
    pub step: u64,
    /// Its centre, m.
    pub position: V2,
}

/// Air passed a throat during the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    pub event: EntryEvent,
    /// Pressure of the step in which it was seen, Pa.
    pub step_pressure: f64,
    pub step: u64,
    /// Gap of the throat when drying began, m (`None` for a face or rim throat).
    pub initial_gap: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndReason {
    AirReachedBottom,
    MaxPressure,
    TimeLimit,
}

impl EndReason {
    pub fn name(self) -> &'static str {
        match self {
            EndReason::AirReachedBottom => "air_reached_bottom",
            EndReason::MaxPressure => "p_max",
            EndReason::TimeLimit => "time_max",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct End {
    pub reason: EndReason,
    pub pressure: f64,
    pub step: u64,
}

/// The state at one of the requested pressures.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// The requested pressure, Pa.
    pub requested: f64,
    /// The pressure of the step taken, Pa.
    pub pressure: f64,
    pub positions: Vec<V2>,
    /// Capillary forces applied, N (zero at p = 0).
    pub forces: Vec<V2>,
    /// The front, `None` at p = 0 (flat water at the rim).
    pub front: Option<Front>,
    /// The opening profile of the surface band.
    pub opening: Opening,
    /// The skeleton stress by layer, bottom first (the last is the top band).
    pub stress: Vec<LayerStress>,
    /// The sites open by then: air entry, gap and deep gap (`DryingRun::entry_sites`, ...).
    pub entry_sites: Vec<super::EntrySite>,
    pub gap_sites: Vec<GapEvent>,
    pub deep_gap_sites: Vec<GapEvent>,
}

/// A movie frame: the arrangement and the last front at a pressure (SI units).
#[derive(Debug, Clone)]
pub struct Frame {
    /// Pressure of the step, Pa.
    pub pressure: f64,
    /// Water evaporated so far, kg/m^2.
    pub water_loss: f64,
    pub step: u64,
    /// Particle centres in input order, m.
    pub positions: Vec<V2>,
    /// The last front built (`None` before the first).
    pub front: Option<Front>,
}
