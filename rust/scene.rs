//! A scene run end to end: the stage machine of a drying simulation. A specimen (positions,
//! radii, mold width) and a material relax at zero capillary pressure (paper 3.2,
//! `solver::relax` on `solver::explicit`), then dry (`drying::DryingRun`, the explicit ramp or
//! the implicit scheme's pressure steps). Both stages advance in chunks of steps, so a caller
//! (the Python binding, a test, a benchmark) can report progress, stop on Ctrl-C and write a
//! restart file between chunks; a run continued in chunks takes the same steps with the same
//! numbers as one that never stopped.
//!
//! ```no_run
//! use drysusp::scene::{SceneOptions, SceneRun};
//! # fn demo(positions: &[nalgebra::Vector2<f64>], radii: &[f64], width: f64) -> drysusp::Result<()> {
//! let material = drysusp::Material::fly_ash();
//! let mut run = SceneRun::new(positions, radii, width, &material, SceneOptions::default())?;
//! let mut rows = Vec::new();
//! let relaxation = run.run(2000, |run| {
//!     if let Some(drying) = run.drying_mut() {
//!         rows.extend(drying.take_rows());
//!     }
//!     Ok::<(), drysusp::Error>(())
//! })?;
//! # Ok(()) }
//! ```

use nalgebra::Vector2;

use crate::drying::{drying_engine, relaxation_engine_options, DryingRun};
use crate::error::{Error, Result};
use crate::forces::InterparticleLaw;
use crate::material::Material;
use crate::solver::explicit::{Engine, EngineOptions};
use crate::solver::relax::{RelaxOptions, RelaxProgress, RelaxReport, Relaxation};

mod options;
mod restart;
#[cfg(test)]
mod tests;

pub use options::*;

type V2 = Vector2<f64>;

/// Steps between two chances for the caller (progress, Ctrl-C) during relaxation.
pub const RELAX_CHUNK: u64 = 2000;

enum Stage {
    /// The relaxing engine, the relaxation in progress (between chunks; `None` before it began
    /// or once it has ended) and the progress of one read from a restart file, applied when the
    /// relaxation next advances.
    Relaxing {
        engine: Box<Engine>,
        relaxation: Option<Relaxation>,
        pending: Option<Vec<u8>>,
    },
    Drying(Box<DryingRun>),
    /// Only while a stage is being replaced.
    Empty,
}

/// Which stage a scene run is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StageName {
    Relaxing,
    Drying,
}

impl StageName {
    pub fn name(self) -> &'static str {
        match self {
            StageName::Relaxing => "relaxing",
            StageName::Drying => "drying",
        }
    }
}

/// A scene run: relaxation, then drying.
pub struct SceneRun {
    stage: Stage,
    material: Material,
    options: SceneOptions,
    radii: Vec<f64>,
    /// What the run is built from (`crate::restart::fingerprint`), checked by `restore`.
    fingerprint: u64,
}

impl SceneRun {
    /// A run of the particles at `positions` (m) with `radii` (m) in a mold `width` m wide
    /// (rim height and film in `options.drying`). Validates every option before any work.
    pub fn new(
        positions: &[V2],
        radii: &[f64],
        width: f64,
        material: &Material,
        options: SceneOptions,
    ) -> Result<Self> {
        let law = InterparticleLaw::new(material)?;
        Self::with_law(positions, radii, width, material, law, options)
    }

    /// As [`SceneRun::new`] with the force law already built from `material`.
    pub fn with_law(
        positions: &[V2],
        radii: &[f64],
        width: f64,
        material: &Material,
        law: InterparticleLaw,
        options: SceneOptions,
    ) -> Result<Self> {
        options.validate()?;
        // The drying engine's options are checked here, before any work; it is built when
        // drying starts, from the relaxed state.
        Engine::with_law(positions, radii, width, material, law.clone(), options.engine.clone())?;
        let relax_engine = relaxation_engine_options(
            &options.engine,
            options.relaxation.damping,
            options.relaxation.beta,
        )?;
        let engine = Engine::with_law(positions, radii, width, material, law, relax_engine)?;
        let fingerprint = fingerprint(positions, radii, width, material, &options);
        Ok(SceneRun {
            stage: Stage::Relaxing { engine: Box::new(engine), relaxation: None, pending: None },
            material: material.clone(),
            options,
            radii: radii.to_vec(),
            fingerprint,
        })
    }

    /// Relaxes with the scene's stopping rule (`options.relaxation.stop`): see
    /// [`SceneRun::relax_with`].
    pub fn relax<E: From<Error>>(
        &mut self,
        budget: u64,
        between: impl FnMut(&RelaxProgress) -> std::result::Result<(), E>,
    ) -> std::result::Result<Option<RelaxReport>, E> {
        let stop = self.options.relaxation.stop;
        self.relax_with(stop, budget, between)
    }

    /// Relaxes at zero capillary pressure for at most `budget` steps, in chunks of
    /// `RELAX_CHUNK` steps with `between(progress)` after each unfinished chunk (an error from
    /// it stops the relaxation there, its progress kept). `stop` applies when the relaxation
    /// begins; a relaxation in progress keeps its own. `Some(report)` once converged or at the
    /// step limit, `None` when the budget ran out first (the next call continues).
    pub fn relax_with<E: From<Error>>(
        &mut self,
        stop: RelaxOptions,
        budget: u64,
        between: impl FnMut(&RelaxProgress) -> std::result::Result<(), E>,
    ) -> std::result::Result<Option<RelaxReport>, E> {
        let Stage::Relaxing { engine, relaxation, pending } = &mut self.stage else {
            return Err(Error::order("relax", "drying has already started").into());
        };
        if relaxation.is_none() {
            let mut r = Relaxation::new(stop)?;
            if let Some(saved) = pending.take() {
                crate::drying::resume_relaxation(&mut r, &saved)?;
            }
            *relaxation = Some(r);
        }
        let Some(current) = relaxation.as_mut() else { unreachable!("set above") };
        let report = current.advance_in_chunks(engine, budget, RELAX_CHUNK, between)?;
        if report.is_some() {
            *relaxation = None;
        }
        Ok(report)
    }

