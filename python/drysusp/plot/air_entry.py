"""The air-entry study's figures (docs/cracking.md): first-entry survival per width with the
weakest-link prediction, site densities per variant, the sites of one run along the surface, and
the table of verdicts. Inputs are the study's analysis dict (``air_entry.json``) and plain arrays;
pressures are drawn in kPa, lengths in mm, densities in 1/mm."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .axes import MM, _axes, _figure

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

KPA = 1e-3


def entry_survival(analysis: dict[str, Any], ax: Axes | None = None) -> Axes:
    """Kaplan-Meier survival of the first air entry of the reference variant, one step curve per
    width, with the weakest-link prediction for the widest width and its band."""
    ax = _axes(ax, (6.0, 4.0))
    reference = analysis["plan"]["reference"]
    for g in analysis["groups"]:
        if g["variant"] != reference:
            continue
        km = g["entry_survival"]
        p = np.concatenate([[0.0], np.asarray(km["pressure"], dtype=float)])
        s = np.concatenate([[1.0], np.asarray(km["S"], dtype=float)])
        ax.step(p * KPA, s, where="post", label=f"W = {g['width_mm']:g} mm ({g['runs']} runs)")
    wl = analysis.get("weakest_link")
    if wl:
        pred = wl["prediction"]
        p = np.asarray(pred["pressure"], dtype=float) * KPA
        ax.plot(p, pred["S"], "k--", lw=1, label=f"weakest link, W = {wl['width_mm']:g} mm")
        ax.fill_between(p, pred["S_lo"], pred["S_hi"], color="k", alpha=0.12, lw=0)
    ax.set_xlabel("capillary pressure (kPa)")
    ax.set_ylabel("no air entry yet (fraction of runs)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize="small")
    ax.set_title("first air entry (Kaplan-Meier)", fontsize="small")
    return ax


def site_density(analysis: dict[str, Any], kind: str = "entry", ax: Axes | None = None) -> Axes:
    """Sites opened by p per mm of surface, per variant: interior (solid, with its 95 % band) and
    edge band (dotted)."""
    ax = _axes(ax, (6.0, 4.0))
    for variant, kinds in analysis["densities"].items():
        inner, edge = kinds[kind]["interior"], kinds[kind]["edge"]
        p = np.asarray(inner["pressure"], dtype=float) * KPA
        (line,) = ax.step(p, inner["density"], where="post", label=f"{variant}, interior")
        ax.fill_between(
            p, inner["lo"], inner["hi"], step="post", color=line.get_color(), alpha=0.15, lw=0
        )
        pe = np.asarray(edge["pressure"], dtype=float) * KPA
        ax.step(
            pe, edge["density"], ":", where="post", color=line.get_color(), label=f"{variant}, edge"
        )
    ax.set_xlabel("capillary pressure (kPa)")
    label = {"entry": "air-entry sites", "deep_gap": "deep-gap sites"}.get(kind, kind)
    ax.set_ylabel(f"{label} per mm of surface (1/mm)")
    ax.legend(fontsize="x-small", ncol=2)
    return ax


def sites_along(
    width: float,
    sites: dict[str, Sequence[tuple[float, float]]],
    edge_band: float = 0.0,
    ax: Axes | None = None,
) -> Axes:
    """Where and when a run's surface opened: ``sites`` maps a label to (x m, pressure Pa) pairs
    (air-entry sites, gap sites, deep-gap sites); the edge bands (m) are shaded."""
    ax = _axes(ax, (8.0, 3.5))
    markers = iter(["o", "s", "^", "v", "D"])
    for label, points in sites.items():
        xy = np.asarray(points, dtype=float).reshape(-1, 2)
        ax.plot(
            xy[:, 0] * MM,
            xy[:, 1] * KPA,
            next(markers),
            ms=4,
            ls="none",
            label=f"{label} ({len(xy)})",
        )
    if edge_band > 0:
        for lo, hi in ((0.0, edge_band), (width - edge_band, width)):
            ax.axvspan(lo * MM, hi * MM, color="0.85", lw=0)
    ax.set_xlim(0, width * MM)
    ax.set_xlabel("x along the mold (mm)")
    ax.set_ylabel("pressure at opening (kPa)")
    ax.legend(fontsize="small")
    return ax


def verdict_table(analysis: dict[str, Any], fig: Figure | None = None) -> Figure:
    """The comparisons' verdicts as a table image."""
    rows = [
        [
            c["statement"],
            f"{c['width_mm']:g}",
            f"{c['n_a']} / {c['n_b']}",
            _kpa(c["median_a"]) + " / " + _kpa(c["median_b"]),
            f"{c['p_value']:.3f}",
            c["verdict"]
            + (f" ({c['seeds_needed']} seeds)" if c["verdict"] == "not decidable" else ""),
        ]
        for c in analysis["comparisons"] + analysis.get("size_effect", [])
    ]
    fig = _figure(fig, (13.0, 0.6 + 0.45 * max(len(rows), 1)))
    ax = fig.add_subplot(1, 1, 1)
    ax.axis("off")
    if rows:
        table = ax.table(
            cellText=rows,
            colLabels=[
                "statement",
                "W (mm)",
                "runs a / b",
                "median a / b (kPa)",
                "p (log-rank)",
                "verdict",
            ],
            loc="center",
            cellLoc="left",
            colWidths=[0.55, 0.06, 0.08, 0.13, 0.08, 0.16],
        )
        table.auto_set_font_size(False)
        table.set_fontsize(8)
        table.scale(1.0, 1.3)
    else:
        ax.text(0.5, 0.5, "no comparison", ha="center", va="center")
    return fig


def _kpa(value: Any) -> str:
    if value is None or not np.isfinite(value):
        return "-"
    return f"{value * KPA:.1f}"
