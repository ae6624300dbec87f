"""drysusp: discrete-element simulation of drying suspensions.

Plastic cement paste or fly-ash slurry losing water at its open surface: menisci between the
surface particles build up a capillary pressure, the particles are pulled together, air enters
where a meniscus can no longer bridge a gap, and a crack can start.

All numbers are SI (m, kg, s, N, Pa, J); ``um``, ``mm`` and ``kPa`` help writing them.
"""

from . import (
    _core,
    ensemble,
    forces,
    front,
    materials,
    observables,
    options,
    plot,
    reproduce,
    study,
)  # a callable module: drysusp.ensemble(...) runs one, drysusp.ensemble.load reads one
from ._core import SimulationError
from .ensemble import Ensemble
from .materials import Material
from .options import (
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
from .results import Run, load
from .scene import Scene, resume
from .simulation import EjectionRisk, EjectionWarning, RelaxResult, Simulation
from .specimen import PSD, Specimen
from .units import kPa, mm, nm, um

__version__: str = _core.__version__

__all__ = [
    "Curing",
    "Drying",
    "Effects",
    "Evaporation",
    "Explicit",
    "Front",
    "Implicit",
    "Output",
    "Relaxation",
    "options",
    "EjectionRisk",
    "EjectionWarning",
    "Material",
    "PSD",
    "RelaxResult",
    "Run",
    "Scene",
    "SimulationError",
    "Simulation",
    "Specimen",
    "__version__",
    "forces",
    "front",
    "kPa",
    "load",
    "materials",
    "mm",
    "nm",
    "observables",
    "plot",
    "reproduce",
    "resume",
    "study",
    "um",
    "Ensemble",
    "ensemble",
]
