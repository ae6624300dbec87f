"""Tests of the air-entry statistics (drysusp.study.entry_stats): Kaplan-Meier curves, bootstrap
intervals, pooled Poisson site densities, the weakest-link law, the power-law fit of the site
density and the site-merging rule.

Units as in the module: pressures Pa, lengths mm, densities 1/mm. Random draws use fixed seeds;
the coverage tests draw 100 independent data sets and count how often the interval holds the
truth.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from drysusp.study import entry_power_law as pl
from drysusp.study import entry_stats as es

P0 = 60e3  # Pa: density law lambda(p) = (p / P0)^M per mm
M = 4.0


def law(p: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """Known site density (1/mm) at pressures p (Pa)."""
    return scale * (np.asarray(p, float) / P0) ** M


def draw_sites(rng: np.random.Generator, length: float, end: float) -> np.ndarray:
    """Site pressures (Pa) of one run: a Poisson process with the density law, seen up to end."""
    n = rng.poisson(law(end) * length)
    return end * rng.random(n) ** (1.0 / M)


def draw_first_events(
    rng: np.random.Generator, n: int, width: float, ends: np.ndarray, scale: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """First-event pressures at width W under the weakest link, right-censored at ends."""
    p = P0 * (rng.exponential(size=n) / (scale * width)) ** (1.0 / M)
    observed = p <= ends
    return np.where(observed, p, ends), observed


def analytic_result(grid: np.ndarray, band: float = 1.5) -> dict:
    """A site_density-shaped result with the known law and a multiplicative band."""
    d = law(grid)
    return {"pressure": grid, "density": d, "lo": d / band, "hi": d * band}


# --- Kaplan-Meier -------------------------------------------------------------------------------


def test_km_uncensored_median_is_inverted_cdf_quantile():
    t = np.array([5.0, 1.0, 4.0, 2.0, 3.0, 6.0])
    obs = np.ones(6, bool)
    p, s = es.kaplan_meier(t, obs)
    np.testing.assert_allclose(p, [1, 2, 3, 4, 5, 6])
    np.testing.assert_allclose(s, [5 / 6, 4 / 6, 3 / 6, 2 / 6, 1 / 6, 0.0], atol=1e-15)
    # By hand: CDF(3) = 1/2 is the first step reaching 1/2, so the median is 3 (not 3.5).
    assert es.km_quantile(t, obs, 0.5) == 3.0
    for q in (0.1, 0.25, 0.3, 0.5, 0.7, 0.75, 0.9):
        assert es.km_quantile(t, obs, q) == np.quantile(t, q, method="inverted_cdf")


def test_km_censored_hand_example():
    t = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    obs = np.array([True, False, True, True, False])
    p, s = es.kaplan_meier(t, obs)
    # Product over event pressures of (1 - deaths / at risk):
    # p=1: 5 at risk -> 4/5; p=2 censored; p=3: 3 at risk -> 4/5 * 2/3; p=4: 2 at risk -> * 1/2.
    s1 = 4 / 5
    s3 = s1 * (1 - 1 / 3)
    s4 = s3 * (1 - 1 / 2)
    np.testing.assert_allclose(p, [1.0, 3.0, 4.0])
    np.testing.assert_allclose(s, [s1, s3, s4], rtol=1e-12)
    assert es.km_quantile(t, obs, 0.2) == 1.0  # CDF(1) = 0.2 exactly
    assert es.km_quantile(t, obs, 0.5) == 4.0  # CDF(3) = 0.467 < 0.5 <= CDF(4) = 0.733
    assert math.isnan(es.km_quantile(t, obs, 0.8))  # never reached: the last run was censored


def test_km_tie_event_before_censoring_and_empty():
    p, s = es.kaplan_meier([1.0, 2.0, 2.0, 2.0, 3.0], [True, True, True, False, False])
    np.testing.assert_allclose(p, [1.0, 2.0])
    np.testing.assert_allclose(s, [0.8, 0.8 * (1 - 2 / 4)])
    p, s = es.kaplan_meier([], [])
    assert p.shape == (0,) and s.shape == (0,)
    p, s = es.kaplan_meier([3.0, 4.0], [False, False])
    assert p.shape == (0,) and s.shape == (0,)
    assert math.isnan(es.km_quantile([3.0, 4.0], [False, False], 0.5))


# --- first-event summary ------------------------------------------------------------------------


def test_bootstrap_median_interval_coverage_exponential():
    rng = np.random.default_rng(12345)
    scale = 40e3
    true_median = scale * math.log(2.0)
    hits = 0
    for i in range(100):
        t = rng.exponential(scale, size=20)
        r = es.first_event_summary(t, np.ones(20, bool), n_resamples=199, seed=i)
        assert r["median_lo"] <= r["median"] <= r["median_hi"]
        hits += r["median_lo"] <= true_median <= r["median_hi"]
    assert hits >= 85, hits


def test_first_event_summary_values_and_censoring():
    t = np.array([10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0])
    obs = np.array([1, 1, 1, 1, 0, 0, 0, 0], bool)
    r = es.first_event_summary(t, obs, n_resamples=199, seed=3)
    assert (r["n"], r["events"], r["censored"]) == (8, 4, 4)
    assert r["lowest"] == 10.0
    assert r["q25"] == 20.0 and r["median"] == 40.0  # CDF(40) = 1/2 exactly, no censoring before
    assert math.isnan(r["q75"])  # KM stops at 1/2
    # Half the resamples have fewer than half events: their median is undefined (+inf).
    assert r["median_hi"] == math.inf
    assert 10.0 <= r["median_lo"] <= 40.0
    again = es.first_event_summary(t, obs, n_resamples=199, seed=3)  # same seed, same interval
    assert (again["median_lo"], again["median_hi"]) == (r["median_lo"], r["median_hi"])


def test_first_event_summary_resamples_pairs():
    # Only the late runs saw their event: a paired resample's KM median is always one of the
    # event pressures 60..100 (or +inf); breaking the pairs would give events at 10..50 too.
    t = np.arange(1.0, 11.0) * 10.0
    obs = t > 50.0
    r = es.first_event_summary(t, obs, n_resamples=199, seed=1)
    assert r["median"] == 80.0  # the censored runs drop out first: S = 4/5, 3/5, 2/5 at 60-80
    assert r["median_lo"] >= 60.0


def test_first_event_summary_degenerate():
    r = es.first_event_summary([], [])
    assert r["n"] == 0 and r["events"] == 0
    assert all(
        math.isnan(r[k]) for k in ("median", "q25", "q75", "median_lo", "median_hi", "lowest")
    )
    r = es.first_event_summary([5.0, 6.0], [False, False])
    assert r["censored"] == 2 and math.isnan(r["median"]) and math.isnan(r["median_lo"])
    r = es.first_event_summary([5.0], [True])
    assert r["median"] == 5.0 and math.isnan(r["median_lo"]) and math.isnan(r["median_hi"])


# --- site density -------------------------------------------------------------------------------


def test_site_density_hand_example():
    sites = [np.array([10.0, 30.0]), np.array([20.0]), np.array([])]
    lengths = [2.0, 3.0, 5.0]
    ends = [40.0, 25.0, 40.0]
    grid = np.array([5.0, 20.0, 30.0, 50.0])
    r = es.site_density(sites, lengths, ends, grid)
    np.testing.assert_array_equal(r["pressure"], grid)
    # p=5: all runs, no site; p=20: all runs, sites 10 and 20; p=30: run 2 ended, sites 10, 30;
    # p=50: every run ended.
    np.testing.assert_array_equal(r["count"], [0.0, 2.0, 2.0, 0.0])
    np.testing.assert_array_equal(r["exposure"], [10.0, 10.0, 7.0, 0.0])
    np.testing.assert_allclose(r["density"][:3], [0.0, 0.2, 2 / 7])
    assert r["lo"][0] == 0.0
    np.testing.assert_allclose(r["hi"][0], -math.log(0.025) / 10.0, rtol=1e-10)  # N=0: -ln(a/2)
    np.testing.assert_allclose(r["lo"][1], stats.chi2.ppf(0.025, 4) / 2 / 10.0)
    np.testing.assert_allclose(r["hi"][2], stats.chi2.ppf(0.975, 6) / 2 / 7.0)
    assert all(math.isnan(r[k][3]) for k in ("density", "lo", "hi"))
    empty = es.site_density([], [], [], grid)
    assert np.isnan(empty["density"]).all() and (empty["exposure"] == 0).all()


def test_site_density_poisson_coverage():
    rng = np.random.default_rng(2024)
    grid = np.array([30e3, 50e3, 70e3, 90e3])
    hits = np.zeros(len(grid), int)
    for _ in range(100):
        n_runs = int(rng.integers(5, 21))
        lengths = rng.choice([2.0, 8.0, 32.0], size=n_runs)
        ends = np.where(rng.random(n_runs) < 0.3, 80e3, 100e3)
        sites = [draw_sites(rng, L, e) for L, e in zip(lengths, ends)]
        r = es.site_density(sites, lengths, ends, grid)
        truth = law(grid)
        hits += (r["lo"] <= truth) & (truth <= r["hi"])
    assert (hits >= 90).all(), hits


# --- the weakest link ---------------------------------------------------------------------------


def test_weakest_link_survival_and_quantile_exact():
    grid = np.linspace(1e3, 100e3, 991)  # 100 Pa steps
    step = grid[1] - grid[0]
    width = 2.0
    d = law(grid)
    np.testing.assert_allclose(
        es.weakest_link_survival(d, width), np.exp(-d * width), rtol=0, atol=1e-12
    )
    # Band swap: the hi density is the low survival.
    assert (es.weakest_link_survival(2 * d, width) <= es.weakest_link_survival(d, width)).all()
    p_med = P0 * (math.log(2.0) / width) ** (1.0 / M)
    got = es.predicted_quantile(grid, d, width, 0.5)
    assert p_med <= got < p_med + step
    p_90 = P0 * (-math.log(0.1) / width) ** (1.0 / M)
    assert p_90 <= es.predicted_quantile(grid, d, width, 0.9) < p_90 + step
    assert math.isnan(es.predicted_quantile(grid, d * 1e-9, width, 0.5))


def test_weakest_link_check_accepts_true_law_rejects_four_times_density():
    grid = np.linspace(1e3, 100e3, 991)
    width = 2.0
    result = analytic_result(grid, band=1.5)
    rng = np.random.default_rng(7)
    ends = np.where(np.arange(50) % 2 == 0, 60e3, 100e3)  # half the runs end early

    t, obs = draw_first_events(rng, 50, width, ends)
    good = es.weakest_link_check(result, width, t, obs, n_resamples=199, seed=4)
    assert good["n"] == 50
    assert good["predicted_median_lo"] < good["predicted_median"] < good["predicted_median_hi"]
    lo_true = P0 * (math.log(2.0) / (1.5 * width)) ** (1.0 / M)
    hi_true = P0 * (1.5 * math.log(2.0) / width) ** (1.0 / M)
    assert lo_true <= good["predicted_median_lo"] < lo_true + 100.0
    assert hi_true <= good["predicted_median_hi"] < hi_true + 100.0
    np.testing.assert_allclose(good["ks_critical"], stats.kstwo.ppf(0.95, 50))
    # The observed median's interval is first_event_summary's, with the same resampling.
    summary = es.first_event_summary(t, obs, n_resamples=199, seed=4)
    assert good["observed_median"] == summary["median"]
    assert (good["observed_median_lo"], good["observed_median_hi"]) == (
        summary["median_lo"],
        summary["median_hi"],
    )
    assert good["median_inside"] is True
    assert 0.0 <= good["ks_distance_band"] <= good["ks_distance"] <= good["ks_critical"]
    assert good["supported"] is True

    t4, obs4 = draw_first_events(rng, 50, width, ends, scale=4.0)
    bad = es.weakest_link_check(result, width, t4, obs4, n_resamples=199, seed=4)
    assert bad["observed_median_hi"] < bad["predicted_median_lo"]  # the intervals do not overlap
    assert bad["median_inside"] is False
    assert bad["ks_distance_band"] > bad["ks_critical"]
    assert bad["supported"] is False


def estimated_density(rng: np.random.Generator, n_runs: int, length: float) -> dict:
    """site_density of n_runs simulated runs of the given length (mm), all run to 100 kPa."""
    grid = np.linspace(1e3, 100e3, 991)
    sites = [draw_sites(rng, length, 100e3) for _ in range(n_runs)]
    return es.site_density(sites, [length] * n_runs, [100e3] * n_runs, grid)


@pytest.mark.parametrize(("seed", "n_runs", "length"), [(3, 5, 8.0), (11, 20, 32.0)])
def test_weakest_link_check_with_estimated_density(seed, n_runs, length):
    # The density comes from runs (few, short ones in the first case): its noise must not count
    # as a misfit of the law. With seed 3 the KM curve is farther from the central prediction
    # than ks_critical, yet inside the band the density's interval allows.
    rng = np.random.default_rng(seed)
    width = 2.0
    ends = np.where(np.arange(50) % 2 == 0, 60e3, 100e3)
    dr = estimated_density(rng, n_runs, length)
    t, obs = draw_first_events(rng, 50, width, ends)
    good = es.weakest_link_check(dr, width, t, obs, n_resamples=199, seed=seed)
    if n_runs == 5:
        assert good["ks_distance"] > good["ks_critical"]  # the central prediction alone fails
    assert good["ks_distance_band"] <= good["ks_critical"]
    assert good["median_inside"] is True
    assert good["supported"] is True

    t4, obs4 = draw_first_events(rng, 50, width, ends, scale=4.0)
    bad = es.weakest_link_check(dr, width, t4, obs4, n_resamples=199, seed=seed)
    assert bad["ks_distance_band"] > bad["ks_critical"]
    assert bad["supported"] is False


def test_weakest_link_check_error_rates_with_estimated_density():
    # 20 data sets of the small configuration (5 runs x 8 mm): the true law is supported nearly
    # always, a 4x-density law nearly never (the docstring's 200-set rates: 99.5 % and 4.5 %).
    rng = np.random.default_rng(99)
    width = 2.0
    ends = np.where(np.arange(50) % 2 == 0, 60e3, 100e3)
    true_ok = false_ok = 0
    for i in range(20):
        dr = estimated_density(rng, 5, 8.0)
        t, obs = draw_first_events(rng, 50, width, ends)
        true_ok += es.weakest_link_check(dr, width, t, obs, n_resamples=199, seed=i)["supported"]
        t4, obs4 = draw_first_events(rng, 50, width, ends, scale=4.0)
        r4 = es.weakest_link_check(dr, width, t4, obs4, n_resamples=199, seed=i)
        false_ok += r4["supported"]
    assert true_ok >= 18, true_ok
    assert false_ok <= 3, false_ok


def test_weakest_link_ks_distance_hand_example():
    grid = np.array([0.0, 10.0, 20.0, 30.0])
    result = {"pressure": grid, "density": np.array([0.0, 0.1, 3.0, 5.0])}
    result["lo"] = result["hi"] = result["density"]
    width = 1.0
    t = np.array([15.0, 25.0, 5.0])
    obs = np.array([True, True, False])
    r = es.weakest_link_check(result, width, t, obs)
    # KM: 1 -> 0.5 at 15, 0.5 -> 0 at 25 (the run censored at 5 drops out before). S_W is taken
    # at the grid point below: S_W(15) = exp(-0.1), S_W(25) = exp(-3). The largest gap is on the
    # left of the step at 25: |0.5 - exp(-3)| = 0.45 > |0.5 - exp(-0.1)| = 0.40.
    s15, s25 = math.exp(-0.1), math.exp(-3.0)
    want = max(abs(1 - s15), abs(0.5 - s15), abs(0.5 - s25), abs(0.0 - s25))
    assert want == abs(0.5 - s25)
    assert r["ks_distance"] == pytest.approx(want, rel=1e-12)
    assert r["ks_distance_band"] == pytest.approx(want, rel=1e-12)  # a band of zero width
    assert r["observed_median"] == 15.0

    # A band of half to twice the density: S_W(hi) = exp(-0.2), S_W(lo) = exp(-0.05) at 15 and
    # exp(-6), exp(-1.5) at 25. Above the band before a step: 1 - exp(-0.05), 0.5 - exp(-1.5);
    # below it after: exp(-0.2) - 0.5 (the largest), exp(-6) - 0.
    banded = dict(result, lo=result["density"] / 2.0, hi=result["density"] * 2.0)
    r = es.weakest_link_check(banded, width, t, obs, n_resamples=199)
    assert r["ks_distance"] == pytest.approx(want, rel=1e-12)  # the central distance stays
    want_band = max(1 - math.exp(-0.05), 0.5 - math.exp(-1.5), math.exp(-0.2) - 0.5, math.exp(-6))
    assert want_band == math.exp(-0.2) - 0.5
    assert r["ks_distance_band"] == pytest.approx(want_band, rel=1e-12)
    # No density bound at all: the KM curve lies inside the band [0, 1].
    wide = dict(result, lo=np.zeros(4), hi=np.full(4, 1e9))
    r = es.weakest_link_check(wide, width, t, obs, n_resamples=199)
    assert r["ks_distance_band"] == 0.0
    assert math.isnan(r["predicted_median_hi"])  # the lo curve never reaches 1/2: unbounded

    # One run has no bootstrap interval: the median test fails and the law is not supported.
    one = es.weakest_link_check(result, width, [15.0], [True], n_resamples=199)
    assert math.isnan(one["observed_median_lo"]) and one["median_inside"] is False
    assert one["supported"] is False


# --- critical pressure --------------------------------------------------------------------------


def test_critical_pressure_analytic_inverse():
    grid = np.linspace(1e3, 100e3, 991)
    result = analytic_result(grid, band=2.0)
    result["count"] = np.full(len(grid), 1e6)  # so much data that nothing is extrapolated
    result["exposure"] = np.full(len(grid), 1e6)
    length, prob = 3.0, 0.9
    target = -math.log(1 - prob) / length
    r = es.critical_pressure(result, length, prob)
    assert r["target_density"] == pytest.approx(target, rel=1e-12)
    want = P0 * target ** (1.0 / M)
    assert want <= r["pressure"] < want + 100.0
    want_lo = P0 * (target / 2.0) ** (1.0 / M)
    want_hi = P0 * (target * 2.0) ** (1.0 / M)
    assert want_lo <= r["lo"] < want_lo + 100.0
    assert want_hi <= r["hi"] < want_hi + 100.0
    assert r["extrapolation"] is False
    assert math.isnan(es.critical_pressure(result, 1e-6, 0.9)["pressure"])  # beyond the grid


def test_critical_pressure_extrapolation_flag():
    # Three runs of 10 mm (30 mm observed); each opens one site per kPa from 40 kPa on.
    sites = [np.arange(40e3, 70e3, 1e3) + 100.0 * (k + 1) for k in range(3)]
    grid = np.arange(30e3, 71e3, 1e3)
    r = es.site_density(sites, [10.0, 10.0, 10.0], [70e3] * 3, grid)
    short = es.critical_pressure(r, 1.0, 0.5)
    # ln 2 / mm needs 20.8 of the 30 mm's sites: 7 per run, the 7th at 46.1-46.3 kPa.
    assert short["pressure"] == 47e3
    assert short["lowest_observed"] == 41e3
    assert short["extrapolation"] is False
    long = es.critical_pressure(r, 100.0, 0.5)
    assert long["target_density"] == pytest.approx(math.log(2) / 100.0)
    assert long["extrapolation"] is True  # 0.0069 / mm < 1 / 30 mm
    assert long["pressure"] == long["lowest_observed"] == 41e3
    assert "bounded above" in long["note"] and "not bounded below" in long["note"]
    none = es.critical_pressure(es.site_density([[]], [5.0], [70e3], grid), 1.0, 0.5)
    assert math.isnan(none["pressure"]) and math.isnan(none["lowest_observed"])


# --- comparing groups ---------------------------------------------------------------------------


def weibull(rng: np.random.Generator, median: float, n: int, shape: float = 8.0) -> np.ndarray:
    """Weibull first-event pressures (Pa) with the given median."""
    return median * (rng.exponential(size=n) / math.log(2.0)) ** (1.0 / shape)


def test_compare_first_events_separated_and_same_law():
    rng = np.random.default_rng(11)
    a = weibull(rng, 50e3, 20)
    b = weibull(rng, 30e3, 20)
    ones = np.ones(20, bool)
    r = es.compare_first_events(a, ones, b, ones)
    assert r["test"] == "logrank"
    assert r["decided"] is True and r["p_value"] < 1e-4
    assert r["direction"] == "lower"
    assert r["median_a"] == es.km_quantile(a, ones, 0.5)
    assert r["median_b"] < r["median_a"]

    c = weibull(rng, 50e3, 20)
    same = es.compare_first_events(a, ones, c, ones)
    assert same["decided"] is False and same["p_value"] > 0.05

    near = es.compare_first_events(a, ones, weibull(rng, 45e3, 20), ones)
    assert isinstance(r["seeds_needed"], int) and isinstance(near["seeds_needed"], int)
    assert 2 <= r["seeds_needed"] < near["seeds_needed"]


def test_compare_first_events_seeds_needed_by_hand():
    a = np.arange(1.0, 9.0) * 10.0  # quartiles 20, 40, 60 (inverted CDF): IQR 40
    b = a + 5.0  # same IQR, median 45
    ones = np.ones(8, bool)
    r = es.compare_first_events(a, ones, b, ones)
    z = stats.norm.ppf(0.975) + stats.norm.ppf(0.8)
    sigma = 40.0 / 1.349
    assert r["seeds_needed"] == math.ceil(2 * z**2 * sigma**2 / 5.0**2)
    assert r["direction"] == "higher"
    tie = es.compare_first_events(a, ones, a, ones)
    assert tie["seeds_needed"] == math.inf and tie["direction"] == "equal"
    # Censored b: its median is undefined, counts as +inf, and the sample size is undefined.
    cens = es.compare_first_events(a, ones, a, np.zeros(8, bool))
    assert cens["direction"] == "higher" and math.isnan(cens["seeds_needed"])
    assert cens["decided"] is True  # a opens at every seed, b never before its end
    empty = es.compare_first_events([], [], a, ones)
    assert math.isnan(empty["p_value"]) and empty["decided"] is False


def test_compare_first_events_falls_back_to_mann_whitney(monkeypatch):
    rng = np.random.default_rng(5)
    a, b = weibull(rng, 50e3, 12), weibull(rng, 40e3, 12)
    ones = np.ones(12, bool)
    monkeypatch.delattr(stats, "logrank")
    r = es.compare_first_events(a, ones, b, ones)
    assert r["test"] == "mannwhitneyu"
    assert r["p_value"] == pytest.approx(stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)


# --- site merging -------------------------------------------------------------------------------


def test_merge_sites_chain_far_apart_and_order():
    # A chain: 0.6 joins the site at 0; 1.2 is 1.2 from that site (it does not creep): new site.
    x, p, n = es.merge_sites([0.0, 0.6, 1.2], [10.0, 20.0, 30.0], 1.0)
    np.testing.assert_array_equal(x, [0.0, 1.2])
    np.testing.assert_array_equal(p, [10.0, 30.0])
    np.testing.assert_array_equal(n, [2, 1])
    # Far apart: every entry is its own site.
    x, p, n = es.merge_sites([0.0, 5.0, 10.0], [3.0, 2.0, 1.0], 1.0)
    np.testing.assert_array_equal(x, [0.0, 5.0, 10.0])
    np.testing.assert_array_equal(n, [1, 1, 1])
    # Order matters: taken from the middle first, all three join the site at 0.6.
    x, p, n = es.merge_sites([0.6, 0.0, 1.2], [20.0, 10.0, 30.0], 1.0)
    np.testing.assert_array_equal(x, [0.6])
    np.testing.assert_array_equal(p, [20.0])
    np.testing.assert_array_equal(n, [3])
    # Nearest of two candidate sites: 0.75 ties (joins the first), 1.0 joins 1.5 (0.5 away).
    x, p, n = es.merge_sites([0.0, 1.5, 0.75, 1.0], [1.0, 2.0, 3.0, 4.0], 1.0)
    np.testing.assert_array_equal(x, [0.0, 1.5])
    np.testing.assert_array_equal(p, [1.0, 2.0])
    np.testing.assert_array_equal(n, [2, 2])
    # Exactly at the distance does not join ("closer than").
    x, p, n = es.merge_sites([0.0, 1.0], [1.0, 2.0], 1.0)
    np.testing.assert_array_equal(n, [1, 1])
    x, p, n = es.merge_sites([], [], 1.0)
    assert x.shape == p.shape == n.shape == (0,)


# --- power-law (Weibull) site density -----------------------------------------------------------

PL_P0 = 150e3  # Pa: the power law Lambda(p) = (p / PL_P0)^PL_M per mm of the recovery test
PL_M = 5.0


def power_law_runs(
    rng: np.random.Generator, lengths: np.ndarray, ends: np.ndarray
) -> list[np.ndarray]:
    """Site pressures (Pa) of runs under Lambda = (p / PL_P0)^PL_M: a Poisson count with mean
    L Lambda(P_end), then pressures by inversion of Lambda(p) / Lambda(P_end) = (p / P_end)^m."""
    return [
        end * rng.random(rng.poisson(length * (end / PL_P0) ** PL_M)) ** (1.0 / PL_M)
        for length, end in zip(lengths, ends)
    ]


def power_law_loglik(log_p0: float, m: float, sites, lengths, ends) -> float:
    """The pooled log-likelihood written out directly: sum ln(L dLambda/dp) - sum L Lambda(P)."""
    p0 = math.exp(log_p0)
    total = 0.0
    for s, length, end in zip(sites, lengths, ends):
        s = np.asarray(s, float)
        s = s[s <= end]
        total += float(np.sum(np.log(length * m / p0 * (s / p0) ** (m - 1.0))))
        total -= length * (end / p0) ** m
    return total


def test_power_law_fit_recovers_the_law_within_its_intervals():
    # 20 runs x 8 mm and 10 x 32 mm, every third one ending at 70 kPa instead of 100 kPa:
    # about 45 sites per data set. Measured over 1000 data sets (99 resamples): p0 inside its
    # 95 % interval 89.6 %, m 89.7 %, p_q 89.9 % (the percentile bootstrap of a small sample
    # undercovers a little; 999 resamples, 200 sets: 93.5, 91.5, 89.5 %).
    rng = np.random.default_rng(2025)
    lengths = np.r_[np.full(20, 8.0), np.full(10, 32.0)]
    ends = np.where(np.arange(30) % 3 == 0, 70e3, 100e3)
    true_pq = PL_P0 * (-math.log(0.95) / 100.0) ** (1.0 / PL_M)  # 32.9 kPa: below every site
    hits = np.zeros(3, int)
    wrong = np.zeros(3, int)  # how often twice the truth is inside: the intervals are not vacuous
    below_lowest = 0
    for i in range(100):
        sites = power_law_runs(rng, lengths, ends)
        fit = pl.power_law_fit(sites, lengths, ends, n_resamples=99, seed=i)
        assert fit["converged"] is True and fit["runs"] == 30
        assert fit["sites"] == sum(len(s) for s in sites)
        assert fit["resamples"].shape == (99 - fit["failed_resamples"], 2)
        assert fit["p0_lo"] <= fit["p0"] <= fit["p0_hi"] and fit["m_lo"] <= fit["m"] <= fit["m_hi"]
        crit = pl.power_law_critical_pressure(fit, 100.0, 0.05)
        assert crit["lo"] <= crit["pressure"] <= crit["hi"]
        below_lowest += crit["pressure"] < min(s.min() for s in sites if len(s))
        for k, (lo, hi, truth) in enumerate(
            [
                (fit["p0_lo"], fit["p0_hi"], PL_P0),
                (fit["m_lo"], fit["m_hi"], PL_M),
                (crit["lo"], crit["hi"], true_pq),
            ]
        ):
            hits[k] += lo <= truth <= hi
            wrong[k] += lo <= 2.0 * truth <= hi
    assert (hits >= 85).all(), hits  # 90, 88, 87 with this seed
    assert (wrong <= 10).all(), wrong  # 0, 2, 0
    # The point of the fit: p_q extrapolates below the data. On 480 mm the chance of a site
    # below the true p_q is 1 - exp(-480 Lambda(p_q)) = 22 %: 70 of these 100 sets lie above it.
    assert below_lowest >= 55, below_lowest


def test_power_law_fit_shared_end_closed_form():
    # One shared end P: m_hat = N / sum ln(P / p_i) and p0_hat = P (L_total / N)^(1 / m_hat).
    rng = np.random.default_rng(8)
    end = 100e3
    lengths = np.array([4.0, 8.0, 16.0, 8.0])
    sites = [end * rng.random(k) ** 0.25 for k in (3, 0, 9, 5)]
    pooled = np.concatenate(sites)
    sites[1] = np.array([120e3])  # above the end: not observed, ignored
    fit = pl.power_law_fit(sites, lengths, [end] * 4, n_resamples=19)
    n = len(pooled)
    m = n / np.sum(np.log(end / pooled))
    assert fit["sites"] == n == 17
    assert fit["converged"] is True
    assert fit["m"] == pytest.approx(m, rel=1e-6)
    assert fit["p0"] == pytest.approx(end * (lengths.sum() / n) ** (1.0 / m), rel=1e-6)


def test_power_law_fit_maximises_the_direct_likelihood():
    # Mixed ends and lengths (no closed form): the profile root must be the maximum of the
    # two-parameter likelihood written out independently, found here by Nelder-Mead.
    from scipy import optimize

    sites = [
        np.array([30e3, 52e3, 61e3]),
        np.array([45e3]),
        np.array([38e3, 49e3, 66e3, 70e3]),
        np.array([]),
        np.array([57e3, 90e3]),
    ]
    lengths = [8.0, 2.0, 32.0, 8.0, 16.0]
    ends = [70e3, 50e3, 100e3, 60e3, 95e3]
    fit = pl.power_law_fit(sites, lengths, ends, n_resamples=49, seed=2)
    assert fit["converged"] is True and fit["sites"] == 10 and fit["runs"] == 5

    def neg(x):
        return -power_law_loglik(x[0], x[1], sites, lengths, ends)

    res = optimize.minimize(
        neg,
        x0=[math.log(200e3), 2.0],
        method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 20000},
    )
    assert res.success
    assert fit["p0"] == pytest.approx(math.exp(res.x[0]), rel=1e-5)
    assert fit["m"] == pytest.approx(res.x[1], rel=1e-5)
    best = power_law_loglik(math.log(fit["p0"]), fit["m"], sites, lengths, ends)
    assert fit["log_likelihood"] == pytest.approx(best, rel=1e-12)
    assert best >= -res.fun - 1e-9
    # Same seed, same bootstrap; another seed, another one.
    again = pl.power_law_fit(sites, lengths, ends, n_resamples=49, seed=2)
    np.testing.assert_array_equal(again["resamples"], fit["resamples"])
    other = pl.power_law_fit(sites, lengths, ends, n_resamples=49, seed=3)
    assert not np.array_equal(other["resamples"], fit["resamples"])


def test_power_law_critical_pressure_and_density_by_hand():
    resamples = np.array([[90e3, 3.0], [100e3, 4.0], [110e3, 5.0], [120e3, 4.5]])
    fit = {"p0": 100e3, "m": 4.0, "converged": True, "resamples": resamples}
    length, q = 50.0, 0.1
    target = -math.log(1.0 - q) / length
    r = pl.power_law_critical_pressure(fit, length, q, confidence=0.9)
    assert r["model"] == "power law (p/p0)^m"
    assert r["target_density"] == pytest.approx(target, rel=1e-12)
    assert r["pressure"] == pytest.approx(100e3 * target**0.25, rel=1e-12)
    each = resamples[:, 0] * target ** (1.0 / resamples[:, 1])
    assert r["lo"] == pytest.approx(np.quantile(each, 0.05), rel=1e-12)
    assert r["hi"] == pytest.approx(np.quantile(each, 0.95), rel=1e-12)
    # The weakest link at p_q: probability q of at least one site on L mm.
    dens = pl.power_law_density(fit, [0.0, r["pressure"], 200e3])
    assert dens[0] == 0.0 and dens[2] == pytest.approx(16.0, rel=1e-12)
    assert -math.expm1(-length * dens[1]) == pytest.approx(q, rel=1e-12)


def test_power_law_fit_degenerate():
    nan_keys = ("p0", "m", "p0_lo", "p0_hi", "m_lo", "m_hi", "log_likelihood")
    cases = [
        ([np.array([50e3]), np.array([])], [8.0, 8.0], [100e3, 100e3]),  # one site
        ([np.array([50e3]), np.array([50e3])], [8.0, 8.0], [100e3, 60e3]),  # one pressure
        ([np.array([]), np.array([])], [8.0, 8.0], [100e3, 100e3]),  # no site
        ([], [], []),  # no run
    ]
    for sites, lengths, ends in cases:
        fit = pl.power_law_fit(sites, lengths, ends, n_resamples=19)
        assert fit["converged"] is False
        assert all(math.isnan(fit[k]) for k in nan_keys), fit
        assert fit["resamples"].shape == (0, 2)
        crit = pl.power_law_critical_pressure(fit, 100.0, 0.05)
        assert math.isnan(crit["pressure"]) and math.isnan(crit["lo"]) and math.isnan(crit["hi"])
        assert np.isnan(pl.power_law_density(fit, [1e3, 1e5])).all()
    # All sites on one of five runs: resamples without it (about 1/3) cannot be fitted.
    fit = pl.power_law_fit(
        [np.array([40e3, 60e3, 80e3])] + [np.array([])] * 4, [8.0] * 5, [100e3] * 5, n_resamples=99
    )
    assert fit["converged"] is True
    assert 15 <= fit["failed_resamples"] <= 50
    assert len(fit["resamples"]) + fit["failed_resamples"] == 99


# --- bad input ----------------------------------------------------------------------------------

PL_FIT = {"p0": 1e5, "m": 4.0, "converged": True, "resamples": np.empty((0, 2))}


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: es.site_density([[1.0]], [-1.0], [5.0], [1.0]), "lengths"),
        (lambda: es.site_density([[np.nan]], [1.0], [5.0], [1.0]), "site_pressures"),
        (lambda: es.site_density([[1.0]], [1.0], [np.nan], [1.0]), "ends"),
        (lambda: es.site_density([[1.0], [2.0]], [1.0], [5.0], [1.0]), "site_pressures"),
        (lambda: es.site_density([[1.0]], [1.0], [5.0, 6.0], [1.0]), "ends"),
        (lambda: es.site_density([[1.0]], [1.0], [5.0], [1.0], confidence=1.5), "confidence"),
        (lambda: es.kaplan_meier([1.0, np.nan], [True, True]), "times"),
        (lambda: es.kaplan_meier([1.0, 2.0], [True]), "observed"),
        (lambda: es.km_quantile([1.0], [True], 1.0), "q"),
        (lambda: es.first_event_summary([1.0, 2.0], [1, 1], confidence=1.5), "confidence"),
        (lambda: es.compare_first_events([1.0], [1], [2.0], [1], confidence=1.5), "confidence"),
        (lambda: es.compare_first_events([np.nan], [1], [2.0], [1]), "a_times"),
        (lambda: es.compare_first_events([1.0], [1], [2.0], [1, 1]), "b_observed"),
        (lambda: es.weakest_link_survival([0.1], -2.0), "width_mm"),
        (
            lambda: es.weakest_link_check(
                analytic_result(np.array([1.0])), 1.0, [1.0], [1], n_resamples=0
            ),
            "n_resamples",
        ),
        (lambda: es.predicted_quantile([1.0, 2.0], [0.1], 1.0, 0.5), "density"),
        (lambda: es.critical_pressure(analytic_result(np.array([1.0])), -1.0, 0.5), "length_mm"),
        (lambda: es.merge_sites([0.0, 1.0], [1.0], 1.0), "pressure"),
        (lambda: es.merge_sites([0.0], [np.nan], 1.0), "pressure"),
        (lambda: es.merge_sites([0.0], [1.0], -1.0), "distance"),
        (lambda: pl.power_law_fit([[1.0]], [-1.0], [5.0]), "lengths"),
        (lambda: pl.power_law_fit([[1.0, np.nan]], [1.0], [5.0]), "site_pressures"),
        (lambda: pl.power_law_fit([[0.0, 1.0]], [1.0], [5.0]), "site_pressures"),
        (lambda: pl.power_law_fit([[1.0]], [0.0], [5.0]), "site_pressures"),
        (lambda: pl.power_law_fit([[1.0]], [1.0], [np.nan]), "ends"),
        (lambda: pl.power_law_fit([[1.0]], [1.0], [np.inf]), "ends"),
        (lambda: pl.power_law_fit([[1.0], [2.0]], [1.0], [5.0]), "site_pressures"),
        (lambda: pl.power_law_fit([[1.0]], [1.0], [5.0], confidence=0.0), "confidence"),
        (lambda: pl.power_law_fit([[1.0]], [1.0], [5.0], n_resamples=0), "n_resamples"),
        (lambda: pl.power_law_critical_pressure({"p0": 1.0}, 1.0, 0.5), "fit"),
        (lambda: pl.power_law_critical_pressure(PL_FIT, -1.0, 0.5), "length_mm"),
        (lambda: pl.power_law_critical_pressure(PL_FIT, 1.0, 1.0), "probability"),
        (lambda: pl.power_law_density(PL_FIT, [1.0, np.nan]), "pressure"),
        (lambda: pl.power_law_density(PL_FIT, [-1.0]), "pressure"),
    ],
)
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()
