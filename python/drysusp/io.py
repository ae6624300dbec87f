"""Results on disk: a run directory written as the run goes, and read back by ``load``.

Layout of a results directory (all SI units, named in the headers):

- ``metadata.json``: every parameter, seed, versions, status (``running``, ``finished``,
  ``interrupted``, ``failed``), wall time;
- ``curve.csv``: one row per recorded state, appended and flushed as the run goes;
- ``events.json``: air entry, crack initiation and end events;
- ``snapshots/snapshot_NNNN.npz``: particle positions, radii and front geometry at requested
  pressures;
- ``vtk/particles_NNNN.vtp``, ``vtk/front_NNNN.vtp`` and ``run.pvd``: VTK PolyData for ParaView;
- ``restart.bin``: the restart file while the run is unfinished (docs/restart.md);
- ``movie/particles.npz`` and ``movie/frame_NNNNN.npz``: movie frames (``movie_every_pa``).

Every file except the append-only CSV is written to a temporary name and renamed, so a killed run
never leaves a half-written file that ``load`` would accept.
"""

from __future__ import annotations

import csv
import json
import os
import pathlib
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

CURVE_COLUMNS: tuple[tuple[str, str], ...] = (
    ("pressure", "Pa"),
    ("water_loss", "kg/m^2"),
    ("water_loss_without_film", "kg/m^2"),
    ("pseudo_time", "s"),
    ("steps", "1"),
    ("max_unbalanced_force", "N"),
    ("front_evaluations", "1"),
    ("water_deficit", "kg/m^2"),
    ("max_speed", "m/s"),
    ("above_rim", "1"),
    ("real_time", "s"),
    ("notch_depth", "m"),
    ("crack_opening", "m"),
    ("gaps", "1"),
    ("deep_gaps", "1"),
    ("stress_ratio", "1"),
    ("widest_throat", "m"),
    ("face_opening_left", "m"),
    ("face_opening_right", "m"),
)
CURVE_HEADER = [f"{name} [{unit}]" for name, unit in CURVE_COLUMNS]
FORMAT_VERSION = 1
#: The restart file of a run (docs/restart.md), in its results directory.
RESTART_FILE = "restart.bin"
#: The air-entry study's report (docs/cracking.md), in its study directory.
AIR_ENTRY_REPORT = "air_entry.json"


class ResultsError(ValueError):
    """A results directory is missing, incomplete or corrupt."""


def _atomic_write_bytes(path: pathlib.Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_json(path: pathlib.Path, obj: Any) -> None:
    """Writes JSON atomically (temporary file, then rename)."""
    _atomic_write_bytes(
        path, json.dumps(obj, indent=2, sort_keys=True, default=json_default).encode()
    )


def json_default(obj: Any) -> Any:
    """``json.dumps``'s ``default``: numpy scalars and arrays as plain numbers and lists."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"cannot store {type(obj).__name__} in JSON")


def curing_threshold_of_study(directory: str | os.PathLike[str]) -> float:
    """The curing threshold an air-entry study recommends, Pa: its reference variant's critical
    pressure at the plan's smallest probability (``air_entry.json``, ``curing_threshold``)."""
    path = pathlib.Path(directory) / AIR_ENTRY_REPORT
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError(
            f"curing.threshold_of_study: {str(path)!r} does not exist; run "
            f"`drysusp study air-entry --out {directory}` first"
        ) from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"curing.threshold_of_study: {str(path)!r} is corrupt: {exc}") from None
    threshold = data.get("curing_threshold") if isinstance(data, dict) else None
    pressure = threshold.get("pressure") if isinstance(threshold, dict) else None
    if isinstance(pressure, bool) or not isinstance(pressure, (int, float)) or not pressure > 0:
        raise ValueError(
            f"curing.threshold_of_study: {str(path)!r} gives no critical pressure "
            "(the study saw no air entry in its reference variant)"
        )
    return float(pressure)


def write_bytes(path: pathlib.Path, data: bytes) -> None:
    """Writes bytes atomically (temporary file, then rename)."""
    _atomic_write_bytes(path, data)


def write_npz(path: pathlib.Path, arrays: Mapping[str, Any]) -> None:
    """Writes an ``.npz`` atomically."""
    import io as _io

    buffer = _io.BytesIO()
    np.savez(buffer, **{k: np.asarray(v) for k, v in arrays.items()})
    _atomic_write_bytes(path, buffer.getvalue())


def check_writable_directory(directory: str | os.PathLike[str]) -> pathlib.Path:
    """Creates ``directory`` if needed and proves it can be written; raises ``OSError`` otherwise."""
    path = pathlib.Path(directory)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=path, prefix=".write-test-", delete=True)
        probe.close()
    except OSError as exc:
        raise OSError(
            f"out: cannot write the results directory {str(path)!r}: {exc.strerror or exc}"
        ) from exc
    return path


