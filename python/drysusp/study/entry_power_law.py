"""The power-law (Weibull) site density of the air-entry study: an expected (p / p0)^m sites per
mm of surface by pressure p, fitted by maximum likelihood to pooled runs, with a bootstrap over
runs; it extrapolates the density below the lowest observed site (docs/cracking.md). The
threshold form ((p - p_t) / p0)^m above an onset p_t, fitted by profile likelihood over p_t and
compared with the plain law by a likelihood-ratio test, and a relative sup distance of either fit
to a pooled :func:`site_density` estimate.

Units: pressures Pa, lengths mm, densities 1/mm. Input checks as in :mod:`.entry_stats`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np

from .entry_stats import _array, _check_fraction, _check_length, _density_curves, stats

__all__ = [
    "density_fit_distance",
    "power_law_critical_pressure",
    "power_law_density",
    "power_law_fit",
    "shifted_power_law_critical_pressure",
    "shifted_power_law_density",
    "shifted_power_law_fit",
]


#: Model name reported by :func:`power_law_critical_pressure`.
_POWER_LAW = "power law (p/p0)^m"
#: Model name reported by :func:`shifted_power_law_critical_pressure`.
_SHIFTED = "shifted power law ((p-p_t)/p0)^m"


def _check_resamples(n_resamples: object) -> int:
    if int(n_resamples) != n_resamples or n_resamples < 1:
        raise ValueError(f"n_resamples must be a positive integer, got {n_resamples!r}")
    return int(n_resamples)


def _moments(m: np.ndarray, v: np.ndarray, log_l: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per row: E_w[v], Var_w[v] and ln sum_r exp(a_r) of the weights exp(a_r), a = m v + ln L."""
    a = m[:, None] * v + log_l
    amax = a.max(axis=1)
    w = np.exp(a - amax[:, None])
    s = w.sum(axis=1)
    ev = (w * v).sum(axis=1) / s
    var = np.maximum((w * v * v).sum(axis=1) / s - ev * ev, 0.0)
    return ev, var, amax + np.log(s)


