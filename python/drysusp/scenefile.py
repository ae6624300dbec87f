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
import sys
from typing import Any

from . import _core

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser as the tomli package (a dependency there)
    import tomli as tomllib

# Each key: (type, default, unit, check). check is "positive", "non_negative", "fraction",
# "beta", "count", or a tuple of allowed strings.
# The defaults of the scene's options are the Rust core's (``_core.scene_defaults``).
_D = _core.scene_defaults()

#: The kind of a key that takes "auto" or a number.
AUTO_OR_FLOAT = "auto or a number"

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
    "solver": {
        "beta": (float, _D["beta"], "", "beta"),
        "damping_per_s": (float, _D["damping"], "1/s", "non_negative"),
        "threads": (int, 0, "0 = all cores", "non_negative"),
        "gravity": (bool, _D["gravity"], "", None),
        "scheme": (str, _D["solver"], "", ("explicit", "implicit")),
    },
    "relaxation": {
        "max_steps": (int, _D["relax_max_steps"], "steps", "count"),
        "damping_per_s": (float, _D["relax_damping"], "1/s", "non_negative"),
        "beta": (float, _D["relax_beta"], "", "beta"),
        "displacement_tolerance_m": (
            float,
            _D["relax_displacement_tolerance"],
            "m per step",
            "positive",
        ),
        "force_tolerance": (
            float,
            _D["relax_force_tolerance"],
            "fraction of the largest pair force",
            "positive",
        ),
        "method": (str, _D["relax_method"], "", ("damped", "fire", "damped_then_fire")),
    },
    # The implicit scheme (solver.scheme = "implicit"; docs/implicit.md).
    "implicit": {
        "increment_Pa": (float, _D["implicit_increment"], "Pa", "positive"),
        "adaptive": (bool, _D["implicit_adaptive"], "", None),
        "max_increment_Pa": (float, _D["implicit_max_increment"], "Pa", "positive"),
        "min_increment_Pa": (float, _D["implicit_min_increment"], "Pa", "positive"),
        "displacement_tolerance": (
            float,
            _D["implicit_displacement_tolerance"],
            "last / first iteration's largest displacement",
            "positive",
        ),
        "force_tolerance": (
            float,
            _D["implicit_force_tolerance"],
            "largest unbalanced / largest member force",
            "positive",
        ),
        "max_iterations": (int, _D["implicit_max_iterations"], "iterations per attempt", "count"),
        "stiffness": (str, _D["implicit_stiffness"], "", ("secant", "tangent")),
        "line_search": (bool, _D["implicit_line_search"], "", None),
        "linear_solver": (str, _D["implicit_linear_solver"], "", ("cg", "cholesky")),
        "force_reference": (str, _D["implicit_force_reference"], "", ("initial", "current")),
        "displacement_floor_m": (
            float,
            _D["implicit_displacement_floor"],
            "m per iteration",
            "non_negative",
        ),
        "fallback": (str, _D["implicit_fallback"], "", ("fire", "none")),
        "fallback_steps": (int, _D["implicit_fallback_steps"], "FIRE steps per attempt", "count"),
    },
    "drying": {
        "rate_Pa_per_s": (float, _D["rate"], "Pa/s", "positive"),
        "p_max_Pa": (float, _D["p_max"], "Pa", "positive"),
        "record_at_Pa": (
            list,
            _D["record_at"],
            "Pa",
            None,
        ),
        "front_update": (
            str,
            _D["front_update"],
            "",
            ("every_step", "every_k_steps", "displacement"),
        ),
        "front_every_k_steps": (int, _D["front_every_k_steps"], "steps", "count"),
        "front_displacement_m": (float, _D["front_displacement"], "m", "positive"),
        "capillary_forces": (
            str,
            _D["capillary_forces"],
            "",
            ("balanced", "full", "pressure_only"),
        ),
        "curve_every_Pa": (float, _D["curve_every"], "Pa", "positive"),
        "control": (str, _D["control"], "", ("pressure", "evaporation")),
        "evaporation_rate_kg_per_m2_s": (float, _D["evaporation_rate"], "kg/m^2/s", "positive"),
        # "auto": the scale that makes evaporation control cost what the ramp costs.
        "time_acceleration": (
            AUTO_OR_FLOAT,
            _D["time_acceleration"],
            "real s per pseudo s",
            "positive",
        ),
        "time_max_s": (float, 0.0, "s (0 = none)", "non_negative"),
    },
    # Restart files and movie frames (docs/restart.md); they change no result.
    "output": {
        "checkpoint_every_s": (float, 10.0, "wall s (0 = off)", "non_negative"),
        "checkpoint_every_steps": (int, 0, "steps (0 = off)", "non_negative"),
        "movie_every_Pa": (float, 0.0, "Pa (0 = no movie)", "non_negative"),
    },
    "curing": {
        "enabled": (bool, False, "", None),
        "threshold_Pa": (float, 40e3, "Pa", "positive"),
        "rewet_to_Pa": (float, 20e3, "Pa", "positive"),
        "rewet_rate_kg_per_m2_s": (float, _D["curing_rewet_rate"], "kg/m^2/s", "positive"),
        # Fractions of the front's next entry pressure; threshold_of_entry > 0 replaces the Pa keys.
        "threshold_of_entry": (float, 0.0, "(fraction of the entry pressure)", "non_negative"),
        "rewet_to_of_entry": (float, 0.4, "(fraction of the entry pressure)", "positive"),
    },
}

