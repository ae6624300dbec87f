"""The study's table: one row per run (cost and errors), as CSV, Markdown, JSON and the Pareto
plot, and read back from the JSON."""

from __future__ import annotations

import csv
import json
import math
import os
import pathlib
from typing import Any

import numpy as np

from .metrics import Outcome
from .plan import StudyPlan, StudyScene, _plan_dict

COLUMNS: tuple[tuple[str, str], ...] = (
    ("knob", ""),
    ("value", ""),
    ("seed", ""),
    ("status", ""),
    ("wall_time_s", "s"),
    ("cpu_time_s", "s"),
    ("steps", "1"),
    ("front_evaluations", "1"),
    ("relax_steps", "1"),
    ("max_water_loss_difference", "kg/m^2"),
    ("water_loss_at_40kPa", "kg/m^2"),
    ("water_loss_at_40kPa_error", "kg/m^2"),
    ("air_entry_pressure", "Pa"),
    ("air_entry_error", "Pa"),
    ("end_pressure", "Pa"),
    ("end_pressure_error", "Pa"),
    ("end_reason", ""),
    ("message", ""),
)

ERROR_COLUMNS: tuple[str, ...] = (
    "max_water_loss_difference",
    "water_loss_at_40kPa_error",
    "air_entry_error",
    "end_pressure_error",
)


def _describe(value: Any) -> str:
    if value is None:
        return "default"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


