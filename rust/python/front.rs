//! Bindings for the `front` concern: conversion, shape checks, GIL release, error mapping.
//! The geometry and physics are in `crate::front` and `crate::forces::capillary`.

use nalgebra::Vector2;
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use super::to_py_err;
use crate::forces::capillary::CapillaryModel;
use crate::front::{compute, Front, FrontInput};

/// The water front at one pressure (exact geometry; SI units). Built by `front_compute`.
#[pyclass(name = "FrontResult", module = "drysusp._core", frozen)]
pub struct PyFrontResult {
    inner: Front,
}

fn matrix<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    flat: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, flat).reshape([rows, cols])
}

fn int_matrix<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    flat: Vec<i64>,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    PyArray1::from_vec(py, flat).reshape([rows, cols])
}

#[pymethods]
impl PyFrontResult {
    /// Capillary pressure p, Pa.
    #[getter]
    fn pressure(&self) -> f64 {
        self.inner.pressure
    }
    /// Surface tension, N/m.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma
    }
    /// Meniscus radius r = 2 gamma / p, m.
    #[getter]
    fn meniscus_radius(&self) -> f64 {
        self.inner.meniscus_radius
    }
    /// Mold width, m.
    #[getter]
    fn width(&self) -> f64 {
        self.inner.width
    }
    /// Rim height (initial water level), m.
    #[getter]
    fn height(&self) -> f64 {
        self.inner.height
    }
    /// Air inside the mold below the rim, m^2 per m depth.
    #[getter]
    fn air_area(&self) -> f64 {
        self.inner.air_area
    }
    /// Water inside the mold below the rim, m^2 per m depth.
    #[getter]
    fn water_area(&self) -> f64 {
        self.inner.water_area
    }
    /// Particle area below the rim, m^2 per m depth.
    #[getter]
    fn solid_area(&self) -> f64 {
        self.inner.solid_area
    }
    /// Whether air touches the mold bottom.
    #[getter]
    fn reached_bottom(&self) -> bool {
        self.inner.reached_bottom
    }

    /// Water loss per unit top area, kg/m^2, for water density `density_water` (kg/m^3).
    #[pyo3(signature = (density_water))]
    fn water_loss(&self, density_water: f64) -> PyResult<f64> {
        crate::error::require_positive("density_water", density_water, "kg/m^3")
            .map_err(to_py_err)?;
        Ok(self.inner.water_loss(density_water))
    }

    /// Water loss without the bleeding film `film` (m), kg/m^2.
    #[pyo3(signature = (density_water, film))]
    fn water_loss_without_film(&self, density_water: f64, film: f64) -> PyResult<f64> {
        crate::error::require_positive("density_water", density_water, "kg/m^3")
            .map_err(to_py_err)?;
        crate::error::require_non_negative("film", film, "m").map_err(to_py_err)?;
        Ok(self.inner.water_loss_without_film(density_water, film))
    }

    /// The next air-entry pressure (Pa) for this frozen configuration, or None.
    fn next_entry_pressure(&self) -> Option<f64> {
        self.inner.next_entry_pressure()
    }

    /// Menisci as (M, 5) float64: centre x, centre y, radius (m), start, end angle (rad).
    fn menisci<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.inner.menisci;
        let flat = m
            .iter()
            .flat_map(|a| [a.centre.x, a.centre.y, a.radius, a.start_angle, a.end_angle])
            .collect();
        matrix(py, m.len(), 5, flat)
    }

    /// The two solids each meniscus touches, (M, 2) int64 (particle index, or -1 left face,
    /// -2 right face, -3 bottom, -4 left rim corner, -5 right rim corner).
    fn meniscus_solids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let m = &self.inner.menisci;
        int_matrix(
            py,
            m.len(),
            2,
            m.iter().flat_map(|a| [a.solids[0].code(), a.solids[1].code()]).collect(),
        )
    }

    /// Dry arcs as (K, 2) float64 start, end angle (rad, counter-clockwise).
    fn dry_arcs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let d = &self.inner.dry_arcs;
        matrix(py, d.len(), 2, d.iter().flat_map(|a| [a.start_angle, a.end_angle]).collect())
    }

    /// The particle of each dry arc, (K,) int64.
    fn dry_arc_particles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(py, self.inner.dry_arcs.iter().map(|a| a.particle as i64).collect())
    }

    /// Dry face segments as (S, 4) float64: x0, y0, x1, y1 (m).
    fn dry_segments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let d = &self.inner.dry_segments;
        matrix(
            py,
            d.len(),
            4,
            d.iter().flat_map(|s| [s.start.x, s.start.y, s.end.x, s.end.y]).collect(),
        )
    }

    /// The face of each dry segment, (S,) int64 (-1 left, -2 right, -3 bottom).
    fn dry_segment_faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(py, self.inner.dry_segments.iter().map(|s| s.face.code()).collect())
    }

    /// Capillary force on each particle, (N, 2) float64, N.
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = &self.inner.forces;
        matrix(py, f.len(), 2, f.iter().flat_map(|v| [v.x, v.y]).collect())
    }

    /// Air-entry events since `previous`: (solid a, solid b, x (m), y (m), pressure (Pa)).
    fn entry_events(&self) -> Vec<(i64, i64, f64, f64, f64)> {
        self.inner
            .entry_events
            .iter()
            .map(|e| {
                (e.throat[0].code(), e.throat[1].code(), e.position.x, e.position.y, e.pressure)
            })
            .collect()
    }

    /// Particle clusters surrounded by air, each a sorted list of particle indices.
    fn islands(&self) -> Vec<Vec<usize>> {
        self.inner.islands.clone()
    }

    /// The water bodies that carry capillary loads, the one in contact with the mold first:
    /// (particle indices, touches the mold, water area m^2 per m, depth m or None, net force
    /// x and y N, net torque about the centroid N m, sum of the force magnitudes N).
    #[allow(clippy::type_complexity)]
    fn bodies(&self) -> Vec<(Vec<usize>, bool, f64, Option<f64>, f64, f64, f64, f64)> {
        self.inner
            .bodies
            .iter()
            .map(|b| {
                (
                    b.particles.clone(),
                    b.touches_mold,
                    b.water_area,
                    b.depth,
                    b.net_force.x,
                    b.net_force.y,
                    b.net_torque,
                    b.load,
                )
            })
            .collect()
    }

    /// Water cut off from the bulk: (particle indices, water area in m^2 per m depth).
    fn pockets(&self) -> Vec<(Vec<usize>, f64)> {
        self.inner.pockets.iter().map(|p| (p.particles.clone(), p.water_area)).collect()
    }

    /// The lowest air point of each column of width `column` (m) across the mold, (K,) float64
    /// m (the rim height where air has not gone below it).
    fn air_profile<'py>(
        &self,
        py: Python<'py>,
        column: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let column = positive_column(column, self.inner.width)?;
        Ok(PyArray1::from_vec(py, self.inner.air_profile(column)))
    }

    /// The deepest notch of the air profile: (depth m, x m, y m, mean surface level m).
    fn notch(&self, column: f64) -> PyResult<(f64, f64, f64, f64)> {
        let n = self.inner.notch(positive_column(column, self.inner.width)?);
        Ok((n.depth, n.position.x, n.position.y, n.surface_level))
    }

    /// The air boundary as closed polylines, a list of (K, 2) float64 arrays (m), with about
    /// `points_per_radian` points per radian of arc.
    #[pyo3(signature = (points_per_radian = 20.0))]
    fn air_boundary<'py>(
        &self,
        py: Python<'py>,
        points_per_radian: f64,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        if !points_per_radian.is_finite() || points_per_radian <= 0.0 {
            return Err(PyValueError::new_err(format!(
                "points_per_radian: must be a finite value > 0, got {points_per_radian}"
            )));
        }
        self.inner
            .air_boundary(points_per_radian)
            .into_iter()
            .map(|line| {
                let n = line.len();
                matrix(py, n, 2, line.iter().flat_map(|p| [p.x, p.y]).collect())
            })
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "FrontResult(pressure={} Pa, air_area={:e} m^2, menisci={}, reached_bottom={})",
            self.inner.pressure,
            self.inner.air_area,
            self.inner.menisci.len(),
            self.inner.reached_bottom
        )
    }
}

