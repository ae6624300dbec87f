"""The :class:`Scene`: a specimen, a material and every option of a drying run, checked once,
the core run built from them, and the metadata that reruns it."""

from __future__ import annotations

import sys
import warnings
from typing import Any

import numpy as np

from .. import _core, scenefile
from ..materials import Material
from ..options import (
    Curing,
    Drying,
    Effects,
    Evaporation,
    Explicit,
    Front,
    Implicit,
    Output,
    Relaxation,
    SceneOptions,
)
from ..results import Run
from ..specimen import Specimen
from .runner import run_scene


class Scene:
    """A drying scene. Build it with :meth:`drying`, :meth:`from_file` or :meth:`default`."""

    def __init__(
        self,
        specimen: Specimen,
        material: Material,
        options: SceneOptions,
        config: dict[str, Any] | None = None,
    ) -> None:
        self.specimen = specimen
        self.material = material
        #: The option groups (:class:`drysusp.options.SceneOptions`).
        self.groups = options
        self.config = config

    @property
    def options(self) -> dict[str, Any]:
        """The options as the core takes them and results files store them, a dict of groups
        (``options["front"]["update"]``; docs/options.md)."""
        return self.groups.core()

    @classmethod
    def drying(
        cls,
        specimen: Specimen,
        material: Material,
        *,
        drying: Drying | dict[str, Any] | None = None,
        evaporation: Evaporation | dict[str, Any] | None = None,
        curing: Curing | dict[str, Any] | None = None,
        front: Front | dict[str, Any] | None = None,
        relaxation: Relaxation | dict[str, Any] | None = None,
        solver: Explicit | Implicit | str | None = None,
        effects: Effects | dict[str, Any] | None = None,
        output: Output | dict[str, Any] | None = None,
        **flat: Any,
    ) -> Scene:
        """The drying simulation of the paper: ``specimen`` in ``material``, with one option
        group per table of a scene file (docs/options.md; each defaults to the core's):

        - ``drying`` (:class:`drysusp.Drying`): pressure or evaporation control, the ramp's rate
          (Pa/s), ``p_max`` (Pa), curve rows, snapshot pressures, ``time_max`` (s);
        - ``evaporation`` (:class:`drysusp.Evaporation`): the evaporation rate (kg/m^2/s) and
          the real time scale;
        - ``curing`` (:class:`drysusp.Curing`, None: no curing): rewetting at a threshold;
        - ``front`` (:class:`drysusp.Front`): when the water front is rebuilt, which capillary
          load it applies;
        - ``relaxation`` (:class:`drysusp.Relaxation`): the relaxation before drying;
        - ``solver``: :class:`drysusp.Explicit` (the DEM ramp, default) or
          :class:`drysusp.Implicit` (the implicit scheme), or its name;
        - ``effects`` (:class:`drysusp.Effects`): gravity;
        - ``output`` (:class:`drysusp.Output`): threads, restart files and movie frames (no
          number depends on them).

        A group may be given as a dict of its fields. The flat keywords of earlier versions
        (``p_max=...``, ``implicit_increment=...``) still work and warn (DeprecationWarning).
        Every value is checked here, before any work; a bad one raises ValueError naming
        ``group.field``.
        """
        if not isinstance(specimen, Specimen):
            raise TypeError(f"specimen: expected a drysusp.Specimen, got {type(specimen).__name__}")
        if not isinstance(material, Material):
            raise TypeError(f"material: expected a drysusp.Material, got {type(material).__name__}")
        options = SceneOptions.of(
            flat,
            "Scene.drying",
            drying=drying,
            evaporation=evaporation,
            curing=curing,
            front=front,
            relaxation=relaxation,
            solver=solver,
            effects=effects,
            output=output,
        )
        scene = cls(specimen, material, options)
        scene._core_run()  # validates the cross-option rules in the core before any work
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
        scene = cls(specimen, material, SceneOptions.from_tables(config))
        scene._core_run()
        scene._warn_if_costly()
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
        r = self.groups.relaxation
        return (
            r.max_steps,
            r.displacement_tolerance,
            r.force_tolerance,
            r.force_reference,
            r.method,
        )

    def _core_run(self) -> Any:
        return _core.DryingRun(
            self.specimen.positions,
            self.specimen.radii,
            self.specimen.width,
            self.specimen.height,
            self.specimen.film,
            self.material,
            self.options,
        )

    def time_scale(self) -> float:
        """The time scale the run takes, real s per pseudo s (``time_acceleration``, "auto"
        resolved by the core)."""
        given = self.groups.evaporation.time_acceleration
        return self._time_scale(None if given == "auto" else float(given))

    def _time_scale(self, given: float | None) -> float:
        # The core resolves the scale (None: "auto") from the specimen and the rates.
        o = self.groups
        return _core.time_acceleration(
            given,
            o.drying.control,
            self.specimen.height,
            self.specimen.film,
            self.material.density_water,
            o.evaporation.rate,
            o.drying.rate,
        )

    def _warn_if_costly(self) -> None:
        """Warns when evaporation control at the given time scale would take far more steps than
        the pressure ramp (a run of days at time_acceleration = 1)."""
        given = self.groups.evaporation.time_acceleration
        if self.groups.drying.control != "evaporation" or given == "auto":
            return
        auto = self._time_scale(None)
        factor = auto / float(given)
        if factor > _core.COSTLY_TIME_SCALE_FACTOR:
            warnings.warn(
                f"evaporation.time_acceleration: {given:g} real s per pseudo s makes this "
                f"evaporation-controlled run take about {factor:.3g} times the steps of the pressure "
                f'ramp; time_acceleration = "auto" (here {auto:.3g}) gives the ramp\'s cost',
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
