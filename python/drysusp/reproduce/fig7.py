"""Fig. 7: four seeds at 1 mm and four at 2 mm: knee, scatter, width effect."""

from __future__ import annotations

from typing import Any

from .. import observables, plot
from .common import Case, Check, Runs, Settings, _quantity, _scene, _stats, _within, kPa

# Fig. 7: four seeds at 1 mm and four at 2 mm; knee, scatter, width effect.


def _fig7_plan(s: Settings) -> list[Case]:
    cases = []
    for width in (1e-3, 2e-3):
        w, h, film = s.size(width, 0.2e-3)
        cases.append(
            Case(
                f"W={width * 1e3:g}mm", _scene(w, h, film=film, p_max=s.p_max(60e3)), s.seeds_for(4)
            )
        )
    return cases


def _fig7_checks(runs: Runs, s: Settings) -> list[Check]:
    everyone = [r for members in runs.values() for r in members]
    knee = _stats(_quantity(everyone, "knee_pressure"))
    loss = _stats(_quantity(everyone, "water_loss_at_40kPa"))
    narrow = _stats(_quantity(runs["W=1mm"], "water_loss_at_40kPa"))
    wide = _stats(_quantity(runs["W=2mm"], "water_loss_at_40kPa"))
    width_effect: dict[str, Any] = {"median": None, "values": [], "n": 0, "not_reached": 0}
    if narrow["median"] is not None and wide["median"] is not None:
        e = abs(narrow["median"] - wide["median"]) / (0.5 * (narrow["median"] + wide["median"]))
        width_effect.update(median=e, values=[e], n=1)
    return [
        Check(
            "knee of the curve",
            "Pa",
            30e3,
            knee,
            "30 +- 10 kPa, median",
            _within(knee, 30e3, 10e3, False),
            f"line fitted over {observables.KNEE_FIT[0] / kPa:g}-{observables.KNEE_FIT[1] / kPa:g} kPa, "
            f"departure {observables.KNEE_DEPARTURE:.0%}",
        ),
        Check(
            "seed scatter of the water loss at 40 kPa (coefficient of variation)",
            "1",
            "remarkably small",
            {**loss, "median": loss["cv"], "min": None, "max": None},
            "< 0.05",
            loss["cv"] is not None and loss["cv"] < 0.05,
        ),
        Check(
            "width effect: 1 mm against 2 mm at 40 kPa (relative difference of medians)",
            "1",
            "the same water loss",
            width_effect,
            "< 0.05",
            width_effect["median"] is not None and width_effect["median"] < 0.05,
        ),
    ]


def _fig7_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    ax = fig.subplots()
    plot.curve_groups(runs, ax, {"W=1mm": "tab:blue", "W=2mm": "tab:red"})
    ax.axhspan(20, 40, color="tab:red", alpha=0.08, label="paper: knee 30 +- 10 kPa")
    for v in checks[0].ours["values"]:
        if v is not None:
            ax.axhline(v / kPa, color="black", lw=0.4, ls=":")
    ax.legend(frameon=False, fontsize=7)
    ax.set_title("Fig. 7: W = 1 and 2 mm, H = 0.2 mm (dotted: our knees)")
