"""The option groups, one per table of a scene file, and the maps between their names and the
names of earlier versions."""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from .. import io
from .declare import AUTO_OR_FLOAT, Group, OptionError, option, spec_of


@dataclasses.dataclass(frozen=True)
class Drying(Group):
    """The drying programme: what drives it, the pressure ramp, when it ends, what it records."""

    TABLE: ClassVar[str] = "drying"
    control: str = option(
        "drying",
        "control",
        str,
        choices=("pressure", "evaporation"),
        old="control",
        help='"pressure": the pressure ramp (the paper\'s scheme); "evaporation": water leaves '
        "at evaporation.rate and the pressure is what the front needs to hold the rest",
    )
    rate: float = option(
        "drying",
        "rate",
        float,
        unit="Pa/s",
        suffix="_Pa_per_s",
        check="positive",
        old="rate",
        help="pressure rate of the ramp in pseudo time (paper: 1e5 kPa/s = 1e8 Pa/s); under "
        "evaporation control it only sets the time scale",
    )
    p_max: float = option(
        "drying",
        "p_max",
        float,
        unit="Pa",
        suffix="_Pa",
        check="positive",
        old="p_max",
        help="pressure at which the run ends if air has not reached the bottom",
    )
    curve_every: float = option(
        "drying",
        "curve_every",
        float,
        unit="Pa",
        suffix="_Pa",
        check="positive",
        old="curve_every",
        help="pressure between two curve rows",
    )
    record_at: tuple[float, ...] = option(
        "drying",
        "record_at",
        tuple,
        unit="Pa",
        suffix="_Pa",
        old="record_at",
        help="pressures at which snapshots are taken",
    )
    time_max: float | None = option(
        "drying",
        "time_max",
        float,
        unit="s",
        suffix="_s",
        check="positive",
        optional=True,
        old="time_max",
        help="real time after which the run ends (none: no limit; needed with curing)",
    )


@dataclasses.dataclass(frozen=True)
class Evaporation(Group):
    """Evaporation control (``drying.control = "evaporation"``) and the real time scale."""

    TABLE: ClassVar[str] = "evaporation"
    rate: float = option(
        "evaporation",
        "rate",
        float,
        unit="kg/m^2/s",
        suffix="_kg_per_m2_s",
        check="positive",
        old="evaporation_rate",
        old_key="drying.evaporation_rate_kg_per_m2_s",
        help="water leaving the surface per real second (default 0.5 kg/m^2/h)",
    )
    time_acceleration: Any = option(
        "evaporation",
        "time_acceleration",
        AUTO_OR_FLOAT,
        unit="real s per pseudo s",
        check="positive",
        old="time_acceleration",
        old_key="drying.time_acceleration",
        help='real seconds per pseudo second, or "auto": under evaporation control the scale at '
        "which the run takes the pseudo time the ramp takes to 40 kPa, else 1",
    )


