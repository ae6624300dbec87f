"""A change of an option judged over seeds, the way issue 39 asks a default change to be judged:
the scene at each seed with option set A and with option set B, side by side.

    python benches/seed_ab.py --out DIR --seeds 1 2 3 4 5 \\
        --a relaxation.force_tolerance=1e-3 --b relaxation.force_tolerance=5e-3 [--jobs 2]

Each ``--a``/``--b`` item is ``table.key=value`` as a scene file writes it (``front.update=
every_k_steps``, ``specimen.width_m=8e-3``); text values are quoted for you. Runs go to
``DIR/a/seed_S`` and ``DIR/b/seed_S`` (``drysusp run``, one thread each, ``--jobs`` at a time; a
finished run is not run again, a stopped one is resumed). Printed (Markdown): per seed the water loss
at 40 kPa, the largest difference between the two curves, the first air entry and the first deep
gap, the relaxation and drying steps, the fronts and the wall time; then the tolerances:

- water loss at 40 kPa: median relative difference within 0.5 %;
- the curve: largest difference within the seed scatter (rms over seeds of the largest difference
  of seed s to the first seed, set A);
- first entry and first deep gap: differences within their seed scatter (rms of seed s - first
  seed, set A).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import math
import pathlib
import statistics
import subprocess
import sys

from drysusp.observables import LOSS_PRESSURE, summary
from drysusp.results import load
from drysusp.study import max_curve_difference


def _literal(value: str) -> str:
    """A TOML literal for ``value``: numbers and booleans as they are, anything else quoted."""
    if value in ("true", "false") or value.startswith('"'):
        return value
    try:
        float(value)
    except ValueError:
        return json.dumps(value)
    return value


def scene_text(items: list[str], seed: int) -> str:
    """The scene file of one run: ``items`` (``table.key=value``) and the seed, one thread."""
    tables: dict[str, list[str]] = {"specimen": [f"seed = {seed}"], "output": ["threads = 1"]}
    for item in items:
        key, sep, value = item.partition("=")
        table, dot, name = key.strip().partition(".")
        if not sep or not dot:
            raise SystemExit(f"seed_ab.py: {item!r} is not table.key=value")
        tables.setdefault(table, []).append(f"{name} = {_literal(value.strip())}")
    return "".join(
        f"[{t}]\n" + "".join(f"{line}\n" for line in lines) for t, lines in tables.items()
    )


def _status(directory: pathlib.Path) -> str | None:
    meta = directory / "metadata.json"
    return json.loads(meta.read_text(encoding="utf-8")).get("status") if meta.exists() else None


def run_one(directory: pathlib.Path, text: str) -> None:
    """Runs one scene into ``directory``; a finished run is kept, a stopped one resumed."""
    status = _status(directory)
    if status == "finished":
        return
    directory.parent.mkdir(parents=True, exist_ok=True)
    scene = directory.with_suffix(".toml")
    scene.write_text(text, encoding="utf-8")
    where = ["--resume", str(directory)] if status else [str(scene), "--out", str(directory)]
    cmd = [sys.executable, "-m", "drysusp", "run", *where, "--no-plots", "--no-progress"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def _curve_difference(a, b) -> float:
    """Largest |water loss B - water loss A| (kg/m^2) over the pressures both curves reach, as
    the accuracy study measures it."""
    return max_curve_difference(
        a.curve.pressure, a.curve.water_loss, b.curve.pressure, b.curve.water_loss
    )


def _rms(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return math.sqrt(sum(v * v for v in finite) / len(finite)) if finite else math.nan


def _kpa(value: float) -> str:
    return f"{value / 1e3:.2f}" if math.isfinite(value) else "none"


def table(out: pathlib.Path, seeds: list[int]) -> str:
    rows, loss_diffs, curve_diffs, entry_diffs, gap_diffs = [], [], [], [], []
    runs = {(s, x): load(out / x / f"seed_{s}") for s in seeds for x in "ab"}
    sums = {k: summary(r) for k, r in runs.items()}
    for s in seeds:
        (ra, rb), (sa, sb) = (runs[s, "a"], runs[s, "b"]), (sums[s, "a"], sums[s, "b"])
        wa, wb = sa["water_loss_at_40kPa"], sb["water_loss_at_40kPa"]
        loss_diffs.append((wb - wa) / wa)
        curve_diffs.append(_curve_difference(ra, rb))
        ea, eb = sa["air_entry_pressure"], sb["air_entry_pressure"]
        ga, gb = sa["first_deep_gap_pressure"], sb["first_deep_gap_pressure"]
        entry_diffs.append(eb - ea)
        gap_diffs.append(gb - ga)
        ma, mb = ra.metadata, rb.metadata
        rows.append(
            f"| {s} | {wa:.5f} | {wb:.5f} | {100 * loss_diffs[-1]:+.3f} % | {curve_diffs[-1]:.2e} "
            f"| {_kpa(ea)} / {_kpa(eb)} | {_kpa(ga)} / {_kpa(gb)} "
            f"| {ma['relaxation']['steps']} / {mb['relaxation']['steps']} "
            f"| {ma['stats']['steps']} / {mb['stats']['steps']} "
            f"| {ma['stats']['front_evaluations']} / {mb['stats']['front_evaluations']} "
            f"| {ma['wall_time_s']:.1f} / {mb['wall_time_s']:.1f} |"
        )
    first = seeds[0]
    curve_scatter = _rms([_curve_difference(runs[first, "a"], runs[s, "a"]) for s in seeds[1:]])
    entry_scatter = _rms(
        [sums[s, "a"]["air_entry_pressure"] - sums[first, "a"]["air_entry_pressure"] for s in seeds]
    )
    gap_scatter = _rms(
        [
            sums[s, "a"]["first_deep_gap_pressure"] - sums[first, "a"]["first_deep_gap_pressure"]
            for s in seeds
        ]
    )
    wall = [runs[s, x].metadata["wall_time_s"] for s in seeds for x in "ab"]
    wall_a, wall_b = wall[0::2], wall[1::2]
    loss_median = statistics.median(loss_diffs)
    head = (
        f"| seed | W({LOSS_PRESSURE / 1e3:.0f} kPa) A | B | difference | largest curve difference "
        "(kg/m^2) | first entry A / B (kPa) | first deep gap A / B (kPa) | relaxation steps A / B "
        "| drying steps A / B | fronts A / B | wall A / B (s) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|"
    )
    finite_entry = [abs(d) for d in entry_diffs if math.isfinite(d)]
    lines = [
        head,
        *rows,
        "",
        f"- water loss at 40 kPa: median {100 * loss_median:+.3f} % (range "
        f"{100 * min(loss_diffs):+.3f} to {100 * max(loss_diffs):+.3f} %), tolerance 0.5 %: "
        f"{'within' if abs(loss_median) <= 0.005 else 'NOT within'}",
        f"- the curve: largest difference {max(curve_diffs):.2e} kg/m^2 against a seed scatter of "
        f"{curve_scatter:.2e}: {'within' if max(curve_diffs) <= curve_scatter else 'NOT within'}",
        f"- first entry: differences {', '.join(f'{d / 1e3:+.2f}' for d in entry_diffs)} kPa "
        f"(median |d| {statistics.median(finite_entry) / 1e3 if finite_entry else math.nan:.2f}) "
        f"against a seed scatter of {entry_scatter / 1e3:.2f} kPa",
        f"- first deep gap: differences "
        f"{', '.join('n/a' if not math.isfinite(d) else f'{d / 1e3:+.2f}' for d in gap_diffs)} kPa "
        f"against a seed scatter of {gap_scatter / 1e3:.2f} kPa (n/a: none in one of the runs)",
        f"- wall time, one thread per run: median A {statistics.median(wall_a):.1f} s, B "
        f"{statistics.median(wall_b):.1f} s ({statistics.median(wall_a) / statistics.median(wall_b):.2f}x)",
    ]
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--out", required=True, type=pathlib.Path)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    p.add_argument("--a", nargs="*", default=[], help="table.key=value items of set A")
    p.add_argument("--b", nargs="*", default=[], help="table.key=value items of set B")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (one thread each)")
    p.add_argument("--table-only", action="store_true", help="tabulate the runs already in --out")
    args = p.parse_args()
    if not args.table_only:
        todo = [
            (args.out / x / f"seed_{s}", scene_text(items, s))
            for s in args.seeds
            for x, items in (("a", args.a), ("b", args.b))
        ]
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for future in [pool.submit(run_one, d, t) for d, t in todo]:
                future.result()
    sys.stdout.write(table(args.out, args.seeds) + "\n")


if __name__ == "__main__":
    main()
