"""The water front of a drying suspension at one capillary pressure (paper 2.1, model.md 4-5).

At capillary pressure p (Pa) the water surface is made of menisci of radius r = 2 gamma / p
between the near-surface particles. :func:`compute` builds the exact front in the Rust core and
returns a :class:`Front` with the air and water areas (m^2 per m depth), the water loss
(kg/m^2), the menisci, dry arcs, air-entry events, islands, pockets and the capillary force on
every particle (N). Solid codes in the records: a particle index >= 0, or -1 left face,
-2 right face, -3 bottom, -4 left rim corner, -5 right rim corner.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import numpy.typing as npt

from . import _core

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "Front",
    "Meniscus",
    "DryArc",
    "DrySegment",
    "EntryEvent",
    "Notch",
    "Pocket",
    "compute",
    "SOLID_NAMES",
]

#: Names of the negative solid codes.
SOLID_NAMES: dict[int, str] = {
    -1: "left face",
    -2: "right face",
    -3: "bottom",
    -4: "left rim",
    -5: "right rim",
}


class Meniscus(NamedTuple):
    """A meniscus arc: centre (m), radius (m), angles (rad, counter-clockwise), two solids."""

    centre: tuple[float, float]
    radius: float
    start_angle: float
    end_angle: float
    solids: tuple[int, int]


class DryArc(NamedTuple):
    """The part of a particle's surface in air: angles (rad, counter-clockwise from +x)."""

    particle: int
    start_angle: float
    end_angle: float


class DrySegment(NamedTuple):
    """A dry piece of a mold face from ``start`` to ``end`` (m)."""

    face: int
    start: tuple[float, float]
    end: tuple[float, float]


class EntryEvent(NamedTuple):
    """Air passed the throat between two solids at ``position`` (m) at ``pressure`` (Pa)."""

    throat: tuple[int, int]
    position: tuple[float, float]
    pressure: float


class Pocket(NamedTuple):
    """Water cut off from the bulk, held by the island ``particles``; area m^2 per m depth."""

    particles: list[int]
    water_area: float


class Notch(NamedTuple):
    """The deepest notch of the air front: ``depth`` m below the mean surface level
    ``surface_level`` m (the median of the column lows), at its lowest air point ``position`` m."""

    depth: float
    position: tuple[float, float]
    surface_level: float


class WaterBody(NamedTuple):
    """Water connected through the pores and the capillary load on its particles.

    ``touches_mold``: the body in contact with the mold (every particle not on an island), whose
    residual the mold takes; otherwise an island, whose ``net_force`` is zero to round-off under
    the "balanced" capillary forces. ``water_area`` m^2 per m depth; ``depth`` m (the depth that
    scales the 2D line loads under "balanced", None for the cap models); ``net_force`` (N, N);
    ``net_torque`` N m about the area-weighted centroid; ``load`` sum of |F| over the particles, N.
    """

    particles: list[int]
    touches_mold: bool
    water_area: float
    depth: float | None
    net_force: tuple[float, float]
    net_torque: float
    load: float

    @property
    def imbalance(self) -> float:
        """|net force| / sum |F| (0 for an unloaded body)."""
        return math.hypot(*self.net_force) / self.load if self.load > 0 else 0.0


