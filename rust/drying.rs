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
//! - end: air reaches the mold bottom, or the pressure reaches p_max.

use nalgebra::Vector2;

use crate::error::{require_non_negative, require_positive, Error, Result};
use crate::forces::capillary::CapillaryModel;
use crate::front::{self, EntryEvent, Front, FrontInput, Solid};
use crate::material::Material;
use crate::solver::explicit::{Engine, EngineOptions};

type V2 = Vector2<f64>;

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
}

impl DryingOptions {
    pub fn validate(&self) -> Result<()> {
        require_positive("rate", self.rate, "Pa/s")?;
        require_positive("p_max", self.p_max, "Pa")?;
        require_positive("curve_every", self.curve_every, "Pa")?;
        require_positive("height", self.height, "m")?;
        require_non_negative("film", self.film, "m")?;
        if self.film >= self.height {
            return Err(Error::invalid("film", format!("must be below the height {} m, got {} m", self.height, self.film)));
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
        Ok(())
    }
}

/// One row of the curve (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveRow {
    pub pressure: f64,
    pub water_loss: f64,
    pub water_loss_without_film: f64,
    pub pseudo_time: f64,
    pub steps: u64,
    pub max_unbalanced_force: f64,
    pub front_evaluations: u64,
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
}

impl EndReason {
    pub fn name(self) -> &'static str {
        match self {
            EndReason::AirReachedBottom => "air_reached_bottom",
            EndReason::MaxPressure => "p_max",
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
}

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
    /// The implicit scheme's pressure programme (`solver::implicit`), when it drives the run.
    implicit: Option<Box<crate::solver::implicit::ImplicitDriver>>,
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
            implicit: None,
            options,
        };
        run.record_if_due(true);
        Ok(run)
    }

    /// As [`DryingRun::new`], with the implicit scheme (`solver::implicit`) instead of the
    /// explicit ramp: pressure steps, each solved to equilibrium, recorded as the ramp's steps.
    pub fn new_implicit(engine: Engine, material: &Material, options: DryingOptions, implicit: crate::solver::implicit::ImplicitOptions) -> Result<Self> {
        use crate::solver::implicit::{ImplicitDriver, Truss};
        let weights = match engine.options().effects.gravity {
            true => engine.in_input_order(&engine.particles().radius).iter().map(|&r| crate::forces::gravity::buoyant_weight(material, r)).collect(),
            false => Vec::new(),
        };
        let truss = Truss::new(engine.law().clone(), engine.in_input_order(&engine.particles().radius), engine.width(), options.height, material.surface_tension, options.capillary, weights);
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
    pub(crate) fn settle(&mut self, pressure: f64, positions: &[V2], front: Option<Front>, entries: &[EntryEvent], steps: u64, fronts: u64) -> Result<()> {
        self.engine.place(positions, pressure / self.options.rate, steps)?;
        self.pressure = pressure;
        for event in entries {
            self.note_entry(*event, pressure);
        }
        if let Some(front) = front {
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
    /// Curve rows recorded since the last call.
    pub fn take_rows(&mut self) -> Vec<CurveRow> {
        std::mem::take(&mut self.rows)
    }
    /// Snapshots taken since the last call.
    pub fn take_snapshots(&mut self) -> Vec<Snapshot> {
        std::mem::take(&mut self.snapshots)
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
                pressure > self.front_pressure * (1.0 + FRONT_PRESSURE_TOLERANCE)
                    || max_displacement(&self.current_positions(), &self.front_positions) > tol
            }
        }
    }

    /// Particle centres in input order, m.
    pub fn current_positions(&self) -> Vec<V2> {
        self.engine.in_input_order(&self.engine.particles().position)
    }

    fn rebuild_front(&mut self, pressure: f64) -> Result<()> {
        let positions = self.current_positions();
        let input = FrontInput {
            positions: &positions,
            radii: &self.radii,
            width: self.engine.width(),
            height: self.options.height,
        };
        let front = front::compute(&input, pressure, self.gamma, self.options.capillary, self.front.as_ref())?;
        self.engine.set_external_forces(&front.forces)?;
        self.engine.record_front_evaluation();
        self.front_positions = positions;
        self.front_pressure = pressure;
        self.steps_since_front = 0;
        for event in &front.entry_events {
            self.note_entry(*event, pressure);
        }
        self.front = Some(front);
        Ok(())
    }

    fn note_entry(&mut self, event: EntryEvent, step_pressure: f64) {
        let initial_gap = match event.throat {
            [Solid::Particle(i), Solid::Particle(j)] => Some(
                (self.initial_positions[i] - self.initial_positions[j]).norm() - self.radii[i] - self.radii[j],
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
    }

    fn record_if_due(&mut self, initial: bool) {
        if initial || self.pressure >= self.next_curve_pressure {
            self.push_row();
            let every = self.options.curve_every;
            self.next_curve_pressure = ((self.pressure / every).floor() + 1.0) * every;
        }
        while let Some(&requested) = self.record_queue.last() {
            if self.pressure < requested {
                break;
            }
            self.record_queue.pop();
            self.push_snapshot(requested);
        }
    }

    fn push_row(&mut self) {
        self.last_row_step = Some(self.steps());
        let (water_loss, without_film) = match &self.front {
            Some(f) => (f.water_loss(self.density_water), f.water_loss_without_film(self.density_water, self.options.film)),
            None => (0.0, -self.density_water * self.options.film),
        };
        self.rows.push(CurveRow {
            pressure: self.pressure,
            water_loss,
            water_loss_without_film: without_film,
            pseudo_time: self.pseudo_time(),
            steps: self.steps(),
            max_unbalanced_force: self.engine.max_unbalanced_force(),
            front_evaluations: self.engine.stats().front_evaluations,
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

/// A fresh engine at rest at the relaxed engine's positions, for drying with `options`.
/// Relaxation runs with its own (heavier) damping; drying starts from rest with the scene's.
/// Without a skin in `options`, the drying takes `DRYING_SKIN_FACTOR` x the cutoff.
pub fn drying_engine(relaxed: &Engine, material: &Material, mut options: EngineOptions) -> Result<Engine> {
    let positions = relaxed.in_input_order(&relaxed.particles().position);
    let radii = relaxed.in_input_order(&relaxed.particles().radius);
    options.skin = options.skin.or(Some(DRYING_SKIN_FACTOR * relaxed.law().cutoff()));
    Engine::with_law(&positions, &radii, relaxed.width(), material, relaxed.law().clone(), options)
}

/// Default Verlet skin of the drying engine, in units of the force cutoff (the relaxation keeps
/// the engine's default, `solver::explicit::DEFAULT_SKIN_FACTOR` = 0.25). The skin changes the
/// work, never the numbers (`docs/engine.md`). Drying moves the surface particles far more than
/// the relaxation does: in the standard run 3 um instead of 1.5 um cut the neighbour rebuilds
/// from 3532 to 1244 and the drying's wall time from 30.4-32.0 s to 28.9 s, with bitwise the same
/// curve and positions, while the relaxation alone is faster with the thinner skin.
pub const DRYING_SKIN_FACTOR: f64 = 0.5;

/// Default damping of the relaxation, 1/s. The generator's packings touch (gap 0), where the
/// Eq. 5 parabola stores enough energy to throw a small particle ~0.1 mm at the drying damping
/// (1e5 1/s); 2e6 1/s keeps the relaxation close to quasi-static (docs/drying.md, measured).
pub const DEFAULT_RELAX_DAMPING: f64 = 2.0e6;

/// Default Eq. 8 beta of the relaxation. The relaxation is overdamped (alpha dt ~ 0.1), so its
/// path hardly depends on the step: 0.2 instead of the drying's 0.1 halves its steps and moved
/// the standard case's water loss at 40 kPa by -0.17 % (docs/drying.md, measured).
pub const DEFAULT_RELAX_BETA: f64 = 0.2;

/// The engine options of the relaxation: the drying's, with the relaxation's own damping
/// (1/s) and Eq. 8 beta, and no capillary forces.
pub fn relaxation_engine_options(drying: &EngineOptions, damping: f64, beta: f64) -> Result<EngineOptions> {
    require_non_negative("relax_damping", damping, "1/s")?;
    if !(beta > 0.0 && beta <= 1.0) {
        return Err(Error::invalid("relax_beta", format!("must lie in (0, 1] (Eq. 8), got {beta}")));
    }
    let effects = crate::solver::Effects { capillary: false, ..drying.effects };
    Ok(EngineOptions { damping, beta, effects, ..drying.clone() })
}

/// Largest distance between corresponding points of two equally long arrays, m.
pub fn max_displacement(a: &[V2], b: &[V2]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p - q).norm_squared()).fold(0.0, f64::max).sqrt()
}
