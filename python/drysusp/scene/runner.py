"""One scene's run: relaxation, then drying in chunks, with the results directory, restart
files and progress as it goes (:func:`run_scene`, behind :meth:`Scene.run`)."""

from __future__ import annotations

import json
import pathlib
import time
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from ..results import Curve, Events, Run, RunWriter, Snapshots

#: The scene's default options, defined once in the Rust core (``_core.scene_defaults``).
from .options import RELAX_BUDGET, _physics_options, unrelaxed_message
from .progress import _Checkpoints, _curve_columns, _Progress

if TYPE_CHECKING:  # pragma: no cover
    from .scene import Scene


def run_scene(
    scene: Scene,
    progress: bool = True,
    out: str | None = None,
    chunk_steps: int = 500,
    resume: bool = False,
) -> Run:
    """Relaxes, then dries until the end event; returns the :class:`Run`.

    With ``out`` the results directory is written as the run goes, with a restart file
    (``restart.bin``, see ``checkpoint_every_s``) that ``resume=True`` continues from: the
    resumed run's curve and final state equal those of a run never stopped, bit for bit
    (docs/restart.md). ``resume`` needs ``out`` holding a restart file of this scene (else
    ``FileNotFoundError`` or ``ValueError`` naming the file). Ctrl-C stops cleanly after the
    current chunk of steps: the partial run is returned (and saved) with
    ``metadata["status"] == "interrupted"``. A numerical failure raises
    ``drysusp.SimulationError`` after the partial record has been saved.
    """
    if resume and out is None:
        raise ValueError("resume: needs out, the results directory holding the restart file")
    core = scene._core_run()
    metadata = scene.metadata()
    rows: list[np.ndarray] = []
    snapshots = Snapshots()
    note: dict[str, Any] | None = None
    if resume:
        assert out is not None
        note = _restore(scene, core, pathlib.Path(out))
        metadata["resumed"] = int(note.get("resumed", 0)) + 1
    writer = RunWriter(out, metadata, resume=note) if out is not None else None
    if writer is not None and note is not None:
        kept = writer.kept_curve()
        if len(kept):
            rows.append(kept)
        for snapshot in writer.kept_snapshots():
            snapshots.append(snapshot)
    if writer is not None and scene.groups.output.movie_every is not None:
        writer.start_movie(scene.specimen.radii, scene.specimen.width, scene.specimen.height)
    checkpoints = (
        _Checkpoints(
            scene.groups.output.checkpoint_every_s, scene.groups.output.checkpoint_every_steps
        )
        if writer is not None and scene.groups.scheme != "implicit"
        else None
    )
    bar = _Progress(enabled=progress, p_max=scene.groups.drying.p_max)
    started = time.perf_counter()
    earlier_wall = float(note["wall_time_s"]) if note is not None else 0.0
    status = "running"
    relax_report: dict[str, Any] | None = note.get("relaxation") if note is not None else None

    def checkpoint(steps: int) -> None:
        assert writer is not None and checkpoints is not None
        began = time.perf_counter()
        _collect(core, rows, snapshots, writer)
        state: dict[str, Any] = dict(writer.counts())
        state.update(
            relaxation=relax_report,
            wall_time_s=earlier_wall + time.perf_counter() - started,
            options=_physics_options(scene.options),
            resumed=metadata.get("resumed", 0),
        )
        data = core.checkpoint(json.dumps(state))
        writer.write_restart(data)
        checkpoints.done(steps, time.perf_counter() - began, len(data))

    try:
        if core.stage == "relaxing":
            while relax_report is None:
                steps = core.stats["steps"]
                budget = checkpoints.budget(RELAX_BUDGET, steps) if checkpoints else None
                relax_report = core.relax(
                    *scene._relax_arguments(),
                    progress=lambda state: bar.relaxing(
                        state["steps"], state["max_steps"], time.perf_counter() - started, state
                    ),
                    budget=budget,
                )
                if (
                    relax_report is None
                    and checkpoints is not None
                    and checkpoints.due(core.stats["steps"])
                ):
                    checkpoint(core.stats["steps"])
            bar.note(
                f"relaxation: {relax_report['outcome']} after {relax_report['steps']} steps "
                f"(displacement {relax_report['displacement']:.2e} m, "
                f"force ratio {relax_report['force_ratio']:.2e})"
            )
            if relax_report["outcome"] != "converged":
                warnings.warn(unrelaxed_message(relax_report), stacklevel=2)
            core.start_drying()
        assert relax_report is not None
        relax_steps = int(relax_report["steps"])
        drying_started = time.perf_counter()
        finished = False
        while not finished:
            budget = (
                checkpoints.budget(chunk_steps, relax_steps + core.steps)
                if checkpoints
                else chunk_steps
            )
            finished = core.advance(budget)
            _collect(core, rows, snapshots, writer)
            bar.update(
                core.pressure,
                rows[-1][-1, 1] if rows else 0.0,
                core.steps,
                time.perf_counter() - drying_started,
            )
            if (
                not finished
                and checkpoints is not None
                and checkpoints.due(relax_steps + core.steps)
            ):
                checkpoint(relax_steps + core.steps)
        status = "finished"
    except KeyboardInterrupt:
        status = "interrupted"
    except Exception:
        status = "failed"
        raise
    finally:
        _collect(core, rows, snapshots, writer)
        bar.close()
        events = Events(**core.events())
        metadata.update(
            status=status,
            wall_time_s=earlier_wall + time.perf_counter() - started,
            relaxation=relax_report,
            stats=core.stats,
        )
        # Truss iterations and FIRE fallback steps of each converged pressure step of the
        # implicit scheme.
        extra = (
            {
                "implicit_iterations": core.implicit_iterations,
                "implicit_fire_steps": core.implicit_fire_steps,
            }
            if scene.groups.scheme == "implicit"
            else {}
        )
        metadata.update(extra)
        if checkpoints is not None:
            extra["checkpoints"] = checkpoints.report()
            metadata.update(extra)
        if writer is not None:
            writer.set_events(events)
            if status in ("finished", "failed"):
                writer.remove_restart()  # nothing left to resume
            writer.finish(
                status,
                wall_time_s=metadata["wall_time_s"],
                relaxation=relax_report,
                stats=core.stats,
                **extra,
            )
    curve_rows = np.concatenate(rows) if rows else np.zeros((0, len(_curve_columns())))
    curve = Curve.from_columns(
        {name: curve_rows[:, i] for i, (name, _) in enumerate(_curve_columns())}
    )
    return Run(curve, snapshots, events, metadata)


