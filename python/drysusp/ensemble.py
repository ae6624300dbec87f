"""Ensembles: one scene run over many seeds and a grid of scene-file values, on Dask.

``drysusp.ensemble(scene, seeds=[1, ..., 8], grid={"material.mapping": ["scale", "shift"]},
out="ens/")`` runs every member - the scene with one seed at one grid point - as a task on
``dask.distributed``: by default on a local cluster of worker processes sized to the machine,
or on an existing cluster whose scheduler address is given. Each member writes a normal results
directory ``out/members/<id>/`` (read it with :func:`drysusp.load`) and, last, its completion
marker ``member.json``; the ensemble writes ``summary.csv``/``summary.json`` (one row per
member), ``statistics.csv`` (median, mean, coefficient of variation, min and max per grid point)
and the figures ``curves.png`` and ``events.png``. A member that fails is a row with status
``failed`` and its message; ``resume=True`` skips the members that hold a marker and continues the
others from their restart files (docs/restart.md), or reruns them where there is none. The physics runs in the Rust engine; nothing here touches particles.

Units: SI (m, Pa, kg/m^2, s), named in every column header.
"""

from __future__ import annotations

import argparse
import copy
import csv
import itertools
import json
import logging
import math
import os
import pathlib
import shutil
import sys
import time
import types
import uuid
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from . import io, observables, scenefile

FORMAT_VERSION = 1
PLAN_FILE = "ensemble.json"
SUMMARY_FILE = "summary.json"
MARKER_FILE = "member.json"

#: The pressure at which the water loss is read (the paper's Table 1), Pa.
LOSS_PRESSURE = observables.LOSS_PRESSURE

#: Grid keys the ensemble sets itself.
RESERVED_KEYS = {
    "specimen.seed": "the seed is the ensemble's other axis: give it with seeds (--seeds)",
    "solver.threads": "the ensemble chooses the threads of each member (threads_per_member, --threads-per-member)",
}

#: Quantities of a member, in summary order: (name, unit).
QUANTITIES: tuple[tuple[str, str], ...] = (
    ("water_loss_at_40kPa", "kg/m^2"),
    ("breach_pressure", "Pa"),
    ("knee_pressure", "Pa"),
    ("air_entry_pressure", "Pa"),
    ("crack_pressure", "Pa"),
    ("end_pressure", "Pa"),
)

STATISTICS: tuple[str, ...] = ("n", "median", "mean", "cv", "min", "max")

STATUSES = ("finished", "failed", "interrupted", "not_run")


class EnsembleError(ValueError):
    """An ensemble's input or directory is invalid; the message names the parameter."""


# --- plan: seeds x grid ------------------------------------------------------------------------


def parse_seeds(text: str | int | Iterable[int]) -> list[int]:
    """Seeds from ``"1-8"``, ``"1,3,5"``, ``"1-4,10"``, an int or a list of ints (each >= 0), sorted."""
    if isinstance(text, bool):
        raise EnsembleError(f"seeds: expected integers >= 0, got {text!r}")
    if isinstance(text, int):
        seeds = [text]
    elif isinstance(text, str):
        seeds = []
        for part in text.replace(" ", "").split(","):
            if not part:
                continue
            low, dash, high = part.partition("-")
            try:
                a, b = (int(low), int(high)) if dash else (int(part), int(part))
            except ValueError:
                raise EnsembleError(
                    f"seeds: {part!r} is not an integer or a range like 1-8"
                ) from None
            if b < a:
                raise EnsembleError(f"seeds: range {part!r} runs backwards")
            seeds.extend(range(a, b + 1))
    else:
        try:
            seeds = list(text)
        except TypeError:
            raise EnsembleError(
                f'seeds: expected "1-8", "1,3,5" or a list of integers, got {text!r}'
            ) from None
    if not seeds:
        raise EnsembleError("seeds: no seed given")
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise EnsembleError(f"seeds: expected integers >= 0, got {seed!r}")
    seeds = sorted(int(s) for s in seeds)
    duplicates = sorted({s for s in seeds if seeds.count(s) > 1})
    if duplicates:
        raise EnsembleError(f"seeds: seed(s) {duplicates} given twice")
    return seeds


