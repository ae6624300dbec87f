"""The :class:`Scene`: a specimen, a material and every option of a drying run, checked once,
the core run built from them, and the metadata that reruns it."""

from __future__ import annotations

import math
import sys
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import _core, scenefile
from ..config import OPTIONS, OUTPUT_DEFAULTS, coerce, options_from_file
from ..materials import Material
from ..results import Run
from ..specimen import Specimen
from .options import (
    _DEFAULTS,
    DEFAULT_CHECKPOINT_EVERY_S,
    DEFAULT_EVAPORATION_RATE,
    DEFAULT_RECORD_AT,
    DEFAULT_REWET_RATE,
    _curing_from_table,
    _optional_interval,
)

#: The scene's default options, defined once in the Rust core (``_core.scene_defaults``).
from .runner import run_scene


class Scene:
    """A drying scene. Build it with :meth:`drying`, :meth:`from_file` or :meth:`default`."""

    def __init__(
        self,
        specimen: Specimen,
        material: Material,
        options: dict[str, Any],
        config: dict[str, Any] | None = None,
    ) -> None:
        self.specimen = specimen
        self.material = material
        self.options = options
        self.config = config

    @classmethod
    def drying(
        cls,
        specimen: Specimen,
        material: Material,
        p_max: float = _DEFAULTS["p_max"],
        rate: float = _DEFAULTS["rate"],
        record_at: Sequence[float] = DEFAULT_RECORD_AT,
        front_update: str = _DEFAULTS["front_update"],
        *,
        front_every_k_steps: int = _DEFAULTS["front_every_k_steps"],
        front_displacement: float = _DEFAULTS["front_displacement"],
        capillary_forces: str = _DEFAULTS["capillary_forces"],
        curve_every: float = _DEFAULTS["curve_every"],
        beta: float = _DEFAULTS["beta"],
        damping: float = _DEFAULTS["damping"],
        threads: int | None = None,
        gravity: bool = _DEFAULTS["gravity"],
        skin: float | None = None,
        time_step_rule: str = _DEFAULTS["time_step_rule"],
        relax_max_steps: int = _DEFAULTS["relax_max_steps"],
        relax_damping: float = _DEFAULTS["relax_damping"],
        relax_beta: float = _DEFAULTS["relax_beta"],
        relax_displacement_tolerance: float = _DEFAULTS["relax_displacement_tolerance"],
        relax_force_tolerance: float = _DEFAULTS["relax_force_tolerance"],
        relax_force_reference: str = _DEFAULTS["relax_force_reference"],
        control: str = _DEFAULTS["control"],
        evaporation_rate: float = DEFAULT_EVAPORATION_RATE,
        time_acceleration: float | str = _DEFAULTS["time_acceleration"],
        curing: dict[str, float] | None = None,
        time_max: float | None = None,
        relax_method: str = _DEFAULTS["relax_method"],
        solver: str = _DEFAULTS["solver"],
        implicit_increment: float = _DEFAULTS["implicit_increment"],
        implicit_adaptive: bool = _DEFAULTS["implicit_adaptive"],
        implicit_max_increment: float = _DEFAULTS["implicit_max_increment"],
        implicit_min_increment: float = _DEFAULTS["implicit_min_increment"],
        implicit_displacement_tolerance: float = _DEFAULTS["implicit_displacement_tolerance"],
        implicit_force_tolerance: float = _DEFAULTS["implicit_force_tolerance"],
        implicit_max_iterations: int = _DEFAULTS["implicit_max_iterations"],
        implicit_stiffness: str = _DEFAULTS["implicit_stiffness"],
        implicit_line_search: bool = _DEFAULTS["implicit_line_search"],
        implicit_linear_solver: str = _DEFAULTS["implicit_linear_solver"],
        implicit_force_reference: str = _DEFAULTS["implicit_force_reference"],
        implicit_displacement_floor: float = _DEFAULTS["implicit_displacement_floor"],
        implicit_fallback: str = _DEFAULTS["implicit_fallback"],
        implicit_fallback_steps: int = _DEFAULTS["implicit_fallback_steps"],
        checkpoint_every_s: float | None = DEFAULT_CHECKPOINT_EVERY_S,
        checkpoint_every_steps: int | None = None,
        movie_every_pa: float | None = None,
    ) -> Scene:
        """The drying simulation of the paper.

        ``p_max`` Pa; ``rate`` Pa/s of pseudo time (paper: 1e5 kPa/s = 1e8 Pa/s); ``record_at``
        pressures (Pa) for snapshots; ``front_update`` "every_step" (reference),
        "every_k_steps" (``front_every_k_steps``) or "displacement" (rebuild when a particle
        moved ``front_displacement`` m or the pressure rose 1 % since the last front);
        ``capillary_forces`` "balanced" (2D line loads scaled by one depth per water body: every
        closed water body balances; default), "full" or "pressure_only" (the per-arc spherical
        caps, docs/model.md); ``curve_every`` Pa between curve rows;
        ``beta`` (Eq. 8), ``damping`` alpha 1/s (Eq. 9), ``threads`` (None = all cores);
        ``gravity``: the buoyant weight of each particle (paper 2.2; on by default, as in the
        paper's force list; docs/reproduction.md says what it changes);
        ``skin`` Verlet skin, m (None: 0.25 x the force cutoff in the relaxation, 0.5 x in the
        drying; it changes the work, never the numbers);
        relaxation: ``relax_damping`` alpha (1/s) of the relaxation only (heavier than the drying
        damping so that touching particles of the generator do not fly apart), ``relax_beta``
        its Eq. 8 beta (0.2: the overdamped relaxation takes half the steps of 0.1), tolerances:
        displacement per step (m) and unbalanced / largest pair force,
        the latter taken "initial" (at the start of relaxation) or "current"; ``relax_method``
        "damped" (the damped dynamics), "fire" (FIRE, docs/implicit.md) or "damped_then_fire" (the
        default: damped, and FIRE from the 50 000th step if not converged by then), same criteria.
        ``solver`` "explicit" (the pressure ramp of the DEM engine) or "implicit" (pressure steps,
        each solved to equilibrium by the secant truss of paper 2.3, docs/implicit.md):
        ``implicit_increment`` Pa per step (the first one if ``implicit_adaptive``; adaptive steps
        grow up to ``implicit_max_increment`` Pa and a failed step is retried with half the
        increment down to ``implicit_min_increment`` Pa), the two convergence criteria
        ``implicit_displacement_tolerance`` (last / first iteration's largest displacement) and
        ``implicit_force_tolerance`` (largest unbalanced / largest member force),
        ``implicit_max_iterations`` per attempt, ``implicit_stiffness`` "secant" or "tangent",
        ``implicit_line_search``, ``implicit_linear_solver`` "cg" or "cholesky",
        Output (no effect on the numbers, docs/restart.md): with a results directory the run writes
        a restart file every ``checkpoint_every_s`` wall seconds (default 10; None or 0: never)
        and/or every ``checkpoint_every_steps`` steps; ``movie_every_pa`` records a movie frame
        each time the pressure has risen by that many Pa (None: no movie).
        ``implicit_force_reference`` "initial" (the largest member force at least that when
        drying began) or "current" (the paper's), ``implicit_displacement_floor`` m (a last
        displacement below it meets the displacement criterion too), ``implicit_fallback``
        "fire" (a step the truss iteration cannot solve in ``implicit_max_iterations`` is solved
        by FIRE on the truss, at most ``implicit_fallback_steps`` steps, before the increment is
        halved) or "none" (the paper's: only the halving).
        Programme: ``control`` "pressure" (the ramp, the paper's scheme) or "evaporation" (water
        leaves at ``evaporation_rate`` kg/m^2 per real second and the pressure is whatever the
        front needs to hold the rest; ``rate`` then only sets the time scale); ``time_acceleration``
        real seconds per pseudo second (real time = pseudo time x it; under evaporation the water
        leaves at evaporation_rate x it per pseudo second), or "auto" (the default): under
        evaporation control the scale at which the run takes the pseudo time the ramp at ``rate``
        takes to 40 kPa (``_core.auto_time_acceleration``, docs/drying.md), else 1; ``curing`` ``{"threshold": Pa, "rewet_to": Pa}`` (with ``"relative_to_entry": True`` both are
        fractions of the pressure at which the current front's widest throat would let air in)
        (and optionally ``"rewet_rate"`` kg/m^2/s, default 1e-4) rewets the surface whenever the
        pressure reaches the threshold, adding water at that rate until the pressure is down to
        ``rewet_to`` (evaporation control, needs ``time_max``); ``time_max`` real seconds after which the run ends.
        """
        if curing is not None:
            if not isinstance(curing, dict) or not {"threshold", "rewet_to"} <= set(curing) <= {
                "threshold",
                "rewet_to",
                "rewet_rate",
                "relative_to_entry",
            }:
                raise ValueError(
                    f"curing: expected a dict with keys 'threshold', 'rewet_to' (Pa, or fractions of "
                    f"the entry pressure with 'relative_to_entry': True) and optionally "
                    f"'rewet_rate' (kg/m^2/s), got {curing!r}"
                )
            relative = curing.get("relative_to_entry", False)
            if not isinstance(relative, bool):
                raise ValueError(
                    f"curing: 'relative_to_entry' must be True or False, got {relative!r}"
                )
            curing = {
                "rewet_rate": DEFAULT_REWET_RATE,
                **{k: float(v) for k, v in curing.items() if k != "relative_to_entry"},
                "relative_to_entry": relative,
            }
        if not isinstance(specimen, Specimen):
            raise TypeError(f"specimen: expected a drysusp.Specimen, got {type(specimen).__name__}")
        if not isinstance(material, Material):
            raise TypeError(f"material: expected a drysusp.Material, got {type(material).__name__}")
        record = np.asarray(record_at, dtype=np.float64).ravel()
        if not np.all(np.isfinite(record)) or np.any(record < 0):
            raise ValueError("record_at: pressures must be finite and >= 0 Pa")
        for name, value in (("p_max", p_max), ("rate", rate), ("curve_every", curve_every)):
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
                or value <= 0
            ):
                raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
        checkpoint_every_s = _optional_interval("checkpoint_every_s", checkpoint_every_s, "wall s")
        movie_every_pa = _optional_interval("movie_every_pa", movie_every_pa, "Pa")
        if checkpoint_every_steps is not None and (
            isinstance(checkpoint_every_steps, bool)
            or not isinstance(checkpoint_every_steps, int)
            or checkpoint_every_steps < 0
        ):
            raise ValueError(
                f"checkpoint_every_steps: must be None or an integer >= 0 (0 = off), got {checkpoint_every_steps!r}"
            )
        if threads is not None and (
            isinstance(threads, bool) or not isinstance(threads, int) or threads < 1
        ):
            raise ValueError(f"threads: must be None or an integer >= 1, got {threads!r}")
        # Every keyword of this method under its option name (drysusp.config.OPTIONS), in its kind.
        given = locals()
        options = {o.name: coerce(o, given[o.name]) for o in OPTIONS}
        options["record_at"] = [float(p) for p in sorted(record)]
        options["curing"] = curing
        options["checkpoint_every_steps"] = checkpoint_every_steps or None
        scene = cls(specimen, material, options)
        scene._core_run()  # validates every option in the core before any work starts
        scene._warn_if_costly()
        return scene

    @classmethod
    def from_config(cls, config: dict[str, Any]) -> Scene:
        """A scene from a validated scene table (see :mod:`drysusp.scenefile`)."""
        spec_cfg, mat_cfg = config["specimen"], dict(config["material"])
        preset = mat_cfg.pop("preset")
        material = Material.preset(preset, **mat_cfg)
        specimen = Specimen.generate(
            spec_cfg["width_m"],
            spec_cfg["height_m"],
            spec_cfg["psd"],
            spec_cfg["content"],
            spec_cfg["film_m"],
            spec_cfg["seed"],
            min_gap=spec_cfg["min_gap_m"],
        )
        scene = cls.drying(
            specimen,
            material,
            **options_from_file(config),
            curing=_curing_from_table(config["curing"]),
        )
        scene.config = config
        return scene

    @classmethod
    def from_file(cls, path: str) -> Scene:
        """A scene from a TOML scene file (see :mod:`drysusp.scenefile`)."""
        return cls.from_config(scenefile.load(path))

    @classmethod
    def default(cls, quick: bool = False) -> Scene:
        """The paper's Fig. 4 case (or its small ``quick`` version)."""
        return cls.from_config(scenefile.default(quick=quick))

    def _relax_arguments(self) -> tuple[Any, ...]:
        """The relaxation options in the order the core's ``relax`` takes them."""
        o = self.options
        return (
            o["relax_max_steps"],
            o["relax_displacement_tolerance"],
            o["relax_force_tolerance"],
            o["relax_force_reference"],
            o["relax_method"],
        )

    def _core_run(self) -> Any:
        # The core takes the options under the same names; the output options are files only.
        o = self.options
        options = {k: v for k, v in o.items() if k not in OUTPUT_DEFAULTS}
        return _core.DryingRun(
            self.specimen.positions,
            self.specimen.radii,
            self.specimen.width,
            self.specimen.height,
            self.specimen.film,
            self.material,
            options,
        )

    def time_scale(self) -> float:
        """The time scale the run takes, real s per pseudo s (``time_acceleration``, "auto"
        resolved by the core)."""
        given = self.options["time_acceleration"]
        return self._time_scale(None if given == "auto" else float(given))

    def _time_scale(self, given: float | None) -> float:
        # The core resolves the scale (None: "auto") from the specimen and the rates.
        o = self.options
        return _core.time_acceleration(
            given,
            o["control"],
            self.specimen.height,
            self.specimen.film,
            self.material.density_water,
            o["evaporation_rate"],
            o["rate"],
        )

    def _warn_if_costly(self) -> None:
        """Warns when evaporation control at the given time scale would take far more steps than
        the pressure ramp (a run of days at time_acceleration = 1)."""
        o = self.options
        if o["control"] != "evaporation" or o["time_acceleration"] == "auto":
            return
        auto = self._time_scale(None)
        factor = auto / float(o["time_acceleration"])
        if factor > _core.COSTLY_TIME_SCALE_FACTOR:
            warnings.warn(
                f"time_acceleration: {o['time_acceleration']:g} real s per pseudo s makes this "
                f"evaporation-controlled run take about {factor:.3g} times the steps of the pressure "
                f'ramp; time_acceleration="auto" (here {auto:.3g}) gives the ramp\'s cost',
                stacklevel=3,
            )

    def metadata(self) -> dict[str, Any]:
        """Every parameter needed to rerun, under its Material / Specimen / scene name."""
        spec = self.specimen
        return {
            "drysusp_version": _core.__version__,
            "python": sys.version.split()[0],
            "numpy": np.__version__,
            "material": self.material.to_dict(),
            "specimen": {
                "width": spec.width,
                "height": spec.height,
                "film": spec.film,
                "seed": spec.seed,
                "particles": len(spec.radii),
                "content": float(spec.content),
                "psd": getattr(spec.psd, "name", None) if spec.psd is not None else None,
            },
            "scene": {**self.options, "time_acceleration_used": self.time_scale()},
            "scene_file": self.config,
            "units": {
                "length": "m",
                "pressure": "Pa",
                "rate": "Pa/s",
                "time": "s",
                "water_loss": "kg/m^2",
                "evaporation_rate": "kg/m^2/s",
                "time_acceleration": "real s per pseudo s",
            },
        }

    def run(
        self,
        progress: bool = True,
        out: str | None = None,
        chunk_steps: int = 500,
        resume: bool = False,
    ) -> Run:
        """Relaxes, then dries until the end event; returns the :class:`Run` (see
        :func:`drysusp.scene.runner.run_scene`, which does it)."""
        return run_scene(self, progress, out, chunk_steps, resume)
