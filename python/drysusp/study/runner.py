"""Running the study: every case of a plan (the reference, one knob changed at a time, the other
seeds), here one after the other or as Dask tasks like an ensemble, into a :class:`StudyTable`."""

from __future__ import annotations

import dataclasses
import datetime
import math
import os
import platform
import sys
import time
from collections.abc import Sequence
from typing import Any

from .. import _core
from ..materials import Material
from ..options import Drying, Explicit, Implicit, Output, Relaxation
from ..scene import Scene
from ..specimen import Specimen
from .metrics import Outcome, compare
from .plan import KNOBS, StudyPlan, front_policy, quick_plan, scheme_options, standard_plan
from .table import StudyTable, _row


def _setting(plan: StudyPlan, knob: str | None, value: Any) -> dict[str, Any]:
    setting = dict(plan.reference)
    if knob is not None:
        if knob not in setting:
            raise ValueError(f"knobs: unknown knob {knob!r}; known: {', '.join(KNOBS)}")
        setting[knob] = value
    return setting


def _run_setting(plan: StudyPlan, setting: dict[str, Any], seed: int) -> Outcome:
    scene = plan.scene
    overrides: dict[str, Any] = {}
    if "force_evaluation" in setting:  # a plan without it takes the material's default
        overrides["force_evaluation"] = str(setting["force_evaluation"])
    if setting["cutoff"] is not None:
        overrides["cutoff"] = float(setting["cutoff"])
    material = Material.preset(scene.material, **overrides)
    started, cpu_started = time.perf_counter(), time.process_time()
    specimen = Specimen.generate(
        float(setting["width"]), scene.height, scene.psd, scene.content, scene.film, seed
    )
    drying = Scene.drying(
        specimen,
        material,
        solver=_solver(setting),
        drying=Drying(p_max=scene.p_max, rate=float(setting["rate"]), record_at=scene.record_at),
        front=front_policy(setting["front_update"]),
        relaxation=Relaxation(
            max_steps=int(setting["relax_max_steps"]),
            force_tolerance=float(
                setting.get("relax_force_tolerance", Relaxation().force_tolerance)
            ),
        ),
        output=Output(threads=setting["threads"]),
    )
    run = drying.run(progress=False)
    wall, cpu = time.perf_counter() - started, time.process_time() - cpu_started
    if run.metadata.get("status") == "interrupted":
        raise KeyboardInterrupt
    return Outcome.from_run(run, wall, cpu)


def _solver(setting: dict[str, Any]) -> Explicit | Implicit:
    """The setting's solver; ``beta`` and ``skin`` are the explicit engine's."""
    solver = scheme_options(setting.get("scheme", "explicit"))
    if isinstance(solver, Explicit):
        skin = None if setting["skin"] is None else float(setting["skin"])
        solver = solver.replace(beta=float(setting["beta"]), skin=skin)
    return solver


def _run_case(
    plan: StudyPlan, setting: dict[str, Any], seed: int, threads: int
) -> tuple[Outcome | None, str, float]:
    """One case on a Dask worker (see :mod:`drysusp.ensemble`): (outcome, "", wall) or (None, message, wall).

    A setting whose threads are None (all cores) runs on the ``threads`` the runner gives a task.
    """
    started = time.perf_counter()
    if setting["threads"] is None:
        setting = {**setting, "threads": int(threads)}
    try:
        return _run_setting(plan, setting, seed), "", time.perf_counter() - started
    except (_core.SimulationError, ValueError) as exc:
        return None, str(exc), time.perf_counter() - started


