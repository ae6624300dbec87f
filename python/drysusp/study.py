"""What accuracy costs in time: the accuracy-versus-cost study (``drysusp study accuracy``).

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
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import datetime
import json
import math
import os
import pathlib
import platform
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _core
from .materials import Material
from .results import Run
from .scene import Scene
from .specimen import Specimen

#: Knobs in the order they appear in the table and the plot.
KNOBS: tuple[str, ...] = (
    "beta",
    "rate",
    "front_update",
    "cutoff",
    "skin",
    "threads",
    "width",
    "relax_max_steps",
)

#: The pressure at which the water loss is compared (the paper's Table 1 reads 40 kPa), Pa.
LOSS_PRESSURE = 40e3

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


@dataclasses.dataclass(frozen=True)
class StudyScene:
    """The specimen and loading shared by every run of a study (SI: m, Pa)."""

    width: float
    height: float
    film: float
    psd: str = "4-32"
    content: float = 0.5
    material: str = "fly_ash"
    p_max: float = 100e3
    record_at: tuple[float, ...] = (0.0,)


@dataclasses.dataclass(frozen=True)
class StudyPlan:
    """A study: the scene, the reference setting, the values tried per knob and the seeds.

    ``reference`` holds the reference value of every knob: ``beta`` (1), ``rate`` (Pa/s),
    ``front_update`` (a policy string, see :func:`front_policy`), ``cutoff`` (m, None = the
    material default), ``skin`` (m, None = engine default), ``threads`` (None = all cores),
    ``width`` (m) and ``relax_max_steps``. ``knobs`` maps a knob name to the values tried
    instead of the reference, one knob at a time. The knobs run at ``seeds[0]``; every seed runs
    the reference, for the seed-to-seed scatter.
    """

    name: str
    scene: StudyScene
    reference: dict[str, Any]
    knobs: dict[str, tuple[Any, ...]]
    seeds: tuple[int, ...] = (1, 2, 3)
    loss_pressure: float = LOSS_PRESSURE


# The knobs both plans vary with the same values; threads, width and relaxation differ by scene.
_NUMERICAL_KNOBS: dict[str, tuple[Any, ...]] = {
    "beta": (0.05, 0.2, 0.3),
    "rate": (5e7, 2e8, 4e8),
    "front_update": (
        "every_k_steps:10",
        "every_k_steps:100",
        "displacement:1e-7",
        "displacement:3e-7",
    ),
    "cutoff": (3e-6, 9e-6),
    "skin": (0.5e-6, 3e-6),
}


def quick_plan() -> StudyPlan:
    """``--quick``: the 0.3 mm x 0.12 mm quick scene (288 particles at seed 1), a few minutes."""
    return StudyPlan(
        name="quick",
        scene=StudyScene(width=0.3e-3, height=0.12e-3, film=30e-6),
        reference=_paper_reference(width=0.3e-3, relax_max_steps=50_000),
        knobs={
            **_NUMERICAL_KNOBS,
            "threads": (1,),
            "width": (0.15e-3,),
            "relax_max_steps": (10_000,),
        },
    )


def standard_plan() -> StudyPlan:
    """The paper's standard scene (Fig. 4: 2 mm x 0.2 mm, 50 um film, 4-32 um, fly ash)."""
    return StudyPlan(
        name="standard",
        scene=StudyScene(width=2e-3, height=0.2e-3, film=50e-6),
        reference=_paper_reference(width=2e-3, relax_max_steps=200_000),
        knobs={
            **_NUMERICAL_KNOBS,
            "threads": (1, 2, 4),
            "width": (1e-3,),  # the paper's representativeness check, 1 vs 2 mm
            "relax_max_steps": (50_000,),
        },
    )


def _paper_reference(width: float, relax_max_steps: int) -> dict[str, Any]:
    # The paper's standard settings with the front rebuilt every step (model.md 6: the reference).
    return dict(
        beta=0.1,
        rate=1e8,
        front_update="every_step",
        cutoff=None,
        skin=None,
        threads=None,
        width=width,
        relax_max_steps=relax_max_steps,
    )


