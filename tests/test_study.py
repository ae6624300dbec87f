"""The accuracy-versus-cost study: its error measures on analytic curves, and a tiny smoke run.

The full study is a benchmark (benches/accuracy_study.py, docs/accuracy.md); here only a tiny
scene runs, to check the machinery: files written, errors measured, determinism over threads.
"""

from __future__ import annotations

import argparse
import csv
import json
import math

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import drysusp as ds
from drysusp import study


def outcome(pressure, loss, air=10e3, end=50e3):
    return study.Outcome(
        pressure=np.asarray(pressure, float),
        water_loss=np.asarray(loss, float),
        air_entry_pressure=air,
        end_pressure=end,
        end_reason="p_max",
        wall_time_s=1.0,
        cpu_time_s=1.0,
        steps=10,
        front_evaluations=10,
        relax_steps=5,
    )


# --- error measures --------------------------------------------------------------------------


def test_curve_difference_of_offset_lines_is_the_offset():
    p = np.linspace(0.0, 50e3, 11)
    assert study.max_curve_difference(p, 1e-6 * p, p, 1e-6 * p + 0.003) == pytest.approx(
        0.003, rel=1e-12
    )


def test_curve_difference_finds_the_peak_between_the_other_curves_samples():
    # Reference sampled coarsely (a line), the other curve has a spike at 25 kPa between them.
    p_ref = np.array([0.0, 50e3])
    p = np.array([0.0, 20e3, 25e3, 30e3, 50e3])
    w = np.array([0.0, 0.02, 0.04, 0.03, 0.05])
    assert study.max_curve_difference(p_ref, np.array([0.0, 0.05]), p, w) == pytest.approx(
        0.04 - 0.025, rel=1e-12
    )


def test_curve_difference_only_over_the_common_range():
    # The other run ended at 20 kPa; beyond it the curves differ wildly but must not count.
    p_ref = np.array([0.0, 20e3, 60e3])
    w_ref = np.array([0.0, 0.01, 1.0])
    p = np.array([0.0, 10e3, 20e3])
    w = np.array([0.0, 0.007, 0.01])
    assert study.max_curve_difference(p_ref, w_ref, p, w) == pytest.approx(0.002, rel=1e-12)


def test_curve_difference_is_symmetric_and_tolerates_a_repeated_closing_row():
    p1 = np.array([0.0, 1e3, 2e3, 2e3])
    w1 = np.array([0.0, 0.001, 0.003, 0.004])
    p2 = np.array([0.0, 1.5e3, 3e3])
    w2 = np.array([0.0, 0.001, 0.002])
    d12 = study.max_curve_difference(p1, w1, p2, w2)
    assert d12 == study.max_curve_difference(p2, w2, p1, w1)
    # at 2 kPa: curve 1 ends at 0.004 (last of the repeated rows), curve 2 at 0.001 + 0.5/1.5 * 0.001
    assert d12 == pytest.approx(0.004 - (0.001 + 0.001 / 3), rel=1e-12)


def test_curve_difference_without_overlap_is_nan():
    assert math.isnan(study.max_curve_difference([10.0, 20.0], [0, 1], [30.0, 40.0], [0, 1]))
    assert math.isnan(study.max_curve_difference([], [], [30.0, 40.0], [0, 1]))


def test_loss_at_interpolates_and_is_nan_when_not_reached():
    assert study.loss_at([0.0, 40e3, 80e3], [0.0, 0.02, 0.06], 60e3) == pytest.approx(0.04)
    assert math.isnan(study.loss_at([0.0, 30e3], [0.0, 0.02], 40e3))


def test_compare_gives_signed_errors_against_the_reference():
    p = np.linspace(0.0, 60e3, 7)
    ref = outcome(p, 1e-6 * p, air=20e3, end=60e3)
    other = outcome(p, 1e-6 * p + 0.001, air=18e3, end=55e3)
    e = study.compare(ref, other)
    assert e["max_water_loss_difference"] == pytest.approx(0.001)
    assert e["water_loss_at_40kPa"] == pytest.approx(0.041)
    assert e["water_loss_at_40kPa_error"] == pytest.approx(0.001)
    assert e["air_entry_error"] == pytest.approx(-2e3)
    assert e["end_pressure_error"] == pytest.approx(-5e3)
    assert all(
        v == 0.0 for k, v in study.compare(ref, ref).items() if k.endswith(("error", "difference"))
    )


