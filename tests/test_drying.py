"""Drying runs end to end: curve, events on built cases, files, determinism, the CLI."""

import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import drysusp as ds
from drysusp import io, kPa, mm, um

GAMMA = 0.07275


def small_scene(seed=3, threads=None, **groups):
    spec = ds.Specimen.generate(0.15 * mm, 0.08 * mm, "4-32", 0.45, 15 * um, seed)
    defaults = dict(
        drying=ds.Drying(p_max=60 * kPa, record_at=[0, 10 * kPa, 30 * kPa]),
        front=ds.Front(update="every_k_steps", every_k_steps=4),
        relaxation=ds.Relaxation(max_steps=20_000),
        output=ds.Output(threads=threads),
    )
    defaults.update(groups)
    return ds.Scene.drying(spec, ds.materials.fly_ash(), **defaults)


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    run = small_scene().run(progress=False, out=str(out))
    return run, out


def row_of_particles(gap, radius=20 * um, n=5, a0=1.5 * um):
    """n equal particles on the bottom across the mold, all gaps a0 except one of `gap`."""
    gaps = [a0] * (n + 1)
    gaps[3] = gap
    x, cur = [], gaps[0]
    for i in range(n):
        x.append(cur + radius)
        cur += 2 * radius + gaps[i + 1]
    positions = np.array([[xi, radius + a0] for xi in x])
    return ds.Specimen.from_arrays(positions, np.full(n, radius), cur, 2 * radius + a0 + 10 * um)


def run_row(gap):
    scene = ds.Scene.drying(
        row_of_particles(gap),
        ds.materials.fly_ash(),
        drying=ds.Drying(p_max=100 * kPa, record_at=[0]),
        front=ds.Front(update="every_step"),
        relaxation=ds.Relaxation(max_steps=1),
    )
    return scene.run(progress=False)


def test_air_enters_the_wide_throat_at_4_gamma_over_its_gap():
    run = run_row(6.5 * um)
    entry = run.events.air_entry
    assert tuple(entry["throat"]) == (2, 3)
    # The end comes in the same step (the throat reaches the bottom): its snapshot has the gap.
    assert run.events.end["reason"] == "air_reached_bottom"
    assert run.events.end["step"] == entry["step"]
    p = run.snapshots[-1]["positions"]
    gap = np.linalg.norm(p[3] - p[2]) - 40 * um
    # The entry is seen in the step in which the throat has opened (its pressure clamped to that
    # step's interval), so it matches 4 gamma / gap to within the pressure of about one step.
    per_step = run.curve.pressure[-1] / run.curve.steps[-1]
    assert abs(entry["pressure"] - 4 * GAMMA / gap) <= 2 * per_step
    assert per_step < 1e-2 * entry["pressure"]
    # The capillary forces opened the throat before the air passed it.
    assert gap > 6.5 * um


def test_an_unbonded_throat_gives_air_entry_but_no_crack():
    run = run_row(6.5 * um)  # initial gap above the 6 um interaction cutoff
    assert run.events.air_entry["initial_gap"] == pytest.approx(6.5 * um, rel=1e-9, abs=0)
    assert run.events.crack is None


def test_air_through_a_bonded_throat_is_crack_initiation():
    run = run_row(5.0 * um)  # initial gap below the cutoff: the particles attracted each other
    crack = run.events.crack
    assert crack is not None and tuple(crack["throat"]) == (2, 3)
    assert crack["initial_gap"] < ds.materials.fly_ash().cutoff


def test_water_loss_grows_with_pressure(small_run):
    run, _ = small_run
    c = run.curve
    assert len(c) > 20
    assert np.all(np.diff(c.pressure) > 0)
    assert c.water_loss[0] == 0.0
    assert c.water_loss[-1] > 0.01
    # The evaporated water never decreases; the geometric deficit may dip where a rearrangement
    # refills a meniscus (docs/drying.md), and never exceeds the evaporated water.
    assert np.all(np.diff(c.water_loss) >= 0.0)
    assert np.all(c.water_deficit <= c.water_loss)
    assert c.water_deficit[-1] > 0.01


