"""Ensembles on Dask: same summary on any worker count and on a cluster passed by address, resume
after a kill, failed members reported while the others finish, grid keys checked by the schema.

The members are a tiny scene (0.12 mm x 0.08 mm, ~75 particles, ~0.5 s each) so that the whole
file runs in well under a minute on two cores; what is checked does not depend on the size.
"""

from __future__ import annotations

import copy
import json
import logging
import math
import os
import shutil
import signal
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")

import pytest

import drysusp
from drysusp import cli
from drysusp import ensemble as ens

TINY_SCENE = """\
[specimen]
width_m = 0.12e-3
height_m = 0.08e-3
film_m = 20.0e-6

[relaxation]
max_steps = 50000
"""

SEEDS = "1-4"


def comparable(rows):
    """Summary rows without the wall time (the one column that differs between runs)."""
    return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in rows]


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("scene") / "tiny.toml"
    path.write_text(TINY_SCENE)
    return path


@pytest.fixture(scope="module")
def cluster():
    """A Dask cluster started here, as a user would start one, and passed by its address."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as local:
        yield local


@pytest.fixture(scope="module")
def two_workers(scene_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("ens") / "two"
    # The figures are drawn by test_show_redraws_an_ensemble_directory (and by the failing-member ensemble).
    return drysusp.ensemble(
        scene_file, seeds=SEEDS, out=out, workers=2, progress=False, plots=False
    )


def test_members_are_results_directories_and_the_summary_holds_their_values(two_workers):
    rows = two_workers.rows
    assert [r["id"] for r in rows] == ["p0-s1", "p0-s2", "p0-s3", "p0-s4"]
    assert [r["seed"] for r in rows] == [1, 2, 3, 4]
    assert all(r["status"] == "finished" for r in rows), [r["message"] for r in rows]
    assert two_workers.summary["threads_per_member"] == 1
    for row in rows:
        run = drysusp.load(two_workers.directory / "members" / row["id"])
        assert run.metadata["status"] == "finished"
        assert run.metadata["specimen"]["seed"] == row["seed"]
        assert row["particles"] == run.metadata["specimen"]["particles"] > 20
        # The end is the air reaching the bottom (observables.summary); end_reason says how the
        # run ended.
        assert row["end_reason"] == run.events.end["reason"]
        if row["end_reason"] == "air_reached_bottom":
            assert row["end_pressure"] == run.events.end["pressure"]
        else:
            assert math.isnan(row["end_pressure"])
        assert row["water_loss_at_40kPa"] == pytest.approx(run.curve.water_loss_at(40e3), rel=1e-12)
        if run.events.air_entry:
            assert row["air_entry_pressure"] == run.events.air_entry["pressure"]
        assert (two_workers.directory / "members" / row["id"] / "member.json").is_file()
    # Different seeds are different specimens.
    assert len({r["particles"] for r in rows} | {r["water_loss_at_40kPa"] for r in rows}) > 2
    # Statistics of the one grid point: median, mean, cv, min, max of the finished members.
    stats = {s["quantity"]: s for s in two_workers.statistics}
    values = sorted(r["water_loss_at_40kPa"] for r in rows)
    end = stats["water_loss_at_40kPa"]
    assert end["n"] == 4 and end["min"] == values[0] and end["max"] == values[-1]
    assert end["median"] == pytest.approx((values[1] + values[2]) / 2, rel=1e-12)
    mean = sum(values) / 4
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / 3)
    assert end["mean"] == pytest.approx(mean, rel=1e-12) and end["cv"] == pytest.approx(
        sd / mean, rel=1e-9
    )
    # The files: CSV with units in the header, JSON, figures.
    header = (two_workers.directory / "summary.csv").read_text().splitlines()[0]
    assert "end_pressure [Pa]" in header and "water_loss_at_40kPa [kg/m^2]" in header
    assert len((two_workers.directory / "summary.csv").read_text().splitlines()) == 5
    for name in ("statistics.csv", "summary.json", "ensemble.json"):
        assert (two_workers.directory / name).stat().st_size > 0


def test_one_worker_gives_the_same_summary_as_two(two_workers, scene_file, tmp_path):
    one = drysusp.ensemble(
        scene_file, seeds=SEEDS, out=tmp_path / "one", workers=1, progress=False, plots=False
    )
    assert one.summary["threads_per_member"] == ens.available_cores()
    assert comparable(one.rows) == comparable(two_workers.rows)
    assert one.statistics == two_workers.statistics
    assert (tmp_path / "one" / "statistics.csv").read_bytes() == (
        two_workers.directory / "statistics.csv"
    ).read_bytes()


def test_an_existing_cluster_passed_by_address(two_workers, cluster, scene_file, tmp_path):
    result = drysusp.ensemble(
        scene_file,
        seeds="1,2",
        out=tmp_path / "addr",
        scheduler=cluster.scheduler_address,
        progress=False,
        plots=False,
    )
    assert result.summary["where"].startswith(f"scheduler {cluster.scheduler_address} (2 workers")
    assert result.summary["threads_per_member"] == 1
    assert len(cluster.workers) == 2  # the cluster is the caller's: still there afterwards
    assert comparable(result.rows) == comparable(two_workers.rows[:2])


def test_a_killed_ensemble_resumes_and_ends_with_the_same_summary(
    two_workers, cluster, scene_file, tmp_path
):
    out = tmp_path / "killed"
    command = [
        sys.executable,
        "-m",
        "drysusp",
        "ensemble",
        str(scene_file),
        "--seeds",
        SEEDS,
        "--workers",
        "1",
        "--out",
        str(out),
        "--no-plots",
        "--no-progress",
    ]
    proc = subprocess.Popen(
        command, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    try:
        deadline = time.monotonic() + 120
        while not list(out.glob("members/*/member.json")):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no member finished in 120 s"
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the client, the scheduler and the worker processes
        proc.wait()
    markers = sorted(p.parent.name for p in out.glob("members/*/member.json"))
    assert len(markers) == 1
    with pytest.raises(ValueError, match="already holds an ensemble"):
        drysusp.ensemble(scene_file, seeds=SEEDS, out=out, workers=2, progress=False)
    with pytest.raises(ValueError, match="another scene, seeds or grid"):
        drysusp.ensemble(scene_file, seeds="1-5", out=out, workers=2, progress=False, resume=True)
    before = (out / "members" / markers[0] / "member.json").read_bytes()
    resumed = drysusp.ensemble(
        scene_file,
        seeds=SEEDS,
        out=out,
        scheduler=cluster.scheduler_address,
        progress=False,
        resume=True,
        plots=False,
    )
    assert resumed.summary["skipped"] == 1
    assert (out / "members" / markers[0] / "member.json").read_bytes() == before  # kept, not rerun
    assert comparable(resumed.rows) == comparable(two_workers.rows)
    assert resumed.statistics == two_workers.statistics
    # Resuming a finished ensemble from its stored plan runs nothing.
    again = drysusp.ensemble(out=out, resume=True, progress=False, plots=False)
    assert again.summary["skipped"] == 4 and "where" not in again.summary
    assert comparable(again.rows) == comparable(two_workers.rows)


def _before_the_groups(config):
    """A validated scene table in the layout of the scene files before the option groups."""
    from drysusp.options import MOVED_KEYS

    old = copy.deepcopy(config)
    for before, (table, key) in MOVED_KEYS.items():
        old_table, _, old_key = before.partition(".")
        old.setdefault(old_table, {})[old_key] = old[table].pop(key)
    for table in ("explicit", "effects", "evaporation", "front"):
        old.pop(table)
    old["relaxation"].pop("force_reference")
    return old


def test_an_ensemble_written_before_the_option_groups_resumes_without_rerunning(
    two_workers, tmp_path
):
    out = tmp_path / "old"
    shutil.copytree(two_workers.directory, out)
    plan = json.loads((out / "ensemble.json").read_text())
    plan["scene"] = _before_the_groups(plan["scene"])
    (out / "ensemble.json").write_text(json.dumps(plan))
    for marker in (out / "members").glob("*/member.json"):
        data = json.loads(marker.read_text())
        data["config"] = _before_the_groups(data["config"])
        marker.write_text(json.dumps(data))
    assert "front" not in plan["scene"] and "front_update" in plan["scene"]["drying"]
    again = drysusp.ensemble(out=out, resume=True, progress=False, plots=False)
    assert again.summary["skipped"] == len(two_workers.rows)  # every member kept, none rerun


def test_ctrl_c_stops_the_ensemble_and_keeps_the_finished_members(scene_file, tmp_path):
    out = tmp_path / "stopped"
    command = [
        sys.executable,
        "-m",
        "drysusp",
        "ensemble",
        str(scene_file),
        "--seeds",
        SEEDS,
        "--workers",
        "1",
        "--out",
        str(out),
        "--no-plots",
    ]
    # SIGINT at its default in the child even where this test runs with it ignored (a background job).
    proc = subprocess.Popen(
        command,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 120
    while not list(out.glob("members/*/member.json")):
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)  # the client only, as Ctrl-C in a terminal reaches it
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted: the finished members are kept" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    statuses = {r["id"]: r["status"] for r in summary["members"]}
    marked = {p.parent.name for p in out.glob("members/*/member.json")}
    assert {i for i, s in statuses.items() if s == "finished"} == marked and len(marked) >= 1
    assert set(statuses.values()) == {"finished", "not_run"} and "not_run" in statuses.values()


def test_a_failing_member_is_reported_and_the_others_finish(
    two_workers, cluster, scene_file, tmp_path, capsys
):
    # beta = 1 makes the time step too large: the engine raises SimulationError early in the run.
    result = drysusp.ensemble(
        scene_file,
        seeds="1",
        grid=["explicit.beta=0.1,1.0"],
        out=tmp_path / "fail",
        scheduler=cluster.scheduler_address,
        progress=True,
    )
    progress = capsys.readouterr().err.splitlines()
    assert progress[0].startswith("ensemble: 2 members (0 already done) on scheduler ")
    assert any("p1-s1 failed in" in line and "SimulationError" in line for line in progress)
    assert "2/2 done, 1 failed, 0 running, 0 waiting" in progress[-1] and "s left" in progress[-1]
    good, bad = result.rows
    assert good["id"] == "p0-s1" and good["explicit.beta"] == 0.1 and good["status"] == "finished"
    assert bad["id"] == "p1-s1" and bad["explicit.beta"] == 1.0 and bad["status"] == "failed"
    assert bad["message"].startswith("SimulationError: ") and "time step" in bad["message"]
    assert result.summary["counts"]["failed"] == 1 and result.summary["counts"]["finished"] == 1
    reference = {k: v for k, v in two_workers.rows[0].items() if k != "wall_time_s"}
    assert {k: v for k, v in good.items() if k not in ("wall_time_s", "explicit.beta")} == reference
    stats = [s for s in result.statistics if s["point"] == 1]
    assert all(s["failed"] == 1 and s["n"] == 0 and math.isnan(s["median"]) for s in stats)
    # The failed member's partial record is a results directory too, marked failed.
    assert drysusp.load(tmp_path / "fail" / "members" / "p1-s1").metadata["status"] == "failed"
    assert (tmp_path / "fail" / "curves.png").stat().st_size > 0 and (
        tmp_path / "fail" / "events.png"
    ).stat().st_size > 0
    summary = json.loads((tmp_path / "fail" / "summary.json").read_text())
    # What the run reached before it failed is kept (same specimen as the good member); it has no end.
    failed = summary["members"][1]
    assert (
        failed["status"] == "failed"
        and failed["end_pressure"] is None
        and failed["end_reason"] == ""
    )
    assert failed["particles"] == good["particles"] and failed["steps"] > 0
    csv_row = (tmp_path / "fail" / "summary.csv").read_text().splitlines()[2]
    assert csv_row.startswith("p1-s1,1,1,1.0,failed,")


def test_show_redraws_an_ensemble_directory(two_workers, tmp_path, capsys):
    assert cli.main(["show", str(two_workers.directory), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "curves.png").stat().st_size > 0 and (
        tmp_path / "events.png"
    ).stat().st_size > 0
    text = capsys.readouterr().out
    assert "4 members: 4 finished" in text and "end_pressure (kPa)" in text
    assert repr(ens.load(two_workers.directory)).startswith("Ensemble(4 members: 4 finished")


# --- input checks (no cluster) -----------------------------------------------------------------


def test_seeds_parse_ranges_and_lists():
    assert ens.parse_seeds("1-4,10") == [1, 2, 3, 4, 10]
    assert ens.parse_seeds([3, 1]) == [1, 3]
    assert ens.parse_seeds(7) == [7]
    for bad, match in (
        ("", "no seed"),
        ("1-x", "not an integer"),
        ("4-1", "backwards"),
        ("1,1", "given twice"),
        ([-1], ">= 0"),
        (True, ">= 0"),
    ):
        with pytest.raises(ens.EnsembleError, match=match):
            ens.parse_seeds(bad)


def test_grid_values_are_typed_and_checked_by_the_scene_schema():
    assert ens.parse_grid(["material.mapping=scale,shift", "drying.rate_Pa_per_s=1e8,2e8"]) == {
        "material.mapping": ["scale", "shift"],
        "drying.rate_Pa_per_s": [1e8, 2e8],
    }
    assert ens.parse_grid({"effects.gravity": ["true", False], "front.every_k_steps": ["5"]}) == {
        "effects.gravity": [True, False],
        "front.every_k_steps": [5],
    }
    cases = [
        (["nosuch.key=1"], "grid nosuch.key: unknown table"),
        (["drying.rate=1"], "grid drying.rate: unknown key of \\[drying\\]"),
        (["specimen.seed=1,2"], "grid specimen.seed: not a grid key"),
        (["output.threads=1"], "grid output.threads: not a grid key"),
        (["drying.record_at_Pa=1"], "list-valued"),
        (["material.mapping"], "expected key=v1,v2"),
        (["explicit.beta="], "grid explicit.beta: no values"),
    ]
    for grid, match in cases:
        with pytest.raises(ens.EnsembleError, match=match):
            ens.parse_grid(grid)
    config = ens._base_config(None, quick=True)
    for grid, match in (
        (["material.mapping=scale,sideways"], "material.mapping: must be one of"),
        (["explicit.beta=0.1,2"], "explicit.beta: must lie in"),
        (["front.capillary_forces=full,none"], "front.capillary_forces: must be one of"),
        # A value that is not of the key's kind is refused by the scene file's check, with the
        # message of every other road.
        (
            ["drying.rate_Pa_per_s=fast"],
            "drying.rate_Pa_per_s: expected a number \\(Pa/s\\), got str 'fast'",
        ),
    ):
        with pytest.raises(ens.EnsembleError, match=match):
            ens.plan_members(config, [1], ens.parse_grid(grid))
    members = ens.plan_members(config, [1, 2], ens.parse_grid(["material.mapping=scale,shift"]))
    assert [m["id"] for m in members] == ["p0-s1", "p0-s2", "p1-s1", "p1-s2"]
    assert [m["config"]["material"]["mapping"] for m in members] == [
        "scale",
        "scale",
        "shift",
        "shift",
    ]
    assert [m["config"]["specimen"]["seed"] for m in members] == [1, 2, 1, 2]
    assert members[0]["config"]["specimen"]["width_m"] == 0.2e-3  # --quick applied before the grid


def test_ensemble_arguments_are_checked_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="workers: give either"):
        drysusp.ensemble(seeds="1", out=tmp_path, workers=2, scheduler="tcp://127.0.0.1:1")
    with pytest.raises(ValueError, match="workers: must be an integer >= 1"):
        drysusp.ensemble(seeds="1", out=tmp_path, workers=0)
    with pytest.raises(ValueError, match="priority: must be an integer"):
        drysusp.ensemble(seeds="1", out=tmp_path, priority=0.5)
    with pytest.raises(ValueError, match="seeds: give the seeds"):
        drysusp.ensemble(out=tmp_path)
    assert not (tmp_path / "ensemble.json").exists()
    assert (
        cli.main(
            ["ensemble", "--seeds", "1", "--grid", "material.mapping=up", "--out", str(tmp_path)]
        )
        == 2
    )


def test_the_accuracy_study_runs_its_cases_on_the_same_runner(cluster):
    from drysusp import study

    plan = study.StudyPlan(
        name="tiny",
        scene=study.StudyScene(width=0.12e-3, height=0.08e-3, film=20e-6, p_max=30e3),
        reference=dict(
            beta=0.1,
            rate=4e8,
            front_update="every_k_steps:10",
            cutoff=None,
            skin=None,
            threads=None,
            width=0.12e-3,
            relax_max_steps=2000,
        ),
        knobs={"threads": (2,), "width": (0.02e-3,)},
        seeds=(1, 2),
    )
    table = study.accuracy(plan=plan, progress=False, scheduler=cluster.scheduler_address)
    assert table.metadata["where"].startswith("scheduler ")
    assert [r["knob"] for r in table.rows] == ["reference", "threads", "width", "seed"]
    ref, threads, narrow, seed = table.rows
    assert ref["status"] == "ok" and ref["steps"] > 0 and ref["end_pressure"] > 29e3
    # The reference ran on the runner's 1 thread, the threads knob on 2: the same numbers.
    assert (
        threads["status"] == "ok"
        and threads["steps"] == ref["steps"]
        and threads["max_water_loss_difference"] == 0.0
    )
    assert threads["end_pressure_error"] == 0.0
    # A 20 um wide mold holds no particle: the case fails, the study goes on.
    assert (
        narrow["status"] == "failed"
        and "does not fit the mold" in narrow["message"]
        and narrow["wall_time_s"] >= 0
    )
    assert seed["status"] == "ok" and seed["seed"] == 2 and seed["max_water_loss_difference"] > 0
