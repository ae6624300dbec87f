"""Reproduce the paper: each figure and table run at the paper's settings, side by side with the
published values.

``drysusp reproduce TARGET --out DIR [--seeds N] [--quick] [--workers N | --scheduler ADDR]``
and :func:`run` do the same. A target is one of :data:`TARGETS` or ``all``. Each target plans
*cases* (one scene table each: specimen, material, solver, drying), runs every case over its
seeds through the ensemble runner (:mod:`drysusp.ensemble`, one Dask cluster for the whole
call), and writes into ``DIR/<target>/``:

- ``data.csv``: one row per member (case, seed, the quantities of :mod:`drysusp.observables`);
- ``figure.png``: the paper's layout, with the published values drawn in where it gives numbers;
- ``verdict.json``: each checked quantity with the paper's value, ours (median, min, max, the
  values), the tolerance and pass/fail; ``"pass": null`` marks a quantity shown without a check.

and ``DIR/report.md``, every verdict in the directory on one page (:func:`report`).

The runs live in ``DIR/runs/<label>-<digest>/`` (an ensemble directory each; the digest is that
of the scene table and seeds), shared by every case of the same scene and seeds whatever its
label, and resumed when the call is repeated: a killed
reproduction loses at most the members that were running. The cases of all the call's targets
run side by side, the costliest first; each target's files are written as soon as its own
cases have finished.

``--quick`` shrinks every specimen (0.2 or 0.4 mm x about 0.1 mm), ramps ten times faster and
runs fewer seeds, to check the machinery (files, schema, figure), not the physics: its verdicts
are not the paper's test.

The physics runs in the Rust engine; this module plans scenes and reads results.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import hashlib
import json
import math
import os
import pathlib
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np

from . import io, observables, plot, scenefile

kPa = 1e3

#: Fig. 4's panels, Pa.
FIG4_PRESSURES = [0, 4e3, 10e3, 15e3, 20e3, 25e3, 30e3, 35e3, 40e3, 45e3, 50e3, 54e3, 55e3, 56e3]
#: Fig. 12's panels, Pa.
FIG12_PRESSURES = [0, 20e3, 35e3, 45e3, 50e3]

#: Table 1: height (mm) -> (film um, total water loss at 40 kPa, without the film), kg/m^2.
TABLE_1 = {
    0.1: (25, 0.0293, 0.0043),
    0.2: (50, 0.0578, 0.0078),
    0.3: (75, 0.0870, 0.0120),
    0.4: (100, 0.1158, 0.0158),
}
#: Table 1's linear extrapolation without the film, height mm -> kg/m^2.
TABLE_1_EXTRAPOLATED = {40: 1.5483, 60: 2.3223, 100: 3.8703}


class ReproduceError(ValueError):
    """A reproduction's input is invalid; the message names the parameter."""


@dataclasses.dataclass
class Case:
    """One scene of a target, run over ``seeds``."""

    label: str
    config: dict[str, Any]
    seeds: list[int]
    #: A target's checks need a finished member of this case (the implicit scheme's may fail:
    #: its checks then fail and the others stand).
    required: bool = True

    @property
    def digest(self) -> str:
        """What the runs depend on, the scene table and the seeds, not the label."""
        # The implicit scheme's options do not touch an explicit run: left out of its digest, so
        # new implicit options do not orphan the stored explicit runs.
        config = dict(self.config)
        if config.get("solver", {}).get("scheme") == "explicit":
            config.pop("implicit", None)
        text = json.dumps([config, self.seeds], sort_keys=True)
        return hashlib.sha1(text.encode()).hexdigest()[:10]

    @property
    def key(self) -> str:
        slug = "".join(ch if ch.isalnum() or ch in "-._" else "_" for ch in self.label)
        return f"{slug}-{self.digest}"


@dataclasses.dataclass
class Check:
    """One quantity of a verdict."""

    name: str
    unit: str
    paper: Any
    ours: dict[str, Any]
    tolerance: str
    passed: bool | None
    note: str = ""

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "unit": self.unit,
            "paper": self.paper,
            "ours": self.ours,
            "tolerance": self.tolerance,
            "pass": None if self.passed is None else bool(self.passed),
            "note": self.note,
        }


