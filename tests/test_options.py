"""The option groups (``drysusp.options``): one declaration per option, with the core's default;
the scene file, the core and the API take each under one name; the flat form of earlier versions
still works and warns (docs/options.md)."""

import dataclasses
import inspect
import warnings

import numpy as np
import pytest

import drysusp as ds
from drysusp import _core, options, scenefile


def _tiny_run(opts):
    positions = np.array([[20e-6, 12e-6], [45e-6, 12e-6]])
    radii = np.array([10e-6, 10e-6])
    return _core.DryingRun(positions, radii, 100e-6, 100e-6, 20e-6, ds.materials.fly_ash(), opts)


def test_the_groups_are_the_cores_and_a_scene_files_tables():
    assert [g.TABLE for g in options.GROUPS] == [t for t in _core.OPTION_GROUPS if t != "solver"]
    assert [t for t in scenefile.TABLES if t not in ("specimen", "material")] == list(
        _core.OPTION_GROUPS
    )


def test_every_core_option_is_a_field_with_the_cores_default():
    core = _core.scene_defaults()
    for table, defaults in core.items():
        if table == "solver":
            assert defaults == {"scheme": "explicit"}
            continue
        group = options.BY_TABLE[table]()
        for name, default in defaults.items():
            value = getattr(group, name)
            assert (list(value) if isinstance(value, tuple) else value) == default, (table, name)
    # ... and every field but the Python-only ones reaches the core under its name.
    python_only = {("output", "checkpoint_every_s"), ("output", "checkpoint_every_steps")}
    python_only |= {("curing", f.name) for f in ds.Curing.fields() if f.name != "rewet_rate"}
    for g in options.GROUPS:
        for f in g.fields():
            assert (g.TABLE, f.name) in python_only or f.name in core[g.TABLE], (g.TABLE, f.name)


def test_the_core_defaults_are_the_papers_standard_case():
    o = options.SceneOptions()
    assert (o.drying.p_max, o.drying.rate, o.drying.curve_every) == (100e3, 1e8, 250.0)
    assert (o.solver.beta, o.solver.damping, o.effects.gravity) == (0.1, 1e5, True)
    assert (o.front.update, o.front.every_k_steps) == ("every_k_steps", 10)
    assert o.front.capillary_forces == "balanced" and o.scheme == "explicit"
    assert (o.relaxation.damping, o.relaxation.beta) == (
        _core.DEFAULT_RELAX_DAMPING,
        _core.DEFAULT_RELAX_BETA,
    )
    assert (o.relaxation.displacement_tolerance, o.relaxation.force_tolerance) == (1e-9, 1e-3)
    assert o.relaxation.max_steps == 200_000 and o.curing is None
    assert o.drying.record_at[:3] == (0.0, 4e3, 10e3) and o.drying.record_at[-1] == 56e3
    assert o.evaporation.rate == 0.5 / 3600.0 and ds.Curing().rewet_rate == 1e-4


def test_a_file_key_is_its_field_name_and_unit_suffix():
    for g in options.GROUPS:
        for f in g.fields():
            spec = options.spec_of(f)
            assert spec.suffix in ("",) + options.UNIT_SUFFIXES, (g.TABLE, f.name)
            key = f.name + spec.suffix
            assert key in scenefile.SCHEMA[g.TABLE], (g.TABLE, key)
            kind, default, unit, _ = scenefile.SCHEMA[g.TABLE][key]
            assert unit == spec.unit
    # Every key of an option table is a field.
    for g in options.GROUPS:
        fields = {f.name + options.spec_of(f).suffix for f in g.fields()}
        own = {"enabled"} if g is ds.Curing else set()
        assert set(scenefile.SCHEMA[g.TABLE]) == fields | own, g.TABLE


def test_a_scene_file_key_reaches_the_core_under_its_field_name():
    file = scenefile.default(quick=True)
    file["solver"]["scheme"] = "implicit"
    file["implicit"]["increment_Pa"] = 250.0
    file["output"]["threads"] = 0
    file["drying"]["time_max_s"] = 0.0
    file["front"]["displacement_m"] = 2e-7
    scene = ds.Scene.from_config(file)
    assert scene.options["implicit"]["increment"] == 250.0
    assert (
        scene.options["output"]["threads"] is None and scene.options["drying"]["time_max"] is None
    )
    assert scene.options["front"]["displacement"] == 2e-7
    assert isinstance(scene.groups.solver, ds.Implicit)


def test_the_table_round_trips():
    for g in options.GROUPS:
        group = g()
        assert g.from_table(group.to_table()) == group


@pytest.mark.parametrize(
    "table,field",
    [(g.TABLE, f.name) for g in options.GROUPS for f in g.fields() if options.spec_of(f).choices],
)
def test_the_choices_are_the_cores(table, field):
    spec = options.spec_of(next(f for f in options.BY_TABLE[table].fields() if f.name == field))
    for choice in spec.choices:
        _tiny_run({table: {field: choice}})
    with pytest.raises(ValueError, match=f"^{table}.{field}: "):
        _tiny_run({table: {field: "no_such_choice"}})
    with pytest.raises(ValueError, match=f"^{table}.{field}: must be one of"):
        options.BY_TABLE[table](**{field: "no_such_choice"})


def test_the_core_names_an_unknown_option():
    with pytest.raises(ValueError, match=r"unknown key.*front\.no_such_option"):
        _tiny_run({"front": {"no_such_option": 1.0}})
    with pytest.raises(ValueError, match=r"unknown key.*no_such_group"):
        _tiny_run({"no_such_group": {}})
    with pytest.raises(ValueError, match=r"explicit\.beta"):
        _tiny_run({"explicit": {"beta": "fast"}})


