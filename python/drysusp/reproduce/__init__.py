"""Reproduce the paper: each figure and table run at the paper's settings, side by side with the
published values.

``drysusp reproduce TARGET --out DIR [--seeds N] [--quick] [--workers N | --scheduler ADDR]``
and :func:`run` do the same. A target is one of :data:`TARGETS` or ``all``. Each target plans
*cases* (one scene table each: specimen, material, solver, drying), runs every case over its
seeds through the ensemble runner (:mod:`drysusp.ensemble`, one Dask cluster for the whole
call), and writes into ``DIR/<target>/``:

- ``data.csv``: one row per member (case, seed, the quantities of :mod:`drysusp.observables`);
- ``figure.png``: the paper's layout, with the published values drawn in where it gives numbers;
- ``verdict.json``: each checked quantity with the paper's value, ours (median, min, max, the
  values), the tolerance and pass/fail; ``"pass": null`` marks a quantity shown without a check.

and ``DIR/report.md``, every verdict in the directory on one page (:func:`report`).

The runs live in ``DIR/runs/<label>-<digest>/`` (an ensemble directory each; the digest is that
of the scene table and seeds), shared by every case of the same scene and seeds whatever its
label, and resumed when the call is repeated: a killed
reproduction loses at most the members that were running. The cases of all the call's targets
run side by side, the costliest first; each target's files are written as soon as its own
cases have finished.

``--quick`` shrinks every specimen (0.2 or 0.4 mm x about 0.1 mm), ramps ten times faster and
runs fewer seeds, to check the machinery (files, schema, figure), not the physics: its verdicts
are not the paper's test.

The physics runs in the Rust engine; this package plans scenes and reads results. One module per
target behind the protocol of :class:`~drysusp.reproduce.common.Target` (name, caption, plan,
checks, draw): ``table1`` (and Fig. 9), ``fig4``, ``fig7``, ``fig8``, ``fig11`` (and Fig. 12),
``fig13``, ``fig14``, ``height``; the shared cases, checks and scenes in ``common``; the
registry in ``targets``; running in ``runner``; Markdown in ``report``; the subcommand in ``cli``.
"""

from __future__ import annotations

from .cli import add_cli, cli
from .common import (
    FIG4_PRESSURES,
    FIG12_PRESSURES,
    TABLE_1,
    TABLE_1_EXTRAPOLATED,
    Case,
    Check,
    ReproduceError,
    Settings,
    Target,
)
from .common import _scene as _scene
from .fig8 import _same_seeds as _same_seeds
from .height import (
    HEIGHT_RATES,
    HEIGHTS_MM,
    RATE_CONVERGED,
    TALLEST_EXTRA_RATES,
    height_verdict,
)
from .height import _height_label as _height_label
from .height import _height_rates as _height_rates
from .report import report, table, write_report
from .runner import _cost_estimate as _cost_estimate
from .runner import _run_plans as _run_plans
from .runner import _runs_directory as _runs_directory
from .runner import parse_vary, run, run_target
from .targets import TARGETS

__all__ = [
    "FIG4_PRESSURES",
    "FIG12_PRESSURES",
    "HEIGHTS_MM",
    "HEIGHT_RATES",
    "RATE_CONVERGED",
    "TABLE_1",
    "TABLE_1_EXTRAPOLATED",
    "TALLEST_EXTRA_RATES",
    "TARGETS",
    "Case",
    "Check",
    "ReproduceError",
    "Settings",
    "Target",
    "add_cli",
    "cli",
    "height_verdict",
    "parse_vary",
    "report",
    "run",
    "run_target",
    "table",
    "write_report",
]
