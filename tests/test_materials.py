"""Materials: presets, overrides, derived values (Eq. 3 Debye length, a0_3D) and validation."""

import math

import numpy as np
import pytest
from scipy import constants
from scipy.optimize import brentq

import drysusp
import drysusp as ds
from drysusp import materials, nm, um

NAMES = [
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
    "mapping",
    "force_evaluation",
    "equilibrium_distance",
    "transition_distance",
    "cutoff",
    "cutoff_taper",
    "debye_length",
    "equilibrium_distance_3d",
]


def debye_reference(m: drysusp.Material) -> float:
    """Eq. 3 written independently with scipy's CODATA constants."""
    n = m.electrolyte_concentration * constants.Avogadro
    return math.sqrt(
        constants.epsilon_0
        * m.permittivity
        * constants.Boltzmann
        * m.temperature
        / (2 * constants.e**2 * m.valence**2 * n)
    )


def a0_3d_reference(m: drysusp.Material) -> float:
    """Outer zero of Eq. 2 + Eq. 3, bracketed by hand and solved with scipy's brentq."""
    d = debye_reference(m)
    c = 2 * math.pi * constants.epsilon_0 * m.permittivity * m.zeta**2 / d

    def force(a: float) -> float:
        x = math.exp(-a / d)
        return m.hamaker / (12 * a * a) - c * x / (1 + x)

    return brentq(force, 2.5 * d, 60 * d, xtol=1e-22, rtol=1e-15)


def test_presets_have_the_model_values():
    fa = materials.fly_ash()
    assert (fa.hamaker, fa.zeta, fa.electrolyte_concentration) == (1.0e-20, 0.025, 10.0)
    assert (fa.density_solid, fa.density_water, fa.surface_tension) == (2300.0, 1000.0, 0.07275)
    assert (fa.permittivity, fa.temperature, fa.valence, fa.gravity) == (80.2, 293.15, 1.0, 9.81)
    assert (fa.f_p, fa.mapping, fa.equilibrium_distance) == (1e7, "scale", 1.5 * um)
    assert fa.transition_distance == fa.equilibrium_distance
    assert fa.cutoff == pytest.approx(4 * 1.5 * um, rel=1e-15, abs=0)
    assert fa.cutoff_taper == 0.0
    cp = materials.cement_paste()
    assert (cp.hamaker, cp.zeta, cp.electrolyte_concentration, cp.density_solid) == (
        1.6e-20,
        0.030,
        100.0,
        3150.0,
    )


def test_every_documented_name_is_readable_and_in_to_dict():
    m = materials.fly_ash()
    d = m.to_dict()
    for name in NAMES:
        assert getattr(m, name) == d[name], name


@pytest.mark.parametrize(
    "preset, debye, a0, a0_digit",
    [
        (materials.fly_ash, 3.05 * nm, 17.8 * nm, 0.1 * nm),
        (materials.cement_paste, 0.96 * nm, 3.47 * nm, 0.01 * nm),
    ],
)
def test_derived_values_match_the_model_table_and_an_independent_solution(
    preset, debye, a0, a0_digit
):
    # model.md rounds to the last quoted digit: agree to half a unit of it
    m = preset()
    assert m.debye_length == pytest.approx(debye_reference(m), rel=1e-12, abs=0)
    assert m.debye_length == pytest.approx(debye, abs=0.005 * nm)
    assert m.equilibrium_distance_3d == pytest.approx(a0_3d_reference(m), rel=1e-12, abs=0)
    assert m.equilibrium_distance_3d == pytest.approx(a0, abs=0.5 * a0_digit)


def test_overrides_change_what_they_name_and_nothing_else():
    base = materials.fly_ash()
    m = materials.fly_ash(equilibrium_distance=3.0 * um, mapping="shift", zeta=-0.03)
    assert (m.equilibrium_distance, m.mapping, m.zeta) == (3.0 * um, "shift", -0.03)
    assert m.hamaker == base.hamaker and m.density_solid == base.density_solid
    # the 3D equilibrium distance depends on zeta^2 only, not on the 2D distance or mapping
    assert m.equilibrium_distance_3d == pytest.approx(
        materials.fly_ash(zeta=0.03).equilibrium_distance_3d, rel=1e-14, abs=0
    )
    assert m.replace(mapping="scale").mapping == "scale"
    assert m == materials.fly_ash(equilibrium_distance=3.0 * um, mapping="shift", zeta=-0.03)
    assert m != base
    assert drysusp.Material(cutoff=10 * um).cutoff == 10 * um
    assert materials.fly_ash(cutoff=None).cutoff == base.cutoff


def test_debye_length_follows_concentration_and_valence():
    m = materials.fly_ash()
    assert materials.fly_ash(electrolyte_concentration=40.0).debye_length == pytest.approx(
        m.debye_length / 2, rel=1e-14, abs=0
    )
    assert materials.fly_ash(valence=2.0).debye_length == pytest.approx(
        m.debye_length / 2, rel=1e-14, abs=0
    )


