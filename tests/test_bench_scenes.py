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