/// The water front for particles `positions` (N, 2) and `radii` (N,) (float64, m) in a mold
/// `width` x `height` (m) at capillary pressure `pressure` (Pa) with surface tension `gamma`
/// (N/m); `forces` is "balanced", "full" or "pressure_only"; `previous` carries the drainage
/// markers.
#[pyfunction]
#[pyo3(signature = (positions, radii, width, height, pressure, gamma = 0.07275, forces = "balanced", previous = None))]
#[allow(clippy::too_many_arguments)]
fn front_compute(
    py: Python<'_>,
    positions: PyReadonlyArray2<'_, f64>,
    radii: PyReadonlyArray1<'_, f64>,
    width: f64,
    height: f64,
    pressure: f64,
    gamma: f64,
    forces: &str,
    previous: Option<&Bound<'_, PyFrontResult>>,
) -> PyResult<PyFrontResult> {
    let shape = positions.shape();
    if shape[1] != 2 {
        return Err(PyValueError::new_err(format!(
            "positions: must have shape (N, 2), got ({}, {})",
            shape[0], shape[1]
        )));
    }
    if radii.len() != shape[0] {
        return Err(PyValueError::new_err(format!(
            "radii: must have shape (N,) matching positions (N = {}), got {}",
            shape[0],
            radii.len()
        )));
    }
    let model = CapillaryModel::parse(forces).map_err(to_py_err)?;
    let centres: Vec<Vector2<f64>> =
        positions.as_array().rows().into_iter().map(|row| Vector2::new(row[0], row[1])).collect();
    let radii: Vec<f64> = radii.as_array().iter().copied().collect();
    let prev = previous.map(|p| p.get());
    let result = py.detach(|| {
        let input =
            FrontInput { positions: &centres, radii: &radii, width, height, near_pairs: None };
        compute(&input, pressure, gamma, model, prev.map(|p| &p.inner))
    });
    Ok(PyFrontResult { inner: result.map_err(to_py_err)? })
}

