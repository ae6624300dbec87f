"""Particle-steps per second of drysusp.Simulation from Python (the installed wheel).

The scene is the paper's 2 mm x 0.2 mm specimen, diameters 4-32 um (area uniform in log d),
50 % particle content, gaps of at least 0.5 um, built by a plain random sequential placement
here (not the specimen generator), relaxing with interparticle + faces + damping.

Run: python benches/engine_python.py [--threads 1 2] [--steps 2000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
from types import SimpleNamespace

import numpy as np

import drysusp


def random_packing(
    width: float, height: float, d_min: float, d_max: float, content: float, gap: float, seed: int
) -> SimpleNamespace:
    """Largest first, random positions, rejected when closer than `gap` (m) to a disk or a face."""
    rng = np.random.default_rng(seed)
    a, b = d_min**-2, d_max**-2
    diameters = []
    area = 0.0
    while area < content * width * height:
        d = (a - rng.random() * (a - b)) ** -0.5  # number ~ d^-3: area uniform in log d
        diameters.append(d)
        area += np.pi * d * d / 4
    radii = np.sort(np.array(diameters))[::-1] / 2
    placed = np.empty((len(radii), 2))
    for k, r in enumerate(radii):
        for _ in range(100_000):
            p = np.array(
                [
                    r + gap + rng.random() * (width - 2 * (r + gap)),
                    r + gap + rng.random() * (height - 2 * r - gap),
                ]
            )
            if k == 0 or np.all(np.hypot(*(placed[:k] - p).T) >= radii[:k] + r + gap):
                placed[k] = p
                break
        else:
            raise RuntimeError(f"no place for particle {k} (radius {r} m)")
    return SimpleNamespace(positions=placed, radii=radii.copy(), width=width, height=height)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    spec = random_packing(2e-3, 0.2e-3, 4e-6, 32e-6, 0.5, 0.5e-6, args.seed)
    n = len(spec.radii)
    print(f"specimen: {n} particles, drysusp {drysusp.__version__} ({drysusp._core.build_profile})")
    for threads in args.threads:
        sim = drysusp.Simulation(spec, drysusp.materials.fly_ash(), threads=threads)
        sim.step(200)
        rates = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            sim.step(args.steps)
            rates.append(n * args.steps / (time.perf_counter() - start))
        print(
            f"threads {threads}: median {statistics.median(rates):.3e} particle-steps/s "
            f"(min {min(rates):.3e}, max {max(rates):.3e}, {args.repeats} x {args.steps} steps)"
        )


if __name__ == "__main__":
    main()
