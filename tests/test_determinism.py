"""Determinism (issue 8): bitwise equal results on 1 and 2 threads and for repeated runs.

The specimens are large enough (> 256 particles, > 1024 listed pairs) that the engine's fixed
chunks split the work, so the 2-thread runs really run in parallel.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import drysusp
from drysusp import Drying, Front, Output, Relaxation, Scene, Simulation, Specimen

FLY_ASH = drysusp.materials.fly_ash()


@pytest.fixture(scope="module")
def specimen() -> Specimen:
    s = Specimen.generate(1.3e-3, 0.12e-3, "4-32", 0.5, 20e-6, 11)
    # Enough particles that the engine runs its passes in parallel (MIN_PARALLEL_PARTICLES =
    # 1024 in rust/solver/explicit.rs; smaller systems stay on the calling thread).
    assert len(s) >= 1024
    return s


def test_generation_is_bitwise_repeatable() -> None:
    a = Specimen.generate(0.3e-3, 0.12e-3, "2-64", 0.5, 20e-6, 5)
    b = Specimen.generate(0.3e-3, 0.12e-3, "2-64", 0.5, 20e-6, 5)
    assert a.positions.tobytes() == b.positions.tobytes() and a.radii.tobytes() == b.radii.tobytes()


def _engine_state(specimen: Specimen, threads: int) -> dict[str, bytes]:
    sim = Simulation(
        specimen,
        FLY_ASH,
        effects=("interparticle", "faces", "damping", "gravity", "capillary"),
        threads=threads,
    )
    sim.step(300)
    pull = np.zeros((len(specimen), 2))
    pull[:, 1] = -1e-9 * np.linspace(0.5, 1.5, len(specimen))
    sim.set_external_forces(pull)
    sim.step(300)
    energy = np.array(
        [sim.energy[k] for k in ("kinetic", "potential", "dissipated", "external_work")]
    )
    return {
        "positions": sim.positions.tobytes(),
        "velocities": sim.velocities.tobytes(),
        "forces": sim.forces.tobytes(),
        "energy": energy.tobytes(),
        "dt": np.float64(sim.dt).tobytes(),
    }


def test_engine_is_bitwise_equal_on_one_and_two_threads(specimen: Specimen) -> None:
    one = _engine_state(specimen, 1)
    assert _engine_state(specimen, 2) == one
    assert _engine_state(specimen, 2) == one


def _drying_record(specimen: Specimen, threads: int) -> dict[str, Any]:
    scene = Scene.drying(
        specimen,
        FLY_ASH,
        drying=Drying(p_max=200e3, rate=1e10, record_at=(0.0, 10e3, 30e3)),
        front=Front(update="every_k_steps", every_k_steps=5),
        relaxation=Relaxation(max_steps=1500),
        output=Output(threads=threads),
    )
    run = scene.run(progress=False)
    curve = np.column_stack(
        [
            run.curve.pressure,
            run.curve.water_loss,
            run.curve.water_loss_without_film,
            run.curve.pseudo_time,
            run.curve.steps,
            run.curve.max_unbalanced_force,
        ]
    )
    snapshots = [{k: np.asarray(v).tobytes() for k, v in sorted(s.items())} for s in run.snapshots]
    return {
        "curve": curve.tobytes(),
        "snapshots": snapshots,
        "events": run.events.to_dict(),
        "relaxation": run.metadata["relaxation"],
        "rows": len(run.curve),
    }


def test_drying_run_is_bitwise_equal_on_one_and_two_threads_and_repeated(
    specimen: Specimen,
) -> None:
    one = _drying_record(specimen, 1)
    assert one["rows"] > 5 and one["events"]["end"] is not None
    two = _drying_record(specimen, 2)
    assert two == one
    assert _drying_record(specimen, 2) == one
