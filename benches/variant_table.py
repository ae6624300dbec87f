"""The crack observables of reproductions side by side: median (min-max) over the seeds of each
case, one column per results directory (``drysusp reproduce TARGET --out DIR [--vary K=V]``).

    python benches/variant_table.py fig4 DIR_A DIR_B ...     # Markdown table on stdout

Reads DIR/<target>/data.csv (the per-member summary of ``drysusp.observables.summary``).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import pathlib
import statistics

QUANTITIES = (
    ("stress_ratio_at_30kPa", "K0 of the top band at 30 kPa", 1.0, "{:.3f}"),
    ("crack_opening_at_30kPa", "largest crack opening at 30 kPa (um)", 1e6, "{:.2f}"),
    ("gaps_at_30kPa", "gaps at 30 kPa", 1.0, "{:.0f}"),
    ("first_gap_pressure", "first gap (kPa)", 1e-3, "{:.1f}"),
    ("first_deep_gap_pressure", "first deep gap (kPa)", 1e-3, "{:.1f}"),
    ("air_entry_pressure", "first air entry (kPa)", 1e-3, "{:.1f}"),
    ("breach_pressure", "breach, notch one d_max deep (kPa)", 1e-3, "{:.1f}"),
    ("water_loss_at_40kPa", "water loss at 40 kPa (kg/m^2)", 1.0, "{:.4f}"),
)


def _column(path: pathlib.Path, target: str) -> dict[str, dict[str, list[float]]]:
    """case -> quantity -> the finite values over the seeds, and the count of seeds."""
    out: dict[str, dict[str, list[float]]] = {}
    with (path / target / "data.csv").open(encoding="utf-8") as f:
        for row in csv.DictReader(f):
            values = {k.split(" [")[0]: v for k, v in row.items()}
            case = out.setdefault(values["case"], {q: [] for q, *_ in QUANTITIES} | {"n": []})
            case["n"].append(1.0)
            for q, *_ in QUANTITIES:
                try:
                    v = float(values.get(q, "nan"))
                except ValueError:
                    v = math.nan
                if math.isfinite(v):
                    case[q].append(v)
    return out


def _cell(values: list[float], n: int, scale: float, fmt: str) -> str:
    if not values:
        return f"none of {n}"
    med = fmt.format(statistics.median(values) * scale)
    lo, hi = fmt.format(min(values) * scale), fmt.format(max(values) * scale)
    missing = f", {n - len(values)} of {n} none" if len(values) < n else ""
    return f"{med} ({lo}-{hi}){missing}"


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("target")
    p.add_argument("dirs", nargs="+")
    args = p.parse_args()
    columns = []
    for d in args.dirs:
        path = pathlib.Path(d)
        verdict = json.loads((path / args.target / "verdict.json").read_text(encoding="utf-8"))
        vary = verdict.get("vary") or {}
        label = ", ".join(f"{k} = {v}" for k, v in vary.items()) or "the paper's scene"
        columns.append((label, _column(path, args.target), verdict["wall_time_s"]))
    cases = list(columns[0][1])
    for case in cases:
        print(f"\n{args.target}, {case}\n")
        print("| quantity | " + " | ".join(label for label, _, _ in columns) + " |")
        print("|---|" + "---|" * len(columns))
        for q, name, scale, fmt in QUANTITIES:
            cells = [_cell(c[case][q], len(c[case]["n"]), scale, fmt) for _, c, _ in columns]
            print(f"| {name} | " + " | ".join(cells) + " |")
        print(
            "| wall time of the reproduction (s) | "
            + " | ".join(f"{w:.0f}" for *_, w in columns)
            + " |"
        )


if __name__ == "__main__":
    main()
