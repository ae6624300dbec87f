"""Specimens: size distributions (Table 2), the stochastic-heuristic generator, arrays, files, plots."""

from __future__ import annotations

import math
import os
import pathlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import drysusp
from drysusp import PSD, Specimen, mm, um

TABLE_2 = {
    "2-64": [(2, 4, 11.84), (4, 8, 14.29), (8, 16, 16.05), (16, 32, 22.73), (32, 64, 35.09)],
    "2-32": [(2, 4, 18.24), (4, 8, 22.01), (8, 16, 24.73), (16, 32, 35.02)],
    "4-32": [(4, 8, 26.93), (8, 16, 30.24), (16, 32, 42.83)],
}


def disk_area(d: np.ndarray | float) -> np.ndarray | float:
    return 0.25 * math.pi * np.asarray(d) ** 2


def independent_overlap_gaps(spec: Specimen) -> np.ndarray:
    """Surface gaps of every pair closer than the largest diameter, found with a k-d tree."""
    p, r = spec.positions, spec.radii
    if len(r) < 2:
        return np.zeros(0)
    pairs = cKDTree(p).query_pairs(2.0 * r.max(), output_type="ndarray")
    if len(pairs) == 0:
        return np.zeros(0)
    i, j = pairs[:, 0], pairs[:, 1]
    return np.hypot(*(p[i] - p[j]).T) - r[i] - r[j]


def check_geometry(spec: Specimen, min_gap: float = 0.0) -> None:
    p, r = spec.positions, spec.radii
    tol = 1e-12 * spec.height
    x, y = p[:, 0], p[:, 1]
    assert np.all(x - r >= min_gap - tol), "a particle crosses the left face"
    assert np.all(x + r <= spec.width - min_gap + tol), "a particle crosses the right face"
    assert np.all(y - r >= min_gap - tol), "a particle crosses the bottom"
    assert np.all(y + r <= spec.height - spec.film + tol), "a particle enters the bleeding film"
    gaps = independent_overlap_gaps(spec)
    assert gaps.size == 0 or gaps.min() >= min_gap - tol, f"smallest gap {gaps.min()} m"


# --- size distributions ---------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(TABLE_2))
def test_presets_are_table_2(name):
    psd = PSD.preset(name)
    assert psd.name == name
    got = np.array([(lo / um, hi / um, f * 100) for lo, hi, f in psd.classes])
    assert got == pytest.approx(np.array(TABLE_2[name], dtype=float), rel=1e-12)
    assert sum(f for *_, f in psd.classes) == pytest.approx(1.0)
    assert PSD.preset_names() == ["2-64", "2-32", "4-32"]


def test_user_classes_are_sorted_and_compared_by_value():
    psd = PSD([(8 * um, 16 * um, 0.6), (4 * um, 8 * um, 0.4)])
    assert psd.classes == [(4 * um, 8 * um, 0.4), (8 * um, 16 * um, 0.6)]
    assert psd.name is None and psd.d_min == 4 * um and psd.d_max == 16 * um
    assert psd == PSD([(4 * um, 8 * um, 0.4), (8 * um, 16 * um, 0.6)])
    assert psd != PSD.preset("4-32")


@pytest.mark.parametrize(
    "classes, message",
    [
        ([], "classes: at least one size class"),
        ([(0.0, 4 * um, 1.0)], "classes: class 0: d_min must be a finite diameter > 0 m"),
        ([(-1 * um, 4 * um, 1.0)], "classes: class 0: d_min must be a finite diameter > 0 m"),
        ([(4 * um, 2 * um, 1.0)], "classes: class 0: d_max must be a finite diameter >= d_min"),
        ([(2 * um, 4 * um, 100.0)], r"classes: class 0: area_fraction must lie in \(0, 1\]"),
        (
            [(2 * um, 4 * um, 0.5), (4 * um, 8 * um, 0.4)],
            "classes: the area fractions must add up to 1",
        ),
        ([(2 * um, 5 * um, 0.5), (4 * um, 8 * um, 0.5)], "classes: size classes must not overlap"),
    ],
)
def test_bad_classes_are_rejected(classes, message):
    with pytest.raises(ValueError, match=message):
        PSD(classes)


def test_unknown_preset_names_the_known_ones():
    with pytest.raises(
        ValueError,
        match=r'psd: unknown size distribution preset "1-2"; known: "2-64", "2-32", "4-32"',
    ):
        PSD.preset("1-2")


