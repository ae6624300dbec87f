"""What the relaxation's time step costs in accuracy: the default scene relaxed with several
``relax_beta`` values, then dried to 41 kPa; prints the relaxation steps and the water loss at
40 kPa (docs/drying.md, "Relaxation time step").

Run: python benches/relax_beta.py [--betas 0.1 0.2 0.3] [--relax-damping 2e6]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import drysusp as ds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--betas", type=float, nargs="+", default=[0.1, 0.2, 0.3])
    parser.add_argument(
        "--relax-damping", type=float, default=ds._core.DEFAULT_RELAX_DAMPING, help="1/s"
    )
    args = parser.parse_args()
    base = ds.Scene.default()
    reference = None
    print(
        "relax_beta  relax_damping(1/s)  relaxation_steps  water_loss_40kPa(kg/m^2)  change  wall(s)"
    )
    for beta in args.betas:
        scene = ds.Scene.drying(
            base.specimen,
            base.material,
            drying=ds.Drying(p_max=41e3, record_at=[0.0]),
            relaxation=ds.Relaxation(beta=beta, damping=args.relax_damping),
        )
        start = time.perf_counter()
        run = scene.run(progress=False)
        wall = time.perf_counter() - start
        at = np.searchsorted(run.curve.pressure, 40e3)
        loss = float(run.curve.water_loss[at])
        reference = loss if reference is None else reference
        steps = run.metadata["relaxation"]["steps"]
        print(
            f"{beta:10.2f}  {args.relax_damping:18.3g}  {steps:16d}  {loss:24.5f}  "
            f"{100 * (loss / reference - 1):+6.2f} %  {wall:7.1f}"
        )


if __name__ == "__main__":
    main()
