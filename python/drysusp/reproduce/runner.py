"""Running targets: the cases of every target on one Dask cluster, stored runs resumed by
digest, data.csv, figure.png and verdict.json per target; the `vary` of a sensitivity study."""

from __future__ import annotations

import csv
import json
import os
import pathlib
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

from .. import io, observables, scenefile
from .common import Case, Check, ReproduceError, Runs, Settings, _quicken
from .report import write_report
from .targets import TARGETS

# --- running ------------------------------------------------------------------------------------


def _cost_estimate(config: Mapping[str, Any]) -> float:
    """A member's rough cost, only to order the cases (longest first): the specimen's area times
    the ramp's pseudo-time, a hundred times more for the implicit scheme (docs/implicit.md: one
    implicit run costs 50-100 explicit ones)."""
    specimen, drying = config["specimen"], config["drying"]
    ramp = drying["p_max_Pa"] / drying["rate_Pa_per_s"]
    scheme = 100.0 if config["solver"]["scheme"] == "implicit" else 1.0
    return specimen["width_m"] * specimen["height_m"] * ramp * scheme


def _runs_directory(case: Case, out: pathlib.Path) -> pathlib.Path:
    """Where a case runs: ``out/runs/<label>-<digest>``, or the directory of the same scene and
    seeds under another label where there is one (two targets that plan one scene under two
    names, like Table 1's H = 0.2 mm and Fig. 8's explicit alpha = 1e5, run it once)."""
    existing = sorted(d for d in (out / "runs").glob(f"*-{case.digest}") if d.is_dir())
    return existing[0] if existing else out / "runs" / case.key


def _run_case(
    case: Case, directory: pathlib.Path, scheduler: str, progress: bool, priority: int = 0
) -> tuple[list[Any], list[str]]:
    """One case's finished members' runs, in seed order, and the other members' messages."""
    from .. import results
    from ..ensemble import ensemble

    ens = ensemble(
        case.config,
        seeds=case.seeds,
        out=directory,
        scheduler=scheduler,
        resume=True,
        progress=progress,
        plots=False,
        priority=priority,
    )
    members, failed = [], []
    for row in ens.rows:
        path = directory / "members" / row["id"]
        if row["status"] == "finished" and (path / "metadata.json").exists():
            members.append(results.load(path))
        else:
            failed.append(f"{row['id']}: {row['status']} {row.get('message', '')}".strip())
    return members, failed


def _run_plans(
    plans: dict[str, list[Case]], out: pathlib.Path, scheduler: str, progress: bool
) -> Iterator[tuple[str, Runs, dict[str, list[str]], dict[str, pathlib.Path]]]:
    """Runs the cases of every target together; yields ``(target, runs, failures,
    directories)`` (each by case label) as soon as a target's cases have all finished.

    Each distinct scene and seeds (targets that share one run it once, under whichever label
    comes first) has a driver thread, and every member goes to the one cluster. The costliest
    cases' members have the highest priority (:func:`_cost_estimate`), so the long ones do not
    start last and leave workers idle at the end; a target of many one-seed cases, like the
    height study, keeps every worker busy."""
    import queue
    import threading

    unique: dict[str, Case] = {}
    for cases in plans.values():
        for case in cases:
            unique.setdefault(case.digest, case)
    directory = {d: _runs_directory(case, out) for d, case in unique.items()}
    order = sorted(unique, key=lambda d: _cost_estimate(unique[d].config))
    priority = {d: rank for rank, d in enumerate(order)}
    done: queue.Queue[tuple[str, Any]] = queue.Queue()

    def work(d: str) -> None:
        try:
            outcome: Any = _run_case(unique[d], directory[d], scheduler, progress, priority[d])
        except BaseException as exc:  # handed to the main thread below
            outcome = exc
        done.put((d, outcome))

    # Daemon threads: on Ctrl-C the main thread leaves at once; the members that finished have
    # their files and markers already, and a repeated call resumes from there.
    for d in reversed(order):
        threading.Thread(target=work, args=(d,), daemon=True).start()
    outcomes: dict[str, tuple[list[Any], list[str]]] = {}
    waiting = dict(plans)
    while waiting:
        for name in [n for n, cases in waiting.items() if all(c.digest in outcomes for c in cases)]:
            cases = waiting.pop(name)
            yield (
                name,
                {c.label: outcomes[c.digest][0] for c in cases},
                {c.label: outcomes[c.digest][1] for c in cases},
                {c.label: directory[c.digest] for c in cases},
            )
        if not waiting:
            break
        try:
            d, outcome = done.get(timeout=0.5)  # a timeout, so that Ctrl-C is seen
        except queue.Empty:
            continue
        if isinstance(outcome, BaseException):
            raise outcome
        outcomes[d] = outcome