def _key_type(key: str) -> tuple[Any, str]:
    """The schema type and unit of a scene-file key ``table.key``; raises naming the key."""
    table, dot, name = key.partition(".")
    if not dot or not name:
        raise EnsembleError(
            f"grid {key!r}: expected a scene-file key table.key, e.g. material.mapping"
        )
    if table not in scenefile.SCHEMA:
        raise EnsembleError(
            f"grid {key}: unknown table [{table}]; known: {', '.join(sorted(scenefile.SCHEMA))}"
        )
    if key in RESERVED_KEYS:
        raise EnsembleError(f"grid {key}: not a grid key: {RESERVED_KEYS[key]}")
    keys = scenefile.SCHEMA[table]
    if name in keys:
        kind, _, unit, _ = keys[name]
    elif table == "material" and name in scenefile.MATERIAL_FLOAT_KEYS:
        kind, unit = float, "SI"
    elif table == "material" and name in scenefile.MATERIAL_STRING_KEYS:
        kind, unit = str, ""
    else:
        known = sorted(keys) + (
            sorted(scenefile.MATERIAL_FLOAT_KEYS) + sorted(scenefile.MATERIAL_STRING_KEYS)
            if table == "material"
            else []
        )
        raise EnsembleError(f"grid {key}: unknown key of [{table}]; known keys: {', '.join(known)}")
    if kind is list:
        raise EnsembleError(f"grid {key}: a list-valued key cannot be a grid axis")
    return kind, unit


def _parse_value(key: str, kind: Any, unit: str, value: Any) -> Any:
    if not isinstance(value, str) or kind is str:
        return value
    text = value.strip()
    if kind is scenefile.AUTO_OR_FLOAT:
        kind = str if text == "auto" else float
        if kind is str:
            return text
    try:
        if kind is float:
            return float(text)
        if kind is int:
            return int(text)
    except ValueError:
        what = "a number" + (f" ({unit})" if unit else "") if kind is float else "an integer"
        raise EnsembleError(f"grid {key}: {value!r} is not {what}") from None
    if kind is bool:
        if text.lower() in ("true", "false"):
            return text.lower() == "true"
        raise EnsembleError(f"grid {key}: {value!r} is not true or false")
    return value


def parse_grid(grid: Mapping[str, Sequence[Any]] | Sequence[str] | None) -> dict[str, list[Any]]:
    """A grid from ``{"key": [v1, v2]}`` or CLI items ``["key=v1,v2", ...]``; values typed by the schema."""
    if grid is None:
        return {}
    if isinstance(grid, str):
        grid = [grid]
    items: list[tuple[str, list[Any]]] = []
    if isinstance(grid, Mapping):
        for key, values in grid.items():
            if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
                values = [values]
            items.append((str(key), list(values)))
    else:
        for item in grid:
            key, eq, values = str(item).partition("=")
            if not eq:
                raise EnsembleError(
                    f"grid {item!r}: expected key=v1,v2,... e.g. material.mapping=scale,shift"
                )
            items.append((key.strip(), [v for v in values.split(",") if v.strip()]))
    out: dict[str, list[Any]] = {}
    for key, values in items:
        kind, unit = _key_type(key)
        if key in out:
            raise EnsembleError(f"grid {key}: given twice")
        if not values:
            raise EnsembleError(f"grid {key}: no values")
        parsed = [_parse_value(key, kind, unit, v) for v in values]
        if len({json.dumps(v) for v in parsed}) != len(parsed):
            raise EnsembleError(f"grid {key}: a value is given twice in {parsed!r}")
        out[key] = parsed
    return out


def _base_config(scene: Any, quick: bool) -> dict[str, Any]:
    if scene is None:
        config = scenefile.default()
    elif isinstance(scene, (str, os.PathLike)):
        config = scenefile.load(str(scene))
    elif isinstance(scene, Mapping):
        config = scenefile.validate(copy.deepcopy(dict(scene)))
    elif getattr(scene, "config", None) is not None:  # a Scene built from a scene file
        config = copy.deepcopy(scene.config)
    else:
        raise EnsembleError(
            f"scene: expected a scene file path, a scene table or a Scene built from one, got {type(scene).__name__}"
        )
    if quick:
        for table, values in scenefile.QUICK_OVERRIDES.items():
            config[table].update(values)
    return config


def _set(config: dict[str, Any], key: str, value: Any) -> None:
    table, _, name = key.partition(".")
    config.setdefault(table, {})[name] = value


