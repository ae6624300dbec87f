"""Drying runs of one scene under several capillary-force models and seeds, side by side.

    python benches/capillary_balance.py [--quick] [--seeds 1 2 3] [--models balanced full]
        [--set drying.p_max_Pa=60e3 ...] [--json out.json]

For each run: water loss at 40 kPa (kg/m^2), first air entry, crack and end (kPa), particles
whose centre rose above the rim before the end event, the largest particle speed (m/s), refill
events, the largest fall of the geometric deficit below the evaporated water (relative), the
worst island imbalance |sum F| / sum |F| in the snapshots, and the wall time (s). The scene is
the default one (the paper's Fig. 4 case) unless --quick; --set overrides scene-file keys.
"""

from __future__ import annotations

import argparse
import ast
import copy
import json
import time

import numpy as np

import drysusp as ds
from drysusp import scenefile


def scene_config(quick: bool, model: str, seed: int, overrides: list[str]) -> dict:
    config = copy.deepcopy(scenefile.default(quick=quick))
    config["front"]["capillary_forces"] = model
    config["specimen"]["seed"] = seed
    for item in overrides:
        key, value = item.split("=", 1)
        table, name = key.split(".", 1)
        try:
            config[table][name] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            config[table][name] = value
    return scenefile.validate(config)


def measure(config: dict) -> dict:
    scene = ds.Scene.from_config(config)
    start = time.perf_counter()
    run = scene.run(progress=False)
    wall = time.perf_counter() - start
    c, ev = run.curve, run.events
    end_p = ev.end["pressure"] if ev.end else float("nan")
    before_end = c.pressure < end_p
    deficit_gap = (c.water_loss - c.water_deficit) / np.maximum(c.water_loss, 1e-300)
    return {
        "model": config["front"]["capillary_forces"],
        "seed": config["specimen"]["seed"],
        "particles": len(scene.specimen.radii),
        "loss_40kPa": c.water_loss_at(40e3) if c.pressure[-1] >= 40e3 else None,
        "air_entry_kPa": ev.air_entry["pressure"] / 1e3 if ev.air_entry else None,
        "crack_kPa": ev.crack["pressure"] / 1e3 if ev.crack else None,
        "end_kPa": end_p / 1e3,
        "end_reason": ev.end["reason"] if ev.end else None,
        "above_rim_before_end": int(c.above_rim[before_end].max()) if before_end.any() else 0,
        "above_rim_at_end": int(c.above_rim[-1]),
        "left_mold": len(ev.left_mold),
        "max_speed": ev.max_speed,
        "refills": len(ev.refills),
        "max_refill": float(deficit_gap.max()) if len(c) else 0.0,
        "wall_s": wall,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1])
    parser.add_argument("--models", nargs="+", default=["balanced", "full"])
    parser.add_argument("--set", action="append", default=[], help="scene-file key=value")
    parser.add_argument("--json", default=None, help="write the rows to this file")
    args = parser.parse_args()
    rows = []
    keys = (
        "model",
        "seed",
        "particles",
        "loss_40kPa",
        "air_entry_kPa",
        "crack_kPa",
        "end_kPa",
        "above_rim_before_end",
        "above_rim_at_end",
        "max_speed",
        "refills",
        "max_refill",
        "wall_s",
    )
    print(" ".join(keys), flush=True)
    for seed in args.seeds:
        for model in args.models:  # interleaved: the machine's speed drifts
            row = measure(scene_config(args.quick, model, seed, args.set))
            rows.append(row)
            print(
                " ".join(
                    f"{row[k]:.4g}" if isinstance(row[k], float) else str(row[k]) for k in keys
                ),
                flush=True,
            )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
