//! Bindings for drying runs: relaxation, then the pressure ramp, advanced in chunks with the
//! interpreter lock released; results are drained into numpy arrays between chunks.

use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use pyo3::types::PyDict;

use super::material::PyMaterial;
use super::to_py_err;
use crate::drying::{
    drying_engine, relaxation_engine_options, Control, Curing, DryingOptions, DryingRun, Entry,
    Frame, FrontUpdate, Programme, Snapshot,
};
use crate::forces::capillary::CapillaryModel;
use crate::solver::explicit::{Effects, Engine, EngineOptions, TimeStepRule};
use crate::solver::implicit::{Fallback, ImplicitOptions, LinearSolver, Stiffness};
use crate::solver::relax::{ForceReference, RelaxMethod, RelaxOptions, Relaxation};

enum Stage {
    /// The engine, the relaxation in progress (between budgeted `relax` calls) and the progress
    /// of one read from a restart file, applied when `relax` is next called.
    Relaxing(Box<Engine>, Option<Relaxation>, Option<Vec<u8>>),
    Drying(Box<DryingRun>),
    /// Only while a stage is being replaced.
    Empty,
}

/// A drying run in the core; driven by ``drysusp.Scene.run``.
#[pyclass(name = "DryingRun", module = "drysusp._core")]
pub struct PyDryingRun {
    stage: Stage,
    engine_options: EngineOptions,
    material: crate::material::Material,
    options: DryingOptions,
    radii: Vec<f64>,
    /// The implicit scheme's options when `solver = "implicit"`.
    implicit: Option<ImplicitOptions>,
    /// Movie frames every so many Pa.
    movie_every: Option<f64>,
    /// What the run is built from (`crate::restart::fingerprint`).
    fingerprint: u64,
}

/// Steps between two checks for Ctrl-C during relaxation.
const RELAX_CHUNK: u64 = 2000;

fn vectors(a: &PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Vec<nalgebra::Vector2<f64>>> {
    let view = a.as_array();
    if view.ncols() != 2 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{name}: expected shape (N, 2), got {:?}",
            view.shape()
        )));
    }
    Ok(view.rows().into_iter().map(|r| nalgebra::Vector2::new(r[0], r[1])).collect())
}

fn entry_dict<'py>(py: Python<'py>, e: &Entry) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("pressure", e.event.pressure)?;
    d.set_item("step_pressure", e.step_pressure)?;
    d.set_item("step", e.step)?;
    d.set_item("position", (e.event.position.x, e.event.position.y))?;
    d.set_item("throat", (e.event.throat[0].code(), e.event.throat[1].code()))?;
    d.set_item("initial_gap", e.initial_gap)?;
    Ok(d)
}

