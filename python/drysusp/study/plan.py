"""The study's plan: the scene shared by its runs, the reference setting, the knobs and the
values tried for each (SI: m, Pa, Pa/s), and the front-update policy strings."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from .. import observables
from ..options import Explicit, Front, Implicit, Relaxation, Spec, check_value, spec_of

#: Knobs in the order they appear in the table and the plot.
KNOBS: tuple[str, ...] = (
    "beta",
    "rate",
    "front_update",
    "cutoff",
    "skin",
    "threads",
    "width",
    "relax_max_steps",
    "relax_force_tolerance",
    "scheme",
    "force_evaluation",
)

#: The pressure at which the water loss is compared (the paper's Table 1 reads 40 kPa), Pa.
LOSS_PRESSURE = observables.LOSS_PRESSURE


@dataclasses.dataclass(frozen=True)
class StudyScene:
    """The specimen and loading shared by every run of a study (SI: m, Pa)."""

    width: float
    height: float
    film: float
    psd: str = "4-32"
    content: float = 0.5
    material: str = "fly_ash"
    p_max: float = 100e3
    record_at: tuple[float, ...] = (0.0,)


@dataclasses.dataclass(frozen=True)
class StudyPlan:
    """A study: the scene, the reference setting, the values tried per knob and the seeds.

    ``reference`` holds the reference value of every knob: ``beta`` (1), ``rate`` (Pa/s),
    ``front_update`` (a policy string, see :func:`front_policy`), ``cutoff`` (m, None = the
    material default), ``skin`` (m, None = engine default), ``threads`` (None = all cores),
    ``width`` (m), ``relax_max_steps``, ``relax_force_tolerance`` (the relaxation's stop, a
    fraction of the largest pair force), ``scheme`` (a scheme string, see
    :func:`scheme_options`) and ``force_evaluation`` (``"exact"`` or ``"table"``, the
    material's). ``knobs`` maps a knob name to the values tried
    instead of the reference, one knob at a time. The knobs run at ``seeds[0]``; every seed runs
    the reference, for the seed-to-seed scatter.
    """

    name: str
    scene: StudyScene
    reference: dict[str, Any]
    knobs: dict[str, tuple[Any, ...]]
    seeds: tuple[int, ...] = (1, 2, 3)
    loss_pressure: float = LOSS_PRESSURE


# The knobs both plans vary with the same values; threads, width and relaxation differ by scene.
_NUMERICAL_KNOBS: dict[str, tuple[Any, ...]] = {
    "beta": (0.05, 0.2, 0.3),
    "rate": (5e7, 2e8, 4e8),
    "front_update": (
        "every_k_steps:10",
        "every_k_steps:20",
        "every_k_steps:100",
        "displacement:1e-7",
        "displacement:3e-7",
    ),
    "cutoff": (3e-6, 9e-6),
    "skin": (0.5e-6, 3e-6),
    # A relaxation that stops at a larger unbalanced force: fewer relaxation steps (issue 39).
    "relax_force_tolerance": (5e-3, 1e-2),
    # The force law from its piecewise polynomial instead of the closed form.
    "force_evaluation": ("table",),
    # The implicit scheme against the explicit reference, and its tolerance and increment.
    "scheme": (
        "implicit",
        "implicit:force_tolerance=1e-2",
        "implicit:increment=2000,adaptive=false",
    ),
}


def quick_plan() -> StudyPlan:
    """``--quick``: the 0.3 mm x 0.12 mm quick scene (288 particles at seed 1), a few minutes."""
    return StudyPlan(
        name="quick",
        scene=StudyScene(width=0.3e-3, height=0.12e-3, film=30e-6),
        reference=_paper_reference(width=0.3e-3, relax_max_steps=50_000),
        knobs={
            **_NUMERICAL_KNOBS,
            "threads": (1,),
            "width": (0.15e-3,),
            "relax_max_steps": (10_000,),
        },
    )


def standard_plan() -> StudyPlan:
    """The paper's standard scene (Fig. 4: 2 mm x 0.2 mm, 50 um film, 4-32 um, fly ash)."""
    return StudyPlan(
        name="standard",
        scene=StudyScene(width=2e-3, height=0.2e-3, film=50e-6),
        reference=_paper_reference(width=2e-3, relax_max_steps=200_000),
        knobs={
            **_NUMERICAL_KNOBS,
            "threads": (1, 2, 4),
            "width": (1e-3,),  # the paper's representativeness check, 1 vs 2 mm
            "relax_max_steps": (50_000,),
        },
    )


def _paper_reference(width: float, relax_max_steps: int) -> dict[str, Any]:
    # The paper's standard settings with the front rebuilt every step (model.md 6: the reference).
    return dict(
        beta=0.1,
        rate=1e8,
        front_update="every_step",
        cutoff=None,
        skin=None,
        threads=None,
        width=width,
        relax_max_steps=relax_max_steps,
        relax_force_tolerance=Relaxation().force_tolerance,
        scheme="explicit",
        force_evaluation="exact",
    )


def scheme_options(value: str) -> Explicit | Implicit:
    """The solver of a scheme string.

    ``"explicit"`` (the DEM ramp); ``"implicit"`` (the truss scheme at its defaults);
    ``"implicit:key=value,..."`` with keys among the fields of :class:`drysusp.Implicit`
    (``increment`` Pa, ``max_iterations``, ``adaptive`` true/false, ...), each checked as the
    scene file checks ``[implicit] key``.
    """
    name, _, args = str(value).partition(":")
    if name == "explicit" and not args:
        return Explicit()
    fields = {f.name: spec_of(f) for f in Implicit.fields()}
    if name == "implicit":
        given: dict[str, Any] = {}
        for item in filter(None, (a.strip() for a in args.split(","))):
            key, eq, text = (t.strip() for t in item.partition("="))
            if not eq or key not in fields:
                break
            given[key] = _typed(f"scheme: implicit.{key}", text, fields[key])
        else:
            return Implicit(**given)
    raise ValueError(
        f"scheme: expected 'explicit', 'implicit' or 'implicit:key=value,...' with keys among "
        f"{', '.join(fields)}, got {value!r}"
    )


def _typed(where: str, text: str, spec: Spec) -> Any:
    """``text`` as the value of a field of ``spec``'s kind, checked (OptionError names ``where``)."""
    value: Any = text
    try:
        if spec.kind is float:
            value = float(text)
        elif spec.kind is int:
            value = int(text)
    except ValueError:
        pass
    if spec.kind is bool and text.lower() in ("true", "false"):
        value = text.lower() == "true"
    return check_value(where, value, spec)


def front_policy(value: str) -> Front:
    """The front of a front policy string.

    ``"every_step"``; ``"every_k_steps:K"`` (rebuild every K steps); ``"displacement:D"``
    (rebuild when a particle moved D m, or the pressure rose 1 %, since the last front).
    """
    name, _, arg = str(value).partition(":")
    try:
        if name == "every_step" and not arg:
            return Front(update="every_step")
        if name == "every_k_steps":
            k = int(arg)
            if k >= 1:
                return Front(update=name, every_k_steps=k)
        if name == "displacement":
            d = float(arg)
            if math.isfinite(d) and d > 0:
                return Front(update=name, displacement=d)
    except ValueError:
        pass
    raise ValueError(
        f"front_update: expected 'every_step', 'every_k_steps:K' (K >= 1) or 'displacement:D' (D > 0 m), got {value!r}"
    )


def _plan_dict(plan: StudyPlan) -> dict[str, Any]:
    return {
        "name": plan.name,
        "scene": dataclasses.asdict(plan.scene),
        "reference": plan.reference,
        "knobs": {k: list(v) for k, v in plan.knobs.items()},
        "seeds": list(plan.seeds),
        "loss_pressure_Pa": plan.loss_pressure,
    }
