"""The explicit DEM engine through the installed package: analytic cases, invariants, errors."""

from __future__ import annotations

import math
import os
import signal
import threading
from types import SimpleNamespace

import numpy as np
import pytest

import drysusp
from drysusp import Simulation, um

VACUUM_PERMITTIVITY = 8.8541878128e-12


def lattice(
    nx: int = 12,
    ny: int = 6,
    radius: float = 5 * um,
    gap: float = 1.2 * um,
    jitter: float = 0.3 * um,
):
    """A deterministic, slightly perturbed square lattice of disks in a mold just wide enough."""
    rng = np.random.default_rng(7)
    pitch = 2 * radius + gap
    xs, ys = np.meshgrid(np.arange(nx), np.arange(ny))
    positions = np.column_stack([xs.ravel(), ys.ravel()]) * pitch + radius + gap
    positions += rng.uniform(-jitter, jitter, positions.shape)
    radii = np.full(len(positions), radius) * rng.uniform(0.8, 1.0, len(positions))
    return SimpleNamespace(
        positions=positions, radii=radii, width=nx * pitch + gap, height=ny * pitch + 20 * um
    )


def parabola_balance_gap(material: drysusp.Material, r_eff: float, load: float) -> float:
    """Eq. 5 vertex from Eqs. 2-4 (scale mapping), written independently of the Rust core."""
    a_t = material.equilibrium_distance
    scale = material.equilibrium_distance_3d / a_t
    debye = material.debye_length
    c = 2 * math.pi * VACUUM_PERMITTIVITY * material.permittivity * material.zeta**2 / debye
    b = a_t * scale
    x = math.exp(-b / debye)
    f_t = material.hamaker * r_eff / (12 * b * b) - c * r_eff * x / (1 + x)
    k_t = scale * (-material.hamaker * r_eff / (6 * b**3) + c * r_eff * x / (debye * (1 + x) ** 2))
    a_ps = a_t + k_t / (2 * material.f_p)
    f_ps = f_t + k_t**2 / (4 * material.f_p)
    return a_ps - math.sqrt((f_ps + load) / material.f_p)


def single(position, radius, width=1e-3):
    return SimpleNamespace(
        positions=np.array([position]), radii=np.array([radius]), width=width, height=width
    )


def test_a_particle_pressed_on_the_bottom_settles_where_the_parabola_balances_the_load():
    material = drysusp.materials.fly_ash()
    r, load = 5 * um, 1e-7
    sim = Simulation(single([0.5e-3, r + 1 * um], r), material, effects=("faces", "damping"))
    sim.set_external_forces(np.array([[0.0, -load]]))
    sim.step(20_000)
    gap = sim.positions[0, 1] - r
    expected = parabola_balance_gap(material, 2 * r, load)
    assert gap == pytest.approx(expected, rel=1e-8)
    assert sim.forces[0, 1] == pytest.approx(0.0, abs=1e-12 * load)


def test_settling_reaches_the_terminal_velocity_g_times_one_minus_density_ratio_over_alpha():
    material = drysusp.materials.fly_ash()
    alpha = 2e5
    sim = Simulation(
        single([0.5e-3, 0.5e-3], 4 * um), material, effects=("gravity", "damping"), damping=alpha
    )
    sim.step(3000)
    terminal = -material.gravity * (1 - material.density_water / material.density_solid) / alpha
    assert sim.velocities[0, 1] == pytest.approx(terminal, rel=1e-12)
    assert sim.velocities[0, 0] == 0.0


def test_one_and_two_threads_give_bitwise_equal_positions():
    spec = lattice(30, 12)
    runs = []
    for threads in (1, 2):
        sim = Simulation(
            spec,
            drysusp.materials.fly_ash(),
            effects=("interparticle", "faces", "damping", "gravity"),
            threads=threads,
        )
        sim.step(200)
        runs.append((sim.positions, sim.velocities, sim.time))
    assert np.array_equal(runs[0][0], runs[1][0])
    assert np.array_equal(runs[0][1], runs[1][1])
    assert runs[0][2] == runs[1][2]


