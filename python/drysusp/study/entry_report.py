"""The air-entry study's analysis (docs/cracking.md): first events per group, site densities per
variant (interior and edge band apart), the weakest-link check of the reference variant, the
critical pressures, the verdicts of the plan's comparisons, and the report files.

Units: pressures Pa, widths and lengths mm, densities 1/mm (sites per mm of surface).
"""

from __future__ import annotations

import math
import pathlib
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import io
from . import entry_power_law as pl
from . import entry_stats as es
from .entry_plan import FIRST_EVENTS, Comparison, EntryPlan
from .entry_runs import RunRecord

#: Spacing of the pressure grid on which densities and survivals are evaluated, Pa.
PRESSURE_STEP = 250.0
#: Site kinds whose densities the study estimates: (name, RunRecord field, label).
SITE_KINDS: tuple[tuple[str, str, str], ...] = (
    ("entry", "entry_sites", "air-entry sites"),
    ("deep_gap", "deep_gap_sites", "deep-gap sites"),
)
REPORT_JSON = io.AIR_ENTRY_REPORT
REPORT_MD = "air_entry.md"


def pressure_grid(records: Sequence[RunRecord]) -> np.ndarray:
    """Every ``PRESSURE_STEP`` Pa from 0 to the largest run end (the last step at or below it:
    a run ends a fraction of a Pa past p_max)."""
    top = max((r.end for r in records), default=0.0)
    return np.arange(0.0, math.floor(top / PRESSURE_STEP) * PRESSURE_STEP + 1.0, PRESSURE_STEP)


def edge_band(record: RunRecord, band_dmax: float) -> float:
    """Width of the edge band at each side face, m: ``band_dmax`` largest diameters."""
    return band_dmax * record.d_max


def _sites_in(record: RunRecord, field: str, where: str, band_dmax: float) -> list[float]:
    """Opening pressures of a run's sites in the interior, in the edge bands, or all."""
    b = edge_band(record, band_dmax)
    out = []
    for x, p in getattr(record, field):
        at_edge = x < b or x > record.width - b
        if where == "all" or (where == "edge") == at_edge:
            out.append(p)
    return out


def _length_mm(record: RunRecord, where: str, band_dmax: float) -> float:
    """Surface length a run offers to the sites of ``where``, mm."""
    b = min(edge_band(record, band_dmax), record.width / 2)
    length = {"all": record.width, "edge": 2 * b, "interior": record.width - 2 * b}[where]
    return max(length, 0.0) * 1e3


def density(
    records: Sequence[RunRecord], field: str, where: str, band_dmax: float, grid: np.ndarray
) -> dict[str, Any]:
    """The pooled site density of ``records`` (``es.site_density``), per mm of ``where``."""
    kept = [r for r in records if _length_mm(r, where, band_dmax) > 0]
    return es.site_density(
        [np.asarray(_sites_in(r, field, where, band_dmax), dtype=float) for r in kept],
        np.array([_length_mm(r, where, band_dmax) for r in kept]),
        np.array([r.end for r in kept]),
        grid,
    )


def specimen_density(
    records: Sequence[RunRecord], band_dmax: float, width_mm: float, grid: np.ndarray
) -> dict[str, Any]:
    """Air-entry sites expected per mm of a specimen of ``width_mm`` with its two edge bands:
    (lambda_interior (W - 2b) + lambda_edge 2b) / W, with the bands combined end to end (a
    conservative interval). The input of the weakest-link check at that width."""
    inner = density(records, "entry_sites", "interior", band_dmax, grid)
    edge = density(records, "entry_sites", "edge", band_dmax, grid)
    b_mm = band_dmax * float(np.median([r.d_max for r in records])) * 1e3
    wi, we = max(width_mm - 2 * b_mm, 0.0), min(2 * b_mm, width_mm)
    out = {"pressure": grid}
    for key in ("density", "lo", "hi"):
        out[key] = (np.nan_to_num(inner[key]) * wi + np.nan_to_num(edge[key]) * we) / width_mm
    out["count"] = inner["count"] + edge["count"]
    out["exposure"] = inner["exposure"] + edge["exposure"]
    return out


