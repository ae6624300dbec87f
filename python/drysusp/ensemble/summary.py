"""The summary files: one row per member (CSV and JSON) and the statistics per grid point and
quantity."""

from __future__ import annotations

import csv
import math
import pathlib
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from .. import io, observables
from .plan import (
    FORMAT_VERSION,
    LOSS_PRESSURE,
    QUANTITIES,
    STATISTICS,
    STATUSES,
    SUMMARY_FILE,
    _key_type,
)

# --- summary and statistics ----------------------------------------------------------------------


def columns(grid: Mapping[str, Sequence[Any]]) -> list[tuple[str, str]]:
    """Summary columns (name, unit): id, grid point, seed, grid keys, status, results, wall time, message."""
    cols = [("id", ""), ("point", ""), ("seed", "")]
    cols += [(key, _key_type(key)[1]) for key in grid]
    cols += [("status", ""), ("particles", "1")]
    cols += list(QUANTITIES)
    cols += [
        ("air_entry_x", "m"),
        ("end_reason", ""),
        ("left_mold", "1"),
        ("max_speed", "m/s"),
        ("relax_steps", "1"),
        ("steps", "1"),
        ("wall_time_s", "s"),
        ("message", ""),
    ]
    return cols


def _header(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name


_finite = observables.is_finite_number


def _json_row(row: Mapping[str, Any]) -> dict[str, Any]:
    return {
        k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()
    }


def _row_from_json(row: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(row)
    for name in [q for q, _ in QUANTITIES] + ["air_entry_x", "wall_time_s"]:
        if out.get(name) is None:
            out[name] = math.nan
    return out


def _stats_from_json(entry: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (math.nan if v is None and k in STATISTICS else v) for k, v in entry.items()}


def _csv_cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def statistics(
    rows: Sequence[Mapping[str, Any]], grid: Mapping[str, Sequence[Any]]
) -> list[dict[str, Any]]:
    """Per grid point and quantity: members, finished, failed and, over the finished members that
    reached the quantity, n, median, mean, coefficient of variation (sample standard deviation
    over the mean), min and max. Values in the quantity's unit; NaN where n = 0 (cv: n < 2)."""
    out = []
    points = sorted({int(r["point"]) for r in rows})
    for p in points:
        group = [r for r in rows if int(r["point"]) == p]
        for name, unit in QUANTITIES:
            values = np.array(
                [r[name] for r in group if r["status"] == "finished" and _finite(r[name])], float
            )
            n = len(values)
            entry: dict[str, Any] = {"point": p}
            entry.update({key: group[0].get(key) for key in grid})
            mean = float(np.mean(values)) if n else math.nan
            entry.update(
                quantity=name,
                unit=unit,
                members=len(group),
                finished=sum(r["status"] == "finished" for r in group),
                failed=sum(r["status"] == "failed" for r in group),
                n=n,
                median=float(np.median(values)) if n else math.nan,
                mean=mean,
                cv=observables.coefficient_of_variation(values),
                min=float(np.min(values)) if n else math.nan,
                max=float(np.max(values)) if n else math.nan,
            )
            out.append(entry)
    return out


class _SummaryWriter:
    """Rewrites summary.csv, summary.json and statistics.csv (atomically) after every member."""

    def __init__(
        self,
        directory: pathlib.Path,
        members: list[dict[str, Any]],
        grid: dict[str, list[Any]],
        info: dict[str, Any],
    ) -> None:
        self.directory, self.members, self.grid, self.info = directory, members, grid, info

    def write(self, done: Mapping[str, dict[str, Any]]) -> None:
        rows = [done.get(m["id"]) or _blank_row(m) for m in self.members]
        cols = columns(self.grid)
        stats = statistics(rows, self.grid)
        io.write_text(
            self.directory / "summary.csv",
            _csv_text(
                [_header(n, u) for n, u in cols], [[r.get(n) for n, _ in cols] for r in rows]
            ),
        )
        stat_cols = (
            ["point"]
            + list(self.grid)
            + ["quantity", "unit", "members", "finished", "failed"]
            + list(STATISTICS)
        )
        io.write_text(
            self.directory / "statistics.csv",
            _csv_text(stat_cols, [[s.get(c) for c in stat_cols] for s in stats]),
        )
        counts = {status: sum(r["status"] == status for r in rows) for status in STATUSES}
        io.write_json(
            self.directory / SUMMARY_FILE,
            {
                "kind": "drysusp-ensemble-summary",
                "format_version": FORMAT_VERSION,
                **self.info,
                "counts": counts,
                "grid": self.grid,
                "columns": [[n, u] for n, u in cols],
                "members": [_json_row(r) for r in rows],
                "statistics": [_json_row(s) for s in stats],
                "loss_pressure_Pa": LOSS_PRESSURE,
                "units": {"pressure": "Pa", "water_loss": "kg/m^2", "length": "m", "time": "s"},
            },
        )


def _csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    import io as _io

    buffer = _io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([_csv_cell(v) for v in row])
    return buffer.getvalue()


def _blank_row(member: Mapping[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"id": member["id"], "point": member["point"], "seed": member["seed"]}
    row.update(member["parameters"])
    row.update(status="not_run", particles=None)
    row.update({name: math.nan for name, _ in QUANTITIES})
    row.update(
        air_entry_x=math.nan,
        end_reason="",
        left_mold=None,
        max_speed=math.nan,
        relax_steps=None,
        steps=None,
        wall_time_s=math.nan,
        message="",
    )
    return row
