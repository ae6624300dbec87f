"""`drysusp reproduce`: every target's files, verdict schema and figure on the quick settings
(the machinery, not the physics), resuming, and bad input."""

from __future__ import annotations

import csv
import json
import os
import pathlib
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from drysusp import reproduce, scenefile

CHECK_KEYS = {"name", "unit", "paper", "ours", "tolerance", "pass", "note"}


@pytest.fixture(scope="module")
def quick_all(tmp_path_factory: pytest.TempPathFactory) -> tuple[pathlib.Path, dict]:
    out = tmp_path_factory.mktemp("reproduce")
    verdicts = reproduce.run("all", out, quick=True, seeds=1, workers=2, progress=False)
    return out, verdicts


def test_every_target_writes_data_figure_and_verdict(quick_all) -> None:
    out, verdicts = quick_all
    assert set(verdicts) == set(reproduce.TARGETS)
    for name, verdict in verdicts.items():
        where = out / name
        on_disk = json.loads((where / "verdict.json").read_text())
        assert on_disk["target"] == name and on_disk["quick"] is True
        assert on_disk["checks"] == json.loads(json.dumps(verdict["checks"]))
        assert on_disk["checks"] and isinstance(on_disk["pass"], bool)
        for check in on_disk["checks"]:
            assert set(check) == CHECK_KEYS, name
            assert check["pass"] in (True, False, None)
        # A target whose required runs all finished draws its figure.
        assert (where / "figure.png").stat().st_size > 10_000, name
        with (where / "data.csv").open() as f:
            rows = list(csv.reader(f))
        assert rows[0][:2] == ["case", "seed"] and len(rows) > 1, name
        assert any(h.startswith("water_loss_at_40kPa [kg/m^2]") for h in rows[0])
        for case in on_disk["cases"]:
            assert (out / case["runs"] / "summary.json").exists()
        assert reproduce.table(on_disk).count("\n") == len(on_disk["checks"]) + 1


def test_the_height_slope_is_each_seeds_fit_over_table_1s_heights(quick_all) -> None:
    out, verdicts = quick_all
    with (out / "table1" / "data.csv").open() as f:
        rows = list(csv.DictReader(f))
    key = "water_loss_without_film_at_40kPa [kg/m^2]"
    by_seed: dict[str, list[float]] = {}
    for row in rows:
        by_seed.setdefault(row["seed"], []).append(float(row[key]))
    expected = [float(np.polyfit(list(reproduce.TABLE_1), v, 1)[0]) for v in by_seed.values()]
    slope = verdicts["table1"]["checks"][-1]
    assert slope["name"].startswith("height slope")
    assert slope["ours"]["values"] == pytest.approx(expected, rel=1e-12)
    assert slope["ours"]["median"] == pytest.approx(float(np.median(expected)), rel=1e-12)


def test_targets_share_the_runs_of_one_case(quick_all) -> None:
    out, verdicts = quick_all
    assert verdicts["fig9"]["cases"] == verdicts["table1"]["cases"]
    assert verdicts["fig12"]["cases"] == verdicts["fig11"]["cases"]
    runs = {c["runs"] for v in verdicts.values() for c in v["cases"]}
    assert len(list((out / "runs").iterdir())) == len(runs)
    # Table 1's 0.2 mm case and Fig. 8's explicit alpha = 1e5 are one scene with one directory.
    table1 = {c["label"]: c["runs"] for c in verdicts["table1"]["cases"]}
    fig8 = {c["label"]: c["runs"] for c in verdicts["fig8"]["cases"]}
    assert fig8["explicit alpha=1e5"] == table1["H=0.2mm"]


def test_the_report_has_a_row_and_a_table_per_target(quick_all) -> None:
    out, verdicts = quick_all
    text = (out / "report.md").read_text()
    assert text == reproduce.report(out)
    for name, v in verdicts.items():
        row = next(line for line in text.splitlines() if line.startswith(f"| {name} (quick) |"))
        checks = [c["pass"] for c in v["checks"]]
        assert f"{checks.count(True)} / {checks.count(False)} / {checks.count(None)}" in row
        assert f"## {name}: {v['caption']}" in text
        assert reproduce.table(v) in text
        assert f"]({name}/figure.png)" in text


