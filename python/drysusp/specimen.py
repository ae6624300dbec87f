"""Specimens: particle arrangements in the mold, generated or built from arrays, saved as ``.npz``.

All lengths are in metres (use ``drysusp.um`` / ``drysusp.mm``). The mold interior is
``0 <= x <= width``, ``y >= 0`` with y up; the initial water level (the rim) is at ``y = height``,
which includes the bleeding film. Generation is in the Rust core (``drysusp._core``); this module
converts and validates arrays, stores files and draws pictures.
"""

from __future__ import annotations

import json
import os
import tempfile
from typing import TYPE_CHECKING, Any, Union

import numpy as np
import numpy.typing as npt

from . import _core
from ._core import PSD

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["PSD", "Specimen"]

#: Marks a drysusp specimen file and its layout version.
FILE_FORMAT = "drysusp.specimen/1"

#: Generator defaults (documented in docs/specimen.md).
DEFAULT_MIN_GAP = 0.0
DEFAULT_MAX_SHIFTS = 16
DEFAULT_MAX_ATTEMPTS = 20000

PathLike = Union[str, "os.PathLike[str]"]


def _as_float_array(name: str, value: Any, ndim: int) -> npt.NDArray[np.float64]:
    """``value`` as a C-contiguous float64 array of ``ndim`` dimensions.

    Integers and narrower floats convert exactly; bool, complex, object and string data are
    refused with ``TypeError``; wrong shapes and non-finite values with ``ValueError``.
    """
    array = np.asarray(value)
    if array.dtype == np.bool_ or not (
        np.issubdtype(array.dtype, np.integer) or np.issubdtype(array.dtype, np.floating)
    ):
        raise TypeError(f"{name}: expected real numbers (int or float), got dtype {array.dtype}")
    if array.ndim != ndim:
        want = "(N, 2)" if ndim == 2 else "(N,)"
        raise ValueError(f"{name}: must have shape {want}, got {array.shape}")
    converted = np.ascontiguousarray(array, dtype=np.float64)
    if not np.all(np.isfinite(converted)):
        bad = int(
            np.flatnonzero(~np.isfinite(converted).reshape(converted.shape[0], -1).all(axis=1))[0]
        )
        raise ValueError(f"{name}: values must be finite (m); entry {bad} is not")
    return converted


