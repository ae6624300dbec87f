"""Tests of the threshold ("shifted") power law of the air-entry site density, entry_power_law:
Lambda(p) = ((p - p_t) / p0)^m above an onset p_t, its profile-likelihood fit with a bootstrap
over runs, the likelihood-ratio comparison with the plain power law, the critical pressure, the
density and the relative sup distance of a fit to a pooled site-density estimate.

The plain power law's own tests live in test_entry_stats.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drysusp.study import entry_power_law as pl
from drysusp.study import entry_stats as es

PT, P0, M = 35e3, 60e3, 2.5  # Pa, Pa, -: the threshold law of the recovery tests
LENGTHS = np.r_[np.full(20, 2.0), np.full(10, 8.0), np.full(5, 32.0)]  # 280 mm in all
ENDS = np.full(35, 100e3)


def shifted_runs(
    rng: np.random.Generator, p_t: float, p0: float, m: float, lengths=LENGTHS, ends=ENDS
) -> list[np.ndarray]:
    """Site pressures (Pa) of runs under ((p - p_t) / p0)^m: a Poisson count with mean
    L Lambda(P_end), then pressures by inversion, p = p_t + (P_end - p_t) U^(1 / m)."""
    out = []
    for length, end in zip(lengths, ends):
        span = max(end - p_t, 0.0)
        k = rng.poisson(length * (span / p0) ** m)
        out.append(p_t + span * rng.random(k) ** (1.0 / m))
    return out


def shifted_loglik(p_t: float, p0: float, m: float, sites, lengths, ends) -> float:
    """The pooled log-likelihood written out: sum ln(L dLambda/dp) - sum L Lambda(P_end)."""
    total = 0.0
    for s, length, end in zip(sites, lengths, ends):
        s = np.asarray(s, float)
        u = s[s <= end] - p_t
        total += float(np.sum(np.log(length * m / p0 * (u / p0) ** (m - 1.0))))
        total -= length * (max(end - p_t, 0.0) / p0) ** m
    return total


def lowest(sites) -> float:
    return min(float(s.min()) for s in sites if len(s))


def test_shifted_fit_recovers_the_threshold_law_within_its_intervals():
    # About 340 sites per data set between 36 and 100 kPa. The percentile bootstrap over runs
    # undercovers the threshold: measured over 1100 sets with 99 resamples, the 95 % intervals
    # held p_t 80.8 %, p0 83.7 %, m 86.4 %, p_q 79.2 % (see shifted_power_law_fit), and the wrong
    # values below 7 %, 0, 0, 9 %; "shifted" was preferred in >= 98 %, the shifted fit was the
    # closer one to the pooled density in 94 %, and the plain p_q was below 0.56 p_min in all.
    rng = np.random.default_rng(2026)
    q, length = 0.05, 100.0
    true_pq = PT + P0 * (-math.log1p(-q) / length) ** (1.0 / M)  # 37.9 kPa
    grid = np.linspace(0.0, 100e3, 201)
    hits = np.zeros(4, int)
    wrong = np.zeros(4, int)  # a wrong value inside: the intervals are not vacuous
    shifted = closer = plain_far_below = 0
    for i in range(60):
        sites = shifted_runs(rng, PT, P0, M)
        fit = pl.shifted_power_law_fit(sites, LENGTHS, ENDS, n_resamples=99, seed=i)
        assert fit["converged"] is True and fit["runs"] == 35
        assert fit["sites"] == sum(len(s) for s in sites)
        assert fit["resamples"].shape == (99 - fit["failed_resamples"], 3)
        assert 0.0 <= fit["p_t"] < lowest(sites) and fit["m"] >= 1.0
        b_pt, b_m = fit["resamples"][:, 0], fit["resamples"][:, 2]
        assert ((b_m >= 1.0) | (b_pt == 0.0)).all() and (b_pt >= 0.0).all()
        plain = pl.power_law_fit(sites, LENGTHS, ENDS, n_resamples=1)
        assert fit["plain_log_likelihood"] == pytest.approx(plain["log_likelihood"], rel=1e-12)
        assert fit["lr_statistic"] == pytest.approx(
            2.0 * (fit["log_likelihood"] - plain["log_likelihood"]), rel=1e-9, abs=1e-9
        )
        assert fit["lr_statistic"] >= 0.0
        shifted += fit["preferred"] == "shifted"
        crit = pl.shifted_power_law_critical_pressure(fit, length, q)
        assert crit["model"] == "shifted power law ((p-p_t)/p0)^m"
        assert crit["pressure"] > fit["p_t"] and crit["lo"] <= crit["hi"]
        # The motivating failure: the plain law from p = 0 puts p_q far below every site.
        plain_pq = pl.power_law_critical_pressure(plain, length, q)["pressure"]
        plain_far_below += plain_pq < 0.75 * lowest(sites)
        density = es.site_density(sites, LENGTHS, ENDS, grid)
        closer += pl.density_fit_distance(fit, density) < pl.density_fit_distance(plain, density)
        for k, (lo, hi, truth, bad) in enumerate(
            [
                (fit["p_t_lo"], fit["p_t_hi"], PT, PT - 15e3),
                (fit["p0_lo"], fit["p0_hi"], P0, 2.0 * P0),
                (fit["m_lo"], fit["m_hi"], M, 2.0 * M),
                (crit["lo"], crit["hi"], true_pq, true_pq - 8e3),
            ]
        ):
            hits[k] += lo <= truth <= hi
            wrong[k] += lo <= bad <= hi
    assert (hits >= 40).all(), hits  # 44, 46, 52, 42 of 60 with this seed
    assert (wrong <= 12).all(), wrong  # 4, 0, 0, 4
    assert shifted >= 54, shifted  # 60
    assert closer >= 50, closer  # 57
    assert plain_far_below == 60, plain_far_below


def test_shifted_fit_prefers_the_plain_law_on_plain_data():
    # Lambda = (p / 100 kPa)^3 from p = 0 (about 280 sites): p_t = 0 is the truth, and the
    # likelihood-ratio test at 95 % calls the threshold for at most about 5 % of the sets
    # (fewer: the chi2_1 p-value is conservative on the boundary). Measured over 1090 sets: plain
    # preferred 95.9 %.
    rng = np.random.default_rng(7)
    plain = 0
    for i in range(40):
        sites = shifted_runs(rng, 0.0, 100e3, 3.0)
        fit = pl.shifted_power_law_fit(sites, LENGTHS, ENDS, n_resamples=1, seed=i)
        assert fit["converged"] is True and fit["lr_statistic"] >= 0.0
        assert 0.0 <= fit["lr_p_value"] <= 1.0
        plain += fit["preferred"] == "plain"
    assert plain >= 34, plain


def test_shifted_fit_keeps_m_at_least_one_or_the_plain_law():
    # Below m = 1 the likelihood grows without bound as p_t -> p_min. On data from
    # (p / 100 kPa)^0.7 every threshold fit has m < 1, so only the plain law (p_t = 0) is left:
    # without the restriction p_t would sit just below the lowest site and win the LR test.
    rng = np.random.default_rng(8)
    for i in range(3):
        sites = shifted_runs(rng, 0.0, 100e3, 0.7)
        fit = pl.shifted_power_law_fit(sites, LENGTHS, ENDS, n_resamples=19, seed=i)
        plain = pl.power_law_fit(sites, LENGTHS, ENDS, n_resamples=1)
        assert plain["m"] < 1.0
        assert fit["p_t"] == 0.0 and fit["lr_statistic"] == 0.0 and fit["preferred"] == "plain"
        assert fit["m"] == pytest.approx(plain["m"], rel=1e-12)
        assert fit["p0"] == pytest.approx(plain["p0"], rel=1e-12)
        b_pt, b_m = fit["resamples"][:, 0], fit["resamples"][:, 2]
        assert ((b_m >= 1.0) | (b_pt == 0.0)).all()


def test_shifted_fit_maximises_the_direct_likelihood():
    # The profile over the grid (then refined) must find the maximum of the three-parameter
    # likelihood written out independently, found here by Nelder-Mead inside m >= 1.
    from scipy import optimize

    rng = np.random.default_rng(3)
    lengths, ends = LENGTHS[::3], np.where(np.arange(12) % 2, 100e3, 80e3)
    sites = shifted_runs(rng, PT, P0, M, lengths, ends)
    fit = pl.shifted_power_law_fit(sites, lengths, ends, n_resamples=19, seed=4)
    assert fit["converged"] is True and 0.0 < fit["p_t"] < lowest(sites)
    direct = shifted_loglik(fit["p_t"], fit["p0"], fit["m"], sites, lengths, ends)
    assert fit["log_likelihood"] == pytest.approx(direct, rel=1e-12)
    p_min = lowest(sites)

    def neg(x):
        if not (0.0 <= x[0] < p_min and x[2] >= 1.0):
            return math.inf
        return -shifted_loglik(x[0], math.exp(x[1]), x[2], sites, lengths, ends)

    res = optimize.minimize(
        neg,
        x0=[0.9 * fit["p_t"], math.log(fit["p0"]) + 0.1, fit["m"] + 0.3],
        method="Nelder-Mead",
        options={"xatol": 1e-9, "fatol": 1e-11, "maxiter": 20000},
    )
    assert res.success
    assert fit["log_likelihood"] >= -res.fun - 1e-3  # the grid's resolution in p_t
    assert fit["p_t"] == pytest.approx(res.x[0], rel=1e-2)
    assert fit["p0"] == pytest.approx(math.exp(res.x[1]), rel=1e-2)
    assert fit["m"] == pytest.approx(res.x[2], rel=1e-2)
    # Same seed, same bootstrap; another seed, another one.
    again = pl.shifted_power_law_fit(sites, lengths, ends, n_resamples=19, seed=4)
    np.testing.assert_array_equal(again["resamples"], fit["resamples"])
    other = pl.shifted_power_law_fit(sites, lengths, ends, n_resamples=19, seed=5)
    assert not np.array_equal(other["resamples"], fit["resamples"])


def test_shifted_fit_ignores_runs_that_end_below_the_threshold():
    # Runs ending at 20 kPa (below p_t) expose nothing to the shifted law: adding some leaves
    # the fit alone, while the plain law counts their exposure.
    rng = np.random.default_rng(5)
    sites = shifted_runs(rng, PT, P0, M)
    fit = pl.shifted_power_law_fit(sites, LENGTHS, ENDS, n_resamples=1)
    assert fit["p_t"] > 20e3
    more = pl.shifted_power_law_fit(
        sites + [np.array([])] * 5,
        np.r_[LENGTHS, [32.0] * 5],
        np.r_[ENDS, [20e3] * 5],
        n_resamples=1,
    )
    assert more["runs"] == 40 and more["sites"] == fit["sites"]
    for key in ("p_t", "p0", "m", "log_likelihood"):
        assert more[key] == pytest.approx(fit[key], rel=1e-12), key
    assert more["plain_log_likelihood"] < fit["plain_log_likelihood"]


def test_shifted_critical_pressure_and_density_by_hand():
    resamples = np.array(
        [[30e3, 90e3, 3.0], [35e3, 100e3, 4.0], [36e3, 110e3, 5.0], [40e3, 120e3, 4.5]]
    )
    fit = {"p_t": 35e3, "p0": 100e3, "m": 4.0, "converged": True, "resamples": resamples}
    length, q = 50.0, 0.1
    target = -math.log(1.0 - q) / length
    r = pl.shifted_power_law_critical_pressure(fit, length, q, confidence=0.9)
    assert r["model"] == "shifted power law ((p-p_t)/p0)^m"
    assert r["target_density"] == pytest.approx(target, rel=1e-12)
    assert r["pressure"] == pytest.approx(35e3 + 100e3 * target**0.25, rel=1e-12)
    each = resamples[:, 0] + resamples[:, 1] * target ** (1.0 / resamples[:, 2])
    assert r["lo"] == pytest.approx(np.quantile(each, 0.05), rel=1e-12)
    assert r["hi"] == pytest.approx(np.quantile(each, 0.95), rel=1e-12)
    dens = pl.shifted_power_law_density(fit, [0.0, 35e3, r["pressure"], 235e3])
    assert dens[0] == 0.0 and dens[1] == 0.0 and dens[3] == pytest.approx(16.0, rel=1e-12)
    assert -math.expm1(-length * dens[2]) == pytest.approx(q, rel=1e-12)
    # A plain fit's p_q is p0 (...)^(1/m): the threshold moves it up by exactly p_t.
    plain = dict(fit, resamples=resamples[:, 1:])
    del plain["p_t"]
    plain_pq = pl.power_law_critical_pressure(plain, length, q)["pressure"]
    assert r["pressure"] - plain_pq == pytest.approx(35e3, rel=1e-12)


def test_density_fit_distance_by_hand():
    grid = np.array([0.0, 40e3, 60e3, 80e3, 100e3])
    shifted = {"p_t": 20e3, "p0": 40e3, "m": 2.0, "converged": True}
    exact = (np.maximum(grid - 20e3, 0.0) / 40e3) ** 2  # 0, 0.25, 1, 2.25, 4
    result = {
        "pressure": grid,
        "density": exact.copy(),
        "lo": exact / 2,
        "hi": exact * 2,
        "count": exact,
        "exposure": np.ones(5),
    }
    assert pl.density_fit_distance(shifted, result) == pytest.approx(0.0, abs=1e-15)
    result["density"] = np.array([0.0, 0.25, 1.5, math.nan, 4.0])  # NaN: no exposure, skipped
    assert pl.density_fit_distance(shifted, result) == pytest.approx(0.5 / 4.0, rel=1e-12)
    # The plain law (p / 50 kPa)^2: 0, 0.64, 1.44, -, 4 against 0, 0.25, 1.5, -, 4.
    plain = {"p0": 50e3, "m": 2.0, "converged": True}
    assert pl.density_fit_distance(plain, result) == pytest.approx(0.39 / 4.0, rel=1e-12)
    assert math.isnan(pl.density_fit_distance(dict(plain, converged=False), result))
    result["density"] = np.zeros(5)
    assert math.isnan(pl.density_fit_distance(plain, result))


def test_shifted_fit_degenerate():
    nan_keys = (
        "p_t", "p0", "m", "log_likelihood", "plain_log_likelihood", "lr_statistic", "lr_p_value",
        "p_t_lo", "p_t_hi", "p0_lo", "p0_hi", "m_lo", "m_hi",
    )  # fmt: skip
    cases = [
        ([np.array([50e3]), np.array([])], [8.0, 8.0], [100e3, 100e3]),  # one site
        ([np.array([50e3]), np.array([50e3])], [8.0, 8.0], [100e3, 60e3]),  # one pressure
        ([np.array([]), np.array([])], [8.0, 8.0], [100e3, 100e3]),  # no site
        ([], [], []),  # no run
    ]
    for sites, lengths, ends in cases:
        fit = pl.shifted_power_law_fit(sites, lengths, ends, n_resamples=19)
        assert fit["converged"] is False and fit["preferred"] == "plain"
        assert all(math.isnan(fit[k]) for k in nan_keys), fit
        assert fit["resamples"].shape == (0, 3)
        crit = pl.shifted_power_law_critical_pressure(fit, 100.0, 0.05)
        assert math.isnan(crit["pressure"]) and math.isnan(crit["lo"]) and math.isnan(crit["hi"])
        assert np.isnan(pl.shifted_power_law_density(fit, [1e3, 1e5])).all()
        grid = np.array([0.0, 1e5])
        density = es.site_density(sites, lengths, ends, grid) if len(sites) else None
        if density is not None:
            assert math.isnan(pl.density_fit_distance(fit, density))
    # All sites on one of five runs: resamples without it (about 1/3) cannot be fitted.
    fit = pl.shifted_power_law_fit(
        [np.array([40e3, 60e3, 70e3, 80e3])] + [np.array([])] * 4,
        [8.0] * 5,
        [100e3] * 5,
        n_resamples=99,
    )
    assert fit["converged"] is True
    assert 15 <= fit["failed_resamples"] <= 50
    assert len(fit["resamples"]) + fit["failed_resamples"] == 99


SHIFTED_FIT = {"p_t": 3e4, "p0": 1e5, "m": 4.0, "converged": True, "resamples": np.empty((0, 3))}
DENSITY = es.site_density([[2.0, 3.0]], [1.0], [5.0], [1.0, 4.0])


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: pl.shifted_power_law_fit([[1.0]], [-1.0], [5.0]), "lengths"),
        (lambda: pl.shifted_power_law_fit([[1.0, np.nan]], [1.0], [5.0]), "site_pressures"),
        (lambda: pl.shifted_power_law_fit([[0.0, 1.0]], [1.0], [5.0]), "site_pressures"),
        (lambda: pl.shifted_power_law_fit([[1.0]], [0.0], [5.0]), "site_pressures"),
        (lambda: pl.shifted_power_law_fit([[1.0], [2.0]], [1.0], [5.0]), "site_pressures"),
        (lambda: pl.shifted_power_law_fit([[1.0]], [1.0], [np.nan]), "ends"),
        (lambda: pl.shifted_power_law_fit([[1.0]], [1.0], [-5.0]), "ends"),
        (lambda: pl.shifted_power_law_fit([[1.0]], [1.0], [5.0, 6.0]), "ends"),
        (lambda: pl.shifted_power_law_fit([[1.0]], [1.0], [5.0], confidence=1.0), "confidence"),
        (lambda: pl.shifted_power_law_fit([[1.0]], [1.0], [5.0], n_resamples=0), "n_resamples"),
        (lambda: pl.shifted_power_law_fit([[1.0]], [1.0], [5.0], grid_points=1), "grid_points"),
        (lambda: pl.shifted_power_law_fit([[1.0]], [1.0], [5.0], grid_points=2.5), "grid_points"),
        (lambda: pl.shifted_power_law_critical_pressure({"p0": 1.0, "m": 2.0}, 1.0, 0.5), "fit"),
        (
            lambda: pl.shifted_power_law_critical_pressure(
                dict(SHIFTED_FIT, resamples=np.ones((3, 2))), 1.0, 0.5
            ),
            "fit",
        ),
        (lambda: pl.shifted_power_law_critical_pressure(SHIFTED_FIT, 0.0, 0.5), "length_mm"),
        (lambda: pl.shifted_power_law_critical_pressure(SHIFTED_FIT, 1.0, 0.0), "probability"),
        (
            lambda: pl.shifted_power_law_critical_pressure(SHIFTED_FIT, 1.0, 0.5, confidence=2),
            "confidence",
        ),
        (lambda: pl.shifted_power_law_density(SHIFTED_FIT, [1.0, np.nan]), "pressure"),
        (lambda: pl.shifted_power_law_density(SHIFTED_FIT, [-1.0]), "pressure"),
        (lambda: pl.shifted_power_law_density({"p_t": 1.0}, [1.0]), "fit"),
        (lambda: pl.density_fit_distance(SHIFTED_FIT, {"pressure": [1.0]}), "density_result"),
        (lambda: pl.density_fit_distance(None, DENSITY), "fit"),
        (lambda: pl.density_fit_distance({"p_t": 1.0}, DENSITY), "fit"),
    ],
)
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()
