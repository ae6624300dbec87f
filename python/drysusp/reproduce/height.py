"""Beyond the paper: the height extrapolation behind Table 1, tested directly."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .. import plot
from .common import TABLE_1, Case, Check, Runs, Settings, _quantity, _scene, _stats

# Beyond the paper: the height extrapolation tested directly.

HEIGHTS_MM = (0.2, 0.5, 1.0, 2.0)
#: The ramp rates (Pa/s of pseudo time) of the height study's convergence test: the paper's, then
#: halvings. The linearity is checked at the paper's rate and at the slowest.
HEIGHT_RATES = (1e8, 5e7, 2.5e7, 1.25e7)
#: One more halving for the tallest specimen only: at 1.25e7 Pa/s it still moved by 25 %.
TALLEST_EXTRA_RATES = (6.25e6,)
#: The 40 kPa value counts as converged in the rate when the last halving moves it by at most this
#: (Table 1's own tolerance).
RATE_CONVERGED = 0.03


def _height_label(h: float, rate: float) -> str:
    # The paper's rate keeps the label of the runs made before the rate study.
    return f"H={h}mm" if rate == HEIGHT_RATES[0] else f"H={h}mm rate={rate:g}"


def _height_rates(quick: bool, h: float) -> tuple[float, ...]:
    # The machinery check halves the rate once, on the tallest specimen only.
    tallest = h == HEIGHTS_MM[-1]
    if quick:
        return HEIGHT_RATES[:2] if tallest else HEIGHT_RATES[:1]
    return HEIGHT_RATES + TALLEST_EXTRA_RATES if tallest else HEIGHT_RATES


def _height_plan(s: Settings) -> list[Case]:
    cases = []
    for h in HEIGHTS_MM:
        w, hh, film = s.size(1e-3, h * 1e-3)
        if s.quick:
            hh = 0.06e-3 + 0.05e-3 * h
            film = hh / 4
        for rate in _height_rates(s.quick, h):
            config = _scene(w, hh, film=film, p_max=s.p_max(45e3), rate=rate)
            # The damped relaxation does not converge on the tallest specimen within its step
            # limit; FIRE does (docs/performance.md), and every height takes the same method.
            config["relaxation"]["method"] = "fire"
            cases.append(Case(_height_label(h, rate), config, s.seeds_for(1)))
    return cases


def _bare_at_40(runs: Runs, h: float, rate: float) -> float | None:
    members = runs.get(_height_label(h, rate), [])
    return _stats(_quantity(members, "water_loss_without_film_at_40kPa"))["median"]


def _linearity(bare: list[float | None]) -> dict[str, Any]:
    """The tallest height's value over the line through the two lowest (Table 1's assumption)."""
    h = np.array(HEIGHTS_MM)
    ok = [i for i, v in enumerate(bare) if v is not None]
    ours: dict[str, Any] = {
        "median": None,
        "values": bare,
        "n": len(ok),
        "not_reached": len(bare) - len(ok),
    }
    if len(ok) >= 3 and ok[-1] == len(bare) - 1:
        slope = (bare[ok[1]] - bare[ok[0]]) / (h[ok[1]] - h[ok[0]])
        predicted = bare[ok[0]] + slope * (h[ok[-1]] - h[ok[0]])
        ours.update(median=float(bare[ok[-1]] / predicted) if predicted else math.nan)
    return ours


def height_verdict(
    bare: Mapping[tuple[float, float], float | None], quick: bool = False
) -> list[Check]:
    """The height study's checks from the water loss without film at 40 kPa (kg/m^2) of each
    (height mm, rate Pa/s) run (None: not reached): the linearity at the paper's rate and, in the
    full study, at the slowest; and the convergence in the rate (the last halving's change)."""

    def line(rates: list[float], label: str) -> Check:
        ours = _linearity([bare.get((h, r)) for h, r in zip(HEIGHTS_MM, rates)])
        ours["rates_Pa_per_s"] = rates
        m = ours["median"]
        return Check(
            f"linearity at {label}: water loss without film at 40 kPa, H = "
            f"{HEIGHTS_MM[-1]} mm over the line through the two lowest heights",
            "1",
            1.0,
            ours,
            "1 +- 0.15",
            m is not None and math.isfinite(m) and abs(m - 1) <= 0.15,
            "Table 1 extrapolates linearly in H to 40-100 mm",
        )

    changes: list[float | None] = []
    studied = [h for h in HEIGHTS_MM if len(_height_rates(quick, h)) > 1]
    for h in studied:
        rates = _height_rates(quick, h)
        a, b = bare.get((h, rates[-2])), bare.get((h, rates[-1]))
        changes.append(b / a - 1 if a and b is not None else None)
    conv = _stats([math.nan if c is None else c for c in changes])
    conv["heights_mm"] = studied
    converged = bool(changes) and all(c is not None and abs(c) <= RATE_CONVERGED for c in changes)
    checks = [
        line([HEIGHT_RATES[0]] * len(HEIGHTS_MM), f"{HEIGHT_RATES[0]:g} Pa/s"),
        Check(
            "convergence in the ramp rate: change of the water loss without film at 40 kPa "
            "over the last halving of the rate, per height",
            "1",
            0.0,
            conv,
            f"within {RATE_CONVERGED:g} at every height",
            converged,
            "halvings of the paper's 1e8 Pa/s: "
            + ", ".join(f"{r:g}" for r in HEIGHT_RATES[1:] + TALLEST_EXTRA_RATES)
            + f" (the last for {HEIGHTS_MM[-1]} mm only)",
        ),
    ]
    if not quick:
        slowest = [_height_rates(quick, h)[-1] for h in HEIGHTS_MM]
        checks.append(line(slowest, "each height's slowest rate"))
    return checks


def _height_checks(runs: Runs, s: Settings) -> list[Check]:
    bare = {
        (h, rate): _bare_at_40(runs, h, rate)
        for h in HEIGHTS_MM
        for rate in _height_rates(s.quick, h)
    }
    return height_verdict(bare, s.quick)


def _height_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    ax1, ax2 = fig.subplots(1, 2)
    labels = [_height_label(h, HEIGHT_RATES[0]) for h in HEIGHTS_MM]
    plot.curve_groups({k: runs[k] for k in labels if k in runs}, ax1)
    ax1.set_title("heights 0.2-2 mm, W = 1 mm, 1e8 Pa/s")
    for rate, style in zip(HEIGHT_RATES + TALLEST_EXTRA_RATES, ("o-", "s--", "^:", "v-.", "D")):
        bare = [_bare_at_40(runs, h, rate) for h in HEIGHTS_MM]
        if any(v is not None for v in bare):
            ax2.plot(
                HEIGHTS_MM,
                [np.nan if v is None else v for v in bare],
                style,
                color="black",
                label=f"drysusp, {rate:g} Pa/s",
            )
    slope = float(np.polyfit(list(TABLE_1), [v[2] for v in TABLE_1.values()], 1)[0])
    ax2.plot(
        HEIGHTS_MM, [slope * x for x in HEIGHTS_MM], "--", color="grey", label="Table 1's line"
    )
    ax2.set_xlabel("specimen height [mm]")
    ax2.set_ylabel("water loss without film at 40 kPa [kg/m$^2$]")
    ax2.legend(frameon=False, fontsize=7)
