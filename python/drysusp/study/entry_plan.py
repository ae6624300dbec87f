"""The air-entry study's plan (``drysusp study air-entry``, docs/cracking.md): material variants
(scene-file keys and values over one base scene) x specimen widths x seeds, the surface length and
probabilities of the critical pressure, the edge band, and the statements to test.

Units: widths and lengths in mm (as the study reports densities per mm), pressures in Pa, the
edge band in largest particle diameters d_max. A plan file is TOML::

    scene = "my_scene.toml"      # optional; default: the embedded Fig. 4 scene
    reference = "fig4"           # the variant whose widths test the weakest-link model
    length_mm = 100.0            # the surface of the critical pressure
    probabilities = [0.05, 0.5]
    edge_band_dmax = 2.0

    [variants.fig4]              # no keys: the base scene
    widths_mm = {"2" = "1-20", "8" = "1-10", "32" = "1-5"}

    [variants.oiled_mold]
    widths_mm = {"2" = "1-10"}
    set = {"material.mold_faces" = "oiled"}

    [[comparisons]]
    statement = "an oiled mold lets air in earlier"
    source = "a question of this study"
    a = "fig4"
    b = "oiled_mold"
    width_mm = 2.0
    expect = "lower"
"""

from __future__ import annotations

import dataclasses
import math
import pathlib
from collections.abc import Mapping
from typing import Any

from ..ensemble import EnsembleError, _base_config, parse_grid, parse_seeds, plan_members

#: The scene-file key that sets a group's width (m).
WIDTH_KEY = "specimen.width_m"
#: First events the study summarises, in report order: (name, label).
FIRST_EVENTS: tuple[tuple[str, str], ...] = (
    ("air_entry", "first air entry"),
    ("gap", "first gap"),
    ("deep_gap", "first deep gap"),
    ("face_separation", "first face separation"),
)
EXPECTATIONS = ("lower", "higher", "equal")


class StudyError(ValueError):
    """A plan or a study directory is invalid; the message names the key."""


@dataclasses.dataclass(frozen=True)
class Comparison:
    """A statement about the first air entry of variant ``b`` against variant ``a`` at one width:
    ``expect`` is "lower", "higher" or "equal" (b's against a's)."""

    statement: str
    source: str
    a: str
    b: str
    width_mm: float
    expect: str


@dataclasses.dataclass(frozen=True)
class EntryPlan:
    """Variants x widths x seeds over one base scene, and what the report computes.

    ``variants`` maps a name to its scene-file overrides (``{"material.friction": 0.3}``);
    ``widths`` maps a variant to ``{width mm: seeds}``. ``scene`` is a scene file path or None
    (the embedded Fig. 4 scene); ``quick`` takes its small version (``--quick``: 0.1 mm high,
    a 25 um film), at the plan's widths.
    """

    variants: dict[str, dict[str, Any]]
    widths: dict[str, dict[float, list[int]]]
    scene: str | None = None
    quick: bool = False
    reference: str = "fig4"
    length_mm: float = 100.0
    probabilities: tuple[float, ...] = (0.05, 0.5)
    edge_band_dmax: float = 2.0
    comparisons: tuple[Comparison, ...] = ()

    def __post_init__(self) -> None:
        _check_plan(self)

    def groups(self) -> list[tuple[str, float, list[int]]]:
        """(variant, width mm, seeds) of every group, in plan order."""
        return [(v, w, s) for v in self.variants for w, s in self.widths[v].items()]

    def grid(self, variant: str, width_mm: float) -> dict[str, list[Any]]:
        """The ensemble grid of one group: the variant's keys and the width."""
        return {**{k: [v] for k, v in self.variants[variant].items()}, WIDTH_KEY: [width_mm * 1e-3]}

    def to_dict(self) -> dict[str, Any]:
        return {
            "scene": self.scene,
            "quick": self.quick,
            "reference": self.reference,
            "length_mm": self.length_mm,
            "probabilities": list(self.probabilities),
            "edge_band_dmax": self.edge_band_dmax,
            "variants": {
                v: {
                    "set": dict(keys),
                    "widths_mm": {_width_name(w): s for w, s in self.widths[v].items()},
                }
                for v, keys in self.variants.items()
            },
            "comparisons": [dataclasses.asdict(c) for c in self.comparisons],
        }


