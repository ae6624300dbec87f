"""Every option of a scene (:class:`SceneOptions`), built from groups, dicts of fields, a scene
file's tables, or the flat keywords of earlier versions (which warn); options stored flat by
earlier versions, upgraded to the groups."""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from typing import Any

from .declare import Group, OptionError
from .groups import (
    BY_TABLE,
    OLD_KEYWORDS,
    SOLVERS,
    Curing,
    Drying,
    Effects,
    Evaporation,
    Explicit,
    Front,
    Implicit,
    Output,
    Relaxation,
)


def solver_of(value: Any) -> Explicit | Implicit:
    """The solver group of ``Scene.drying(solver=...)``: an :class:`Explicit` or
    :class:`Implicit`, or its scheme's name (with defaults)."""
    if isinstance(value, (Explicit, Implicit)):
        return value
    if value is None:
        return Explicit()
    if isinstance(value, str) and value in SOLVERS:
        return SOLVERS[value]()  # type: ignore[return-value]
    raise OptionError(
        f"solver.scheme: expected drysusp.Explicit(...), drysusp.Implicit(...) or one of "
        f"{', '.join(map(repr, SOLVERS))}, got {value!r}"
    )


def curing_of(value: Any) -> Curing | None:
    """The curing of ``Scene.drying(curing=...)``: None (no curing), a :class:`Curing`, a dict
    of its fields, or (deprecated, warns) the earlier dict with ``relative_to_entry``."""
    if value is None or isinstance(value, Curing):
        return value
    if isinstance(value, Mapping) and "relative_to_entry" in value:
        old = dict(value)
        relative = old.pop("relative_to_entry")
        if not isinstance(relative, bool):
            raise OptionError(f"curing.relative_to_entry: must be True or False, got {relative!r}")
        if relative:
            old["threshold_of_entry"] = old.pop("threshold", None)
            old["rewet_to_of_entry"] = old.pop("rewet_to", None)
        warnings.warn(
            "curing: the 'relative_to_entry' key is deprecated; use "
            "drysusp.Curing(threshold_of_entry=..., rewet_to_of_entry=...) for fractions of the "
            "entry pressure, or drysusp.Curing(threshold=..., rewet_to=...) in Pa",
            DeprecationWarning,
            stacklevel=4,
        )
        value = old
    return Curing.from_value(value)  # type: ignore[return-value]


def _factory(group: type[Group]) -> Any:
    return dataclasses.field(default_factory=group)