class Front:
    """The exact water front at one pressure. Build it with :func:`compute`.

    Areas are per metre of depth (m^2), inside the mold below the rim; the water loss is per
    unit top area (kg/m^2); forces are in N (spherical particles).
    """

    def __init__(
        self,
        core: _core.FrontResult,
        positions: npt.NDArray[np.float64],
        radii: npt.NDArray[np.float64],
        film: float,
        density_water: float,
    ) -> None:
        self._core = core
        self._positions = positions
        self._radii = radii
        self.film: float = film
        """Bleeding-film thickness, m (for ``water_loss_without_film``)."""
        self.density_water: float = density_water
        """Water density, kg/m^3."""

    @property
    def pressure(self) -> float:
        """Capillary pressure p, Pa."""
        return self._core.pressure

    @property
    def gamma(self) -> float:
        """Surface tension, N/m."""
        return self._core.gamma

    @property
    def meniscus_radius(self) -> float:
        """r = 2 gamma / p, m."""
        return self._core.meniscus_radius

    @property
    def width(self) -> float:
        """Mold width, m."""
        return self._core.width

    @property
    def height(self) -> float:
        """Rim height (initial water level), m."""
        return self._core.height

    @property
    def air_area(self) -> float:
        """Air inside the mold below the rim, m^2 per m depth."""
        return self._core.air_area

    @property
    def water_area(self) -> float:
        """Water inside the mold below the rim (W H - air - solids), m^2 per m depth."""
        return self._core.water_area

    @property
    def solid_area(self) -> float:
        """Particle area below the rim, m^2 per m depth."""
        return self._core.solid_area

    @property
    def water_loss(self) -> float:
        """Water lost per unit top area, kg/m^2: rho_w x air_area / W."""
        return self._core.water_loss(self.density_water)

    @property
    def water_loss_without_film(self) -> float:
        """Water loss minus the bleeding film rho_w x film, kg/m^2."""
        return self._core.water_loss_without_film(self.density_water, self.film)

    @property
    def reached_bottom(self) -> bool:
        """Air touches the mold bottom (the end of a drying run)."""
        return self._core.reached_bottom

    @property
    def menisci(self) -> list[Meniscus]:
        """The meniscus arcs of the front."""
        arcs = self._core.menisci()
        solids = self._core.meniscus_solids()
        return [
            Meniscus(
                (float(a[0]), float(a[1])),
                float(a[2]),
                float(a[3]),
                float(a[4]),
                (int(s[0]), int(s[1])),
            )
            for a, s in zip(arcs, solids)
        ]

    @property
    def dry_arcs(self) -> list[DryArc]:
        """The dry arcs of the particles."""
        angles = self._core.dry_arcs()
        owners = self._core.dry_arc_particles()
        return [DryArc(int(i), float(a[0]), float(a[1])) for i, a in zip(owners, angles)]

    @property
    def dry_segments(self) -> list[DrySegment]:
        """Dry pieces of the mold faces."""
        seg = self._core.dry_segments()
        faces = self._core.dry_segment_faces()
        return [
            DrySegment(int(f), (float(s[0]), float(s[1])), (float(s[2]), float(s[3])))
            for f, s in zip(faces, seg)
        ]

    @property
    def forces(self) -> npt.NDArray[np.float64]:
        """Capillary force on each particle, (N, 2) array, N."""
        return self._core.forces()

    @property
    def entry_events(self) -> list[EntryEvent]:
        """Throats the air passed since the ``previous`` front (empty without one)."""
        return [EntryEvent((a, b), (x, y), p) for a, b, x, y, p in self._core.entry_events()]

    @property
    def islands(self) -> list[list[int]]:
        """Particle clusters surrounded by air (lists of particle indices)."""
        return self._core.islands()

    @property
    def pockets(self) -> list[Pocket]:
        """Water regions cut off from the bulk (held by islands)."""
        return [Pocket(p, a) for p, a in self._core.pockets()]

    @property
    def bodies(self) -> list[WaterBody]:
        """The water bodies, the one in contact with the mold first, then one per island."""
        return [
            WaterBody(p, t, a, d, (fx, fy), m, load)
            for p, t, a, d, fx, fy, m, load in self._core.bodies()
        ]

    @property
    def mold_load(self) -> tuple[float, float]:
        """The capillary load the mold takes, N: minus the net force on the body touching it."""
        fx, fy = self.bodies[0].net_force
        return (-fx, -fy)

    def next_entry_pressure(self) -> float | None:
        """For this frozen configuration, the next pressure (Pa) at which air passes a throat
        on the front (p = 4 gamma / gap of the widest closed throat), or None."""
        return self._core.next_entry_pressure()

    def air_profile(self, column: float) -> npt.NDArray[np.float64]:
        """The lowest air point (m) of each column of width ``column`` (m) across the mold; the
        rim height where air has not gone below it."""
        return self._core.air_profile(column)

    def notch(self, column: float) -> Notch:
        """The deepest notch of :meth:`air_profile` below its median, the mean surface level
        (the local breach of the paper's Fig. 4 when it is a largest diameter deep)."""
        depth, x, y, level = self._core.notch(column)
        return Notch(depth=depth, position=(x, y), surface_level=level)

    def air_boundary(self, points_per_radian: float = 20.0) -> list[npt.NDArray[np.float64]]:
        """The air region's boundary as closed polylines, (K, 2) arrays in m."""
        return self._core.air_boundary(points_per_radian)

    def plot(self, ax: Axes | None = None) -> Axes:
        """Draws particles (dark), water (grey), air and the front like the paper's Fig. 4.

        Returns the matplotlib Axes (equal aspect, axes in mm).
        """
        import matplotlib.pyplot as plt

        from .plot import draw_arrangement

        if ax is None:
            _, ax = plt.subplots(figsize=(8.0, 8.0 * self.height / self.width + 0.6))
        draw_arrangement(
            ax,
            self.width,
            self.height,
            self._positions,
            self._radii,
            self.air_boundary(),
            self._core.menisci(),
            self._core.dry_arcs(),
            self._core.dry_arc_particles(),
            title=f"p = {self.pressure / 1e3:.3g} kPa, water loss {self.water_loss:.3g} kg/m²",
        )
        return ax

    def __repr__(self) -> str:
        return (
            f"Front(pressure={self.pressure:.6g} Pa, air_area={self.air_area:.6g} m^2, "
            f"menisci={len(self._core.menisci())}, reached_bottom={self.reached_bottom})"
        )


