"""`drysusp.ensemble(...)`: plans, resumes, runs every member on the cluster and writes the
summary as members finish."""

from __future__ import annotations

import json
import os
import pathlib
import time
import uuid
from collections.abc import Mapping, Sequence
from typing import Any

from .. import io, scenefile
from .cluster import Cluster, _Progress
from .directory import Ensemble
from .member import _member_record, _read_marker, run_member
from .plan import (
    FORMAT_VERSION,
    PLAN_FILE,
    EnsembleError,
    _base_config,
    parse_grid,
    parse_seeds,
    plan_members,
)
from .summary import _blank_row, _SummaryWriter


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
    try:  # a plan written before the option groups compares in their form
        plan["scene"] = scenefile.upgrade(plan["scene"])
    except (scenefile.SceneError, TypeError) as exc:
        raise EnsembleError(f"out: {path}: its scene is not valid: {exc}") from None
    return plan
