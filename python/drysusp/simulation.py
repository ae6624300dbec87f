"""The explicit DEM engine (paper 2.3, Eqs. 7-9) from Python.

``Simulation`` integrates a particle arrangement under the effects a scene names
(``"interparticle"``, ``"faces"``, ``"gravity"``, ``"damping"``, ``"capillary"``). All numbers are
SI: positions and radii in m, forces in N, velocities in m/s, time in s, energies in J.
Every step runs in the Rust core with the interpreter lock released; Ctrl-C stops a long call
cleanly with the state of the last finished step (``KeyboardInterrupt`` is raised after that).
"""

from __future__ import annotations

import operator
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _core
from ._core import Material

__all__ = ["Simulation", "RelaxResult", "EjectionRisk", "EjectionWarning", "EFFECTS"]

EJECTION_CHECKS = ("warn", "raise", "ignore")


class EjectionWarning(UserWarning):
    """The stored contact energy of a state could throw particles above the rim."""


@dataclass(frozen=True)
class EjectionRisk:
    """Whether the stored contact energy could carry particles above the rim.

    Each particle's releasable energy (the Eq. 5 parabola's energy above the pair minimum,
    shared between the two particles by momentum) gives a launch speed v; mass-proportional
    damping stops a free particle after v / alpha. ``particles``: input indices whose reach
    passes the rim; ``worst``: the one that would rise highest, ``height_above_rim`` (m) and
    ``launch_speed`` (m/s) of it; ``safe_damping``: the damping (1/s) under which none would.
    The bound ignores neighbours in the way, so it errs on the safe side.
    """

    particles: list[int]
    worst: int | None
    height_above_rim: float
    launch_speed: float
    safe_damping: float

    def __bool__(self) -> bool:
        return bool(self.particles)


EFFECTS: tuple[str, ...] = ("interparticle", "faces", "gravity", "damping", "capillary")


@dataclass(frozen=True)
class RelaxResult:
    """Outcome of :meth:`Simulation.relax`.

    ``reason`` is ``"converged"`` or ``"step_limit"``; ``displacement`` is the largest
    displacement of a particle in the last step (m); ``force_ratio`` the largest unbalanced force
    over the largest pair force (dimensionless).
    """

    converged: bool
    reason: str
    steps: int
    displacement: float
    force_ratio: float


def _float_array(value: Any, name: str, ndim: int) -> npt.NDArray[np.float64]:
    try:
        array = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise TypeError(
            f"{name}: expected an array of numbers, got {type(value).__name__}"
        ) from error
    if array.ndim != ndim or (ndim == 2 and array.shape[1] != 2):
        shape = "(N, 2)" if ndim == 2 else "(N,)"
        raise ValueError(f"{name}: must have shape {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: every value must be finite (SI units, m or N)")
    return array


def _positive_float(value: Any, name: str, unit: str) -> float:
    if isinstance(value, bool):
        raise TypeError(f"{name}: expected a number in {unit}, got a bool")
    number = float(value)
    if not np.isfinite(number) or number <= 0.0:
        raise ValueError(f"{name}: must be a finite value > 0 {unit}, got {value}")
    return number


#: Eq. 9's damping factor in the paper's drying runs, 1/s.
PAPER_DAMPING = 1e5


