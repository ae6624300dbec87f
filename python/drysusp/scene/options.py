"""The scene's option names, defaults and checks that several parts share (from the one table,
``drysusp.config``): the choice lists, the curing option of a scene file, the output intervals,
the physics options a restart file must match."""

from __future__ import annotations

import json
import math
from typing import Any

from .. import io
from ..config import CHOICES, CORE_DEFAULTS, OUTPUT_DEFAULTS

# The scene's default options are the core's (``_core.scene_defaults``), through drysusp.config.
_DEFAULTS = CORE_DEFAULTS
DEFAULT_RECORD_AT = tuple(_DEFAULTS["record_at"])
FRONT_UPDATES = CHOICES["front_update"]
CAPILLARY_FORCES = CHOICES["capillary_forces"]
CONTROLS = CHOICES["control"]
RELAX_METHODS = CHOICES["relax_method"]
SOLVERS = CHOICES["solver"]
#: 0.5 kg/m^2/h in kg/m^2/s, a typical laboratory drying rate.
DEFAULT_EVAPORATION_RATE = _DEFAULTS["evaporation_rate"]
#: Water added while rewetting, kg/m^2/s (fogging: a few seconds bring the pressure down).
DEFAULT_REWET_RATE = _DEFAULTS["curing_rewet_rate"]
#: Default wall time between two restart files, s.
DEFAULT_CHECKPOINT_EVERY_S = OUTPUT_DEFAULTS["checkpoint_every_s"]
#: Steps per relaxation call between two chances to write a restart file.
RELAX_BUDGET = 2000
#: Scene options that change no number: a run may resume with other values.
OUTPUT_OPTIONS = ("threads", "checkpoint_every_s", "checkpoint_every_steps", "movie_every_pa")


def unrelaxed_message(report: dict[str, Any]) -> str:
    """What a relaxation that stopped unconverged means for the run that follows it."""
    nan = float("nan")
    return (
        f"relaxation: not converged ({report.get('outcome')} after {report.get('steps')} steps, "
        f"force ratio {report.get('force_ratio', nan):.2e} against "
        f"{report.get('force_tolerance', nan):.0e}, last displacement "
        f"{report.get('displacement', nan):.2e} m against "
        f"{report.get('displacement_tolerance', nan):.0e} m): the drying starts from a state "
        "that is not relaxed; raise relax_max_steps or use relax_method='fire'"
    )


def _curing_from_table(table: dict[str, Any]) -> dict[str, Any] | None:
    """The ``curing`` option from a scene file's ``[curing]`` table: the thresholds in Pa, or,
    where ``threshold_of_entry`` is set (> 0), as fractions of the front's next entry pressure,
    or the threshold of an air-entry study (``threshold_of_study``, docs/cracking.md)."""
    if not table["enabled"]:
        return None
    relative = table["threshold_of_entry"] > 0
    threshold = table["threshold_of_entry"] if relative else table["threshold_Pa"]
    if table["threshold_of_study"]:
        if relative:
            raise ValueError(
                "curing.threshold_of_study: give it or curing.threshold_of_entry, not both"
            )
        threshold = io.curing_threshold_of_study(table["threshold_of_study"])
        if not threshold > table["rewet_to_Pa"]:
            raise ValueError(
                f"curing.threshold_of_study: the study's {threshold:.6g} Pa is not above "
                f"curing.rewet_to_Pa = {table['rewet_to_Pa']:.6g} Pa"
            )
    return {
        "threshold": threshold,
        "rewet_to": table["rewet_to_of_entry"] if relative else table["rewet_to_Pa"],
        "rewet_rate": table["rewet_rate_kg_per_m2_s"],
        "relative_to_entry": relative,
    }


def _physics_options(options: dict[str, Any]) -> dict[str, Any]:
    """The options that decide the numbers, as JSON would return them."""
    kept = {k: v for k, v in options.items() if k not in OUTPUT_OPTIONS}
    return dict(json.loads(json.dumps(kept)))


def _optional_interval(name: str, value: Any, unit: str) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
        raise ValueError(
            f"{name}: must be None or a finite number >= 0 {unit} (0 = off), got {value!r}"
        )
    if not math.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return float(value) if value > 0 else None
