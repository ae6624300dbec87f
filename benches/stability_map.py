"""Measured map of the largest stable beta (Eq. 8) for the standard scene (docs/stability.md).

For each time-step rule ("eq8", "per_particle"), guard setting (the default guards, or the
literal Eq. 8 without them) and damping alpha (1/s), every beta of the grid is tried on

* relax: the generated packing (fly ash, the scene's PSD and content), ``--steps`` steps of the
  explicit engine from rest. Stable = no SimulationError, every value finite, and the energy
  balance kinetic + potential + dissipated - external work within 1 % of
  max(initial energy, dissipated energy);
* dry (guards on only, as the drying scene runs them): the drying scene at ``--rate`` Pa/s to its
  end event. Stable = finished without SimulationError, finite curve.

The largest stable beta is the largest grid value below which every beta was stable.

``--friction MU`` maps the same cases with Coulomb friction (``material.friction = MU``). Its
tangential springs follow their contacts' normal stiffness, so their energy budget closes only to
about 10 % (docs/forces.md); a relax case then counts as stable when it stays finite and its
kinetic + potential energy never ends above its start (friction and damping only take energy out).

    python benches/stability_map.py            # reduced scene: the --quick scene (0.2 x 0.1 mm)
    python benches/stability_map.py --full     # the paper's 2 mm x 0.2 mm scene (slow: hours)
    python benches/stability_map.py --full --no-dry   # its relaxation cases only (minutes)

Prints a Markdown table and writes ``--json`` (default stability_map.json in the working
directory) with every run.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from typing import Any

import numpy as np

import drysusp
from drysusp import Drying, Explicit, Output, Relaxation, Scene, Simulation, Specimen, scenefile

BETAS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0)


def relax_case(
    specimen: Specimen,
    material: drysusp.Material,
    beta: float,
    rule: str,
    guards: bool,
    damping: float,
    steps: int,
) -> dict[str, Any]:
    """Steps the generated packing from rest; returns the outcome and the balance error."""
    effects = ("interparticle", "faces", "damping") if damping > 0 else ("interparticle", "faces")
    extra = {} if guards else {"stiffness_guard": False, "travel_limit": 0.0}
    sim = Simulation(
        specimen,
        material,
        effects=effects,
        beta=beta,
        damping=max(damping, 0.0),
        threads=1,
        time_step_rule=rule,
        **extra,
    )
    e0 = sim.energy
    start = e0["kinetic"] + e0["potential"]
    try:
        for _ in range(steps // 100):
            sim.step(100)
    except drysusp.SimulationError as error:
        return {
            "stable": False,
            "runs": False,
            "why": str(error)[:160],
            "steps": sim.stats["steps"],
        }
    e = sim.energy
    now = e["kinetic"] + e["potential"] + e["dissipated"] - e["external_work"]
    scale = max(abs(start), e["dissipated"])
    error = abs(now - start) / scale
    finite = bool(np.all(np.isfinite(sim.positions)) and np.all(np.isfinite(sim.velocities)))
    if material.friction > 0:
        gained = (e["kinetic"] + e["potential"] - e["external_work"] - start) / abs(start)
        stable = finite and gained <= 1e-2
    else:
        stable = finite and error < 1e-2
    return {
        "stable": stable,
        "runs": finite,
        "balance_error": error,
        "steps": sim.stats["steps"],
        "time": sim.time,
        "why": "" if stable else ("non-finite" if not finite else f"balance error {error:.2e}"),
    }


def dry_case(
    specimen: Specimen,
    material: drysusp.Material,
    beta: float,
    rule: str,
    rate: float,
    relax_steps: int,
) -> dict[str, Any]:
    scene = Scene.drying(
        specimen,
        material,
        drying=Drying(p_max=500e3, rate=rate, record_at=(0.0,)),
        relaxation=Relaxation(max_steps=relax_steps),
        output=Output(threads=1),
        solver=Explicit(beta=beta, time_step_rule=rule),
    )
    started = time.perf_counter()
    try:
        run = scene.run(progress=False)
    except drysusp.SimulationError as error:
        return {"stable": False, "why": str(error)[:160]}
    finite = bool(np.all(np.isfinite(run.curve.water_loss)))
    end = run.events.end or {}
    return {
        "stable": finite,
        "end": end.get("reason"),
        "end_pressure": end.get("pressure"),
        "steps": int(run.curve.steps[-1]) if len(run.curve) else 0,
        "wall_s": time.perf_counter() - started,
    }


def largest_stable(results: dict[float, dict[str, Any]], key: str = "stable") -> float:
    """Largest grid beta below which every beta passed ``key``."""
    best = 0.0
    for beta in sorted(results):
        if not results[beta][key]:
            break
        best = beta
    return best


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--full", action="store_true", help="the paper's 2 mm x 0.2 mm scene instead of --quick"
    )
    parser.add_argument("--steps", type=int, default=4000, help="engine steps per relax case")
    parser.add_argument(
        "--rate", type=float, default=1e9, help="pressure rate of the dry cases, Pa/s"
    )
    parser.add_argument("--seeds", type=int, default=1, help="specimens (seeds 1..n) per case")
    parser.add_argument(
        "--no-dry",
        action="store_true",
        help="relaxation cases only (the full drying runs are the slow part)",
    )
    parser.add_argument(
        "--friction", type=float, default=0.0, help="Coulomb's mu of the material (default 0)"
    )
    parser.add_argument("--json", default="stability_map.json")
    args = parser.parse_args()

    config = scenefile.default(quick=not args.full)
    spec = config["specimen"]
    material = drysusp.materials.fly_ash(friction=args.friction)
    specimens = [
        Specimen.generate(
            spec["width_m"], spec["height_m"], spec["psd"], spec["content"], spec["film_m"], seed
        )
        for seed in range(1, args.seeds + 1)
    ]
    print(
        f"scene: {spec['width_m'] * 1e3:.3g} mm x {spec['height_m'] * 1e3:.3g} mm, psd {spec['psd']}, "
        f"content {spec['content']}, {[len(s) for s in specimens]} particles, steps {args.steps}, "
        f"rate {args.rate:g} Pa/s, friction {args.friction:g}"
    )
    record: dict[str, Any] = {
        "scene": spec,
        "steps": args.steps,
        "rate": args.rate,
        "friction": args.friction,
        "cases": [],
    }
    rows = []
    for rule in ("eq8", "per_particle"):
        for guards in (True, False):
            for damping in (0.0, 1e5, 1e6):
                results = {}
                for beta in BETAS:
                    outcomes = [
                        relax_case(s, material, beta, rule, guards, damping, args.steps)
                        for s in specimens
                    ]
                    worst = next((o for o in outcomes if not o["stable"]), outcomes[0])
                    results[beta] = {
                        **worst,
                        "stable": all(o["stable"] for o in outcomes),
                        "runs": all(o["runs"] for o in outcomes),
                        "balance_error": max(o.get("balance_error", math.inf) for o in outcomes),
                    }
                    record["cases"].append(
                        {
                            "kind": "relax",
                            "rule": rule,
                            "guards": guards,
                            "damping": damping,
                            "beta": beta,
                            **results[beta],
                        }
                    )
                first_bad = next(
                    (results[b] for b in sorted(results) if not results[b]["stable"]), None
                )
                rows.append(
                    (
                        f"relax {args.steps} steps",
                        rule,
                        "on" if guards else "off",
                        f"{damping:g}",
                        largest_stable(results),
                        largest_stable(results, "runs"),
                        f"{results[0.1]['balance_error']:.1e}"
                        if results[0.1]["runs"]
                        else "failed",
                        first_bad["why"] if first_bad else "all stable",
                    )
                )
                print(rows[-1], flush=True)
        if args.no_dry:
            continue
        results = {}
        for beta in BETAS:
            outcomes = [dry_case(s, material, beta, rule, args.rate, 2000) for s in specimens]
            worst = next((o for o in outcomes if not o["stable"]), outcomes[0])
            results[beta] = {
                "stable": all(o["stable"] for o in outcomes),
                **{k: v for k, v in worst.items() if k != "stable"},
            }
            record["cases"].append(
                {
                    "kind": "dry",
                    "rule": rule,
                    "guards": True,
                    "damping": 1e5,
                    "beta": beta,
                    **results[beta],
                }
            )
        first_bad = next((results[b] for b in sorted(results) if not results[b]["stable"]), None)
        rows.append(
            (
                f"dry to the end at {args.rate:g} Pa/s",
                rule,
                "on",
                "1e+05",
                largest_stable(results),
                largest_stable(results),
                "-",
                first_bad["why"] if first_bad else "all stable",
            )
        )
        print(rows[-1], flush=True)

    print(
        "\n| case | rule | guards | alpha (1/s) | largest stable beta (balance < 1 %) | largest beta without failure "
        "| balance error at beta 0.1 | first failure |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for case, rule, guards, damping, beta, runs, error, why in rows:
        print(
            f"| {case} | {rule} | {guards} | {damping} | {beta:g} | {runs:g} | {error} | {why[:90]} |"
        )
    with open(args.json, "w", encoding="utf-8") as f:
        json.dump(
            record,
            f,
            indent=1,
            default=lambda o: None if isinstance(o, float) and not math.isfinite(o) else str(o),
        )


if __name__ == "__main__":
    main()