class Simulation:
    """Explicit DEM run over a specimen.

    Parameters
    ----------
    specimen
        Any object with ``positions`` (N x 2, m), ``radii`` (N, m), ``width`` (m) and ``height``
        (m, the initial water level at the rim), e.g. ``drysusp.Specimen``.
    material
        A :class:`drysusp.Material` (force law, densities).
    effects
        Names of the effects to compute; the others cost nothing. ``"capillary"`` means the drying
        loop supplies per-particle forces through :meth:`set_external_forces`.
    beta
        Time-step factor of Eq. 8, 0 < beta <= 1 (paper: 0.1).
    damping
        Mass-proportional damping factor alpha of Eq. 9, 1/s, used with ``"damping"``; ``"auto"``
        (the default): the paper's 1e5 (:data:`PAPER_DAMPING`), or, where the state's stored
        contact energy could throw particles above the rim at it (a generated specimen touches),
        the least damping under which none can (:meth:`ejection_risk`'s ``safe_damping``). The
        damping used is :attr:`damping`. A drying scene relaxes and dries with its own dampings.
    threads
        Worker threads (``None``: rayon's default). Results are bitwise the same for any count.
    skin
        Verlet skin of the neighbour list, m (``None``: a quarter of the force cutoff).
    time_step_rule
        ``"eq8"`` (paper) or ``"per_particle"`` (2 beta min_i sqrt(m_i / sum_j k_ij)).
    max_time_step
        Upper bound on the time step, s (``None``: none).
    stiffness_guard
        Take at least 2 sqrt(f_p |F_i|) per particle as the stiffness of Eq. 8 (see docs/engine.md).
    travel_limit
        No particle moves more than this fraction of the transition distance per step (0: off).
    ejection_check
        What to do when the stored contact energy could throw particles above the rim at this
        damping (:meth:`ejection_risk`): ``"warn"`` (an :class:`EjectionWarning`, default),
        ``"raise"`` (``ValueError``) or ``"ignore"``.
    """

    def __init__(
        self,
        specimen: Any,
        material: Material,
        effects: Sequence[str] = ("interparticle", "faces", "damping"),
        beta: float = 0.1,
        damping: float | str = "auto",
        threads: int | None = None,
        *,
        skin: float | None = None,
        time_step_rule: str = "eq8",
        max_time_step: float | None = None,
        stiffness_guard: bool = True,
        travel_limit: float = 0.1,
        ejection_check: str = "warn",
    ) -> None:
        for attribute in ("positions", "radii", "width", "height"):
            if not hasattr(specimen, attribute):
                raise TypeError(
                    f"specimen: needs positions (N x 2, m), radii (N, m), width (m) and height (m); "
                    f"{type(specimen).__name__} has no {attribute!r}"
                )
        if not isinstance(material, Material):
            raise TypeError(f"material: expected a drysusp.Material, got {type(material).__name__}")
        if isinstance(effects, str):
            raise TypeError(f"effects: expected a sequence of names, got the string {effects!r}")
        names = list(effects)
        for name in names:
            if not isinstance(name, str):
                raise TypeError(f"effects: every entry must be a name (str), got {name!r}")
        if threads is not None:
            if isinstance(threads, bool):
                raise TypeError("threads: expected an int >= 1 or None, got a bool")
            threads = operator.index(threads)
            if threads < 1:
                raise ValueError(
                    f"threads: must be at least 1 (or None for rayon's default), got {threads}"
                )
        positions = _float_array(specimen.positions, "positions", 2)
        radii = _float_array(specimen.radii, "radii", 1)
        if radii.shape[0] != positions.shape[0]:
            raise ValueError(
                f"radii: must have one radius per position: {positions.shape[0]} positions, {radii.shape[0]} radii"
            )
        auto = isinstance(damping, str) and damping == "auto"
        if not auto and (isinstance(damping, (str, bool)) or not isinstance(damping, (int, float))):
            raise TypeError(f'damping: expected "auto" or a number (1/s), got {damping!r}')

        self._core = _core.Simulation(
            positions,
            radii,
            _positive_float(specimen.width, "width", "m"),
            _positive_float(specimen.height, "height", "m"),
            material,
            names,
            float(beta),
            PAPER_DAMPING if auto else float(damping),
            threads,
            skin=None if skin is None else float(skin),
            time_step_rule=time_step_rule,
            max_time_step=None if max_time_step is None else float(max_time_step),
            stiffness_guard=bool(stiffness_guard),
            travel_limit=float(travel_limit),
        )
        #: The damping factor alpha of Eq. 9 the engine runs with, 1/s.
        self.damping = PAPER_DAMPING if auto else float(damping)
        if auto and "damping" in names:
            safe = self._core.ejection_risk()[4]
            if safe > PAPER_DAMPING:
                self._core.set_damping(safe)
                self.damping = safe
        self.material = material
        if ejection_check not in EJECTION_CHECKS:
            raise ValueError(
                f"ejection_check: must be one of {', '.join(map(repr, EJECTION_CHECKS))}, got {ejection_check!r}"
            )
        if ejection_check != "ignore":
            risk = self.ejection_risk()
            if risk:
                message = (
                    f"damping: {len(risk.particles)} particles could be thrown above the rim by their stored "
                    f"contact energy at damping {self.damping:.3g} 1/s (particle {risk.worst} up to "
                    f"{risk.height_above_rim:.3g} m above it, launched at {risk.launch_speed:.3g} m/s); use "
                    f"damping >= {risk.safe_damping:.3g} 1/s for a first relaxation, or generate the specimen "
                    f"with a larger min_gap (m)"
                )
                if ejection_check == "raise":
                    raise ValueError(message)
                warnings.warn(message, EjectionWarning, stacklevel=2)

    def ejection_risk(self) -> EjectionRisk:
        """The :class:`EjectionRisk` of the current state at this engine's damping."""
        particles, worst, above, speed, safe = self._core.ejection_risk()
        return EjectionRisk(particles, worst, above, speed, safe)

    def step(self, n: int = 1) -> Simulation:
        """Runs ``n`` central-difference steps; returns ``self``."""
        if isinstance(n, bool):
            raise TypeError("n: expected an int >= 0, got a bool")
        n = operator.index(n)
        if n < 0:
            raise ValueError(f"n: must be a number of steps >= 0, got {n}")
        self._core.step(n)
        return self

    def relax(
        self,
        displacement_tolerance: float = 1e-12,
        force_tolerance: float = 1e-2,
        max_steps: int = 200_000,
        force_reference: str = "current",
    ) -> RelaxResult:
        """Relaxes at zero capillary pressure (paper 3.2).

        Stops when the largest displacement per step is below ``displacement_tolerance`` (m) and
        the largest unbalanced force over the largest pair force is below ``force_tolerance``, or
        after ``max_steps`` steps. ``force_reference="initial"`` relates the unbalanced force to
        the largest pair force at the start of the relaxation instead of the current one.
        """
        if isinstance(max_steps, bool):
            raise TypeError("max_steps: expected an int >= 1, got a bool")
        max_steps = operator.index(max_steps)
        if max_steps < 1:
            raise ValueError(f"max_steps: must be at least 1, got {max_steps}")
        r = self._core.relax(
            float(displacement_tolerance), float(force_tolerance), max_steps, force_reference
        )
        return RelaxResult(
            converged=bool(r["converged"]),
            reason=str(r["reason"]),
            steps=int(r["steps"]),
            displacement=float(r["displacement"]),
            force_ratio=float(r["force_ratio"]),
        )

    def set_external_forces(self, forces: npt.ArrayLike) -> None:
        """Per-particle external forces (N x 2, N), held until changed (e.g. capillary forces)."""
        array = _float_array(forces, "external_forces", 2)
        if array.shape[0] != len(self):
            raise ValueError(
                f"external_forces: must have shape ({len(self)}, 2), got {array.shape}"
            )
        self._core.set_external_forces(array)

    def clear_external_forces(self) -> None:
        """Removes the external forces."""
        self._core.clear_external_forces()

    def record_front_evaluation(self) -> None:
        """Counts one water-front construction in :attr:`stats` (used by the drying loop)."""
        self._core.record_front_evaluation()

    def __len__(self) -> int:
        return len(self._core)

    def __repr__(self) -> str:
        return (
            f"Simulation({len(self)} particles, effects={self.effects}, time={self.time:.6g} s, "
            f"dt={self.dt:.6g} s, steps={self.stats['steps']})"
        )

    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Particle centres (N x 2), m; a copy."""
        return self._core.positions

    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """Central-difference velocities v(t - dt/2) (N x 2), m/s; a copy."""
        return self._core.velocities

    @property
    def forces(self) -> npt.NDArray[np.float64]:
        """Resultant non-damping force on each particle at the current positions (N x 2), N; a copy."""
        return self._core.forces

    @property
    def radii(self) -> npt.NDArray[np.float64]:
        """Radii (N,), m."""
        return self._core.radii

    @property
    def masses(self) -> npt.NDArray[np.float64]:
        """Masses of the equivalent spheres (N,), kg."""
        return self._core.masses

    @property
    def ids(self) -> npt.NDArray[np.uint64]:
        """Stable particle ids (N,)."""
        return self._core.ids

    @property
    def time(self) -> float:
        """Simulated (pseudo-)time, s."""
        return self._core.time

    @property
    def dt(self) -> float:
        """The time step the next step takes (Eq. 8 at the current positions), s."""
        return self._core.dt

    @property
    def width(self) -> float:
        """Mold width, m."""
        return self._core.width

    @property
    def height(self) -> float:
        """Initial water level (the rim), m."""
        return self._core.height

    @property
    def effects(self) -> tuple[str, ...]:
        """The effects this run computes."""
        return tuple(self._core.effects)

    @property
    def stats(self) -> dict[str, int]:
        """Counters of the work done: steps, force_computations, pair_evaluations,
        face_evaluations, gravity_evaluations, external_force_applications, neighbor_rebuilds,
        front_evaluations."""
        return self._core.stats

    @property
    def energy(self) -> dict[str, float]:
        """kinetic, potential, dissipated, external_work (J); kinetic + potential + dissipated -
        external_work stays constant."""
        return self._core.energy

    @property
    def max_stiffness(self) -> float:
        """Largest tangent stiffness |dF/da| over interacting pairs and faces, N/m."""
        return self._core.max_stiffness

    @property
    def max_unbalanced_force(self) -> float:
        """Largest resultant non-damping force on a particle, N."""
        return self._core.max_unbalanced_force

    @property
    def max_pair_force(self) -> float:
        """Largest pair force, N."""
        return self._core.max_pair_force

    @property
    def last_step_displacement(self) -> float:
        """Largest displacement of a particle in the last step, m."""
        return self._core.last_step_displacement