def accuracy(
    quick: bool = False,
    out: str | os.PathLike[str] | None = None,
    seeds: Sequence[int] | None = None,
    knobs: Sequence[str] | None = None,
    progress: bool = True,
    plan: StudyPlan | None = None,
    width: float | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> StudyTable:
    """Runs the accuracy-versus-cost study and returns its :class:`StudyTable`.

    Args:
        quick: the small quick scene (:func:`quick_plan`) instead of the paper's standard scene
            (:func:`standard_plan`, 2 mm x 0.2 mm: long).
        out: directory for ``accuracy.csv``, ``accuracy.md``, ``accuracy.json`` and the Pareto plot
            ``accuracy.png``; the files are rewritten after every run, so a stopped study keeps
            what it measured.
        seeds: seeds of the specimen (the first runs the knobs; all run the reference).
        knobs: names of the knobs to vary (default: all of the plan's, see :data:`KNOBS`).
        progress: one line per run on stderr.
        plan: a custom :class:`StudyPlan` (overrides ``quick``).
        width: a different specimen width, m (for a reduced-width standard study); the width
            knob then tries half of it.
        workers, scheduler: run the cases as Dask tasks, on a local cluster of ``workers``
            processes or on the existing cluster at ``scheduler``, like an ensemble
            (:mod:`drysusp.ensemble`). Cases that run side by side share the machine, so their
            wall times are those of a loaded machine. Default: one case after the other here.

    A run that fails numerically (``drysusp.SimulationError``) is kept as a row with status
    "failed" and the message. Ctrl-C stops after the current run with the table so far.
    """
    plan = plan if plan is not None else (quick_plan() if quick else standard_plan())
    if seeds is not None:
        chosen = tuple(int(s) for s in seeds)
        if not chosen or any(s < 0 for s in chosen):
            raise ValueError(f"seeds: expected one or more integers >= 0, got {list(seeds)!r}")
        plan = dataclasses.replace(plan, seeds=chosen)
    if width is not None:
        if (
            isinstance(width, bool)
            or not isinstance(width, (int, float))
            or not math.isfinite(width)
            or width <= 0
        ):
            raise ValueError(f"width: must be a finite number > 0 m, got {width!r}")
        plan = dataclasses.replace(
            plan,
            name=f"{plan.name} (width {width * 1e3:g} mm)",
            scene=dataclasses.replace(plan.scene, width=float(width)),
            reference={**plan.reference, "width": float(width)},
            knobs={**plan.knobs, "width": (float(width) / 2,)},
        )
    names = list(plan.knobs) if knobs is None else list(knobs)
    for name in names:
        if name not in plan.knobs:
            raise ValueError(
                f"knobs: unknown knob {name!r}; this plan varies: {', '.join(plan.knobs)}"
            )
    for value in plan.knobs.get("front_update", ()) + (plan.reference["front_update"],):
        front_policy(value)
    for value in plan.knobs.get("scheme", ()) + (plan.reference.get("scheme", "explicit"),):
        scheme_options(value)
    metadata: dict[str, Any] = {
        "drysusp_version": _core.__version__,
        "machine": f"{platform.machine()} {platform.processor() or platform.system()}, {os.cpu_count()} cores",
        "python": sys.version.split()[0],
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "command": "drysusp study accuracy"
        + (" --quick" if quick and plan.name.startswith("quick") else "")
        + (f" --width {width:g}" if width is not None else "")
        + (f" --seeds {' '.join(map(str, plan.seeds))}" if seeds is not None else "")
        + (f" --knobs {','.join(names)}" if knobs is not None else "")
        + (f" --out {out}" if out else "")
        + (f" --workers {workers}" if workers is not None else "")
        + (f" --scheduler {scheduler}" if scheduler else ""),
        "units": {"wall_time_s": "s", "water_loss": "kg/m^2", "pressure": "Pa"},
    }
    table = StudyTable(plan, [], metadata)
    started = time.perf_counter()
    jobs: list[tuple[str, Any, int]] = [("reference", "reference", plan.seeds[0])]
    jobs += [(name, value, plan.seeds[0]) for name in names for value in plan.knobs[name]]
    jobs += [("seed", seed, seed) for seed in plan.seeds[1:]]
    reference: Outcome | None = None
    seed_reference: Outcome | None = None
    cluster = None
    futures: list[Any] = []
    if workers is not None or scheduler is not None:
        from .. import ensemble

        cluster = ensemble.Cluster(workers, scheduler, len(jobs), None)
        metadata["where"] = cluster.where
        futures = [
            cluster.client.submit(
                _run_case,
                plan,
                _setting(plan, None if knob in ("reference", "seed") else knob, value),
                seed,
                cluster.threads,
                pure=False,
            )
            for knob, value, seed in jobs
        ]
    try:
        for index, (knob, value, seed) in enumerate(jobs):
            setting = _setting(plan, None if knob in ("reference", "seed") else knob, value)
            t0 = time.perf_counter()
            try:
                if cluster is None:
                    outcome = _run_setting(plan, setting, seed)
                else:
                    result, message, wall = futures[index].result()
                    if result is None:
                        raise _core.SimulationError(message)
                    outcome = result
            except (_core.SimulationError, ValueError) as exc:
                if knob == "reference":
                    raise
                wall = time.perf_counter() - t0 if cluster is None else wall
                table.rows.append(_row(knob, value, seed, None, None, "failed", str(exc), wall))
            else:
                if knob == "reference":
                    reference = seed_reference = outcome
                base = seed_reference if knob == "seed" else reference
                assert base is not None
                table.rows.append(
                    _row(
                        knob, value, seed, outcome, compare(base, outcome, plan.loss_pressure), "ok"
                    )
                )
            if progress:
                r = table.rows[-1]
                print(
                    f"[{index + 1}/{len(jobs)}] {knob}={r['value']} seed {seed}: {r['status']}, "
                    f"{r['wall_time_s']:.1f} s, max dW {r['max_water_loss_difference']:.3g} kg/m^2",
                    file=sys.stderr,
                    flush=True,
                )
            metadata["total_wall_time_s"] = time.perf_counter() - started
            if out is not None:
                table.write(out)
    except KeyboardInterrupt:
        metadata["status"] = "interrupted"
    else:
        metadata["status"] = "finished"
    finally:
        if cluster is not None:
            cluster.close()
    metadata["total_wall_time_s"] = time.perf_counter() - started
    if out is not None and table.rows:
        table.write(out)
    return table