def _interior_fits(records: Sequence[RunRecord], band_dmax: float) -> tuple[dict, dict]:
    """The power law (p / p0)^m and the shifted one ((p - p_t) / p0)^m of the interior air-entry
    sites (``entry_power_law``), fitted to the same pooled runs."""
    kept = [r for r in records if _length_mm(r, "interior", band_dmax) > 0]
    data = (
        [np.asarray(_sites_in(r, "entry_sites", "interior", band_dmax), dtype=float) for r in kept],
        np.array([_length_mm(r, "interior", band_dmax) for r in kept]),
        np.array([r.end for r in kept]),
    )
    return pl.power_law_fit(*data), pl.shifted_power_law_fit(*data)


def _fit_summary(fit: dict, grid: np.ndarray, interior: dict, shifted: bool) -> dict[str, Any]:
    curve = pl.shifted_power_law_density if shifted else pl.power_law_density
    return {
        **{k: v for k, v in fit.items() if k != "resamples"},
        "pressure": grid,
        "density": curve(fit, grid),
        "distance": pl.density_fit_distance(fit, interior),
    }


def _first_events(records: Sequence[RunRecord], name: str) -> tuple[np.ndarray, np.ndarray]:
    pairs = [r.first_event(name) for r in records]
    return np.array([p for p, _ in pairs], dtype=float), np.array([o for _, o in pairs], dtype=bool)


def _spread(values: Sequence[float]) -> dict[str, float]:
    """Median, min and max of the finite values (NaN for none)."""
    v = np.array([x for x in values if math.isfinite(x)], dtype=float)
    if not len(v):
        return {"median": math.nan, "min": math.nan, "max": math.nan}
    return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max())}


def _group_summary(records: Sequence[RunRecord]) -> dict[str, Any]:
    walls = [r.wall_time_s for r in records if math.isfinite(r.wall_time_s)]
    steps, survival = es.kaplan_meier(*_first_events(records, "air_entry"))
    return {
        "runs": len(records),
        "seeds": [r.seed for r in records],
        "wall_time_s_median": float(np.median(walls)) if walls else math.nan,
        "wall_time_s_total": float(np.sum(walls)) if walls else math.nan,
        "left_mold": sum(r.left_mold for r in records),
        "above_rim_max": max((r.above_rim_max for r in records), default=0),
        "water_loss_at_40kPa": _spread([r.water_loss_at_40kPa for r in records]),
        "sites_per_run": float(np.mean([len(r.entry_sites) for r in records]))
        if records
        else math.nan,
        "first": {
            name: es.first_event_summary(*_first_events(records, name)) for name, _ in FIRST_EVENTS
        },
        "entry_survival": {"pressure": steps, "S": survival},
    }


def _curing_threshold(critical: dict[str, Any] | None) -> dict[str, Any] | None:
    """The recommended curing threshold from the reference variant's critical pressure at the
    smallest probability: the estimate of the fitted law the likelihood ratio prefers (plain or
    shifted power law; it extrapolates below the lowest observed entry, where the empirical
    density has no site), else the empirical one; None without either."""
    if critical is None:
        return None
    law = critical["shifted_power_law" if critical["preferred"] == "shifted" else "power_law"]
    if math.isfinite(law["pressure"]):
        chosen = {
            "pressure": law["pressure"],
            "lo": law["lo"],
            "hi": law["hi"],
            "source": law["model"],
        }
    elif math.isfinite(critical["pressure"]):
        chosen = {
            "pressure": critical["pressure"],
            "lo": critical["lo"],
            "hi": critical["hi"],
            "source": "empirical density",
        }
    else:
        return None
    return {
        **chosen,
        "probability": critical["probability"],
        "length_mm": critical["length_mm"],
        "below_lowest_observed": bool(chosen["pressure"] < critical["lowest_observed"]),
        "lowest_observed": critical["lowest_observed"],
    }


def _at(records: Sequence[RunRecord], variant: str, width_mm: float) -> list[RunRecord]:
    return [r for r in records if r.variant == variant and math.isclose(r.width * 1e3, width_mm)]


