"""Arrangements with water and front (Fig. 4 style): one panel, a snapshot, panels by pressure."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


from .axes import MM, _axes, _figure

# --- arrangements with water and front (Fig. 4 style) ------------------------------------------


def draw_arrangement(
    ax: Axes | None,
    width: float,
    height: float,
    positions: np.ndarray,
    radii: np.ndarray,
    air_loops: Sequence[np.ndarray] = (),
    menisci: np.ndarray | None = None,
    dry_arcs: np.ndarray | None = None,
    dry_arc_particles: np.ndarray | None = None,
    title: str | None = None,
) -> Axes:
    """Particles dark, water grey, air white, menisci blue and dry arcs orange (SI inputs, mm axes).

    The drawing under ``Front.plot``, :func:`arrangement` and the movie frames; ``ax`` comes
    first here (``None``: a new figure). ``air_loops`` are closed (K, 2) polylines in m;
    ``menisci`` is (M, 5): centre x, y, radius (m), start and end angle (rad); ``dry_arcs``
    (K, 2) start and end angle with ``dry_arc_particles`` (K,) the particle of each. Returns
    the Axes.
    """
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.patches import PathPatch, Rectangle
    from matplotlib.path import Path

    ax = _axes(ax, (8.0, 8.0 * height / width + 0.6))
    w, h = width * MM, height * MM
    mold = Rectangle((0.0, 0.0), w, h, facecolor="0.78", edgecolor="none", zorder=0)
    ax.add_patch(mold)
    loops = [np.asarray(p) * MM for p in air_loops if len(p) >= 3]
    if loops:
        vertices = np.concatenate([np.vstack([p, p[:1]]) for p in loops])
        codes = np.concatenate(
            [[Path.MOVETO] + [Path.LINETO] * (len(p) - 1) + [Path.CLOSEPOLY] for p in loops]
        )
        air = PathPatch(Path(vertices, codes), facecolor="white", edgecolor="none", zorder=1)
        ax.add_patch(air)
        # As a path, not the Rectangle shortcut: that replaces the axes' clip box, and a zoomed
        # panel's air then covers its neighbours.
        air.set_clip_path(mold.get_path(), mold.get_transform())
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 2) * MM
    radii = np.asarray(radii, dtype=np.float64).ravel() * MM
    # One collection for all particles and one per arc kind: thousands of separate patches
    # made the figures of a standard run take longer to draw than parts of the run itself.
    ax.add_collection(
        EllipseCollection(
            2 * radii,
            2 * radii,
            np.zeros_like(radii),
            units="xy",
            offsets=positions,
            offset_transform=ax.transData,
            facecolor="0.15",
            edgecolor="none",
            zorder=2,
        )
    )
    if menisci is not None and len(menisci):
        m = np.asarray(menisci, dtype=np.float64).reshape(-1, 5)
        ax.add_collection(
            LineCollection(
                _arc_polylines(m[:, :2] * MM, m[:, 2] * MM, m[:, 3], m[:, 4]),
                colors="tab:blue",
                lw=0.8,
                zorder=3,
            )
        )
    if dry_arcs is not None and dry_arc_particles is not None and len(dry_arcs):
        arcs = np.asarray(dry_arcs, dtype=np.float64).reshape(-1, 2)
        owner = np.asarray(dry_arc_particles).astype(np.intp).ravel()
        ax.add_collection(
            LineCollection(
                _arc_polylines(positions[owner], radii[owner], arcs[:, 0], arcs[:, 1]),
                colors="tab:orange",
                lw=0.8,
                zorder=3,
            )
        )
    ax.plot([0, 0, w, w], [h, 0, 0, h], color="k", lw=1.0, zorder=4)
    ax.set_xlim(-0.02 * w, 1.02 * w)
    ax.set_ylim(-0.02 * h, 1.15 * h)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    if title:
        ax.set_title(title, fontsize="small")
    return ax


def _arc_polylines(
    centres: np.ndarray, radii: np.ndarray, start: np.ndarray, end: np.ndarray, points: int = 33
) -> np.ndarray:
    """(M, points, 2) polylines of counter-clockwise arcs from ``start`` to ``end`` (rad); equal
    angles mean the full circle, as for matplotlib's ``Arc``."""
    span = np.mod(end - start, 2 * np.pi)
    span = np.where(span == 0.0, 2 * np.pi, span)
    theta = start[:, None] + span[:, None] * np.linspace(0.0, 1.0, points)[None, :]
    return np.stack(
        [
            centres[:, :1] + radii[:, None] * np.cos(theta),
            centres[:, 1:2] + radii[:, None] * np.sin(theta),
        ],
        axis=-1,
    )


def _snapshot_loops(snapshot: dict[str, Any]) -> list[np.ndarray]:
    return [np.asarray(snapshot[k]) for k in sorted(snapshot) if k.startswith("front_line_")]


def arrangement(
    snapshot: dict[str, Any], metadata: dict[str, Any] | None = None, ax: Axes | None = None
) -> Axes:
    """One Fig. 4-style panel from a run snapshot (a dict of ``Run.snapshots``); returns the Axes.

    ``metadata`` (the run's) is accepted for symmetry with :func:`arrangement_panels` and not
    used.
    """
    width, height = float(snapshot["width"]), float(snapshot["height"])
    ax = _axes(ax, (8.0, 8.0 * height / width + 0.8))
    p = float(snapshot["pressure"])
    return draw_arrangement(
        ax,
        width,
        height,
        snapshot["positions"],
        snapshot["radii"],
        _snapshot_loops(snapshot),
        snapshot.get("menisci"),
        snapshot.get("dry_arcs"),
        snapshot.get("dry_arc_particles"),
        title=f"p = {p / 1e3:.3g} kPa",
    )


def arrangement_panels(
    snapshots: Sequence[dict[str, Any]],
    metadata: dict[str, Any] | None = None,
    fig: Figure | None = None,
) -> Figure:
    """A column of Fig. 4-style panels, one per snapshot (figure-level: returns the Figure)."""
    if not snapshots:
        raise ValueError("snapshots: nothing to draw")
    width, height = float(snapshots[0]["width"]), float(snapshots[0]["height"])
    panel_height = 8.0 * height / width + 0.6
    fig = _figure(fig, (8.0, panel_height * len(snapshots)))
    axes = fig.subplots(len(snapshots), 1, squeeze=False)
    for ax, snapshot in zip(axes[:, 0], snapshots):
        arrangement(snapshot, metadata, ax=ax)
    for ax in axes[:-1, 0]:
        ax.set_xlabel("")
    fig.tight_layout()
    return fig
