"""Studies over many runs: what accuracy costs in time (``drysusp study accuracy``), and the air
entry value as a property of a material (``drysusp study air-entry``, docs/cracking.md: the
modules :mod:`~drysusp.study.air_entry`, :mod:`~drysusp.study.entry_plan`,
:mod:`~drysusp.study.entry_runs`, :mod:`~drysusp.study.entry_stats`,
:mod:`~drysusp.study.entry_power_law` and :mod:`~drysusp.study.entry_report`).

The accuracy study:
One drying scene is run at a reference setting, then again with one numerical knob changed at a
time: the time-step factor beta (Eq. 8), the pressure rate, the front update policy, the
interaction cutoff, the neighbour-list skin, the number of threads, the specimen width and the
relaxation length. For every run the table holds the cost (wall time s, steps, front evaluations)
and the error against the reference (largest water-loss difference over the common pressure
range, water loss at 40 kPa, air-entry pressure, end pressure). The reference is repeated over
several seeds, and the seed-to-seed differences are reported the same way, so a numerical error
can be read against the physical scatter.

Units: SI (m, Pa, Pa/s, s, kg/m^2). The study is a benchmark: it measures, it asserts nothing.
See ``docs/accuracy.md`` for the measured tables and the recommended defaults.

The package's modules: :mod:`~drysusp.study.plan` (scene, reference, knobs),
:mod:`~drysusp.study.metrics` (outcomes and error measures), :mod:`~drysusp.study.runner`
(:func:`accuracy`) and :mod:`~drysusp.study.table` (:class:`StudyTable`); every name is also
reachable here, as ``drysusp.study.<name>``. The command line is in :mod:`drysusp.cli`.
"""

from __future__ import annotations

from .air_entry import air_entry
from .cli import add_cli
from .metrics import Outcome, compare, loss_at, max_curve_difference
from .metrics import _monotone as _monotone  # private, used by the ensemble curves
from .plan import (
    KNOBS,
    LOSS_PRESSURE,
    StudyPlan,
    StudyScene,
    front_policy,
    quick_plan,
    scheme_options,
    standard_plan,
)
from .runner import accuracy
from .table import COLUMNS, ERROR_COLUMNS, StudyTable

__all__ = [
    "COLUMNS",
    "ERROR_COLUMNS",
    "KNOBS",
    "LOSS_PRESSURE",
    "Outcome",
    "StudyPlan",
    "StudyScene",
    "StudyTable",
    "accuracy",
    "air_entry",
    "add_cli",
    "compare",
    "front_policy",
    "loss_at",
    "max_curve_difference",
    "quick_plan",
    "scheme_options",
    "standard_plan",
]
