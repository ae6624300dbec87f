"""Fig. 13: a0 1.5 um (50 %) against 3 um (40 %), 2e4 kPa/s, 1 mm: gaps at 30 kPa."""

from __future__ import annotations

from typing import Any

from .. import observables, plot
from .common import Case, Check, Runs, Settings, _quantity, _scene, _stats

# Fig. 13: a0 1.5 um (50 %) against 3 um (40 %), 2e4 kPa/s, 1 mm, seven seeds each.


def _fig13_plan(s: Settings) -> list[Case]:
    w, h, film = s.size(1e-3, 0.2e-3)
    p = s.p_max(60e3)
    return [
        Case(
            "a0=1.5um c=50%",
            _scene(w, h, film=film, p_max=p, rate=2e7, a0=1.5e-6, record_at=[30e3]),
            s.seeds_for(7),
        ),
        Case(
            "a0=3um c=40%",
            _scene(w, h, content=0.4, film=film, p_max=p, rate=2e7, a0=3e-6, record_at=[30e3]),
            s.seeds_for(7),
        ),
    ]


def _entries_below(run: Any, p: float) -> int:
    return sum(1 for e in run.events.entries if e["pressure"] <= p)


def _gaps_per_mm(run: Any) -> float:
    """Gaps of the crack-opening profile per mm of mold width at ``observables.CRACK_PRESSURE``."""
    width_mm = float(run.metadata["specimen"]["width"]) * 1e3
    return observables.summary(run)["gaps_at_30kPa"] / width_mm


def _notch_at(run: Any, p: float) -> float:
    return observables.value_at(run.curve.pressure, run.curve.notch_depth, p)


def _median_difference(large: list[float], small: list[float]) -> dict[str, Any]:
    a, b = _stats(large)["median"], _stats(small)["median"]
    return _stats([] if a is None or b is None else [a - b])


def _fig13_checks(runs: Runs, s: Settings) -> list[Check]:
    small, large = runs["a0=1.5um c=50%"], runs["a0=3um c=40%"]
    d_entry = _median_difference(
        _quantity(large, "air_entry_pressure"), _quantity(small, "air_entry_pressure")
    )
    d_gaps = _median_difference(
        [_entries_below(r, 30e3) for r in large], [_entries_below(r, 30e3) for r in small]
    )
    d_profile_gaps = _median_difference(
        [_gaps_per_mm(r) for r in large], [_gaps_per_mm(r) for r in small]
    )
    return [
        Check(
            "larger a0: lower first air entry (median, 3 um minus 1.5 um)",
            "Pa",
            "< 0",
            d_entry,
            "< 0",
            d_entry["median"] is not None and d_entry["median"] < 0,
        ),
        Check(
            "larger a0: more gaps (air entries up to 30 kPa, median difference)",
            "1",
            "> 0",
            d_gaps,
            "> 0",
            d_gaps["median"] is not None and d_gaps["median"] > 0,
        ),
        Check(
            "air entries up to p_max, median difference (3 um minus 1.5 um)",
            "1",
            None,
            _median_difference(
                [len(r.events.entries) for r in large], [len(r.events.entries) for r in small]
            ),
            "",
            None,
            "another reading of the figure's gaps, shown without a check",
        ),
        Check(
            "larger a0: more gaps of the crack-opening profile per mm at 30 kPa (median difference)",
            "1/mm",
            "> 0",
            d_profile_gaps,
            "> 0",
            d_profile_gaps["median"] is not None and d_profile_gaps["median"] > 0,
            "the gaps as openings between the surface particles (docs/drying.md)",
        ),
        Check(
            "larger a0: first gap of the crack-opening profile, median difference",
            "Pa",
            None,
            _median_difference(
                _quantity(large, "first_gap_pressure"), _quantity(small, "first_gap_pressure")
            ),
            "",
            None,
            "shown without a check",
        ),
        Check(
            "deepest notch of the front at 30 kPa, median difference (3 um minus 1.5 um)",
            "m",
            None,
            _median_difference(
                [_notch_at(r, 30e3) for r in large], [_notch_at(r, 30e3) for r in small]
            ),
            "",
            None,
            "the gaps as the arrangement pictures show them, shown without a check",
        ),
    ]


def _fig13_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    n = max(len(v) for v in runs.values())
    axes = fig.subplots(n, len(runs), squeeze=False)
    for j, (label, members) in enumerate(runs.items()):
        for i in range(n):
            ax = axes[i, j]
            if i < len(members):
                plot.arrangement(members[i].snapshots.nearest(30e3), members[i].metadata, ax=ax)
                ax.set_title(f"{label}, {ax.get_title()}", fontsize=7)
            else:
                ax.set_axis_off()
            ax.set_xlabel("")
            ax.set_ylabel("")