def front_policy(value: str) -> dict[str, Any]:
    """Scene options of a front policy string.

    ``"every_step"``; ``"every_k_steps:K"`` (rebuild every K steps); ``"displacement:D"``
    (rebuild when a particle moved D m, or the pressure rose 1 %, since the last front).
    """
    name, _, arg = str(value).partition(":")
    try:
        if name == "every_step" and not arg:
            return {"front_update": "every_step"}
        if name == "every_k_steps":
            k = int(arg)
            if k >= 1:
                return {"front_update": name, "front_every_k_steps": k}
        if name == "displacement":
            d = float(arg)
            if math.isfinite(d) and d > 0:
                return {"front_update": name, "front_displacement": d}
    except ValueError:
        pass
    raise ValueError(
        f"front_update: expected 'every_step', 'every_k_steps:K' (K >= 1) or 'displacement:D' (D > 0 m), got {value!r}"
    )


# --- errors against the reference --------------------------------------------------------------


def _monotone(pressure: np.ndarray, loss: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # Curve rows come in pressure order; a repeated pressure (the closing row) keeps its last value.
    if len(pressure) == 0:
        return pressure, loss
    order = np.argsort(pressure, kind="stable")
    p, w = pressure[order], loss[order]
    keep = np.append(p[1:] != p[:-1], True)
    return p[keep], w[keep]


def max_curve_difference(
    p_ref: np.ndarray, w_ref: np.ndarray, p: np.ndarray, w: np.ndarray
) -> float:
    """Largest |water-loss difference| (kg/m^2) between two curves over their common pressure range.

    Both curves are taken as piecewise linear in pressure (Pa); the difference is evaluated at
    every pressure either curve recorded inside the common range [max of starts, min of ends],
    which is exact for piecewise-linear curves. NaN if the ranges do not overlap.
    """
    p_ref, w_ref = _monotone(np.asarray(p_ref, float), np.asarray(w_ref, float))
    p, w = _monotone(np.asarray(p, float), np.asarray(w, float))
    if len(p_ref) == 0 or len(p) == 0:
        return math.nan
    low, high = max(p_ref[0], p[0]), min(p_ref[-1], p[-1])
    if high < low:
        return math.nan
    grid = np.unique(np.concatenate([p_ref, p, [low, high]]))
    grid = grid[(grid >= low) & (grid <= high)]
    return float(np.max(np.abs(np.interp(grid, p_ref, w_ref) - np.interp(grid, p, w))))


def loss_at(pressure: np.ndarray, loss: np.ndarray, at: float) -> float:
    """Water loss (kg/m^2) at pressure ``at`` (Pa), linear along the curve; NaN if not reached."""
    p, w = _monotone(np.asarray(pressure, float), np.asarray(loss, float))
    if len(p) == 0 or at < p[0] or at > p[-1]:
        return math.nan
    return float(np.interp(at, p, w))


@dataclasses.dataclass(frozen=True)
class Outcome:
    """What one run yields for the comparison (SI: Pa, kg/m^2, s).

    ``wall_time_s`` is what the user waits (specimen generation, relaxation and drying);
    ``cpu_time_s`` the process CPU time over all threads, less disturbed by a loaded machine.
    """

    pressure: np.ndarray
    water_loss: np.ndarray
    air_entry_pressure: float
    end_pressure: float
    end_reason: str
    wall_time_s: float
    cpu_time_s: float
    steps: int
    front_evaluations: int
    relax_steps: int

    @classmethod
    def from_run(cls, run: Run, wall_time_s: float, cpu_time_s: float = math.nan) -> Outcome:
        c = run.curve
        air = run.events.air_entry
        end = run.events.end
        relax = run.metadata.get("relaxation") or {}
        return cls(
            pressure=np.asarray(c.pressure, float),
            water_loss=np.asarray(c.water_loss, float),
            air_entry_pressure=float(air["pressure"]) if air else math.nan,
            end_pressure=float(end["pressure"])
            if end
            else (float(c.pressure[-1]) if len(c) else math.nan),
            end_reason=str(end["reason"]) if end else "none",
            wall_time_s=float(wall_time_s),
            cpu_time_s=float(cpu_time_s),
            steps=int(c.steps[-1]) if len(c) else 0,
            front_evaluations=int(c.front_evaluations[-1]) if len(c) else 0,
            relax_steps=int(relax.get("steps", 0)),
        )


def compare(
    reference: Outcome, outcome: Outcome, loss_pressure: float = LOSS_PRESSURE
) -> dict[str, float]:
    """The four error measures of ``outcome`` against ``reference`` (signed, outcome - reference).

    ``max_water_loss_difference`` (kg/m^2, >= 0) over the common pressure range; the water loss at
    ``loss_pressure`` and its error (kg/m^2); the air-entry and end pressures and their errors
    (Pa). A quantity that one of the runs did not reach gives NaN.
    """
    w = loss_at(outcome.pressure, outcome.water_loss, loss_pressure)
    w_ref = loss_at(reference.pressure, reference.water_loss, loss_pressure)
    return {
        "max_water_loss_difference": max_curve_difference(
            reference.pressure, reference.water_loss, outcome.pressure, outcome.water_loss
        ),
        "water_loss_at_40kPa": w,
        "water_loss_at_40kPa_error": w - w_ref,
        "air_entry_pressure": outcome.air_entry_pressure,
        "air_entry_error": outcome.air_entry_pressure - reference.air_entry_pressure,
        "end_pressure": outcome.end_pressure,
        "end_pressure_error": outcome.end_pressure - reference.end_pressure,
    }


# --- running ------------------------------------------------------------------------------------


def _setting(plan: StudyPlan, knob: str | None, value: Any) -> dict[str, Any]:
    setting = dict(plan.reference)
    if knob is not None:
        if knob not in setting:
            raise ValueError(f"knobs: unknown knob {knob!r}; known: {', '.join(KNOBS)}")
        setting[knob] = value
    return setting


def _run_setting(plan: StudyPlan, setting: dict[str, Any], seed: int) -> Outcome:
    scene = plan.scene
    overrides = {} if setting["cutoff"] is None else {"cutoff": float(setting["cutoff"])}
    material = Material.preset(scene.material, **overrides)
    started, cpu_started = time.perf_counter(), time.process_time()
    specimen = Specimen.generate(
        float(setting["width"]), scene.height, scene.psd, scene.content, scene.film, seed
    )
    drying = Scene.drying(
        specimen,
        material,
        p_max=scene.p_max,
        rate=float(setting["rate"]),
        record_at=scene.record_at,
        beta=float(setting["beta"]),
        threads=setting["threads"],
        skin=None if setting["skin"] is None else float(setting["skin"]),
        relax_max_steps=int(setting["relax_max_steps"]),
        **front_policy(setting["front_update"]),
    )
    run = drying.run(progress=False)
    wall, cpu = time.perf_counter() - started, time.process_time() - cpu_started
    if run.metadata.get("status") == "interrupted":
        raise KeyboardInterrupt
    return Outcome.from_run(run, wall, cpu)


def _run_case(
    plan: StudyPlan, setting: dict[str, Any], seed: int, threads: int
) -> tuple[Outcome | None, str, float]:
    """One case on a Dask worker (see :mod:`drysusp.ensemble`): (outcome, "", wall) or (None, message, wall).

    A setting whose threads are None (all cores) runs on the ``threads`` the runner gives a task.
    """
    started = time.perf_counter()
    if setting["threads"] is None:
        setting = {**setting, "threads": int(threads)}
    try:
        return _run_setting(plan, setting, seed), "", time.perf_counter() - started
    except (_core.SimulationError, ValueError) as exc:
        return None, str(exc), time.perf_counter() - started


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
        from . import plot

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


def _plan_dict(plan: StudyPlan) -> dict[str, Any]:
    return {
        "name": plan.name,
        "scene": dataclasses.asdict(plan.scene),
        "reference": plan.reference,
        "knobs": {k: list(v) for k, v in plan.knobs.items()},
        "seeds": list(plan.seeds),
        "loss_pressure_Pa": plan.loss_pressure,
    }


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


def accuracy(
    quick: bool = False,
    out: str | os.PathLike[str] | None = None,
    seeds: Sequence[int] | None = None,
    knobs: Sequence[str] | None = None,
    progress: bool = True,
    plan: StudyPlan | None = None,
    width: float | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> StudyTable:
    """Runs the accuracy-versus-cost study and returns its :class:`StudyTable`.

    Args:
        quick: the small quick scene (:func:`quick_plan`) instead of the paper's standard scene
            (:func:`standard_plan`, 2 mm x 0.2 mm: long).
        out: directory for ``accuracy.csv``, ``accuracy.md``, ``accuracy.json`` and the Pareto plot
            ``accuracy.png``; the files are rewritten after every run, so a stopped study keeps
            what it measured.
        seeds: seeds of the specimen (the first runs the knobs; all run the reference).
        knobs: names of the knobs to vary (default: all of the plan's, see :data:`KNOBS`).
        progress: one line per run on stderr.
        plan: a custom :class:`StudyPlan` (overrides ``quick``).
        width: a different specimen width, m (for a reduced-width standard study); the width
            knob then tries half of it.
        workers, scheduler: run the cases as Dask tasks, on a local cluster of ``workers``
            processes or on the existing cluster at ``scheduler``, like an ensemble
            (:mod:`drysusp.ensemble`). Cases that run side by side share the machine, so their
            wall times are those of a loaded machine. Default: one case after the other here.

    A run that fails numerically (``drysusp.SimulationError``) is kept as a row with status
    "failed" and the message. Ctrl-C stops after the current run with the table so far.
    """
    plan = plan if plan is not None else (quick_plan() if quick else standard_plan())
    if seeds is not None:
        chosen = tuple(int(s) for s in seeds)
        if not chosen or any(s < 0 for s in chosen):
            raise ValueError(f"seeds: expected one or more integers >= 0, got {list(seeds)!r}")
        plan = dataclasses.replace(plan, seeds=chosen)
    if width is not None:
        if (
            isinstance(width, bool)
            or not isinstance(width, (int, float))
            or not math.isfinite(width)
            or width <= 0
        ):
            raise ValueError(f"width: must be a finite number > 0 m, got {width!r}")
        plan = dataclasses.replace(
            plan,
            name=f"{plan.name} (width {width * 1e3:g} mm)",
            scene=dataclasses.replace(plan.scene, width=float(width)),
            reference={**plan.reference, "width": float(width)},
            knobs={**plan.knobs, "width": (float(width) / 2,)},
        )
    names = list(plan.knobs) if knobs is None else list(knobs)
    for name in names:
        if name not in plan.knobs:
            raise ValueError(
                f"knobs: unknown knob {name!r}; this plan varies: {', '.join(plan.knobs)}"
            )
    for value in plan.knobs.get("front_update", ()) + (plan.reference["front_update"],):
        front_policy(value)
    metadata: dict[str, Any] = {
        "drysusp_version": _core.__version__,
        "machine": f"{platform.machine()} {platform.processor() or platform.system()}, {os.cpu_count()} cores",
        "python": sys.version.split()[0],
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "command": "drysusp study accuracy"
        + (" --quick" if quick and plan.name.startswith("quick") else "")
        + (f" --width {width:g}" if width is not None else "")
        + (f" --seeds {' '.join(map(str, plan.seeds))}" if seeds is not None else "")
        + (f" --knobs {','.join(names)}" if knobs is not None else "")
        + (f" --out {out}" if out else "")
        + (f" --workers {workers}" if workers is not None else "")
        + (f" --scheduler {scheduler}" if scheduler else ""),
        "units": {"wall_time_s": "s", "water_loss": "kg/m^2", "pressure": "Pa"},
    }
    table = StudyTable(plan, [], metadata)
    started = time.perf_counter()
    jobs: list[tuple[str, Any, int]] = [("reference", "reference", plan.seeds[0])]
    jobs += [(name, value, plan.seeds[0]) for name in names for value in plan.knobs[name]]
    jobs += [("seed", seed, seed) for seed in plan.seeds[1:]]
    reference: Outcome | None = None
    seed_reference: Outcome | None = None
    cluster = None
    futures: list[Any] = []
    if workers is not None or scheduler is not None:
        from . import ensemble

        cluster = ensemble._Cluster(workers, scheduler, len(jobs), None)
        metadata["where"] = cluster.where
        futures = [
            cluster.client.submit(
                _run_case,
                plan,
                _setting(plan, None if knob in ("reference", "seed") else knob, value),
                seed,
                cluster.threads,
                pure=False,
            )
            for knob, value, seed in jobs
        ]
    try:
        for index, (knob, value, seed) in enumerate(jobs):
            setting = _setting(plan, None if knob in ("reference", "seed") else knob, value)
            t0 = time.perf_counter()
            try:
                if cluster is None:
                    outcome = _run_setting(plan, setting, seed)
                else:
                    result, message, wall = futures[index].result()
                    if result is None:
                        raise _core.SimulationError(message)
                    outcome = result
            except (_core.SimulationError, ValueError) as exc:
                if knob == "reference":
                    raise
                wall = time.perf_counter() - t0 if cluster is None else wall
                table.rows.append(_row(knob, value, seed, None, None, "failed", str(exc), wall))
            else:
                if knob == "reference":
                    reference = seed_reference = outcome
                base = seed_reference if knob == "seed" else reference
                assert base is not None
                table.rows.append(
                    _row(
                        knob, value, seed, outcome, compare(base, outcome, plan.loss_pressure), "ok"
                    )
                )
            if progress:
                r = table.rows[-1]
                print(
                    f"[{index + 1}/{len(jobs)}] {knob}={r['value']} seed {seed}: {r['status']}, "
                    f"{r['wall_time_s']:.1f} s, max dW {r['max_water_loss_difference']:.3g} kg/m^2",
                    file=sys.stderr,
                    flush=True,
                )
            metadata["total_wall_time_s"] = time.perf_counter() - started
            if out is not None:
                table.write(out)
    except KeyboardInterrupt:
        metadata["status"] = "interrupted"
    else:
        metadata["status"] = "finished"
    finally:
        if cluster is not None:
            cluster.close()
    metadata["total_wall_time_s"] = time.perf_counter() - started
    if out is not None and table.rows:
        table.write(out)
    return table


# --- command line -------------------------------------------------------------------------------


def add_cli(subparsers: Any) -> argparse.ArgumentParser:
    """Registers ``study accuracy [--quick] --out DIR [--seeds ...] [--width M] [--knobs ...]`` on ``subparsers``.

    The parser sets ``func``: call ``args.func(args)``, which runs the study and returns the exit
    status (0 done, 130 stopped by Ctrl-C).
    """
    study = subparsers.add_parser("study", help="numerical studies (accuracy versus cost)")
    kinds = study.add_subparsers(dest="study", metavar="STUDY", required=True)
    acc = kinds.add_parser(
        "accuracy",
        help="vary one numerical knob at a time against a reference; table + Pareto plot",
        description="Runs the accuracy-versus-cost study and writes accuracy.csv, accuracy.md, "
        "accuracy.json and accuracy.png to --out (see docs/accuracy.md).",
    )
    acc.add_argument(
        "--quick",
        action="store_true",
        help="the small quick scene (minutes) instead of the 2 mm standard scene",
    )
    acc.add_argument("--out", required=True, help="output directory")
    acc.add_argument(
        "--seeds", type=int, nargs="+", default=None, help="specimen seeds (default 1 2 3)"
    )
    acc.add_argument(
        "--width",
        type=float,
        default=None,
        help="specimen width in m (default: the scene's; 2e-3 standard)",
    )
    acc.add_argument("--knobs", default=None, help=f"comma-separated subset of: {','.join(KNOBS)}")
    acc.add_argument("--no-progress", action="store_true", help="no line per run on stderr")
    where = acc.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        default=None,
        help="run the cases on a local Dask cluster of N worker processes",
    )
    where.add_argument(
        "--scheduler",
        default=None,
        help="run the cases on the Dask cluster at this address (tcp://host:8786)",
    )
    acc.set_defaults(func=_run_accuracy_cli)
    return acc


def _run_accuracy_cli(args: argparse.Namespace) -> int:
    knobs = None if args.knobs is None else [k.strip() for k in args.knobs.split(",") if k.strip()]
    table = accuracy(
        quick=args.quick,
        out=args.out,
        seeds=args.seeds,
        knobs=knobs,
        progress=not args.no_progress,
        width=args.width,
        workers=args.workers,
        scheduler=args.scheduler,
    )
    print(f"{len(table)} runs written to {args.out}", file=sys.stderr)
    return 130 if table.metadata.get("status") == "interrupted" else 0