@dataclasses.dataclass(frozen=True)
class Curing(Group):
    """Controlled curing: rewet the surface whenever the pressure reaches a threshold
    (evaporation control, needs ``drying.time_max``). In Python a ``Curing`` given is curing on;
    a scene file says so with ``[curing] enabled = true``."""

    TABLE: ClassVar[str] = "curing"
    threshold: float = option(
        "curing",
        "threshold",
        float,
        40e3,
        unit="Pa",
        suffix="_Pa",
        check="positive",
        help="pressure at which rewetting starts",
    )
    rewet_to: float = option(
        "curing",
        "rewet_to",
        float,
        20e3,
        unit="Pa",
        suffix="_Pa",
        check="positive",
        help="pressure down to which the surface is rewetted",
    )
    rewet_rate: float = option(
        "curing",
        "rewet_rate",
        float,
        unit="kg/m^2/s",
        suffix="_kg_per_m2_s",
        check="positive",
        help="water added while rewetting (fogging)",
    )
    threshold_of_entry: float = option(
        "curing",
        "threshold_of_entry",
        float,
        0.0,
        unit="fraction of the entry pressure",
        check="non_negative",
        help="> 0: the threshold as a fraction of the current front's next entry pressure "
        "(replaces threshold and rewet_to, with rewet_to_of_entry)",
    )
    rewet_to_of_entry: float = option(
        "curing",
        "rewet_to_of_entry",
        float,
        0.4,
        unit="fraction of the entry pressure",
        check="positive",
        help="rewet_to as a fraction of the entry pressure",
    )
    threshold_of_study: str = option(
        "curing",
        "threshold_of_study",
        str,
        "",
        unit="a study directory",
        help="an air-entry study's directory: its critical pressure is the threshold "
        "(docs/cracking.md)",
    )

    def core(self) -> dict[str, Any]:
        """The core's curing: ``threshold``, ``rewet_to`` (Pa, or fractions of the entry
        pressure with ``relative_to_entry``) and ``rewet_rate``."""
        relative = self.threshold_of_entry > 0
        threshold = self.threshold_of_entry if relative else self.threshold
        if self.threshold_of_study:
            if relative:
                raise OptionError(
                    "curing.threshold_of_study: give it or curing.threshold_of_entry, not both"
                )
            threshold = io.curing_threshold_of_study(self.threshold_of_study)
            if not threshold > self.rewet_to:
                raise OptionError(
                    f"curing.threshold_of_study: the study's {threshold:.6g} Pa is not above "
                    f"curing.rewet_to = {self.rewet_to:.6g} Pa"
                )
        return {
            "threshold": threshold,
            "rewet_to": self.rewet_to_of_entry if relative else self.rewet_to,
            "rewet_rate": self.rewet_rate,
            "relative_to_entry": relative,
        }


@dataclasses.dataclass(frozen=True)
class Front(Group):
    """The water front: when it is rebuilt and how its capillary forces are applied."""

    TABLE: ClassVar[str] = "front"
    update: str = option(
        "front",
        "update",
        str,
        choices=("every_step", "every_k_steps", "displacement"),
        old="front_update",
        old_key="drying.front_update",
        help='"every_step" (the reference), "every_k_steps" (every_k_steps) or "displacement" '
        "(when a particle moved displacement m, or the pressure rose 1 %, since the last front)",
    )
    every_k_steps: int = option(
        "front",
        "every_k_steps",
        int,
        unit="steps",
        check="count",
        old="front_every_k_steps",
        old_key="drying.front_every_k_steps",
        help='steps between two fronts ("every_k_steps")',
    )
    displacement: float = option(
        "front",
        "displacement",
        float,
        unit="m",
        suffix="_m",
        check="positive",
        old="front_displacement",
        old_key="drying.front_displacement_m",
        help='displacement that triggers a front ("displacement")',
    )
    capillary_forces: str = option(
        "front",
        "capillary_forces",
        str,
        choices=("balanced", "full", "pressure_only"),
        old="capillary_forces",
        old_key="drying.capillary_forces",
        help='"balanced" (line loads scaled so that every closed water body balances), "full" '
        'or "pressure_only" (docs/model.md)',
    )


@dataclasses.dataclass(frozen=True)
class Relaxation(Group):
    """The relaxation before drying (paper 3.2) and when it stops."""

    TABLE: ClassVar[str] = "relaxation"
    max_steps: int = option(
        "relaxation",
        "max_steps",
        int,
        unit="steps",
        check="count",
        old="relax_max_steps",
        help="step limit",
    )
    damping: float = option(
        "relaxation",
        "damping",
        float,
        unit="1/s",
        suffix="_per_s",
        check="non_negative",
        old="relax_damping",
        help="Eq. 9 damping alpha of the relaxation",
    )
    beta: float = option(
        "relaxation",
        "beta",
        float,
        check="beta",
        old="relax_beta",
        help="Eq. 8 beta of the relaxation",
    )
    displacement_tolerance: float = option(
        "relaxation",
        "displacement_tolerance",
        float,
        unit="m per step",
        suffix="_m",
        check="positive",
        old="relax_displacement_tolerance",
        help="largest displacement per step at which it stops",
    )
    force_tolerance: float = option(
        "relaxation",
        "force_tolerance",
        float,
        unit="fraction of the largest pair force",
        check="positive",
        old="relax_force_tolerance",
        help="largest unbalanced / largest pair force at which it stops",
    )
    force_reference: str = option(
        "relaxation",
        "force_reference",
        str,
        choices=("initial", "current"),
        old="relax_force_reference",
        help="the largest pair force taken at the start of relaxation or now",
    )
    method: str = option(
        "relaxation",
        "method",
        str,
        choices=("damped", "fire", "damped_then_fire"),
        old="relax_method",
        help='"damped", "fire" or "damped_then_fire" (damped, FIRE from the 50 000th step)',
    )


