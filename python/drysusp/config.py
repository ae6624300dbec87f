"""The scene's options in one table.

Each row names one option three ways: its keyword in :meth:`drysusp.Scene.drying` (also its key
in the core's options, ``_core.scene_defaults()`` and ``_core.DryingRun(options=...)``), and its
table and key in a scene file (with the unit in the key). The row also gives its kind, its unit
and its check. The scene-file schema (:data:`drysusp.scenefile.SCHEMA`), the mapping from a scene
file to a scene (:func:`options_from_file`) and the option choices are generated from it. The
defaults are the core's; only the output options, which change no number, have theirs here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from . import _core

#: The core's defaults of the scene options, keyed by option name.
CORE_DEFAULTS: dict[str, Any] = _core.scene_defaults()

#: The kind of a key that takes "auto" or a number.
AUTO_OR_FLOAT = "auto or a number"

#: The strings each choice option takes (the core's names of its option enums).
CHOICES: dict[str, tuple[str, ...]] = {
    "solver": ("explicit", "implicit"),
    "relax_method": ("damped", "fire", "damped_then_fire"),
    "relax_force_reference": ("initial", "current"),
    "time_step_rule": ("eq8", "per_particle"),
    "front_update": ("every_step", "every_k_steps", "displacement"),
    "capillary_forces": ("balanced", "full", "pressure_only"),
    "control": ("pressure", "evaporation"),
    "implicit_stiffness": ("secant", "tangent"),
    "implicit_linear_solver": ("cg", "cholesky"),
    "implicit_force_reference": ("initial", "current"),
    "implicit_fallback": ("fire", "none"),
}

#: Defaults of the options the core does not hold: they decide no number, only files.
OUTPUT_DEFAULTS: dict[str, Any] = {
    # wall seconds between two restart files
    "checkpoint_every_s": 10.0,
    "checkpoint_every_steps": None,
}


@dataclass(frozen=True)
class Option:
    """One scene option: ``name`` in ``Scene.drying`` and the core, ``table``/``key`` in a scene
    file (``None``: not in scene files), its ``kind``, ``unit`` and ``check`` (``"positive"``,
    ``"non_negative"``, ``"beta"``, ``"count"`` or None; a choice option's strings are in
    :data:`CHOICES`). ``zero_is_none``: the scene file writes None ("off", "all cores") as 0."""

    name: str
    table: str | None
    key: str | None
    kind: Any
    unit: str
    check: Any = None
    zero_is_none: bool = False

    @property
    def default(self) -> Any:
        """The option's default in ``Scene.drying`` (the core's, or an output default)."""
        return (
            CORE_DEFAULTS[self.name] if self.name in CORE_DEFAULTS else OUTPUT_DEFAULTS[self.name]
        )

    @property
    def file_default(self) -> Any:
        """The default a scene file shows (0 for a None of a ``zero_is_none`` key)."""
        default = self.default
        if self.zero_is_none and default is None:
            return 0 if self.kind is int else 0.0
        return list(default) if isinstance(default, tuple) else default

    @property
    def file_check(self) -> Any:
        return CHOICES.get(self.name, self.check)


OPTIONS: tuple[Option, ...] = (
    Option("beta", "solver", "beta", float, "", "beta"),
    Option("damping", "solver", "damping_per_s", float, "1/s", "non_negative"),
    Option("threads", "solver", "threads", int, "0 = all cores", "non_negative", True),
    Option("gravity", "solver", "gravity", bool, ""),
    Option("solver", "solver", "scheme", str, ""),
    Option("skin", None, None, float, "m", "positive"),
    Option("time_step_rule", None, None, str, ""),
    Option("relax_max_steps", "relaxation", "max_steps", int, "steps", "count"),
    Option("relax_damping", "relaxation", "damping_per_s", float, "1/s", "non_negative"),
    Option("relax_beta", "relaxation", "beta", float, "", "beta"),
    Option(
        "relax_displacement_tolerance",
        "relaxation",
        "displacement_tolerance_m",
        float,
        "m per step",
        "positive",
    ),
    Option(
        "relax_force_tolerance",
        "relaxation",
        "force_tolerance",
        float,
        "fraction of the largest pair force",
        "positive",
    ),
    Option("relax_force_reference", None, None, str, ""),
    Option("relax_method", "relaxation", "method", str, ""),
    Option("implicit_increment", "implicit", "increment_Pa", float, "Pa", "positive"),
    Option("implicit_adaptive", "implicit", "adaptive", bool, ""),
    Option("implicit_max_increment", "implicit", "max_increment_Pa", float, "Pa", "positive"),
    Option("implicit_min_increment", "implicit", "min_increment_Pa", float, "Pa", "positive"),
    Option(
        "implicit_displacement_tolerance",
        "implicit",
        "displacement_tolerance",
        float,
        "last / first iteration's largest displacement",
        "positive",
    ),
    Option(
        "implicit_force_tolerance",
        "implicit",
        "force_tolerance",
        float,
        "largest unbalanced / largest member force",
        "positive",
    ),
    Option(
        "implicit_max_iterations",
        "implicit",
        "max_iterations",
        int,
        "iterations per attempt",
        "count",
    ),
    Option("implicit_stiffness", "implicit", "stiffness", str, ""),
    Option("implicit_line_search", "implicit", "line_search", bool, ""),
    Option("implicit_linear_solver", "implicit", "linear_solver", str, ""),
    Option("implicit_force_reference", "implicit", "force_reference", str, ""),
    Option(
        "implicit_displacement_floor",
        "implicit",
        "displacement_floor_m",
        float,
        "m per iteration",
        "non_negative",
    ),
    Option("implicit_fallback", "implicit", "fallback", str, ""),
    Option(
        "implicit_fallback_steps",
        "implicit",
        "fallback_steps",
        int,
        "FIRE steps per attempt",
        "count",
    ),
    Option("rate", "drying", "rate_Pa_per_s", float, "Pa/s", "positive"),
    Option("p_max", "drying", "p_max_Pa", float, "Pa", "positive"),
    Option("record_at", "drying", "record_at_Pa", list, "Pa"),
    Option("front_update", "drying", "front_update", str, ""),
    Option("front_every_k_steps", "drying", "front_every_k_steps", int, "steps", "count"),
    Option("front_displacement", "drying", "front_displacement_m", float, "m", "positive"),
    Option("capillary_forces", "drying", "capillary_forces", str, ""),
    Option("curve_every", "drying", "curve_every_Pa", float, "Pa", "positive"),
    Option("control", "drying", "control", str, ""),
    Option(
        "evaporation_rate",
        "drying",
        "evaporation_rate_kg_per_m2_s",
        float,
        "kg/m^2/s",
        "positive",
    ),
    # "auto": the scale that makes evaporation control cost what the ramp costs.
    Option(
        "time_acceleration",
        "drying",
        "time_acceleration",
        AUTO_OR_FLOAT,
        "real s per pseudo s",
        "positive",
    ),
    Option("time_max", "drying", "time_max_s", float, "s (0 = none)", "non_negative", True),
    Option(
        "checkpoint_every_s",
        "output",
        "checkpoint_every_s",
        float,
        "wall s (0 = off)",
        "non_negative",
        True,
    ),
    Option(
        "checkpoint_every_steps",
        "output",
        "checkpoint_every_steps",
        int,
        "steps (0 = off)",
        "non_negative",
        True,
    ),
    Option(
        "movie_every_pa",
        "output",
        "movie_every_Pa",
        float,
        "Pa (0 = no movie)",
        "non_negative",
        True,
    ),
)

#: The options by name.
BY_NAME: dict[str, Option] = {o.name: o for o in OPTIONS}


def file_schema() -> dict[str, dict[str, tuple[Any, Any, str, Any]]]:
    """The scene-file tables of the options: ``{table: {key: (kind, default, unit, check)}}``."""
    schema: dict[str, dict[str, tuple[Any, Any, str, Any]]] = {}
    for o in OPTIONS:
        if o.table is not None and o.key is not None:
            schema.setdefault(o.table, {})[o.key] = (o.kind, o.file_default, o.unit, o.file_check)
    return schema


def options_from_file(config: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The ``Scene.drying`` keywords of a validated scene table's option keys (curing aside)."""
    options: dict[str, Any] = {}
    for o in OPTIONS:
        if o.table is None or o.key is None:
            continue
        value = config[o.table][o.key]
        options[o.name] = None if o.zero_is_none and value == 0 else value
    return options


def coerce(option: Option, value: Any) -> Any:
    """``value`` of ``option`` in its kind, its choices checked; None stays None ("off", "all
    cores", "the default"). A wrong type or choice raises ValueError naming the option; the
    ranges are the core's to check."""
    if value is None:
        return None
    name, kind = option.name, option.kind
    if kind is AUTO_OR_FLOAT:
        if value == "auto":
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'{name}: expected "auto" or a number ({option.unit}), got {value!r}')
        return float(value)
    if kind is list:
        return [float(v) for v in sorted(value)]
    if kind in (float, int) and (isinstance(value, bool) or not isinstance(value, (int, float))):
        raise ValueError(f"{name}: expected a number ({option.unit}), got {value!r}")
    if name in CHOICES and value not in CHOICES[name]:
        raise ValueError(
            f"{name}: must be one of {', '.join(map(repr, CHOICES[name]))}, got {value!r}"
        )
    return kind(value)