def _compare(
    c: Comparison, records: Sequence[RunRecord], width_a: float, width_b: float
) -> dict[str, Any]:
    """A comparison's log-rank test and verdict on the first air entries of its two groups."""
    a, b = _at(records, c.a, width_a), _at(records, c.b, width_b)
    result = es.compare_first_events(*_first_events(a, "air_entry"), *_first_events(b, "air_entry"))
    return {
        **vars(c),
        **result,
        "n_a": len(a),
        "n_b": len(b),
        "verdict": _verdict(c.expect, result),
    }


def _size_effect(plan: EntryPlan, records: Sequence[RunRecord]) -> list[dict[str, Any]]:
    """The paper's "material parameter" read literally: the reference variant's first air entry
    at the narrowest width against each wider one (expected equal)."""
    widths = sorted(plan.widths[plan.reference])
    out = []
    for wide in widths[1:]:
        if not (_at(records, plan.reference, widths[0]) and _at(records, plan.reference, wide)):
            continue
        c = Comparison(
            f"the first air entry does not depend on the specimen width ({wide:g} mm against {widths[0]:g} mm)",
            'section 1: "a material parameter of the suspension"',
            plan.reference,
            plan.reference,
            wide,
            "equal",
        )
        out.append({**_compare(c, records, widths[0], wide), "width_a_mm": widths[0]})
    return out


def _verdict(expect: str, comparison: dict[str, Any]) -> str:
    """confirmed / refuted / not decidable, at the comparison's confidence."""
    if not comparison["decided"]:
        return "not decidable"
    if expect == "equal":
        return "refuted"
    return "confirmed" if comparison["direction"] == expect else "refuted"


#: Fewer runs at the tested width leave the weakest-link check undecided (its KS critical
#: distance exceeds 0.7 and a median interval needs two runs).
MIN_RUNS_FOR_CHECK = 3


def _width_check(ref: Sequence[RunRecord], width: float, band_dmax: float, grid: np.ndarray) -> Any:
    """The first entries at ``width`` (mm) against the weakest-link prediction from the runs of
    the other widths."""
    others = [r for r in ref if round(r.width * 1e3, 9) != width]
    observed = [r for r in ref if round(r.width * 1e3, 9) == width]
    predicted = specimen_density(others, band_dmax, width, grid)
    check = es.weakest_link_check(predicted, width, *_first_events(observed, "air_entry"))
    if len(observed) < MIN_RUNS_FOR_CHECK:
        check["supported"] = None
    survival = {
        "pressure": grid,
        "S": es.weakest_link_survival(predicted["density"], width),
        "S_lo": es.weakest_link_survival(predicted["hi"], width),
        "S_hi": es.weakest_link_survival(predicted["lo"], width),
    }
    from_widths = sorted({round(r.width * 1e3, 9) for r in others})
    return {"width_mm": width, "from_widths_mm": from_widths, **check, "prediction": survival}


def _weakest_link(plan: EntryPlan, records: Sequence[RunRecord], grid: np.ndarray) -> Any:
    """The reference variant's first entries at each width against the prediction from its other
    widths, the widest first; None with a single width. ``supported`` is None with fewer than
    ``MIN_RUNS_FOR_CHECK`` runs at the width."""
    ref = [r for r in records if r.variant == plan.reference]
    widths = sorted({round(r.width * 1e3, 9) for r in ref})
    if len(widths) < 2:
        return None
    checks = [_width_check(ref, w, plan.edge_band_dmax, grid) for w in reversed(widths)]
    return {
        **checks[0],
        "by_width": [{k: v for k, v in c.items() if k != "prediction"} for c in checks],
    }