def test_effects_that_are_off_do_no_work():
    spec = lattice()
    sim = Simulation(spec, drysusp.materials.fly_ash())
    assert sim.effects == ("interparticle", "faces", "damping")
    sim.step(20)
    stats = sim.stats
    assert stats["steps"] == 20
    assert stats["gravity_evaluations"] == 0
    assert stats["front_evaluations"] == 0
    assert stats["external_force_applications"] == 0
    assert stats["pair_evaluations"] > 0 and stats["neighbor_rebuilds"] >= 1
    only_gravity = Simulation(spec, drysusp.materials.fly_ash(), effects=["gravity"])
    only_gravity.step(20)
    s = only_gravity.stats
    assert (s["pair_evaluations"], s["face_evaluations"], s["neighbor_rebuilds"]) == (0, 0, 0)
    assert s["gravity_evaluations"] == s["force_computations"] * len(spec.radii)


def test_dt_follows_eq8_and_shrinks_as_the_contact_stiffens():
    material = drysusp.materials.fly_ash()
    r = 5 * um
    spec = SimpleNamespace(
        positions=np.array([[0.1e-3, 0.1e-3], [0.1e-3 + 2 * r + 1.5 * um, 0.1e-3]]),
        radii=np.array([r, r]),
        width=0.3e-3,
        height=0.3e-3,
    )
    # Pure Eq. 8 (guards off) lets the first step overshoot deep into the parabola: the law's
    # tangent stiffness vanishes at the equilibrium distance.
    pure = Simulation(
        spec,
        material,
        effects=("interparticle", "damping"),
        stiffness_guard=False,
        travel_limit=0.0,
    )
    with pytest.raises(drysusp.SimulationError, match="displacement"):
        pure.set_external_forces(np.array([[1e-8, 0.0], [-1e-8, 0.0]]))
        pure.step(10)
    sim = Simulation(spec, material, effects=("interparticle", "damping"))
    previous = sim.dt
    for load in (1e-8, 1e-7, 1e-6):
        sim.set_external_forces(np.array([[load, 0.0], [-load, 0.0]]))
        sim.step(20_000)
        expected = 2 * 0.1 * math.sqrt(sim.masses.min() / sim.max_stiffness)
        # At rest under a balanced load the guards are inactive: dt is Eq. 8 itself.
        assert sim.dt == pytest.approx(expected, rel=1e-9)
        assert sim.dt < previous
        previous = sim.dt


def test_energy_is_conserved_without_damping():
    r = 5 * um
    spec = SimpleNamespace(
        positions=np.array([[0.1e-3, 0.1e-3], [0.1e-3 + 2 * r + 0.7 * um, 0.1e-3]]),
        radii=np.array([r, r]),
        width=0.3e-3,
        height=0.3e-3,
    )
    sim = Simulation(spec, drysusp.materials.fly_ash(), effects=("interparticle",))

    def total() -> float:
        e = sim.energy
        return e["kinetic"] + e["potential"] + e["dissipated"] - e["external_work"]

    e0 = total()
    peak = 0.0
    error = 0.0
    for _ in range(100):
        sim.step(100)
        peak = max(peak, sim.energy["kinetic"])
        error = max(error, abs(total() - e0))
    assert peak > 0
    assert error < 1e-2 * peak
    assert sim.energy["dissipated"] == 0.0


def test_relax_reports_the_step_limit_and_convergence():
    spec = lattice()
    sim = Simulation(spec, drysusp.materials.fly_ash())
    short = sim.relax(max_steps=50)
    assert isinstance(short, drysusp.RelaxResult)
    assert (short.converged, short.reason, short.steps) == (False, "step_limit", 50)
    r = 5 * um
    column = SimpleNamespace(
        positions=np.array([[0.1e-3, r + 1.4 * um + k * (2 * r + 1.4 * um)] for k in range(3)]),
        radii=np.full(3, r),
        width=0.2e-3,
        height=0.2e-3,
    )
    sim = Simulation(column, drysusp.materials.fly_ash())
    sim.set_external_forces(np.array([[0.0, 0.0], [0.0, 0.0], [0.0, -1e-7]]))
    done = sim.relax(displacement_tolerance=1e-14, force_tolerance=1e-6, max_steps=400_000)
    assert done.converged and done.reason == "converged"
    assert done.displacement < 1e-14 and done.force_ratio < 1e-6


