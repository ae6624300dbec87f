//! Bindings for materials and the force law. Conversion and validation only; the physics is in
//! `crate::material` and `crate::forces`.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::to_py_err;
use crate::forces::interparticle::{evaluate, evaluate_potential, Term};
use crate::forces::InterparticleLaw;
use crate::material::{ForceEvaluation, Mapping, Material, MoldFaces};

/// A validated parameter set (SI units) with its force law built once.
#[pyclass(name = "Material", module = "drysusp._core", frozen)]
#[derive(Clone)]
pub struct PyMaterial {
    pub inner: Material,
    pub law: InterparticleLaw,
}

const FLOAT_FIELDS: [&str; 15] = [
    "hamaker",
    "zeta",
    "electrolyte_concentration",
    "valence",
    "permittivity",
    "temperature",
    "density_solid",
    "density_water",
    "surface_tension",
    "gravity",
    "f_p",
    "equilibrium_distance",
    "cutoff_taper",
    "friction",
    "tangential_stiffness_ratio",
];

fn float_field<'a>(m: &'a mut Material, name: &str) -> Option<&'a mut f64> {
    Some(match name {
        "hamaker" => &mut m.hamaker,
        "zeta" => &mut m.zeta,
        "electrolyte_concentration" => &mut m.electrolyte_concentration,
        "valence" => &mut m.valence,
        "permittivity" => &mut m.permittivity,
        "temperature" => &mut m.temperature,
        "density_solid" => &mut m.density_solid,
        "density_water" => &mut m.density_water,
        "surface_tension" => &mut m.surface_tension,
        "gravity" => &mut m.gravity,
        "f_p" => &mut m.f_p,
        "equilibrium_distance" => &mut m.equilibrium_distance,
        "cutoff_taper" => &mut m.cutoff_taper,
        "friction" => &mut m.friction,
        "tangential_stiffness_ratio" => &mut m.tangential_stiffness_ratio,
        _ => return None,
    })
}

fn extract_float(name: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!("{name}: expected a number, got a bool")));
    }
    value.extract::<f64>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{name}: expected a number, got {}",
            value.get_type().name().map(|n| n.to_string()).unwrap_or_default()
        ))
    })
}

impl PyMaterial {
    pub fn from_material(inner: Material) -> PyResult<Self> {
        let law = InterparticleLaw::new(&inner).map_err(to_py_err)?;
        Ok(PyMaterial { inner, law })
    }

    fn with_overrides(mut base: Material, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        if let Some(d) = overrides {
            for (key, value) in d.iter() {
                let name: String = key.extract()?;
                match name.as_str() {
                    "mapping" => {
                        let text: String = value
                            .extract()
                            .map_err(|_| PyTypeError::new_err("mapping: expected \"scale\" or \"shift\""))?;
                        base.mapping = Mapping::parse(&text).map_err(to_py_err)?;
                    }
                    "force_evaluation" => {
                        let text: String = value.extract().map_err(|_| {
                            PyTypeError::new_err("force_evaluation: expected \"table\" or \"exact\"")
                        })?;
                        base.force_evaluation = ForceEvaluation::parse(&text).map_err(to_py_err)?;
                    }
                    "mold_faces" => {
                        let text: String = value.extract().map_err(|_| {
                            PyTypeError::new_err("mold_faces: expected \"attracting\" or \"oiled\"")
                        })?;
                        base.mold_faces = MoldFaces::parse(&text).map_err(to_py_err)?;
                    }
                    "transition_distance" | "cutoff" => {
                        let v = if value.is_none() { None } else { Some(extract_float(&name, &value)?) };
                        if name == "cutoff" {
                            base.cutoff = v;
                        } else {
                            base.transition_distance = v;
                        }
                    }
                    _ => match float_field(&mut base, &name) {
                        Some(slot) => *slot = extract_float(&name, &value)?,
                        None => {
                            return Err(PyValueError::new_err(format!(
                                "{name}: unknown material parameter; known: {}, mapping, force_evaluation, mold_faces, transition_distance, cutoff",
                                FLOAT_FIELDS.join(", ")
                            )))
                        }
                    },
                }
            }
        }
        Self::from_material(base)
    }
}

#[pymethods]
impl PyMaterial {
    /// Fly-ash parameters with free overrides, e.g. ``Material(zeta=0.03)``.
    #[new]
    #[pyo3(signature = (**overrides))]
    fn new(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::with_overrides(Material::fly_ash(), overrides)
    }

    /// A preset ("fly_ash" or "cement_paste") with overrides.
    #[staticmethod]
    #[pyo3(signature = (name, **overrides))]
    fn preset(name: &str, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let base = match name {
            "fly_ash" => Material::fly_ash(),
            "cement_paste" => Material::cement_paste(),
            other => {
                return Err(PyValueError::new_err(format!(
                    "name: unknown material preset {other:?}; known: \"fly_ash\", \"cement_paste\""
                )))
            }
        };
        Self::with_overrides(base, overrides)
    }