def analyse(plan: EntryPlan, records: Sequence[RunRecord]) -> dict[str, Any]:
    """Every number of the report, from the runs' records (see the module's docstring)."""
    grid = pressure_grid(records)
    groups = []
    for variant, width_mm, _ in plan.groups():
        mine = [
            r for r in records if r.variant == variant and math.isclose(r.width * 1e3, width_mm)
        ]
        groups.append({"variant": variant, "width_mm": width_mm, **_group_summary(mine)})
    densities: dict[str, Any] = {}
    critical: dict[str, Any] = {}
    for variant in plan.variants:
        mine = [r for r in records if r.variant == variant]
        if not mine:
            continue
        densities[variant] = {
            kind: {
                where: density(mine, field, where, plan.edge_band_dmax, grid)
                for where in ("interior", "edge")
            }
            for kind, field, _ in SITE_KINDS
        }
        interior = densities[variant]["entry"]["interior"]
        plain, shifted = _interior_fits(mine, plan.edge_band_dmax)
        entry = densities[variant]["entry"]
        entry["power_law"] = _fit_summary(plain, grid, interior, shifted=False)
        entry["shifted_power_law"] = _fit_summary(shifted, grid, interior, shifted=True)
        critical[variant] = [
            {
                "probability": q,
                "length_mm": plan.length_mm,
                **es.critical_pressure(interior, plan.length_mm, q),
                "power_law": pl.power_law_critical_pressure(plain, plan.length_mm, q),
                "shifted_power_law": pl.shifted_power_law_critical_pressure(
                    shifted, plan.length_mm, q
                ),
                "preferred": shifted["preferred"],
            }
            for q in plan.probabilities
        ]
    comparisons = [
        _compare(c, records, c.width_mm, c.width_mm)
        for c in plan.comparisons
        if _at(records, c.a, c.width_mm) and _at(records, c.b, c.width_mm)
    ]
    reference = critical.get(plan.reference) or []
    smallest = min(reference, key=lambda c: c["probability"], default=None)
    curing = _curing_threshold(smallest)
    return {
        "plan": plan.to_dict(),
        "pressure_step_Pa": PRESSURE_STEP,
        "groups": groups,
        "densities": densities,
        "critical": critical,
        "curing_threshold": None if curing is None else {"variant": plan.reference, **curing},
        "weakest_link": _weakest_link(plan, records, grid),
        "comparisons": comparisons,
        "size_effect": _size_effect(plan, records),
    }


# --- the report files -----------------------------------------------------------------------------


def _kpa(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, float) and math.isinf(value):
        return "unbounded"
    return f"{value / 1e3:.1f}"


def _interval(lo: Any, hi: Any) -> str:
    return "-" if _kpa(lo) == "-" else f"{_kpa(lo)}-{_kpa(hi)}"


