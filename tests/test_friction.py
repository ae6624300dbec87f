"""Friction from the installed wheel (docs/forces.md, "Friction"): the material parameters and
their errors, the scene file key, a frictional drying run (particles in the mold, a stiffer
skeleton), a core restored from its restart file taking the same rows, the implicit scheme's
refusal, and ``reproduce --vary``. The contact mechanics itself is tested in Rust
(rust/solver/explicit/friction_tests.rs: rolling at 5/7, stick and slide, energy, threads)."""

import math

import pytest

import drysusp as ds
from drysusp import kPa, observables, reproduce, scenefile


def test_friction_is_a_material_parameter_off_by_default():
    m = ds.materials.fly_ash()
    assert m.friction == 0.0
    assert math.isclose(m.tangential_stiffness_ratio, 2 / 7)
    f = ds.materials.fly_ash(friction=0.3)
    assert f.friction == 0.3 and "friction=0.3" in repr(f)
    assert f.to_dict()["friction"] == 0.3
    assert f != m
    for name, value in (
        ("friction", -0.1),
        ("friction", math.nan),
        ("tangential_stiffness_ratio", 0.0),
    ):
        with pytest.raises(ValueError, match=name):
            ds.materials.fly_ash(**{name: value})


def test_the_scene_file_takes_material_friction():
    config = scenefile.parse('[material]\npreset = "fly_ash"\nfriction = 0.4\n')
    scene = ds.Scene.from_config(config)
    assert scene.material.friction == 0.4
    with pytest.raises(scenefile.SceneError, match="friction"):
        scenefile.parse('[material]\nfriction = "high"\n')


def _scene(mu, **options):
    spec = ds.Specimen.generate(
        width=0.4e-3, height=0.1e-3, psd="4-32", content=0.5, film=25e-6, seed=2
    )
    return ds.Scene.drying(
        spec,
        ds.materials.fly_ash(friction=mu),
        drying=ds.Drying(p_max=40 * kPa, rate=1e6 * kPa, record_at=[0, 30 * kPa]),
        **options,
    )


@pytest.fixture(scope="module")
def runs():
    return {mu: _scene(mu).run(progress=False) for mu in (0.0, 0.5)}


def test_a_frictional_run_keeps_its_particles_and_shrinks_less(runs):
    frictionless, frictional = runs[0.0], runs[0.5]
    assert frictional.metadata["material"]["friction"] == 0.5
    assert frictional.metadata["relaxation"]["outcome"] == "converged"
    assert not frictional.events.left_mold and not frictionless.events.left_mold
    a, b = observables.summary(frictionless), observables.summary(frictional)
    # Friction lets the skeleton carry shear, so the same pressures pull it together less
    # (measured 0.0283 -> 0.0251 kg/m^2 on this specimen; 3 of 3 seeds shrink less).
    assert b["water_loss_at_40kPa"] < 0.97 * a["water_loss_at_40kPa"], (a, b)
    assert math.isfinite(b["stress_ratio_at_30kPa"])


def test_a_frictional_core_restored_from_its_restart_file_takes_the_same_rows():
    scene = _scene(0.3)
    a = scene._core_run()
    a.relax(*scene._relax_arguments())
    a.start_drying()
    a.advance(300)
    a.take_rows()
    a.take_snapshots()
    saved = a.checkpoint("{}")
    a.advance(300)
    expected = a.take_rows().tobytes()
    b = scene._core_run()
    assert b.restore(saved) == "{}"
    b.advance(300)
    assert b.take_rows().tobytes() == expected
    assert b.events() == a.events()


def test_the_implicit_scheme_refuses_friction():
    with pytest.raises(ValueError, match="friction"):
        _scene(0.3, solver="implicit").run(progress=False)


def test_reproduce_vary_sets_a_value_in_every_case_and_names_bad_keys():
    assert reproduce.parse_vary(["material.friction=0.3"]) == {"material.friction": 0.3}
    assert reproduce.parse_vary({"front.capillary_forces": "full"}) == {
        "front.capillary_forces": "full"
    }
    for bad in (["material.friction=0.1,0.2"], ["material.grip=1"], ["friction=1"]):
        with pytest.raises(reproduce.ReproduceError, match="vary"):
            reproduce.parse_vary(bad)
