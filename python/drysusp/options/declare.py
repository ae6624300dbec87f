"""How an option is declared and checked: :class:`Spec` (kind, unit, file-key suffix, check,
choices, help, earlier names), :func:`option` (a group's field with the core's default),
:func:`check_value` (the one validator every road uses) and :class:`Group` (the base of the
option groups: validation on construction, the scene-file and core forms)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, ClassVar

from .. import _core

#: The core's defaults of the scene options, ``{group: {field: default}}``.
CORE_DEFAULTS: dict[str, dict[str, Any]] = _core.scene_defaults()

#: The kind of a field that takes "auto" or a number.
AUTO_OR_FLOAT = "auto or a number"

#: The unit suffixes a scene-file key may carry (the field name is the key without it).
UNIT_SUFFIXES = ("_Pa_per_s", "_kg_per_m2_s", "_per_s", "_Pa", "_m", "_s")


class OptionError(ValueError):
    """An option's value is invalid; the message names the option as ``group.field`` (or the
    scene-file key ``group.field_unit``)."""


@dataclasses.dataclass(frozen=True)
class Spec:
    """How one field is checked and shown: ``kind`` (float, int, bool, str, tuple of floats,
    or :data:`AUTO_OR_FLOAT`), ``unit``, ``suffix`` (its scene-file key is name + suffix),
    ``check`` ("positive", "non_negative", "beta", "count" or None), ``choices``, ``optional``
    (None is a value: "off", "all cores", "auto"; a scene file writes it as 0), ``help`` and
    ``old`` (its flat keyword of ``Scene.drying`` before the groups) and ``old_key`` (its
    scene-file ``table.key`` before the groups, where it moved)."""

    kind: Any
    unit: str = ""
    suffix: str = ""
    check: str | None = None
    choices: tuple[str, ...] = ()
    optional: bool = False
    help: str = ""
    old: str | None = None
    old_key: str | None = None


def option(
    group: str, name: str, kind: Any, default: Any = dataclasses.MISSING, **spec: Any
) -> Any:
    """A field of ``group`` with the core's default (or ``default`` where the core has none)."""
    if default is dataclasses.MISSING:
        default = CORE_DEFAULTS[group][name]
    if isinstance(default, list):
        default = tuple(default)
    return dataclasses.field(default=default, metadata={"spec": Spec(kind, **spec)})


def spec_of(f: dataclasses.Field) -> Spec:
    return f.metadata["spec"]