#[pymethods]
impl PyDryingRun {
    #[new]
    #[pyo3(signature = (positions, radii, width, height, film, material, *, effects, beta, damping, threads,
        skin, time_step_rule, relax_damping, relax_beta, rate, p_max, front_update, front_every_k_steps, front_displacement,
        capillary_forces, curve_every, record_at, control = "pressure", evaporation_rate = 0.0, time_acceleration = 1.0,
        curing = None, time_max = None, solver="explicit", implicit_increment=500.0, implicit_adaptive=true,
        implicit_max_increment=2000.0, implicit_min_increment=7.8125, implicit_displacement_tolerance=1e-3,
        implicit_force_tolerance=1e-3, implicit_max_iterations=200, implicit_stiffness="secant", implicit_line_search=true,
        implicit_linear_solver="cg", implicit_force_reference="initial", implicit_displacement_floor=1e-8,
        implicit_fallback="fire", implicit_fallback_steps=20000,
        movie_every=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        positions: PyReadonlyArray2<'_, f64>,
        radii: PyReadonlyArray1<'_, f64>,
        width: f64,
        height: f64,
        film: f64,
        material: &PyMaterial,
        effects: Vec<String>,
        beta: f64,
        damping: f64,
        threads: Option<usize>,
        skin: Option<f64>,
        time_step_rule: &str,
        relax_damping: f64,
        relax_beta: f64,
        rate: f64,
        p_max: f64,
        front_update: &str,
        front_every_k_steps: u64,
        front_displacement: f64,
        capillary_forces: &str,
        curve_every: f64,
        record_at: Vec<f64>,
        control: &str,
        evaporation_rate: f64,
        time_acceleration: f64,
        curing: Option<(f64, f64, f64)>,
        time_max: Option<f64>,
        solver: &str,
        implicit_increment: f64,
        implicit_adaptive: bool,
        implicit_max_increment: f64,
        implicit_min_increment: f64,
        implicit_displacement_tolerance: f64,
        implicit_force_tolerance: f64,
        implicit_max_iterations: u32,
        implicit_stiffness: &str,
        implicit_line_search: bool,
        implicit_linear_solver: &str,
        implicit_force_reference: &str,
        implicit_displacement_floor: f64,
        implicit_fallback: &str,
        implicit_fallback_steps: u32,
        movie_every: Option<f64>,
    ) -> PyResult<Self> {
        if let Some(every) = movie_every {
            crate::error::require_positive("movie_every", every, "Pa").map_err(to_py_err)?;
        }
        let implicit = match solver {
            "explicit" => None,
            "implicit" => {
                let o = ImplicitOptions {
                    increment: implicit_increment,
                    adaptive: implicit_adaptive,
                    max_increment: implicit_max_increment,
                    min_increment: implicit_min_increment,
                    displacement_tolerance: implicit_displacement_tolerance,
                    displacement_floor: implicit_displacement_floor,
                    force_tolerance: implicit_force_tolerance,
                    force_reference: ForceReference::parse(implicit_force_reference)
                        .map_err(to_py_err)?,
                    max_iterations: implicit_max_iterations,
                    stiffness: Stiffness::parse(implicit_stiffness).map_err(to_py_err)?,
                    line_search: implicit_line_search,
                    linear_solver: LinearSolver::parse(implicit_linear_solver)
                        .map_err(to_py_err)?,
                    fallback: Fallback::parse(implicit_fallback).map_err(to_py_err)?,
                    fallback_steps: implicit_fallback_steps,
                };
                o.validate().map_err(to_py_err)?;
                Some(o)
            }
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "solver: must be \"explicit\" or \"implicit\", got {other:?}"
                )))
            }
        };
        let positions = vectors(&positions, "positions")?;
        let radii: Vec<f64> = radii.as_array().to_vec();
        let front_update = match front_update {
            "every_step" => FrontUpdate::EveryStep,
            "every_k_steps" => FrontUpdate::EveryKSteps(front_every_k_steps),
            "displacement" => FrontUpdate::Displacement(front_displacement),
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "front_update: must be \"every_step\", \"every_k_steps\" or \"displacement\", got {other:?}"
                )))
            }
        };
        let options = DryingOptions {
            rate,
            p_max,
            front_update,
            capillary: CapillaryModel::parse(capillary_forces).map_err(to_py_err)?,
            curve_every,
            record_at,
            height,
            film,
            programme: Programme {
                control: match control {
                    "pressure" => Control::Pressure,
                    "evaporation" => Control::Evaporation { rate: evaporation_rate },
                    other => {
                        return Err(pyo3::exceptions::PyValueError::new_err(format!(
                            "control: must be \"pressure\" or \"evaporation\", got {other:?}"
                        )))
                    }
                },
                time_acceleration,
                curing: curing.map(|(threshold, rewet_to, rewet_rate)| Curing {
                    threshold,
                    rewet_to,
                    rewet_rate,
                }),
                time_max,
            },
        };
        options.validate().map_err(to_py_err)?;
        let engine_options = EngineOptions {
            effects: Effects::from_names(&effects).map_err(to_py_err)?,
            beta,
            damping,
            threads,
            skin,
            time_step_rule: TimeStepRule::parse(time_step_rule).map_err(to_py_err)?,
            ..EngineOptions::default()
        };
        // Validates the drying options once here, before any work.
        Engine::with_law(
            &positions,
            &radii,
            width,
            &material.inner,
            material.law.clone(),
            engine_options.clone(),
        )
        .map_err(to_py_err)?;
        let relax_options = relaxation_engine_options(&engine_options, relax_damping, relax_beta)
            .map_err(to_py_err)?;
        let engine = Engine::with_law(
            &positions,
            &radii,
            width,
            &material.inner,
            material.law.clone(),
            relax_options,
        )
        .map_err(to_py_err)?;
        if positions.is_empty() {
            return Err(to_py_err(crate::Error::invalid(
                "specimen",
                "has no particles: there is nothing to dry",
            )));
        }
        // Everything the run is built from except the thread count (which changes no number).
        let settings = format!(
            "{:?}|{:?}|{:?}|{:?}",
            EngineOptions { threads: None, ..engine_options.clone() },
            options,
            material.inner,
            implicit,
        );
        let fingerprint = crate::restart::fingerprint(&[
            settings.as_bytes(),
            &crate::restart::f64_bytes(positions.iter().flat_map(|p| [p.x, p.y])),
            &crate::restart::f64_bytes(radii.iter().copied()),
            &crate::restart::f64_bytes([width, relax_damping, relax_beta]),
        ]);
        Ok(PyDryingRun {
            stage: Stage::Relaxing(Box::new(engine), None, None),
            engine_options,
            material: material.inner.clone(),
            options,
            radii,
            implicit,
            movie_every,
            fingerprint,
        })
    }

    /// Relaxes at zero capillary pressure (paper 3.2); returns a report dict. `method`: "damped"
    /// (the damped dynamics) or "fire" (solver::fire). `progress(steps)` is called between
    /// chunks of steps, with the interpreter lock held. With `budget`, at most that many steps
    /// and None if not done yet (the next call continues; a checkpoint can be taken between).
    #[pyo3(signature = (max_steps, displacement_tolerance, force_tolerance, force_reference, method="damped", progress=None, budget=None))]
    #[allow(clippy::too_many_arguments)]
    fn relax<'py>(
        &mut self,
        py: Python<'py>,
        max_steps: u64,
        displacement_tolerance: f64,
        force_tolerance: f64,
        force_reference: &str,
        method: &str,
        progress: Option<Bound<'py, PyAny>>,
        budget: Option<u64>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Stage::Relaxing(engine, current, pending) = &mut self.stage else {
            return Err(PyRuntimeError::new_err("relax: drying has already started"));
        };
        let options = RelaxOptions {
            displacement_tolerance,
            force_tolerance,
            max_steps,
            force_reference: ForceReference::parse(force_reference).map_err(to_py_err)?,
            method: RelaxMethod::parse(method).map_err(to_py_err)?,
        };
        let mut relaxation = match current.take() {
            Some(r) => r,
            None => {
                let mut r = Relaxation::new(options).map_err(to_py_err)?;
                if let Some(saved) = pending.take() {
                    crate::drying::resume_relaxation(&mut r, &saved).map_err(to_py_err)?;
                }
                r
            }
        };
        let mut left = budget.unwrap_or(u64::MAX);
        let report = loop {
            let chunk = RELAX_CHUNK.min(left);
            let done = py.detach(|| relaxation.advance(engine, chunk)).map_err(to_py_err)?;
            left -= chunk;
            if let Some(report) = done {
                break report;
            }
            // Keeps the relaxation's progress with its engine also when interrupted.
            let between = py.check_signals().and_then(|()| match &progress {
                Some(callback) => callback.call1((relaxation.steps(),)).map(|_| ()),
                None => Ok(()),
            });
            if let Err(e) = between {
                *current = Some(relaxation);
                return Err(e);
            }
            if left == 0 {
                *current = Some(relaxation);
                return Ok(None);
            }
        };
        let d = PyDict::new(py);
        d.set_item("outcome", report.outcome.name())?;
        d.set_item("steps", report.steps)?;
        d.set_item("displacement", report.displacement)?;
        d.set_item("force_ratio", report.force_ratio)?;
        d.set_item("method", method)?;
        Ok(Some(d))
    }

    /// Ends the relaxation and starts the pressure ramp at p = 0.
    fn start_drying(&mut self) -> PyResult<()> {
        match std::mem::replace(&mut self.stage, Stage::Empty) {
            Stage::Relaxing(relaxed, _, _) => {
                let engine = drying_engine(&relaxed, &self.material, self.engine_options.clone())
                    .map_err(to_py_err)?;
                let mut run = match self.implicit {
                    Some(implicit) => DryingRun::new_implicit(
                        engine,
                        &self.material,
                        self.options.clone(),
                        implicit,
                    ),
                    None => DryingRun::new(engine, &self.material, self.options.clone()),
                }
                .map_err(to_py_err)?;
                run.set_movie_every(self.movie_every).map_err(to_py_err)?;
                self.stage = Stage::Drying(Box::new(run));
                Ok(())
            }
            other => {
                self.stage = other;
                Err(PyRuntimeError::new_err("start_drying: drying has already started"))
            }
        }
    }

    /// Advances at most `max_steps` steps (the implicit scheme: pressure steps until `max_steps`
    /// iterations are spent) with the interpreter lock released; True when ended.
    fn advance(&mut self, py: Python<'_>, max_steps: u64) -> PyResult<bool> {
        let run = self.drying()?;
        py.detach(|| run.advance(max_steps)).map_err(to_py_err)
    }

    /// Curve rows recorded since the last call, (K, 12) float64 in the column order of
    /// ``drysusp.io.CURVE_COLUMNS``.
    fn take_rows<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = match &mut self.stage {
            Stage::Drying(run) => run.take_rows(),
            _ => Vec::new(),
        };
        let flat: Vec<f64> = rows
            .iter()
            .flat_map(|r| {
                [
                    r.pressure,
                    r.water_loss,
                    r.water_loss_without_film,
                    r.pseudo_time,
                    r.steps as f64,
                    r.max_unbalanced_force,
                    r.front_evaluations as f64,
                    r.water_deficit,
                    r.max_speed,
                    r.above_rim as f64,
                    r.real_time,
                    r.notch_depth,
                ]
            })
            .collect();
        numpy::PyArray1::from_vec(py, flat).reshape([rows.len(), 12])
    }

    /// Snapshots taken since the last call, each a dict of arrays (SI units).
    fn take_snapshots<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let snapshots = match &mut self.stage {
            Stage::Drying(run) => run.take_snapshots(),
            _ => Vec::new(),
        };
        snapshots.iter().map(|s| self.snapshot_dict(py, s)).collect()
    }

    /// Movie frames recorded since the last call, each a dict: pressure (Pa), water_loss
    /// (kg/m^2), step, positions (N, 2) m, and the last front's air boundary as one (K, 2)
    /// array of points (m) with `front_offsets` (L + 1,) cutting it into closed loops.
    fn take_frames<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let frames = match &mut self.stage {
            Stage::Drying(run) => run.take_frames(),
            _ => Vec::new(),
        };
        frames.iter().map(|f| frame_dict(py, f)).collect()
    }

    /// "relaxing" or "drying".
    #[getter]
    fn stage(&self) -> &'static str {
        match &self.stage {
            Stage::Drying(_) => "drying",
            _ => "relaxing",
        }
    }

    /// The complete dynamic state as the bytes of a restart file, with `note` (the caller's
    /// record of the results written so far) inside. Take the rows, snapshots and frames first.
    fn checkpoint<'py>(&self, py: Python<'py>, note: &str) -> PyResult<Bound<'py, PyBytes>> {
        use crate::drying::{
            write_header, write_relaxing, RestartHeader, STAGE_DRYING, STAGE_RELAXING,
        };
        let mut w = crate::restart::Writer::new();
        let header = |stage| RestartHeader {
            fingerprint: self.fingerprint,
            note: note.as_bytes().to_vec(),
            stage,
        };
        match &self.stage {
            Stage::Relaxing(engine, relaxation, pending) => {
                if pending.is_some() {
                    return Err(PyRuntimeError::new_err(
                        "checkpoint: call relax() first to continue the restored relaxation",
                    ));
                }
                write_header(&mut w, &header(STAGE_RELAXING));
                write_relaxing(&mut w, engine, relaxation.as_ref());
            }
            Stage::Drying(run) => {
                write_header(&mut w, &header(STAGE_DRYING));
                run.write_state(&mut w).map_err(to_py_err)?;
            }
            Stage::Empty => return Err(PyRuntimeError::new_err("checkpoint: invalid state")),
        }
        Ok(PyBytes::new(py, &w.finish()))
    }

    /// Puts this freshly built run (same scene and settings) into the state of a restart file
    /// written by `checkpoint`; returns its note. Raises ValueError for a damaged file or one
    /// of another scene.
    fn restore(&mut self, data: &[u8]) -> PyResult<String> {
        use crate::drying::{peek_relaxed_positions, read_header, read_relaxing, STAGE_DRYING};
        let Stage::Relaxing(relaxing, current, pending) = &mut self.stage else {
            return Err(PyRuntimeError::new_err(
                "restore: only a run that has not started can be restored",
            ));
        };
        if current.is_some() || pending.is_some() || relaxing.stats().steps > 0 {
            return Err(PyRuntimeError::new_err(
                "restore: only a run that has not started can be restored",
            ));
        }
        let mut r = crate::restart::Reader::open(data).map_err(to_py_err)?;
        let header = read_header(&mut r).map_err(to_py_err)?;
        if header.fingerprint != self.fingerprint {
            return Err(to_py_err(crate::Error::invalid(
                "restart",
                "the file belongs to another scene or other settings (the specimen, material or an option differs)",
            )));
        }
        let note = String::from_utf8(header.note).map_err(|_| {
            to_py_err(crate::Error::invalid("restart", "inconsistent: the note is not text"))
        })?;
        if header.stage == STAGE_DRYING {
            if self.implicit.is_some() {
                return Err(to_py_err(crate::Error::invalid(
                    "restart",
                    "the implicit scheme cannot resume from a restart file",
                )));
            }
            let relaxed = peek_relaxed_positions(&r).map_err(to_py_err)?;
            if relaxed.len() != self.radii.len() {
                return Err(to_py_err(crate::Error::invalid(
                    "restart",
                    "inconsistent: particle counts differ",
                )));
            }
            let engine = crate::drying::drying_engine_at(
                relaxing,
                &relaxed,
                &self.material,
                self.engine_options.clone(),
            )
            .map_err(to_py_err)?;
            let mut run =
                DryingRun::new(engine, &self.material, self.options.clone()).map_err(to_py_err)?;
            run.read_state(&mut r).map_err(to_py_err)?;
            r.end().map_err(to_py_err)?;
            run.set_movie_every(self.movie_every).map_err(to_py_err)?;
            self.stage = Stage::Drying(Box::new(run));
        } else {
            *pending = read_relaxing(&mut r, relaxing).map_err(to_py_err)?;
        }
        Ok(note)
    }

    /// Events so far: air_entry, crack, end (dicts or None) and all entries.
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        match &self.stage {
            Stage::Drying(run) => {
                d.set_item("air_entry", run.air_entry().map(|e| entry_dict(py, e)).transpose()?)?;
                d.set_item("crack", run.crack().map(|e| entry_dict(py, e)).transpose()?)?;
                let end = match run.end() {
                    Some(end) => {
                        let e = PyDict::new(py);
                        e.set_item("reason", end.reason.name())?;
                        e.set_item("pressure", end.pressure)?;
                        e.set_item("step", end.step)?;
                        Some(e)
                    }
                    None => None,
                };
                d.set_item("end", end)?;
                let entries: PyResult<Vec<_>> =
                    run.entries().iter().map(|e| entry_dict(py, e)).collect();
                d.set_item("entries", entries?)?;
                let refills: PyResult<Vec<_>> = run
                    .refills()
                    .iter()
                    .map(|r| {
                        let e = PyDict::new(py);
                        e.set_item("pressure", r.pressure)?;
                        e.set_item("step", r.step)?;
                        e.set_item("evaporated", r.evaporated)?;
                        e.set_item("deficit", r.deficit)?;
                        e.set_item("position", (r.position.x, r.position.y))?;
                        Ok(e)
                    })
                    .collect();
                d.set_item("refills", refills?)?;
                let left: PyResult<Vec<_>> = run
                    .departures()
                    .iter()
                    .map(|l| {
                        let e = PyDict::new(py);
                        e.set_item("particle", l.particle)?;
                        e.set_item("pressure", l.pressure)?;
                        e.set_item("step", l.step)?;
                        e.set_item("position", (l.position.x, l.position.y))?;
                        Ok(e)
                    })
                    .collect();
                d.set_item("left_mold", left?)?;
                d.set_item("max_speed", run.max_speed())?;
                let breach = match run.breach() {
                    Some(b) => {
                        let e = PyDict::new(py);
                        e.set_item("pressure", b.pressure)?;
                        e.set_item("step", b.step)?;
                        e.set_item("depth", b.depth)?;
                        e.set_item("position", (b.position.x, b.position.y))?;
                        Some(e)
                    }
                    None => None,
                };
                d.set_item("breach", breach)?;
                let rewets: PyResult<Vec<_>> = run
                    .rewets()
                    .iter()
                    .map(|r| {
                        let e = PyDict::new(py);
                        e.set_item("step", r.step)?;
                        e.set_item("time", r.time)?;
                        e.set_item("duration", r.duration)?;
                        e.set_item("pressure_before", r.pressure_before)?;
                        e.set_item("pressure_after", r.pressure_after)?;
                        e.set_item("water_added", r.water_added)?;
                        Ok(e)
                    })
                    .collect();
                d.set_item("rewets", rewets?)?;
                let jumps: PyResult<Vec<_>> = run
                    .jumps()
                    .iter()
                    .map(|&(p, step)| {
                        let e = PyDict::new(py);
                        e.set_item("pressure", p)?;
                        e.set_item("step", step)?;
                        Ok(e)
                    })
                    .collect();
                d.set_item("jumps", jumps?)?;
            }
            _ => {
                d.set_item("air_entry", py.None())?;
                d.set_item("crack", py.None())?;
                d.set_item("end", py.None())?;
                d.set_item("entries", Vec::<i64>::new())?;
                d.set_item("refills", Vec::<i64>::new())?;
                d.set_item("left_mold", Vec::<i64>::new())?;
                d.set_item("max_speed", 0.0)?;
                d.set_item("breach", py.None())?;
                d.set_item("rewets", Vec::<i64>::new())?;
                d.set_item("jumps", Vec::<i64>::new())?;
            }
        }
        Ok(d)
    }

    /// Capillary pressure of the current state, Pa.
    #[getter]
    fn pressure(&self) -> f64 {
        match &self.stage {
            Stage::Drying(run) => run.pressure(),
            _ => 0.0,
        }
    }

    /// Iterations of each converged pressure step of the implicit scheme (empty otherwise).
    #[getter]
    fn implicit_iterations(&self) -> Vec<u32> {
        match &self.stage {
            Stage::Drying(run) => {
                run.implicit().map(|d| d.step_iterations().to_vec()).unwrap_or_default()
            }
            _ => Vec::new(),
        }
    }

    /// Steps of the FIRE fallback of each converged pressure step of the implicit scheme (0 where
    /// the truss iteration converged by itself; empty otherwise).
    #[getter]
    fn implicit_fire_steps(&self) -> Vec<u32> {
        match &self.stage {
            Stage::Drying(run) => {
                run.implicit().map(|d| d.step_fire_steps().to_vec()).unwrap_or_default()
            }
            _ => Vec::new(),
        }
    }

    /// Steps since drying began.
    #[getter]
    fn steps(&self) -> u64 {
        match &self.stage {
            Stage::Drying(run) => run.steps(),
            _ => 0,
        }
    }

    /// The engine's work counters.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let engine = match &self.stage {
            Stage::Relaxing(e, _, _) => e,
            Stage::Drying(run) => run.engine(),
            Stage::Empty => {
                return Err(PyRuntimeError::new_err("stats: run is in an invalid state"))
            }
        };
        let d = super::simulation::stats_dict(py, &engine.stats())?;
        if let Stage::Drying(run) = &self.stage {
            d.set_item("search_front_evaluations", run.search_evaluations())?;
        }
        Ok(d)
    }
}

