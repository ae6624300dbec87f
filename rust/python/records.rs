//! A drying run's records as Python values: curve rows as one float64 array, snapshots and
//! movie frames as dicts of arrays, the events as dicts. Conversion only.

use numpy::{PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::cracks::{Gap, Opening};
use crate::drying::{
    CurveRow, DryingRun, Entry, EntrySite, FaceSeparation, Frame, GapEvent, Snapshot,
};
use crate::scene::SceneRun;

/// Columns of a curve row, in the order of ``drysusp.io.CURVE_COLUMNS``.
const CURVE_COLUMNS: usize = 19;

/// Sampling of the front's arcs in a movie frame (points per radian): enough to draw.
const FRAME_POINTS_PER_RADIAN: f64 = 8.0;

/// Curve rows as a (K, 19) float64 array.
pub(super) fn rows_array<'py>(
    py: Python<'py>,
    rows: &[CurveRow],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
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
                r.crack_opening,
                r.gaps as f64,
                r.deep_gaps as f64,
                r.stress_ratio,
                r.widest_throat,
                r.face_opening_left,
                r.face_opening_right,
            ]
        })
        .collect();
    numpy::PyArray1::from_vec(py, flat).reshape([rows.len(), CURVE_COLUMNS])
}

fn points<'py>(
    py: Python<'py>,
    v: &[nalgebra::Vector2<f64>],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|p| [p.x, p.y]).collect();
    numpy::PyArray1::from_vec(py, flat).reshape([v.len(), 2])
}

/// A snapshot with the scene's radii and mold.
pub(super) fn snapshot_dict<'py>(
    py: Python<'py>,
    s: &Snapshot,
    scene: &SceneRun,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("pressure", s.pressure)?;
    d.set_item("requested_pressure", s.requested)?;
    d.set_item("positions", points(py, &s.positions)?)?;
    d.set_item("radii", numpy::PyArray1::from_slice(py, scene.radii()))?;
    d.set_item("forces", points(py, &s.forces)?)?;
    d.set_item("width", scene.width())?;
    d.set_item("height", scene.options().drying.height)?;
    d.set_item("film", scene.options().drying.film)?;
    if let Some(front) = &s.front {
        super::front::front_arrays(py, front, &d)?;
    }
    opening_arrays(py, &s.opening, &d)?;
    let layers: Vec<f64> =
        s.stress.iter().flat_map(|l| [l.bottom, l.top, l.xx, l.yy, l.xy]).collect();
    let count = s.stress.len();
    d.set_item("stress_layers", numpy::PyArray1::from_vec(py, layers).reshape([count, 5])?)?;
    site_arrays(py, &d, "entry_site", s.entry_sites.iter().map(|e| (e.x, e.pressure)))?;
    site_arrays(py, &d, "gap_site", s.gap_sites.iter().map(|g| (g.x, g.pressure)))?;
    site_arrays(py, &d, "deep_gap_site", s.deep_gap_sites.iter().map(|g| (g.x, g.pressure)))?;
    Ok(d)
}

/// Sites open at a snapshot as `{prefix}_x` (m) and `{prefix}_pressure` (Pa, when each opened).
fn site_arrays(
    py: Python<'_>,
    d: &Bound<'_, PyDict>,
    prefix: &str,
    sites: impl Iterator<Item = (f64, f64)>,
) -> PyResult<()> {
    let (x, p): (Vec<f64>, Vec<f64>) = sites.unzip();
    d.set_item(format!("{prefix}_x"), numpy::PyArray1::from_vec(py, x))?;
    d.set_item(format!("{prefix}_pressure"), numpy::PyArray1::from_vec(py, p))?;
    Ok(())
}

