//! Binding of a scene run (`crate::scene::SceneRun`): converts the Python arguments into the
//! core's option structs and calls the core's stage machine with the interpreter lock released;
//! progress and Ctrl-C are handled between the core's chunks.

use numpy::{PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use super::material::PyMaterial;
use super::records::{events_dict, frame_dict, rows_array, snapshot_dict};
use super::scene_options::scene_options;
use super::to_py_err;
use crate::scene::SceneRun;
use crate::solver::implicit::ImplicitOptions;
use crate::solver::relax::{RelaxOptions, RelaxProgress};

/// A drying run in the core; driven by ``drysusp.Scene.run``.
#[pyclass(name = "DryingRun", module = "drysusp._core")]
pub struct PyDryingRun {
    run: SceneRun,
}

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

fn progress_dict<'py>(py: Python<'py>, p: &RelaxProgress) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", p.steps)?;
    d.set_item("max_steps", p.max_steps)?;
    d.set_item("displacement", p.displacement)?;
    d.set_item("displacement_tolerance", p.displacement_tolerance)?;
    d.set_item("force_ratio", p.force_ratio)?;
    d.set_item("force_tolerance", p.force_tolerance)?;
    Ok(d)
}

#[pymethods]
impl PyDryingRun {
    #[new]
    #[pyo3(signature = (positions, radii, width, height, film, material, options=None))]
    fn new(
        py: Python<'_>,
        positions: PyReadonlyArray2<'_, f64>,
        radii: PyReadonlyArray1<'_, f64>,
        width: f64,
        height: f64,
        film: f64,
        material: &PyMaterial,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let specimen = (height, film, material.inner.density_water);
        let options = scene_options(py, options, specimen)?;
        let positions = vectors(&positions, "positions")?;
        let radii: Vec<f64> = radii.as_array().to_vec();
        let run = SceneRun::with_law(
            &positions,
            &radii,
            width,
            &material.inner,
            material.law.clone(),
            options,
        )?;
        Ok(PyDryingRun { run })
    }

