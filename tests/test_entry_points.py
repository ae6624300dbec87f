"""Documented entry points at their defaults (issue 32): how a run ended is the first line of
the summary, a relaxation that did not converge is loud (a warning and a summary line), and the
scene's metadata records the relaxation's outcome."""

import copy

import pytest

import drysusp as ds
from drysusp import cli, kPa


def _unrelaxed_scene():
    spec = ds.Specimen.generate(0.2e-3, 0.1e-3, "4-32", 0.5, 25e-6, 1)
    return ds.Scene.drying(
        spec,
        ds.materials.fly_ash(),
        drying=ds.Drying(p_max=10 * kPa, record_at=[0]),
        relaxation=ds.Relaxation(max_steps=300),
    )


def test_an_unconverged_relaxation_warns_and_heads_the_summary():
    with pytest.warns(UserWarning, match="relaxation: not converged .* relaxation.max_steps"):
        run = _unrelaxed_scene().run(progress=False)
    assert run.metadata["relaxation"]["outcome"] == "step_limit"
    lines = cli.summary(run).splitlines()
    assert lines[0].startswith("ended: reached p_max at 10.00 kPa after ")
    assert lines[1].startswith("WARNING relaxation: not converged (step_limit after 300 steps")
    # An interrupted or failed run says so in the same place.
    for status, words in (("interrupted", "ended: interrupted at"), ("failed", "ended: error at")):
        other = copy.copy(run)
        other.metadata = {**run.metadata, "status": status}
        assert cli.summary(other).splitlines()[0].startswith(words), status


def test_a_converged_run_has_no_warning_line():
    spec = ds.Specimen.generate(0.2e-3, 0.1e-3, "4-32", 0.5, 25e-6, 1)
    run = ds.Scene.drying(
        spec, ds.materials.fly_ash(), drying=ds.Drying(p_max=10 * kPa, record_at=[0])
    ).run(progress=False)
    assert run.metadata["relaxation"]["outcome"] == "converged"
    lines = cli.summary(run).splitlines()
    assert lines[0].startswith("ended: reached p_max")
    assert not any(line.startswith("WARNING") for line in lines)


def test_simulation_at_its_defaults_keeps_a_generated_specimen_in_the_mold():
    """The default damping "auto": the paper's 1e5 1/s threw 138 of a generated 0.6 mm x 0.2 mm
    specimen's particles above the rim within 5000 steps; the safe damping the ejection estimate
    names (8.1e5 1/s here) keeps them all in."""
    import warnings

    import numpy as np

    spec = ds.Specimen.generate(0.6e-3, 0.2e-3, "4-32", 0.5, 50e-6, 1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ds.EjectionWarning)
        sim = ds.Simulation(spec, ds.materials.fly_ash())
    assert sim.damping > ds.simulation.PAPER_DAMPING
    sim.step(5000)
    assert int(np.sum(sim.positions[:, 1] > spec.height)) == 0
    with pytest.warns(ds.EjectionWarning, match="damping"):
        paper = ds.Simulation(spec, ds.materials.fly_ash(), damping=1e5)
    assert paper.damping == 1e5
    # A specimen without stored contact energy runs at the paper's damping.
    apart = ds.Specimen.generate(0.3e-3, 0.1e-3, "4-32", 0.3, 25e-6, 1, min_gap=2e-6)
    assert ds.Simulation(apart, ds.materials.fly_ash()).damping == ds.simulation.PAPER_DAMPING
