"""Fig. 4: the standard case, 2 mm x 0.2 mm: breach, end, and the breach as an opening."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .. import plot
from .common import (
    FIG4_PRESSURES,
    Case,
    Check,
    Runs,
    Settings,
    _quantity,
    _scene,
    _stats,
    _within,
    kPa,
)

# Fig. 4: the standard case, 2 mm x 0.2 mm; breach and end.


def _fig4_plan(s: Settings) -> list[Case]:
    w, h, film = s.size(2e-3, 0.2e-3)
    return [
        Case(
            "W=2mm",
            _scene(w, h, film=film, p_max=s.p_max(100e3), record_at=FIG4_PRESSURES),
            s.seeds_for(5),
        )
    ]


def _fig4_checks(runs: Runs, s: Settings) -> list[Check]:
    members = runs["W=2mm"]
    breach = _stats(_quantity(members, "breach_pressure"))
    end = _stats(_quantity(members, "end_pressure"))
    entry = _stats(_quantity(members, "air_entry_pressure"))
    above = _stats(_quantity(members, "above_rim_max"))
    return [
        Check(
            "local breach (notch one d_max deep)",
            "Pa",
            35e3,
            breach,
            "35 +- 10 kPa, median",
            _within(breach, 35e3, 10e3, False),
        ),
        Check(
            "end: air at the mold bottom",
            "Pa",
            56e3,
            end,
            "56 +- 15 kPa, median",
            _within(end, 56e3, 15e3, False),
            "not reached = the run ended at p_max without air at the bottom",
        ),
        Check(
            "first air entry through a throat",
            "Pa",
            None,
            entry,
            "",
            None,
            "the paper gives no separate value",
        ),
        Check(
            "particles above the rim (most at once)", "1", 0, above, "0", (above["max"] or 0) == 0
        ),
        *_crack_checks(members),
    ]


def _crack_checks(members: Sequence[Any]) -> list[Check]:
    """Fig. 4's breach and its widening read off the crack-opening profile (docs/drying.md)."""
    deep = _stats(_quantity(members, "first_deep_gap_pressure"))
    rate = _stats(_quantity(members, "opening_rate_after_first_gap"))
    return [
        Check(
            "first deep gap of the crack-opening profile (the breach as an opening)",
            "Pa",
            35e3,
            deep,
            "35 +- 10 kPa, median",
            _within(deep, 35e3, 10e3, False),
            "not reached = no deep gap by p_max",
        ),
        Check(
            "first gap of the crack-opening profile",
            "Pa",
            None,
            _stats(_quantity(members, "first_gap_pressure")),
            "",
            None,
            "the paper gives no separate value",
        ),
        Check(
            "the opening widens after the first gap (d crack_opening / dp, median)",
            "m/Pa",
            "> 0",
            rate,
            "> 0, median of the seeds with a gap",
            rate["median"] is not None and rate["median"] > 0,
        ),
        Check(
            "K0 = sigma_xx / sigma_yy of the top band at 30 kPa",
            "1",
            None,
            _stats(_quantity(members, "stress_ratio_at_30kPa")),
            "",
            None,
            "the drive that widens a crack is about (1 - K0) p",
        ),
    ]


def _fig4_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    run = runs["W=2mm"][0]
    pressures = [p for p in (0, 20e3, 35e3, 45e3, 56e3)]
    axes = fig.subplots(len(pressures) + 1, 1)
    for ax, p in zip(axes[:-1], pressures):
        plot.arrangement(run.snapshots.nearest(p), run.metadata, ax=ax)
        ax.set_xlabel("")
    ax = axes[-1]
    for k, (check, y) in enumerate(zip(checks[:3], (2, 1, 0))):
        vals = [v / kPa for v in check.ours["values"] if v is not None]
        ax.plot(
            vals, [y] * len(vals), "o", color="black", label="drysusp (seeds)" if k == 0 else None
        )
        if not vals:
            ax.text(102, y, "not reached", ha="right", va="center", fontsize=7)
        if check.paper:
            ax.plot(
                [check.paper / kPa],
                [y],
                "*",
                color="tab:red",
                ms=12,
                label="paper" if k == 0 else None,
            )
    ax.set_yticks([2, 1, 0], ["breach", "end", "first entry"])
    ax.set_xlabel("capillary pressure [kPa]")
    ax.set_xlim(0, 105)
    ax.legend(frameon=False, fontsize=7)
