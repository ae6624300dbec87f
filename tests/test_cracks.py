"""The crack observables from the installed wheel: curve columns, snapshot profiles, events,
summary, plots, restart and older results directories (the constructions themselves are
tested in Rust on fields with known answers, rust/cracks/*_tests.rs)."""

import math

import matplotlib
import numpy as np
import pytest

import drysusp as ds
from drysusp import io, kPa, observables

matplotlib.use("Agg")

CRACK_COLUMNS = (
    "crack_opening",
    "gaps",
    "deep_gaps",
    "stress_ratio",
    "widest_throat",
    "face_opening_left",
    "face_opening_right",
)


def _scene(record_at=(0, 20e3, 50e3)):
    # 2-32 um, seed 2: a gap at about 20 kPa and a deep one at about 49 kPa, in 4 s.
    spec = ds.Specimen.generate(
        width=0.4e-3, height=0.1e-3, psd="2-32", content=0.5, film=25e-6, seed=2
    )
    return ds.Scene.drying(
        spec,
        ds.materials.fly_ash(),
        drying=ds.Drying(p_max=60 * kPa, rate=1e6 * kPa, record_at=list(record_at)),
    )


@pytest.fixture(scope="module")
def run():
    return _scene().run(progress=False)


def test_every_row_carries_the_crack_columns(run) -> None:
    c = run.curve
    assert [n for n, _ in io.CURVE_COLUMNS][-len(CRACK_COLUMNS) :] == list(CRACK_COLUMNS)
    # Nothing has moved at the first row: no opening, no gap.
    assert c.crack_opening[0] == 0.0 and c.gaps[0] == 0 and c.deep_gaps[0] == 0
    assert np.all(np.isfinite(c.crack_opening)) and np.all(c.deep_gaps <= c.gaps)
    assert np.all(c.gaps == np.round(c.gaps)) and np.all(c.gaps >= 0)
    # K0 of a loaded skeleton is positive and finite from the first front on.
    loaded = c.pressure > 5 * kPa
    assert np.all(np.isfinite(c.stress_ratio[loaded])) and np.all(c.stress_ratio[loaded] > 0)
    # The widest closed throat is below the entry width 2r = 4 gamma / p wherever there is one.
    gamma = run.metadata["material"]["surface_tension"]
    has = np.isfinite(c.widest_throat) & (c.pressure > 0)
    assert has.any()
    assert np.all(c.widest_throat[has] < 4 * gamma / c.pressure[has] * (1 + 1e-12))


def test_snapshots_hold_the_profile_and_the_stress_layers(run) -> None:
    for snap in run.snapshots:
        cuts, delta = snap["opening_cuts"], snap["opening"]
        assert cuts.shape == delta.shape == snap["deep_opening"].shape
        assert np.all(np.diff(cuts) > 0)
        assert np.all(np.diff(cuts) <= snap["radii"].min() * (1 + 1e-12))  # d_min / 2
        assert np.all(np.diff(cuts) > 0) and np.all(np.diff(cuts) <= 2e-6 + 1e-15)  # d_min / 2
        d_max = 2 * snap["radii"].max()
        assert cuts[0] >= d_max - 1e-15 and cuts[-1] <= snap["width"] - d_max + 1e-15
        assert snap["opening_threshold"] >= 2 * snap["radii"].min()
        assert np.all(snap["gap_opening"] >= snap["opening_threshold"])
        layers = snap["stress_layers"]
        assert layers.shape[1] == 5 and layers[0, 0] == 0.0
        assert np.all(layers[1:, 0] == layers[:-1, 1])
    # The curve row of a snapshot's pressure reads the same profile.
    last = run.snapshots[-1]
    row = int(np.argmin(np.abs(run.curve.pressure - last["pressure"])))
    if run.curve.pressure[row] == last["pressure"]:
        assert run.curve.crack_opening[row] == pytest.approx(np.nanmax(last["opening"]))
        assert run.curve.gaps[row] == len(last["gap_x"])


