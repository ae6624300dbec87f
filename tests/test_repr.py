"""Short reprs of the result objects: one line however long the run, the full listing in str."""

from __future__ import annotations

import numpy as np

from drysusp import io, study
from drysusp.results import Curve, Events, Snapshots


def curve(rows: int) -> Curve:
    p = np.linspace(0.0, 100e3, rows)
    columns = {name: np.zeros(rows) for name, _ in io.CURVE_COLUMNS}
    columns.update(pressure=p, water_loss=p * 1e-6, steps=np.arange(rows) * 10.0)
    return Curve.from_columns(columns)


def test_curve_repr_is_one_line():
    text = repr(curve(5000))
    assert "\n" not in text and len(text) < 120
    assert text == "Curve(5000 rows, 0-100 kPa, water loss 0-0.1 kg/m^2, 49990 steps)"
    assert repr(Curve.empty()) == "Curve(0 rows)"


def test_events_repr_is_one_line_and_str_lists_every_event():
    entries = [{"pressure": 1e3 * i, "step": i, "throat": [i, i + 1]} for i in range(300)]
    events = Events(
        air_entry=entries[0],
        end={"reason": "p_max", "pressure": 100e3, "step": 9},
        entries=entries,
    )
    assert "\n" not in repr(events)
    assert "300 entries" in repr(events)
    listing = str(events).splitlines()
    assert listing[0] == repr(events)
    assert "entries: 300" in listing and str(entries[299]) in str(events)
    assert len(listing) > 300


def test_snapshots_repr_is_one_line():
    snaps = Snapshots([{"pressure": np.float64(p)} for p in np.linspace(0, 60e3, 20)])
    text = repr(snaps)
    assert "\n" not in text and text.startswith("Snapshots(20 at 0, 3.16") and "12 more" in text
    assert repr(Snapshots()) == "Snapshots(none)"


def test_study_outcome_and_table_reprs_are_one_line():
    o = study.Outcome(
        pressure=np.linspace(0, 50e3, 2000),
        water_loss=np.zeros(2000),
        air_entry_pressure=35.9e3,
        end_pressure=50e3,
        end_reason="p_max",
        wall_time_s=12.0,
        cpu_time_s=12.0,
        steps=1000,
        front_evaluations=100,
        relax_steps=10,
    )
    assert repr(o) == (
        "Outcome(2000 curve rows, air entry 35.9 kPa, end p_max at 50 kPa, 1000 steps, 12.0 s)"
    )
    table = study.StudyTable(study.quick_plan(), [{"status": "ok"}] * 3, {"status": "finished"})
    assert repr(table) == "StudyTable(quick scene: 3 runs (3 ok); status 'finished')"