def test_without_film_column_is_total_minus_film(small_run):
    run, _ = small_run
    film = run.metadata["specimen"]["film"]
    rho_w = run.metadata["material"]["density_water"]
    np.testing.assert_allclose(
        run.curve.water_loss_without_film, run.curve.water_loss - rho_w * film, rtol=0, atol=1e-15
    )


def test_run_ends_at_the_bottom_or_at_p_max(small_run):
    run, _ = small_run
    end = run.events.end
    assert end["reason"] in ("air_reached_bottom", "p_max")
    assert end["pressure"] == pytest.approx(run.curve.pressure[-1], rel=1e-12, abs=0)
    if end["reason"] == "p_max":
        assert end["pressure"] >= 60 * kPa
    assert run.metadata["status"] == "finished"


def test_snapshots_at_requested_pressures(small_run):
    run, _ = small_run
    requested = [float(s["requested_pressure"]) for s in run.snapshots]
    assert requested[:3] == [0.0, 10 * kPa, 30 * kPa]
    for s in run.snapshots:
        assert s["pressure"] >= s["requested_pressure"]
        assert s["positions"].shape == (len(s["radii"]), 2)
    assert "menisci" in run.snapshots[1] and "menisci" not in run.snapshots[0]


def test_metadata_names_every_parameter(small_run):
    run, _ = small_run
    md = run.metadata
    for key in ("film", "width", "height", "seed"):
        assert key in md["specimen"]
    for key in ("density_water", "surface_tension", "f_p", "equilibrium_distance", "cutoff"):
        assert key in md["material"]
    for key in ("drying.p_max", "drying.rate", "explicit.beta", "explicit.damping", "front.update"):
        table, field = key.split(".")
        assert field in md["scene"][table], key
    assert {"beta", "damping"} <= set(md["scene"]["relaxation"])
    assert md["drysusp_version"] == ds.__version__
    assert md["wall_time_s"] > 0


def test_same_seed_same_curve_any_thread_count():
    a = small_scene(threads=1).run(progress=False)
    b = small_scene(threads=2).run(progress=False)
    np.testing.assert_array_equal(a.curve.pressure, b.curve.pressure)
    np.testing.assert_array_equal(a.curve.water_loss, b.curve.water_loss)
    c = small_scene(seed=4).run(progress=False)
    assert not np.array_equal(
        a.curve.water_loss[: len(c.curve)], c.curve.water_loss[: len(a.curve)]
    )


def test_files_round_trip(small_run):
    run, out = small_run
    back = ds.load(out)
    np.testing.assert_array_equal(back.curve.pressure, run.curve.pressure)
    np.testing.assert_array_equal(back.curve.water_loss, run.curve.water_loss)
    assert len(back.snapshots) == len(run.snapshots)
    np.testing.assert_array_equal(back.snapshots[-1]["positions"], run.snapshots[-1]["positions"])
    assert back.events.end == json.loads(json.dumps(run.events.end))
    assert back.metadata["status"] == "finished"
    again = run.save(out.parent / "saved")
    assert len(ds.load(again).curve) == len(run.curve)


def test_vtk_files_parse_with_expected_arrays(small_run):
    _, out = small_run
    pvd = ET.parse(out / "run.pvd").getroot()
    files = [d.get("file") for d in pvd.iter("DataSet")]
    assert files and all((out / f).exists() for f in files)
    particles = ET.parse(out / files[0]).getroot()
    names = {a.get("Name") for a in particles.iter("DataArray")}
    assert {"Points", "radius", "force"} <= names
    front = ET.parse(out / [f for f in files if "front" in f][-1]).getroot()
    assert int(front.find("PolyData/Piece").get("NumberOfLines")) >= 1


def test_corrupt_results_directory_is_rejected(tmp_path, small_run):
    _, out = small_run
    with pytest.raises(FileNotFoundError):
        ds.load(tmp_path / "missing")
    with pytest.raises(io.ResultsError, match="no metadata.json"):
        ds.load(tmp_path)
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "metadata.json").write_text("{not json")
    with pytest.raises(io.ResultsError, match="corrupt"):
        ds.load(bad)


