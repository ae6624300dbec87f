//! The drying programme (paper 2.1 and 2.3): after relaxation the capillary pressure rises on a
//! pseudo-time scale, p = rate x t; the water front and its capillary forces follow the
//! particles; the run records the pressure - water-loss curve, snapshots, air entry, crack
//! initiation and the end (air at the mold bottom, or p_max).
//!
//! Definitions of the events (docs/drying.md):
//! - air entry: the first step in which air passes a throat between two particles;
//! - crack initiation: the first air entry through a throat between two particles that were
//!   bonded by the inter-particle force when drying began (gap below the interaction cutoff):
//!   the breach has opened a bond, the separation the paper calls crack initiation;
//! - end: air reaches the mold bottom, or the pressure reaches p_max;
//! - refill: the geometric water deficit falls more than `REFILL_TOLERANCE` below the water
//!   evaporated so far (the pressure programme cannot take water back; docs/drying.md);
//! - left the mold: a particle's centre rises above the rim;
//! - local breach: at a curve row, the front's deepest notch below its mean surface level is
//!   at least `BREACH_DEPTH` largest particle diameters deep (`front::Notch`);
//! - first gap, first deep gap: the first curve row whose crack-opening profile has a gap (a
//!   deep one), `cracks::opening`;
//! - sites: entries, gaps and deep gaps merged along the surface (`sites`), and the first
//!   separation of the surface band from each side face.
//!
//! Water accounting: the curve's water loss is the evaporated water, the largest geometric
//! deficit seen so far, which can only grow; the geometric deficit of the current front is a
//! column of its own.

use nalgebra::Vector2;

use crate::cracks::OpeningReference;
use crate::error::{Error, Result};
use crate::evaporation::pressure_for_deficit;
pub use crate::evaporation::{Control, Curing};
use crate::front::{self, EntryEvent, Front, FrontInput, NearPairs, Solid};
use crate::material::Material;
use crate::solver::explicit::Engine;

type V2 = Vector2<f64>;

mod options;
mod recording;
mod records;
mod restart;
mod setup;
mod sites;
mod stepping;
mod watch;

pub use options::*;
pub use records::*;
pub use restart::*;
pub use setup::*;
pub use sites::{entry_sites, EntrySite, FaceSeparation, SITE_SEPARATION};

/// One drying run: the engine, the front that loads it, the programme, and what it records.
pub struct DryingRun {
    engine: Engine,
    options: DryingOptions,
    gamma: f64,
    density_water: f64,
    cutoff: f64,
    radii: Vec<f64>,
    initial_positions: Vec<V2>,
    start_time: f64,
    start_steps: u64,
    pressure: f64,
    front: Option<Front>,
    front_positions: Vec<V2>,
    /// The engine's neighbour pairs by id, and the build they were taken from (the front's
    /// touching pairs at high pressure come from them).
    near_pairs: (Vec<(u32, u32)>, Option<u64>),
    front_pressure: f64,
    steps_since_front: u64,
    next_curve_pressure: f64,
    last_row_step: Option<u64>,
    record_queue: Vec<f64>,
    rows: Vec<CurveRow>,
    snapshots: Vec<Snapshot>,
    entries: Vec<Entry>,
    air_entry: Option<usize>,
    crack: Option<usize>,
    end: Option<End>,
    /// Water evaporated so far, kg/m^2 (the largest geometric deficit seen).
    evaporated: f64,
    /// A refill is in progress (reported once until the deficit is back at `evaporated`).
    refilling: bool,
    refills: Vec<Refill>,
    departed: Vec<bool>,
    departures: Vec<Departure>,
    /// Largest particle speed over the run, m/s.
    max_speed: f64,
    /// Column width of the front's air profile (half the smallest diameter) and the breach
    /// depth (`BREACH_DEPTH` x the largest diameter), m.
    notch_column: f64,
    breach_depth: f64,
    breach: Option<Breach>,
    /// The crack-opening measure's reference (the state drying began from), the largest
    /// diameter (m), every gap site and deep-gap site, and the first separation from the left
    /// and the right face (`sites`).
    opening: OpeningReference,
    d_max: f64,
    gap_sites: Vec<GapEvent>,
    deep_gap_sites: Vec<GapEvent>,
    face_separations: [Option<FaceSeparation>; 2],
    /// Evaporation control: the target deficit is `schedule.1 + schedule.2 x (t - schedule.0)`
    /// (real time t s, kg/m^2, kg/m^2/s): evaporation, or water added while rewetting.
    schedule: (f64, f64, f64),
    /// A rewetting in progress: (real time it began s, pressure then Pa, deficit then kg/m^2).
    rewetting: Option<(f64, f64, f64)>,
    /// The deficit of the last row (curve rows every `CURVE_EVERY_WATER`).
    next_curve_water: f64,
    /// The deficit the last front was solved for, kg/m^2.
    front_target: f64,
    rewets: Vec<Rewet>,
    /// Fronts built by the evaporation control's searches (accepted or not).
    search_evaluations: u64,
    /// Deficit jumps (Haines jumps) resolved by the evaporation control: (pressure Pa, step).
    jumps: Vec<(f64, u64)>,
    /// The implicit scheme's pressure programme (`solver::implicit`), when it drives the run.
    implicit: Option<Box<crate::solver::implicit::ImplicitDriver>>,
    /// Movie frames every so many Pa (`None`: no movie), the next frame's pressure, the step
    /// of the last frame and the frames not yet taken.
    movie_every: Option<f64>,
    next_frame_pressure: f64,
    last_frame_step: Option<u64>,
    frames: Vec<Frame>,
}

