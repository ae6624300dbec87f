//! A scene's options from one Python dict of option groups, the tables of a scene file
//! (`drysusp.options`, docs/options.md): `{"drying": {"rate": ..}, "front": {"update": ..}, ..}`.
//! Every group or key the dict lacks takes the core's default (`SceneOptions::default()`), and a
//! group or key the core does not know is an error naming it as `group.key`. Conversion only; the
//! core validates the values.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::to_py_err;
use crate::drying::{Curing, Programme};
use crate::error::Error;
use crate::scene::{
    control_name, front_update_name, SceneOptions, Solver, DEFAULT_EVAPORATION_RATE,
    DEFAULT_FRONT_DISPLACEMENT, DEFAULT_FRONT_EVERY_K_STEPS, DEFAULT_REWET_RATE,
};
use crate::solver::implicit::ImplicitOptions;

/// The option groups the core reads, in the order of a scene file.
pub const OPTION_GROUPS: [&str; 10] = [
    "drying",
    "evaporation",
    "curing",
    "front",
    "relaxation",
    "solver",
    "explicit",
    "implicit",
    "effects",
    "output",
];

/// The keys of one dict, taken one by one; what is left at the end is unknown. `path` is the
/// group's name in messages ("" for the top level).
struct Given<'py> {
    left: Bound<'py, PyDict>,
    path: String,
}

impl<'py> Given<'py> {
    fn new(py: Python<'py>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Self> {
        let left = match options {
            Some(d) => d.copy()?,
            None => PyDict::new(py),
        };
        Ok(Given { left, path: String::new() })
    }

    fn name(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// The group under `key` (removed; empty where the dict has none).
    fn group(&self, key: &str) -> PyResult<Given<'py>> {
        let py = self.left.py();
        let table: Option<Bound<'py, PyDict>> = self.take(key, None)?;
        let left = match table {
            Some(t) => t.copy()?,
            None => PyDict::new(py),
        };
        Ok(Given { left, path: self.name(key) })
    }

    /// The value under `key` (removed), or `default` where the dict has none.
    fn take<T: for<'a> FromPyObject<'a, 'py>>(&self, key: &str, default: T) -> PyResult<T> {
        match self.left.get_item(key)? {
            None => Ok(default),
            Some(value) => {
                self.left.del_item(key)?;
                value.extract::<T>().map_err(|e| {
                    PyValueError::new_err(format!("{}: {}", self.name(key), Into::<PyErr>::into(e)))
                })
            }
        }
    }

    fn take_name(&self, key: &str, default: &str) -> PyResult<String> {
        self.take(key, default.to_string())
    }

    /// A choice option under `key`, parsed by the core; a wrong name's error names `group.key`.
    fn take_choice<T: std::str::FromStr<Err = Error>>(
        &self,
        key: &str,
        default: &str,
    ) -> PyResult<T> {
        self.take_name(key, default)?.parse().map_err(|e| match e {
            Error::InvalidInput { message, .. } => {
                PyValueError::new_err(format!("{}: {message}", self.name(key)))
            }
            other => to_py_err(other),
        })
    }

    fn finish(self) -> PyResult<()> {
        if self.left.is_empty() {
            return Ok(());
        }
        let keys: Vec<String> =
            self.left.keys().iter().map(|k| self.name(&k.to_string())).collect();
        Err(PyValueError::new_err(format!(
            "options: unknown key(s) {}; the scene options are those of drysusp._core.scene_defaults()",
            keys.join(", ")
        )))
    }
}

/// `evaporation.time_acceleration`: "auto" (None) or a number, real s per pseudo s.
fn time_acceleration_given(given: &Given<'_>) -> PyResult<Option<f64>> {
    let value: Option<Bound<'_, PyAny>> = given.take("time_acceleration", None)?;
    match value {
        None => Ok(None),
        Some(v) if v.extract::<String>().is_ok_and(|s| s == "auto") => Ok(None),
        Some(v) => v.extract::<f64>().map(Some).map_err(|_| {
            PyValueError::new_err(format!(
                "{}: expected \"auto\" or a number (real s per pseudo s), got {v}",
                given.name("time_acceleration")
            ))
        }),
    }
}

/// `curing`: None or an empty group (no curing), or `threshold`, `rewet_to` (Pa, or fractions
/// of the entry pressure with `relative_to_entry`) and `rewet_rate` (kg/m^2/s).
fn curing_given(given: &Given<'_>) -> PyResult<Option<Curing>> {
    let curing = given.group("curing")?;
    if curing.left.is_empty() {
        return Ok(None);
    }
    let threshold: f64 = curing.take("threshold", f64::NAN)?;
    let rewet_to: f64 = curing.take("rewet_to", f64::NAN)?;
    if threshold.is_nan() || rewet_to.is_nan() {
        return Err(PyValueError::new_err("curing: needs 'threshold' and 'rewet_to'"));
    }
    let parsed = Curing {
        threshold,
        rewet_to,
        rewet_rate: curing.take("rewet_rate", DEFAULT_REWET_RATE)?,
        relative_to_entry: curing.take("relative_to_entry", false)?,
    };
    curing.finish()?;
    Ok(Some(parsed))
}

