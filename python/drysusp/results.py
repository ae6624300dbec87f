"""A drying run's results in memory and on disk: curve, snapshots, events, metadata.

``RunWriter`` writes a results directory as the run goes (see :mod:`drysusp.io` for the layout);
``load(directory)`` reads one back into a :class:`Run`, also a partial one left by a killed run.
"""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib
from collections.abc import Iterator
from typing import Any

import numpy as np

from . import io

SNAPSHOT_REQUIRED = ("pressure", "positions", "radii")


@dataclasses.dataclass
class Curve:
    """The pressure - water-loss curve; arrays in SI units (Pa, kg/m^2, s, N, m/s).

    ``water_loss`` is the water evaporated so far (it never decreases); ``water_deficit`` the
    geometric deficit of the front at that row (it falls where pores refill); ``max_speed`` the
    largest particle speed at the row; ``above_rim`` the particles whose centre is above the rim;
    ``real_time`` s (pseudo time x the scene's time acceleration); ``notch_depth`` m the depth of
    the front's deepest notch below its mean surface level (the local breach, docs/drying.md;
    NaN in files written before it existed). The crack observables (docs/drying.md, "Cracks"):
    ``crack_opening`` m the largest opening of the surface band along the mold, ``gaps`` and
    ``deep_gaps`` the gaps of that profile, ``stress_ratio`` K0 = sigma_xx / sigma_yy of the
    skeleton's top band, ``widest_throat`` m the widest closed throat on the front (air enters
    where it reaches 2r = 4 gamma / p), ``face_opening_left`` / ``_right`` m the band's separation
    from each side face; NaN in files written before they existed. Under evaporation control the
    water loss is the control (net of rewetting) and the pressure may fall.
    """

    pressure: np.ndarray
    water_loss: np.ndarray
    water_loss_without_film: np.ndarray
    pseudo_time: np.ndarray
    steps: np.ndarray
    max_unbalanced_force: np.ndarray
    front_evaluations: np.ndarray
    water_deficit: np.ndarray
    max_speed: np.ndarray
    above_rim: np.ndarray
    real_time: np.ndarray
    notch_depth: np.ndarray
    crack_opening: np.ndarray
    gaps: np.ndarray
    deep_gaps: np.ndarray
    stress_ratio: np.ndarray
    widest_throat: np.ndarray
    face_opening_left: np.ndarray
    face_opening_right: np.ndarray

    @classmethod
    def from_columns(cls, columns: dict[str, np.ndarray]) -> Curve:
        return cls(
            **{name: np.asarray(columns[name], dtype=np.float64) for name, _ in io.CURVE_COLUMNS}
        )

    @classmethod
    def empty(cls) -> Curve:
        return cls.from_columns({name: np.zeros(0) for name, _ in io.CURVE_COLUMNS})

    def __len__(self) -> int:
        return len(self.pressure)

    def __repr__(self) -> str:
        # One line: the arrays are the attributes (``curve.pressure`` etc.), listed in full there.
        if not len(self):
            return "Curve(0 rows)"
        p, w = self.pressure, self.water_loss
        return (
            f"Curve({len(self)} rows, {p.min() / 1e3:.3g}-{p.max() / 1e3:.3g} kPa, "
            f"water loss {w.min():.4g}-{w.max():.4g} kg/m^2, {int(self.steps[-1])} steps)"
        )

    def water_loss_at(self, pressure: float) -> float:
        """Water loss (kg/m^2) when the pressure first reaches ``pressure`` (Pa), interpolated
        linearly between the rows around it (under evaporation control the pressure may fall)."""
        from .observables import water_loss_at

        value = water_loss_at(self.pressure, self.water_loss, pressure) if len(self) else math.nan
        if len(self) == 0 or pressure < self.pressure[0] or math.isnan(value):
            raise ValueError(
                f"pressure: {pressure} Pa lies outside the recorded range "
                f"[{self.pressure.min() if len(self) else 'nan'}, {self.pressure.max() if len(self) else 'nan'}] Pa"
            )
        return value