def test_plots_draw(small_run):
    import matplotlib

    matplotlib.use("Agg")
    run, _ = small_run
    ax = run.plot.curve()
    assert ax.get_ylabel() == "capillary pressure [kPa]"
    ax = run.plot.arrangement(30 * kPa)
    assert ax.get_title().startswith("p = ")
    ax = ds.results.plot_curves([run, run], labels=["a", "b"])
    assert len(ax.lines) == 2


def _relaxed(scene):
    core = scene._core_run()
    report = core.relax(20_000, 1e-9, 1e-3, "initial")
    core.start_drying()
    return report, np.asarray(core.take_snapshots()[0]["positions"])


def test_relax_beta_halves_the_relaxation_and_lands_on_the_same_packing():
    spec = small_scene().specimen
    fine, fine_positions = _relaxed(
        small_scene(relaxation=ds.Relaxation(max_steps=20_000, beta=0.1))
    )
    coarse, coarse_positions = _relaxed(
        small_scene(relaxation=ds.Relaxation(max_steps=20_000, beta=0.2))
    )
    assert fine["outcome"] == coarse["outcome"] == "converged"
    assert coarse["steps"] < 0.6 * fine["steps"]
    moved = np.linalg.norm(fine_positions - spec.positions, axis=1).max()
    assert moved > 1 * um  # the relaxation does move the generator's packing
    # The overdamped path hardly depends on the step: the packings agree to 1 % of the motion.
    assert np.linalg.norm(coarse_positions - fine_positions, axis=1).max() < 0.01 * moved


def test_the_drying_skin_changes_the_work_not_the_curve():
    cutoff = ds.materials.fly_ash().cutoff
    thin = small_scene(
        drying=ds.Drying(p_max=30 * kPa, record_at=[0, 10 * kPa, 30 * kPa]),
        solver=ds.Explicit(skin=0.25 * cutoff),
    ).run(progress=False)
    default = small_scene(drying=ds.Drying(p_max=30 * kPa, record_at=[0, 10 * kPa, 30 * kPa])).run(
        progress=False
    )  # 0.5 x cutoff while drying
    assert thin.curve.water_loss.tobytes() == default.curve.water_loss.tobytes()
    assert thin.curve.pressure.tobytes() == default.curve.pressure.tobytes()
    assert (
        default.metadata["stats"]["neighbor_rebuilds"] < thin.metadata["stats"]["neighbor_rebuilds"]
    )


def test_bad_scene_options_are_rejected_before_any_work():
    spec = ds.Specimen.generate(0.1 * mm, 0.06 * mm, "4-32", 0.4, 10 * um, 1)
    m = ds.materials.fly_ash()
    for kwargs, message in [
        (dict(drying={"p_max": -1.0}), "drying.p_max"),
        (dict(drying={"rate": 0.0}), "drying.rate"),
        (dict(front={"update": "sometimes"}), "front.update"),
        (dict(solver=ds.Explicit), "solver.scheme"),
        (dict(solver="semi-implicit"), "solver.scheme"),
        (dict(drying={"record_at": [-1.0]}), "drying.record_at"),
        (dict(output={"threads": -1}), "output.threads"),
        (dict(relaxation={"beta": 0.0}), "relaxation.beta"),
        (dict(relaxation={"beta": 1.5}), "relaxation.beta"),
        (dict(relaxation={"damping": -1.0}), "relaxation.damping"),
        (dict(front={"capillary_forces": "some"}), "front.capillary_forces"),
        (dict(front=3), "front: expected a drysusp.Front"),
    ]:
        with pytest.raises(ValueError, match=message):
            ds.Scene.drying(spec, m, **kwargs)
    with pytest.raises(TypeError, match="specimen"):
        ds.Scene.drying("not a specimen", m)


def _cli(*args, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "drysusp", *args], capture_output=True, text=True, **kwargs
    )


