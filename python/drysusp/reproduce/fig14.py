"""Fig. 14: a0 1.5 and 3 um at 50 %, 2 mm: early water loss and the consolidated branch."""

from __future__ import annotations

from typing import Any

from .. import observables, plot
from .common import Case, Check, Runs, Settings, _scene, _stats
from .fig8 import _slope

# Fig. 14: a0 1.5 and 3 um at 50 %, 2 mm.


def _fig14_plan(s: Settings) -> list[Case]:
    w, h, film = s.size(2e-3, 0.2e-3)
    p = s.p_max(60e3)
    return [
        Case("a0=1.5um", _scene(w, h, film=film, p_max=p, a0=1.5e-6), s.seeds_for(5)),
        Case("a0=3um", _scene(w, h, film=film, p_max=p, a0=3e-6), s.seeds_for(5)),
    ]


def _fig14_checks(runs: Runs, s: Settings) -> list[Check]:
    small, large = runs["a0=1.5um"], runs["a0=3um"]

    def w_at(members: list[Any], p: float) -> list[float]:
        return [observables.water_loss_at(r.curve.pressure, r.curve.water_loss, p) for r in members]

    early = _stats([a - b for a, b in zip(w_at(small, 10e3), w_at(large, 10e3))])
    steep = _stats([_slope(b) / _slope(a) for a, b in zip(small, large)])
    return [
        Check(
            "smaller a0: higher water loss at 10 kPa (1.5 um minus 3 um, same seed)",
            "kg/m^2",
            "> 0",
            early,
            "median > 0",
            early["median"] is not None and early["median"] > 0,
        ),
        Check(
            "smaller a0: steeper consolidated branch (dw/dp over 40-55 kPa, 3 um over 1.5 um)",
            "1",
            "> 1",
            steep,
            "median > 1",
            steep["median"] is not None and steep["median"] > 1,
        ),
    ]


def _fig14_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    ax = fig.subplots()
    plot.curve_groups(runs, ax, {"a0=1.5um": "black", "a0=3um": "tab:red"})
    ax.set_title("Fig. 14: equilibrium distance, W = 2 mm, H = 0.2 mm")
