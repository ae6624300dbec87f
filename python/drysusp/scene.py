"""Scenes: a specimen, a material and a loading programme, run end to end.

``Scene.drying(...)`` describes the paper's drying simulation (sections 2.1, 2.3): relaxation at
zero capillary pressure, then a pressure ramp on a pseudo-time scale during which the water front
and its capillary forces follow the particles, until air reaches the mold bottom or ``p_max``.
``scene.run()`` returns a :class:`drysusp.results.Run`; with ``out=`` it writes the results
directory as it goes. All values SI: Pa, Pa/s, m, s.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _core, scenefile
from .materials import Material
from .results import Curve, Events, Run, RunWriter, Snapshots
from .specimen import Specimen

DEFAULT_RECORD_AT = (
    0.0,
    4e3,
    10e3,
    15e3,
    20e3,
    25e3,
    30e3,
    35e3,
    40e3,
    45e3,
    50e3,
    54e3,
    55e3,
    56e3,
)
FRONT_UPDATES = ("every_step", "every_k_steps", "displacement")
CAPILLARY_FORCES = ("balanced", "full", "pressure_only")
CONTROLS = ("pressure", "evaporation")
#: 0.5 kg/m^2/h in kg/m^2/s, a typical laboratory drying rate.
DEFAULT_EVAPORATION_RATE = 0.5 / 3600.0
#: Water added while rewetting, kg/m^2/s (fogging: a few seconds bring the pressure down).
DEFAULT_REWET_RATE = 1e-4
RELAX_METHODS = ("damped", "fire")
SOLVERS = ("explicit", "implicit")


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
        p_max: float = 100e3,
        rate: float = 1e8,
        record_at: Sequence[float] = DEFAULT_RECORD_AT,
        front_update: str = "every_k_steps",
        *,
        front_every_k_steps: int = 10,
        front_displacement: float = 0.1e-6,
        capillary_forces: str = "balanced",
        curve_every: float = 250.0,
        beta: float = 0.1,
        damping: float = 1e5,
        threads: int | None = None,
        gravity: bool = True,
        skin: float | None = None,
        time_step_rule: str = "eq8",
        relax_max_steps: int = 200_000,
        relax_damping: float = _core.DEFAULT_RELAX_DAMPING,
        relax_beta: float = _core.DEFAULT_RELAX_BETA,
        relax_displacement_tolerance: float = 1e-9,
        relax_force_tolerance: float = 1e-3,
        relax_force_reference: str = "initial",
        control: str = "pressure",
        evaporation_rate: float = DEFAULT_EVAPORATION_RATE,
        time_acceleration: float = 1.0,
        curing: dict[str, float] | None = None,
        time_max: float | None = None,
        relax_method: str = "damped",
        solver: str = "explicit",
        implicit_increment: float = 500.0,
        implicit_adaptive: bool = True,
        implicit_max_increment: float = 2000.0,
        implicit_min_increment: float = 7.8125,
        implicit_displacement_tolerance: float = 1e-3,
        implicit_force_tolerance: float = 1e-3,
        implicit_max_iterations: int = 200,
        implicit_stiffness: str = "secant",
        implicit_line_search: bool = True,
        implicit_linear_solver: str = "cg",
        implicit_force_reference: str = "initial",
        implicit_displacement_floor: float = 1e-8,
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
        "damped" (the damped dynamics) or "fire" (FIRE, docs/implicit.md), same criteria.
        ``solver`` "explicit" (the pressure ramp of the DEM engine) or "implicit" (pressure steps,
        each solved to equilibrium by the secant truss of paper 2.3, docs/implicit.md):
        ``implicit_increment`` Pa per step (the first one if ``implicit_adaptive``; adaptive steps
        grow up to ``implicit_max_increment`` Pa and a failed step is retried with half the
        increment down to ``implicit_min_increment`` Pa), the two convergence criteria
        ``implicit_displacement_tolerance`` (last / first iteration's largest displacement) and
        ``implicit_force_tolerance`` (largest unbalanced / largest member force),
        ``implicit_max_iterations`` per attempt, ``implicit_stiffness`` "secant" or "tangent",
        ``implicit_line_search``, ``implicit_linear_solver`` "cg" or "cholesky",
        ``implicit_force_reference`` "initial" (the largest member force at least that when
        drying began) or "current" (the paper's), ``implicit_displacement_floor`` m (a last
        displacement below it meets the displacement criterion too).
        Programme: ``control`` "pressure" (the ramp, the paper's scheme) or "evaporation" (water
        leaves at ``evaporation_rate`` kg/m^2 per real second and the pressure is whatever the
        front needs to hold the rest; ``rate`` is then unused); ``time_acceleration`` real seconds
        per pseudo second (real time = pseudo time x it; under evaporation the water leaves at
        evaporation_rate x it per pseudo second); ``curing`` ``{"threshold": Pa, "rewet_to": Pa}``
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
            }:
                raise ValueError(
                    f"curing: expected a dict with keys 'threshold', 'rewet_to' (Pa) and optionally "
                    f"'rewet_rate' (kg/m^2/s), got {curing!r}"
                )
            curing = {"rewet_rate": DEFAULT_REWET_RATE, **{k: float(v) for k, v in curing.items()}}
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
            time_acceleration=float(time_acceleration),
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
        )
        scene = cls(specimen, material, options)
        scene._core_run()  # validates every option in the core before any work starts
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
            curing=(
                {
                    "threshold": config["curing"]["threshold_Pa"],
                    "rewet_to": config["curing"]["rewet_to_Pa"],
                    "rewet_rate": config["curing"]["rewet_rate_kg_per_m2_s"],
                }
                if config["curing"]["enabled"]
                else None
            ),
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
            time_acceleration=o["time_acceleration"],
            curing=None
            if o["curing"] is None
            else (o["curing"]["threshold"], o["curing"]["rewet_to"], o["curing"]["rewet_rate"]),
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
            "scene": dict(self.options),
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

    def run(self, progress: bool = True, out: str | None = None, chunk_steps: int = 500) -> Run:
        """Relaxes, then dries until the end event; returns the :class:`Run`.

        With ``out`` the results directory is written as the run goes. Ctrl-C stops cleanly
        after the current chunk of steps: the partial run is returned (and saved) with
        ``metadata["status"] == "interrupted"``. A numerical failure raises
        ``drysusp.SimulationError`` after the partial record has been saved.
        """
        core = self._core_run()
        metadata = self.metadata()
        writer = RunWriter(out, metadata) if out is not None else None
        rows: list[np.ndarray] = []
        snapshots = Snapshots()
        bar = _Progress(enabled=progress)
        started = time.perf_counter()
        status = "running"
        relax_report: dict[str, Any] | None = None
        try:
            relax_report = core.relax(
                self.options["relax_max_steps"],
                self.options["relax_displacement_tolerance"],
                self.options["relax_force_tolerance"],
                self.options["relax_force_reference"],
                self.options["relax_method"],
                progress=lambda steps: bar.relaxing(
                    steps, self.options["relax_max_steps"], time.perf_counter() - started
                ),
            )
            bar.note(f"relaxation: {relax_report['outcome']} after {relax_report['steps']} steps")
            core.start_drying()
            drying_started = time.perf_counter()
            finished = False
            while not finished:
                finished = core.advance(chunk_steps)
                self._collect(core, rows, snapshots, writer)
                bar.update(
                    core.pressure,
                    rows[-1][-1, 1] if rows else 0.0,
                    core.steps,
                    time.perf_counter() - drying_started,
                )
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
                wall_time_s=time.perf_counter() - started,
                relaxation=relax_report,
                stats=core.stats,
            )
            # Iterations of each converged pressure step of the implicit scheme.
            extra = (
                {"implicit_iterations": core.implicit_iterations}
                if self.options["solver"] == "implicit"
                else {}
            )
            metadata.update(extra)
            if writer is not None:
                writer.set_events(events)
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
        if writer is not None:
            writer.set_events(Events(**core.events()))


def _curve_columns() -> tuple[tuple[str, str], ...]:
    from .io import CURVE_COLUMNS

    return CURVE_COLUMNS


class _Progress:
    """A one-line progress display on stderr, updated once per chunk of Rust work."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr is not None
        self._last = 0.0
        # On a terminal the line is redrawn; in a log file a new line every few seconds.
        self._tty = bool(self.enabled and sys.stderr.isatty())
        self._every = 0.2 if self._tty else 5.0

    def note(self, text: str) -> None:
        if self.enabled:
            # After a redrawn line, on a line of its own; the next stage's timer starts afresh.
            print(
                ("\n" if self._tty and self._last > 0 else "") + text, file=sys.stderr, flush=True
            )
            self._last = 0.0

    def relaxing(self, steps: int, max_steps: int, elapsed: float) -> None:
        if not self.enabled or elapsed - self._last < self._every:
            return
        self._last = elapsed
        sys.stderr.write(
            f"{chr(13) if self._tty else ''}relaxing: {steps:9d} of at most {max_steps} steps   "
            f"{elapsed:6.1f} s{'' if self._tty else chr(10)}"
        )
        sys.stderr.flush()

    def update(self, pressure: float, water_loss: float, steps: int, elapsed: float) -> None:
        if not self.enabled or elapsed - self._last < self._every:
            return
        self._last = elapsed
        rate = steps / elapsed if elapsed > 0 else 0.0
        sys.stderr.write(
            f"{chr(13) if self._tty else ''}p = {pressure / 1e3:7.2f} kPa   water loss = {water_loss:.4f} kg/m^2   "
            f"steps = {steps:9d}   {rate:9.0f} steps/s{'' if self._tty else chr(10)}"
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self._tty:
            sys.stderr.write("\n")
            sys.stderr.flush()
