"""Ensembles: one scene run over many seeds and a grid of scene-file values, on Dask.

``drysusp.ensemble(scene, seeds=[1, ..., 8], grid={"material.mapping": ["scale", "shift"]},
out="ens/")`` runs every member - the scene with one seed at one grid point - as a task on
``dask.distributed``: by default on a local cluster of worker processes sized to the machine,
or on an existing cluster whose scheduler address is given. Each member writes a normal results
directory ``out/members/<id>/`` (read it with :func:`drysusp.load`) and, last, its completion
marker ``member.json``; the ensemble writes ``summary.csv``/``summary.json`` (one row per
member), ``statistics.csv`` (median, mean, coefficient of variation, min and max per grid point)
and the figures ``curves.png`` and ``events.png``. A member that fails is a row with status
``failed`` and its message; ``resume=True`` skips the members that hold a marker and continues the
others from their restart files (docs/restart.md), or reruns them where there is none. The physics runs in the Rust engine; nothing here touches particles. Modules: ``plan`` (seeds, grids,
members), ``member`` (one member on a worker), ``cluster`` (where they run), ``runner`` (the
call), ``summary`` (rows and statistics), ``directory`` (reading one back), ``cli``.

Units: SI (m, Pa, kg/m^2, s), named in every column header.
"""

from __future__ import annotations

import sys
import types
from typing import Any

from .cli import add_cli, show_cli
from .cluster import Cluster, available_cores
from .directory import Ensemble, is_ensemble_directory, load
from .member import run_member
from .plan import (
    FORMAT_VERSION,
    LOSS_PRESSURE,
    MARKER_FILE,
    PLAN_FILE,
    QUANTITIES,
    RESERVED_KEYS,
    STATISTICS,
    STATUSES,
    SUMMARY_FILE,
    EnsembleError,
    parse_grid,
    parse_seeds,
    plan_members,
)
from .plan import _base_config as _base_config
from .runner import ensemble
from .summary import _finite as _finite
from .summary import columns, statistics

__all__ = [
    "FORMAT_VERSION",
    "LOSS_PRESSURE",
    "MARKER_FILE",
    "PLAN_FILE",
    "QUANTITIES",
    "RESERVED_KEYS",
    "STATISTICS",
    "STATUSES",
    "SUMMARY_FILE",
    "Cluster",
    "Ensemble",
    "EnsembleError",
    "add_cli",
    "available_cores",
    "columns",
    "ensemble",
    "is_ensemble_directory",
    "load",
    "parse_grid",
    "parse_seeds",
    "plan_members",
    "run_member",
    "show_cli",
    "statistics",
]


class _CallableModule(types.ModuleType):
    """``drysusp.ensemble(...)`` runs an ensemble while ``drysusp.ensemble.load`` etc. stay reachable."""

    def __call__(self, *args: Any, **kwargs: Any) -> Ensemble:
        return ensemble(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
