"""Fig. 8 of the paper: the explicit scheme (two damping factors) and the implicit scheme on the
standard 1 mm x 0.2 mm case, the pressure - water-loss curves on one plot, with wall times and the
water loss compared at 40 kPa and above the knee (docs/implicit.md).

    python benches/fig8_implicit.py --out target/fig8                  # 1 mm x 0.2 mm, seed 1
    python benches/fig8_implicit.py --seeds 1 2 3 --out target/fig8    # the paper's reading on 3 seeds
    python benches/fig8_implicit.py --quick --out target/fig8-quick    # 0.2 mm x 0.1 mm, seconds

Each run relaxes first (the scene's relaxation, ``--relax-method``), then dries. An implicit run
that stops with a SimulationError keeps its curve up to the last converged pressure; the summary
says so. Writes ``summary.json`` (per implicit run also its pressure steps, truss iterations, and
the steps solved by the FIRE fallback with their FIRE steps) and ``fig8.png`` under ``--out``.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time
from typing import Any

import numpy as np

import drysusp as ds
from drysusp import scenefile
from drysusp.scene import Scene

COMPARE_AT_PA = (35e3, 40e3, 45e3, 50e3)


def scene_for(
    width: float,
    height: float,
    film: float,
    seed: int,
    scheme: str,
    damping: float,
    args: argparse.Namespace,
) -> Scene:
    cfg = scenefile.default()
    cfg["specimen"].update(width_m=width, height_m=height, film_m=film, seed=seed)
    cfg["solver"]["scheme"] = scheme
    cfg["explicit"]["damping_per_s"] = damping
    cfg["output"]["threads"] = args.threads
    cfg["relaxation"]["method"] = args.relax_method
    cfg["implicit"].update(
        increment_Pa=args.increment,
        stiffness=args.stiffness,
        max_iterations=args.max_iterations,
        force_tolerance=args.force_tolerance,
        adaptive=not args.fixed_increment,
    )
    return Scene.from_config(cfg)


def one_run(scene: Scene) -> dict[str, Any]:
    started = time.perf_counter()
    error = None
    try:
        run = scene.run(progress=False)
        curve, end = run.curve, run.events.end
    except ds.SimulationError as exc:
        error = str(exc)
        curve, end = None, None
    wall = time.perf_counter() - started
    out: dict[str, Any] = {"wall_time_s": wall, "error": error}
    if error is None and "implicit_iterations" in run.metadata:
        iterations, fire = run.metadata["implicit_iterations"], run.metadata["implicit_fire_steps"]
        out.update(
            pressure_steps=len(iterations),
            truss_iterations=sum(iterations),
            fire_fallbacks=sum(1 for f in fire if f),
            fire_steps=sum(fire),
        )
    if curve is not None:
        out.update(
            pressure_Pa=np.asarray(curve.pressure).tolist(),
            water_loss_kg_m2=np.asarray(curve.water_loss).tolist(),
            end=end,
            water_loss_at={
                f"{p:.0f}": (curve.water_loss_at(p) if p <= curve.pressure[-1] else None)
                for p in COMPARE_AT_PA
            },
        )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="fig8_implicit",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--out", default="target/fig8", help="output folder")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1])
    parser.add_argument(
        "--quick", action="store_true", help="0.2 mm x 0.1 mm instead of 1 mm x 0.2 mm"
    )
    parser.add_argument(
        "--increment", type=float, default=500.0, help="implicit pressure increment, Pa"
    )
    parser.add_argument("--fixed-increment", action="store_true", help="no adaptive increment")
    parser.add_argument("--stiffness", default="secant", choices=("secant", "tangent"))
    parser.add_argument("--max-iterations", type=int, default=200)
    parser.add_argument("--force-tolerance", type=float, default=1e-3)
    parser.add_argument("--relax-method", default="damped", choices=("damped", "fire"))
    parser.add_argument("--threads", type=int, default=0, help="0 = all cores")
    parser.add_argument(
        "--schemes", nargs="+", default=["explicit-1e5", "explicit-2e5", "implicit"]
    )
    args = parser.parse_args(argv)
    width, height, film = (0.2e-3, 0.1e-3, 25e-6) if args.quick else (1e-3, 0.2e-3, 50e-6)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, Any]] = {}
    for seed in args.seeds:
        for name in args.schemes:
            scheme, damping = (
                ("implicit", 1e5) if name == "implicit" else ("explicit", float(name.split("-")[1]))
            )
            r = one_run(scene_for(width, height, film, seed, scheme, damping, args))
            results[f"{name}/seed{seed}"] = r
            at40 = (r.get("water_loss_at") or {}).get("40000")
            print(
                f"{name:13s} seed {seed}: wall {r['wall_time_s']:7.1f} s, water loss at 40 kPa "
                f"{'-' if at40 is None else f'{at40:.4f} kg/m^2'}{'  FAILED: ' + r['error'] if r['error'] else ''}",
                flush=True,
            )
    # Differences to the explicit alpha = 1e5 1/s run of the same seed, above the knee.
    for key, r in results.items():
        name, seed = key.split("/")
        ref = results.get(f"explicit-1e5/{seed}")
        if ref is None or name == "explicit-1e5" or not r.get("water_loss_at"):
            continue
        r["relative_difference_to_explicit_1e5"] = {
            p: (
                None
                if v is None or ref["water_loss_at"].get(p) is None
                else v / ref["water_loss_at"][p] - 1.0
            )
            for p, v in r["water_loss_at"].items()
        }
        print(
            f"{key}: water loss / explicit alpha 1e5 - 1 at {', '.join(p[:-3] + ' kPa' for p in r['water_loss_at'])}: "
            + ", ".join(
                "-" if d is None else f"{100 * d:+.2f} %"
                for d in r["relative_difference_to_explicit_1e5"].values()
            )
        )
    summary = {
        "width_m": width,
        "height_m": height,
        "film_m": film,
        "options": vars(args),
        "runs": results,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no plot", file=sys.stderr)
        return 0
    fig, ax = plt.subplots(figsize=(6, 4.5))
    styles = {"explicit-1e5": "-", "explicit-2e5": "--", "implicit": ":"}
    for key, r in results.items():
        if "pressure_Pa" in r:
            name = key.split("/")[0]
            ax.plot(
                r["water_loss_kg_m2"],
                np.asarray(r["pressure_Pa"]) / 1e3,
                styles.get(name, "-"),
                label=f"{key} ({r['wall_time_s']:.0f} s)",
            )
    ax.set_xlabel("water loss (kg/m$^2$)")
    ax.set_ylabel("capillary pressure (kPa)")
    ax.set_title(f"Fig. 8: {width * 1e3:g} mm x {height * 1e3:g} mm, explicit and implicit")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "fig8.png", dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main())
