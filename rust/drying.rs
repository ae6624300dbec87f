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
//!   at least `BREACH_DEPTH` largest particle diameters deep (`front::Notch`).
//!
//! Water accounting: the curve's water loss is the evaporated water, the largest geometric
//! deficit seen so far, which can only grow; the geometric deficit of the current front is a
//! column of its own.

use nalgebra::Vector2;

use crate::error::{Error, Result};
use crate::evaporation::pressure_for_deficit;
pub use crate::evaporation::{Control, Curing};
use crate::front::{self, EntryEvent, Front, FrontInput, Solid};
use crate::material::Material;
use crate::solver::explicit::Engine;

type V2 = Vector2<f64>;

mod options;
mod records;
mod restart;
mod setup;

pub use options::*;
pub use records::*;
pub use restart::*;
pub use setup::*;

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

    /// Records an equilibrium that a solver found by itself at `pressure` (Pa): the particles at
    /// rest at `positions` (input order, m), the front there and the air entries seen on the way,
    /// `steps` counted as steps and `fronts` as front evaluations; then rows, snapshots and the
    /// end as a step of the ramp records them.
    pub(crate) fn settle(
        &mut self,
        pressure: f64,
        positions: &[V2],
        front: Option<Front>,
        entries: &[EntryEvent],
        steps: u64,
        fronts: u64,
    ) -> Result<()> {
        self.engine.place(positions, pressure / self.options.rate, steps)?;
        self.pressure = pressure;
        for event in entries {
            self.note_entry(*event, pressure);
        }
        if let Some(front) = front {
            self.account_water(&front, positions, pressure);
            self.engine.set_external_forces(&front.forces)?;
            for _ in 0..fronts {
                self.engine.record_front_evaluation();
            }
            self.front_positions = positions.to_vec();
            self.front_pressure = pressure;
            self.front = Some(front);
        }
        self.record_if_due(false);
        if self.front.as_ref().is_some_and(|f| f.reached_bottom) {
            self.finish(EndReason::AirReachedBottom);
        } else if pressure >= self.options.p_max {
            self.finish(EndReason::MaxPressure);
        }
        Ok(())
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
    fn target_deficit(&self) -> Option<f64> {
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

    /// Advances at most `max_steps` steps; returns true when the run has ended.
    pub fn advance(&mut self, max_steps: u64) -> Result<bool> {
        let pool = self.engine.pool();
        match pool {
            Some(pool) => pool.install(|| self.advance_here(max_steps)),
            None => self.advance_here(max_steps),
        }
    }

    fn advance_here(&mut self, max_steps: u64) -> Result<bool> {
        if let Some(mut driver) = self.implicit.take() {
            // `max_steps` is the implicit scheme's iteration budget for this call.
            let done = driver.advance(self, max_steps);
            self.implicit = Some(driver);
            return done;
        }
        for _ in 0..max_steps {
            if self.end.is_some() {
                return Ok(true);
            }
            self.step()?;
        }
        Ok(self.end.is_some())
    }

    fn front_due(&self, pressure: f64, force: bool) -> bool {
        if force || self.front.is_none() {
            return true;
        }
        match self.options.front_update {
            FrontUpdate::EveryStep => true,
            FrontUpdate::EveryKSteps(k) => self.steps_since_front >= k,
            FrontUpdate::Displacement(tol) => {
                let risen = match self.target_deficit() {
                    Some(target) => target > self.front_target * (1.0 + FRONT_PRESSURE_TOLERANCE),
                    None => pressure > self.front_pressure * (1.0 + FRONT_PRESSURE_TOLERANCE),
                };
                risen || max_displacement(&self.current_positions(), &self.front_positions) > tol
            }
        }
    }

    /// Particle centres in input order, m.
    pub fn current_positions(&self) -> Vec<V2> {
        self.engine.in_input_order(&self.engine.particles().position)
    }

    /// The front's view of the mold and particles at `positions` (input order, m).
    fn front_input<'a>(&'a self, positions: &'a [V2]) -> FrontInput<'a> {
        FrontInput {
            positions,
            radii: &self.radii,
            width: self.engine.width(),
            height: self.options.height,
        }
    }

    fn rebuild_front(&mut self, pressure: f64) -> Result<()> {
        let positions = self.current_positions();
        let input = self.front_input(&positions);
        let front = front::compute(
            &input,
            pressure,
            self.gamma,
            self.options.capillary,
            self.front.as_ref(),
        )?;
        self.account_water(&front, &positions, pressure);
        let entries = front.entry_events.clone();
        self.accept_front(front, positions, pressure, &entries)
    }

    /// Makes `front` the current one: its forces act, its entries are noted.
    fn accept_front(
        &mut self,
        front: Front,
        positions: Vec<V2>,
        pressure: f64,
        entries: &[EntryEvent],
    ) -> Result<()> {
        self.engine.set_external_forces(&front.forces)?;
        self.engine.record_front_evaluation();
        self.front_positions = positions;
        self.front_pressure = pressure;
        self.steps_since_front = 0;
        for event in entries {
            self.note_entry(*event, pressure);
        }
        self.front = Some(front);
        Ok(())
    }

    /// Evaporation control: the pressure whose front holds the water that is left (`target` the
    /// deficit, kg/m^2); false if even p_max holds more water than that.
    fn solve_front(&mut self, target: f64) -> Result<bool> {
        let positions = self.current_positions();
        let input = self.front_input(&positions);
        let (gamma, model, rho) = (self.gamma, self.options.capillary, self.density_water);
        let mut evaluate =
            |p: f64, prev: Option<&Front>| front::compute(&input, p, gamma, model, prev);
        let deficit = |f: &Front| f.water_loss(rho);
        let guess = if self.pressure > 0.0 { self.pressure } else { EVAPORATION_P_MIN };
        let found = pressure_for_deficit(
            &mut evaluate,
            &deficit,
            target,
            guess,
            self.front.as_ref(),
            EVAPORATION_P_MIN,
            self.options.p_max,
        )?;
        let Some(found) = found else { return Ok(false) };
        self.search_evaluations += found.evaluations as u64;
        for &p in &found.jumps {
            self.jumps.push((p, self.steps()));
        }
        self.pressure = found.pressure;
        self.evaporated = target;
        self.front_target = target;
        self.accept_front(found.front, positions, found.pressure, &found.entry_events)?;
        if let Some(curing) = self.options.programme.curing {
            self.cure(curing)?;
        }
        Ok(true)
    }

    /// Controlled curing: rewetting starts when the pressure reaches the threshold and ends when
    /// it has fallen to `rewet_to`. While it lasts, water is added at the surface at
    /// `curing.rewet_rate` instead of evaporating. The refilling rule: the drainage marks are
    /// cleared when it starts, so every pore the front leaves to water refills.
    fn cure(&mut self, curing: Curing) -> Result<()> {
        let now = self.real_time();
        match self.rewetting {
            None if self.pressure >= curing.threshold => {
                self.rewetting = Some((now, self.pressure, self.evaporated));
                self.schedule = (now, self.evaporated, -curing.rewet_rate);
                self.push_row();
                let positions = self.current_positions();
                let input = self.front_input(&positions);
                let front = front::compute(
                    &input,
                    self.pressure,
                    self.gamma,
                    self.options.capillary,
                    None,
                )?;
                let p = self.pressure;
                self.accept_front(front, positions, p, &[])?;
            }
            Some((start, before, deficit)) if self.pressure <= curing.rewet_to => {
                self.rewetting = None;
                let Control::Evaporation { rate } = self.options.programme.control else {
                    return Ok(());
                };
                self.schedule = (now, self.evaporated, rate);
                self.rewets.push(Rewet {
                    step: self.steps(),
                    time: start,
                    duration: now - start,
                    pressure_before: before,
                    pressure_after: self.pressure,
                    water_added: (deficit - self.evaporated).max(0.0),
                });
                self.push_row();
            }
            _ => {}
        }
        Ok(())
    }

    /// Evaporated water never decreases; a deficit that falls below it is a refill.
    fn account_water(&mut self, front: &Front, positions: &[V2], pressure: f64) {
        let deficit = front.water_loss(self.density_water);
        if deficit >= self.evaporated {
            self.evaporated = deficit;
            self.refilling = false;
        } else if !self.refilling && deficit < (1.0 - REFILL_TOLERANCE) * self.evaporated {
            self.refilling = true;
            let moved = positions
                .iter()
                .zip(&self.front_positions)
                .enumerate()
                .max_by(|a, b| {
                    (a.1 .0 - a.1 .1).norm_squared().total_cmp(&(b.1 .0 - b.1 .1).norm_squared())
                })
                .map_or(V2::zeros(), |(_, (p, _))| *p);
            self.refills.push(Refill {
                pressure,
                step: self.steps(),
                evaporated: self.evaporated,
                deficit,
                position: moved,
            });
        }
    }

    /// Records the particles whose centre rose above the rim since the last call, and the
    /// largest speed; returns (largest speed now, particles above the rim).
    fn watch_particles(&mut self) -> (f64, u64) {
        let p = self.engine.particles();
        let height = self.options.height;
        let mut speed2: f64 = 0.0;
        let mut above = 0;
        let mut newly = Vec::new();
        for k in 0..p.len() {
            speed2 = speed2.max(p.velocity[k].norm_squared());
            if p.position[k].y > height {
                above += 1;
                let id = p.id[k] as usize;
                if !self.departed[id] {
                    newly.push((id, p.position[k]));
                }
            }
        }
        newly.sort_by_key(|&(id, _)| id);
        for (id, position) in newly {
            self.departed[id] = true;
            self.departures.push(Departure {
                particle: id,
                pressure: self.pressure,
                step: self.steps(),
                position,
            });
        }
        let speed = speed2.sqrt();
        self.max_speed = self.max_speed.max(speed);
        (speed, above)
    }

    fn note_entry(&mut self, event: EntryEvent, step_pressure: f64) {
        let initial_gap = match event.throat {
            [Solid::Particle(i), Solid::Particle(j)] => Some(
                (self.initial_positions[i] - self.initial_positions[j]).norm()
                    - self.radii[i]
                    - self.radii[j],
            ),
            _ => None,
        };
        let index = self.entries.len();
        self.entries.push(Entry { event, step_pressure, step: self.steps(), initial_gap });
        if let Some(gap) = initial_gap {
            if self.air_entry.is_none() {
                self.air_entry = Some(index);
            }
            if self.crack.is_none() && gap < self.cutoff {
                self.crack = Some(index);
            }
        }
    }

    fn step(&mut self) -> Result<()> {
        if let Some(target) = self.target_deficit() {
            return self.step_evaporation(target);
        }
        let pressure = self.options.rate * self.pseudo_time();
        self.pressure = pressure;
        let row_due = pressure >= self.next_curve_pressure;
        let snapshot_due = self.record_queue.last().is_some_and(|&p| pressure >= p);
        if pressure > 0.0 && self.front_due(pressure, row_due || snapshot_due) {
            self.rebuild_front(pressure)?;
        }
        self.record_if_due(false);
        if let Some(front) = &self.front {
            if front.reached_bottom {
                self.finish(EndReason::AirReachedBottom);
                return Ok(());
            }
        }
        if pressure >= self.options.p_max {
            self.finish(EndReason::MaxPressure);
            return Ok(());
        }
        self.engine.step()?;
        self.steps_since_front += 1;
        self.watch_particles();
        Ok(())
    }

    fn step_evaporation(&mut self, target: f64) -> Result<()> {
        let row_due = target >= self.next_curve_water;
        let snapshot_due = self.record_queue.last().is_some_and(|&p| self.pressure >= p);
        if target > 0.0
            && self.front_due(self.pressure, row_due || snapshot_due)
            && !self.solve_front(target)?
        {
            self.pressure = self.options.p_max;
            self.finish(EndReason::MaxPressure);
            return Ok(());
        }
        self.record_if_due(false);
        if self.front.as_ref().is_some_and(|f| f.reached_bottom) {
            self.finish(EndReason::AirReachedBottom);
            return Ok(());
        }
        if self.options.programme.time_max.is_some_and(|t| self.real_time() >= t) {
            self.finish(EndReason::TimeLimit);
            return Ok(());
        }
        self.engine.step()?;
        self.steps_since_front += 1;
        self.watch_particles();
        Ok(())
    }

    fn finish(&mut self, reason: EndReason) {
        self.end = Some(End { reason, pressure: self.pressure, step: self.steps() });
        if self.last_row_step != Some(self.steps()) {
            self.push_row();
        }
        if self.snapshots.last().map(|s| s.pressure) != Some(self.pressure) {
            self.push_snapshot(self.pressure);
        }
        if self.movie_every.is_some() && self.last_frame_step != Some(self.steps()) {
            self.push_frame();
        }
    }

    fn push_frame(&mut self) {
        self.last_frame_step = Some(self.steps());
        self.frames.push(Frame {
            pressure: self.pressure,
            water_loss: self.evaporated,
            step: self.steps(),
            positions: self.current_positions(),
            front: self.front.clone(),
        });
    }

    fn record_if_due(&mut self, initial: bool) {
        let water_due = self.target_deficit().is_some() && self.evaporated >= self.next_curve_water;
        if initial || self.pressure >= self.next_curve_pressure || water_due {
            self.push_row();
            let every = self.options.curve_every;
            self.next_curve_pressure = ((self.pressure / every).floor() + 1.0) * every;
            self.next_curve_water =
                ((self.evaporated / CURVE_EVERY_WATER).floor() + 1.0) * CURVE_EVERY_WATER;
        }
        while let Some(&requested) = self.record_queue.last() {
            if self.pressure < requested {
                break;
            }
            self.record_queue.pop();
            self.push_snapshot(requested);
        }
        if let Some(every) = self.movie_every {
            if self.pressure >= self.next_frame_pressure {
                self.push_frame();
                self.next_frame_pressure = ((self.pressure / every).floor() + 1.0) * every;
            }
        }
    }

    fn push_row(&mut self) {
        self.last_row_step = Some(self.steps());
        let deficit = self.front.as_ref().map_or(0.0, |f| f.water_loss(self.density_water));
        let (max_speed, above_rim) = self.watch_particles();
        let notch = self.front.as_ref().map(|f| f.notch(self.notch_column));
        let notch_depth = notch.map_or(0.0, |n| n.depth);
        if let Some(n) = notch.filter(|n| self.breach.is_none() && n.depth >= self.breach_depth) {
            self.breach = Some(Breach {
                pressure: self.pressure,
                step: self.steps(),
                depth: n.depth,
                position: n.position,
            });
        }
        self.rows.push(CurveRow {
            pressure: self.pressure,
            water_loss: self.evaporated,
            water_loss_without_film: self.evaporated - self.density_water * self.options.film,
            pseudo_time: self.pseudo_time(),
            steps: self.steps(),
            max_unbalanced_force: self.engine.max_unbalanced_force(),
            front_evaluations: self.engine.stats().front_evaluations,
            water_deficit: deficit,
            max_speed,
            above_rim,
            real_time: self.real_time(),
            notch_depth,
        });
    }

    fn push_snapshot(&mut self, requested: f64) {
        let forces = match &self.front {
            Some(f) => f.forces.clone(),
            None => vec![V2::zeros(); self.radii.len()],
        };
        self.snapshots.push(Snapshot {
            requested,
            pressure: self.pressure,
            positions: self.current_positions(),
            forces,
            front: self.front.clone(),
        });
    }
}
