"""Scenes: a specimen, a material and a loading programme, run end to end.

``Scene.drying(...)`` describes the paper's drying simulation (sections 2.1, 2.3): relaxation at
zero capillary pressure, then a pressure ramp on a pseudo-time scale during which the water front
and its capillary forces follow the particles, until air reaches the mold bottom or ``p_max``.
``scene.run()`` returns a :class:`drysusp.results.Run`; with ``out=`` it writes the results
directory as it goes. All values SI: Pa, Pa/s, m, s.
"""

from __future__ import annotations

from .options import OUTPUT_OPTIONS, RELAX_BUDGET, unrelaxed_message
from .options import _physics_options as _physics_options
from .progress import _Progress as _Progress
from .resume import resume, resume_config
from .runner import run_scene
from .scene import Scene

__all__ = [
    "OUTPUT_OPTIONS",
    "RELAX_BUDGET",
    "Scene",
    "resume",
    "resume_config",
    "run_scene",
    "unrelaxed_message",
]