def _restore(scene: Scene, core: Any, out: pathlib.Path) -> dict[str, Any]:
    """Puts ``core`` into the state of ``out``'s restart file; returns the file's note."""
    from ..io import RESTART_FILE, ResultsError

    path = out / RESTART_FILE
    try:
        data = path.read_bytes()
    except FileNotFoundError as exc:
        raise FileNotFoundError(
            f"resume: no restart file {str(path)!r} (the run finished, or never wrote one)"
        ) from exc
    try:
        note = json.loads(core.restore(data))
    except ValueError as exc:
        raise ResultsError(f"{path}: cannot resume from it: {exc}") from exc
    saved = note.get("options", {})
    now = _physics_options(scene.options)
    saved, now = _flat(_physics_options(saved)), _flat(now)
    differ = sorted(k for k in set(saved) | set(now) if saved.get(k) != now.get(k))
    if differ:
        raise ResultsError(
            f"{path}: written by a run with other settings ({', '.join(differ)} differ)"
        )
    return note


def _flat(options: dict[str, Any]) -> dict[str, Any]:
    """``{"group.field": value}`` of grouped options (a key that is no group stays as it is)."""
    flat: dict[str, Any] = {}
    for table, group in options.items():
        if isinstance(group, dict):
            flat.update({f"{table}.{k}": v for k, v in group.items()})
        else:
            flat[table] = group
    return flat


def _collect(
    core: Any, rows: list[np.ndarray], snapshots: Snapshots, writer: RunWriter | None
) -> None:
    new_rows = core.take_rows()
    if len(new_rows):
        rows.append(new_rows)
        if writer is not None:
            writer.append_curve(new_rows)
    for snapshot in core.take_snapshots():
        snapshots.append(snapshot)
        if writer is not None:
            writer.add_snapshot(snapshot)
    frames = core.take_frames()
    if writer is not None:
        for frame in frames:
            writer.add_frame(frame)
        writer.set_events(Events(**core.events()))