def test_compare_without_air_entry_gives_nan_not_a_number_pretending():
    p = np.linspace(0.0, 60e3, 7)
    e = study.compare(outcome(p, p * 0, air=math.nan), outcome(p, p * 0, air=12e3))
    assert math.isnan(e["air_entry_error"])


@pytest.mark.parametrize(
    "text, expected",
    [
        ("every_step", {"update": "every_step"}),
        ("every_k_steps:25", {"update": "every_k_steps", "every_k_steps": 25}),
        ("displacement:1e-7", {"update": "displacement", "displacement": 1e-7}),
    ],
)
def test_front_policy_strings(text, expected):
    assert study.front_policy(text) == ds.Front(**expected)


@pytest.mark.parametrize(
    "text",
    [
        "every_k_steps:0",
        "every_k_steps:x",
        "displacement:-1",
        "displacement:nan",
        "sometimes",
        "every_step:3",
    ],
)
def test_front_policy_rejects_bad_strings_naming_the_parameter(text):
    with pytest.raises(ValueError, match="front_update"):
        study.front_policy(text)


def test_scheme_strings_become_the_implicit_options():
    assert study.scheme_options("explicit") == ds.Explicit()
    assert study.scheme_options(
        "implicit:force_tolerance=1e-2, increment=2000,adaptive=false"
    ) == ds.Implicit(force_tolerance=1e-2, increment=2000.0, adaptive=False)


@pytest.mark.parametrize(
    "text", ["newton", "explicit:increment=1", "implicit:tolerance=1", "implicit:increment=x"]
)
def test_scheme_strings_are_checked_naming_the_parameter(text):
    with pytest.raises(ValueError, match="scheme"):
        study.scheme_options(text)


def test_bad_knob_and_seed_arguments_are_value_errors():
    with pytest.raises(ValueError, match="knobs"):
        study.accuracy(quick=True, knobs=["temperature"], progress=False)
    with pytest.raises(ValueError, match="seeds"):
        study.accuracy(quick=True, seeds=[], progress=False)


def test_plans_cover_every_knob_of_the_issue():
    for plan in (study.quick_plan(), study.standard_plan()):
        assert set(plan.knobs) == set(study.KNOBS)
        assert set(plan.reference) == set(study.KNOBS)
        assert plan.reference["front_update"] == "every_step"
    assert study.standard_plan().scene.width == 2e-3 and study.standard_plan().knobs["width"] == (
        1e-3,
    )


def test_cli_registers_study_accuracy():
    parser = argparse.ArgumentParser()
    study.add_cli(parser.add_subparsers(dest="command"))
    args = parser.parse_args(
        ["study", "accuracy", "--quick", "--out", "x", "--seeds", "4", "5", "--knobs", "beta,rate"]
    )
    assert args.quick and args.out == "x" and args.seeds == [4, 5] and args.knobs == "beta,rate"
    assert callable(args.func)
    with pytest.raises(SystemExit):
        parser.parse_args(["study", "accuracy", "--quick"])  # --out is required


# --- smoke run of the machinery on a tiny scene ----------------------------------------------


def tiny_plan() -> study.StudyPlan:
    return study.StudyPlan(
        name="tiny",
        scene=study.StudyScene(width=0.12e-3, height=0.08e-3, film=20e-6, p_max=30e3),
        reference=dict(
            beta=0.1,
            rate=4e8,
            front_update="every_step",
            cutoff=None,
            skin=None,
            threads=None,
            width=0.12e-3,
            relax_max_steps=2000,
            relax_force_tolerance=1e-3,
            scheme="explicit",
            force_evaluation="exact",
        ),
        knobs={
            "threads": (1,),
            "skin": (3e-6,),
            "front_update": ("every_k_steps:10",),
            # The reference's relaxation stops at its step limit (force ratio ~2e-2 there).
            "relax_force_tolerance": (5e-2,),
            "scheme": ("implicit:force_tolerance=1e-2",),
            "force_evaluation": ("table",),
        },
        seeds=(1, 2),
    )


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    return study.accuracy(plan=tiny_plan(), out=out, progress=False), out