    /// The relaxation's progress so far (`None` once drying has begun or before it began).
    pub fn relax_progress(&self) -> Option<RelaxProgress> {
        match &self.stage {
            Stage::Relaxing { engine, relaxation: Some(r), .. } => Some(r.progress(engine)),
            _ => None,
        }
    }

    /// Ends the relaxation and starts drying at p = 0 from the relaxed state, at rest.
    pub fn start_drying(&mut self) -> Result<()> {
        match std::mem::replace(&mut self.stage, Stage::Empty) {
            Stage::Relaxing { engine: relaxed, .. } => {
                let engine = drying_engine(&relaxed, &self.material, self.options.engine.clone());
                let run = engine.and_then(|engine| self.drying_run(engine));
                match run {
                    Ok(run) => {
                        self.stage = Stage::Drying(Box::new(run));
                        Ok(())
                    }
                    Err(e) => {
                        self.stage =
                            Stage::Relaxing { engine: relaxed, relaxation: None, pending: None };
                        Err(e)
                    }
                }
            }
            other => {
                self.stage = other;
                Err(Error::order("start_drying", "drying has already started"))
            }
        }
    }

    /// The drying run of the scene's options on `engine` (the drying engine, relaxed).
    fn drying_run(&self, engine: Engine) -> Result<DryingRun> {
        let options = self.options.drying.clone();
        let mut run = match self.options.solver.implicit() {
            Some(implicit) => DryingRun::new_implicit(engine, &self.material, options, implicit),
            None => DryingRun::new(engine, &self.material, options),
        }?;
        run.set_movie_every(self.options.movie_every)?;
        Ok(run)
    }

    /// Advances the drying by at most `max_steps` steps (the implicit scheme: pressure steps
    /// until `max_steps` iterations are spent); true once the run has ended.
    pub fn advance(&mut self, max_steps: u64) -> Result<bool> {
        match &mut self.stage {
            Stage::Drying(run) => run.advance(max_steps),
            _ => Err(Error::order("advance", "call start_drying() first")),
        }
    }

    /// The whole stage machine: relaxes (scene's stopping rule), starts drying and dries to the
    /// end, in chunks of `chunk` steps with `between(self)` after each chunk of drying (take the
    /// rows and snapshots there, report progress, or stop with an error). Returns the
    /// relaxation's report. A run restored in the drying stage continues its drying.
    pub fn run<E: From<Error>>(
        &mut self,
        chunk: u64,
        mut between: impl FnMut(&mut SceneRun) -> std::result::Result<(), E>,
    ) -> std::result::Result<Option<RelaxReport>, E> {
        let mut report = None;
        if self.stage() == StageName::Relaxing {
            let done = self.relax(u64::MAX, |_| Ok::<(), E>(()))?;
            report = done;
            self.start_drying()?;
        }
        while !self.advance(chunk)? {
            between(self)?;
        }
        between(self)?;
        Ok(report)
    }

    pub fn stage(&self) -> StageName {
        match &self.stage {
            Stage::Drying(_) => StageName::Drying,
            _ => StageName::Relaxing,
        }
    }

    /// The drying run, once drying has begun.
    pub fn drying(&self) -> Option<&DryingRun> {
        match &self.stage {
            Stage::Drying(run) => Some(run),
            _ => None,
        }
    }

    pub fn drying_mut(&mut self) -> Option<&mut DryingRun> {
        match &mut self.stage {
            Stage::Drying(run) => Some(run),
            _ => None,
        }
    }

    /// The engine of the current stage.
    pub fn engine(&self) -> Result<&Engine> {
        match &self.stage {
            Stage::Relaxing { engine, .. } => Ok(engine),
            Stage::Drying(run) => Ok(run.engine()),
            Stage::Empty => Err(Error::order("engine", "the run is in an invalid state")),
        }
    }

    pub fn options(&self) -> &SceneOptions {
        &self.options
    }

    /// Radii in input order, m.
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// Mold width, m (NaN in the invalid state).
    pub fn width(&self) -> f64 {
        self.engine().map_or(f64::NAN, |e| e.width())
    }
}

/// Everything a run is built from except the thread count (which changes no number).
fn fingerprint(
    positions: &[V2],
    radii: &[f64],
    width: f64,
    material: &Material,
    options: &SceneOptions,
) -> u64 {
    let settings = format!(
        "{:?}|{:?}|{:?}|{:?}",
        EngineOptions { threads: None, ..options.engine.clone() },
        options.drying,
        material,
        options.solver.implicit(),
    );
    let relax = &options.relaxation;
    crate::restart::fingerprint(&[
        settings.as_bytes(),
        &crate::restart::f64_bytes(positions.iter().flat_map(|p| [p.x, p.y])),
        &crate::restart::f64_bytes(radii.iter().copied()),
        &crate::restart::f64_bytes([width, relax.damping, relax.beta]),
    ])
}
