"""The pieces every target shares: cases, checks and their statistics, the settings of a
call (quick, seeds, vary), the paper's scene as a scene table, and the target protocol."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .. import observables, scenefile
from ..options import MOVED_KEYS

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


#: Keys that came with the option groups, at their defaults: left out of a digest, with the
#: moved keys in their earlier tables, so that the runs stored before the groups keep their names.
_NEW_KEYS_AT_DEFAULT = {
    ("explicit", "skin_m"): 0.0,
    ("explicit", "time_step_rule"): "eq8",
    ("relaxation", "force_reference"): "initial",
}


def _digest_form(config: dict[str, Any]) -> dict[str, Any]:
    """The scene table in the layout of the scene files before the option groups (what the
    digests of stored runs were taken over)."""
    form = copy.deepcopy(config)
    for (table, key), default in _NEW_KEYS_AT_DEFAULT.items():
        if form.get(table, {}).get(key) == default:
            del form[table][key]
    for old, (table, key) in MOVED_KEYS.items():
        if key in form.get(table, {}):
            old_table, _, old_key = old.partition(".")
            form.setdefault(old_table, {})[old_key] = form[table].pop(key)
    new_tables = ("explicit", "effects", "evaporation", "front")
    return {table: keys for table, keys in form.items() if keys or table not in new_tables}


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
        config = _digest_form(self.config)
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
    config["effects"]["gravity"] = True
    config["explicit"]["damping_per_s"] = damping
    config["solver"]["scheme"] = scheme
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