/// The front's geometry as named arrays in `d` (snapshots of a drying run); the names and
/// layouts are those of the `FrontResult` methods, the air boundary as `front_line_NNN`.
pub(crate) fn front_arrays(
    py: Python<'_>,
    front: &Front,
    d: &Bound<'_, pyo3::types::PyDict>,
) -> PyResult<()> {
    let r = PyFrontResult { inner: front.clone() };
    d.set_item("meniscus_radius", front.meniscus_radius)?;
    d.set_item("air_area", front.air_area)?;
    d.set_item("water_area", front.water_area)?;
    d.set_item("solid_area", front.solid_area)?;
    d.set_item("reached_bottom", front.reached_bottom)?;
    d.set_item("menisci", r.menisci(py)?)?;
    d.set_item("meniscus_solids", r.meniscus_solids(py)?)?;
    d.set_item("dry_arcs", r.dry_arcs(py)?)?;
    d.set_item("dry_arc_particles", r.dry_arc_particles(py))?;
    d.set_item("dry_segments", r.dry_segments(py)?)?;
    d.set_item("dry_segment_faces", r.dry_segment_faces(py))?;
    for (k, line) in r.air_boundary(py, 20.0)?.into_iter().enumerate() {
        d.set_item(format!("front_line_{k:03}"), line)?;
    }
    Ok(())
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFrontResult>()?;
    m.add_function(wrap_pyfunction!(front_compute, m)?)?;
    Ok(())
}

fn positive_column(column: f64, width: f64) -> PyResult<f64> {
    if !column.is_finite() || column <= 0.0 || column > width {
        return Err(PyValueError::new_err(format!(
            "column: must be a finite width in (0, {width}] m, got {column}"
        )));
    }
    Ok(column)
}
