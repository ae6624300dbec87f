"""Statistics of the air-entry study: first-event pressures, site densities and the weakest link.

Each seed gives one drying run of a specimen; a run records the pressures at which sites (air
entries, deep gaps) first opened and the pressure P_end at which it ended. Events after P_end are
not observed, so a first-event pressure is right-censored at P_end when nothing happened. The
functions here turn such runs into Kaplan-Meier curves, pooled Poisson site densities per mm of
surface and weakest-link predictions for other widths, with intervals that say how far the seeds
pin a number down. A power-law (Weibull) fit of the site density extrapolates it below the lowest
observed site, where the nonparametric estimate has nothing to say.

Units: pressures in Pa, lengths and widths in mm, site densities in 1/mm (sites per mm of surface).
Everything is plain numpy/scipy: the results are dicts of floats (NaN where undefined) and numpy
arrays. Invalid input raises ValueError naming the parameter; empty or fully censored data do not.
"""

from __future__ import annotations

import inspect
import math
import warnings
from collections.abc import Sequence

import numpy as np

__all__ = [
    "compare_first_events",
    "critical_pressure",
    "first_event_summary",
    "kaplan_meier",
    "km_quantile",
    "merge_sites",
    "predicted_quantile",
    "site_density",
    "weakest_link_check",
    "weakest_link_survival",
]

#: Slack on probability comparisons, so that a KM step of exactly q (computed as a product of
#: floats) counts as reaching q.
_TOL = 1e-12


class _LazyStats:
    """``scipy.stats``, imported on first use: it takes most of a second to import, and
    ``import drysusp`` (every run, every ensemble worker) needs it only for the air-entry
    statistics."""

    def __getattr__(self, name: str):
        from scipy import stats as module

        return getattr(module, name)


stats = _LazyStats()


def _bootstrap_rng_keyword() -> str:
    """``scipy.stats.bootstrap`` took ``random_state`` before scipy 1.15 and ``rng`` since."""
    return "rng" if "rng" in inspect.signature(stats.bootstrap).parameters else "random_state"


# --- input checks -------------------------------------------------------------------------------


def _check_fraction(value: float, name: str) -> float:
    """A probability-like parameter strictly inside (0, 1)."""
    value = float(value)
    if not 0.0 < value < 1.0:
        raise ValueError(f"{name} must lie strictly between 0 and 1, got {value!r}")
    return value


def _check_length(value: float, name: str, *, positive: bool = False) -> float:
    """A finite length in mm, >= 0 (or > 0 when ``positive``)."""
    value = float(value)
    if not math.isfinite(value) or value < 0.0 or (positive and value == 0.0):
        need = "> 0" if positive else ">= 0"
        raise ValueError(f"{name} must be a finite length {need} (mm), got {value!r}")
    return value


def _array(values: object, name: str, *, finite: bool = False) -> np.ndarray:
    """A 1-D float array without NaN (and without inf when ``finite``)."""
    arr = np.asarray(values, dtype=float)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {arr.shape}")
    if np.isnan(arr).any():
        raise ValueError(f"{name} must not contain NaN")
    if finite and not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite")
    return arr


def _censored(times: object, observed: object) -> tuple[np.ndarray, np.ndarray]:
    """Checked (times, observed) pair of right-censored first-event pressures (Pa)."""
    t = _array(times, "times", finite=True)
    o = np.asarray(observed)
    if o.ndim == 0:
        o = o.reshape(1)
    if o.ndim != 1 or len(o) != len(t):
        raise ValueError(f"observed must have the length of times ({len(t)}), got shape {o.shape}")
    if o.dtype != bool:
        of = np.asarray(o, dtype=float)
        if not np.isin(of, (0.0, 1.0)).all():
            raise ValueError("observed must hold booleans (True: event seen, False: censored)")
        o = of.astype(bool)
    return t, o


# --- Kaplan-Meier -------------------------------------------------------------------------------


