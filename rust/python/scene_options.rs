//! A scene's options from one Python dict keyed by the scene option names (those of
//! `scene_defaults` and `drysusp.Scene.drying`): every key the dict lacks takes the core's
//! default (`SceneOptions::default()`), and a key the core does not know is an error naming it.
//! Conversion only; the core validates the values.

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

/// The keys of a dict, taken one by one; what is left at the end is unknown.
struct Given<'py> {
    left: Bound<'py, PyDict>,
}

impl<'py> Given<'py> {
    fn new(py: Python<'py>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Self> {
        let left = match options {
            Some(d) => d.copy()?,
            None => PyDict::new(py),
        };
        Ok(Given { left })
    }

    /// The value under `key` (removed), or `default` where the dict has none.
    fn take<T: for<'a> FromPyObject<'a, 'py>>(&self, key: &str, default: T) -> PyResult<T> {
        match self.left.get_item(key)? {
            None => Ok(default),
            Some(value) => {
                self.left.del_item(key)?;
                value.extract::<T>().map_err(|e| {
                    PyValueError::new_err(format!("{key}: {}", Into::<PyErr>::into(e)))
                })
            }
        }
    }

    fn take_name(&self, key: &str, default: &str) -> PyResult<String> {
        self.take(key, default.to_string())
    }

    /// A choice option under `key`, parsed by the core; a wrong name's error names `key`.
    fn take_choice<T: std::str::FromStr<Err = Error>>(
        &self,
        key: &str,
        default: &str,
    ) -> PyResult<T> {
        self.take_name(key, default)?.parse().map_err(|e| match e {
            Error::InvalidInput { message, .. } => {
                PyValueError::new_err(format!("{key}: {message}"))
            }
            other => to_py_err(other),
        })
    }

    fn finish(self) -> PyResult<()> {
        if self.left.is_empty() {
            return Ok(());
        }
        let keys: Vec<String> = self.left.keys().iter().map(|k| k.to_string()).collect();
        Err(PyValueError::new_err(format!(
            "options: unknown key(s) {}; the scene options are those of drysusp._core.scene_defaults()",
            keys.join(", ")
        )))
    }
}

/// `time_acceleration`: "auto" (None) or a number, real s per pseudo s.
fn time_acceleration_given(given: &Given<'_>) -> PyResult<Option<f64>> {
    let value: Option<Bound<'_, PyAny>> = given.take("time_acceleration", None)?;
    match value {
        None => Ok(None),
        Some(v) if v.extract::<String>().is_ok_and(|s| s == "auto") => Ok(None),
        Some(v) => v.extract::<f64>().map(Some).map_err(|_| {
            PyValueError::new_err(format!(
                "time_acceleration: expected \"auto\" or a number (real s per pseudo s), got {v}"
            ))
        }),
    }
}

/// `curing`: None, or a dict of `threshold`, `rewet_to` (Pa, or fractions of the entry pressure
/// with `relative_to_entry`) and `rewet_rate` (kg/m^2/s).
fn curing_given(given: &Given<'_>) -> PyResult<Option<Curing>> {
    let table: Option<Bound<'_, PyDict>> = given.take("curing", None)?;
    let Some(table) = table else { return Ok(None) };
    let curing = Given { left: table.copy()? };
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
    curing.finish().map_err(|e| PyValueError::new_err(format!("curing: {e}")))?;
    Ok(Some(parsed))
}

