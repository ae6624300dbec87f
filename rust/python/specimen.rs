//! Bindings for the `specimen` concern: size distributions and specimens. Conversion and
//! validation only; generation lives in `crate::specimen`.

use nalgebra::Vector2;
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt, PyString};

use super::to_py_err;
use crate::specimen::{GeneratorOptions, Psd, SizeClass, Specimen};

/// A particle size distribution by area content per size class (diameters in m).
#[pyclass(name = "PSD", module = "drysusp._core", frozen)]
#[derive(Clone)]
pub struct PyPsd {
    pub inner: Psd,
}

#[pymethods]
impl PyPsd {
    /// User classes `[(d_min, d_max, area_fraction), ...]`, diameters in m, fractions adding up to 1.
    #[new]
    #[pyo3(signature = (classes))]
    fn new(classes: Vec<(f64, f64, f64)>) -> PyResult<Self> {
        let classes = classes
            .into_iter()
            .map(|(d_min, d_max, area_fraction)| SizeClass { d_min, d_max, area_fraction })
            .collect();
        Ok(PyPsd { inner: Psd::new(classes).map_err(to_py_err)? })
    }

    /// A Table 2 preset: "2-64", "2-32" or "4-32" (diameter range in µm).
    #[staticmethod]
    #[pyo3(signature = (name))]
    fn preset(name: &str) -> PyResult<Self> {
        Ok(PyPsd { inner: Psd::preset(name).map_err(to_py_err)? })
    }

    /// Names of the Table 2 presets.
    #[staticmethod]
    fn preset_names() -> Vec<&'static str> {
        crate::specimen::PRESET_NAMES.to_vec()
    }

    /// The classes `(d_min m, d_max m, area_fraction)`, smallest diameters first.
    #[getter]
    fn classes(&self) -> Vec<(f64, f64, f64)> {
        self.inner.classes().iter().map(|c| (c.d_min, c.d_max, c.area_fraction)).collect()
    }

    /// The preset name, or None for user classes.
    #[getter]
    fn name(&self) -> Option<String> {
        self.inner.name().map(str::to_string)
    }

    /// Smallest particle diameter, m.
    #[getter]
    fn d_min(&self) -> f64 {
        self.inner.d_min()
    }

    /// Largest particle diameter, m.
    #[getter]
    fn d_max(&self) -> f64 {
        self.inner.d_max()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyPsd>() {
            Ok(o) => o.get().inner == self.inner,
            Err(_) => false,
        }
    }

    fn __repr__(&self) -> String {
        match self.inner.name() {
            Some(name) => format!("PSD.preset({name:?})"),
            None => {
                let parts: Vec<String> =
                    self.classes().iter().map(|(a, b, f)| format!("({a:e}, {b:e}, {f})")).collect();
                format!("PSD(classes=[{}])", parts.join(", "))
            }
        }
    }
}

/// A particle arrangement in the mold (SI units). Built by `generate` or `from_arrays`.
#[pyclass(name = "Specimen", module = "drysusp._core", frozen)]
#[derive(Clone)]
pub struct PySpecimen {
    pub inner: Specimen,
}

/// The core specimen behind a `drysusp._core.Specimen` or anything holding one as `.core`
/// (the Python `drysusp.Specimen`). For other bindings that take a specimen.
#[allow(dead_code)]
pub(crate) fn extract_specimen(obj: &Bound<'_, PyAny>) -> PyResult<Specimen> {
    if let Ok(s) = obj.cast::<PySpecimen>() {
        return Ok(s.get().inner.clone());
    }
    if let Ok(core) = obj.getattr("core") {
        if let Ok(s) = core.cast::<PySpecimen>() {
            return Ok(s.get().inner.clone());
        }
    }
    Err(PyTypeError::new_err("specimen: expected a drysusp.Specimen"))
}

fn psd_argument(psd: &Bound<'_, PyAny>) -> PyResult<Psd> {
    if let Ok(p) = psd.cast::<PyPsd>() {
        return Ok(p.get().inner.clone());
    }
    if let Ok(name) = psd.cast::<PyString>() {
        return Psd::preset(&name.to_string()).map_err(to_py_err);
    }
    Err(PyTypeError::new_err(
        "psd: expected a preset name (\"2-64\", \"2-32\", \"4-32\") or a drysusp.PSD",
    ))
}

/// An integer argument in [lo, hi], as a ValueError naming the parameter otherwise.
fn bounded_int(name: &str, value: &Bound<'_, PyAny>, lo: u64, hi: u64) -> PyResult<u64> {
    if value.is_instance_of::<PyBool>() || !value.is_instance_of::<PyInt>() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected an integer, got {}",
            value.get_type().name().map(|n| n.to_string()).unwrap_or_default()
        )));
    }
    match value.extract::<u64>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        _ => Err(PyValueError::new_err(format!(
            "{name}: must be an integer in [{lo}, {hi}], got {value}"
        ))),
    }
}

