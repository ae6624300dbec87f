"""Property-based tests (hypothesis) over API inputs and random packings (issue 8).

Any input either gives a valid result or ValueError / TypeError; random packings keep the front's
invariants (areas add up, water never increases with p on a frozen configuration, mirror and
permutation invariance) and the engine's (finite state, energy balance).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

import drysusp
from drysusp import Drying, Explicit, Scene, Simulation, Specimen

FLY_ASH = drysusp.materials.fly_ash()
FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])

any_float = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e-3, max_value=2e-3),
)


@FAST
@given(
    width=any_float,
    height=any_float,
    content=st.floats(-0.5, 1.5),
    film_fraction=st.floats(-0.5, 1.5),
    seed=st.integers(0, 2**64 - 1),
)
# Found by this test: a mold of extreme aspect ratio once asked the cell grid for 1e147 cells.
@example(
    width=2.8901873547906324e-274,
    height=6.936390164661866e16,
    content=2.5953800629048022e-136,
    film_fraction=1.1125369292536007e-308,
    seed=11001,
)
def test_generate_gives_a_valid_specimen_or_a_value_error(
    width: float, height: float, content: float, film_fraction: float, seed: int
) -> None:
    assume(not (math.isfinite(width) and math.isfinite(height)) or abs(width * height) < 0.06e-6)
    film = film_fraction * height if math.isfinite(height) else 0.0
    try:
        s = Specimen.generate(width, height, "4-32", content, film, seed, max_attempts=200)
    except ValueError as error:
        assert str(error).split(":")[0], "the message names the parameter"
        return
    assert 0 < content < 1 and width > 0 and height > 0 and 0 <= film < height
    x, y, r = s.positions[:, 0], s.positions[:, 1], s.radii
    assert np.all(x - r >= 0) and np.all(x + r <= width) and np.all(y - r >= 0)
    assert np.all(y + r <= height - film + 1e-15)
    assert s.content <= content + 1e-9


@FAST
@given(beta=any_float, damping=any_float, rate=any_float, p_max=any_float)
def test_scene_options_are_valid_or_rejected_before_any_work(
    beta: float, damping: float, rate: float, p_max: float
) -> None:
    specimen = Specimen.from_arrays([[30e-6, 20e-6]], [8e-6], 100e-6, 60e-6)
    valid = (
        0 < beta <= 1 and 0 <= damping < math.inf and 0 < rate < math.inf and 0 < p_max < math.inf
    )
    try:
        Scene.drying(
            specimen,
            FLY_ASH,
            drying=Drying(rate=rate, p_max=p_max),
            solver=Explicit(beta=beta, damping=damping),
        )
    except ValueError:
        assert not valid
        return
    assert valid


@FAST
@given(
    name=st.sampled_from(
        [
            "hamaker",
            "zeta",
            "f_p",
            "temperature",
            "density_solid",
            "surface_tension",
            "equilibrium_distance",
            "permittivity",
        ]
    ),
    value=any_float,
)
def test_material_overrides_are_valid_or_rejected(name: str, value: float) -> None:
    try:
        m = drysusp.materials.fly_ash(**{name: value})
    except ValueError as error:
        assert name in str(error) or "zeta" in str(error) or "equilibrium" in str(error)
        return
    assert math.isfinite(getattr(m, name))
    assert math.isfinite(m.cutoff) and m.cutoff > 0


@st.composite
def packings(draw: st.DrawFn) -> Specimen:
    """Up to 10 non-overlapping disks (touching allowed) inside a mold, below the rim, 1e-12 m off
    the faces so that the mirror image x -> W - x stays inside after rounding."""
    width = draw(st.floats(60e-6, 200e-6))
    height = draw(st.floats(40e-6, 120e-6))
    disks = draw(
        st.lists(
            st.tuples(st.floats(0, 1), st.floats(0, 1), st.floats(2e-6, 15e-6)),
            min_size=1,
            max_size=10,
        )
    )
    centres: list[tuple[float, float]] = []
    radii: list[float] = []
    for u, v, r in disks:
        margin = r + 1e-12
        c = (margin + u * (width - 2 * margin), margin + v * (height - 2 * margin))
        if all(math.hypot(c[0] - q[0], c[1] - q[1]) >= r + rq for q, rq in zip(centres, radii)):
            centres.append(c)
            radii.append(r)
    return Specimen.from_arrays(np.array(centres), np.array(radii), width, height)


@FAST
@given(s=packings(), pressures=st.lists(st.floats(300.0, 300e3), min_size=1, max_size=5))
def test_front_areas_add_up_and_water_never_increases(s: Specimen, pressures: list[float]) -> None:
    previous = None
    water = math.inf
    total = s.width * s.height
    for p in sorted(pressures):
        f = drysusp.front.compute(s, pressure=p, previous=previous)
        assert f.air_area + f.water_area + f.solid_area == pytest.approx(total, rel=1e-9)
        assert -1e-12 * total <= f.air_area <= total
        assert f.water_area <= water + 1e-9 * total
        assert np.all(np.isfinite(f.forces))
        water, previous = f.water_area, f


@FAST
@given(s=packings(), p=st.floats(300.0, 300e3), seed=st.integers(0, 1000))
def test_front_is_invariant_under_mirror_and_permutation(s: Specimen, p: float, seed: int) -> None:
    f = drysusp.front.compute(s, pressure=p)
    mirrored = Specimen.from_arrays(
        np.column_stack([s.width - s.positions[:, 0], s.positions[:, 1]]),
        s.radii,
        s.width,
        s.height,
    )
    order = np.random.default_rng(seed).permutation(len(s))
    permuted = Specimen.from_arrays(s.positions[order], s.radii[order], s.width, s.height)
    fm = drysusp.front.compute(mirrored, pressure=p)
    fp = drysusp.front.compute(permuted, pressure=p)
    tol = 1e-9 * s.width * s.height
    assert abs(f.air_area - fm.air_area) <= tol
    assert abs(f.air_area - fp.air_area) <= tol
    assert f.reached_bottom == fm.reached_bottom == fp.reached_bottom
    scale = max(float(np.abs(f.forces).max()), 1e-15)
    np.testing.assert_allclose(fp.forces, f.forces[order], atol=1e-9 * scale)
    np.testing.assert_allclose(fm.forces * [-1, 1], f.forces, atol=1e-9 * scale)


@settings(max_examples=20, deadline=None)
@given(s=packings())
def test_engine_on_random_packings_stays_finite_with_the_energy_balance(s: Specimen) -> None:
    sim = Simulation(s, FLY_ASH, threads=1)
    e0 = sim.energy
    start = e0["kinetic"] + e0["potential"]
    sim.step(500)
    e = sim.energy
    assert np.all(np.isfinite(sim.positions)) and np.all(np.isfinite(sim.velocities))
    now = e["kinetic"] + e["potential"] + e["dissipated"] - e["external_work"]
    scale = max(abs(start), e["dissipated"], 1e-30)
    assert abs(now - start) <= 1e-2 * scale