@dataclasses.dataclass(frozen=True)
class Explicit(Group):
    """The explicit DEM engine (the paper's scheme): ``Scene.drying(solver=Explicit(...))``."""

    TABLE: ClassVar[str] = "explicit"
    SCHEME: ClassVar[str] = "explicit"
    beta: float = option(
        "explicit",
        "beta",
        float,
        check="beta",
        old="beta",
        old_key="solver.beta",
        help="Eq. 8 time-step factor",
    )
    damping: float = option(
        "explicit",
        "damping",
        float,
        unit="1/s",
        suffix="_per_s",
        check="non_negative",
        old="damping",
        old_key="solver.damping_per_s",
        help="Eq. 9 damping alpha",
    )
    skin: float | None = option(
        "explicit",
        "skin",
        float,
        unit="m",
        suffix="_m",
        check="positive",
        optional=True,
        old="skin",
        help="Verlet skin (none: 0.25 x the force cutoff in the relaxation, 0.5 x in the "
        "drying); it changes the work, never the numbers",
    )
    time_step_rule: str = option(
        "explicit",
        "time_step_rule",
        str,
        choices=("eq8", "per_particle"),
        old="time_step_rule",
        help='"eq8" (the paper\'s global step) or "per_particle"',
    )


@dataclasses.dataclass(frozen=True)
class Implicit(Group):
    """The implicit scheme (paper 2.3, docs/implicit.md): pressure steps, each solved to
    equilibrium by the secant truss: ``Scene.drying(solver=Implicit(...))``."""

    TABLE: ClassVar[str] = "implicit"
    SCHEME: ClassVar[str] = "implicit"
    increment: float = option(
        "implicit",
        "increment",
        float,
        unit="Pa",
        suffix="_Pa",
        check="positive",
        old="implicit_increment",
        help="pressure step (the first one if adaptive)",
    )
    adaptive: bool = option(
        "implicit",
        "adaptive",
        bool,
        old="implicit_adaptive",
        help="steps grow up to max_increment; a failed one is retried with half",
    )
    max_increment: float = option(
        "implicit",
        "max_increment",
        float,
        unit="Pa",
        suffix="_Pa",
        check="positive",
        old="implicit_max_increment",
        help="largest adaptive step",
    )
    min_increment: float = option(
        "implicit",
        "min_increment",
        float,
        unit="Pa",
        suffix="_Pa",
        check="positive",
        old="implicit_min_increment",
        help="smallest step before the run gives up",
    )
    displacement_tolerance: float = option(
        "implicit",
        "displacement_tolerance",
        float,
        unit="last / first iteration's largest displacement",
        check="positive",
        old="implicit_displacement_tolerance",
        help="convergence criterion on displacements",
    )
    force_tolerance: float = option(
        "implicit",
        "force_tolerance",
        float,
        unit="largest unbalanced / largest member force",
        check="positive",
        old="implicit_force_tolerance",
        help="convergence criterion on forces",
    )
    max_iterations: int = option(
        "implicit",
        "max_iterations",
        int,
        unit="iterations per attempt",
        check="count",
        old="implicit_max_iterations",
        help="truss iterations per attempt",
    )
    stiffness: str = option(
        "implicit",
        "stiffness",
        str,
        choices=("secant", "tangent"),
        old="implicit_stiffness",
        help="member stiffness of the truss",
    )
    line_search: bool = option(
        "implicit",
        "line_search",
        bool,
        old="implicit_line_search",
        help="a line search along each iteration's displacement",
    )
    linear_solver: str = option(
        "implicit",
        "linear_solver",
        str,
        choices=("cg", "cholesky"),
        old="implicit_linear_solver",
        help="solver of the truss system",
    )
    force_reference: str = option(
        "implicit",
        "force_reference",
        str,
        choices=("initial", "current"),
        old="implicit_force_reference",
        help='"initial" (the largest member force at least that when drying began) or '
        '"current" (the paper\'s)',
    )
    displacement_floor: float = option(
        "implicit",
        "displacement_floor",
        float,
        unit="m per iteration",
        suffix="_m",
        check="non_negative",
        old="implicit_displacement_floor",
        help="a last displacement below it meets the displacement criterion too",
    )
    fallback: str = option(
        "implicit",
        "fallback",
        str,
        choices=("fire", "none"),
        old="implicit_fallback",
        help='"fire": a step the truss cannot solve is solved by FIRE before the increment is '
        'halved; "none": the paper\'s halving only',
    )
    fallback_steps: int = option(
        "implicit",
        "fallback_steps",
        int,
        unit="FIRE steps per attempt",
        check="count",
        old="implicit_fallback_steps",
        help="FIRE steps of the fallback",
    )


