"""The air-entry study's runs: every group (variant x width) as an ensemble in
``out/<variant>/W<width>mm`` on one Dask cluster, and each finished member read into a
:class:`RunRecord` (its sites and first events), cached in ``out/records.json``.

Units: pressures Pa, positions and widths m in the records (the report converts to mm).
"""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib
import queue
import threading
from typing import Any

from .. import io, observables, results
from ..ensemble import Cluster, ensemble
from .entry_plan import EntryPlan, StudyError, group_directory

RECORDS_FILE = "records.json"
#: Version of the cached records: bumped when a RunRecord field changes meaning.
RECORDS_VERSION = 2


@dataclasses.dataclass(frozen=True)
class RunRecord:
    """What the study reads from one run (SI: m, Pa).

    ``end`` is the pressure up to which the run observed the surface (its last step: p_max, or
    where air reached the bottom). A first event that did not happen by then is NaN and counts
    as censored at ``end``. Sites are (x, pressure) pairs in the order they opened.
    """

    variant: str
    width: float
    seed: int
    d_max: float
    end: float
    entry_sites: tuple[tuple[float, float], ...]
    deep_gap_sites: tuple[tuple[float, float], ...]
    gap_sites: tuple[tuple[float, float], ...]
    first: dict[str, float]
    left_mold: int
    above_rim_max: int
    #: Water loss at 40 kPa, kg/m^2 (``observables.water_loss_at``): the curve per unit surface.
    water_loss_at_40kPa: float
    wall_time_s: float
    #: The run's results directory, relative to the study directory ("" if not in one).
    member: str = ""

    def first_event(self, name: str) -> tuple[float, bool]:
        """(pressure, observed): the first ``name`` event, or (end, False) where none."""
        p = self.first[name]
        return (p, True) if math.isfinite(p) else (self.end, False)


def record_of_run(
    run: Any, variant: str, wall_time_s: float = math.nan, member: str = ""
) -> RunRecord:
    """A :class:`RunRecord` of a loaded run (:func:`drysusp.load`)."""
    ev = run.events
    summary = observables.summary(run)
    if ev.air_entry is not None and not ev.sites:
        raise StudyError(
            "records: a run written before sites were recorded (events.json has an air entry "
            "but no 'sites'); run it again with this drysusp"
        )
    if ev.end is None:
        raise StudyError("records: a run that has not ended (no end event)")
    faces = [f["pressure"] for f in (ev.face_separations or {}).values() if f]
    spec = run.metadata.get("specimen") or {}
    return RunRecord(
        variant=variant,
        width=float(spec["width"]),
        seed=int(spec["seed"]),
        d_max=float(summary["d_max"]),
        end=float(ev.end["pressure"]),
        entry_sites=tuple((float(s["x"]), float(s["pressure"])) for s in ev.sites),
        deep_gap_sites=tuple((float(g["x"]), float(g["pressure"])) for g in ev.deep_gap_sites),
        gap_sites=tuple((float(g["x"]), float(g["pressure"])) for g in ev.gap_sites),
        first={
            "air_entry": float(summary["air_entry_pressure"]),
            "gap": float(summary["first_gap_pressure"]),
            "deep_gap": float(summary["first_deep_gap_pressure"]),
            "face_separation": float(min(faces)) if faces else math.nan,
        },
        left_mold=int(summary["left_mold"]),
        above_rim_max=int(summary["above_rim_max"]),
        water_loss_at_40kPa=float(summary["water_loss_at_40kPa"]),
        wall_time_s=float(wall_time_s),
        member=member,
    )


def _record_to_json(r: RunRecord) -> dict[str, Any]:
    d = dataclasses.asdict(r)
    d["first"] = {k: (None if math.isnan(v) else v) for k, v in r.first.items()}
    return d


def _record_from_json(d: dict[str, Any]) -> RunRecord:
    d = dict(d)
    d["first"] = {k: (math.nan if v is None else float(v)) for k, v in d["first"].items()}
    for key in ("entry_sites", "deep_gap_sites", "gap_sites"):
        d[key] = tuple(tuple(s) for s in d[key])
    if d.get("wall_time_s") is None:
        d["wall_time_s"] = math.nan
    return RunRecord(**d)