def _array(name: str, value: Any, ndim: int) -> npt.NDArray[np.float64]:
    try:
        arr = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(
            f"{name}: expected an array of numbers (m), got {type(value).__name__}"
        ) from exc
    if ndim == 2:
        if arr.size == 0:
            arr = arr.reshape(0, 2)
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise ValueError(f"{name}: must have shape (N, 2) (m), got {arr.shape}")
    elif arr.ndim != 1:
        raise ValueError(f"{name}: must have shape (N,) (m), got {arr.shape}")
    return arr


def compute(
    specimen: Any = None,
    *,
    positions: Any = None,
    radii: Any = None,
    width: float | None = None,
    height: float | None = None,
    pressure: float,
    gamma: float = 0.07275,
    forces: str = "balanced",
    previous: Front | None = None,
    density_water: float = 1000.0,
) -> Front:
    """The exact water front at capillary pressure ``pressure`` (Pa).

    Give a specimen (any object with ``positions`` (N, 2) m, ``radii`` (N,) m, ``width`` m,
    ``height`` m and optionally ``film`` m), or the four as keywords. ``gamma`` is the surface
    tension (N/m), ``forces`` "balanced" (the 2D line loads scaled by one depth per water body,
    so every closed water body balances; default), "full" (per-arc spherical caps: pressure plus
    surface tension) or "pressure_only", ``previous`` the front of the previous evaluation (drainage only: air stays
    where it was; entry events are reported relative to it), ``density_water`` kg/m^3.
    """
    film = 0.0
    if specimen is not None:
        if any(v is not None for v in (positions, radii, width, height)):
            raise TypeError("compute: give a specimen or positions/radii/width/height, not both")
        positions, radii = specimen.positions, specimen.radii
        width, height = specimen.width, specimen.height
        film = float(getattr(specimen, "film", 0.0))
    missing = [
        n
        for n, v in (
            ("positions", positions),
            ("radii", radii),
            ("width", width),
            ("height", height),
        )
        if v is None
    ]
    if missing:
        raise TypeError(f"compute: missing {', '.join(missing)} (or give a specimen)")
    if previous is not None and not isinstance(previous, Front):
        raise TypeError(
            f"previous: expected a drysusp.front.Front or None, got {type(previous).__name__}"
        )
    if not isinstance(forces, str):
        raise TypeError(
            f'forces: expected "balanced", "full" or "pressure_only", got {type(forces).__name__}'
        )
    for name, val in (
        ("width", width),
        ("height", height),
        ("pressure", pressure),
        ("gamma", gamma),
        ("density_water", density_water),
    ):
        if isinstance(val, bool) or not isinstance(val, (int, float, np.floating, np.integer)):
            raise TypeError(f"{name}: expected a number, got {type(val).__name__}")
    if not (np.isfinite(density_water) and density_water > 0):
        raise ValueError(f"density_water: must be a finite value > 0 kg/m^3, got {density_water}")
    if not (np.isfinite(film) and film >= 0):
        raise ValueError(f"film: must be a finite value >= 0 m, got {film}")
    pos = _array("positions", positions, 2)
    rad = _array("radii", radii, 1)
    core = _core.front_compute(
        pos,
        rad,
        float(width),
        float(height),
        float(pressure),
        float(gamma),  # type: ignore[arg-type]
        forces,
        None if previous is None else previous._core,
    )
    return Front(core, pos, rad, film, float(density_water))
