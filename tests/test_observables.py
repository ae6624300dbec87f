"""The paper's observables on cases with known answers: the knee of a constructed curve, the
breach of constructed notch depths, the front's notch against an independent binning of its air
boundary, and the run's breach event against its own curve column."""

from __future__ import annotations

import math

import numpy as np
import pytest

import drysusp as ds
from drysusp import observables
from drysusp.front import compute

kPa = 1e3


def constructed_curve(p_knee: float, amplitude: float) -> tuple[np.ndarray, np.ndarray]:
    """Linear above p_knee (w = c0 + c1 p); below it the line less amplitude ((p_knee - p) /
    p_knee)^2, so the departure from the line is known in closed form."""
    p = np.linspace(0.0, 80e3, 3201)
    c0, c1 = 0.05, 2e-7
    w = c0 + c1 * p - amplitude * np.clip((p_knee - p) / p_knee, 0, None) ** 2
    return p, w


@pytest.mark.parametrize("p_knee, amplitude", [(30e3, 0.04), (20e3, 0.02), (38e3, 0.05)])
def test_knee_of_a_constructed_curve(p_knee: float, amplitude: float) -> None:
    p, w = constructed_curve(p_knee, amplitude)
    lo = observables.KNEE_FIT[0]
    scale = observables.KNEE_DEPARTURE * (0.05 + 2e-7 * lo)
    expected = p_knee * (1 - math.sqrt(scale / amplitude))
    knee = observables.knee_pressure(p, w)
    assert knee == pytest.approx(expected, abs=30.0)  # rows every 25 Pa


def test_knee_is_nan_where_the_construction_does_not_apply() -> None:
    p, w = constructed_curve(30e3, 0.04)
    short = p <= 50e3
    assert math.isnan(observables.knee_pressure(p[short], w[short]))  # never reaches 55 kPa
    line = 0.05 + 2e-7 * p
    assert math.isnan(observables.knee_pressure(p, line))  # never leaves the line
    with pytest.raises(ValueError, match="fit"):
        observables.knee_pressure(p, w, fit=(50e3, 40e3))


def test_knee_reads_the_first_rise_of_a_pressure_that_falls_back() -> None:
    p, w = constructed_curve(30e3, 0.04)
    # A fall and a rise again (evaporation control) must not move the knee.
    p2 = np.concatenate([p, p[::-1][:400], p[-400:]])
    w2 = np.concatenate([w, w[::-1][:400] + 1.0, w[-400:] + 1.0])
    assert observables.knee_pressure(p2, w2) == pytest.approx(observables.knee_pressure(p, w))


def test_breach_pressure_is_the_first_row_at_the_depth() -> None:
    p = np.array([0.0, 1e3, 2e3, 3e3, 4e3])
    d = np.array([0.0, 10e-6, 33e-6, 20e-6, 40e-6])
    assert observables.breach_pressure(p, d, 32e-6) == 2e3
    assert math.isnan(observables.breach_pressure(p, d, 50e-6))
    with pytest.raises(ValueError, match="depth"):
        observables.breach_pressure(p, d, 0.0)


def test_water_loss_at_interpolates_and_reports_nan_when_not_reached() -> None:
    p = np.array([0.0, 30e3, 50e3])
    w = np.array([0.0, 0.03, 0.05])
    assert observables.water_loss_at(p, w, 40e3) == pytest.approx(0.04)
    assert math.isnan(observables.water_loss_at(p, w, 60e3))


def test_value_at_takes_the_first_crossing_of_a_falling_and_rising_pressure() -> None:
    # The pressure dips after an air entry; the value is read where it *first* reaches 30 kPa.
    p = np.array([0.0, 20e3, 40e3, 25e3, 35e3])
    notch = np.array([0.0, 2e-6, 6e-6, 9e-6, 12e-6])
    assert observables.value_at(p, notch, 30e3) == pytest.approx(4e-6)
    assert observables.value_at(p, notch, 0.0) == 0.0


@pytest.mark.parametrize("pressure", [5e3, 20e3, 45e3])
def test_front_notch_matches_a_binning_of_the_air_boundary(pressure: float) -> None:
    spec = ds.Specimen.generate(
        width=0.4e-3, height=0.15e-3, psd="4-32", content=0.5, film=10e-6, seed=3
    )
    front = compute(spec, pressure=pressure)
    column = 2e-6
    profile = front.air_profile(column)
    # Independent route: the drawing polylines, densely sampled, binned by numpy.
    expected = np.full(len(profile), spec.height)
    for line in front.air_boundary(points_per_radian=2000.0):
        # Straight pieces are drawn as their two ends: add points along them.
        dense = [line[:1]]
        for a, b in zip(line[:-1], line[1:]):
            n = max(1, int(np.ceil(np.hypot(*(b - a)) / (column / 8))))
            t = np.linspace(0, 1, n + 1)[1:, None]
            dense.append(a + t * (b - a))
        pts = np.concatenate(dense)
        inside = (pts[:, 0] >= 0) & (pts[:, 0] <= spec.width) & (pts[:, 1] < spec.height)
        cols = np.minimum((pts[inside, 0] / column).astype(int), len(profile) - 1)
        np.minimum.at(expected, cols, pts[inside, 1])
    # The core samples the boundary every column / 8: each low is within that of the exact one.
    assert np.max(np.abs(profile - expected)) <= column / 8 + 1e-9
    notch = front.notch(column)
    assert notch.depth == pytest.approx(np.median(expected) - expected.min(), abs=column / 4)
    assert notch.depth >= 0
    with pytest.raises(ValueError, match="column"):
        front.air_profile(0.0)


def test_breach_event_agrees_with_the_curve_column(tmp_path) -> None:
    spec = ds.Specimen.generate(
        width=0.3e-3, height=0.1e-3, psd="4-32", content=0.5, film=25e-6, seed=2
    )
    scene = ds.Scene.drying(
        spec, ds.materials.fly_ash(), drying=ds.Drying(p_max=60 * kPa, record_at=[0])
    )
    run = scene.run(progress=False)
    d_max = 2 * spec.radii.max()
    c = run.curve
    assert np.all(np.isfinite(c.notch_depth)) and np.all(c.notch_depth >= 0)
    first = observables.breach_pressure(c.pressure, c.notch_depth, d_max)
    if run.events.breach is None:
        assert math.isnan(first)
    else:
        assert run.events.breach["pressure"] == first
        assert run.events.breach["depth"] >= d_max
    s = observables.summary(run)
    assert s["water_loss_at_40kPa"] == pytest.approx(c.water_loss_at(40 * kPa))
    assert s["d_max"] == pytest.approx(d_max)


def test_each_quantity_has_one_definition():
    """The water loss at 40 kPa, its pressure and the coefficient of variation are defined once
    (observables) and read by the study, the ensembles and the reproductions."""
    from drysusp import ensemble, observables, study

    assert study.loss_at is observables.water_loss_at
    assert ensemble.LOSS_PRESSURE == study.LOSS_PRESSURE == observables.LOSS_PRESSURE
    # A curve whose pressure falls back (a rewetting): the first crossing counts.
    p = np.array([0.0, 30e3, 50e3, 20e3, 45e3])
    w = np.array([0.0, 0.01, 0.02, 0.021, 0.03])
    assert observables.water_loss_at(p, w, 40e3) == pytest.approx(0.015)
    assert observables.coefficient_of_variation([-1.0, -3.0]) == pytest.approx(
        observables.coefficient_of_variation([1.0, 3.0])
    )
    assert observables.coefficient_of_variation([2.0, 2.0]) == 0.0
    assert math.isnan(observables.coefficient_of_variation([1.0]))