class CurveWriter:
    """Appends curve rows to ``curve.csv`` and flushes them, so a killed run keeps what it had."""

    def __init__(self, path: pathlib.Path, keep_rows: int | None = None) -> None:
        self.path = path
        self.rows = 0
        if keep_rows is not None:
            # Resuming: the header and the first rows as they are (same bytes), then append.
            try:
                lines = path.read_bytes().splitlines(keepends=True)
            except OSError as exc:
                raise ResultsError(f"{path}: cannot read the curve to resume: {exc}") from exc
            complete = [line for line in lines[1 : keep_rows + 1] if line.endswith(b"\n")]
            if (
                not lines
                or lines[0].rstrip(b"\r\n").decode(errors="replace").split(",") != CURVE_HEADER
            ):
                raise ResultsError(f"{path}: not a drysusp curve, cannot resume")
            if len(complete) < keep_rows:
                raise ResultsError(
                    f"{path}: holds {len(complete)} rows, the restart file needs {keep_rows}"
                )
            _atomic_write_bytes(path, b"".join(lines[: keep_rows + 1]))
            self.rows = keep_rows
            self._file = open(path, "a", newline="", encoding="utf-8")
            self._writer = csv.writer(self._file)
            return
        self._file = open(path, "w", newline="", encoding="utf-8")
        self._writer = csv.writer(self._file)
        self._writer.writerow(CURVE_HEADER)
        self._file.flush()

    def append(self, rows: np.ndarray) -> None:
        rows = np.atleast_2d(np.asarray(rows, dtype=np.float64))
        if rows.size == 0:
            return
        if rows.shape[1] != len(CURVE_COLUMNS):
            raise ValueError(
                f"curve rows must have {len(CURVE_COLUMNS)} columns, got {rows.shape[1]}"
            )
        for row in rows:
            self._writer.writerow([repr(float(v)) for v in row])
        self.rows += len(rows)
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        if not self._file.closed:
            self._file.close()


def read_curve(path: pathlib.Path) -> dict[str, np.ndarray]:
    """Reads ``curve.csv``; a trailing partial line (a run killed while writing) is dropped."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ResultsError(f"{path}: cannot read the curve: {exc}") from exc
    lines = text.splitlines()
    header = lines[0].split(",") if lines else []
    # An older file holds a leading subset of today's columns; the rest read as NaN.
    if len(header) < 11 or header != CURVE_HEADER[: len(header)]:
        raise ResultsError(
            f"{path}: not a drysusp curve (header {lines[0] if lines else 'missing'!r})"
        )
    width = len(header)
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        complete = len(cells) == width
        try:
            values = [float(c) for c in cells] if complete else None
        except ValueError:
            values = None
        if values is None:
            if number == len(lines) and not text.endswith("\n"):
                break  # cut off mid-write
            raise ResultsError(f"{path}: line {number} is corrupt: {line!r}")
        rows.append(values)
    data = np.array(rows, dtype=np.float64).reshape(-1, width)
    return {
        name: data[:, i].copy() if i < width else np.full(len(data), np.nan)
        for i, (name, _) in enumerate(CURVE_COLUMNS)
    }


# --- VTK PolyData (XML, ASCII) for ParaView -------------------------------------------------


def _data_array(name: str, values: np.ndarray, components: int = 1, kind: str = "Float64") -> str:
    # repr of a Python float is its shortest round-trip text; tolist() makes the floats in C.
    if kind.startswith("Float"):
        flat = " ".join(map(repr, np.ravel(np.asarray(values, dtype=np.float64)).tolist()))
    else:
        flat = " ".join(map(str, np.ravel(np.asarray(values)).astype(np.int64).tolist()))
    return (
        f'<DataArray type="{kind}" Name="{name}" NumberOfComponents="{components}" format="ascii">'
        f"{flat}</DataArray>"
    )


def vtp_particles(
    positions: np.ndarray, radii: np.ndarray, forces: np.ndarray | None = None
) -> str:
    """VTK PolyData with one vertex per particle and point arrays ``radius`` (m), ``force`` (N)."""
    n = len(radii)
    points = np.zeros((n, 3))
    points[:, :2] = positions
    if forces is None:
        forces = np.zeros((n, 2))
    force3 = np.zeros((n, 3))
    force3[:, :2] = forces
    ids = np.arange(n)
    return (
        '<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">\n'
        f'<PolyData><Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" '
        'NumberOfStrips="0" NumberOfPolys="0">\n'
        f"<Points>{_data_array('Points', points, 3)}</Points>\n"
        f'<PointData Scalars="radius" Vectors="force">{_data_array("radius", radii)}'
        f"{_data_array('force', force3, 3)}{_data_array('id', ids, 1, 'Int64')}</PointData>\n"
        f"<Verts>{_data_array('connectivity', ids, 1, 'Int64')}"
        f"{_data_array('offsets', ids + 1, 1, 'Int64')}</Verts>\n"
        "</Piece></PolyData>\n</VTKFile>\n"
    )


def vtp_polylines(lines: Sequence[np.ndarray]) -> str:
    """VTK PolyData with one polyline per (K x 2) array of points (the water front)."""
    lines = [np.asarray(line, dtype=np.float64).reshape(-1, 2) for line in lines]
    n_points = sum(len(line) for line in lines)
    points = np.zeros((n_points, 3))
    if n_points:
        points[:, :2] = np.concatenate(lines)
    offsets = np.cumsum([len(line) for line in lines]).astype(np.int64)
    return (
        '<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">\n'
        f'<PolyData><Piece NumberOfPoints="{n_points}" NumberOfVerts="0" NumberOfLines="{len(lines)}" '
        'NumberOfStrips="0" NumberOfPolys="0">\n'
        f"<Points>{_data_array('Points', points, 3)}</Points>\n"
        f"<Lines>{_data_array('connectivity', np.arange(n_points), 1, 'Int64')}"
        f"{_data_array('offsets', offsets, 1, 'Int64')}</Lines>\n"
        "</Piece></PolyData>\n</VTKFile>\n"
    )


def pvd_collection(entries: Iterable[tuple[float, str]]) -> str:
    """A ParaView ``.pvd`` index: (time value, relative file) pairs; time is the pressure in Pa."""
    body = "".join(
        f'<DataSet timestep="{t!r}" group="" part="0" file="{f}"/>\n' for t, f in entries
    )
    return (
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
        f"<Collection>\n{body}</Collection>\n</VTKFile>\n"
    )


def write_text(path: pathlib.Path, text: str) -> None:
    _atomic_write_bytes(path, text.encode("utf-8"))
