"""Scenes: a specimen, a material and a loading programme, run end to end.

``Scene.drying(...)`` describes the paper's drying simulation (sections 2.1, 2.3): relaxation at
zero capillary pressure, then a pressure ramp on a pseudo-time scale during which the water front
and its capillary forces follow the particles, until air reaches the mold bottom or ``p_max``.
``scene.run()`` returns a :class:`drysusp.results.Run`; with ``out=`` it writes the results
directory as it goes. All values SI: Pa, Pa/s, m, s.
"""

from __future__ import annotations

import json
import math
import pathlib
import sys
import time
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _core, scenefile
from .materials import Material
from .results import Curve, Events, Run, RunWriter, Snapshots
from .specimen import Specimen

#: The scene's default options, defined once in the Rust core (``_core.scene_defaults``).
_DEFAULTS = _core.scene_defaults()
DEFAULT_RECORD_AT = tuple(_DEFAULTS["record_at"])
FRONT_UPDATES = ("every_step", "every_k_steps", "displacement")
CAPILLARY_FORCES = ("balanced", "full", "pressure_only")
CONTROLS = ("pressure", "evaporation")
#: 0.5 kg/m^2/h in kg/m^2/s, a typical laboratory drying rate.
DEFAULT_EVAPORATION_RATE = _DEFAULTS["evaporation_rate"]
#: Water added while rewetting, kg/m^2/s (fogging: a few seconds bring the pressure down).
DEFAULT_REWET_RATE = _DEFAULTS["curing_rewet_rate"]
RELAX_METHODS = ("damped", "fire", "damped_then_fire")
#: Default wall time between two restart files, s.
DEFAULT_CHECKPOINT_EVERY_S = 10.0
#: Steps per relaxation call between two chances to write a restart file.
RELAX_BUDGET = 2000
#: Scene options that change no number: a run may resume with other values.
OUTPUT_OPTIONS = ("threads", "checkpoint_every_s", "checkpoint_every_steps", "movie_every_pa")
SOLVERS = ("explicit", "implicit")


def unrelaxed_message(report: dict[str, Any]) -> str:
    """What a relaxation that stopped unconverged means for the run that follows it."""
    nan = float("nan")
    return (
        f"relaxation: not converged ({report.get('outcome')} after {report.get('steps')} steps, "
        f"force ratio {report.get('force_ratio', nan):.2e} against "
        f"{report.get('force_tolerance', nan):.0e}, last displacement "
        f"{report.get('displacement', nan):.2e} m against "
        f"{report.get('displacement_tolerance', nan):.0e} m): the drying starts from a state "
        "that is not relaxed; raise relax_max_steps or use relax_method='fire'"
    )


def _curing_from_table(table: dict[str, Any]) -> dict[str, Any] | None:
    """The ``curing`` option from a scene file's ``[curing]`` table: the thresholds in Pa, or,
    where ``threshold_of_entry`` is set (> 0), as fractions of the front's next entry pressure."""
    if not table["enabled"]:
        return None
    relative = table["threshold_of_entry"] > 0
    return {
        "threshold": table["threshold_of_entry"] if relative else table["threshold_Pa"],
        "rewet_to": table["rewet_to_of_entry"] if relative else table["rewet_to_Pa"],
        "rewet_rate": table["rewet_rate_kg_per_m2_s"],
        "relative_to_entry": relative,
    }