@pytest.mark.parametrize(
    "name, value, fragment",
    [
        ("hamaker", 0.0, "hamaker: must be a finite value > 0 J"),
        ("hamaker", math.nan, "hamaker: must be a finite value > 0 J"),
        ("zeta", 0.0, "zeta: must be a finite, non-zero potential in V"),
        ("zeta", 0.005, "zeta: |zeta| = 0.005 V is too small"),
        (
            "electrolyte_concentration",
            -1.0,
            "electrolyte_concentration: must be a finite value > 0 mol/m^3",
        ),
        ("valence", 0.0, "valence: must be a finite value > 0"),
        ("permittivity", math.inf, "permittivity: must be a finite value > 0"),
        ("temperature", -3.0, "temperature: must be a finite value > 0 K"),
        ("density_solid", 0.0, "density_solid: must be a finite value > 0 kg/m^3"),
        ("density_water", -1.0, "density_water: must be a finite value > 0 kg/m^3"),
        ("surface_tension", 0.0, "surface_tension: must be a finite value > 0 N/m"),
        ("gravity", -9.81, "gravity: must be a finite value >= 0 m/s^2"),
        ("f_p", 0.0, "f_p: must be a finite value > 0 N/m^2"),
        ("equilibrium_distance", -1.5e-6, "equilibrium_distance: must be a finite value > 0 m"),
        # Found by hypothesis: finite, but 4 x it (the default cutoff) overflows.
        (
            "equilibrium_distance",
            4.49423283715579e307,
            "makes the default cutoff (4 x equilibrium_distance) infinite",
        ),
        ("transition_distance", 0.0, "transition_distance: must be a finite value > 0 m"),
        ("transition_distance", 7e-6, "transition_distance: must be below the default cutoff"),
        ("transition_distance", 1e-8, "transition_distance: 0.00000001 m is where dF/da"),
        ("cutoff", 1e-6, "cutoff: must exceed the transition distance"),
        ("cutoff_taper", -1e-6, "cutoff_taper: must be a finite value >= 0 m"),
        ("cutoff_taper", 5e-6, "cutoff_taper: must be at most"),
        ("mapping", "stretch", 'mapping: must be "scale" or "shift"'),
        ("force_evaluation", "fast", 'force_evaluation: must be "table" or "exact"'),
        ("colour", 1.0, "colour: unknown material parameter"),
    ],
)
def test_every_rejected_input_raises_value_error_naming_it(name, value, fragment):
    with pytest.raises(ValueError) as info:
        materials.fly_ash(**{name: value})
    assert fragment in str(info.value)


def test_zeta_too_small_message_says_why_and_gives_a_working_threshold():
    with pytest.raises(ValueError, match="exceeds the double-layer repulsion at every gap") as info:
        materials.cement_paste(zeta=0.002)
    threshold = float(str(info.value).rsplit("about ", 1)[1].split(" V")[0])
    materials.cement_paste(zeta=1.001 * threshold)
    with pytest.raises(ValueError):
        materials.cement_paste(zeta=0.999 * threshold)


@pytest.mark.parametrize("value", ["1e-20", True, [1.0], None])
def test_non_numbers_raise_type_error(value):
    with pytest.raises(TypeError, match="hamaker: expected a number"):
        materials.fly_ash(hamaker=value)


def test_force_evaluation_defaults_to_exact_and_the_table_is_a_distinct_material():
    exact, table = materials.fly_ash(), materials.fly_ash(force_evaluation="table")
    assert exact.force_evaluation == "exact" and table.force_evaluation == "table"
    assert exact != table and table.replace(force_evaluation="exact") == exact
    assert 'force_evaluation="table"' in repr(table) and "force_evaluation" not in repr(exact)
    with pytest.raises(TypeError, match="force_evaluation"):
        materials.fly_ash(force_evaluation=1)


def test_mapping_must_be_text():
    with pytest.raises(TypeError, match="mapping"):
        materials.fly_ash(mapping=1)


def test_unknown_preset_lists_the_known_ones():
    with pytest.raises(ValueError, match='name: unknown material preset "clay"'):
        drysusp.Material.preset("clay")


def test_numpy_scalars_are_accepted():
    assert materials.fly_ash(zeta=np.float64(0.03)).zeta == 0.03


def test_an_oiled_mold_only_repels_as_the_law_does():
    plain, oiled = ds.materials.fly_ash(), ds.materials.fly_ash(mold_faces="oiled")
    assert plain.mold_faces == "attracting" and oiled.mold_faces == "oiled"
    assert (
        oiled != plain and "mold_faces" in repr(oiled) and oiled.to_dict()["mold_faces"] == "oiled"
    )
    a = np.linspace(0.05e-6, 8e-6, 400)
    r = np.full_like(a, 5e-6)
    f_plain, k_plain = ds.forces.face(a, r, plain)
    f_oiled, k_oiled = ds.forces.face(a, r, oiled)
    assert np.any(f_plain > 0), "the plain mold attracts somewhere: the check proves nothing"
    assert np.all(f_oiled <= 0), "an oiled face never attracts (positive = attraction)"
    repel = a < oiled.equilibrium_distance
    assert np.array_equal(f_oiled[repel], f_plain[repel]) and np.array_equal(
        k_oiled[repel], k_plain[repel]
    )
    assert np.all(f_oiled[~repel] == 0) and np.all(k_oiled[~repel] == 0)
    # The particles' law is the same: only the faces change.
    assert np.array_equal(
        ds.forces.interparticle(a, r, r, oiled)[0], ds.forces.interparticle(a, r, r, plain)[0]
    )


def test_mold_faces_names_itself_when_wrong():
    with pytest.raises(ValueError, match="^mold_faces"):
        ds.materials.fly_ash(mold_faces="greased")
    with pytest.raises(TypeError, match="^mold_faces"):
        ds.materials.fly_ash(mold_faces=1)
