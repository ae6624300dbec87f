"""Bad input of issue 8: every case is rejected before any work starts with ValueError /
TypeError (OSError for files) whose message names the parameter; never a crash or a
PanicException (which derives from BaseException, so ``pytest.raises`` would not catch it and the
test would fail)."""

from __future__ import annotations

import math
import os
import pathlib

import numpy as np
import pytest

import drysusp
from drysusp import Drying, Explicit, Front, Relaxation, Scene, Simulation, Specimen, io, scenefile

FLY_ASH = drysusp.materials.fly_ash()
GOOD_POSITIONS = np.array([[30e-6, 20e-6], [60e-6, 20e-6]])
GOOD_RADII = np.array([8e-6, 8e-6])


def good_specimen() -> Specimen:
    return Specimen.from_arrays(GOOD_POSITIONS, GOOD_RADII, 100e-6, 60e-6)


BAD_NUMBERS = [0.0, -1e-6, math.nan, math.inf, -math.inf]


@pytest.mark.parametrize("value", BAD_NUMBERS)
@pytest.mark.parametrize("name", ["width", "height"])
def test_generate_rejects_non_positive_or_non_finite_sizes(name: str, value: float) -> None:
    args = dict(width=0.2e-3, height=0.1e-3, psd="4-32", content=0.4, film=10e-6, seed=1)
    args[name] = value
    with pytest.raises(ValueError, match=name):
        Specimen.generate(**args)  # type: ignore[arg-type]


@pytest.mark.parametrize("content", [0.0, 1.0, 1.5, -0.1, math.nan])
def test_generate_rejects_content_outside_0_1(content: float) -> None:
    with pytest.raises(ValueError, match=r"content.*\(0, 1\)|content"):
        Specimen.generate(0.2e-3, 0.1e-3, "4-32", content, 10e-6, 1)


@pytest.mark.parametrize("film", [0.1e-3, 0.2e-3, -1e-6, math.nan])
def test_film_must_lie_below_the_height(film: float) -> None:
    with pytest.raises(ValueError, match="film"):
        Specimen.generate(0.2e-3, 0.1e-3, "4-32", 0.4, film, 1)
    with pytest.raises(ValueError, match="film"):
        Specimen.from_arrays(GOOD_POSITIONS, GOOD_RADII, 100e-6, 0.1e-3, film=film)


def test_unknown_psd_and_bad_seed() -> None:
    with pytest.raises(ValueError, match="4-32"):
        Specimen.generate(0.2e-3, 0.1e-3, "1-1000", 0.4, 10e-6, 1)
    with pytest.raises((ValueError, TypeError, OverflowError), match="seed|negative|int"):
        Specimen.generate(0.2e-3, 0.1e-3, "4-32", 0.4, 10e-6, -1)
    with pytest.raises(TypeError):
        Specimen.generate(0.2e-3, 0.1e-3, "4-32", 0.4, 10e-6, 1.5)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "positions, radii, match",
    [
        (np.zeros((2, 3)), GOOD_RADII, "positions"),
        (np.zeros(4), GOOD_RADII, "positions"),
        (np.zeros((2, 2, 1)), GOOD_RADII, "positions"),
        (GOOD_POSITIONS, np.array([8e-6]), "radii"),
        (GOOD_POSITIONS, np.array([[8e-6, 8e-6]]), "radii"),
        (GOOD_POSITIONS, np.array([8e-6, 0.0]), "radii"),
        (GOOD_POSITIONS, np.array([8e-6, -1e-6]), "radii"),
        (GOOD_POSITIONS, np.array([8e-6, math.nan]), "radii"),
        (np.array([[30e-6, math.inf], [60e-6, 20e-6]]), GOOD_RADII, "positions"),
        (np.array([[5e-6, 20e-6], [60e-6, 20e-6]]), GOOD_RADII, "face|mold|inside|x"),
    ],
)
def test_from_arrays_rejects_wrong_shapes_lengths_and_values(
    positions: np.ndarray, radii: np.ndarray, match: str
) -> None:
    with pytest.raises(ValueError, match=match):
        Specimen.from_arrays(positions, radii, 100e-6, 60e-6)


@pytest.mark.parametrize(
    "positions, radii",
    [
        (GOOD_POSITIONS.astype(np.bool_), GOOD_RADII),
        (GOOD_POSITIONS.astype(np.complex128), GOOD_RADII),
        (GOOD_POSITIONS.astype(str), GOOD_RADII),
        (GOOD_POSITIONS.astype(object), GOOD_RADII),
        (GOOD_POSITIONS, GOOD_RADII.astype(np.bool_)),
    ],
)
def test_from_arrays_rejects_unsafe_dtypes_with_type_error(
    positions: np.ndarray, radii: np.ndarray
) -> None:
    with pytest.raises(TypeError, match="positions|radii"):
        Specimen.from_arrays(positions, radii, 100e-6, 60e-6)


