"""The exact water front through the installed package: analytic cases, invariances, errors."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import drysusp
from drysusp import front as fr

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


def corner_water(r: float) -> float:
    return 2.0 * (1.0 - math.pi / 4.0) * r * r


def packing(seed: int, n: int, w: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    pos: list[tuple[float, float]] = []
    rad: list[float] = []
    tries = 0
    while len(pos) < n and tries < 20000:
        tries += 1
        r = (0.03 + 0.07 * rng.random()) * h
        c = (r + rng.random() * (w - 2 * r), r + rng.random() * (0.85 * h - 2 * r))
        if all(math.hypot(c[0] - q[0], c[1] - q[1]) >= r + rq for q, rq in zip(pos, rad)):
            pos.append(c)
            rad.append(r)
    return np.array(pos), np.array(rad)


def test_front_is_exported_from_the_package():
    assert drysusp.front is fr
    assert "front" in drysusp.__all__


def test_rim_limit_single_arc_through_both_rim_corners():
    w, h, r = 2e-3, 0.2e-3, 5e-3
    f = compute([], [], w, h, 2 * GAMMA / r)
    assert len(f.menisci) == 1
    m = f.menisci[0]
    assert sorted(m.solids) == [-5, -4]
    sag = r - math.sqrt(r * r - w * w / 4)
    assert m.centre[1] - m.radius == pytest.approx(h - sag, rel=1e-12)
    alpha = math.asin(w / (2 * r))
    assert f.air_area == pytest.approx(
        r * r * (alpha - math.sin(alpha) * math.cos(alpha)), rel=1e-10
    )
    assert not f.reached_bottom


@pytest.mark.parametrize("side", ["pair", "face"])
def test_single_throat_opens_exactly_at_four_gamma_over_gap(side):
    rad, h = 1e-4, 4e-4
    if side == "pair":
        gap = 2e-5
        w = 4 * rad + gap
        pos, radii, throat = [[rad, 1.5e-4], [w - rad, 1.5e-4]], [rad, rad], (0, 1)
    else:
        gap = 3e-5
        w = 2 * rad + gap
        pos, radii, throat = [[rad, 1.5e-4]], [rad], (-2, 0)
    p_entry = 4 * GAMMA / gap
    below = compute(pos, radii, w, h, p_entry * (1 - 1e-9))
    above = compute(pos, radii, w, h, p_entry * (1 + 1e-9))
    assert not below.reached_bottom and above.reached_bottom
    assert above.air_area > below.air_area
    assert below.next_entry_pressure() == pytest.approx(p_entry, rel=1e-12)
    after = compute(pos, radii, w, h, p_entry * (1 + 1e-9), previous=below)
    assert len(after.entry_events) == 1
    event = after.entry_events[0]
    assert tuple(sorted(event.throat)) == tuple(sorted(throat))
    assert event.pressure == pytest.approx(p_entry, rel=1e-8)


def test_complete_drainage_when_the_probe_is_below_every_gap():
    pos = [[2e-4, 1e-4], [5e-4, 2e-4], [8e-4, 1.2e-4]]
    radii = [5e-5, 8e-5, 6e-5]
    r = 1e-5
    f = compute(pos, radii, 1e-3, 4e-4, 2 * GAMMA / r)
    assert f.reached_bottom
    assert f.islands == [[0], [1], [2]]
    assert f.water_area == pytest.approx(corner_water(r), rel=1e-6)
    assert np.all(f.forces == 0.0)


@pytest.mark.parametrize("model", ["full", "pressure_only"])
def test_force_on_a_particle_held_by_both_faces_matches_the_closed_form(model):
    rad, r = 1e-4, 2e-5
    p = 2 * GAMMA / r
    f = compute([[rad, 1e-4]], [rad], 2 * rad, 4e-4, p, forces=model)
    s = (rad - r) / (rad + r)
    expected = (
        math.pi * rad * s * s * (p * rad + 2 * GAMMA)
        if model == "full"
        else p * math.pi * rad * rad * s * s
    )
    assert f.forces.shape == (1, 2)
    assert f.forces[0, 1] == pytest.approx(-expected, rel=1e-10)
    assert abs(f.forces[0, 0]) < 1e-12 * expected
    arc = f.dry_arcs[0]
    assert arc.particle == 0
    assert (arc.start_angle + arc.end_angle) / 2 == pytest.approx(math.pi / 2, rel=1e-12)


@pytest.mark.parametrize("p", [3e3, 8e3, 2e4])
def test_mirror_permutation_and_raising_leave_the_front_unchanged(p):
    w, h = 1e-3, 3e-4
    pos, radii = packing(3, 50, w, h)
    f = compute(pos, radii, w, h, p)
    mirrored = pos.copy()
    mirrored[:, 0] = w - mirrored[:, 0]
    m = compute(mirrored, radii, w, h, p)
    assert m.air_area == pytest.approx(f.air_area, rel=1e-9)
    np.testing.assert_allclose(
        m.forces[:, 0], -f.forces[:, 0], rtol=1e-8, atol=1e-9 * np.abs(f.forces).max()
    )
    np.testing.assert_allclose(
        m.forces[:, 1], f.forces[:, 1], rtol=1e-8, atol=1e-9 * np.abs(f.forces).max()
    )
    order = np.random.default_rng(0).permutation(len(radii))
    q = compute(pos[order], radii[order], w, h, p)
    assert q.air_area == pytest.approx(f.air_area, rel=1e-12)
    np.testing.assert_allclose(
        q.forces, f.forces[order], rtol=1e-9, atol=1e-12 * np.abs(f.forces).max()
    )
    if not f.reached_bottom:
        raised = compute(pos + [0.0, 1e-4], radii, w, h + 1e-4, p)
        assert raised.air_area == pytest.approx(f.air_area, rel=1e-9)


def test_water_area_never_increases_with_pressure_and_jumps_only_at_entry_events():
    w, h = 1e-3, 3e-4
    pos, radii = packing(5, 70, w, h)
    prev = None
    last = None
    for p in np.geomspace(500, 3e4, 120):
        f = compute(pos, radii, w, h, float(p), previous=prev)
        if last is not None:
            assert f.water_area <= last.water_area + 1e-18
            drop = last.water_area - f.water_area
            # Away from entry events the drop is small (continuous drainage of the menisci).
            if not f.entry_events and f.reached_bottom == last.reached_bottom:
                assert drop < 0.02 * w * h
        prev, last = f, f


def test_specimen_like_input_and_water_loss_with_and_without_film():
    w, h, film = 1e-3, 3e-4, 5e-5
    pos, radii = packing(9, 40, w, h - film)
    spec = SimpleNamespace(positions=pos, radii=radii, width=w, height=h, film=film)
    f = fr.compute(spec, pressure=5e3)
    assert f.water_loss == pytest.approx(1000.0 * f.air_area / w, rel=1e-12)
    assert f.water_loss_without_film == pytest.approx(f.water_loss - 1000.0 * film, rel=1e-12)
    g = fr.compute(positions=pos, radii=radii, width=w, height=h, pressure=5e3, density_water=998.0)
    assert g.water_loss == pytest.approx(998.0 * f.air_area / w, rel=1e-12)
    assert f.air_area + f.water_area + f.solid_area == pytest.approx(w * h, rel=1e-12)


@pytest.mark.parametrize(
    "kwargs, exc, word",
    [
        ({"pressure": 0.0}, ValueError, "pressure"),
        ({"pressure": float("nan")}, ValueError, "pressure"),
        ({"pressure": 1e3, "gamma": -1.0}, ValueError, "gamma"),
        ({"pressure": 1e3, "forces": "both"}, ValueError, "forces"),
        ({"pressure": 1e3, "width": -1.0}, ValueError, "width"),
        ({"pressure": 1e3, "positions": np.zeros((2, 3))}, ValueError, "positions"),
        ({"pressure": 1e3, "radii": np.array([1e-5])}, ValueError, "radii"),
        ({"pressure": 1e3, "radii": np.array([1e-5, -1.0])}, ValueError, "radii"),
        (
            {"pressure": 1e3, "positions": np.array([[5e-3, 1e-4], [2e-4, 1e-4]])},
            ValueError,
            "positions",
        ),
        ({"pressure": "1e3"}, TypeError, "pressure"),
        ({"pressure": 1e3, "positions": "abc"}, TypeError, "positions"),
        ({"pressure": 1e3, "previous": 3}, TypeError, "previous"),
        ({"pressure": 1e3, "density_water": 0.0}, ValueError, "density_water"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, exc, word):
    args = {
        "positions": np.array([[2e-4, 1e-4], [5e-4, 1e-4]]),
        "radii": np.array([5e-5, 5e-5]),
        "width": 1e-3,
        "height": 3e-4,
    }
    args.update(kwargs)
    with pytest.raises(exc, match=word):
        fr.compute(**args)


def test_missing_geometry_is_a_type_error():
    with pytest.raises(TypeError, match="width"):
        fr.compute(positions=np.zeros((0, 2)), radii=np.zeros(0), height=1e-4, pressure=1e3)


def test_plot_draws_particles_water_and_front():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w, h = 1e-3, 3e-4
    pos, radii = packing(2, 40, w, h)
    f = compute(pos, radii, w, h, 8e3)
    from matplotlib.collections import EllipseCollection, LineCollection

    ax = f.plot()
    assert ax.get_aspect() == 1.0
    discs = [c for c in ax.collections if isinstance(c, EllipseCollection)]
    assert len(discs) == 1 and len(discs[0].get_offsets()) == len(radii)
    np.testing.assert_allclose(discs[0].get_offsets(), pos * 1e3)
    arcs = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert sum(len(c.get_segments()) for c in arcs) == len(f.menisci) + len(f.dry_arcs)
    # The first meniscus is drawn from its start angle to its end angle (mm axes).
    cx, cy, r, a0, a1 = np.asarray(f._core.menisci())[0]
    first = arcs[0].get_segments()[0]
    np.testing.assert_allclose(
        first[0], [1e3 * (cx + r * np.cos(a0)), 1e3 * (cy + r * np.sin(a0))], rtol=1e-9
    )
    np.testing.assert_allclose(
        first[-1], [1e3 * (cx + r * np.cos(a1)), 1e3 * (cy + r * np.sin(a1))], rtol=1e-9
    )
    loops = f.air_boundary()
    assert loops and all(p.ndim == 2 and p.shape[1] == 2 for p in loops)
    plt.close("all")
