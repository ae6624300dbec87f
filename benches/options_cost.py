"""What checking the options costs before a run: validating the default scene file (the
material built from its preset and overrides included), building its option groups, planning a
100-member ensemble grid (each member's scene validated), medians of repeated timings.

    python benches/options_cost.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import statistics
import timeit

from drysusp import ensemble, options, scenefile


def _median_ms(call, number: int, repeat: int) -> float:
    return statistics.median(timeit.repeat(call, number=number, repeat=repeat)) / number * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    config = scenefile.default()
    grid = ensemble.parse_grid(
        ["explicit.beta=0.05,0.1,0.2,0.3", "front.every_k_steps=1,5,10,20,50"]
    )
    seeds = list(range(1, 6))
    rows = {
        "scenefile.validate (default scene)": _median_ms(
            lambda: scenefile.validate(config), 200, args.repeat
        ),
        "SceneOptions.from_tables": _median_ms(
            lambda: options.SceneOptions.from_tables(config), 200, args.repeat
        ),
        "plan_members, 4 x 5 grid x 5 seeds (100 members)": _median_ms(
            lambda: ensemble.plan_members(config, seeds, grid), 3, args.repeat
        ),
    }
    for name, ms in rows.items():
        print(f"{name}: {ms:.3f} ms (median of {args.repeat})")


if __name__ == "__main__":
    main()