def read_records(plan: EntryPlan, out: str | pathlib.Path) -> list[RunRecord]:
    """The records of every finished member of the plan's groups, in plan order; read from the
    cache where the member's marker has not changed, else from its results directory."""
    out = pathlib.Path(out)
    cache_path = out / RECORDS_FILE
    cache: dict[str, Any] = {}
    if cache_path.exists():
        stored = json.loads(cache_path.read_text(encoding="utf-8"))
        if stored.get("version") == RECORDS_VERSION:
            cache = stored.get("runs", {})
    records, fresh = [], {}
    for variant, width_mm, seeds in plan.groups():
        directory = group_directory(out, variant, width_mm)
        for marker in sorted(directory.glob("members/*/member.json")):
            row = json.loads(marker.read_text(encoding="utf-8")).get("row") or {}
            if row.get("status") != "finished" or row.get("seed") not in seeds:
                continue
            member = str(marker.parent.relative_to(out))
            key = f"{member}@{marker.stat().st_mtime_ns}"
            if key in cache:
                record = _record_from_json(cache[key])
            else:
                wall = row.get("wall_time_s", math.nan)
                record = record_of_run(results.load(marker.parent), variant, wall, member)
            fresh[key] = _record_to_json(record)
            records.append(record)
    io.write_json(cache_path, {"version": RECORDS_VERSION, "runs": fresh})
    return records


def _group_cost(plan: EntryPlan, variant: str, width_mm: float) -> float:
    """A group's rough cost, only to start the costly ones first: width x seeds (a run's cost
    grows about linearly with the width, docs/performance.md)."""
    return width_mm * len(plan.widths[variant][width_mm])


def run_groups(
    plan: EntryPlan,
    out: str | pathlib.Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    threads_per_member: int | None = None,
    progress: bool = True,
) -> dict[tuple[str, float], list[str]]:
    """Runs every group's ensemble (resumed where it exists) on one cluster; returns the
    messages of the members that did not finish, by group.

    Each group has a driver thread; the costliest groups' members have the highest Dask
    priority, so the long runs do not start last and leave workers idle at the end.
    """
    out = pathlib.Path(out)
    groups = plan.groups()
    tasks = sum(len(s) for _, _, s in groups)
    cluster = None if scheduler else Cluster(workers, None, tasks, threads_per_member)
    address = scheduler or cluster.cluster.scheduler_address  # type: ignore[union-attr]
    threads = threads_per_member or (cluster.threads if cluster else 1)
    order = sorted(range(len(groups)), key=lambda g: _group_cost(plan, *groups[g][:2]))
    done: queue.Queue[tuple[int, Any]] = queue.Queue()

    def work(g: int) -> None:
        variant, width_mm, seeds = groups[g]
        try:
            ens: Any = ensemble(
                plan.scene,
                seeds=seeds,
                grid=plan.grid(variant, width_mm),
                out=group_directory(out, variant, width_mm),
                scheduler=address,
                threads_per_member=threads,
                resume=True,
                quick=plan.quick,
                progress=progress,
                plots=False,
                priority=order.index(g),
            )
            outcome: Any = [
                f"{r['id']}: {r['status']} {r.get('message', '')}".strip()
                for r in ens.rows
                if r["status"] != "finished"
            ]
        except BaseException as exc:  # handed to the main thread below
            outcome = exc
        done.put((g, outcome))

    failures: dict[tuple[str, float], list[str]] = {}
    try:
        # Daemon threads: on Ctrl-C the main thread leaves at once; finished members keep their
        # files and markers, and the next call resumes from there.
        for g in reversed(order):
            threading.Thread(target=work, args=(g,), daemon=True).start()
        for _ in groups:
            while True:
                try:
                    g, outcome = done.get(timeout=0.5)  # a timeout, so that Ctrl-C is seen
                    break
                except queue.Empty:
                    continue
            if isinstance(outcome, BaseException):
                raise outcome
            failures[groups[g][:2]] = outcome
    finally:
        if cluster is not None:
            cluster.close()
    return failures
