"""Draws front.png (the README's docs/img/front.png; give the path as the first argument): the exact water front on a small random packing (like Fig. 4).

Run: python scripts/figure_front.py [output.png]
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np


def packing(
    seed: int, width: float, height: float, content: float
) -> tuple[np.ndarray, np.ndarray]:
    """Random sequential placement, largest first, radii 4-32 um diameter (log-uniform area)."""
    rng = np.random.default_rng(seed)
    d_min, d_max = 4e-6, 32e-6
    target = content * width * height
    radii: list[float] = []
    area = 0.0
    while area < target:
        d = 1.0 / (1.0 / d_min - rng.random() * (1.0 / d_min - 1.0 / d_max))
        radii.append(d / 2)
        area += math.pi * d * d / 4
    radii.sort(reverse=True)
    pos: list[tuple[float, float]] = []
    placed: list[float] = []
    for r in radii:
        for _ in range(3000):
            c = (r + rng.random() * (width - 2 * r), r + rng.random() * (height - 2 * r))
            if all(
                (c[0] - q[0]) ** 2 + (c[1] - q[1]) ** 2 >= (r + rq) ** 2
                for q, rq in zip(pos, placed)
            ):
                pos.append(c)
                placed.append(r)
                break
    return np.array(pos), np.array(placed)


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drysusp import front

    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("front.png")
    width, height, film = 0.5e-3, 0.2e-3, 0.03e-3
    pos, radii = packing(4, width, height - film, 0.5)
    pressures = [4e3, 20e3, 56e3]
    fig, axes = plt.subplots(len(pressures), 1, figsize=(7.0, 3.1 * len(pressures)))
    previous = None
    for ax, p in zip(axes, pressures):
        f = front.compute(
            positions=pos, radii=radii, width=width, height=height, pressure=p, previous=previous
        )
        f.plot(ax)
        previous = f
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=80)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
