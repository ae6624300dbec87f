//! Bindings for the explicit DEM engine. Conversion, validation, GIL release and error mapping
//! only; the physics is in `crate::solver`.

use nalgebra::Vector2;
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::material::PyMaterial;
use super::to_py_err;
use crate::error::{require_positive, Error};
use crate::solver::{
    Effects, Engine, EngineOptions, ForceReference, RelaxOptions, RelaxProgress, Relaxation,
    TimeStepRule,
};

/// About this many particle-steps run between two checks for Ctrl-C.
const PARTICLE_STEPS_PER_CHUNK: u64 = 2_000_000;

fn vectors_from(
    array: &PyReadonlyArray2<'_, f64>,
    name: &str,
    rows: Option<usize>,
) -> PyResult<Vec<Vector2<f64>>> {
    let view = array.as_array();
    let shape = view.shape();
    if shape[1] != 2 || rows.is_some_and(|n| shape[0] != n) {
        let expected = rows.map_or("N".to_string(), |n| n.to_string());
        return Err(to_py_err(Error::invalid(
            name,
            format!("must have shape ({expected}, 2), got ({}, {})", shape[0], shape[1]),
        )));
    }
    Ok(view.outer_iter().map(|row| Vector2::new(row[0], row[1])).collect())
}

fn to_numpy<'py>(py: Python<'py>, v: &[Vector2<f64>]) -> Bound<'py, PyArray2<f64>> {
    let mut a = Array2::<f64>::zeros((v.len(), 2));
    for (i, p) in v.iter().enumerate() {
        a[[i, 0]] = p.x;
        a[[i, 1]] = p.y;
    }
    PyArray2::from_owned_array(py, a)
}

/// The explicit DEM engine over a particle arrangement (SI units).
#[pyclass(name = "Simulation", module = "drysusp._core")]
pub struct PySimulation {
    engine: Engine,
    height: f64,
}

