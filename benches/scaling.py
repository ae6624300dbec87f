"""Cost per particle of the engine step and of the water front, from 1e3 particles up.

Square specimens of the default scene's kind (4-32 um, 50 % content, seed 1, film 1/4 of the
height), sides chosen for about N particles each. Per size: the engine's time per particle-step
on one thread (`drysusp.Simulation(...).step`, effects interparticle + faces + damping, at the
relaxation's damping 2e6 1/s and beta 0.2, the generated packing relaxing, after 200 warm-up
steps; median of `--repeats` timings of `--steps` steps), the time of one front at 10 kPa
(`drysusp.front.compute`, which includes building the Python `Front`; median of `--repeats`),
and the growth of the process's peak memory while the engine was built and stepped (bytes per
particle; ru_maxrss, so only a size larger than every one before shows it). At the end the
exponents of a log-log fit (cost ~ N^b).

    python benches/scaling.py [--sizes 1000 10000 100000] [--steps 200] [--repeats 3]
"""

from __future__ import annotations

import argparse
import math
import resource
import statistics
import time

import numpy as np

import drysusp
from drysusp.specimen import Specimen

DENSITY = 3196 / (2e-3 * 0.2e-3)  # particles per m^2 in the default scene


def rss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10_000, 100_000])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-front", action="store_true")
    args = parser.parse_args()
    rows = []
    print(
        "N  generate_s  engine_s_per_particle_step  front_s_per_particle  peak_rss_growth_B_per_particle"
    )
    for target in args.sizes:
        side = math.sqrt(target / DENSITY)
        t = time.perf_counter()
        s = Specimen.generate(side, side, "4-32", 0.5, side / 4, 1)
        generated = time.perf_counter() - t
        n = len(s.radii)
        before = rss_bytes()
        # The relaxation's damping and beta (`drysusp run` relaxes the generated packing so).
        sim = drysusp.Simulation(s, drysusp.materials.fly_ash(), threads=1, damping=2e6, beta=0.2)
        sim.step(200)
        engine = []
        for _ in range(args.repeats):
            t = time.perf_counter()
            sim.step(args.steps)
            engine.append((time.perf_counter() - t) / (args.steps * n))
        grown = rss_bytes() - before
        front = []
        if not args.no_front:
            for _ in range(args.repeats):
                t = time.perf_counter()
                drysusp.front.compute(s, pressure=10e3)
                front.append((time.perf_counter() - t) / n)
        row = (n, generated, statistics.median(engine),
               statistics.median(front) if front else math.nan, grown / n)  # fmt: skip
        rows.append(row)
        print(f"{n:8d}  {row[1]:8.1f}  {row[2]:.3e}  {row[3]:.3e}  {row[4]:8.0f}", flush=True)
        del sim
    if len(rows) > 1:
        n = np.log([r[0] for r in rows])
        for name, col in (("engine step", 2), ("front", 3)):
            y = np.array([r[col] * r[0] for r in rows])
            if np.all(np.isfinite(y)):
                b = np.polyfit(n, np.log(y), 1)[0]
                print(f"{name}: cost ~ N^{b:.3f} over N = {rows[0][0]}..{rows[-1][0]}")


if __name__ == "__main__":
    main()