def _km(t: np.ndarray, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unchecked KM steps: scipy's ecdf, kept only at event pressures (where S drops)."""
    if not o.any():
        return np.empty(0), np.empty(0)
    res = stats.ecdf(stats.CensoredData(uncensored=t[o], right=t[~o]))
    p = np.asarray(res.sf.quantiles, dtype=float)
    s = np.asarray(res.sf.probabilities, dtype=float)
    keep = np.isin(p, t[o])
    return p[keep], s[keep]


def _km_q(t: np.ndarray, o: np.ndarray, q: float) -> float:
    """Unchecked KM quantile: smallest step pressure with 1 - S >= q, NaN if never."""
    p, s = _km(t, o)
    hit = np.nonzero(1.0 - s >= q - _TOL)[0]
    return float(p[hit[0]]) if len(hit) else math.nan


def kaplan_meier(times: object, observed: object) -> tuple[np.ndarray, np.ndarray]:
    """Kaplan-Meier survival S(p) of right-censored first-event pressures (Pa).

    Returns (pressures of the steps, survival just after each step), from
    ``scipy.stats.ecdf(CensoredData(...))``. Only event pressures are steps: censoring pressures
    change no value and are dropped, so the output holds no plateau points and no inf. At a tie an
    event comes before a censoring (the usual convention). Empty or fully censored input gives two
    empty arrays (S = 1 wherever observed).
    """
    t, o = _censored(times, observed)
    return _km(t, o)


def km_quantile(times: object, observed: object, q: float) -> float:
    """Smallest pressure p (Pa) with KM CDF(p) >= q: the inverted-CDF quantile, censoring-aware.

    On uncensored data this is ``np.quantile(times, q, method="inverted_cdf")``. NaN when the KM
    curve never reaches q, i.e. too many runs ended before their event to place that quantile.
    """
    t, o = _censored(times, observed)
    return _km_q(t, o, _check_fraction(q, "q"))


def first_event_summary(
    times: object,
    observed: object,
    *,
    confidence: float = 0.95,
    n_resamples: int = 999,
    seed: int = 0,
) -> dict:
    """Median, quartiles and a bootstrap interval of the first-event pressure (Pa) over seeds.

    The median and quartiles come from the KM curve (:func:`km_quantile`). The median's interval
    is a percentile bootstrap (``scipy.stats.bootstrap``, paired resampling of (times, observed)).
    A resample whose KM median is undefined (too much censoring) counts as +inf, so ``median_hi``
    can be inf: the seeds do not bound the median from above. With fewer than 2 runs or no event
    the interval is NaN. ``lowest`` is the lowest observed event pressure (NaN if none).
    """
    t, o = _censored(times, observed)
    confidence = _check_fraction(confidence, "confidence")
    if int(n_resamples) != n_resamples or n_resamples < 1:
        raise ValueError(f"n_resamples must be a positive integer, got {n_resamples!r}")
    n, events = len(t), int(o.sum())
    out = {
        "n": n,
        "events": events,
        "censored": n - events,
        "median": _km_q(t, o, 0.5),
        "q25": _km_q(t, o, 0.25),
        "q75": _km_q(t, o, 0.75),
        "median_lo": math.nan,
        "median_hi": math.nan,
        "lowest": float(t[o].min()) if events else math.nan,
    }
    if n < 2 or events == 0:
        return out

    def median(tt: np.ndarray, oo: np.ndarray) -> float:
        m = _km_q(tt, oo > 0.5, 0.5)
        return math.inf if math.isnan(m) else m

    with warnings.catch_warnings(), np.errstate(invalid="ignore"):
        # The bootstrap's standard error is inf - inf when resamples are inf: harmless here.
        warnings.simplefilter("ignore", RuntimeWarning)
        res = stats.bootstrap(
            (t, o.astype(float)),
            median,
            n_resamples=int(n_resamples),
            paired=True,
            vectorized=False,
            confidence_level=confidence,
            method="percentile",
            **{_bootstrap_rng_keyword(): np.random.default_rng(seed)},
        )
    out["median_lo"] = float(res.confidence_interval.low)
    out["median_hi"] = float(res.confidence_interval.high)
    return out


# --- site density and the weakest link ----------------------------------------------------------


def _garwood(count: np.ndarray, confidence: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact (Garwood) Poisson interval of counts: lower 0 at a count of 0."""
    a = 1.0 - confidence
    with np.errstate(invalid="ignore"):
        lo = np.where(count > 0, stats.chi2.ppf(a / 2.0, 2.0 * count) / 2.0, 0.0)
    hi = stats.chi2.ppf(1.0 - a / 2.0, 2.0 * count + 2.0) / 2.0
    return np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)


def site_density(
    site_pressures: Sequence[object],
    lengths: object,
    ends: object,
    grid: object,
    *,
    confidence: float = 0.95,
) -> dict:
    """Pooled Poisson estimate of the sites opened by pressure p, per mm of surface (1/mm).

    ``site_pressures``: one 1-D array of site opening pressures (Pa) per run; ``lengths``: each
    run's surface length (mm); ``ends``: each run's P_end (Pa). At a grid pressure p only runs
    with P_end >= p count (later ones saw all their sites up to p): count = their sites opened
    at <= p, exposure = their total length (mm), density = count / exposure, and lo/hi is the
    exact Garwood interval of the count over the exposure. NaN where the exposure is 0.
    """
    confidence = _check_fraction(confidence, "confidence")
    lengths_a = _array(lengths, "lengths", finite=True)
    if (lengths_a < 0).any():
        raise ValueError("lengths must be >= 0 (mm)")
    ends_a = _array(ends, "ends")
    g = _array(grid, "grid", finite=True)
    if len(site_pressures) != len(lengths_a):
        raise ValueError(
            f"site_pressures has {len(site_pressures)} runs but lengths has {len(lengths_a)}"
        )
    if len(ends_a) != len(lengths_a):
        raise ValueError(f"ends has {len(ends_a)} runs but lengths has {len(lengths_a)}")
    count = np.zeros(len(g))
    exposure = np.zeros(len(g))
    for i, sites in enumerate(site_pressures):
        s = np.sort(_array(sites, f"site_pressures[{i}]"))
        active = ends_a[i] >= g
        count += np.where(active, np.searchsorted(s, g, side="right"), 0)
        exposure += np.where(active, lengths_a[i], 0.0)
    lo, hi = _garwood(count, confidence)
    with np.errstate(invalid="ignore", divide="ignore"):
        ok = exposure > 0
        density = np.where(ok, count / np.where(ok, exposure, 1.0), math.nan)
        lo = np.where(ok, lo / np.where(ok, exposure, 1.0), math.nan)
        hi = np.where(ok, hi / np.where(ok, exposure, 1.0), math.nan)
    return {
        "pressure": g,
        "density": density,
        "lo": lo,
        "hi": hi,
        "count": count,
        "exposure": exposure,
    }


def weakest_link_survival(density: object, width_mm: float) -> np.ndarray:
    """Weakest-link survival S_W(p) = exp(-density(p) W) of a surface of width W (mm).

    Works elementwise on the density, lo or hi curve (1/mm); the band swaps: the hi density gives
    the low survival. NaN densities stay NaN.
    """
    w = _check_length(width_mm, "width_mm")
    return np.exp(-np.asarray(density, dtype=float) * w)


def _first_at(pressure: np.ndarray, mask: np.ndarray) -> float:
    """Smallest pressure where ``mask`` holds, NaN if nowhere."""
    return float(pressure[mask].min()) if mask.any() else math.nan


def predicted_quantile(pressure: object, density: object, width_mm: float, q: float) -> float:
    """Smallest grid pressure (Pa) where the weakest-link CDF 1 - exp(-density W) >= q.

    NaN if the curve (1/mm) never reaches q on the grid: the quantile lies beyond it.
    """
    p = _array(pressure, "pressure", finite=True)
    d = np.asarray(density, dtype=float)
    if d.shape != p.shape:
        raise ValueError(f"density must have the shape of pressure {p.shape}, got {d.shape}")
    w = _check_length(width_mm, "width_mm")
    q = _check_fraction(q, "q")
    with np.errstate(invalid="ignore"):
        mask = -np.expm1(-d * w) >= q - _TOL
    return _first_at(p, mask)


def _density_curves(density_result: dict) -> tuple[np.ndarray, ...]:
    """The grid and the density, lo and hi curves of a :func:`site_density` result, checked."""
    try:
        g = np.asarray(density_result["pressure"], dtype=float)
        curves = [np.asarray(density_result[k], dtype=float) for k in ("density", "lo", "hi")]
    except (KeyError, TypeError) as err:
        raise ValueError(f"density_result must be a site_density result: {err}") from None
    if g.ndim != 1 or any(c.shape != g.shape for c in curves):
        raise ValueError("density_result must hold 1-D curves of the grid's length")
    if len(g) > 1 and (np.diff(g) <= 0).any():
        raise ValueError("density_result['pressure'] must be strictly increasing")
    return (g, *curves)


def _survival_at(g: np.ndarray, density: np.ndarray, w: float, p: np.ndarray) -> np.ndarray:
    """S_W at pressures p, stepwise from the grid value at or below p (1 below the grid)."""
    idx = np.searchsorted(g, p, side="right") - 1
    return np.where(idx >= 0, np.exp(-density[np.clip(idx, 0, None)] * w), 1.0)


def _largest(gap: np.ndarray) -> float:
    """Largest finite entry, NaN if none."""
    gap = gap[np.isfinite(gap)]
    return float(gap.max()) if len(gap) else math.nan


def weakest_link_check(
    density_result: dict,
    width_mm: float,
    times: object,
    observed: object,
    *,
    confidence: float = 0.95,
    n_resamples: int = 999,
    seed: int = 0,
) -> dict:
    """Do first events seen at width W (mm) follow the weakest-link law of a measured density?

    ``density_result`` is a :func:`site_density` result estimated on other runs; ``times`` and
    ``observed`` are the right-censored first-event pressures (Pa) at width W. Both sides are
    noisy, and both noises enter the two sub-tests:

    * median: the predicted median's interval [``predicted_median_lo``, ``predicted_median_hi``]
      comes from the density band (hi curve: low end; lo curve: high end; a NaN high end, where
      the lo curve never reaches 1/2 on the grid, counts as unbounded, a NaN low end fails the
      test). The observed median's interval [``observed_median_lo``, ``observed_median_hi``] is
      the bootstrap interval of :func:`first_event_summary` (same ``confidence``, ``n_resamples``
      and ``seed``; NaN with fewer than 2 runs or no event, which fails the test).
      ``median_inside`` is True when the two intervals overlap.
    * shape: ``ks_distance`` is the largest |S_KM - S_W| to the central prediction, and
      ``ks_distance_band`` the largest distance from S_KM to the band [S_W(hi), S_W(lo)] (zero
      where the KM curve lies inside it), both at the event pressures on both sides of each KM
      step, S_W taken stepwise from the grid (1 below it, NaN grid values skipped); NaN without
      events. ``ks_critical`` is ``kstwo.ppf(confidence, n)`` over all n runs.

    ``supported`` = ``median_inside`` and ``ks_distance_band <= ks_critical``: the first events
    are consistent with the weakest-link law for some density inside the measured band (which
    keeps the confidence of its :func:`site_density` call). A law it fails is refuted at this
    confidence; one it passes is not proven, and with little density data a wrong law can pass.
    The check is conservative (both sub-tests give the prediction its whole band, and the median
    test asks only for overlapping intervals): a true law failed 0.5 % of the time below, against
    a nominal 1 - confidence = 5 %, so no split of the level is needed. Measured with 200 data sets per configuration (density
    lambda = (p / 60 kPa)^4 per mm estimated from runs to 100 kPa, then 50 first events at
    W = 2 mm, half of the runs ending at 60 kPa; confidence 0.95 everywhere, 999 resamples):

    * true law called supported: 99.5 % (5 runs x 8 mm), 99.5 % (20 runs x 32 mm);
    * 4x-density law called supported: 4.5 % (5 runs x 8 mm), 0 % (20 runs x 32 mm).

    Against the central prediction alone (``ks_distance <= ks_critical``) the true law passed
    55.5 % and 96 % of the time: the density's own noise then counts as a misfit.
    """
    g, d, lo, hi = _density_curves(density_result)
    w = _check_length(width_mm, "width_mm")
    t, o = _censored(times, observed)
    confidence = _check_fraction(confidence, "confidence")
    pm = predicted_quantile(g, d, w, 0.5)
    pm_lo = predicted_quantile(g, hi, w, 0.5)
    pm_hi = predicted_quantile(g, lo, w, 0.5)
    summary = first_event_summary(t, o, confidence=confidence, n_resamples=n_resamples, seed=seed)
    obs_lo, obs_hi = summary["median_lo"], summary["median_hi"]
    upper = math.inf if math.isnan(pm_hi) else pm_hi
    inside = bool(
        not (math.isnan(obs_lo) or math.isnan(obs_hi) or math.isnan(pm_lo))
        and obs_lo <= upper
        and pm_lo <= obs_hi
    )

    p, s_after = _km(t, o)
    ks = ks_band = math.nan
    if len(p) and len(g):
        s_before = np.concatenate([[1.0], s_after[:-1]])
        sw = _survival_at(g, d, w, p)
        ks = _largest(np.maximum(np.abs(s_before - sw), np.abs(s_after - sw)))
        band_low = _survival_at(g, hi, w, p)  # hi density: low survival
        band_high = _survival_at(g, lo, w, p)
        with np.errstate(invalid="ignore"):
            # Above the band is only possible before the step, below it only after.
            above = s_before - band_high
            below = band_low - s_after
            ks_band = _largest(np.maximum(np.maximum(above, below), 0.0))
    n = len(t)
    crit = float(stats.kstwo.ppf(confidence, n)) if n else math.nan
    return {
        "predicted_median": pm,
        "predicted_median_lo": pm_lo,
        "predicted_median_hi": pm_hi,
        "observed_median": summary["median"],
        "observed_median_lo": obs_lo,
        "observed_median_hi": obs_hi,
        "median_inside": inside,
        "ks_distance": ks,
        "ks_distance_band": ks_band,
        "ks_critical": crit,
        "supported": bool(inside and ks_band <= crit),
        "n": n,
    }


def critical_pressure(density_result: dict, length_mm: float, probability: float) -> dict:
    """Pressure (Pa) at which a surface of length L (mm) holds a site with a given probability.

    Weakest link: the smallest grid pressure where density >= -ln(1 - probability) / L (1/mm);
    ``lo`` uses the hi curve and ``hi`` the lo curve (NaN if never reached on the grid).
    ``extrapolation`` is True when the target density is below one site over the exposure at the
    lowest observed site: the data then expect less than one site on the whole observed surface,
    so the value is just the lowest observed site pressure, an upper bound with no lower bound.
    """
    g, d, lo, hi = _density_curves(density_result)
    length = _check_length(length_mm, "length_mm", positive=True)
    probability = _check_fraction(probability, "probability")
    try:
        count = np.asarray(density_result["count"], dtype=float)
        exposure = np.asarray(density_result["exposure"], dtype=float)
    except KeyError as err:
        raise ValueError(f"density_result must be a site_density result: {err}") from None
    target = -math.log1p(-probability) / length
    level = target * (1.0 - _TOL)
    with np.errstate(invalid="ignore"):
        pressure = _first_at(g, d >= level)
        p_lo = _first_at(g, hi >= level)
        p_hi = _first_at(g, lo >= level)
    seen = np.nonzero(count >= 1)[0]
    if len(seen):
        lowest = float(g[seen[0]])
        extrapolation = bool(target < 1.0 / exposure[seen[0]])
    else:
        lowest, extrapolation = math.nan, False
    if extrapolation:
        note = (
            f"Fewer than one site is expected over the observed surface at the target density, so "
            f"the value is bounded above by the lowest observed site pressure ({lowest:.6g} Pa) "
            f"and not bounded below by the data."
        )
    elif math.isnan(lowest):
        note = "No site was observed on the grid, so the data give no estimate."
    else:
        note = "The target density lies within the range the observed sites resolve."
    return {
        "pressure": pressure,
        "lo": p_lo,
        "hi": p_hi,
        "target_density": target,
        "lowest_observed": lowest,
        "extrapolation": extrapolation,
        "note": note,
    }


# --- comparing two groups -----------------------------------------------------------------------


def compare_first_events(
    a_times: object,
    a_observed: object,
    b_times: object,
    b_observed: object,
    *,
    confidence: float = 0.95,
) -> dict:
    """Does group b reach its first event at another pressure (Pa) than group a, and how sure?

    Two-sided log-rank test (``scipy.stats.logrank``; a Mann-Whitney U test on the event
    pressures where scipy lacks it, named in ``test``). ``direction`` is the sign of
    median_b - median_a, an undefined KM median counting as +inf. ``seeds_needed`` is the number
    of seeds per group a two-sided test at this confidence with power 0.8 would need for the
    observed median difference, sigma from the pooled KM IQR / 1.349 (normal approximation,
    rounded up, at least 2); NaN when undefined, inf for equal medians.
    """
    try:
        at, ao = _censored(a_times, a_observed)
    except ValueError as err:
        raise ValueError(f"a_{err}") from None
    try:
        bt, bo = _censored(b_times, b_observed)
    except ValueError as err:
        raise ValueError(f"b_{err}") from None
    confidence = _check_fraction(confidence, "confidence")

    p_value = math.nan
    logrank = getattr(stats, "logrank", None)
    with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        if logrank is not None:
            test = "logrank"
            if len(at) and len(bt) and (ao.any() or bo.any()):
                res = logrank(
                    x=stats.CensoredData(uncensored=at[ao], right=at[~ao]),
                    y=stats.CensoredData(uncensored=bt[bo], right=bt[~bo]),
                    alternative="two-sided",
                )
                p_value = float(res.pvalue)
        else:
            test = "mannwhitneyu"
            if ao.any() and bo.any():
                res = stats.mannwhitneyu(at[ao], bt[bo], alternative="two-sided")
                p_value = float(res.pvalue)

    med_a, med_b = _km_q(at, ao, 0.5), _km_q(bt, bo, 0.5)
    ia = math.inf if math.isnan(med_a) else med_a
    ib = math.inf if math.isnan(med_b) else med_b
    direction = "lower" if ib < ia else "higher" if ib > ia else "equal"

    seeds: float | int = math.nan
    iqr_a = _km_q(at, ao, 0.75) - _km_q(at, ao, 0.25)
    iqr_b = _km_q(bt, bo, 0.75) - _km_q(bt, bo, 0.25)
    dof = len(at) + len(bt) - 2
    if math.isfinite(med_a) and math.isfinite(med_b) and math.isfinite(iqr_a + iqr_b) and dof > 0:
        var = ((len(at) - 1) * iqr_a**2 + (len(bt) - 1) * iqr_b**2) / dof / 1.349**2
        delta = abs(med_b - med_a)
        if delta == 0.0:
            seeds = math.inf
        else:
            z = stats.norm.ppf(1.0 - (1.0 - confidence) / 2.0) + stats.norm.ppf(0.8)
            seeds = max(2, math.ceil(2.0 * z**2 * var / delta**2))
    return {
        "test": test,
        "p_value": p_value,
        "median_a": med_a,
        "median_b": med_b,
        "direction": direction,
        "decided": bool(p_value < 1.0 - confidence),
        "seeds_needed": seeds,
    }


# --- the site-merging rule ----------------------------------------------------------------------


def merge_sites(
    x: object, pressure: object, distance: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reference of the Rust core's site-merging rule, for its tests.

    Entries (x along the surface, any length unit; pressure Pa) are taken in the given order. An
    entry closer than ``distance`` (strictly) to the x of an existing site joins the nearest such
    site (the earliest on a tie); otherwise it founds a new site at its own x and pressure. A site
    never moves, so a chain of entries does not creep, and the result depends on the order.
    Returns (site x, site opening pressure, entries per site as ints).
    """
    xs = _array(x, "x", finite=True)
    ps = _array(pressure, "pressure")
    if len(ps) != len(xs):
        raise ValueError(f"pressure must have the length of x ({len(xs)}), got {len(ps)}")
    distance = float(distance)
    if not math.isfinite(distance) or distance < 0.0:
        raise ValueError(f"distance must be finite and >= 0, got {distance!r}")
    site_x: list[float] = []
    site_p: list[float] = []
    counts: list[int] = []
    for xi, pi in zip(xs, ps):
        if site_x:
            gap = np.abs(np.asarray(site_x) - xi)
            j = int(np.argmin(gap))
            if gap[j] < distance:
                counts[j] += 1
                continue
        site_x.append(float(xi))
        site_p.append(float(pi))
        counts.append(1)
    return np.asarray(site_x, dtype=float), np.asarray(site_p, dtype=float), np.asarray(counts)