# --- generation ------------------------------------------------------------------------------


@pytest.mark.parametrize("name, film", [("2-64", 50 * um), ("2-32", 40 * um), ("4-32", 50 * um)])
def test_generated_specimen_hits_content_and_class_shares(name, film):
    spec = Specimen.generate(1 * mm, 0.2 * mm, name, 0.5, film, seed=3)
    total = 0.5 * spec.width * spec.height
    areas = disk_area(2 * spec.radii)
    assert abs(areas.sum() / total - 1) < 0.005
    assert spec.content == pytest.approx(areas.sum() / (spec.width * spec.height), rel=1e-12)
    # Each class is filled to its share, the overshooting particle trimmed and the remainder (less
    # than one particle of the class's d_min) carried to the next smaller class: so a class misses
    # its share by less than the area of one particle of its own or the next larger class's d_min.
    classes = TABLE_2[name]
    d = 2 * spec.radii / um
    for k, (lo, hi, percent) in enumerate(classes):
        upper = d <= hi if k == len(classes) - 1 else d < hi
        got = areas[(d >= lo) & upper].sum()
        next_lo = classes[k + 1][0] if k + 1 < len(classes) else lo
        bound = disk_area(max(lo, next_lo) * um)
        assert abs(got - percent / 100 * total) <= bound, (
            f"class {lo}-{hi} µm: {got / total:.4%} of {percent}%"
        )
    check_geometry(spec)


def test_particles_are_placed_largest_first():
    spec = Specimen.generate(0.5 * mm, 0.2 * mm, "4-32", 0.5, 50 * um, seed=1)
    r = spec.radii
    assert np.all(r[:-1] >= r[1:])


def test_area_is_spread_uniformly_in_log_d_within_a_class():
    # One class 4-16 µm: equal area in the lower and upper octave, the documented rule.
    psd = PSD([(4 * um, 16 * um, 1.0)])
    spec = Specimen.generate(2 * mm, 0.2 * mm, psd, 0.4, 0.0, seed=5)
    d = 2 * spec.radii
    low = disk_area(d[d < 8 * um]).sum()
    high = disk_area(d[d >= 8 * um]).sum()
    assert low / high == pytest.approx(1.0, abs=0.06)
    assert d.min() >= 4 * um and d.max() <= 16 * um


def test_minimum_gap_is_kept_between_particles_and_to_the_faces():
    spec = Specimen.generate(0.5 * mm, 0.2 * mm, "4-32", 0.4, 50 * um, seed=2, min_gap=1.5 * um)
    check_geometry(spec, min_gap=1.5 * um)
    assert spec.parameters["min_gap"] == 1.5 * um


def test_same_seed_gives_bitwise_the_same_specimen_and_other_seeds_differ():
    a = Specimen.generate(0.5 * mm, 0.2 * mm, "2-64", 0.5, 50 * um, seed=11)
    b = Specimen.generate(0.5 * mm, 0.2 * mm, "2-64", 0.5, 50 * um, seed=11)
    c = Specimen.generate(0.5 * mm, 0.2 * mm, "2-64", 0.5, 50 * um, seed=12)
    assert a.positions.tobytes() == b.positions.tobytes()
    assert a.radii.tobytes() == b.radii.tobytes()
    assert a == b
    assert a.positions.shape != c.positions.shape or not np.array_equal(a.positions, c.positions)
    assert a.seed == 11 and c.seed == 12


def test_generation_is_the_same_from_several_threads():
    from concurrent.futures import ThreadPoolExecutor

    def make(_: int) -> bytes:
        s = Specimen.generate(0.5 * mm, 0.2 * mm, "4-32", 0.5, 50 * um, seed=4)
        return s.positions.tobytes() + s.radii.tobytes()

    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(make, range(8)))
    assert len(set(results)) == 1


def test_unreachable_content_names_the_particle_and_both_contents():
    with pytest.raises(ValueError) as info:
        Specimen.generate(0.3 * mm, 0.2 * mm, "4-32", 0.9, 10 * um, seed=1, max_attempts=50)
    message = str(info.value)
    assert message.startswith("content: particle ")
    assert "radius" in message and "could not be placed" in message
    assert "content reached 0." in message and "content asked 0.9000" in message


