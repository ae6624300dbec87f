"""The quantities the paper reads off a drying run, each with a stated construction.

All take and return SI units (Pa, kg/m^2, m). NaN means "not reached in this run".

- ``water_loss_at(curve, p)``: the water loss when the pressure first reaches ``p`` (Table 1
  reads it at 40 kPa, with and without the bleeding film).
- ``knee_pressure(curve)``: where the curve leaves its consolidated branch (Fig. 7: "a
  progressively increasing branch up to about 30 kPa and a rather linear branch at higher
  pressure"). Construction: a straight line w = a + b p is fitted (least squares) to the rows
  with ``fit[0] <= p <= fit[1]`` (default 40-55 kPa, above the knee the paper reports and below
  its end); going down from ``fit[0]``, the knee is the highest pressure at which the curve's
  water loss differs from the line by ``departure`` (default 2 %) of the line's water loss at
  ``fit[0]``, interpolated linearly between rows.
- ``breach_pressure(curve, depth)``: the first pressure at which the front's deepest notch is
  at least ``depth`` below its mean surface level (the local breach of Fig. 4; the runs record
  the notch depth every curve row, and their ``events.breach`` uses one largest particle
  diameter).
- ``opening_rate(curve, from_pressure)``: how fast the largest crack opening grows with the
  pressure after ``from_pressure`` (m/Pa): the least-squares slope of ``crack_opening`` against
  the pressure over the rows from ``from_pressure`` to the run's highest pressure (the paper's
  "this breach is later widened", read after the first gap).
- ``summary(run)``: all of them for one run, with air entry, crack, end, the first gap and the
  first deep gap of the crack-opening profile, the crack opening, gaps, K0 of the top band and
  the widest throat at ``CRACK_PRESSURE``, and the particles above the rim.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

#: The pressure at which Table 1 reads the water loss, Pa.
LOSS_PRESSURE = 40e3
#: The knee construction's fit window (Pa) and departure (fraction).
KNEE_FIT = (40e3, 55e3)
KNEE_DEPARTURE = 0.02
#: The pressure at which the crack observables are read (the paper's Fig. 13 pictures), Pa.
CRACK_PRESSURE = 30e3


def _rising(pressure: np.ndarray) -> np.ndarray:
    """Indices of the rows at which the pressure first reaches a new maximum."""
    p = np.asarray(pressure, dtype=np.float64)
    if len(p) == 0:
        return np.zeros(0, dtype=int)
    best = np.maximum.accumulate(p)
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = p[1:] > best[:-1]
    return np.nonzero(keep)[0]


def value_at(pressure: np.ndarray, values: np.ndarray, at: float) -> float:
    """A curve column (``values``, its own unit) when ``pressure`` (Pa) first reaches ``at`` (Pa),
    linear between rows; NaN if it never does."""
    p = np.asarray(pressure, dtype=np.float64)
    w = np.asarray(values, dtype=np.float64)
    reached = np.nonzero(p >= at)[0]
    if len(reached) == 0:
        return math.nan
    k = int(reached[0])
    if k == 0 or p[k] == at:
        return float(w[k])
    return float(w[k - 1] + (at - p[k - 1]) / (p[k] - p[k - 1]) * (w[k] - w[k - 1]))


def water_loss_at(pressure: np.ndarray, water_loss: np.ndarray, at: float) -> float:
    """Water loss (kg/m^2) when ``pressure`` (Pa) first reaches ``at`` (Pa), linear between rows;
    NaN if it never does."""
    return value_at(pressure, water_loss, at)


#: The per-run quantities an ensemble summarises (name, unit): keys of :func:`summary`.
SUMMARY_QUANTITIES: tuple[tuple[str, str], ...] = (
    ("water_loss_at_40kPa", "kg/m^2"),
    ("breach_pressure", "Pa"),
    ("knee_pressure", "Pa"),
    ("air_entry_pressure", "Pa"),
    ("crack_pressure", "Pa"),
    ("end_pressure", "Pa"),
)


def is_finite_number(value: Any) -> bool:
    """A finite int or float (not a bool, not None): a value a statistic counts."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def pressure_ordered(pressure: np.ndarray, loss: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A curve's rows sorted by pressure (stable), a repeated pressure keeping its last value:
    the curve as a function of pressure, for comparing and drawing curves."""
    pressure, loss = np.asarray(pressure, float), np.asarray(loss, float)
    if len(pressure) == 0:
        return pressure, loss
    order = np.argsort(pressure, kind="stable")
    p, w = pressure[order], loss[order]
    keep = np.append(p[1:] != p[:-1], True)
    return p[keep], w[keep]


def coefficient_of_variation(values: Any) -> float:
    """Sample standard deviation (n - 1) over |mean| of the finite ``values``; NaN for fewer than
    two or a zero mean. The one definition the ensembles and the reproductions use."""
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if len(v) < 2:
        return math.nan
    mean = float(np.mean(v))
    return float(np.std(v, ddof=1) / abs(mean)) if mean != 0 else math.nan


def knee_pressure(
    pressure: np.ndarray,
    water_loss: np.ndarray,
    fit: tuple[float, float] = KNEE_FIT,
    departure: float = KNEE_DEPARTURE,
) -> float:
    """The knee of the pressure - water-loss curve (Pa; the construction in the module text).

    NaN when the curve does not reach ``fit[1]``, has fewer than three rows in the window, or
    never leaves the line below ``fit[0]``.
    """
    lo, hi = fit
    if not (0 < lo < hi) or not (departure > 0):
        raise ValueError(
            f"fit, departure: need 0 < fit[0] < fit[1] and departure > 0, got {fit}, {departure}"
        )
    rows = _rising(pressure)
    p = np.asarray(pressure, dtype=np.float64)[rows]
    w = np.asarray(water_loss, dtype=np.float64)[rows]
    window = (p >= lo) & (p <= hi)
    if len(p) == 0 or p[-1] < hi or window.sum() < 3:
        return math.nan
    b, a = np.polyfit(p[window], w[window], 1)
    scale = departure * abs(a + b * lo)
    below = np.nonzero(p < lo)[0][::-1]
    prev_p, prev_gap = lo, 0.0
    for k in below:
        gap = abs(w[k] - (a + b * p[k]))
        if gap >= scale:
            # Between this row and the one above it the departure crossed `scale`.
            t = (scale - prev_gap) / (gap - prev_gap) if gap > prev_gap else 1.0
            return float(prev_p + t * (p[k] - prev_p))
        prev_p, prev_gap = float(p[k]), gap
    return math.nan


def breach_pressure(pressure: np.ndarray, notch_depth: np.ndarray, depth: float) -> float:
    """The first pressure (Pa) at which ``notch_depth`` (m) reaches ``depth`` (m); NaN if never."""
    if not (depth > 0):
        raise ValueError(f"depth: must be > 0 m, got {depth}")
    d = np.asarray(notch_depth, dtype=np.float64)
    hit = np.nonzero(d >= depth)[0]
    return float(np.asarray(pressure)[hit[0]]) if len(hit) else math.nan


def count_at(pressure: np.ndarray, counts: np.ndarray, at: float) -> float:
    """A count column (gaps, entries) at the first row whose pressure reaches ``at`` (Pa), not
    interpolated; NaN if none does (or in a file written before the column existed)."""
    reached = np.nonzero(np.asarray(pressure, dtype=np.float64) >= at)[0]
    return float(np.asarray(counts, dtype=np.float64)[reached[0]]) if len(reached) else math.nan


def opening_rate(pressure: np.ndarray, crack_opening: np.ndarray, from_pressure: float) -> float:
    """Least-squares slope (m/Pa) of ``crack_opening`` (m) against ``pressure`` (Pa) over the rows
    at or above ``from_pressure`` where the pressure is still rising; NaN with fewer than two such
    rows or a NaN ``from_pressure``."""
    if not math.isfinite(from_pressure):
        return math.nan
    keep = _rising(pressure)
    p = np.asarray(pressure, dtype=np.float64)[keep]
    w = np.asarray(crack_opening, dtype=np.float64)[keep]
    sel = (p >= from_pressure) & np.isfinite(w)
    if np.count_nonzero(sel) < 2 or np.ptp(p[sel]) == 0:
        return math.nan
    return float(np.polyfit(p[sel], w[sel], 1)[0])


def _pressure(event: Any) -> float:
    return float(event["pressure"]) if event else math.nan


def summary(run: Any) -> dict[str, Any]:
    """The paper's quantities of one run (a :class:`drysusp.results.Run`), SI units."""
    c, ev = run.curve, run.events
    spec = run.metadata.get("specimen") or {}
    radii = run.snapshots[0]["radii"] if len(run.snapshots) else None
    d_max = float(2 * np.max(radii)) if radii is not None else math.nan
    out: dict[str, Any] = {
        "water_loss_at_40kPa": water_loss_at(c.pressure, c.water_loss, LOSS_PRESSURE),
        "water_loss_without_film_at_40kPa": water_loss_at(
            c.pressure, c.water_loss_without_film, LOSS_PRESSURE
        ),
        "knee_pressure": knee_pressure(c.pressure, c.water_loss) if len(c) else math.nan,
        "breach_pressure": _pressure(ev.breach),
        "air_entry_pressure": _pressure(ev.air_entry),
        "crack_pressure": _pressure(ev.crack),
        "first_gap_pressure": _pressure(ev.first_gap),
        "first_deep_gap_pressure": _pressure(ev.first_deep_gap),
        "crack_opening_at_30kPa": value_at(c.pressure, c.crack_opening, CRACK_PRESSURE),
        "gaps_at_30kPa": count_at(c.pressure, c.gaps, CRACK_PRESSURE),
        "deep_gaps_at_30kPa": count_at(c.pressure, c.deep_gaps, CRACK_PRESSURE),
        "stress_ratio_at_30kPa": value_at(c.pressure, c.stress_ratio, CRACK_PRESSURE),
        "widest_throat_at_30kPa": value_at(c.pressure, c.widest_throat, CRACK_PRESSURE),
        "opening_rate_after_first_gap": opening_rate(
            c.pressure, c.crack_opening, _pressure(ev.first_gap)
        ),
        "end_pressure": _pressure(ev.end),
        "end_reason": str(ev.end["reason"]) if ev.end else "",
        "entries": len(ev.entries),
        "above_rim_max": int(np.nanmax(c.above_rim)) if len(c) else 0,
        "left_mold": len(ev.left_mold),
        "d_max": d_max,
        "particles": int(spec["particles"]) if "particles" in spec else None,
    }
    if out["end_reason"] != "air_reached_bottom":
        out["end_pressure"] = math.nan  # p_max or a time limit is not the paper's end
    return out
