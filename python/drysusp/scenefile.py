"""Scene files (TOML): every parameter of a drying run, with its unit in the key name.

A scene file has the tables ``[specimen]``, ``[material]``, ``[solver]``, ``[relaxation]``, ``[implicit]``
(the implicit scheme's options), ``[drying]``, ``[curing]`` and ``[output]`` (restart files and movie
frames). Unknown tables or keys, wrong types and out-of-range values are rejected with a
message that names the key. Missing keys take the defaults of :data:`DEFAULT_SCENE` (the paper's
Fig. 4 case). ``[material]`` takes ``preset`` plus any :class:`drysusp.Material` parameter by
name, in SI units (see ``drysusp.materials``).
"""

from __future__ import annotations

import copy
import math
import os
import sys
from typing import Any

from . import _core
from .config import AUTO_OR_FLOAT, CORE_DEFAULTS, file_schema

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser as the tomli package (a dependency there)
    import tomli as tomllib

# Each key: (type, default, unit, check). check is "positive", "non_negative", "fraction",
# "beta", "count", or a tuple of allowed strings. The option tables ([solver], [relaxation],
# [implicit], [drying], [output]) come from the one table of scene options, drysusp.config, with
# the core's defaults; the specimen, the material and curing are the scene file's own.
_OPTION_TABLES = file_schema()

SCHEMA: dict[str, dict[str, tuple[type | tuple[type, ...], Any, str, Any]]] = {
    "specimen": {
        "width_m": (float, 2e-3, "m", "positive"),
        "height_m": (float, 0.2e-3, "m", "positive"),
        "psd": (str, "4-32", "", ("2-64", "2-32", "4-32")),
        "content": (float, 0.5, "area fraction", "fraction"),
        "film_m": (float, 50e-6, "m", "non_negative"),
        "seed": (int, 1, "", "non_negative"),
        "min_gap_m": (float, 0.0, "m", "non_negative"),
    },
    "material": {
        "preset": (str, "fly_ash", "", ("fly_ash", "cement_paste")),
    },
    **{table: _OPTION_TABLES[table] for table in ("solver", "relaxation", "implicit", "drying")},
    # Restart files and movie frames (docs/restart.md); they change no result.
    "output": _OPTION_TABLES["output"],
    "curing": {
        "enabled": (bool, False, "", None),
        "threshold_Pa": (float, 40e3, "Pa", "positive"),
        "rewet_to_Pa": (float, 20e3, "Pa", "positive"),
        "rewet_rate_kg_per_m2_s": (
            float,
            CORE_DEFAULTS["curing_rewet_rate"],
            "kg/m^2/s",
            "positive",
        ),
        # Fractions of the front's next entry pressure; threshold_of_entry > 0 replaces the Pa keys.
        "threshold_of_entry": (float, 0.0, "(fraction of the entry pressure)", "non_negative"),
        # An air-entry study's directory: its critical pressure replaces threshold_Pa.
        "threshold_of_study": (str, "", "(a study directory)", None),
        "rewet_to_of_entry": (float, 0.4, "(fraction of the entry pressure)", "positive"),
    },
}

#: The material parameters a scene file takes besides ``preset``: the core's names.
MATERIAL_FLOAT_KEYS = tuple(_core.MATERIAL_FLOAT_PARAMETERS)
MATERIAL_STRING_KEYS = {
    "mapping": tuple(_core.MATERIAL_MAPPINGS),
    "force_evaluation": tuple(_core.MATERIAL_FORCE_EVALUATIONS),
    "mold_faces": tuple(_core.MATERIAL_MOLD_FACES),
}

DEFAULT_SCENE_TOML = """\
# The paper's Fig. 4 case: 2 mm x 0.2 mm, 4-32 um, 50 % particle area, 50 um bleeding film,
# fly-ash material. Every other key takes its default (drysusp.scenefile.SCHEMA): the pressure
# ramp of 1e5 kPa/s to 100 kPa, the paper's beta and damping, the default relaxation.
[specimen]
width_m = 2.0e-3
height_m = 0.2e-3
psd = "4-32"
content = 0.5
film_m = 50.0e-6
seed = 1

[material]
preset = "fly_ash"
"""

# --quick: a small specimen that runs in seconds, otherwise the same physics.
QUICK_OVERRIDES: dict[str, dict[str, Any]] = {
    "specimen": {"width_m": 0.2e-3, "height_m": 0.1e-3, "film_m": 25e-6},
    "relaxation": {"max_steps": 50_000},
}


class SceneError(ValueError):
    """A scene file or scene table is invalid; the message names the key."""