def _none_if_nan(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _stats(values: Sequence[float]) -> dict[str, Any]:
    v = np.asarray([x for x in values if x is not None], dtype=np.float64)
    f = v[np.isfinite(v)]
    out: dict[str, Any] = {"values": [float(x) if math.isfinite(x) else None for x in v]}
    out["n"] = int(len(f))
    out["not_reached"] = int(len(v) - len(f))
    if len(f):
        out.update(
            median=float(np.median(f)),
            min=float(f.min()),
            max=float(f.max()),
            cv=_none_if_nan(observables.coefficient_of_variation(f)),
        )
    else:
        out.update(median=None, min=None, max=None, cv=None)
    return out


def _within(stats: dict[str, Any], paper: float, tol: float, relative: bool) -> bool:
    m = stats.get("median")
    # A quantity a run never reached counts as missing: over half missing fails.
    if m is None or stats["not_reached"] > stats["n"]:
        return False
    return abs(m - paper) <= (tol * abs(paper) if relative else tol)


# --- scenes -------------------------------------------------------------------------------------


def _scene(
    width: float = 1e-3,
    height: float = 0.2e-3,
    psd: str = "4-32",
    content: float = 0.5,
    film: float = 50e-6,
    p_max: float = 100e3,
    damping: float = 1e5,
    rate: float = 1e8,
    a0: float | None = None,
    scheme: str = "explicit",
    record_at: Sequence[float] = (),
) -> dict[str, Any]:
    """The paper's scene (gravity with buoyancy on, section 2.2) with the given changes."""
    config = scenefile.default()
    config["specimen"].update(width_m=width, height_m=height, psd=psd, content=content, film_m=film)
    config["solver"].update(gravity=True, damping_per_s=damping, scheme=scheme)
    config["drying"].update(p_max_Pa=p_max, rate_Pa_per_s=rate, record_at_Pa=list(record_at))
    if a0 is not None:
        config["material"]["equilibrium_distance"] = a0
    return scenefile.validate(config)


def _quicken(config: dict[str, Any]) -> None:
    """The machinery check's shortcuts: a ten times faster ramp, a shorter relaxation and fewer
    implicit iterations (its numbers are not the paper's test)."""
    config["drying"]["rate_Pa_per_s"] *= 10
    config["relaxation"]["max_steps"] = min(config["relaxation"]["max_steps"], 20_000)
    config["implicit"]["max_iterations"] = min(config["implicit"]["max_iterations"], 30)


@dataclasses.dataclass
class Settings:
    quick: bool
    seeds: int | None
    #: Scene-file values every case takes instead of the paper's (:func:`parse_vary`).
    vary: dict[str, Any] = dataclasses.field(default_factory=dict)

    def seeds_for(self, paper: int) -> list[int]:
        n = self.seeds if self.seeds is not None else (min(paper, 2) if self.quick else paper)
        return list(range(1, n + 1))

    def size(self, width: float, height: float) -> tuple[float, float, float]:
        """(width, height, film) m: the paper's, or the quick stand-in (film = height / 4)."""
        if not self.quick:
            return width, height, height / 4
        w = 0.2e-3 * (2.0 if width > 1.5e-3 else 1.0)
        h = 0.1e-3 * height / 0.2e-3
        return w, h, h / 4

    def p_max(self, paper: float) -> float:
        return min(paper, 60e3) if self.quick else paper


# --- targets ------------------------------------------------------------------------------------

Runs = dict[str, list[Any]]  # case label -> the finished members' runs, in seed order


@dataclasses.dataclass
class Target:
    name: str
    caption: str
    plan: Callable[[Settings], list[Case]]
    checks: Callable[[Runs, Settings], list[Check]]
    draw: Callable[[Runs, list[Check], Any], None]


def _seed(run: Any) -> int:
    return int(run.metadata["specimen"]["seed"])


def _quantity(runs: Sequence[Any], name: str) -> list[float]:
    return [observables.summary(r)[name] for r in runs]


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


# Fig. 11 and 12: particle size distributions at 1 mm.

PSDS = {"4-32": 50e-6, "2-32": 40e-6, "2-64": 50e-6}


def _fig11_plan(s: Settings) -> list[Case]:
    cases = []
    for psd, film in PSDS.items():
        w, h, _ = s.size(1e-3, 0.2e-3)
        f = film * h / 0.2e-3
        cases.append(
            Case(
                f"PSD {psd}",
                _scene(w, h, psd=psd, film=f, p_max=s.p_max(60e3), record_at=FIG12_PRESSURES),
                s.seeds_for(5),
            )
        )
    return cases


def _fig11_checks(runs: Runs, s: Settings) -> list[Check]:
    loss = {k: _stats(_quantity(v, "water_loss_at_40kPa")) for k, v in runs.items()}
    out = []
    for fine in ("PSD 2-32", "PSD 2-64"):
        a, b = loss[fine]["median"], loss["PSD 4-32"]["median"]
        d = _stats([] if a is None or b is None else [a - b])
        out.append(
            Check(
                f"smaller d_min steeper: water loss at 40 kPa, {fine} below 4-32",
                "kg/m^2",
                "< 0",
                d,
                "median difference < 0",
                d["median"] is not None and d["median"] < 0,
            )
        )
    entry = {k: _stats(_quantity(v, "air_entry_pressure")) for k, v in runs.items()}
    for k, e in entry.items():
        out.append(
            Check(
                f"first air entry, {k}",
                "Pa",
                None,
                e,
                "",
                None,
                "the paper finds no clear trend with the PSD (Fig. 12)",
            )
        )
    return out


def _fig11_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    ax = fig.subplots()
    plot.curve_groups(runs, ax)
    ax.set_title("Fig. 11: particle size distributions, W = 1 mm, H = 0.2 mm")


def _fig12_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    axes = fig.subplots(len(FIG12_PRESSURES), len(runs), squeeze=False)
    for j, (label, members) in enumerate(runs.items()):
        run = members[0]
        for i, p in enumerate(FIG12_PRESSURES):
            ax = axes[i, j]
            plot.arrangement(run.snapshots.nearest(p), run.metadata, ax=ax)
            ax.set_title(f"{label}, {ax.get_title()}", fontsize=7)
            ax.set_xlabel("")
            ax.set_ylabel("")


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


TARGETS: dict[str, Target] = {
    t.name: t
    for t in (
        Target(
            "table1",
            "Table 1: water loss at 40 kPa for specimen heights 0.1-0.4 mm (W = 1 mm)",
            _table1_plan,
            _table1_checks,
            _table1_draw,
        ),
        Target(
            "fig4",
            "Fig. 4: capillary pressure build-up, W = 2 mm, H = 0.2 mm, 4-32 um: "
            "local breach at about 35 kPa, air at the bottom at about 56 kPa",
            _fig4_plan,
            _fig4_checks,
            _fig4_draw,
        ),
        Target(
            "fig7",
            "Fig. 7: curves for four seeds at W = 1 mm and four at 2 mm, H = 0.2 mm",
            _fig7_plan,
            _fig7_checks,
            _fig7_draw,
        ),
        Target(
            "fig8",
            "Fig. 8: solution schemes and damping, W = 1 mm, H = 0.2 mm",
            _fig8_plan,
            _fig8_checks,
            _fig8_draw,
        ),
        Target(
            "fig9",
            "Fig. 9: curves for specimen heights 0.1-0.4 mm (the runs of Table 1)",
            _table1_plan,
            _table1_checks,
            _table1_draw,
        ),
        Target(
            "fig11",
            "Fig. 11: curves for three particle size distributions, W = 1 mm",
            _fig11_plan,
            _fig11_checks,
            _fig11_draw,
        ),
        Target(
            "fig12",
            "Fig. 12: arrangements at 0-50 kPa for three particle size distributions",
            _fig11_plan,
            _fig11_checks,
            _fig12_draw,
        ),
        Target(
            "fig13",
            "Fig. 13: arrangements at 30 kPa, a0 1.5 um (50 %) and 3 um (40 %), 2e4 kPa/s",
            _fig13_plan,
            _fig13_checks,
            _fig13_draw,
        ),
        Target(
            "fig14",
            "Fig. 14: curves for a0 1.5 and 3 um, W = 2 mm, 50 %",
            _fig14_plan,
            _fig14_checks,
            _fig14_draw,
        ),
        Target(
            "height",
            "Beyond the paper: H = 0.2-2 mm, the linearity behind Table 1's extrapolation",
            _height_plan,
            _height_checks,
            _height_draw,
        ),
    )
}


# --- running ------------------------------------------------------------------------------------


def _cost_estimate(config: Mapping[str, Any]) -> float:
    """A member's rough cost, only to order the cases (longest first): the specimen's area times
    the ramp's pseudo-time, a hundred times more for the implicit scheme (docs/implicit.md: one
    implicit run costs 50-100 explicit ones)."""
    specimen, drying = config["specimen"], config["drying"]
    ramp = drying["p_max_Pa"] / drying["rate_Pa_per_s"]
    scheme = 100.0 if config["solver"]["scheme"] == "implicit" else 1.0
    return specimen["width_m"] * specimen["height_m"] * ramp * scheme


def _runs_directory(case: Case, out: pathlib.Path) -> pathlib.Path:
    """Where a case runs: ``out/runs/<label>-<digest>``, or the directory of the same scene and
    seeds under another label where there is one (two targets that plan one scene under two
    names, like Table 1's H = 0.2 mm and Fig. 8's explicit alpha = 1e5, run it once)."""
    existing = sorted(d for d in (out / "runs").glob(f"*-{case.digest}") if d.is_dir())
    return existing[0] if existing else out / "runs" / case.key


def _run_case(
    case: Case, directory: pathlib.Path, scheduler: str, progress: bool, priority: int = 0
) -> tuple[list[Any], list[str]]:
    """One case's finished members' runs, in seed order, and the other members' messages."""
    from . import results
    from .ensemble import ensemble

    ens = ensemble(
        case.config,
        seeds=case.seeds,
        out=directory,
        scheduler=scheduler,
        resume=True,
        progress=progress,
        plots=False,
        priority=priority,
    )
    members, failed = [], []
    for row in ens.rows:
        path = directory / "members" / row["id"]
        if row["status"] == "finished" and (path / "metadata.json").exists():
            members.append(results.load(path))
        else:
            failed.append(f"{row['id']}: {row['status']} {row.get('message', '')}".strip())
    return members, failed


def _run_plans(
    plans: dict[str, list[Case]], out: pathlib.Path, scheduler: str, progress: bool
) -> Iterator[tuple[str, Runs, dict[str, list[str]], dict[str, pathlib.Path]]]:
    """Runs the cases of every target together; yields ``(target, runs, failures,
    directories)`` (each by case label) as soon as a target's cases have all finished.

    Each distinct scene and seeds (targets that share one run it once, under whichever label
    comes first) has a driver thread, and every member goes to the one cluster. The costliest
    cases' members have the highest priority (:func:`_cost_estimate`), so the long ones do not
    start last and leave workers idle at the end; a target of many one-seed cases, like the
    height study, keeps every worker busy."""
    import queue
    import threading

    unique: dict[str, Case] = {}
    for cases in plans.values():
        for case in cases:
            unique.setdefault(case.digest, case)
    directory = {d: _runs_directory(case, out) for d, case in unique.items()}
    order = sorted(unique, key=lambda d: _cost_estimate(unique[d].config))
    priority = {d: rank for rank, d in enumerate(order)}
    done: queue.Queue[tuple[str, Any]] = queue.Queue()

    def work(d: str) -> None:
        try:
            outcome: Any = _run_case(unique[d], directory[d], scheduler, progress, priority[d])
        except BaseException as exc:  # handed to the main thread below
            outcome = exc
        done.put((d, outcome))

    # Daemon threads: on Ctrl-C the main thread leaves at once; the members that finished have
    # their files and markers already, and a repeated call resumes from there.
    for d in reversed(order):
        threading.Thread(target=work, args=(d,), daemon=True).start()
    outcomes: dict[str, tuple[list[Any], list[str]]] = {}
    waiting = dict(plans)
    while waiting:
        for name in [n for n, cases in waiting.items() if all(c.digest in outcomes for c in cases)]:
            cases = waiting.pop(name)
            yield (
                name,
                {c.label: outcomes[c.digest][0] for c in cases},
                {c.label: outcomes[c.digest][1] for c in cases},
                {c.label: directory[c.digest] for c in cases},
            )
        if not waiting:
            break
        try:
            d, outcome = done.get(timeout=0.5)  # a timeout, so that Ctrl-C is seen
        except queue.Empty:
            continue
        if isinstance(outcome, BaseException):
            raise outcome
        outcomes[d] = outcome


def _write_data(path: pathlib.Path, runs: dict[str, list[Any]]) -> None:
    rows = []
    for label, members in runs.items():
        for run in members:
            row = {"case": label, "seed": (run.metadata.get("specimen") or {}).get("seed")}
            row.update(observables.summary(run))
            rows.append(row)
    units = {
        "water_loss_at_40kPa": "kg/m^2",
        "water_loss_without_film_at_40kPa": "kg/m^2",
        "d_max": "m",
    }
    names = list(rows[0]) if rows else ["case", "seed"]
    header = [
        f"{n} [{units.get(n, 'Pa' if n.endswith('pressure') else '')}]".replace(" []", "")
        for n in names
    ]
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([r[n] for n in names])


#: Figure size (inches) of the targets whose panels are arrangements; the others are (8, 6).
FIGURE_SIZES = {"fig4": (8.0, 12.0), "fig12": (10.0, 6.5), "fig13": (8.0, 12.0)}


def _verdict(
    name: str,
    cases: list[Case],
    runs: Runs,
    failures: dict[str, list[str]],
    directories: dict[str, pathlib.Path],
    settings: Settings,
    root: pathlib.Path,
    wall: float,
) -> dict[str, Any]:
    """A target's checks, data, figure and verdict from its finished runs; returns the verdict."""
    import matplotlib

    target = TARGETS[name]
    where = root / name
    where.mkdir(parents=True, exist_ok=True)
    required = {c.label for c in cases if c.required}
    missing = [label for label, members in runs.items() if not members and label in required]
    checks = (
        target.checks(runs, settings)
        if not missing
        else [Check("runs", "1", None, {}, "", False, f"no finished member in {missing}")]
    )
    _write_data(where / "data.csv", runs)
    figure = None
    if not missing:
        import matplotlib.figure

        fig = matplotlib.figure.Figure(figsize=FIGURE_SIZES.get(name, (8.0, 6.0)))
        target.draw(runs, checks, fig)
        fig.suptitle(target.caption, fontsize=8)
        fig.tight_layout()
        figure = where / "figure.png"
        fig.savefig(figure, dpi=110)
    checked = [c.passed for c in checks if c.passed is not None]
    verdict = {
        "kind": "drysusp-reproduction",
        "format_version": 1,
        "target": name,
        "caption": target.caption,
        "quick": settings.quick,
        "vary": settings.vary,
        "cases": [
            {
                "label": c.label,
                "seeds": c.seeds,
                "runs": directories[c.label].relative_to(root).as_posix(),
                "finished": len(runs[c.label]),
                "not_finished": failures[c.label],
            }
            for c in cases
        ],
        "checks": [c.to_json() for c in checks],
        "pass": bool(checked) and all(checked),
        "figure": figure.name if figure else None,
        # From the start of the call: in ``all`` the targets' cases run side by side.
        "wall_time_s": wall,
        "matplotlib": matplotlib.__version__,
    }
    # Plain JSON types (numpy scalars become floats and bools) for the caller and the file alike.
    verdict = json.loads(json.dumps(verdict, default=io.json_default))
    io.write_json(where / "verdict.json", verdict)
    return verdict


def parse_vary(vary: Mapping[str, Any] | Sequence[str] | None) -> dict[str, Any]:
    """Scene-file values that every case of a reproduction takes instead of its own, from
    ``{"material.friction": 0.3}`` or CLI items ``["material.friction=0.3", ...]`` (one value
    per key, typed by the scene schema as a grid axis is)."""
    from .ensemble import EnsembleError, parse_grid

    if not vary:
        return {}
    if isinstance(vary, str):
        vary = [vary]
    try:
        if isinstance(vary, Mapping):
            grid = parse_grid({k: [v] for k, v in vary.items()})
        else:
            grid = parse_grid(list(vary))
    except EnsembleError as exc:
        raise ReproduceError(f"vary: {str(exc).removeprefix('grid ')}") from None
    for key, values in grid.items():
        if len(values) != 1:
            raise ReproduceError(f"vary {key}: one value per key, got {values!r}")
    return {key: values[0] for key, values in grid.items()}


def _apply_vary(config: dict[str, Any], vary: Mapping[str, Any]) -> None:
    for key, value in vary.items():
        table, _, name = key.partition(".")
        config.setdefault(table, {})[name] = value
    scenefile.validate(config)


def _run_targets(
    names: list[str],
    out: str | os.PathLike[str],
    seeds: int | None,
    quick: bool,
    scheduler: str,
    progress: bool,
    vary: Mapping[str, Any] | None = None,
) -> dict[str, dict[str, Any]]:
    settings = Settings(quick=quick, seeds=seeds, vary=dict(vary or {}))
    root = pathlib.Path(out)
    started = time.perf_counter()
    plans = {}
    for name in names:
        plans[name] = TARGETS[name].plan(settings)
        for case in plans[name]:
            if quick:
                _quicken(case.config)
            if settings.vary:
                try:
                    _apply_vary(case.config, settings.vary)
                except scenefile.SceneError as exc:
                    raise ReproduceError(f"vary: {exc}") from None
    verdicts = {}
    for name, runs, failures, directories in _run_plans(plans, root, scheduler, progress):
        wall = time.perf_counter() - started
        verdicts[name] = _verdict(
            name, plans[name], runs, failures, directories, settings, root, wall
        )
        write_report(root)
        if progress:
            v = verdicts[name]
            print(
                f"reproduce {name}: {'pass' if v['pass'] else 'FAIL'} ({wall:.0f} s into the call)",
                file=sys.stderr,
            )
    return {name: verdicts[name] for name in names}


def run_target(
    name: str,
    out: str | os.PathLike[str],
    *,
    seeds: int | None = None,
    quick: bool = False,
    scheduler: str,
    progress: bool = True,
    vary: Mapping[str, Any] | Sequence[str] | None = None,
) -> dict[str, Any]:
    """Runs one target on the cluster at ``scheduler`` and writes its files; returns the verdict."""
    if name not in TARGETS:
        raise ReproduceError(f"target: expected one of {', '.join(TARGETS)} or all, got {name!r}")
    return _run_targets([name], out, seeds, quick, scheduler, progress, parse_vary(vary))[name]


def run(
    target: str,
    out: str | os.PathLike[str],
    *,
    seeds: int | None = None,
    quick: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    vary: Mapping[str, Any] | Sequence[str] | None = None,
) -> dict[str, dict[str, Any]]:
    """Runs ``target`` (a name of :data:`TARGETS`, or ``"all"``) into ``out``; returns the
    verdicts by target. ``seeds``: members per case (default: the paper's count, 1-2 with
    ``quick``); ``workers``: processes of the local cluster (default one per core);
    ``scheduler``: an existing Dask cluster instead; ``vary``: scene-file values every case
    takes instead of the paper's, e.g. ``{"material.friction": 0.3}`` (a sensitivity study: its
    verdicts say how the paper's reading fares under the change, docs/reproduction.md)."""
    vary = parse_vary(vary)
    names = list(TARGETS) if target == "all" else [target]
    for n in names:
        if n not in TARGETS:
            raise ReproduceError(f"target: expected one of {', '.join(TARGETS)} or all, got {n!r}")
    if seeds is not None and (isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1):
        raise ReproduceError(f"seeds: must be an integer >= 1, got {seeds!r}")
    if workers is not None and scheduler is not None:
        raise ReproduceError("workers: give either workers or scheduler, not both")
    cluster = None
    if scheduler is None:
        from .ensemble import Cluster, available_cores

        # The ensemble runner's local cluster, started once: every case's ensemble joins it.
        cluster = Cluster(workers, None, available_cores(), None)
        scheduler = cluster.cluster.scheduler_address
    try:
        return _run_targets(names, out, seeds, quick, scheduler, progress, vary)
    finally:
        if cluster is not None:
            cluster.close()


def table(verdict: dict[str, Any]) -> str:
    """A verdict as Markdown rows: quantity | paper | ours (median, range) | tolerance | verdict."""

    def fmt(v: Any, unit: str) -> str:
        if v is None:
            return "-"
        if isinstance(v, str):
            return v
        if unit == "Pa":
            return f"{v / kPa:.3g} kPa"
        if unit == "m":
            return f"{v * 1e6:.3g} um"
        return f"{v:.4g}"

    lines = [
        "| quantity | paper | ours: median (min-max, n) | tolerance | verdict |",
        "|---|---|---|---|---|",
    ]
    for c in verdict["checks"]:
        o = c["ours"]
        rng = ""
        if o.get("min") is not None and o.get("n", 0) > 1:
            rng = f" ({fmt(o['min'], c['unit'])}-{fmt(o['max'], c['unit'])}, n={o['n']})"
        if o.get("not_reached"):
            rng += f", {o['not_reached']} not reached"
        verdict_text = {True: "pass", False: "**fail**", None: "shown"}[c["pass"]]
        lines.append(
            f"| {c['name']} | {fmt(c['paper'], c['unit'])} | "
            f"{fmt(o.get('median'), c['unit'])}{rng} | {c['tolerance'] or '-'} | {verdict_text} |"
        )
    return "\n".join(lines)


def _vary_note(verdict: Mapping[str, Any]) -> str:
    vary = verdict.get("vary") or {}
    return " (" + ", ".join(f"{k} = {v}" for k, v in vary.items()) + ")" if vary else ""


def report(out: str | os.PathLike[str]) -> str:
    """Every verdict in ``out`` (the targets in :data:`TARGETS` order) as one Markdown page: a
    summary row per target, then its caption, figure and :func:`table`."""
    root = pathlib.Path(out)
    verdicts = [
        json.loads(path.read_text(encoding="utf-8"))
        for path in (root / name / "verdict.json" for name in TARGETS)
        if path.exists()
    ]
    lines = [
        f"# drysusp reproduce: {root.name}",
        "",
        "| target | verdict | checks passed / failed / shown | members finished | "
        "wall time from the call's start |",
        "|---|---|---|---|---|",
    ]
    for v in verdicts:
        checks = [c["pass"] for c in v["checks"]]
        members = sum(c["finished"] for c in v["cases"])
        planned = sum(len(c["seeds"]) for c in v["cases"])
        lines.append(
            f"| {v['target']}{' (quick)' if v['quick'] else ''}{_vary_note(v)} | "
            f"{'pass' if v['pass'] else '**fail**'} | "
            f"{checks.count(True)} / {checks.count(False)} / {checks.count(None)} | "
            f"{members} of {planned} | {v['wall_time_s']:.0f} s |"
        )
    for v in verdicts:
        lines += ["", f"## {v['target']}{_vary_note(v)}: {v['caption']}", ""]
        if v["figure"]:
            lines += [f"![{v['target']}]({v['target']}/{v['figure']})", ""]
        lines.append(table(v))
    return "\n".join(lines) + "\n"


def write_report(out: str | os.PathLike[str]) -> pathlib.Path:
    """Writes :func:`report` to ``out/report.md`` (each call that finishes a target rewrites it)."""
    path = pathlib.Path(out) / "report.md"
    io.write_text(path, report(out))  # atomic: a killed call leaves the former report whole
    return path


def add_cli(subparsers: Any) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "reproduce",
        help="run a figure or table of the paper and set it beside the published values",
        description=(
            "Runs the paper's settings for TARGET through the ensemble runner and writes "
            "DIR/<target>/{data.csv,figure.png,verdict.json} and DIR/report.md "
            "(docs/reproduction.md)."
        ),
    )
    p.add_argument("target", choices=[*TARGETS, "all"])
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--seeds",
        type=int,
        default=None,
        help="members per case (default: the paper's count; 1-2 with --quick)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="small specimens: checks the machinery, not the physics",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, default=None, help="local worker processes")
    g.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a scene-file value every case takes instead of the paper's, e.g. "
        "material.friction=0.3 or drying.capillary_forces=full (repeatable)",
    )
    p.add_argument("--no-progress", action="store_true")
    return p


def cli(args: argparse.Namespace) -> int:
    try:
        verdicts = run(
            args.target,
            args.out,
            seeds=args.seeds,
            quick=args.quick,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.no_progress,
            vary=args.vary,
        )
    except (ReproduceError, scenefile.SceneError) as exc:
        print(f"drysusp reproduce: {exc}", file=sys.stderr)
        return 2
    for name, v in verdicts.items():
        print(f"## {name}: {v['caption']}\n\n{table(v)}\n")
    return 0


__all__ = [
    "TARGETS",
    "Case",
    "Check",
    "ReproduceError",
    "report",
    "run",
    "parse_vary",
    "run_target",
    "table",
    "write_report",
]
