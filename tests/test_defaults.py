"""The scene's default options are defined once, in the Rust core (``_core.scene_defaults``):
``Scene.drying``'s keyword defaults and the scene-file schema's defaults are read from it."""

import inspect

import drysusp as ds
from drysusp import _core, scenefile


def test_the_core_defaults_are_the_papers_standard_case():
    d = _core.scene_defaults()
    assert (d["p_max"], d["rate"], d["curve_every"]) == (100e3, 1e8, 250.0)
    assert (d["beta"], d["damping"], d["gravity"]) == (0.1, 1e5, True)
    assert (d["front_update"], d["front_every_k_steps"]) == ("every_k_steps", 10)
    assert d["capillary_forces"] == "balanced" and d["solver"] == "explicit"
    assert (d["relax_damping"], d["relax_beta"]) == (
        _core.DEFAULT_RELAX_DAMPING,
        _core.DEFAULT_RELAX_BETA,
    )
    assert (d["relax_displacement_tolerance"], d["relax_force_tolerance"]) == (1e-9, 1e-3)
    assert d["relax_force_reference"] == "initial" and d["relax_max_steps"] == 200_000
    assert d["record_at"][:3] == [0.0, 4e3, 10e3] and d["record_at"][-1] == 56e3
    assert d["evaporation_rate"] == 0.5 / 3600.0 and d["curing_rewet_rate"] == 1e-4


def test_scene_drying_takes_every_default_from_the_core():
    d = _core.scene_defaults()
    parameters = inspect.signature(ds.Scene.drying).parameters
    shared = [k for k in d if k in parameters]
    assert len(shared) >= 40
    for k in shared:
        default = parameters[k].default
        expected = tuple(d[k]) if k == "record_at" else d[k]
        assert default == expected and type(default) is type(expected), k


def test_the_scene_file_defaults_are_the_cores():
    d = _core.scene_defaults()
    schema = scenefile.SCHEMA
    pairs = {
        ("drying", "p_max_Pa"): "p_max",
        ("drying", "record_at_Pa"): "record_at",
        ("drying", "front_displacement_m"): "front_displacement",
        ("relaxation", "displacement_tolerance_m"): "relax_displacement_tolerance",
        ("implicit", "fallback_steps"): "implicit_fallback_steps",
        ("curing", "rewet_rate_kg_per_m2_s"): "curing_rewet_rate",
        ("solver", "scheme"): "solver",
    }
    for (table, key), name in pairs.items():
        assert schema[table][key][1] == d[name], (table, key)
    # A scene built from the embedded scene file has Scene.drying's defaults where the file is
    # silent.
    options = ds.Scene.from_config(scenefile.default(quick=True)).options
    for name in ("front_displacement", "implicit_increment", "time_step_rule", "control"):
        assert options[name] == d[name], name
