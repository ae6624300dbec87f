"""Ensembles: the members' curves and their events."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..ensemble import Ensemble

from .axes import _axes, _figure

# --- ensembles --------------------------------------------------------------------------------


def ensemble_curves(ensemble: Ensemble, ax: Axes | None = None) -> Axes:
    """An ensemble's capillary pressure (kPa) against water loss (kg/m^2), Fig. 7 style.

    Every finished member thin, and per grid point the median curve with the band from the
    least to the most water loss. The median and band run up to the lowest end pressure of the
    point's members. Returns the Axes.
    """
    from ..observables import pressure_ordered

    ax = _axes(ax, (6.0, 4.5))
    members = ensemble.curves()
    for point in sorted({int(r["point"]) for r in ensemble.rows}):
        color = f"C{point % 10}"
        ids = [r["id"] for r in ensemble.rows if int(r["point"]) == point and r["id"] in members]
        if not ids:
            continue
        tidy = [pressure_ordered(*members[i]) for i in ids]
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

    from ..observables import SUMMARY_QUANTITIES as QUANTITIES
    from ..observables import is_finite_number as _finite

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
