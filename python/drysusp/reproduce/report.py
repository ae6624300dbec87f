"""The verdicts as Markdown: one table per target and DIR/report.md."""

from __future__ import annotations

import json
import os
import pathlib
from collections.abc import Mapping
from typing import Any

from .. import io
from .common import kPa
from .targets import TARGETS


def table(verdict: dict[str, Any]) -> str:
    """A verdict as Markdown rows: quantity | paper | ours (median, range) | tolerance | verdict."""

    def fmt(v: Any, unit: str) -> str:
        if v is None:
            return "-"
        if isinstance(v, str):
            return v
        if unit == "Pa":
            return f"{v / kPa:.3g} kPa"
        if unit == "m":
            return f"{v * 1e6:.3g} um"
        return f"{v:.4g}"

    lines = [
        "| quantity | paper | ours: median (min-max, n) | tolerance | verdict |",
        "|---|---|---|---|---|",
    ]
    for c in verdict["checks"]:
        o = c["ours"]
        rng = ""
        if o.get("min") is not None and o.get("n", 0) > 1:
            rng = f" ({fmt(o['min'], c['unit'])}-{fmt(o['max'], c['unit'])}, n={o['n']})"
        if o.get("not_reached"):
            rng += f", {o['not_reached']} not reached"
        verdict_text = {True: "pass", False: "**fail**", None: "shown"}[c["pass"]]
        lines.append(
            f"| {c['name']} | {fmt(c['paper'], c['unit'])} | "
            f"{fmt(o.get('median'), c['unit'])}{rng} | {c['tolerance'] or '-'} | {verdict_text} |"
        )
    return "\n".join(lines)


def _vary_note(verdict: Mapping[str, Any]) -> str:
    vary = verdict.get("vary") or {}
    return " (" + ", ".join(f"{k} = {v}" for k, v in vary.items()) + ")" if vary else ""


def report(out: str | os.PathLike[str]) -> str:
    """Every verdict in ``out`` (the targets in :data:`TARGETS` order) as one Markdown page: a
    summary row per target, then its caption, figure and :func:`table`."""
    root = pathlib.Path(out)
    verdicts = [
        json.loads(path.read_text(encoding="utf-8"))
        for path in (root / name / "verdict.json" for name in TARGETS)
        if path.exists()
    ]
    lines = [
        f"# drysusp reproduce: {root.name}",
        "",
        "| target | verdict | checks passed / failed / shown | members finished | "
        "wall time from the call's start |",
        "|---|---|---|---|---|",
    ]
    for v in verdicts:
        checks = [c["pass"] for c in v["checks"]]
        members = sum(c["finished"] for c in v["cases"])
        planned = sum(len(c["seeds"]) for c in v["cases"])
        lines.append(
            f"| {v['target']}{' (quick)' if v['quick'] else ''}{_vary_note(v)} | "
            f"{'pass' if v['pass'] else '**fail**'} | "
            f"{checks.count(True)} / {checks.count(False)} / {checks.count(None)} | "
            f"{members} of {planned} | {v['wall_time_s']:.0f} s |"
        )
    for v in verdicts:
        lines += ["", f"## {v['target']}{_vary_note(v)}: {v['caption']}", ""]
        if v["figure"]:
            lines += [f"![{v['target']}]({v['target']}/{v['figure']})", ""]
        lines.append(table(v))
    return "\n".join(lines) + "\n"


def write_report(out: str | os.PathLike[str]) -> pathlib.Path:
    """Writes :func:`report` to ``out/report.md`` (each call that finishes a target rewrites it)."""
    path = pathlib.Path(out) / "report.md"
    io.write_text(path, report(out))  # atomic: a killed call leaves the former report whole
    return path