/// The implicit scheme's options (group `implicit`) where `solver.scheme` is "implicit".
fn solver_given(given: &Given<'_>, default: &Solver) -> PyResult<Solver> {
    let solver = given.group("solver")?;
    let scheme: Solver = solver.take_choice("scheme", default.name())?;
    solver.finish()?;
    let g = given.group("implicit")?;
    let d = ImplicitOptions::default();
    let implicit = ImplicitOptions {
        increment: g.take("increment", d.increment)?,
        adaptive: g.take("adaptive", d.adaptive)?,
        max_increment: g.take("max_increment", d.max_increment)?,
        min_increment: g.take("min_increment", d.min_increment)?,
        displacement_tolerance: g.take("displacement_tolerance", d.displacement_tolerance)?,
        displacement_floor: g.take("displacement_floor", d.displacement_floor)?,
        force_tolerance: g.take("force_tolerance", d.force_tolerance)?,
        force_reference: g.take_choice("force_reference", d.force_reference.name())?,
        max_iterations: g.take("max_iterations", d.max_iterations)?,
        stiffness: g.take_choice("stiffness", d.stiffness.name())?,
        line_search: g.take("line_search", d.line_search)?,
        linear_solver: g.take_choice("linear_solver", d.linear_solver.name())?,
        fallback: g.take_choice("fallback", d.fallback.name())?,
        fallback_steps: g.take("fallback_steps", d.fallback_steps)?,
    };
    g.finish()?;
    Ok(match scheme {
        Solver::Explicit => Solver::Explicit,
        Solver::Implicit(_) => Solver::Implicit(implicit),
    })
}

/// Groups `explicit`, `effects` and `output` (threads): the DEM engine of the drying.
fn engine_given(given: &Given<'_>, o: &mut SceneOptions) -> PyResult<()> {
    let engine = &mut o.engine;
    let explicit = given.group("explicit")?;
    engine.beta = explicit.take("beta", engine.beta)?;
    engine.damping = explicit.take("damping", engine.damping)?;
    engine.skin = explicit.take("skin", engine.skin)?;
    engine.time_step_rule = explicit.take_choice("time_step_rule", engine.time_step_rule.name())?;
    explicit.finish()?;
    let effects = given.group("effects")?;
    engine.effects.gravity = effects.take("gravity", engine.effects.gravity)?;
    effects.finish()?;
    let output = given.group("output")?;
    engine.threads = output.take("threads", engine.threads)?;
    o.movie_every = output.take("movie_every", o.movie_every)?;
    // The restart cadence is the Python runner's (files only, no number depends on it).
    let _: Option<f64> = output.take("checkpoint_every_s", None)?;
    let _: Option<u64> = output.take("checkpoint_every_steps", None)?;
    output.finish()
}

/// Group `relaxation`: the relaxation before drying.
fn relaxation_given(given: &Given<'_>, o: &mut SceneOptions) -> PyResult<()> {
    let g = given.group("relaxation")?;
    let relax = &mut o.relaxation;
    relax.damping = g.take("damping", relax.damping)?;
    relax.beta = g.take("beta", relax.beta)?;
    let stop = &mut relax.stop;
    stop.max_steps = g.take("max_steps", stop.max_steps)?;
    stop.displacement_tolerance = g.take("displacement_tolerance", stop.displacement_tolerance)?;
    stop.force_tolerance = g.take("force_tolerance", stop.force_tolerance)?;
    stop.force_reference = g.take_choice("force_reference", stop.force_reference.name())?;
    stop.method = g.take_choice("method", stop.method.name())?;
    g.finish()
}

/// Groups `drying`, `front`, `evaporation` and `curing`: the drying programme.
fn programme_given(
    given: &Given<'_>,
    o: &mut SceneOptions,
    (height, film, density_water): (f64, f64, f64),
) -> PyResult<()> {
    let d = &mut o.drying;
    let drying = given.group("drying")?;
    d.rate = drying.take("rate", d.rate)?;
    d.p_max = drying.take("p_max", d.p_max)?;
    d.record_at = drying.take("record_at", std::mem::take(&mut d.record_at))?;
    d.curve_every = drying.take("curve_every", d.curve_every)?;
    let control = drying.take_name("control", control_name(d.programme.control))?;
    let time_max = drying.take("time_max", d.programme.time_max)?;
    drying.finish()?;
    let front = given.group("front")?;
    d.capillary = front.take_choice("capillary_forces", d.capillary.name())?;
    d.front_update = crate::scene::front_update(
        &front.take_name("update", front_update_name(d.front_update))?,
        front.take("every_k_steps", DEFAULT_FRONT_EVERY_K_STEPS)?,
        front.take("displacement", DEFAULT_FRONT_DISPLACEMENT)?,
    )?;
    front.finish()?;
    d.height = height;
    d.film = film;
    let evaporation = given.group("evaporation")?;
    let evaporation_rate = evaporation.take("rate", DEFAULT_EVAPORATION_RATE)?;
    let acceleration = time_acceleration_given(&evaporation)?;
    evaporation.finish()?;
    d.programme = Programme {
        control: crate::scene::control(&control, evaporation_rate)?,
        time_acceleration: crate::scene::time_acceleration(
            acceleration,
            &control,
            (height, film, density_water),
            (evaporation_rate, d.rate),
        ),
        curing: curing_given(given)?,
        time_max,
    };
    Ok(())
}

/// The scene's options from `options` for a specimen of `height` and `film` (m) whose water has
/// `density_water` (kg/m^3).
pub fn scene_options(
    py: Python<'_>,
    options: Option<&Bound<'_, PyDict>>,
    specimen: (f64, f64, f64),
) -> PyResult<SceneOptions> {
    let given = Given::new(py, options)?;
    let mut o = SceneOptions::default();
    engine_given(&given, &mut o)?;
    relaxation_given(&given, &mut o)?;
    programme_given(&given, &mut o, specimen)?;
    o.solver = solver_given(&given, &o.solver)?;
    given.finish()?;
    Ok(o)
}
