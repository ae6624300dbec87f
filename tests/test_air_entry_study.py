"""``drysusp study air-entry`` from the installed wheel (docs/cracking.md): the quick study end to
end, its numbers against the statistics module on its own records, resume, the bad plans, and the
curing threshold taken from a study."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import drysusp as ds
from drysusp import scenefile
from drysusp.study import entry_stats
from drysusp.study.entry_plan import StudyError, plan_from_dict, quick_plan
from drysusp.study.entry_runs import read_records


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "drysusp", *args], capture_output=True, text=True, timeout=900
    )


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("air-entry")
    done = _cli("study", "air-entry", "--quick", "--out", str(out), "--no-progress")
    assert done.returncode == 0, done.stderr
    return out


def test_the_quick_study_writes_its_report_and_figures(study) -> None:
    for name in ("air_entry.json", "air_entry.md", "records.json", "survival.png", "density.png"):
        assert (study / name).stat().st_size > 0, name
    analysis = json.loads((study / "air_entry.json").read_text())
    groups = [(g["variant"], g["width_mm"], g["runs"]) for g in analysis["groups"]]
    assert groups == [("fig4", 0.4, 6), ("fig4", 0.8, 3), ("oiled_mold", 0.4, 6)]
    assert all(g["left_mold"] == 0 for g in analysis["groups"]), "particles stay in the mold"
    wl = analysis["weakest_link"]
    assert wl["width_mm"] == 0.8 and wl["from_widths_mm"] == [0.4] and wl["n"] == 3
    assert isinstance(wl["supported"], bool) and 0 <= wl["ks_distance_band"] <= wl["ks_distance"]
    (c,) = analysis["comparisons"]
    assert c["verdict"] in ("confirmed", "refuted", "not decidable") and c["n_a"] == c["n_b"] == 6
    assert "| fig4 | 0.4 | 6 |" in (study / "air_entry.md").read_text()


def test_the_report_reads_the_statistics_of_its_own_records(study) -> None:
    analysis = json.loads((study / "air_entry.json").read_text())
    records = read_records(quick_plan(), study)
    assert len(records) == 15
    for g in analysis["groups"]:
        mine = [
            r
            for r in records
            if r.variant == g["variant"] and math.isclose(r.width * 1e3, g["width_mm"])
        ]
        assert len(mine) == g["runs"]
        pairs = [r.first_event("air_entry") for r in mine]
        t, o = np.array([p for p, _ in pairs]), np.array([b for _, b in pairs])
        expected = entry_stats.km_quantile(t, o, 0.5)
        got = g["first"]["air_entry"]["median"]
        assert got == expected or (math.isnan(got) and math.isnan(expected))
        # The first entry of each run is its first site.
        for r in mine:
            first = min((p for _, p in r.entry_sites), default=math.nan)
            assert (math.isnan(first) and math.isnan(r.first["air_entry"])) or first == r.first[
                "air_entry"
            ]
    interior = analysis["densities"]["fig4"]["entry"]["interior"]
    observed = np.asarray(interior["exposure"]) == interior["exposure"][0]
    assert observed.all(), "every quick run reaches p_max: all are observed to the grid's end"
    assert np.all(np.diff(interior["count"]) >= 0), "sites opened by p never close"


def test_a_second_call_resumes_and_runs_nothing(study) -> None:
    markers = sorted(study.glob("*/W*mm/members/*/member.json"))
    assert len(markers) == 15
    before = [m.stat().st_mtime_ns for m in markers]
    first = json.loads((study / "air_entry.json").read_text())
    done = _cli(
        "study", "air-entry", "--quick", "--out", str(study), "--no-progress", "--no-figures"
    )
    assert done.returncode == 0, done.stderr
    assert [m.stat().st_mtime_ns for m in markers] == before, "no member ran again"
    again = json.loads((study / "air_entry.json").read_text())
    assert again["groups"] == first["groups"] and again["critical"] == first["critical"]


@pytest.mark.parametrize(
    "plan, fragment",
    [
        ({"variants": {"a": {"widths_mm": {"2": "1-2"}}}, "colour": 1}, "colour: unknown plan key"),
        ({"variants": {}}, "variants: the plan has no variant"),
        (
            {"variants": {"a": {"widths_mm": {"2": "1-2"}, "set": {"material.frictio": 0.3}}}},
            "variants.a.set",
        ),
        (
            {"variants": {"a": {"widths_mm": {"2": "1-2"}, "set": {"material.friction": -1.0}}}},
            "friction",
        ),
        ({"variants": {"a": {"widths_mm": {"-2": "1-2"}}}}, "variants.a.widths_mm"),
        ({"variants": {"a": {"widths_mm": {"2": "x"}}}}, "variants.a.widths_mm.2"),
        (
            {"variants": {"a": {"widths_mm": {"2": "1"}}}, "reference": "a", "length_mm": 0},
            "length_mm",
        ),
        ({"variants": {"a": {"widths_mm": {"2": "1"}}}, "reference": "b"}, "reference"),
    ],
)
def test_a_bad_plan_is_refused_naming_the_key(plan, fragment, tmp_path) -> None:
    with pytest.raises(StudyError, match=fragment.replace(".", r"\.")):
        plan_from_dict(plan)
    path = tmp_path / "plan.toml"
    lines = []
    for key, value in plan.items():
        if key != "variants":
            lines.append(f"{key} = {json.dumps(value)}")
    for name, table in plan.get("variants", {}).items():
        lines.append(f'[variants."{name}"]')
        for key, value in table.items():
            items = ", ".join(f'"{k}" = {json.dumps(v)}' for k, v in value.items())
            lines.append(f"{key} = {{ {items} }}")
    if "variants" in plan and not plan["variants"]:
        lines.append("[variants]")
    path.write_text("\n".join(lines) + "\n")
    done = _cli("study", "air-entry", "--plan", str(path), "--out", str(tmp_path / "o"))
    assert done.returncode == 2 and fragment in done.stderr and "Traceback" not in done.stderr


def _curing_scene(study_dir, seed: int, cured: bool, rewet_to: float = 1e3) -> dict:
    """The quick scene at 0.4 mm under evaporation control for 600 s of real time."""
    config = scenefile.default(quick=True)
    config["specimen"].update(seed=seed, width_m=0.4e-3)
    config["drying"].update(control="evaporation", time_max_s=600.0)
    config["evaporation"]["time_acceleration"] = 1e6
    config["curing"].update(enabled=cured, threshold_of_study=str(study_dir), rewet_to_Pa=rewet_to)
    return scenefile.validate(config)


def test_curing_at_the_study_threshold_keeps_air_out_of_a_new_seed(study) -> None:
    threshold = json.loads((study / "air_entry.json").read_text())["curing_threshold"]
    assert threshold and threshold["pressure"] > 0
    seed = 12  # not a seed of the study
    rewet_to = 0.5 * threshold["pressure"]
    uncured = ds.Scene.from_config(_curing_scene(study, seed, False, rewet_to)).run(progress=False)
    cured = ds.Scene.from_config(_curing_scene(study, seed, True, rewet_to)).run(progress=False)
    assert uncured.events.air_entry is not None, "the uncured run lets air in"
    assert uncured.events.air_entry["pressure"] > threshold["pressure"], "the check proves nothing"
    assert cured.events.rewets, "the cured run rewetted"
    assert cured.events.air_entry is None, "the cured run stays free of air entry"
    assert np.max(cured.curve.pressure) <= threshold["pressure"] * 1.05


def test_a_missing_study_is_named(tmp_path) -> None:
    with pytest.raises(ValueError, match="curing.threshold_of_study"):
        ds.Scene.from_config(_curing_scene(tmp_path / "none", 1, True))


def test_an_unknown_accuracy_knob_is_named_without_a_traceback(tmp_path) -> None:
    done = _cli(
        "study", "accuracy", "--quick", "--knobs", "beta,no_such_knob", "--out", str(tmp_path)
    )
    assert done.returncode == 2 and "no_such_knob" in done.stderr and "Traceback" not in done.stderr
