"""Drawing of particle arrangements with water and front, styled after the paper's Fig. 4.

Shared by ``Front.plot`` and the run plots; matplotlib is imported only when drawing.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

MM = 1e3  # axes are in mm


def draw_arrangement(
    ax: Any,
    width: float,
    height: float,
    positions: np.ndarray,
    radii: np.ndarray,
    air_loops: Sequence[np.ndarray] = (),
    menisci: np.ndarray | None = None,
    dry_arcs: np.ndarray | None = None,
    dry_arc_particles: np.ndarray | None = None,
    title: str | None = None,
) -> Any:
    """Particles dark, water grey, air white, menisci blue and dry arcs orange (SI inputs, mm axes).

    ``menisci`` is (M, 5): centre x, y, radius (m), start and end angle (rad); ``dry_arcs`` (K, 2)
    start and end angle with ``dry_arc_particles`` (K,) the particle of each.
    """
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Arc, Circle, PathPatch, Rectangle
    from matplotlib.path import Path

    w, h = width * MM, height * MM
    mold = Rectangle((0.0, 0.0), w, h, facecolor="0.78", edgecolor="none", zorder=0)
    ax.add_patch(mold)
    loops = [np.asarray(p) * MM for p in air_loops if len(p) >= 3]
    if loops:
        vertices = np.concatenate([np.vstack([p, p[:1]]) for p in loops])
        codes = np.concatenate([[Path.MOVETO] + [Path.LINETO] * (len(p) - 1) + [Path.CLOSEPOLY] for p in loops])
        air = PathPatch(Path(vertices, codes), facecolor="white", edgecolor="none", zorder=1)
        ax.add_patch(air)
        air.set_clip_path(mold)
    positions = np.asarray(positions) * MM
    radii = np.asarray(radii) * MM
    discs = [Circle((float(c[0]), float(c[1])), float(r)) for c, r in zip(positions, radii)]
    ax.add_collection(PatchCollection(discs, facecolor="0.15", edgecolor="none", zorder=2))
    if menisci is not None:
        for m in np.asarray(menisci):
            ax.add_patch(Arc((m[0] * MM, m[1] * MM), 2 * m[2] * MM, 2 * m[2] * MM,
                             theta1=float(np.degrees(m[3])), theta2=float(np.degrees(m[4])),
                             color="tab:blue", lw=0.8, zorder=3))
    if dry_arcs is not None and dry_arc_particles is not None:
        for (a0, a1), i in zip(np.asarray(dry_arcs), np.asarray(dry_arc_particles)):
            c, r = positions[int(i)], float(radii[int(i)])
            ax.add_patch(Arc((float(c[0]), float(c[1])), 2 * r, 2 * r, theta1=float(np.degrees(a0)),
                             theta2=float(np.degrees(a1)), color="tab:orange", lw=0.8, zorder=3))
    ax.plot([0, 0, w, w], [h, 0, 0, h], color="k", lw=1.0, zorder=4)
    ax.set_xlim(-0.02 * w, 1.02 * w)
    ax.set_ylim(-0.02 * h, 1.15 * h)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    if title:
        ax.set_title(title, fontsize="small")
    return ax


def _snapshot_loops(snapshot: dict[str, Any]) -> list[np.ndarray]:
    return [np.asarray(snapshot[k]) for k in sorted(snapshot) if k.startswith("front_line_")]


def arrangement(snapshot: dict[str, Any], metadata: dict[str, Any], ax: Any = None) -> Any:
    """One Fig. 4-style panel from a run snapshot."""
    import matplotlib.pyplot as plt

    width, height = float(snapshot["width"]), float(snapshot["height"])
    if ax is None:
        _, ax = plt.subplots(figsize=(8.0, 8.0 * height / width + 0.8))
    p = float(snapshot["pressure"])
    return draw_arrangement(
        ax, width, height, snapshot["positions"], snapshot["radii"], _snapshot_loops(snapshot),
        snapshot.get("menisci"), snapshot.get("dry_arcs"), snapshot.get("dry_arc_particles"),
        title=f"p = {p / 1e3:.3g} kPa",
    )


def arrangement_panels(snapshots: Sequence[dict[str, Any]], metadata: dict[str, Any]) -> Any:
    """A column of Fig. 4-style panels, one per snapshot; returns the Figure."""
    import matplotlib.pyplot as plt

    if not snapshots:
        raise ValueError("snapshots: nothing to draw")
    width, height = float(snapshots[0]["width"]), float(snapshots[0]["height"])
    panel_height = 8.0 * height / width + 0.6
    fig, axes = plt.subplots(len(snapshots), 1, figsize=(8.0, panel_height * len(snapshots)), squeeze=False)
    for ax, snapshot in zip(axes[:, 0], snapshots):
        arrangement(snapshot, metadata, ax=ax)
    for ax in axes[:-1, 0]:
        ax.set_xlabel("")
    fig.tight_layout()
    return fig