    /// Relaxes at zero capillary pressure (paper 3.2); returns a report dict. `method`: "damped"
    /// (the damped dynamics) or "fire" (solver::fire). `progress(state)` is called between
    /// chunks of steps with the interpreter lock held; `state` is a dict of steps, max_steps,
    /// displacement (m, the last step's largest), displacement_tolerance, force_ratio and
    /// force_tolerance. With `budget`, at most that many steps and None if not done yet (the
    /// next call continues; a checkpoint can be taken between).
    #[pyo3(signature = (max_steps, displacement_tolerance, force_tolerance, force_reference, method="damped", progress=None, budget=None))]
    fn relax<'py>(
        &mut self,
        py: Python<'py>,
        max_steps: u64,
        displacement_tolerance: f64,
        force_tolerance: f64,
        force_reference: &str,
        method: &str,
        progress: Option<Py<PyAny>>,
        budget: Option<u64>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let stop = RelaxOptions {
            displacement_tolerance,
            force_tolerance,
            max_steps,
            force_reference: force_reference.parse()?,
            method: method.parse()?,
        };
        let run = &mut self.run;
        let between = |p: &RelaxProgress| {
            Python::attach(|py| {
                py.check_signals()?;
                match &progress {
                    Some(callback) => callback.call1(py, (progress_dict(py, p)?,)).map(|_| ()),
                    None => Ok(()),
                }
            })
        };
        let report = py.detach(|| run.relax_with(stop, budget.unwrap_or(u64::MAX), between))?;
        let Some(report) = report else { return Ok(None) };
        let d = PyDict::new(py);
        d.set_item("outcome", report.outcome.name())?;
        d.set_item("steps", report.steps)?;
        d.set_item("displacement", report.displacement)?;
        d.set_item("force_ratio", report.force_ratio)?;
        d.set_item("displacement_tolerance", displacement_tolerance)?;
        d.set_item("force_tolerance", force_tolerance)?;
        d.set_item("method", method)?;
        Ok(Some(d))
    }

    /// Ends the relaxation and starts the pressure ramp at p = 0.
    fn start_drying(&mut self) -> PyResult<()> {
        Ok(self.run.start_drying()?)
    }

    /// Advances at most `max_steps` steps (the implicit scheme: pressure steps until `max_steps`
    /// iterations are spent) with the interpreter lock released; True when ended.
    fn advance(&mut self, py: Python<'_>, max_steps: u64) -> PyResult<bool> {
        let run = &mut self.run;
        Ok(py.detach(|| run.advance(max_steps))?)
    }

    /// Curve rows recorded since the last call, (K, 19) float64 in the column order of
    /// ``drysusp.io.CURVE_COLUMNS``.
    fn take_rows<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = self.run.drying_mut().map(|d| d.take_rows()).unwrap_or_default();
        rows_array(py, &rows)
    }

    /// Snapshots taken since the last call, each a dict of arrays (SI units).
    fn take_snapshots<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let snapshots = self.run.drying_mut().map(|d| d.take_snapshots()).unwrap_or_default();
        snapshots.iter().map(|s| snapshot_dict(py, s, &self.run)).collect()
    }

    /// Movie frames recorded since the last call, each a dict: pressure (Pa), water_loss
    /// (kg/m^2), step, positions (N, 2) m, and the last front's air boundary as one (K, 2)
    /// array of points (m) with `front_offsets` (L + 1,) cutting it into closed loops.
    fn take_frames<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let frames = self.run.drying_mut().map(|d| d.take_frames()).unwrap_or_default();
        frames.iter().map(|f| frame_dict(py, f)).collect()
    }

    /// "relaxing" or "drying".
    #[getter]
    fn stage(&self) -> &'static str {
        self.run.stage().name()
    }

    /// The complete dynamic state as the bytes of a restart file, with `note` (the caller's
    /// record of the results written so far) inside. Take the rows, snapshots and frames first.
    fn checkpoint<'py>(&self, py: Python<'py>, note: &str) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.run.checkpoint(note)?))
    }

    /// Puts this freshly built run (same scene and settings) into the state of a restart file
    /// written by `checkpoint`; returns its note. Raises ValueError for a damaged file or one
    /// of another scene.
    fn restore(&mut self, data: &[u8]) -> PyResult<String> {
        Ok(self.run.restore(data)?)
    }

    /// Events so far: air_entry, crack, end (dicts or None) and all entries.
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        events_dict(py, self.run.drying())
    }

    /// Capillary pressure of the current state, Pa.
    #[getter]
    fn pressure(&self) -> f64 {
        self.run.drying().map_or(0.0, |d| d.pressure())
    }

    /// Iterations of each converged pressure step of the implicit scheme (empty otherwise).
    #[getter]
    fn implicit_iterations(&self) -> Vec<u32> {
        let driver = self.run.drying().and_then(|d| d.implicit());
        driver.map(|d| d.step_iterations().to_vec()).unwrap_or_default()
    }

    /// Steps of the FIRE fallback of each converged pressure step of the implicit scheme (0 where
    /// the truss iteration converged by itself; empty otherwise).
    #[getter]
    fn implicit_fire_steps(&self) -> Vec<u32> {
        let driver = self.run.drying().and_then(|d| d.implicit());
        driver.map(|d| d.step_fire_steps().to_vec()).unwrap_or_default()
    }

    /// Steps since drying began.
    #[getter]
    fn steps(&self) -> u64 {
        self.run.drying().map_or(0, |d| d.steps())
    }

    /// The engine's work counters.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let engine = self.run.engine().map_err(to_py_err)?;
        let d = super::simulation::stats_dict(py, &engine.stats())?;
        if let Some(run) = self.run.drying() {
            d.set_item("search_front_evaluations", run.search_evaluations())?;
        }
        Ok(d)
    }
}

/// The time scale a scene runs at, real s per pseudo s: ``given``, or for None ("auto") the one
/// that makes evaporation control (``control``) cost what the pressure ramp at ``rate`` (Pa/s)
/// costs, for a specimen of ``height`` and ``film`` (m), water of ``density_water`` (kg/m^3)
/// and ``evaporation_rate`` (kg/m^2/s); 1 for "auto" under pressure control (docs/drying.md).
#[pyfunction]
#[pyo3(signature = (given, control, height, film, density_water, evaporation_rate, rate))]
fn time_acceleration(
    given: Option<f64>,
    control: &str,
    height: f64,
    film: f64,
    density_water: f64,
    evaporation_rate: f64,
    rate: f64,
) -> f64 {
    crate::scene::time_acceleration(
        given,
        control,
        (height, film, density_water),
        (evaporation_rate, rate),
    )
}