def markdown(analysis: dict[str, Any]) -> str:
    """The report as Markdown: groups, first events, critical pressures, weakest link, verdicts."""
    lines = ["# Air entry as a material property", ""]
    lines += [
        "## First events per group (kPa: Kaplan-Meier median [bootstrap 95 % interval], quartiles; censored at the run's end)",
        "",
        "| variant | W (mm) | runs | "
        + " | ".join(label for _, label in FIRST_EVENTS)
        + " | water loss at 40 kPa (kg/m^2: median, range) | median wall time (s) | most above the rim / left the mold |",
        "|---|---|---|" + "---|" * len(FIRST_EVENTS) + "---|---|---|",
    ]
    for g in analysis["groups"]:
        cells = []
        for name, _ in FIRST_EVENTS:
            f = g["first"][name]
            cells.append(
                f"{_kpa(f['median'])} [{_interval(f['median_lo'], f['median_hi'])}], {_kpa(f['q25'])}-{_kpa(f['q75'])} ({f['censored']} cens.)"
            )
        wall, w40 = g["wall_time_s_median"], g["water_loss_at_40kPa"]
        lines.append(
            f"| {g['variant']} | {g['width_mm']:g} | {g['runs']} | "
            + " | ".join(cells)
            + f" | {w40['median']:.4f} ({w40['min']:.4f}-{w40['max']:.4f}) | {wall:.0f} | {g['above_rim_max']} / {g['left_mold']} |"
        )
    lines += ["", "## Critical pressure (interior sites, weakest link)", ""]
    lines += [
        "| variant | surface (mm) | probability | empirical (kPa) | 95 % interval | below the lowest entry seen | power law (kPa) | shifted power law (kPa) | preferred (likelihood ratio) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for variant, rows in analysis["critical"].items():
        for c in rows:
            law, shifted = c["power_law"], c["shifted_power_law"]
            lines.append(
                f"| {variant} | {c['length_mm']:g} | {c['probability']:g} | {_kpa(c['pressure'])} | {_interval(c['lo'], c['hi'])} | "
                f"{'yes: extrapolation' if c['extrapolation'] else 'no'} | {_kpa(law['pressure'])} [{_interval(law['lo'], law['hi'])}] | "
                f"{_kpa(shifted['pressure'])} [{_interval(shifted['lo'], shifted['hi'])}] | {c['preferred']} |"
            )
    lines += [
        "",
        "Fits of the interior sites (Lambda per mm; the distance is the largest gap to the empirical density, relative to its largest value):",
        "",
        "| variant | power law p0 (kPa), m | distance | shifted: p_t (kPa), p0 (kPa), m | distance | LR p-value |",
        "|---|---|---|---|---|---|",
    ]
    for variant, kinds in analysis["densities"].items():
        a, b = kinds["entry"]["power_law"], kinds["entry"]["shifted_power_law"]
        lines.append(
            f"| {variant} | {_kpa(a['p0'])}, {a['m']:.2f} | {a['distance']:.2f} | "
            f"{_kpa(b['p_t'])}, {_kpa(b['p0'])}, {b['m']:.2f} | {b['distance']:.2f} | {b['lr_p_value']:.3g} |"
        )
    cure = analysis["curing_threshold"]
    if cure:
        lines += [
            "",
            f"Curing threshold (`[curing] threshold_of_study`): **{_kpa(cure['pressure'])} kPa** "
            f"({cure['source']}, {cure['variant']}, probability {cure['probability']:g} over {cure['length_mm']:g} mm; "
            f"interval {_interval(cure['lo'], cure['hi'])} kPa; lowest entry seen {_kpa(cure['lowest_observed'])} kPa).",
        ]
    wl = analysis["weakest_link"]
    lines += ["", "## Weakest-link check", ""]
    if wl is None:
        lines.append("One width only: no check.")
    else:
        lines += [
            "| W (mm) | predicted from W (mm) | runs | predicted median (kPa) | observed median (kPa) | KS distance (to the band) | KS critical | verdict |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for c in wl["by_width"]:
            verdict = {
                True: "supported",
                False: "not supported",
                None: f"not decidable ({c['n']} runs)",
            }
            lines.append(
                f"| {c['width_mm']:g} | {', '.join(f'{w:g}' for w in c['from_widths_mm'])} | {c['n']} | "
                f"{_kpa(c['predicted_median'])} [{_interval(c['predicted_median_lo'], c['predicted_median_hi'])}] | "
                f"{_kpa(c['observed_median'])} [{_interval(c['observed_median_lo'], c['observed_median_hi'])}] | "
                f"{c['ks_distance']:.2f} ({c['ks_distance_band']:.2f}) | {c['ks_critical']:.2f} | **{verdict[c['supported']]}** |"
            )
    lines += ["", "## Verdicts (log-rank test of the first air entry, 95 %)", ""]
    lines += [
        "| statement | source | W (mm) | median a / b (kPa) | p | verdict | seeds per group to decide |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in analysis["comparisons"] + analysis["size_effect"]:
        need = c["seeds_needed"]
        lines.append(
            f"| {c['statement']} | {c['source']} | {c['width_mm']:g} | {_kpa(c['median_a'])} / {_kpa(c['median_b'])} | {c['p_value']:.3f} | {c['verdict']} | {need if c['verdict'] == 'not decidable' else '-'} |"
        )
    return "\n".join(lines) + "\n"


def write_report(out: str | pathlib.Path, analysis: dict[str, Any]) -> None:
    """``air_entry.json`` and ``air_entry.md`` in ``out``."""
    out = pathlib.Path(out)
    io.write_json(out / REPORT_JSON, analysis)
    io.write_text(out / REPORT_MD, markdown(analysis))
