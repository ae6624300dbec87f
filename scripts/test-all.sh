#!/usr/bin/env bash
# Every test, the way a new user runs them: build the release wheel with maturin, install it into
# a fresh virtual environment with the test and docs extras, run the Rust tests, compile the
# benches, check the typed stubs against the compiled module, build the API reference (warnings
# fail), and run pytest against the installed wheel. The lints come first: formatting and clippy
# on the Rust (with and without the binding), ruff on the Python.
set -euo pipefail
cd "$(dirname "$0")/.."

venv="${DRYSUSP_TEST_VENV:-.venv-test}"
python3 -m venv --clear "$venv"
"$venv/bin/python" -m pip install --quiet "maturin>=1.9,<2.0" "ruff>=0.6,<1"

cargo fmt --check
PYO3_PYTHON="$(realpath -s "$venv/bin/python")" cargo clippy --release --all-targets --features python -- -D warnings
cargo clippy --release --all-targets -- -D warnings
"$venv/bin/ruff" check python tests benches scripts
"$venv/bin/ruff" format --check python tests benches scripts
# No Rust function outside the tests over 100 lines (docs/architecture.md).
"$venv/bin/python" scripts/long_fns.py --limit 100

rm -rf dist
"$venv/bin/maturin" build --release --out dist --interpreter "$venv/bin/python"
wheel="$(ls dist/drysusp-*.whl | head -n 1)"
"$venv/bin/python" -m pip install --quiet "${wheel}[test,docs]"

cargo test --release
cargo bench --no-run

"$venv/bin/python" -m mypy.stubtest drysusp._core

# The API reference from the docstrings of the installed package; any warning fails.
"$venv/bin/python" -m sphinx -W -E -q -b html docs/api build/api

# pytest from the repository root imports the installed package: the source lives in python/.
rc=0
"$venv/bin/python" -m pytest tests "$@" || rc=$?
if [ "$rc" -eq 5 ]; then
    echo "pytest collected no tests: that is a failure of the test set-up" >&2
    exit 1
fi
exit "$rc"
