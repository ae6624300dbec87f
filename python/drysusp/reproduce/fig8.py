"""Fig. 8: damping 1e5 and 2e5 1/s and the implicit scheme at 1 mm."""

from __future__ import annotations

import math
from typing import Any

from .. import observables, plot
from .common import Case, Check, Runs, Settings, _scene, _seed, _stats, _within

# Fig. 8: damping 1e5 and 2e5 1/s and the implicit scheme at 1 mm.


#: Fig. 8's implicit members (the explicit ones follow the issue's five seeds per direction).
IMPLICIT_SEEDS = 3


def _fig8_plan(s: Settings) -> list[Case]:
    w, h, film = s.size(1e-3, 0.2e-3)
    p = s.p_max(60e3)
    return [
        Case("explicit alpha=1e5", _scene(w, h, film=film, p_max=p), s.seeds_for(5)),
        Case("explicit alpha=2e5", _scene(w, h, film=film, p_max=p, damping=2e5), s.seeds_for(5)),
        # The implicit scheme costs about 100 explicit runs per seed (docs/implicit.md).
        Case(
            "implicit",
            _scene(w, h, film=film, p_max=p, scheme="implicit"),
            s.seeds_for(IMPLICIT_SEEDS),
            required=False,
        ),
    ]


def _same_seeds(a: list[Any], b: list[Any]) -> list[tuple[Any, Any]]:
    """The members of two cases paired by specimen seed (a seed missing from either is left out)."""
    by_seed = {_seed(r): r for r in b}
    return [(r, by_seed[_seed(r)]) for r in a if _seed(r) in by_seed]


def _slope(run: Any, lo: float = 40e3, hi: float = 55e3) -> float:
    c = run.curve
    a, b = (observables.water_loss_at(c.pressure, c.water_loss, x) for x in (lo, hi))
    return (b - a) / (hi - lo) if math.isfinite(a) and math.isfinite(b) else math.nan


def _fig8_checks(runs: Runs, s: Settings) -> list[Check]:
    base, damped, implicit = (
        runs["explicit alpha=1e5"],
        runs["explicit alpha=2e5"],
        runs["implicit"],
    )

    def at(run: Any, p: float) -> float:
        return observables.water_loss_at(run.curve.pressure, run.curve.water_loss, p)

    low = _stats([at(d, 15e3) - at(b, 15e3) for b, d in _same_seeds(base, damped)])
    slope_ratio = _stats([_slope(d) / _slope(b) for b, d in _same_seeds(base, damped)])
    pairs = _same_seeds(base, implicit)
    schemes = _stats([(at(i, 40e3) - at(b, 40e3)) / at(b, 40e3) for b, i in pairs])
    above = _stats([(at(i, 50e3) - at(b, 50e3)) / at(b, 50e3) for b, i in pairs])
    planned = len(s.seeds_for(IMPLICIT_SEEDS))
    finished = _stats([float(len(implicit))])
    return [
        Check(
            "higher damping: more water loss at 15 kPa (consolidation stage)",
            "kg/m^2",
            "> 0",
            low,
            "median > 0",
            low["median"] is not None and low["median"] > 0,
            "alpha 2e5 minus alpha 1e5, same seed",
        ),
        Check(
            "higher damping: the consolidated slope dw/dp over 40-55 kPa unchanged",
            "1",
            1.0,
            slope_ratio,
            "ratio 1 +- 0.1",
            _within(slope_ratio, 1.0, 0.1, False),
        ),
        Check(
            "implicit against explicit: water loss at 40 kPa",
            "1",
            0.0,
            schemes,
            "relative difference within 5 %",
            _within(schemes, 0.0, 0.05, False),
            f"implicit members finished: {len(implicit)}",
        ),
        Check(
            "implicit against explicit: water loss at 50 kPa (above the knee)",
            "1",
            0.0,
            above,
            "relative difference within 5 %",
            _within(above, 0.0, 0.05, False),
        ),
        Check(
            "the implicit scheme reaches the end event on every seed",
            "runs",
            float(planned),
            finished,
            "every planned seed",
            len(implicit) == planned,
        ),
    ]


def _fig8_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    ax = fig.subplots()
    plot.curve_groups(
        runs,
        ax,
        {"explicit alpha=1e5": "black", "explicit alpha=2e5": "tab:red", "implicit": "tab:blue"},
    )
    ax.set_title("Fig. 8: W = 1 mm; damping and solution scheme")
