"""One member, run on a Dask worker: its results directory, its summary row (the quantities
of `observables.summary`) and its completion marker."""

from __future__ import annotations

import copy
import json
import pathlib
import shutil
import time
from collections.abc import Mapping
from typing import Any

from .. import io, observables, scenefile
from .plan import FORMAT_VERSION, MARKER_FILE, QUANTITIES
from .summary import _blank_row, _json_row, _row_from_json

# --- one member (runs on a Dask worker) ----------------------------------------------------------


def _fill_from_run(row: dict[str, Any], run: Any) -> None:
    # The quantities are observables.summary's: one definition for every summary (NaN where a
    # run did not reach one; end_pressure is the air reaching the bottom, end_reason says how the
    # run ended).
    c, ev = run.curve, run.events
    summary = observables.summary(run)
    for name, _ in QUANTITIES:
        row[name] = float(summary[name])
    if ev.air_entry:
        row["air_entry_x"] = float(ev.air_entry["position"][0])
    if ev.end:
        row["end_reason"] = str(ev.end["reason"])
    row["left_mold"] = len(ev.left_mold)
    row["max_speed"] = float(ev.max_speed)
    if len(c):
        row["steps"] = int(c.steps[-1])
    spec = run.metadata.get("specimen") or {}
    if "particles" in spec:
        row["particles"] = int(spec["particles"])
    relax = run.metadata.get("relaxation") or {}
    if "steps" in relax:
        row["relax_steps"] = int(relax["steps"])


def run_member(member: Mapping[str, Any], directory: str, threads: int) -> dict[str, Any]:
    """Runs one member into ``directory`` and returns its summary row; never raises for a failed run.

    A partial directory left by an earlier attempt continues from its restart file (so a killed
    or preempted member loses at most one checkpoint interval, docs/restart.md); one without a
    usable restart file is removed and the member runs from the start. The completion marker
    ``member.json`` (the member and its row) is written last, for a finished or failed member;
    an interrupted member gets none, so a resumed ensemble continues it.
    """
    from .. import results
    from .._core import SimulationError
    from ..scene import Scene

    path = pathlib.Path(directory)
    config = copy.deepcopy(member["config"])
    config["output"]["threads"] = int(threads)
    row = _blank_row(member)
    started = time.perf_counter()
    try:
        run = None
        if (path / io.RESTART_FILE).exists():
            try:
                run = Scene.from_config(config).run(progress=False, out=str(path), resume=True)
            except (io.ResultsError, FileNotFoundError):
                run = None  # a damaged or foreign restart file: the member starts afresh
        if run is None:
            if path.exists():
                shutil.rmtree(path)
            path.mkdir(parents=True)
            run = Scene.from_config(config).run(progress=False, out=str(path))
        row["status"] = "finished" if run.metadata.get("status") == "finished" else "interrupted"
        _fill_from_run(row, run)
    except SimulationError as exc:
        row.update(status="failed", message=f"SimulationError: {exc}")
    except KeyboardInterrupt:
        row.update(status="interrupted", message="interrupted")
    except Exception as exc:  # any other failure of this member is its row, not the ensemble's end
        row.update(status="failed", message=f"{type(exc).__name__}: {exc}")
    if row["status"] == "failed" and (path / "metadata.json").exists():
        try:
            _fill_from_run(row, results.load(path))  # what the run reached before it failed
        except (ValueError, OSError):
            pass
    row["wall_time_s"] = time.perf_counter() - started
    if row["status"] in ("finished", "failed"):
        io.write_json(
            path / MARKER_FILE,
            {
                "format_version": FORMAT_VERSION,
                "member": _member_record(member),
                "config": member["config"],
                "threads": int(threads),
                "row": _json_row(row),
            },
        )
    return row


def _member_record(member: Mapping[str, Any]) -> dict[str, Any]:
    return {k: member[k] for k in ("id", "point", "seed", "parameters")}


def _read_marker(path: pathlib.Path, member: Mapping[str, Any]) -> dict[str, Any] | None:
    """The row of a completed member, or None if ``path`` holds no valid marker for this member."""
    try:
        data = json.loads((path / MARKER_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or not isinstance(data.get("config"), dict):
        return None
    try:  # a marker written before the option groups compares in their form
        stored = scenefile.upgrade(data["config"])
    except (scenefile.SceneError, TypeError):
        return None
    if json.loads(json.dumps(stored)) != json.loads(json.dumps(member["config"])):
        return None
    row = data.get("row")
    if not isinstance(row, dict) or row.get("status") not in ("finished", "failed"):
        return None
    return _row_from_json(row)
