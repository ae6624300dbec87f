"""Drying driven by evaporation and controlled curing (the paper's section 1, Fig. 3), through the
installed package."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import drysusp as ds
from drysusp import kPa, observables, scenefile

RATE = 0.5 / 3600.0  # kg/m^2/s: 0.5 kg/m^2/h
ACCELERATION = 1e6


def water_tolerance(target):
    return np.maximum(1e-7, 1e-6 * np.abs(target))


@pytest.fixture(scope="module")
def quick():
    base = ds.Scene.default(quick=True)
    return base.specimen, base.material


@pytest.fixture(scope="module")
def evaporation_run(quick):
    spec, material = quick
    return ds.Scene.drying(
        spec,
        material,
        drying=ds.Drying(p_max=100 * kPa, record_at=[0], control="evaporation"),
        evaporation=ds.Evaporation(rate=RATE, time_acceleration=ACCELERATION),
    ).run(progress=False)


def test_the_water_loss_is_the_evaporated_water_and_grows_strictly(evaporation_run):
    c = evaporation_run.curve
    assert len(c) > 100
    body = slice(1, len(c) - 1)  # the last row is the end (the search gave up at p_max)
    expected = RATE * ACCELERATION * c.pseudo_time[body]
    assert np.all(np.abs(c.water_loss[body] - expected) <= water_tolerance(expected))
    assert np.all(np.diff(c.water_loss[:-1]) > 0)
    np.testing.assert_allclose(c.real_time, c.pseudo_time * ACCELERATION)
    # The front holds exactly the water left, except while a pore drains at its entry pressure
    # (then it still holds more water than is left: the deficit lies below the control).
    miss = c.water_loss[body] - c.water_deficit[body]
    off = np.abs(miss) > water_tolerance(c.water_loss[body])
    assert np.all(miss[off] > 0)
    assert off.sum() <= 0.05 * len(miss)


def test_the_pressure_falls_where_air_enters_a_pore(evaporation_run):
    c, events = evaporation_run.curve, evaporation_run.events
    assert events.jumps, "no deficit jump: the check proves nothing"
    assert np.any(np.diff(c.pressure) < 0)
    assert events.air_entry is not None
    assert evaporation_run.metadata["scene"]["drying"]["control"] == "evaporation"


def test_controlled_curing_keeps_the_pressure_below_the_entry_value(quick, evaporation_run):
    spec, material = quick
    entry = evaporation_run.events.air_entry["pressure"]
    threshold, target = 0.8 * entry, 0.4 * entry
    run = ds.Scene.drying(
        spec,
        material,
        drying=ds.Drying(p_max=100 * kPa, record_at=[0], control="evaporation", time_max=400.0),
        evaporation=ds.Evaporation(rate=RATE, time_acceleration=ACCELERATION),
        curing={"threshold": threshold, "rewet_to": target},
    ).run(progress=False)
    rewets = run.events.rewets
    assert len(rewets) >= 2
    for e in rewets:
        assert e["pressure_before"] >= threshold
        # Water is added until the pressure found is at the target (within one front update).
        assert 0.9 * target <= e["pressure_after"] <= target
        assert e["water_added"] > 0 and e["duration"] > 0
    assert run.events.air_entry is None, run.events.air_entry
    assert run.events.end["reason"] == "time_max"
    # The saw tooth: the curve's pressure stays below the threshold plus one front update's rise,
    # and comes back down to the target after each rewetting.
    c = run.curve
    assert c.pressure.max() < 1.1 * threshold
    assert np.sum(c.pressure <= target) >= len(rewets)
    ax = run.plot.pressure_time(unit="s")
    assert ax.get_xlabel() == "time [s]"


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(drying={"control": "wind"}), "drying.control"),
        (
            dict(drying={"control": "evaporation"}, evaporation={"rate": 0.0}),
            "evaporation.rate",
        ),
        (
            dict(drying={"control": "evaporation"}, evaporation={"time_acceleration": -1.0}),
            "evaporation.time_acceleration",
        ),
        (dict(curing=ds.Curing(), drying={"time_max": 10.0}), "curing"),
        (dict(drying={"control": "evaporation"}, curing=ds.Curing()), "drying.time_max"),
        (
            dict(
                drying={"control": "evaporation", "time_max": 10.0},
                curing=ds.Curing(threshold=4e4, rewet_to=5e4),
            ),
            "curing.rewet_to",
        ),
        (dict(curing={"no_such_field": 1.0}), "curing.no_such_field"),
    ],
)
def test_bad_programme_options_name_the_parameter(quick, kwargs, name):
    spec, material = quick
    with pytest.raises(ValueError, match=f"^{name}"):
        ds.Scene.drying(spec, material, **kwargs)


def test_the_curing_scene_file_reads():
    path = pathlib.Path(__file__).resolve().parents[1] / "benches" / "curing.toml"
    scene = ds.Scene.from_file(str(path))
    o = scene.options
    assert o["drying"]["control"] == "evaporation"
    assert o["curing"]["rewet_to"] < o["curing"]["threshold"]
    assert o["drying"]["time_max"] > 0


def test_water_loss_at_a_pressure_is_read_where_the_pressure_first_reaches_it():
    from drysusp.results import Curve

    columns = {name: np.zeros(5) for name in Curve.__dataclass_fields__}
    columns["pressure"] = np.array([0.0, 30e3, 50e3, 20e3, 60e3])
    columns["water_loss"] = np.array([0.0, 0.01, 0.02, 0.03, 0.04])
    curve = Curve.from_columns(columns)
    assert curve.water_loss_at(40e3) == pytest.approx(0.015)
    assert curve.water_loss_at(55e3) == pytest.approx(0.03 + 35 / 40 * 0.01)
    with pytest.raises(ValueError, match="pressure"):
        curve.water_loss_at(70e3)


def test_the_default_time_scale_gives_evaporation_the_ramps_cost():
    """time_acceleration = "auto" (the default): evaporation control on a 0.3 mm x 0.12 mm
    specimen reaches 40 kPa in steps of the order of the pressure ramp's (measured 8304 against
    18982) with the same water loss; at 1 real s per pseudo s it would take days and warns."""
    import warnings

    spec = ds.Specimen.generate(0.3e-3, 0.12e-3, "4-32", 0.5, 30e-6, 1)
    runs = {}
    for control in ("pressure", "evaporation"):
        scene = ds.Scene.drying(
            spec,
            ds.materials.fly_ash(),
            drying=ds.Drying(p_max=45e3, record_at=[0], control=control),
        )
        runs[control] = scene.run(progress=False)
    ramp, evap = runs["pressure"], runs["evaporation"]
    assert evap.metadata["scene"]["evaporation"]["time_acceleration"] == "auto"
    used = evap.metadata["scene"]["time_acceleration_used"]
    assert used == ds._core.time_acceleration(
        None,
        "evaporation",
        spec.height,
        spec.film,
        1000.0,
        evap.metadata["scene"]["evaporation"]["rate"],
        1e8,
    )
    assert ramp.metadata["scene"]["time_acceleration_used"] == 1.0

    def steps_to(run, p):
        return run.curve.steps[np.argmax(run.curve.pressure >= p)]

    ratio = steps_to(evap, 40e3) / steps_to(ramp, 40e3)
    assert 0.2 < ratio < 5, ratio
    loss = [
        observables.water_loss_at(r.curve.pressure, r.curve.water_loss, 40e3) for r in (ramp, evap)
    ]
    assert abs(loss[1] / loss[0] - 1) < 0.02, loss
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds.Scene.drying(
            spec,
            ds.materials.fly_ash(),
            drying=ds.Drying(control="evaporation"),
            evaporation=ds.Evaporation(time_acceleration=1.0),
        )
    assert any("time_acceleration" in str(w.message) and "auto" in str(w.message) for w in caught)
    with pytest.raises(ValueError, match="time_acceleration"):
        ds.Scene.drying(
            spec,
            ds.materials.fly_ash(),
            drying=ds.Drying(control="evaporation"),
            evaporation=ds.Evaporation(time_acceleration="fast"),
        )
    config = scenefile.parse(
        '[drying]\ncontrol = "evaporation"\n[evaporation]\ntime_acceleration = "auto"\n'
    )
    assert config["evaporation"]["time_acceleration"] == "auto"
    # The key's place before the option groups still reads, and warns.
    with pytest.warns(DeprecationWarning, match=r"\[evaporation\] time_acceleration"):
        old = scenefile.parse("[drying]\ntime_acceleration = 2.0e5\n")
    assert old["evaporation"]["time_acceleration"] == 2e5
    with pytest.raises(scenefile.SceneError, match="evaporation.time_acceleration"):
        scenefile.parse('[evaporation]\ntime_acceleration = "soon"\n')


@pytest.mark.parametrize("seed", [1, 2])
def test_the_curing_example_keeps_air_out_at_a_quick_size(seed):
    """benches/curing.toml on the quick specimen: the thresholds relative to the front's own
    entry pressure (0.8 and 0.4) keep air out for 300 s of real time, while the same scene
    uncured lets it in (measured at 68.7 and 56.6 kPa for seeds 1 and 2)."""
    config = scenefile.load(str(pathlib.Path(__file__).parents[1] / "benches" / "curing.toml"))
    scenefile.make_quick(config)
    config["specimen"]["seed"] = seed
    config["drying"]["time_max_s"] = 300.0
    cured = ds.Scene.from_config(scenefile.validate(config)).run(progress=False)
    assert cured.events.air_entry is None, cured.events.air_entry
    assert len(cured.events.rewets) >= 1
    assert cured.events.end["reason"] == "time_max"
    assert not cured.events.left_mold
    config["curing"]["enabled"] = False
    uncured = ds.Scene.from_config(scenefile.validate(config)).run(progress=False)
    assert uncured.events.air_entry is not None


def test_relative_curing_thresholds_are_checked():
    spec = ds.Specimen.generate(0.2e-3, 0.1e-3, "4-32", 0.5, 25e-6, 1)
    for curing, name in (
        (ds.Curing(threshold_of_entry=1.2, rewet_to_of_entry=0.4), "curing.threshold"),
        (ds.Curing(threshold_of_entry=0.5, rewet_to_of_entry=0.6), "curing.rewet_to"),
        ({"threshold": 0.5, "rewet_to": 0.2, "relative_to_entry": "yes"}, "relative_to_entry"),
    ):
        with pytest.raises(ValueError, match=name):
            ds.Scene.drying(
                spec,
                ds.materials.fly_ash(),
                drying=ds.Drying(control="evaporation", time_max=10.0),
                curing=curing,
            )
    config = scenefile.parse("[curing]\nenabled = true\nthreshold_of_entry = 0.7\n")
    scene = ds.Scene.from_config(
        {**config, "drying": {**config["drying"], "control": "evaporation", "time_max_s": 10.0}}
    )
    assert scene.options["curing"] == {
        "threshold": 0.7,
        "rewet_to": 0.4,
        "rewet_rate": scene.options["curing"]["rewet_rate"],
        "relative_to_entry": True,
    }
    # The curing dict of the form before the option groups still reads, and warns.
    with pytest.warns(DeprecationWarning, match="relative_to_entry"):
        old = ds.Scene.drying(
            spec,
            ds.materials.fly_ash(),
            drying=ds.Drying(control="evaporation", time_max=10.0),
            curing={"threshold": 0.7, "rewet_to": 0.4, "relative_to_entry": True},
        )
    assert old.options["curing"] == scene.options["curing"]
