"""The accuracy-versus-cost study: the Pareto plot."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from ..study import StudyTable

from .axes import _figure

# --- the accuracy-versus-cost study -------------------------------------------------------------


def accuracy_pareto(table: StudyTable, fig: Figure | None = None) -> Figure:
    """The study's Pareto plot: error against wall time, one curve per knob through the reference.

    Left: largest water-loss difference (kg/m^2); right: |air-entry error| (kPa). The dashed
    line is the seed-to-seed scatter. Figure-level: returns the Figure.
    """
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
        for knob in table.plan.knobs:  # the knobs the study varied, in its order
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
