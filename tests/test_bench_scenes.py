"""The scene files of benches/ load and say what their comments promise (docs/performance.md)."""

import pathlib

from drysusp import scenefile

BENCHES = pathlib.Path(__file__).resolve().parents[1] / "benches"


def test_tall_scene_is_the_issue_20_specimen_relaxed_by_fire():
    cfg = scenefile.load(str(BENCHES / "tall.toml"))
    assert cfg["specimen"]["width_m"] == 1.0e-3
    assert cfg["specimen"]["height_m"] == 2.0e-3
    assert cfg["specimen"]["film_m"] == 0.5e-3
    assert cfg["relaxation"]["method"] == "fire"
    assert cfg["drying"]["p_max_Pa"] == 60.0e3
    # the rest is the default scene's
    default = scenefile.default()
    assert cfg["material"] == default["material"]
    assert cfg["solver"] == default["solver"]
    assert cfg["specimen"]["seed"] == default["specimen"]["seed"]


def test_the_wide_scenes_are_the_default_scene_at_their_width():
    default = scenefile.default()
    for width in (8, 32):
        cfg = scenefile.load(str(BENCHES / f"wide_{width}mm.toml"))
        assert cfg["specimen"]["width_m"] == width * 1e-3
        cfg["specimen"]["width_m"] = default["specimen"]["width_m"]
        assert cfg == default, width


def _seed_ab():
    import importlib.util

    spec = importlib.util.spec_from_file_location("seed_ab", BENCHES / "seed_ab.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_seed_ab_writes_scene_files_that_hold_its_items(tmp_path):
    seed_ab = _seed_ab()
    text = seed_ab.scene_text(
        ["relaxation.force_tolerance=5e-3", "front.update=every_step", "drying.p_max_Pa=4e4"], 7
    )
    path = tmp_path / "scene.toml"
    path.write_text(text, encoding="utf-8")
    cfg = scenefile.load(str(path))
    assert cfg["specimen"]["seed"] == 7
    assert cfg["output"]["threads"] == 1
    assert cfg["relaxation"]["force_tolerance"] == 5e-3
    assert cfg["front"]["update"] == "every_step"
    assert cfg["drying"]["p_max_Pa"] == 4e4


def test_seed_ab_compares_two_sets_over_seeds(tmp_path):
    # A tiny scene; set B relaxes to a looser stop, so its relaxation takes fewer steps.
    seed_ab = _seed_ab()
    tiny = [
        "specimen.width_m=0.12e-3",
        "specimen.height_m=0.08e-3",
        "specimen.film_m=20e-6",
        "drying.p_max_Pa=4.5e4",
        "relaxation.max_steps=3000",
    ]
    for s in (1, 2):
        for name, extra in (("a", []), ("b", ["relaxation.force_tolerance=5e-2"])):
            seed_ab.run_one(tmp_path / name / f"seed_{s}", seed_ab.scene_text(tiny + extra, s))
    table = seed_ab.table(tmp_path, [1, 2])
    rows = [
        line for line in table.splitlines() if line.startswith("| 1 ") or line.startswith("| 2 ")
    ]
    assert len(rows) == 2
    relax = [cell.strip() for cell in rows[0].split("|")[8].split("/")]
    assert int(relax[1]) < int(relax[0])
    assert "water loss at 40 kPa: median" in table and "seed scatter" in table