def test_a_repeated_call_resumes_and_gives_the_same_verdict(quick_all) -> None:
    out, verdicts = quick_all
    markers = sorted((out / "runs").glob("*/members/*/member.json"))
    before = {m: m.stat().st_mtime_ns for m in markers}
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "drysusp",
            "reproduce",
            "fig7",
            "--quick",
            "--seeds",
            "1",
            "--out",
            str(out),
            "--workers",
            "1",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert "| knee of the curve |" in done.stdout
    assert {m: m.stat().st_mtime_ns for m in markers} == before  # nothing ran again
    again = json.loads((out / "fig7" / "verdict.json").read_text())
    assert again["checks"] == verdicts["fig7"]["checks"]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"target": "fig99"}, "target: expected one of"),
        ({"target": "fig7", "seeds": 0}, "seeds: must be an integer >= 1"),
        ({"target": "fig7", "workers": 1, "scheduler": "tcp://x:1"}, "workers: give either"),
    ],
)
def test_bad_input_names_the_parameter(tmp_path, kwargs, message) -> None:
    target = kwargs.pop("target")
    with pytest.raises(reproduce.ReproduceError, match=message):
        reproduce.run(target, tmp_path, **kwargs)


def _fake_cases(*labels: str, scheme: str = "explicit", width: float = 1e-3) -> list:
    return [reproduce.Case(label, reproduce._scene(width, scheme=scheme), [1]) for label in labels]


def test_the_cases_of_all_targets_run_once_each_costliest_first(monkeypatch, tmp_path) -> None:
    import threading

    gate = threading.Event()
    calls: list[tuple[str, int]] = []

    def fake_run_case(case, out, scheduler, progress, priority=0):
        calls.append((case.label, priority))
        if case.label == "slow":
            gate.wait(timeout=30)
        return [case.label], []

    monkeypatch.setattr(reproduce.runner, "_run_case", fake_run_case)
    shared = _fake_cases("shared", width=0.5e-3)
    plans = {
        "a": shared,
        "b": [*shared, *_fake_cases("slow", scheme="implicit")],
        "c": _fake_cases("wide", width=2e-3),
    }
    done = []
    for name, runs, failures, _ in reproduce._run_plans(plans, tmp_path, "tcp://none", False):
        done.append(name)
        if name != "b":
            assert not gate.is_set()  # yielded while "b"'s slow case still runs
        if done == ["a", "c"] or done == ["c", "a"]:
            gate.set()
        assert runs == {label: [label] for label in runs} and set(runs) == set(failures)
    assert done[-1] == "b" and set(done) == {"a", "b", "c"}
    assert sorted(label for label, _ in calls) == ["shared", "slow", "wide"]  # shared runs once
    by_label = dict(calls)
    assert by_label["slow"] > by_label["wide"] > by_label["shared"]  # implicit, then larger area


def test_one_scene_under_two_labels_runs_once_in_one_directory(monkeypatch, tmp_path) -> None:
    calls = []

    def fake_run_case(case, directory, scheduler, progress, priority=0):
        calls.append(directory)
        return [case.label], []

    monkeypatch.setattr(reproduce.runner, "_run_case", fake_run_case)
    plans = {"a": _fake_cases("first"), "b": _fake_cases("second")}
    got = {
        name: (runs, dirs)
        for name, runs, _, dirs in reproduce._run_plans(plans, tmp_path, "tcp://none", False)
    }
    assert calls == [tmp_path / "runs" / plans["a"][0].key]
    assert got["b"] == ({"second": ["first"]}, {"second": calls[0]})
    # A later call finds that directory for either label.
    calls[0].mkdir(parents=True)
    assert reproduce._runs_directory(plans["b"][0], tmp_path) == calls[0]


def test_a_failing_case_stops_the_call_with_its_error(monkeypatch, tmp_path) -> None:
    def fake_run_case(case, out, scheduler, progress, priority=0):
        raise RuntimeError(f"case {case.label} broke")

    monkeypatch.setattr(reproduce.runner, "_run_case", fake_run_case)
    plans = {"a": _fake_cases("x")}
    with pytest.raises(RuntimeError, match="case x broke"):
        list(reproduce._run_plans(plans, tmp_path, "tcp://none", False))


def test_the_paper_plans_give_the_implicit_and_tallest_slowest_cases_the_top_priority() -> None:
    settings = reproduce.Settings(quick=False, seeds=None)
    cases = [c for t in reproduce.TARGETS.values() for c in t.plan(settings)]
    ranked = sorted(cases, key=lambda c: reproduce._cost_estimate(c.config), reverse=True)
    top = {c.label for c in ranked[:2]}
    assert "implicit" in top
    tallest = reproduce._height_label(reproduce.HEIGHTS_MM[-1], reproduce.TALLEST_EXTRA_RATES[-1])
    assert tallest in top


def _height_values(per_mm: float, last_halving: float = 1.0) -> dict:
    """Linear in H at every rate; each height's slowest rate scaled by ``last_halving``."""
    values = {}
    for h in reproduce.HEIGHTS_MM:
        rates = reproduce._height_rates(False, h)
        for rate in rates:
            values[(h, rate)] = per_mm * h * (last_halving if rate == rates[-1] else 1.0)
    return values