/// The opening profile of a snapshot: the cuts, the openings of both bands, the face
/// separations, noise and threshold, and the gaps.
fn opening_arrays(py: Python<'_>, o: &Opening, d: &Bound<'_, PyDict>) -> PyResult<()> {
    d.set_item("opening_cuts", numpy::PyArray1::from_slice(py, &o.cuts))?;
    d.set_item("opening", numpy::PyArray1::from_slice(py, &o.delta))?;
    d.set_item("deep_opening", numpy::PyArray1::from_slice(py, &o.deep_delta))?;
    d.set_item("face_opening", numpy::PyArray1::from_vec(py, vec![o.left_face, o.right_face]))?;
    d.set_item("opening_noise", o.noise)?;
    d.set_item("opening_threshold", o.threshold)?;
    let column = |f: fn(&Gap) -> f64| -> Vec<f64> { o.gaps.iter().map(f).collect() };
    d.set_item("gap_x", numpy::PyArray1::from_vec(py, column(|g| g.x)))?;
    d.set_item("gap_opening", numpy::PyArray1::from_vec(py, column(|g| g.opening)))?;
    d.set_item("gap_deep_opening", numpy::PyArray1::from_vec(py, column(|g| g.deep_opening)))?;
    d.set_item("gap_deep", numpy::PyArray1::from_vec(py, o.gaps.iter().map(|g| g.deep).collect()))?;
    d.set_item(
        "gap_broken_bonds",
        numpy::PyArray1::from_vec(py, o.gaps.iter().map(|g| g.broken_bonds as i64).collect()),
    )?;
    Ok(())
}

fn gap_event_dict<'py>(py: Python<'py>, g: &GapEvent) -> PyResult<Bound<'py, PyDict>> {
    let e = PyDict::new(py);
    e.set_item("pressure", g.pressure)?;
    e.set_item("step", g.step)?;
    e.set_item("x", g.x)?;
    e.set_item("opening", g.opening)?;
    e.set_item("deep_opening", g.deep_opening)?;
    Ok(e)
}

/// A movie frame: pressure, water loss, step, positions and the last front's air boundary as
/// one (K, 2) array of points with `front_offsets` (L + 1,) cutting it into closed loops.
pub(super) fn frame_dict<'py>(py: Python<'py>, f: &Frame) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("pressure", f.pressure)?;
    d.set_item("water_loss", f.water_loss)?;
    d.set_item("step", f.step)?;
    d.set_item("positions", points(py, &f.positions)?)?;
    let loops = f.front.as_ref().map(|front| front.air_boundary(FRAME_POINTS_PER_RADIAN));
    let mut offsets = vec![0u64];
    let mut flat = Vec::new();
    for line in loops.iter().flatten() {
        flat.extend(line.iter().flat_map(|p| [p.x, p.y]));
        offsets.push((flat.len() / 2) as u64);
    }
    let k = flat.len() / 2;
    d.set_item("front_points", numpy::PyArray1::from_vec(py, flat).reshape([k, 2])?)?;
    d.set_item("front_offsets", numpy::PyArray1::from_vec(py, offsets))?;
    Ok(d)
}

fn entry_site_dict<'py>(py: Python<'py>, s: &EntrySite) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x", s.x)?;
    d.set_item("pressure", s.pressure)?;
    d.set_item("step", s.step)?;
    d.set_item("first_entry", s.first_entry)?;
    d.set_item("entries", s.entries)?;
    Ok(d)
}

fn face_separation_dict<'py>(py: Python<'py>, f: &FaceSeparation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("pressure", f.pressure)?;
    d.set_item("step", f.step)?;
    d.set_item("opening", f.opening)?;
    d.set_item("threshold", f.threshold)?;
    Ok(d)
}