def plan_members(
    config: dict[str, Any], seeds: Sequence[int], grid: Mapping[str, Sequence[Any]]
) -> list[dict[str, Any]]:
    """Every member: ``{"id", "point", "seed", "parameters", "config"}`` in id order.

    Ids are ``p<point>-s<seed>`` zero-padded so that they sort in plan order (grid point, then
    seed; the seeds are sorted). Each member's scene table is validated; a value the schema
    rejects raises :class:`EnsembleError` naming the grid key.
    """
    keys = list(grid)
    points = list(itertools.product(*(grid[k] for k in keys))) if keys else [()]
    point_width = len(str(len(points) - 1))
    seed_width = len(str(max(seeds)))
    members = []
    for p, values in enumerate(points):
        parameters = dict(zip(keys, values))
        for seed in seeds:
            raw = copy.deepcopy(config)
            for key, value in parameters.items():
                _set(raw, key, value)
            raw["specimen"]["seed"] = int(seed)
            try:
                member_config = scenefile.validate(raw)
            except scenefile.SceneError as exc:
                raise EnsembleError(f"grid: {exc}") from None
            members.append(
                {
                    "id": f"p{p:0{point_width}d}-s{seed:0{seed_width}d}",
                    "point": p,
                    "seed": int(seed),
                    "parameters": parameters,
                    "config": member_config,
                }
            )
    return members


# --- one member (runs on a Dask worker) ----------------------------------------------------------


