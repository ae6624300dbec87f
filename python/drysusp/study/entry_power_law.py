"""The power-law (Weibull) site density of the air-entry study: an expected (p / p0)^m sites per
mm of surface by pressure p, fitted by maximum likelihood to pooled runs, with a bootstrap over
runs; it extrapolates the density below the lowest observed site (docs/cracking.md).

Units: pressures Pa, lengths mm, densities 1/mm. Input checks as in :mod:`.entry_stats`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import optimize

from .entry_stats import _array, _check_fraction, _check_length

__all__ = ["power_law_critical_pressure", "power_law_density", "power_law_fit"]


#: Model name reported by :func:`power_law_critical_pressure`.
_POWER_LAW = "power law (p/p0)^m"


def _check_resamples(n_resamples: object) -> int:
    if int(n_resamples) != n_resamples or n_resamples < 1:
        raise ValueError(f"n_resamples must be a positive integer, got {n_resamples!r}")
    return int(n_resamples)


def _power_score(m: float, n: float, t: float, v: np.ndarray, log_l: np.ndarray) -> float:
    """Profile score dl/dm = N/m + T - N E_w[v] (weights L_r exp(m v_r)), see power_law_fit."""
    a = m * v + log_l
    w = np.exp(a - a.max())
    return n / m + t - n * float(w @ v) / float(w.sum())


def _power_mle(n: float, t: float, v: np.ndarray, log_l: np.ndarray) -> tuple[float, float, bool]:
    """(m, ln(p0 / P_ref), converged) of the pooled power-law fit, unchecked.

    ``n`` sites with sum of ln(p_i / P_ref) ``t``; ``v`` = ln(P_r / P_ref) and ``log_l`` = ln L_r
    of the runs with positive exposure. The caller ensures n >= 2 and two distinct site
    pressures.
    """
    # m0 = N / sum ln(P_max / p_i) solves the score of one shared end P_max, and g(m0) >= 0 in
    # general (E_w[v] <= v_max); g decreases strictly, so the root lies at or above m0.
    vmax = float(v.max())
    gap = n * vmax - t
    if not gap > 0.0:
        return math.nan, math.nan, False
    m0 = n / gap

    def g(m: float) -> float:
        return _power_score(m, n, t, v, log_l)

    lo, hi = 0.5 * m0, 2.0 * m0
    for _ in range(200):
        if g(lo) > 0.0:
            break
        lo *= 0.5
    else:
        return math.nan, math.nan, False
    for _ in range(200):
        if g(hi) < 0.0:
            break
        lo, hi = hi, 2.0 * hi
    else:
        return math.nan, math.nan, False
    sol = optimize.root_scalar(g, bracket=(lo, hi), method="brentq", xtol=1e-14, rtol=1e-14)
    m = float(sol.root)
    if not (sol.converged and math.isfinite(m) and m > 0.0):
        return math.nan, math.nan, False
    a = m * v + log_l
    amax = float(a.max())
    log_s = amax + math.log(float(np.exp(a - amax).sum()))  # ln sum_r L_r (P_r / P_ref)^m
    return m, (log_s - math.log(n)) / m, True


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
    L_r P_r^m) decreases from +inf; its root (``scipy.optimize.root_scalar``, brentq, bracketed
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
    runs = len(lengths_a)
    count = np.zeros(runs)
    sum_log = np.zeros(runs)  # sum of ln p_i per run
    low = np.full(runs, math.inf)  # lowest and highest used site per run
    high = np.full(runs, -math.inf)
    for i, sites in enumerate(site_pressures):
        s = _array(sites, f"site_pressures[{i}]")
        if (s <= 0).any():
            raise ValueError(f"site_pressures[{i}] must be > 0 (Pa)")
        s = s[s <= ends_a[i]]
        if len(s) and lengths_a[i] == 0.0:
            raise ValueError(f"site_pressures[{i}] has sites on a run of length 0")
        if len(s):
            count[i] = len(s)
            sum_log[i] = float(np.log(s).sum())
            low[i], high[i] = float(s.min()), float(s.max())

    nan = math.nan
    out = {
        "p0": nan,
        "m": nan,
        "sites": int(count.sum()),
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
    active = (lengths_a > 0) & (ends_a > 0)
    p_ref = float(ends_a[active].max()) if active.any() else 1.0
    log_ref = math.log(p_ref)
    with np.errstate(divide="ignore"):
        v_all = np.log(ends_a) - log_ref  # -inf for an end of 0 (no exposure)
        log_l_all = np.log(lengths_a)
    t_all = sum_log - count * log_ref  # sum of ln(p_i / P_ref) per run

    def fit(idx: np.ndarray) -> tuple[float, float, bool]:
        n = float(count[idx].sum())
        if n < 2 or not low[idx].min() < high[idx].max():
            return nan, nan, False
        keep = idx[active[idx]]
        m, log_p0, ok = _power_mle(n, float(t_all[idx].sum()), v_all[keep], log_l_all[keep])
        return math.exp(log_ref + log_p0) if ok else nan, m, ok

    p0, m, ok = fit(np.arange(runs))
    if not ok:
        return out
    used = count > 0
    log_lik = (
        float((count[used] * log_l_all[used]).sum())
        + out["sites"] * (math.log(m) - m * math.log(p0) - 1.0)
        + (m - 1.0) * float(sum_log.sum())
    )
    rng = np.random.default_rng(seed)
    pairs = []
    for _ in range(n_resamples):
        b_p0, b_m, b_ok = fit(rng.integers(0, runs, size=runs))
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


def _power_fit_values(fit: dict) -> tuple[float, float, bool, np.ndarray]:
    """(p0, m, converged, resamples) of a :func:`power_law_fit` result, checked."""
    try:
        p0, m = float(fit["p0"]), float(fit["m"])
        converged = bool(fit["converged"])
        resamples = np.asarray(fit.get("resamples", np.empty((0, 2))), dtype=float)
    except (KeyError, TypeError, AttributeError) as err:
        raise ValueError(f"fit must be a power_law_fit result: {err}") from None
    if resamples.size == 0:
        resamples = np.empty((0, 2))
    if resamples.ndim != 2 or resamples.shape[1] != 2:
        raise ValueError(f"fit['resamples'] must have shape (k, 2), got {resamples.shape}")
    converged = converged and math.isfinite(p0) and math.isfinite(m) and p0 > 0 and m > 0
    return p0, m, converged, resamples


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
    p0, m, converged, resamples = _power_fit_values(fit)
    length = _check_length(length_mm, "length_mm", positive=True)
    probability = _check_fraction(probability, "probability")
    confidence = _check_fraction(confidence, "confidence")
    target = -math.log1p(-probability) / length
    out = {
        "pressure": math.nan,
        "lo": math.nan,
        "hi": math.nan,
        "target_density": target,
        "model": _POWER_LAW,
    }
    if not converged:
        return out
    log_t = math.log(target)
    out["pressure"] = p0 * math.exp(log_t / m)
    if len(resamples):
        pq = resamples[:, 0] * np.exp(log_t / resamples[:, 1])
        lo, hi = _percentile(pq[:, None], confidence)
        out["lo"], out["hi"] = float(lo[0]), float(hi[0])
    return out


def power_law_density(fit: dict, pressure: object) -> np.ndarray:
    """The fitted site density Lambda(p) = (p / p0)^m (1/mm) at pressures p >= 0 (Pa).

    NaN everywhere where the fit did not converge.
    """
    p0, m, converged, _ = _power_fit_values(fit)
    p = np.asarray(pressure, dtype=float)
    if np.isnan(p).any():
        raise ValueError("pressure must not contain NaN")
    if (p < 0).any():
        raise ValueError("pressure must be >= 0 (Pa)")
    if not converged:
        return np.full(p.shape, math.nan)
    return (p / p0) ** m