impl DryingRun {
    /// Starts drying from the engine's current (relaxed) state at p = 0.
    pub fn new(engine: Engine, material: &Material, mut options: DryingOptions) -> Result<Self> {
        options.validate()?;
        if engine.particles().is_empty() {
            return Err(Error::invalid("specimen", "has no particles: there is nothing to dry"));
        }
        options.record_at.sort_by(f64::total_cmp);
        options.record_at.dedup();
        let positions = engine.in_input_order(&engine.particles().position);
        let radii = engine.in_input_order(&engine.particles().radius);
        let start_time = engine.time();
        let start_steps = engine.stats().steps;
        let n = radii.len();
        let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let opening =
            OpeningReference::new(&positions, &radii, engine.width(), engine.law().cutoff())?;
        let mut run = DryingRun {
            cutoff: engine.law().cutoff(),
            engine,
            gamma: material.surface_tension,
            density_water: material.density_water,
            radii,
            initial_positions: positions.clone(),
            start_time,
            start_steps,
            pressure: 0.0,
            front: None,
            front_positions: positions,
            near_pairs: (Vec::new(), None),
            front_pressure: 0.0,
            steps_since_front: 0,
            next_curve_pressure: 0.0,
            last_row_step: None,
            record_queue: options.record_at.iter().rev().copied().collect(),
            rows: Vec::new(),
            snapshots: Vec::new(),
            entries: Vec::new(),
            air_entry: None,
            crack: None,
            end: None,
            evaporated: 0.0,
            refilling: false,
            refills: Vec::new(),
            departed: vec![false; n],
            departures: Vec::new(),
            max_speed: 0.0,
            notch_column: r_min,
            breach_depth: BREACH_DEPTH * 2.0 * r_max,
            breach: None,
            opening,
            d_max: 2.0 * r_max,
            gap_sites: Vec::new(),
            deep_gap_sites: Vec::new(),
            face_separations: [None; 2],
            schedule: (
                0.0,
                0.0,
                match options.programme.control {
                    Control::Evaporation { rate } => rate,
                    Control::Pressure => 0.0,
                },
            ),
            rewetting: None,
            search_evaluations: 0,
            next_curve_water: 0.0,
            front_target: 0.0,
            rewets: Vec::new(),
            jumps: Vec::new(),
            implicit: None,
            movie_every: None,
            next_frame_pressure: 0.0,
            last_frame_step: None,
            frames: Vec::new(),
            options,
        };
        run.record_if_due(true);
        Ok(run)
    }

    /// As [`DryingRun::new`], with the implicit scheme (`solver::implicit`) instead of the
    /// explicit ramp: pressure steps, each solved to equilibrium, recorded as the ramp's steps.
    pub fn new_implicit(
        engine: Engine,
        material: &Material,
        options: DryingOptions,
        implicit: crate::solver::implicit::ImplicitOptions,
    ) -> Result<Self> {
        use crate::solver::implicit::{ImplicitDriver, Truss};
        if options.programme.control != Control::Pressure {
            return Err(Error::invalid(
                "solver",
                "the implicit scheme steps the pressure: it needs control = \"pressure\"",
            ));
        }
        if material.friction > 0.0 {
            // Its truss solves for equilibrium states; a tangential history has no place there.
            return Err(Error::invalid(
                "friction",
                format!(
                    "the implicit scheme models frictionless central forces; friction = {} needs \
                     the explicit scheme (solver scheme = \"explicit\") or friction = 0",
                    material.friction
                ),
            ));
        }
        let weights = match engine.options().effects.gravity {
            true => engine
                .in_input_order(&engine.particles().radius)
                .iter()
                .map(|&r| crate::forces::gravity::buoyant_weight(material, r))
                .collect(),
            false => Vec::new(),
        };
        let truss = Truss::new(
            engine.law().clone(),
            engine.in_input_order(&engine.particles().radius),
            engine.width(),
            options.height,
            material.surface_tension,
            options.capillary,
            weights,
        );
        let driver = ImplicitDriver::new(truss, implicit)?;
        let mut run = DryingRun::new(engine, material, options)?;
        run.implicit = Some(Box::new(driver));
        Ok(run)
    }

