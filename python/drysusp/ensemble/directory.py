"""An ensemble directory read back (`Ensemble`, `load`), its members and figures."""

from __future__ import annotations

import json
import os
import pathlib
from typing import Any

import numpy as np

from .. import io
from .plan import STATUSES, SUMMARY_FILE
from .summary import _finite, _row_from_json, _stats_from_json

# --- reading an ensemble back, figures -----------------------------------------------------------


class Ensemble:
    """An ensemble directory: ``rows`` (one dict per member, id order), ``statistics``, ``info``."""

    def __init__(self, directory: pathlib.Path, summary: dict[str, Any]) -> None:
        self.directory = directory
        self.summary = summary
        self.grid: dict[str, list[Any]] = summary.get("grid", {})
        self.rows = [_row_from_json(r) for r in summary.get("members", [])]
        self.statistics = [_stats_from_json(s) for s in summary.get("statistics", [])]

    @classmethod
    def load(cls, directory: str | os.PathLike[str]) -> Ensemble:
        """Reads ``summary.json`` of an ensemble directory (also of one still running or stopped)."""
        path = pathlib.Path(directory)
        try:
            summary = json.loads((path / SUMMARY_FILE).read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise io.ResultsError(
                f"{path}: no {SUMMARY_FILE}, not a drysusp ensemble directory"
            ) from None
        except ValueError as exc:
            raise io.ResultsError(f"{path / SUMMARY_FILE}: corrupt: {exc}") from None
        if not isinstance(summary, dict) or summary.get("kind") != "drysusp-ensemble-summary":
            raise io.ResultsError(f"{path / SUMMARY_FILE}: not a drysusp ensemble summary")
        return cls(path, summary)

    @property
    def status(self) -> str:
        return str(self.summary.get("status"))

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        counts = self.summary.get("counts", {})
        return f"Ensemble({len(self)} members: {counts.get('finished', 0)} finished, {counts.get('failed', 0)} failed; status {self.status!r})"

    def member(self, member_id: str) -> Any:
        """The member's :class:`drysusp.Run` (its results directory read back)."""
        from ..results import load

        return load(self.directory / "members" / member_id)

    def curves(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """(pressure Pa, water loss kg/m^2) of every finished member, by id."""
        out = {}
        for row in self.rows:
            if row["status"] != "finished":
                continue
            data = io.read_curve(self.directory / "members" / row["id"] / "curve.csv")
            out[row["id"]] = (data["pressure"], data["water_loss"])
        return out

    def point_label(self, point: int) -> str:
        row = next(r for r in self.rows if int(r["point"]) == point)
        return ", ".join(f"{k}={row.get(k)}" for k in self.grid) or "all seeds"

    def table(self) -> str:
        """The statistics as text (pressures in kPa, water loss in kg/m^2)."""
        counts = self.summary.get("counts", {})
        lines = [
            f"{len(self)} members: "
            + ", ".join(f"{counts.get(s, 0)} {s}" for s in STATUSES if counts.get(s))
        ]
        scale = {"Pa": (1e-3, "kPa"), "kg/m^2": (1.0, "kg/m^2")}
        for s in self.statistics:
            f, unit = scale.get(s["unit"], (1.0, s["unit"]))

            def v(x: Any, f: float = f) -> str:
                return f"{x * f:.4g}" if _finite(x) else "-"

            label = self.point_label(int(s["point"]))
            cv = f" cv {s['cv']:.3f}" if _finite(s["cv"]) else ""
            lines.append(
                f"[{label}] {s['quantity']} ({unit}): n={s['n']}/{s['members']} median {v(s['median'])} "
                f"mean {v(s['mean'])}{cv} min {v(s['min'])} max {v(s['max'])}"
            )
        failed = [r for r in self.rows if r["status"] == "failed"]
        for r in failed:
            lines.append(f"failed {r['id']} (seed {r['seed']}): {r['message']}")
        return "\n".join(lines)

    def plot_curves(self, ax: Any = None) -> Any:
        """Capillary pressure (kPa) against water loss (kg/m^2): every finished member thin, and per
        grid point the median curve with the band from the least to the most water loss (Fig. 7 style).
        The median and band run up to the lowest end pressure of the point's members. Returns the
        Axes (:func:`drysusp.plot.ensemble_curves`)."""
        from .. import plot

        return plot.ensemble_curves(self, ax=ax)

    def plot_events(self, fig: Any = None) -> Any:
        """Histograms of the water loss at 40 kPa and the breach, knee, air-entry, crack and end
        pressures, per grid point; figure-level: returns the Figure
        (:func:`drysusp.plot.ensemble_events`)."""
        from .. import plot

        return plot.ensemble_events(self, fig=fig)

    def write_figures(self, out: str | os.PathLike[str] | None = None) -> list[pathlib.Path]:
        """Writes ``curves.png`` and ``events.png`` to ``out`` (default: the ensemble directory)."""
        import matplotlib.pyplot as plt

        directory = pathlib.Path(out) if out is not None else self.directory
        directory.mkdir(parents=True, exist_ok=True)
        ax = self.plot_curves()
        paths = [directory / "curves.png", directory / "events.png"]
        ax.figure.savefig(paths[0], dpi=150, bbox_inches="tight")
        plt.close(ax.figure)
        fig = self.plot_events()
        fig.savefig(paths[1], dpi=120, bbox_inches="tight")
        plt.close(fig)
        return paths


def load(directory: str | os.PathLike[str]) -> Ensemble:
    """Reads an ensemble directory back (see :meth:`Ensemble.load`)."""
    return Ensemble.load(directory)


def is_ensemble_directory(directory: str | os.PathLike[str]) -> bool:
    return (pathlib.Path(directory) / SUMMARY_FILE).is_file()