def _time_acceleration(value: Any) -> float | str:
    """``time_acceleration`` as the scene keeps it: "auto" or a number (real s per pseudo s)."""
    if value is None or value == "auto":
        return "auto"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(
            f'time_acceleration: expected "auto" or a number (real s per pseudo s), got {value!r}'
        )
    return float(value)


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
        if control not in CONTROLS:
            raise ValueError(
                f"control: must be one of {', '.join(map(repr, CONTROLS))}, got {control!r}"
            )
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
        if capillary_forces not in CAPILLARY_FORCES:
            raise ValueError(
                f"capillary_forces: must be one of {', '.join(map(repr, CAPILLARY_FORCES))}, got {capillary_forces!r}"
            )
        if solver not in SOLVERS:
            raise ValueError(f"solver: must be one of {SOLVERS}, got {solver!r}")
        if relax_method not in RELAX_METHODS:
            raise ValueError(f"relax_method: must be one of {RELAX_METHODS}, got {relax_method!r}")
        if front_update not in FRONT_UPDATES:
            raise ValueError(f"front_update: must be one of {FRONT_UPDATES}, got {front_update!r}")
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
        options = dict(
            p_max=float(p_max),
            rate=float(rate),
            record_at=[float(p) for p in sorted(record)],
            front_update=front_update,
            front_every_k_steps=int(front_every_k_steps),
            front_displacement=float(front_displacement),
            capillary_forces=capillary_forces,
            curve_every=float(curve_every),
            beta=float(beta),
            damping=float(damping),
            threads=threads,
            gravity=bool(gravity),
            skin=None if skin is None else float(skin),
            time_step_rule=time_step_rule,
            relax_max_steps=int(relax_max_steps),
            relax_damping=float(relax_damping),
            relax_beta=float(relax_beta),
            relax_displacement_tolerance=float(relax_displacement_tolerance),
            relax_force_tolerance=float(relax_force_tolerance),
            relax_force_reference=relax_force_reference,
            control=control,
            evaporation_rate=float(evaporation_rate),
            time_acceleration=_time_acceleration(time_acceleration),
            curing=curing,
            time_max=None if time_max is None else float(time_max),
            relax_method=relax_method,
            solver=solver,
            implicit_increment=float(implicit_increment),
            implicit_adaptive=bool(implicit_adaptive),
            implicit_max_increment=float(implicit_max_increment),
            implicit_min_increment=float(implicit_min_increment),
            implicit_displacement_tolerance=float(implicit_displacement_tolerance),
            implicit_force_tolerance=float(implicit_force_tolerance),
            implicit_max_iterations=int(implicit_max_iterations),
            implicit_stiffness=implicit_stiffness,
            implicit_line_search=bool(implicit_line_search),
            implicit_linear_solver=implicit_linear_solver,
            implicit_force_reference=implicit_force_reference,
            implicit_displacement_floor=float(implicit_displacement_floor),
            implicit_fallback=implicit_fallback,
            implicit_fallback_steps=int(implicit_fallback_steps),
            checkpoint_every_s=checkpoint_every_s,
            checkpoint_every_steps=checkpoint_every_steps or None,
            movie_every_pa=movie_every_pa,
        )
        scene = cls(specimen, material, options)
        scene._core_run()  # validates every option in the core before any work starts
        scene._warn_if_costly()
        return scene

    @classmethod
    def from_config(cls, config: dict[str, Any]) -> Scene:
        """A scene from a validated scene table (see :mod:`drysusp.scenefile`)."""
        spec_cfg, mat_cfg = config["specimen"], dict(config["material"])
        solver, relax, dry = config["solver"], config["relaxation"], config["drying"]
        implicit = config["implicit"]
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
            p_max=dry["p_max_Pa"],
            rate=dry["rate_Pa_per_s"],
            record_at=dry["record_at_Pa"],
            front_update=dry["front_update"],
            front_every_k_steps=dry["front_every_k_steps"],
            front_displacement=dry["front_displacement_m"],
            capillary_forces=dry["capillary_forces"],
            curve_every=dry["curve_every_Pa"],
            beta=solver["beta"],
            damping=solver["damping_per_s"],
            threads=solver["threads"] or None,
            gravity=solver["gravity"],
            relax_max_steps=relax["max_steps"],
            relax_damping=relax["damping_per_s"],
            relax_beta=relax["beta"],
            relax_displacement_tolerance=relax["displacement_tolerance_m"],
            relax_force_tolerance=relax["force_tolerance"],
            control=dry["control"],
            evaporation_rate=dry["evaporation_rate_kg_per_m2_s"],
            time_acceleration=dry["time_acceleration"],
            time_max=dry["time_max_s"] or None,
            curing=_curing_from_table(config["curing"]),
            relax_method=relax["method"],
            solver=solver["scheme"],
            implicit_increment=implicit["increment_Pa"],
            implicit_adaptive=implicit["adaptive"],
            implicit_max_increment=implicit["max_increment_Pa"],
            implicit_min_increment=implicit["min_increment_Pa"],
            implicit_displacement_tolerance=implicit["displacement_tolerance"],
            implicit_force_tolerance=implicit["force_tolerance"],
            implicit_max_iterations=implicit["max_iterations"],
            implicit_stiffness=implicit["stiffness"],
            implicit_line_search=implicit["line_search"],
            implicit_linear_solver=implicit["linear_solver"],
            implicit_force_reference=implicit["force_reference"],
            implicit_displacement_floor=implicit["displacement_floor_m"],
            implicit_fallback=implicit["fallback"],
            implicit_fallback_steps=implicit["fallback_steps"],
            checkpoint_every_s=config["output"]["checkpoint_every_s"],
            checkpoint_every_steps=config["output"]["checkpoint_every_steps"],
            movie_every_pa=config["output"]["movie_every_Pa"],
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
        o = self.options
        effects = ["interparticle", "faces", "damping", "capillary"] + (
            ["gravity"] if o["gravity"] else []
        )
        return _core.DryingRun(
            self.specimen.positions,
            self.specimen.radii,
            self.specimen.width,
            self.specimen.height,
            self.specimen.film,
            self.material,
            effects=effects,
            beta=o["beta"],
            damping=o["damping"],
            threads=o["threads"],
            skin=o["skin"],
            time_step_rule=o["time_step_rule"],
            relax_damping=o["relax_damping"],
            relax_beta=o["relax_beta"],
            rate=o["rate"],
            p_max=o["p_max"],
            front_update=o["front_update"],
            front_every_k_steps=o["front_every_k_steps"],
            front_displacement=o["front_displacement"],
            capillary_forces=o["capillary_forces"],
            curve_every=o["curve_every"],
            record_at=o["record_at"],
            control=o["control"],
            evaporation_rate=o["evaporation_rate"],
            time_acceleration=None if o["time_acceleration"] == "auto" else o["time_acceleration"],
            curing=None
            if o["curing"] is None
            else (
                o["curing"]["threshold"],
                o["curing"]["rewet_to"],
                o["curing"]["rewet_rate"],
                o["curing"].get("relative_to_entry", False),
            ),
            time_max=o["time_max"],
            solver=o["solver"],
            implicit_increment=o["implicit_increment"],
            implicit_adaptive=o["implicit_adaptive"],
            implicit_max_increment=o["implicit_max_increment"],
            implicit_min_increment=o["implicit_min_increment"],
            implicit_displacement_tolerance=o["implicit_displacement_tolerance"],
            implicit_force_tolerance=o["implicit_force_tolerance"],
            implicit_max_iterations=o["implicit_max_iterations"],
            implicit_stiffness=o["implicit_stiffness"],
            implicit_line_search=o["implicit_line_search"],
            implicit_linear_solver=o["implicit_linear_solver"],
            implicit_force_reference=o["implicit_force_reference"],
            implicit_displacement_floor=o["implicit_displacement_floor"],
            implicit_fallback=o["implicit_fallback"],
            implicit_fallback_steps=o["implicit_fallback_steps"],
            movie_every=o["movie_every_pa"],
        )

    def time_scale(self) -> float:
        """The time scale the run takes, real s per pseudo s (``time_acceleration``, "auto"
        resolved by the core)."""
        o = self.options
        given = o["time_acceleration"]
        return _core.time_acceleration(
            None if given == "auto" else float(given),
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
        auto = _core.time_acceleration(
            None,
            "evaporation",
            self.specimen.height,
            self.specimen.film,
            self.material.density_water,
            o["evaporation_rate"],
            o["rate"],
        )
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
        """Relaxes, then dries until the end event; returns the :class:`Run`.

        With ``out`` the results directory is written as the run goes, with a restart file
        (``restart.bin``, see ``checkpoint_every_s``) that ``resume=True`` continues from: the
        resumed run's curve and final state equal those of a run never stopped, bit for bit
        (docs/restart.md). ``resume`` needs ``out`` holding a restart file of this scene (else
        ``FileNotFoundError`` or ``ValueError`` naming the file). Ctrl-C stops cleanly after the
        current chunk of steps: the partial run is returned (and saved) with
        ``metadata["status"] == "interrupted"``. A numerical failure raises
        ``drysusp.SimulationError`` after the partial record has been saved.
        """
        if resume and out is None:
            raise ValueError("resume: needs out, the results directory holding the restart file")
        core = self._core_run()
        metadata = self.metadata()
        rows: list[np.ndarray] = []
        snapshots = Snapshots()
        note: dict[str, Any] | None = None
        if resume:
            assert out is not None
            note = self._restore(core, pathlib.Path(out))
            metadata["resumed"] = int(note.get("resumed", 0)) + 1
        writer = RunWriter(out, metadata, resume=note) if out is not None else None
        if writer is not None and note is not None:
            kept = writer.kept_curve()
            if len(kept):
                rows.append(kept)
            for snapshot in writer.kept_snapshots():
                snapshots.append(snapshot)
        if writer is not None and self.options["movie_every_pa"] is not None:
            writer.start_movie(self.specimen.radii, self.specimen.width, self.specimen.height)
        checkpoints = (
            _Checkpoints(self.options["checkpoint_every_s"], self.options["checkpoint_every_steps"])
            if writer is not None and self.options["solver"] != "implicit"
            else None
        )
        bar = _Progress(enabled=progress, p_max=self.options.get("p_max"))
        started = time.perf_counter()
        earlier_wall = float(note["wall_time_s"]) if note is not None else 0.0
        status = "running"
        relax_report: dict[str, Any] | None = note.get("relaxation") if note is not None else None

        def checkpoint(steps: int) -> None:
            assert writer is not None and checkpoints is not None
            began = time.perf_counter()
            self._collect(core, rows, snapshots, writer)
            state: dict[str, Any] = dict(writer.counts())
            state.update(
                relaxation=relax_report,
                wall_time_s=earlier_wall + time.perf_counter() - started,
                options=_physics_options(self.options),
                resumed=metadata.get("resumed", 0),
            )
            data = core.checkpoint(json.dumps(state))
            writer.write_restart(data)
            checkpoints.done(steps, time.perf_counter() - began, len(data))

        try:
            if core.stage == "relaxing":
                while relax_report is None:
                    steps = core.stats["steps"]
                    budget = checkpoints.budget(RELAX_BUDGET, steps) if checkpoints else None
                    relax_report = core.relax(
                        *self._relax_arguments(),
                        progress=lambda state: bar.relaxing(
                            state["steps"], state["max_steps"], time.perf_counter() - started, state
                        ),
                        budget=budget,
                    )
                    if (
                        relax_report is None
                        and checkpoints is not None
                        and checkpoints.due(core.stats["steps"])
                    ):
                        checkpoint(core.stats["steps"])
                bar.note(
                    f"relaxation: {relax_report['outcome']} after {relax_report['steps']} steps "
                    f"(displacement {relax_report['displacement']:.2e} m, "
                    f"force ratio {relax_report['force_ratio']:.2e})"
                )
                if relax_report["outcome"] != "converged":
                    warnings.warn(unrelaxed_message(relax_report), stacklevel=2)
                core.start_drying()
            assert relax_report is not None
            relax_steps = int(relax_report["steps"])
            drying_started = time.perf_counter()
            finished = False
            while not finished:
                budget = (
                    checkpoints.budget(chunk_steps, relax_steps + core.steps)
                    if checkpoints
                    else chunk_steps
                )
                finished = core.advance(budget)
                self._collect(core, rows, snapshots, writer)
                bar.update(
                    core.pressure,
                    rows[-1][-1, 1] if rows else 0.0,
                    core.steps,
                    time.perf_counter() - drying_started,
                )
                if (
                    not finished
                    and checkpoints is not None
                    and checkpoints.due(relax_steps + core.steps)
                ):
                    checkpoint(relax_steps + core.steps)
            status = "finished"
        except KeyboardInterrupt:
            status = "interrupted"
        except Exception:
            status = "failed"
            raise
        finally:
            self._collect(core, rows, snapshots, writer)
            bar.close()
            events = Events(**core.events())
            metadata.update(
                status=status,
                wall_time_s=earlier_wall + time.perf_counter() - started,
                relaxation=relax_report,
                stats=core.stats,
            )
            # Truss iterations and FIRE fallback steps of each converged pressure step of the
            # implicit scheme.
            extra = (
                {
                    "implicit_iterations": core.implicit_iterations,
                    "implicit_fire_steps": core.implicit_fire_steps,
                }
                if self.options["solver"] == "implicit"
                else {}
            )
            metadata.update(extra)
            if checkpoints is not None:
                extra["checkpoints"] = checkpoints.report()
                metadata.update(extra)
            if writer is not None:
                writer.set_events(events)
                if status in ("finished", "failed"):
                    writer.remove_restart()  # nothing left to resume
                writer.finish(
                    status,
                    wall_time_s=metadata["wall_time_s"],
                    relaxation=relax_report,
                    stats=core.stats,
                    **extra,
                )
        curve_rows = np.concatenate(rows) if rows else np.zeros((0, len(_curve_columns())))
        curve = Curve.from_columns(
            {name: curve_rows[:, i] for i, (name, _) in enumerate(_curve_columns())}
        )
        return Run(curve, snapshots, events, metadata)

    def _restore(self, core: Any, out: pathlib.Path) -> dict[str, Any]:
        """Puts ``core`` into the state of ``out``'s restart file; returns the file's note."""
        from .io import RESTART_FILE, ResultsError

        path = out / RESTART_FILE
        try:
            data = path.read_bytes()
        except FileNotFoundError as exc:
            raise FileNotFoundError(
                f"resume: no restart file {str(path)!r} (the run finished, or never wrote one)"
            ) from exc
        try:
            note = json.loads(core.restore(data))
        except ValueError as exc:
            raise ResultsError(f"{path}: cannot resume from it: {exc}") from exc
        saved = note.get("options", {})
        now = _physics_options(self.options)
        differ = sorted(k for k in set(saved) | set(now) if saved.get(k) != now.get(k))
        if differ:
            raise ResultsError(
                f"{path}: written by a run with other settings ({', '.join(differ)} differ)"
            )
        return note

    @staticmethod
    def _collect(
        core: Any, rows: list[np.ndarray], snapshots: Snapshots, writer: RunWriter | None
    ) -> None:
        new_rows = core.take_rows()
        if len(new_rows):
            rows.append(new_rows)
            if writer is not None:
                writer.append_curve(new_rows)
        for snapshot in core.take_snapshots():
            snapshots.append(snapshot)
            if writer is not None:
                writer.add_snapshot(snapshot)
        frames = core.take_frames()
        if writer is not None:
            for frame in frames:
                writer.add_frame(frame)
            writer.set_events(Events(**core.events()))


def resume_config(directory: str | pathlib.Path) -> dict[str, Any]:
    """The scene table of the run in ``directory`` (its ``metadata.json``), for resuming it."""
    from . import io

    path = pathlib.Path(directory) / "metadata.json"
    try:
        metadata = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise FileNotFoundError(
            f"resume: {str(path)!r} not found: {str(directory)!r} is not a results directory"
        ) from exc
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise io.ResultsError(f"{path}: corrupt: {exc}") from exc
    config = metadata.get("scene_file") if isinstance(metadata, dict) else None
    if not isinstance(config, dict):
        raise io.ResultsError(
            f"{path}: the run was not built from a scene file; resume it with "
            "Scene.run(out=..., resume=True) and the same scene"
        )
    return scenefile.validate(config)


def resume(
    directory: str | pathlib.Path,
    progress: bool = True,
    checkpoint_every_s: float | None = None,
    checkpoint_every_steps: int | None = None,
    movie_every_pa: float | None = None,
) -> Run:
    """Continues the stopped run in ``directory`` from its restart file; returns the whole
    :class:`Run`, equal bit for bit to one never stopped (docs/restart.md).

    The scene is the one the run's ``metadata.json`` stores (a run built from a scene file or
    table; for another, use ``Scene.run(out=directory, resume=True)`` with the same scene). The
    output settings may be changed (None: those of the stopped run).
    """
    config = resume_config(directory)
    output = config.setdefault("output", {})
    for key, value in (
        ("checkpoint_every_s", checkpoint_every_s),
        ("checkpoint_every_steps", checkpoint_every_steps),
        ("movie_every_Pa", movie_every_pa),
    ):
        if value is not None:
            output[key] = value
    scene = Scene.from_config(scenefile.validate(config))
    return scene.run(progress=progress, out=str(directory), resume=True)


def _physics_options(options: dict[str, Any]) -> dict[str, Any]:
    """The options that decide the numbers, as JSON would return them."""
    kept = {k: v for k, v in options.items() if k not in OUTPUT_OPTIONS}
    return dict(json.loads(json.dumps(kept)))


def _optional_interval(name: str, value: Any, unit: str) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
        raise ValueError(
            f"{name}: must be None or a finite number >= 0 {unit} (0 = off), got {value!r}"
        )
    if not math.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return float(value) if value > 0 else None


class _Checkpoints:
    """When restart files are due: every ``every_s`` wall seconds and/or ``every_steps`` steps."""

    def __init__(self, every_s: float | None, every_steps: int | None) -> None:
        self.every_s = every_s
        self.every_steps = every_steps
        self.last_time = time.perf_counter()
        self.last_steps: int | None = None
        self.written = 0
        self.seconds = 0.0
        self.size = 0

    def budget(self, chunk: int, steps: int) -> int:
        """Steps to the next chunk boundary, stopping at the next multiple of ``every_steps``."""
        if self.every_steps is None:
            return chunk
        return max(1, min(chunk, self.every_steps - steps % self.every_steps))

    def due(self, steps: int) -> bool:
        if (
            self.every_steps is not None
            and steps % self.every_steps == 0
            and steps != self.last_steps
        ):
            return True
        return self.every_s is not None and time.perf_counter() - self.last_time >= self.every_s

    def done(self, steps: int, seconds: float, size: int) -> None:
        self.last_time = time.perf_counter()
        self.last_steps = steps
        self.written += 1
        self.seconds += seconds
        self.size = max(self.size, size)

    def report(self) -> dict[str, Any]:
        """For the metadata: restart files written, wall seconds spent on them, largest bytes."""
        return {"written": self.written, "wall_time_s": self.seconds, "largest_bytes": self.size}


def _curve_columns() -> tuple[tuple[str, str], ...]:
    from .io import CURVE_COLUMNS

    return CURVE_COLUMNS


class _Progress:
    """Progress on stderr, updated once per chunk of Rust work.

    On a terminal a bar per stage (relaxation steps out of the most allowed, then the pressure
    out of ``p_max``) when tqdm is installed, else a redrawn line; not on a terminal (a log file)
    a new line every few seconds. tqdm is optional: ``pip install tqdm`` turns the bars on.
    """

    def __init__(self, enabled: bool, p_max: float | None = None) -> None:
        self.enabled = enabled and sys.stderr is not None
        self._last = 0.0
        # On a terminal the line is redrawn; in a log file a new line every few seconds.
        self._tty = bool(self.enabled and sys.stderr.isatty())
        self._every = 0.2 if self._tty else 5.0
        self._tqdm = _tqdm() if self._tty else None
        self._p_max = p_max
        self._bar: Any = None
        self._stage = ""

    def _stage_bar(self, stage: str, value: float, **options: Any) -> Any:
        if self._stage != stage:
            self._close_bar()
            self._stage = stage
            self._bar = self._tqdm(
                initial=value, file=sys.stderr, dynamic_ncols=True, leave=True, **options
            )
        return self._bar

    def _close_bar(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        self._stage = ""

    def note(self, text: str) -> None:
        if self.enabled:
            if self._bar is not None:
                self._close_bar()
                print(text, file=sys.stderr, flush=True)
            else:
                # After a redrawn line, on a line of its own; the next stage's timer starts afresh.
                print(
                    ("\n" if self._tty and self._last > 0 else "") + text,
                    file=sys.stderr,
                    flush=True,
                )
            self._last = 0.0

    def relaxing(
        self, steps: int, max_steps: int, elapsed: float, criteria: dict[str, Any] | None = None
    ) -> None:
        """``criteria``: the core's relaxation progress (displacement and force_ratio with their
        tolerances), shown after the steps."""
        if not self.enabled or elapsed - self._last < self._every:
            return
        self._last = elapsed
        shown = (
            ""
            if criteria is None
            else f"   displacement {criteria['displacement']:.2e} m "
            f"(< {criteria['displacement_tolerance']:.0e})   force ratio "
            f"{criteria['force_ratio']:.2e} (< {criteria['force_tolerance']:.0e})"
        )
        if self._tqdm is not None:
            bar = self._stage_bar("relaxing", steps, total=max_steps, desc="relaxing", unit="step")
            if shown:
                bar.set_postfix_str(shown.strip(), refresh=False)
            bar.update(steps - bar.n)
            return
        sys.stderr.write(
            f"{chr(13) if self._tty else ''}relaxing: {steps:9d} of at most {max_steps} steps{shown}   "
            f"{elapsed:6.1f} s{'' if self._tty else chr(10)}"
        )
        sys.stderr.flush()

    def update(self, pressure: float, water_loss: float, steps: int, elapsed: float) -> None:
        if not self.enabled or elapsed - self._last < self._every:
            return
        self._last = elapsed
        rate = steps / elapsed if elapsed > 0 else 0.0
        if self._tqdm is not None:
            kpa = pressure / 1e3
            shape: dict[str, Any] = (
                {"unit": "kPa"}
                if self._p_max is None
                else {
                    "total": self._p_max / 1e3,
                    "bar_format": "{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.0f} kPa "
                    "[{elapsed}<{remaining}{postfix}]",
                }
            )
            bar = self._stage_bar("drying", kpa, desc="drying", **shape)
            bar.set_postfix_str(
                f"water loss {water_loss:.4f} kg/m^2, {steps} steps, {rate:.0f} steps/s",
                refresh=False,
            )
            bar.update(kpa - bar.n)
            return
        sys.stderr.write(
            f"{chr(13) if self._tty else ''}p = {pressure / 1e3:7.2f} kPa   water loss = {water_loss:.4f} kg/m^2   "
            f"steps = {steps:9d}   {rate:9.0f} steps/s{'' if self._tty else chr(10)}"
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self._bar is not None:
            self._close_bar()
        elif self._tty:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _tqdm() -> Any:
    """tqdm's bar class, or None where tqdm is not installed (the line display then)."""
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm
