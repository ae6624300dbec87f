"""The plan of an ensemble: its files and quantities, seeds and grids parsed from text, and
every member (the scene with one seed at one grid point) as a scene table."""

from __future__ import annotations

import copy
import itertools
import json
import os
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from .. import observables, scenefile
from ..options import MOVED_KEYS

FORMAT_VERSION = 1
PLAN_FILE = "ensemble.json"
SUMMARY_FILE = "summary.json"
MARKER_FILE = "member.json"

#: The pressure at which the water loss is read (the paper's Table 1), Pa.
LOSS_PRESSURE = observables.LOSS_PRESSURE

#: Grid keys the ensemble sets itself.
RESERVED_KEYS = {
    "specimen.seed": "the seed is the ensemble's other axis: give it with seeds (--seeds)",
    "output.threads": "the ensemble chooses the threads of each member (threads_per_member, --threads-per-member)",
}

#: Quantities of a member, in summary order: (name, unit).
QUANTITIES = observables.SUMMARY_QUANTITIES

STATISTICS: tuple[str, ...] = ("n", "median", "mean", "cv", "min", "max")

STATUSES = ("finished", "failed", "interrupted", "not_run")


class EnsembleError(ValueError):
    """An ensemble's input or directory is invalid; the message names the parameter."""


# --- plan: seeds x grid ------------------------------------------------------------------------


def parse_seeds(text: str | int | Iterable[int]) -> list[int]:
    """Seeds from ``"1-8"``, ``"1,3,5"``, ``"1-4,10"``, an int or a list of ints (each >= 0), sorted."""
    if isinstance(text, bool):
        raise EnsembleError(f"seeds: expected integers >= 0, got {text!r}")
    if isinstance(text, int):
        seeds = [text]
    elif isinstance(text, str):
        seeds = []
        for part in text.replace(" ", "").split(","):
            if not part:
                continue
            low, dash, high = part.partition("-")
            try:
                a, b = (int(low), int(high)) if dash else (int(part), int(part))
            except ValueError:
                raise EnsembleError(
                    f"seeds: {part!r} is not an integer or a range like 1-8"
                ) from None
            if b < a:
                raise EnsembleError(f"seeds: range {part!r} runs backwards")
            seeds.extend(range(a, b + 1))
    else:
        try:
            seeds = list(text)
        except TypeError:
            raise EnsembleError(
                f'seeds: expected "1-8", "1,3,5" or a list of integers, got {text!r}'
            ) from None
    if not seeds:
        raise EnsembleError("seeds: no seed given")
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise EnsembleError(f"seeds: expected integers >= 0, got {seed!r}")
    seeds = sorted(int(s) for s in seeds)
    duplicates = sorted({s for s in seeds if seeds.count(s) > 1})
    if duplicates:
        raise EnsembleError(f"seeds: seed(s) {duplicates} given twice")
    return seeds


def _key_type(key: str) -> tuple[Any, str]:
    """The schema type and unit of a scene-file key ``table.key``; raises naming the key."""
    table, dot, name = key.partition(".")
    if key in MOVED_KEYS:  # a key of the scene files before the groups: validate() warns
        table, name = MOVED_KEYS[key]
        key = f"{table}.{name}"
    if not dot or not name:
        raise EnsembleError(
            f"grid {key!r}: expected a scene-file key table.key, e.g. material.mapping"
        )
    if table not in scenefile.SCHEMA:
        raise EnsembleError(
            f"grid {key}: unknown table [{table}]; known: {', '.join(sorted(scenefile.SCHEMA))}"
        )
    if key in RESERVED_KEYS:
        raise EnsembleError(f"grid {key}: not a grid key: {RESERVED_KEYS[key]}")
    keys = scenefile.SCHEMA[table]
    if name in keys:
        kind, _, unit, _ = keys[name]
    elif table == "material" and name in scenefile.MATERIAL_FLOAT_KEYS:
        kind, unit = float, "SI"
    elif table == "material" and name in scenefile.MATERIAL_STRING_KEYS:
        kind, unit = str, ""
    else:
        known = sorted(keys) + (
            sorted(scenefile.MATERIAL_FLOAT_KEYS) + sorted(scenefile.MATERIAL_STRING_KEYS)
            if table == "material"
            else []
        )
        raise EnsembleError(f"grid {key}: unknown key of [{table}]; known keys: {', '.join(known)}")
    if kind is list:
        raise EnsembleError(f"grid {key}: a list-valued key cannot be a grid axis")
    return kind, unit


