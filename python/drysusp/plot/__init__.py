"""Every plot of the package (matplotlib is imported only when a plot is drawn).

Conventions, the same for every function here:

* A function that draws one panel takes ``ax`` (a matplotlib Axes; ``None``: a new figure
  through pyplot) and returns the Axes it drew into.
* A figure-level function, one that needs several panels (:func:`arrangement_panels`,
  :func:`ensemble_events`, :func:`accuracy_pareto`, :func:`crack_panels`, :func:`verdict_table`), takes ``fig`` instead (a matplotlib
  Figure; ``None``: a new figure through pyplot) and returns the Figure.
* Nothing here chooses the matplotlib backend: that is the caller's (the ``drysusp`` command
  line picks a non-interactive one, since it only writes files).

Lengths are drawn in mm, pressures in kPa, water losses in kg/m^2; the inputs are SI.
The methods ``Run.plot.*``, ``Ensemble.plot_*`` and ``StudyTable.plot`` call these functions.
"""

from __future__ import annotations

from .air_entry import entry_survival, site_density, sites_along, verdict_table
from .arrangement import arrangement, arrangement_panels, draw_arrangement
from .cracks import arrangement_zoom, crack_opening, crack_panels, stress
from .ensembles import ensemble_curves, ensemble_events
from .model import force_law
from .model import specimen as specimen
from .runs import curve_groups, curves, pressure_time
from .study import accuracy_pareto

__all__ = [
    "accuracy_pareto",
    "arrangement",
    "arrangement_panels",
    "arrangement_zoom",
    "crack_opening",
    "crack_panels",
    "stress",
    "entry_survival",
    "site_density",
    "sites_along",
    "verdict_table",
    "curve_groups",
    "curves",
    "draw_arrangement",
    "ensemble_curves",
    "ensemble_events",
    "force_law",
    "pressure_time",
]