/// A dict of `key => value` pairs (a group of `scene_defaults`).
macro_rules! group {
    ($py:expr, $($k:literal => $v:expr),* $(,)?) => {{
        let g = PyDict::new($py);
        $( g.set_item($k, $v)?; )*
        g
    }};
}

/// The scene's default options as option groups (those of a scene file and of
/// `drysusp.options`, SI units; `curing` holds the default `rewet_rate`), from the core's
/// `SceneOptions::default()`: the one place they are defined.
#[pyfunction]
fn scene_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    use crate::scene::*;
    let o = SceneOptions::default();
    let (e, r, d, i) = (&o.engine, &o.relaxation, &o.drying, ImplicitOptions::default());
    let every_k = match d.front_update {
        crate::drying::FrontUpdate::EveryKSteps(k) => k,
        _ => DEFAULT_FRONT_EVERY_K_STEPS,
    };
    let out = PyDict::new(py);
    out.set_item(
        "drying",
        group!(py,
            "control" => control_name(d.programme.control),
            "rate" => d.rate,
            "p_max" => d.p_max,
            "curve_every" => d.curve_every,
            "record_at" => d.record_at.clone(),
            "time_max" => d.programme.time_max,
        ),
    )?;
    // "auto": the time scale of `crate::scene::time_acceleration` (the binding's None).
    out.set_item(
        "evaporation",
        group!(py, "rate" => DEFAULT_EVAPORATION_RATE, "time_acceleration" => "auto"),
    )?;
    out.set_item("curing", group!(py, "rewet_rate" => DEFAULT_REWET_RATE))?;
    out.set_item(
        "front",
        group!(py,
            "update" => front_update_name(d.front_update),
            "every_k_steps" => every_k,
            "displacement" => DEFAULT_FRONT_DISPLACEMENT,
            "capillary_forces" => d.capillary.name(),
        ),
    )?;
    out.set_item(
        "relaxation",
        group!(py,
            "max_steps" => r.stop.max_steps,
            "damping" => r.damping,
            "beta" => r.beta,
            "displacement_tolerance" => r.stop.displacement_tolerance,
            "force_tolerance" => r.stop.force_tolerance,
            "force_reference" => r.stop.force_reference.name(),
            "method" => r.stop.method.name(),
        ),
    )?;
    out.set_item("solver", group!(py, "scheme" => o.solver.name()))?;
    out.set_item(
        "explicit",
        group!(py,
            "beta" => e.beta,
            "damping" => e.damping,
            "skin" => e.skin,
            "time_step_rule" => e.time_step_rule.name(),
        ),
    )?;
    out.set_item(
        "implicit",
        group!(py,
            "increment" => i.increment,
            "adaptive" => i.adaptive,
            "max_increment" => i.max_increment,
            "min_increment" => i.min_increment,
            "displacement_tolerance" => i.displacement_tolerance,
            "force_tolerance" => i.force_tolerance,
            "max_iterations" => i.max_iterations,
            "stiffness" => i.stiffness.name(),
            "line_search" => i.line_search,
            "linear_solver" => i.linear_solver.name(),
            "force_reference" => i.force_reference.name(),
            "displacement_floor" => i.displacement_floor,
            "fallback" => i.fallback.name(),
            "fallback_steps" => i.fallback_steps,
        ),
    )?;
    out.set_item("effects", group!(py, "gravity" => e.effects.gravity))?;
    out.set_item(
        "output",
        group!(py,
            "threads" => e.threads,
            "movie_every" => o.movie_every,
        ),
    )?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDryingRun>()?;
    m.add_function(wrap_pyfunction!(scene_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(time_acceleration, m)?)?;
    m.add("OPTION_GROUPS", super::scene_options::OPTION_GROUPS.to_vec())?;
    m.add("COSTLY_TIME_SCALE_FACTOR", crate::drying::COSTLY_TIME_SCALE_FACTOR)?;
    m.add("DEFAULT_RELAX_DAMPING", crate::drying::DEFAULT_RELAX_DAMPING)?;
    m.add("DEFAULT_RELAX_BETA", crate::drying::DEFAULT_RELAX_BETA)?;
    Ok(())
}