def test_the_height_verdict_on_constructed_values() -> None:
    rates = reproduce.HEIGHT_RATES
    tallest = reproduce.HEIGHTS_MM[-1]
    # The tallest specimen is halved once more than the others.
    assert reproduce._height_rates(False, tallest)[-1] == reproduce.TALLEST_EXTRA_RATES[-1]
    # Linear in H and the same at every rate: both linearity checks and the convergence pass.
    checks = reproduce.height_verdict(_height_values(0.04))
    assert [c.passed for c in checks] == [True, True, True]
    assert checks[0].ours["median"] == pytest.approx(1.0)
    assert checks[1].ours["values"] == pytest.approx([0.0] * len(reproduce.HEIGHTS_MM))
    # The last halving still moves every height by 5 %: not converged.
    checks = reproduce.height_verdict(_height_values(0.04, 1.05))
    assert checks[1].passed is False
    assert checks[1].ours["median"] == pytest.approx(0.05)
    # Only the tallest moves over its extra halving: the convergence reads that one, not 1.25e7.
    moving = _height_values(0.04)
    moving[(tallest, reproduce.TALLEST_EXTRA_RATES[-1])] *= 1.05
    checks = reproduce.height_verdict(moving)
    assert checks[1].passed is False and checks[1].ours["values"][-1] == pytest.approx(0.05)
    # The tallest specimen at a third of the line fails the linearity; a missing run fails it too.
    bent = _height_values(0.04)
    bent[(tallest, rates[0])] /= 3
    checks = reproduce.height_verdict(bent)
    assert checks[0].passed is False and checks[0].ours["median"] == pytest.approx(1 / 3)
    bent[(tallest, reproduce.TALLEST_EXTRA_RATES[-1])] = None
    checks = reproduce.height_verdict(bent)
    assert checks[2].passed is False and checks[1].passed is False


def test_the_table_writes_pressures_in_kpa_and_lengths_in_um() -> None:
    def check(unit: str, value: float) -> dict:
        ours = {"median": value, "min": value, "max": value, "n": 1, "not_reached": 0}
        return {
            "name": unit,
            "unit": unit,
            "paper": None,
            "ours": ours,
            "tolerance": "",
            "pass": None,
        }

    rows = reproduce.table({"checks": [check("Pa", 35e3), check("m", -1.028e-6)]}).splitlines()
    assert "| 35 kPa |" in rows[2] and "| -1.03 um |" in rows[3]


def test_members_are_paired_by_seed_when_one_is_missing() -> None:
    def run(seed: int, scheme: str) -> SimpleNamespace:
        return SimpleNamespace(metadata={"specimen": {"seed": seed}}, scheme=scheme)

    explicit = [run(k, "explicit") for k in (1, 2, 3, 4, 5)]
    implicit = [run(1, "implicit"), run(3, "implicit")]  # seed 2 failed
    pairs = reproduce._same_seeds(explicit, implicit)
    assert [(a.metadata["specimen"]["seed"], b.metadata["specimen"]["seed"]) for a, b in pairs] == [
        (1, 1),
        (3, 3),
    ]
    assert all(a.scheme == "explicit" and b.scheme == "implicit" for a, b in pairs)


def test_a_digest_is_taken_over_the_layout_before_the_option_groups():
    """Stored reproduction runs are named by the digest of their scene table; it is taken over
    the tables and keys of the scene files before the option groups, so that runs stored then
    keep their names (the key sets of that layout, from its table of options)."""
    from drysusp.reproduce.common import _digest_form

    old_layout = {
        "solver": ["beta", "damping_per_s", "gravity", "scheme", "threads"],
        "relaxation": [
            "beta", "damping_per_s", "displacement_tolerance_m", "force_tolerance", "max_steps",
            "method",
        ],
        "implicit": [
            "adaptive", "displacement_floor_m", "displacement_tolerance", "fallback",
            "fallback_steps", "force_reference", "force_tolerance", "increment_Pa", "line_search",
            "linear_solver", "max_increment_Pa", "max_iterations", "min_increment_Pa", "stiffness",
        ],
        "drying": [
            "capillary_forces", "control", "curve_every_Pa", "evaporation_rate_kg_per_m2_s",
            "front_displacement_m", "front_every_k_steps", "front_update", "p_max_Pa",
            "rate_Pa_per_s", "record_at_Pa", "time_acceleration", "time_max_s",
        ],
        "output": ["checkpoint_every_s", "checkpoint_every_steps", "movie_every_Pa"],
    }  # fmt: skip
    form = _digest_form(scenefile.default())
    assert set(form) == {*old_layout, "specimen", "material", "curing"}
    for table, keys in old_layout.items():
        assert sorted(form[table]) == keys, table
    # A key that came with the groups, away from its default, is part of the digest.
    config = scenefile.default()
    config["explicit"]["time_step_rule"] = "per_particle"
    assert _digest_form(config)["explicit"] == {"time_step_rule": "per_particle"}