    /// A copy with some parameters replaced.
    #[pyo3(signature = (**overrides))]
    fn replace(&self, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::with_overrides(self.inner.clone(), overrides)
    }

    /// Every parameter under its name (SI), derived values included.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let mut m = self.inner.clone();
        for name in FLOAT_FIELDS {
            let v = *float_field(&mut m, name).expect("every listed field exists");
            d.set_item(name, v)?;
        }
        d.set_item("mapping", self.inner.mapping.name())?;
        d.set_item("force_evaluation", self.inner.force_evaluation.name())?;
        d.set_item("mold_faces", self.inner.mold_faces.name())?;
        d.set_item("transition_distance", self.law.transition())?;
        d.set_item("cutoff", self.law.cutoff())?;
        d.set_item("debye_length", self.debye_length())?;
        d.set_item("equilibrium_distance_3d", self.equilibrium_distance_3d())?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Material(hamaker={:e} J, zeta={} V, electrolyte_concentration={} mol/m^3, density_solid={} kg/m^3, \
             f_p={:e} N/m^2, mapping={:?}, equilibrium_distance={:e} m{}{}{})",
            self.inner.hamaker,
            self.inner.zeta,
            self.inner.electrolyte_concentration,
            self.inner.density_solid,
            self.inner.f_p,
            self.inner.mapping.name(),
            self.inner.equilibrium_distance,
            if self.inner.friction > 0.0 {
                format!(", friction={}", self.inner.friction)
            } else {
                String::new()
            },
            match self.inner.force_evaluation {
                ForceEvaluation::Exact => String::new(),
                other => format!(", force_evaluation={:?}", other.name()),
            },
            match self.inner.mold_faces {
                MoldFaces::Attracting => String::new(),
                other => format!(", mold_faces={:?}", other.name()),
            }
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyMaterial>() {
            Ok(o) => o.get().inner == self.inner,
            Err(_) => false,
        }
    }

    #[getter]
    fn hamaker(&self) -> f64 {
        self.inner.hamaker
    }
    #[getter]
    fn zeta(&self) -> f64 {
        self.inner.zeta
    }
    #[getter]
    fn electrolyte_concentration(&self) -> f64 {
        self.inner.electrolyte_concentration
    }
    #[getter]
    fn valence(&self) -> f64 {
        self.inner.valence
    }
    #[getter]
    fn permittivity(&self) -> f64 {
        self.inner.permittivity
    }
    #[getter]
    fn temperature(&self) -> f64 {
        self.inner.temperature
    }
    #[getter]
    fn density_solid(&self) -> f64 {
        self.inner.density_solid
    }
    #[getter]
    fn density_water(&self) -> f64 {
        self.inner.density_water
    }
    #[getter]
    fn surface_tension(&self) -> f64 {
        self.inner.surface_tension
    }
    #[getter]
    fn gravity(&self) -> f64 {
        self.inner.gravity
    }
    #[getter]
    fn f_p(&self) -> f64 {
        self.inner.f_p
    }
    #[getter]
    fn mapping(&self) -> &'static str {
        self.inner.mapping.name()
    }
    /// How the force law is evaluated: "table" (a piecewise polynomial, the default) or "exact".
    #[getter]
    fn force_evaluation(&self) -> &'static str {
        self.inner.force_evaluation.name()
    }
    /// What the mold faces do: "attracting" (the particles' law, the default) or "oiled"
    /// (repulsion only).
    #[getter]
    fn mold_faces(&self) -> &'static str {
        self.inner.mold_faces.name()
    }
    #[getter]
    fn equilibrium_distance(&self) -> f64 {
        self.inner.equilibrium_distance
    }
    #[getter]
    fn cutoff_taper(&self) -> f64 {
        self.inner.cutoff_taper
    }
    /// Coulomb friction coefficient mu, dimensionless (0: the paper's frictionless model).
    #[getter]
    fn friction(&self) -> f64 {
        self.inner.friction
    }
    /// Tangential spring stiffness / the contact's normal stiffness, dimensionless.
    #[getter]
    fn tangential_stiffness_ratio(&self) -> f64 {
        self.inner.tangential_stiffness_ratio
    }
    #[getter]
    fn transition_distance(&self) -> f64 {
        self.law.transition()
    }
    #[getter]
    fn cutoff(&self) -> f64 {
        self.law.cutoff()
    }
    #[getter]
    fn debye_length(&self) -> f64 {
        self.inner.debye_length()
    }
    #[getter]
    fn equilibrium_distance_3d(&self) -> f64 {
        self.law.equilibrium_distance_3d()
    }
}

type Array<'py> = Bound<'py, PyArray1<f64>>;

fn contiguous<'a>(name: &str, array: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
    array
        .as_slice()
        .map_err(|_| PyTypeError::new_err(format!("{name}: expected a contiguous float64 array")))
}