def test_smoke_rows_and_costs(tiny):
    table, _ = tiny
    assert [r["knob"] for r in table.rows] == [
        "reference",
        "threads",
        "skin",
        "front_update",
        "relax_force_tolerance",
        "scheme",
        "force_evaluation",
        "seed",
    ]
    assert all(r["status"] == "ok" for r in table.rows), [r["message"] for r in table.rows]
    for r in table.rows:
        assert (
            r["wall_time_s"] > 0
            and r["cpu_time_s"] > 0
            and r["steps"] > 0
            and r["front_evaluations"] > 0
        )
    ref = table.reference
    assert ref is not None and ref["max_water_loss_difference"] == 0.0
    # every-step reference evaluates the front once per step; every 10 steps far fewer times
    assert ref["front_evaluations"] == ref["steps"]
    k10 = table.select("front_update")[0]
    assert k10["front_evaluations"] < k10["steps"] / 5


def test_smoke_threads_and_skin_change_cost_only(tiny):
    # Determinism (any thread count) and a correct Verlet list (any skin): identical results.
    table, _ = tiny
    ref = table.reference
    for knob in ("threads", "skin"):
        row = table.select(knob)[0]
        assert row["steps"] == ref["steps"] and row["max_water_loss_difference"] == 0.0
        measured = ["water_loss_at_40kPa", "air_entry_pressure", "end_pressure"]
        assert np.array_equal(
            [row[m] for m in measured], [ref[m] for m in measured], equal_nan=True
        )


def test_smoke_a_looser_relaxation_stop_stops_the_relaxation_sooner(tiny):
    table, _ = tiny
    ref, loose = table.reference, table.select("relax_force_tolerance")[0]
    assert ref["relax_steps"] == 2000  # the step limit
    assert 0 < loose["relax_steps"] < ref["relax_steps"]


def test_smoke_the_law_s_table_moves_the_curve_far_less_than_a_new_seed(tiny):
    # The table is within 1e-12 of the law's terms; the run may still part from the reference
    # (a drying specimen amplifies any rounding), but not by as much as another specimen does.
    table, _ = tiny
    row = table.select("force_evaluation")[0]
    assert row["status"] == "ok" and row["steps"] > 0
    assert row["max_water_loss_difference"] < table.scatter()["max_water_loss_difference"]


def test_smoke_seed_scatter_is_reported(tiny):
    table, _ = tiny
    scatter = table.scatter()
    seed_row = table.select("seed")[0]
    assert scatter["max_water_loss_difference"] == pytest.approx(
        seed_row["max_water_loss_difference"]
    )
    assert scatter["max_water_loss_difference"] > 0  # two specimens never dry identically


def test_smoke_files(tiny):
    table, out = tiny
    with open(out / "accuracy.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0][0] == "knob" and "wall_time_s [s]" in rows[0] and len(rows) == 1 + len(table)
    md = (out / "accuracy.md").read_text()
    assert (
        "seed scatter" in md
        and "drysusp study accuracy" in md
        and md.count("\n| ") >= len(table) + 1
    )
    data = json.loads((out / "accuracy.json").read_text())
    assert data["plan"]["name"] == "tiny" and len(data["rows"]) == len(table)
    png = (out / "accuracy.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_smoke_table_reads_back(tiny, tmp_path):
    table, out = tiny
    back = study.StudyTable.load(out)
    assert back.plan == table.plan
    assert back.to_markdown() == table.to_markdown()
    back.write(tmp_path)
    assert (tmp_path / "accuracy.csv").read_text() == (out / "accuracy.csv").read_text()


def test_the_package_keeps_every_name_of_the_former_module():
    names = (
        "COLUMNS ERROR_COLUMNS KNOBS LOSS_PRESSURE Outcome StudyPlan StudyScene StudyTable "
        "accuracy add_cli compare front_policy loss_at max_curve_difference quick_plan standard_plan"
    ).split()
    # scheme_options came after the split, with the implicit scheme's knob; air_entry with the
    # air-entry study.
    assert sorted(study.__all__) == sorted([*names, "scheme_options", "air_entry"])
    assert all(hasattr(study, n) for n in names)
    from drysusp.study import metrics, plan, runner, table

    assert study.accuracy is runner.accuracy and study.StudyTable is table.StudyTable
    assert study.Outcome is metrics.Outcome and study.StudyPlan is plan.StudyPlan