@dataclasses.dataclass(frozen=True)
class SceneOptions:
    """Every option of a drying scene, one group per scene-file table; ``solver`` is the
    :class:`Explicit` or :class:`Implicit` group that solves the drying, ``curing`` None for no
    curing."""

    drying: Drying = _factory(Drying)
    evaporation: Evaporation = _factory(Evaporation)
    curing: Curing | None = None
    front: Front = _factory(Front)
    relaxation: Relaxation = _factory(Relaxation)
    solver: Explicit | Implicit = _factory(Explicit)
    effects: Effects = _factory(Effects)
    output: Output = _factory(Output)

    @classmethod
    def of(
        cls, flat: Mapping[str, Any] | None = None, caller: str = "Scene.drying", **given: Any
    ) -> SceneOptions:
        """The options of groups given as groups, dicts of fields or None (the defaults), and
        of the flat keywords of earlier versions (deprecated: warns, shows the new form)."""
        unknown = sorted(set(given) - {f.name for f in dataclasses.fields(cls)})
        if unknown:
            raise TypeError(f"{caller}: unexpected keyword {unknown[0]!r}")
        groups: dict[str, Any] = {f.name: given.get(f.name) for f in dataclasses.fields(cls)}
        groups["solver"] = solver_of(groups["solver"])
        groups["curing"] = curing_of(groups["curing"])
        for name in ("drying", "evaporation", "front", "relaxation", "effects", "output"):
            groups[name] = BY_TABLE[name].from_value(groups[name])
        old = legacy_groups(flat or {}, caller)
        if "solver" in old and given.get("solver") is None:
            groups["solver"] = solver_of(old["solver"]["scheme"])
        for table, fields in old.items():
            if table == "solver":
                continue
            if table in SOLVERS:
                if groups["solver"].TABLE != table:  # the other scheme's options: as before, unused
                    continue
                groups["solver"] = groups["solver"].replace(**fields)
            else:
                groups[table] = groups[table].replace(**fields)
        return cls(**groups)

    @property
    def scheme(self) -> str:
        return self.solver.SCHEME  # type: ignore[union-attr]

    def core(self) -> dict[str, Any]:
        """The core's options: every group's fields under its table, the solver's scheme under
        ``solver``, the core's curing (or None)."""
        explicit = self.solver if isinstance(self.solver, Explicit) else Explicit()
        implicit = self.solver if isinstance(self.solver, Implicit) else Implicit()
        out: dict[str, Any] = {
            "drying": self.drying.to_dict(),
            "evaporation": self.evaporation.to_dict(),
            "curing": self.curing.core() if self.curing is not None else None,
            "front": self.front.to_dict(),
            "relaxation": self.relaxation.to_dict(),
            "solver": {"scheme": self.scheme},
            "explicit": explicit.to_dict(),
            "implicit": implicit.to_dict(),
            "effects": self.effects.to_dict(),
            "output": self.output.to_dict(),
        }
        return out

    @classmethod
    def from_tables(cls, config: Mapping[str, Any]) -> SceneOptions:
        """The options of a validated scene table (:func:`drysusp.scenefile.validate`)."""
        groups: dict[str, Any] = {
            name: BY_TABLE[name].from_table(config[name])
            for name in ("drying", "evaporation", "front", "relaxation", "effects", "output")
        }
        scheme = config["solver"]["scheme"]
        groups["solver"] = SOLVERS[scheme].from_table(config[scheme])
        curing = {k: v for k, v in config["curing"].items() if k != "enabled"}
        groups["curing"] = Curing.from_table(curing) if config["curing"]["enabled"] else None
        return cls(**groups)


def legacy_groups(flat: Mapping[str, Any], caller: str) -> dict[str, dict[str, Any]]:
    """The groups' fields of flat keywords (the form before the groups), with a
    DeprecationWarning that shows the new form; an unknown keyword raises TypeError."""
    grouped: dict[str, dict[str, Any]] = {}
    for name, value in flat.items():
        if name not in OLD_KEYWORDS:
            raise TypeError(f"{caller}: unexpected keyword {name!r}")
        table, field = OLD_KEYWORDS[name]
        grouped.setdefault(table, {})[field] = value
    if grouped:
        new = "; ".join(
            f"solver=drysusp.{SOLVERS[fields['scheme']].__name__ if fields['scheme'] in SOLVERS else 'Explicit'}(...)"
            if t == "solver"
            else f"{'solver' if t in SOLVERS else t}=drysusp.{BY_TABLE[t].__name__}("
            + ", ".join(f"{k}=..." for k in fields)
            + ")"
            for t, fields in grouped.items()
        )
        warnings.warn(
            f"{caller}: the flat keywords {', '.join(sorted(flat))} are deprecated; "
            f"use the option groups: {new} (docs/options.md)",
            DeprecationWarning,
            stacklevel=4,
        )
    return grouped


def upgrade_flat_options(flat: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Options stored flat (results and restart files before the groups) as groups: the
    fields of the old keywords under their tables; unknown keys are kept under their own name."""
    nested: dict[str, Any] = {}
    for name, value in flat.items():
        table, field = OLD_KEYWORDS.get(name, (None, name))
        if table is None:
            nested[name] = value
        else:
            nested.setdefault(table, {})[field] = value
    return nested


def stored_option(scene: Mapping[str, Any], table: str, field: str) -> Any:
    """The value of ``table.field`` in a results file's ``scene`` options, grouped or stored
    flat by a version before the groups (None where it is absent)."""
    group = scene.get(table)
    if isinstance(group, Mapping):
        return group.get(field)
    for old, where in OLD_KEYWORDS.items():
        if where == (table, field):
            return scene.get(old)
    return None