/// One batch evaluation of `term` with the interpreter lock released.
fn evaluate_batch<'py>(
    py: Python<'py>,
    term: Term,
    material: &PyMaterial,
    a: &PyReadonlyArray1<'py, f64>,
    r1: &PyReadonlyArray1<'py, f64>,
    r2: Option<&PyReadonlyArray1<'py, f64>>,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let a = contiguous("a", a)?;
    let r1 = contiguous("r1", r1)?;
    let r2 = match r2 {
        Some(r2) => contiguous("r2", r2)?,
        None => &[],
    };
    let law = &material.law;
    let (force, slope) = py.detach(|| evaluate(law, term, a, r1, r2)).map_err(to_py_err)?;
    Ok((force.into_pyarray(py), slope.into_pyarray(py)))
}

/// Eq. 2, van der Waals force (N, positive = attraction) at physical 3D gaps `a` (m) between
/// particles of radii `r1`, `r2` (m); 1-D float64 arrays of equal length.
#[pyfunction]
#[pyo3(signature = (a, r1, r2, material))]
fn vdw_force<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    r1: PyReadonlyArray1<'py, f64>,
    r2: PyReadonlyArray1<'py, f64>,
    material: PyRef<'py, PyMaterial>,
) -> PyResult<Array<'py>> {
    Ok(evaluate_batch(py, Term::VanDerWaals, &material, &a, &r1, Some(&r2))?.0)
}

/// Eq. 3, electrostatic double-layer force (N, negative = repulsion) at physical 3D gaps `a` (m).
#[pyfunction]
#[pyo3(signature = (a, r1, r2, material))]
fn electrostatic_force<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    r1: PyReadonlyArray1<'py, f64>,
    r2: PyReadonlyArray1<'py, f64>,
    material: PyRef<'py, PyMaterial>,
) -> PyResult<Array<'py>> {
    Ok(evaluate_batch(py, Term::Electrostatic, &material, &a, &r1, Some(&r2))?.0)
}

/// The 2D model law between particles: (force N, dforce/da N/m) at 2D gaps `a` (m).
#[pyfunction]
#[pyo3(signature = (a, r1, r2, material))]
fn interparticle_force<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    r1: PyReadonlyArray1<'py, f64>,
    r2: PyReadonlyArray1<'py, f64>,
    material: PyRef<'py, PyMaterial>,
) -> PyResult<(Array<'py>, Array<'py>)> {
    evaluate_batch(py, Term::Pair, &material, &a, &r1, Some(&r2))
}

/// The 2D model law between a particle of radius `r` (m) and a mold face (R = 2 r).
#[pyfunction]
#[pyo3(signature = (a, r, material))]
fn face_force<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    r: PyReadonlyArray1<'py, f64>,
    material: PyRef<'py, PyMaterial>,
) -> PyResult<(Array<'py>, Array<'py>)> {
    evaluate_batch(py, Term::Face, &material, &a, &r, None)
}

/// Potential energy (J) of the 2D pair law, dU/da = force, U = 0 beyond the cutoff.
#[pyfunction]
#[pyo3(signature = (a, r1, r2, material))]
fn interparticle_potential<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    r1: PyReadonlyArray1<'py, f64>,
    r2: PyReadonlyArray1<'py, f64>,
    material: PyRef<'py, PyMaterial>,
) -> PyResult<Array<'py>> {
    let (a, r1, r2) = (contiguous("a", &a)?, contiguous("r1", &r1)?, contiguous("r2", &r2)?);
    let law = &material.law;
    let energy = py.detach(|| evaluate_potential(law, a, r1, r2)).map_err(to_py_err)?;
    Ok(energy.into_pyarray(py))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMaterial>()?;
    m.add_function(wrap_pyfunction!(vdw_force, m)?)?;
    m.add_function(wrap_pyfunction!(electrostatic_force, m)?)?;
    m.add_function(wrap_pyfunction!(interparticle_force, m)?)?;
    m.add_function(wrap_pyfunction!(face_force, m)?)?;
    m.add_function(wrap_pyfunction!(interparticle_potential, m)?)?;
    // The names `Material.preset(name, **overrides)` takes: the one list scene files read.
    let floats: Vec<&str> =
        FLOAT_FIELDS.iter().copied().chain(["transition_distance", "cutoff"]).collect();
    m.add("MATERIAL_FLOAT_PARAMETERS", floats)?;
    let mappings = [crate::material::Mapping::Scale, crate::material::Mapping::Shift];
    m.add("MATERIAL_MAPPINGS", mappings.map(|x| x.name()).to_vec())?;
    m.add("MATERIAL_FORCE_EVALUATIONS", ForceEvaluation::ALL.map(|x| x.name()).to_vec())?;
    m.add("MATERIAL_MOLD_FACES", MoldFaces::ALL.map(|x| x.name()).to_vec())?;
    Ok(())
}
