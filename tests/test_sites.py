"""Sites from the installed wheel (docs/drying.md, "Sites"): every air-entry site, gap site,
deep-gap site and face separation of a run, against its entries, curve rows and snapshots, and
against an independent merge written in Python (drysusp.study.entry_stats.merge_sites)."""

import json

import numpy as np
import pytest

import drysusp as ds
from drysusp import kPa
from drysusp.study import entry_stats
from drysusp.study.entry_plan import StudyError
from drysusp.study.entry_runs import record_of_run

#: Sites closer than this many largest diameters are one (rust/drying/sites.rs).
SITE_SEPARATION = 2.0


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("sites")


@pytest.fixture(scope="module")
def run(out):
    # 4-32 um, seed 7, 0.4 mm, in about 2 s: 8 entries in 3 sites, a gap that is deep.
    spec = ds.Specimen.generate(
        width=0.4e-3, height=0.1e-3, psd="4-32", content=0.5, film=25e-6, seed=7
    )
    scene = ds.Scene.drying(
        spec,
        ds.materials.fly_ash(),
        drying=ds.Drying(
            p_max=100 * kPa, rate=1e6 * kPa, record_at=[0, 30e3, 50e3, 60e3, 80e3, 100e3]
        ),
    )
    return scene.run(out=out, progress=False)


def _d_max(run) -> float:
    return 2 * float(run.snapshots[0]["radii"].max())


def test_the_sites_are_the_entries_merged_as_an_independent_merge_does(run) -> None:
    ev = run.events
    particle_entries = [e for e in ev.entries if e["initial_gap"] is not None]
    assert len(particle_entries) > len(ev.sites) >= 2, "the check proves nothing"
    x = np.array([e["position"][0] for e in particle_entries])
    p = np.array([e["pressure"] for e in particle_entries])
    site_x, site_p, count = entry_stats.merge_sites(x, p, SITE_SEPARATION * _d_max(run))
    assert [s["x"] for s in ev.sites] == list(site_x)
    assert [s["pressure"] for s in ev.sites] == list(site_p)
    assert [s["entries"] for s in ev.sites] == list(count)
    assert sum(s["entries"] for s in ev.sites) == len(particle_entries)
    # The first site is the air entry, the paper's air entry value.
    assert ev.sites[0]["pressure"] == ev.air_entry["pressure"]
    assert ev.sites[0]["x"] == ev.air_entry["position"][0]
    assert ev.entries[ev.sites[0]["first_entry"]] == ev.air_entry


def test_gap_sites_cover_every_gap_of_every_snapshot_and_keep_their_distance(run) -> None:
    ev, d_max = run.events, _d_max(run)
    assert ev.gap_sites and ev.deep_gap_sites, "the check proves nothing"
    for sites in (ev.gap_sites, ev.deep_gap_sites):
        x = np.array([s["x"] for s in sites])
        assert np.all(np.diff([s["pressure"] for s in sites]) >= 0), "in the order they opened"
        apart = np.abs(x[:, None] - x[None, :]) + np.eye(len(x)) * 1e9
        assert np.all(apart >= SITE_SEPARATION * d_max)
    for snap in run.snapshots:
        for gx, deep in zip(snap["gap_x"], snap["gap_deep"]):
            for sites in [ev.gap_sites] + ([ev.deep_gap_sites] if deep else []):
                near = [s for s in sites if abs(s["x"] - gx) < SITE_SEPARATION * d_max]
                assert near and min(s["pressure"] for s in near) <= snap["pressure"]
    # The first gap (and deep gap) is the widest of the earliest site row.
    for first, sites in ((ev.first_gap, ev.gap_sites), (ev.first_deep_gap, ev.deep_gap_sites)):
        earliest = [s for s in sites if s["step"] == sites[0]["step"]]
        assert first == max(earliest, key=lambda s: s["opening"])


def test_snapshots_hold_the_sites_opened_by_then(run) -> None:
    ev = run.events
    for snap in run.snapshots:
        for prefix, sites in (
            ("entry_site", ev.sites),
            ("gap_site", ev.gap_sites),
            ("deep_gap_site", ev.deep_gap_sites),
        ):
            opened = [s for s in sites if s["step"] <= _step_of(run, snap)]
            assert list(snap[f"{prefix}_x"]) == [s["x"] for s in opened]
            assert list(snap[f"{prefix}_pressure"]) == [s["pressure"] for s in opened]


def _step_of(run, snap) -> float:
    """The step of a snapshot: the curve row at its pressure (rows every 250 Pa and at p = 0)."""
    rows = np.nonzero(run.curve.pressure <= snap["pressure"])[0]
    return run.curve.steps[rows[-1]] if len(rows) else 0


def test_face_separations_are_rows_of_the_curve(run) -> None:
    # A separation beyond the gap threshold (>= d_min) is rare in small specimens: this run has
    # none, and the rule itself is tested in Rust on given profiles (rust/drying/sites.rs).
    faces = run.events.face_separations
    assert set(faces) == {"left", "right"}
    for side, column in (
        ("left", run.curve.face_opening_left),
        ("right", run.curve.face_opening_right),
    ):
        f = faces[side]
        if f is None:
            assert np.all(~(column > 2 * float(run.snapshots[0]["radii"].min()))), side
            continue
        row = int(np.nonzero(run.curve.steps == f["step"])[0][0])
        assert column[row] == f["opening"] and f["opening"] > f["threshold"] > 0


def test_results_written_before_sites_still_load(run, out, tmp_path) -> None:
    import shutil

    old_dir = tmp_path / "old"
    shutil.copytree(out, old_dir)
    events = json.loads((old_dir / "events.json").read_text())
    for key in ("sites", "gap_sites", "deep_gap_sites", "face_separations"):
        events.pop(key)
    (old_dir / "events.json").write_text(json.dumps(events))
    old = ds.load(old_dir)
    assert old.events.sites == [] and old.events.face_separations == {"left": None, "right": None}
    assert old.events.air_entry["pressure"] == run.events.air_entry["pressure"]
    with pytest.raises(StudyError, match="before sites were recorded"):
        record_of_run(old, "fig4")


def test_record_of_a_run_reads_its_sites_and_first_events(run) -> None:
    r = record_of_run(run, "fig4")
    assert r.first["air_entry"] == run.events.air_entry["pressure"]
    assert r.first["deep_gap"] == run.events.first_deep_gap["pressure"]
    assert r.entry_sites == tuple((s["x"], s["pressure"]) for s in run.events.sites)
    assert r.end == run.events.end["pressure"] and r.width == pytest.approx(0.4e-3)
    faces = [f["pressure"] for f in run.events.face_separations.values() if f]
    assert r.first["face_separation"] == min(faces, default=float("nan")) or not faces
    assert r.first_event("gap") == (run.events.first_gap["pressure"], True)
    if not faces:
        assert r.first_event("face_separation") == (r.end, False), "censored at the run's end"