impl PyDryingRun {
    fn drying(&mut self) -> PyResult<&mut DryingRun> {
        match &mut self.stage {
            Stage::Drying(run) => Ok(run),
            _ => Err(PyRuntimeError::new_err("advance: call start_drying() first")),
        }
    }

    fn snapshot_dict<'py>(&self, py: Python<'py>, s: &Snapshot) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let n = s.positions.len();
        d.set_item("pressure", s.pressure)?;
        d.set_item("requested_pressure", s.requested)?;
        let pos: Vec<f64> = s.positions.iter().flat_map(|p| [p.x, p.y]).collect();
        d.set_item("positions", numpy::PyArray1::from_vec(py, pos).reshape([n, 2])?)?;
        d.set_item("radii", numpy::PyArray1::from_slice(py, &self.radii))?;
        let forces: Vec<f64> = s.forces.iter().flat_map(|p| [p.x, p.y]).collect();
        d.set_item("forces", numpy::PyArray1::from_vec(py, forces).reshape([n, 2])?)?;
        d.set_item("width", self.width())?;
        d.set_item("height", self.options.height)?;
        d.set_item("film", self.options.film)?;
        if let Some(front) = &s.front {
            super::front::front_arrays(py, front, &d)?;
        }
        Ok(d)
    }

    fn width(&self) -> f64 {
        match &self.stage {
            Stage::Relaxing(e, _, _) => e.width(),
            Stage::Drying(run) => run.engine().width(),
            Stage::Empty => f64::NAN,
        }
    }
}

