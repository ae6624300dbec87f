"""Scene files (TOML): every parameter of a drying run, with its unit in the key name.

A scene file has the tables ``[specimen]``, ``[material]`` and one table per option group of
:mod:`drysusp.options` (``[drying]``, ``[evaporation]``, ``[curing]``, ``[front]``,
``[relaxation]``, ``[solver]`` (its ``scheme``), ``[explicit]``, ``[implicit]``, ``[effects]``,
``[output]``). A key is its field's name, with the field's unit as a suffix where it has one
(``[drying] rate_Pa_per_s`` is ``drysusp.Drying(rate=...)``). Unknown tables or keys, wrong types
and out-of-range values are rejected with a message that names the key. Missing keys take the
defaults (the paper's Fig. 4 case). ``[material]`` takes ``preset`` plus any
:class:`drysusp.Material` parameter by name, in SI units; the material is built to check them.
Keys of the scene files before the groups (``[solver] beta``, ``[drying] front_update``) are
read with a DeprecationWarning that names the new key (docs/options.md).
"""

from __future__ import annotations

import copy
import os
import sys
import warnings
from typing import Any

from . import _core
from .materials import Material
from .options import (
    AUTO_OR_FLOAT,
    BY_TABLE,
    MOVED_KEYS,
    SOLVERS,
    OptionError,
    Spec,
    check_value,
    file_value,
    spec_of,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser as the tomli package (a dependency there)
    import tomli as tomllib

__all__ = [
    "AUTO_OR_FLOAT",
    "SCHEMA",
    "SceneError",
    "load",
    "parse",
    "to_toml",
    "upgrade",
    "validate",
]

#: The scene file's own tables (the specimen, the material's preset, the solver's scheme, the
#: curing switch), declared as the option groups are.
_OWN: dict[str, dict[str, tuple[Spec, Any]]] = {
    "specimen": {
        "width_m": (Spec(float, "m", check="positive"), 2e-3),
        "height_m": (Spec(float, "m", check="positive"), 0.2e-3),
        "psd": (Spec(str, choices=("2-64", "2-32", "4-32")), "4-32"),
        "content": (Spec(float, "area fraction", check="fraction"), 0.5),
        "film_m": (Spec(float, "m", check="non_negative"), 50e-6),
        "seed": (Spec(int, check="non_negative"), 1),
        "min_gap_m": (Spec(float, "m", check="non_negative"), 0.0),
    },
    "material": {"preset": (Spec(str, choices=("fly_ash", "cement_paste")), "fly_ash")},
    "solver": {"scheme": (Spec(str, choices=tuple(SOLVERS)), "explicit")},
    "curing": {"enabled": (Spec(bool), False)},
}

#: The tables of a scene file in order: the specimen and the material, then the option groups.
TABLES = ("specimen", "material", *_core.OPTION_GROUPS)


def _specs(table: str) -> dict[str, tuple[Spec, Any]]:
    """``{key: (spec, default)}`` of a table (a group's keys carry their unit suffixes)."""
    specs = dict(_OWN.get(table, {}))
    if table in BY_TABLE:
        for f in BY_TABLE[table].fields():
            spec = spec_of(f)
            default = BY_TABLE[table]().to_table()[f.name + spec.suffix]
            specs[f.name + spec.suffix] = (spec, default)
    return specs


#: Each key: (kind, default, unit, check); check is a range rule or the tuple of allowed strings.
#: Generated from the declaration (drysusp.options) and the scene file's own tables.
SCHEMA: dict[str, dict[str, tuple[Any, Any, str, Any]]] = {
    table: {
        key: (
            list if spec.kind is tuple else spec.kind,
            default,
            spec.unit,
            spec.choices or spec.check,
        )
        for key, (spec, default) in _specs(table).items()
    }
    for table in TABLES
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


def _material_spec(key: str) -> Spec | None:
    if key in MATERIAL_FLOAT_KEYS:
        return Spec(float, "SI")
    if key in MATERIAL_STRING_KEYS:
        return Spec(str, choices=MATERIAL_STRING_KEYS[key])
    return None


def _moved(raw: dict[str, Any]) -> dict[str, Any]:
    """``raw`` with the keys of the scene files before the groups under their new tables, each
    with a DeprecationWarning naming the new key."""
    raw = {t: dict(v) if isinstance(v, dict) else v for t, v in raw.items()}
    moved = []
    for old, (table, key) in MOVED_KEYS.items():
        old_table, _, old_key = old.partition(".")
        if isinstance(raw.get(old_table), dict) and old_key in raw[old_table]:
            value = raw[old_table].pop(old_key)
            given = raw.setdefault(table, {})
            if isinstance(given, dict) and key in given:
                raise SceneError(f"{table}.{key}: given twice (also as the old {old})")
            if isinstance(given, dict):
                given[key] = value
            moved.append(f"{old} -> [{table}] {key}")
    if moved:
        warnings.warn(
            f"scene file: keys of the form before the option groups are deprecated; write "
            f"{'; '.join(moved)} (docs/options.md)",
            DeprecationWarning,
            stacklevel=4,
        )
    return raw


def _check_table(table: str, given: dict[str, Any]) -> dict[str, Any]:
    specs = _specs(table)
    out: dict[str, Any] = {}
    for key, value in given.items():
        where = f"{table}.{key}"
        spec = (
            specs[key][0]
            if key in specs
            else (_material_spec(key) if table == "material" else None)
        )
        if spec is None:
            known = sorted(specs) + (
                sorted(MATERIAL_FLOAT_KEYS) + sorted(MATERIAL_STRING_KEYS)
                if table == "material"
                else []
            )
            raise SceneError(f"{where}: unknown key; known keys of [{table}]: {', '.join(known)}")
        try:
            value = check_value(where, value, spec)
        except OptionError as exc:
            raise SceneError(str(exc)) from None
        out[key] = file_value(spec, value)
    for key, (_, default) in specs.items():
        out.setdefault(key, copy.deepcopy(default))
    return out


def validate(raw: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Checks a scene table against the schema and fills in defaults; the material is built
    from its preset and overrides, so that a value the material refuses is refused here."""
    if not isinstance(raw, dict):
        raise SceneError(f"scene: expected a table, got {type(raw).__name__}")
    unknown = set(raw) - set(SCHEMA)
    if unknown:
        raise SceneError(f"scene: unknown table(s) {sorted(unknown)}; known: {sorted(SCHEMA)}")
    raw = _moved(raw)
    scene: dict[str, dict[str, Any]] = {}
    for table in TABLES:
        given = raw.get(table, {})
        if not isinstance(given, dict):
            raise SceneError(f"{table}: expected a table, got {type(given).__name__}")
        scene[table] = _check_table(table, given)
    spec = scene["specimen"]
    if spec["film_m"] >= spec["height_m"]:
        raise SceneError(
            f"specimen.film_m: must be below specimen.height_m = {spec['height_m']} m, got {spec['film_m']} m"
        )
    material = dict(scene["material"])
    try:
        Material.preset(material.pop("preset"), **material)
    except ValueError as exc:
        raise SceneError(f"material.{exc}") from None
    return scene


def upgrade(config: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """A scene table that the package stored (an ensemble's plan, a member's marker, a run's
    metadata), of this form or of the form before the option groups, in this form: validated,
    its moved keys in their new tables, without a warning (the file is the package's own)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return validate(copy.deepcopy(config))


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
