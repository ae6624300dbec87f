"""Fig. 11 and Fig. 12: three particle size distributions at 1 mm (Fig. 12 draws Fig. 11's runs)."""

from __future__ import annotations

from typing import Any

from .. import plot
from .common import FIG12_PRESSURES, Case, Check, Runs, Settings, _quantity, _scene, _stats

# Fig. 11 and 12: particle size distributions at 1 mm.

PSDS = {"4-32": 50e-6, "2-32": 40e-6, "2-64": 50e-6}


def _fig11_plan(s: Settings) -> list[Case]:
    cases = []
    for psd, film in PSDS.items():
        w, h, _ = s.size(1e-3, 0.2e-3)
        f = film * h / 0.2e-3
        cases.append(
            Case(
                f"PSD {psd}",
                _scene(w, h, psd=psd, film=f, p_max=s.p_max(60e3), record_at=FIG12_PRESSURES),
                s.seeds_for(5),
            )
        )
    return cases


def _fig11_checks(runs: Runs, s: Settings) -> list[Check]:
    loss = {k: _stats(_quantity(v, "water_loss_at_40kPa")) for k, v in runs.items()}
    out = []
    for fine in ("PSD 2-32", "PSD 2-64"):
        a, b = loss[fine]["median"], loss["PSD 4-32"]["median"]
        d = _stats([] if a is None or b is None else [a - b])
        out.append(
            Check(
                f"smaller d_min steeper: water loss at 40 kPa, {fine} below 4-32",
                "kg/m^2",
                "< 0",
                d,
                "median difference < 0",
                d["median"] is not None and d["median"] < 0,
            )
        )
    entry = {k: _stats(_quantity(v, "air_entry_pressure")) for k, v in runs.items()}
    for k, e in entry.items():
        out.append(
            Check(
                f"first air entry, {k}",
                "Pa",
                None,
                e,
                "",
                None,
                "the paper finds no clear trend with the PSD (Fig. 12)",
            )
        )
    return out


def _fig11_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    ax = fig.subplots()
    plot.curve_groups(runs, ax)
    ax.set_title("Fig. 11: particle size distributions, W = 1 mm, H = 0.2 mm")


def _fig12_draw(runs: Runs, checks: list[Check], fig: Any) -> None:
    axes = fig.subplots(len(FIG12_PRESSURES), len(runs), squeeze=False)
    for j, (label, members) in enumerate(runs.items()):
        run = members[0]
        for i, p in enumerate(FIG12_PRESSURES):
            ax = axes[i, j]
            plot.arrangement(run.snapshots.nearest(p), run.metadata, ax=ax)
            ax.set_title(f"{label}, {ax.get_title()}", fontsize=7)
            ax.set_xlabel("")
            ax.set_ylabel("")