def test_from_arrays_converts_int_float32_and_any_layout_exactly() -> None:
    reference = Specimen.from_arrays(GOOD_POSITIONS * 1e6, GOOD_RADII * 1e6, 100.0, 60.0)
    integers = Specimen.from_arrays(
        (GOOD_POSITIONS * 1e6).round().astype(np.int64),
        (GOOD_RADII * 1e6).astype(np.int32),
        100,
        60,
    )
    np.testing.assert_array_equal(integers.positions, reference.positions)
    single = Specimen.from_arrays(
        GOOD_POSITIONS.astype(np.float32), GOOD_RADII.astype(np.float32), 100e-6, 60e-6
    )
    np.testing.assert_array_equal(
        single.positions, GOOD_POSITIONS.astype(np.float32).astype(np.float64)
    )
    fortran = np.asfortranarray(GOOD_POSITIONS)
    strided = np.column_stack([GOOD_POSITIONS, GOOD_POSITIONS]).reshape(2, 2, 2)[:, 0, :]
    for layout in (fortran, strided, GOOD_POSITIONS[::-1][::-1]):
        assert Specimen.from_arrays(layout, GOOD_RADII, 100e-6, 60e-6) == good_specimen()


@pytest.mark.parametrize("beta", [0.0, -0.1, 1.0000001, 2.0, math.nan, math.inf])
def test_beta_outside_0_1_is_rejected(beta: float) -> None:
    with pytest.raises(ValueError, match=r"beta.*\(0, 1\]"):
        Simulation(good_specimen(), FLY_ASH, beta=beta)
    with pytest.raises(ValueError, match="beta"):
        Scene.drying(good_specimen(), FLY_ASH, solver=Explicit(beta=beta))


@pytest.mark.parametrize("damping", [-1.0, -1e-300, math.nan, math.inf])
def test_negative_or_non_finite_damping_is_rejected(damping: float) -> None:
    with pytest.raises(ValueError, match="damping"):
        Simulation(good_specimen(), FLY_ASH, damping=damping)
    with pytest.raises(ValueError, match="damping"):
        Scene.drying(good_specimen(), FLY_ASH, solver=Explicit(damping=damping))


@pytest.mark.parametrize("name", ["rate", "p_max"])
@pytest.mark.parametrize("value", BAD_NUMBERS)
def test_non_positive_rate_or_p_max_is_rejected(name: str, value: float) -> None:
    with pytest.raises(ValueError, match=f"drying.{name}"):
        Scene.drying(good_specimen(), FLY_ASH, drying={name: value})


def test_unknown_effect_and_option_names() -> None:
    with pytest.raises(ValueError, match="effects.*gravty|gravty"):
        Simulation(good_specimen(), FLY_ASH, effects=("interparticle", "gravty"))
    with pytest.raises(TypeError, match="effects"):
        Simulation(good_specimen(), FLY_ASH, effects="faces")
    with pytest.raises(ValueError, match="front.update"):
        Scene.drying(good_specimen(), FLY_ASH, front=Front(update="sometimes"))
    with pytest.raises(
        ValueError,
        match="front.capillary_forces: must be one of 'balanced', 'full', 'pressure_only'",
    ):
        Scene.drying(good_specimen(), FLY_ASH, front=Front(capillary_forces="magic"))
    with pytest.raises(ValueError, match="time_step_rule"):
        Simulation(good_specimen(), FLY_ASH, time_step_rule="eq9")
    with pytest.raises(ValueError, match="threads"):
        Simulation(good_specimen(), FLY_ASH, threads=0)
    with pytest.raises(ValueError, match="record_at"):
        Scene.drying(good_specimen(), FLY_ASH, drying=Drying(record_at=(-1.0,)))


@pytest.mark.parametrize(
    "overrides, match",
    [
        ({"f_p": 0.0}, "f_p"),
        ({"f_p": math.nan}, "f_p"),
        ({"temperature": -1.0}, "temperature"),
        ({"hamaker": math.inf}, "hamaker"),
        ({"density_solid": 0.0}, "density_solid"),
        ({"not_a_parameter": 1.0}, "not_a_parameter"),
        ({"mapping": "stretch"}, "mapping"),
    ],
)
def test_material_parameters_are_validated(overrides: dict[str, object], match: str) -> None:
    with pytest.raises((ValueError, TypeError), match=match):
        drysusp.materials.fly_ash(**overrides)


def test_wrong_material_or_specimen_types() -> None:
    with pytest.raises(TypeError, match="material"):
        Simulation(good_specimen(), {"f_p": 1e7})  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="specimen"):
        Simulation(object(), FLY_ASH)
    with pytest.raises(TypeError, match="specimen"):
        Scene.drying("specimen.npz", FLY_ASH)  # type: ignore[arg-type]


@pytest.mark.parametrize("pressure", [0.0, -5.0, math.nan])
def test_front_rejects_non_positive_pressure(pressure: float) -> None:
    with pytest.raises(ValueError, match="pressure"):
        drysusp.front.compute(good_specimen(), pressure=pressure)


def test_external_forces_of_the_wrong_shape() -> None:
    sim = Simulation(good_specimen(), FLY_ASH)
    for bad in (np.zeros((3, 2)), np.zeros(4), np.full((2, 2), math.nan)):
        with pytest.raises(ValueError, match="external_forces"):
            sim.set_external_forces(bad)
    with pytest.raises(TypeError, match="external_forces"):
        sim.set_external_forces("no")