def _write_data(path: pathlib.Path, runs: dict[str, list[Any]]) -> None:
    rows = []
    for label, members in runs.items():
        for run in members:
            row = {"case": label, "seed": (run.metadata.get("specimen") or {}).get("seed")}
            row.update(observables.summary(run))
            rows.append(row)
    units = {
        "water_loss_at_40kPa": "kg/m^2",
        "water_loss_without_film_at_40kPa": "kg/m^2",
        "d_max": "m",
    }
    names = list(rows[0]) if rows else ["case", "seed"]
    header = [
        f"{n} [{units.get(n, 'Pa' if n.endswith('pressure') else '')}]".replace(" []", "")
        for n in names
    ]
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([r[n] for n in names])


#: Figure size (inches) of the targets whose panels are arrangements; the others are (8, 6).
FIGURE_SIZES = {"fig4": (8.0, 12.0), "fig12": (10.0, 6.5), "fig13": (8.0, 12.0)}


def _verdict(
    name: str,
    cases: list[Case],
    runs: Runs,
    failures: dict[str, list[str]],
    directories: dict[str, pathlib.Path],
    settings: Settings,
    root: pathlib.Path,
    wall: float,
) -> dict[str, Any]:
    """A target's checks, data, figure and verdict from its finished runs; returns the verdict."""
    import matplotlib

    target = TARGETS[name]
    where = root / name
    where.mkdir(parents=True, exist_ok=True)
    required = {c.label for c in cases if c.required}
    missing = [label for label, members in runs.items() if not members and label in required]
    checks = (
        target.checks(runs, settings)
        if not missing
        else [Check("runs", "1", None, {}, "", False, f"no finished member in {missing}")]
    )
    _write_data(where / "data.csv", runs)
    figure = None
    if not missing:
        import matplotlib.figure

        fig = matplotlib.figure.Figure(figsize=FIGURE_SIZES.get(name, (8.0, 6.0)))
        target.draw(runs, checks, fig)
        fig.suptitle(target.caption, fontsize=8)
        fig.tight_layout()
        figure = where / "figure.png"
        fig.savefig(figure, dpi=110)
    checked = [c.passed for c in checks if c.passed is not None]
    verdict = {
        "kind": "drysusp-reproduction",
        "format_version": 1,
        "target": name,
        "caption": target.caption,
        "quick": settings.quick,
        "vary": settings.vary,
        "cases": [
            {
                "label": c.label,
                "seeds": c.seeds,
                "runs": directories[c.label].relative_to(root).as_posix(),
                "finished": len(runs[c.label]),
                "not_finished": failures[c.label],
            }
            for c in cases
        ],
        "checks": [c.to_json() for c in checks],
        "pass": bool(checked) and all(checked),
        "figure": figure.name if figure else None,
        # From the start of the call: in ``all`` the targets' cases run side by side.
        "wall_time_s": wall,
        "matplotlib": matplotlib.__version__,
    }
    # Plain JSON types (numpy scalars become floats and bools) for the caller and the file alike.
    verdict = json.loads(json.dumps(verdict, default=io.json_default))
    io.write_json(where / "verdict.json", verdict)
    return verdict


def parse_vary(vary: Mapping[str, Any] | Sequence[str] | None) -> dict[str, Any]:
    """Scene-file values that every case of a reproduction takes instead of its own, from
    ``{"material.friction": 0.3}`` or CLI items ``["material.friction=0.3", ...]`` (one value
    per key, typed by the scene schema as a grid axis is)."""
    from ..ensemble import EnsembleError, parse_grid

    if not vary:
        return {}
    if isinstance(vary, str):
        vary = [vary]
    try:
        if isinstance(vary, Mapping):
            grid = parse_grid({k: [v] for k, v in vary.items()})
        else:
            grid = parse_grid(list(vary))
    except EnsembleError as exc:
        raise ReproduceError(f"vary: {str(exc).removeprefix('grid ')}") from None
    for key, values in grid.items():
        if len(values) != 1:
            raise ReproduceError(f"vary {key}: one value per key, got {values!r}")
    return {key: values[0] for key, values in grid.items()}