def group_directory(out: str | pathlib.Path, variant: str, width_mm: float) -> pathlib.Path:
    """Where a group's ensemble lives: ``out/<variant>/W<width>mm``."""
    return pathlib.Path(out) / variant / f"W{_width_name(width_mm)}mm"


def _width_name(width_mm: float) -> str:
    return f"{width_mm:g}"


def _positive(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise StudyError(f"{name}: must be a number > 0, got {value!r}")
    if not math.isfinite(value):
        raise StudyError(f"{name}: must be finite, got {value!r}")
    return float(value)


def _check_variant(plan: EntryPlan, name: str) -> None:
    """A variant's scene validates (the scene file's checks, the material's among them), so a
    bad value is refused before anything runs."""
    try:
        config = _base_config(plan.scene, plan.quick)
        grid = parse_grid({k: [v] for k, v in plan.variants[name].items()})
        plan_members(config, [1], grid)
    except (EnsembleError, ValueError, TypeError) as exc:
        raise StudyError(f"variants.{name}.set: {exc}") from None


def _check_plan(plan: EntryPlan) -> None:
    if not plan.variants:
        raise StudyError("variants: the plan has no variant")
    for name, keys in plan.variants.items():
        if WIDTH_KEY in keys:
            raise StudyError(f"variants.{name}.set: {WIDTH_KEY} is set by widths_mm")
        _check_variant(plan, name)
        if not plan.widths.get(name):
            raise StudyError(f"variants.{name}.widths_mm: no width")
        for width, seeds in plan.widths[name].items():
            _positive(f"variants.{name}.widths_mm", width)
            if not seeds:
                raise StudyError(f"variants.{name}.widths_mm.{_width_name(width)}: no seeds")
    if plan.reference not in plan.variants:
        raise StudyError(f"reference: {plan.reference!r} is not a variant of the plan")
    _positive("length_mm", plan.length_mm)
    _positive("edge_band_dmax", plan.edge_band_dmax)
    for p in plan.probabilities:
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not 0 < p < 1:
            raise StudyError(f"probabilities: each must lie in (0, 1), got {p!r}")
    for c in plan.comparisons:
        for side in (c.a, c.b):
            if side not in plan.variants:
                raise StudyError(f"comparisons: {side!r} is not a variant of the plan")
        if c.width_mm not in plan.widths[c.a] or c.width_mm not in plan.widths[c.b]:
            raise StudyError(
                f"comparisons: width_mm {c.width_mm:g} is not a width of both {c.a!r} and {c.b!r}"
            )
        if c.expect not in EXPECTATIONS:
            raise StudyError(f"comparisons.expect: one of {EXPECTATIONS}, got {c.expect!r}")


def _seeds(where: str, text: Any) -> list[int]:
    try:
        return parse_seeds(text)
    except EnsembleError as exc:
        raise StudyError(f"{where}: {exc}") from None


def plan_from_dict(data: Mapping[str, Any], *, quick: bool = False) -> EntryPlan:
    """A plan from a plan file's table (see the module's docstring)."""
    known = {"scene", "reference", "length_mm", "probabilities", "edge_band_dmax", "variants"}
    known |= {"comparisons"}
    for key in data:
        if key not in known:
            raise StudyError(f"{key}: unknown plan key; known: {', '.join(sorted(known))}")
    variants: dict[str, dict[str, Any]] = {}
    widths: dict[str, dict[float, list[int]]] = {}
    for name, table in dict(data.get("variants") or {}).items():
        if not isinstance(table, Mapping) or set(table) - {"set", "widths_mm"}:
            raise StudyError(f"variants.{name}: a table of 'set' and 'widths_mm'")
        variants[name] = dict(table.get("set") or {})
        raw = dict(table.get("widths_mm") or {})
        widths[name] = {}
        for w, seeds in raw.items():
            try:
                width = float(w)
            except ValueError:
                raise StudyError(f"variants.{name}.widths_mm: {w!r} is not a width in mm") from None
            widths[name][width] = _seeds(f"variants.{name}.widths_mm.{w}", seeds)
    comparisons = []
    for i, c in enumerate(data.get("comparisons") or []):
        fields = {f.name for f in dataclasses.fields(Comparison)}
        if not isinstance(c, Mapping) or set(c) != fields:
            raise StudyError(f"comparisons[{i}]: needs exactly the keys {sorted(fields)}")
        comparisons.append(Comparison(**{**c, "width_mm": float(c["width_mm"])}))
    return EntryPlan(
        variants=variants,
        widths=widths,
        scene=data.get("scene"),
        quick=quick,
        reference=data.get("reference", "fig4"),
        length_mm=data.get("length_mm", 100.0),
        probabilities=tuple(data.get("probabilities", (0.05, 0.5))),
        edge_band_dmax=data.get("edge_band_dmax", 2.0),
        comparisons=tuple(comparisons),
    )


def load_plan(path: str | pathlib.Path, *, quick: bool = False) -> EntryPlan:
    """A plan file (TOML); a relative ``scene`` path is taken from the plan file's folder."""
    from ..scenefile import read_toml

    data = read_toml(str(path))
    if data.get("scene"):
        data["scene"] = str(pathlib.Path(path).parent / data["scene"])
    return plan_from_dict(data, quick=quick)


#: The paper's statements about the air entry value, as comparisons of this study's variants at
#: 2 mm (each variant's width with the most seeds; docs/cracking.md).
PAPER_COMPARISONS: tuple[Comparison, ...] = (
    Comparison(
        "the air entry value is lower with a0 = 3 um (40 % particles) than with 1.5 um (50 %)",
        "section 4.3, Fig. 13",
        "fig4",
        "a0_3um_c40",
        2.0,
        "lower",
    ),
    Comparison(
        "the air entry value hardly depends on the particle sizes (2-64 um against 4-32 um)",
        "section 4.2, Fig. 12",
        "fig4",
        "psd_2-64",
        2.0,
        "equal",
    ),
    Comparison(
        "the air entry value hardly depends on the particle sizes (2-32 um against 4-32 um)",
        "section 4.2, Fig. 12",
        "fig4",
        "psd_2-32",
        2.0,
        "equal",
    ),
    Comparison(
        "Coulomb friction 0.3 leaves the air entry value unchanged (no statement of the paper)",
        "this study",
        "fig4",
        "friction_0.3",
        2.0,
        "equal",
    ),
    Comparison(
        "an oiled mold (faces that only repel) leaves the air entry value unchanged (no statement of the paper)",
        "this study",
        "fig4",
        "oiled_mold",
        2.0,
        "equal",
    ),
)


def standard_plan() -> EntryPlan:
    """The study recorded in docs/cracking.md: the Fig. 4 material at 2, 8 and 32 mm with 20, 10
    and 5 seeds; a0 = 3 um with 40 % particles and an oiled mold at 2 mm with 10 seeds each; the
    2-64 um PSD and friction 0.3 at 2 mm with 5 seeds each, the 2-32 um PSD with 3 (a 2-um PSD
    costs five to ten times the 4-32 um one)."""
    ten, five = list(range(1, 11)), list(range(1, 6))
    return EntryPlan(
        variants={
            "fig4": {},
            "a0_3um_c40": {"material.equilibrium_distance": 3e-6, "specimen.content": 0.4},
            "oiled_mold": {"material.mold_faces": "oiled"},
            "psd_2-64": {"specimen.psd": "2-64"},
            "psd_2-32": {"specimen.psd": "2-32"},
            "friction_0.3": {"material.friction": 0.3},
        },
        widths={
            "fig4": {2.0: list(range(1, 21)), 8.0: ten, 32.0: five},
            "a0_3um_c40": {2.0: ten},
            "oiled_mold": {2.0: ten},
            "psd_2-64": {2.0: five},
            "psd_2-32": {2.0: [1, 2, 3]},
            "friction_0.3": {2.0: five},
        },
        comparisons=PAPER_COMPARISONS,
    )


def quick_plan() -> EntryPlan:
    """The small study of the tests (about a minute on two cores): the quick scene (0.1 mm high)
    at 0.4 mm with six seeds and 0.8 mm with three, and an oiled mold at 0.4 mm."""
    return EntryPlan(
        variants={"fig4": {}, "oiled_mold": {"material.mold_faces": "oiled"}},
        widths={
            "fig4": {0.4: [1, 2, 3, 4, 5, 6], 0.8: [1, 2, 3]},
            "oiled_mold": {0.4: [1, 2, 3, 4, 5, 6]},
        },
        quick=True,
        comparisons=(
            Comparison(
                "an oiled mold leaves the air entry value unchanged",
                "quick",
                "fig4",
                "oiled_mold",
                0.4,
                "equal",
            ),
        ),
    )
