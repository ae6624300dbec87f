"""Scene files: defaults, validation of every key, and the messages users see."""

import pytest

import drysusp
from drysusp import scenefile


def test_default_scene_is_the_papers_fig4_case():
    scene = scenefile.default()
    spec = scene["specimen"]
    assert (spec["width_m"], spec["height_m"], spec["psd"], spec["content"], spec["film_m"]) == (
        2e-3,
        0.2e-3,
        "4-32",
        0.5,
        50e-6,
    )
    assert scene["material"]["preset"] == "fly_ash"
    assert scene["drying"]["rate_Pa_per_s"] == pytest.approx(1e8)  # 1e5 kPa/s
    assert scene["explicit"]["beta"] == 0.1
    assert scene["explicit"]["damping_per_s"] == 1e5


def test_quick_scene_is_smaller():
    quick = scenefile.default(quick=True)["specimen"]
    full = scenefile.default()["specimen"]
    assert quick["width_m"] * quick["height_m"] < 0.2 * full["width_m"] * full["height_m"]


def test_missing_keys_take_defaults():
    scene = scenefile.parse("[specimen]\nseed = 7\n")
    assert scene["specimen"]["seed"] == 7
    assert scene["specimen"]["width_m"] == 2e-3


def test_material_overrides_are_accepted_by_name():
    scene = scenefile.parse(
        '[material]\npreset = "cement_paste"\nequilibrium_distance = 3.0e-6\nmapping = "shift"\n'
    )
    assert scene["material"] == {
        "preset": "cement_paste",
        "equilibrium_distance": 3e-6,
        "mapping": "shift",
    }


def test_the_force_evaluation_is_a_material_key_and_reaches_the_material():
    scene = scenefile.parse('[material]\nforce_evaluation = "table"\n')
    assert scene["material"]["force_evaluation"] == "table"
    material = dict(scene["material"])
    assert drysusp.Material.preset(material.pop("preset"), **material).force_evaluation == "table"
    with pytest.raises(ValueError, match="material.force_evaluation"):
        scenefile.parse('[material]\nforce_evaluation = "fast"\n')


@pytest.mark.parametrize(
    "text, message",
    [
        ("[specimen]\nwidth = 1.0\n", "specimen.width: unknown key"),
        ("[specimn]\n", "unknown table"),
        ('[specimen]\nwidth_m = "2 mm"\n', "specimen.width_m: expected a number"),
        ("[specimen]\nwidth_m = -1.0\n", "specimen.width_m: must be > 0"),
        ("[specimen]\ncontent = 1.5\n", r"specimen.content: must lie in \(0, 1\)"),
        ("[specimen]\nseed = 1.5\n", "specimen.seed: expected an integer"),
        ('[specimen]\npsd = "1-2"\n', "specimen.psd: must be one of"),
        ("[specimen]\nfilm_m = 0.3e-3\n", "specimen.film_m: must be below"),
        ("[explicit]\nbeta = 1.5\n", r"explicit.beta: must lie in \(0, 1\]"),
        ("[explicit]\ndamping_per_s = -1.0\n", "explicit.damping_per_s: must be >= 0"),
        ("[effects]\ngravity = 1\n", "effects.gravity: expected true or false"),
        ("[drying]\nrate_Pa_per_s = 0.0\n", "drying.rate_Pa_per_s: must be > 0"),
        ("[drying]\np_max_Pa = -5.0\n", "drying.p_max_Pa: must be > 0"),
        ('[drying]\nrecord_at_Pa = ["a"]\n', "drying.record_at_Pa: expected a list"),
        ('[front]\nupdate = "sometimes"\n', "front.update: must be one of"),
        ('[material]\nzeta = "high"\n', "material.zeta: expected a number"),
        ("[material]\nviscosity = 1.0\n", "material.viscosity: unknown key"),
        ("[specimen\n", "not valid TOML"),
        ("specimen = 3\n", "specimen: expected a table"),
    ],
)
def test_bad_scene_files_name_the_key(text, message):
    with pytest.raises(scenefile.SceneError, match=message):
        scenefile.parse(text)


def test_scene_error_is_a_value_error():
    assert issubclass(scenefile.SceneError, ValueError)


def test_load_reads_a_file(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text("[specimen]\nseed = 3\n")
    assert scenefile.load(str(path))["specimen"]["seed"] == 3
    path.write_bytes(b"\xff\xfe")
    with pytest.raises(scenefile.SceneError, match="not UTF-8"):
        scenefile.load(str(path))


def test_the_programme_and_the_generator_gap_come_from_the_scene_file():
    import drysusp as ds

    text = """
[specimen]
width_m = 0.2e-3
height_m = 0.1e-3
film_m = 25e-6
content = 0.4
min_gap_m = 0.5e-6
[drying]
control = "evaporation"
time_max_s = 100.0
[evaporation]
time_acceleration = 5e5
[front]
capillary_forces = "full"
[curing]
enabled = true
threshold_Pa = 30e3
rewet_to_Pa = 15e3
"""
    scene = ds.Scene.from_config(scenefile.parse(text))
    assert scene.specimen.parameters["min_gap"] == 0.5e-6
    o = scene.options
    assert (
        o["drying"]["control"],
        o["evaporation"]["time_acceleration"],
        o["drying"]["time_max"],
        o["front"]["capillary_forces"],
    ) == (
        "evaporation",
        5e5,
        100.0,
        "full",
    )
    assert o["curing"] == {
        "threshold": 30e3,
        "rewet_to": 15e3,
        "rewet_rate": 1e-4,
        "relative_to_entry": False,
    }
    assert scenefile.default()["front"]["capillary_forces"] == "balanced"
    with pytest.raises(scenefile.SceneError, match="drying.control"):
        scenefile.parse('[drying]\ncontrol = "wind"\n')


def test_to_toml_writes_every_key_and_reads_back_the_same_scene():
    scene = scenefile.default()
    text = scenefile.to_toml(scene)
    assert scenefile.parse(text) == scene
    assert "damping_per_s = 100000.0  # 1/s" in text and "[curing]" in text
    edited = scenefile.default(quick=True)
    edited["material"]["zeta"] = 0.03
    edited["curing"].update(enabled=True, threshold_of_entry=0.8)
    edited["evaporation"]["time_acceleration"] = 2.5e4
    assert scenefile.parse(scenefile.to_toml(edited)) == edited