def _apply_vary(config: dict[str, Any], vary: Mapping[str, Any]) -> None:
    for key, value in vary.items():
        table, _, name = key.partition(".")
        config.setdefault(table, {})[name] = value
    scenefile.validate(config)


def _run_targets(
    names: list[str],
    out: str | os.PathLike[str],
    seeds: int | None,
    quick: bool,
    scheduler: str,
    progress: bool,
    vary: Mapping[str, Any] | None = None,
) -> dict[str, dict[str, Any]]:
    settings = Settings(quick=quick, seeds=seeds, vary=dict(vary or {}))
    root = pathlib.Path(out)
    started = time.perf_counter()
    plans = {}
    for name in names:
        plans[name] = TARGETS[name].plan(settings)
        for case in plans[name]:
            if quick:
                _quicken(case.config)
            if settings.vary:
                try:
                    _apply_vary(case.config, settings.vary)
                except scenefile.SceneError as exc:
                    raise ReproduceError(f"vary: {exc}") from None
    verdicts = {}
    for name, runs, failures, directories in _run_plans(plans, root, scheduler, progress):
        wall = time.perf_counter() - started
        verdicts[name] = _verdict(
            name, plans[name], runs, failures, directories, settings, root, wall
        )
        write_report(root)
        if progress:
            v = verdicts[name]
            print(
                f"reproduce {name}: {'pass' if v['pass'] else 'FAIL'} ({wall:.0f} s into the call)",
                file=sys.stderr,
            )
    return {name: verdicts[name] for name in names}


def run_target(
    name: str,
    out: str | os.PathLike[str],
    *,
    seeds: int | None = None,
    quick: bool = False,
    scheduler: str,
    progress: bool = True,
    vary: Mapping[str, Any] | Sequence[str] | None = None,
) -> dict[str, Any]:
    """Runs one target on the cluster at ``scheduler`` and writes its files; returns the verdict."""
    if name not in TARGETS:
        raise ReproduceError(f"target: expected one of {', '.join(TARGETS)} or all, got {name!r}")
    return _run_targets([name], out, seeds, quick, scheduler, progress, parse_vary(vary))[name]


def run(
    target: str,
    out: str | os.PathLike[str],
    *,
    seeds: int | None = None,
    quick: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    vary: Mapping[str, Any] | Sequence[str] | None = None,
) -> dict[str, dict[str, Any]]:
    """Runs ``target`` (a name of :data:`TARGETS`, or ``"all"``) into ``out``; returns the
    verdicts by target. ``seeds``: members per case (default: the paper's count, 1-2 with
    ``quick``); ``workers``: processes of the local cluster (default one per core);
    ``scheduler``: an existing Dask cluster instead; ``vary``: scene-file values every case
    takes instead of the paper's, e.g. ``{"material.friction": 0.3}`` (a sensitivity study: its
    verdicts say how the paper's reading fares under the change, docs/reproduction.md)."""
    vary = parse_vary(vary)
    names = list(TARGETS) if target == "all" else [target]
    for n in names:
        if n not in TARGETS:
            raise ReproduceError(f"target: expected one of {', '.join(TARGETS)} or all, got {n!r}")
    if seeds is not None and (isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1):
        raise ReproduceError(f"seeds: must be an integer >= 1, got {seeds!r}")
    if workers is not None and scheduler is not None:
        raise ReproduceError("workers: give either workers or scheduler, not both")
    cluster = None
    if scheduler is None:
        from ..ensemble import Cluster, available_cores

        # The ensemble runner's local cluster, started once: every case's ensemble joins it.
        cluster = Cluster(workers, None, available_cores(), None)
        scheduler = cluster.cluster.scheduler_address
    try:
        return _run_targets(names, out, seeds, quick, scheduler, progress, vary)
    finally:
        if cluster is not None:
            cluster.close()
