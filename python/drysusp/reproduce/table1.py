"""Table 1 and Fig. 9: water loss at 40 kPa for heights 0.1-0.4 mm at W = 1 mm."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import observables, plot
from .common import (
    TABLE_1,
    TABLE_1_EXTRAPOLATED,
    Case,
    Check,
    Runs,
    Settings,
    _quantity,
    _scene,
    _seed,
    _stats,
    _within,
)

# Table 1 and Fig. 9: heights 0.1-0.4 mm at 1 mm width.


def _table1_plan(s: Settings) -> list[Case]:
    cases = []
    for h in TABLE_1:
        w, hh, film = s.size(1e-3, h * 1e-3)
        cases.append(
            Case(f"H={h}mm", _scene(w, hh, film=film, p_max=s.p_max(60e3)), s.seeds_for(5))
        )
    return cases


def _seed_slopes(runs: Runs) -> list[float]:
    """Each seed's least-squares slope (kg/m^2 per mm) of the water loss without film at 40 kPa
    over Table 1's heights; a seed missing at any height is left out."""
    by_seed: dict[int, list[float]] = {}
    for label in runs:
        for member in runs[label]:
            v = observables.summary(member)["water_loss_without_film_at_40kPa"]
            by_seed.setdefault(_seed(member), []).append(v)
    heights = list(TABLE_1)
    return [
        float(np.polyfit(heights, v, 1)[0])
        for _, v in sorted(by_seed.items())
        if len(v) == len(heights) and all(math.isfinite(x) for x in v)
    ]


def _table1_checks(runs: Runs, s: Settings) -> list[Check]:
    checks = []
    for (h, (_, total, bare)), label in zip(TABLE_1.items(), runs):
        t = _stats(_quantity(runs[label], "water_loss_at_40kPa"))
        b = _stats(_quantity(runs[label], "water_loss_without_film_at_40kPa"))
        checks.append(
            Check(
                f"water loss at 40 kPa, H = {h} mm",
                "kg/m^2",
                total,
                t,
                "3 %",
                _within(t, total, 0.03, True),
            )
        )
        checks.append(
            Check(
                f"water loss without film at 40 kPa, H = {h} mm",
                "kg/m^2",
                bare,
                b,
                "25 %",
                _within(b, bare, 0.25, True),
            )
        )
    paper_slope = float(np.polyfit(list(TABLE_1), [v[2] for v in TABLE_1.values()], 1)[0])
    slopes = _stats(_seed_slopes(runs))
    passed = _within(slopes, paper_slope, 0.15, True)
    checks.append(
        Check(
            "height slope of the water loss without film at 40 kPa",
            "kg/m^2 per mm",
            paper_slope,
            slopes,
            "15 %, median of the seeds' slopes",
            passed,
            "the paper extrapolates this slope to 40-100 mm: "
            + ", ".join(f"{k} mm -> {v} kg/m^2" for k, v in TABLE_1_EXTRAPOLATED.items()),
        )
    )
    return checks


def _table1_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    ax1, ax2 = fig.subplots(1, 2)
    plot.curve_groups(runs, ax1)
    ax1.set_title("Fig. 9: heights 0.1-0.4 mm, W = 1 mm")
    h = list(TABLE_1)
    for k, (name, style) in enumerate((("total", "o"), ("without film", "s"))):
        ours = [c.ours["median"] for c in checks[k : 2 * len(h) : 2]]
        paper = [v[1 + k] for v in TABLE_1.values()]
        ax2.plot(h, paper, style + "--", color="grey", label=f"paper, {name}")
        ax2.plot(
            h,
            [np.nan if v is None else v for v in ours],
            style + "-",
            color="black",
            label=f"drysusp, {name}",
        )
    ax2.set_xlabel("specimen height [mm]")
    ax2.set_ylabel("water loss at 40 kPa [kg/m$^2$]")
    ax2.set_title("Table 1")
    ax2.legend(frameon=False, fontsize=7)
