"""The same bad value, given on every road (the Python API, a scene file, ``--vary``, an
ensemble grid, an air-entry study plan), is refused before anything runs with the same message
naming the key, and the CLI exits with status 2 and no traceback (docs/options.md)."""

from __future__ import annotations

import math
import pathlib

import pytest

import drysusp as ds
from drysusp import cli, scenefile

# (scene-file key, TOML value, Python call that gives the same value, the message's tail)
CASES = [
    ("drying.rate_Pa_per_s", "-1.0", lambda: ds.Drying(rate=-1.0), "must be > 0 Pa/s, got -1.0"),
    ("drying.p_max_Pa", "nan", lambda: ds.Drying(p_max=math.nan), "must be finite, got nan"),
    ("front.no_such_key", "1.0", lambda: ds.Front.from_table({"no_such_key": 1.0}), "unknown key"),
    (
        "explicit.beta",
        '"fast"',
        lambda: ds.Explicit(beta="fast"),
        "expected a number, got str 'fast'",
    ),
    (
        "explicit.beta",
        "1.5",
        lambda: ds.Explicit(beta=1.5),
        "must lie in (0, 1], got 1.5",
    ),
    # A wrong unit suffix is an unknown key; the message lists the keys with their units.
    ("drying.rate_Pa", "1e8", lambda: ds.Drying.from_table({"rate_Pa": 1e8}), "rate_Pa_per_s"),
    (
        "front.update",
        '"often"',
        lambda: ds.Front(update="often"),
        "must be one of 'every_step', 'every_k_steps', 'displacement', got 'often'",
    ),
    (
        "relaxation.max_steps",
        "0",
        lambda: ds.Relaxation(max_steps=0),
        "must be an integer >= 1, got 0",
    ),
    (
        "material.friction",
        "-0.3",
        lambda: ds.materials.fly_ash(friction=-0.3),
        "must be a finite value >= 0",
    ),
]
IDS = [f"{key}={value}" for key, value, _, _ in CASES]


def _name(key: str) -> str:
    """The option's name in Python messages: the key without its table's unit suffix."""
    return key.split(".")[1] if key.startswith("material.") else key


@pytest.mark.parametrize("key, value, call, tail", CASES, ids=IDS)
def test_the_python_api_names_the_option(key, value, call, tail):
    with pytest.raises(ValueError) as caught:
        call()
    message = str(caught.value)
    assert tail in message
    assert message.startswith(_name(key).removesuffix("_Pa").removesuffix("_Pa_per_s")), message


@pytest.mark.parametrize("key, value, call, tail", CASES, ids=IDS)
def test_a_scene_file_names_the_key(key, value, call, tail):
    table, name = key.split(".")
    with pytest.raises(scenefile.SceneError) as caught:
        scenefile.parse(f"[{table}]\n{name} = {value}\n")
    message = str(caught.value)
    assert message.startswith(f"{key}: ") and tail in message, message


def _cli(argv, capsys) -> tuple[int, str]:
    rc = cli.main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return rc, err


@pytest.mark.parametrize("key, value, call, tail", CASES, ids=IDS)
def test_the_cli_roads_exit_2_naming_the_key_before_anything_runs(
    key, value, call, tail, tmp_path: pathlib.Path, capsys
):
    table, name = key.split(".")
    scene = tmp_path / "scene.toml"
    scene.write_text(f"[{table}]\n{name} = {value}\n")
    cli_value = value.strip('"')
    plan = tmp_path / "plan.toml"
    plan.write_text(f'[variants.bad]\nwidths_mm = {{"0.2" = "1"}}\nset = {{"{key}" = {value}}}\n')
    roads = {
        "run": ["run", str(scene), "--out", str(tmp_path / "run")],
        "vary": ["reproduce", "fig4", "--quick", "--vary", f"{key}={cli_value}"],
        "grid": ["ensemble", "--quick", "--seeds", "1", "--grid", f"{key}={cli_value}"],
        "study plan": ["study", "air-entry", "--quick", "--plan", str(plan)],
    }
    for road, argv in roads.items():
        out = tmp_path / road.replace(" ", "_")
        if "--out" not in argv:
            argv = [*argv, "--out", str(out)]
        rc, err = _cli(argv, capsys)
        assert rc == 2, (road, err)
        assert key in err and (tail in err or tail.replace("got -1.0", "got -1") in err), (
            road,
            err,
        )
        # Nothing ran: no results directory holds a curve.
        assert not list(tmp_path.rglob("curve.csv")), road


@pytest.mark.parametrize(
    "knobs, message",
    [("beta,no_such_knob", "unknown no_such_knob"), ("temperature", "unknown temperature")],
)
def test_the_accuracy_studys_knobs_exit_2_naming_the_knob(knobs, message, tmp_path, capsys):
    """The accuracy study's knobs are its own names (docs/accuracy.md); a bad one is refused
    before any case runs."""
    rc, err = _cli(
        ["study", "accuracy", "--quick", "--knobs", knobs, "--out", str(tmp_path)], capsys
    )
    assert rc == 2 and message in err, err
    assert not list(tmp_path.rglob("*.csv"))


def test_the_implicit_scheme_knob_checks_its_fields_as_the_scene_file_does():
    from drysusp import study

    with pytest.raises(ValueError, match=r"implicit.increment: must be > 0 Pa, got -1.0"):
        study.scheme_options("implicit:increment=-1")
    with pytest.raises(ValueError, match=r"implicit.adaptive: expected true or false"):
        study.scheme_options("implicit:adaptive=maybe")