def _power_mle(
    n: np.ndarray, t: np.ndarray, v: np.ndarray, log_l: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(m, ln(p0 / P_ref), converged) of pooled power-law fits, one per row, unchecked.

    Row k: ``n[k]`` sites with sum of ln(p_i / P_ref) ``t[k]``; ``v[k]`` = ln(P_r / P_ref) and
    ``log_l[k]`` = ln L_r of the runs (-inf, with v = 0, for a run without exposure). The caller
    ensures n >= 2 and two distinct site pressures. The root of the profile score g (see
    power_law_fit), all rows at once: Newton steps (g' = -N/m^2 - N Var_w[v]) kept inside a
    bracket, bisection where a step leaves it, to a relative step of 1e-14.
    """
    with np.errstate(all="ignore"):
        n = np.broadcast_to(np.asarray(n, dtype=float), t.shape)
        vmax = np.where(np.isfinite(log_l), v, -np.inf).max(axis=1)
        # m0 = N / sum ln(P_max / p_i) solves the score of one shared end P_max, and g(m0) >= 0
        # in general (E_w[v] <= v_max); g decreases strictly, so the root lies at or above m0.
        gap = n * vmax - t
        ok = gap > 0.0
        m0 = np.where(ok, n / np.where(ok, gap, 1.0), 1.0)

        def score(m: np.ndarray) -> tuple[np.ndarray, ...]:
            ev, var, log_s = _moments(m, v, log_l)
            return n / m + t - n * ev, -n / m**2 - n * var, log_s

        lo, hi = 0.5 * m0, 2.0 * m0
        for _ in range(200):
            bad = ok & ~(score(lo)[0] > 0.0)
            if not bad.any():
                break
            lo = np.where(bad, 0.5 * lo, lo)
        ok &= ~bad
        for _ in range(200):
            bad = ok & ~(score(hi)[0] < 0.0)
            if not bad.any():
                break
            lo, hi = np.where(bad, hi, lo), np.where(bad, 2.0 * hi, hi)
        ok &= ~bad
        m = np.clip(m0, lo, hi)
        done = ~ok
        for _ in range(200):
            g, dg, _ = score(m)
            lo, hi = np.where(g > 0.0, m, lo), np.where(g > 0.0, hi, m)
            step = m - g / dg
            step = np.where((step >= lo) & (step <= hi), step, 0.5 * (lo + hi))
            conv = np.abs(step - m) <= 1e-14 * m
            m = np.where(done, m, step)
            done |= conv
            if done.all():
                break
        ok &= done & np.isfinite(m) & (m > 0.0)
        log_s = score(m)[2]  # ln sum_r L_r (P_r / P_ref)^m
        return m, (log_s - np.log(n)) / m, ok


class _Runs(NamedTuple):
    """Checked pooled runs: the used sites (<= their run's end), flat, with their run index."""

    sites: np.ndarray
    run: np.ndarray
    lengths: np.ndarray
    ends: np.ndarray
    log_ref: float  # ln P_ref, the largest end of a run with exposure (0 without one)


def _runs(site_pressures: Sequence[object], lengths: object, ends: object) -> _Runs:
    lengths_a = _array(lengths, "lengths", finite=True)
    if (lengths_a < 0).any():
        raise ValueError("lengths must be >= 0 (mm)")
    ends_a = _array(ends, "ends", finite=True)
    if (ends_a < 0).any():
        raise ValueError("ends must be >= 0 (Pa)")
    if len(site_pressures) != len(lengths_a):
        raise ValueError(
            f"site_pressures has {len(site_pressures)} runs but lengths has {len(lengths_a)}"
        )
    if len(ends_a) != len(lengths_a):
        raise ValueError(f"ends has {len(ends_a)} runs but lengths has {len(lengths_a)}")
    used = []
    for i, sites in enumerate(site_pressures):
        s = _array(sites, f"site_pressures[{i}]")
        if (s <= 0).any():
            raise ValueError(f"site_pressures[{i}] must be > 0 (Pa)")
        s = s[s <= ends_a[i]]
        if len(s) and lengths_a[i] == 0.0:
            raise ValueError(f"site_pressures[{i}] has sites on a run of length 0")
        used.append(s)
    active = (lengths_a > 0) & (ends_a > 0)
    log_ref = math.log(float(ends_a[active].max())) if active.any() else 0.0
    flat = np.concatenate(used) if used else np.empty(0)
    run = np.repeat(np.arange(len(used)), [len(s) for s in used])
    return _Runs(flat, run, lengths_a, ends_a, log_ref)


def _profile(data: _Runs, weight: np.ndarray, p_t: np.ndarray) -> tuple[np.ndarray, ...]:
    """(m, ln p0, log-likelihood, converged) of the fit of ((p - p_t) / p0)^m, one per entry of
    ``p_t`` (each below every site used), runs counted ``weight`` times (bootstrap multiplicity).
    """
    use = weight[data.run] > 0
    s, ws = data.sites[use], weight[data.run[use]]
    n = float(ws.sum())
    nan = np.full(len(p_t), math.nan)
    if n < 2 or not s.min() < s.max():
        return nan, nan, nan, np.zeros(len(p_t), dtype=bool)
    sum_log = np.log(s[None, :] - p_t[:, None]) @ ws  # sum of ln(p_i - p_t)
    exposed = data.ends[None, :] - p_t[:, None]
    lw = data.lengths * weight
    active = (exposed > 0.0) & (lw > 0.0)
    with np.errstate(divide="ignore"):
        v = np.where(active, np.log(np.where(active, exposed, 1.0)) - data.log_ref, 0.0)
        log_l = np.where(active, np.log(np.where(active, lw, 1.0)), -np.inf)
        const = float(ws @ np.log(data.lengths[data.run[use]]))  # sum of ln L_r(i)
    m, log_p0, ok = _power_mle(np.full(len(p_t), n), sum_log - n * data.log_ref, v, log_l)
    log_p0 = log_p0 + data.log_ref
    with np.errstate(all="ignore"):
        log_lik = const + n * (np.log(m) - m * log_p0 - 1.0) + (m - 1.0) * sum_log
    return m, log_p0, log_lik, ok


def _percentile(values: np.ndarray, confidence: float) -> tuple[np.ndarray, np.ndarray]:
    """Percentile interval along axis 0 (NaN with fewer than 2 values)."""
    if len(values) < 2:
        nan = np.full(values.shape[1:], math.nan)
        return nan, nan.copy()
    a = 1.0 - confidence
    lo, hi = np.quantile(values, [a / 2.0, 1.0 - a / 2.0], axis=0)
    return lo, hi


def power_law_fit(
    site_pressures: Sequence[object],
    lengths: object,
    ends: object,
    *,
    confidence: float = 0.95,
    n_resamples: int = 999,
    seed: int = 0,
) -> dict:
    """Maximum-likelihood power-law site density Lambda(p) = (p / p0)^m per mm, over pooled runs.

    The classical weakest-link (Weibull) form: the sites a pressure p has opened on a run of
    length L_r (mm) are a Poisson process in p with mean L_r Lambda(p), p0 (Pa) and m > 0. Inputs
    as in :func:`site_density`: one array of site opening pressures (Pa) per run, each run's
    length (mm) and end P_r (Pa). A run observes its sites only up to P_r: sites above it are
    ignored (``sites`` counts the ones used). The log-likelihood of the N sites p_i and the runs

        l(p0, m) = sum_i ln(L_r(i) Lambda'(p_i)) - sum_r L_r Lambda(P_r)
                 = sum_i ln L_r(i) + N ln m + (m - 1) sum_i ln p_i - N m ln p0 - S(m) / p0^m,

    with S(m) = sum_r L_r P_r^m, is maximal in p0 at p0^m = S(m) / N (then the exposure term is
    N). The profile l(m) = N ln m + (m - 1) sum_i ln p_i - N ln S(m) + const is strictly concave,
    and its score g(m) = N / m + sum_i ln p_i - N sum_r w_r ln P_r (weights w_r proportional to
    L_r P_r^m) decreases from +inf; its root (safeguarded Newton steps inside a bracket grown
    from m0 = N / sum_i ln(P_max / p_i), which is the answer when all runs share one end) is
    m_hat, and p0_hat = (S(m_hat) / N)^(1 / m_hat). ``log_likelihood`` is l at the optimum.

    The interval is a bootstrap over runs: ``n_resamples`` resamples of the runs with
    replacement (``numpy.random.default_rng(seed)``), each refitted; ``p0_lo``, ``p0_hi``,
    ``m_lo``, ``m_hi`` are percentile intervals at ``confidence`` and ``resamples`` is the
    (k, 2) array of the (p0, m) pairs of the k resamples that could be fitted (one with fewer
    than 2 sites or one site pressure cannot; ``failed_resamples`` counts them, and the interval
    is conditional on a fit). With fewer than 2 sites or all sites at one pressure the fit is
    undefined: NaNs, ``converged`` False and an empty ``resamples``. ``runs`` counts all runs.

    The percentile bootstrap of a small sample undercovers a little. Measured with 1000 data sets
    from Lambda = (p / 150 kPa)^5 (20 runs x 8 mm and 10 x 32 mm, a third ending at 70 kPa and
    the rest at 100 kPa, about 45 sites), 95 % intervals, 99 resamples: p0 inside 89.6 %, m
    89.7 %, the critical pressure of 100 mm at q = 0.05 89.9 %; with 999 resamples (200 sets)
    93.5 %, 91.5 %, 89.5 %.
    """
    confidence = _check_fraction(confidence, "confidence")
    n_resamples = _check_resamples(n_resamples)
    data = _runs(site_pressures, lengths, ends)
    runs = len(data.lengths)
    nan = math.nan
    out = {
        "p0": nan,
        "m": nan,
        "sites": len(data.sites),
        "runs": runs,
        "converged": False,
        "log_likelihood": nan,
        "p0_lo": nan,
        "p0_hi": nan,
        "m_lo": nan,
        "m_hi": nan,
        "resamples": np.empty((0, 2)),
        "failed_resamples": 0,
    }
    zero = np.zeros(1)

    def fit(weight: np.ndarray) -> tuple[float, float, float, bool]:
        m, log_p0, log_lik, ok = _profile(data, weight, zero)
        return math.exp(log_p0[0]) if ok[0] else nan, float(m[0]), float(log_lik[0]), bool(ok[0])

    p0, m, log_lik, ok = fit(np.ones(runs))
    if not ok:
        return out
    rng = np.random.default_rng(seed)
    pairs = []
    for _ in range(n_resamples):
        weight = np.bincount(rng.integers(0, runs, size=runs), minlength=runs).astype(float)
        b_p0, b_m, _, b_ok = fit(weight)
        if b_ok:
            pairs.append((b_p0, b_m))
    resamples = np.asarray(pairs, dtype=float).reshape(-1, 2)
    lo, hi = _percentile(resamples, confidence)
    out.update(
        p0=p0,
        m=m,
        converged=True,
        log_likelihood=log_lik,
        p0_lo=float(lo[0]),
        p0_hi=float(hi[0]),
        m_lo=float(lo[1]),
        m_hi=float(hi[1]),
        resamples=resamples,
        failed_resamples=n_resamples - len(resamples),
    )
    return out


def _fit_values(fit: dict, shifted: bool) -> tuple[float, float, float, bool, np.ndarray]:
    """(p_t, p0, m, converged, resamples as (k, 3) rows of p_t, p0, m) of a fit, checked.

    ``shifted``: a :func:`shifted_power_law_fit` result, else a :func:`power_law_fit` one (p_t 0).
    """
    keys = ("p_t", "p0", "m") if shifted else ("p0", "m")
    try:
        values = [float(fit[k]) for k in keys]
        converged = bool(fit["converged"])
        resamples = np.asarray(fit.get("resamples", np.empty((0, len(keys)))), dtype=float)
    except (KeyError, TypeError, AttributeError) as err:
        name = "shifted_power_law_fit" if shifted else "power_law_fit"
        raise ValueError(f"fit must be a {name} result: {err}") from None
    if resamples.size == 0:
        resamples = np.empty((0, len(keys)))
    if resamples.ndim != 2 or resamples.shape[1] != len(keys):
        raise ValueError(
            f"fit['resamples'] must have shape (k, {len(keys)}), got {resamples.shape}"
        )
    if not shifted:
        values.insert(0, 0.0)
        resamples = np.column_stack([np.zeros(len(resamples)), resamples])
    p_t, p0, m = values
    converged = converged and all(map(math.isfinite, values)) and p_t >= 0 and p0 > 0 and m > 0
    return p_t, p0, m, converged, resamples


def _critical(
    fit: dict, shifted: bool, length_mm: float, probability: float, confidence: float
) -> dict:
    """p_q = p_t + p0 (-ln(1 - q) / L)^(1 / m) with its percentile interval over resamples."""
    p_t, p0, m, converged, resamples = _fit_values(fit, shifted)
    length = _check_length(length_mm, "length_mm", positive=True)
    probability = _check_fraction(probability, "probability")
    confidence = _check_fraction(confidence, "confidence")
    target = -math.log1p(-probability) / length
    out = {
        "pressure": math.nan,
        "lo": math.nan,
        "hi": math.nan,
        "target_density": target,
        "model": _SHIFTED if shifted else _POWER_LAW,
    }
    if not converged:
        return out
    log_t = math.log(target)
    out["pressure"] = p_t + p0 * math.exp(log_t / m)
    if len(resamples):
        pq = resamples[:, 0] + resamples[:, 1] * np.exp(log_t / resamples[:, 2])
        lo, hi = _percentile(pq[:, None], confidence)
        out["lo"], out["hi"] = float(lo[0]), float(hi[0])
    return out


def _density(fit: dict, shifted: bool, pressure: object) -> np.ndarray:
    """Lambda(p) = ((p - p_t) / p0)^m above p_t, 0 below (NaN without a converged fit)."""
    p_t, p0, m, converged, _ = _fit_values(fit, shifted)
    p = np.asarray(pressure, dtype=float)
    if np.isnan(p).any():
        raise ValueError("pressure must not contain NaN")
    if (p < 0).any():
        raise ValueError("pressure must be >= 0 (Pa)")
    if not converged:
        return np.full(p.shape, math.nan)
    return (np.maximum(p - p_t, 0.0) / p0) ** m


def power_law_critical_pressure(
    fit: dict, length_mm: float, probability: float, *, confidence: float = 0.95
) -> dict:
    """Pressure (Pa) at which a surface of L mm holds a site with probability q, power law.

    Weakest link with Lambda(p) = (p / p0)^m: 1 - exp(-L Lambda(p_q)) = q gives
    p_q = p0 (-ln(1 - q) / L)^(1 / m). ``lo``/``hi`` are the percentile interval (at
    ``confidence``) of p_q over the fit's bootstrap ``resamples`` (NaN with fewer than 2).
    Everything is NaN where the fit did not converge. Unlike :func:`critical_pressure` this
    extrapolates below the lowest observed site, and the interval holds only if the law does.
    """
    return _critical(fit, False, length_mm, probability, confidence)


def power_law_density(fit: dict, pressure: object) -> np.ndarray:
    """The fitted site density Lambda(p) = (p / p0)^m (1/mm) at pressures p >= 0 (Pa).

    NaN everywhere where the fit did not converge.
    """
    return _density(fit, False, pressure)


# --- the power law above a threshold ------------------------------------------------------------


def _threshold_grid(p_min: float, points: int) -> np.ndarray:
    """p_t from 0 towards p_min, denser near it: p_min (1 - x), x geometric from 1 to 1e-4."""
    grid = p_min * (1.0 - np.geomspace(1.0, 1e-4, points))
    grid[0] = 0.0
    return grid


def _best(p_t: np.ndarray, m: np.ndarray, log_lik: np.ndarray, ok: np.ndarray) -> int:
    """Index of the largest log-likelihood among p_t = 0 and the fits with m >= 1."""
    allowed = ok & ((m >= 1.0) | (p_t == 0.0))
    return int(np.argmax(np.where(allowed, log_lik, -np.inf))) if allowed.any() else -1


def _shifted(data: _Runs, weight: np.ndarray, points: int) -> tuple[float, ...]:
    """(p_t, p0, m, log-likelihood, plain log-likelihood) of the profile fit; NaNs if none."""
    s = data.sites[weight[data.run] > 0]
    fail = (math.nan,) * 5
    if len(s) < 2 or not s.min() < s.max():
        return fail
    grid = _threshold_grid(float(s.min()), points)
    m, log_p0, log_lik, ok = _profile(data, weight, grid)
    j = _best(grid, m, log_lik, ok)
    if j < 0 or not ok[0]:
        return fail
    # Refine between the neighbours of the best grid point (all below p_min), keeping it.
    fine = np.r_[grid[j], np.linspace(grid[max(j - 1, 0)], grid[min(j + 1, points - 1)], 16)]
    fm, f_log_p0, f_log_lik, f_ok = _profile(data, weight, fine)
    k = _best(fine, fm, f_log_lik, f_ok)
    return fine[k], math.exp(f_log_p0[k]), fm[k], f_log_lik[k], log_lik[0]


def shifted_power_law_fit(
    site_pressures: Sequence[object],
    lengths: object,
    ends: object,
    *,
    confidence: float = 0.95,
    n_resamples: int = 999,
    seed: int = 0,
    grid_points: int = 60,
) -> dict:
    """Maximum-likelihood site density Lambda(p) = ((p - p_t) / p0)^m above a threshold p_t.

    The power law of :func:`power_law_fit` (same inputs, same Poisson process along the surface)
    with an onset: no site opens below p_t (no throat opens below the entry pressure of the
    widest one), 0 <= p_t < p_min, the lowest site used. For a fixed p_t the shifted pressures
    p_i - p_t and ends P_r - p_t (a run ending at or below p_t contributes nothing) give the
    closed-form profile of :func:`power_law_fit` in (p0, m); the profile log-likelihood over p_t
    is evaluated on ``grid_points`` values p_min (1 - x), x geometric from 1 (p_t = 0) to 1e-4
    (denser near p_min, never at it), then on 16 values between the neighbours of the best one.

    As p_t -> p_min the lowest shifted site tends to 0, the fitted m eventually falls below 1 and
    the likelihood grows without bound (the term (m - 1) ln(p_min - p_t)): the maximum is taken
    over the p_t whose fitted m >= 1, and over p_t = 0 (the plain law, whatever its m), so the
    result is never worse than :func:`power_law_fit`. ``log_likelihood`` is the maximum; keys
    ``p_t``, ``p0``, ``m``, ``converged``, ``sites``, ``runs`` and the bootstrap over runs as in
    :func:`power_law_fit` (the whole profile refitted per resample): ``p_t_lo``, ``p_t_hi``,
    ``p0_lo``, ``p0_hi``, ``m_lo``, ``m_hi``, ``resamples`` (k, 3) of (p_t, p0, m) and
    ``failed_resamples``. With fewer than 2 sites or one site pressure: NaNs, ``converged``
    False, an empty ``resamples``.

    Against the plain law: ``lr_statistic`` = 2 (l_shifted - l_plain) >= 0 (l_plain is
    ``plain_log_likelihood``, that of :func:`power_law_fit`), ``lr_p_value`` its chi-square
    (1 degree of freedom) tail probability and ``preferred`` "shifted" when
    lr_p_value < 1 - confidence, else "plain" (also without a fit). p_t = 0 lies on the boundary of the parameter space, where the statistic follows
    (chi2_0 + chi2_1) / 2, so this p-value is conservative by a factor 2.

    The percentile bootstrap over runs undercovers the threshold: p_t is pinned by the few lowest
    sites, which a resample of the runs reproduces poorly, and its estimate is skewed. Measured
    with data sets from (35 kPa, 60 kPa, 2.5) (20 runs x 2 mm, 10 x 8 mm, 5 x 32 mm, all ending
    at 100 kPa, about 340 sites), 95 % intervals: with 99 resamples (1100 sets) p_t inside 80.8 %,
    p0 83.7 %, m 86.4 %, the critical pressure of 100 mm at q = 0.05 79.2 %; with 999 resamples
    (150 sets) 83.3, 88.7, 88.0, 80.0 %. ``preferred`` was "shifted" for 98 % or more of those
    sets and "plain" for 95.9 % of 1090 sets from (p / 100 kPa)^3 (same runs, about 280 sites).
    """
    confidence = _check_fraction(confidence, "confidence")
    n_resamples = _check_resamples(n_resamples)
    if int(grid_points) != grid_points or grid_points < 2:
        raise ValueError(f"grid_points must be an integer >= 2, got {grid_points!r}")
    points = int(grid_points)
    data = _runs(site_pressures, lengths, ends)
    runs = len(data.lengths)
    nan = math.nan
    out = {k: nan for k in ("p_t", "p0", "m", "log_likelihood", "plain_log_likelihood")}
    out.update({f"{k}_{e}": nan for k in ("p_t", "p0", "m") for e in ("lo", "hi")})
    out.update(
        converged=False,
        sites=len(data.sites),
        runs=runs,
        resamples=np.empty((0, 3)),
        failed_resamples=0,
        lr_statistic=nan,
        lr_p_value=nan,
        preferred="plain",
    )
    p_t, p0, m, log_lik, plain = _shifted(data, np.ones(runs), points)
    if math.isnan(log_lik):
        return out
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n_resamples):
        weight = np.bincount(rng.integers(0, runs, size=runs), minlength=runs).astype(float)
        b = _shifted(data, weight, points)
        if not math.isnan(b[3]):
            rows.append(b[:3])
    resamples = np.asarray(rows, dtype=float).reshape(-1, 3)
    lo, hi = _percentile(resamples, confidence)
    lr = max(2.0 * (log_lik - plain), 0.0)
    p_value = float(stats.chi2.sf(lr, 1))
    out.update(
        p_t=float(p_t),
        p0=float(p0),
        m=float(m),
        log_likelihood=float(log_lik),
        plain_log_likelihood=float(plain),
        converged=True,
        resamples=resamples,
        failed_resamples=n_resamples - len(resamples),
        lr_statistic=lr,
        lr_p_value=p_value,
        preferred="shifted" if p_value < 1.0 - confidence else "plain",
    )
    for i, k in enumerate(("p_t", "p0", "m")):
        out[f"{k}_lo"], out[f"{k}_hi"] = float(lo[i]), float(hi[i])
    return out


def shifted_power_law_critical_pressure(
    fit: dict, length_mm: float, probability: float, *, confidence: float = 0.95
) -> dict:
    """Pressure (Pa) at which a surface of L mm holds a site with probability q, shifted law.

    Weakest link with Lambda(p) = ((p - p_t) / p0)^m: p_q = p_t + p0 (-ln(1 - q) / L)^(1 / m),
    always above p_t. ``lo``/``hi``: percentile interval (at ``confidence``) of p_q over the
    fit's bootstrap ``resamples`` (NaN with fewer than 2); all NaN without a converged fit.
    """
    return _critical(fit, True, length_mm, probability, confidence)


def shifted_power_law_density(fit: dict, pressure: object) -> np.ndarray:
    """The fitted density ((p - p_t) / p0)^m above p_t, 0 below (1/mm), at p >= 0 (Pa).

    NaN everywhere where the fit did not converge.
    """
    return _density(fit, True, pressure)


def density_fit_distance(fit: dict, density_result: dict) -> float:
    """Relative sup distance between a fitted law and a :func:`site_density` estimate.

    max |Lambda_fit(p) - density(p)| over the estimate's grid (NaN densities skipped, a negative
    grid pressure counts as 0), divided by the largest density. ``fit`` is a
    :func:`power_law_fit` or (with a ``p_t`` key) a :func:`shifted_power_law_fit` result. NaN
    without a converged fit or a positive density.
    """
    g, d, _, _ = _density_curves(density_result)
    fitted = _density(fit, isinstance(fit, Mapping) and "p_t" in fit, np.maximum(g, 0.0))
    keep = np.isfinite(d)
    if not keep.any() or not d[keep].max() > 0.0 or np.isnan(fitted).any():
        return math.nan
    return float(np.abs(fitted[keep] - d[keep]).max() / d[keep].max())