def test_a_content_too_small_for_whole_particles_is_rejected():
    coarse = PSD([(8 * um, 8 * um, 1.0)])
    with pytest.raises(
        ValueError,
        match=r"content: content asked 0\.01 cannot be made of these size classes: whole particles reach only 0\.0000",
    ):
        Specimen.generate(60 * um, 40 * um, coarse, 0.01, 0.0, seed=1)


def test_content_beyond_the_zone_below_the_film_is_rejected_at_once():
    with pytest.raises(
        ValueError, match=r"content: content asked 0\.8 .* more than the zone below the film"
    ):
        Specimen.generate(1 * mm, 0.2 * mm, "4-32", 0.8, 50 * um, seed=1)


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        (dict(width=0.0), ValueError, "width: must be a finite value > 0 m"),
        (dict(width=-1 * mm), ValueError, "width: must be a finite value > 0 m"),
        (dict(height=float("nan")), ValueError, "height: must be a finite value > 0 m"),
        (dict(film=-1 * um), ValueError, "film: must be a finite value >= 0 m"),
        (dict(film=0.2 * mm), ValueError, "film: must be smaller than height"),
        (dict(content=0.0), ValueError, r"content: must be an area fraction in \(0, 1\)"),
        (dict(content=1.0), ValueError, r"content: must be an area fraction in \(0, 1\)"),
        (dict(content=50.0), ValueError, r"content: must be an area fraction in \(0, 1\)"),
        (dict(psd="5-10"), ValueError, "psd: unknown size distribution preset"),
        (dict(psd=3), TypeError, "psd: expected a preset name"),
        (dict(seed=-1), ValueError, r"seed: must be an integer in \[0, 18446744073709551615\]"),
        (dict(seed=2**64), ValueError, "seed: must be an integer in"),
        (dict(seed=1.5), TypeError, "seed: expected an integer"),
        (dict(seed=True), TypeError, "seed: expected an integer"),
        (dict(min_gap=-1 * um), ValueError, "min_gap: must be a finite value >= 0 m"),
        (dict(max_shifts=0), ValueError, r"max_shifts: must be an integer in \[1, "),
        (dict(max_attempts=-5), ValueError, r"max_attempts: must be an integer in \[1, "),
        (
            dict(width=30 * um, psd=PSD([(40 * um, 50 * um, 1.0)])),
            ValueError,
            r"psd: particle 0 \(diameter .* does not fit the mold",
        ),
    ],
)
def test_nonsense_inputs_are_rejected_naming_the_parameter(kwargs, error, message):
    args = dict(width=0.5 * mm, height=0.2 * mm, psd="4-32", content=0.5, film=50 * um, seed=1)
    args.update(kwargs)
    with pytest.raises(error, match=message):
        Specimen.generate(**args)


# --- specimens from arrays --------------------------------------------------------------------


def test_from_arrays_converts_integers_and_float32_exactly():
    spec = Specimen.from_arrays(np.array([[2, 2], [6, 2]]), np.array([1, 2], dtype=np.int32), 10, 5)
    assert spec.positions.dtype == np.float64 and spec.positions.shape == (2, 2)
    assert spec.radii.tolist() == [1.0, 2.0]
    f32 = Specimen.from_arrays(
        np.array([[2.5, 2.5]], dtype=np.float32), np.array([0.5], dtype=np.float32), 10, 5
    )
    assert f32.positions.tolist() == [[2.5, 2.5]]
    assert spec.seed is None and spec.psd is None and spec.film == 0.0
    assert spec.content == pytest.approx(math.pi * 5 / 50)


def test_from_arrays_accepts_overlaps_and_reports_them():
    spec = Specimen.from_arrays(
        [[1.0, 1.0], [2.5, 1.0], [5.0, 1.0]], [1.0, 1.0, 1.0], 10.0, 5.0, film=1.0
    )
    pairs = spec.pairs_closer_than(0.0)
    assert [(i, j) for i, j, _ in pairs] == [(0, 1)]
    assert pairs[0][2] == pytest.approx(-0.5)
    assert [(i, j) for i, j, _ in spec.pairs_closer_than(0.6)] == [(0, 1), (1, 2)]


