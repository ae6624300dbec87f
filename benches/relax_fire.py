"""FIRE against the damped relaxation on the standard specimen (2 mm x 0.2 mm, seed 1): steps,
force evaluations, wall time, and how far apart the relaxed states are (docs/implicit.md).

    python benches/relax_fire.py [repetitions]
"""

import sys
import time

import numpy as np

from drysusp.scene import Scene

base = Scene.default()
o = base.options
res = {}
for _rep in range(int(sys.argv[1]) if len(sys.argv) > 1 else 1):
    for method in ("damped", "fire"):
        core = base._core_run()
        t = time.perf_counter()
        r = core.relax(
            o["relax_max_steps"],
            o["relax_displacement_tolerance"],
            o["relax_force_tolerance"],
            o["relax_force_reference"],
            method,
        )
        wall = time.perf_counter() - t
        st = core.stats
        core.start_drying()
        snap = core.take_snapshots()
        pos = snap[0]["positions"] if snap else None
        res[method] = pos
        print(method, r, "force passes", st["force_computations"], f"wall {wall:.2f} s", flush=True)
d = np.abs(res["damped"] - res["fire"]).max()
moved = np.abs(res["damped"] - base.specimen.positions).max()
print(
    f"max |x_damped - x_fire| = {d:.3e} m; damped moved up to {moved:.3e} m; particles {len(base.specimen.radii)}"
)
