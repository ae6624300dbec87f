"""Newton's third law for the capillary loads, water that never comes back, particles that stay in
the mold, and generated specimens that are safe to simulate (through the installed package)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import drysusp as ds
from drysusp import front as fr
from drysusp import kPa, mm, um

GAMMA = 0.07275


def compute(pos, radii, w, h, p, **kw):
    return fr.compute(
        positions=np.asarray(pos, dtype=float).reshape(-1, 2),
        radii=np.asarray(radii, dtype=float),
        width=w,
        height=h,
        pressure=p,
        **kw,
    )


def ring(radii, gap, centre):
    """Particles of `radii` round a pore, neighbours `gap` apart (m)."""
    chords = [radii[k] + radii[(k + 1) % len(radii)] + gap for k in range(len(radii))]
    lo, hi = max(chords) / 2, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        turn = sum(2 * math.asin(min(c / (2 * mid), 1.0)) for c in chords)
        lo, hi = (mid, hi) if turn > 2 * math.pi else (lo, mid)
    rho, angle, pos = 0.5 * (lo + hi), 0.3, []
    for c in chords:
        pos.append((centre[0] + rho * math.cos(angle), centre[1] + rho * math.sin(angle)))
        angle += 2 * math.asin(c / (2 * rho))
    return np.array(pos)


def test_a_two_particle_bridge_balances_and_the_mold_takes_nothing_of_it():
    pos, radii = [[45e-6, 20e-6], [53.5e-6, 20e-6]], [5e-6, 3e-6]
    f = compute(pos, radii, 100e-6, 40e-6, 100 * kPa)
    assert f.islands == [[0, 1]]
    mold, island = f.bodies
    assert mold.touches_mold and not island.touches_mold
    assert island.particles == [0, 1]
    assert island.load > 0 and island.imbalance < 1e-9
    # The pair pulls itself together; the mold body holds no loaded particle.
    assert f.forces[0, 0] > 0 > f.forces[1, 0]
    assert mold.load == 0.0 and np.allclose(f.mold_load, 0.0)
    caps = compute(pos, radii, 100e-6, 40e-6, 100 * kPa, forces="full")
    assert caps.bodies[1].imbalance > 1e-2
    assert caps.bodies[1].depth is None and island.depth > 0


def test_a_ring_round_a_water_pore_balances_with_its_pocket():
    radii = [5e-6, 4e-6, 5.5e-6, 3.5e-6, 4.5e-6, 5e-6, 3e-6]
    f = compute(ring(radii, 0.3e-6, (50e-6, 25e-6)), radii, 100e-6, 50e-6, 100 * kPa)
    island = f.bodies[1]
    assert island.particles == list(range(len(radii)))
    assert len(f.pockets) == 1 and island.water_area == f.pockets[0].water_area > 0
    assert island.imbalance < 1e-9
    assert math.isfinite(island.net_torque)


def sparse_packing(seed, w=120e-6, h=60e-6, content=0.25, gap=0.3e-6):
    rng = np.random.default_rng(seed)
    pos, rad, area = [], [], 0.0
    while area < content * w * h:
        r = rng.uniform(1e-6, 3e-6)
        for _ in range(2000):
            c = (rng.uniform(r, w - r), rng.uniform(r, h - r))
            if all(math.hypot(c[0] - q[0], c[1] - q[1]) >= r + rq + gap for q, rq in zip(pos, rad)):
                pos.append(c)
                rad.append(r)
                area += math.pi * r * r
                break
        else:
            break
    return np.array(pos), np.array(rad), w, h


def test_islands_of_sparse_random_packings_balance_and_the_mold_takes_the_rest():
    loaded = 0
    for seed in (1, 2, 3):
        pos, radii, w, h = sparse_packing(seed)
        for p in (20 * kPa, 60 * kPa, 150 * kPa):
            f = compute(pos, radii, w, h, p)
            bodies = f.bodies
            assert sorted(i for b in bodies for i in b.particles) == list(range(len(radii)))
            for b in bodies[1:]:
                if b.load > 0:
                    loaded += 1
                    assert b.imbalance < 1e-9, (seed, p, b.imbalance)
            # The mold reaction is minus the sum over the body in contact with it, which is the
            # sum over every particle (the islands contribute nothing).
            total = f.forces.sum(axis=0)
            scale = np.abs(f.forces).sum()
            assert np.allclose(f.mold_load, -total, atol=1e-9 * scale)
    assert loaded >= 5, f"only {loaded} loaded islands: the test would prove little"


def test_a_particle_alone_in_its_body_gets_the_spherical_cap_force():
    rad, r = 1e-4, 2e-5
    p = 2 * GAMMA / r
    f = compute([[rad, 1e-4]], [rad], 2 * rad, 4e-4, p)
    s = (rad - r) / (rad + r)
    expected = math.pi * rad * s * s * (p * rad + 2 * GAMMA)
    assert f.forces[0, 1] == pytest.approx(-expected, rel=1e-10)
    assert f.bodies[0].depth == pytest.approx(math.pi / 2 * rad * s, rel=1e-12)


def quick_run(model):
    scene = ds.Scene.default(quick=True)
    scene = ds.Scene.drying(
        scene.specimen,
        scene.material,
        drying=ds.Drying(p_max=100 * kPa, record_at=[0]),
        front=ds.Front(capillary_forces=model),
        relaxation=ds.Relaxation(max_steps=50_000),
        effects=ds.Effects(gravity=False),
    )
    return scene.run(progress=False)


@pytest.fixture(scope="module")
def quick_runs():
    return {model: quick_run(model) for model in ("balanced", "full")}


def test_the_water_loss_never_decreases_and_refills_match_the_geometric_deficit(quick_runs):
    refilled = 0
    for run in quick_runs.values():
        c, refills = run.curve, run.events.refills
        assert np.all(np.diff(c.water_loss) >= 0.0)
        assert np.all(c.water_deficit <= c.water_loss + 1e-15)
        np.testing.assert_allclose(
            c.water_loss - c.water_loss_without_film, 1000 * run.metadata["specimen"]["film"]
        )
        for e in refills:
            assert e["deficit"] < (1 - 0.005) * e["evaporated"]
        # Every row whose deficit lies more than 0.5 % below the evaporated water comes after a
        # refill event.
        low = c.water_deficit < (1 - 0.005) * c.water_loss
        if low.any():
            assert refills and refills[0]["step"] <= c.steps[low][0]
        refilled += len(refills)
    assert refilled > 0, "no refill in either run: the check proved nothing"


def test_balanced_loads_keep_every_particle_in_the_mold_where_the_caps_throw_them_out(quick_runs):
    balanced, full = quick_runs["balanced"], quick_runs["full"]
    end = balanced.events.end["pressure"]
    assert balanced.events.left_mold == [] and balanced.curve.above_rim.max() == 0, (
        balanced.events.end
    )
    assert balanced.events.max_speed > 0
    # The per-arc caps (the former default) throw particles out of this scene; each departure is
    # reported once with the particle's centre above the rim.
    height = full.metadata["specimen"]["height"]
    assert full.events.left_mold
    assert len({e["particle"] for e in full.events.left_mold}) == len(full.events.left_mold)
    assert all(e["position"][1] > height for e in full.events.left_mold)
    assert full.curve.above_rim.max() > 0
    assert end > 0


def test_a_touching_generated_specimen_warns_and_one_with_equilibrium_gaps_is_safe():
    material = ds.materials.fly_ash()
    touching = ds.Specimen.generate(0.5 * mm, 0.2 * mm, "4-32", 0.5, 50 * um, seed=1)
    # At the paper's damping (the default "auto" takes the safe one itself).
    with pytest.warns(ds.EjectionWarning, match="damping"):
        sim = ds.Simulation(touching, material, damping=1e5)
    risk = sim.ejection_risk()
    assert risk and risk.safe_damping > 1e5 and risk.worst in risk.particles
    sim.step(3000)
    assert (sim.positions[:, 1] > touching.height).any(), (
        "the warning was right: particles do leave"
    )
    with pytest.raises(ValueError, match="damping"):
        ds.Simulation(touching, material, damping=1e5, ejection_check="raise")

    spaced = ds.Specimen.generate(
        0.5 * mm, 0.2 * mm, "4-32", 0.4, 50 * um, seed=1, min_gap=1.5 * um
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", ds.EjectionWarning)
        sim = ds.Simulation(spaced, material)
    assert not sim.ejection_risk()
    sim.step(5000)
    y, r = sim.positions[:, 1], sim.radii
    assert np.all(y < spaced.height), "a particle left the mold"
    assert np.all(sim.positions[:, 0] - r > -1e-6) and np.all(
        sim.positions[:, 0] + r < spaced.width + 1e-6
    )