def test_first_gap_events_agree_with_the_curve(run) -> None:
    c, ev = run.curve, run.events
    assert ev.first_gap is not None and ev.first_deep_gap is not None, "the check proves nothing"
    assert ev.first_deep_gap["pressure"] >= ev.first_gap["pressure"]
    for event, column in ((ev.first_gap, c.gaps), (ev.first_deep_gap, c.deep_gaps)):
        hit = np.nonzero(column > 0)[0]
        if event is None:
            assert len(hit) == 0
        else:
            assert event["pressure"] == c.pressure[hit[0]]
            assert 0 < event["x"] < run.snapshots[0]["width"]
    s = observables.summary(run)
    assert s["first_gap_pressure"] == ev.first_gap["pressure"]
    assert s["first_deep_gap_pressure"] == ev.first_deep_gap["pressure"]
    assert s["crack_opening_at_30kPa"] == pytest.approx(
        observables.value_at(c.pressure, c.crack_opening, 30 * kPa)
    )
    assert s["gaps_at_30kPa"] == c.gaps[np.nonzero(c.pressure >= 30 * kPa)[0][0]]
    assert s["stress_ratio_at_30kPa"] > 0


def test_opening_rate_is_the_slope_after_the_first_gap() -> None:
    p = np.linspace(0, 60e3, 61)
    w = np.where(p < 30e3, 1e-6, 1e-6 + 2e-10 * (p - 30e3))
    assert observables.opening_rate(p, w, 30e3) == pytest.approx(2e-10)
    assert math.isnan(observables.opening_rate(p, w, math.nan))
    assert math.isnan(observables.opening_rate(p, w, 70e3))
    assert observables.count_at(p, np.arange(61.0), 30e3) == 30.0


def test_results_directory_round_trip_and_plots(run, tmp_path) -> None:
    run.save(tmp_path / "r")
    back = ds.load(tmp_path / "r")
    for name in CRACK_COLUMNS:
        np.testing.assert_array_equal(getattr(back.curve, name), getattr(run.curve, name))
    assert back.events.first_gap == run.events.first_gap
    np.testing.assert_array_equal(
        back.snapshots[-1]["stress_layers"], run.snapshots[-1]["stress_layers"]
    )
    assert back.plot.crack_opening().get_xlabel() == "x (mm)"
    assert back.plot.stress().get_xlabel().startswith("K0")
    fig = back.plot.cracks()
    assert len(fig.axes) == 4
    ax = back.plot.zoom(50e3, 0.2e-3)
    lo, hi = ax.get_xlim()
    assert lo < 0.2 < hi and hi - lo < 0.4


def test_an_older_results_directory_loads_and_plots(run, tmp_path) -> None:
    run.save(tmp_path / "old")
    # A curve without the crack columns, and snapshots without the profiles, as written before.
    curve = io.read_curve(tmp_path / "old" / "curve.csv")
    old = io.CURVE_HEADER[: -len(CRACK_COLUMNS)]
    rows = np.column_stack([curve[n] for n, _ in io.CURVE_COLUMNS[: len(old)]])
    text = (
        ",".join(old) + "\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n"
    )
    (tmp_path / "old" / "curve.csv").write_text(text)
    for path in (tmp_path / "old" / "snapshots").glob("*.npz"):
        with np.load(path) as data:
            kept = {
                k: data[k]
                for k in data.files
                if "opening" not in k and "gap" not in k and k != "stress_layers"
            }
        io.write_npz(path, kept)
    back = ds.load(tmp_path / "old")
    assert np.isnan(back.curve.crack_opening).all()
    s = observables.summary(back)
    assert math.isnan(s["crack_opening_at_30kPa"]) and math.isnan(s["gaps_at_30kPa"])
    back.plot.crack_opening()
    back.plot.stress()


def test_a_restored_core_carries_the_gap_events_on() -> None:
    """A core restored from the restart file of a chunk before and after the first gap takes
    the next chunks with the same rows and events (the reference band is rebuilt, the events are
    in the file)."""
    scene = _scene(record_at=(0,))
    a = scene._core_run()
    a.relax(*scene._relax_arguments())
    a.start_drying()
    chunk = 2000
    saved, rows, events = [], [], []
    done = False
    while not done:
        done = a.advance(chunk)
        rows.append(a.take_rows().tobytes())
        a.take_snapshots()
        events.append(a.events())
        saved.append(a.checkpoint("{}"))
    with_gap = [k for k, e in enumerate(events) if e["first_gap"] is not None]
    assert with_gap and with_gap[0] > 0, "no gap, or one at once: the check proves nothing"
    for k in (with_gap[0] - 1, with_gap[0]):
        b = scene._core_run()
        assert b.restore(saved[k]) == "{}"
        for j in range(k + 1, min(k + 3, len(rows))):
            b.advance(chunk)
            assert b.take_rows().tobytes() == rows[j], (k, j)
            b.take_snapshots()
            assert b.events() == events[j]