def _check_value(where: str, value: Any, kind: Any, check: Any, unit: str) -> Any:
    if kind is AUTO_OR_FLOAT:
        if value == "auto":
            return value
        kind = float
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SceneError(
                f"{where}: expected a number ({unit}), got {type(value).__name__} {value!r}"
            )
        value = float(value)
        if not math.isfinite(value):
            raise SceneError(f"{where}: must be finite, got {value}")
    elif kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise SceneError(f"{where}: expected an integer, got {type(value).__name__} {value!r}")
    elif kind is bool:
        if not isinstance(value, bool):
            raise SceneError(f"{where}: expected true or false, got {value!r}")
    elif kind is str:
        if not isinstance(value, str):
            raise SceneError(f"{where}: expected a string, got {type(value).__name__} {value!r}")
    elif kind is list:
        if not isinstance(value, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0
            for v in value
        ):
            raise SceneError(
                f"{where}: expected a list of finite numbers >= 0 ({unit}), got {value!r}"
            )
        value = sorted(float(v) for v in value)
    if check == "positive" and not value > 0:
        raise SceneError(f"{where}: must be > 0 {unit}, got {value}")
    if check == "non_negative" and not value >= 0:
        raise SceneError(f"{where}: must be >= 0 {unit}, got {value}")
    if check == "fraction" and not 0 < value < 1:
        raise SceneError(f"{where}: must lie in (0, 1), got {value}")
    if check == "beta" and not 0 < value <= 1:
        raise SceneError(f"{where}: must lie in (0, 1], got {value}")
    if check == "count" and not value >= 1:
        raise SceneError(f"{where}: must be an integer >= 1, got {value}")
    if isinstance(check, tuple) and value not in check:
        raise SceneError(
            f"{where}: must be one of {', '.join(repr(c) for c in check)}, got {value!r}"
        )
    return value


def validate(raw: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Checks a scene table against the schema and fills in defaults."""
    if not isinstance(raw, dict):
        raise SceneError(f"scene: expected a table, got {type(raw).__name__}")
    unknown = set(raw) - set(SCHEMA)
    if unknown:
        raise SceneError(f"scene: unknown table(s) {sorted(unknown)}; known: {sorted(SCHEMA)}")
    scene: dict[str, dict[str, Any]] = {}
    for table, keys in SCHEMA.items():
        given = raw.get(table, {})
        if not isinstance(given, dict):
            raise SceneError(f"{table}: expected a table, got {type(given).__name__}")
        out: dict[str, Any] = {}
        for key, value in given.items():
            where = f"{table}.{key}"
            if key in keys:
                kind, _, unit, check = keys[key]
                out[key] = _check_value(where, value, kind, check, unit)
            elif table == "material" and key in MATERIAL_FLOAT_KEYS:
                out[key] = _check_value(where, value, float, None, "SI")
            elif table == "material" and key in MATERIAL_STRING_KEYS:
                out[key] = _check_value(where, value, str, MATERIAL_STRING_KEYS[key], "")
            else:
                known = sorted(keys) + (
                    sorted(MATERIAL_FLOAT_KEYS) + sorted(MATERIAL_STRING_KEYS)
                    if table == "material"
                    else []
                )
                raise SceneError(
                    f"{where}: unknown key; known keys of [{table}]: {', '.join(known)}"
                )
        for key, (_, default, _, _) in keys.items():
            out.setdefault(key, copy.deepcopy(default))
        scene[table] = out
    spec = scene["specimen"]
    if spec["film_m"] >= spec["height_m"]:
        raise SceneError(
            f"specimen.film_m: must be below specimen.height_m = {spec['height_m']} m, got {spec['film_m']} m"
        )
    return scene


def _loads(text: str, source: str) -> dict[str, Any]:
    try:
        return dict(tomllib.loads(text))
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{source}: not valid TOML: {exc}") from exc


def parse(text: str, source: str = "scene") -> dict[str, dict[str, Any]]:
    """Parses and validates TOML scene text."""
    return validate(_loads(text, source))


def read_toml(path: str) -> dict[str, Any]:
    """A TOML file's table, not validated (a scene file's, or a study plan's)."""
    with open(path, "rb") as f:
        data = f.read()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(f"{path}: not UTF-8 text") from exc
    return _loads(text, str(path))


def load(path: str) -> dict[str, dict[str, Any]]:
    """Reads and validates a scene file; a relative ``curing.threshold_of_study`` is taken from
    the scene file's folder."""
    scene = validate(read_toml(path))
    study = scene["curing"]["threshold_of_study"]
    if study and not os.path.isabs(study):
        scene["curing"]["threshold_of_study"] = os.path.join(os.path.dirname(path), study)
    return scene


def default(quick: bool = False) -> dict[str, dict[str, Any]]:
    """The embedded default scene (the paper's Fig. 4 case), or its small ``--quick`` version."""
    scene = parse(DEFAULT_SCENE_TOML, "default scene")
    return make_quick(scene) if quick else scene


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        text = repr(value)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return str(value)


def to_toml(scene: dict[str, dict[str, Any]]) -> str:
    """A validated scene table as scene-file text, every key written, its unit as a comment
    (``parse(to_toml(s)) == s``); ``to_toml(default())`` is the Fig. 4 scene to edit."""
    lines: list[str] = []
    for table, keys in SCHEMA.items():
        lines.append(f"[{table}]")
        for key, value in scene[table].items():
            unit = keys[key][2] if key in keys else "SI"
            note = f"  # {unit}" if unit else ""
            lines.append(f"{key} = {_toml_value(value)}{note}")
        lines.append("")
    return "\n".join(lines)


def make_quick(scene: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """``scene`` with :data:`QUICK_OVERRIDES` (``--quick``: the small specimen), in place."""
    for table, values in QUICK_OVERRIDES.items():
        scene[table].update(values)
    return scene