def _parse_value(key: str, kind: Any, unit: str, value: Any) -> Any:
    """A CLI string in the key's kind; a string that is not one stays a string, so that the
    scene file's check refuses it with the message every road gives."""
    if not isinstance(value, str) or kind is str:
        return value
    text = value.strip()
    if kind is scenefile.AUTO_OR_FLOAT:
        kind = str if text == "auto" else float
        if kind is str:
            return text
    try:
        if kind is float:
            return float(text)
        if kind is int:
            return int(text)
    except ValueError:
        return text
    if kind is bool and text.lower() in ("true", "false"):
        return text.lower() == "true"
    return text


def parse_grid(grid: Mapping[str, Sequence[Any]] | Sequence[str] | None) -> dict[str, list[Any]]:
    """A grid from ``{"key": [v1, v2]}`` or CLI items ``["key=v1,v2", ...]``; values typed by the schema."""
    if grid is None:
        return {}
    if isinstance(grid, str):
        grid = [grid]
    items: list[tuple[str, list[Any]]] = []
    if isinstance(grid, Mapping):
        for key, values in grid.items():
            if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
                values = [values]
            items.append((str(key), list(values)))
    else:
        for item in grid:
            key, eq, values = str(item).partition("=")
            if not eq:
                raise EnsembleError(
                    f"grid {item!r}: expected key=v1,v2,... e.g. material.mapping=scale,shift"
                )
            items.append((key.strip(), [v for v in values.split(",") if v.strip()]))
    out: dict[str, list[Any]] = {}
    for key, values in items:
        kind, unit = _key_type(key)
        if key in out:
            raise EnsembleError(f"grid {key}: given twice")
        if not values:
            raise EnsembleError(f"grid {key}: no values")
        parsed = [_parse_value(key, kind, unit, v) for v in values]
        if len({json.dumps(v) for v in parsed}) != len(parsed):
            raise EnsembleError(f"grid {key}: a value is given twice in {parsed!r}")
        out[key] = parsed
    return out


def _base_config(scene: Any, quick: bool) -> dict[str, Any]:
    if scene is None:
        config = scenefile.default()
    elif isinstance(scene, (str, os.PathLike)):
        config = scenefile.load(str(scene))
    elif isinstance(scene, Mapping):
        config = scenefile.validate(copy.deepcopy(dict(scene)))
    elif getattr(scene, "config", None) is not None:  # a Scene built from a scene file
        config = copy.deepcopy(scene.config)
    else:
        raise EnsembleError(
            f"scene: expected a scene file path, a scene table or a Scene built from one, got {type(scene).__name__}"
        )
    if quick:
        scenefile.make_quick(config)
    return config


def _set(config: dict[str, Any], key: str, value: Any) -> None:
    table, _, name = key.partition(".")
    config.setdefault(table, {})[name] = value


def plan_members(
    config: dict[str, Any], seeds: Sequence[int], grid: Mapping[str, Sequence[Any]]
) -> list[dict[str, Any]]:
    """Every member: ``{"id", "point", "seed", "parameters", "config"}`` in id order.

    Ids are ``p<point>-s<seed>`` zero-padded so that they sort in plan order (grid point, then
    seed; the seeds are sorted). Each member's scene table is validated; a value the schema
    rejects raises :class:`EnsembleError` naming the grid key.
    """
    keys = list(grid)
    points = list(itertools.product(*(grid[k] for k in keys))) if keys else [()]
    point_width = len(str(len(points) - 1))
    seed_width = len(str(max(seeds)))
    members = []
    for p, values in enumerate(points):
        parameters = dict(zip(keys, values))
        for seed in seeds:
            raw = copy.deepcopy(config)
            for key, value in parameters.items():
                _set(raw, key, value)
            raw["specimen"]["seed"] = int(seed)
            try:
                member_config = scenefile.validate(raw)
            except scenefile.SceneError as exc:
                raise EnsembleError(f"grid: {exc}") from None
            members.append(
                {
                    "id": f"p{p:0{point_width}d}-s{seed:0{seed_width}d}",
                    "point": p,
                    "seed": int(seed),
                    "parameters": parameters,
                    "config": member_config,
                }
            )
    return members
