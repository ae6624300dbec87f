"""Hard cases of issue 8 through the installed wheel (docs/stability.md).

Each case asserts physics: finite state, the energy balance, the analytic entry pressure
4 gamma / gap, the analytic water loss of the first meniscus, the end event. The full-size
scaling case (1e5 particles) runs only with ``DRYSUSP_FULL=1``; CI runs a reduced size.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import drysusp
from drysusp import Drying, Effects, Front, Relaxation, Scene, Simulation, Specimen

GAMMA = 0.07275
RHO_W = 1000.0


def balance(sim: Simulation) -> float:
    """kinetic + potential + dissipated - external work, J."""
    e = sim.energy
    return e["kinetic"] + e["potential"] + e["dissipated"] - e["external_work"]


def assert_finite(sim: Simulation) -> None:
    for name in ("positions", "velocities", "forces"):
        assert np.all(np.isfinite(getattr(sim, name))), name
    assert math.isfinite(sim.dt) and sim.dt > 0


@pytest.fixture(scope="module")
def fly_ash() -> drysusp.Material:
    return drysusp.materials.fly_ash()


@pytest.fixture(scope="module")
def small_specimen() -> Specimen:
    return Specimen.generate(0.2e-3, 0.1e-3, "4-32", 0.45, 20e-6, 1)


def test_size_ratio_32_at_high_content_relaxes_stably(fly_ash: drysusp.Material) -> None:
    """The "2-64" distribution (diameters 2-64 um, ratio 32) at 55 % content: dt follows the
    smallest particle, the balance holds to 1 % of the dissipated energy, per-step moves stay
    below 0.2 x the transition gap (twice the travel guard, see docs/stability.md)."""
    s = Specimen.generate(0.3e-3, 0.15e-3, "2-64", 0.55, 30e-6, 2)
    assert s.radii.max() / s.radii.min() > 16
    sim = Simulation(s, fly_ash)
    initial = balance(sim)
    largest = 0.0
    for _ in range(30):
        sim.step(100)
        largest = max(largest, sim.last_step_displacement)
    assert_finite(sim)
    m_min = sim.masses.min()
    assert sim.dt <= 2 * 0.1 * math.sqrt(m_min / sim.max_stiffness) * (1 + 1e-12)
    assert abs(balance(sim) - initial) < 1e-2 * sim.energy["dissipated"]
    assert largest <= 0.2 * fly_ash.transition_distance


def test_runaway_raises_simulation_error_naming_particle_step_and_quantity(
    fly_ash: drysusp.Material,
) -> None:
    s = Specimen.from_arrays([[30e-6, 30e-6], [60e-6, 30e-6]], [5e-6, 5e-6], 100e-6, 60e-6)
    sim = Simulation(s, fly_ash, stiffness_guard=False, travel_limit=0.0)
    sim.set_external_forces(np.array([[0.0, 0.0], [1.0, 0.0]]))
    before = sim.positions
    with pytest.raises(
        drysusp.SimulationError, match=r"displacement failed at particle 1 in step 1"
    ):
        sim.step(1)
    np.testing.assert_array_equal(sim.positions, before)
    assert_finite(sim)


def test_overlapping_start_through_python(fly_ash: drysusp.Material) -> None:
    """Overlap of half the smaller radius: the pair separates, the released energy is dissipated."""
    r1, r2 = 10e-6, 5e-6
    s = Specimen.from_arrays(
        [[50e-6, 30e-6], [50e-6 + r1 + r2 - 0.5 * r2, 30e-6]], [r1, r2], 100e-6, 60e-6
    )
    sim = Simulation(s, fly_ash)
    initial = balance(sim)
    sim.step(20_000)
    assert_finite(sim)
    gap = np.linalg.norm(sim.positions[1] - sim.positions[0]) - r1 - r2
    assert gap > 0
    assert abs(balance(sim) - initial) < 1e-2 * initial


def _segment_area(radius: float, chord: float) -> float:
    """Area between a circular arc of ``radius`` (m) and its ``chord`` (m), m^2:
    r^2 / 2 (x - sin x) with x = 2 asin(chord / 2r); by its series for small x (no cancellation)."""
    x = 2 * math.asin(chord / (2 * radius))
    if x > 1e-2:
        return radius**2 / 2 * (x - math.sin(x))
    terms, term, k = 0.0, x**3 / 6, 3
    while abs(term) > 1e-20 * x**3:
        terms += term
        term *= -x * x / ((k + 1) * (k + 2))
        k += 2
    return radius**2 / 2 * terms


def _sag(radius: float, chord: float) -> float:
    """Depth of the arc below its chord, m (infinite when the arc cannot span the chord)."""
    if radius <= chord / 2:
        return math.inf
    return radius - math.sqrt(radius**2 - chord**2 / 4)


@pytest.mark.parametrize("pressure", [1e-3, 1.0, 10.0, 100.0])
def test_tiny_pressures_give_the_analytic_first_meniscus(
    small_specimen: Specimen, pressure: float
) -> None:
    """Case 7 on the front itself: meniscus radius up to 1e5 m (1e-3 Pa), 5e8 specimen widths:
    the air is the segment under the arc through both rim corners, to 1e-6 relative."""
    f = drysusp.front.compute(small_specimen, pressure=pressure)
    r = 2 * GAMMA / pressure
    assert f.meniscus_radius == pytest.approx(r, rel=1e-15)
    assert f.air_area == pytest.approx(_segment_area(r, small_specimen.width), rel=1e-6)
    assert not f.reached_bottom
    assert np.all(np.isfinite(f.forces)) and np.all(f.forces == 0.0), "the arc touches no particle"


@pytest.mark.parametrize("rate", [1e6, 1e8, 1e10])
def test_first_increments_drain_the_film_by_the_analytic_meniscus(
    small_specimen: Specimen, fly_ash: drysusp.Material, rate: float
) -> None:
    """Cases 5 and 7: at the first pressures the meniscus radius 2 gamma / p is much larger than
    the specimen; the water loss is the circular segment through both rim corners,
    rho_w x segment / W, for every ramp from 1e3 to 1e7 kPa/s."""
    p_max = 1e3 if rate < 1e7 else 20e3
    run = Scene.drying(
        small_specimen,
        fly_ash,
        drying=Drying(p_max=p_max, rate=rate, record_at=(0.0,), curve_every=20.0),
        front=Front(update="every_k_steps", every_k_steps=10),
        relaxation=Relaxation(max_steps=2000),
    ).run(progress=False)
    c = run.curve
    start = run.snapshots[0]
    clearance = small_specimen.height - float(np.max(start["positions"][:, 1] + start["radii"]))
    assert np.all(np.isfinite(np.column_stack([c.pressure, c.water_loss, c.max_unbalanced_force])))
    assert run.events.end is not None and run.metadata["status"] == "finished"
    checked = 0
    for p, loss in zip(c.pressure, c.water_loss):
        r = 2 * GAMMA / p if p > 0 else math.inf
        if p == 0:
            assert loss == 0.0
            continue
        if _sag(r, small_specimen.width) > 0.9 * clearance:
            continue  # the arc may touch a particle
        expected = RHO_W * _segment_area(r, small_specimen.width) / small_specimen.width
        assert loss == pytest.approx(expected, rel=1e-9), f"p = {p} Pa"
        checked += 1
    # The fastest ramp's first step (dp ~ 1 kPa) is already past the free arc; the front test
    # above covers its first increments.
    assert checked >= (1 if rate < 1e9 else 0)
    # Drainage only; moving particles may nudge the air area by a hair (measured 1e-4 relative).
    assert np.all(np.diff(c.water_loss) >= -1e-3 * c.water_loss[-1]), (
        "the water loss does not fall back"
    )


def test_fast_ramp_runs_to_the_end_event(
    small_specimen: Specimen, fly_ash: drysusp.Material
) -> None:
    """Case 5, fastest ramp (1e7 kPa/s): the run stays finite and ends when air reaches the bottom."""
    run = Scene.drying(
        small_specimen,
        fly_ash,
        drying=Drying(p_max=500e3, rate=1e10, record_at=(0.0,)),
        relaxation=Relaxation(max_steps=2000),
    ).run(progress=False)
    assert run.events.end["reason"] == "air_reached_bottom"
    assert np.all(np.isfinite(run.curve.water_loss))
    assert run.curve.water_loss[-1] > RHO_W * small_specimen.film


def test_pressure_far_past_the_end_stops_cleanly_at_the_end_event(
    small_specimen: Specimen, fly_ash: drysusp.Material
) -> None:
    """Case 6: p_max = 500 kPa (meniscus radius 0.29 um, below every gap): the run ends at the
    end event (air at the bottom) long before p_max; the last curve row and the last snapshot are
    at the end pressure and the final front reaches the bottom."""
    run = Scene.drying(
        small_specimen,
        fly_ash,
        drying=Drying(p_max=500e3, rate=1e9, record_at=(0.0,)),
        front=Front(update="every_k_steps", every_k_steps=5),
        relaxation=Relaxation(max_steps=2000),
    ).run(progress=False)
    end = run.events.end
    assert end["reason"] == "air_reached_bottom"
    assert end["pressure"] < 500e3
    assert run.curve.pressure[-1] == end["pressure"]
    last = run.snapshots[-1]
    assert float(last["pressure"]) == end["pressure"]
    assert bool(last["reached_bottom"])
    assert run.metadata["status"] == "finished"


def test_particle_almost_as_wide_as_the_specimen_lets_air_in_at_4_gamma_over_the_face_gap(
    fly_ash: drysusp.Material,
) -> None:
    """Case 8: one particle of diameter W - 2 um: air enters through a particle-face gap at
    p = 4 gamma / gap (the gap at entry), then reaches the bottom: the end."""
    width, r = 100e-6, 49e-6
    s = Specimen.from_arrays([[50e-6, r + 1.5e-6]], [r], width, 2 * r + 20e-6)
    run = Scene.drying(
        s,
        fly_ash,
        drying=Drying(p_max=400e3, rate=1e8, record_at=(0.0,)),
        front=Front(update="every_step"),
        relaxation=Relaxation(max_steps=1000),
        effects=Effects(gravity=False),
    ).run(progress=False)
    assert run.events.end["reason"] == "air_reached_bottom"
    entry = run.events.entries[0]
    assert entry["throat"][0] == 0 and entry["throat"][1] < 0, "a particle-face throat"
    assert run.snapshots[-1]["pressure"] == entry["step_pressure"], (
        "the last snapshot is the entry step"
    )
    x = float(run.snapshots[-1]["positions"][0, 0])
    gap = x - r if entry["throat"][1] == -1 else width - x - r
    assert entry["pressure"] == pytest.approx(4 * GAMMA / gap, rel=2e-3)


@pytest.mark.parametrize("n", [1, 2])
def test_one_and_two_small_particles_end_when_the_meniscus_fits_the_mold(
    fly_ash: drysusp.Material, n: int
) -> None:
    """Case 8: with one or two small particles near the bottom, air detaches from the rim corners
    at r = W / 2 (p = 4 gamma / W) and passes to the bottom: a trivial, correct run."""
    width, height = 100e-6, 60e-6
    positions = [[30e-6, 10e-6], [60e-6, 10e-6]][:n]
    s = Specimen.from_arrays(positions, [8e-6] * n, width, height)
    run = Scene.drying(
        s,
        fly_ash,
        drying=Drying(p_max=300e3, rate=1e9, record_at=(0.0,)),
        relaxation=Relaxation(max_steps=1000),
    ).run(progress=False)
    assert run.events.end["reason"] == "air_reached_bottom"
    assert run.events.entries[0]["pressure"] == pytest.approx(4 * GAMMA / width, rel=1e-9)
    assert run.events.end["pressure"] >= 4 * GAMMA / width
    assert 0 < run.curve.water_loss[-1] < RHO_W * height


def test_particles_touching_faces_and_corners(fly_ash: drysusp.Material) -> None:
    """Case 8: particles in both bottom corners and touching the side faces: the relaxation moves
    them off to the face equilibrium gap (no crossing of a face), the run ends at the bottom."""
    r, width, height = 8e-6, 100e-6, 60e-6
    positions = [[r, r], [width - r, r], [r, 30e-6], [50e-6, r], [width - r, 40e-6]]
    s = Specimen.from_arrays(positions, [r] * 5, width, height)
    sim = Simulation(s, fly_ash)
    sim.step(5000)
    assert_finite(sim)
    p = sim.positions
    assert np.all(p[:, 0] - r > 0) and np.all(p[:, 0] + r < width) and np.all(p[:, 1] - r > 0)
    run = Scene.drying(
        s,
        fly_ash,
        drying=Drying(p_max=300e3, rate=1e9, record_at=(0.0,)),
        relaxation=Relaxation(max_steps=1000),
    ).run(progress=False)
    assert run.events.end["reason"] == "air_reached_bottom"
    assert np.all(np.isfinite(run.curve.water_loss))


def test_empty_specimen_is_a_clear_error(fly_ash: drysusp.Material) -> None:
    """Case 8: an empty specimen is a valid arrangement, but there is nothing to simulate."""
    s = Specimen.from_arrays(np.zeros((0, 2)), np.zeros(0), 100e-6, 60e-6)
    assert len(s) == 0
    with pytest.raises(ValueError, match="at least one particle"):
        Simulation(s, fly_ash)
    with pytest.raises(ValueError, match="at least one particle"):
        Scene.drying(s, fly_ash)


def test_stiff_law_in_the_explicit_solver(fly_ash: drysusp.Material) -> None:
    """Case 3: f_p = 1e9 N/m^2: shorter steps, finite state, balance within 1 %."""
    s = Specimen.generate(0.15e-3, 0.08e-3, "4-32", 0.45, 10e-6, 3)
    stiff = fly_ash.replace(f_p=1e9)
    soft_sim, sim = Simulation(s, fly_ash), Simulation(s, stiff)
    initial = balance(sim)
    sim.step(3000)
    soft_sim.step(300)
    assert_finite(sim)
    assert sim.dt < soft_sim.dt
    assert abs(balance(sim) - initial) < 1e-2 * max(sim.energy["dissipated"], abs(initial))


_MEMORY_SCRIPT = textwrap.dedent(
    """
    import sys, drysusp
    def rss_kib():
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))
    n = int(sys.argv[1])
    width = (n / 320.0) ** 0.5 * 0.3e-3
    s = drysusp.Specimen.generate(width, 0.5 * width, "4-32", 0.45, 0.05 * width, 1)
    base = rss_kib()
    sim = drysusp.Simulation(s, drysusp.materials.fly_ash(), threads=1)
    sim.step(20)
    print(len(s), rss_kib() - base)
    """
)


def _engine_memory_kib(n: int) -> tuple[int, int]:
    out = subprocess.run(
        [sys.executable, "-c", _MEMORY_SCRIPT, str(n)], check=True, capture_output=True, text=True
    ).stdout
    count, kib = out.split()
    return int(count), int(kib)


@pytest.mark.skipif(
    not os.path.exists("/proc/self/status"), reason="reads VmRSS from /proc (Linux)"
)
def test_memory_grows_in_proportion_to_the_particle_count() -> None:
    """Case 9: the engine's memory per particle stays the same from N to 4 N (within 2x).
    CI: about 5e3 and 2e4 particles; ``DRYSUSP_FULL=1``: 2.5e4 and 1e5."""
    small = 25_000 if os.environ.get("DRYSUSP_FULL") else 5_000
    n1, m1 = _engine_memory_kib(small)
    n2, m2 = _engine_memory_kib(4 * small)
    per1, per2 = m1 / n1, m2 / n2
    assert per2 < 2.0 * per1 and per2 > 0.5 * per1, (
        f"{per1:.3f} KiB/particle at {n1}, {per2:.3f} at {n2}"
    )