MATERIAL_FLOAT_KEYS = (
    "hamaker",
    "zeta",
    "electrolyte_concentration",
    "valence",
    "permittivity",
    "temperature",
    "density_solid",
    "density_water",
    "surface_tension",
    "gravity",
    "f_p",
    "equilibrium_distance",
    "transition_distance",
    "cutoff",
    "cutoff_taper",
    "friction",
    "tangential_stiffness_ratio",
)
MATERIAL_STRING_KEYS = {"mapping": ("scale", "shift")}

DEFAULT_SCENE_TOML = """\
# The paper's Fig. 4 case: 2 mm x 0.2 mm, 4-32 um, 50 % particle area, 50 um bleeding film,
# fly-ash material, pressure ramp 1e5 kPa/s.
[specimen]
width_m = 2.0e-3
height_m = 0.2e-3
psd = "4-32"
content = 0.5
film_m = 50.0e-6
seed = 1

[material]
preset = "fly_ash"

[solver]
beta = 0.1
damping_per_s = 1.0e5
threads = 0
gravity = true

[relaxation]
max_steps = 200000
damping_per_s = 2.0e6
beta = 0.2
displacement_tolerance_m = 1.0e-9
force_tolerance = 1.0e-3

[drying]
rate_Pa_per_s = 1.0e8
p_max_Pa = 100.0e3
record_at_Pa = [0.0, 4.0e3, 10.0e3, 15.0e3, 20.0e3, 25.0e3, 30.0e3, 35.0e3, 40.0e3, 45.0e3, 50.0e3, 54.0e3, 55.0e3, 56.0e3]
front_update = "every_k_steps"
front_every_k_steps = 10
capillary_forces = "balanced"
curve_every_Pa = 250.0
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


def parse(text: str, source: str = "scene") -> dict[str, dict[str, Any]]:
    """Parses and validates TOML scene text."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{source}: not valid TOML: {exc}") from exc
    return validate(raw)


def load(path: str) -> dict[str, dict[str, Any]]:
    """Reads and validates a scene file."""
    with open(path, "rb") as f:
        data = f.read()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(f"{path}: not UTF-8 text") from exc
    return parse(text, source=str(path))


def default(quick: bool = False) -> dict[str, dict[str, Any]]:
    """The embedded default scene (the paper's Fig. 4 case), or its small ``--quick`` version."""
    scene = parse(DEFAULT_SCENE_TOML, "default scene")
    if quick:
        for table, values in QUICK_OVERRIDES.items():
            scene[table].update(values)
    return scene