class Specimen:
    """A particle arrangement in the mold (SI units: metres).

    Build one with :meth:`generate` (the paper's stochastic-heuristic algorithm), with
    :meth:`from_arrays` (an exact configuration) or with :meth:`load`.

    Attributes: ``positions`` (N x 2 float64 centres, m), ``radii`` (N float64, m), ``width`` (m),
    ``height`` (m, the rim = initial water level, film included), ``film`` (m), ``seed`` (int or
    None), ``psd`` (the size distribution used, or None), ``content`` (achieved particle area
    fraction of width x height), ``parameters`` (the generator's inputs, for a rerun) and ``core``
    (the compiled ``drysusp._core.Specimen``, for passing to the simulation core).
    """

    __slots__ = ("_core", "_psd", "_parameters")

    def __init__(
        self, core: _core.Specimen, psd: PSD | None = None, parameters: dict[str, Any] | None = None
    ):
        if not isinstance(core, _core.Specimen):
            raise TypeError(
                "core: expected a drysusp._core.Specimen; use Specimen.generate or Specimen.from_arrays"
            )
        self._core = core
        self._psd = psd
        self._parameters: dict[str, Any] = dict(parameters or {})

    # --- construction ---------------------------------------------------------------------

    @classmethod
    def generate(
        cls,
        width: float,
        height: float,
        psd: str | PSD,
        content: float,
        film: float,
        seed: int,
        *,
        min_gap: float = DEFAULT_MIN_GAP,
        max_shifts: int = DEFAULT_MAX_SHIFTS,
        max_attempts: int = DEFAULT_MAX_ATTEMPTS,
    ) -> Specimen:
        """Generates a specimen by the stochastic-heuristic algorithm of the paper (section 2.1).

        Args:
            width: mold width W, m.
            height: initial water level H (the rim), m; includes the film.
            psd: a Table 2 preset ("2-64", "2-32", "4-32") or a :class:`PSD`.
            content: particle area / (W x H), in (0, 1); 0.5 in the paper.
            film: bleeding film, m: no particle top above H - film (50 µm for H = 0.2 mm).
            seed: integer in [0, 2**64 - 1]; the same inputs and seed give the same specimen.
            min_gap: smallest surface gap between particles and to the faces, m (default 0).
            max_shifts: linear shifts from one random position before a new one is drawn.
            max_attempts: random positions per particle before giving up (``ValueError``).
        """
        psd_object = PSD.preset(psd) if isinstance(psd, str) else psd
        if not isinstance(psd_object, PSD):
            raise TypeError('psd: expected a preset name ("2-64", "2-32", "4-32") or a drysusp.PSD')
        core = _core.Specimen.generate(
            width,
            height,
            psd_object,
            content,
            film,
            seed,
            min_gap=min_gap,
            max_shifts=max_shifts,
            max_attempts=max_attempts,
        )
        parameters = {
            "content": float(content),
            "min_gap": float(min_gap),
            "max_shifts": int(max_shifts),
            "max_attempts": int(max_attempts),
        }
        return cls(core, psd_object, parameters)

    @classmethod
    def from_arrays(
        cls,
        positions: npt.ArrayLike,
        radii: npt.ArrayLike,
        width: float,
        height: float,
        film: float = 0.0,
    ) -> Specimen:
        """An exact configuration: centres ``positions`` (N x 2) and ``radii`` (N), m.

        Integer and float32 input converts to float64. Values must be finite, radii > 0 m, and
        every particle inside the mold: 0 <= x - r, x + r <= width, 0 <= y - r, y + r <= height
        (m). Overlapping particles are allowed.
        """
        return cls._build(positions, radii, width, height, film, None, None, {})

    @classmethod
    def _build(
        cls,
        positions: npt.ArrayLike,
        radii: npt.ArrayLike,
        width: float,
        height: float,
        film: float,
        seed: int | None,
        psd: PSD | None,
        parameters: dict[str, Any],
    ) -> Specimen:
        p = _as_float_array("positions", positions, 2)
        r = _as_float_array("radii", radii, 1)
        if p.shape[1] != 2:
            raise ValueError(f"positions: must have shape (N, 2), got {p.shape}")
        if p.shape[0] != r.shape[0]:
            raise ValueError(
                f"radii: needs one radius per position: {p.shape[0]} positions, {r.shape[0]} radii"
            )
        core = _core.Specimen.from_arrays(p, r, width, height, film=film, seed=seed)
        return cls(core, psd, parameters)

    # --- attributes -----------------------------------------------------------------------

    @property
    def core(self) -> _core.Specimen:
        """The compiled specimen, for the simulation core."""
        return self._core

    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Particle centres, (N, 2) float64, m (a copy)."""
        return self._core.positions

    @property
    def radii(self) -> npt.NDArray[np.float64]:
        """Particle radii, (N,) float64, m (a copy)."""
        return self._core.radii

    @property
    def width(self) -> float:
        """Mold width, m."""
        return self._core.width

    @property
    def height(self) -> float:
        """Initial water level (the rim), m; includes the film."""
        return self._core.height

    @property
    def film(self) -> float:
        """Bleeding-film thickness, m."""
        return self._core.film

    @property
    def seed(self) -> int | None:
        """The generator's seed, or None for a specimen built from arrays."""
        return self._core.seed

    @property
    def psd(self) -> PSD | None:
        """The size distribution the specimen was generated with, or None."""
        return self._psd

    @property
    def content(self) -> float:
        """Achieved particle area fraction of width x height (film included)."""
        return self._core.content

    @property
    def parameters(self) -> dict[str, Any]:
        """The generator's inputs besides geometry, seed and psd (content asked, min_gap, ...)."""
        return dict(self._parameters)

    def pairs_closer_than(self, threshold: float) -> list[tuple[int, int, float]]:
        """Pairs ``(i, j, gap)`` with i < j whose surface gap (m) is below ``threshold`` (m);
        ``pairs_closer_than(0.0)`` lists the overlaps."""
        return self._core.pairs_closer_than(threshold)

    def __len__(self) -> int:
        return len(self._core)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Specimen):
            return NotImplemented
        return (
            self._core == other._core
            and self._psd == other._psd
            and self._parameters == other._parameters
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        psd = "None" if self._psd is None else repr(self._psd)
        return (
            f"Specimen(width={self.width:g} m, height={self.height:g} m, film={self.film:g} m, "
            f"particles={len(self)}, content={self.content:.4f}, psd={psd}, seed={self.seed})"
        )

    # --- files ----------------------------------------------------------------------------

    def save(self, path: PathLike) -> None:
        """Writes the specimen to ``path`` as ``.npz``: arrays, geometry (m), seed, size
        distribution and generator parameters. Written to a temporary file first and renamed,
        so a failed save leaves no half-written file behind."""
        target = os.fspath(path)
        directory = os.path.dirname(os.path.abspath(target))
        psd_classes = (
            np.zeros((0, 3)) if self._psd is None else np.array(self._psd.classes, dtype=np.float64)
        )
        metadata = {
            "format": FILE_FORMAT,
            "drysusp_version": _core.__version__,
            "psd_name": None if self._psd is None else self._psd.name,
            "parameters": self._parameters,
        }
        seed = self.seed
        fd, tmp = tempfile.mkstemp(prefix=".specimen-", suffix=".npz.tmp", dir=directory)
        try:
            with os.fdopen(fd, "wb") as handle:
                np.savez(
                    handle,
                    positions=self.positions,
                    radii=self.radii,
                    width=np.float64(self.width),
                    height=np.float64(self.height),
                    film=np.float64(self.film),
                    has_seed=np.bool_(seed is not None),
                    seed=np.uint64(0 if seed is None else seed),
                    psd_classes=psd_classes,
                    metadata=np.array(json.dumps(metadata)),
                )
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.remove(tmp)
            raise

    @classmethod
    def load(cls, path: PathLike) -> Specimen:
        """Reads a specimen written by :meth:`save`; the arrays are validated again."""
        with np.load(os.fspath(path), allow_pickle=False) as data:
            keys = {
                "positions",
                "radii",
                "width",
                "height",
                "film",
                "has_seed",
                "seed",
                "psd_classes",
                "metadata",
            }
            missing = sorted(keys - set(data.files))
            if missing:
                raise ValueError(
                    f"path: {os.fspath(path)!r} is not a drysusp specimen file (missing {missing})"
                )
            metadata = json.loads(str(data["metadata"]))
            if metadata.get("format") != FILE_FORMAT:
                raise ValueError(
                    f"path: unknown specimen file format {metadata.get('format')!r}, expected {FILE_FORMAT!r}"
                )
            seed = int(data["seed"]) if bool(data["has_seed"]) else None
            classes = data["psd_classes"]
            psd: PSD | None = None
            if len(classes) > 0:
                name = metadata.get("psd_name")
                psd = (
                    PSD.preset(name)
                    if name
                    else PSD([tuple(float(v) for v in row) for row in classes])
                )
            return cls._build(
                data["positions"],
                data["radii"],
                float(data["width"]),
                float(data["height"]),
                float(data["film"]),
                seed,
                psd,
                dict(metadata.get("parameters") or {}),
            )

    # --- pictures -------------------------------------------------------------------------

    def plot(self, ax: Axes | None = None, *, color: str = "0.35") -> Axes:
        """Draws the particles in the mold (lengths in mm, equal aspect) and returns the Axes.

        The mold faces are solid lines, the rim (initial water level) a blue line and the lower
        edge of the bleeding film a dashed line.
        """
        from . import plot

        return plot.specimen(
            self.positions, self.radii, self.width, self.height, self.film, ax, color=color
        )
