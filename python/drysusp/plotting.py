"""The former home of the arrangement drawings; they live in :mod:`drysusp.plot` now.

Importing it warns (DeprecationWarning) and gives the same functions, so that
``from drysusp.plotting import draw_arrangement`` keeps working for a while; new code imports
:mod:`drysusp.plot`.
"""

import warnings

from .plot import arrangement, arrangement_panels, draw_arrangement

warnings.warn(
    "drysusp.plotting is deprecated; import drysusp.plot (the same functions)",
    DeprecationWarning,
    stacklevel=2,
)

__all__ = ["arrangement", "arrangement_panels", "draw_arrangement"]