def _number(where: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        what = f"a number ({unit})" if unit else "a number"
        raise OptionError(f"{where}: expected {what}, got {type(value).__name__} {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise OptionError(f"{where}: must be finite, got {value}")
    return value


def check_value(where: str, value: Any, spec: Spec) -> Any:
    """``value`` in ``spec``'s kind, checked; an invalid value raises :class:`OptionError`
    naming ``where``. None (or 0 in a file) of an optional field is None."""
    kind, unit = spec.kind, spec.unit
    if spec.optional and (value is None or (value == 0 and not isinstance(value, bool))):
        return None
    if kind is AUTO_OR_FLOAT:
        if value == "auto":
            return value
        kind = float
    if kind is float:
        value = _number(where, value, unit)
    elif kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise OptionError(f"{where}: expected an integer, got {type(value).__name__} {value!r}")
    elif kind is bool:
        if not isinstance(value, bool):
            raise OptionError(f"{where}: expected true or false, got {value!r}")
    elif kind is str:
        if not isinstance(value, str):
            raise OptionError(f"{where}: expected a string, got {type(value).__name__} {value!r}")
    elif kind is tuple:
        if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
            raise OptionError(f"{where}: expected a list of numbers ({unit}), got {value!r}")
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise OptionError(f"{where}: expected a list of numbers ({unit}), got {list(value)!r}")
        value = tuple(sorted(_number(where, v, unit) for v in value))
        if any(v < 0 for v in value):
            raise OptionError(f"{where}: every value must be >= 0 {unit}, got {list(value)}")
        return value
    _check_range(where, value, spec)
    return value


def file_value(spec: Spec, value: Any) -> Any:
    """A checked value as a scene file writes it: None of an optional field as 0, tuples as
    lists."""
    if value is None and spec.optional:
        return 0 if spec.kind is int else 0.0
    return list(value) if isinstance(value, tuple) else value


def _check_range(where: str, value: Any, spec: Spec) -> None:
    check, unit = spec.check, spec.unit
    if check == "positive" and not value > 0:
        raise OptionError(f"{where}: must be > 0 {unit}, got {value}")
    if check == "non_negative" and not value >= 0:
        raise OptionError(f"{where}: must be >= 0 {unit}, got {value}")
    if check == "fraction" and not 0 < value < 1:
        raise OptionError(f"{where}: must lie in (0, 1), got {value}")
    if check == "beta" and not 0 < value <= 1:
        raise OptionError(f"{where}: must lie in (0, 1], got {value}")
    if check == "count" and not value >= 1:
        raise OptionError(f"{where}: must be an integer >= 1, got {value}")
    if spec.choices and value not in spec.choices:
        raise OptionError(
            f"{where}: must be one of {', '.join(map(repr, spec.choices))}, got {value!r}"
        )


class Group:
    """Base of the option groups: validation on construction, the file and core forms."""

    TABLE: ClassVar[str]

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = check_value(f"{self.TABLE}.{f.name}", getattr(self, f.name), spec_of(f))
            object.__setattr__(self, f.name, value)

    @classmethod
    def fields(cls) -> tuple[dataclasses.Field, ...]:
        return dataclasses.fields(cls)  # type: ignore[arg-type]

    @classmethod
    def file_key(cls, name: str) -> str:
        """The scene-file key of field ``name`` (the name and its unit suffix)."""
        return name + spec_of(next(f for f in cls.fields() if f.name == name)).suffix

    @classmethod
    def from_table(cls, table: Mapping[str, Any]) -> Group:
        """The group of a scene file's table (keys with their unit suffixes); an unknown key or
        an invalid value raises :class:`OptionError` naming ``table.key``."""
        keys = {f.name + spec_of(f).suffix: f for f in cls.fields()}
        values = {}
        for key, value in table.items():
            if key not in keys:
                raise OptionError(
                    f"{cls.TABLE}.{key}: unknown key; known keys of [{cls.TABLE}]: "
                    f"{', '.join(sorted(keys))}"
                )
            f = keys[key]
            values[f.name] = check_value(f"{cls.TABLE}.{key}", value, spec_of(f))
        return cls(**values)

    @classmethod
    def from_value(cls, value: Any) -> Group:
        """``value`` itself, a group from a dict of fields (``{"update": "every_step"}``), or
        the defaults (None)."""
        if isinstance(value, cls):
            return value
        if value is None:
            return cls()
        if isinstance(value, Mapping):
            names = {f.name for f in cls.fields()}
            unknown = sorted(set(value) - names)
            if unknown:
                raise OptionError(
                    f"{cls.TABLE}.{unknown[0]}: unknown field; the fields of "
                    f"{cls.__name__} are {', '.join(sorted(names))}"
                )
            return cls(**value)
        raise OptionError(
            f"{cls.TABLE}: expected a drysusp.{cls.__name__} or a dict of its fields, "
            f"got {type(value).__name__}"
        )

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain values (lists for tuples): the core's group, and JSON."""
        return {
            f.name: list(v) if isinstance(v := getattr(self, f.name), tuple) else v
            for f in self.fields()
        }

    def to_table(self) -> dict[str, Any]:
        """The scene-file table (keys with their unit suffixes; None of an optional field as 0)."""
        table = {}
        for f in self.fields():
            spec = spec_of(f)
            table[f.name + spec.suffix] = file_value(spec, getattr(self, f.name))
        return table

    def replace(self, **changes: Any) -> Group:
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]