/// The implicit scheme's options (`implicit_*` keys), or the explicit engine.
fn solver_given(given: &Given<'_>, default: &Solver) -> PyResult<Solver> {
    let name = given.take_name("solver", default.name())?;
    let d = ImplicitOptions::default();
    let implicit = ImplicitOptions {
        increment: given.take("implicit_increment", d.increment)?,
        adaptive: given.take("implicit_adaptive", d.adaptive)?,
        max_increment: given.take("implicit_max_increment", d.max_increment)?,
        min_increment: given.take("implicit_min_increment", d.min_increment)?,
        displacement_tolerance: given
            .take("implicit_displacement_tolerance", d.displacement_tolerance)?,
        displacement_floor: given.take("implicit_displacement_floor", d.displacement_floor)?,
        force_tolerance: given.take("implicit_force_tolerance", d.force_tolerance)?,
        force_reference: given.take_choice("implicit_force_reference", d.force_reference.name())?,
        max_iterations: given.take("implicit_max_iterations", d.max_iterations)?,
        stiffness: given.take_choice("implicit_stiffness", d.stiffness.name())?,
        line_search: given.take("implicit_line_search", d.line_search)?,
        linear_solver: given.take_choice("implicit_linear_solver", d.linear_solver.name())?,
        fallback: given.take_choice("implicit_fallback", d.fallback.name())?,
        fallback_steps: given.take("implicit_fallback_steps", d.fallback_steps)?,
    };
    Ok(match name.parse::<Solver>()? {
        Solver::Explicit => Solver::Explicit,
        Solver::Implicit(_) => Solver::Implicit(implicit),
    })
}

/// The scene's options from `options` for a specimen of `height` and `film` (m) whose water has
/// `density_water` (kg/m^3).
pub fn scene_options(
    py: Python<'_>,
    options: Option<&Bound<'_, PyDict>>,
    (height, film, density_water): (f64, f64, f64),
) -> PyResult<SceneOptions> {
    let given = Given::new(py, options)?;
    let mut o = SceneOptions::default();
    let engine = &mut o.engine;
    engine.beta = given.take("beta", engine.beta)?;
    engine.damping = given.take("damping", engine.damping)?;
    engine.threads = given.take("threads", engine.threads)?;
    engine.skin = given.take("skin", engine.skin)?;
    engine.effects.gravity = given.take("gravity", engine.effects.gravity)?;
    engine.time_step_rule = given.take_choice("time_step_rule", engine.time_step_rule.name())?;

    let relax = &mut o.relaxation;
    relax.damping = given.take("relax_damping", relax.damping)?;
    relax.beta = given.take("relax_beta", relax.beta)?;
    let stop = &mut relax.stop;
    stop.max_steps = given.take("relax_max_steps", stop.max_steps)?;
    stop.displacement_tolerance =
        given.take("relax_displacement_tolerance", stop.displacement_tolerance)?;
    stop.force_tolerance = given.take("relax_force_tolerance", stop.force_tolerance)?;
    stop.force_reference =
        given.take_choice("relax_force_reference", stop.force_reference.name())?;
    stop.method = given.take_choice("relax_method", stop.method.name())?;

    let d = &mut o.drying;
    d.rate = given.take("rate", d.rate)?;
    d.p_max = given.take("p_max", d.p_max)?;
    d.record_at = given.take("record_at", std::mem::take(&mut d.record_at))?;
    d.curve_every = given.take("curve_every", d.curve_every)?;
    d.capillary = given.take_choice("capillary_forces", d.capillary.name())?;
    d.front_update = crate::scene::front_update(
        &given.take_name("front_update", front_update_name(d.front_update))?,
        given.take("front_every_k_steps", DEFAULT_FRONT_EVERY_K_STEPS)?,
        given.take("front_displacement", DEFAULT_FRONT_DISPLACEMENT)?,
    )?;
    d.height = height;
    d.film = film;
    let control = given.take_name("control", control_name(d.programme.control))?;
    let evaporation_rate = given.take("evaporation_rate", DEFAULT_EVAPORATION_RATE)?;
    d.programme = Programme {
        control: crate::scene::control(&control, evaporation_rate)?,
        time_acceleration: crate::scene::time_acceleration(
            time_acceleration_given(&given)?,
            &control,
            (height, film, density_water),
            (evaporation_rate, d.rate),
        ),
        curing: curing_given(&given)?,
        time_max: given.take("time_max", d.programme.time_max)?,
    };
    o.solver = solver_given(&given, &o.solver)?;
    o.movie_every = given.take("movie_every_pa", o.movie_every)?;
    given.finish()?;
    Ok(o)
}
