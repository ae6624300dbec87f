"""Restart files and movies (docs/restart.md): a run killed with SIGKILL and resumed ends with the
same curve.csv bytes, events and snapshots as one never stopped, from the drying stage and from
the relaxation; damaged, missing or foreign restart files give errors naming the file; an
ensemble member killed mid-run continues from its restart file; a movie has one GIF frame per
recorded frame and changes no number.

Every run is the quick scene (~6 s); the whole file takes about a minute on two busy cores.
"""

from __future__ import annotations

import json
import pathlib
import signal
import struct
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import drysusp
from drysusp import cli, io, scenefile
from drysusp import ensemble as ens

DRYSUSP = [sys.executable, "-m", "drysusp"]


def _restart_note(path: pathlib.Path) -> tuple[dict, int]:
    """The note and the stage (0 relaxing, 1 drying) of a restart file (rust/restart.rs layout)."""
    payload = path.read_bytes()[36:]
    (length,) = struct.unpack_from("<Q", payload, 8)
    note = json.loads(payload[16 : 16 + length].decode())
    (stage,) = struct.unpack_from("<Q", payload, 16 + length)
    return note, stage


def _curve_rows(path: pathlib.Path) -> int:
    return max(0, path.read_bytes().count(b"\n") - 1)


def _start_and_kill(argv: list[str], out: pathlib.Path, wait_for_more_rows: bool) -> dict:
    """Starts ``argv``, waits for its first restart file (and, if asked, for curve rows written
    after it, which the resume must drop), kills it with SIGKILL; returns the file's note."""
    # A background job may inherit SIGINT ignored; SIGKILL needs nothing from the child.
    proc = subprocess.Popen(
        argv,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    restart = out / io.RESTART_FILE
    deadline = time.monotonic() + 120
    try:
        while not restart.exists():
            assert proc.poll() is None, "the run ended before its first restart file"
            assert time.monotonic() < deadline
            time.sleep(0.005)
        note, _ = _restart_note(restart)
        while wait_for_more_rows and _curve_rows(out / "curve.csv") <= note["rows"]:
            assert proc.poll() is None, "the run ended before it wrote more rows"
            time.sleep(0.005)
        assert proc.poll() is None
        note, _ = _restart_note(restart)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    return note


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The quick run never stopped, without restart files."""
    out = tmp_path_factory.mktemp("restart") / "reference"
    subprocess.run(
        [*DRYSUSP, "run", "--quick", "--out", str(out), "--no-plots", "--no-progress"]
        + ["--checkpoint-every-s", "0"],
        check=True,
        capture_output=True,
    )
    assert not (out / io.RESTART_FILE).exists()
    return out


def _assert_same_run(a: pathlib.Path, b: pathlib.Path) -> None:
    assert (a / "curve.csv").read_bytes() == (b / "curve.csv").read_bytes()
    assert json.loads((a / "events.json").read_text()) == json.loads(
        (b / "events.json").read_text()
    )
    meta_a = json.loads((a / "metadata.json").read_text())
    meta_b = json.loads((b / "metadata.json").read_text())
    assert meta_b["status"] == "finished"
    assert meta_a["stats"] == meta_b["stats"] and meta_a["relaxation"] == meta_b["relaxation"]
    snaps_a = sorted((a / "snapshots").glob("*.npz"))
    snaps_b = sorted((b / "snapshots").glob("*.npz"))
    assert [p.name for p in snaps_a] == [p.name for p in snaps_b] and snaps_a
    for x, y in zip(snaps_a, snaps_b):
        with np.load(x) as da, np.load(y) as db:
            assert sorted(da.files) == sorted(db.files)
            for key in da.files:
                assert np.array_equal(da[key], db[key]), (x.name, key)
    assert not (b / io.RESTART_FILE).exists()  # a finished run leaves none


def test_a_killed_run_resumed_ends_with_the_same_curve_bytes(reference, tmp_path):
    out = tmp_path / "killed"
    argv = [*DRYSUSP, "run", "--quick", "--out", str(out), "--no-plots", "--no-progress"]
    # 20000 steps: the relaxation takes ~11500, so the first restart file is a drying one.
    note = _start_and_kill(argv + ["--checkpoint-every-steps", "20000"], out, True)
    _, stage = _restart_note(out / io.RESTART_FILE)
    assert stage == 1 and note["rows"] > 0
    assert _curve_rows(out / "curve.csv") > note["rows"]  # rows the resume has to drop
    assert json.loads((out / "metadata.json").read_text())["status"] == "running"
    done = subprocess.run(
        [*DRYSUSP, "run", "--resume", str(out), "--no-plots", "--no-progress"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    _assert_same_run(reference, out)
    assert json.loads((out / "metadata.json").read_text())["resumed"] == 1
    run = drysusp.load(out)
    assert len(run.curve) == _curve_rows(reference / "curve.csv")


def test_a_run_killed_while_relaxing_resumes_too(reference, tmp_path):
    out = tmp_path / "relaxing"
    argv = [*DRYSUSP, "run", "--quick", "--out", str(out), "--no-plots", "--no-progress"]
    _start_and_kill(argv + ["--checkpoint-every-steps", "2000"], out, False)
    note, stage = _restart_note(out / io.RESTART_FILE)
    assert stage == 0 and note["relaxation"] is None
    # The Python entry, with another output setting (it changes no number).
    run = drysusp.resume(out, progress=False, checkpoint_every_steps=7000)
    assert run.metadata["status"] == "finished"
    _assert_same_run(reference, out)
    assert (run.curve.pressure == drysusp.load(reference).curve.pressure).all()


def _quick_scene(**changes) -> drysusp.Scene:
    config = scenefile.default(quick=True)
    for key, value in changes.items():
        table, _, name = key.partition(".")
        config[table][name] = value
    return drysusp.Scene.from_config(config)


def _relaxing_restart(scene: drysusp.Scene, out: pathlib.Path) -> pathlib.Path:
    """A restart file taken 2000 steps into the relaxation, written by the core directly."""
    core = scene._core_run()
    r = scene.groups.relaxation
    assert (
        core.relax(
            r.max_steps,
            r.displacement_tolerance,
            r.force_tolerance,
            r.force_reference,
            r.method,
            budget=2000,
        )
        is None
    )
    note = {"rows": 0, "snapshots": 0, "frames": 0, "relaxation": None, "wall_time_s": 0.0}
    note["options"] = drysusp.scene._physics_options(scene.options)
    out.mkdir(parents=True, exist_ok=True)
    path = out / io.RESTART_FILE
    path.write_bytes(core.checkpoint(json.dumps(note)))
    return path


def test_damaged_missing_or_foreign_restart_files_are_named(tmp_path):
    scene = _quick_scene()
    # Missing.
    with pytest.raises(FileNotFoundError, match="restart.bin"):
        scene.run(progress=False, out=str(tmp_path / "none"), resume=True)
    with pytest.raises(ValueError, match="resume: needs out"):
        scene.run(progress=False, resume=True)
    path = _relaxing_restart(scene, tmp_path / "damaged")
    good = path.read_bytes()
    cases = {
        "checksum": good[:-9] + bytes([good[-9] ^ 1]) + good[-8:],
        "truncated": good[: len(good) // 2],
        "not a drysusp restart file": b"not a restart file at all, " * 3,
    }
    for message, data in cases.items():
        path.write_bytes(data)
        with pytest.raises(io.ResultsError, match=message) as info:
            scene.run(progress=False, out=str(path.parent), resume=True)
        assert str(path) in str(info.value)
    # Another seed: the fingerprint of the specimen differs.
    path.write_bytes(good)
    with pytest.raises(io.ResultsError, match="another scene") as info:
        _quick_scene(**{"specimen.seed": 2}).run(progress=False, out=str(path.parent), resume=True)
    assert str(path) in str(info.value)
    # Settings the core does not see (the relaxation's tolerances) are checked by the note.
    with pytest.raises(io.ResultsError, match="relaxation.force_tolerance"):
        _quick_scene(**{"relaxation.force_tolerance": 2e-3}).run(
            progress=False, out=str(path.parent), resume=True
        )
    # The command line: exit status 2 and the file named on stderr.
    path.write_bytes(cases["checksum"])
    (path.parent / "metadata.json").write_text(json.dumps({"scene_file": scene.config}))
    done = subprocess.run(
        [*DRYSUSP, "run", "--resume", str(path.parent), "--no-progress"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and str(path) in done.stderr and "checksum" in done.stderr
    assert cli.main(["run", "--resume", str(tmp_path / "nowhere")]) == 2


def test_checkpoint_options_are_checked():
    with pytest.raises(ValueError, match="checkpoint_every_s"):
        _quick_scene(**{"output.checkpoint_every_s": -1.0})
    with pytest.raises(scenefile.SceneError, match="output.checkpoint_every_steps"):
        scenefile.validate({"output": {"checkpoint_every_steps": 1.5}})
    with pytest.raises(ValueError, match="movie_every"):
        drysusp.Scene.drying(
            _quick_scene().specimen,
            drysusp.Material.preset("fly_ash"),
            output=drysusp.Output(movie_every=-5.0),
        )


def test_a_killed_ensemble_member_continues_from_its_restart_file(reference, tmp_path):
    config = scenefile.default(quick=True)
    config["output"]["checkpoint_every_steps"] = 20000
    (member,) = ens.plan_members(config, [1], {})
    directory = tmp_path / "members" / member["id"]
    code = (
        "import json, sys; from drysusp import ensemble as e; "
        "e.run_member(json.loads(sys.argv[1]), sys.argv[2], 1)"
    )
    argv = [sys.executable, "-c", code, json.dumps(member), str(directory)]
    note = _start_and_kill(argv, directory, True)
    assert note["rows"] > 0
    row = ens.run_member(member, str(directory), 1)
    assert row["status"] == "finished"
    assert json.loads((directory / "metadata.json").read_text())["resumed"] == 1  # not rerun
    assert (directory / "curve.csv").read_bytes() == (reference / "curve.csv").read_bytes()
    assert (directory / ens.MARKER_FILE).exists()


def test_movie_frames_every_so_many_pa_and_the_gif(reference, tmp_path):
    from PIL import Image

    every = 10e3
    out = tmp_path / "movie"
    run = _quick_scene(**{"output.movie_every_Pa": every}).run(progress=False, out=str(out))
    # A movie builds no front of its own: the same numbers as without one.
    assert (out / "curve.csv").read_bytes() == (reference / "curve.csv").read_bytes()
    particles, frames = drysusp.results.load_movie(out)
    pressures = np.array([float(f["pressure"]) for f in frames])
    end = run.events.end["pressure"]
    # One frame on reaching each multiple of `every` (the first at p = 0), and one at the end.
    assert pressures[0] == 0.0 and pressures[-1] == end
    levels = np.floor(pressures / every)
    assert np.all(np.diff(pressures) > 0) and np.all(np.diff(levels[:-1]) == 1)
    assert len(frames) in (int(end // every) + 1, int(end // every) + 2)
    assert frames[0]["positions"].shape == (len(particles["radii"]), 2)
    assert frames[0]["positions"].dtype == np.float32
    assert not frames[0]["front_loops"] and frames[-1]["front_loops"]
    assert cli.main(["show", str(out), "--movie", "--out", str(tmp_path / "figs")]) == 0
    with Image.open(tmp_path / "figs" / "movie.gif") as gif:
        assert gif.n_frames == len(frames)
    assert cli.main(["show", str(reference), "--movie"]) == 2  # a run without frames


def test_evaporation_control_and_a_rewetting_in_progress_are_restored():
    """Under evaporation control with curing (schedule, rewetting, jumps, rewets), a core restored
    from the restart file of any chunk takes the next chunks with the same rows and events."""
    base = _quick_scene()
    scene = drysusp.Scene.drying(
        base.specimen,
        base.material,
        drying=drysusp.Drying(p_max=100e3, record_at=[0], control="evaporation", time_max=100.0),
        evaporation=drysusp.Evaporation(rate=0.5 / 3600.0, time_acceleration=1e6),
        curing={"threshold": 200.0, "rewet_to": 100.0},
    )
    a = scene._core_run()
    a.relax(*scene._relax_arguments())
    a.start_drying()
    chunk = 50
    saved, rows, events, pressures = [], [], [], []
    done = False
    while not done:
        done = a.advance(chunk)
        rows.append(a.take_rows().tobytes())
        a.take_snapshots()
        events.append(a.events())
        pressures.append(a.pressure)
        saved.append(a.checkpoint("{}"))
    # A chunk after which the pressure falls ends inside a rewetting.
    falling = [k for k in range(1, len(rows) - 3) if pressures[k + 1] < pressures[k]]
    assert falling, "no rewetting: the check proves nothing"
    assert events[-1]["rewets"], events[-1]
    for k in (0, falling[0], len(rows) - 3):
        b = scene._core_run()
        assert b.restore(saved[k]) == "{}"
        for j in range(k + 1, min(k + 4, len(rows))):
            b.advance(chunk)
            assert b.take_rows().tobytes() == rows[j], (k, j)
            b.take_snapshots()
            assert b.events() == events[j]
