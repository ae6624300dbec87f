"""Resuming a stopped run from its results directory (docs/restart.md)."""

from __future__ import annotations

import json
import pathlib
from typing import Any

from .. import scenefile
from ..results import Run

#: The scene's default options, defined once in the Rust core (``_core.scene_defaults``).
from .scene import Scene


def resume_config(directory: str | pathlib.Path) -> dict[str, Any]:
    """The scene table of the run in ``directory`` (its ``metadata.json``), for resuming it."""
    from .. import io

    path = pathlib.Path(directory) / "metadata.json"
    try:
        metadata = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise FileNotFoundError(
            f"resume: {str(path)!r} not found: {str(directory)!r} is not a results directory"
        ) from exc
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise io.ResultsError(f"{path}: corrupt: {exc}") from exc
    config = metadata.get("scene_file") if isinstance(metadata, dict) else None
    if not isinstance(config, dict):
        raise io.ResultsError(
            f"{path}: the run was not built from a scene file; resume it with "
            "Scene.run(out=..., resume=True) and the same scene"
        )
    return scenefile.validate(config)


def resume(
    directory: str | pathlib.Path,
    progress: bool = True,
    checkpoint_every_s: float | None = None,
    checkpoint_every_steps: int | None = None,
    movie_every_pa: float | None = None,
) -> Run:
    """Continues the stopped run in ``directory`` from its restart file; returns the whole
    :class:`Run`, equal bit for bit to one never stopped (docs/restart.md).

    The scene is the one the run's ``metadata.json`` stores (a run built from a scene file or
    table; for another, use ``Scene.run(out=directory, resume=True)`` with the same scene). The
    output settings may be changed (None: those of the stopped run).
    """
    config = resume_config(directory)
    output = config.setdefault("output", {})
    for key, value in (
        ("checkpoint_every_s", checkpoint_every_s),
        ("checkpoint_every_steps", checkpoint_every_steps),
        ("movie_every_Pa", movie_every_pa),
    ):
        if value is not None:
            output[key] = value
    scene = Scene.from_config(scenefile.validate(config))
    return scene.run(progress=progress, out=str(directory), resume=True)