@dataclasses.dataclass
class Events:
    """Air entry, crack initiation and end of a run (each a dict, or None if it did not happen)."""

    air_entry: dict[str, Any] | None = None
    crack: dict[str, Any] | None = None
    end: dict[str, Any] | None = None
    entries: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    #: The geometric deficit fell more than 0.5 % below the evaporated water (pressure, step,
    #: evaporated and deficit kg/m^2, position m).
    refills: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    #: Particles whose centre rose above the rim (particle, pressure, step, position m).
    left_mold: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    #: Largest particle speed over the run, m/s.
    max_speed: float = 0.0
    #: The local breach: the first curve row whose front notch reached one largest particle
    #: diameter below the mean surface level (pressure Pa, step, depth m, position m).
    breach: dict[str, Any] | None = None
    #: Controlled curing: each rewetting (step it ended, real time it began s, duration s,
    #: pressure before and after Pa, water added kg/m^2).
    rewets: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    #: Evaporation control: the deficit jumps (a pore drained at once) with pressure and step.
    jumps: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    #: The first curve row whose crack-opening profile has a gap, and the first with a deep gap
    #: (pressure Pa, step, x m, opening m, deep_opening m; docs/drying.md).
    first_gap: dict[str, Any] | None = None
    first_deep_gap: dict[str, Any] | None = None
    #: Air-entry sites: entries through a throat between two particles merged along the surface
    #: (x m of the first entry, its pressure Pa, step, first_entry index, entries merged;
    #: docs/drying.md, "Sites"). Empty in results written before sites were recorded.
    sites: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    #: Every gap site and deep-gap site, in the order they opened (as ``first_gap``).
    gap_sites: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    deep_gap_sites: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    #: The first separation of the surface band from the ``left`` and the ``right`` face by
    #: more than the gap threshold (pressure Pa, step, opening m, threshold m), or None.
    face_separations: dict[str, dict[str, Any] | None] = dataclasses.field(
        default_factory=lambda: {"left": None, "right": None}
    )

    def __repr__(self) -> str:
        def kpa(e: dict[str, Any] | None) -> str:
            return "none" if not e else f"{e['pressure'] / 1e3:.3g} kPa"

        end = (
            "none"
            if not self.end
            else f"{self.end['reason']} at {self.end['pressure'] / 1e3:.3g} kPa"
        )
        return (
            f"Events(breach={kpa(self.breach)}, first_gap={kpa(self.first_gap)}, deep_gap={kpa(self.first_deep_gap)}, air_entry={kpa(self.air_entry)}, crack={kpa(self.crack)}, end={end}; {len(self.entries)} entries, {len(self.sites)} sites, {len(self.gap_sites)} gap sites, "
            f"{len(self.refills)} refills, {len(self.left_mold)} left the mold, {len(self.rewets)} rewettings)"
        )

    def __str__(self) -> str:
        """Every event, one per line (``repr`` is the one-line summary)."""
        lines = [repr(self)]
        for name in ("first_gap", "first_deep_gap", "breach", "air_entry", "crack", "end"):
            lines.append(f"{name}: {getattr(self, name)}")
        lines.append(f"max_speed: {self.max_speed} m/s")
        lines.append(f"face_separations: {self.face_separations}")
        for name in (
            "sites",
            "gap_sites",
            "deep_gap_sites",
            "entries",
            "refills",
            "left_mold",
            "rewets",
            "jumps",
        ):
            items = getattr(self, name)
            lines.append(f"{name}: {len(items)}")
            lines.extend(f"  {item}" for item in items)
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        # Shallow (the values are plain dicts and lists already): `dataclasses.asdict` deep-copies
        # every entry, which cost ~0.4 s of the standard run for the growing list of entries.
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Events:
        if not isinstance(data, dict):
            raise io.ResultsError("events.json: expected an object")
        known = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in known})


