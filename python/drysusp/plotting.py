"""The former home of the arrangement drawings; they live in :mod:`drysusp.plot` now.

Kept so that ``from drysusp.plotting import draw_arrangement`` (``Front.plot`` uses it) still
works; new code imports :mod:`drysusp.plot`.
"""

from .plot import arrangement, arrangement_panels, draw_arrangement

__all__ = ["arrangement", "arrangement_panels", "draw_arrangement"]
