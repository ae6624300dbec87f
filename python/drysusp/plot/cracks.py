"""Cracks: the opening profile, the skeleton stress and the zoomed panels around a gap."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..results import Run

from .arrangement import arrangement
from .axes import MM, _axes, _figure

# --- cracks: the opening profile, the skeleton stress, zoomed panels ---------------------------

UM = 1e6  # openings are drawn in um


def _with_key(snapshots: Sequence[dict[str, Any]], key: str) -> list[dict[str, Any]]:
    """The snapshots that hold ``key`` (files written before the crack observables lack it)."""
    return [s for s in snapshots if key in s]


def crack_opening(
    snapshots: Sequence[dict[str, Any]], ax: Axes | None = None, pressures: Sequence[float] = ()
) -> Axes:
    """The opening of the surface band along the mold, delta(x) (um), at each snapshot (or the
    ones nearest ``pressures``, Pa), with its gaps marked (filled: deep) and the last profile's gap
    threshold dashed; returns the Axes. docs/drying.md, "Cracks"."""
    import matplotlib.pyplot as plt

    snaps = _with_key(snapshots, "opening")
    if pressures:
        snaps = [min(snaps, key=lambda s: abs(float(s["pressure"]) - p)) for p in pressures]
    ax = _axes(ax, (8.0, 3.2))
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(snaps), 1)))
    for snap, colour in zip(snaps, colours):
        x = np.asarray(snap["opening_cuts"]) * MM
        label = f"{float(snap['pressure']) / 1e3:.3g} kPa"
        ax.plot(x, np.asarray(snap["opening"]) * UM, color=colour, lw=0.9, label=label)
        gx, go = np.asarray(snap["gap_x"]) * MM, np.asarray(snap["gap_opening"]) * UM
        deep = np.asarray(snap["gap_deep"], dtype=bool)
        ax.plot(gx[deep], go[deep], "v", color=colour, ms=7)
        ax.plot(gx[~deep], go[~deep], "v", color=colour, ms=7, mfc="none")
    if snaps:
        ax.axhline(float(snaps[-1]["opening_threshold"]) * UM, color="0.4", ls="--", lw=0.8)
        ax.legend(frameon=False, fontsize=6, ncol=min(len(snaps), 5))
    else:
        ax.text(0.5, 0.5, "no crack-opening profile recorded", ha="center", transform=ax.transAxes)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("crack opening (um)")
    return ax


def stress(
    snapshots: Sequence[dict[str, Any]], ax: Axes | None = None, pressures: Sequence[float] = ()
) -> Axes:
    """K0 = sigma_xx / sigma_yy of the skeleton by depth (layer middles, mm) at each snapshot with a
    pressure (or the ones nearest ``pressures``, Pa); returns the Axes. The top point is the top
    band's, the curve column ``stress_ratio``."""
    import matplotlib.pyplot as plt

    snaps = [s for s in _with_key(snapshots, "stress_layers") if float(s["pressure"]) > 0]
    if pressures:
        snaps = [min(snaps, key=lambda s: abs(float(s["pressure"]) - p)) for p in pressures]
    ax = _axes(ax, (3.6, 4.0))
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(snaps), 1)))
    for snap, colour in zip(snaps, colours):
        layers = np.asarray(snap["stress_layers"], dtype=np.float64).reshape(-1, 5)
        with np.errstate(divide="ignore", invalid="ignore"):
            k0 = np.where(layers[:, 3] != 0, layers[:, 2] / layers[:, 3], np.nan)
        middle = 0.5 * (layers[:, 0] + layers[:, 1]) * MM
        ax.plot(
            k0,
            middle,
            "o-",
            color=colour,
            ms=3,
            lw=0.9,
            label=f"{float(snap['pressure']) / 1e3:.3g} kPa",
        )
    ax.axvline(1.0, color="0.5", lw=0.6, ls=":")
    ax.set_xlabel("K0 = sigma_xx / sigma_yy")
    ax.set_ylabel("height (mm)")
    if snaps:
        ax.legend(frameon=False, fontsize=6)
    return ax


def arrangement_zoom(
    snapshot: dict[str, Any],
    x: float,
    half_width: float | None = None,
    ax: Axes | None = None,
    title: str | None = None,
) -> Axes:
    """A Fig. 4-style panel of the snapshot zoomed on ``x`` (m): ``half_width`` (m; default three
    largest diameters) either side, from the highest particle top there down as deep; returns the
    Axes. A local breach is a few particles across, invisible in a 2 mm panel."""
    radii = np.asarray(snapshot["radii"], dtype=np.float64)
    positions = np.asarray(snapshot["positions"], dtype=np.float64).reshape(-1, 2)
    half = float(half_width) if half_width else 6.0 * float(radii.max())
    near = np.abs(positions[:, 0] - x) <= half
    top = (
        float((positions[near, 1] + radii[near]).max()) if near.any() else float(snapshot["height"])
    )
    ax = arrangement(snapshot, ax=ax)
    ax.set_xlim((x - half) * MM, (x + half) * MM)
    ax.set_ylim((top - 1.2 * half) * MM, (top + 0.2 * half) * MM)
    ax.set_title(title or f"{ax.get_title()}, around x = {x * MM:.3f} mm", fontsize="small")
    return ax


def crack_panels(run: Run, pressure: float | None = None, fig: Figure | None = None) -> Figure:
    """Cracks of one run on one figure: the opening profiles with their gaps (top), the
    arrangement zoomed on the first gap and on the first air entry at ``pressure`` (Pa; default
    the highest snapshot), and K0 by depth (right). Figure-level: returns the Figure."""
    snaps = list(run.snapshots)
    fig = _figure(fig, (11.0, 8.0))
    grid = fig.add_gridspec(2, 2)
    loaded = [s for s in snaps if float(s["pressure"]) > 0]
    # At most five profiles, spread over the recorded pressures, so the lines stay apart.
    shown = (
        [
            float(loaded[k]["pressure"])
            for k in np.unique(np.linspace(0, len(loaded) - 1, 5).round().astype(int))
        ]
        if loaded
        else []
    )
    crack_opening(snaps, ax=fig.add_subplot(grid[0, 0]), pressures=shown)
    stress(snaps, ax=fig.add_subplot(grid[0, 1]), pressures=shown)
    if snaps:
        snap = snaps[-1] if pressure is None else run.snapshots.nearest(pressure)
        ev = run.events
        places = (
            ("first gap", ev.first_gap and float(ev.first_gap["x"])),
            ("first air entry", ev.air_entry and float(ev.air_entry["position"][0])),
        )
        for k, (name, x) in enumerate(places):
            ax = fig.add_subplot(grid[1, k])
            if x:
                arrangement_zoom(snap, x, ax=ax)
                ax.set_title(f"{name}, {float(snap['pressure']) / 1e3:.3g} kPa", fontsize="small")
            else:
                ax.set_axis_off()
                ax.text(0.5, 0.5, f"no {name}", ha="center", transform=ax.transAxes)
    # Fixed spacing: the equal-aspect zooms defeat tight and constrained layout alike.
    fig.subplots_adjust(left=0.08, right=0.97, bottom=0.06, top=0.95, hspace=0.45, wspace=0.25)
    return fig
