"""The one plot module: its conventions (``ax=None`` -> Axes, figure-level ``fig=None`` ->
Figure), drawings of a hand-made snapshot, the old ``plotting`` name, and no backend switching
in library code."""

from __future__ import annotations

import inspect
import pathlib

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.collections import EllipseCollection, LineCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import drysusp  # noqa: E402
from drysusp import plot  # noqa: E402

FIGURE_LEVEL = {
    "arrangement_panels",
    "ensemble_events",
    "accuracy_pareto",
    "crack_panels",
    "verdict_table",
}


def snapshot(pressure: float = 20e3) -> dict[str, np.ndarray]:
    w, h = 0.2e-3, 0.1e-3
    return {
        "width": np.float64(w),
        "height": np.float64(h),
        "pressure": np.float64(pressure),
        "positions": np.array([[0.05e-3, 0.05e-3], [0.12e-3, 0.05e-3]]),
        "radii": np.array([20e-6, 15e-6]),
        "front_line_0": np.array(
            [[0.0, 0.09e-3], [0.2e-3, 0.09e-3], [0.2e-3, 0.1e-3], [0.0, 0.1e-3]]
        ),
        "menisci": np.array([[0.085e-3, 0.09e-3, 30e-6, 3.5, 5.9]]),
        "dry_arcs": np.array([[0.5, 2.5]]),
        "dry_arc_particles": np.array([0]),
    }


def test_every_function_takes_ax_or_fig_none():
    for name in plot.__all__:
        params = inspect.signature(getattr(plot, name)).parameters
        key = "fig" if name in FIGURE_LEVEL else "ax"
        assert key in params, name
        if name != "draw_arrangement":  # ax comes first there, None allowed
            assert params[key].default is None, name
        assert ("ax" if key == "fig" else "fig") not in params, name


def test_arrangement_draws_into_a_new_or_a_given_axes():
    ax = plot.arrangement(snapshot())
    assert isinstance(ax, Axes)
    assert any(isinstance(c, EllipseCollection) for c in ax.collections)
    assert sum(isinstance(c, LineCollection) for c in ax.collections) == 2  # menisci, dry arcs
    assert ax.get_title() == "p = 20 kPa"
    fig, own = plt.subplots()
    assert plot.arrangement(snapshot(), ax=own) is own
    assert plot.draw_arrangement(None, 0.2e-3, 0.1e-3, [[1e-4, 5e-5]], [1e-5]).figure is not None
    plt.close("all")


def test_figure_level_helpers_return_the_figure():
    fig = plot.arrangement_panels([snapshot(0.0), snapshot(30e3)])
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    own = plt.figure()
    assert plot.arrangement_panels([snapshot()], fig=own) is own
    with pytest.raises(ValueError, match="snapshots"):
        plot.arrangement_panels([])
    plt.close("all")


def test_the_former_plotting_module_is_the_plot_module():
    import importlib
    import sys

    sys.modules.pop("drysusp.plotting", None)
    with pytest.warns(DeprecationWarning, match="drysusp.plot"):
        plotting = importlib.import_module("drysusp.plotting")

    assert plotting.draw_arrangement is plot.draw_arrangement
    assert plotting.arrangement is plot.arrangement
    assert drysusp.results.plot_curves.__module__ == "drysusp.results"  # a thin wrapper


def test_only_the_command_line_picks_the_backend():
    root = pathlib.Path(drysusp.__file__).parent
    switching = sorted(
        str(p.relative_to(root))
        for p in root.rglob("*.py")
        if "matplotlib.use(" in p.read_text(encoding="utf-8")
    )
    assert switching == ["cli.py"]


def test_specimen_plot_draws_every_particle_in_mm_through_the_plot_module():
    spec = drysusp.Specimen.generate(0.2e-3, 0.1e-3, "4-32", 0.45, 25e-6, 1)
    ax = spec.plot()
    (discs,) = [c for c in ax.collections if isinstance(c, EllipseCollection)]
    assert len(discs.get_offsets()) == len(spec)
    assert np.allclose(discs.get_offsets(), spec.positions * 1e3)
    given = plt.subplots()[1]
    assert plot.specimen(spec.positions, spec.radii, spec.width, spec.height, ax=given) is given
    plt.close("all")
