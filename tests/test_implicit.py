"""The implicit scheme and the FIRE relaxation from Python: options, scene files, failures."""

import json
import pathlib

import numpy as np
import pytest

import drysusp as ds
from drysusp import kPa, mm, scenefile, um
from drysusp.results import load


def tiny_scene(drying=None, relaxation=None, **groups):
    spec = ds.Specimen.generate(0.15 * mm, 0.08 * mm, "4-32", 0.45, 15 * um, 3)
    drying = {"p_max": 60 * kPa, "record_at": [0, 10 * kPa], **(drying or {})}
    relaxation = {"max_steps": 20_000, **(relaxation or {})}
    return ds.Scene.drying(
        spec, ds.materials.fly_ash(), drying=drying, relaxation=relaxation, **groups
    )


def test_fire_relaxation_converges_in_fewer_steps_than_the_damped_dynamics():
    reports = {}
    for method in ("damped", "fire"):
        core = tiny_scene(relaxation={"method": method})._core_run()
        reports[method] = core.relax(20_000, 1e-9, 1e-3, "initial", method)
        assert reports[method]["outcome"] == "converged", reports[method]
        assert reports[method]["method"] == method
    assert reports["fire"]["steps"] * 3 < reports["damped"]["steps"], reports


def test_bad_solver_options_name_the_parameter():
    with pytest.raises(ValueError, match="solver.scheme"):
        tiny_scene(solver="newton")
    with pytest.raises(ValueError, match="relaxation.method"):
        tiny_scene(relaxation={"method": "verlet"})
    with pytest.raises(ValueError, match="implicit.stiffness"):
        tiny_scene(solver=ds.Implicit(stiffness="chord"))
    with pytest.raises(ValueError, match="implicit.increment"):
        tiny_scene(solver=ds.Implicit(increment=-1.0))
    with pytest.raises(ValueError, match="implicit.min_increment: must not exceed"):
        tiny_scene(solver=ds.Implicit(increment=100.0, min_increment=200.0))


def test_scene_files_take_the_scheme_and_the_implicit_table():
    cfg = scenefile.parse(
        '[solver]\nscheme = "implicit"\n[relaxation]\nmethod = "fire"\n'
        '[implicit]\nincrement_Pa = 250.0\nstiffness = "tangent"\nforce_tolerance = 1e-4\n'
    )
    assert cfg["solver"]["scheme"] == "implicit" and cfg["relaxation"]["method"] == "fire"
    assert cfg["implicit"]["increment_Pa"] == 250.0 and cfg["implicit"]["linear_solver"] == "cg"
    scene = ds.Scene.from_config(cfg)
    assert scene.options["solver"]["scheme"] == "implicit"
    assert scene.options["implicit"]["stiffness"] == "tangent"
    assert scene.options["relaxation"]["method"] == "fire"
    with pytest.raises(scenefile.SceneError, match="implicit.stiffness"):
        scenefile.parse('[implicit]\nstiffness = "chord"\n')
    with pytest.raises(scenefile.SceneError, match="solver.scheme"):
        scenefile.parse('[solver]\nscheme = "newton"\n')


def test_a_step_that_cannot_converge_raises_and_keeps_the_results(tmp_path):
    scene = tiny_scene(
        relaxation={"method": "fire"},
        solver=ds.Implicit(
            max_iterations=1,
            increment=500.0,
            min_increment=500.0,
            force_tolerance=1e-14,
            displacement_floor=0.0,
        ),
    )
    with pytest.raises(
        ds.SimulationError, match=r"capillary pressure 500(\.0)? Pa.*unbalanced force"
    ):
        scene.run(progress=False, out=str(tmp_path))
    meta = json.loads((pathlib.Path(tmp_path) / "metadata.json").read_text())
    assert meta["status"] == "failed" and meta["implicit_iterations"] == []
    curve = load(str(tmp_path)).curve
    assert len(curve) >= 1 and curve.pressure[0] == 0.0


def test_an_implicit_run_is_an_ordinary_run(tmp_path):
    """To 1 kPa on the tiny specimen: curve, snapshots on the requested pressures, the end event and
    the same files as an explicit run."""
    runs = {}
    for solver in ("explicit", "implicit"):
        out = tmp_path / solver
        runs[solver] = tiny_scene(
            solver=solver, drying={"p_max": 1 * kPa, "record_at": [0, 500]}
        ).run(progress=False, out=str(out))
    run = runs["implicit"]
    assert run.events.end["reason"] == "p_max" and run.events.end["pressure"] == 1 * kPa
    p = np.asarray(run.curve.pressure)
    assert p[0] == 0.0 and p[-1] == 1 * kPa and np.all(np.diff(p) > 0)
    assert [s["pressure"] for s in run.snapshots] == [0.0, 500.0, 1000.0]
    assert run.metadata["implicit_iterations"] and run.metadata["status"] == "finished"
    assert len(run.curve) >= 3 and np.all(np.isfinite(run.curve.water_loss))
    names = {s: sorted(f.name for f in (tmp_path / s).rglob("*")) for s in runs}
    assert names["implicit"] == names["explicit"]


def test_the_implicit_scheme_dries_to_the_end_and_meets_the_explicit_curve_above_the_knee():
    """Fig. 8's reading on the tiny specimen: with the FIRE fallback the implicit scheme reaches the
    end event, some steps needing the fallback, and its water loss at 40 kPa is within 5 % of the
    explicit scheme's (the schemes differ in the consolidation stage only)."""
    runs = {s: tiny_scene(solver=s).run(progress=False) for s in ("explicit", "implicit")}
    run = runs["implicit"]
    assert run.events.end["reason"] in ("p_max", "air_reached_bottom"), run.events.end
    fire = run.metadata["implicit_fire_steps"]
    assert len(fire) == len(run.metadata["implicit_iterations"]) and any(fire), fire
    ours, theirs = (r.curve.water_loss_at(40 * kPa) for r in (run, runs["explicit"]))
    assert abs(ours / theirs - 1) < 0.05, (ours, theirs)
    assert np.all(np.diff(run.curve.water_loss) >= 0), "evaporated water never comes back"


def test_the_fallback_option_names_the_parameter():
    with pytest.raises(ValueError, match="implicit.fallback"):
        tiny_scene(solver=ds.Implicit(fallback="newton"))
    with pytest.raises(ValueError, match="implicit.fallback_steps"):
        tiny_scene(solver=ds.Implicit(fallback_steps=0))
    cfg = scenefile.parse('[solver]\nscheme = "implicit"\n[implicit]\nfallback = "none"\n')
    assert ds.Scene.from_config(cfg).options["implicit"]["fallback"] == "none"
    with pytest.raises(scenefile.SceneError, match="implicit.fallback"):
        scenefile.parse('[implicit]\nfallback = "newton"\n')