impl PySimulation {
    fn chunk_steps(&self) -> u64 {
        (PARTICLE_STEPS_PER_CHUNK / (self.engine.particles().len() as u64).max(1)).max(1)
    }
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (positions, radii, width, height, material, effects, beta=0.1, damping=1e5, threads=None,
        skin=None, time_step_rule="eq8", max_time_step=None, stiffness_guard=true, travel_limit=0.1))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        positions: PyReadonlyArray2<'_, f64>,
        radii: PyReadonlyArray1<'_, f64>,
        width: f64,
        height: f64,
        material: &PyMaterial,
        effects: Vec<String>,
        beta: f64,
        damping: f64,
        threads: Option<usize>,
        skin: Option<f64>,
        time_step_rule: &str,
        max_time_step: Option<f64>,
        stiffness_guard: bool,
        travel_limit: f64,
    ) -> PyResult<Self> {
        let positions = vectors_from(&positions, "positions", None)?;
        let radii: Vec<f64> = radii.as_array().to_vec();
        require_positive("height", height, "m").map_err(to_py_err)?;
        let options = EngineOptions {
            effects: Effects::from_names(&effects).map_err(to_py_err)?,
            beta,
            damping,
            threads,
            skin,
            time_step_rule: TimeStepRule::parse(time_step_rule).map_err(to_py_err)?,
            max_time_step,
            stiffness_guard,
            travel_limit,
        };
        let engine = Engine::with_law(
            &positions,
            &radii,
            width,
            &material.inner,
            material.law.clone(),
            options,
        )
        .map_err(to_py_err)?;
        Ok(PySimulation { engine, height })
    }

    /// Runs `n` steps with the interpreter lock released; Ctrl-C stops after the last finished step.
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let chunk = self.chunk_steps();
        let mut left = n;
        while left > 0 {
            let now = left.min(chunk);
            let engine = &mut self.engine;
            py.detach(|| engine.step_n(now)).map_err(to_py_err)?;
            left -= now;
            py.check_signals()?;
        }
        Ok(())
    }

    /// Relaxation (paper 3.2); returns converged, reason, steps, displacement (m), force_ratio.
    #[pyo3(signature = (displacement_tolerance=1e-12, force_tolerance=1e-2, max_steps=200_000, force_reference="current"))]
    fn relax<'py>(
        &mut self,
        py: Python<'py>,
        displacement_tolerance: f64,
        force_tolerance: f64,
        max_steps: u64,
        force_reference: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let force_reference = ForceReference::parse(force_reference).map_err(to_py_err)?;
        let options = RelaxOptions {
            displacement_tolerance,
            force_tolerance,
            max_steps,
            force_reference,
            ..Default::default()
        };
        let mut relaxation = Relaxation::new(options).map_err(to_py_err)?;
        let chunk = self.chunk_steps();
        let engine = &mut self.engine;
        let between = |_: &RelaxProgress| Python::attach(|py| py.check_signals());
        let report =
            py.detach(|| relaxation.advance_in_chunks(engine, u64::MAX, chunk, between))?;
        let Some(report) = report else { unreachable!("an unlimited budget ends in a report") };
        let d = PyDict::new(py);
        d.set_item("converged", report.outcome == crate::solver::RelaxOutcome::Converged)?;
        d.set_item("reason", report.outcome.name())?;
        d.set_item("steps", report.steps)?;
        d.set_item("displacement", report.displacement)?;
        d.set_item("force_ratio", report.force_ratio)?;
        Ok(d)
    }

    /// Per-particle external forces (N), shape (N, 2); held until changed.
    fn set_external_forces(&mut self, forces: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let f = vectors_from(&forces, "external_forces", Some(self.engine.particles().len()))?;
        self.engine.set_external_forces(&f).map_err(to_py_err)
    }

    fn clear_external_forces(&mut self) {
        self.engine.clear_external_forces();
    }

    /// Counts one water-front construction in `stats` (for the drying loop).
    fn record_front_evaluation(&mut self) {
        self.engine.record_front_evaluation();
    }

    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, &self.engine.in_input_order(&self.engine.particles().position))
    }
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, &self.engine.in_input_order(&self.engine.particles().velocity))
    }
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, &self.engine.in_input_order(&self.engine.particles().force))
    }
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.engine.in_input_order(&self.engine.particles().radius))
    }
    #[getter]
    fn masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.engine.in_input_order(&self.engine.particles().mass))
    }
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_vec(py, self.engine.in_input_order(&self.engine.particles().id))
    }
    #[getter]
    fn time(&self) -> f64 {
        self.engine.time()
    }
    #[getter]
    fn dt(&self) -> f64 {
        self.engine.dt()
    }
    #[getter]
    fn width(&self) -> f64 {
        self.engine.width()
    }
    #[getter]
    fn height(&self) -> f64 {
        self.height
    }
    /// Whether the stored contact energy could throw particles above the rim at this damping:
    /// (input indices at risk, worst particle or None, its height above the rim m, its launch
    /// speed m/s, the damping 1/s under which none would pass the rim).
    fn ejection_risk(&self) -> (Vec<usize>, Option<usize>, f64, f64, f64) {
        let risk = crate::solver::ejection::ejection_risk(&self.engine, self.height);
        let (worst, above, speed) =
            risk.worst.map_or((None, 0.0, 0.0), |(k, h, v)| (Some(k), h, v));
        (risk.particles, worst, above, speed, risk.safe_damping)
    }
    /// Sets Eq. 9's damping factor alpha (1/s) for the steps from now on.
    fn set_damping(&mut self, damping: f64) -> PyResult<()> {
        self.engine.set_damping(damping).map_err(to_py_err)
    }
    #[getter]
    fn effects(&self) -> Vec<&'static str> {
        self.engine.options().effects.names()
    }
    #[getter]
    fn max_stiffness(&self) -> f64 {
        self.engine.max_stiffness()
    }
    #[getter]
    fn max_pair_force(&self) -> f64 {
        self.engine.max_pair_force()
    }
    #[getter]
    fn max_unbalanced_force(&self) -> f64 {
        self.engine.max_unbalanced_force()
    }
    #[getter]
    fn last_step_displacement(&self) -> f64 {
        self.engine.last_step_displacement()
    }
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        stats_dict(py, &self.engine.stats())
    }
    #[getter]
    fn energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = self.engine.energy();
        let d = PyDict::new(py);
        d.set_item("kinetic", e.kinetic)?;
        d.set_item("potential", e.potential)?;
        d.set_item("dissipated", e.dissipated)?;
        d.set_item("external_work", e.external_work)?;
        Ok(d)
    }

    fn __len__(&self) -> usize {
        self.engine.particles().len()
    }
}

/// The engine's work counters as a dict (shared with the drying binding).
pub(crate) fn stats_dict<'py>(
    py: Python<'py>,
    s: &crate::solver::explicit::Stats,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", s.steps)?;
    d.set_item("force_computations", s.force_computations)?;
    d.set_item("pair_evaluations", s.pair_evaluations)?;
    d.set_item("face_evaluations", s.face_evaluations)?;
    d.set_item("gravity_evaluations", s.gravity_evaluations)?;
    d.set_item("external_force_applications", s.external_force_applications)?;
    d.set_item("neighbor_rebuilds", s.neighbor_rebuilds)?;
    d.set_item("front_evaluations", s.front_evaluations)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    Ok(())
}
