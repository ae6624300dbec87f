"""Reproduces the paper's Table 1: water loss at 40 kPa for specimen heights 0.1-0.4 mm.

    python benches/paper_table1.py [--width 1e-3] [--heights 0.1 0.2] [--seed 1] [--every 1]

Width 1 mm as in the paper's Fig. 9 (4-32 um, 50 %, fly ash, films 25-100 um). Prints the water
loss with and without the film next to the paper's values and the wall time of each run.
"""

from __future__ import annotations

import argparse
import time

import drysusp as ds
from drysusp import kPa, mm, um

TABLE_1 = {
    0.1: (25, 0.0293, 0.0043),
    0.2: (50, 0.0578, 0.0078),
    0.3: (75, 0.0870, 0.0120),
    0.4: (100, 0.1158, 0.0158),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=float, default=1e-3, help="specimen width, m")
    parser.add_argument(
        "--heights", type=float, nargs="+", default=sorted(TABLE_1), help="heights, mm"
    )
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--every", type=int, default=1, help="front rebuilt every k steps (1 = every step)"
    )
    args = parser.parse_args()
    print("height_mm film_um particles loss_40kPa paper loss_without_film paper wall_s")
    for h in args.heights:
        film, total, without = TABLE_1[h]
        spec = ds.Specimen.generate(args.width, h * mm, "4-32", 0.5, film * um, args.seed)
        policy = "every_step" if args.every == 1 else "every_k_steps"
        scene = ds.Scene.drying(
            spec,
            ds.materials.fly_ash(),
            drying=ds.Drying(p_max=41 * kPa, record_at=[0]),
            front=ds.Front(update=policy, every_k_steps=max(args.every, 1)),
        )
        start = time.perf_counter()
        run = scene.run(progress=False)
        wall = time.perf_counter() - start
        loss = run.curve.water_loss_at(40 * kPa)
        print(
            f"{h:9.1f} {film:7d} {len(spec.radii):9d} {loss:10.4f} {total:6.4f} "
            f"{loss - 1000 * film * um:17.4f} {without:6.4f} {wall:6.1f}"
        )


if __name__ == "__main__":
    main()