fn frame_dict<'py>(py: Python<'py>, f: &Frame) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("pressure", f.pressure)?;
    d.set_item("water_loss", f.water_loss)?;
    d.set_item("step", f.step)?;
    let n = f.positions.len();
    let pos: Vec<f64> = f.positions.iter().flat_map(|p| [p.x, p.y]).collect();
    d.set_item("positions", numpy::PyArray1::from_vec(py, pos).reshape([n, 2])?)?;
    let loops = f.front.as_ref().map(|front| front.air_boundary(FRAME_POINTS_PER_RADIAN));
    let mut offsets = vec![0u64];
    let mut points = Vec::new();
    for line in loops.iter().flatten() {
        points.extend(line.iter().flat_map(|p| [p.x, p.y]));
        offsets.push((points.len() / 2) as u64);
    }
    let k = points.len() / 2;
    d.set_item("front_points", numpy::PyArray1::from_vec(py, points).reshape([k, 2])?)?;
    d.set_item("front_offsets", numpy::PyArray1::from_vec(py, offsets))?;
    Ok(d)
}

/// Sampling of the front's arcs in a movie frame (points per radian): enough to draw.
const FRAME_POINTS_PER_RADIAN: f64 = 8.0;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDryingRun>()?;
    m.add("DEFAULT_RELAX_DAMPING", crate::drying::DEFAULT_RELAX_DAMPING)?;
    m.add("DEFAULT_RELAX_BETA", crate::drying::DEFAULT_RELAX_BETA)?;
    Ok(())
}
