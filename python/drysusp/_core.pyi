# Typed stubs for the compiled extension drysusp._core (checked with mypy.stubtest in CI).
# One section per concern; keep each section's names in the order of its binding file.

__version__: str
build_profile: str

class SimulationError(RuntimeError): ...

def _raise_error(kind: str) -> None: ...

# --- material and forces (rust/python/material.rs) ---

# --- specimen (rust/python/specimen.rs) ---

# --- front (rust/python/front.rs) ---

# --- simulation (rust/python/simulation.rs) ---
