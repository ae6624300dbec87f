"""Runs: p-w curves (Fig. 7 style), groups of runs, the pressure against real time (Fig. 3)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from ..results import Run

from .axes import _axes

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
