"""What the scene's parts share about its options beyond their declaration (drysusp.options):
the relaxation's budget between restart files, the message of an unconverged relaxation, and
the options a restart file must match."""

from __future__ import annotations

import json
from typing import Any

from ..options import Output, upgrade_flat_options

#: Steps per relaxation call between two chances to write a restart file.
RELAX_BUDGET = 2000
#: The option group that changes no number: a run may resume with other values.
OUTPUT_OPTIONS = Output.TABLE


def unrelaxed_message(report: dict[str, Any]) -> str:
    """What a relaxation that stopped unconverged means for the run that follows it."""
    nan = float("nan")
    return (
        f"relaxation: not converged ({report.get('outcome')} after {report.get('steps')} steps, "
        f"force ratio {report.get('force_ratio', nan):.2e} against "
        f"{report.get('force_tolerance', nan):.0e}, last displacement "
        f"{report.get('displacement', nan):.2e} m against "
        f"{report.get('displacement_tolerance', nan):.0e} m): the drying starts from a state "
        "that is not relaxed; raise relaxation.max_steps or use relaxation.method = 'fire'"
    )


def _physics_options(options: dict[str, Any]) -> dict[str, Any]:
    """The options that decide the numbers, as JSON would return them (options stored flat,
    before the groups, upgraded to groups)."""
    if not all(isinstance(v, dict) or v is None for v in options.values()):
        options = upgrade_flat_options(options)
    kept = {k: v for k, v in options.items() if k != OUTPUT_OPTIONS}
    return dict(json.loads(json.dumps(kept)))