fn seed_argument(seed: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    match seed {
        Some(s) if !s.is_none() => bounded_int("seed", s, 0, u64::MAX).map(Some),
        _ => Ok(None),
    }
}

fn count_argument(name: &str, value: i64) -> PyResult<u32> {
    u32::try_from(value).ok().filter(|&v| v >= 1).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{name}: must be an integer in [1, {}], got {value}",
            u32::MAX
        ))
    })
}

#[pymethods]
impl PySpecimen {
    /// Generates a specimen with the stochastic-heuristic algorithm (paper 2.1): `width` and
    /// `height` (m, height = initial water level, film included), `psd` a preset name or PSD,
    /// `content` the particle area fraction of width x height in (0, 1), `film` (m) the free
    /// distance below the rim, `seed` an integer in [0, 2**64 - 1]. `min_gap` (m) is the smallest
    /// gap between particles and to the faces.
    #[staticmethod]
    #[pyo3(signature = (width, height, psd, content, film, seed, *, min_gap = 0.0, max_shifts = 16, max_attempts = 20000))]
    #[allow(clippy::too_many_arguments)]
    fn generate(
        py: Python<'_>,
        width: f64,
        height: f64,
        psd: &Bound<'_, PyAny>,
        content: f64,
        film: f64,
        seed: &Bound<'_, PyAny>,
        min_gap: f64,
        max_shifts: i64,
        max_attempts: i64,
    ) -> PyResult<Self> {
        let psd = psd_argument(psd)?;
        let seed = bounded_int("seed", seed, 0, u64::MAX)?;
        let options = GeneratorOptions {
            min_gap,
            max_shifts: count_argument("max_shifts", max_shifts)?,
            max_attempts: count_argument("max_attempts", max_attempts)?,
        };
        let inner = py
            .detach(|| Specimen::generate(width, height, &psd, content, film, seed, &options))
            .map_err(to_py_err)?;
        Ok(PySpecimen { inner })
    }

    /// An exact configuration: `positions` (N, 2) float64 centres and `radii` (N,) float64 in m,
    /// in a mold `width` x `height` (m) with a bleeding film `film` (m). Values must be finite,
    /// radii > 0, no particle may cross a mold face or reach above the rim; overlaps are allowed.
    #[staticmethod]
    #[pyo3(signature = (positions, radii, width, height, film = 0.0, seed = None))]
    fn from_arrays(
        positions: PyReadonlyArray2<'_, f64>,
        radii: PyReadonlyArray1<'_, f64>,
        width: f64,
        height: f64,
        film: f64,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let shape = positions.shape();
        if shape[1] != 2 {
            return Err(PyValueError::new_err(format!(
                "positions: must have shape (N, 2), got ({}, {})",
                shape[0], shape[1]
            )));
        }
        let seed = seed_argument(seed)?;
        let p = positions.as_array();
        let centres: Vec<Vector2<f64>> =
            p.rows().into_iter().map(|row| Vector2::new(row[0], row[1])).collect();
        let radii: Vec<f64> = radii.as_array().iter().copied().collect();
        let inner =
            Specimen::from_arrays(centres, radii, width, height, film, seed).map_err(to_py_err)?;
        Ok(PySpecimen { inner })
    }

    /// Particle centres, (N, 2) float64, m (a copy).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self.inner.positions.iter().flat_map(|c| [c.x, c.y]).collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.len(), 2])
    }

    /// Particle radii, (N,) float64, m (a copy).
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.radii.clone())
    }

    /// Mold width, m.
    #[getter]
    fn width(&self) -> f64 {
        self.inner.width
    }

    /// Initial water level (the rim), m; includes the film.
    #[getter]
    fn height(&self) -> f64 {
        self.inner.height
    }

    /// Bleeding-film thickness, m.
    #[getter]
    fn film(&self) -> f64 {
        self.inner.film
    }

    /// The generator's seed, or None.
    #[getter]
    fn seed(&self) -> Option<u64> {
        self.inner.seed
    }

    /// Particle area over width x height (film included): the achieved area content.
    #[getter]
    fn content(&self) -> f64 {
        self.inner.area_content()
    }

    /// Pairs `(i, j, gap)` with i < j whose surface gap (m) is below `threshold` (m).
    #[pyo3(signature = (threshold))]
    fn pairs_closer_than(&self, threshold: f64) -> PyResult<Vec<(usize, usize, f64)>> {
        if !threshold.is_finite() {
            return Err(PyValueError::new_err(format!(
                "threshold: must be a finite distance in m, got {threshold}"
            )));
        }
        Ok(self.inner.pairs_closer_than(threshold))
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PySpecimen>() {
            Ok(o) => o.get().inner == self.inner,
            Err(_) => false,
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Specimen(width={:e} m, height={:e} m, film={:e} m, particles={}, content={:.4}, seed={:?})",
            self.inner.width,
            self.inner.height,
            self.inner.film,
            self.inner.len(),
            self.inner.area_content(),
            self.inner.seed
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPsd>()?;
    m.add_class::<PySpecimen>()?;
    Ok(())
}
