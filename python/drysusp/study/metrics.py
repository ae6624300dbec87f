"""The study's error measures: one run's outcome (:class:`Outcome`) against the reference's, on
curves taken as piecewise linear in pressure (SI: Pa, kg/m^2, s)."""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from ..observables import pressure_ordered, water_loss_at
from .plan import LOSS_PRESSURE

if TYPE_CHECKING:  # pragma: no cover
    from ..results import Run


_monotone = pressure_ordered


def max_curve_difference(
    p_ref: np.ndarray, w_ref: np.ndarray, p: np.ndarray, w: np.ndarray
) -> float:
    """Largest |water-loss difference| (kg/m^2) between two curves over their common pressure range.

    Both curves are taken as piecewise linear in pressure (Pa); the difference is evaluated at
    every pressure either curve recorded inside the common range [max of starts, min of ends],
    which is exact for piecewise-linear curves. NaN if the ranges do not overlap.
    """
    p_ref, w_ref = _monotone(np.asarray(p_ref, float), np.asarray(w_ref, float))
    p, w = _monotone(np.asarray(p, float), np.asarray(w, float))
    if len(p_ref) == 0 or len(p) == 0:
        return math.nan
    low, high = max(p_ref[0], p[0]), min(p_ref[-1], p[-1])
    if high < low:
        return math.nan
    grid = np.unique(np.concatenate([p_ref, p, [low, high]]))
    grid = grid[(grid >= low) & (grid <= high)]
    return float(np.max(np.abs(np.interp(grid, p_ref, w_ref) - np.interp(grid, p, w))))


#: Water loss (kg/m^2) when the pressure first reaches ``at`` (Pa): the observables' definition.
loss_at = water_loss_at


@dataclasses.dataclass(frozen=True)
class Outcome:
    """What one run yields for the comparison (SI: Pa, kg/m^2, s).

    ``wall_time_s`` is what the user waits (specimen generation, relaxation and drying);
    ``cpu_time_s`` the process CPU time over all threads, less disturbed by a loaded machine.
    """

    pressure: np.ndarray
    water_loss: np.ndarray
    air_entry_pressure: float
    end_pressure: float
    end_reason: str
    wall_time_s: float
    cpu_time_s: float
    steps: int
    front_evaluations: int
    relax_steps: int

    def __repr__(self) -> str:
        # One line: the curve arrays (``pressure``, ``water_loss``) are listed in full there.
        return (
            f"Outcome({len(self.pressure)} curve rows, air entry {self.air_entry_pressure / 1e3:.4g} kPa, "
            f"end {self.end_reason} at {self.end_pressure / 1e3:.4g} kPa, {self.steps} steps, "
            f"{self.wall_time_s:.1f} s)"
        )

    @classmethod
    def from_run(cls, run: Run, wall_time_s: float, cpu_time_s: float = math.nan) -> Outcome:
        c = run.curve
        air = run.events.air_entry
        end = run.events.end
        relax = run.metadata.get("relaxation") or {}
        return cls(
            pressure=np.asarray(c.pressure, float),
            water_loss=np.asarray(c.water_loss, float),
            air_entry_pressure=float(air["pressure"]) if air else math.nan,
            end_pressure=float(end["pressure"])
            if end
            else (float(c.pressure[-1]) if len(c) else math.nan),
            end_reason=str(end["reason"]) if end else "none",
            wall_time_s=float(wall_time_s),
            cpu_time_s=float(cpu_time_s),
            steps=int(c.steps[-1]) if len(c) else 0,
            front_evaluations=int(c.front_evaluations[-1]) if len(c) else 0,
            relax_steps=int(relax.get("steps", 0)),
        )


def compare(
    reference: Outcome, outcome: Outcome, loss_pressure: float = LOSS_PRESSURE
) -> dict[str, float]:
    """The four error measures of ``outcome`` against ``reference`` (signed, outcome - reference).

    ``max_water_loss_difference`` (kg/m^2, >= 0) over the common pressure range; the water loss at
    ``loss_pressure`` and its error (kg/m^2); the air-entry and end pressures and their errors
    (Pa). A quantity that one of the runs did not reach gives NaN.
    """
    w = loss_at(outcome.pressure, outcome.water_loss, loss_pressure)
    w_ref = loss_at(reference.pressure, reference.water_loss, loss_pressure)
    return {
        "max_water_loss_difference": max_curve_difference(
            reference.pressure, reference.water_loss, outcome.pressure, outcome.water_loss
        ),
        "water_loss_at_40kPa": w,
        "water_loss_at_40kPa_error": w - w_ref,
        "air_entry_pressure": outcome.air_entry_pressure,
        "air_entry_error": outcome.air_entry_pressure - reference.air_entry_pressure,
        "end_pressure": outcome.end_pressure,
        "end_pressure_error": outcome.end_pressure - reference.end_pressure,
    }
