#!/usr/bin/env bash
# Installs LAMMPS for benches/vs_lammps.py into the Python environment that runs it (default:
# the `python3` on PATH, or PYTHON=...): the PyPI wheel (2025.7.22 when this was written) and
# MPICH's wheel, which provides the libmpi.so.12 the LAMMPS wheel links (vs_lammps.py loads it
# from <prefix>/lib, so no LD_LIBRARY_PATH is needed). Then checks that LAMMPS loads and has the
# GRANULAR package (gran/hooke, wall/gran) and pair_style table.
#
#   bash benches/setup_lammps.sh                 # then: python benches/vs_lammps.py --table
#   PYTHON=.venv/bin/python bash benches/setup_lammps.sh
set -euo pipefail
python="${PYTHON:-python3}"
"$python" -m pip install --quiet lammps mpich
"$python" - <<'PY'
import ctypes, sys
from pathlib import Path
lib = Path(sys.prefix) / "lib" / "libmpi.so.12"
if lib.exists():
    ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
import lammps
lmp = lammps.lammps(cmdargs=["-screen", "none", "-log", "none"])
assert "GRANULAR" in lmp.installed_packages, "this LAMMPS build has no GRANULAR package"
assert lmp.has_style("pair", "table"), "this LAMMPS build has no pair_style table"
print(f"LAMMPS {lmp.version()} ready (GRANULAR, pair_style table)")
lmp.close()
PY