def test_arrays_are_copies_with_the_documented_shapes():
    spec = lattice()
    sim = Simulation(spec, drysusp.materials.fly_ash())
    p = sim.positions
    p[:] = 0.0
    assert not np.array_equal(sim.positions, p)
    assert sim.positions.shape == (len(spec.radii), 2) and sim.positions.dtype == np.float64
    assert sim.velocities.shape == sim.forces.shape == (len(spec.radii), 2)
    assert list(sim.ids) == list(range(len(spec.radii)))
    assert len(sim) == len(spec.radii)
    assert sim.time == 0.0 and sim.dt > 0.0
    sim.record_front_evaluation()
    assert sim.stats["front_evaluations"] == 1


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"effects": ("interparticle", "wind")}, "effects"),
        ({"beta": 0.0}, "beta"),
        ({"beta": 1.5}, "beta"),
        ({"damping": -1.0}, "damping"),
        ({"threads": 0}, "threads"),
        ({"time_step_rule": "fastest"}, "time_step_rule"),
        ({"skin": -1e-6}, "skin"),
        ({"travel_limit": -0.1}, "travel_limit"),
    ],
)
def test_bad_options_raise_value_error_naming_the_parameter(kwargs, parameter):
    with pytest.raises(ValueError, match=parameter):
        Simulation(lattice(), drysusp.materials.fly_ash(), **kwargs)


def test_bad_specimens_raise_clear_errors():
    material = drysusp.materials.fly_ash()
    good = lattice()
    with pytest.raises(ValueError, match="positions"):
        Simulation(
            SimpleNamespace(positions=np.zeros((3, 3)), radii=np.ones(3), width=1.0, height=1.0),
            material,
        )
    with pytest.raises(ValueError, match="radii"):
        Simulation(
            SimpleNamespace(
                positions=good.positions, radii=-good.radii, width=good.width, height=good.height
            ),
            material,
        )
    with pytest.raises(ValueError, match="width"):
        Simulation(
            SimpleNamespace(
                positions=good.positions, radii=good.radii, width=0.0, height=good.height
            ),
            material,
        )
    with pytest.raises(ValueError, match="positions"):
        bad = good.positions.copy()
        bad[0, 0] = np.nan
        Simulation(
            SimpleNamespace(positions=bad, radii=good.radii, width=good.width, height=good.height),
            material,
        )
    with pytest.raises(ValueError, match="positions: needs at least one particle"):
        Simulation(
            SimpleNamespace(positions=np.zeros((0, 2)), radii=np.zeros(0), width=1e-3, height=1e-3),
            material,
        )
    with pytest.raises(TypeError, match="specimen"):
        Simulation(object(), material)
    with pytest.raises(TypeError, match="effects"):
        Simulation(good, material, effects="gravity")
    with pytest.raises(TypeError, match="material"):
        Simulation(good, "fly_ash")  # type: ignore[arg-type]


def test_a_runaway_particle_raises_simulation_error_and_keeps_the_last_state():
    spec = lattice()
    sim = Simulation(spec, drysusp.materials.fly_ash())
    sim.step(3)
    before = sim.positions
    load = np.zeros((len(spec.radii), 2))
    load[4] = [0.0, 1e3]
    sim.set_external_forces(load)
    with pytest.raises(
        drysusp.SimulationError, match="displacement failed at particle 4 in step 4"
    ):
        sim.step(10)
    assert np.array_equal(sim.positions, before)
    assert sim.stats["steps"] == 3
    assert np.all(np.isfinite(sim.velocities))


def test_ctrl_c_stops_a_long_call_with_the_last_finished_step():
    sim = Simulation(lattice(), drysusp.materials.fly_ash())
    # A process started in the background by a non-interactive shell inherits SIGINT ignored;
    # Python then installs no handler and this call would never end.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.step(10**12)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    steps = sim.stats["steps"]
    assert 0 < steps < 10**12
    assert np.all(np.isfinite(sim.positions))
    sim.step(1)
    assert sim.stats["steps"] == steps + 1


def test_relax_against_the_initial_pair_force_and_bad_reference():
    sim = Simulation(lattice(gap=0.6 * um), drysusp.materials.fly_ash())
    start = sim.max_pair_force
    done = sim.relax(
        displacement_tolerance=1.0,
        force_tolerance=1e-3,
        max_steps=50_000,
        force_reference="initial",
    )
    assert done.converged
    assert done.force_ratio == pytest.approx(sim.max_unbalanced_force / start, rel=1e-12)
    with pytest.raises(ValueError, match="force_reference"):
        sim.relax(force_reference="largest")