def _blank_row(member: Mapping[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"id": member["id"], "point": member["point"], "seed": member["seed"]}
    row.update(member["parameters"])
    row.update(status="not_run", particles=None)
    row.update({name: math.nan for name, _ in QUANTITIES})
    row.update(
        air_entry_x=math.nan,
        end_reason="",
        left_mold=None,
        max_speed=math.nan,
        relax_steps=None,
        steps=None,
        wall_time_s=math.nan,
        message="",
    )
    return row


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
    from . import results
    from ._core import SimulationError
    from .scene import Scene

    path = pathlib.Path(directory)
    config = copy.deepcopy(member["config"])
    config["solver"]["threads"] = int(threads)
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
    if not isinstance(data, dict) or data.get("config") != json.loads(json.dumps(member["config"])):
        return None
    row = data.get("row")
    if not isinstance(row, dict) or row.get("status") not in ("finished", "failed"):
        return None
    return _row_from_json(row)


# --- running on Dask -----------------------------------------------------------------------------


def available_cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _local_cluster_config() -> Any:
    """Dask config for the local cluster's workers, as a context around its start.

    Workers start through "forkserver" (half of "spawn"'s start-up time, and as safe: they fork
    from a clean server process) unless DASK_DISTRIBUTED__WORKER__MULTIPROCESSING_METHOD says
    otherwise; the worker's statistical profiler is off (it samples the member's Python stack
    every 10 ms, which tells nothing about a run that spends its time in Rust).
    """
    import multiprocessing

    import dask

    config: dict[str, Any] = {"distributed.worker.profile.enabled": False}
    if (
        not os.environ.get("DASK_DISTRIBUTED__WORKER__MULTIPROCESSING_METHOD")
        and "forkserver" in multiprocessing.get_all_start_methods()
    ):
        config["distributed.worker.multiprocessing-method"] = "forkserver"
    return dask.config.set(config)


class Cluster:
    """A Dask client: a new LocalCluster of worker processes, or an existing scheduler."""

    def __init__(
        self, workers: int | None, scheduler: str | None, tasks: int, threads_per_member: int | None
    ) -> None:
        from distributed import Client, LocalCluster

        self.cluster = None
        cores = available_cores()
        if scheduler is not None:
            self.client = Client(scheduler, timeout="30s")
            info = self.client.scheduler_info()
            slots = sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values())
            if slots < 1:
                self.client.close()
                raise EnsembleError(f"scheduler: the cluster at {scheduler} has no workers")
            self.slots = slots
            self.threads = threads_per_member or 1
            self.where = (
                f"scheduler {scheduler} ({len(info.get('workers', {}))} workers, {slots} threads)"
            )
        else:
            n = workers if workers is not None else max(1, min(cores, tasks))
            self.threads = threads_per_member or max(1, cores // n)
            with _local_cluster_config():
                self.cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
            self.client = Client(self.cluster)
            self.slots = n
            self.where = f"local cluster of {n} worker process{'es' if n != 1 else ''}, {self.threads} thread(s) per member"

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


class _Progress:
    def __init__(self, enabled: bool, total: int, skipped: int, slots: int) -> None:
        self.enabled = enabled and sys.stderr is not None
        self.total, self.todo, self.slots = total, total - skipped, slots
        self.done = skipped
        self.failed = 0
        self.ran = 0
        self.started = time.perf_counter()

    def note(self, text: str) -> None:
        if self.enabled:
            print(f"ensemble: {text}", file=sys.stderr, flush=True)

    def member(self, row: Mapping[str, Any]) -> None:
        self.done += 1
        self.ran += 1
        self.failed += row["status"] != "finished"
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.started
        waiting = self.todo - self.ran
        running = min(self.slots, waiting)
        left = elapsed / self.ran * waiting
        message = f" ({row['message'][:120]})" if row["status"] != "finished" else ""
        print(
            f"ensemble: {row['id']} {row['status']} in {row['wall_time_s']:.1f} s{message}; "
            f"{self.done}/{self.total} done, {self.failed} failed, {running} running, {waiting - running} waiting; "
            f"{elapsed:.0f} s elapsed, about {left:.0f} s left",
            file=sys.stderr,
            flush=True,
        )


def ensemble(
    scene: Any = None,
    seeds: str | int | Sequence[int] | None = None,
    grid: Mapping[str, Sequence[Any]] | Sequence[str] | None = None,
    out: str | os.PathLike[str] = "ensemble",
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    threads_per_member: int | None = None,
    resume: bool = False,
    quick: bool = False,
    progress: bool = True,
    plots: bool = True,
    priority: int = 0,
) -> Ensemble:
    """Runs a scene over ``seeds`` x ``grid`` on Dask and returns the :class:`Ensemble`.

    Args:
        scene: a scene file path (TOML), a scene table (see :mod:`drysusp.scenefile`), a
            :class:`drysusp.Scene` built from one, or None (the embedded Fig. 4 scene).
        seeds: specimen seeds, ``"1-8"``, ``"1,3,5"`` or a list of integers >= 0.
        grid: scene-file keys and their values, ``{"material.mapping": ["scale", "shift"]}`` or
            ``["material.mapping=scale,shift"]``; every combination is a grid point.
        out: the ensemble directory.
        workers: worker processes of the local cluster (default: one per core, at most one per
            member); ``threads_per_member`` defaults to cores // workers.
        scheduler: address of an existing Dask scheduler (``tcp://host:8786``) instead of a
            local cluster; each member then runs on ``threads_per_member`` threads (default 1).
        resume: continue the ensemble in ``out``: members with a completion marker are kept,
            the others continue from their restart files (or run again where there is none).
            Without it ``out`` must not hold an ensemble already. With
            ``resume`` and no scene, seeds and grid the stored plan is taken.
        quick: the small ``--quick`` version of the scene (:data:`drysusp.scenefile.QUICK_OVERRIDES`).
        progress: a line per finished member on stderr (done, running, failed, time left).
        plots: write ``curves.png`` and ``events.png`` at the end.
        priority: the Dask priority of this ensemble's members: where several ensembles share
            one cluster, the waiting members of the highest priority start first.
    """
    if workers is not None and scheduler is not None:
        raise EnsembleError(
            "workers: give either workers (a local cluster) or scheduler (an existing one), not both"
        )
    for name, value in (("workers", workers), ("threads_per_member", threads_per_member)):
        if value is not None and (
            isinstance(value, bool) or not isinstance(value, int) or value < 1
        ):
            raise EnsembleError(f"{name}: must be an integer >= 1, got {value!r}")
    if isinstance(priority, bool) or not isinstance(priority, int):
        raise EnsembleError(f"priority: must be an integer, got {priority!r}")
    directory = pathlib.Path(out)
    plan_path = directory / PLAN_FILE
    stored = _read_plan(plan_path) if plan_path.exists() else None
    if stored is not None and not resume:
        raise EnsembleError(
            f"out: {str(directory)!r} already holds an ensemble; pass resume (--resume) to continue it, or choose another directory"
        )
    if (
        resume
        and stored is not None
        and scene is None
        and seeds is None
        and grid is None
        and not quick
    ):
        config, seed_list, grid_values = stored["scene"], stored["seeds"], stored["grid"]
    else:
        if seeds is None:
            raise EnsembleError('seeds: give the seeds of the members, e.g. "1-8"')
        config = _base_config(scene, quick)
        seed_list = parse_seeds(seeds)
        grid_values = parse_grid(grid)
    members = plan_members(config, seed_list, grid_values)
    plan = {
        "kind": "drysusp-ensemble",
        "format_version": FORMAT_VERSION,
        "scene": config,
        "seeds": seed_list,
        "grid": grid_values,
        "members": [_member_record(m) for m in members],
    }
    if stored is not None and json.loads(json.dumps(plan, default=io.json_default)) != stored:
        raise EnsembleError(
            f"out: {str(directory)!r} holds an ensemble of another scene, seeds or grid; resume it with the "
            f"same ones (or none), or choose another directory"
        )
    io.check_writable_directory(directory)

    rows: dict[str, dict[str, Any]] = {}
    todo = []
    for member in members:
        done = _read_marker(directory / "members" / member["id"], member) if resume else None
        if done is not None:
            rows[member["id"]] = done
        else:
            todo.append(member)
    started = time.perf_counter()
    info: dict[str, Any] = {"status": "running", "skipped": len(rows)}
    writer = _SummaryWriter(directory, members, grid_values, info)
    status = "finished"
    # The plan is written once a cluster is there (a scheduler that cannot be reached leaves no
    # ensemble behind that only --resume could reuse).
    cluster = Cluster(workers, scheduler, len(todo), threads_per_member) if todo else None
    (directory / "members").mkdir(exist_ok=True)
    io.write_json(plan_path, plan)
    if cluster is not None:
        info.update(where=cluster.where, threads_per_member=cluster.threads, slots=cluster.slots)
        bar = _Progress(progress, len(members), len(rows), cluster.slots)
        bar.note(f"{len(members)} members ({len(rows)} already done) on {cluster.where}")
        from distributed import as_completed

        token = uuid.uuid4().hex[:8]
        futures: dict[Any, dict[str, Any]] = {}
        try:
            for member in todo:
                # An absolute path: a worker's working directory is not the client's.
                future = cluster.client.submit(
                    run_member,
                    member,
                    str((directory / "members" / member["id"]).resolve()),
                    cluster.threads,
                    key=f"drysusp-member-{token}-{member['id']}",
                    pure=False,
                    priority=priority,
                )
                futures[future] = member
            writer.write(rows)
            # The loop of this call's client: the default client may be another thread's
            # (reproduce runs its cases side by side; dask/distributed#4357).
            for future in as_completed(list(futures), loop=cluster.client.loop):
                member = futures[future]
                try:
                    row = future.result()
                except Exception as exc:  # the worker died or the task could not run there
                    row = _blank_row(member)
                    row.update(
                        status="failed",
                        message=f"{type(exc).__name__}: {exc} (no marker: rerun by resume)",
                    )
                rows[member["id"]] = row
                bar.member(row)
                if row["status"] == "interrupted":
                    status = "interrupted"
                writer.write(rows)
        except KeyboardInterrupt:
            status = "interrupted"
            bar.note("interrupted: the finished members are kept; resume continues with the others")
        finally:
            cluster.close()
        for member in todo:  # members that finished while their result was on its way
            if member["id"] not in rows:
                done = _read_marker(directory / "members" / member["id"], member)
                if done is not None:
                    rows[member["id"]] = done
    info.update(status=status, wall_time_s=time.perf_counter() - started)
    writer.write(rows)
    result = Ensemble.load(directory)
    if plots and any(r["status"] == "finished" for r in result.rows):
        result.write_figures()
    return result


def _read_plan(path: pathlib.Path) -> dict[str, Any]:
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise EnsembleError(f"out: {path} is not readable: {exc}") from None
    if (
        not isinstance(plan, dict)
        or plan.get("kind") != "drysusp-ensemble"
        or plan.get("format_version") != FORMAT_VERSION
    ):
        raise EnsembleError(
            f"out: {path} is not a drysusp ensemble plan of format {FORMAT_VERSION}"
        )
    return plan


# --- summary and statistics ----------------------------------------------------------------------


def columns(grid: Mapping[str, Sequence[Any]]) -> list[tuple[str, str]]:
    """Summary columns (name, unit): id, grid point, seed, grid keys, status, results, wall time, message."""
    cols = [("id", ""), ("point", ""), ("seed", "")]
    cols += [(key, _key_type(key)[1]) for key in grid]
    cols += [("status", ""), ("particles", "1")]
    cols += list(QUANTITIES)
    cols += [
        ("air_entry_x", "m"),
        ("end_reason", ""),
        ("left_mold", "1"),
        ("max_speed", "m/s"),
        ("relax_steps", "1"),
        ("steps", "1"),
        ("wall_time_s", "s"),
        ("message", ""),
    ]
    return cols


def _header(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _json_row(row: Mapping[str, Any]) -> dict[str, Any]:
    return {
        k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()
    }


def _row_from_json(row: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(row)
    for name in [q for q, _ in QUANTITIES] + ["air_entry_x", "wall_time_s"]:
        if out.get(name) is None:
            out[name] = math.nan
    return out


def _stats_from_json(entry: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (math.nan if v is None and k in STATISTICS else v) for k, v in entry.items()}


def _csv_cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def statistics(
    rows: Sequence[Mapping[str, Any]], grid: Mapping[str, Sequence[Any]]
) -> list[dict[str, Any]]:
    """Per grid point and quantity: members, finished, failed and, over the finished members that
    reached the quantity, n, median, mean, coefficient of variation (sample standard deviation
    over the mean), min and max. Values in the quantity's unit; NaN where n = 0 (cv: n < 2)."""
    out = []
    points = sorted({int(r["point"]) for r in rows})
    for p in points:
        group = [r for r in rows if int(r["point"]) == p]
        for name, unit in QUANTITIES:
            values = np.array(
                [r[name] for r in group if r["status"] == "finished" and _finite(r[name])], float
            )
            n = len(values)
            entry: dict[str, Any] = {"point": p}
            entry.update({key: group[0].get(key) for key in grid})
            mean = float(np.mean(values)) if n else math.nan
            entry.update(
                quantity=name,
                unit=unit,
                members=len(group),
                finished=sum(r["status"] == "finished" for r in group),
                failed=sum(r["status"] == "failed" for r in group),
                n=n,
                median=float(np.median(values)) if n else math.nan,
                mean=mean,
                cv=observables.coefficient_of_variation(values),
                min=float(np.min(values)) if n else math.nan,
                max=float(np.max(values)) if n else math.nan,
            )
            out.append(entry)
    return out


class _SummaryWriter:
    """Rewrites summary.csv, summary.json and statistics.csv (atomically) after every member."""

    def __init__(
        self,
        directory: pathlib.Path,
        members: list[dict[str, Any]],
        grid: dict[str, list[Any]],
        info: dict[str, Any],
    ) -> None:
        self.directory, self.members, self.grid, self.info = directory, members, grid, info

    def write(self, done: Mapping[str, dict[str, Any]]) -> None:
        rows = [done.get(m["id"]) or _blank_row(m) for m in self.members]
        cols = columns(self.grid)
        stats = statistics(rows, self.grid)
        io.write_text(
            self.directory / "summary.csv",
            _csv_text(
                [_header(n, u) for n, u in cols], [[r.get(n) for n, _ in cols] for r in rows]
            ),
        )
        stat_cols = (
            ["point"]
            + list(self.grid)
            + ["quantity", "unit", "members", "finished", "failed"]
            + list(STATISTICS)
        )
        io.write_text(
            self.directory / "statistics.csv",
            _csv_text(stat_cols, [[s.get(c) for c in stat_cols] for s in stats]),
        )
        counts = {status: sum(r["status"] == status for r in rows) for status in STATUSES}
        io.write_json(
            self.directory / SUMMARY_FILE,
            {
                "kind": "drysusp-ensemble-summary",
                "format_version": FORMAT_VERSION,
                **self.info,
                "counts": counts,
                "grid": self.grid,
                "columns": [[n, u] for n, u in cols],
                "members": [_json_row(r) for r in rows],
                "statistics": [_json_row(s) for s in stats],
                "loss_pressure_Pa": LOSS_PRESSURE,
                "units": {"pressure": "Pa", "water_loss": "kg/m^2", "length": "m", "time": "s"},
            },
        )


def _csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    import io as _io

    buffer = _io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([_csv_cell(v) for v in row])
    return buffer.getvalue()


# --- reading an ensemble back, figures -----------------------------------------------------------


class Ensemble:
    """An ensemble directory: ``rows`` (one dict per member, id order), ``statistics``, ``info``."""

    def __init__(self, directory: pathlib.Path, summary: dict[str, Any]) -> None:
        self.directory = directory
        self.summary = summary
        self.grid: dict[str, list[Any]] = summary.get("grid", {})
        self.rows = [_row_from_json(r) for r in summary.get("members", [])]
        self.statistics = [_stats_from_json(s) for s in summary.get("statistics", [])]

    @classmethod
    def load(cls, directory: str | os.PathLike[str]) -> Ensemble:
        """Reads ``summary.json`` of an ensemble directory (also of one still running or stopped)."""
        path = pathlib.Path(directory)
        try:
            summary = json.loads((path / SUMMARY_FILE).read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise io.ResultsError(
                f"{path}: no {SUMMARY_FILE}, not a drysusp ensemble directory"
            ) from None
        except ValueError as exc:
            raise io.ResultsError(f"{path / SUMMARY_FILE}: corrupt: {exc}") from None
        if not isinstance(summary, dict) or summary.get("kind") != "drysusp-ensemble-summary":
            raise io.ResultsError(f"{path / SUMMARY_FILE}: not a drysusp ensemble summary")
        return cls(path, summary)

    @property
    def status(self) -> str:
        return str(self.summary.get("status"))

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        counts = self.summary.get("counts", {})
        return f"Ensemble({len(self)} members: {counts.get('finished', 0)} finished, {counts.get('failed', 0)} failed; status {self.status!r})"

    def member(self, member_id: str) -> Any:
        """The member's :class:`drysusp.Run` (its results directory read back)."""
        from .results import load

        return load(self.directory / "members" / member_id)

    def curves(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """(pressure Pa, water loss kg/m^2) of every finished member, by id."""
        out = {}
        for row in self.rows:
            if row["status"] != "finished":
                continue
            data = io.read_curve(self.directory / "members" / row["id"] / "curve.csv")
            out[row["id"]] = (data["pressure"], data["water_loss"])
        return out

    def point_label(self, point: int) -> str:
        row = next(r for r in self.rows if int(r["point"]) == point)
        return ", ".join(f"{k}={row.get(k)}" for k in self.grid) or "all seeds"

    def table(self) -> str:
        """The statistics as text (pressures in kPa, water loss in kg/m^2)."""
        counts = self.summary.get("counts", {})
        lines = [
            f"{len(self)} members: "
            + ", ".join(f"{counts.get(s, 0)} {s}" for s in STATUSES if counts.get(s))
        ]
        scale = {"Pa": (1e-3, "kPa"), "kg/m^2": (1.0, "kg/m^2")}
        for s in self.statistics:
            f, unit = scale.get(s["unit"], (1.0, s["unit"]))

            def v(x: Any, f: float = f) -> str:
                return f"{x * f:.4g}" if _finite(x) else "-"

            label = self.point_label(int(s["point"]))
            cv = f" cv {s['cv']:.3f}" if _finite(s["cv"]) else ""
            lines.append(
                f"[{label}] {s['quantity']} ({unit}): n={s['n']}/{s['members']} median {v(s['median'])} "
                f"mean {v(s['mean'])}{cv} min {v(s['min'])} max {v(s['max'])}"
            )
        failed = [r for r in self.rows if r["status"] == "failed"]
        for r in failed:
            lines.append(f"failed {r['id']} (seed {r['seed']}): {r['message']}")
        return "\n".join(lines)

    def plot_curves(self, ax: Any = None) -> Any:
        """Capillary pressure (kPa) against water loss (kg/m^2): every finished member thin, and per
        grid point the median curve with the band from the least to the most water loss (Fig. 7 style).
        The median and band run up to the lowest end pressure of the point's members. Returns the
        Axes (:func:`drysusp.plot.ensemble_curves`)."""
        from . import plot

        return plot.ensemble_curves(self, ax=ax)

    def plot_events(self, fig: Any = None) -> Any:
        """Histograms of the water loss at 40 kPa and the breach, knee, air-entry, crack and end
        pressures, per grid point; figure-level: returns the Figure
        (:func:`drysusp.plot.ensemble_events`)."""
        from . import plot

        return plot.ensemble_events(self, fig=fig)

    def write_figures(self, out: str | os.PathLike[str] | None = None) -> list[pathlib.Path]:
        """Writes ``curves.png`` and ``events.png`` to ``out`` (default: the ensemble directory)."""
        import matplotlib.pyplot as plt

        directory = pathlib.Path(out) if out is not None else self.directory
        directory.mkdir(parents=True, exist_ok=True)
        ax = self.plot_curves()
        paths = [directory / "curves.png", directory / "events.png"]
        ax.figure.savefig(paths[0], dpi=150, bbox_inches="tight")
        plt.close(ax.figure)
        fig = self.plot_events()
        fig.savefig(paths[1], dpi=120, bbox_inches="tight")
        plt.close(fig)
        return paths


def load(directory: str | os.PathLike[str]) -> Ensemble:
    """Reads an ensemble directory back (see :meth:`Ensemble.load`)."""
    return Ensemble.load(directory)


def is_ensemble_directory(directory: str | os.PathLike[str]) -> bool:
    return (pathlib.Path(directory) / SUMMARY_FILE).is_file()


# --- command line -------------------------------------------------------------------------------


def add_cli(subparsers: Any) -> argparse.ArgumentParser:
    """Registers ``ensemble [SCENE] --seeds ... [--grid key=v1,v2 ...] --out DIR ...`` on ``subparsers``."""
    cmd = subparsers.add_parser(
        "ensemble",
        help="run a scene over many seeds and a grid of scene-file values on Dask",
        description="Runs every member (the scene with one seed at one grid point) on a Dask cluster "
        "(default: a local one sized to this machine) and writes DIR/members/<id>/, summary.csv, "
        "summary.json, statistics.csv, curves.png and events.png (see docs/ensembles.md).",
    )
    cmd.add_argument(
        "scene", nargs="?", help="scene file (TOML); default: the embedded Fig. 4 scene"
    )
    cmd.add_argument(
        "--seeds",
        default=None,
        help="specimen seeds: 1-8, 1,3,5 or 1-4,10 (with --resume: default the stored ones)",
    )
    cmd.add_argument(
        "--grid",
        action="append",
        default=None,
        metavar="KEY=V1,V2",
        help="a scene-file key and its values, e.g. material.mapping=scale,shift (repeatable: every combination runs)",
    )
    cmd.add_argument("--out", required=True, metavar="DIR", help="ensemble directory")
    where = cmd.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="worker processes of the local cluster (default: one per core, at most one per member)",
    )
    where.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="address of an existing Dask scheduler, e.g. tcp://host:8786",
    )
    cmd.add_argument(
        "--threads-per-member",
        type=int,
        default=None,
        metavar="N",
        help="engine threads of each member (default: cores // workers locally, 1 on a scheduler)",
    )
    cmd.add_argument(
        "--resume",
        action="store_true",
        help="continue the ensemble in --out: finished members are kept",
    )
    cmd.add_argument("--quick", action="store_true", help="the small quick version of the scene")
    cmd.add_argument("--no-progress", action="store_true", help="no line per member on stderr")
    cmd.add_argument(
        "--no-plots", action="store_true", help="do not write curves.png and events.png"
    )
    cmd.set_defaults(func=_ensemble_cli)
    return cmd


def _ensemble_cli(args: argparse.Namespace) -> int:
    try:
        result = ensemble(
            args.scene,
            seeds=args.seeds,
            grid=args.grid,
            out=args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            threads_per_member=args.threads_per_member,
            resume=args.resume,
            quick=args.quick,
            progress=not args.no_progress,
            plots=not args.no_plots,
        )
    except (ValueError, TypeError, OSError) as exc:
        print(f"drysusp ensemble: {exc}", file=sys.stderr)
        return 2
    print(result.table())
    print(
        f"ensemble in {result.directory} ({result.summary.get('wall_time_s', math.nan):.1f} s wall time)"
    )
    return 130 if result.status == "interrupted" else 0


def show_cli(directory: str, out: str | None) -> int:
    """``drysusp show DIR`` for an ensemble directory: prints the statistics, redraws the figures."""
    try:
        result = load(directory)
    except (ValueError, OSError) as exc:
        print(f"drysusp show: {exc}", file=sys.stderr)
        return 2
    print(result.table())
    if any(r["status"] == "finished" for r in result.rows):
        for path in result.write_figures(out):
            print(f"wrote {path}")
    return 0


class _CallableModule(types.ModuleType):
    """``drysusp.ensemble(...)`` runs an ensemble while ``drysusp.ensemble.load`` etc. stay reachable."""

    def __call__(self, *args: Any, **kwargs: Any) -> Ensemble:
        return ensemble(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
