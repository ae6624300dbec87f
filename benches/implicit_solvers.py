"""The implicit scheme's linear solvers and stiffnesses on the quick specimen (0.2 mm x 0.1 mm) to
1 kPa, interleaved, two repetitions: wall time (relaxation included), iterations per step, water
loss at 1 kPa (docs/implicit.md).

    python benches/implicit_solvers.py
"""

import time

import drysusp as ds
from drysusp import scenefile
from drysusp.scene import Scene

cfg = scenefile.default(quick=True)
cfg["solver"]["scheme"] = "implicit"
cfg["drying"]["p_max_Pa"] = 1000.0
cfg["drying"]["record_at_Pa"] = [0.0, 500.0]
res = {}
for rep in range(2):
    for solver, stiff in (("cg", "secant"), ("cholesky", "secant"), ("cg", "tangent")):
        cfg["implicit"].update(linear_solver=solver, stiffness=stiff)
        sc = Scene.from_config(cfg)
        t = time.perf_counter()
        try:
            run = sc.run(progress=False)
            out = (
                round(time.perf_counter() - t, 2),
                run.metadata["implicit_iterations"],
                run.curve.water_loss_at(1000.0),
            )
        except ds.SimulationError as e:
            out = (round(time.perf_counter() - t, 2), "failed", str(e)[:120])
        print(rep, solver, stiff, out, flush=True)