def test_from_arrays_accepts_an_empty_specimen():
    spec = Specimen.from_arrays(np.zeros((0, 2)), np.zeros(0), 1e-3, 2e-4)
    assert len(spec) == 0 and spec.content == 0.0 and math.copysign(1.0, spec.content) == 1.0


@pytest.mark.parametrize(
    "positions, radii, error, message",
    [
        ([[1.0, 1.0, 0.0]], [1.0], ValueError, r"positions: must have shape \(N, 2\)"),
        ([1.0, 1.0], [1.0], ValueError, r"positions: must have shape \(N, 2\)"),
        ([[1.0, 1.0]], [[1.0]], ValueError, r"radii: must have shape \(N,\)"),
        (
            [[1.0, 1.0]],
            [1.0, 1.0],
            ValueError,
            "radii: needs one radius per position: 1 positions, 2 radii",
        ),
        ([[np.nan, 1.0]], [1.0], ValueError, "positions: values must be finite"),
        ([[1.0, 1.0]], [np.inf], ValueError, "radii: values must be finite"),
        ([[1.0, 1.0]], [0.0], ValueError, "radii: particle 0: radius must be a finite value > 0 m"),
        (
            [[2.0, 2.0], [1.0, 1.0]],
            [1.0, -1.0],
            ValueError,
            "radii: particle 1: radius must be a finite value > 0 m",
        ),
        ([[0.5, 2.0]], [1.0], ValueError, "positions: particle 0 .* crosses the left face x = 0"),
        (
            [[9.5, 2.0]],
            [1.0],
            ValueError,
            "positions: particle 0 .* crosses the right face x = width",
        ),
        ([[5.0, 0.5]], [1.0], ValueError, "positions: particle 0 .* crosses the bottom y = 0"),
        ([[5.0, 4.5]], [1.0], ValueError, "positions: particle 0 .* crosses the rim y = height"),
        ([[True, True]], [1.0], TypeError, "positions: expected real numbers"),
        ([["a", "b"]], [1.0], TypeError, "positions: expected real numbers"),
        ([[1.0, 1.0]], [1 + 0j], TypeError, "radii: expected real numbers"),
    ],
)
def test_from_arrays_rejects_bad_arrays(positions, radii, error, message):
    with pytest.raises(error, match=message):
        Specimen.from_arrays(positions, radii, 10.0, 5.0)


@pytest.mark.parametrize(
    "geometry, message",
    [
        ((0.0, 5.0, 0.0), "width: must be a finite value > 0 m"),
        ((10.0, -5.0, 0.0), "height: must be a finite value > 0 m"),
        ((10.0, 5.0, 5.0), "film: must be smaller than height"),
        ((10.0, 5.0, float("inf")), "film: must be a finite value >= 0 m"),
    ],
)
def test_from_arrays_rejects_bad_geometry(geometry, message):
    width, height, film = geometry
    with pytest.raises(ValueError, match=message):
        Specimen.from_arrays([[3.0, 2.0]], [1.0], width, height, film)


# --- files -----------------------------------------------------------------------------------


def test_save_and_load_round_trip_keeps_everything(tmp_path: pathlib.Path):
    spec = Specimen.generate(0.5 * mm, 0.2 * mm, "2-32", 0.5, 40 * um, seed=2**64 - 1, max_shifts=8)
    path = tmp_path / "spec.npz"
    spec.save(path)
    back = Specimen.load(path)
    assert back == spec
    assert back.positions.tobytes() == spec.positions.tobytes()
    assert back.seed == 2**64 - 1 and back.psd == PSD.preset("2-32") and back.film == 40 * um
    assert back.parameters == {
        "content": 0.5,
        "min_gap": 0.0,
        "max_shifts": 8,
        "max_attempts": 20000,
    }
    assert sorted(os.listdir(tmp_path)) == ["spec.npz"]


def test_save_and_load_user_psd_and_array_specimens(tmp_path: pathlib.Path):
    psd = PSD([(6 * um, 12 * um, 0.3), (12 * um, 20 * um, 0.7)])
    spec = Specimen.generate(0.3 * mm, 0.1 * mm, psd, 0.3, 0.0, seed=0)
    spec.save(tmp_path / "user.npz")
    assert Specimen.load(tmp_path / "user.npz").psd == psd
    plain = Specimen.from_arrays([[3.0, 2.0]], [1.0], 10.0, 5.0, film=1.0)
    plain.save(str(tmp_path / "plain.npz"))
    back = Specimen.load(str(tmp_path / "plain.npz"))
    assert back == plain and back.seed is None and back.psd is None


