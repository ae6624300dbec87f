"""Movies of a run: the arrangement and the water front over the drying, one frame every so many
Pa (``movie_every_pa``), as a GIF (matplotlib's Pillow writer) or an MP4 (ffmpeg)."""

from __future__ import annotations

import pathlib
from typing import Any

from . import plot
from .results import load_movie


def write(
    directory: str | pathlib.Path,
    out: str | pathlib.Path | None = None,
    fmt: str = "gif",
    fps: int = 10,
    dpi: int = 80,
) -> pathlib.Path:
    """Writes ``movie.gif`` (or ``movie.mp4``) of the run in ``directory`` to ``out`` (default:
    the run's directory); one movie frame per recorded frame. Returns the file's path."""
    import matplotlib.pyplot as plt
    from matplotlib import animation

    if fmt not in ("gif", "mp4"):
        raise ValueError(f"fmt: must be 'gif' or 'mp4', got {fmt!r}")
    if isinstance(fps, bool) or not isinstance(fps, int) or fps < 1:
        raise ValueError(f"fps: must be an integer >= 1 frames per second, got {fps!r}")
    particles, frames = load_movie(directory)
    width, height = float(particles["width"]), float(particles["height"])
    radii = particles["radii"]
    target = pathlib.Path(out or directory)
    target.mkdir(parents=True, exist_ok=True)
    path = target / f"movie.{fmt}"
    if fmt == "mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise RuntimeError("fmt: mp4 needs ffmpeg on the PATH; write a gif instead")
        writer: Any = animation.FFMpegWriter(fps=fps)
    else:
        writer = animation.PillowWriter(fps=fps)
    fig, ax = plt.subplots(figsize=(6.0, 6.0 * height / width * 1.15 + 0.8))
    try:
        with writer.saving(fig, str(path), dpi=dpi):
            for frame in frames:
                ax.clear()
                plot.draw_arrangement(
                    ax,
                    width,
                    height,
                    frame["positions"],
                    radii,
                    frame["front_loops"],
                    title=f"p = {float(frame['pressure']) / 1e3:.1f} kPa, water loss "
                    f"{float(frame['water_loss']):.4f} kg/m$^2$",
                )
                writer.grab_frame()
    finally:
        plt.close(fig)
    return path