class Snapshots:
    """Snapshots by pressure; each is a dict of arrays (positions m, radii m, front geometry)."""

    def __init__(self, items: list[dict[str, np.ndarray]] | None = None) -> None:
        self._items = sorted(items or [], key=lambda s: float(s["pressure"]))

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        shown = ", ".join(f"{p / 1e3:.3g}" for p in self.pressures[:8])
        more = f", ... ({len(self) - 8} more)" if len(self) > 8 else ""
        return f"Snapshots({len(self)} at {shown}{more} kPa)" if len(self) else "Snapshots(none)"

    def __iter__(self) -> Iterator[dict[str, np.ndarray]]:
        return iter(self._items)

    def __getitem__(self, index: int) -> dict[str, np.ndarray]:
        return self._items[index]

    @property
    def pressures(self) -> np.ndarray:
        return np.array([float(s["pressure"]) for s in self._items])

    def nearest(self, pressure: float) -> dict[str, np.ndarray]:
        """The snapshot recorded closest to ``pressure`` (Pa)."""
        if not self._items:
            raise ValueError("pressure: this run recorded no snapshots")
        return self._items[int(np.argmin(np.abs(self.pressures - pressure)))]

    def append(self, snapshot: dict[str, np.ndarray]) -> None:
        self._items.append(snapshot)
        self._items.sort(key=lambda s: float(s["pressure"]))


class Run:
    """Results of a drying run: ``curve``, ``snapshots``, ``events``, ``metadata``, ``plot``."""

    def __init__(
        self, curve: Curve, snapshots: Snapshots, events: Events, metadata: dict[str, Any]
    ) -> None:
        self.curve = curve
        self.snapshots = snapshots
        self.events = events
        self.metadata = metadata

    @property
    def plot(self) -> RunPlots:
        return RunPlots(self)

    def save(self, directory: str | pathlib.Path) -> pathlib.Path:
        """Writes the whole run to ``directory`` (same layout as a run written as it goes)."""
        writer = RunWriter(directory, self.metadata)
        columns = (
            np.column_stack([getattr(self.curve, name) for name, _ in io.CURVE_COLUMNS])
            if len(self.curve)
            else np.zeros((0, len(io.CURVE_COLUMNS)))
        )
        writer.append_curve(columns)
        for snapshot in self.snapshots:
            writer.add_snapshot(snapshot)
        writer.set_events(self.events)
        writer.finish(self.metadata.get("status", "finished"))
        return writer.directory

    def __repr__(self) -> str:
        p = self.curve.pressure
        span = f"{p[0] / 1e3:.3g}-{p[-1] / 1e3:.3g} kPa" if len(p) else "empty"
        return f"Run(curve: {len(p)} rows, {span}; {len(self.snapshots)} snapshots; status {self.metadata.get('status')!r})"