class StudyTable:
    """The study's rows (dicts keyed by :data:`COLUMNS`), with CSV, Markdown and the Pareto plot."""

    def __init__(
        self, plan: StudyPlan, rows: list[dict[str, Any]], metadata: dict[str, Any]
    ) -> None:
        self.plan = plan
        self.rows = rows
        self.metadata = metadata

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        counts: dict[str, int] = {}
        for r in self.rows:
            counts[str(r["status"])] = counts.get(str(r["status"]), 0) + 1
        done = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
        return (
            f"StudyTable({self.plan.name} scene: {len(self)} runs"
            + (f" ({done})" if done else "")
            + f"; status {self.metadata.get('status')!r})"
        )

    def __str__(self) -> str:
        """The whole table as Markdown (:meth:`to_markdown`)."""
        return self.to_markdown()

    def select(self, knob: str) -> list[dict[str, Any]]:
        """Rows of one knob ("reference" and "seed" are knobs too)."""
        return [r for r in self.rows if r["knob"] == knob]

    @property
    def reference(self) -> dict[str, Any] | None:
        refs = [r for r in self.select("reference") if r["seed"] == self.plan.seeds[0]]
        return refs[0] if refs else None

    def scatter(self) -> dict[str, float]:
        """Seed-to-seed scatter of each error measure: the RMS of the "seed" rows' differences
        from the first seed's reference (same units as the error columns; NaN without seeds)."""
        seeds = [r for r in self.select("seed") if r["status"] == "ok"]
        out: dict[str, float] = {}
        for name in ERROR_COLUMNS:
            values = np.array([r[name] for r in seeds], dtype=float)
            values = values[np.isfinite(values)]
            out[name] = float(np.sqrt(np.mean(values**2))) if len(values) else math.nan
        return out

    # --- output -------------------------------------------------------------------------------

    def to_csv(self, path: str | os.PathLike[str]) -> pathlib.Path:
        """Writes the table as CSV (header names carry the units)."""
        path = pathlib.Path(path)
        with open(path, "w", newline="", encoding="utf-8") as file:
            writer = csv.writer(file)
            writer.writerow([f"{n} [{u}]" if u else n for n, u in COLUMNS])
            for row in self.rows:
                writer.writerow([_csv_cell(row.get(n)) for n, _ in COLUMNS])
        return path

    def to_markdown(self) -> str:
        """The table as Markdown: cost and error per setting, the seed scatter beside them."""
        head = (
            "| knob | value | status | wall time (s) | CPU time (s) | steps | front evals | max Δ water loss (kg/m²) "
            "| water loss @ 40 kPa (kg/m²) | Δ @ 40 kPa (kg/m²) | air entry (kPa) | Δ air entry (kPa) "
            "| end (kPa) | Δ end (kPa) |"
        )
        lines = [head, "|" + "---|" * 14]
        for row in self.rows:
            lines.append(
                "| "
                + " | ".join(
                    [
                        str(row["knob"])
                        + (
                            ""
                            if row["knob"] not in ("reference", "seed")
                            else f" (seed {row['seed']})"
                        ),
                        str(row["value"]),
                        str(row["status"]),
                        _fmt(row["wall_time_s"], ".1f"),
                        _fmt(row.get("cpu_time_s"), ".1f"),
                        _fmt(row["steps"], "d"),
                        _fmt(row["front_evaluations"], "d"),
                        _fmt(row["max_water_loss_difference"], ".2e"),
                        _fmt(row["water_loss_at_40kPa"], ".4f"),
                        _fmt(row["water_loss_at_40kPa_error"], "+.2e"),
                        _fmt(row["air_entry_pressure"], ".2f", 1e-3),
                        _fmt(row["air_entry_error"], "+.2f", 1e-3),
                        _fmt(row["end_pressure"], ".2f", 1e-3),
                        _fmt(row["end_pressure_error"], "+.2f", 1e-3),
                    ]
                )
                + " |"
            )
        s = self.scatter()
        n = len(self.select("seed"))
        lines.append(
            f"| **seed scatter** (RMS of {n} seed differences) | | | | | | | {_fmt(s['max_water_loss_difference'], '.2e')} | "
            f"| ±{_fmt(s['water_loss_at_40kPa_error'], '.2e')} | | ±{_fmt(s['air_entry_error'], '.2f', 1e-3)} | "
            f"| ±{_fmt(s['end_pressure_error'], '.2f', 1e-3)} |"
        )
        return "\n".join(lines) + "\n"

    def plot(self, path: str | os.PathLike[str] | None = None, fig: Any = None) -> Any:
        """The Pareto plot: error against wall time, one curve per knob through the reference.

        Left: largest water-loss difference (kg/m^2); right: |air-entry error| (kPa). The dashed
        line is the seed-to-seed scatter. Returns the Figure (:func:`drysusp.plot.accuracy_pareto`,
        drawn into ``fig`` if given); with ``path`` also saves it (PNG).
        """
        from .. import plot

        fig = plot.accuracy_pareto(self, fig=fig)
        if path is not None:
            fig.savefig(path, dpi=130)
        return fig

    @classmethod
    def load(cls, out: str | os.PathLike[str]) -> StudyTable:
        """Reads a study back from the ``accuracy.json`` that :meth:`write` left in ``out``."""
        data = json.loads((pathlib.Path(out) / "accuracy.json").read_text(encoding="utf-8"))
        p = data["plan"]
        scene = dict(p["scene"], record_at=tuple(p["scene"]["record_at"]))
        plan = StudyPlan(
            name=p["name"],
            scene=StudyScene(**scene),
            reference=dict(p["reference"]),
            knobs={k: tuple(v) for k, v in p["knobs"].items()},
            seeds=tuple(p["seeds"]),
            loss_pressure=float(p["loss_pressure_Pa"]),
        )
        numeric = {
            n for n, u in COLUMNS if u and n not in ("steps", "front_evaluations", "relax_steps")
        }
        rows = [
            {k: (math.nan if v is None and k in numeric else v) for k, v in r.items()}
            for r in data["rows"]
        ]
        return cls(plan, rows, dict(data["metadata"]))

    def write(self, out: str | os.PathLike[str]) -> dict[str, pathlib.Path]:
        """Writes ``accuracy.csv``, ``accuracy.md``, ``accuracy.json`` and ``accuracy.png`` to ``out``."""
        directory = pathlib.Path(out)
        directory.mkdir(parents=True, exist_ok=True)
        paths = {
            "csv": self.to_csv(directory / "accuracy.csv"),
            "markdown": directory / "accuracy.md",
            "json": directory / "accuracy.json",
            "plot": directory / "accuracy.png",
        }
        paths["markdown"].write_text(self._markdown_document(), encoding="utf-8")
        paths["json"].write_text(
            json.dumps(
                {
                    "metadata": self.metadata,
                    "plan": _plan_dict(self.plan),
                    "rows": [_json_row(r) for r in self.rows],
                },
                indent=2,
                allow_nan=False,
            ),
            encoding="utf-8",
        )
        import matplotlib.pyplot as plt

        plt.close(self.plot(paths["plot"]))
        return paths

    def _markdown_document(self) -> str:
        m = self.metadata
        s = self.plan.scene
        return (
            f"# Accuracy versus cost: {self.plan.name} scene\n\n"
            f"Scene: {s.width * 1e3:g} mm x {s.height * 1e3:g} mm, film {s.film * 1e6:g} um, PSD {s.psd}, "
            f"content {s.content:g}, {s.material}, p_max {s.p_max / 1e3:g} kPa. Reference: "
            f"{', '.join(f'{k}={_describe(v)}' for k, v in self.plan.reference.items())}. Seeds {list(self.plan.seeds)}; "
            f"the knobs ran at seed {self.plan.seeds[0]}.\n\n"
            f"Machine: {m.get('machine')}; drysusp {m.get('drysusp_version')}; {m.get('date')}; "
            f"total {m.get('total_wall_time_s', 0.0):.0f} s.\n\n"
            f"Command: `{m.get('command')}`\n\n" + self.to_markdown()
        )


def _csv_cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not math.isfinite(value) else repr(value)
    return str(value)


def _json_row(row: dict[str, Any]) -> dict[str, Any]:
    return {
        k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()
    }


def _fmt(value: Any, spec: str, scale: float = 1.0) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    if spec == "d":
        return f"{int(value):d}"
    return format(value * scale, spec)


def _row(
    knob: str,
    value: Any,
    seed: int,
    outcome: Outcome | None,
    errors: dict[str, float] | None,
    status: str,
    message: str = "",
    wall: float = math.nan,
) -> dict[str, Any]:
    row: dict[str, Any] = {name: math.nan for name, _ in COLUMNS}
    row.update(
        knob=knob,
        value=_describe(value),
        seed=seed,
        status=status,
        message=message,
        end_reason="",
        wall_time_s=wall,
        steps=None,
        front_evaluations=None,
        relax_steps=None,
    )
    if outcome is not None:
        row.update(
            wall_time_s=outcome.wall_time_s,
            cpu_time_s=outcome.cpu_time_s,
            steps=outcome.steps,
            front_evaluations=outcome.front_evaluations,
            relax_steps=outcome.relax_steps,
            end_reason=outcome.end_reason,
        )
    if errors is not None:
        row.update(errors)
    return row
