"""How the time acceleration of evaporation control moves the result (docs/drying.md).

    python benches/time_acceleration.py [--seeds 1 2] [--accelerations 2e6 1e6 5e5 2.5e5]

The quick scene's specimen (0.2 mm x 0.1 mm, 4-32 um, 50 %, 25 um film) dried under evaporation
control at 0.5 kg/m^2/h to 100 kPa with each acceleration: water loss at 40 and 80 kPa (kg/m^2),
first air entry (kPa), drying steps, fronts built by the searches and accepted, wall time (s).
"""

from __future__ import annotations

import argparse
import time

import drysusp as ds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--accelerations", type=float, nargs="+", default=[2e6, 1e6, 5e5, 2.5e5])
    args = parser.parse_args()
    material = ds.materials.fly_ash()
    print("seed acceleration loss_40kPa loss_80kPa entry_kPa steps search_fronts fronts wall_s")
    for seed in args.seeds:
        spec = ds.Specimen.generate(0.2e-3, 0.1e-3, "4-32", 0.5, 25e-6, seed)
        for acc in args.accelerations:
            start = time.perf_counter()
            run = ds.Scene.drying(
                spec,
                material,
                drying=ds.Drying(p_max=100e3, record_at=[0], control="evaporation"),
                evaporation=ds.Evaporation(time_acceleration=acc),
            ).run(progress=False)
            wall = time.perf_counter() - start
            c = run.curve
            loss80 = f"{c.water_loss_at(80e3):.5f}" if c.pressure.max() >= 80e3 else "-"
            entry = f"{run.events.air_entry['pressure'] / 1e3:.1f}" if run.events.air_entry else "-"
            print(
                f"{seed} {acc:.3g} {c.water_loss_at(40e3):.5f} {loss80} {entry} {int(c.steps[-1])} "
                f"{run.metadata['stats']['search_front_evaluations']} {int(c.front_evaluations[-1])} {wall:.1f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