class RunWriter:
    """Writes a results directory as a run goes; every file is complete after each call.

    With ``resume`` (the note of a restart file) the directory of the stopped run is kept up to
    what the restart file had written: later curve rows, snapshots and movie frames (written
    after the restart file, before the run was stopped) are dropped, since the resumed run
    writes them again.
    """

    def __init__(
        self,
        directory: str | pathlib.Path,
        metadata: dict[str, Any],
        resume: dict[str, Any] | None = None,
    ) -> None:
        self.directory = io.check_writable_directory(directory)
        self.metadata = dict(metadata)
        # Until finish() the directory is "running", also when saving a finished run.
        self.metadata["status"] = "running"
        self.metadata["format_version"] = io.FORMAT_VERSION
        self._pvd: list[tuple[float, str]] = []
        self._frames = 0
        # What events.json last held: entries only grow, so their count and the end say it all.
        self._events_written: tuple[int, bool] | None = None
        (self.directory / "snapshots").mkdir(exist_ok=True)
        (self.directory / "vtk").mkdir(exist_ok=True)
        io.write_json(self.directory / "metadata.json", self.metadata)
        if resume is None:
            # A fresh run: a restart file left by an earlier run here is not its own.
            (self.directory / io.RESTART_FILE).unlink(missing_ok=True)
            io.write_json(self.directory / "events.json", Events().to_dict())
            self._curve = io.CurveWriter(self.directory / "curve.csv")
            self._kept_rows = 0
            return
        self._kept_rows = int(resume["rows"])
        self._curve = io.CurveWriter(self.directory / "curve.csv", keep_rows=self._kept_rows)
        self._keep_snapshots(int(resume["snapshots"]))
        self._frames = int(resume.get("frames", 0))
        _drop_numbered(self.directory / "movie", "frame_", ".npz", self._frames, digits=5)

    def _keep_snapshots(self, count: int) -> None:
        snaps = self.directory / "snapshots"
        for index in range(count):
            file = snaps / f"snapshot_{index:04d}.npz"
            try:
                with np.load(file, allow_pickle=False) as data:
                    pressure = float(data["pressure"])
            except Exception as exc:  # a missing or damaged snapshot the restart file counts
                raise io.ResultsError(f"{file}: the restart file needs it: {exc}") from exc
            self._pvd += [
                (pressure, f"vtk/particles_{index:04d}.vtp"),
                (pressure, f"vtk/front_{index:04d}.vtp"),
            ]
        _drop_numbered(snaps, "snapshot_", ".npz", count)
        _drop_numbered(self.directory / "vtk", "particles_", ".vtp", count)
        _drop_numbered(self.directory / "vtk", "front_", ".vtp", count)
        io.write_text(self.directory / "run.pvd", io.pvd_collection(self._pvd))

    def kept_curve(self) -> np.ndarray:
        """The curve rows kept from before the restart, (K, 11)."""
        columns = io.read_curve(self.directory / "curve.csv")
        return np.column_stack([columns[name] for name, _ in io.CURVE_COLUMNS])

    def kept_snapshots(self) -> list[dict[str, Any]]:
        out = []
        for index in range(len(self._pvd) // 2):
            with np.load(
                self.directory / "snapshots" / f"snapshot_{index:04d}.npz", allow_pickle=False
            ) as data:
                out.append({k: data[k] for k in data.files})
        return out

    def counts(self) -> dict[str, int]:
        """What has been written so far (the note of a restart file)."""
        return {
            "rows": self._curve.rows,
            "snapshots": len(self._pvd) // 2,
            "frames": self._frames,
        }

    def write_restart(self, data: bytes) -> None:
        io.write_bytes(self.directory / io.RESTART_FILE, data)

    def remove_restart(self) -> None:
        (self.directory / io.RESTART_FILE).unlink(missing_ok=True)

    def start_movie(self, radii: np.ndarray, width: float, height: float) -> None:
        """The particles' radii (m) and the mold (m), once for all movie frames."""
        io.write_npz(
            self.directory / "movie" / "particles.npz",
            {"radii": np.asarray(radii, dtype=np.float64), "width": width, "height": height},
        )

    def add_frame(self, frame: dict[str, Any]) -> None:
        """A movie frame, compact: positions and front points as float32 (enough to draw)."""
        arrays = {
            "pressure": float(frame["pressure"]),
            "water_loss": float(frame["water_loss"]),
            "step": int(frame["step"]),
            "positions": np.asarray(frame["positions"], dtype=np.float32),
            "front_points": np.asarray(frame["front_points"], dtype=np.float32),
            "front_offsets": np.asarray(frame["front_offsets"], dtype=np.int64),
        }
        io.write_npz(self.directory / "movie" / f"frame_{self._frames:05d}.npz", arrays)
        self._frames += 1

    def append_curve(self, rows: np.ndarray) -> None:
        self._curve.append(rows)

    def add_snapshot(self, snapshot: dict[str, Any]) -> None:
        index = len(self._pvd) // 2
        arrays = {k: np.asarray(v) for k, v in snapshot.items()}
        io.write_npz(self.directory / "snapshots" / f"snapshot_{index:04d}.npz", arrays)
        particles = f"vtk/particles_{index:04d}.vtp"
        io.write_text(
            self.directory / particles,
            io.vtp_particles(arrays["positions"], arrays["radii"], arrays.get("forces")),
        )
        front_lines = [v for k, v in sorted(arrays.items()) if k.startswith("front_line_")]
        front = f"vtk/front_{index:04d}.vtp"
        io.write_text(self.directory / front, io.vtp_polylines(front_lines))
        pressure = float(arrays["pressure"])
        self._pvd += [(pressure, particles), (pressure, front)]
        io.write_text(self.directory / "run.pvd", io.pvd_collection(self._pvd))

    def set_events(self, events: Events) -> None:
        key = (len(events.entries), events.end is not None)
        if key == self._events_written:
            return
        io.write_json(self.directory / "events.json", events.to_dict())
        self._events_written = key

    def update_metadata(self, **values: Any) -> None:
        self.metadata.update(values)
        io.write_json(self.directory / "metadata.json", self.metadata)

    def finish(self, status: str, **values: Any) -> None:
        self._curve.close()
        self.update_metadata(status=status, **values)


def _drop_numbered(
    directory: pathlib.Path, prefix: str, suffix: str, keep: int, digits: int = 4
) -> None:
    """Removes ``prefix + NNNN + suffix`` files numbered ``keep`` and above."""
    if not directory.is_dir():
        return
    for file in directory.glob(f"{prefix}*{suffix}"):
        number = file.name[len(prefix) : -len(suffix)]
        if number.isdigit() and len(number) == digits and int(number) >= keep:
            file.unlink()


def load_movie(directory: str | pathlib.Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The movie frames of a run (``movie_every_pa``): (particles: radii, width, height; frames
    in order, each pressure Pa, water_loss kg/m^2, step, positions m, front loops m)."""
    path = pathlib.Path(directory) / "movie"
    files = sorted(path.glob("frame_*.npz"))
    if not (path / "particles.npz").exists() or not files:
        raise io.ResultsError(
            f"{path}: no movie frames; run the scene with movie_every_pa "
            "(scene file: [output] movie_every_Pa) to record them"
        )
    try:
        with np.load(path / "particles.npz", allow_pickle=False) as data:
            particles = {k: data[k] for k in data.files}
        frames = []
        for file in files:
            with np.load(file, allow_pickle=False) as data:
                frame = {k: data[k] for k in data.files}
            points, offsets = frame.pop("front_points"), frame.pop("front_offsets")
            frame["front_loops"] = [
                points[a:b].astype(np.float64) for a, b in zip(offsets[:-1], offsets[1:])
            ]
            frames.append(frame)
    except Exception as exc:  # numpy raises several types for a damaged archive
        raise io.ResultsError(f"{path}: corrupt movie frame: {exc}") from exc
    return particles, frames


def load(directory: str | pathlib.Path) -> Run:
    """Reads a results directory back, also the partial record of a killed run.

    Raises ``OSError`` if the directory cannot be read and ``drysusp.io.ResultsError`` (a
    ``ValueError``) if it is not a drysusp results directory or a file in it is corrupt.
    """
    path = pathlib.Path(directory)
    if not path.is_dir():
        raise FileNotFoundError(f"directory: {str(path)!r} is not a directory")
    try:
        metadata = json.loads((path / "metadata.json").read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise io.ResultsError(f"{path}: no metadata.json, not a drysusp results directory") from exc
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise io.ResultsError(f"{path / 'metadata.json'}: corrupt: {exc}") from exc
    if not isinstance(metadata, dict) or metadata.get("format_version") != io.FORMAT_VERSION:
        raise io.ResultsError(
            f"{path / 'metadata.json'}: not a drysusp results file of format {io.FORMAT_VERSION}"
        )
    curve = (
        Curve.from_columns(io.read_curve(path / "curve.csv"))
        if (path / "curve.csv").exists()
        else Curve.empty()
    )
    try:
        events = Events.from_dict(json.loads((path / "events.json").read_text(encoding="utf-8")))
    except FileNotFoundError:
        events = Events()
    except (json.JSONDecodeError, TypeError) as exc:
        raise io.ResultsError(f"{path / 'events.json'}: corrupt: {exc}") from exc
    snapshots = []
    for file in sorted((path / "snapshots").glob("snapshot_*.npz")):
        try:
            with np.load(file, allow_pickle=False) as data:
                snapshot = {k: data[k] for k in data.files}
        except Exception as exc:  # numpy raises several types for a damaged archive
            raise io.ResultsError(f"{file}: corrupt snapshot: {exc}") from exc
        missing = [k for k in SNAPSHOT_REQUIRED if k not in snapshot]
        if missing:
            raise io.ResultsError(f"{file}: snapshot lacks {missing}")
        snapshots.append(snapshot)
    return Run(curve, Snapshots(snapshots), events, metadata)


class RunPlots:
    """Figures of one run, styled after the paper (Fig. 7 curve, Fig. 4 arrangement); each method
    calls the function of the same purpose in :mod:`drysusp.plot`."""

    def __init__(self, run: Run) -> None:
        self.run = run

    def curve(self, ax: Any = None, label: str | None = None, without_film: bool = False) -> Any:
        """Capillary pressure (kPa) against water loss (kg/m^2), like the paper's Fig. 7; returns
        the Axes (:func:`drysusp.plot.curves`)."""
        from . import plot

        return plot.curves(
            [self.run], ax=ax, labels=[label] if label else None, without_film=without_film
        )

    def pressure_time(self, ax: Any = None, unit: str = "h") -> Any:
        """Capillary pressure (kPa) against real time, like the paper's Fig. 3; rewettings of
        controlled curing are marked. ``unit`` "s", "min" or "h". Returns the Axes
        (:func:`drysusp.plot.pressure_time`)."""
        from . import plot

        return plot.pressure_time(self.run, ax=ax, unit=unit)

    def arrangement(self, pressure: float, ax: Any = None) -> Any:
        """Particles, water and front of the snapshot nearest ``pressure`` (Pa), like Fig. 4;
        returns the Axes (:func:`drysusp.plot.arrangement`)."""
        from . import plot

        return plot.arrangement(self.run.snapshots.nearest(pressure), self.run.metadata, ax=ax)

    def panels(self, pressures: list[float] | None = None, fig: Any = None) -> Any:
        """A column of arrangement panels, one per recorded pressure (the paper's Fig. 4);
        figure-level: returns the Figure (:func:`drysusp.plot.arrangement_panels`)."""
        from . import plot

        snaps = (
            list(self.run.snapshots)
            if pressures is None
            else [self.run.snapshots.nearest(p) for p in pressures]
        )
        return plot.arrangement_panels(snaps, self.run.metadata, fig=fig)

    def crack_opening(self, pressures: list[float] | None = None, ax: Any = None) -> Any:
        """The crack opening along the surface, delta(x), at the recorded pressures (or the
        snapshots nearest ``pressures``, Pa) with the gaps marked; returns the Axes
        (:func:`drysusp.plot.crack_opening`)."""
        from . import plot

        return plot.crack_opening(list(self.run.snapshots), ax=ax, pressures=pressures or ())

    def stress(self, pressures: list[float] | None = None, ax: Any = None) -> Any:
        """K0 = sigma_xx / sigma_yy of the skeleton against depth; returns the Axes
        (:func:`drysusp.plot.stress`)."""
        from . import plot

        return plot.stress(list(self.run.snapshots), ax=ax, pressures=pressures or ())

    def zoom(
        self, pressure: float, x: float, half_width: float | None = None, ax: Any = None
    ) -> Any:
        """The arrangement of the snapshot nearest ``pressure`` (Pa) zoomed on ``x`` (m); returns
        the Axes (:func:`drysusp.plot.arrangement_zoom`)."""
        from . import plot

        return plot.arrangement_zoom(self.run.snapshots.nearest(pressure), x, half_width, ax=ax)

    def cracks(self, pressure: float | None = None, fig: Any = None) -> Any:
        """Opening profiles, K0 by depth and the arrangement zoomed on the first gap and the first
        air entry; figure-level: returns the Figure (:func:`drysusp.plot.crack_panels`)."""
        from . import plot

        return plot.crack_panels(self.run, pressure=pressure, fig=fig)


def plot_curves(
    runs: list[Run], ax: Any = None, labels: list[str] | None = None, without_film: bool = False
) -> Any:
    """Several runs' pressure - water-loss curves on one axes (Fig. 7 style); returns the Axes.

    The same as :func:`drysusp.plot.curves`, kept under its former name.
    """
    from . import plot

    return plot.curves(runs, ax=ax, labels=labels, without_film=without_film)
