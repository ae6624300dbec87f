"""The inter-particle force law (paper section 2.2, Eqs. 2-5), evaluated in the Rust core.

Units: gaps ``a`` and radii in m, forces in N, ``dforce_da`` in N/m, energies in J.
Sign convention: **positive force = attraction**; the gap ``a`` is the surface distance
(negative = overlap). Every function accepts scalars or numpy arrays that broadcast against each
other; the whole broadcast array is evaluated in one call into the core.

- :func:`vdw`, :func:`electrostatic`: the physical 3D terms (Eqs. 2 and 3) at a physical gap
  ``a > 0``.
- :func:`interparticle`: the 2D model law of the simulation (Eq. 4 mapped to the 2D equilibrium
  distance, the parabola of Eq. 5 below the transition point, zero beyond the cutoff).
- :func:`face`: the same law between a particle and a mold face (R = 2 r).
- :func:`potential`: the energy of the 2D pair law, dU/da = force, U = 0 beyond the cutoff.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from ._core import Material

__all__ = ["vdw", "electrostatic", "interparticle", "face", "potential"]

FloatArray = NDArray[np.float64]


def _as_float_arrays(
    names: tuple[str, ...], values: tuple[ArrayLike, ...]
) -> tuple[FloatArray, ...]:
    arrays = []
    for name, value in zip(names, values):
        try:
            array = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise TypeError(
                f"{name}: expected real numbers (m), got {type(value).__name__}"
            ) from exc
        arrays.append(array)
    try:
        return tuple(np.broadcast_arrays(*arrays))
    except ValueError as exc:
        shapes = ", ".join(f"{n} {a.shape}" for n, a in zip(names, arrays))
        raise ValueError(f"{names[0]}: shapes do not broadcast: {shapes}") from exc


def _check_material(material: object) -> Material:
    if not isinstance(material, Material):
        raise TypeError(
            f"material: expected a drysusp.Material (e.g. drysusp.materials.fly_ash()), "
            f"got {type(material).__name__}"
        )
    return material


def _call(
    core: Callable[..., object],
    names: tuple[str, ...],
    values: tuple[ArrayLike, ...],
    material: object,
) -> tuple[FloatArray, ...]:
    """Broadcast, flatten, one core call, reshape back (0-d arrays for scalar input)."""
    checked = _check_material(material)
    arrays = _as_float_arrays(names, values)
    shape = arrays[0].shape
    flat = [np.ascontiguousarray(a.ravel()) for a in arrays]
    result = core(*flat, checked)
    outputs = result if isinstance(result, tuple) else (result,)
    return tuple(np.asarray(o).reshape(shape) for o in outputs)


def vdw(a: ArrayLike, r1: ArrayLike, r2: ArrayLike, material: Material) -> FloatArray:
    """Eq. 2: van der Waals attraction A_H R / (12 a^2), N (positive), R = 2 r1 r2 / (r1 + r2).

    ``a``: physical (3D) surface gap, m, > 0; ``r1``, ``r2``: radii, m, > 0.
    """
    return _call(_core.vdw_force, ("a", "r1", "r2"), (a, r1, r2), material)[0]


def electrostatic(a: ArrayLike, r1: ArrayLike, r2: ArrayLike, material: Material) -> FloatArray:
    """Eq. 3: double-layer repulsion, N (negative):
    -2 pi eps0 eps_r zeta^2 R / delta * exp(-a/delta) / (1 + exp(-a/delta)).

    ``a``: physical (3D) surface gap, m, > 0; ``r1``, ``r2``: radii, m, > 0.
    """
    return _call(_core.electrostatic_force, ("a", "r1", "r2"), (a, r1, r2), material)[0]


def interparticle(
    a: ArrayLike, r1: ArrayLike, r2: ArrayLike, material: Material
) -> tuple[FloatArray, FloatArray]:
    """The 2D model law between two particles: ``(force, dforce_da)`` in N and N/m.

    ``a``: 2D surface gap, m (negative = overlap, any finite value); ``r1``, ``r2``: radii, m, > 0.
    Zero force at ``material.equilibrium_distance``; parabola (Eq. 5) below
    ``material.transition_distance``; zero at and beyond ``material.cutoff``.
    """
    force, slope = _call(_core.interparticle_force, ("a", "r1", "r2"), (a, r1, r2), material)
    return force, slope


def face(a: ArrayLike, r: ArrayLike, material: Material) -> tuple[FloatArray, FloatArray]:
    """The 2D law between a particle of radius ``r`` (m) and a mold face at gap ``a`` (m), with
    R = 2 r (the sphere-plane limit): ``(force, dforce_da)`` in N and N/m."""
    force, slope = _call(_core.face_force, ("a", "r"), (a, r), material)
    return force, slope


def potential(a: ArrayLike, r1: ArrayLike, r2: ArrayLike, material: Material) -> FloatArray:
    """Energy of the 2D pair law, J: dU/da = force, U = 0 at and beyond the cutoff."""
    return _call(_core.interparticle_potential, ("a", "r1", "r2"), (a, r1, r2), material)[0]