def test_cli_run_with_a_scene_file_and_show(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(
        "[specimen]\nwidth_m = 0.12e-3\nheight_m = 0.07e-3\ncontent = 0.45\nfilm_m = 12e-6\nseed = 2\n"
        "[relaxation]\nmax_steps = 20000\n"
        '[drying]\np_max_Pa = 40e3\nrecord_at_Pa = [0.0, 20e3]\n[front]\nupdate = "every_k_steps"\n'
    )
    out = tmp_path / "out"
    done = _cli("run", str(scene), "--out", str(out), "--no-progress", timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("ended: ") and "air entry" in done.stdout
    assert (out / "curve.png").exists() and (out / "arrangement.png").exists()
    shown = _cli("show", str(out), "--out", str(tmp_path / "figs"), timeout=300)
    assert shown.returncode == 0, shown.stderr
    assert (tmp_path / "figs" / "curve.png").exists()


def test_cli_rejects_bad_scene_files_and_unwritable_out(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text("[specimen]\nwidth = 1\n")
    done = _cli("run", str(scene), "--out", str(tmp_path / "o"))
    assert done.returncode == 2 and "specimen.width: unknown key" in done.stderr
    blocker = tmp_path / "file"
    blocker.write_text("x")
    done = _cli("run", "--quick", "--out", str(blocker / "sub"))
    assert done.returncode == 2 and "cannot write the results directory" in done.stderr
    done = _cli("show", str(tmp_path / "nothing"))
    assert done.returncode == 2


def test_a_killed_run_leaves_a_readable_partial_record(tmp_path):
    # The quick scene with a front every step (~4 s; the plain quick run takes ~1 s, too short
    # to be interrupted reliably after its first curve rows).
    scene = tmp_path / "slow_quick.toml"
    scene.write_text('[front]\nupdate = "every_step"\n')
    out = tmp_path / "out"
    # Ctrl-C as from a terminal: the child gets the default SIGINT disposition even where this
    # test runs in a background job (whose SIGINT a non-interactive shell sets to ignored).
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "drysusp",
            "run",
            str(scene),
            "--quick",
            "--no-progress",
            "--out",
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.time() + 300
        while time.time() < deadline:
            if (out / "curve.csv").exists() and len(
                (out / "curve.csv").read_text().splitlines()
            ) > 3:
                break
            time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr.decode()
    run = ds.load(out)
    assert run.metadata["status"] == "interrupted"
    assert len(run.curve) >= 3
    assert b"status: interrupted" in stdout
    # A hard kill (no chance to clean up) still leaves a readable record.
    out2 = tmp_path / "out2"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "drysusp",
            "run",
            str(scene),
            "--quick",
            "--no-progress",
            "--out",
            str(out2),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 300
    while time.time() < deadline and not (
        (out2 / "curve.csv").exists() and len((out2 / "curve.csv").read_text().splitlines()) > 3
    ):
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = ds.load(out2)
    assert partial.metadata["status"] == "running"
    assert len(partial.curve) >= 3


def test_the_relaxation_reports_its_progress_between_chunks():
    core = small_scene(relaxation=ds.Relaxation(max_steps=7000))._core_run()
    seen = []
    report = core.relax(
        7000, 1e-30, 1e-30, "initial", progress=seen.append
    )  # runs to the step limit
    assert report["outcome"] == "step_limit" and report["steps"] == 7000
    assert [s["steps"] for s in seen] == [2000, 4000, 6000]
    # Each report holds both criteria against their tolerances.
    for state in seen:
        assert state["max_steps"] == 7000
        assert state["displacement_tolerance"] == 1e-30 and state["force_tolerance"] == 1e-30
        assert state["displacement"] > 0 and state["force_ratio"] > 0


def test_the_relaxation_progress_line_shows_both_criteria(capsys):
    from drysusp.scene import _Progress

    state = dict(
        steps=600,
        max_steps=1000,
        displacement=2.5e-9,
        displacement_tolerance=1e-9,
        force_ratio=0.02,
        force_tolerance=1e-3,
    )
    _Progress(True).relaxing(600, 1000, 6.0, state)  # not a terminal: one line
    assert capsys.readouterr().err == (
        "relaxing:       600 of at most 1000 steps   displacement 2.50e-09 m (< 1e-09)   "
        "force ratio 2.00e-02 (< 1e-03)      6.0 s\n"
    )


def test_the_events_repr_is_one_short_line(small_run):
    run, _ = small_run
    text = repr(run.events)
    assert "\n" not in text and len(text) < 200 and text.startswith("Events(breach=")