@dataclasses.dataclass(frozen=True)
class Effects(Group):
    """Which effects beyond the interparticle law and the capillary load the scene simulates."""

    TABLE: ClassVar[str] = "effects"
    gravity: bool = option(
        "effects",
        "gravity",
        bool,
        old="gravity",
        old_key="solver.gravity",
        help="the buoyant weight of each particle (paper 2.2)",
    )


@dataclasses.dataclass(frozen=True)
class Output(Group):
    """What the run writes besides its results and how many cores it uses: nothing here changes
    a number, so a run may resume with other values (docs/restart.md)."""

    TABLE: ClassVar[str] = "output"
    threads: int | None = option(
        "output",
        "threads",
        int,
        unit="0 = all cores",
        check="count",
        optional=True,
        old="threads",
        old_key="solver.threads",
        help="engine threads (none: all cores)",
    )
    checkpoint_every_s: float | None = option(
        "output",
        "checkpoint_every_s",
        float,
        10.0,
        unit="wall s (0 = off)",
        check="positive",
        optional=True,
        old="checkpoint_every_s",
        help="wall seconds between two restart files",
    )
    checkpoint_every_steps: int | None = option(
        "output",
        "checkpoint_every_steps",
        int,
        None,
        unit="steps (0 = off)",
        check="count",
        optional=True,
        old="checkpoint_every_steps",
        help="steps between two restart files",
    )
    movie_every: float | None = option(
        "output",
        "movie_every",
        float,
        unit="Pa (0 = no movie)",
        suffix="_Pa",
        check="positive",
        optional=True,
        old="movie_every_pa",
        help="a movie frame each time the pressure has risen by this much",
    )


#: The solvers by their ``[solver] scheme`` name.
SOLVERS: dict[str, type[Group]] = {"explicit": Explicit, "implicit": Implicit}

#: Every group, in the order of a scene file; each is one table.
GROUPS: tuple[type[Group], ...] = (
    Drying,
    Evaporation,
    Curing,
    Front,
    Relaxation,
    Explicit,
    Implicit,
    Effects,
    Output,
)
BY_TABLE: dict[str, type[Group]] = {g.TABLE: g for g in GROUPS}

#: Flat keywords of ``Scene.drying`` before the groups: ``old keyword -> (table, field)``.
OLD_KEYWORDS: dict[str, tuple[str, str]] = {
    spec_of(f).old: (g.TABLE, f.name) for g in GROUPS for f in g.fields() if spec_of(f).old
}
OLD_KEYWORDS["solver"] = ("solver", "scheme")
#: Scene-file keys that moved with the groups: ``"old_table.old_key" -> (table, key)``.
MOVED_KEYS: dict[str, tuple[str, str]] = {
    spec_of(f).old_key: (g.TABLE, f.name + spec_of(f).suffix)
    for g in GROUPS
    for f in g.fields()
    if spec_of(f).old_key
}
