"""The force law from Python: Eqs. 2-5 against independent formulas, the 2D mapping, continuity,
derivatives, Newton's third law, the cutoff, validation and the Fig. 6 plot."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import constants

import drysusp
from drysusp import forces, materials, um


def eq2_reference(a, r1, r2, m):
    big_r = 2 * r1 * r2 / (r1 + r2)
    return m.hamaker * big_r / (12 * a**2)


def eq3_reference(a, r1, r2, m):
    big_r = 2 * r1 * r2 / (r1 + r2)
    d = m.debye_length
    x = np.exp(-a / d)
    return -2 * math.pi * constants.epsilon_0 * m.permittivity * m.zeta**2 * big_r / d * x / (1 + x)


def law_3d(b, big_r, m):
    """Eq. 4 with R given directly (r1 = r2 = R)."""
    return eq2_reference(b, big_r, big_r, m) + eq3_reference(b, big_r, big_r, m)


PRESETS = [materials.fly_ash(), materials.cement_paste()]


@pytest.mark.parametrize("m", PRESETS)
def test_eq2_and_eq3_match_independent_formulas(m):
    a = np.geomspace(0.3e-9, 200e-9, 50)
    r1, r2 = 3e-6, np.linspace(1e-6, 3e-5, 50)
    np.testing.assert_allclose(forces.vdw(a, r1, r2, m), eq2_reference(a, r1, r2, m), rtol=1e-13)
    np.testing.assert_allclose(
        forces.electrostatic(a, r1, r2, m), eq3_reference(a, r1, r2, m), rtol=1e-11
    )


def test_hand_computed_values():
    m = materials.fly_ash()
    # A_H R / (12 a^2) = 1e-20 * 1e-6 / (12 * 1e-16)
    assert float(forces.vdw(1e-8, 1e-6, 1e-6, m)) == pytest.approx(
        1e-20 * 1e-6 / 1.2e-15, rel=1e-14, abs=0
    )
    # at a = delta ln 3, x/(1+x) = 1/4: F = -C R / 4
    d = m.debye_length
    c = 2 * math.pi * constants.epsilon_0 * 80.2 * 0.025**2 / d
    assert float(forces.electrostatic(d * math.log(3), 2e-6, 2e-6, m)) == pytest.approx(
        -c * 2e-6 / 4, rel=1e-12, abs=0
    )


def test_signs_attraction_positive_repulsion_negative():
    m = materials.fly_ash()
    assert np.all(forces.vdw([1e-9, 1e-8], 1e-6, 1e-6, m) > 0)
    assert np.all(forces.electrostatic([1e-9, 1e-8], 1e-6, 1e-6, m) < 0)
    f, _ = forces.interparticle([0.5 * um, 2 * um], 5 * um, 5 * um, m)
    assert f[0] < 0 < f[1]


@pytest.mark.parametrize("mapping", ["scale", "shift"])
@pytest.mark.parametrize("a0", [1.5 * um, 3.0 * um])
def test_zero_force_at_the_2d_equilibrium_distance_for_every_radius(mapping, a0):
    m = materials.fly_ash(mapping=mapping, equilibrium_distance=a0)
    radii = np.geomspace(1e-6, 3.2e-5, 20)
    f, df = forces.interparticle(a0, radii, radii[::-1], m)
    assert np.all(np.abs(f) <= 1e-9 * df * a0)
    below, _ = forces.interparticle(a0 * (1 - 1e-6), radii, radii[::-1], m)
    above, _ = forces.interparticle(a0 * (1 + 1e-6), radii, radii[::-1], m)
    assert np.all(below < 0) and np.all(above > 0)


def test_scale_and_shift_mappings_follow_their_definitions():
    big_r = 7e-6
    a = np.linspace(1.6e-6, 5.9e-6, 30)
    m = materials.fly_ash()
    f, _ = forces.interparticle(a, big_r, big_r, m)
    ratio = m.equilibrium_distance_3d / m.equilibrium_distance
    np.testing.assert_allclose(f, law_3d(a * ratio, big_r, m), rtol=1e-11)
    m = materials.fly_ash(mapping="shift")
    f, _ = forces.interparticle(a, big_r, big_r, m)
    shift = m.equilibrium_distance - m.equilibrium_distance_3d
    np.testing.assert_allclose(f, law_3d(a - shift, big_r, m), rtol=1e-11)


@pytest.mark.parametrize(
    "m",
    PRESETS + [materials.fly_ash(transition_distance=1.8 * um), materials.fly_ash(mapping="shift")],
)
def test_value_and_slope_continuous_at_the_transition(m):
    t = m.transition_distance
    r = np.array([1e-6, 1e-5, 6e-5])
    f_at, df_at = forces.interparticle(t, r, r, m)
    f_below, df_below = forces.interparticle(np.nextafter(t, 0), r, r, m)
    scale = np.maximum(np.abs(f_at), df_at * t)
    assert np.all(np.abs(f_below - f_at) <= 1e-9 * scale)
    # the slopes differ by the parabola's curvature over one float step only
    assert np.all(np.abs(df_below - df_at) <= 1e-9 * np.abs(df_at) + 2 * m.f_p * t * 1e-15)


@pytest.mark.parametrize("m", PRESETS)
def test_short_range_branch_is_the_eq5_parabola(m):
    t, r = m.transition_distance, 8e-6
    f_t, df_t = forces.interparticle(t, r, r, m)
    a_ps = t + df_t / (2 * m.f_p)
    f_ps = f_t + df_t**2 / (4 * m.f_p)
    a = np.linspace(-2 * r, t, 200, endpoint=False)
    f, df = forces.interparticle(a, r, r, m)
    np.testing.assert_allclose(
        f, -m.f_p * (a - a_ps) ** 2 + f_ps, rtol=1e-9, atol=1e-9 * abs(df_t) * t
    )
    np.testing.assert_allclose(df, -2 * m.f_p * (a - a_ps), rtol=1e-9, atol=1e-9 * abs(df_t))


def test_equilibrium_distance_3d_does_not_depend_on_radii():
    m = materials.cement_paste()
    radii = np.geomspace(1e-7, 1e-4, 13)
    f = law_3d(m.equilibrium_distance_3d, radii, m)
    assert np.all(np.abs(f) < 1e-10 * law_3d(2 * m.equilibrium_distance_3d, radii, m))


def check_slope(m, r1, r2, a):
    h = 1e-3 * m.debye_length
    f, df = forces.interparticle(a, r1, r2, m)
    fp, _ = forces.interparticle(a + h, r1, r2, m)
    fm, _ = forces.interparticle(a - h, r1, r2, m)
    fd = (fp - fm) / (2 * h)
    kinks = [m.transition_distance, m.cutoff - m.cutoff_taper, m.cutoff]
    away = np.all([np.abs(a - k) > 2 * h for k in kinks], axis=0)
    floor = 1e-6 * abs(float(forces.interparticle(0.5 * m.transition_distance, r1, r2, m)[1]))
    assert np.all(np.abs(df - fd)[away] <= 1e-5 * np.maximum(np.abs(df), floor)[away])


@pytest.mark.parametrize(
    "m",
    PRESETS
    + [
        materials.fly_ash(mapping="shift"),
        materials.fly_ash(cutoff_taper=2 * um),
        materials.cement_paste(f_p=1e9),
    ],
)
def test_slope_matches_finite_differences_including_overlap(m):
    for r in [1e-6, 1e-5, 5e-5]:
        check_slope(m, r, 0.7 * r, np.linspace(-2 * r, 1.2 * m.cutoff, 3001))


@settings(max_examples=60, deadline=None)
@given(
    r1=st.floats(1e-6, 5e-5), r2=st.floats(1e-6, 5e-5), t=st.floats(-1.0, 1.3), shift=st.booleans()
)
def test_random_pairs_are_finite_with_consistent_slope(r1, r2, t, shift):
    m = materials.fly_ash(mapping="shift" if shift else "scale")
    a = t * (r1 + r2) if t < 0 else t * m.cutoff
    f, df = forces.interparticle(a, r1, r2, m)
    assert np.isfinite(f) and np.isfinite(df)
    check_slope(m, r1, r2, np.array([a]))


@pytest.mark.parametrize("m", PRESETS + [materials.fly_ash(cutoff_taper=3 * um)])
def test_potential_derivative_is_the_force(m):
    r = 1e-5
    h = 1e-3 * m.debye_length
    a = np.linspace(-r, 1.1 * m.cutoff, 801)
    kinks = [m.transition_distance, m.cutoff - m.cutoff_taper, m.cutoff]
    away = np.all([np.abs(a - k) > 2 * h for k in kinks], axis=0)
    du = (forces.potential(a + h, r, r, m) - forces.potential(a - h, r, r, m)) / (2 * h)
    f, df = forces.interparticle(a, r, r, m)
    tol = 1e-5 * np.maximum(
        np.abs(f), float(forces.interparticle(m.transition_distance, r, r, m)[1]) * h
    )
    assert np.all(np.abs(du - f)[away] <= tol[away])
    assert float(forces.potential(m.cutoff, r, r, m)) == 0.0


def test_newtons_third_law_for_pairs_and_faces():
    m = materials.cement_paste()
    a = np.linspace(-3 * um, 6 * um, 101)
    f12, d12 = forces.interparticle(a, 3.1e-6, 1.7e-5, m)
    f21, d21 = forces.interparticle(a, 1.7e-5, 3.1e-6, m)
    assert np.array_equal(f12, f21) and np.array_equal(d12, d21)
    ff, df = forces.face(a, 3.1e-6, m)
    fp, dp = forces.interparticle(a, 3.1e-6, 3.1e6, m)  # a partner a million times larger
    np.testing.assert_allclose(ff, fp, rtol=1e-6, atol=1e-30)
    np.testing.assert_allclose(df, dp, rtol=1e-6, atol=1e-30)
    # the face law is the pair law with R = 2 r: equal to two particles of radius 2 r
    fe, _ = forces.interparticle(a, 6.2e-6, 6.2e-6, m)
    np.testing.assert_allclose(ff, fe, rtol=1e-14)


def test_zero_at_and_beyond_the_cutoff_and_taper_is_continuous():
    m = materials.fly_ash()
    f, df = forces.interparticle([m.cutoff, 2 * m.cutoff, 1.0], 1e-5, 1e-5, m)
    assert np.all(f == 0) and np.all(df == 0)
    assert float(forces.interparticle(np.nextafter(m.cutoff, 0), 1e-5, 1e-5, m)[0]) > 0
    soft = materials.fly_ash(cutoff_taper=2 * um)
    f, _ = forces.interparticle(np.nextafter(soft.cutoff, 0), 1e-5, 1e-5, soft)
    assert abs(float(f)) < 1e-20
    a = np.linspace(-1 * um, soft.cutoff - soft.cutoff_taper, 50)
    assert np.array_equal(
        forces.interparticle(a, 1e-5, 1e-5, soft)[0], forces.interparticle(a, 1e-5, 1e-5, m)[0]
    )


def test_overlap_and_coincident_centres_are_finite_and_repulsive():
    m = materials.fly_ash()
    r1, r2 = 2e-6, 3.2e-5
    a = np.linspace(-(r1 + r2), m.transition_distance, 500)
    f, df = forces.interparticle(a, r1, r2, m)
    assert np.all(np.isfinite(f)) and np.all(np.diff(f) > 0) and np.all(df > 0)
    assert f[0] < 0


def test_broadcasting_shapes_and_scalars():
    m = materials.fly_ash()
    a = np.linspace(0, 5e-6, 7).reshape(7, 1)
    r2 = np.array([1e-6, 2e-6, 4e-6])
    f, df = forces.interparticle(a, 1e-5, r2, m)
    assert f.shape == df.shape == (7, 3)
    for j in range(3):
        fj, dfj = forces.interparticle(a[:, 0], 1e-5, r2[j], m)
        assert np.array_equal(f[:, j], fj) and np.array_equal(df[:, j], dfj)
    scalar, _ = forces.interparticle(1e-6, 1e-5, 1e-5, m)
    assert scalar.shape == ()
    assert forces.vdw([[1e-8]], 1e-6, 1e-6, m).shape == (1, 1)
    assert forces.face(np.zeros((2, 2)), 1e-6, m)[0].shape == (2, 2)
    assert forces.interparticle(np.array([]), 1e-6, 1e-6, m)[0].shape == (0,)


@pytest.mark.parametrize(
    "call, message",
    [
        (
            lambda m: forces.interparticle(1e-6, -1e-6, 1e-6, m),
            "r1: must be finite and > 0 m, got -0.000001",
        ),
        (
            lambda m: forces.interparticle(1e-6, 1e-6, [1e-6, 0.0], m),
            "r2: must be finite and > 0 m, got 0 at index 1",
        ),
        (lambda m: forces.interparticle(np.nan, 1e-6, 1e-6, m), "a: must be finite m, got NaN"),
        (lambda m: forces.interparticle(np.inf, 1e-6, 1e-6, m), "a: must be finite m, got inf"),
        (lambda m: forces.face(1e-6, np.nan, m), "r: must be finite and > 0 m"),
        (
            lambda m: forces.vdw(0.0, 1e-6, 1e-6, m),
            "a: must be finite and > 0 m (the physical 3D terms",
        ),
        (lambda m: forces.electrostatic(-1e-9, 1e-6, 1e-6, m), "a: must be finite and > 0 m"),
        (lambda m: forces.potential(1e-6, 1e-6, -2.0, m), "r2: must be finite and > 0 m"),
        (
            lambda m: forces.interparticle([1e-6, 2e-6], 1e-6, [1e-6, 1e-6, 1e-6], m),
            "a: shapes do not broadcast",
        ),
    ],
)
def test_bad_arrays_raise_value_error_naming_the_argument(call, message):
    with pytest.raises(ValueError) as info:
        call(materials.fly_ash())
    assert message in str(info.value)


def test_wrong_types_raise_type_error():
    m = materials.fly_ash()
    with pytest.raises(TypeError, match="material: expected a drysusp.Material"):
        forces.interparticle(1e-6, 1e-6, 1e-6, {"hamaker": 1e-20})
    with pytest.raises(TypeError, match="a: expected real numbers"):
        forces.interparticle("far", 1e-6, 1e-6, m)
    with pytest.raises(TypeError, match="a: expected a contiguous float64 array"):
        drysusp._core.interparticle_force(np.zeros(4)[::2], np.ones(2), np.ones(2), m)


def test_force_law_plot_like_fig6():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.axes import Axes

    m = materials.fly_ash()
    ax = drysusp.plot.force_law(m)
    assert isinstance(ax, Axes)
    labels = [line.get_label() for line in ax.get_lines()]
    assert any(label.startswith("parabola") for label in labels)
    assert any(label.startswith("equilibrium distance 1.5") for label in labels)
    parabola = next(line for line in ax.get_lines() if line.get_label().startswith("parabola"))
    assert np.max(parabola.get_xdata()) == pytest.approx(m.transition_distance * 1e6, abs=0)
    assert np.all(np.diff(parabola.get_ydata()) > 0)
    fig, own = plt.subplots()
    assert (
        drysusp.plot.force_law(
            materials.cement_paste(transition_distance=1.6 * um), ax=own, symlog=False
        )
        is own
    )
    with pytest.raises(ValueError, match="radius: must be a finite value > 0 m"):
        drysusp.plot.force_law(m, radius=-1.0)
    plt.close("all")


@pytest.mark.parametrize(
    "m",
    PRESETS + [materials.fly_ash(mapping="shift"), materials.fly_ash(cutoff_taper=2 * um)],
    ids=["fly_ash", "cement_paste", "shift", "taper"],
)
def test_the_table_evaluation_is_within_1e_12_of_the_law_s_terms(m):
    # The terms are computed here from Eqs. 2 and 3 at the mapped 3D gap, so the bound is checked
    # against an independent reference, not against the core's closed form.
    table = m.replace(force_evaluation="table")
    a = np.linspace(m.transition_distance, m.cutoff - m.cutoff_taper, 20_001)[:-1]
    r1, r2 = 4 * um, 11 * um
    a03, a02 = m.equilibrium_distance_3d, m.equilibrium_distance
    b = a * a03 / a02 if m.mapping == "scale" else a - (a02 - a03)
    terms = np.abs(eq2_reference(b, r1, r2, m)) + np.abs(eq3_reference(b, r1, r2, m))
    exact, _ = forces.interparticle(a, r1, r2, m)
    tabled, _ = forces.interparticle(a, r1, r2, table)
    assert np.max(np.abs(tabled - exact) / terms) < 2e-12
    # the parabola below meets the table's value at the transition: no jump at a_t
    below = np.nextafter(m.transition_distance, 0.0)
    f_below, _ = forces.interparticle([below], r1, r2, table)
    f_at, _ = forces.interparticle([m.transition_distance], r1, r2, table)
    assert abs(f_below[0] - f_at[0]) < 1e-12 * terms[0]