/// The sites of a run: air-entry sites, gap and deep-gap sites, the face separations.
fn set_sites(py: Python<'_>, d: &Bound<'_, PyDict>, run: &DryingRun) -> PyResult<()> {
    let sites: PyResult<Vec<_>> =
        run.entry_sites().iter().map(|s| entry_site_dict(py, s)).collect();
    d.set_item("sites", sites?)?;
    let gaps: PyResult<Vec<_>> = run.gap_sites().iter().map(|g| gap_event_dict(py, g)).collect();
    d.set_item("gap_sites", gaps?)?;
    let deep: PyResult<Vec<_>> =
        run.deep_gap_sites().iter().map(|g| gap_event_dict(py, g)).collect();
    d.set_item("deep_gap_sites", deep?)?;
    let faces = PyDict::new(py);
    for (side, f) in ["left", "right"].into_iter().zip(run.face_separations()) {
        faces.set_item(side, f.map(|f| face_separation_dict(py, &f)).transpose()?)?;
    }
    d.set_item("face_separations", faces)?;
    Ok(())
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

/// A dict of `items` (name, value) pairs.
fn dict<'py>(py: Python<'py>, items: &[(&str, Bound<'py, PyAny>)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in items {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// The events so far: air_entry, crack, end, breach, first_gap, first_deep_gap (dicts or None),
/// the lists of entries, sites, gap and deep-gap sites, the face separations (left, right),
/// refills, particles that left the mold, rewets and jumps, and the largest speed.
pub(super) fn events_dict<'py>(
    py: Python<'py>,
    run: Option<&DryingRun>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let Some(run) = run else {
        for key in ["air_entry", "crack", "end"] {
            d.set_item(key, py.None())?;
        }
        for key in ["entries", "refills", "left_mold"] {
            d.set_item(key, Vec::<i64>::new())?;
        }
        d.set_item("max_speed", 0.0)?;
        for key in ["breach", "first_gap", "first_deep_gap"] {
            d.set_item(key, py.None())?;
        }
        for key in ["rewets", "jumps", "sites", "gap_sites", "deep_gap_sites"] {
            d.set_item(key, Vec::<i64>::new())?;
        }
        let faces = PyDict::new(py);
        faces.set_item("left", py.None())?;
        faces.set_item("right", py.None())?;
        d.set_item("face_separations", faces)?;
        return Ok(d);
    };
    d.set_item("air_entry", run.air_entry().map(|e| entry_dict(py, e)).transpose()?)?;
    d.set_item("crack", run.crack().map(|e| entry_dict(py, e)).transpose()?)?;
    let end = run.end().map(|end| {
        dict(
            py,
            &[
                ("reason", end.reason.name().into_pyobject(py)?.into_any()),
                ("pressure", end.pressure.into_pyobject(py)?.into_any()),
                ("step", end.step.into_pyobject(py)?.into_any()),
            ],
        )
    });
    d.set_item("end", end.transpose()?)?;
    let entries: PyResult<Vec<_>> = run.entries().iter().map(|e| entry_dict(py, e)).collect();
    d.set_item("entries", entries?)?;
    set_water_events(py, &d, run)?;
    d.set_item("max_speed", run.max_speed())?;
    let breach = run.breach().map(|b| {
        let e = PyDict::new(py);
        e.set_item("pressure", b.pressure)?;
        e.set_item("step", b.step)?;
        e.set_item("depth", b.depth)?;
        e.set_item("position", (b.position.x, b.position.y))?;
        Ok::<_, PyErr>(e)
    });
    d.set_item("breach", breach.transpose()?)?;
    d.set_item("first_gap", run.first_gap().map(|g| gap_event_dict(py, g)).transpose()?)?;
    d.set_item("first_deep_gap", run.first_deep_gap().map(|g| gap_event_dict(py, g)).transpose()?)?;
    set_programme_events(py, &d, run)?;
    set_sites(py, &d, run)?;
    Ok(d)
}

/// The refills and the particles that left the mold, as lists of dicts.
fn set_water_events(py: Python<'_>, d: &Bound<'_, PyDict>, run: &DryingRun) -> PyResult<()> {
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
    Ok(())
}

/// The evaporation programme's rewets and Haines jumps, as lists of dicts.
fn set_programme_events(py: Python<'_>, d: &Bound<'_, PyDict>, run: &DryingRun) -> PyResult<()> {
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
    Ok(())
}