def test_a_failed_save_leaves_nothing_behind(tmp_path: pathlib.Path):
    spec = Specimen.from_arrays([[3.0, 2.0]], [1.0], 10.0, 5.0)
    target = tmp_path / "a_directory"
    target.mkdir()
    with pytest.raises(OSError):
        spec.save(target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_directory"]
    assert list(target.iterdir()) == []


def test_loading_a_foreign_file_is_refused(tmp_path: pathlib.Path):
    np.savez(tmp_path / "other.npz", positions=np.zeros((1, 2)))
    with pytest.raises(ValueError, match="path: .* is not a drysusp specimen file"):
        Specimen.load(tmp_path / "other.npz")


def test_a_tampered_file_is_validated_again(tmp_path: pathlib.Path):
    spec = Specimen.from_arrays([[3.0, 2.0]], [1.0], 10.0, 5.0)
    spec.save(tmp_path / "s.npz")
    with np.load(tmp_path / "s.npz") as data:
        fields = dict(data)
    fields["radii"] = np.array([-1.0])
    np.savez(tmp_path / "bad.npz", **fields)
    with pytest.raises(ValueError, match="radii: particle 0: radius must be a finite value > 0 m"):
        Specimen.load(tmp_path / "bad.npz")


# --- pictures --------------------------------------------------------------------------------


def test_plot_draws_every_particle_in_the_mold_with_equal_aspect():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spec = Specimen.generate(0.5 * mm, 0.2 * mm, "4-32", 0.5, 50 * um, seed=1)
    ax = spec.plot()
    assert ax.get_aspect() == 1.0
    (particles,) = ax.collections
    assert len(particles.get_offsets()) == len(spec)
    assert np.allclose(particles.get_offsets(), spec.positions * 1e3)
    assert ax.get_xlim()[0] < 0 < spec.width * 1e3 < ax.get_xlim()[1]
    fig, own = plt.subplots()
    assert spec.plot(ax=own) is own
    plt.close("all")


# --- properties over random small inputs ------------------------------------------------------


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    width=st.floats(60 * um, 400 * um),
    height=st.floats(40 * um, 200 * um),
    film_share=st.floats(0.0, 0.6),
    content=st.floats(0.01, 0.6),
    d_min=st.floats(2 * um, 10 * um),
    spread=st.floats(1.0, 4.0),
    split=st.floats(0.1, 0.9),
    min_gap=st.sampled_from([0.0, 0.5 * um, 1.5 * um]),
    seed=st.integers(0, 2**64 - 1),
)
def test_random_small_inputs_give_a_valid_specimen_or_a_value_error(
    width, height, film_share, content, d_min, spread, split, min_gap, seed
):
    d_mid = d_min * spread
    psd = PSD([(d_min, d_mid, split), (d_mid, 2 * d_mid, 1 - split)])
    film = film_share * height
    try:
        spec = Specimen.generate(
            width, height, psd, content, film, seed, min_gap=min_gap, max_attempts=200
        )
    except ValueError as error:
        assert str(error).split(":")[0] in {"content", "psd"}
        return
    target = content * width * height
    achieved = disk_area(2 * spec.radii).sum()
    assert -1e-12 * target <= target - achieved < disk_area(d_min) * (1 + 1e-9)
    assert target - achieved <= 0.005 * target
    assert np.all(np.isfinite(spec.positions))
    check_geometry(spec, min_gap)


def test_package_exports():
    assert drysusp.Specimen is Specimen and drysusp.PSD is drysusp._core.PSD
    assert {"Specimen", "PSD"} <= set(drysusp.__all__)


def test_the_geometry_check_catches_what_it_should():
    # The checks above must be able to fail: an overlap and a particle in the film are caught.
    overlapping = Specimen.from_arrays([[1.0, 1.0], [2.5, 1.0]], [1.0, 1.0], 10.0, 5.0)
    with pytest.raises(AssertionError, match="smallest gap"):
        check_geometry(overlapping)
    in_film = Specimen.from_arrays([[5.0, 3.5]], [1.0], 10.0, 5.0, film=1.0)
    with pytest.raises(AssertionError, match="bleeding film"):
        check_geometry(in_film)
