"""Material parameter sets (SI units): the paper's fly-ash suspension and a plastic cement paste.

Every parameter can be overridden by name, e.g. ``fly_ash(equilibrium_distance=3.0 * um)``.
Units: hamaker J, zeta V, electrolyte_concentration mol/m^3 (1 mol/L = 1000 mol/m^3),
permittivity and valence dimensionless, temperature K, densities kg/m^3, surface_tension N/m,
gravity m/s^2, f_p N/m^2, equilibrium_distance / transition_distance / cutoff / cutoff_taper m,
mapping "scale" (default) or "shift", force_evaluation "exact" (default, the closed form of
Eqs. 2-4) or "table" (a piecewise polynomial of the law, within 1e-12 of its terms), friction
(Coulomb's mu, dimensionless; 0, the paper's model, by default) and tangential_stiffness_ratio
(k_t / k_n, dimensionless; 2/7), mold_faces "attracting" (default: the faces act with the
particles' law at R = 2 r) or "oiled" (a release agent: the faces only repel). Derived, read-only: debye_length and equilibrium_distance_3d
(m). Formulas and sources: docs/forces.md.
"""

from __future__ import annotations

from ._core import Material

__all__ = ["Material", "fly_ash", "cement_paste"]


def fly_ash(**overrides: object) -> Material:
    """The paper's standard material: a fly-ash suspension (model.md section 3)."""
    return Material.preset("fly_ash", **overrides)


def cement_paste(**overrides: object) -> Material:
    """Plastic cement paste (model.md section 3)."""
    return Material.preset("cement_paste", **overrides)
