"""The one table of scene options (``drysusp.config``): every option of ``Scene.drying`` is a row,
the scene-file schema and the mapping from a file come from it, its choices are the core's, and
the core takes the options dict under the same names (docs/architecture.md)."""

import inspect

import numpy as np
import pytest

import drysusp as ds
from drysusp import _core, config, scenefile


def _tiny_run(**options):
    positions = np.array([[20e-6, 12e-6], [45e-6, 12e-6]])
    radii = np.array([10e-6, 10e-6])
    return _core.DryingRun(positions, radii, 100e-6, 100e-6, 20e-6, ds.materials.fly_ash(), options)


def test_every_keyword_of_scene_drying_is_one_row():
    parameters = set(inspect.signature(ds.Scene.drying).parameters)
    rows = {o.name for o in config.OPTIONS}
    assert len(rows) == len(config.OPTIONS)
    assert parameters - {"cls", "specimen", "material", "curing"} == rows


def test_every_core_option_is_a_row_with_the_cores_default():
    core = _core.scene_defaults()
    assert set(core) - {"curing_rewet_rate"} <= set(config.BY_NAME)
    for name, default in core.items():
        if name in config.BY_NAME:
            assert config.BY_NAME[name].default == default, name


def test_the_schema_is_the_tables_rows():
    for o in config.OPTIONS:
        if o.table is None:
            continue
        kind, default, unit, check = scenefile.SCHEMA[o.table][o.key]
        assert (kind, unit) == (o.kind, o.unit), o.name
        assert default == o.file_default and check == o.file_check, o.name
    keys = {(o.table, o.key) for o in config.OPTIONS if o.table is not None}
    for table in ("solver", "relaxation", "implicit", "drying", "output"):
        assert {(table, k) for k in scenefile.SCHEMA[table]} <= keys, table


def test_a_scene_file_key_reaches_the_scene_under_its_option_name():
    file = scenefile.default(quick=True)
    file["implicit"]["increment_Pa"] = 250.0
    file["solver"]["threads"] = 0
    file["drying"]["time_max_s"] = 0.0
    options = config.options_from_file(file)
    assert options["implicit_increment"] == 250.0
    assert options["threads"] is None and options["time_max"] is None
    scene = ds.Scene.from_config(file)
    assert scene.options["implicit_increment"] == 250.0


@pytest.mark.parametrize("name", sorted(config.CHOICES))
def test_the_choices_are_the_cores(name):
    for choice in config.CHOICES[name]:
        _tiny_run(**{name: choice})
    with pytest.raises(ValueError, match=f"^{name}: "):
        _tiny_run(**{name: "no_such_choice"})


def test_the_core_names_an_unknown_option():
    with pytest.raises(ValueError, match="unknown key.*no_such_option"):
        _tiny_run(no_such_option=1.0)
    with pytest.raises(ValueError, match="beta"):
        _tiny_run(beta="fast")


def test_coerce_names_the_option_and_checks_choices():
    with pytest.raises(ValueError, match="front_update: must be one of"):
        config.coerce(config.BY_NAME["front_update"], "sometimes")
    with pytest.raises(ValueError, match="beta: expected a number"):
        config.coerce(config.BY_NAME["beta"], "0.1")
    with pytest.raises(ValueError, match='time_acceleration: expected "auto" or a number'):
        config.coerce(config.BY_NAME["time_acceleration"], "fast")
    assert config.coerce(config.BY_NAME["record_at"], (2.0, 1)) == [1.0, 2.0]
    assert config.coerce(config.BY_NAME["skin"], None) is None


def test_the_material_keys_of_a_scene_file_are_the_cores():
    for name in scenefile.MATERIAL_FLOAT_KEYS:
        ds.Material.preset("fly_ash", **{name: ds.Material.preset("fly_ash").to_dict()[name]})
    for mapping in scenefile.MATERIAL_STRING_KEYS["mapping"]:
        assert ds.Material.preset("fly_ash", mapping=mapping).mapping == mapping
