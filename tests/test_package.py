"""The installed package: import, version, error mapping, command line."""

import pathlib
import subprocess
import sys

import pytest

import drysusp


def test_imports_the_installed_wheel_not_the_source_tree():
    path = pathlib.Path(drysusp.__file__).resolve()
    assert "site-packages" in path.parts, path


@pytest.mark.skipif(sys.platform == "win32", reason="the extension is _core.pyd there")
def test_core_is_the_stable_abi_build():
    # One wheel for every CPython >= 3.10 (pyo3's abi3-py310, Cargo.toml): the extension is
    # _core.abi3.so, not _core.cpython-3XY-....so.
    assert pathlib.Path(drysusp._core.__file__).name == "_core.abi3.so"


def test_version_matches_the_compiled_core():
    assert drysusp.__version__ == drysusp._core.__version__
    assert drysusp.__version__.count(".") == 2


def test_core_built_in_release_profile():
    assert drysusp._core.build_profile == "release"


def test_bad_input_raises_value_error_with_the_parameter_name():
    with pytest.raises(ValueError, match="parameter: deliberately bad value"):
        drysusp._core._raise_error("invalid")


def test_numerical_failure_raises_simulation_error():
    with pytest.raises(drysusp.SimulationError, match="velocity failed at particle 3 in step 7"):
        drysusp._core._raise_error("simulation")
    assert issubclass(drysusp.SimulationError, RuntimeError)


def test_interruption_raises_keyboard_interrupt():
    with pytest.raises(KeyboardInterrupt):
        drysusp._core._raise_error("interrupted")


def test_cli_version_and_help():
    out = subprocess.run(
        [sys.executable, "-m", "drysusp", "--version"], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == f"drysusp {drysusp.__version__}"
    out = subprocess.run(
        [sys.executable, "-m", "drysusp", "--help"], capture_output=True, text=True, check=True
    )
    assert "usage: drysusp" in out.stdout