SCENE_CASES = [
    ("[specimen]\nwidht_m = 1e-3\n", "widht_m"),
    ("[specimens]\n", "specimens"),
    ('[specimen]\nwidth_m = "wide"\n', "width_m"),
    ("[specimen]\nwidth_m = -1.0\n", "width_m"),
    ("[specimen]\ncontent = 1.2\n", "content"),
    ("[specimen]\nheight_m = 1e-4\nfilm_m = 2e-4\n", "film_m"),
    ("[explicit]\nbeta = 1.5\n", "explicit.beta"),
    ("[explicit]\ndamping_per_s = -1.0\n", "explicit.damping_per_s"),
    ("[drying]\nrate_Pa_per_s = 0.0\n", "rate_Pa_per_s"),
    ('[front]\nupdate = "often"\n', "front.update"),
    ("[relaxation]\nmax_steps = 1.5\n", "max_steps"),
    ("[relaxation]\nbeta = 0.0\n", "relaxation.beta"),
    ("[specimen]\nwidth_m =\n", "TOML"),
    ('[material]\npreset = "fly_ash"\nzeta = "high"\n', "zeta"),
]


@pytest.mark.parametrize("text, match", SCENE_CASES)
def test_scene_files_with_unknown_keys_wrong_types_or_missing_values(
    tmp_path: pathlib.Path, text: str, match: str
) -> None:
    path = tmp_path / "scene.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        Scene.from_file(str(path))
    assert issubclass(scenefile.SceneError, ValueError)


def test_missing_scene_file_is_an_os_error(tmp_path: pathlib.Path) -> None:
    with pytest.raises(OSError):
        Scene.from_file(str(tmp_path / "absent.toml"))


@pytest.fixture(scope="module")
def tiny_scene() -> Scene:
    return Scene.drying(
        good_specimen(),
        FLY_ASH,
        drying=Drying(p_max=20e3, rate=1e9, record_at=(0.0, 1e3)),
        relaxation=Relaxation(max_steps=100),
    )


def test_unwritable_output_directory_fails_before_any_work(
    tmp_path: pathlib.Path, tiny_scene: Scene
) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    with pytest.raises(OSError, match="out"):
        tiny_scene.run(progress=False, out=str(blocker / "results"))
    assert blocker.read_text() == "not a directory"


def test_corrupt_results_directories_are_rejected(
    tmp_path: pathlib.Path, tiny_scene: Scene
) -> None:
    good = tmp_path / "good"
    run = tiny_scene.run(progress=False, out=str(good))
    assert len(drysusp.load(good).curve) == len(run.curve)
    with pytest.raises(FileNotFoundError):
        drysusp.load(tmp_path / "absent")
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(io.ResultsError, match="metadata"):
        drysusp.load(empty)

    def corrupted(name: str, mutate: object) -> pathlib.Path:
        import shutil

        target = tmp_path / name
        shutil.copytree(good, target)
        mutate(target)  # type: ignore[operator]
        return target

    cases = {
        "bad_json": lambda d: (d / "metadata.json").write_text("{not json"),
        "wrong_format": lambda d: (d / "metadata.json").write_text('{"format_version": 99}'),
        "bad_header": lambda d: (d / "curve.csv").write_text("a,b,c\n1,2,3\n"),
        "bad_row": lambda d: (d / "curve.csv").write_text(
            (d / "curve.csv").read_text().splitlines()[0] + "\nnan,x,1,2,3,4,5\n1,2,3,4,5,6,7\n"
        ),
        "bad_events": lambda d: (d / "events.json").write_text("[1, 2"),
        "bad_snapshot": lambda d: next((d / "snapshots").glob("*.npz")).write_bytes(
            b"PK\x03\x04 truncated"
        ),
    }
    for name, mutate in cases.items():
        with pytest.raises(ValueError):
            drysusp.load(corrupted(name, mutate))


def test_a_failed_save_leaves_no_half_written_file(
    tmp_path: pathlib.Path, tiny_scene: Scene, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A write that fails after the bytes went out (fsync raising: disk full) leaves neither the
    target nor its temporary file; ``load`` never sees a torn file."""
    run = tiny_scene.run(progress=False)
    calls = {"n": 0}
    real_fsync = os.fsync

    def failing_fsync(fd: int) -> None:
        calls["n"] += 1
        if calls["n"] >= 3:
            raise OSError(28, "No space left on device")
        real_fsync(fd)

    monkeypatch.setattr(io.os, "fsync", failing_fsync)
    target = tmp_path / "saved"
    with pytest.raises(OSError, match="space"):
        run.save(target)
    monkeypatch.undo()
    leftovers = [p.name for p in target.rglob("*") if p.name.endswith(".tmp")]
    assert leftovers == []
    for snapshot in (target / "snapshots").glob("*.npz"):
        np.load(snapshot)  # every snapshot that exists is whole
    try:
        loaded = drysusp.load(target)
    except ValueError:
        return  # rejected as incomplete: fine
    assert loaded.metadata.get("status") != "finished", "an interrupted save must not look finished"
