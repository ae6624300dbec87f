"""``drysusp study air-entry``: the air entry value as a property of a material (docs/cracking.md).

:func:`air_entry` runs a plan's groups (resumed where they exist), reads every finished run's
sites and first events, and writes ``air_entry.json``, ``air_entry.md``, ``records.json`` and the
figures ``survival.png``, ``density.png``, ``sites.png``, ``deep_gap.png`` and ``verdicts.png``.
"""

from __future__ import annotations

import math
import pathlib
from typing import Any

from .. import plot, results
from .entry_plan import EntryPlan, quick_plan, standard_plan
from .entry_report import analyse, edge_band, write_report
from .entry_runs import RunRecord, read_records, run_groups


def air_entry(
    plan: EntryPlan | None = None,
    out: str | pathlib.Path = "air-entry",
    *,
    quick: bool = False,
    run: bool = True,
    workers: int | None = None,
    scheduler: str | None = None,
    threads_per_member: int | None = None,
    progress: bool = True,
    figures: bool = True,
) -> dict[str, Any]:
    """Runs the study and returns its analysis (the content of ``air_entry.json``).

    Args:
        plan: the plan (:func:`~drysusp.study.entry_plan.load_plan`); None: the standard plan,
            or the quick one with ``quick``.
        out: the study directory; each group is an ensemble in ``out/<variant>/W<width>mm``.
        run: False analyses the finished runs in ``out`` without running anything.
        workers, scheduler, threads_per_member, progress: as :func:`drysusp.ensemble`.
        figures: write the figures.
    """
    if plan is None:
        plan = quick_plan() if quick else standard_plan()
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    failures = {}
    if run:
        failures = run_groups(
            plan,
            out,
            workers=workers,
            scheduler=scheduler,
            threads_per_member=threads_per_member,
            progress=progress,
        )
    records = read_records(plan, out)
    analysis = analyse(plan, records)
    analysis["not_finished"] = {f"{v}/W{w:g}mm": m for (v, w), m in failures.items() if m}
    write_report(out, analysis)
    if figures and records:
        write_figures(out, plan, analysis, records)
    return analysis


def _widest_run(plan: EntryPlan, records: list[RunRecord]) -> RunRecord:
    """The reference variant's widest run, its first seed."""
    ref = [r for r in records if r.variant == plan.reference] or records
    return min(ref, key=lambda r: (-r.width, r.seed))


def write_figures(
    out: pathlib.Path, plan: EntryPlan, analysis: dict[str, Any], records: list[RunRecord]
) -> None:
    """The study's figures (each a PNG in ``out``)."""
    import matplotlib.pyplot as plt

    ax = plot.entry_survival(analysis)
    ax.figure.savefig(out / "survival.png", dpi=130, bbox_inches="tight")
    plt.close(ax.figure)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    plot.site_density(analysis, "entry", ax=axes[0])
    plot.site_density(analysis, "deep_gap", ax=axes[1])
    fig.savefig(out / "density.png", dpi=130, bbox_inches="tight")
    plt.close(fig)
    widest = _widest_run(plan, records)
    ax = plot.sites_along(
        widest.width,
        {
            "air-entry sites": widest.entry_sites,
            "gap sites": widest.gap_sites,
            "deep-gap sites": widest.deep_gap_sites,
        },
        edge_band=edge_band(widest, plan.edge_band_dmax),
    )
    ax.set_title(
        f"{widest.variant}, W = {widest.width * 1e3:g} mm, seed {widest.seed}", fontsize="small"
    )
    ax.figure.savefig(out / "sites.png", dpi=130, bbox_inches="tight")
    plt.close(ax.figure)
    _deep_gap_figure(out, widest)
    fig = plot.verdict_table(analysis)
    fig.savefig(out / "verdicts.png", dpi=130, bbox_inches="tight")
    plt.close(fig)


def _deep_gap_figure(out: pathlib.Path, record: RunRecord) -> None:
    """The widest run zoomed on its first deep gap, at the first snapshot at or after it."""
    import matplotlib.pyplot as plt

    p_deep = record.first["deep_gap"]
    if not record.member or not math.isfinite(p_deep):
        return
    run = results.load(out / record.member)
    site = next(g for g in run.events.deep_gap_sites if g["pressure"] == p_deep)
    x = float(site["x"])
    later = [s for s in run.snapshots if float(s["pressure"]) >= p_deep] or list(run.snapshots)[-1:]
    fig, ax = plt.subplots(figsize=(7, 4))
    plot.arrangement_zoom(later[0], x, ax=ax)
    # The gap is an opening of the surface layer of a few um: marked, since it is not visible.
    ax.axvline(x * 1e3, color="tab:red", lw=1, ls="--")
    ax.set_title(
        f"first deep gap at {p_deep / 1e3:.1f} kPa, x = {x * 1e3:.2f} mm (dashed): opening "
        f"{site['opening'] * 1e6:.1f} um, deep band {site['deep_opening'] * 1e6:.1f} um; "
        f"snapshot at {float(later[0]['pressure']) / 1e3:.1f} kPa",
        fontsize="small",
    )
    fig.savefig(out / "deep_gap.png", dpi=130, bbox_inches="tight")
    plt.close(fig)
