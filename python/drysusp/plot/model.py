"""The model's ingredients: the force law (Fig. 6) and a specimen in its mold."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import forces
from .._core import Material

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes


from .axes import _axes

# --- the model's ingredients -------------------------------------------------------------------


def force_law(
    material: Material,
    ax: Axes | None = None,
    *,
    radius: float = 10e-6,
    symlog: bool = True,
    points: int = 2000,
) -> Axes:
    """The 2D force-distance curve like the paper's Fig. 6.

    Force (nN, positive = attraction) against the surface gap (µm), for two equal particles of
    ``radius`` (m, so R = radius). Marks the parabola branch (Eq. 5, below the transition
    distance, overlap included), the equilibrium distance (zero force) and the interaction
    cutoff. With ``symlog`` (default) the force axis is symmetric-logarithmic, since the
    short-range repulsion is orders of magnitude above the attraction (the paper's figure is
    "not to scale" for the same reason). Returns the Axes.
    """
    if not isinstance(material, Material):
        raise TypeError(f"material: expected a drysusp.Material, got {type(material).__name__}")
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius: must be a finite value > 0 m, got {radius}")
    if points < 10:
        raise ValueError(f"points: must be at least 10, got {points}")
    ax = _axes(ax, (6.4, 4.2))

    a0 = material.equilibrium_distance
    transition = material.transition_distance
    cutoff = material.cutoff
    gaps = np.linspace(-0.25 * a0, 1.15 * cutoff, points)
    gaps = np.union1d(gaps, [transition, a0, np.nextafter(cutoff, 0.0), cutoff])
    force, _ = forces.interparticle(gaps, radius, radius, material)
    um, nN = 1e6, 1e9

    short = gaps <= transition
    ax.plot(
        gaps[short] * um,
        force[short] * nN,
        color="tab:red",
        lw=2,
        label="parabola, Eq. 5 (short range, overlap)",
    )
    ax.plot(
        gaps[~short] * um,
        force[~short] * nN,
        color="tab:blue",
        lw=2,
        label=f"Eq. 4 mapped to 2D ({material.mapping})",
    )
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.axvline(0.0, color="0.5", lw=0.8, ls=":")
    ax.plot([a0 * um], [0.0], "ko", ms=5)
    ax.axvline(a0 * um, color="k", ls="--", lw=1, label=f"equilibrium distance {a0 * um:.3g} µm")
    if transition != a0:
        ax.axvline(
            transition * um,
            color="tab:red",
            ls="--",
            lw=1,
            label=f"transition {transition * um:.3g} µm",
        )
    ax.axvline(cutoff * um, color="0.3", ls=":", lw=1, label=f"cutoff {cutoff * um:.3g} µm")
    if symlog:
        attraction = float(np.max(force))
        ax.set_yscale("symlog", linthresh=max(attraction, 1e-30) * nN)
    ax.set_xlabel("surface gap a (µm)")
    ax.set_ylabel("force (nN), > 0 attraction")
    ax.set_title(f"Inter-particle force, R = {radius * um:.3g} µm")
    ax.legend(fontsize="small", loc="lower right")
    return ax


# --- a specimen in its mold --------------------------------------------------------------------


def specimen(
    positions: np.ndarray,
    radii: np.ndarray,
    width: float,
    height: float,
    film: float = 0.0,
    ax: Axes | None = None,
    *,
    color: str = "0.35",
) -> Axes:
    """Draws particles at ``positions`` (N x 2, m) with ``radii`` (m) in a mold ``width`` x
    ``height`` (m): the faces solid, the rim (initial water level) blue and the lower edge of a
    bleeding film of thickness ``film`` (m) dashed. Returns the Axes (mm, equal aspect)."""
    from matplotlib.collections import EllipseCollection

    aspect = height / width
    ax = _axes(ax, (10.0, max(1.5, 10.0 * aspect + 0.8)))
    scale = 1e3  # m -> mm
    w, h = width * scale, height * scale
    diameters = 2.0 * np.asarray(radii, dtype=np.float64) * scale
    if len(diameters) > 0:
        ax.add_collection(
            EllipseCollection(
                diameters,
                diameters,
                np.zeros_like(diameters),
                units="xy",
                offsets=np.asarray(positions, dtype=np.float64) * scale,
                offset_transform=ax.transData,
                facecolors=color,
                edgecolors="none",
            )
        )
    ax.plot([0.0, 0.0, w, w], [h, 0.0, 0.0, h], color="black", linewidth=1.2)
    ax.plot([0.0, w], [h, h], color="tab:blue", linewidth=0.8, label="rim / initial water level")
    if film > 0.0:
        y = h - film * scale
        ax.plot([0.0, w], [y, y], color="tab:blue", linewidth=0.6, linestyle="--", label="film")
    margin = 0.02 * max(w, h)
    ax.set_xlim(-margin, w + margin)
    ax.set_ylim(-margin, h + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    return ax