    /// The implicit scheme's driver, when it drives the run.
    pub fn implicit(&self) -> Option<&crate::solver::implicit::ImplicitDriver> {
        self.implicit.as_deref()
    }

    /// Pressure at which the run stops, Pa.
    pub fn p_max(&self) -> f64 {
        self.options.p_max
    }

    /// The next requested snapshot pressure not yet reached, Pa.
    pub fn next_record_pressure(&self) -> Option<f64> {
        self.record_queue.last().copied()
    }

    /// Pressure of the current state, Pa.
    pub fn pressure(&self) -> f64 {
        self.pressure
    }
    pub fn engine(&self) -> &Engine {
        &self.engine
    }
    pub fn front(&self) -> Option<&Front> {
        self.front.as_ref()
    }
    pub fn end(&self) -> Option<End> {
        self.end
    }
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }
    pub fn air_entry(&self) -> Option<&Entry> {
        self.air_entry.map(|i| &self.entries[i])
    }
    pub fn crack(&self) -> Option<&Entry> {
        self.crack.map(|i| &self.entries[i])
    }
    pub fn refills(&self) -> &[Refill] {
        &self.refills
    }
    /// Particles whose centre rose above the rim, in the order it happened.
    pub fn departures(&self) -> &[Departure] {
        &self.departures
    }
    /// The local breach, if the front has had a notch `BREACH_DEPTH` d_max deep.
    pub fn breach(&self) -> Option<&Breach> {
        self.breach.as_ref()
    }
    /// The first curve row with a gap of the opening profile (docs/drying.md).
    pub fn first_gap(&self) -> Option<&GapEvent> {
        sites::first_of_sites(&self.gap_sites)
    }
    /// The first curve row with a deep gap.
    pub fn first_deep_gap(&self) -> Option<&GapEvent> {
        sites::first_of_sites(&self.deep_gap_sites)
    }
    /// The crack-opening measure's reference.
    pub fn opening_reference(&self) -> &OpeningReference {
        &self.opening
    }
    /// Largest particle speed over the run so far, m/s.
    pub fn max_speed(&self) -> f64 {
        self.max_speed
    }
    /// Water evaporated so far, kg/m^2 (under evaporation control: net of the water added).
    pub fn evaporated(&self) -> f64 {
        self.evaporated
    }
    /// Fronts built by the evaporation control's pressure searches.
    pub fn search_evaluations(&self) -> u64 {
        self.search_evaluations
    }
    pub fn rewets(&self) -> &[Rewet] {
        &self.rewets
    }
    /// Deficit jumps resolved by the evaporation control: (pressure Pa, step).
    pub fn jumps(&self) -> &[(f64, u64)] {
        &self.jumps
    }
    /// Real time since drying began, s.
    pub fn real_time(&self) -> f64 {
        self.pseudo_time() * self.options.programme.time_acceleration
    }
    /// Under evaporation control, the water deficit the control asks for now, kg/m^2.
    pub(super) fn target_deficit(&self) -> Option<f64> {
        match self.options.programme.control {
            Control::Pressure => None,
            Control::Evaporation { .. } => {
                let (t0, d0, slope) = self.schedule;
                Some(d0 + slope * (self.real_time() - t0))
            }
        }
    }
    /// Curve rows recorded since the last call.
    pub fn take_rows(&mut self) -> Vec<CurveRow> {
        std::mem::take(&mut self.rows)
    }
    /// Snapshots taken since the last call.
    pub fn take_snapshots(&mut self) -> Vec<Snapshot> {
        std::mem::take(&mut self.snapshots)
    }
    /// Records a movie frame whenever the pressure has risen by `every` Pa (`None`: none), from
    /// the next step on. A frame holds the positions and the last front (it builds none, so a
    /// movie changes no result).
    pub fn set_movie_every(&mut self, every: Option<f64>) -> Result<()> {
        if let Some(e) = every {
            crate::error::require_positive("movie_every", e, "Pa")?;
        }
        self.movie_every = every;
        Ok(())
    }
    /// Movie frames recorded since the last call.
    pub fn take_frames(&mut self) -> Vec<Frame> {
        std::mem::take(&mut self.frames)
    }
    /// Steps taken since drying began.
    pub fn steps(&self) -> u64 {
        self.engine.stats().steps - self.start_steps
    }
    /// Pseudo time since drying began, s.
    pub fn pseudo_time(&self) -> f64 {
        self.engine.time() - self.start_time
    }
}
