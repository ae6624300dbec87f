"""drysusp: discrete-element simulation of drying suspensions.

Plastic cement paste or fly-ash slurry losing water at its open surface: menisci between the
surface particles build up a capillary pressure, the particles are pulled together, air enters
where a meniscus can no longer bridge a gap, and a crack can start.

All numbers are SI (m, kg, s, N, Pa, J); ``um``, ``mm`` and ``kPa`` help writing them.
"""

from . import _core
from ._core import SimulationError
from . import materials
from .materials import Material
from .units import kPa, mm, nm, um

__version__: str = _core.__version__
from .simulation import RelaxResult, Simulation  # noqa: E402 (engine)

__all__ = ["Material", "SimulationError", "materials", "__version__", "kPa", "mm", "nm", "um"]
__all__ += ["RelaxResult", "Simulation"]
