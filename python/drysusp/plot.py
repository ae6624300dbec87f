"""Every plot of the package (matplotlib is imported only when a plot is drawn).

Conventions, the same for every function here:

* A function that draws one panel takes ``ax`` (a matplotlib Axes; ``None``: a new figure
  through pyplot) and returns the Axes it drew into.
* A figure-level function, one that needs several panels (:func:`arrangement_panels`,
  :func:`ensemble_events`, :func:`accuracy_pareto`, :func:`crack_panels`), takes ``fig`` instead (a matplotlib
  Figure; ``None``: a new figure through pyplot) and returns the Figure.
* Nothing here chooses the matplotlib backend: that is the caller's (the ``drysusp`` command
  line picks a non-interactive one, since it only writes files).

Lengths are drawn in mm, pressures in kPa, water losses in kg/m^2; the inputs are SI.
The methods ``Run.plot.*``, ``Ensemble.plot_*`` and ``StudyTable.plot`` call these functions.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import forces
from ._core import Material

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .ensemble import Ensemble
    from .results import Run
    from .study import StudyTable

__all__ = [
    "accuracy_pareto",
    "arrangement",
    "arrangement_panels",
    "arrangement_zoom",
    "crack_opening",
    "crack_panels",
    "stress",
    "curve_groups",
    "curves",
    "draw_arrangement",
    "ensemble_curves",
    "ensemble_events",
    "force_law",
    "pressure_time",
]

MM = 1e3  # arrangement axes are in mm


def _axes(ax: Axes | None, figsize: tuple[float, float]) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, new = plt.subplots(figsize=figsize)
    return new


def _figure(fig: Figure | None, figsize: tuple[float, float]) -> Figure:
    if fig is not None:
        return fig
    import matplotlib.pyplot as plt

    return plt.figure(figsize=figsize)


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


# --- runs -------------------------------------------------------------------------------------


def curves(
    runs: Sequence[Run],
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
    without_film: bool = False,
) -> Axes:
    """Capillary pressure (kPa) against water loss (kg/m^2) of several runs, like the paper's Fig. 7.

    ``labels`` name the runs in a legend (default: each run's ``metadata["label"]``, no legend);
    ``without_film`` plots the water loss without the bleeding film. Returns the Axes.
    """
    ax = _axes(ax, (5.0, 4.0))
    for i, run in enumerate(runs):
        loss = run.curve.water_loss_without_film if without_film else run.curve.water_loss
        label = labels[i] if labels and i < len(labels) else run.metadata.get("label")
        ax.plot(loss, run.curve.pressure / 1e3, color="black", lw=1.0, label=label)
    ax.set_xlabel("water loss without film [kg/m$^2$]" if without_film else "water loss [kg/m$^2$]")
    ax.set_ylabel("capillary pressure [kPa]")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    if labels:
        ax.legend(frameon=False)
    return ax


def curve_groups(
    groups: Mapping[str, Sequence[Run]],
    ax: Axes | None = None,
    colors: Mapping[str, str] | None = None,
) -> Axes:
    """Capillary pressure (kPa) against water loss (kg/m^2) of groups of runs, a colour per group.

    ``groups`` maps a label to its runs (the seeds of one case); the label goes in the legend
    once. ``colors`` picks a group's colour by label (default: black, red, blue, green, orange,
    purple in turn). The reproduction figures draw their curves with it. Returns the Axes.
    """
    ax = _axes(ax, (5.0, 4.0))
    palette = ["black", "tab:red", "tab:blue", "tab:green", "tab:orange", "tab:purple"]
    for i, (label, members) in enumerate(groups.items()):
        color = (colors or {}).get(label, palette[i % len(palette)])
        for j, run in enumerate(members):
            c = run.curve
            ax.plot(
                c.water_loss,
                c.pressure / 1e3,
                color=color,
                lw=0.9,
                label=label if j == 0 else None,
            )
    ax.set_xlabel("water loss [kg/m$^2$]")
    ax.set_ylabel("capillary pressure [kPa]")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.legend(frameon=False, fontsize=7)
    return ax


def pressure_time(run: Run, ax: Axes | None = None, unit: str = "h") -> Axes:
    """Capillary pressure (kPa) against real time, like the paper's Fig. 3.

    Rewettings of controlled curing are marked. ``unit`` is "s", "min" or "h". Returns the Axes.
    """
    scale = {"s": 1.0, "min": 60.0, "h": 3600.0}
    if unit not in scale:
        raise ValueError(f"unit: must be 's', 'min' or 'h', got {unit!r}")
    ax = _axes(ax, (5.0, 3.5))
    c = run.curve
    ax.plot(c.real_time / scale[unit], c.pressure / 1e3, color="black", lw=1.0)
    for i, e in enumerate(run.events.rewets):
        ax.axvline(
            e["time"] / scale[unit],
            color="tab:blue",
            lw=0.6,
            ls=":",
            label="rewetting" if i == 0 else None,
        )
    ax.set_xlabel(f"time [{unit}]")
    ax.set_ylabel("capillary pressure [kPa]")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    if run.events.rewets:
        ax.legend(frameon=False)
    return ax


# --- ensembles --------------------------------------------------------------------------------


def ensemble_curves(ensemble: Ensemble, ax: Axes | None = None) -> Axes:
    """An ensemble's capillary pressure (kPa) against water loss (kg/m^2), Fig. 7 style.

    Every finished member thin, and per grid point the median curve with the band from the
    least to the most water loss. The median and band run up to the lowest end pressure of the
    point's members. Returns the Axes.
    """
    from .study.metrics import _monotone

    ax = _axes(ax, (6.0, 4.5))
    members = ensemble.curves()
    for point in sorted({int(r["point"]) for r in ensemble.rows}):
        color = f"C{point % 10}"
        ids = [r["id"] for r in ensemble.rows if int(r["point"]) == point and r["id"] in members]
        if not ids:
            continue
        tidy = [_monotone(*members[i]) for i in ids]
        for p, w in tidy:
            ax.plot(w, p / 1e3, color=color, lw=0.6, alpha=0.35)
        top = min(p[-1] for p, _ in tidy)
        bottom = max(p[0] for p, _ in tidy)
        if top > bottom:
            grid = np.linspace(bottom, top, 400)
            losses = np.array([np.interp(grid, p, w) for p, w in tidy])
            ax.fill_betweenx(
                grid / 1e3, losses.min(axis=0), losses.max(axis=0), color=color, alpha=0.2, lw=0
            )
            ax.plot(
                np.median(losses, axis=0),
                grid / 1e3,
                color=color,
                lw=2.0,
                label=f"{ensemble.point_label(point)} (median of {len(ids)})",
            )
    ax.set_xlabel("water loss [kg/m$^2$]")
    ax.set_ylabel("capillary pressure [kPa]")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(frameon=False, fontsize="small")
    return ax


_EVENT_LABELS = {
    "water_loss_at_40kPa": "water loss at 40 kPa [kg/m$^2$]",
    "breach_pressure": "local breach [kPa]",
    "knee_pressure": "knee [kPa]",
    "air_entry_pressure": "first air entry [kPa]",
    "crack_pressure": "crack initiation [kPa]",
    "end_pressure": "end [kPa]",
}


def ensemble_events(ensemble: Ensemble, fig: Figure | None = None) -> Figure:
    """Histograms of an ensemble's water loss at 40 kPa and its breach, knee, air-entry, crack and
    end pressures, per grid point: one panel per quantity (figure-level: returns the Figure)."""
    from matplotlib.ticker import MaxNLocator

    from .ensemble import QUANTITIES, _finite

    fig = _figure(fig, (3.2 * len(QUANTITIES), 3.0))
    axes = fig.subplots(1, len(QUANTITIES))
    points = sorted({int(r["point"]) for r in ensemble.rows})
    for ax, (name, unit) in zip(axes, QUANTITIES):
        scale = 1e-3 if unit == "Pa" else 1.0
        groups = [
            [
                r[name] * scale
                for r in ensemble.rows
                if int(r["point"]) == p and r["status"] == "finished" and _finite(r[name])
            ]
            for p in points
        ]
        values = [v for g in groups for v in g]
        if values:
            lo, hi = min(values), max(values)
            bins = np.linspace(lo, hi if hi > lo else lo + 1e-9 + abs(lo) * 1e-6, 11)
            for p, g in zip(points, groups):
                if g:
                    ax.hist(
                        g, bins=bins, color=f"C{p % 10}", alpha=0.5, label=ensemble.point_label(p)
                    )
        ax.set_xlabel(_EVENT_LABELS[name])
        ax.set_ylabel("members")
        ax.xaxis.set_major_locator(MaxNLocator(4))
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    if len(points) > 1:
        axes[0].legend(frameon=False, fontsize="x-small")
    fig.tight_layout()
    return fig


# --- the accuracy-versus-cost study -------------------------------------------------------------


def accuracy_pareto(table: StudyTable, fig: Figure | None = None) -> Figure:
    """The study's Pareto plot: error against wall time, one curve per knob through the reference.

    Left: largest water-loss difference (kg/m^2); right: |air-entry error| (kPa). The dashed
    line is the seed-to-seed scatter. Figure-level: returns the Figure.
    """
    from .study.plan import KNOBS

    fig = _figure(fig, (11.0, 4.5))
    axes = fig.subplots(1, 2)
    ref = table.reference
    scatter = table.scatter()
    measures = (
        ("max_water_loss_difference", 1.0, "largest water-loss difference [kg/m$^2$]"),
        ("air_entry_error", 1e-3, "|air-entry pressure error| [kPa]"),
    )
    for ax, (name, scale, label) in zip(axes, measures):
        floor = math.inf
        for knob in KNOBS:
            rows = [r for r in table.select(knob) if r["status"] == "ok" and math.isfinite(r[name])]
            if not rows:
                continue
            points = [(r["wall_time_s"], abs(r[name]) * scale, r["value"]) for r in rows]
            if ref is not None:
                points.append((ref["wall_time_s"], 0.0, "ref"))
            points.sort()
            t, e, labels = zip(*points)
            (line,) = ax.plot(t, e, marker="o", lw=1.0, label=knob)
            for ti, ei, li in zip(t, e, labels):
                if li != "ref":
                    ax.annotate(
                        str(li),
                        (ti, ei),
                        fontsize=6,
                        color=line.get_color(),
                        xytext=(2, 2),
                        textcoords="offset points",
                    )
            positive = [v for v in e if v > 0]
            floor = min([floor] + positive)
        if math.isfinite(scatter[name]):
            ax.axhline(
                abs(scatter[name]) * scale,
                color="0.3",
                ls="--",
                lw=1.0,
                label="seed scatter (RMS)",
            )
        ax.set_xscale("log")
        ax.set_yscale("symlog", linthresh=(floor if math.isfinite(floor) else 1.0) / 2)
        ax.set_ylim(bottom=0.0)
        ax.set_xlabel("wall time per run [s]")
        ax.set_ylabel(label)
        ax.grid(True, which="both", lw=0.3)
    if axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(frameon=False, fontsize=7)
    fig.suptitle(
        f"accuracy vs cost: {table.plan.name} scene ({table.metadata.get('machine', '')})",
        fontsize=9,
    )
    fig.tight_layout()
    return fig