def test_a_group_checks_every_field_and_names_it():
    with pytest.raises(ValueError, match="front.update: must be one of"):
        ds.Front(update="sometimes")
    with pytest.raises(ValueError, match="explicit.beta: expected a number"):
        ds.Explicit(beta="0.1")
    with pytest.raises(ValueError, match="evaporation.time_acceleration: expected a number"):
        ds.Evaporation(time_acceleration="fast")
    assert ds.Drying(record_at=(2.0, 1)).record_at == (1.0, 2.0)
    assert ds.Explicit(skin=None).skin is None and ds.Output(threads=0).threads is None
    with pytest.raises(dataclasses.FrozenInstanceError):
        ds.Drying().p_max = 1.0  # type: ignore[misc]


def test_scene_drying_takes_groups_and_at_most_sixteen_parameters():
    parameters = inspect.signature(ds.Scene.drying).parameters
    named = [p for p in parameters.values() if p.kind is not inspect.Parameter.VAR_KEYWORD]
    assert len(named) <= 16
    assert {p.name for p in named} >= {"drying", "front", "relaxation", "solver", "output"}


def test_the_flat_keywords_warn_and_mean_what_they_meant():
    specimen = ds.Scene.default(quick=True).specimen
    material = ds.materials.fly_ash()
    with pytest.warns(DeprecationWarning, match=r"front=drysusp.Front\(update=\.\.\.\)"):
        old = ds.Scene.drying(
            specimen,
            material,
            p_max=5e3,
            front_update="every_step",
            solver="implicit",
            implicit_increment=250.0,
            threads=1,
        )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        new = ds.Scene.drying(
            specimen,
            material,
            solver=ds.Implicit(increment=250.0),
            drying=ds.Drying(p_max=5e3),
            front={"update": "every_step"},
            output=ds.Output(threads=1),
        )
    assert old.options == new.options
    with pytest.raises(TypeError, match="no_such_keyword"):
        ds.Scene.drying(specimen, material, no_such_keyword=1)


def test_every_old_keyword_has_one_field():
    fields = {(g.TABLE, f.name) for g in options.GROUPS for f in g.fields()}
    assert len(set(options.OLD_KEYWORDS.values())) == len(options.OLD_KEYWORDS)
    assert set(options.OLD_KEYWORDS.values()) - {("solver", "scheme")} <= fields
    for old, (table, key) in options.MOVED_KEYS.items():
        assert key in scenefile.SCHEMA[table] and old.partition(".")[2] not in scenefile.SCHEMA.get(
            old.partition(".")[0], {}
        ), old


def test_an_old_scene_file_reads_with_a_warning_naming_the_new_key():
    text = '[solver]\nbeta = 0.2\nthreads = 1\n[drying]\nfront_update = "every_step"\n'
    with pytest.warns(DeprecationWarning, match=r"\[front\] update"):
        scene = scenefile.parse(text)
    assert scene["explicit"]["beta"] == 0.2 and scene["front"]["update"] == "every_step"
    assert scene["output"]["threads"] == 1
    with pytest.raises(scenefile.SceneError, match="given twice"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenefile.parse("[solver]\nbeta = 0.2\n[explicit]\nbeta = 0.3\n")


def test_old_flat_options_of_results_files_upgrade_to_the_groups():
    flat = {"p_max": 5e3, "front_update": "every_step", "implicit_increment": 100.0, "curing": None}
    assert options.upgrade_flat_options(flat) == {
        "drying": {"p_max": 5e3},
        "front": {"update": "every_step"},
        "implicit": {"increment": 100.0},
        "curing": None,
    }
    assert options.stored_option(flat, "front", "update") == "every_step"
    assert options.stored_option({"front": {"update": "x"}}, "front", "update") == "x"


def test_the_material_keys_of_a_scene_file_are_the_cores():
    for name in scenefile.MATERIAL_FLOAT_KEYS:
        ds.Material.preset("fly_ash", **{name: ds.Material.preset("fly_ash").to_dict()[name]})
    for mapping in scenefile.MATERIAL_STRING_KEYS["mapping"]:
        assert ds.Material.preset("fly_ash", mapping=mapping).mapping == mapping


def test_the_docs_table_of_options_is_the_declarations():
    import pathlib

    page = pathlib.Path(__file__).resolve().parent.parent / "docs" / "options.md"
    text = page.read_text(encoding="utf-8")
    assert options.markdown_table() in text, "run: python scripts/options_table.py"
    for g in options.GROUPS:
        for f in g.fields():
            assert f"`[{g.TABLE}] {f.name}{options.spec_of(f).suffix}`" in text


def test_a_restart_note_of_the_flat_form_matches_the_same_scene_in_groups():
    """A restart file written before the groups stored the options flat under the old keywords;
    resuming compares them, upgraded, with the scene's groups."""
    from drysusp.scene import _physics_options

    scene = ds.Scene.default(quick=True)
    grouped = scene.options
    flat = {"curing": grouped["curing"]}
    for old, (table, field) in options.OLD_KEYWORDS.items():
        if table == "output":
            continue  # the output options were never part of the note
        flat[old] = grouped[table][field]
    assert _physics_options(flat) == _physics_options(grouped)
    flat["front_update"] = "every_step"
    assert _physics_options(flat) != _physics_options(grouped)
